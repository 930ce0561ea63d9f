//! The repository stands alone: a clone with nothing beside it has every fixture it needs (issue 14).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test fails loudly on bad data

use rummage_tests::{fixtures, tree_files, workspace_root};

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
