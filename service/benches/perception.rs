//! Criterion benchmark of the whole perception of the real Kinect frame
//! `floor_laptop_box.pcd` (issue 3's goal: under 10 ms on one core), stage by stage.
#![allow(clippy::expect_used)] // a fixed, valid input

use criterion::{Criterion, criterion_group, criterion_main};
use rummage_client::cloud::read_pcd;
use rummage_service::perception::{PerceptionConfig, Workspace, decode, perceive, perceive_decoded};
use rummage_service::wire::raw_cloud;

fn fixture() -> Option<Vec<u8>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../fixtures/real/floor_laptop_box.pcd"
    );
    std::fs::read(path).ok()
}

fn whole_perception(c: &mut Criterion) {
    let Some(bytes) = fixture() else {
        eprintln!("fixtures/real/floor_laptop_box.pcd is missing: nothing to measure");
        return;
    };
    let cloud = read_pcd(&bytes, 5_000_000).expect("the fixture reads").cloud;
    let config = PerceptionConfig {
        workspace: Workspace::Auto { max_range: 1.1 },
        ..PerceptionConfig::default()
    };
    let decoded = decode(raw_cloud(&cloud), config.max_points).expect("the fixture decodes");
    let mut group = c.benchmark_group("perception_floor_laptop_box");
    group.sample_size(30);
    group.bench_function("whole (decode included)", |b| {
        b.iter(|| std::hint::black_box(perceive(raw_cloud(&cloud), &config).expect("perceives")))
    });
    group.bench_function("decode", |b| {
        b.iter(|| std::hint::black_box(decode(raw_cloud(&cloud), config.max_points).expect("decodes")))
    });
    group.bench_function("after decode", |b| {
        b.iter(|| std::hint::black_box(perceive_decoded(&decoded, &config).expect("perceives")))
    });
    group.finish();
    c.bench_function("read_pcd floor_laptop_box (binary_compressed)", |b| {
        b.iter(|| std::hint::black_box(read_pcd(&bytes, 5_000_000).expect("reads")))
    });
}

criterion_group!(benches, whole_perception);
criterion_main!(benches);
