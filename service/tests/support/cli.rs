//! What the command-line tests share: the fixtures, the binary, and the bad-input check.

use std::path::PathBuf;
use std::process::{Command, Output};

/// A file of `fixtures/real` (committed with the repository), as a path string.
pub fn fixture(name: &str) -> String {
    let root = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| env!("CARGO_MANIFEST_DIR").into());
    let path = PathBuf::from(root).join("../fixtures/real").join(name);
    assert!(path.exists(), "fixture {} is missing", path.display());
    path.to_string_lossy().into_owned()
}

/// Runs `rummage` with `args`.
pub fn rummage(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rummage"))
        .args(args)
        .output()
        .expect("the rummage binary runs")
}

/// Asserts that `args` fail with exit code 2 and one line on stderr containing `needle`.
pub fn assert_bad_input(args: &[&str], needle: &str) {
    let out = rummage(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    assert!(stderr.contains(needle), "{args:?}: `{stderr}` lacks `{needle}`");
}
