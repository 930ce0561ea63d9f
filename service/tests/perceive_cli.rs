//! `rummage perceive` end to end on the real fixtures in `fixtures/real` (issue 3).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test fails loudly on bad data

#[allow(dead_code)] // each test crate uses a part of it
mod support;

use support::cli::{assert_bad_input, fixture, rummage};

use serde_json::Value;

fn perceive_json(args: &[&str]) -> Value {
    let mut all = vec!["perceive", "--json"];
    all.extend_from_slice(args);
    let out = rummage(&all);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn issue_3_floor_laptop_box_gives_the_floor_and_exactly_a_laptop_and_a_box() {
    let r = perceive_json(&[&fixture("floor_laptop_box.pcd"), "--max-range", "1.1"]);
    assert_eq!(r["points"]["total"], 307_200);
    assert!(r["points"]["valid"].as_u64().unwrap() > 250_000);
    assert!(
        r["support"]["inliers"].as_u64().unwrap() > 50_000,
        "the floor is the support"
    );
    // The camera looks down at the floor from about 0.7 m.
    let height = r["camera_in_support"][2].as_f64().unwrap();
    assert!((0.6..0.8).contains(&height), "camera height {height}");
    let objects = r["objects"].as_array().unwrap();
    assert_eq!(objects.len(), 2, "{objects:#?}");
    // The laptop is the larger: its screen stands over 0.2 m tall and it is push-only.
    let laptop = objects
        .iter()
        .max_by_key(|o| o["points"].as_u64().unwrap())
        .unwrap();
    let size: Vec<f64> = laptop["size"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(
        size[2] > 0.2 && size[0].max(size[1]) > 0.3,
        "laptop size {size:?}"
    );
    assert_eq!(laptop["graspable"], false, "too big to grasp: push only");
    for key in ["crop", "plane", "downsample", "cluster", "boxes", "total"] {
        assert!(r["timings_ms"][key].as_f64().unwrap() >= 0.0);
    }
}

#[test]
fn issue_3_table_mug_stereo_gives_the_table_and_exactly_the_mug() {
    let r = perceive_json(&[&fixture("table_mug_stereo.pcd")]);
    let objects = r["objects"].as_array().unwrap();
    assert_eq!(objects.len(), 1, "{objects:#?}");
    let size: Vec<f64> = objects[0]["size"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!((0.07..0.15).contains(&size[2]), "a mug's height: {size:?}");
    assert!(
        size[0].min(size[1]) > 0.05 && size[0].max(size[1]) < 0.2,
        "a mug's footprint: {size:?}"
    );
    assert!(
        r["points"]["valid"].as_u64().unwrap() < 307_200,
        "stereo leaves NaN pixels"
    );
}

#[test]
fn repeat_and_picture() {
    let dir = tempfile::tempdir().unwrap();
    let picture = dir.path().join("p.png");
    let out = rummage(&[
        "perceive",
        &fixture("table_mug_stereo.pcd"),
        "--repeat",
        "3",
        "--picture",
        picture.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("support:") && text.contains("ms: crop"), "{text}");
    let png = std::fs::read(&picture).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn bad_clouds_are_one_line_and_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p.to_string_lossy().into_owned()
    };
    let real = std::fs::read(fixture("table_mug_stereo.pcd")).unwrap();
    let truncated = write("cut.pcd", &real[..real.len() / 3]);
    assert_bad_input(&["perceive", &truncated], "truncated");
    let header = write("bad.pcd", b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\n");
    assert_bad_input(&["perceive", &header], "bad.pcd");
    let nan = write(
        "nan.pcd",
        b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\nnan nan nan\nnan nan nan\n",
    );
    assert_bad_input(&["perceive", &nan], "no valid points");
    let few = write(
        "few.pcd",
        b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0 0 1\n0.1 0 1\n0 0.1 1\n",
    );
    assert_bad_input(&["perceive", &few], "no support plane");
    assert_bad_input(
        &[
            "perceive",
            &fixture("table_mug_stereo.pcd"),
            "--max-points",
            "1000",
        ],
        "exceeds the cap",
    );
    assert_bad_input(&["perceive", "/no/such/file.pcd"], "cannot read");
    assert_bad_input(
        &["perceive", &write("cloud.xyz", b"1 2 3")],
        "expected a .pcd or .ply",
    );
    assert_bad_input(
        &[
            "perceive",
            &fixture("table_mug_stereo.pcd"),
            "--workspace",
            "1,1,1,0,0,0",
        ],
        "xmin < xmax",
    );
}

#[test]
fn issue_19_perceive_says_which_pixels_it_counted() {
    // Strided, the report says so, and counts a quarter of the pixels.
    let every = perceive_json(&[&fixture("floor_laptop_box.pcd"), "--max-range", "1.1"]);
    let strided = perceive_json(&[
        &fixture("floor_laptop_box.pcd"),
        "--max-range",
        "1.1",
        "--pixel-stride",
        "2",
    ]);
    assert_eq!(every["points"]["pixel_stride"], 1);
    assert_eq!(strided["points"]["pixel_stride"], 2);
    let valid = |r: &Value| r["points"]["valid"].as_f64().unwrap();
    let share = valid(&strided) / valid(&every);
    assert!((0.2..0.3).contains(&share), "a quarter of the pixels: {share}");
    // The same cloud unorganized (one row) is perceived whole whatever the stride asked,
    // and neither the report nor the table says otherwise.
    let dir = tempfile::tempdir().unwrap();
    let real = std::fs::read(fixture("floor_laptop_box.pcd")).unwrap();
    let at = real
        .windows(20)
        .position(|w| w == b"WIDTH 640\nHEIGHT 480")
        .expect("the fixture's header");
    let mut one_row = real[..at].to_vec();
    one_row.extend_from_slice(b"WIDTH 307200\nHEIGHT 1");
    one_row.extend_from_slice(&real[at + 20..]);
    let path = dir.path().join("one_row.pcd");
    std::fs::write(&path, one_row).unwrap();
    let path = path.to_str().unwrap();
    let args = [path, "--max-range", "1.1", "--pixel-stride", "2"];
    let unorganized = perceive_json(&args);
    assert_eq!(unorganized["points"]["pixel_stride"], 1);
    assert_eq!(unorganized["points"]["valid"], every["points"]["valid"]);
    let mut table = vec!["perceive"];
    table.extend_from_slice(&args);
    let out = rummage(&table);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("in workspace\n"), "no stride claimed: {text}");
    let out = rummage(&[
        "perceive",
        &fixture("floor_laptop_box.pcd"),
        "--max-range",
        "1.1",
        "--pixel-stride",
        "2",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("(perceived: 1 pixel in 2 x 2)"), "{text}");
}
