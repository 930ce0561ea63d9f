//! The soak of issue 17: `rummaged` as a process, 16 scenes each driven by its own client
//! (observe and plan in one query, then the next), for 10 minutes, with one kill -9 and a
//! restart in the middle. Reports RSS over time, the errors by kind, and the acknowledged
//! observations lost across the crash (must be 0).
//!
//! `cargo build --release -p rummage-service --bin rummaged && cargo bench -p rummage-tests
//! --bench soak -- [MINUTES] [SCENES]`
#![allow(clippy::unwrap_used, clippy::expect_used)] // a benchmark run by hand: fail loudly

use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use rummage_client::schemas::bus::PlanRequest;
use rummage_client::{Client, ClientConfig, SceneId};
use rummage_tests::daemon::{Process, endpoint, fixture_observation, free_port, wait_for_daemon};
use tokio::sync::Mutex;

/// What one scene's client saw.
#[derive(Debug, Default)]
struct Driven {
    /// The highest sequence number a plan reply acknowledged.
    acknowledged: Option<u64>,
    /// Plans answered.
    plans: u64,
    /// Errors by their display, shortened.
    errors: BTreeMap<String, u64>,
}

fn kind(e: &rummage_client::ClientError) -> String {
    use rummage_client::ClientError as E;
    match e {
        E::Daemon { code, .. } => format!("daemon: {}", code.words()),
        E::NoDaemon { .. } => "no daemon".into(),
        E::NoReply { .. } => "no reply".into(),
        E::Untrusted { .. } => "untrusted".into(),
        E::Zenoh(_) => "zenoh".into(),
        E::Codec(_) => "codec".into(),
    }
}

fn rss_mb(pid: u32) -> Option<f64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb / 1024.0)
}

async fn drive(endpoint: String, scene: SceneId, stop: Arc<AtomicBool>, seen: Arc<Mutex<Driven>>) {
    let config = ClientConfig {
        timeout: Duration::from_secs(10),
        ..ClientConfig::connect_to(&endpoint)
    };
    let request = PlanRequest {
        deadline_ms: 10_000,
        ..PlanRequest::for_target([0.04, 0.04, 0.1])
    };
    let mut sequence = 0_u64;
    let mut client: Option<Client> = None;
    while !stop.load(Ordering::Relaxed) {
        let c = match &client {
            Some(c) => c.clone(),
            None => match Client::connect(config.clone()).await {
                Ok(c) => {
                    client = Some(c.clone());
                    c
                }
                Err(e) => {
                    *seen.lock().await.errors.entry(kind(&e)).or_default() += 1;
                    tokio::time::sleep(Duration::from_millis(500)).await;
                    continue;
                }
            },
        };
        sequence += 1;
        match c
            .observe_and_plan(&scene, fixture_observation(sequence), request.clone())
            .await
        {
            Ok(_) => {
                let mut s = seen.lock().await;
                s.acknowledged = Some(sequence);
                s.plans += 1;
            }
            Err(e) => {
                *seen.lock().await.errors.entry(kind(&e)).or_default() += 1;
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
        }
    }
    if let Some(c) = client {
        let _ = c.close().await;
    }
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let minutes: f64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(10.0);
    let scenes: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(16);
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .unwrap();
    runtime.block_on(async move {
        let dir = tempfile::tempdir().unwrap();
        let port = free_port();
        let ep = endpoint(port);
        let mut daemon = Process::start(port, dir.path(), "soak");
        wait_for_daemon(&ep, "soak", Duration::from_secs(30)).await;
        let stop = Arc::new(AtomicBool::new(false));
        let mut drivers = Vec::new();
        let mut seen = Vec::new();
        for k in 0..scenes {
            let scene = SceneId::new(format!("soak-{k:02}")).unwrap();
            let s = Arc::new(Mutex::new(Driven::default()));
            seen.push((scene.clone(), s.clone()));
            drivers.push(tokio::spawn(drive(ep.clone(), scene, stop.clone(), s)));
        }
        let total = Duration::from_secs_f64(minutes * 60.0);
        let started = Instant::now();
        let mut killed = false;
        let mut samples = Vec::new();
        let mut lost_at_restart = 0;
        while started.elapsed() < total {
            tokio::time::sleep(Duration::from_secs(10)).await;
            let rss = rss_mb(daemon.child.id()).unwrap_or(f64::NAN);
            samples.push((started.elapsed().as_secs(), rss));
            println!("t {:>4} s  rss {rss:7.1} MB", started.elapsed().as_secs());
            if !killed && started.elapsed() >= total / 2 {
                // Whatever was acknowledged before the crash must be there after it.
                let mut before = Vec::new();
                for (_, s) in &seen {
                    before.push(s.lock().await.acknowledged);
                }
                daemon.kill();
                println!("t {:>4} s  kill -9, restart", started.elapsed().as_secs());
                daemon = Process::start(port, dir.path(), "soak");
                wait_for_daemon(&ep, "soak", Duration::from_secs(60)).await;
                let check = Client::connect(ClientConfig::connect_to(&ep)).await.unwrap();
                for ((scene, _), acked) in seen.iter().zip(before) {
                    let last = check.world(scene, false).await.ok().and_then(|w| w.summary.last_sequence);
                    if acked.is_some_and(|a| last.is_none_or(|l| l < a)) {
                        lost_at_restart += 1;
                        println!("{scene}: acknowledged {acked:?}, after the restart {last:?}");
                    }
                }
                check.close().await.unwrap();
                killed = true;
            }
        }
        stop.store(true, Ordering::Relaxed);
        for d in drivers {
            let _ = d.await;
        }
        // At the end, every scene holds at least what was last acknowledged.
        let check = Client::connect(ClientConfig::connect_to(&ep)).await.unwrap();
        let (mut plans, mut lost_at_end) = (0, 0);
        let mut errors: BTreeMap<String, u64> = BTreeMap::new();
        for (scene, s) in &seen {
            let s = s.lock().await;
            plans += s.plans;
            for (k, n) in &s.errors {
                *errors.entry(k.clone()).or_default() += n;
            }
            let last = check.world(scene, false).await.ok().and_then(|w| w.summary.last_sequence);
            if s.acknowledged.is_some_and(|a| last.is_none_or(|l| l < a)) {
                lost_at_end += 1;
            }
        }
        check.close().await.unwrap();
        let rss: Vec<f64> = samples.iter().map(|(_, r)| *r).collect();
        let peak = rss.iter().copied().fold(0.0, f64::max);
        println!(
            "soak: {scenes} scenes, {minutes} min, one kill -9 at the half: {plans} plans answered, peak RSS {peak:.1} MB, last {:.1} MB",
            rss.last().copied().unwrap_or(f64::NAN)
        );
        println!("errors: {errors:?}");
        println!("acknowledged but lost: {lost_at_restart} at the restart, {lost_at_end} at the end");
        assert_eq!(lost_at_restart + lost_at_end, 0, "acknowledged observations were lost");
        let _ = daemon.interrupt();
    });
}
