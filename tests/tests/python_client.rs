//! The Python client (client/python) against a real `rummaged` process (issue 6): it sends
//! a PCD file's cloud and prints the plan. Needs `RUMMAGE_PYTHON`, a Python with
//! eclipse-zenoh and numpy (scripts/test makes that virtualenv and sets it).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::ffi::OsString;
use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

use rummage_tests::daemon::{Process, endpoint, free_port, wait_for_daemon};
use rummage_tests::{fixtures, workspace_root};

/// The Python to run the client with, or `None` to skip (only when
/// `RUMMAGE_REQUIRE_PYTHON` is unset: scripts/test sets both).
fn python() -> Option<OsString> {
    let python = std::env::var_os("RUMMAGE_PYTHON");
    if python.is_none() {
        assert!(
            std::env::var_os("RUMMAGE_REQUIRE_PYTHON").is_none(),
            "RUMMAGE_REQUIRE_PYTHON is set but RUMMAGE_PYTHON is not"
        );
        eprintln!(
            "skipped: set RUMMAGE_PYTHON to a Python with `pip install ./client/python` (scripts/test does)"
        );
    }
    python
}

/// Starts a `rummaged` process named `id`, runs `python` with the arguments `args` makes
/// of the daemon's endpoint (in `cwd`, if given), checks that it succeeded and that the
/// daemon then stops cleanly; returns what Python printed.
async fn run_against_daemon(
    python: OsString,
    id: &str,
    cwd: Option<PathBuf>,
    args: impl FnOnce(&str) -> Vec<OsString> + Send + 'static,
) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let daemon = Process::start(port, dir.path(), id);
    wait_for_daemon(&endpoint(port), id, Duration::from_secs(30)).await;
    let output = tokio::task::spawn_blocking(move || {
        let mut command = Command::new(python);
        if let Some(cwd) = cwd {
            command.current_dir(cwd);
        }
        command.args(args(&endpoint(port))).output().expect("python runs")
    })
    .await
    .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "python failed: {stderr}");
    assert_eq!(daemon.interrupt(), Some(0));
    output.stdout
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_6_python_client_plans_a_pcd_file() {
    let Some(python) = python() else { return };
    let stdout = run_against_daemon(python, "for-python", None, |endpoint| {
        let mut args: Vec<OsString> = vec![workspace_root().join("client/python/plan_pcd.py").into()];
        for a in ["--connect", endpoint, "--scene", "py", "--json"] {
            args.push(a.into());
        }
        for a in ["--target-samples", "2000", "--placement-samples", "10"] {
            args.push(a.into());
        }
        args.push(fixtures().join("real/floor_laptop_box.pcd").into());
        args
    })
    .await;
    let reply: serde_json::Value = serde_json::from_slice(&stdout).unwrap();
    assert_eq!(reply["scene"], "py");
    assert_eq!(reply["plan"]["status"], "planned");
    assert!(reply["plan"]["info_gain"].as_f64().unwrap() > 0.0);
    assert_eq!(reply["plan"]["actions"][0]["kind"], "push");
}

/// What `observe(..., wait=True)` checks, run from outside the checkout, so that the
/// package pip installed is the one imported.
const OBSERVE_AND_WAIT: &str = r#"
import sys, rummage_client as rc
assert "site-packages" in rc.__file__, rc.__file__
client = rc.Client([sys.argv[1]], timeout=60.0)
cloud = rc.read_pcd(sys.argv[2])
done = client.observe("waits", rc.observation(cloud, 5), wait=True)
assert done["sequence"] == 5 and done["objects"] >= 2, done
bad = dict(cloud, data=__import__("base64").b64encode(b"\xff" * len(cloud["data"])).decode())
try:
    client.observe("waits", rc.observation(bad, 6), wait=True)
    raise SystemExit("a cloud of NaN points was not refused")
except rc.RummageError as e:
    assert e.code == "bad_cloud", e.code
try:
    client.observe("waits", rc.observation(cloud, 5), wait=True)
    raise SystemExit("an old sequence number was not refused")
except rc.RummageError as e:
    assert e.code == "invalid_parameter", e.code
client.close()
print("ok")
"#;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_14_pip_installed_client_observes_and_waits_for_the_outcome() {
    let Some(python) = python() else { return };
    let outside = tempfile::tempdir().unwrap();
    let stdout = run_against_daemon(
        python,
        "for-python-wait",
        Some(outside.path().to_path_buf()),
        |endpoint| {
            vec![
                "-c".into(),
                OBSERVE_AND_WAIT.into(),
                endpoint.into(),
                fixtures().join("real/floor_laptop_box.pcd").into(),
            ]
        },
    )
    .await;
    assert_eq!(String::from_utf8_lossy(&stdout).trim(), "ok");
}

/// A forger on the bus answers every query under `rummage/**` with a world of its own:
/// the client takes only the daemon's reply (issue 17, item 1).
const IGNORES_A_FORGER: &str = r#"
import json, sys, time, zenoh, rummage_client as rc
client = rc.Client([sys.argv[1]], timeout=60.0)
cloud = rc.read_pcd(sys.argv[2])
client.plan("forged", rc.plan_request([0.04, 0.04, 0.1], target_samples=2000, placement_samples=10,
                                      observe=rc.observation(cloud, 1), deadline_ms=60000))
genuine = client.world("forged")
forged = json.loads(json.dumps(genuine))
forged["summary"]["observations"] = 999999
conf = zenoh.Config()
conf.insert_json5("mode", '"client"')
conf.insert_json5("connect/endpoints", json.dumps([sys.argv[1]]))
conf.insert_json5("scouting/multicast/enabled", "false")
forger = zenoh.open(conf)
answer = lambda q: q.reply(q.key_expr, json.dumps(forged).encode(), encoding=rc.JSON)
queryable = forger.declare_queryable("rummage/**", answer)
time.sleep(0.5)
try:
    for attempt in range(5):
        world = client.world("forged")
        assert world["summary"]["observations"] == genuine["summary"]["observations"], (attempt, world["summary"])
finally:
    forger.close()
    client.close()
print("ok")
"#;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_17_python_client_takes_replies_only_from_a_daemon_session() {
    let Some(python) = python() else { return };
    let stdout = run_against_daemon(python, "for-python-forged", None, |endpoint| {
        vec![
            "-c".into(),
            IGNORES_A_FORGER.into(),
            endpoint.into(),
            fixtures().join("real/floor_laptop_box.pcd").into(),
        ]
    })
    .await;
    assert_eq!(String::from_utf8_lossy(&stdout).trim(), "ok");
}

/// The Python client's bincode observation (issue 19) is the message its JSON says, byte
/// for byte as the daemon's codec writes it, options and all; and the daemon integrates one
/// sent that way and plans on it.
const BINCODE_OBSERVATION: &str = r#"
import base64, json, sys, rummage_client as rc
cloud = rc.read_pcd(sys.argv[2], raw_data=True)
obs = rc.observation(cloud, 7)
obs["stamp_ns"] = 1234567890123
obs["world_from_camera"] = {"translation": [0.0, -0.55, 0.35], "rotation_xyzw": [0.0, 0.0, 0.0, 1.0]}
obs["intrinsics"] = {"width": 640, "height": 480, "fx": 525.0, "fy": 525.0, "cx": 319.5, "cy": 239.5}
obs["workspace"] = {"min": [-0.5, -0.1, 0.3], "max": [0.5, 0.4, 1.1]}
with open(sys.argv[3], "wb") as f:
    f.write(rc.encode_observation(obs))
as_json = dict(obs, cloud=dict(cloud, data=base64.b64encode(cloud["data"]).decode("ascii")))
with open(sys.argv[4], "w") as f:
    json.dump(as_json, f)
client = rc.Client([sys.argv[1]], timeout=60.0)
done = client.observe("bincode", rc.observation(cloud, 1), wait=True, encoding="bincode")
assert done["sequence"] == 1, done
reply = client.plan("bincode", dict(rc.plan_request([0.04, 0.04, 0.1], target_samples=2000,
                                                     placement_samples=10, deadline_ms=60000),
                                    after_sequence=1))
assert reply["observation_sequence"] == 1, reply
again = client.observe_and_plan("bincode", rc.observation(cloud, 2),
                                rc.plan_request([0.04, 0.04, 0.1], target_samples=2000,
                                                placement_samples=10, deadline_ms=60000))
assert again["observation_sequence"] == 2 and again["iteration"] == 2, again
try:  # an old sequence number, refused: the plan is on observation 2
    client.observe_and_plan("bincode", rc.observation(cloud, 1),
                            rc.plan_request([0.04, 0.04, 0.1], target_samples=2000,
                                            placement_samples=10, deadline_ms=60000))
except rc.RummageError as e:
    assert e.code == "planned_on_another_observation", e
else:
    raise AssertionError("a plan on observation 2 was taken as one on observation 1")
client.close()
print(reply["plan"]["status"])
"#;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_19_python_client_sends_observations_as_bincode() {
    use rummage_client::schemas::bus::ObservationPut;
    use rummage_client::schemas::codec::{Encoding, decode, encode};
    let Some(python) = python() else { return };
    let out = tempfile::tempdir().unwrap();
    let (bin, json) = (out.path().join("obs.bin"), out.path().join("obs.json"));
    let (b, j) = (bin.clone(), json.clone());
    let stdout = run_against_daemon(python, "for-python-bincode", None, move |endpoint| {
        vec![
            "-c".into(),
            BINCODE_OBSERVATION.into(),
            endpoint.into(),
            fixtures().join("real/floor_laptop_box.pcd").into(),
            b.into(),
            j.into(),
        ]
    })
    .await;
    let status = String::from_utf8_lossy(&stdout).trim().to_string();
    assert!(
        ["planned", "explored", "target_visible"].contains(&status.as_str()),
        "{status}"
    );
    let bytes = std::fs::read(&bin).unwrap();
    let from_bincode: ObservationPut =
        decode(&bytes, Encoding::Bincode).expect("the daemon's codec reads it");
    let from_json: ObservationPut = decode(&std::fs::read(&json).unwrap(), Encoding::Json).unwrap();
    assert_eq!(from_bincode, from_json);
    assert_eq!(
        encode(&from_json, Encoding::Bincode).unwrap(),
        bytes,
        "byte for byte"
    );
    assert_eq!(
        from_bincode.cloud.data.len(),
        640 * 480 * from_bincode.cloud.point_step as usize
    );
    assert!(from_bincode.world_from_camera.is_some() && from_bincode.workspace.is_some());
}
