//! Within- and between-class GMDS distances on two poses of every TOSCA class, for the default
//! parameters and a few variants (the same 18 shapes as `tests/tosca.rs`). Each class also
//! shows the distance of its true correspondence, refined by GMDS from it (both directions,
//! without the cross term, so at most the distance with it): where that is above the nearest
//! other class, no search separates the class under this criterion without a wrong map.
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
                n_searched: 0,
                ..d
            },
        ),
        ("second start search", GmdsParams { n_searched: 0, ..d }),
        (
            "no cross term",
            GmdsParams {
                cross_term: false,
                ..d
            },
        ),
        (
            "Sammon weights",
            GmdsParams {
                weighting: gmds::Weighting::Sammon,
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
        let true_maps: Vec<f64> = (0..POSES.len())
            .into_par_iter()
            .map(|k| true_map_distance(&shapes[2 * k], &shapes[2 * k + 1], &params))
            .collect();
        for k in 0..POSES.len() {
            let within = m[2 * k][2 * k + 1];
            let (nearest, between) = (0..n)
                .filter(|&j| j / 2 != k)
                .map(|j| (j, m[2 * k][j].min(m[2 * k + 1][j])))
                .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            separated += usize::from(within < between);
            println!(
                "  {:>9}: within {within:7.3} (true map {:7.3}), nearest other class {between:7.3} ({}), ratio {:.2}",
                POSES[k].0,
                true_maps[k],
                names[nearest],
                within / between
            );
        }
        println!("  {separated} of {} classes separated", POSES.len());
    }
}

/// `½ max{dis φ, dis ψ}` of the true correspondence between two poses of a class, each
/// direction refined by GMDS from it.
fn true_map_distance(x: &common::Prepared, y: &common::Prepared, params: &GmdsParams) -> f64 {
    let refined = |from: &common::Prepared, to: &common::Prepared| {
        let truth = common::truth_points(to, &common::probe_file_vertices(from, params.n_probe));
        gmds::embed_from(from.model.distances(), &to.model, params, &truth)
            .expect("an embedding")
            .distortion
    };
    0.5 * refined(x, y).max(refined(y, x))
}
