//! No input aborts a run: awkward shapes (tiny, flat, of two components, with coincident
//! points, with needle triangles; `tests/fixtures/awkward/`, made by
//! `scripts/golden_fixtures.py`) go through every method beside three ordinary ones. Each method
//! either writes its matrix or fails with a message that names the shape; none panics, and the
//! others' results are written. Each run prints which methods failed and why.

#![allow(clippy::print_stderr)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

/// Every method kind, small, as in `golden.toml`.
const METHODS: &str = r#"
[[methods]]
kind = "d2"
n_samples = 300
n_pairs = 5000
[[methods]]
kind = "d2"
name = "d2-fps"
sampling = "farthest-point"
n_samples = 100
n_pairs = 5000
[[methods]]
kind = "icp"
n_samples = 100
[[methods]]
kind = "shape-dna"
n_eigenvalues = 8
[[methods]]
kind = "shape-dna"
name = "shape-dna-sampled"
sampling = "sample-mesh"
n_samples = 120
n_eigenvalues = 8
[[methods]]
kind = "gmds"
n_samples = 120
n_probe = 20
[[methods]]
kind = "joint"
n_samples = 120
n_probe = 20
lambdas = [0.1, 1.0, 10.0]
init = ["icp", "gmds"]
[[methods]]
kind = "joint"
name = "joint-from-icp"
n_samples = 120
n_probe = 20
lambdas = [0.1, 1.0, 10.0]
init = ["icp"]
[output]
plots = false
"#;

const NAMES: [&str; 8] = [
    "d2",
    "d2-fps",
    "icp",
    "shape-dna",
    "shape-dna-sampled",
    "gmds",
    "joint",
    "joint-from-icp",
];

/// Runs every method on `awkward` and three fixed shapes (two of one class); the names of the methods that
/// failed, each with its reason.
fn run(awkward: &str) -> Vec<(String, String)> {
    let dir = std::env::temp_dir().join(format!("tisim-awkward-{awkward}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let config = format!(
        "name = \"{awkward}\"\n[dataset]\nkind = \"files\"\n[[dataset.sources]]\nglob = \"golden/blob0.off\"\n[[dataset.sources]]\nglob = \"golden/blob1.off\"\n[[dataset.sources]]\nglob = \"golden/bean0.off\"\n[[dataset.sources]]\nglob = \"awkward/{awkward}.off\"\n[preprocess]\nscale = \"unit-area\"\n[welding]\nshapes = [\"{awkward}\"]\nmax_gap = 0.3\n{METHODS}"
    );
    let path = dir.join("config.toml");
    std::fs::write(&path, config).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_tisim"))
        .args(["run", "-q", "--results"])
        .arg(dir.join("out"))
        .arg("--data-dir")
        .arg(fixtures())
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !stderr.contains("panicked"),
        "{awkward}: a panic reached the run:\n{stderr}"
    );
    let folder = dir.join("out").join(awkward);
    let manifest = common::manifest(&folder);
    let failed: Vec<(String, String)> = manifest["failed_methods"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|m| {
                    (
                        m["name"].as_str().unwrap().to_string(),
                        m["error"].as_str().unwrap_or_default().to_string(),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    assert_eq!(
        output.status.success(),
        failed.is_empty(),
        "{awkward}: the exit status says whether a method failed:\n{stderr}"
    );
    let summary = std::fs::read_to_string(folder.join("summary.csv")).unwrap_or_default();
    for name in NAMES {
        match failed.iter().find(|(n, _)| n == name) {
            Some((_, reason)) => {
                assert!(
                    reason.contains(awkward) && stderr.contains(reason.as_str()),
                    "{awkward}: {name} failed without naming the shape: {reason}"
                );
                assert!(!folder.join(format!("distances/{name}.csv")).exists());
            }
            None => {
                assert!(
                    summary.lines().any(|l| l.starts_with(&format!("{name},"))),
                    "{awkward}: {name} neither failed nor wrote its row:\n{summary}\n{stderr}"
                );
                assert!(folder.join(format!("distances/{name}.csv")).is_file());
            }
        }
    }
    eprintln!("{awkward}: failed {failed:?}");
    failed
}

#[test]
fn two_components_are_sampled_whole_or_refused_by_name() {
    let failed = run("two-spheres");
    let names: Vec<&str> = failed.iter().map(|(n, _)| n.as_str()).collect();
    // Methods on points in space see both spheres; the full mesh's spectrum is both's.
    for seen in ["d2", "d2-fps", "icp", "shape-dna"] {
        assert!(!names.contains(&seen), "{seen}: {failed:?}");
    }
    // Intrinsic methods on a sample mesh refuse, naming the components and the fix.
    for refused in ["shape-dna-sampled", "gmds", "joint-from-icp"] {
        let (_, reason) = failed.iter().find(|(n, _)| n == refused).unwrap();
        assert!(
            reason.contains("2 components (area shares 50.0%, 50.0%)")
                && reason.contains("components = \"keep-largest\""),
            "{refused}: {reason}"
        );
    }
    // A joint distance started from GMDS fails with it, and says why.
    let (_, reason) = failed.iter().find(|(n, _)| n == "joint").unwrap();
    assert!(
        reason.contains("it needs gmds (gmds: two-spheres: it has 2 components"),
        "{reason}"
    );
}

#[test]
fn tiny_flat_coincident_and_needle_shapes_abort_nothing() {
    for awkward in ["tiny", "flat", "coincident", "needle"] {
        run(awkward);
    }
}
