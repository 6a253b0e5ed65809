//! GMDS on TOSCA at the paper's sampling (100 probe points into 1000): correspondence against
//! the known vertex correspondence of each class's poses, classes, and welds. Skipped, saying
//! why, where the shared data is absent (CI has it and sets `TISIM_REQUIRE_DATA`).

#![allow(clippy::print_stderr)]

mod common;

use std::sync::OnceLock;

use gmds::{GmdsParams, embed, intrinsic_distance};
use rayon::prelude::*;

/// The paper's sampling: 100 probe points into 1000 model samples. (At half of it, 50 into
/// 500, the checks below no longer hold: the mean correspondence error is 3.93% and gorilla's
/// 10.6%, and david comes nearer victoria0 than its own other pose; measured by this file at
/// those values.)
const N_SAMPLES: usize = 1000;
const N_PROBE: usize = 100;

/// The defaults, whose `n_probe` is the paper's.
fn params() -> GmdsParams {
    let params = GmdsParams::default();
    assert_eq!(params.n_probe, N_PROBE);
    params
}

/// Two poses of every TOSCA class.
const PAIRS: [(&str, &str, &str); 9] = [
    ("cat", "cat0", "cat1"),
    ("centaur", "centaur0", "centaur1"),
    ("david", "david0", "david1"),
    ("dog", "dog0", "dog1"),
    ("gorilla", "gorilla1", "gorilla5"),
    ("horse", "horse0", "horse5"),
    ("michael", "michael0", "michael1"),
    ("victoria", "victoria0", "victoria1"),
    ("wolf", "wolf0", "wolf1"),
];

/// The 18 shapes, prepared once for every test of this file (in `PAIRS` order, two per class).
fn shapes(test: &str) -> Option<&'static [common::Prepared]> {
    static SHAPES: OnceLock<Vec<common::Prepared>> = OnceLock::new();
    let data = testdata::data_dir(test)?;
    Some(SHAPES.get_or_init(|| {
        let started = std::time::Instant::now();
        let shapes = PAIRS
            .iter()
            .flat_map(|&(_, a, b)| [a, b])
            .collect::<Vec<_>>()
            .par_iter()
            .map(|name| {
                common::prepare(
                    &data.join("tosca").join(format!("{name}.off")),
                    N_SAMPLES,
                    0,
                )
            })
            .collect();
        eprintln!(
            "18 shapes prepared in {:.0} s",
            started.elapsed().as_secs_f64()
        );
        shapes
    }))
}

#[test]
fn embeddings_find_the_true_correspondence_up_to_left_right_symmetry() {
    let Some(shapes) = shapes("embeddings_find_the_true_correspondence") else {
        return;
    };
    let params = params();
    let errors: Vec<(&str, f64)> = PAIRS
        .par_iter()
        .enumerate()
        .map(|(k, &(class, _, _))| {
            let (x, y) = (&shapes[2 * k], &shapes[2 * k + 1]);
            let e = embed(x.model.distances(), &y.model, &params).unwrap();
            let probe = common::probe_file_vertices(x, params.n_probe);
            let (mirror, mismatch) = common::mirror_file_vertices(x, &probe);
            assert!(mismatch < 0.01, "{class}: no mirror plane ({mismatch})");
            let error = common::mean_error(y, &e, &probe).min(common::mean_error(y, &e, &mirror));
            (class, 100.0 * error)
        })
        .collect();
    let mean = errors.iter().map(|e| e.1).sum::<f64>() / errors.len() as f64;
    eprintln!("mean error {mean:.2}% of the diameter: {errors:?}");
    let worst = errors
        .iter()
        .copied()
        .fold(("", 0.0), |a, b| if b.1 > a.1 { b } else { a });
    // Issue 11's targets: a mean of at most 3% of the diameter and no class above 6% (measured
    // on these pairs: 1.82% and cat's 2.88%; 2.13% and 3.26% with Sammon weights). The
    // benchmark scores three pairs a class.
    assert!(
        mean <= MEAN_BOUND && worst.1 <= CLASS_BOUND,
        "mean error {mean:.2}% of the diameter, worst {} at {:.2}%: {errors:?}",
        worst.0,
        worst.1
    );
}

const MEAN_BOUND: f64 = 3.0;
const CLASS_BOUND: f64 = 6.0;

#[test]
fn within_class_distances_are_below_between_class_ones() {
    let Some(shapes) = shapes("within_class_distances_are_below_between_class_ones") else {
        return;
    };
    let params = params();
    let n = shapes.len();
    let started = std::time::Instant::now();
    let d = common::distance_matrix(shapes, &params);
    eprintln!(
        "{} symmetric distances in {:.0} s",
        n * (n - 1) / 2,
        started.elapsed().as_secs_f64()
    );
    let mut report = Vec::new();
    let mut ok = true;
    for (k, &(class, _, _)) in PAIRS.iter().enumerate() {
        let within = d[2 * k][2 * k + 1];
        let (nearest, between) = (0..n)
            .filter(|&j| j / 2 != k)
            .map(|j| (j, d[2 * k][j].min(d[2 * k + 1][j])))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        let bound = if CLOSE_TO_WOLVES.contains(&class) {
            CLOSE_TO_WOLVES_BOUND
        } else {
            1.0
        };
        ok &= within < bound * between;
        report.push(format!(
            "{class}: within {within:.3}, nearest other class {between:.3} ({})",
            shapes[nearest].name
        ));
    }
    eprintln!("{}", report.join("; "));
    assert!(ok, "{}", report.join("; "));
}

/// Classes whose two poses here are farther apart than one of them is from a wolf: TOSCA's
/// cat0/cat1 and dog0/dog1 stretch geodesics (tails, necks) by more than a dog or a cat differs
/// from TOSCA's wolf at 100 points into 1000. The criterion, not the search, decides it: their
/// true correspondence, refined, is itself farther (cat 3.74 and dog 2.81 against 3.05 and
/// 2.38 to a wolf), and the embeddings found are as far as it (within / nearest-other ratios
/// 1.22 and 1.18 with the defaults, 1.16 and 1.18 with Sammon weights; `cargo run --release
/// -p gmds --example tosca_classes`). They are held to that, so a regression still
/// fails; every other class must be nearer its own pose than any other shape.
const CLOSE_TO_WOLVES: [&str; 2] = ["cat", "dog"];
const CLOSE_TO_WOLVES_BOUND: f64 = 1.25;

#[test]
fn welds_make_a_shape_farther_from_its_own_class() {
    let Some(shapes) = shapes("welds_make_a_shape_farther_from_its_own_class") else {
        return;
    };
    let data = testdata::data_dir("welds_make_a_shape_farther_from_its_own_class").unwrap();
    // Poses where parts nearly touch (hands near thighs), each welded by the default search
    // (both of its welds found) and compared with another pose of its class before and after.
    // Two are shapes of `PAIRS`; no gorilla there has both welds, so gorilla8 is prepared too.
    let cases = [
        ("victoria0", "victoria1"),
        ("michael1", "michael0"),
        ("gorilla8", "gorilla5"),
    ];
    let params = params();
    let find = |name: &str| {
        shapes
            .iter()
            .find(|s| s.name == name)
            .expect("a shape of PAIRS")
    };
    let growth: Vec<(String, f64, f64)> = cases
        .par_iter()
        .map(|&(name, other)| {
            let path = data.join("tosca").join(format!("{name}.off"));
            let (mesh, report) = mesh::read_mesh(&path, &mesh::RepairOptions::default()).unwrap();
            let (welded, weld_report) =
                datasets::weld(&mesh, &datasets::WeldParams::default()).unwrap();
            assert!(weld_report.is_complete(), "{name}: welds not found");
            let welded = common::prepare_mesh(name.into(), welded, report.vertex_map, N_SAMPLES, 0);
            let built;
            let original = match shapes.iter().find(|s| s.name == name) {
                Some(shape) => shape,
                None => {
                    built = common::prepare(&path, N_SAMPLES, 0);
                    &built
                }
            };
            let other = find(other);
            let before = intrinsic_distance(&original.model, &other.model, &params)
                .unwrap()
                .distance;
            let after = intrinsic_distance(&welded.model, &other.model, &params)
                .unwrap()
                .distance;
            (name.to_string(), before, after)
        })
        .collect();
    eprintln!("distance to the class before and after welding: {growth:?}");
    let bad: Vec<_> = growth
        .iter()
        .filter(|(_, before, after)| *after <= WELD_GROWTH * before)
        .collect();
    assert!(
        bad.is_empty(),
        "distance to the class before and after welding: {growth:?}"
    );
}

/// The welded shape's distance to its class grows by at least this factor (measured by this
/// test: victoria0 1.68 to 8.95, michael1 1.66 to 8.49, gorilla8 1.89 to 10.60: 5.1 to 5.6 times).
const WELD_GROWTH: f64 = 2.0;
