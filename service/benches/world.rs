//! Criterion benchmark of integrating the real Kinect frame `floor_laptop_box.pcd`
//! (307,200 points) into a 1.5 m-range workspace at 1 cm (issue 4's goal: under 10 ms on
//! one core), and at 2 cm; and the same camera's next cloud by tiles (issue 19's goal: at
//! most 1 ms), the same cloud again and one with an object moved.
#![allow(clippy::expect_used)] // a fixed, valid input

use criterion::{Criterion, criterion_group, criterion_main};
use rummage_client::cloud::read_pcd;
use rummage_service::math::Point3;
use rummage_service::perception::{CameraCloud, estimate_intrinsics};
use rummage_service::perception::{PerceptionConfig, decode};
use rummage_service::planner::shelf::hidden_floor_m2;
use rummage_service::wire::raw_cloud;
use rummage_service::world::{DepthReference, SensorModel, integrate_tiles, map_clouds, scene_frame};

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

    // The next cloud of the same camera, at 1 cm.
    let cloud = &clouds[0];
    let k = estimate_intrinsics(cloud).expect("an organized cloud");
    let pose = frame.model_from_camera[0];
    let (model, _) = map_clouds(&frame, &clouds, 0.01, &sensor).expect("maps");
    // An object moved: a 96 x 96 pixel patch of the image (a box's size at this range)
    // now sees 30 cm further, and the patch it moved to 30 cm nearer.
    let mut moved: CameraCloud = cloud.clone();
    let along_ray = |p: Point3, depth: f32| p * (depth / p.z);
    for v in 200..296 {
        for u in 300..396 {
            let (from, to) = (v * cloud.width + u, v * cloud.width + u - 200);
            moved.points[from] = along_ray(cloud.points[from], cloud.points[from].z + 0.3);
            moved.points[to] = along_ray(cloud.points[to], (cloud.points[to].z - 0.3).max(0.3));
        }
    }
    // A steady camera's reference has integrated a cloud by tiles before, which worked out
    // where the model's bricks fall in its image; `fresh` has not.
    let fresh = DepthReference::new(cloud, &k, &pose).expect("organized");
    let mut reference = fresh.clone();
    let mask = reference
        .changed_tiles(&moved, &k, &pose, &sensor, 0.01)
        .expect("the same camera");
    integrate_tiles(
        &mut model.clone(),
        &moved,
        &pose,
        &k,
        &sensor,
        &mask,
        reference.silhouettes(),
    );
    let mut group = c.benchmark_group("integrate_again_floor_laptop_box_1cm");
    group.sample_size(30);
    for (name, next, reference) in [
        ("same cloud", cloud, &reference),
        ("one object moved", &moved, &reference),
        ("one object moved, bricks projected anew", &moved, &fresh),
    ] {
        group.bench_function(name, |b| {
            b.iter_batched(
                || (model.clone(), reference.clone()),
                |(mut model, mut reference)| {
                    let mask = reference
                        .changed_tiles(next, &k, &pose, &sensor, 0.01)
                        .expect("the same camera");
                    let changes = integrate_tiles(
                        &mut model,
                        next,
                        &pose,
                        &k,
                        &sensor,
                        &mask,
                        reference.silhouettes(),
                    );
                    reference.update(next, &mask);
                    std::hint::black_box((model, changes))
                },
                criterion::BatchSize::LargeInput,
            )
        });
    }
    // What every later cloud adds for the belief planner's learnt prior (issue 16): the
    // hidden floor over the support.
    let extent = (frame.perception.extent.0, frame.perception.extent.1);
    group.bench_function("hidden floor of the prior", |b| {
        b.iter(|| std::hint::black_box(hidden_floor_m2(&model, &extent)))
    });
    group.finish();
}

criterion_group!(benches, integrate_fixture);
criterion_main!(benches);
