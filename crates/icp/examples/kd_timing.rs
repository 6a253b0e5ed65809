//! Times closest-point queries: `cargo run --release -p icp --example kd_timing`.
#![allow(clippy::print_stdout)]
fn main() {
    let mut rng = mesh::SplitMix64::new(1);
    let pts: Vec<[f64; 3]> = (0..1000)
        .map(|_| [rng.normal(), rng.normal(), rng.normal()])
        .collect();
    let q: Vec<[f64; 3]> = (0..1000)
        .map(|_| [rng.normal(), rng.normal(), rng.normal()])
        .collect();
    let t = icp::IcpTarget::new(pts.clone(), None);
    let start = std::time::Instant::now();
    let mut s = 0.0;
    for _ in 0..100 {
        for p in &q {
            s += t.closest(*p).1;
        }
    }
    println!(
        "{:.1} ns per closest-point query among 1000 points (checksum {s:.3})",
        start.elapsed().as_secs_f64() * 1e9 / 100000.0
    );
}
