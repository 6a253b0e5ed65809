//! ICP recovers known rigid motions from any rotation, is invariant to rigid motions of its
//! input, gives d(X, X) = 0, and with trimming resists outliers.

use icp::{IcpParams, IcpTarget, IcpVariant, align, extrinsic_distances};
use mesh::{RigidMotion, SplitMix64};

fn random_motion(rng: &mut SplitMix64) -> RigidMotion {
    let mut m =
        RigidMotion::from_quaternion([rng.normal(), rng.normal(), rng.normal(), rng.normal()]);
    m.translation = [rng.normal() * 3.0, rng.normal() * 3.0, rng.normal() * 3.0];
    m
}

/// Vertices and normals of a generated articulated shape (asymmetric enough for ICP).
fn shape(index: usize) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let params = datasets::SyntheticParams {
        n_poses: 2,
        grid_step: 0.06,
        ..datasets::SyntheticParams::default()
    };
    let shapes = datasets::generate(&params);
    let mesh = &shapes[index].mesh;
    (mesh.positions().to_vec(), mesh.vertex_normals())
}

fn max_entry_difference(a: &RigidMotion, b: &RigidMotion) -> f64 {
    let mut worst = 0.0f64;
    for i in 0..3 {
        for j in 0..3 {
            worst = worst.max((a.rotation[i][j] - b.rotation[i][j]).abs());
        }
        worst = worst.max((a.translation[i] - b.translation[i]).abs());
    }
    worst
}

#[test]
fn recovers_a_known_motion_from_any_rotation() {
    let (points, normals) = shape(0);
    let target = IcpTarget::new(points.clone(), Some(normals));
    let mut rng = SplitMix64::new(4);
    for variant in [IcpVariant::PointToPoint, IcpVariant::PointToPlane] {
        for trial in 0..5 {
            let truth = random_motion(&mut rng);
            // The source is the target moved away by `truth`: ICP must find its inverse.
            let source: Vec<[f64; 3]> = points.iter().map(|&p| truth.apply(p)).collect();
            let params = IcpParams {
                variant,
                max_iterations: 200,
                tolerance: 0.0,
                ..IcpParams::default()
            };
            let found = align(&source, &target, &params).unwrap();
            let error = max_entry_difference(&found.motion, &truth.inverse());
            assert!(
                error < 1e-8,
                "{variant:?} trial {trial}: motion off by {error}"
            );
            assert!(
                found.mean_squared_error < 1e-16,
                "{variant:?}: {}",
                found.mean_squared_error
            );
            assert_eq!(found.n_starts, 4);
        }
    }
}

#[test]
fn distances_are_invariant_under_rigid_motions() {
    let (x, _) = shape(0);
    let (y, _) = shape(1);
    let params = IcpParams::default();
    let distance = |source: &[[f64; 3]], target_points: &[[f64; 3]]| {
        let target = IcpTarget::new(target_points.to_vec(), None);
        let a = align(source, &target, &params).unwrap();
        extrinsic_distances(source, &a.motion, &target, 0.1)
    };
    let d = distance(&x, &y);
    assert!(d.rms > 0.0 && d.hausdorff >= d.rms && d.trimmed_rms <= d.rms);
    let mut rng = SplitMix64::new(8);
    for _ in 0..3 {
        let m = random_motion(&mut rng);
        let moved: Vec<[f64; 3]> = x.iter().map(|&p| m.apply(p)).collect();
        let e = distance(&moved, &y);
        assert!(
            (e.rms - d.rms).abs() < 1e-6 * d.rms,
            "{} vs {}",
            e.rms,
            d.rms
        );
        assert!((e.hausdorff - d.hausdorff).abs() < 1e-6 * d.hausdorff);
    }
    let zero = distance(&x, &x);
    assert!(zero.rms < 1e-9 && zero.hausdorff < 1e-9);
}

#[test]
fn trimming_resists_outliers() {
    let (points, _) = shape(2);
    let target = IcpTarget::new(points.clone(), None);
    let mut rng = SplitMix64::new(2);
    let truth = RigidMotion::from_quaternion([1.0, 0.1, -0.05, 0.08]);
    let mut source: Vec<[f64; 3]> = points.iter().map(|&p| truth.apply(p)).collect();
    for _ in 0..points.len() / 20 {
        source.push([
            rng.normal() * 5.0 + 5.0,
            rng.normal() * 5.0,
            rng.normal() * 5.0,
        ]);
    }
    let robust = IcpParams {
        trim: 0.1,
        principal_axes: false,
        max_iterations: 200,
        ..IcpParams::default()
    };
    let plain = IcpParams {
        trim: 0.0,
        ..robust.clone()
    };
    let robust_error = max_entry_difference(
        &align(&source, &target, &robust).unwrap().motion,
        &truth.inverse(),
    );
    let plain_error = max_entry_difference(
        &align(&source, &target, &plain).unwrap().motion,
        &truth.inverse(),
    );
    assert!(robust_error < 1e-6, "trimmed ICP is off by {robust_error}");
    assert!(
        plain_error > 10.0 * robust_error,
        "outliers pull plain ICP ({plain_error})"
    );
}

#[test]
fn bad_parameters_are_errors() {
    let target = IcpTarget::new(vec![[0.0; 3], [1.0, 0.0, 0.0]], None);
    let source = [[0.0; 3]];
    assert!(
        align(
            &source,
            &target,
            &IcpParams {
                trim: 1.0,
                ..IcpParams::default()
            }
        )
        .is_err()
    );
    assert!(
        align(
            &source,
            &target,
            &IcpParams {
                variant: IcpVariant::PointToPlane,
                ..IcpParams::default()
            }
        )
        .is_err()
    );
    assert!(align(&[], &target, &IcpParams::default()).is_err());
}
