//! Criterion benchmarks of one shelf planning iteration (sampling, moves, what hides what,
//! and the search) on a fixed scene built in code: 5 objects, k_t = 20,000, k_v = 50
//! (issue 5's goals: H = 1 under 20 ms, H = 2 under 250 ms, H = 3 under 5 s), and the
//! belief strategy on the same scene beside them (issue 16's goal: a median under 250 ms).
#![allow(clippy::expect_used, clippy::too_many_arguments)] // fixed, valid inputs, spelled out

use criterion::{Criterion, criterion_group, criterion_main};
use rummage_service::math::{Point2, Vector2};
use rummage_service::perception::{Intrinsics, Rectangle};
use rummage_service::planner::shelf::{
    ShelfObject, ShelfParams, ShelfScene, TargetSpec, camera_over_support, plan_shelf, synthetic_world,
};
use rummage_service::planner::{SearchLimits, Strategy};

fn object(
    id: u32,
    x: f32,
    y: f32,
    w: f32,
    d: f32,
    h: f32,
    graspable: bool,
    occluded_by: Vec<u32>,
) -> ShelfObject {
    ShelfObject {
        id,
        footprint: Rectangle {
            center: Point2::new(x, y),
            size: Vector2::new(w, d),
            yaw: 0.2 * (id as f32 - 2.0),
        },
        height: h,
        graspable,
        movable: occluded_by.is_empty(),
        occluded_by,
        colour: None,
        colours: Default::default(),
        depth_guessed: false,
    }
}

fn shelf(c: &mut Criterion) {
    let objects = vec![
        object(0, -0.25, 0.5, 0.07, 0.07, 0.18, true, vec![]),
        object(1, -0.05, 0.48, 0.2, 0.08, 0.22, false, vec![]),
        object(2, 0.2, 0.52, 0.06, 0.06, 0.12, true, vec![]),
        object(3, -0.1, 0.66, 0.08, 0.08, 0.25, true, vec![1]),
        object(4, 0.25, 0.7, 0.07, 0.07, 0.2, true, vec![]),
    ];
    let extent = (Point2::new(-0.4, 0.35), Point2::new(0.4, 0.85));
    let camera = camera_over_support(0.35, 25.0);
    let world = synthetic_world(&objects, extent, 0.4, &camera, 0.01).expect("world");
    let scene = ShelfScene {
        objects,
        extent,
        world: &world,
        model_from_camera: camera,
        intrinsics: Intrinsics::KINECT,
        failed: Vec::new(),
    };
    let params = ShelfParams::default();
    let target = TargetSpec::of_size(params.target_size);
    let mut group = c.benchmark_group("shelf_iteration_5_objects_kt20000_kv50");
    group.sample_size(10);
    for horizon in [1usize, 2, 3] {
        group.bench_function(format!("H={horizon}"), |b| {
            b.iter(|| {
                std::hint::black_box(plan_shelf(
                    &scene,
                    &params,
                    &target,
                    Strategy::Fixed { horizon },
                    SearchLimits::default(),
                ))
            })
        });
    }
    group.bench_function("belief", |b| {
        b.iter(|| {
            std::hint::black_box(plan_shelf(
                &scene,
                &params,
                &target,
                Strategy::Belief {
                    initial: 1,
                    cap: Some(3),
                },
                SearchLimits::default(),
            ))
        })
    });
    group.finish();
}

criterion_group!(benches, shelf);
criterion_main!(benches);
