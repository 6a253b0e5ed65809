//! The `tisim` binary end to end: a tiny config on the generated data set writes a results
//! folder whose summary is sound, a rerun takes everything from the cache and writes the same
//! files, cold runs on one and two threads agree byte for byte, and bad configs fail with
//! messages that name the problem.

#![allow(clippy::needless_range_loop)]

mod common;

use std::path::Path;
use std::process::Command;

use common::{distance_files, manifest, temp_dir};

const TINY: &str = r#"
name = "tiny"
seed = 3
[dataset]
kind = "generated"
n_poses = 2
grid_step = 0.06
[preprocess]
scale = "unit-area"
[welding]
max_gap = 0.1
[[methods]]
kind = "d2"
n_samples = 512
n_pairs = 20000
[[methods]]
kind = "d2"
name = "d2-fps"
sampling = "farthest-point"
n_samples = 200
n_pairs = 20000
[[methods]]
kind = "icp"
n_samples = 150
[[methods]]
kind = "shape-dna"
n_eigenvalues = 10
[[methods]]
kind = "shape-dna"
name = "shape-dna-120"
sampling = "sample-mesh"
n_samples = 120
n_eigenvalues = 10
[[methods]]
kind = "gmds"
n_samples = 100
n_probe = 25
[[methods]]
kind = "joint"
n_samples = 100
n_probe = 25
n_coarse = 10
lambdas = [1.0, 10.0]
init = ["identity", "icp", "gmds"]
[[methods]]
kind = "joint"
name = "joint-lambda"
sweep = "scalar_lambda"
scalar_lambda = [1.0, 10.0]
n_samples = 100
n_probe = 25
n_coarse = 10
lambdas = [1.0, 10.0]
init = ["identity", "icp", "gmds"]
[output]
formats = ["png"]
roc_log_far = true
"#;

/// A tetrahedron as an OFF file, for configs of files.
const TETRAHEDRON: &str =
    "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

fn tisim(args: &[&str], dir: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tisim"))
        .args(args)
        .current_dir(dir)
        .env_remove("TISIM_DATA_DIR")
        .output()
        .unwrap()
}

/// Runs tisim and checks that it succeeded, showing its standard error if not.
fn tisim_ok(args: &[&str], dir: &Path) {
    let output = tisim(args, dir);
    assert!(
        output.status.success(),
        "tisim {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&output.stderr)
    );
}

/// A CSV matrix written by the runner: names and rows.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let csv = std::fs::read_to_string(path).unwrap();
    let names = csv
        .lines()
        .next()
        .unwrap()
        .split(',')
        .skip(1)
        .map(String::from)
        .collect();
    let rows = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').skip(1).map(|v| v.parse().unwrap()).collect())
        .collect();
    (names, rows)
}

#[test]
fn a_tiny_run_writes_a_sound_and_reproducible_results_folder() {
    let dir = temp_dir("e2e", "tiny");
    std::fs::write(dir.join("tiny.toml"), TINY).unwrap();
    // Without -q and with standard error piped (no terminal), progress comes as lines.
    let output = tisim(&["run", "tiny.toml", "--results", "out"], &dir);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains("icp compare: started") && stderr.contains("icp compare: done, "),
        "{stderr}"
    );
    let folder = dir.join("out/tiny");
    for file in [
        "config.toml",
        "manifest.json",
        "shapes.csv",
        "summary.csv",
        "summary.md",
        "report.md",
        "distances/d2.csv",
        "distances/d2.npy",
        "distances/icp.directed.csv",
        "distances/icp.directed.npy",
        "roc.png",
        "roc-log.png",
        "mds-d2.png",
        "heatmap-d2.png",
    ] {
        assert!(folder.join(file).is_file(), "{file} is written");
    }
    assert!(
        !folder.join("distances/d2.directed.npy").exists(),
        "symmetric methods have no directed matrix"
    );
    assert!(
        !folder.join("partial").exists(),
        "checkpoints are removed when done"
    );

    // Welded variants exist, each in its original's class.
    let shapes = std::fs::read_to_string(folder.join("shapes.csv")).unwrap();
    let rows: Vec<Vec<&str>> = shapes
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(
        rows.iter().filter(|r| r[3] == "false").count(),
        10,
        "5 classes x 2 poses"
    );
    let welded: Vec<&Vec<&str>> = rows.iter().filter(|r| r[3] == "true").collect();
    assert!(welded.len() >= 5, "{} welded variants", welded.len());
    for w in &welded {
        let original = w[1]
            .strip_suffix("-welded")
            .expect("named after its original");
        let source = rows
            .iter()
            .find(|r| r[1] == original)
            .expect("original listed");
        assert_eq!(w[2], source[2], "{} keeps its class", w[1]);
    }
    // Every welded variant has its shortening report, and every one shortened some geodesics.
    let welds = std::fs::read_to_string(folder.join("welds.csv")).unwrap();
    let weld_rows: Vec<Vec<&str>> = welds
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(weld_rows.len(), welded.len(), "{welds}");
    for row in &weld_rows {
        let (share, max): (f64, f64) = (row[6].parse().unwrap(), row[7].parse().unwrap());
        assert!(
            share > 0.0 && max > 0.05,
            "{} shortens nothing: {welds}",
            row[0]
        );
    }
    let report_text = std::fs::read_to_string(folder.join("report.md")).unwrap();
    assert!(report_text.contains("## Welded shapes"), "{report_text}");
    // The sweep: one method per value, a table and a plot, and the same EERs as the summary.
    assert!(
        report_text.contains("## Sweep joint-lambda: scalar_lambda"),
        "{report_text}"
    );
    assert!(folder.join("sweep-joint-lambda.png").is_file());
    let sweep = std::fs::read_to_string(folder.join("sweep-joint-lambda.csv")).unwrap();
    let sweep_rows: Vec<Vec<&str>> = sweep
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(
        sweep_rows.iter().map(|r| (r[0], r[1])).collect::<Vec<_>>(),
        [("1", "joint-lambda-1"), ("10", "joint-lambda-10")],
        "{sweep}"
    );
    let summary_text = std::fs::read_to_string(folder.join("summary.csv")).unwrap();
    for row in &sweep_rows {
        let summary_row = summary_text
            .lines()
            .find(|l| l.starts_with(&format!("{},", row[1])))
            .unwrap_or_else(|| panic!("{} in the summary", row[1]));
        assert_eq!(summary_row.split(',').nth(1), Some(row[2]), "{sweep}");
    }
    let n = rows.len();

    // The summary's EERs are those of the written matrices, and each is near its own.
    let summary = std::fs::read_to_string(folder.join("summary.csv")).unwrap();
    // Each method's EER on this config as measured when the table was made (`tisim run` of
    // TINY prints them), held to within 3 points: a pair or two of these 10 shapes and their
    // welds, not a method that has stopped separating classes.
    for (name, measured) in [
        ("d2", 15.0),
        ("d2-fps", 10.0),
        ("icp", 0.0),
        ("shape-dna", 12.0),
        ("shape-dna-120", 5.0),
        ("gmds", 0.0),
        ("joint", 3.0),
    ] {
        let row: Vec<&str> = summary
            .lines()
            .find(|l| l.starts_with(&format!("{name},")))
            .unwrap_or_else(|| panic!("a summary row for {name}"))
            .split(',')
            .collect();
        let eer: f64 = row[1].parse().unwrap();
        let (names, values) = read_csv(&folder.join(format!("distances/{name}.csv")));
        let classes: Vec<String> = names
            .iter()
            .map(|s| rows.iter().find(|r| r[1] == s).unwrap()[2].to_string())
            .collect();
        let welded_flags = names.iter().map(|s| s.ends_with("-welded")).collect();
        let matrix = eval::DistanceMatrix::new(
            names.clone(),
            classes,
            welded_flags,
            ndarray::Array2::from_shape_fn((n, n), |(i, j)| values[i][j]),
        )
        .unwrap();
        let roc = eval::roc_curve(&matrix).unwrap();
        assert_eq!(row[1], format!("{:.2}", 100.0 * roc.eer), "{name}");
        assert!(
            (eer - measured).abs() <= 3.0,
            "{name}: EER {eer}% against the {measured}% measured for this config"
        );
        // Symmetric, zero diagonal.
        for i in 0..n {
            assert_eq!(values[i][i], 0.0);
            for j in 0..n {
                assert_eq!(values[i][j], values[j][i], "{name} ({i}, {j})");
            }
        }
    }
    assert_ne!(
        std::fs::read(folder.join("distances/d2-fps.npy")).unwrap(),
        std::fs::read(folder.join("distances/d2.npy")).unwrap()
    );

    // ICP's symmetric matrix is the larger of its two directions, which differ.
    let (_, directed) = read_csv(&folder.join("distances/icp.directed.csv"));
    let (_, symmetric) = read_csv(&folder.join("distances/icp.csv"));
    let mut asymmetric = 0;
    for i in 0..n {
        for j in 0..n {
            assert_eq!(symmetric[i][j], directed[i][j].max(directed[j][i]));
            asymmetric += usize::from(directed[i][j] != directed[j][i]);
        }
    }
    assert!(asymmetric > 0, "ICP's directions differ somewhere");

    // The .npy files hold the same numbers as the CSVs.
    let npy = std::fs::read(folder.join("distances/icp.npy")).unwrap();
    assert_eq!(&npy[..6], b"\x93NUMPY");
    let data = &npy[npy.len() - 8 * n * n..];
    for (k, chunk) in data.chunks_exact(8).enumerate() {
        let v = f64::from_le_bytes(chunk.try_into().unwrap());
        assert_eq!(v, symmetric[k / n][k % n]);
    }

    // Every pair was computed once; a rerun takes every method's pairs from the cache and
    // writes the same files (timings aside).
    let pairs = |m: &serde_json::Value| -> Vec<(String, u64, u64, u64)> {
        m["methods"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                let p = &r["pairs"];
                (
                    r["name"].as_str().unwrap().to_string(),
                    p["total"].as_u64().unwrap(),
                    p["computed"].as_u64().unwrap(),
                    p["from_cache"].as_u64().unwrap(),
                )
            })
            .collect()
    };
    for (name, total, computed, cached) in pairs(&manifest(&folder)) {
        let directed = name == "icp" || name.starts_with("joint");
        // A joint method counts its pairs once per start (TINY's have three).
        let starts = if name.starts_with("joint") { 3 } else { 1 };
        let expected = starts
            * if directed {
                n * (n - 1)
            } else {
                n * (n - 1) / 2
            } as u64;
        // The sweep's methods differ from `joint` in the scalarisation only: they read its
        // records from the cache.
        let shares = name.starts_with("joint-lambda-");
        assert_eq!(
            (total, computed, cached),
            if shares {
                (expected, 0, expected)
            } else {
                (expected, expected, 0)
            },
            "{name}"
        );
    }
    let first = distance_files(&folder);
    let report = std::fs::read(folder.join("report.md")).unwrap();
    let costs = |m: &serde_json::Value| -> Vec<serde_json::Value> {
        let methods = m["methods"].as_array().unwrap();
        methods.iter().map(|r| r["cost"].clone()).collect()
    };
    let cold = manifest(&folder);
    for (method, cost) in cold["methods"].as_array().unwrap().iter().zip(costs(&cold)) {
        // Every record and every shape's describe was computed here, at a cost this run
        // measured on its own threads.
        let (pairs, describe) = (&cost["pairs"], &cost["describe"]);
        assert_eq!(pairs["known"], pairs["items"], "{method}");
        assert_eq!(describe["known"], describe["items"], "{method}");
        assert!(
            cost["core_seconds_per_pair"].as_f64().unwrap() > 0.0,
            "{method}"
        );
        let run = &pairs["runs"][0];
        assert_eq!(run["revision"], cold["git_revision"], "{method}");
        assert!(run["threads"].as_u64().unwrap() >= 1, "{method}");
    }
    let summary = std::fs::read_to_string(folder.join("summary.md")).unwrap();
    assert!(summary.contains("cost a pair (core-s)"), "{summary}");
    let output = tisim(&["run", "tiny.toml", "--results", "out", "-q"], &dir);
    assert!(output.status.success());
    assert!(
        output.stderr.is_empty(),
        "-q prints nothing: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    for (name, total, computed, cached) in pairs(&manifest(&folder)) {
        assert_eq!(
            (computed, cached),
            (0, total),
            "{name} comes from the cache"
        );
    }
    assert_eq!(distance_files(&folder), first);
    assert_eq!(std::fs::read(folder.join("report.md")).unwrap(), report);
    // The warm rerun computed nothing, yet says what the records cost, as the cold run did.
    assert_eq!(costs(&manifest(&folder)), costs(&cold));
    let warm = std::fs::read_to_string(folder.join("summary.md")).unwrap();
    let cost_columns = |text: &str| -> Vec<String> {
        let rows = text
            .lines()
            .filter(|l| l.starts_with("| ") && !l.contains("EER"));
        rows.map(|l| {
            l.split('|')
                .rev()
                .skip(1)
                .take(2)
                .collect::<Vec<_>>()
                .join("|")
        })
        .collect()
    };
    assert_eq!(cost_columns(&warm), cost_columns(&summary), "{warm}");
    assert!(!warm.contains("| – |"), "{warm}");

    // `tisim plot` draws the same figures again from the folder alone.
    let figures = |folder: &Path| -> Vec<(String, Vec<u8>)> {
        let mut found: Vec<(String, Vec<u8>)> = std::fs::read_dir(folder)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "png" || e == "svg"))
            .map(|p| {
                (
                    p.file_name().unwrap().to_string_lossy().to_string(),
                    std::fs::read(&p).unwrap(),
                )
            })
            .collect();
        found.sort();
        found
    };
    let drawn = figures(&folder);
    assert!(
        drawn.iter().any(|(f, _)| f.starts_with("sweep-")),
        "{drawn:?}"
    );
    for (file, _) in &drawn {
        std::fs::remove_file(folder.join(file)).unwrap();
    }
    let moved = dir.join("elsewhere");
    std::fs::rename(&folder, &moved).unwrap();
    let output = tisim(&["plot", "elsewhere", "-q"], &dir);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        stdout.starts_with(&format!("{} figures drawn", drawn.len())),
        "{stdout}"
    );
    assert!(
        figures(&moved) == drawn,
        "tisim plot draws the run's figures byte for byte"
    );
}

#[test]
fn cold_runs_on_one_and_two_threads_write_identical_distances() {
    let dir = temp_dir("e2e", "cold");
    // Every method of the tiny config, on its shapes with the bipeds' welded variants only:
    // welded and plain shapes as before, in fewer pairs (the two runs took 44 s here, against
    // 78 s with every shape's variant).
    let welds = "[welding]\nmax_gap";
    assert!(TINY.contains(welds));
    let config = TINY.replace(welds, "[welding]\nshapes = [\"biped-*\"]\nmax_gap");
    std::fs::write(dir.join("tiny.toml"), config).unwrap();
    let mut runs = Vec::new();
    for threads in ["1", "2"] {
        let root = format!("out-{threads}");
        let output = tisim(
            &[
                "run",
                "tiny.toml",
                "--results",
                &root,
                "--threads",
                threads,
                "-q",
            ],
            &dir,
        );
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let folder = dir.join(&root).join("tiny");
        let manifest = manifest(&folder);
        let shapes = manifest["shapes"].as_array().unwrap();
        assert!(shapes.iter().any(|s| s["welded"] == true), "{shapes:?}");
        for method in manifest["methods"].as_array().unwrap() {
            // The sweep over the scalarisation's λ reads the joint method's records.
            let shares = method["name"]
                .as_str()
                .unwrap()
                .starts_with("joint-lambda-");
            assert_eq!(
                method["pairs"]["from_cache"] == 0,
                !shares,
                "a cold run computes: {method}"
            );
        }
        runs.push(distance_files(&folder));
    }
    assert_eq!(
        runs[0].len(),
        26,
        "CSV and NPY of 9 matrices and of the directed ones of ICP and the three joint methods"
    );
    assert_eq!(runs[0], runs[1]);
}

fn run_err(config: &str) -> String {
    let dir = temp_dir("e2e", "bad");
    std::fs::write(dir.join("bad.toml"), config).unwrap();
    let output = tisim(&["run", "bad.toml", "--results", "out", "-q"], &dir);
    assert!(!output.status.success());
    String::from_utf8_lossy(&output.stderr).to_string()
}

/// Every file under `dir`, relative to it, sorted.
fn files_under(dir: &Path) -> Vec<String> {
    let mut files = Vec::new();
    let mut folders = vec![dir.to_path_buf()];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                folders.push(path);
            } else {
                let relative = path.strip_prefix(dir).unwrap();
                files.push(relative.to_string_lossy().to_string());
            }
        }
    }
    files.sort();
    files
}

#[test]
fn names_that_would_leave_the_results_folder_are_refused() {
    // Each config or command-line name that becomes part of a path, set to one that climbs
    // out of the results folder: refused with the key named, and nothing written anywhere.
    let d2 =
        "name = \"ok\"\n[dataset]\nkind = \"generated\"\nn_poses = 1\n[[methods]]\nkind = \"d2\"\n";
    let cases = [
        (
            d2.replace(
                "kind = \"d2\"",
                "kind = \"d2\"\nname = \"../../../elsewhere/evil\"",
            ),
            "methods[0].name",
        ),
        (
            d2.replace("name = \"ok\"", "name = \"..\""),
            "name = \"..\"",
        ),
        (
            d2.replace(
                "kind = \"d2\"",
                "kind = \"d2\"\nsweep = \"bins\"\nbins = [\"../x\"]",
            ),
            "methods[0].bins",
        ),
        (
            d2.replace(
                "kind = \"d2\"",
                "kind = \"d2\"\nsweep = \"bins\"\nsweep_of = \"../up\"\nbins = 3",
            ),
            "methods[0].sweep_of",
        ),
        (
            d2.replace("kind = \"d2\"", "kind = \"d2\"\nname = \"a\\\\b\""),
            "methods[0].name",
        ),
        (
            d2.replace("kind = \"d2\"", "kind = \"d2\"\nname = \"nul\""),
            "device name",
        ),
    ];
    for (config, key) in cases {
        let dir = temp_dir("e2e", "escape");
        std::fs::write(dir.join("bad.toml"), &config).unwrap();
        let output = tisim(&["run", "bad.toml", "--results", "r", "-q"], &dir);
        let error = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{config}");
        assert!(
            error.contains(key) && error.contains("plain name"),
            "{key}: {error}"
        );
        assert_eq!(files_under(&dir), ["bad.toml"], "{key}: nothing written");
    }
    let prefix = "name = \"ok\"\ndata_dir = \".\"\n[dataset]\nkind = \"files\"\n[[dataset.sources]]\nglob = \"*.off\"\nname_prefix = \"../\"\n[[methods]]\nkind = \"d2\"\n";
    let error = run_err(prefix);
    assert!(error.contains("dataset.sources[0].name_prefix"), "{error}");
    // The command line's: tisim pareto's --label (the pairs' files come from shape names,
    // which the name checks above keep plain), and tisim slurm's directives.
    let dir = temp_dir("e2e", "escape-label");
    std::fs::write(dir.join("tiny.toml"), TINY).unwrap();
    let label = [
        "pareto",
        "tiny.toml",
        "--pairs",
        "biped-0:biped-1",
        "--label",
        "../../x",
        "--results",
        "r",
        "-q",
    ];
    let output = tisim(&label, &dir);
    let error = String::from_utf8_lossy(&output.stderr);
    assert!(
        error.contains("--label") && error.contains("plain name"),
        "{error}"
    );
    let partition = [
        "slurm",
        "tiny.toml",
        "--tasks",
        "2",
        "--partition",
        "p\necho x",
        "--max-array-size",
        "10",
        "--results",
        "r",
    ];
    let output = tisim(&partition, &dir);
    let error = String::from_utf8_lossy(&output.stderr);
    assert!(error.contains("--partition"), "{error}");
    assert_eq!(files_under(&dir), ["tiny.toml"], "nothing written");
    // tisim pareto names a pair's files by its shapes, whose names come from the files'.
    let pareto = dir.join("pareto");
    std::fs::create_dir_all(&pareto).unwrap();
    for file in [".hidden.off", "tet.off"] {
        std::fs::write(pareto.join(file), TETRAHEDRON).unwrap();
    }
    let config = "name = \"ok\"\n[dataset]\nkind = \"files\"\n[[dataset.sources]]\nglob = \"*.off\"\n[[methods]]\nkind = \"joint\"\nn_samples = 20\nn_probe = 10\n";
    std::fs::write(pareto.join("p.toml"), config).unwrap();
    let args = [
        "pareto",
        "p.toml",
        "--pairs",
        ".hidden:tet",
        "--data-dir",
        ".",
        "--results",
        "r",
        "-q",
    ];
    let output = tisim(&args, &pareto);
    let error = String::from_utf8_lossy(&output.stderr);
    assert!(
        error.contains("--pairs") && error.contains("starts with '.'"),
        "{error}"
    );
    assert!(
        !pareto.join("r/ok/pareto/morphs").exists(),
        "no pair's files written"
    );
    // A results folder from elsewhere names its figures by its summary's methods.
    let folder = dir.join("folder");
    std::fs::create_dir_all(&folder).unwrap();
    std::fs::write(folder.join("config.toml"), d2).unwrap();
    std::fs::write(folder.join("shapes.csv"), "index,name,class,welded\n").unwrap();
    let summary = "method,eer_percent,describe_seconds,compare_seconds\n../../evil,1,0,0\n";
    std::fs::write(folder.join("summary.csv"), summary).unwrap();
    let output = tisim(&["plot", "folder", "-q"], &dir);
    let error = String::from_utf8_lossy(&output.stderr);
    assert!(
        error.contains("summary.csv: method") && error.contains("plain name"),
        "{error}"
    );
    assert_eq!(files_under(&folder).len(), 3, "nothing written");
}

#[test]
fn config_errors_name_the_key() {
    let unknown = run_err(&TINY.replace("seed = 3", "seed = 3\nsede = 4"));
    assert!(
        unknown.contains("bad.toml") && unknown.contains("sede"),
        "{unknown}"
    );
    let bad_value = run_err(&TINY.replace("n_poses = 2", "n_poses = \"two\""));
    assert!(bad_value.contains("n_poses"), "{bad_value}");
    let bad_range = run_err(&TINY.replace("n_pairs = 20000", "n_pairs = 20000\nrange = -1.0"));
    assert!(bad_range.contains("range"), "{bad_range}");
    let typo = run_err(&TINY.replace(
        "[welding]\n",
        "[welding]\nshapes = [\"biped-*\", \"bipd-1\"]\n",
    ));
    assert!(
        typo.contains("[welding] shapes") && typo.contains("\"bipd-1\" matches no shape"),
        "{typo}"
    );
    let no_methods = run_err("name = \"x\"\nmethods = []\n[dataset]\nkind = \"generated\"\n");
    assert!(no_methods.contains("methods"), "{no_methods}");
    let no_data = run_err(
        "name = \"x\"\n[dataset]\nkind = \"files\"\n[[dataset.sources]]\nglob = \"tosca/*.off\"\n[[methods]]\nkind = \"d2\"\n",
    );
    assert!(no_data.contains("TISIM_DATA_DIR"), "{no_data}");
    let missing =
        run_err("name = \"x\"\n[dataset]\nkind = \"generated\"\n[[methods]]\nkind = \"gromov\"\n");
    assert!(missing.contains("gromov"), "{missing}");
    // A method that fails on the shapes fails the run after the others ran: this one alone.
    let methods = TINY.find("[[methods]]").unwrap();
    let shape_dna_120 = format!(
        "{}[[methods]]\nkind = \"shape-dna\"\nname = \"shape-dna-120\"\nsampling = \"sample-mesh\"\nn_samples = 8\n",
        &TINY[..methods]
    );
    let too_coarse = run_err(&shape_dna_120);
    assert!(
        too_coarse.contains("shape-dna-120") && too_coarse.contains("n_samples = 8"),
        "{too_coarse}"
    );
    // Old keys fail and name their replacements.
    let old_points = run_err(&TINY.replace("n_samples = 512", "n_points = 512"));
    assert!(
        old_points.contains("n_points") && old_points.contains("n_samples"),
        "{old_points}"
    );
    let old_subsample = run_err(&TINY.replace(
        "sampling = \"sample-mesh\"\nn_samples = 120",
        "subsample = 120",
    ));
    assert!(
        old_subsample.contains("subsample") && old_subsample.contains("sample-mesh"),
        "{old_subsample}"
    );
    let no_count = run_err(&TINY.replace("n_samples = 120\n", ""));
    assert!(no_count.contains("needs n_samples"), "{no_count}");
    let wrong_rule =
        run_err(&TINY.replace("n_samples = 150", "n_samples = 150\nsampling = \"area\""));
    assert!(
        wrong_rule.contains("icp") && wrong_rule.contains("farthest-point"),
        "{wrong_rule}"
    );
    let bad_solver =
        run_err(&TINY.replace("n_samples = 150", "n_samples = 150\ngeodesic = \"heat\""));
    assert!(bad_solver.contains("heat"), "{bad_solver}");
    let stray_geodesic = run_err(&TINY.replace(
        "n_samples = 512",
        "n_samples = 512\ngeodesic = \"dijkstra\"",
    ));
    assert!(
        stray_geodesic.contains("geodesic") && stray_geodesic.contains("farthest-point"),
        "{stray_geodesic}"
    );
    let too_many_probes = run_err(&TINY.replace("n_probe = 25", "n_probe = 200"));
    assert!(
        too_many_probes.contains("n_probe = 200") && too_many_probes.contains("n_samples = 100"),
        "{too_many_probes}"
    );
    let bad_rule =
        run_err(&TINY.replace("n_probe = 25", "n_probe = 25\ninterpolation = \"cubic\""));
    assert!(
        bad_rule.contains("cubic") && bad_rule.contains("three-point"),
        "{bad_rule}"
    );
    let unfit_init = run_err(&TINY.replace(
        "init = [\"identity\", \"icp\", \"gmds\"]",
        "init = [\"d2\"]",
    ));
    assert!(
        unfit_init.contains("init = \"d2\"") && unfit_init.contains("is a d2 method"),
        "{unfit_init}"
    );
    let other_samples = run_err(&TINY.replace(
        "n_samples = 100\nn_probe = 25\nn_coarse",
        "n_samples = 90\nn_probe = 25\nn_coarse",
    ));
    assert!(
        other_samples.contains("init = \"gmds\": its n_samples is 100"),
        "{other_samples}"
    );
    let not_swept =
        run_err(&TINY.replace("scalar_lambda = [1.0, 10.0]", "scalar_lambda = [0.1, 10.0]"));
    assert!(
        not_swept.contains("joint-lambda")
            && not_swept.contains("scalar_lambda = 0.1 is not one of lambdas = [1.0, 10.0]"),
        "{not_swept}"
    );
    let scalar_sweep = run_err(&TINY.replace("scalar_lambda = [1.0, 10.0]", "scalar_lambda = 0.1"));
    assert!(
        scalar_sweep.contains("joint-lambda")
            && scalar_sweep
                .contains("sweep = \"scalar_lambda\" needs scalar_lambda = [value, value, ...]"),
        "{scalar_sweep}"
    );
    let stray_key = run_err(&TINY.replace("n_samples = 150", "n_samples = 150\nn_bins = 3"));
    assert!(
        stray_key.contains("n_bins") && stray_key.contains("icp"),
        "{stray_key}"
    );
}

/// `[output] matrices` chooses the matrix files; the summary is written either way.
#[test]
fn matrices_are_written_in_the_formats_asked_for() {
    let dir = temp_dir("e2e", "matrices");
    for name in ["tet0.off", "tet1.off", "cone0.off", "cone1.off"] {
        std::fs::write(dir.join(name), TETRAHEDRON).unwrap();
    }
    let run = |matrices: &str| {
        let config = format!(
            "name = \"m\"\n[dataset]\nkind = \"files\"\n[[dataset.sources]]\nglob = \"*.off\"\n\
             [[methods]]\nkind = \"d2\"\nn_samples = 64\nn_pairs = 1000\n\
             [output]\nplots = false\nmatrices = {matrices}\n"
        );
        std::fs::write(dir.join("m.toml"), config).unwrap();
        let _ = std::fs::remove_dir_all(dir.join("out"));
        tisim(
            &["run", "m.toml", "--results", "out", "--data-dir", ".", "-q"],
            &dir,
        )
    };
    assert!(run("[\"npy\"]").status.success());
    let folder = dir.join("out/m");
    assert!(folder.join("distances/d2.npy").is_file());
    assert!(!folder.join("distances/d2.csv").exists());
    assert!(folder.join("summary.md").is_file());
    assert!(run("[\"csv\", \"npy\"]").status.success());
    assert!(folder.join("distances/d2.csv").is_file());
    for (bad, says) in [
        ("[]", "output.matrices = []"),
        ("[\"mat\"]", "unknown format 'mat'"),
    ] {
        let output = run(bad);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(
            !output.status.success() && stderr.contains(says),
            "{bad}: {stderr}"
        );
    }
}

/// Two sources of one tetrahedron, the second scaled by 10 on reading: the manifest records each
/// factor, and unit area makes the two meshes one.
#[test]
fn a_source_scale_multiplies_before_the_normalisation() {
    let dir = temp_dir("e2e", "source-scale");
    std::fs::create_dir_all(dir.join("a")).unwrap();
    std::fs::create_dir_all(dir.join("b")).unwrap();
    std::fs::write(dir.join("a/tet.off"), TETRAHEDRON).unwrap();
    std::fs::write(dir.join("a/tet2.off"), TETRAHEDRON).unwrap();
    std::fs::write(dir.join("b/tet.off"), TETRAHEDRON).unwrap();
    let shapes = |scale: &str| -> Vec<serde_json::Value> {
        let config = format!(
            "name = \"scaled\"\n[dataset]\nkind = \"files\"\n\
             [[dataset.sources]]\nglob = \"a/*.off\"\nclass = \"small\"\nname_prefix = \"a-\"\n\
             [[dataset.sources]]\nglob = \"b/*.off\"\nclass = \"large\"\nname_prefix = \"b-\"\nscale = 10.0\n\
             [preprocess]\nscale = \"{scale}\"\n\
             [[methods]]\nkind = \"d2\"\nn_samples = 64\nn_pairs = 1000\n[output]\nplots = false\n"
        );
        std::fs::write(dir.join("scaled.toml"), config).unwrap();
        // The data directory as an absolute path, which the results must not name.
        let data_dir = dir.canonicalize().unwrap().display().to_string();
        let config = dir.join("scaled.toml").display().to_string();
        tisim_ok(
            &[
                "run",
                &config,
                "--results",
                "out",
                "--data-dir",
                &data_dir,
                "-q",
            ],
            &dir,
        );
        let manifest: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("out/scaled/manifest.json")).unwrap())
                .unwrap();
        manifest["shapes"].as_array().unwrap().clone()
    };
    let kept = shapes("none");
    // Each file by its path relative to the data directory and its bytes' SHA-256, in the
    // manifest and in shapes.csv; the config by its path relative to the folder run in.
    let sources: Vec<&str> = kept.iter().map(|s| s["source"].as_str().unwrap()).collect();
    assert_eq!(sources, ["a/tet.off", "a/tet2.off", "b/tet.off"]);
    let manifest = manifest(&dir.join("out/scaled"));
    assert_eq!(manifest["config_file"], "scaled.toml");
    // The code that made it: the build's revision, which `tisim --version` prints too, from a
    // folder outside the repository as inside it.
    let version = tisim(&["--version"], &dir);
    let version = String::from_utf8_lossy(&version.stdout).to_string();
    let revision = manifest["git_revision"].as_str().unwrap();
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let head = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(&workspace)
        .output()
        .ok()
        .filter(|o| o.status.success() && workspace.join(".git").exists());
    if let Some(head) = head {
        assert_eq!(revision, String::from_utf8_lossy(&head.stdout).trim());
        assert!(
            version.contains(revision) && manifest["git_modified"].is_boolean(),
            "{version}"
        );
    }
    let csv = std::fs::read_to_string(dir.join("out/scaled/shapes.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows[0][7..], ["source", "input_sha256"]);
    for (row, shape) in rows[1..].iter().zip(&kept) {
        assert_eq!(row[7], shape["source"]);
        assert_eq!(row[8], shape["input_sha256"]);
    }
    assert_eq!(kept[0]["scale_factor"].as_f64(), Some(1.0));
    assert_eq!(kept[2]["scale_factor"].as_f64(), Some(10.0));
    assert_ne!(kept[0]["mesh_sha256"], kept[2]["mesh_sha256"]);
    let unit = shapes("unit-area");
    let (a, b) = (
        unit[0]["scale_factor"].as_f64().unwrap(),
        unit[2]["scale_factor"].as_f64().unwrap(),
    );
    assert!(
        (b - a).abs() < 1e-12 * a,
        "{a} against {b}: both end at unit area"
    );
    let bad = run_err(
        "name = \"x\"\n[dataset]\nkind = \"files\"\n[[dataset.sources]]\nglob = \"a/*.off\"\nscale = 0.0\n[[methods]]\nkind = \"d2\"\n",
    );
    assert!(bad.contains("dataset.sources[0].scale = 0"), "{bad}");
}

/// `[preprocess] decimate` makes another meshing of every shape, before the welds; a target
/// it cannot reach names the key and the shape.
#[test]
fn decimation_remeshes_every_shape_and_bad_targets_name_the_shape() {
    let dir = temp_dir("e2e", "decimate");
    let config = "name = \"fewer\"\n[dataset]\nkind = \"generated\"\nn_poses = 2\n\
                  [preprocess]\ndecimate = 900\n\
                  [[methods]]\nkind = \"d2\"\nn_samples = 64\nn_pairs = 1000\n[output]\nplots = false\n";
    std::fs::write(dir.join("fewer.toml"), config).unwrap();
    tisim_ok(&["run", "fewer.toml", "--results", "out", "-q"], &dir);
    let shapes = manifest(&dir.join("out/fewer"))["shapes"].clone();
    let shapes = shapes.as_array().unwrap();
    assert!(!shapes.is_empty());
    for shape in shapes {
        assert_eq!(shape["n_vertices"], 900, "{shape}");
        assert!(
            shape["repairs"]
                .as_str()
                .unwrap()
                .contains("decimated from"),
            "{shape}"
        );
    }
    let err = run_err(
        "name = \"x\"\n[dataset]\nkind = \"generated\"\nn_poses = 1\n[preprocess]\ndecimate = 3\n[[methods]]\nkind = \"d2\"\n",
    );
    assert!(
        err.contains("decimate = 3") && err.contains("shape ") && err.contains("at least 4"),
        "{err}"
    );
}

#[test]
fn inspect_reports_meshes_and_errors() {
    let dir = temp_dir("e2e", "inspect");
    std::fs::write(
        dir.join("ok.off"),
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("bad.off"),
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
    )
    .unwrap();
    // Two triangles that run along their shared edge 0-1 the same way.
    std::fs::write(
        dir.join("turned.off"),
        "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n3 0 1 2\n3 0 1 3\n",
    )
    .unwrap();
    let output = tisim(&["inspect", "ok.off", "turned.off", "bad.off"], &dir);
    assert!(!output.status.success(), "a broken file makes inspect fail");
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(
        text.contains("1 triangles") && text.contains("area:"),
        "{text}"
    );
    assert!(
        text.contains("orientation: 0 misoriented edges")
            && text.contains("orientation: 1 misoriented edges"),
        "{text}"
    );
    assert!(
        text.contains("bad.off:6: face 0 references vertex 7"),
        "{text}"
    );
}

#[test]
fn weld_writes_a_mesh_and_its_report() {
    let Some(path) = testdata::tosca("weld_writes_a_mesh_and_its_report", "cat2") else {
        return;
    };
    let dir = temp_dir("e2e", "weld");
    let out = dir.join("cat2-welded.off");
    let output = tisim(
        &["weld", path.to_str().unwrap(), out.to_str().unwrap()],
        &dir,
    );
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("cat2-welded.weld.json")).unwrap()).unwrap();
    assert_eq!(report["pairs"].as_array().unwrap().len(), 2);
    let (welded, _) = mesh::read_mesh(&out, &mesh::RepairOptions::none()).unwrap();
    let (original, _) = mesh::read_mesh(&path, &mesh::RepairOptions::none()).unwrap();
    assert_eq!(welded.positions(), original.positions());
    assert_eq!(welded.n_triangles(), original.n_triangles() + 4);
}

#[test]
fn a_failing_method_is_reported_and_the_others_are_written() {
    let dir = temp_dir("e2e", "failing");
    let config = r#"
name = "failing"
[dataset]
kind = "generated"
n_poses = 2
grid_step = 0.08
[[methods]]
kind = "d2"
n_samples = 256
n_pairs = 5000
[[methods]]
kind = "shape-dna"
name = "too-many"
n_eigenvalues = 1000000
[output]
formats = ["png"]
method_plots = false
"#;
    std::fs::write(dir.join("failing.toml"), config).unwrap();
    let output = tisim(&["run", "failing.toml", "--results", "out", "-q"], &dir);
    assert!(!output.status.success(), "a failed method fails the run");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("too-many") && stderr.contains("eigenvalues asked for a mesh"),
        "{stderr}"
    );
    let folder = dir.join("out/failing");
    let summary = std::fs::read_to_string(folder.join("summary.csv")).unwrap();
    assert!(summary.lines().any(|l| l.starts_with("d2,")), "{summary}");
    assert!(!summary.contains("too-many"), "{summary}");
    // method_plots = false: the ROC curves, no per-method maps.
    assert!(folder.join("roc.png").is_file());
    assert!(!folder.join("mds-d2.png").exists() && !folder.join("heatmap-d2.png").exists());
    let report = std::fs::read_to_string(folder.join("report.md")).unwrap();
    assert!(
        report.contains("roc.png") && !report.contains("mds-d2"),
        "{report}"
    );
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("manifest.json")).unwrap())
            .unwrap();
    assert_eq!(manifest["failed_methods"][0]["name"], "too-many");
    let md = std::fs::read_to_string(folder.join("summary.md")).unwrap();
    assert!(md.contains("too-many failed"), "{md}");
}

#[test]
fn pareto_writes_the_frontiers_and_morphs_of_named_pairs() {
    let dir = temp_dir("e2e", "pareto");
    std::fs::write(dir.join("tiny.toml"), TINY).unwrap();
    let output = tisim(
        &[
            "pareto",
            "tiny.toml",
            "--pairs",
            "biped-0:biped-1,biped-0:quadruped-0",
            "--results",
            "out",
            "-q",
        ],
        &dir,
    );
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let folder = dir.join("out/tiny/pareto");
    for file in [
        "frontier.csv",
        "pareto.md",
        "frontier.png",
        "morph-biped-0-biped-1.png",
        "morph-biped-0-quadruped-0.png",
        "morphs/biped-0-biped-1/model.off",
        "morphs/biped-0-biped-1/lambda-00.off",
        "morphs/biped-0-quadruped-0/lambda-01.off",
    ] {
        assert!(folder.join(file).is_file(), "{file} is written");
    }
    // One row per pair and λ (TINY sweeps two), and the deformed probe keeps its 25 points.
    let csv = std::fs::read_to_string(folder.join("frontier.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 2, "{csv}");
    let (morph, _) = mesh::read_mesh(
        &folder.join("morphs/biped-0-biped-1/lambda-01.off"),
        &mesh::RepairOptions::none(),
    )
    .unwrap();
    assert_eq!(morph.n_vertices(), 25);
    let md = std::fs::read_to_string(folder.join("pareto.md")).unwrap();
    assert!(
        md.contains("| biped-0-biped-1 | biped-0-quadruped-0 |"),
        "{md}"
    );

    // `pareto` sweeps the three starts together (`joint::frontier`); a run sweeps each start
    // as a method of its own and keeps the cheaper at each λ. The distances agree. (The run
    // without the welded variants: a pair's records do not depend on the other shapes.)
    std::fs::write(
        dir.join("unwelded.toml"),
        TINY.replace("[welding]\nmax_gap = 0.1\n", ""),
    )
    .unwrap();
    tisim_ok(&["run", "unwelded.toml", "--results", "out", "-q"], &dir);
    let (names, directed) = read_csv(&dir.join("out/tiny/distances/joint.directed.csv"));
    let index = |name: &str| names.iter().position(|n| n == name).unwrap();
    for (probe, model) in [("biped-0", "biped-1"), ("biped-0", "quadruped-0")] {
        let label = format!("{probe}-{model},");
        let row = csv.lines().find(|l| l.starts_with(&label)).unwrap();
        let together: f64 = row.rsplit(',').next().unwrap().parse().unwrap();
        let apart = directed[index(probe)][index(model)];
        assert!(
            (together - apart).abs() <= 1e-9 * together,
            "{probe} to {model}: {together} with the starts swept together, {apart} start by start"
        );
    }

    // A second set of pairs beside the first, frontiers only.
    tisim_ok(
        &[
            "pareto",
            "tiny.toml",
            "--pairs",
            "biped-1:biped-0",
            "--label",
            "again",
            "--no-morphs",
            "--results",
            "out",
            "-q",
        ],
        &dir,
    );
    let again = dir.join("out/tiny/pareto-again");
    assert!(again.join("pareto.md").is_file() && again.join("frontier.png").is_file());
    assert!(!again.join("morphs").exists() && !again.join("morph-biped-1-biped-0.png").exists());
    assert!(folder.join("frontier.csv").is_file(), "the first set stays");

    let unknown = tisim(
        &[
            "pareto",
            "tiny.toml",
            "--pairs",
            "biped-0:nobody",
            "--results",
            "out",
            "-q",
        ],
        &dir,
    );
    let stderr = String::from_utf8_lossy(&unknown.stderr);
    assert!(!unknown.status.success());
    assert!(
        stderr.contains("no shape named 'nobody'") && stderr.contains("biped-1"),
        "{stderr}"
    );
}
