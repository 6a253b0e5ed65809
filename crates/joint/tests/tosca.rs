//! The joint distance on TOSCA shapes (skipped with a message where the shared data is absent;
//! CI sets `TISIM_REQUIRE_DATA`, which makes the absence a failure). The sweep test prints the
//! ends of each frontier.

#![allow(clippy::print_stderr)]

mod common;

use joint::{JointParams, default_lambdas, fit, frontier};

#[test]
fn a_shape_fits_its_own_samples_at_zero_cost() {
    let Some(data) = testdata::data_dir("joint TOSCA tests") else {
        return;
    };
    let shape = common::tosca(&data, "cat0");
    let x = shape.probe.positions().to_vec();
    let fitted = fit(&shape.probe, &shape.model, &x, 1.0, &JointParams::default()).unwrap();
    // The probe's samples are the first of the model's (farthest-point order), so Z = X lies
    // on the model's vertices and keeps its own graph distances.
    assert_eq!(fitted.terms.intrinsic, 0.0);
    assert!(fitted.terms.extrinsic < 1e-20, "{:?}", fitted.terms);
}

/// Along the default sweep (13 values of λ from 10⁻² to 10², from the identity start) the
/// frontier runs from a nearly rigid probe to one lying on the model, d_int never falling and
/// d_ext never rising by more than the solver's slack.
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
        let f = frontier(
            &probe.probe,
            &model.model,
            &[x],
            &default_lambdas(),
            &JointParams::default(),
        )
        .unwrap();
        let points = f.normalized();
        let (first, last) = (points[0], points[points.len() - 1]);
        report.push(format!("{probe_name}: {first:?} -> {last:?}"));
        assert!(
            first.0 < 0.1 * last.0,
            "{probe_name}: at λ = 0.01 the probe stays nearly rigid: {points:?}"
        );
        assert!(
            last.1 < 1e-3 * first.1,
            "{probe_name}: at λ = 100 it lies on the model: {points:?}"
        );
        // Slack: 2% of the term's range over the sweep (fits stop at a tolerance, and paths
        // and closest points change between λ values).
        let int_range = last.0 - first.0;
        let ext_range = first.1 - last.1;
        for w in points.windows(2) {
            assert!(
                w[1].0 >= w[0].0 - 0.02 * int_range,
                "{probe_name}: d_int fell along the sweep: {points:?}"
            );
            assert!(
                w[1].1 <= w[0].1 + 0.02 * ext_range,
                "{probe_name}: d_ext rose along the sweep: {points:?}"
            );
        }
    }
    eprintln!("{}", report.join("\n"));
}
