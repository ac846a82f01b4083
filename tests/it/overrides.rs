//! `--set` (before the subject rules) and `--set-after` (after them) on the command line.

use super::cli::{run, text};

/// `run ... --json` values of the old-male twitch with `extra` flags.
fn old_twitch(extra: &[&str]) -> (serde_json::Value, String) {
    let mut args = vec![
        "run",
        "models/thelen2003/protocols.xml",
        "--age",
        "old",
        "--sex",
        "male",
        "--protocol",
        "twitch",
        "--json",
    ];
    args.extend_from_slice(extra);
    let o = run(&args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    (
        v["values"].clone(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

#[test]
fn set_after_differs_from_set_on_a_rule_governed_parameter() {
    let (old, _) = old_twitch(&[]);
    // Before the rules the old group's tau_deact = 0.060 replaces it, with a warning.
    let (before, warnings) = old_twitch(&["--set", "tau_deact=0.05"]);
    assert_eq!(before, old);
    assert!(warnings.contains("override-replaced"), "{warnings}");
    // After the rules it stays: old with the young deactivation relaxes faster.
    let (after, warnings) = old_twitch(&["--set-after", "tau_deact=0.05"]);
    assert!(!warnings.contains("override-replaced"), "{warnings}");
    let key = "twitch.df.half_relaxation_time";
    let (a, o) = (after[key].as_f64().unwrap(), old[key].as_f64().unwrap());
    assert!(a < o, "{key}: --set-after {a} vs old {o}");
    assert!(after["twitch.df.contraction_time"].is_number());
}

#[test]
fn set_after_is_checked_like_set() {
    let twice = run(&[
        "run",
        "models/thelen2003/protocols.xml",
        "--set-after",
        "vmax=9",
        "--set-after",
        "vmax=8",
    ]);
    assert_eq!(twice.status.code(), Some(2), "{}", text(&twice));
    assert!(
        text(&twice).contains("--set-after vmax is given twice"),
        "{}",
        text(&twice)
    );
    let bad = run(&[
        "run",
        "models/thelen2003/protocols.xml",
        "--set-after",
        "flen=0.9",
    ]);
    assert_eq!(bad.status.code(), Some(1), "{}", text(&bad));
    assert!(text(&bad).contains("--set-after flen"), "{}", text(&bad));
}
