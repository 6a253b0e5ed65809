//! Embeds the git revision the runner is built from, and whether its code differed from that
//! revision, so that `tisim --version`, every manifest and `tisim.__version__` name the code
//! that made a result (not the repository a run happens to start in).
//!
//! The revision is this workspace's own: a tisim built from a source tree without git, or
//! inside another project's repository (vendored), records `unknown`. "The code" is what is
//! compiled into the runner and the Python module: the crates, the runner, the bindings'
//! Rust and the Cargo files; a changed README or config does not mark a build as modified.

#![allow(clippy::print_stdout)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The workspace's folders and files whose content is compiled in.
const CODE: [&str; 6] = [
    "crates",
    "experiments",
    "python/src",
    "python/Cargo.toml",
    "Cargo.toml",
    "Cargo.lock",
];

fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let output = Command::new("git")
        .args(args)
        .current_dir(dir)
        // `git status` would otherwise refresh the index it reads, and a newer index would
        // rerun this script (and rebuild the runner) at every build.
        .env("GIT_OPTIONAL_LOCKS", "0")
        .output()
        .ok()?;
    output
        .status
        .success()
        .then(|| String::from_utf8_lossy(&output.stdout).trim().to_string())
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let workspace = manifest
        .parent()
        .expect("the runner is a folder of the workspace");
    for path in CODE {
        println!("cargo:rerun-if-changed={}", workspace.join(path).display());
    }
    let ours = git(workspace, &["rev-parse", "--show-toplevel"])
        .and_then(|top| std::fs::canonicalize(top).ok())
        .is_some_and(|top| std::fs::canonicalize(workspace).is_ok_and(|w| w == top));
    let (revision, modified) = if ours {
        // A commit, a checkout or a change to the index reruns this script.
        for (flag, files) in [
            ("--git-dir", &["HEAD", "index"][..]),
            (
                "--git-common-dir",
                &["packed-refs", "refs/heads", "refs/tags"][..],
            ),
        ] {
            if let Some(dir) = git(workspace, &["rev-parse", flag]) {
                for file in files {
                    let path = workspace.join(&dir).join(file);
                    println!("cargo:rerun-if-changed={}", path.display());
                }
            }
        }
        let revision = git(workspace, &["rev-parse", "HEAD"]);
        let status = git(
            workspace,
            &[&["status", "--porcelain", "--"][..], &CODE[..]].concat(),
        );
        let modified = match status {
            Some(status) => (!status.is_empty()).to_string(),
            None => "unknown".to_string(),
        };
        (revision.unwrap_or_else(|| "unknown".into()), modified)
    } else {
        ("unknown".to_string(), "unknown".to_string())
    };
    let version = std::env::var("CARGO_PKG_VERSION").expect("set by cargo");
    let long = match (revision.as_str(), modified.as_str()) {
        ("unknown", _) => format!("{version} (git revision unknown)"),
        (revision, "false") => format!("{version} (git {revision})"),
        (revision, "true") => format!("{version} (git {revision}, with uncommitted changes)"),
        (revision, _) => format!("{version} (git {revision}, changes unknown)"),
    };
    println!("cargo:rustc-env=TISIM_GIT_REVISION={revision}");
    println!("cargo:rustc-env=TISIM_GIT_MODIFIED={modified}");
    println!("cargo:rustc-env=TISIM_LONG_VERSION={long}");
}
