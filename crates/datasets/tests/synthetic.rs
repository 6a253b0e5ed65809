//! The generated data set: enough classes and poses, closed genus-0 meshes of a few thousand
//! vertices, deterministic, and poses that differ in space but nearly keep geodesic distances.
//! Each pose's geodesic change is printed (`-- --nocapture`): docs/guide.md quotes them.
#![allow(clippy::print_stderr)]

use datasets::{CLASSES, SyntheticParams, generate};
use geodesic::{Dijkstra, DistanceSolver, FirstSample, Stop, farthest_point_sampling};
use mesh::vec3;

#[test]
fn the_data_set_is_closed_deterministic_and_nearly_isometric() {
    let params = SyntheticParams::default();
    assert!(params.n_poses >= 6);
    check_world(&params, 0.03);
}

/// The world of `configs/default.toml`: joints bent through 1.2 times their range keep geodesics
/// within a few percent, though less well than at 0.6 (measured: 1.5–5.2% per pose against at
/// most 2.7%; the skinning squeezes the inner side of a joint bent far).
#[test]
fn the_default_configs_strongly_bent_world_is_nearly_isometric_too() {
    let params = SyntheticParams {
        n_poses: 5,
        bend_scale: 1.2,
        ..SyntheticParams::default()
    };
    check_world(&params, 0.06);
}

fn check_world(params: &SyntheticParams, max_mean_change: f64) {
    let shapes = generate(params);
    assert!(CLASSES.len() >= 4);
    assert_eq!(shapes.len(), CLASSES.len() * params.n_poses);
    assert_eq!(shapes, generate(params), "deterministic for a seed");
    let other_seed = generate(&SyntheticParams {
        seed: 2,
        ..params.clone()
    });
    assert_ne!(shapes[1].mesh.positions(), other_seed[1].mesh.positions());

    for class in CLASSES {
        let poses: Vec<_> = shapes.iter().filter(|s| s.class == class).collect();
        assert_eq!(poses.len(), params.n_poses);
        let reference = &poses[0].mesh;
        let n = reference.n_vertices();
        assert!((2_000..=10_000).contains(&n), "{class}: {n} vertices");

        let solver = Dijkstra::new(reference);
        let samples = farthest_point_sampling(&solver, 30, FirstSample::Vertex(0)).indices;
        let reference_distances: Vec<Vec<f64>> = samples
            .iter()
            .map(|&s| solver.distances(&[s], &Stop::NEVER))
            .collect();
        let diameter = reference.bounding_box().diagonal();

        for shape in &poses {
            let m = &shape.mesh;
            let counts = m.edge_counts();
            assert_eq!(
                (counts.n_boundary, counts.n_nonmanifold),
                (0, 0),
                "{}: closed manifold",
                shape.name
            );
            assert_eq!(m.euler_characteristic(), 2, "{}: genus 0", shape.name);
            assert_eq!(m.connected_components().len(), 1, "{}", shape.name);
            assert_eq!(
                m.triangles(),
                reference.triangles(),
                "one triangulation per class"
            );

            // Near-isometry: mean relative change of geodesic distances between samples.
            let solver = Dijkstra::new(m);
            let mut relative = Vec::new();
            for (i, &s) in samples.iter().enumerate() {
                let d = solver.distances(&[s], &Stop::NEVER);
                for &t in &samples[i + 1..] {
                    relative
                        .push((d[t] - reference_distances[i][t]).abs() / reference_distances[i][t]);
                }
            }
            let mean = relative.iter().sum::<f64>() / relative.len() as f64;
            eprintln!("{}: geodesics change by {:.2}%", shape.name, 100.0 * mean);
            assert!(
                mean < max_mean_change,
                "{}: geodesics change by {:.2}% on average",
                shape.name,
                100.0 * mean
            );

            // ...while the pose really changes in space.
            if shape.pose > 0 {
                let moved = m
                    .positions()
                    .iter()
                    .zip(reference.positions())
                    .map(|(&p, &q)| vec3::distance(p, q))
                    .fold(0.0, f64::max);
                assert!(
                    moved > 0.05 * diameter,
                    "{}: largest displacement {moved}",
                    shape.name
                );
            }
        }
    }
}
