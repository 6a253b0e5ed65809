//! The first 21 Laplace–Beltrami eigenvalues of TOSCA david0 agree with lapy's (linear
//! elements, consistent mass) to a relative 1e-6. The reference values were computed once by
//! `scripts/lapy_reference.py` and are kept in `tests/fixtures/david0-lapy.txt`.

use descriptors::{EigenParams, laplace_beltrami_spectrum};
use mesh::{RepairOptions, read_mesh};

#[test]
fn david0_spectrum_matches_lapy() {
    let Some(path) = testdata::tosca("david0_spectrum_matches_lapy", "david0") else {
        return;
    };
    let reference: Vec<f64> = include_str!("fixtures/david0-lapy.txt")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.trim().parse().unwrap())
        .collect();
    assert_eq!(reference.len(), 21);
    let (mesh, _) = read_mesh(&path, &RepairOptions::none()).unwrap();
    let spectrum = laplace_beltrami_spectrum(&mesh, 21, false, &EigenParams::default()).unwrap();
    assert!(spectrum.converged);
    assert!(spectrum.eigenvalues[0].abs() < 1e-12);
    for (i, (ours, theirs)) in spectrum
        .eigenvalues
        .iter()
        .zip(&reference)
        .enumerate()
        .skip(1)
    {
        let relative = (ours - theirs).abs() / theirs;
        assert!(
            relative < 1e-6,
            "λ_{i}: tisim {ours}, lapy {theirs} (relative {relative:.1e})"
        );
    }
}
