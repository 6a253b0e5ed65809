//! The currency of the benchmarks' times: one full fast-marching field on TOSCA's david0 (the
//! geodesic bench's mesh) on the calling thread, timed in the same run as what it measures, so
//! that a busy or slower machine moves both sides of a ratio. The gmds and joint benches
//! include this file by its path (it is no bench of its own: cargo takes only `benches/*.rs`).

use std::time::Instant;

/// Sources of one reference timing, spread over the mesh's vertex numbering.
pub const REFERENCE_SOURCES: usize = 15;

/// The median time of one full fast-marching field on david0, in ms, on the calling thread.
pub fn reference_field_ms(data: &std::path::Path) -> f64 {
    use geodesic::DistanceSolver;
    let (mesh, _) = mesh::read_mesh(
        &data.join("tosca/david0.off"),
        &mesh::RepairOptions::default(),
    )
    .expect("david0 reads");
    let solver = geodesic::FastMarching::new(&mesh);
    let n = mesh.n_vertices();
    let mut times: Vec<f64> = (0..REFERENCE_SOURCES)
        .map(|k| {
            let t = Instant::now();
            let field = solver.distances(&[k * n / REFERENCE_SOURCES], &geodesic::Stop::NEVER);
            std::hint::black_box(field);
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}
