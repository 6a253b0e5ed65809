//! The exact-geodesics fixture of TOSCA david0, shared by the tests and the benchmark.

use geodesic::{DistanceSolver, Stop};

/// `(source, target, distance)` rows of `tests/fixtures/david0-exact.txt`, made by
/// `scripts/exact_geodesics.py` (exact MMP geodesics, gdist).
pub fn exact_reference() -> Vec<(usize, usize, f64)> {
    include_str!("../fixtures/david0-exact.txt")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (
                f[0].parse().unwrap(),
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
            )
        })
        .collect()
}

/// The mean relative error of `solver`'s distances against the fixture's rows.
pub fn mean_error_against(solver: &dyn DistanceSolver, rows: &[(usize, usize, f64)]) -> f64 {
    let mut sources: Vec<usize> = rows.iter().map(|r| r.0).collect();
    sources.dedup();
    let (mut sum, mut count) = (0.0, 0usize);
    for s in sources {
        let d = solver.distances(&[s], &Stop::NEVER);
        for &(_, t, exact) in rows.iter().filter(|r| r.0 == s && r.2 > 0.0) {
            sum += (d[t] - exact).abs() / exact;
            count += 1;
        }
    }
    sum / count as f64
}
