//! Throughput of one daemon serving a fleet (issue 8): 8 scenes fed by 8 clients, each
//! sending the 307,200-point `floor_laptop_box.pcd` and an H = 1 plan request (k_t 20,000,
//! k_v 50) in a loop for 30 s, over loopback TCP to an in-process daemon. Goal: every
//! scene's median round trip under 250 ms, no errors.
//!
//! `cargo bench -p rummage-tests --bench fleet_throughput [-- SECONDS [CLIENTS [STRIDE]]]`
//! prints one line per scene (round trips, median, p90, max, errors) and a verdict; STRIDE
//! is the daemon's `[world] pixel_stride` (default 1). It is a benchmark, not a test: these
//! machines are shared, so read it with the load it ran under.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::{Duration, Instant};

use rummage_client::schemas::bus::PlanRequest;
use rummage_client::schemas::plan::{PlanStatus, PlanStrategy};
use rummage_client::{Client, SceneId};
use rummage_tests::daemon::{InProcess, client_config, config, fixture_observation, free_port};

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    // cargo bench passes `--bench`; the numbers after it are ours.
    let numbers: Vec<u64> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let seconds = numbers.first().copied().unwrap_or(30);
    let clients = numbers.get(1).copied().unwrap_or(8) as usize;
    let stride = numbers.get(2).copied().unwrap_or(1) as u32;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    runtime.block_on(async {
        let mut daemon_config = config(free_port(), dir.path());
        daemon_config.world.pixel_stride = stride;
        let daemon = InProcess::start(daemon_config).await;
        let template = fixture_observation(0);
        let request = PlanRequest {
            horizon: 1,
            max_horizon: 1,
            strategy: PlanStrategy::Adaptive,
            ..PlanRequest::for_target([0.04, 0.04, 0.1])
        };
        let until = Instant::now() + Duration::from_secs(seconds);
        let mut runs = Vec::new();
        for k in 0..clients {
            let (endpoint, template, request) = (daemon.endpoint.clone(), template.clone(), request.clone());
            runs.push(tokio::spawn(async move {
                let client = Client::connect(client_config(&endpoint)).await.unwrap();
                let scene = SceneId::new(format!("fleet-{k}")).unwrap();
                let (mut times, mut errors, mut sequence) = (Vec::new(), Vec::new(), 1u64);
                while Instant::now() < until {
                    let mut observation = template.clone();
                    observation.sequence = sequence;
                    sequence += 1;
                    let started = Instant::now();
                    match client.observe_and_plan(&scene, observation, request.clone()).await {
                        Ok(reply) if reply.plan.status == PlanStatus::Planned => {
                            times.push(started.elapsed().as_secs_f64() * 1e3);
                        }
                        Ok(reply) => errors.push(format!("status {}", reply.plan.status)),
                        Err(e) => errors.push(e.to_string()),
                    }
                }
                let _ = client.close().await;
                (scene, times, errors)
            }));
        }
        let mut worst = 0.0f64;
        let mut all_errors = 0;
        println!(
            "{clients} scenes, {clients} clients, {seconds} s, observe 307,200 points + H=1 plan (k_t 20,000, k_v 50), pixel stride {stride}:"
        );
        for run in runs {
            let (scene, mut times, errors) = run.await.unwrap();
            times.sort_by(f64::total_cmp);
            let median = percentile(&times, 0.5);
            worst = worst.max(median);
            all_errors += errors.len();
            println!(
                "  {scene}: {} round trips, median {median:.1} ms, p90 {:.1} ms, max {:.1} ms, {} errors{}",
                times.len(),
                percentile(&times, 0.9),
                times.last().copied().unwrap_or(f64::NAN),
                errors.len(),
                errors.first().map(|e| format!(" (first: {e})")).unwrap_or_default()
            );
        }
        println!(
            "worst median {worst:.1} ms (goal < 250), {all_errors} errors: {}",
            if worst < 250.0 && all_errors == 0 { "goal met" } else { "goal NOT met" }
        );
        daemon.stop().await;
    });
}
