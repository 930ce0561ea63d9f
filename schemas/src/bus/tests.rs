//! Golden bytes: the wire forms of the bus messages must not change by accident.

use super::*;
use crate::codec::{Encoding, decode, encode};

fn request() -> PlanRequest {
    PlanRequest {
        seed: 7,
        ..PlanRequest::for_target([0.04, 0.04, 0.1])
    }
}

#[test]
fn plan_request_json_golden() {
    let json = String::from_utf8(encode(&request(), Encoding::Json).unwrap()).unwrap();
    assert_eq!(
        json,
        r#"{"version":5,"target":{"size":[0.04,0.04,0.1],"colour":null},"horizon":1,"max_horizon":3,"target_samples":20000,"placement_samples":50,"seed":7,"deadline_ms":10000,"after_sequence":null,"observation":null,"strategy":"belief","hidden_density_per_m":null}"#
    );
    assert_eq!(
        decode::<PlanRequest>(json.as_bytes(), Encoding::Json).unwrap(),
        request()
    );
}

#[test]
fn plan_request_bincode_golden() {
    let bytes = encode(&request(), Encoding::Bincode).unwrap();
    let f = |x: f32| x.to_le_bytes();
    let mut expected = vec![5u8]; // version; then the size, an array: no length
    for x in [0.04f32, 0.04, 0.1] {
        expected.extend(f(x));
    }
    expected.push(0); // no colour
    expected.extend([1, 3]); // horizons
    expected.extend([251, 0x20, 0x4e]); // 20,000 as a u16 varint
    expected.push(50);
    expected.push(7);
    expected.extend([251, 0x10, 0x27]); // 10,000
    expected.extend([0, 0]); // no sequence, no observation
    expected.push(1); // strategy: belief (the variant index)
    expected.push(0); // no hidden density: learnt
    assert_eq!(bytes, expected);
    assert_eq!(
        decode::<PlanRequest>(&bytes, Encoding::Bincode).unwrap(),
        request()
    );
}

#[test]
fn error_reply_golden() {
    let reply = ErrorReply {
        version: 2,
        code: ErrorCode::UnknownScene,
        message: "no".into(),
    };
    let json = String::from_utf8(encode(&reply, Encoding::Json).unwrap()).unwrap();
    assert_eq!(json, r#"{"version":2,"code":"unknown_scene","message":"no"}"#);
    let bytes = encode(&reply, Encoding::Bincode).unwrap();
    assert_eq!(bytes, [2, 7, 2, b'n', b'o']);
}

#[test]
fn event_json_names_its_kind() {
    let event = Event {
        version: 2,
        scene: "s".into(),
        stamp_ms: 5,
        event: EventKind::TargetFound { object: Some(2) },
    };
    let json = String::from_utf8(encode(&event, Encoding::Json).unwrap()).unwrap();
    assert_eq!(
        json,
        r#"{"version":2,"scene":"s","stamp_ms":5,"event":{"target_found":{"object":2}}}"#
    );
    assert_eq!(decode::<Event>(json.as_bytes(), Encoding::Json).unwrap(), event);
    let bytes = encode(&event, Encoding::Bincode).unwrap();
    assert_eq!(decode::<Event>(&bytes, Encoding::Bincode).unwrap(), event);
}

#[test]
fn world_request_golden() {
    let req = WorldRequest {
        version: 2,
        snapshot: true,
    };
    assert_eq!(encode(&req, Encoding::Bincode).unwrap(), [2, 1]);
    assert_eq!(
        encode(&req, Encoding::Json).unwrap(),
        br#"{"version":2,"snapshot":true}"#
    );
}

#[test]
fn versions_are_read_before_the_rest() {
    let bytes = encode(&request(), Encoding::Bincode).unwrap();
    assert_eq!(
        peek_version(&bytes, Encoding::Bincode),
        Some(crate::PROTOCOL_VERSION)
    );
    assert_eq!(check_version(&bytes, Encoding::Bincode), Ok(()));
    let future = br#"{"version":9,"whatever":[]}"#;
    assert_eq!(
        check_version(future, Encoding::Json),
        Err(VersionError::Unsupported {
            got: 9,
            expected: crate::PROTOCOL_VERSION
        })
    );
    assert_eq!(check_version(b"[]", Encoding::Json), Err(VersionError::Missing));
    assert_eq!(check_version(b"", Encoding::Bincode), Err(VersionError::Missing));
}

#[test]
fn issue_14_truncated_json_is_malformed_not_versionless() {
    let truncated = br#"{"version":2,"horizon":"#;
    assert!(matches!(
        check_version(truncated, Encoding::Json),
        Err(VersionError::Malformed { line: 1, .. })
    ));
    assert!(matches!(
        check_version(b"{\"version\":", Encoding::Json),
        Err(VersionError::Malformed { .. })
    ));
    // Valid JSON whose version cannot be read is still `Missing`.
    assert_eq!(
        check_version(br#"{"horizon":1}"#, Encoding::Json),
        Err(VersionError::Missing)
    );
    assert_eq!(
        check_version(br#"{"version":"one"}"#, Encoding::Json),
        Err(VersionError::Missing)
    );
}

#[test]
fn mimes_name_encodings() {
    assert_eq!(Encoding::from_mime("application/json"), Some(Encoding::Json));
    assert_eq!(Encoding::from_mime("zenoh/bytes"), Some(Encoding::Bincode));
    assert_eq!(
        Encoding::from_mime("application/octet-stream;x"),
        Some(Encoding::Bincode)
    );
    assert_eq!(Encoding::from_mime("text/plain"), None);
    for e in [Encoding::Json, Encoding::Bincode] {
        assert_eq!(Encoding::from_mime(e.mime()), Some(e));
    }
}

/// Protocol 2: a plan's status and a move's kind are enums, names in JSON and variant
/// indices in bincode (issue 15).
#[test]
fn issue_15_plan_status_and_move_kind_golden() {
    use crate::plan::{MoveKind, PlanStatus};
    assert_eq!(
        encode(&PlanStatus::Planned, Encoding::Json).unwrap(),
        br#""planned""#
    );
    assert_eq!(
        encode(&PlanStatus::NoInformativePlan, Encoding::Json).unwrap(),
        br#""no_informative_plan""#
    );
    assert_eq!(
        encode(&MoveKind::PickAndPlace, Encoding::Json).unwrap(),
        br#""pick_and_place""#
    );
    let indices: Vec<Vec<u8>> = [
        PlanStatus::TargetVisible,
        PlanStatus::Explored,
        PlanStatus::Planned,
        PlanStatus::NoMovesLeft,
        PlanStatus::NoInformativePlan,
    ]
    .iter()
    .map(|s| encode(s, Encoding::Bincode).unwrap())
    .collect();
    assert_eq!(indices, [[0], [1], [2], [3], [4]]);
    assert_eq!(encode(&MoveKind::PickAndPlace, Encoding::Bincode).unwrap(), [0]);
    assert_eq!(encode(&MoveKind::Push, Encoding::Bincode).unwrap(), [1]);
    for s in [
        "target_visible",
        "explored",
        "planned",
        "no_moves_left",
        "no_informative_plan",
    ] {
        let status = PlanStatus::from_name(s).unwrap();
        assert_eq!(status.as_str(), s);
        assert_eq!(
            decode::<PlanStatus>(format!("\"{s}\"").as_bytes(), Encoding::Json).unwrap(),
            status
        );
    }
    assert_eq!(PlanStatus::from_name("done"), None);
    assert_eq!(format!("{:<8}|", MoveKind::Push), "push    |");
}

#[test]
fn issue_16_a_plan_request_without_a_strategy_is_belief_and_adaptive_is_spelled_adaptive() {
    let mut json = String::from_utf8(encode(&request(), Encoding::Json).unwrap()).unwrap();
    json = json.replace(r#","strategy":"belief","hidden_density_per_m":null"#, "");
    assert!(!json.contains("strategy"), "{json}");
    let decoded = decode::<PlanRequest>(json.as_bytes(), Encoding::Json).unwrap();
    assert_eq!(decoded.strategy, crate::plan::PlanStrategy::Belief);
    let adaptive = PlanRequest {
        strategy: crate::plan::PlanStrategy::Adaptive,
        ..request()
    };
    let json = String::from_utf8(encode(&adaptive, Encoding::Json).unwrap()).unwrap();
    assert!(
        json.ends_with(r#""strategy":"adaptive","hidden_density_per_m":null}"#),
        "{json}"
    );
    let bytes = encode(&adaptive, Encoding::Bincode).unwrap();
    assert_eq!(bytes[bytes.len() - 2], 0, "the variant index, before the density");
    assert_eq!(
        decode::<PlanRequest>(&bytes, Encoding::Bincode).unwrap(),
        adaptive
    );
}

#[test]
fn issue_16_a_plan_request_carries_a_fixed_hidden_density_or_none_for_learnt() {
    let mut json = String::from_utf8(encode(&request(), Encoding::Json).unwrap()).unwrap();
    json = json.replace(r#","hidden_density_per_m":null"#, "");
    let decoded = decode::<PlanRequest>(json.as_bytes(), Encoding::Json).unwrap();
    assert_eq!(decoded.hidden_density_per_m, None, "absent: learnt");
    let fixed = PlanRequest {
        hidden_density_per_m: Some(2.5),
        ..request()
    };
    let json = String::from_utf8(encode(&fixed, Encoding::Json).unwrap()).unwrap();
    assert!(json.ends_with(r#""hidden_density_per_m":2.5}"#), "{json}");
    let bytes = encode(&fixed, Encoding::Bincode).unwrap();
    let mut tail = vec![1u8];
    tail.extend(2.5f32.to_le_bytes());
    assert!(bytes.ends_with(&tail), "Some, then the f32");
    assert_eq!(decode::<PlanRequest>(&bytes, Encoding::Bincode).unwrap(), fixed);
}

#[test]
fn issue_17_a_nan_token_or_a_trailing_comma_is_malformed_not_versionless() {
    for bad in [
        &br#"{"version":3,"sequence":NaN}"#[..],
        br#"{"version":3,"sequence":1,}"#,
        br#"{"version":3,"sequence":"#,
    ] {
        assert!(
            matches!(
                check_version(bad, Encoding::Json),
                Err(VersionError::Malformed { .. })
            ),
            "{}",
            String::from_utf8_lossy(bad)
        );
    }
}

/// Protocol 5: a move's arm is an enum, its name in JSON (as before) and its variant index
/// in bincode (a string before), so a client matches it rather than compares text
/// (issue 15).
#[test]
fn issue_15_a_moves_arm_is_an_enum() {
    use crate::plan::Arm;
    assert_eq!(encode(&Arm::Left, Encoding::Json).unwrap(), br#""left""#);
    assert_eq!(encode(&Arm::Right, Encoding::Json).unwrap(), br#""right""#);
    assert_eq!(encode(&Arm::Left, Encoding::Bincode).unwrap(), [0]);
    assert_eq!(encode(&Arm::Right, Encoding::Bincode).unwrap(), [1]);
    for arm in [Arm::Left, Arm::Right] {
        assert_eq!(Arm::from_name(arm.as_str()), Some(arm));
        assert_eq!(
            decode::<Arm>(format!("\"{arm}\"").as_bytes(), Encoding::Json).unwrap(),
            arm
        );
    }
    assert_eq!(Arm::from_name("middle"), None);
    assert!(decode::<Arm>(br#""middle""#, Encoding::Json).is_err());
}
