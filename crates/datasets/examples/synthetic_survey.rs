//! Generates the synthetic data set, prints each shape's size and its near-isometry to pose 0,
//! and writes the meshes as OFF into a folder if one is given:
//! `cargo run --release -p datasets --example synthetic_survey -- [OUT_DIR]`.
#![allow(clippy::print_stdout)]
use geodesic::{Dijkstra, DistanceSolver, FirstSample, Stop, farthest_point_sampling};

fn main() {
    let out = std::env::args().nth(1);
    let t = std::time::Instant::now();
    let shapes = datasets::generate(&datasets::SyntheticParams::default());
    println!("generated {} shapes in {:?}", shapes.len(), t.elapsed());
    let mut reference: Option<(String, Vec<usize>, Vec<Vec<f64>>)> = None;
    for shape in &shapes {
        let m = &shape.mesh;
        let counts = m.edge_counts();
        let solver = Dijkstra::new(m);
        if reference.as_ref().is_none_or(|r| r.0 != shape.class) {
            let samples = farthest_point_sampling(&solver, 40, FirstSample::Vertex(0)).indices;
            let d = samples
                .iter()
                .map(|&s| solver.distances(&[s], &Stop::NEVER))
                .collect();
            reference = Some((shape.class.clone(), samples, d));
        }
        let (_, samples, d0) = reference.as_ref().unwrap();
        let mut rel = Vec::new();
        for (i, &s) in samples.iter().enumerate() {
            let d = solver.distances(&[s], &Stop::NEVER);
            for &t in samples.iter().skip(i + 1) {
                rel.push((d[t] - d0[i][t]).abs() / d0[i][t]);
            }
        }
        let mean = rel.iter().sum::<f64>() / rel.len() as f64;
        let max = rel.iter().cloned().fold(0.0, f64::max);
        println!(
            "{:<12} V {:>5} F {:>5} boundary {} nonmanifold {} euler {} components {} area {:.3}  geodesic change vs pose 0: mean {:.2}% max {:.1}%",
            shape.name,
            m.n_vertices(),
            m.n_triangles(),
            counts.n_boundary,
            counts.n_nonmanifold,
            m.euler_characteristic(),
            m.connected_components().len(),
            m.total_area(),
            100.0 * mean,
            100.0 * max
        );
        if let Some(dir) = &out {
            std::fs::create_dir_all(dir).unwrap();
            mesh::write_mesh(
                m,
                &std::path::Path::new(dir).join(format!("{}.off", shape.name)),
            )
            .unwrap();
        }
    }
}
