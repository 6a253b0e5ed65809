//! The figures of issue 4, printed as a table: time per source and mean relative error against
//! exact geodesics on TOSCA david0 (52,565 vertices) and against great circles on a 10,242-vertex
//! unit icosphere, and the time for 1000 farthest-point samples and their 1000 × 1000 matrix.
//!
//! `cargo bench -p geodesic` (david0 rows need the shared data: `$TISIM_DATA_DIR`, else
//! `../shared/data`). Exact distances: `tests/fixtures/david0-exact.txt`, made by
//! `scripts/exact_geodesics.py` with gdist (MMP).
#![allow(clippy::print_stdout, clippy::needless_range_loop, missing_docs)]

#[path = "../tests/common/mod.rs"]
mod common;
#[path = "shared/digest.rs"]
mod digest;

use std::time::Instant;

use digest::Digest;

use geodesic::{
    Dijkstra, DistanceSolver, FastMarching, FastMarchingOptions, FirstSample, SampleMesh, Stop,
    sample_distance_matrix,
};
use mesh::primitives::icosphere;
use mesh::{Mesh, RepairOptions, read_mesh, vec3};

fn solvers(mesh: &Mesh) -> Vec<(&'static str, Box<dyn DistanceSolver>)> {
    vec![
        (
            "fast marching, point source (default)",
            Box::new(FastMarching::new(mesh)),
        ),
        (
            "fast marching, Kimmel-Sethian planar",
            Box::new(FastMarching::with_options(
                mesh,
                FastMarchingOptions::kimmel_sethian(),
            )),
        ),
        ("Dijkstra on edges", Box::new(Dijkstra::new(mesh))),
    ]
}

/// Median milliseconds per single-source field over `sources`.
fn ms_per_source(solver: &dyn DistanceSolver, sources: &[usize]) -> f64 {
    let mut times: Vec<f64> = sources
        .iter()
        .map(|&s| {
            let start = Instant::now();
            let d = solver.distances(&[s], &Stop::NEVER);
            std::hint::black_box(d);
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn main() {
    println!("| mesh | solver | ms per source | mean relative error |");
    println!("|---|---|---:|---:|");
    let sphere = icosphere(5, 1.0);
    let n = sphere.n_vertices();
    for (name, solver) in solvers(&sphere) {
        let sources = [0, n / 7, n / 3, n / 2, n - 1];
        let (mut sum, mut count) = (0.0, 0usize);
        for &s in &sources {
            let d = solver.distances(&[s], &Stop::NEVER);
            for v in 0..n {
                let exact = vec3::dot(sphere.position(s), sphere.position(v))
                    .clamp(-1.0, 1.0)
                    .acos();
                if exact > 1e-9 && exact < 3.0 {
                    sum += (d[v] - exact).abs() / exact;
                    count += 1;
                }
            }
        }
        let ms = ms_per_source(solver.as_ref(), &sources);
        println!(
            "| icosphere {n} | {name} | {ms:.1} | {:.3}% |",
            100.0 * sum / count as f64
        );
    }

    // The shared data, found as the tests find it (testdata says why when it is absent).
    let Some(path) = testdata::tosca("geodesic bench, david0 rows", "david0") else {
        return;
    };
    let (david, _) = read_mesh(&path, &RepairOptions::none()).expect("david0 reads");
    let rows = common::exact_reference();
    let timing_sources: Vec<usize> = (0..21).map(|k| k * (david.n_vertices() / 21)).collect();
    for (name, solver) in solvers(&david) {
        let error = common::mean_error_against(solver.as_ref(), &rows);
        let ms = ms_per_source(solver.as_ref(), &timing_sources);
        println!(
            "| david0 {} | {name} | {ms:.1} | {:.3}% |",
            david.n_vertices(),
            100.0 * error
        );
    }

    println!();
    println!("| david0, fast marching (default) | seconds |");
    println!("|---|---:|");
    let start = Instant::now();
    let solver = FastMarching::new(&david);
    let build = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let samples = geodesic::farthest_point_sampling(&solver, 1000, FirstSample::Vertex(0));
    let fps = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let matrix = sample_distance_matrix(&solver, &samples.indices);
    let matrix_time = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let sample_mesh = SampleMesh::new(&david, &solver, 1000, FirstSample::Vertex(0));
    let sample_mesh_time = start.elapsed().as_secs_f64();
    println!("| stencils | {build:.2} |");
    println!("| 1000 farthest-point samples | {fps:.2} |");
    // The incremental field against a fresh multi-source march from the same samples.
    let multi = solver.distances(&samples.indices, &Stop::NEVER);
    let (mut gap, mut count) = (0.0, 0usize);
    for (fresh, incremental) in multi.iter().zip(&samples.distance_to_samples) {
        if *fresh > 0.0 && fresh.is_finite() {
            gap += (fresh - incremental).abs() / fresh;
            count += 1;
        }
    }
    println!(
        "| (their field: mean relative difference from a multi-source march {:.1e}) | |",
        gap / count as f64
    );
    println!(
        "| 1000 × 1000 matrix on {} threads (max asymmetry {:.2}%) | {matrix_time:.2} |",
        rayon::current_num_threads(),
        100.0 * matrix.max_relative_asymmetry
    );
    println!("| **samples + matrix** | **{:.2}** |", fps + matrix_time);
    println!(
        "| 1000-sample mesh (samples, cells, collapses; {} triangles) | {sample_mesh_time:.2} |",
        sample_mesh.triangles.len()
    );
    // Every bit of the samples, their field and their matrix, so that a change meant to keep
    // the outputs shows it did.
    let mut digest = Digest::new();
    samples
        .indices
        .iter()
        .map(|&v| v as u64)
        .chain(samples.distance_to_samples.iter().map(|d| d.to_bits()))
        .chain(matrix.values.iter().map(|d| d.to_bits()))
        .for_each(|x| digest.add(x));
    println!(
        "\ndigest of the samples', their field's and their matrix's bits (an FNV-style hash): {}",
        digest.hex()
    );
}
