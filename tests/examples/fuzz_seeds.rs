//! Writes the seed corpora of the fuzz targets (fuzz/README.md) into `DIR/<target>/`:
//! every JSON example of docs/protocol.md and its bincode form, small PCD and PLY files and
//! the fixtures' first bytes, a PointCloud2 in bincode, JSON and CDR, and a stored record.
//!
//! `cargo run -p rummage-tests --example fuzz_seeds -- fuzz/corpus`
#![allow(clippy::unwrap_used, clippy::expect_used)] // a tool run by hand: fail loudly

use std::path::{Path, PathBuf};
use std::time::Duration;

use rummage_client::schemas::bus::{
    DaemonStatus, ErrorReply, Event, ExecutedPut, ObservationPut, PlanReply, PlanRequest, ResetReply,
    ResetRequest, WorldReply, WorldRequest,
};
use rummage_client::schemas::ros2::{RosHeader, RosPointCloud2, RosTime};
use rummage_client::schemas::{Encoding, decode, encode};
use rummage_service::daemon::{ObservationLimits, Scene};

/// The message kinds of the `bus_message` target, in its order.
const KINDS: [&str; 11] = [
    "ObservationPut",
    "PlanRequest",
    "PlanReply",
    "WorldRequest",
    "WorldReply",
    "ExecutedPut",
    "ResetRequest",
    "ResetReply",
    "Event",
    "ErrorReply",
    "DaemonStatus",
];

fn bincode_of(label: &str, json: &[u8]) -> Vec<u8> {
    fn re<T: serde::Serialize + serde::de::DeserializeOwned>(json: &[u8]) -> Vec<u8> {
        encode(&decode::<T>(json, Encoding::Json).unwrap(), Encoding::Bincode).unwrap()
    }
    match label {
        "ObservationPut" => re::<ObservationPut>(json),
        "PlanRequest" => re::<PlanRequest>(json),
        "PlanReply" => re::<PlanReply>(json),
        "WorldRequest" => re::<WorldRequest>(json),
        "WorldReply" => re::<WorldReply>(json),
        "ExecutedPut" => re::<ExecutedPut>(json),
        "ResetRequest" => re::<ResetRequest>(json),
        "ResetReply" => re::<ResetReply>(json),
        "Event" => re::<Event>(json),
        "ErrorReply" => re::<ErrorReply>(json),
        _ => re::<DaemonStatus>(json),
    }
}

fn write(dir: &Path, name: &str, prefix: &[u8], bytes: &[u8]) {
    std::fs::create_dir_all(dir).unwrap();
    let mut all = prefix.to_vec();
    all.extend_from_slice(bytes);
    std::fs::write(dir.join(name), all).unwrap();
}

const PCD: &str = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n0 0 1 4.2108e+06\n0.1 0 1 4.2108e+06\n0 0.1 1 4.2108e+06\nnan nan nan 0\n";
const PLY: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n0 0 1 255 0 0\n0.1 0 1 0 255 0\n0 0.1 1 0 0 255\n";

fn main() {
    let out = PathBuf::from(std::env::args().nth(1).expect("usage: fuzz_seeds DIR"));
    let root = rummage_tests::workspace_root();

    let bus = out.join("bus_message");
    for (i, (label, json)) in rummage_tests::protocol_examples().into_iter().enumerate() {
        let kind = KINDS.iter().position(|k| *k == label).expect("a known label") as u8;
        write(
            &bus,
            &format!("{i:02}-{label}.json"),
            &[kind | 0x80],
            json.as_bytes(),
        );
        write(
            &bus,
            &format!("{i:02}-{label}.bincode"),
            &[kind],
            &bincode_of(&label, json.as_bytes()),
        );
    }

    let files = out.join("cloud_file");
    write(&files, "small.pcd", &[0], PCD.as_bytes());
    write(&files, "small.ply", &[1], PLY.as_bytes());
    for name in ["floor_laptop_box.pcd", "table_mug_stereo.pcd"] {
        let bytes = std::fs::read(root.join("fixtures/real").join(name)).unwrap();
        write(
            &files,
            &format!("head-{name}"),
            &[0],
            &bytes[..bytes.len().min(4096)],
        );
    }

    let small = rummage_client::cloud::read_cloud_file("small.pcd", PCD.as_bytes(), 100)
        .unwrap()
        .cloud;
    let clouds = out.join("point_cloud2");
    write(
        &clouds,
        "small.bincode",
        &[0],
        &encode(&small, Encoding::Bincode).unwrap(),
    );
    write(
        &clouds,
        "small.json",
        &[1],
        &encode(&small, Encoding::Json).unwrap(),
    );
    let header = RosHeader {
        stamp: RosTime { sec: 1, nanosec: 2 },
        frame_id: "camera".into(),
    };
    let cdr = RosPointCloud2::from_cloud(&small, header).to_cdr().unwrap();
    write(&out.join("ros2_cdr"), "small.cdr", &[], &cdr);

    // A stored record of the fixture at 5 cm (a small world model).
    let mut scene = Scene::new("seed");
    let limits = ObservationLimits {
        resolution: 0.05,
        margin: 0.05,
        ..ObservationLimits::default()
    };
    scene
        .observe(
            &rummage_tests::daemon::fixture_observation(1),
            &limits,
            Duration::MAX,
        )
        .unwrap();
    let stored = rummage_service::store::encode_stored(&scene.record().unwrap()).unwrap();
    write(&out.join("store_record"), "fixture-5cm", &[], &stored);
    println!("seeds written to {}", out.display());
}
