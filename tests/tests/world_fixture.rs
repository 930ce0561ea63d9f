//! The world model on the real Kinect frame `floor_laptop_box.pcd` at 1 cm, and its
//! OctoMap export opened by OctoMap itself (issue 4).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test fails loudly on bad data

use std::process::Command;

use rummage_client::cloud::read_pcd;
use rummage_service::math::{Point3, Vector3};
use rummage_service::perception::{CameraCloud, PerceptionConfig, Workspace, decode};
use rummage_service::wire::raw_cloud;
use rummage_service::world::{
    SensorModel, UprightBox, VoxelState, WorldModel, map_clouds, read_octomap_counts, scene_frame,
    write_octomap,
};
use rummage_tests::{fixtures, workspace_root};

fn fixture() -> CameraCloud {
    let path = fixtures().join("real/floor_laptop_box.pcd");
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    decode(raw_cloud(&read_pcd(&bytes, 5_000_000).unwrap().cloud), 5_000_000).unwrap()
}

fn mapped() -> (WorldModel, rummage_service::world::SceneFrame) {
    let cloud = fixture();
    let config = PerceptionConfig {
        workspace: Workspace::Auto { max_range: 1.1 },
        ..PerceptionConfig::default()
    };
    let frame = scene_frame(std::slice::from_ref(&cloud), None, &config, 0.01).unwrap();
    let (model, _) = map_clouds(
        &frame,
        std::slice::from_ref(&cloud),
        0.01,
        &SensorModel::default(),
    )
    .unwrap();
    (model, frame)
}

fn upright(o: &rummage_service::perception::ObjectBox) -> UprightBox {
    UprightBox {
        center: o.center,
        size: o.size,
        yaw: o.yaw,
    }
}

#[test]
fn issue_4_floor_is_free_the_laptop_occupied_and_behind_its_screen_unknown() {
    let (model, frame) = mapped();
    let objects = &frame.perception.objects;
    assert_eq!(objects.len(), 2);
    let laptop = objects.iter().max_by_key(|o| o.points).unwrap();
    let front_y = laptop.center.y - laptop.size.y / 2.0;
    let back_y = laptop.center.y + laptop.size.y / 2.0;
    // The floor between the camera and the laptop: the air just above it is free.
    for y in [0.3, 0.4, front_y - 0.05] {
        let p = Point3::new(laptop.center.x, y, 0.03);
        assert_eq!(model.state_at(&p), VoxelState::Free, "{p:?}");
    }
    // The laptop's front surface is occupied.
    let occupied = model.counts_in(&upright(laptop)).occupied();
    assert!(occupied > 300, "{occupied} occupied voxels in the laptop's box");
    // Right behind the screen, low down: hidden, unknown.
    for dy in [0.03, 0.06] {
        let p = Point3::new(laptop.center.x, back_y + dy, 0.05);
        assert_eq!(model.state_at(&p), VoxelState::Unknown, "{p:?}");
    }
}

#[test]
fn issue_4_a_moved_box_leaves_its_footprint_and_what_it_alone_hid_unknown() {
    let (mut model, frame) = mapped();
    let objects = &frame.perception.objects;
    let laptop = objects.iter().max_by_key(|o| o.points).unwrap();
    let cardboard = objects.iter().find(|o| o.id != laptop.id).unwrap();
    let from = upright(cardboard);
    assert!(model.counts_in(&from).occupied() > 100);
    // From 1.5 to 11.5 cm behind the box, low down: what is unknown there, only the box hid.
    let behind = UprightBox {
        center: Point3::new(
            cardboard.center.x,
            cardboard.center.y + cardboard.size.y / 2.0 + 0.065,
            0.04,
        ),
        size: Vector3::new(cardboard.size.x, 0.1, 0.06),
        yaw: cardboard.yaw,
    };
    let hidden: Vec<_> = model
        .voxels_in(&behind)
        .into_iter()
        .filter(|v| model.state(*v) == VoxelState::Unknown)
        .collect();
    assert!(
        hidden.len() > 100,
        "{} hidden voxels behind the box",
        hidden.len()
    );
    // Move it 0.35 m towards the camera, clear of its old box (known free there).
    let to = UprightBox {
        center: from.center - Vector3::new(0.0, 0.35, 0.0),
        ..from
    };
    model.apply_move(&from, &to);
    assert_eq!(
        model.counts_in(&from).occupied(),
        0,
        "the old footprint is no longer occupied"
    );
    assert!(
        hidden.iter().all(|v| model.state(*v) == VoxelState::Unknown),
        "still unknown until a new cloud shows it"
    );
    assert_eq!(model.counts_in(&to).free(), 0);
}

#[test]
fn issue_4_octomap_reads_the_exported_tree_with_matching_counts() {
    let (model, _) = mapped();
    let bytes = write_octomap(&model).unwrap();
    let ours = read_octomap_counts(&bytes).unwrap();
    assert_eq!(
        (ours.free, ours.occupied),
        (model.counts().free(), model.counts().occupied())
    );

    // OctoMap itself (Debian's liboctomap-dev, installed by scripts/test).
    let header = std::path::Path::new("/usr/include/octomap/octomap.h");
    if !header.exists() {
        assert!(
            std::env::var_os("RUMMAGE_REQUIRE_OCTOMAP").is_none(),
            "RUMMAGE_REQUIRE_OCTOMAP is set but liboctomap-dev is not installed"
        );
        eprintln!("liboctomap-dev is not installed: checked with our reader only");
        return;
    }
    let dir = std::env::temp_dir().join(format!("rummage-octomap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("count_leaves");
    let source = workspace_root().join("tests/octomap/count_leaves.cpp");
    let built = Command::new("g++")
        .args(["-O1", "-o"])
        .arg(&exe)
        .arg(&source)
        .args(["-loctomap", "-loctomath"])
        .status()
        .expect("g++ runs");
    assert!(built.success(), "count_leaves.cpp builds against OctoMap");
    let bt = dir.join("floor.bt");
    std::fs::write(&bt, &bytes).unwrap();
    let out = Command::new(&exe).arg(&bt).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let field = |name: &str| -> u64 {
        let words: Vec<&str> = text.split_whitespace().collect();
        let at = words.iter().position(|w| *w == name).unwrap();
        words[at + 1].parse().unwrap()
    };
    assert_eq!(field("free"), model.counts().free(), "{text}");
    assert_eq!(field("occupied"), model.counts().occupied(), "{text}");
    assert_eq!(field("nodes"), ours.nodes, "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
