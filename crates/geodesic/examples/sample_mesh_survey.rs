//! Sample meshes of the given mesh files: topology of the Voronoi dual at 1000 and 100 samples.
//!
//! `cargo run --release -p geodesic --example sample_mesh_survey -- ../shared/data/tosca/*0.off`
#![allow(clippy::print_stdout, missing_docs)]

use std::path::Path;
use std::time::Instant;

use geodesic::{FastMarching, FirstSample, SampleMesh};
use mesh::{RepairOptions, read_mesh};

fn main() {
    for arg in std::env::args().skip(1) {
        let (full, _) = match read_mesh(Path::new(&arg), &RepairOptions::default()) {
            Ok(m) => m,
            Err(e) => {
                println!("{arg}: {e}");
                continue;
            }
        };
        let counts = full.edge_counts();
        let solver = FastMarching::new(&full);
        for n in [1000, 100] {
            let start = Instant::now();
            let samples = SampleMesh::new(&full, &solver, n, FirstSample::Vertex(0));
            println!(
                "{arg}: input χ={} boundary={} | {n} samples in {:.2} s: {} triangles, {:?}",
                full.euler_characteristic(),
                counts.n_boundary,
                start.elapsed().as_secs_f64(),
                samples.triangles.len(),
                samples.topology
            );
        }
    }
}
