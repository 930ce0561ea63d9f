//! `rummage map` end to end (issue 4).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test fails loudly on bad data

#[allow(dead_code)] // each test crate uses a part of it
mod support;

use support::cli::{assert_bad_input, fixture, rummage};

#[test]
fn issue_4_map_reports_counts_and_exports() {
    let dir = tempfile::tempdir().unwrap();
    let (bt, pcd, snap) = (
        dir.path().join("m.bt"),
        dir.path().join("m.pcd"),
        dir.path().join("m.bin"),
    );
    let out = rummage(&[
        "map",
        &fixture("floor_laptop_box.pcd"),
        "--max-range",
        "1.1",
        "--repeat",
        "2",
        "--export-octomap",
        bt.to_str().unwrap(),
        "--export-pcd",
        pcd.to_str().unwrap(),
        "--export-snapshot",
        snap.to_str().unwrap(),
        "--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["resolution"], 0.01);
    let v = &r["voxels"];
    let total: u64 = ["free", "occupied", "unknown"]
        .iter()
        .map(|k| v[k].as_u64().unwrap())
        .sum();
    let dims: u64 = r["dims"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.as_u64().unwrap())
        .product();
    assert_eq!(total, dims);
    assert!(v["free"].as_u64().unwrap() > 100_000 && v["occupied"].as_u64().unwrap() > 3_000);
    assert_eq!(
        r["changed"].as_u64().unwrap(),
        v["free"].as_u64().unwrap() + v["occupied"].as_u64().unwrap()
    );
    // 2 bits a voxel plus a little.
    assert!(r["memory_bytes"].as_u64().unwrap() as f64 <= dims as f64 / 4.0 * 1.1);
    assert!(
        std::fs::read(&bt)
            .unwrap()
            .starts_with(b"# Octomap OcTree binary file")
    );
    let pcd = std::fs::read(&pcd).unwrap();
    assert!(String::from_utf8_lossy(&pcd[..200]).contains("FIELDS x y z state"));
    assert!(std::fs::metadata(&snap).unwrap().len() > 0);
}

#[test]
fn map_bad_input_is_one_line_and_exit_code_2() {
    let f = fixture("floor_laptop_box.pcd");
    for (args, needle) in [
        (vec!["map", &f, "--resolution", "0"], "resolution"),
        (
            vec![
                "map",
                &f,
                "--camera-pose",
                "0,0,0,0,0,0,1",
                "--camera-pose",
                "0,0,0,0,0,0,1",
            ],
            "camera poses for 1 files",
        ),
        (vec!["map", &f, "--camera-pose", "0,0,0,0,0,0,2"], "unit length"),
        (vec!["map", "/no/such.pcd"], "cannot read"),
        (vec!["map", &f, "--resolution", "0.0001"], "exceed the cap"),
    ] {
        assert_bad_input(&args, needle);
    }
}
