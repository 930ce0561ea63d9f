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

/// The engine (`rummage-engine`) does no I/O: no files, sockets or printing.
#[test]
fn engine_does_no_io_and_knows_no_transport() {
    let root = workspace_root().join("engine/src");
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
    for file in rust_files(&root) {
        for (n, line) in code_lines(&file) {
            for word in forbidden {
                if line.contains(word) {
                    offences.push(format!("{}:{n}: {word}", file.display()));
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
    for krate in ["engine", "service", "client", "tests"] {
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

/// Only `viz/` touches the Foxglove SDK, in the service; the engine never (issue 18).
#[test]
fn issue_18_only_viz_touches_foxglove() {
    let root = workspace_root();
    let viz = root.join("service/src/viz");
    let offences: Vec<String> = ["service/src", "engine/src", "schemas/src", "client/src"]
        .iter()
        .flat_map(|d| rust_files(&root.join(d)))
        .filter(|f| !f.starts_with(&viz))
        .flat_map(|f| {
            code_lines(&f)
                .into_iter()
                .filter(|(_, l)| l.contains("foxglove::"))
                .map(move |(n, _)| format!("{}:{n}", f.display()))
        })
        .collect();
    assert!(
        offences.is_empty(),
        "foxglove used outside service/src/viz: {offences:#?}"
    );
}

/// A `mod.rs` holds only `mod` and `pub use` lines (and docs); every file opens with `//!`.
#[test]
fn module_files_are_tidy() {
    let root = workspace_root();
    let mut offences = Vec::new();
    for krate in ["schemas", "engine", "service", "client", "tests"] {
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

/// The packages `rummage-engine` reaches through its normal dependencies (not dev or
/// build ones), from `cargo metadata`'s resolved graph.
fn engine_dependency_closure() -> Vec<String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let version = std::process::Command::new(rustc)
        .arg("-vV")
        .output()
        .expect("rustc runs");
    let version = String::from_utf8_lossy(&version.stdout).into_owned();
    let host = version
        .lines()
        .find_map(|l| l.strip_prefix("host: "))
        .expect("rustc names its host");
    // Resolved for this host only, so that no other platform's crates need downloading.
    let output = std::process::Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--locked", "--offline"])
        .args(["--filter-platform", host])
        .current_dir(workspace_root())
        .output()
        .expect("cargo metadata runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let nodes = meta["resolve"]["nodes"].as_array().unwrap();
    let name_of = |id: &str| -> String {
        meta["packages"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["id"] == id)
            .map(|p| p["name"].as_str().unwrap().to_string())
            .unwrap()
    };
    let engine = nodes
        .iter()
        .find(|n| name_of(n["id"].as_str().unwrap()) == "rummage-engine")
        .expect("rummage-engine is in the workspace");
    let mut seen = std::collections::BTreeSet::new();
    let mut stack = vec![engine["id"].as_str().unwrap().to_string()];
    while let Some(id) = stack.pop() {
        let node = nodes.iter().find(|n| n["id"] == id.as_str()).unwrap();
        for dep in node["deps"].as_array().unwrap() {
            let normal = dep["dep_kinds"]
                .as_array()
                .unwrap()
                .iter()
                .any(|k| k["kind"].is_null());
            let pkg = dep["pkg"].as_str().unwrap().to_string();
            if normal && seen.insert(pkg.clone()) {
                stack.push(pkg);
            }
        }
    }
    seen.iter().map(|id| name_of(id)).collect()
}

/// The engine's invariants as Cargo facts (issue 15): it depends, directly, on nothing but
/// the maths, randomness, parallel-loop, hashing and error crates, and reaches no transport, runtime,
/// serialisation, storage, command line or plotting crate at all.
#[test]
fn issue_15_the_engine_depends_on_no_io_crate() {
    let closure = engine_dependency_closure();
    // The walk does see the engine's dependencies and theirs.
    for expected in ["nalgebra", "rand_chacha", "simba"] {
        assert!(
            closure.iter().any(|c| c == expected),
            "{expected} not in {closure:?}"
        );
    }
    for forbidden in [
        "zenoh",
        "tokio",
        "serde",
        "redb",
        "clap",
        "plotters",
        "indicatif",
        "rummage-schemas",
    ] {
        assert!(
            !closure.iter().any(|c| c == forbidden),
            "rummage-engine reaches {forbidden}: {closure:?}"
        );
    }
    let text = std::fs::read_to_string(workspace_root().join("engine/Cargo.toml")).unwrap();
    let manifest: toml::Value = toml::from_str(&text).unwrap();
    let direct: Vec<&String> = manifest["dependencies"].as_table().unwrap().keys().collect();
    for name in direct {
        assert!(
            [
                "nalgebra",
                "rand",
                "rand_chacha",
                "rayon",
                "rustc-hash",
                "thiserror"
            ]
            .contains(&name.as_str()),
            "rummage-engine depends on {name}"
        );
    }
}

/// The module cycles issue 15 removed stay removed: each pair below may depend one way only.
#[test]
fn issue_15_no_module_cycles() {
    let root = workspace_root();
    // (files, what they must not name): the second depends on the first, never back.
    let rules: [(&str, &str); 3] = [
        ("service/src/daemon", "crate::bus"),
        ("service/src/bus/ros2.rs", "server::"),
        ("engine/src/perception/plane.rs", "frame::"),
    ];
    let mut offences = Vec::new();
    for (place, word) in rules {
        let path = root.join(place);
        let files = if path.is_dir() {
            rust_files(&path)
        } else {
            vec![path]
        };
        assert!(!files.is_empty(), "{place} has no files");
        for file in files {
            for (n, line) in code_lines(&file) {
                if line.contains(word) {
                    offences.push(format!("{}:{n}: {word}", file.display()));
                }
            }
        }
    }
    assert!(offences.is_empty(), "a removed cycle is back: {offences:#?}");
}
