//! Every scenario of the registry prints a JSON result that validates
//! against the documented schema `docs/result.schema.json`, and the schema
//! rejects results that break it.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

fn schema() -> jsonschema::Validator {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/result.schema.json");
    let text = std::fs::read_to_string(path).expect("docs/result.schema.json");
    let schema: Value = serde_json::from_str(&text).expect("schema JSON");
    jsonschema::validator_for(&schema).expect("a valid JSON Schema")
}

fn run_json(name: &str) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(["run", name, "--json"])
        .output()
        .expect("run amb-rig");
    // 3: the scenario finished but a run tripped (rotor-runup's
    // decentralised run touches down by design)
    assert!(
        matches!(out.status.code(), Some(0 | 3)),
        "{name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn every_scenario_result_validates() {
    let validator = schema();
    let names = amb_rig::registry::names();
    let mut unique = names.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), names.len(), "scenario names must be unique");
    for name in names {
        let v = run_json(name);
        let errors: Vec<String> = validator.iter_errors(&v).map(|e| e.to_string()).collect();
        assert!(errors.is_empty(), "{name}: {}", errors.join("\n"));
        assert_eq!(v["scenario"], name);
        assert_eq!(
            v["kind"],
            amb_rig::registry::find(name).unwrap().kind.name()
        );
    }
}

#[test]
fn the_schema_rejects_broken_results() {
    let validator = schema();
    let good = run_json("fig4");
    assert!(validator.is_valid(&good));
    let mut missing = good.clone();
    missing.as_object_mut().unwrap().remove("levels");
    assert!(!validator.is_valid(&missing));
    let mut extra = good.clone();
    extra["undocumented"] = Value::Bool(true);
    assert!(!validator.is_valid(&extra));
    let mut wrong_kind = good.clone();
    wrong_kind["kind"] = "rotor".into();
    assert!(!validator.is_valid(&wrong_kind));
    let mut wrong_type = good;
    wrong_type["levels"][0]["settling_time_s"] = "fast".into();
    assert!(!validator.is_valid(&wrong_type));
}
