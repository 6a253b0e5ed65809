//! Test support: finds the real shape data (TOSCA, Sumner) for tests that need it.
//!
//! The data directory is `$TISIM_DATA_DIR`, or else `../shared/data` beside the workspace.
//! Where it is absent a test skips with a message saying so, unless `$TISIM_REQUIRE_DATA` is
//! set (CI sets it), in which case the absence is a failure. This is the one crate besides the
//! binary that reads environment variables; only tests depend on it.

#![allow(clippy::print_stderr)]

use std::path::PathBuf;

/// The data directory, or `None` (after saying why on stderr) when the test should skip.
///
/// # Panics
/// When the data is absent and `$TISIM_REQUIRE_DATA` is set: in CI a skipped data test is a
/// failure.
pub fn data_dir(test: &str) -> Option<PathBuf> {
    let candidate = match std::env::var_os("TISIM_DATA_DIR") {
        Some(dir) => PathBuf::from(dir),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"),
    };
    if candidate.join("tosca").is_dir() {
        return Some(candidate);
    }
    assert!(
        std::env::var_os("TISIM_REQUIRE_DATA").is_none(),
        "{test}: the shape data is required (TISIM_REQUIRE_DATA is set) but {} has no tosca/ folder",
        candidate.display()
    );
    eprintln!(
        "skipped {test}: no shape data at {} (set TISIM_DATA_DIR to the folder holding tosca/ and sumner/)",
        candidate.display()
    );
    None
}

/// A TOSCA mesh by name (`"david0"`), or `None` when the data is absent (see [`data_dir`]).
pub fn tosca(test: &str, name: &str) -> Option<PathBuf> {
    data_dir(test).map(|d| d.join("tosca").join(format!("{name}.off")))
}
