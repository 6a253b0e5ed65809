//! Shape-DNA: the sphere's spectrum l(l+1)/r² with multiplicity 2l+1, approached as the mesh is
//! refined; invariance under rigid motions; scale normalisation.

use descriptors::{
    EigenParams, ShapeDnaParams, SpectrumComparison, laplace_beltrami_spectrum, shape_dna,
    shape_dna_distance,
};
use mesh::RigidMotion;
use mesh::primitives::icosphere;

#[test]
fn sphere_spectrum_converges_with_multiplicities() {
    let r = 2.0;
    let mut previous_error = f64::INFINITY;
    for levels in [2, 3, 4] {
        let sphere = icosphere(levels, r);
        let spectrum =
            laplace_beltrami_spectrum(&sphere, 16, false, &EigenParams::default()).unwrap();
        assert!(spectrum.converged, "level {levels}");
        assert!(
            spectrum.eigenvalues[0].abs() < 1e-8,
            "the constant function: {}",
            spectrum.eigenvalues[0]
        );
        // l = 1, 2, 3 with multiplicities 3, 5, 7: indices 1..4, 4..9, 9..16.
        let mut worst = 0.0f64;
        let mut index = 1;
        for l in 1..=3usize {
            let exact = (l * (l + 1)) as f64 / (r * r);
            for _ in 0..2 * l + 1 {
                let value = spectrum.eigenvalues[index];
                worst = worst.max((value - exact).abs() / exact);
                // Linear elements approach from above.
                assert!(
                    value > exact * (1.0 - 1e-9),
                    "level {levels}, λ_{index} = {value} < {exact}"
                );
                index += 1;
            }
        }
        assert!(worst < 0.1, "level {levels}: relative error {worst}");
        assert!(
            worst < previous_error / 2.0,
            "level {levels}: error {worst} does not fall (was {previous_error})"
        );
        previous_error = worst;
    }
    assert!(previous_error < 0.01);
}

#[test]
fn shape_dna_is_invariant_under_rigid_motions_and_scale() {
    let sphere = icosphere(3, 1.0);
    // A squashed sphere, so that the spectrum is not all multiplicities.
    let ellipsoid = sphere
        .with_positions(
            sphere
                .positions()
                .iter()
                .map(|p| [p[0] * 1.5, p[1], p[2] * 0.7])
                .collect(),
        )
        .unwrap();
    let motion = RigidMotion {
        translation: [3.0, -1.0, 2.0],
        ..RigidMotion::from_quaternion([0.3, -0.5, 0.2, 0.8])
    };
    let moved = ellipsoid
        .with_positions(
            ellipsoid
                .positions()
                .iter()
                .map(|&p| motion.apply(p))
                .collect(),
        )
        .unwrap();
    let params = ShapeDnaParams::default();
    let (a, b) = (
        shape_dna(&ellipsoid, &params).unwrap(),
        shape_dna(&moved, &params).unwrap(),
    );
    assert_eq!(a.values.len(), 20);
    assert!(a.converged && b.converged);
    let other = shape_dna(&sphere, &params).unwrap();
    let d_rigid = shape_dna_distance(&a, &b, SpectrumComparison::Euclidean);
    let d_shape = shape_dna_distance(&a, &other, SpectrumComparison::Euclidean);
    assert!(
        d_rigid < 1e-7 * d_shape,
        "rigid {d_rigid} vs shape {d_shape}"
    );
    // Area normalisation removes scale.
    let bigger = shape_dna(&ellipsoid.scaled(3.0), &params).unwrap();
    assert!(shape_dna_distance(&a, &bigger, SpectrumComparison::Relative) < 1e-8);
    let raw = ShapeDnaParams {
        normalize_area: false,
        ..params
    };
    let (small, big) = (
        shape_dna(&ellipsoid, &raw).unwrap(),
        shape_dna(&ellipsoid.scaled(3.0), &raw).unwrap(),
    );
    assert!(
        (small.values[0] / big.values[0] - 9.0).abs() < 1e-6,
        "eigenvalues scale as 1/length²"
    );
}

#[test]
fn vertices_without_surface_are_left_out() {
    // An isolated vertex and a collapsed triangle add nothing to the surface, and must not make
    // the mass matrix singular.
    let sphere = icosphere(2, 1.0);
    let mut positions = sphere.positions().to_vec();
    let n = positions.len() as u32;
    positions.extend([
        [3.0, 0.0, 0.0],
        [4.0, 0.0, 0.0],
        [4.0, 0.0, 0.0],
        [5.0, 1.0, 0.0],
    ]);
    let mut triangles = sphere.triangles().to_vec();
    triangles.push([n + 1, n + 2, n + 3]); // zero area: two corners coincide
    let padded = mesh::Mesh::new(positions, triangles).unwrap();
    let params = EigenParams::default();
    let plain = laplace_beltrami_spectrum(&sphere, 8, false, &params).unwrap();
    let padded = laplace_beltrami_spectrum(&padded, 8, false, &params).unwrap();
    for (a, b) in plain.eigenvalues.iter().zip(&padded.eigenvalues) {
        assert!((a - b).abs() <= 1e-9 * (1.0 + a.abs()), "{a} vs {b}");
    }
}
