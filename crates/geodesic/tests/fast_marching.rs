//! Fast marching against analytic answers (great circles on icospheres, straight lines on flat
//! meshes), against Dijkstra on the same meshes, and against exact (MMP) geodesics on TOSCA david0.
#![allow(clippy::needless_range_loop)]

mod common;

use geodesic::{
    Dijkstra, DistanceSolver, FastMarching, FastMarchingOptions, FirstSample, NO_SAMPLE, Stop,
    TriangleUpdate, farthest_point_sampling,
};
use mesh::primitives::{grid, icosphere};
use mesh::{Mesh, RepairOptions, SplitMix64, read_mesh, vec3};

fn kimmel_sethian(mesh: &Mesh) -> FastMarching {
    FastMarching::with_options(mesh, FastMarchingOptions::kimmel_sethian())
}

/// Mean relative error against great-circle distances on a unit sphere, from a few sources,
/// leaving out the sources themselves and their antipodes (where the distance is not smooth).
fn sphere_error(sphere: &Mesh, solver: &dyn DistanceSolver) -> f64 {
    let n = sphere.n_vertices();
    let (mut sum, mut count) = (0.0, 0usize);
    for source in [0, n / 3, n - 1] {
        let d = solver.distances(&[source], &Stop::NEVER);
        let s = sphere.position(source);
        for v in 0..n {
            let exact = vec3::dot(s, sphere.position(v)).clamp(-1.0, 1.0).acos();
            if exact > 1e-9 && exact < 3.0 {
                sum += (d[v] - exact).abs() / exact;
                count += 1;
            }
        }
    }
    sum / count as f64
}

#[test]
fn great_circles_on_icospheres_converge_under_refinement() {
    let mut previous = [f64::INFINITY; 2];
    for levels in [2, 3, 4, 5] {
        let sphere = icosphere(levels, 1.0);
        let errors = [
            sphere_error(&sphere, &FastMarching::new(&sphere)),
            sphere_error(&sphere, &kimmel_sethian(&sphere)),
        ];
        let dijkstra = sphere_error(&sphere, &Dijkstra::new(&sphere));
        // The point-source error falls at least as fast as the mesh size; the plane front's
        // error near the source falls more slowly.
        for (k, rate) in [(0, 0.6), (1, 0.95)] {
            assert!(
                errors[k] < rate * previous[k],
                "level {levels}, variant {k}: {} after {}",
                errors[k],
                previous[k]
            );
            assert!(errors[k] < dijkstra / 3.0, "level {levels}, variant {k}");
        }
        previous = errors;
    }
    // The 10,242-vertex sphere: the default within 0.7% (issue 4), the paper's scheme within 1%.
    assert!(previous[0] < 0.007, "point-source update: {}", previous[0]);
    assert!(previous[1] < 0.010, "planar update: {}", previous[1]);
}

/// Mean and largest relative error against Euclidean distances in the plane, from a few
/// seeded sources.
fn flat_errors(mesh: &Mesh, options: FastMarchingOptions) -> (f64, f64) {
    let n = mesh.n_vertices();
    let solver = FastMarching::with_options(mesh, options);
    let mut rng = SplitMix64::new(3);
    let (mut sum, mut max, mut count) = (0.0, 0.0f64, 0usize);
    for _ in 0..4 {
        let source = rng.below(n);
        let d = solver.distances(&[source], &Stop::NEVER);
        for v in (0..n).filter(|&v| v != source) {
            let exact = vec3::distance(mesh.position(source), mesh.position(v));
            let error = (d[v] - exact).abs() / exact;
            sum += error;
            max = max.max(error);
            count += 1;
        }
    }
    (sum / count as f64, max)
}

#[test]
fn flat_grids_are_exact() {
    let mesh = grid(30);
    // Exact up to the single-precision stencil geometry.
    let (_, max) = flat_errors(&mesh, FastMarchingOptions::default());
    assert!(max < 1e-6, "point source: {max}");
    // A plane front is exact only for plane waves, not near a point source.
    let (mean, _) = flat_errors(&mesh, FastMarchingOptions::kimmel_sethian());
    assert!(mean < 0.05, "planar: {mean}");
}

#[test]
fn unfolding_obtuse_triangles_on_a_jittered_flat_mesh() {
    // Moving grid vertices in the plane makes many obtuse triangles, which need unfolding.
    let base = grid(30);
    let mut rng = SplitMix64::new(11);
    let positions: Vec<[f64; 3]> = (0..base.n_vertices())
        .map(|v| {
            let [x, y, z] = base.position(v);
            [
                x + 0.35 * (rng.next_f64() - 0.5),
                y + 0.35 * (rng.next_f64() - 0.5),
                z,
            ]
        })
        .collect();
    let jittered = base.with_positions(positions).unwrap();
    let counts = FastMarching::new(&jittered).stencil_counts();
    assert!(counts.obtuse > 500, "{counts:?}");
    assert_eq!(counts.unfolded, counts.obtuse, "{counts:?}");
    let folded = FastMarchingOptions {
        unfold_obtuse: false,
        ..FastMarchingOptions::default()
    };
    // Not exact: where the ray from the source reaches a vertex through a corner whose far
    // vertex is accepted later, the vertex is updated through a neighbouring corner. Measured:
    // mean 0.065% unfolded, 0.19% without unfolding, 1.8% with plane fronts.
    let (unfolded, _) = flat_errors(&jittered, FastMarchingOptions::default());
    let (kept, _) = flat_errors(&jittered, folded);
    let (planar, _) = flat_errors(&jittered, FastMarchingOptions::kimmel_sethian());
    assert!(unfolded < 0.001, "{unfolded}");
    assert!(
        unfolded < 0.6 * kept,
        "{unfolded} vs {kept} without unfolding"
    );
    assert!(planar < 0.03, "{planar}");
}

#[test]
fn never_longer_than_dijkstra_and_exact_at_early_stops() {
    let mut rng = SplitMix64::new(5);
    let meshes = [icosphere(3, 2.0), grid(15), book()];
    for mesh in &meshes {
        let n = mesh.n_vertices();
        let dijkstra = Dijkstra::new(mesh);
        for options in [
            FastMarchingOptions::default(),
            FastMarchingOptions::kimmel_sethian(),
        ] {
            let solver = FastMarching::with_options(mesh, options);
            for _ in 0..5 {
                let sources: Vec<usize> = (0..1 + rng.below(3)).map(|_| rng.below(n)).collect();
                let full = solver.distances(&sources, &Stop::NEVER);
                let graph = dijkstra.distances(&sources, &Stop::NEVER);
                for v in 0..n {
                    assert!(
                        full[v] <= graph[v] * (1.0 + 1e-6) + 1e-12,
                        "{options:?}, {v}"
                    );
                }
                for &s in &sources {
                    assert_eq!(full[s], 0.0);
                }
                // An early stop reports the full run's values wherever it reports any.
                let radius = 0.5
                    * full
                        .iter()
                        .cloned()
                        .filter(|d| d.is_finite())
                        .fold(0.0, f64::max);
                let near = solver.distances(&sources, &Stop::at_radius(radius));
                let targets = [rng.below(n), rng.below(n)];
                let to_targets = solver.distances(&sources, &Stop::at_targets(&targets));
                for v in 0..n {
                    assert!(near[v].is_infinite() || near[v] == full[v]);
                    assert_eq!(near[v].is_finite(), full[v] <= radius, "vertex {v}");
                    assert!(to_targets[v].is_infinite() || to_targets[v] == full[v]);
                }
                for t in targets {
                    assert_eq!(to_targets[t], full[t]);
                }
            }
        }
    }
}

/// Three square pages sharing one edge (a non-manifold edge, as in welded meshes), plus a
/// separate triangle that no source can reach.
fn book() -> Mesh {
    let mut positions = vec![[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
    let mut triangles = Vec::new();
    for page in 0..3 {
        let angle = page as f64 * 2.0;
        let (c, s) = (angle.cos(), angle.sin());
        let base = positions.len() as u32;
        positions.extend([[c, s, 0.0], [c, s, 1.0]]);
        triangles.extend([[0, base, base + 1], [0, base + 1, 1]]);
    }
    let base = positions.len() as u32;
    positions.extend([[5.0, 5.0, 5.0], [6.0, 5.0, 5.0], [5.0, 6.0, 5.0]]);
    triangles.push([base, base + 1, base + 2]);
    Mesh::new(positions, triangles).unwrap()
}

#[test]
fn non_manifold_edges_boundaries_and_components() {
    let mesh = book();
    // Across the spine to the far corner of another page: the two pages unfolded into a plane
    // give sqrt(5); the edge path is 1 + sqrt(2). A plane front from a point source on so coarse
    // a mesh follows the edges.
    let across = 2.0f64.hypot(1.0);
    for (solver, bound) in [
        (FastMarching::new(&mesh), across * (1.0 + 1e-6)),
        (kimmel_sethian(&mesh), 1.0 + 2f64.sqrt() + 1e-6),
    ] {
        let d = solver.distances(&[2], &Stop::NEVER);
        assert!(d[5] >= across * (1.0 - 1e-6) && d[5] <= bound, "{}", d[5]);
        // Across one page: the diagonal that is not an edge.
        assert!(d[1] >= 2f64.sqrt() * (1.0 - 1e-6) && d[1] <= 2.0 + 1e-6);
        assert!(d[8..].iter().all(|x| x.is_infinite()), "{d:?}");
    }
}

#[test]
fn farthest_point_sampling_with_fast_marching() {
    let sphere = icosphere(4, 1.0);
    let solver = FastMarching::new(&sphere);
    let samples = farthest_point_sampling(&solver, 60, FirstSample::Seed(1));
    assert_eq!(samples.indices.len(), 60);
    assert!(samples.covering_radii.windows(2).all(|w| w[1] <= w[0]));
    // The incremental field is the multi-source march from all samples, up to the order in
    // which fronts met.
    let multi = solver.distances(&samples.indices, &Stop::NEVER);
    let mut mean = 0.0;
    for v in 0..sphere.n_vertices() {
        let (a, b) = (multi[v], samples.distance_to_samples[v]);
        assert!((a - b).abs() <= 1e-9 + 0.05 * a, "vertex {v}: {a} vs {b}");
        mean += (a - b).abs() / a.max(1e-12) / sphere.n_vertices() as f64;
    }
    assert!(mean < 1e-3, "mean relative difference {mean}");
    // Each vertex's nearest sample is a sample at about the recorded distance from it: fronts
    // that meet on a cell border combine, so there the single field is longer (measured: up
    // to 33%, 0.15% on average).
    let mut fields = std::collections::HashMap::new();
    let mut excess = 0.0;
    for v in 0..sphere.n_vertices() {
        let k = samples.nearest_sample[v];
        assert_ne!(k, NO_SAMPLE);
        let s = samples.indices[k as usize];
        let field = fields
            .entry(s)
            .or_insert_with(|| solver.distances(&[s], &Stop::NEVER));
        let recorded = samples.distance_to_samples[v];
        assert!(
            field[v] >= recorded - 1e-9 && field[v] <= 1e-9 + 1.5 * recorded,
            "vertex {v}: {} vs {recorded}",
            field[v]
        );
        excess += (field[v] - recorded) / recorded.max(1e-12) / sphere.n_vertices() as f64;
    }
    assert!(excess < 0.01, "mean excess {excess}");
    // Sixty points spread over the unit sphere cover it with a radius near the ideal.
    let ideal = (4.0 * std::f64::consts::PI / (60.0 * std::f64::consts::PI)).sqrt();
    let r = samples.covering_radius();
    assert!(r > 0.8 * ideal && r < 2.0 * ideal, "{r} vs {ideal}");
}

#[test]
fn tosca_david0_against_exact_geodesics() {
    let Some(path) = testdata::tosca("tosca_david0_against_exact_geodesics", "david0") else {
        return;
    };
    let (mesh, _) = read_mesh(&path, &RepairOptions::none()).unwrap();
    assert_eq!(
        mesh.n_vertices(),
        52_565,
        "the fixture numbers the file's vertices"
    );
    let rows = common::exact_reference();
    let point_source = common::mean_error_against(&FastMarching::new(&mesh), &rows);
    let planar = common::mean_error_against(&kimmel_sethian(&mesh), &rows);
    let dijkstra = common::mean_error_against(&Dijkstra::new(&mesh), &rows);
    // Issue 4 asks for at most 2%; measured 0.25% and 0.61% (Dijkstra: 4.1%).
    assert!(point_source < 0.005, "point source {point_source}");
    assert!(planar < 0.01, "planar {planar}");
    assert!(dijkstra > 3.0 * planar, "dijkstra {dijkstra}");
    let _ = TriangleUpdate::Planar;
}
