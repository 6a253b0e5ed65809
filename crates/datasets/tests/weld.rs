//! Welding on real TOSCA poses: vertex positions stay in place, and the geodesic distance
//! between each welded pair drops by at least a factor of five.

use datasets::{WeldError, WeldParams, weld};
use geodesic::{Dijkstra, DistanceSolver, FirstSample, farthest_point_sampling};
use mesh::{RepairOptions, read_mesh};

/// Poses where parts nearly touch (hands near thighs, paws near each other).
const POSES: [&str; 4] = ["michael2", "victoria0", "cat2", "gorilla8"];

#[test]
fn welding_real_poses_shortcuts_geodesics_and_keeps_positions() {
    for name in POSES {
        let Some(path) = testdata::tosca("welding_real_poses", name) else {
            return;
        };
        let (mesh, _) = read_mesh(&path, &RepairOptions::default()).unwrap();
        let params = WeldParams::default();
        let (welded, report) = weld(&mesh, &params).unwrap();
        assert!(
            report.is_complete(),
            "{name}: {} of {} welds",
            report.pairs.len(),
            report.requested
        );
        assert_eq!(
            welded.positions(),
            mesh.positions(),
            "{name}: no vertex moves"
        );
        assert_eq!(
            welded.n_triangles(),
            mesh.n_triangles() + 2 * report.pairs.len()
        );
        assert_eq!(&welded.triangles()[..mesh.n_triangles()], mesh.triangles());
        let added_area = welded.total_area() - mesh.total_area();
        assert!(
            added_area < 1e-3 * mesh.total_area(),
            "{name}: bridges add {added_area}"
        );

        let before = Dijkstra::new(&mesh);
        let after = Dijkstra::new(&welded);
        for pair in &report.pairs {
            let (d_before, d_after) = (
                before.distance(pair.a, pair.b),
                after.distance(pair.a, pair.b),
            );
            assert_eq!(d_before, pair.geodesic_before);
            assert_eq!(d_after, pair.geodesic_after);
            assert!(d_before >= 5.0 * d_after, "{name}: {d_before} -> {d_after}");
            assert!(pair.gap <= params.max_gap * report.size);
            assert!(d_before >= params.min_geodesic * report.size);
        }
        // Later algorithms run on the welded mesh: sampling crosses the welds.
        let samples = farthest_point_sampling(&after, 50, FirstSample::Vertex(0));
        assert!(samples.covering_radius().is_finite());
    }
}

#[test]
fn explicit_pairs_are_welded_or_refused() {
    let Some(path) = testdata::tosca("explicit_pairs_are_welded_or_refused", "wolf0") else {
        return;
    };
    let (mesh, _) = read_mesh(&path, &RepairOptions::default()).unwrap();
    let (a, b) = (10, 4000);
    let params = WeldParams {
        pairs: vec![(a, b)],
        ..WeldParams::default()
    };
    let (welded, report) = weld(&mesh, &params).unwrap();
    assert_eq!(report.pairs.len(), 1);
    assert_eq!(report.pairs[0].geodesic_after, report.pairs[0].gap);
    assert_eq!(welded.n_triangles(), mesh.n_triangles() + 2);

    let out_of_range = WeldParams {
        pairs: vec![(0, mesh.n_vertices())],
        ..WeldParams::default()
    };
    assert!(matches!(
        weld(&mesh, &out_of_range),
        Err(WeldError::VertexOutOfRange { .. })
    ));
    let to_itself = WeldParams {
        pairs: vec![(5, 5)],
        ..WeldParams::default()
    };
    let err = weld(&mesh, &to_itself).unwrap_err();
    assert!(err.to_string().contains("cannot be bridged"), "{err}");
    let negative = WeldParams {
        max_gap: -1.0,
        ..WeldParams::default()
    };
    assert!(matches!(
        weld(&mesh, &negative),
        Err(WeldError::BadParameter {
            name: "max_gap",
            ..
        })
    ));
}
