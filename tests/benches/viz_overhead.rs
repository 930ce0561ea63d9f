//! What recording the Foxglove view costs a robot's round trip (issue 18): two in-process
//! daemons, one plain and one recording to MCAP, asked in turn (A, B, A, B, ...) to observe
//! `floor_laptop_box.pcd` and plan at H = 1, so that both see the same machine; prints each
//! one's median and 90th percentile and their ratio, and the daemon's own total from the
//! replies (the rest is the client, the transfer and the daemon's decoding). Goal: the
//! recording within 10%.
//!
//! `cargo bench -p rummage-tests --bench viz_overhead -- [ROUNDS]` (default 200).

use std::time::{Duration, Instant};

use rummage_client::SceneId;
use rummage_client::schemas::bus::PlanRequest;
use rummage_client::schemas::plan::{PlanStatus, PlanStrategy};
use rummage_tests::daemon::{InProcess, config, fixture_observation, free_port};

fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn main() {
    let rounds: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(200);
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap_or_else(|e| panic!("tokio: {e}"));
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("tempdir: {e}"));
    let recording = dir.path().join("viz_overhead.mcap");
    let daemons = runtime.block_on(async {
        let mut out = Vec::new();
        for record in [false, true] {
            let state = dir.path().join(if record { "recording" } else { "plain" });
            std::fs::create_dir_all(&state).unwrap_or_else(|e| panic!("{e}"));
            let mut cfg = config(free_port(), &state);
            if record {
                cfg.foxglove.record = Some(recording.clone());
            }
            out.push(InProcess::start_with_client(cfg).await);
        }
        out
    });
    let scene = SceneId::new("bench").unwrap_or_else(|e| panic!("{e}"));
    let template = fixture_observation(0);
    let request = PlanRequest {
        horizon: 1,
        max_horizon: 1,
        strategy: PlanStrategy::Adaptive,
        ..PlanRequest::for_target([0.04, 0.04, 0.1])
    };
    let mut times = [Vec::new(), Vec::new()];
    let mut daemon_totals = [Vec::new(), Vec::new()];
    // Two warm-up rounds, then the measured ones.
    for round in 0..rounds + 2 {
        for (k, (_, client)) in daemons.iter().enumerate() {
            let mut observation = template.clone();
            observation.sequence = round as u64 + 1;
            let started = Instant::now();
            let reply = runtime
                .block_on(client.observe_and_plan(&scene, observation, request.clone()))
                .unwrap_or_else(|e| panic!("plan: {e}"));
            let ms = started.elapsed().as_secs_f64() * 1e3;
            assert_eq!(reply.plan.status, PlanStatus::Planned);
            if round >= 2 {
                times[k].push(ms);
                daemon_totals[k].push(reply.plan.timings_ms.total);
            }
        }
    }
    runtime.block_on(async {
        for (daemon, client) in daemons {
            let _ = client.close().await;
            daemon.stop().await;
        }
    });
    let mut medians = [0.0; 2];
    for (k, name) in ["plain", "recording"].iter().enumerate() {
        let t = &mut times[k];
        t.sort_by(f64::total_cmp);
        medians[k] = quantile(t, 0.5);
        let d = &mut daemon_totals[k];
        d.sort_by(f64::total_cmp);
        println!(
            "{name:>9}: median {:.1} ms, p90 {:.1} ms over {} round trips; the daemon's own total: median {:.1} ms",
            medians[k],
            quantile(t, 0.9),
            t.len(),
            quantile(d, 0.5)
        );
    }
    let bytes = std::fs::metadata(&recording).map(|m| m.len()).unwrap_or(0);
    println!(
        "recording / plain: {:.3} (median); the recording holds {:.1} MB",
        medians[1] / medians[0],
        bytes as f64 / 1e6
    );
    std::thread::sleep(Duration::from_millis(10));
}
