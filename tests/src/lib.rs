//! Helpers shared by Rummage's end-to-end and architecture tests.

use std::path::{Path, PathBuf};

/// The workspace root (the folder holding the top-level `Cargo.toml`). Read at run time
/// (cargo sets `CARGO_MANIFEST_DIR` for tests), so a build shared between checkouts never
/// points at another checkout.
pub fn workspace_root() -> PathBuf {
    let manifest = std::env::var_os("CARGO_MANIFEST_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    manifest
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from(".."))
}

/// The fixtures committed with the repository (`fixtures/`).
pub fn fixtures() -> PathBuf {
    workspace_root().join("fixtures")
}

/// Every JSON example of docs/protocol.md with the message it is labelled with (the
/// `<!-- Label -->` comment before its fenced block), in document order.
pub fn protocol_examples() -> Vec<(String, String)> {
    let path = workspace_root().join("docs/protocol.md");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut examples = Vec::new();
    let mut rest = text.as_str();
    while let Some(start) = rest.find("<!-- ") {
        let after = &rest[start + 5..];
        let Some(label_end) = after.find(" -->") else {
            panic!("an unclosed label comment in docs/protocol.md");
        };
        let label = &after[..label_end];
        let body = &after[label_end..];
        let Some(open) = body.find("```json\n").map(|o| o + 8) else {
            panic!("label {label} has no JSON block after it");
        };
        let Some(close) = body[open..].find("```") else {
            panic!("the JSON block of {label} is not closed");
        };
        examples.push((label.to_string(), body[open..open + close].to_string()));
        rest = &body[open + close..];
    }
    examples
}

/// Folders no walk of the tree enters: version control, build output, Python caches.
const SKIPPED_DIRS: [&str; 4] = [".git", "target", "__pycache__", ".venv"];

/// Every file under `dir`, recursively, sorted, but in [`SKIPPED_DIRS`].
pub fn tree_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                if !SKIPPED_DIRS.iter().any(|s| entry.file_name() == *s) {
                    stack.push(path);
                }
            } else {
                found.push(path);
            }
        }
    }
    found.sort();
    found
}

/// Every `.rs` file under `dir`, recursively, sorted.
pub fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = tree_files(dir);
    found.retain(|p| p.extension().is_some_and(|e| e == "rs"));
    found
}

pub mod daemon;

/// The `--json` summary (the last line) of a `rummage demo` run that must have succeeded,
/// and its whole output.
#[allow(clippy::unwrap_used, clippy::expect_used)] // a test helper: fail loudly
pub fn demo_summary(output: &std::process::Output) -> (serde_json::Value, String) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "demo failed: {stderr}");
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let line = serde_json::from_str(stdout.lines().last().expect("a summary line")).expect("JSON");
    (line, stdout)
}
