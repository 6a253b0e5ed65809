//! Welding on real TOSCA poses: vertex positions stay in place, and the geodesic distance
//! between each welded pair drops by at least a factor of five.

use datasets::{WeldError, WeldParams, weld, weld_pairs};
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

        let before = params.geodesic.solver(&mesh);
        let after = params.geodesic.solver(&welded);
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
        // Later algorithms run on the welded mesh: sampling from one end of a weld reaches the
        // other end across the bridge (no farther than the welded geodesic).
        for pair in &report.pairs {
            let samples = farthest_point_sampling(after.as_ref(), 50, FirstSample::Vertex(pair.a));
            assert!(
                samples.distance_to_samples[pair.b] <= pair.geodesic_after * (1.0 + 1e-9),
                "{name}: the sampling's field does not cross the weld {} - {}",
                pair.a,
                pair.b
            );
        }
        // Dijkstra sees the same shortcut.
        let graph = Dijkstra::new(&welded);
        for pair in &report.pairs {
            assert!(
                graph.distance(pair.a, pair.b) * 5.0
                    <= Dijkstra::new(&mesh).distance(pair.a, pair.b)
            );
        }
    }
}

/// The same checks on the generated shapes, which every clone has: positions kept, bridges
/// appended, the search's rules (gap, geodesic before, separation) held, geodesics shortened.
#[test]
fn welding_generated_shapes_keeps_positions_and_shortens_geodesics() {
    let shapes = datasets::generate(&datasets::SyntheticParams {
        n_poses: 3,
        grid_step: 0.05,
        ..datasets::SyntheticParams::default()
    });
    let params = WeldParams {
        max_gap: 0.1,
        ..WeldParams::default()
    };
    let mut n_welded = 0;
    for shape in &shapes {
        let mesh = &shape.mesh;
        let (welded, report) = weld(mesh, &params).unwrap();
        let name = &shape.name;
        assert_eq!(
            welded.positions(),
            mesh.positions(),
            "{name}: no vertex moves"
        );
        assert_eq!(&welded.triangles()[..mesh.n_triangles()], mesh.triangles());
        assert_eq!(
            welded.n_triangles(),
            mesh.n_triangles() + 2 * report.pairs.len()
        );
        let before = params.geodesic.solver(mesh);
        let after = params.geodesic.solver(&welded);
        for pair in &report.pairs {
            let gap = mesh::vec3::distance(mesh.position(pair.a), mesh.position(pair.b));
            assert!((gap - pair.gap).abs() < 1e-12 && gap <= params.max_gap * report.size);
            assert_eq!(before.distance(pair.a, pair.b), pair.geodesic_before);
            assert!(pair.geodesic_before >= params.min_geodesic * report.size);
            assert!(
                after.distance(pair.a, pair.b) * 5.0 <= pair.geodesic_before,
                "{name}: {} -> {}",
                pair.geodesic_before,
                pair.geodesic_after
            );
        }
        for (k, p) in report.pairs.iter().enumerate() {
            for q in &report.pairs[k + 1..] {
                for u in [p.a, p.b] {
                    for v in [q.a, q.b] {
                        let d = mesh::vec3::distance(mesh.position(u), mesh.position(v));
                        assert!(
                            d >= params.min_separation * report.size,
                            "{name}: welds {d} apart"
                        );
                    }
                }
            }
        }
        n_welded += usize::from(!report.pairs.is_empty());
    }
    // Several poses bring limbs close enough (4 of the 15 at these parameters).
    assert!(
        n_welded >= 3,
        "{n_welded} of {} shapes welded",
        shapes.len()
    );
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
    // Across the bridge edge itself (fast marching keeps edge lengths in single precision).
    let pair = report.pairs[0];
    assert!(
        (pair.geodesic_after - pair.gap).abs() <= 1e-6 * pair.gap,
        "{pair:?}"
    );
    assert_eq!(welded.n_triangles(), mesh.n_triangles() + 2);
    // The same mesh without the measurements (the runner's cached path), checked alike.
    assert_eq!(weld_pairs(&mesh, &[(a, b)]).unwrap(), welded);
    assert!(matches!(
        weld_pairs(&mesh, &[(0, mesh.n_vertices())]),
        Err(WeldError::VertexOutOfRange { .. })
    ));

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

/// Hops between two samples in a sample graph (breadth-first search).
fn hops(samples: &geodesic::SampleMesh, from: u32, to: u32) -> usize {
    let n = samples.n_samples();
    let mut neighbours = vec![Vec::new(); n];
    for &[a, b] in &samples.edges {
        neighbours[a as usize].push(b);
        neighbours[b as usize].push(a);
    }
    let mut depth = vec![usize::MAX; n];
    depth[from as usize] = 0;
    let mut queue = std::collections::VecDeque::from([from]);
    while let Some(v) = queue.pop_front() {
        for &u in &neighbours[v as usize] {
            if depth[u as usize] == usize::MAX {
                depth[u as usize] = depth[v as usize] + 1;
                queue.push_back(u);
            }
        }
    }
    depth[to as usize]
}

#[test]
fn sample_meshes_of_welded_poses_connect_across_the_welds() {
    for name in ["michael2", "cat2"] {
        let Some(path) = testdata::tosca("sample_meshes_of_welded_poses", name) else {
            return;
        };
        let (mesh, _) = read_mesh(&path, &RepairOptions::default()).unwrap();
        let (welded, report) = weld(&mesh, &WeldParams::default()).unwrap();
        for n in [100, 1000] {
            let plain = geodesic::SampleMesh::new(
                &mesh,
                &geodesic::FastMarching::new(&mesh),
                n,
                FirstSample::Vertex(0),
            );
            let samples = geodesic::SampleMesh::new(
                &welded,
                &geodesic::FastMarching::new(&welded),
                n,
                FirstSample::Vertex(0),
            );
            assert_eq!(samples.n_samples(), n);
            // Bridges make non-manifold edges: the triangles come from the manifold core (the
            // shape without its bridges), so they have the unwelded shape's topology.
            let t = samples.topology;
            assert_eq!(
                t.connectivity,
                geodesic::Connectivity::Collapsed,
                "{name} {n}"
            );
            assert!(t.is_manifold(), "{name} {n}: {t:?}");
            assert_eq!(t.left_out_triangles, report.triangles_added, "{name} {n}");
            assert_eq!(
                t.euler_characteristic,
                mesh.euler_characteristic() + t.capped_holes as i64,
                "{name} {n}: {t:?}"
            );
            assert_eq!(t.graph_components, 1, "{name} {n}");
            // The two ends of each weld are many sample hops apart on the unwelded shape and
            // at most one apart on the welded one.
            for pair in &report.pairs {
                let before = hops(
                    &plain,
                    plain.nearest_sample[pair.a],
                    plain.nearest_sample[pair.b],
                );
                let after = hops(
                    &samples,
                    samples.nearest_sample[pair.a],
                    samples.nearest_sample[pair.b],
                );
                assert!(after <= 1, "{name} {n}: {after} hops across weld {pair:?}");
                assert!(
                    before >= 3,
                    "{name} {n}: {before} hops without weld {pair:?}"
                );
            }
        }
    }
}
