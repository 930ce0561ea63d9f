//! docs/protocol.md stays true: every JSON example decodes as the message it is labelled
//! with, and every key expression the schemas build is in its table.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use rummage_schemas::bus::*;
use rummage_schemas::keys::{SceneId, SceneKey};
use rummage_schemas::{Encoding, decode};
use rummage_tests::{protocol_examples, workspace_root};

fn check(label: &str, json: &str) -> Result<(), String> {
    let b = json.as_bytes();
    let e = Encoding::Json;
    let r = match label {
        "ObservationPut" => decode::<ObservationPut>(b, e).map(drop),
        "PlanRequest" => decode::<PlanRequest>(b, e).map(drop),
        "PlanReply" => decode::<PlanReply>(b, e).map(drop),
        "WorldRequest" => decode::<WorldRequest>(b, e).map(drop),
        "WorldReply" => decode::<WorldReply>(b, e).map(drop),
        "ExecutedPut" => decode::<ExecutedPut>(b, e).map(drop),
        "ResetRequest" => decode::<ResetRequest>(b, e).map(drop),
        "ResetReply" => decode::<ResetReply>(b, e).map(drop),
        "Event" => decode::<Event>(b, e).map(drop),
        "DaemonStatus" => decode::<DaemonStatus>(b, e).map(drop),
        "ErrorReply" => decode::<ErrorReply>(b, e).map(drop),
        other => return Err(format!("unknown label {other}")),
    };
    r.map_err(|e| format!("{label}: {e}"))
}

#[test]
fn issue_6_protocol_doc_examples_decode() {
    let text = std::fs::read_to_string(workspace_root().join("docs/protocol.md")).unwrap();
    let mut checked = Vec::new();
    for (label, json) in protocol_examples() {
        check(&label, &json).unwrap();
        checked.push(label);
    }
    for label in [
        "ObservationPut",
        "PlanRequest",
        "PlanReply",
        "WorldRequest",
        "WorldReply",
        "ExecutedPut",
        "ResetRequest",
        "ResetReply",
        "Event",
        "DaemonStatus",
        "ErrorReply",
    ] {
        assert!(checked.iter().any(|c| c == label), "no example of {label}");
    }
    let scene = SceneId::new("s").unwrap();
    for part in SceneKey::ALL {
        let key = part.of(&scene).replace("/s/", "/<scene>/");
        assert!(text.contains(&format!("`{key}`")), "{key} is not documented");
    }
}

#[test]
fn issue_6_deploy_config_is_the_defaults_but_for_port_and_state_dir() {
    use rummage_schemas::config::DaemonConfig;
    let text = std::fs::read_to_string(workspace_root().join("deploy/rummaged.toml")).unwrap();
    let deployed: DaemonConfig = toml::from_str(&text).unwrap();
    let mut expected = DaemonConfig {
        state_dir: Some("/var/lib/rummage".into()),
        ..DaemonConfig::default()
    };
    expected.zenoh.listen = vec!["tcp/0.0.0.0:7447".into()];
    assert_eq!(deployed, expected);
}

#[test]
fn issue_8_the_deploy_configs_ros2_example_parses_when_uncommented() {
    use rummage_schemas::config::DaemonConfig;
    use rummage_schemas::ros2::Ros2KeyStyle;
    let text = std::fs::read_to_string(workspace_root().join("deploy/rummaged.toml")).unwrap();
    let start = text.find("# [[ros2]]").expect("the example is there");
    let uncommented: String = text[start..]
        .lines()
        .map(|l| l.strip_prefix("# ").unwrap_or(l))
        .collect::<Vec<_>>()
        .join("\n");
    let config: DaemonConfig = toml::from_str(&uncommented).unwrap();
    assert_eq!(config.ros2.len(), 1);
    let feed = &config.ros2[0];
    assert_eq!(feed.topic, "/camera/depth/points");
    assert_eq!(feed.key_style, Ros2KeyStyle::RmwZenoh);
    assert!(feed.world_from_camera.is_some() && feed.workspace.is_some());
}

#[test]
fn issue_8_the_fleet_configs_split_the_scenes_between_two_client_daemons() {
    use rummage_schemas::config::DaemonConfig;
    use rummage_schemas::keys::ScenePattern;
    let load = |name: &str| -> DaemonConfig {
        let text = std::fs::read_to_string(workspace_root().join("deploy/fleet").join(name)).unwrap();
        toml::from_str(&text).unwrap()
    };
    let (kitchen, pantry) = (load("kitchen.toml"), load("pantry.toml"));
    assert_ne!(kitchen.id, pantry.id);
    for c in [&kitchen, &pantry] {
        assert_eq!(c.zenoh.mode, "client");
        assert!(!c.zenoh.connect.is_empty() && c.zenoh.listen.is_empty());
    }
    let (k, p) = (
        ScenePattern::new(&kitchen.scenes).unwrap(),
        ScenePattern::new(&pantry.scenes).unwrap(),
    );
    assert!(k.matches("kitchen-fridge") && !p.matches("kitchen-fridge"));
    assert!(p.matches("pantry-shelf") && !k.matches("pantry-shelf"));
}
