//! `rummage plan-offline` end to end on the real fixture (issue 5).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test fails loudly on bad data

#[allow(dead_code)] // each test crate uses a part of it
mod support;

use support::cli::{assert_bad_input, fixture, rummage};

#[test]
fn issue_5_floor_laptop_box_plans_a_push_of_the_laptop_with_positive_gain() {
    let file = fixture("floor_laptop_box.pcd");
    let dir = tempfile::tempdir().unwrap();
    let picture = dir.path().join("plan.png");
    let out = rummage(&[
        "plan-offline",
        &file,
        "--target-size",
        "0.04,0.04,0.1",
        "--max-range",
        "1.1",
        "--json",
        "--picture",
        picture.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["status"], "planned", "{r}");
    assert!(r["info_gain"].as_f64().unwrap() > 0.0);
    assert!(r["samples"]["hidden"].as_u64().unwrap() > 1000);
    // The laptop (perception's larger object) only ever moves by a push.
    let perceived = rummage(&["perceive", &file, "--max-range", "1.1", "--json"]);
    let p: serde_json::Value = serde_json::from_slice(&perceived.stdout).unwrap();
    let laptop = p["objects"]
        .as_array()
        .unwrap()
        .iter()
        .max_by_key(|o| o["points"].as_u64().unwrap())
        .unwrap()["id"]
        .clone();
    let actions = r["actions"].as_array().unwrap();
    assert!(!actions.is_empty());
    for a in actions {
        if a["object"] == laptop {
            assert_eq!(a["kind"], "push", "{a}");
        }
        for key in ["box", "from", "to", "arm", "waypoints", "gain"] {
            assert!(a.get(key).is_some(), "missing {key}");
        }
        assert!(a["waypoints"].as_array().unwrap().len() >= 3);
    }
    for key in ["perceive", "map", "sample", "plan", "total"] {
        assert!(r["timings_ms"][key].as_f64().unwrap() >= 0.0);
    }
    assert_eq!(&std::fs::read(&picture).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn plan_offline_bad_input_is_one_line_and_exit_code_2() {
    let file = fixture("floor_laptop_box.pcd");
    for (args, needle) in [
        (
            vec!["plan-offline", &file, "--target-size", "0.04,0.04"],
            "3 comma-separated",
        ),
        (
            vec!["plan-offline", &file, "--target-size", "-1,0.04,0.1"],
            "between 0 and 1",
        ),
        (
            vec![
                "plan-offline",
                &file,
                "--target-size",
                "0.04,0.04,0.1",
                "--target-samples",
                "0",
            ],
            "0",
        ),
        (
            vec![
                "plan-offline",
                &file,
                "--target-size",
                "0.04,0.04,0.1",
                "--horizon",
                "50",
            ],
            "50",
        ),
        (
            vec![
                "plan-offline",
                &file,
                "--target-size",
                "0.04,0.04,0.1",
                "--horizon",
                "3",
                "--max-horizon",
                "2",
            ],
            "below",
        ),
        (
            vec!["plan-offline", "/nope.pcd", "--target-size", "0.04,0.04,0.1"],
            "cannot read",
        ),
    ] {
        assert_bad_input(&args, needle);
    }
}

/// `--record` writes one frame of everything the daemon's Foxglove view shows: every
/// topic once, decodable, the plan's arrows one per action of the JSON report.
#[test]
fn issue_18_plan_offline_records_one_frame_of_everything() {
    use foxglove::Decode;
    let file = fixture("floor_laptop_box.pcd");
    let dir = tempfile::tempdir().unwrap();
    let recording = dir.path().join("out.mcap");
    let out = rummage(&[
        "plan-offline",
        &file,
        "--target-size",
        "0.04,0.04,0.1",
        "--max-range",
        "1.1",
        "--target-samples",
        "4000",
        "--json",
        "--record",
        recording.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let bytes = std::fs::read(&recording).unwrap();
    let mut topics = std::collections::BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        *topics.entry(m.channel.topic.clone()).or_insert(0) += 1;
        if m.channel.topic.ends_with("/plan") {
            let plan = foxglove::messages::SceneUpdate::decode(&m.data[..]).unwrap();
            assert_eq!(plan.entities.len(), r["actions"].as_array().unwrap().len());
            assert!(
                plan.entities
                    .iter()
                    .all(|e| e.arrows.len() == 1 && e.cubes.len() == 1)
            );
        }
        if m.channel.topic.ends_with("/world") {
            let grid = foxglove::messages::VoxelGrid::decode(&m.data[..]).unwrap();
            let cells = (grid.data.len() / grid.cell_stride as usize) as u32;
            assert_eq!(cells % (grid.row_count * grid.column_count), 0);
            let opaque = grid.data.chunks(4).filter(|c| c[3] == 255).count();
            assert!(opaque > 1000, "{opaque} occupied voxels");
        }
    }
    let names: Vec<String> = [
        "cloud",
        "world",
        "objects",
        "samples",
        "plan",
        "status",
        "transforms",
    ]
    .iter()
    .map(|t| format!("/rummage/plan-offline/{t}"))
    .collect();
    for name in &names {
        assert!(topics.get(name).copied().unwrap_or(0) >= 1, "{name}: {topics:?}");
    }
}
