//! The online `rummage` commands as a person reads them (issue 14): a latest observation is
//! a number, not Rust's `Some(..)`, and a refusal is said in words on stderr, with the
//! daemon's code kept in the `--json` output.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::{Command, Output};
use std::time::Duration;

use rummage_tests::daemon::{Process, daemon_binary, endpoint, free_port, wait_for_daemon};
use rummage_tests::fixtures;

fn rummage(endpoint: &str, args: &[&str]) -> Output {
    Command::new(daemon_binary().with_file_name("rummage"))
        .args(["--connect", endpoint, "--timeout-ms", "120000"])
        .args(args)
        .output()
        .expect("rummage runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_14_online_commands_print_numbers_and_refusals_in_words() {
    let state = tempfile::tempdir().unwrap();
    let port = free_port();
    let daemon = Process::start(port, state.path(), "cli-words");
    let at = endpoint(port);
    wait_for_daemon(&at, "cli-words", Duration::from_secs(30)).await;
    let fixture = fixtures().join("real/floor_laptop_box.pcd");
    let fixture = fixture.to_str().unwrap().to_string();
    let at2 = at.clone();
    let outputs = tokio::task::spawn_blocking(move || {
        let plan = rummage(
            &at2,
            &[
                "plan",
                "--scene",
                "words",
                "--target-size",
                "0.04,0.04,0.1",
                "--target-samples",
                "2000",
                "--placement-samples",
                "10",
                "--observe",
                &fixture,
            ],
        );
        let world = rummage(&at2, &["world", "--scene", "words"]);
        let status = rummage(&at2, &["status"]);
        let refused = rummage(&at2, &["world", "--scene", "nobody"]);
        let refused_json = rummage(&at2, &["world", "--scene", "nobody", "--json"]);
        (plan, world, status, refused, refused_json)
    })
    .await
    .unwrap();
    let (plan, world, status, refused, refused_json) = outputs;
    assert!(plan.status.success(), "{}", text(&plan.stderr));

    for (what, out) in [("world", &world), ("status", &status)] {
        assert!(out.status.success(), "{what}: {}", text(&out.stderr));
        let stdout = text(&out.stdout);
        assert!(!stdout.contains("Some("), "{what}: {stdout}");
        let after = stdout
            .split("latest")
            .nth(1)
            .unwrap_or_else(|| panic!("{what}: {stdout}"));
        let number = after
            .trim_start_matches([' ', ':'])
            .trim_start_matches("observation ");
        assert!(
            number.starts_with(|c: char| c.is_ascii_digit()),
            "{what}: {stdout}"
        );
    }

    assert_eq!(refused.status.code(), Some(2));
    let stderr = text(&refused.stderr);
    assert!(stderr.contains("the daemon refused (unknown scene)"), "{stderr}");
    assert!(!stderr.contains("UnknownScene"), "{stderr}");
    assert_eq!(refused_json.status.code(), Some(2));
    let reply: serde_json::Value = serde_json::from_str(text(&refused_json.stdout).trim()).unwrap();
    assert_eq!(reply["code"], "unknown_scene", "{reply}");
    assert_eq!(daemon.interrupt(), Some(0));
}
