//! The dependency rules of ARCHITECTURE.md, checked against `cargo metadata`: each workspace
//! crate may depend only on the workspace crates listed for it, and only the front ends (the
//! binary and the Python bindings) may use the crates of the outer layer (configs, plots,
//! progress bars, the command line).

use std::collections::BTreeMap;
use std::process::Command;

/// Workspace crate -> the workspace crates it may depend on (normal and build dependencies).
const ALLOWED: &[(&str, &[&str])] = &[
    ("mesh", &[]),
    ("geodesic", &["mesh"]),
    ("datasets", &["mesh", "geodesic"]),
    ("eval", &[]),
    ("descriptors", &["mesh"]),
    ("icp", &["mesh"]),
    ("gmds", &["mesh", "geodesic"]),
    ("joint", &["mesh"]),
    ("testdata", &[]),
    (
        "tisim",
        &[
            "mesh",
            "geodesic",
            "datasets",
            "descriptors",
            "eval",
            "icp",
            "gmds",
            "joint",
        ],
    ),
    (
        "tisim-python",
        &["tisim", "mesh", "geodesic", "gmds", "descriptors", "eval"],
    ),
];

/// The front ends, the crates allowed the outer layer's dependencies: the runner (the binary)
/// and the Python bindings, which reach the runner's methods through its `api` module.
const FRONT_ENDS: &[&str] = &["tisim", "tisim-python"];

/// External crates that belong to the front ends alone.
const FRONT_END_ONLY: &[&str] = &[
    "clap",
    "indicatif",
    "plotters",
    "toml",
    "anyhow",
    "serde_json",
];

#[test]
fn workspace_dependencies_follow_architecture_md() {
    let output = Command::new(env!("CARGO"))
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let metadata: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let packages = metadata["packages"].as_array().unwrap();
    let workspace: Vec<&str> = packages
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    let allowed: BTreeMap<&str, &[&str]> = ALLOWED.iter().copied().collect();

    for package in packages {
        let name = package["name"].as_str().unwrap();
        let Some(&may_use) = allowed.get(name) else {
            panic!("crate '{name}' is not in ARCHITECTURE.md's rules: add it there and here");
        };
        for dep in package["dependencies"].as_array().unwrap() {
            let dep_name = dep["name"].as_str().unwrap();
            if dep["kind"].as_str() == Some("dev") {
                continue; // tests may use anything
            }
            if workspace.contains(&dep_name) {
                assert!(
                    may_use.contains(&dep_name),
                    "'{name}' must not depend on '{dep_name}'"
                );
            }
            assert!(
                FRONT_ENDS.contains(&name) || !FRONT_END_ONLY.contains(&dep_name),
                "'{name}' is a library crate and must not depend on '{dep_name}'"
            );
        }
    }
}
