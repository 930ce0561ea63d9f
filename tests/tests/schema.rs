//! docs/schema/ is the machine-readable form of every bus message: JSON Schema generated
//! from the `rummage-schemas` types, kept current here, and every JSON example of
//! docs/protocol.md validates against the schema of its message (issue 14).
//!
//! After a change to a message: `RUMMAGE_UPDATE_SCHEMA=1 cargo test -p rummage-tests --test schema`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use rummage_schemas::bus::*;
use rummage_tests::{protocol_examples, workspace_root};
use schemars::{JsonSchema, schema_for};

/// Each message of docs/protocol.md, by its label there, with its schema.
fn schemas() -> Vec<(&'static str, schemars::Schema)> {
    fn of<T: JsonSchema>(name: &'static str) -> (&'static str, schemars::Schema) {
        (name, schema_for!(T))
    }
    vec![
        of::<ObservationPut>("ObservationPut"),
        of::<PlanRequest>("PlanRequest"),
        of::<PlanReply>("PlanReply"),
        of::<WorldRequest>("WorldRequest"),
        of::<WorldReply>("WorldReply"),
        of::<ExecutedPut>("ExecutedPut"),
        of::<ResetRequest>("ResetRequest"),
        of::<ResetReply>("ResetReply"),
        of::<Event>("Event"),
        of::<DaemonStatus>("DaemonStatus"),
        of::<ErrorReply>("ErrorReply"),
    ]
}

fn pretty(schema: &schemars::Schema) -> String {
    serde_json::to_string_pretty(schema).unwrap() + "\n"
}

#[test]
fn issue_14_the_committed_schemas_are_the_types() {
    let dir = workspace_root().join("docs/schema");
    let update = std::env::var_os("RUMMAGE_UPDATE_SCHEMA").is_some();
    let mut stale = Vec::new();
    for (name, schema) in schemas() {
        let path = dir.join(format!("{name}.json"));
        let text = pretty(&schema);
        if update {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&path, &text).unwrap();
        } else if std::fs::read_to_string(&path).ok().as_deref() != Some(text.as_str()) {
            stale.push(path.display().to_string());
        }
    }
    assert!(
        stale.is_empty(),
        "out of date: {stale:#?}; regenerate with RUMMAGE_UPDATE_SCHEMA=1 cargo test -p rummage-tests --test schema"
    );
}

#[test]
fn issue_14_every_protocol_example_validates_against_its_schema() {
    let dir = workspace_root().join("docs/schema");
    let mut checked = 0;
    for (label, json) in protocol_examples() {
        let path = dir.join(format!("{label}.json"));
        let schema: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
        )
        .unwrap();
        let validator = jsonschema::validator_for(&schema).unwrap();
        let example: serde_json::Value = serde_json::from_str(&json).unwrap();
        let errors: Vec<String> = validator
            .iter_errors(&example)
            .map(|e| format!("{e} at {}", e.instance_path()))
            .collect();
        assert!(
            errors.is_empty(),
            "the {label} example does not match {}: {errors:#?}",
            path.display()
        );
        checked += 1;
    }
    assert!(checked >= 11, "only {checked} examples");
}

#[test]
fn issue_14_the_schema_refuses_what_the_daemon_refuses() {
    // The schema is not vacuous: a plan request without its target, or with a horizon that
    // is not an integer, does not validate.
    let (_, schema) = schemas().into_iter().find(|(n, _)| *n == "PlanRequest").unwrap();
    let validator = jsonschema::validator_for(&serde_json::to_value(&schema).unwrap()).unwrap();
    let good = serde_json::to_value(PlanRequest::for_target([0.04, 0.04, 0.1])).unwrap();
    assert!(validator.is_valid(&good));
    let mut no_target = good.clone();
    no_target.as_object_mut().unwrap().remove("target");
    assert!(!validator.is_valid(&no_target));
    let mut fractional = good;
    fractional["horizon"] = serde_json::json!(1.5);
    assert!(!validator.is_valid(&fractional));
}

/// The bincode wire type of a JSON Schema node (`field` names the struct field, for the
/// two byte-buffer fields whose JSON form is base64 text).
fn wire_type(node: &serde_json::Value, field: &str) -> String {
    use serde_json::Value;
    if let Some(r) = node.get("$ref").and_then(Value::as_str) {
        let name = r.trim_start_matches("#/$defs/");
        return format!("[{name}](#{})", name.to_lowercase());
    }
    if let Some(any) = node.get("anyOf").and_then(Value::as_array)
        && let Some(inner) = any
            .iter()
            .find(|a| a.get("type").and_then(Value::as_str) != Some("null"))
    {
        return format!("option: byte 0, or byte 1 then {}", wire_type(inner, field));
    }
    let ty = match node.get("type") {
        Some(Value::String(t)) => t.clone(),
        Some(Value::Array(ts)) => {
            let inner: Vec<&str> = ts
                .iter()
                .filter_map(Value::as_str)
                .filter(|t| *t != "null")
                .collect();
            let mut one = node.clone();
            one["type"] = Value::String(inner.first().copied().unwrap_or("null").to_string());
            return format!("option: byte 0, or byte 1 then {}", wire_type(&one, field));
        }
        _ => String::from("?"),
    };
    let format = node.get("format").and_then(Value::as_str).unwrap_or("");
    match (ty.as_str(), format, field) {
        ("string", _, "data") => "bytes: varint length, then the raw bytes".into(),
        ("string", _, "bricks") => "u64 words: varint count, then each a varint".into(),
        ("integer", "uint8", _) => "u8: 1 byte".into(),
        ("integer", "int8", _) => "i8: 1 byte".into(),
        ("integer", "uint", _) => "u64 (a usize): varint".into(),
        ("integer", f, _) if f.starts_with("uint") => format!("u{}: varint", &f[4..]),
        ("integer", f, _) if f.starts_with("int") => format!("i{}: zigzag varint", &f[3..]),
        ("number", "float", _) => "f32: 4 bytes LE".into(),
        ("number", _, _) => "f64: 8 bytes LE".into(),
        ("boolean", _, _) => "bool: 1 byte".into(),
        ("string", _, _) => "string: varint length, then UTF-8".into(),
        ("array", _, _) => {
            let items = node.get("items").map_or("?".into(), |i| wire_type(i, ""));
            match (node.get("minItems"), node.get("maxItems")) {
                (Some(a), Some(b)) if a == b => format!("[{items}; {a}], no length"),
                _ => format!("sequence: varint count, then each {items}"),
            }
        }
        (other, _, _) => other.to_string(),
    }
}

/// One table row per field of an object node, in declaration (wire) order.
fn field_rows(node: &serde_json::Value, out: &mut String) {
    out.push_str("| field | wire type |\n|---|---|\n");
    if let Some(props) = node.get("properties").and_then(serde_json::Value::as_object) {
        for (name, field) in props {
            out.push_str(&format!("| `{name}` | {} |\n", wire_type(field, name)));
        }
    }
}

/// The layout of one schema node under a heading: a struct's fields, or an enum's
/// variants by index.
fn layout(name: &str, node: &serde_json::Value, out: &mut String) {
    use serde_json::Value;
    out.push_str(&format!("\n### {name}\n\n"));
    if let Some(variants) = node.get("oneOf").and_then(Value::as_array) {
        out.push_str("An enum: a varint variant index, then the variant's fields in order.\n\n");
        out.push_str("| index | variant (JSON) | fields |\n|---|---|---|\n");
        for (i, v) in variants.iter().enumerate() {
            if let Some(c) = v.get("const").and_then(Value::as_str) {
                out.push_str(&format!("| {i} | `\"{c}\"` | none |\n"));
            } else if let Some((key, inner)) = v
                .get("properties")
                .and_then(Value::as_object)
                .and_then(|p| p.iter().next())
            {
                let fields: Vec<String> = inner
                    .get("properties")
                    .and_then(Value::as_object)
                    .map(|f| {
                        f.iter()
                            .map(|(n, t)| format!("`{n}` {}", wire_type(t, n)))
                            .collect()
                    })
                    .unwrap_or_default();
                out.push_str(&format!("| {i} | `{{\"{key}\": …}}` | {} |\n", fields.join("; ")));
            }
        }
    } else {
        field_rows(node, out);
    }
}

fn bincode_layout() -> String {
    let mut out = String::from(
        "# Bincode layout of every message\n\n\
         Generated by `tests/tests/schema.rs` from the `rummage-schemas` types (do not edit;\n\
         regenerate with `RUMMAGE_UPDATE_SCHEMA=1 cargo test -p rummage-tests --test schema`).\n\n\
         bincode 2, standard configuration: fields in the order listed, nothing between them,\n\
         no field names. A varint is one byte for 0-250; 251 then a u16, 252 then a u32, 253\n\
         then a u64 (little-endian). Signed integers are zigzag-encoded first. Floats are IEEE\n\
         754, little-endian. A fixed array `[T; N]` is N values with no length; a sequence or\n\
         string is a varint count first. An option is byte 0 (none) or byte 1 then the value.\n\
         An enum is its variant index as a varint, then that variant's fields.\n\n## Messages\n",
    );
    let mut defs = std::collections::BTreeMap::new();
    for (name, schema) in schemas() {
        let value = serde_json::to_value(&schema).unwrap();
        layout(name, &value, &mut out);
        if let Some(d) = value.get("$defs").and_then(serde_json::Value::as_object) {
            for (k, v) in d {
                defs.insert(k.clone(), v.clone());
            }
        }
    }
    out.push_str("\n## Types the messages use\n");
    for (name, node) in &defs {
        layout(name, node, &mut out);
    }
    out
}

#[test]
fn issue_14_the_bincode_layout_table_is_the_types() {
    let path = workspace_root().join("docs/schema/bincode.md");
    let text = bincode_layout();
    if std::env::var_os("RUMMAGE_UPDATE_SCHEMA").is_some() {
        std::fs::write(&path, &text).unwrap();
    }
    assert_eq!(
        std::fs::read_to_string(&path).ok().as_deref(),
        Some(text.as_str()),
        "{} is out of date; regenerate with RUMMAGE_UPDATE_SCHEMA=1 cargo test -p rummage-tests --test schema",
        path.display()
    );
}

#[test]
fn issue_14_the_documented_snapshot_example_means_what_the_doc_says() {
    // docs/protocol.md's tiny snapshot: brick 0 free, brick 1 with its z = 0 layer free.
    let (_, json) = protocol_examples()
        .into_iter()
        .find(|(label, json)| label == "WorldReply" && json.contains("\"tiny\""))
        .expect("the snapshot example");
    let reply: WorldReply =
        rummage_schemas::decode(json.as_bytes(), rummage_schemas::Encoding::Json).unwrap();
    let snapshot = reply.snapshot.unwrap();
    let state = |i: u32, j: u32, k: u32| -> u64 {
        let n = [snapshot.dims[0] / 8, snapshot.dims[1] / 8];
        let slot = snapshot.slots[((k / 8 * n[1] + j / 8) * n[0] + i / 8) as usize];
        if slot < 3 {
            return u64::from(slot);
        }
        let number = (i % 8) + 8 * (j % 8) + 64 * (k % 8);
        let word = snapshot.bricks[(slot - 3) as usize * 16 + (number / 32) as usize];
        (word >> (2 * (number % 32))) & 3
    };
    let mut counts = [0u64; 3];
    for k in 0..snapshot.dims[2] {
        for j in 0..snapshot.dims[1] {
            for i in 0..snapshot.dims[0] {
                counts[state(i, j, k) as usize] += 1;
            }
        }
    }
    let v = &reply.summary.voxels;
    assert_eq!(counts, [v.unknown, v.free, v.occupied]);
    assert_eq!((state(9, 3, 0), state(9, 3, 1), state(2, 7, 7)), (1, 0, 1));
}
