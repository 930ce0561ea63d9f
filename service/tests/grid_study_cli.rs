//! `rummage grid-study` end to end: the issue's claims about the planners, the JSON lines,
//! the figures, and the typed errors for bad input (issue 2).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test fails loudly on bad data

use std::process::{Command, Output};

use serde_json::Value;

fn rummage(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rummage"))
        .args(args)
        .output()
        .expect("the rummage binary runs")
}

fn json_lines(out: &Output) -> Vec<Value> {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("every stdout line is JSON"))
        .collect()
}

fn study(args: &[&str]) -> Vec<Value> {
    let mut all = vec!["grid-study", "--json"];
    all.extend_from_slice(args);
    json_lines(&rummage(&all))
}

fn by_objects(lines: &[Value]) -> Vec<(u64, &Value)> {
    lines
        .iter()
        .map(|l| (l["objects"].as_u64().unwrap(), l))
        .collect()
}

#[test]
fn issue_2_random_needs_at_least_1_5x_the_actions_of_adaptive_on_3x4() {
    let common = [
        "--rows",
        "3",
        "--cols",
        "4",
        "--objects",
        "4-9",
        "--placements",
        "50",
        "--horizon",
        "2",
        "--seed",
        "1",
    ];
    let adaptive = study(&[&common[..], &["--planner", "adaptive"]].concat());
    let random = study(&[&common[..], &["--planner", "random"]].concat());
    assert_eq!(adaptive.len(), 6);
    for ((n, a), (_, r)) in by_objects(&adaptive).into_iter().zip(by_objects(&random)) {
        let ratio = r["mean_actions"].as_f64().unwrap() / a["mean_actions"].as_f64().unwrap();
        assert!(ratio >= 1.5, "{n} objects: random/adaptive = {ratio:.2}");
        assert_eq!(a["ends"]["no_informative_sequence"], 0, "{n} objects: {a}");
        assert_eq!(a["ends"]["action_cap"], 0);
        assert_eq!(a["placements"], 50);
    }
}

#[test]
fn issue_2_fixed_h1_leaves_more_unexplored_than_adaptive_on_4x4() {
    let common = [
        "--rows",
        "4",
        "--cols",
        "4",
        "--objects",
        "8-12",
        "--placements",
        "20",
        "--horizon",
        "1",
        "--seed",
        "1",
    ];
    let adaptive = study(&[&common[..], &["--planner", "adaptive"]].concat());
    let fixed = study(&[&common[..], &["--planner", "fixed"]].concat());
    for ((n, a), (_, f)) in by_objects(&adaptive).into_iter().zip(by_objects(&fixed)) {
        let (ua, uf) = (
            a["mean_unknown"].as_f64().unwrap(),
            f["mean_unknown"].as_f64().unwrap(),
        );
        assert!(uf > ua, "{n} objects: fixed {uf} vs adaptive {ua}");
    }
}

#[test]
fn per_placement_lines_precede_their_summary_and_reproduce() {
    let args = [
        "--objects",
        "3-4",
        "--placements",
        "5",
        "--per-placement",
        "--seed",
        "9",
    ];
    let lines = study(&args);
    assert_eq!(lines.len(), 12);
    for (i, line) in lines.iter().enumerate() {
        if i % 6 == 5 {
            assert!(line.get("mean_actions").is_some());
            let ends: u64 = line["ends"]
                .as_object()
                .unwrap()
                .values()
                .map(|v| v.as_u64().unwrap())
                .sum();
            assert_eq!(ends, 5);
        } else {
            for key in [
                "placement",
                "actions",
                "unknown",
                "complete",
                "end",
                "plan_ms",
                "horizons",
            ] {
                assert!(line.get(key).is_some(), "missing {key} in {line}");
            }
            let placement = line["placement"].as_array().unwrap();
            assert_eq!(placement.len(), if i < 6 { 3 } else { 4 });
        }
    }
    let again = study(&args);
    let strip = |v: &Vec<Value>| -> Vec<Value> {
        v.iter()
            .map(|l| {
                let mut l = l.clone();
                l.as_object_mut().unwrap().remove("plan_ms");
                l.as_object_mut().unwrap().remove("mean_plan_ms");
                l
            })
            .collect()
    };
    assert_eq!(strip(&lines), strip(&again), "a seed reproduces the study");
}

#[test]
fn placements_file_is_explored_as_given() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("p.json");
    std::fs::write(&file, "[[2,4,5,7,8,10],[0,1],[3,11]]").unwrap();
    let lines = study(&["--placements-file", file.to_str().unwrap(), "--per-placement"]);
    // Grouped by object count: the two 2-object placements, then the 6-object one.
    assert_eq!(lines[0]["placement"], serde_json::json!([0, 1]));
    assert_eq!(lines[1]["placement"], serde_json::json!([3, 11]));
    assert_eq!(lines[2]["objects"], 2);
    assert_eq!(lines[3]["placement"], serde_json::json!([2, 4, 5, 7, 8, 10]));
    assert_eq!(lines[4]["objects"], 6);
    assert_eq!(lines[4]["complete_fraction"], 1.0);
}

#[test]
fn plot_writes_svg_and_png() {
    let dir = tempfile::tempdir().unwrap();
    let out = rummage(&[
        "grid-study",
        "--objects",
        "2-5",
        "--placements",
        "4",
        "--plot",
        dir.path().to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let png = names.iter().find(|n| n.ends_with(".png")).expect("a PNG");
    let svg = names.iter().find(|n| n.ends_with(".svg")).expect("an SVG");
    let png = std::fs::read(dir.path().join(png)).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(dir.path().join(svg)).unwrap();
    assert!(svg.contains("<svg") && svg.contains("mean actions"));
}

fn assert_bad_input(args: &[&str], needle: &str) {
    let out = rummage(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    assert!(stderr.contains(needle), "{args:?}: `{stderr}` lacks `{needle}`");
    assert!(out.stdout.is_empty());
}

#[test]
fn bad_input_is_one_line_and_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    assert_bad_input(
        &["grid-study", "--objects", "13"],
        "13 objects do not fit in 12 cells",
    );
    assert_bad_input(&["grid-study", "--rows", "0"], "at least one row");
    assert_bad_input(&["grid-study", "--rows", "9", "--cols", "8"], "at most 64 cells");
    assert_bad_input(&["grid-study", "--objects", "5-2"], "empty");
    let out_of_range = write("range.json", "[[0, 12]]");
    assert_bad_input(
        &["grid-study", "--placements-file", &out_of_range],
        "cell index 12 is out of range",
    );
    let repeated = write("repeated.json", "[[3, 3]]");
    assert_bad_input(
        &["grid-study", "--placements-file", &repeated],
        "cell index 3 appears more than once",
    );
    let malformed = write("malformed.json", "[[0, -1]]");
    assert_bad_input(&["grid-study", "--placements-file", &malformed], "malformed");
    let not_json = write("text.json", "hello");
    assert_bad_input(&["grid-study", "--placements-file", &not_json], "malformed");
    let missing = dir.path().join("missing.json");
    assert_bad_input(
        &["grid-study", "--placements-file", missing.to_str().unwrap()],
        "cannot read placements file",
    );
    assert_bad_input(&["grid-study", "--planner", "astar"], "astar");
}
