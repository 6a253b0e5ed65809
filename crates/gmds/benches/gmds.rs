//! GMDS on TOSCA: the correspondence error of the embeddings (against the known vertex
//! correspondence of poses of one class, the better of it and its mirror image) and the time
//! per direction and per symmetric pair, at the paper's sampling (100 probe points into 1000).
//! Each direction's embedding is scored, and the two maps a symmetric pair keeps; the Sumner
//! lion and cat poses are a held-out set, reported apart.
//!
//! `cargo bench -p gmds` (needs the shared data: `$TISIM_DATA_DIR`, else `../shared/data`).
//! `GMDS_BENCH_CLASSES=cat,dog` limits the classes; `GMDS_BENCH_PAIRS=3` sets the pairs per
//! class. `GMDS_BENCH_DIAG=1` also refines each embedding from the true correspondence and
//! prints both stresses (whether the search or the criterion misses the true map) and the
//! refined map's error (how far the stress minimum drifts from it), and sums per set what the
//! pairs lost against it, split into the search's misses and the criterion's.
//! `GMDS_BENCH_STARTS=1` prints every refined start's stress and error (with `GMDS_STARTS=32`,
//! every start placed in full). `GMDS_WEIGHTING=uniform`, `GMDS_EXTREMITIES`,
//! `GMDS_MODEL_EXTREMITIES`, `GMDS_ASSIGNMENTS`, `GMDS_SEARCHED`, `GMDS_PREFIX`,
//! `GMDS_STARTS`, `GMDS_COARSE`, `GMDS_JUMPS` and `GMDS_CROSS_TERM` (0 or 1),
//! `GMDS_PLACEMENT`, `GMDS_HISTOGRAM`,
//! `GMDS_ANCHORS` and `GMDS_TOLERANCE` override the defaults (the comparisons behind them);
//! `GMDS_BENCH_DISTANCES=sample-mesh` gives the models the distances on their sample mesh (the
//! paper's D_X̂) in place of the full surface's; `GMDS_BENCH_INTERPOLATION_ONLY=1` runs the
//! interpolation table alone; `GMDS_BENCH_EXACT=1`
//! (with the diagnosis) also prints both embeddings' stress with fast marching on the full
//! surface in place of the interpolated distances.
//!
//! Times are also given in fields of a reference measured in the same run, before and after the
//! pairs (one fast-marching field on david0, one thread): a busy or slower machine moves both,
//! so a target is met or missed in that currency, not by the machine's mood.
#![allow(clippy::print_stdout, missing_docs)]

#[path = "../tests/common/mod.rs"]
mod common;
#[path = "../../geodesic/benches/shared/digest.rs"]
mod digest;
#[path = "../../geodesic/benches/shared/reference_field.rs"]
mod reference_field;

use std::time::Instant;

use digest::Digest;
use gmds::{GmdsParams, embed, intrinsic_distance};
use reference_field::{REFERENCE_SOURCES, reference_field_ms};

/// TOSCA's classes (issue 11's targets): each every pose of the class, consecutive poses
/// paired. The first three pairs (`GMDS_BENCH_PAIRS=3`, the default) are the figures quoted;
/// `GMDS_BENCH_PAIRS=20` takes every pose.
const CLASSES: [(&str, &[&str]); 9] = [
    (
        "cat",
        &[
            "cat0", "cat1", "cat2", "cat3", "cat4", "cat5", "cat6", "cat7", "cat8", "cat9", "cat10",
        ],
    ),
    (
        "centaur",
        &[
            "centaur0", "centaur1", "centaur2", "centaur3", "centaur4", "centaur5",
        ],
    ),
    (
        "david",
        &[
            "david0", "david1", "david10", "david11", "david12", "david13", "david6",
        ],
    ),
    (
        "dog",
        &[
            "dog0", "dog1", "dog2", "dog3", "dog5", "dog6", "dog7", "dog8", "dog10",
        ],
    ),
    (
        "gorilla",
        &["gorilla1", "gorilla5", "gorilla8", "gorilla14"],
    ),
    (
        "horse",
        &[
            "horse0", "horse5", "horse6", "horse7", "horse10", "horse14", "horse15", "horse17",
        ],
    ),
    (
        "michael",
        &[
            "michael0",
            "michael1",
            "michael2",
            "michael3",
            "michael4",
            "michael5",
            "michael6",
            "michael7",
            "michael8",
            "michael9",
            "michael10",
            "michael11",
            "michael12",
            "michael13",
            "michael14",
            "michael15",
            "michael16",
            "michael17",
            "michael18",
            "michael19",
        ],
    ),
    (
        "victoria",
        &[
            "victoria0",
            "victoria1",
            "victoria2",
            "victoria4",
            "victoria7",
            "victoria10",
            "victoria12",
            "victoria17",
            "victoria21",
            "victoria23",
            "victoria24",
            "victoria25",
        ],
    ),
    ("wolf", &["wolf0", "wolf1", "wolf2"]),
];

/// Held out: Sumner and Popović's lion and cat poses, another data set with known
/// correspondence (each class one mesh, deformed), on which no default was chosen. Reported
/// apart from TOSCA's mean.
const HELD_OUT: [(&str, &[&str]); 2] = [
    (
        "sumner-lion",
        &[
            "sumner/lion-poses/lion-reference.obj",
            "sumner/lion-poses/lion-01.obj",
            "sumner/lion-poses/lion-02.obj",
            "sumner/lion-poses/lion-03.obj",
            "sumner/lion-poses/lion-04.obj",
            "sumner/lion-poses/lion-05.obj",
            "sumner/lion-poses/lion-06.obj",
            "sumner/lion-poses/lion-07.obj",
            "sumner/lion-poses/lion-08.obj",
            "sumner/lion-poses/lion-09.obj",
        ],
    ),
    (
        "sumner-cat",
        &[
            "sumner/cat-poses/cat-reference.obj",
            "sumner/cat-poses/cat-01.obj",
            "sumner/cat-poses/cat-02.obj",
            "sumner/cat-poses/cat-03.obj",
            "sumner/cat-poses/cat-04.obj",
            "sumner/cat-poses/cat-05.obj",
            "sumner/cat-poses/cat-06.obj",
            "sumner/cat-poses/cat-07.obj",
            "sumner/cat-poses/cat-08.obj",
            "sumner/cat-poses/cat-09.obj",
        ],
    ),
];

fn main() {
    let Some(data) = testdata::data_dir("gmds bench") else {
        return;
    };
    if std::env::var_os("GMDS_BENCH_INTERPOLATION_ONLY").is_some() {
        interpolation_errors(&data);
        return;
    }
    let only: Option<Vec<String>> = std::env::var("GMDS_BENCH_CLASSES")
        .ok()
        .map(|s| s.split(',').map(str::to_string).collect());
    let n_pairs: usize = std::env::var("GMDS_BENCH_PAIRS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let mut params = GmdsParams::default();
    if let Some(w) = std::env::var("GMDS_WEIGHTING")
        .ok()
        .and_then(|w| gmds::Weighting::from_name(&w))
    {
        params.weighting = w;
    }
    fn env<T: std::str::FromStr>(name: &str) -> Option<T> {
        std::env::var(name).ok().and_then(|v| v.parse().ok())
    }
    params.n_extremities = env("GMDS_EXTREMITIES").unwrap_or(params.n_extremities);
    params.n_model_extremities =
        env("GMDS_MODEL_EXTREMITIES").unwrap_or(params.n_model_extremities);
    params.n_assignments = env("GMDS_ASSIGNMENTS").unwrap_or(params.n_assignments);
    params.n_searched = env("GMDS_SEARCHED").unwrap_or(params.n_searched);
    params.n_prefix = env("GMDS_PREFIX").unwrap_or(params.n_prefix);
    params.n_starts = env("GMDS_STARTS").unwrap_or(params.n_starts);
    params.n_coarse = env("GMDS_COARSE").unwrap_or(params.n_coarse);
    params.jumps = env::<u8>("GMDS_JUMPS").map_or(params.jumps, |j| j != 0);
    params.cross_term = env::<u8>("GMDS_CROSS_TERM").map_or(params.cross_term, |c| c != 0);
    params.n_anchors = env("GMDS_ANCHORS").unwrap_or(params.n_anchors);
    params.histogram_weight = env("GMDS_HISTOGRAM").unwrap_or(params.histogram_weight);
    if let Some(p) = std::env::var("GMDS_PLACEMENT")
        .ok()
        .and_then(|p| gmds::Placement::from_name(&p))
    {
        params.placement = p;
    }
    params.tolerance = env("GMDS_TOLERANCE").unwrap_or(params.tolerance);
    let single = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    // The currency of the times: a fast-marching field on david0, measured in this run before
    // and after the pairs, so that a busy or slower machine moves both alike.
    let reference_before = single.install(|| reference_field_ms(&data));
    println!(
        "reference: one fast-marching field on david0, one thread: {reference_before:.1} ms (median of {REFERENCE_SOURCES} sources)\n"
    );
    println!(
        "| class | pairs | mean error (% of diameter) | worst pair | the pairs' maps | mirror mismatch | ms per direction | ms per pair |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut timings: Vec<(&str, f64, f64)> = Vec::new();
    let mut digest = Digest::new();
    for (set, classes) in [
        ("all TOSCA", CLASSES.as_slice()),
        ("held out (Sumner)", HELD_OUT.as_slice()),
    ] {
        let mut all = Vec::new();
        let mut all_pairs = Vec::new();
        let mut misses = Vec::new();
        let mut start_errors: Vec<[f64; 2]> = Vec::new();
        let mut direction_ms = Vec::new();
        let mut pair_ms = Vec::new();
        for &(class, names) in classes {
            if only.as_ref().is_some_and(|o| !o.iter().any(|c| c == class)) {
                continue;
            }
            let shapes: Vec<common::Prepared> = names
                .iter()
                .take(n_pairs + 1)
                .map(|n| {
                    let path = if n.contains('/') {
                        data.join(n)
                    } else {
                        data.join("tosca").join(format!("{n}.off"))
                    };
                    common::prepare(&path, 1000, 0)
                })
                .collect();
            let mut errors = Vec::new();
            let mut pair_errors = Vec::new();
            let mut mismatch = 0.0;
            let mut class_direction = Vec::new();
            let mut class_pair = Vec::new();
            for k in 0..shapes.len() - 1 {
                let (x, y) = (&shapes[k], &shapes[k + 1]);
                let probe = common::probe_file_vertices(x, params.n_probe);
                let (mirror, m) = common::mirror_file_vertices(&shapes[0], &probe);
                mismatch = m;
                let t = Instant::now();
                let e = single.install(|| embed(x.model.distances(), &y.model, &params).unwrap());
                class_direction.push(t.elapsed().as_secs_f64() * 1e3);
                let t = Instant::now();
                let pair =
                    single.install(|| intrinsic_distance(&x.model, &y.model, &params).unwrap());
                class_pair.push(t.elapsed().as_secs_f64() * 1e3);
                // Every bit of both results (Debug prints each number so that it reads back
                // exactly), so that a change meant to keep the outputs shows it did.
                format!("{e:?}{pair:?}")
                    .bytes()
                    .for_each(|b| digest.add(u64::from(b)));
                // The pair's maps (the record the runner keeps and the joint distance starts
                // from): φ of x's probe into y, ψ of y's probe into x, each scored the same way.
                let probe_y = common::probe_file_vertices(y, params.n_probe);
                let (mirror_y, _) = common::mirror_file_vertices(&shapes[0], &probe_y);
                let phi = common::symmetric_error(y, &pair.forward, &probe, &mirror);
                let psi = common::symmetric_error(x, &pair.backward, &probe_y, &mirror_y);
                pair_errors.push(50.0 * (phi + psi));
                if std::env::var_os("GMDS_BENCH_DIAG").is_some() {
                    println!(
                        "  pair {} <-> {}: phi {:.2}%, psi {:.2}%",
                        x.name,
                        y.name,
                        100.0 * phi,
                        100.0 * psi
                    );
                }
                // Each point's error against the truth and against its mirror image (fast marching
                // from every true image: computed once, for the score and the diagnosis).
                let (pe, me) = (
                    common::point_errors(y, &e, &probe),
                    common::point_errors(y, &e, &mirror),
                );
                let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
                let (plain, mirrored_error) = (mean(&pe), mean(&me));
                let error = plain.min(mirrored_error);
                errors.push(100.0 * error);
                if std::env::var_os("GMDS_BENCH_STARTS").is_some() {
                    start_errors.push(print_starts(x, y, &params, [&probe, &mirror]));
                }
                if std::env::var_os("GMDS_BENCH_DIAG").is_some() {
                    misses.push(diagnose(x, y, &params, &e, [&probe, &mirror], [&pe, &me]));
                }
            }
            let mean = errors.iter().sum::<f64>() / errors.len() as f64;
            let worst = errors.iter().copied().fold(0.0, f64::max);
            println!(
                "| {class} | {} | {mean:.2} | {worst:.2} | {:.2} | {:.2}% | {:.0} | {:.0} |",
                errors.len(),
                pair_errors.iter().sum::<f64>() / pair_errors.len() as f64,
                100.0 * mismatch,
                median(&class_direction),
                median(&class_pair)
            );
            all.extend(errors);
            all_pairs.extend(pair_errors);
            direction_ms.extend(class_direction);
            pair_ms.extend(class_pair);
        }
        if !all.is_empty() {
            println!(
                "| {set} | {} | {:.2} | {:.2} | {:.2} | | {:.0} | {:.0} |",
                all.len(),
                all.iter().sum::<f64>() / all.len() as f64,
                all.iter().copied().fold(0.0, f64::max),
                all_pairs.iter().sum::<f64>() / all_pairs.len() as f64,
                median(&direction_ms),
                median(&pair_ms)
            );
            timings.push((set, median(&direction_ms), median(&pair_ms)));
        }
        if !start_errors.is_empty() {
            let n = start_errors.len() as f64;
            println!(
                "  {set}: the start kept (least stress) {:.2}% from the truth on average, the \
                 start nearest it {:.2}%",
                start_errors.iter().map(|e| e[0]).sum::<f64>() / n,
                start_errors.iter().map(|e| e[1]).sum::<f64>() / n
            );
        }
        for search in [true, false] {
            let of: Vec<f64> = misses
                .iter()
                .filter(|m| m.search == search)
                .map(|m| m.points)
                .collect();
            if !of.is_empty() {
                println!(
                    "  {set}: {} of {} pairs end {} the true basin's stress ({}), their error \
                     {:+.2} points of the mean against it",
                    of.len(),
                    misses.len(),
                    if search { "above" } else { "at or below" },
                    if search {
                        "the search"
                    } else {
                        "the criterion"
                    },
                    of.iter().sum::<f64>() / misses.len() as f64
                );
            }
        }
    }
    println!(
        "\ndigest of every embedding's and pair's bits (an FNV-1a hash of their Debug text): {}",
        digest.hex()
    );
    let reference_after = single.install(|| reference_field_ms(&data));
    let reference = 0.5 * (reference_before + reference_after);
    println!(
        "\nreference after the pairs: {reference_after:.1} ms; the times above in fields of {reference:.1} ms:"
    );
    for (set, direction, pair) in &timings {
        println!(
            "  {set}: a direction {:.1} fields, a pair {:.1} (the targets, 0.25 s and 0.6 s at the {TARGET_FIELD_MS} ms of a quiet machine: {:.1} and {:.1} fields)",
            direction / reference,
            pair / reference,
            250.0 / TARGET_FIELD_MS,
            600.0 / TARGET_FIELD_MS
        );
    }
    interpolation_errors(&data);
}

/// The david0 field of the quiet moment when GMDS's time targets were set (docs/benchmarks.md's geodesic
/// table, `cargo bench -p geodesic`).
const TARGET_FIELD_MS: f64 = 16.9;

/// Every start of the embedding of `x`'s probe into `y` refined (`GMDS_BENCH_STARTS=1`), with
/// its stress and error: whether a start nearer the truth ended at a higher stress than the
/// one kept (the criterion's miss) or none came near (the search's). Returns the errors (%)
/// of the start kept and of the start nearest the truth.
fn print_starts(
    x: &common::Prepared,
    y: &common::Prepared,
    params: &GmdsParams,
    [probe, mirror]: [&[u32]; 2],
) -> [f64; 2] {
    let refined = gmds::embed_starts(x.model.distances(), &y.model, params).unwrap();
    let scored: Vec<(f64, f64)> = refined
        .iter()
        .map(|e| {
            let error = common::mean_error(y, e, probe).min(common::mean_error(y, e, mirror));
            (e.stress, 100.0 * error)
        })
        .collect();
    let line: Vec<String> = scored
        .iter()
        .zip(&refined)
        .enumerate()
        .map(|(k, ((stress, error), e))| {
            format!("{k}: {stress:.3e} / {error:.2}% / {}", e.iterations)
        })
        .collect();
    println!(
        "  {} -> {}: each start's stress / error / sweeps: {}",
        x.name,
        y.name,
        line.join(", ")
    );
    let kept = scored
        .iter()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .expect("a start");
    let nearest = scored.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
    [kept.1, nearest]
}

/// The diagnosis of one embedding `e` of `x`'s probe into `y` (`GMDS_BENCH_DIAG=1`), from
/// its points' errors against the true images and against their mirror (computed for the
/// score): its points off by most, where the true images of the probe's extremities lie among
/// the model's, and the refinement from the true correspondence (whether the search or the
/// criterion misses the true map).
fn diagnose(
    x: &common::Prepared,
    y: &common::Prepared,
    params: &GmdsParams,
    e: &gmds::Embedding,
    [probe, mirror]: [&[u32]; 2],
    [plain, mirrored]: [&[f64]; 2],
) -> Miss {
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (truth, errors) = if mean(mirrored) < mean(plain) {
        (mirror, mirrored)
    } else {
        (probe, plain)
    };
    let error = mean(errors);
    let truth_points = common::truth_points(y, truth);
    let placed = gmds::Embedding {
        points: truth_points.clone(),
        stress: 0.0,
        distortion: 0.0,
        iterations: 0,
        converged: true,
        start: 0,
    };
    println!(
        "  per point the better of plain and mirrored: {:.2}%",
        100.0
            * plain
                .iter()
                .zip(mirrored)
                .map(|(a, b)| a.min(*b))
                .sum::<f64>()
            / plain.len() as f64
    );
    let off: Vec<String> = errors
        .iter()
        .enumerate()
        .filter(|&(_, &err)| err > 0.1)
        .map(|(i, err)| format!("{i}:{:.0}", 100.0 * err))
        .collect();
    println!(
        "  off by over 10% (probe point: error %): {}",
        off.join(" ")
    );
    // The probe's own distances (its first n_probe samples).
    let dx = x.model.distances();
    let (top, _) = dx.split_at(ndarray::Axis(0), params.n_probe);
    let (block, _) = top.split_at(ndarray::Axis(1), params.n_probe);
    {
        // Where the true images of the probe's extremities are among the model's.
        let probe_ext = gmds::extremities(block, params.n_extremities);
        let model_ext = y.model.extremities(params.n_model_extremities);
        let dy = y.model.distances();
        let line: Vec<String> = probe_ext
            .iter()
            .map(|&p| {
                let tv = y.model.triangles()[truth_points[p].triangle as usize][truth_points[p]
                    .barycentric
                    .iter()
                    .position(|&b| b > 0.5)
                    .unwrap()] as usize;
                let (k, dist) = model_ext
                    .iter()
                    .enumerate()
                    .map(|(k, &v)| (k, dy[[tv, v]]))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .unwrap();
                format!("{p}->ext{k} ({:.1}%)", 100.0 * dist / y.model.diameter())
            })
            .collect();
        println!("  probe extremities' true images: {}", line.join(", "));
    }
    println!(
        "  truth at samples: error {:.2}%",
        100.0 * common::mean_error(y, &placed, truth)
    );
    let from_truth =
        gmds::embed_from(x.model.distances(), &y.model, params, &truth_points).unwrap();
    let truth_error = common::mean_error(y, &from_truth, truth);
    if std::env::var_os("GMDS_BENCH_EXACT").is_some() {
        println!(
            "  stress on the full surface (Sammon): found {:.5e}, from truth {:.5e}",
            exact_stress(y, e, block),
            exact_stress(y, &from_truth, block)
        );
    }
    println!(
        "  {} -> {}: error {:.2}% stress {:.5e} distortion {:.4} (start {}, {} sweeps, converged {}); from truth: stress {:.5e} distortion {:.4}, error {:.2}%",
        x.name,
        y.name,
        100.0 * error,
        e.stress,
        e.distortion,
        e.start,
        e.iterations,
        e.converged,
        from_truth.stress,
        from_truth.distortion,
        100.0 * truth_error
    );
    Miss {
        search: e.stress > from_truth.stress,
        points: 100.0 * (error - truth_error),
    }
}

/// What an embedding lost against the refinement from the true correspondence.
struct Miss {
    /// Whether the true basin has the lower stress (the search missed it; else the criterion
    /// prefers the map found).
    search: bool,
    /// The embedding's error less the true basin's (points of % of the diameter).
    points: f64,
}

/// The Sammon-weighted stress of an embedding with the model's interpolated distances replaced
/// by fast marching on its full surface, between the mesh vertices nearest the embedded points
/// in the cells of their triangles' corners (`GMDS_BENCH_EXACT=1`): whether the criterion or
/// its interpolation prefers a wrong map.
fn exact_stress(
    y: &common::Prepared,
    e: &gmds::Embedding,
    target: ndarray::ArrayView2<f64>,
) -> f64 {
    use geodesic::{DistanceSolver, FastMarching, Stop};
    let mesh = &y.mesh;
    let vertices: Vec<usize> = e
        .points
        .iter()
        .map(|p| {
            let corners = y.model.triangles()[p.triangle as usize];
            let mut at = [0.0; 3];
            for (c, b) in corners.iter().zip(p.barycentric) {
                let q = mesh.position(y.samples[*c as usize]);
                for k in 0..3 {
                    at[k] += b * q[k];
                }
            }
            // Among the vertices of the corners' cells only: a nearer vertex in space may lie
            // across a contact (a hand on a thigh).
            (0..mesh.n_vertices())
                .filter(|&v| corners.contains(&y.nearest_sample[v]))
                .min_by(|&a, &b| {
                    let d = |v: usize| mesh::vec3::norm(mesh::vec3::sub(mesh.position(v), at));
                    d(a).total_cmp(&d(b))
                })
                .expect("vertices")
        })
        .collect();
    let solver = FastMarching::new(mesh);
    let scale = target.iter().copied().fold(0.0, f64::max);
    let mut stress = 0.0;
    for i in 0..vertices.len() - 1 {
        let field = solver.distances(&[vertices[i]], &Stop::at_targets(&vertices[i + 1..]));
        for j in i + 1..vertices.len() {
            let delta = target[[i, j]];
            if delta > 0.0 {
                stress += scale / delta * (field[vertices[j]] - delta).powi(2);
            }
        }
    }
    stress
}

/// The interpolation error against fast marching from the interior point: on a coarse surface
/// (the 1000-sample mesh of david0 taken as the surface itself, so that its vertex distances
/// are exact fast marching on it), pairs of random interior points are inserted as vertices
/// (each splits its triangle into three) and fast marching from one gives the distance to the
/// other; each rule interpolates the same distance from the vertex matrix.
fn interpolation_errors(data: &std::path::Path) {
    use geodesic::{
        DistanceSolver, FarthestPointParams, FastMarching, Stop, sample_distance_matrix,
    };
    use gmds::{Interpolation, Model, SurfacePoint};
    use mesh::{Mesh, SplitMix64};
    let (full, _) = mesh::read_mesh(
        &data.join("tosca/david0.off"),
        &mesh::RepairOptions::default(),
    )
    .unwrap();
    let coarse = FarthestPointParams::default()
        .sample_mesh(&full)
        .to_mesh()
        .unwrap();
    let n = coarse.n_vertices();
    let all: Vec<usize> = (0..n).collect();
    let distances = sample_distance_matrix(&FastMarching::new(&coarse), &all);
    let model = Model::new(
        coarse.positions().to_vec(),
        coarse.triangles().to_vec(),
        distances.values,
    )
    .unwrap();
    let edge = {
        let e = coarse.edges();
        e.iter()
            .map(|&[a, b]| {
                mesh::vec3::norm(mesh::vec3::sub(
                    coarse.position(a as usize),
                    coarse.position(b as usize),
                ))
            })
            .sum::<f64>()
            / e.len() as f64
    };
    let mut rng = SplitMix64::new(1);
    let mut point = |t: usize| {
        let (a, b) = (0.05 + 0.9 * rng.next_f64(), 0.05 + 0.9 * rng.next_f64());
        let (a, b) = if a + b > 0.95 {
            (0.95 - a.min(0.9), 0.95 - b.min(0.9))
        } else {
            (a, b)
        };
        let (a, b) = (a.max(0.02), b.max(0.02));
        SurfacePoint {
            triangle: t as u32,
            barycentric: [1.0 - a - b, a, b],
        }
    };
    println!();
    println!(
        "| pairs of interior points | rule | mean abs. error (edges) | mean relative error | max abs. error (edges) |"
    );
    println!("|---|---|---|---|---|");
    let adjacency = coarse.vertex_adjacency();
    for near in [false, true] {
        let mut errors = [(0.0, 0.0, 0.0f64); 2];
        let mut count = 0;
        let mut pick = SplitMix64::new(if near { 3 } else { 2 });
        while count < 200 {
            let t1 = pick.below(coarse.n_triangles());
            let t2 = if near {
                // A triangle sharing a corner with t1.
                let v = coarse.triangles()[t1][0] as usize;
                let w = adjacency.of(v)[pick.below(adjacency.of(v).len())] as usize;
                match (0..coarse.n_triangles()).find(|&t| {
                    t != t1
                        && coarse.triangles()[t].contains(&(w as u32))
                        && coarse.triangles()[t].contains(&(v as u32))
                }) {
                    Some(t) => t,
                    None => continue,
                }
            } else {
                pick.below(coarse.n_triangles())
            };
            if t1 == t2 {
                continue;
            }
            let (p1, p2) = (point(t1), point(t2));
            // Insert both points as vertices.
            let mut positions = coarse.positions().to_vec();
            let mut triangles: Vec<[u32; 3]> = Vec::new();
            for (t, tri) in coarse.triangles().iter().enumerate() {
                let p = if t == t1 {
                    Some(p1)
                } else if t == t2 {
                    Some(p2)
                } else {
                    None
                };
                match p {
                    None => triangles.push(*tri),
                    Some(p) => {
                        let c = positions.len() as u32;
                        positions.push(model.position(p));
                        triangles.push([tri[0], tri[1], c]);
                        triangles.push([tri[1], tri[2], c]);
                        triangles.push([tri[2], tri[0], c]);
                    }
                }
            }
            let split = Mesh::new(positions, triangles).unwrap();
            let (s1, s2) = (n, n + 1);
            let truth = FastMarching::new(&split).distances(&[s1], &Stop::at_targets(&[s2]))[s2];
            for (k, rule) in [Interpolation::ThreePoint, Interpolation::Bilinear]
                .into_iter()
                .enumerate()
            {
                let e = (model.distance(p1, p2, rule) - truth).abs();
                errors[k].0 += e / edge;
                errors[k].1 += e / truth;
                errors[k].2 = errors[k].2.max(e / edge);
            }
            count += 1;
        }
        for (k, rule) in ["three-point (default)", "bilinear"].iter().enumerate() {
            println!(
                "| {} | {rule} | {:.3} | {:.2}% | {:.3} |",
                if near {
                    "in neighbouring triangles"
                } else {
                    "anywhere"
                },
                errors[k].0 / count as f64,
                100.0 * errors[k].1 / count as f64,
                errors[k].2
            );
        }
    }
}

fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}
