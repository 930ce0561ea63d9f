//! Criterion benchmark of integrating the real Kinect frame `floor_laptop_box.pcd`
//! (307,200 points) into a 1.5 m-range workspace at 1 cm (issue 4's goal: under 10 ms on
//! one core), and at 2 cm.
#![allow(clippy::expect_used)] // a fixed, valid input

use criterion::{Criterion, criterion_group, criterion_main};
use rummage_client::cloud::read_pcd;
use rummage_service::perception::{PerceptionConfig, decode};
use rummage_service::wire::raw_cloud;
use rummage_service::world::{SensorModel, map_clouds, scene_frame};

fn integrate_fixture(c: &mut Criterion) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../fixtures/real/floor_laptop_box.pcd"
    );
    let Ok(bytes) = std::fs::read(path) else {
        eprintln!("{path} is missing: nothing to measure");
        return;
    };
    let cloud = decode(
        raw_cloud(&read_pcd(&bytes, 5_000_000).expect("reads").cloud),
        5_000_000,
    )
    .expect("decodes");
    let clouds = [cloud];
    let frame = scene_frame(&clouds, None, &PerceptionConfig::default(), 0.01).expect("frames");
    let sensor = SensorModel::default();
    let mut group = c.benchmark_group("integrate_floor_laptop_box_1.5m");
    group.sample_size(30);
    for resolution in [0.01f32, 0.02] {
        group.bench_function(format!("{:.0} cm", resolution * 100.0), |b| {
            b.iter(|| std::hint::black_box(map_clouds(&frame, &clouds, resolution, &sensor).expect("maps")))
        });
    }
    group.finish();
}

criterion_group!(benches, integrate_fixture);
criterion_main!(benches);
