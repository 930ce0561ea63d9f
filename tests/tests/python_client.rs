//! The Python client (client/python) against a real `rummaged` process (issue 6): it sends
//! a PCD file's cloud and prints the plan. Needs `RUMMAGE_PYTHON`, a Python with
//! eclipse-zenoh and numpy (scripts/test makes that virtualenv and sets it).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;
use std::time::Duration;

use rummage_tests::daemon::{Process, endpoint, free_port, wait_for_daemon};
use rummage_tests::{fixtures, workspace_root};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_6_python_client_plans_a_pcd_file() {
    let Some(python) = std::env::var_os("RUMMAGE_PYTHON") else {
        assert!(
            std::env::var_os("RUMMAGE_REQUIRE_PYTHON").is_none(),
            "RUMMAGE_REQUIRE_PYTHON is set but RUMMAGE_PYTHON is not"
        );
        eprintln!("skipped: set RUMMAGE_PYTHON to a Python with eclipse-zenoh and numpy (scripts/test does)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let daemon = Process::start(port, dir.path(), "for-python");
    wait_for_daemon(&endpoint(port), "for-python", Duration::from_secs(30)).await;
    let output = tokio::task::spawn_blocking(move || {
        Command::new(python)
            .arg(workspace_root().join("client/python/plan_pcd.py"))
            .args(["--connect", &endpoint(port), "--scene", "py", "--json"])
            .args(["--target-samples", "2000", "--placement-samples", "10"])
            .arg(fixtures().join("real/floor_laptop_box.pcd"))
            .output()
            .expect("python runs")
    })
    .await
    .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "python failed: {stderr}");
    let reply: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(reply["scene"], "py");
    assert_eq!(reply["plan"]["status"], "planned");
    assert!(reply["plan"]["info_gain"].as_f64().unwrap() > 0.0);
    assert_eq!(reply["plan"]["actions"][0]["kind"], "push");
    assert_eq!(daemon.interrupt(), Some(0));
}
