//! The closed loop through the daemon over Zenoh (issue 7): a simulated shelf whose target
//! hides behind two objects in a line is searched by a simulated robot until the daemon
//! sees the target; and `rummage demo` itself, as CI runs it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

use rummage_client::schemas::bus::PlanRequest;
use rummage_client::{Client, SceneId};
use rummage_service::math::{Point2, Vector3};
use rummage_service::sim::{
    BusPlanner, Episode, EpisodeConfig, ShelfSize, SimCamera, SimObject, SimShelf, Solid,
};
use rummage_tests::daemon::{InProcess, client_config, config, free_port};
use rummage_tests::demo_summary;

fn block(x: f32, y: f32, size: [f32; 3], colour: [u8; 3], is_target: bool) -> SimObject {
    SimObject {
        solid: Solid::Box(Vector3::from(size)),
        position: Point2::new(x, y),
        yaw: 0.0,
        colour,
        is_target,
    }
}

#[test]
fn issue_7_a_target_behind_two_objects_in_a_line_is_found_through_the_daemon() {
    let camera = SimCamera::in_front(0.55, 0.35, 25.0);
    let shelf = SimShelf {
        size: ShelfSize::default(),
        objects: vec![
            block(0.0, 0.33, [0.04, 0.04, 0.1], [220, 30, 30], true),
            block(0.0, 0.2, [0.09, 0.05, 0.18], [40, 90, 200], false),
            block(0.0, 0.08, [0.12, 0.05, 0.24], [40, 160, 70], false),
        ],
    };
    // The front object hides both the middle one and the target.
    let first = camera.render(&shelf, 0);
    assert_eq!(first.pixels_of(0), 0, "the target starts hidden");
    assert_eq!(first.pixels_of(1), 0, "the middle object starts hidden");

    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let daemon = runtime.block_on(InProcess::start(config(free_port(), dir.path())));
    let client = runtime
        .block_on(Client::connect(client_config(&daemon.endpoint)))
        .unwrap();
    let mut backend = BusPlanner::new(
        client,
        SceneId::new("two-in-a-line").unwrap(),
        runtime.handle().clone(),
    );
    let mut request = PlanRequest::for_target([0.04, 0.04, 0.1]);
    request.target.colour = Some([220, 30, 30]);
    request.target_samples = 4_000;
    request.placement_samples = 20;
    request.max_horizon = 2;
    request.deadline_ms = 60_000;
    let mut episode = Episode {
        shelf,
        config: EpisodeConfig {
            camera,
            request,
            max_iterations: 6,
            seed: 1,
        },
    };
    let mut statuses = Vec::new();
    let end = episode
        .run(&mut backend, |log| statuses.push(log.reply.plan.status))
        .unwrap();
    assert!(end.found, "statuses: {statuses:?}");
    assert!(end.actions >= 2, "both objects had to move: {statuses:?}");
    assert!(end.actions <= 4, "{} actions: {statuses:?}", end.actions);
    // The target really is in view now, and the two objects no longer stand in line.
    let last = camera.render(&episode.shelf, 0);
    assert!(last.pixels_of(0) > 500);
    runtime.block_on(daemon.stop());
}

#[test]
fn issue_7_demo_runs_as_ci_runs_it() {
    let binary = rummage_tests::daemon::daemon_binary().with_file_name("rummage");
    let output = Command::new(binary)
        .args([
            "demo",
            "--objects",
            "4",
            "--json",
            // A debug build perceives and plans slowly: a long deadline.
            "--deadline-ms",
            "120000",
        ])
        .output()
        .expect("rummage runs");
    let (line, stdout) = demo_summary(&output);
    for key in [
        "found",
        "actions",
        "iterations",
        "explored_fraction",
        "plan_ms_median",
        "wall_ms",
    ] {
        assert!(line.get(key).is_some(), "no {key} in {line}");
    }
    assert_eq!(line["found"], true, "{stdout}");
}

#[test]
fn issue_7_demo_connects_to_a_running_daemon_and_draws_each_iteration() {
    use rummage_tests::daemon::{Process, endpoint, free_port};
    let state = tempfile::tempdir().unwrap();
    let pictures = tempfile::tempdir().unwrap();
    let port = free_port();
    let _daemon = Process::start(port, state.path(), "demo-connect");
    let binary = rummage_tests::daemon::daemon_binary().with_file_name("rummage");
    let output = Command::new(binary)
        .args(["--connect", &endpoint(port), "--timeout-ms", "150000", "demo"])
        .args([
            "--objects",
            "4",
            "--json",
            "--deadline-ms",
            "120000",
            "--pictures",
        ])
        .arg(pictures.path())
        .output()
        .expect("rummage runs");
    let (line, stdout) = demo_summary(&output);
    assert_eq!(line["found"], true, "{stdout}");
    let iterations = line["iterations"].as_u64().unwrap();
    assert!(iterations >= 2, "the target starts hidden: {line}");
    let index = std::fs::read_to_string(pictures.path().join("index.html")).unwrap();
    for k in 1..=iterations {
        for name in [
            format!("iteration-{k:02}.png"),
            format!("iteration-{k:02}-plan.png"),
            format!("iteration-{k:02}.pcd"),
        ] {
            let bytes = std::fs::read(pictures.path().join(&name)).unwrap_or_default();
            assert!(bytes.len() > 1000, "{name}: {} bytes", bytes.len());
        }
        assert!(index.contains(&format!("iteration-{k:02}-plan.png")), "{index}");
    }
    // The page opens with how the run ended and how to replay it (issue 14).
    let first = index.find("<h2>").unwrap_or(index.len());
    assert!(index[..first].contains("Target found"), "{index}");
    assert!(index[..first].contains("rummage demo --seed"), "{index}");
    // The replay behind the top views held what the daemon held.
    assert!(!index.contains("the replay failed"), "{index}");
    assert!(!index.contains("refused the report"), "{index}");
}
