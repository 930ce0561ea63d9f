//! The repository stands alone: a clone with nothing beside it has every fixture it needs (issue 14).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test fails loudly on bad data

use std::path::{Path, PathBuf};

use rummage_tests::{fixtures, workspace_root};

/// Every file of the working tree but `.git` and build output, recursively, sorted.
fn tree_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            let name = entry.file_name();
            if path.is_dir() {
                if name != ".git" && name != "target" && name != "__pycache__" && name != ".venv" {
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

#[test]
fn issue_14_nothing_names_the_folder_beside_the_clone() {
    // Spelled in pieces so that this file does not match itself.
    let needle = concat!("../", "shared");
    let mut offences = Vec::new();
    for file in tree_files(&workspace_root()) {
        let Ok(bytes) = std::fs::read(&file) else {
            continue;
        };
        let text = String::from_utf8_lossy(&bytes);
        for (n, line) in text.lines().enumerate() {
            if line.contains(needle) {
                offences.push(format!("{}:{}", file.display(), n + 1));
            }
        }
    }
    assert!(offences.is_empty(), "files name {needle}: {offences:#?}");
}

#[test]
fn issue_14_the_real_fixtures_and_their_notice_are_in_the_repository() {
    let real = fixtures().join("real");
    for name in ["floor_laptop_box.pcd", "table_mug_stereo.pcd", "NOTICE.md"] {
        let path = real.join(name);
        let len = std::fs::metadata(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .len();
        assert!(len > 1000, "{} is only {len} bytes", path.display());
    }
    let notice = std::fs::read_to_string(real.join("NOTICE.md")).unwrap();
    assert!(notice.contains("BSD-3-Clause"), "the NOTICE names the licence");
}
