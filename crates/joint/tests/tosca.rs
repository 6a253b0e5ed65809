//! The joint distance on TOSCA shapes (skipped with a message where the shared data is absent;
//! CI sets `TISIM_REQUIRE_DATA`, which makes the absence a failure). The sweep test prints the
//! ends of each frontier.

#![allow(clippy::print_stderr)]

mod common;

use joint::{ClosestPoint, ExtrinsicTerm, JointParams, default_lambdas, fit, frontier};

/// The probe's samples are the first of the model's (farthest-point order), so X itself lies
/// on the model at zero cost. Started from X moved rigidly off it (a few degrees and a few
/// percent of the diameter: no stretch, only misfit), the fit brings it back: d_ext falls by
/// orders of magnitude while d_int stays near zero. (Started at X itself, a solver that did
/// nothing would pass, since `fit` returns the best iterate it saw.)
#[test]
fn a_shape_moved_off_its_own_samples_fits_back() {
    let Some(data) = testdata::data_dir("joint TOSCA tests") else {
        return;
    };
    let shape = common::tosca(&data, "cat0");
    let x = shape.probe.positions();
    let (lo, hi) = bounds(x);
    let diagonal = mesh::vec3::distance(lo, hi);
    let centre = mesh::vec3::scale(mesh::vec3::add(lo, hi), 0.5);
    let (s, c) = 0.05f64.sin_cos();
    let moved: Vec<[f64; 3]> = x
        .iter()
        .map(|&p| {
            let q = mesh::vec3::sub(p, centre);
            let r = [c * q[0] - s * q[1], s * q[0] + c * q[1], q[2]];
            mesh::vec3::add(mesh::vec3::add(r, centre), [0.02 * diagonal, 0.0, 0.0])
        })
        .collect();
    let params = JointParams::default();
    let start = joint::terms(&shape.probe, &shape.model, &moved, &params).unwrap();
    let fitted = fit(&shape.probe, &shape.model, &moved, 1.0, &params).unwrap();
    eprintln!("cat0 moved: {start:?} -> {:?}", fitted.terms);
    assert!(
        start.intrinsic < 1e-20 && start.extrinsic > 0.0,
        "{start:?}"
    );
    assert!(
        fitted.terms.extrinsic < 1e-2 * start.extrinsic,
        "{:?} from {start:?}",
        fitted.terms
    );
    assert!(
        fitted.terms.intrinsic < 1e-2 * start.extrinsic,
        "{:?} from {start:?}",
        fitted.terms
    );
}

fn bounds(points: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// Along the default sweep (13 values of λ from 10⁻² to 10², from the identity start) the
/// frontier runs from a nearly rigid probe to one lying on the model, d_int never falling and
/// d_ext never rising by more than the solver's slack, by either extrinsic term. The
/// two-sided term has a floor the one-sided has not: the model's points lie on the curved
/// surface between the coarse probe's vertices, off its flat triangles, so at λ = 100 it
/// falls to 1–1.5% of its start on these three probes (bound: 3%) where the one-sided falls
/// below 0.01% (bound: 0.1%). Closest points facing either way (`ClosestPoint::Surface`): with
/// the default facing rule victoria0's one-sided term stops at 1.6% of its start, since from
/// Z = X part of the probe can only reach the model folded over, which that rule charges for.
/// `--nocapture` prints both ends of each frontier.
#[test]
fn the_sweep_runs_from_rigid_to_on_the_model_monotonically() {
    let Some(data) = testdata::data_dir("joint TOSCA tests") else {
        return;
    };
    let model = common::tosca(&data, "michael0");
    let mut report = Vec::new();
    for probe_name in ["michael1", "victoria0", "gorilla1"] {
        let probe = common::tosca(&data, probe_name);
        let x = probe.probe.positions().to_vec();
        for (extrinsic, fall) in [
            (ExtrinsicTerm::OneSided, 1e-3),
            (ExtrinsicTerm::TwoSided, 3e-2),
        ] {
            let params = JointParams {
                extrinsic,
                closest: ClosestPoint::Surface,
                ..JointParams::default()
            };
            let f = frontier(
                &probe.probe,
                &model.model,
                std::slice::from_ref(&x),
                &default_lambdas(),
                &params,
            )
            .unwrap();
            let points = f.normalized();
            let (first, last) = (points[0], points[points.len() - 1]);
            report.push(format!("{probe_name} {extrinsic:?}: {first:?} -> {last:?}"));
            assert!(
                first.0 < 0.1 * last.0,
                "{probe_name} {extrinsic:?}: at λ = 0.01 the probe stays nearly rigid: {points:?}"
            );
            assert!(
                last.1 < fall * first.1,
                "{probe_name} {extrinsic:?}: at λ = 100 it lies on the model: {points:?}"
            );
            // Slack: 2% of the term's range over the sweep (fits stop at a tolerance, and
            // paths and closest points change between λ values).
            let int_range = last.0 - first.0;
            let ext_range = first.1 - last.1;
            for w in points.windows(2) {
                assert!(
                    w[1].0 >= w[0].0 - 0.02 * int_range,
                    "{probe_name} {extrinsic:?}: d_int fell along the sweep: {points:?}"
                );
                assert!(
                    w[1].1 <= w[0].1 + 0.02 * ext_range,
                    "{probe_name} {extrinsic:?}: d_ext rose along the sweep: {points:?}"
                );
            }
        }
    }
    eprintln!("{}", report.join("\n"));
}
