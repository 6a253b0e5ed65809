//! What a run survives: being killed (twice, at different moments) and resumed, and a damaged
//! cache (each kind of entry truncated, emptied or bit-flipped). In every case the distance
//! files come out byte for byte as from an undisturbed run.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{distance_files, manifest, temp_dir, tisim_command};

fn tisim(dir: &Path, args: &[&str]) -> Command {
    let mut command = tisim_command(dir, args);
    command.stdout(Stdio::null());
    command
}

/// ICP from many starts on 1000 samples: slow enough per pair that a run can be killed
/// part-way through its comparisons.
const SLOW: &str = r#"
name = "slow"
seed = 5
[dataset]
kind = "generated"
n_poses = 2
grid_step = 0.06
[preprocess]
scale = "unit-area"
[welding]
max_gap = 0.1
[[methods]]
kind = "icp"
n_samples = 1000
extra_rotations = 12
[output]
plots = false
"#;

/// The records in a checkpoint (its lines after the header).
fn checkpoint_records(path: &Path) -> usize {
    std::fs::read_to_string(path)
        .map(|t| t.lines().count().saturating_sub(1))
        .unwrap_or(0)
}

/// Starts a run and kills it (SIGKILL) once its checkpoint holds at least `records` records.
/// Returns false if the run finished first.
fn kill_when(dir: &Path, checkpoint: &Path, records: usize) -> bool {
    let mut child = tisim(dir, &["run", "slow.toml", "--results", "killed", "-q"])
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(600);
    loop {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        if checkpoint_records(checkpoint) >= records {
            child.kill().unwrap();
            child.wait().unwrap();
            return true;
        }
        assert!(Instant::now() < deadline, "the run made no progress");
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn a_run_killed_twice_resumes_to_the_same_files() {
    let dir = temp_dir("resume", "kill");
    std::fs::write(dir.join("slow.toml"), SLOW).unwrap();
    run_ok(&dir, &["run", "slow.toml", "--results", "whole", "-q"]);
    let whole = dir.join("whole/slow");
    let total = manifest(&whole)["methods"][0]["pairs"]["total"]
        .as_u64()
        .unwrap() as usize;

    let checkpoint = dir.join("killed/slow/partial/icp.pairs");
    assert!(
        kill_when(&dir, &checkpoint, total / 5),
        "killed in the first fifth"
    );
    let after_first = checkpoint_records(&checkpoint);
    assert!(after_first < total);
    assert!(
        kill_when(&dir, &checkpoint, after_first + total / 4),
        "killed again later"
    );
    let after_second = checkpoint_records(&checkpoint);
    assert!(after_second > after_first && after_second < total);
    let status = tisim_command(&dir, &["status", "slow.toml", "--results", "killed"])
        .output()
        .unwrap();
    let status = String::from_utf8_lossy(&status.stdout);
    // The kill may tear the last line, which neither status nor the resume counts.
    assert!(
        [after_second, after_second - 1]
            .iter()
            .any(|k| status.contains(&format!(", {k} in the checkpoints of runs"))),
        "status counts the killed run's checkpoint ({after_second} records):\n{status}"
    );

    run_ok(&dir, &["run", "slow.toml", "--results", "killed", "-q"]);
    let killed = dir.join("killed/slow");
    assert_eq!(distance_files(&killed), distance_files(&whole));
    let pairs = &manifest(&killed)["methods"][0]["pairs"];
    let resumed = pairs["resumed"].as_u64().unwrap() as usize;
    let computed = pairs["computed"].as_u64().unwrap() as usize;
    // A torn last line is dropped, so at most one record of the second kill is lost.
    assert!(
        resumed + 1 >= after_second && resumed <= after_second,
        "{resumed}"
    );
    assert_eq!(resumed + computed, total, "pairs, not matrix entries");
    assert_eq!(
        manifest(&killed)["methods"][0]["non_converged"],
        manifest(&whole)["methods"][0]["non_converged"],
        "non-converged counts survive the resume"
    );
    assert!(!killed.join("partial").exists());
}

/// Runs tisim to the end and checks that it succeeded; its standard error.
fn run_ok(dir: &Path, args: &[&str]) -> String {
    let output = tisim(dir, args).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).to_string();
    assert!(output.status.success(), "{stderr}");
    stderr
}

/// Runs `config` in `dir` on the shapes of `dir/data`, results in `dir/out`; its standard error.
fn run_config(dir: &Path, config: &str) -> String {
    run_ok(
        dir,
        &[
            "run",
            config,
            "--results",
            "out",
            "--data-dir",
            "data",
            "-q",
        ],
    )
}

/// Every kind of cache entry: meshes read from files, weld records, farthest-point samples,
/// D2 histograms, ICP samples, spectra, pair records. GMDS searches few starts: these tests
/// are about the entries, and the damage test recomputes every pair 12 times (its GMDS pairs
/// took 1.6 s a run with the default search, 0.6 s with this one).
const CACHED: &str = r#"
name = "cached"
seed = 2
[dataset]
kind = "files"
[[dataset.sources]]
glob = "*.off"
[preprocess]
components = "keep-largest"
[welding]
max_gap = 0.1
[[methods]]
kind = "d2"
n_samples = 256
n_pairs = 5000
[[methods]]
kind = "d2"
name = "d2-fps"
sampling = "farthest-point"
n_samples = 80
n_pairs = 5000
[[methods]]
kind = "icp"
n_samples = 80
[[methods]]
kind = "shape-dna"
n_eigenvalues = 6
[[methods]]
kind = "shape-dna"
name = "shape-dna-60"
sampling = "sample-mesh"
n_samples = 60
n_eigenvalues = 6
[[methods]]
kind = "gmds"
n_samples = 60
n_probe = 15
n_starts = 1
n_assignments = 4
n_searched = 16
[[methods]]
kind = "joint"
n_samples = 60
n_probe = 15
lambdas = [1.0]
init = ["icp", "gmds"]
[output]
plots = false
"#;

fn copy_dir(from: &Path, to: &Path) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_dir(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap();
        }
    }
}

/// The generated world (two poses per class) as OFF files in `data`.
fn write_generated_files(data: &Path) {
    std::fs::create_dir_all(data).unwrap();
    let shapes = datasets::generate(&datasets::SyntheticParams {
        n_poses: 2,
        grid_step: 0.08,
        ..datasets::SyntheticParams::default()
    });
    for shape in &shapes {
        mesh::write_mesh(&shape.mesh, &data.join(format!("{}.off", shape.name))).unwrap();
    }
}

/// The rows of a distance CSV (after the header), without the name column.
fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').skip(1).map(String::from).collect())
        .collect()
}

/// A run on a subset of a finished run's shapes (the originals without their welded variants)
/// computes no pair: every record comes from the larger run, and every matrix is its block.
#[test]
fn a_subset_takes_its_pairs_from_a_run_of_more_shapes() {
    let dir = temp_dir("resume", "subset");
    write_generated_files(&dir.join("data"));
    std::fs::write(dir.join("cached.toml"), CACHED).unwrap();
    let subset = CACHED
        .replace("name = \"cached\"", "name = \"subset\"")
        .replace("[welding]\nmax_gap = 0.1\n", "");
    std::fs::write(dir.join("subset.toml"), subset).unwrap();
    run_config(&dir, "cached.toml");
    run_config(&dir, "subset.toml");
    let (whole, part) = (dir.join("out/cached"), dir.join("out/subset"));
    let n_part = manifest(&part)["shapes"].as_array().unwrap().len();
    assert!(n_part < manifest(&whole)["shapes"].as_array().unwrap().len());
    for method in manifest(&part)["methods"].as_array().unwrap() {
        let pairs = &method["pairs"];
        assert_eq!(pairs["computed"], 0, "{method}");
        assert_eq!(pairs["from_other_sets"], pairs["total"], "{method}");
    }
    let files: Vec<String> = distance_files(&part).into_iter().map(|(f, _)| f).collect();
    assert!(files.len() >= 7, "{files:?}");
    for file in files.iter().filter(|f| f.ends_with(".csv")) {
        let (a, b) = (
            csv_rows(&whole.join("distances").join(file)),
            csv_rows(&part.join("distances").join(file)),
        );
        for (i, row) in b.iter().enumerate() {
            assert_eq!(row[..], a[i][..n_part], "{file}, row {i}");
        }
    }
}

#[test]
fn every_kind_of_damaged_cache_entry_is_recomputed() {
    let dir = temp_dir("resume", "damage");
    write_generated_files(&dir.join("data"));
    std::fs::write(dir.join("cached.toml"), CACHED).unwrap();
    let run = |dir: &Path| run_config(dir, "cached.toml");
    assert_eq!(run(&dir), "", "a clean first run warns of nothing");
    let folder = dir.join("out/cached");
    let expected = distance_files(&folder);
    assert!(
        manifest(&folder)["shapes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|s| s["welded"] == true)
    );
    let pristine = dir.join("pristine-cache");
    copy_dir(&dir.join("out/cache"), &pristine);

    let mut kinds: Vec<String> = std::fs::read_dir(&pristine)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    kinds.sort();
    assert_eq!(
        kinds,
        [
            "d2",
            "describe-costs",
            "farthest-point",
            "icp-samples",
            "joint-shape",
            "mesh",
            "pair-costs",
            "pairs",
            "pairs-index",
            "pairs-shapes",
            "sampled-surface",
            "shape-dna",
            "weld",
            "weld-shortening"
        ],
        "the kinds this test damages"
    );
    for kind in &kinds {
        copy_dir(&pristine, &dir.join("out/cache"));
        // Without what is computed from them, the damaged entries are needed again: finished
        // pair records come from descriptions, and ICP's and D2's samples from the
        // farthest-point entries.
        let derived: &[&str] = match kind.as_str() {
            "pairs" | "pairs-index" | "pairs-shapes" | "describe-costs" | "pair-costs" => &[],
            "farthest-point" => &["pairs", "d2", "icp-samples"],
            _ => &["pairs"],
        };
        for derived in derived {
            std::fs::remove_dir_all(dir.join("out/cache").join(derived)).unwrap();
        }
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir.join("out/cache").join(kind))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        // Each entry damaged one of three ways, in turn.
        for (k, entry) in entries.iter().enumerate() {
            let mut bytes = std::fs::read(entry).unwrap();
            match k % 3 {
                0 => bytes.truncate(bytes.len() / 2),
                1 => bytes.clear(),
                _ => {
                    let at = bytes.len() - 1 - (bytes.len() / 3);
                    bytes[at] ^= 0x10;
                    bytes[at / 2] ^= 0x01;
                }
            }
            std::fs::write(entry, bytes).unwrap();
        }
        let stderr = run(&dir);
        // A cost that no stage recomputes is forgotten: the run says its cost is unknown.
        let costs = kind.ends_with("-costs");
        let says = if costs { "forgetting" } else { "recomputing" };
        let warnings = stderr
            .lines()
            .filter(|l| l.contains(&format!("cache entry {kind}/")) && l.contains(says))
            .count();
        assert_eq!(warnings, entries.len(), "{kind}: {stderr}");
        if costs {
            let part = if kind == "pair-costs" {
                "pairs"
            } else {
                "describe"
            };
            let methods = manifest(&folder)["methods"].as_array().unwrap().clone();
            let unknown =
                |m: &serde_json::Value| m["cost"][part]["known"] != m["cost"][part]["items"];
            assert!(methods.iter().any(unknown), "{kind}: {methods:?}");
        }
        assert_eq!(
            manifest(&folder)["cache_damaged"].as_array().unwrap().len(),
            entries.len(),
            "{kind}"
        );
        assert_eq!(
            distance_files(&folder),
            expected,
            "{kind}: distances changed"
        );
        // The recomputed entries are sound again.
        assert_eq!(
            run(&dir),
            "",
            "{kind}: the rerun after the repair warns of nothing"
        );
    }
}

/// A joint method's starts are cached one by one: a start added to a config computes that
/// start's sweeps only, and reads the others' from the run that had them.
#[test]
fn a_start_added_to_the_joint_method_computes_that_start_only() {
    let dir = temp_dir("resume", "starts");
    write_generated_files(&dir.join("data"));
    let both = "init = [\"icp\", \"gmds\"]";
    assert!(CACHED.contains(both));
    std::fs::write(
        dir.join("icp.toml"),
        CACHED
            .replace("name = \"cached\"", "name = \"icp-start\"")
            .replace(both, "init = [\"icp\"]"),
    )
    .unwrap();
    std::fs::write(dir.join("both.toml"), CACHED).unwrap();
    run_config(&dir, "icp.toml");
    run_config(&dir, "both.toml");
    let joint = |run: &str| {
        manifest(&dir.join("out").join(run))["methods"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["name"] == "joint")
            .unwrap()["pairs"]
            .clone()
    };
    let (alone, added) = (joint("icp-start"), joint("cached"));
    let pairs = alone["total"].as_u64().unwrap();
    assert_eq!(alone["computed"], pairs);
    // Counted once per start: the ICP start's pairs from the cache, the GMDS start's computed.
    assert_eq!(added["total"], 2 * pairs, "{added}");
    assert_eq!(added["from_cache"], pairs, "{added}");
    assert_eq!(added["computed"], pairs, "{added}");
}
