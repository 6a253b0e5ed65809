//! The code this build of tisim is (`build.rs` embeds it): the version, the git revision and
//! whether the code differed from it. Every manifest records it, `tisim --version` prints it,
//! and the Python package gives it as `tisim.__version__`.

/// The crate's version (`0.1.0`).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit the build was made from (40 hex digits), or `unknown` for a build outside a
/// git checkout of tisim.
pub const GIT_REVISION: &str = env!("TISIM_GIT_REVISION");

/// Whether the compiled code (crates, runner, bindings, Cargo files) had changes that
/// [`GIT_REVISION`] does not hold; `None` when that is unknown.
pub fn git_modified() -> Option<bool> {
    env!("TISIM_GIT_MODIFIED").parse().ok()
}

/// `0.1.0 (git REVISION)`, with `, with uncommitted changes` where the code had some.
pub const LONG_VERSION: &str = env!("TISIM_LONG_VERSION");

/// The version as PEP 440 writes a build of a revision, for Python's `__version__`:
/// `0.1.0+git.REVISION`, `.modified` added where the code had uncommitted changes (and the
/// plain version where the revision is unknown).
pub fn pep440() -> String {
    match (GIT_REVISION, git_modified()) {
        ("unknown", _) => VERSION.to_string(),
        (revision, Some(false)) => format!("{VERSION}+git.{revision}"),
        (revision, Some(true)) => format!("{VERSION}+git.{revision}.modified"),
        (revision, None) => format!("{VERSION}+git.{revision}.unknown"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn versions_name_the_revision() {
        assert!(LONG_VERSION.starts_with(VERSION));
        if GIT_REVISION != "unknown" {
            assert_eq!(GIT_REVISION.len(), 40, "{GIT_REVISION}");
            assert!(GIT_REVISION.bytes().all(|b| b.is_ascii_hexdigit()));
            assert!(LONG_VERSION.contains(GIT_REVISION), "{LONG_VERSION}");
            assert!(pep440().starts_with(&format!("{VERSION}+git.{GIT_REVISION}")));
            assert!(git_modified().is_some());
        }
    }
}
