//! The architecture invariants of ARCHITECTURE.md, checked on the source tree.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test fails loudly on bad data

use rummage_tests::{rust_files, workspace_root};

fn code_lines(path: &std::path::Path) -> Vec<(usize, String)> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.lines()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.trim_start();
            !t.starts_with("//")
        })
        .map(|(i, l)| (i + 1, l.to_string()))
        .collect()
}

/// The engine (perception, world, planner) does no I/O and knows nothing of Zenoh or tokio.
#[test]
fn engine_does_no_io_and_knows_no_transport() {
    let root = workspace_root().join("service/src");
    let forbidden = [
        "zenoh",
        "tokio",
        "std::fs",
        "std::net",
        "std::io",
        "File::",
        "println!",
        "eprintln!",
    ];
    let mut offences = Vec::new();
    for layer in ["perception", "world", "planner"] {
        for file in rust_files(&root.join(layer)) {
            for (n, line) in code_lines(&file) {
                for word in forbidden {
                    if line.contains(word) {
                        offences.push(format!("{}:{n}: {word}", file.display()));
                    }
                }
            }
        }
    }
    assert!(offences.is_empty(), "engine reaches outside: {offences:#?}");
}

/// Only `schemas` derives serde; engine types are converted at the boundary.
#[test]
fn only_schemas_derives_serde() {
    let root = workspace_root();
    let mut offences = Vec::new();
    for krate in ["service", "client", "tests"] {
        for file in rust_files(&root.join(krate)) {
            for (n, line) in code_lines(&file) {
                // Spelled in pieces so that this line does not match itself.
                let (ser, de) = (concat!("Serial", "ize"), concat!("Deserial", "ize"));
                if line.contains("derive(") && (line.contains(ser) || line.contains(de)) {
                    offences.push(format!("{}:{n}", file.display()));
                }
            }
        }
    }
    assert!(
        offences.is_empty(),
        "serde derived outside schemas: {offences:#?}"
    );
}

/// Only `bus/` touches Zenoh.
#[test]
fn only_bus_touches_zenoh() {
    let root = workspace_root().join("service/src");
    let offences: Vec<String> = rust_files(&root)
        .into_iter()
        .filter(|f| !f.starts_with(root.join("bus")))
        .flat_map(|f| {
            code_lines(&f)
                .into_iter()
                .filter(|(_, l)| l.contains("zenoh::"))
                .map(move |(n, _)| format!("{}:{n}", f.display()))
        })
        .collect();
    assert!(offences.is_empty(), "zenoh used outside bus/: {offences:#?}");
}

/// A `mod.rs` holds only `mod` and `pub use` lines (and docs); every file opens with `//!`.
#[test]
fn module_files_are_tidy() {
    let root = workspace_root();
    let mut offences = Vec::new();
    for krate in ["schemas", "service", "client", "tests"] {
        for file in rust_files(&root.join(krate)) {
            if file.components().any(|c| c.as_os_str() == "target") {
                continue;
            }
            let text = std::fs::read_to_string(&file).unwrap_or_default();
            if !text.starts_with("//!") {
                offences.push(format!("{}: does not open with //!", file.display()));
            }
            if file.ends_with("mod.rs") {
                let code: String = code_lines(&file).into_iter().map(|(_, l)| l + "\n").collect();
                for statement in code.split(';') {
                    let mut t = statement.trim();
                    while t.starts_with("#[") {
                        t = t.find(']').map_or("", |i| t[i + 1..].trim_start());
                    }
                    let ok = t.is_empty()
                        || [
                            "mod ",
                            "pub mod ",
                            "pub use ",
                            "pub(crate) mod ",
                            "pub(crate) use ",
                        ]
                        .iter()
                        .any(|p| t.starts_with(p));
                    if !ok {
                        offences.push(format!("{}: `{t}` in a mod.rs", file.display()));
                    }
                }
            }
            let lines = text.lines().count();
            if lines >= 1000 {
                offences.push(format!("{}: {lines} lines (split before 1000)", file.display()));
            }
        }
    }
    assert!(offences.is_empty(), "{offences:#?}");
}
