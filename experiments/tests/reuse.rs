//! Records reused across runs of other shape lists are what a cold run would compute: a run
//! that lists the shapes in another order takes GMDS's records (each of which holds two
//! embeddings, one per direction) from an earlier run, and a joint distance started from them
//! must read each embedding the right way round. A run that adds a shape reads the others'
//! descriptions back before it describes the new one.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::distance_files;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tisim-reuse-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The four small fixed meshes of the cache-version test, two classes of two.
fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

/// A config of `shapes` (fixture names, in this order) with `methods`.
fn config(name: &str, shapes: &[&str], methods: &str) -> String {
    let mut text = format!(
        "name = \"{name}\"\n[dataset]\nkind = \"files\"\n[preprocess]\nscale = \"unit-area\"\n"
    );
    for shape in shapes {
        text.push_str(&format!(
            "[[dataset.sources]]\nglob = \"golden/{shape}.off\"\n"
        ));
    }
    text.push_str(methods);
    text.push_str("[output]\nplots = false\n");
    text
}

const GMDS: &str = "[[methods]]\nkind = \"gmds\"\nn_samples = 120\nn_probe = 20\n";
const JOINT: &str = "[[methods]]\nkind = \"joint\"\nn_samples = 120\nn_probe = 20\nlambdas = [0.1, 1.0, 10.0]\ninit = [\"gmds\"]\n";

/// Runs `config_file` quietly.
fn run(config_file: &Path, results: &Path) {
    run_with(config_file, results, &["-q"]);
}

/// Runs `config_file` with `flags` and returns its standard error (progress lines, since it is
/// not a terminal).
fn run_with(config_file: &Path, results: &Path, flags: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_tisim"))
        .arg("run")
        .args(flags)
        .arg("--results")
        .arg(results)
        .arg("--data-dir")
        .arg(fixtures())
        .arg(config_file)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "tisim run {}: {}",
        config_file.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn a_run_of_the_shapes_in_another_order_reuses_records_turned_round() {
    let dir = temp_dir("order");
    let first = dir.join("first.toml");
    let second = dir.join("second.toml");
    std::fs::write(
        &first,
        config("first", &["blob0", "blob1", "bean0", "bean1"], GMDS),
    )
    .unwrap();
    let second_text = config(
        "second",
        &["bean1", "bean0", "blob1", "blob0"],
        &format!("{GMDS}{JOINT}"),
    );
    std::fs::write(&second, &second_text).unwrap();

    // GMDS alone, then the shapes the other way round with a joint distance started from
    // GMDS, in one results folder: the second run takes every GMDS pair from the first.
    let warm = dir.join("warm");
    run(&first, &warm);
    run(&second, &warm);
    let manifest = common::manifest(&warm.join("second"));
    let gmds = &manifest["methods"][0];
    assert_eq!(gmds["name"], "gmds");
    assert_eq!(gmds["pairs"]["from_other_sets"], 6, "{gmds}");

    // The same config from a cold cache.
    let cold = dir.join("cold");
    run(&second, &cold);
    let (warm_files, cold_files) = (
        distance_files(&warm.join("second")),
        distance_files(&cold.join("second")),
    );
    assert!(warm_files.len() >= 4, "{warm_files:?}");
    for ((name, warm_bytes), (cold_name, cold_bytes)) in warm_files.iter().zip(&cold_files) {
        assert_eq!(name, cold_name);
        assert!(
            warm_bytes == cold_bytes,
            "{name} differs between the warm and the cold run:\nwarm:\n{}\ncold:\n{}",
            String::from_utf8_lossy(warm_bytes),
            String::from_utf8_lossy(cold_bytes)
        );
    }
}

/// A run that adds a shape reads the others' descriptions back before it describes the new
/// one, and says so, so that the describe stage's rate and ETA count only the shape it
/// describes (read back among the others, they made a GMDS stage's ETA a third of its time).
#[test]
fn a_run_that_adds_a_shape_reads_back_the_others_descriptions_first() {
    let dir = temp_dir("added");
    let first = dir.join("first.toml");
    let second = dir.join("second.toml");
    std::fs::write(&first, config("first", &["blob0", "blob1", "bean0"], GMDS)).unwrap();
    std::fs::write(
        &second,
        config("second", &["blob0", "blob1", "bean0", "bean1"], GMDS),
    )
    .unwrap();
    let results = dir.join("results");
    run(&first, &results);
    let progress = run_with(&second, &results, &[]);
    assert!(
        progress.contains("gmds describe: 3 of 4 done before"),
        "{progress}"
    );
    assert!(progress.contains("gmds describe: done, 4/4"), "{progress}");
}
