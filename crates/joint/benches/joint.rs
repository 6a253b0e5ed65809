//! The joint distance on TOSCA at the paper's sampling (a probe of 100 points against a model
//! of 1000), from the identity start (Z = X): the time of one λ and of a warm-started 13-point
//! frontier on one core, the time per outer iteration and where it goes, and the frontier of
//! each pair. The pairs are the paper's first experiment (michael0 as the model; another pose
//! of him, a woman and a gorilla as probes) and same-class pairs of four other classes.
//!
//! `cargo bench -p joint` (needs the shared data: `$TISIM_DATA_DIR`, else `../shared/data`).
//! `JOINT_SOLVER=lbfgs` and `JOINT_SAFEGUARD=0` override the defaults (the comparisons behind
//! them); `JOINT_MISFIT=point` the paper's misfit of eq. 29; `JOINT_CLOSEST=inverse-distance` takes the paper's closest-point rule
//! and `JOINT_CLOSEST=surface` the closest point facing either way (the default is `facing`);
//! `JOINT_MAX_INNER`, `JOINT_MAX_OUTER` and `JOINT_TOLERANCE` set those parameters;
//! `JOINT_COARSE=25` fits a coarse level of that many points first at each λ;
//! `JOINT_EXTRINSIC=one-sided` the paper's eq. 19 (the default is two-sided), and
//! `JOINT_COVERAGE_POINTS=N` the two-sided term's model points;
//! `JOINT_BENCH_PAIRS=3` runs the first pairs only.
#![allow(clippy::print_stdout, missing_docs)]

#[path = "../tests/common/mod.rs"]
mod common;
#[path = "../../geodesic/benches/shared/digest.rs"]
mod digest;
#[path = "../../geodesic/benches/shared/reference_field.rs"]
mod reference_field;

use std::time::Instant;

use joint::{
    ClosestPoint, JointParams, Scalarization, Solver, default_lambdas, fit, frontier,
    frontier_multiresolution,
};

const PAIRS: [(&str, &str); 7] = [
    ("michael1", "michael0"),
    ("victoria0", "michael0"),
    ("gorilla1", "michael0"),
    ("cat0", "cat1"),
    ("dog0", "dog1"),
    ("horse0", "horse5"),
    ("centaur0", "centaur1"),
];

fn main() {
    let Some(data) = testdata::data_dir("joint bench") else {
        return;
    };
    let mut params = JointParams::default();
    if std::env::var("JOINT_SOLVER").as_deref() == Ok("lbfgs") {
        params.solver = Solver::Lbfgs;
    }
    if std::env::var("JOINT_SAFEGUARD").as_deref() == Ok("0") {
        params.safeguard = false;
    }
    if std::env::var("JOINT_MISFIT").as_deref() == Ok("point") {
        params.misfit = joint::Misfit::Point;
    }
    if std::env::var("JOINT_EXTRINSIC").as_deref() == Ok("one-sided") {
        params.extrinsic = joint::ExtrinsicTerm::OneSided;
    }
    match std::env::var("JOINT_CLOSEST").as_deref() {
        Ok("inverse-distance") => params.closest = ClosestPoint::InverseDistance { k: 3 },
        Ok("surface") => params.closest = ClosestPoint::Surface,
        _ => {}
    }
    let number = |name: &str| std::env::var(name).ok().and_then(|v| v.parse::<f64>().ok());
    if let Some(v) = number("JOINT_MAX_INNER") {
        params.max_inner = v as usize;
    }
    if let Some(v) = number("JOINT_MAX_OUTER") {
        params.max_outer = v as usize;
    }
    if let Some(v) = number("JOINT_COVERAGE_POINTS") {
        params.coverage_points = Some(v as usize);
    }
    if let Some(v) = number("JOINT_TOLERANCE") {
        params.tolerance = v;
    }
    let coarse = number("JOINT_COARSE").map(|n| n as usize);
    println!("{params:?} coarse level: {coarse:?}");
    // The currency of the times, before and after the pairs (the fits run on this thread).
    let reference_before = reference_field::reference_field_ms(&data);
    println!(
        "reference: one fast-marching field on david0, this thread: {reference_before:.1} ms (median of {} sources)\n",
        reference_field::REFERENCE_SOURCES
    );
    let lambdas = default_lambdas();
    println!(
        "| probe → model | ms one λ (λ=1) | ms frontier | outer iterations | ms per outer iteration | paths | closest points | inner solver | evaluations per outer | λ-norm | area | equal | utopia |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut one = Vec::new();
    let mut whole = Vec::new();
    let mut frontiers = Vec::new();
    let (mut rises, mut outer) = (0, 0);
    let n_pairs = std::env::var("JOINT_BENCH_PAIRS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(PAIRS.len());
    for &(probe_name, model_name) in PAIRS.iter().take(n_pairs) {
        let probe = common::tosca(&data, probe_name);
        let model = common::tosca(&data, model_name);
        let x = probe.probe.positions().to_vec();
        let started = Instant::now();
        let single = fit(&probe.probe, &model.model, &x, 1.0, &params).expect("fits");
        let single_ms = started.elapsed().as_secs_f64() * 1e3;
        let levels = coarse.map(|n| probe.levels(n));
        let started = Instant::now();
        let f = match &levels {
            Some(levels) => frontier_multiresolution(
                &probe.probe,
                levels,
                &model.model,
                &[x],
                &lambdas,
                &params,
            ),
            None => frontier(&probe.probe, &model.model, &[x], &lambdas, &params),
        }
        .expect("fits");
        let frontier_ms = started.elapsed().as_secs_f64() * 1e3;
        let per_outer = frontier_ms / f.outer_iterations as f64;
        let share = |d: std::time::Duration| 100.0 * d.as_secs_f64() * 1e3 / frontier_ms;
        println!(
            "| {probe_name} → {model_name} | {single_ms:.1} | {frontier_ms:.1} | {} | {per_outer:.2} | {:.0}% | {:.0}% | {:.0}% | {:.1} | {:.3e} | {:.3e} | {:.3e} | {:.3e} |",
            f.outer_iterations,
            share(f.profile.shortest_paths),
            share(f.profile.closest_points),
            share(f.profile.inner),
            f.profile.evaluations as f64 / f.outer_iterations as f64,
            Scalarization::LambdaNorm(1.0).value(&f),
            Scalarization::Area.value(&f),
            Scalarization::Equal.value(&f),
            Scalarization::Utopia.value(&f),
        );
        assert!(single.terms.intrinsic.is_finite());
        one.push(single_ms);
        whole.push(frontier_ms);
        rises += f.profile.rises;
        outer += f.outer_iterations;
        frontiers.push((format!("{probe_name} → {model_name}"), f));
    }
    one.sort_by(f64::total_cmp);
    whole.sort_by(f64::total_cmp);
    let reference_after = reference_field::reference_field_ms(&data);
    let field = 0.5 * (reference_before + reference_after);
    let (one, whole) = (one[one.len() / 2], whole[whole.len() / 2]);
    println!(
        "\nmedian: one λ {one:.1} ms, 13-point frontier {whole:.1} ms (targets 50 ms and 500 ms)"
    );
    println!(
        "reference after the pairs: {reference_after:.1} ms; in fields of {field:.1} ms: one λ {:.2}, a 13-point frontier {:.1} (issue 45's target for a frontier from one start: 5)",
        one / field,
        whole / field
    );
    println!(
        "outer iterations whose full step raised the true cost (the safeguard halves those): {rises} of {outer} ({:.0}%), safeguard {}",
        100.0 * rises as f64 / outer.max(1) as f64,
        if params.safeguard { "on" } else { "off" }
    );
    // Every bit of every frontier, so that a change meant to keep the outputs shows it did.
    let mut digest = digest::Digest::new();
    frontiers
        .iter()
        .flat_map(|(_, f)| f.points.iter())
        .flat_map(|p| [p.terms.intrinsic, p.terms.extrinsic])
        .for_each(|x| digest.add(x.to_bits()));
    println!(
        "digest of the frontiers' bits (an FNV-style hash of d_int, d_ext by pair and λ): {}",
        digest.hex()
    );
    println!("\nfrontiers (d_int, d_ext) / diameter², by λ:");
    print!("| pair |");
    for l in &lambdas {
        print!(" {l:.3} |");
    }
    println!();
    for (name, f) in &frontiers {
        print!("| {name} |");
        for (i, e) in f.normalized() {
            print!(" {i:.2e}, {e:.2e} |");
        }
        println!();
    }
}
