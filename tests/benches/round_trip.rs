//! The round trip a robot waits for (issue 6): observe `floor_laptop_box.pcd` and get an
//! H = 1 plan (k_t 20,000, k_v 50) from an in-process daemon over loopback TCP, through
//! the Rust client. Goal: under 100 ms end to end (median). Beside it, the same round trip
//! with the daemon recording its Foxglove view to MCAP (issue 18: within 10%), and with the
//! daemon perceiving every other pixel of every other row (`[world] pixel_stride = 2`).

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use rummage_client::SceneId;
use rummage_client::schemas::bus::PlanRequest;
use rummage_client::schemas::plan::{PlanStatus, PlanStrategy};
use rummage_tests::daemon::{InProcess, config, fixture_observation, free_port};

fn round_trip(c: &mut Criterion) {
    let mut group = c.benchmark_group("round_trip");
    group.sample_size(20).measurement_time(Duration::from_secs(20));
    bench_daemon(&mut group, "observe_and_plan_h1_floor_laptop_box", false, 1);
    bench_daemon(
        &mut group,
        "observe_and_plan_h1_floor_laptop_box_recording",
        true,
        1,
    );
    bench_daemon(
        &mut group,
        "observe_and_plan_h1_floor_laptop_box_pixel_stride_2",
        false,
        2,
    );
    group.finish();
}

fn bench_daemon(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    record: bool,
    pixel_stride: u32,
) {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap_or_else(|e| panic!("tokio: {e}"));
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("tempdir: {e}"));
    let mut cfg = config(free_port(), dir.path());
    cfg.world.pixel_stride = pixel_stride;
    if record {
        cfg.foxglove.record = Some(dir.path().join("round_trip.mcap"));
    }
    let (daemon, client) = runtime.block_on(InProcess::start_with_client(cfg));
    let scene = SceneId::new("bench").unwrap_or_else(|e| panic!("{e}"));
    let template = fixture_observation(0);
    let request = PlanRequest {
        horizon: 1,
        max_horizon: 1,
        strategy: PlanStrategy::Adaptive,
        ..PlanRequest::for_target([0.04, 0.04, 0.1])
    };
    let sequence = AtomicU64::new(1);
    group.bench_function(name, |b| {
        b.iter(|| {
            let mut observation = template.clone();
            observation.sequence = sequence.fetch_add(1, Ordering::Relaxed);
            let reply = runtime
                .block_on(client.observe_and_plan(&scene, observation, request.clone()))
                .unwrap_or_else(|e| panic!("plan: {e}"));
            assert_eq!(reply.plan.status, PlanStatus::Planned);
        });
    });
    runtime.block_on(async {
        let _ = client.close().await;
        daemon.stop().await;
    });
}

criterion_group!(benches, round_trip);
criterion_main!(benches);
