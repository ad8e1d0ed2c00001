//! The loop analysis on the command line (the analysis itself is tested in
//! amb-analysis).

use std::process::Command;

#[test]
fn analyse_json_has_the_documented_keys() {
    let out = Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(["analyse", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in [
        "peak_sensitivity",
        "peak_sensitivity_db",
        "zone",
        "gain_margin_db",
        "phase_margin_deg",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
}
