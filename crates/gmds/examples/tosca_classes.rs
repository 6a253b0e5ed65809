//! Within- and between-class GMDS distances on two poses of every TOSCA class, for the default
//! parameters and a few variants (the same 18 shapes as `tests/tosca.rs`).
//!
//! `cargo run --release -p gmds --example tosca_classes` (needs `$TISIM_DATA_DIR`, else
//! `../shared/data`).
#![allow(clippy::print_stdout, missing_docs)]

#[path = "../tests/common/mod.rs"]
mod common;

use gmds::GmdsParams;
use rayon::prelude::*;

const POSES: [(&str, &str); 9] = [
    ("cat0", "cat1"),
    ("centaur0", "centaur1"),
    ("david0", "david1"),
    ("dog0", "dog1"),
    ("gorilla1", "gorilla5"),
    ("horse0", "horse5"),
    ("michael0", "michael1"),
    ("victoria0", "victoria1"),
    ("wolf0", "wolf1"),
];

fn main() {
    let Some(data) = testdata::data_dir("tosca_classes") else {
        return;
    };
    let names: Vec<&str> = POSES.iter().flat_map(|&(a, b)| [a, b]).collect();
    let shapes: Vec<common::Prepared> = names
        .par_iter()
        .map(|n| common::prepare(&data.join("tosca").join(format!("{n}.off")), 1000, 0))
        .collect();
    let d = GmdsParams::default();
    let variants = [
        ("default", d),
        (
            "first start search",
            GmdsParams {
                n_model_extremities: 12,
                placement: gmds::Placement::Extremities,
                histogram_weight: 0.0,
                ..d
            },
        ),
        (
            "no cross term",
            GmdsParams {
                cross_term: false,
                ..d
            },
        ),
        (
            "uniform weights",
            GmdsParams {
                weighting: gmds::Weighting::Uniform,
                ..d
            },
        ),
    ];
    let n = shapes.len();
    for (label, params) in variants {
        let m = common::distance_matrix(&shapes, &params);
        println!("{label}:");
        let mut separated = 0;
        for k in 0..POSES.len() {
            let within = m[2 * k][2 * k + 1];
            let (nearest, between) = (0..n)
                .filter(|&j| j / 2 != k)
                .map(|j| (j, m[2 * k][j].min(m[2 * k + 1][j])))
                .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            separated += usize::from(within < between);
            println!(
                "  {:>9}: within {within:7.3}, nearest other class {between:7.3} ({}), ratio {:.2}",
                POSES[k].0,
                names[nearest],
                within / between
            );
        }
        println!("  {separated} of {} classes separated", POSES.len());
    }
}
