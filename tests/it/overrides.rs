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

/// The shipped model in format 2 with `soleus` given `attrs` (per-muscle settings) and the
/// root `<settings>` given `root`, compiled with `overrides`.
fn per_muscle(attrs: &str, root: &str, overrides: &[(&str, &str)]) -> musclesim::model::Model {
    use musclesim::compile::{compile, LoadOptions};
    use musclesim::spec::muscles::{Override, Stage};
    use musclesim::spec::params::parse_override_name;
    let f = musclesim::reproduce::ModelFiles::embedded();
    let mut muscles = f.muscles.clone();
    muscles.text = muscles
        .text
        .replacen("format=\"1\"", "format=\"2\"", 1)
        .replacen("<settings ", &format!("<settings {root} "), 1)
        .replacen(
            "<muscle name=\"soleus\"",
            &format!("<muscle name=\"soleus\" {attrs}"),
            1,
        );
    let options = LoadOptions {
        overrides: overrides
            .iter()
            .map(|(n, v)| Override {
                target: parse_override_name(n).unwrap(),
                value: v.to_string(),
                span: None,
                origin: format!("--set {n}"),
                stage: Stage::BeforeRules,
            })
            .collect(),
        ..LoadOptions::default()
    };
    match compile(&f.urdf, &muscles, &options) {
        Ok((m, _)) => m,
        Err(d) => panic!("{d}"),
    }
}

fn settings_of<'a>(
    m: &'a musclesim::model::Model,
    name: &str,
) -> &'a musclesim::muscle::MuscleSettings {
    m.muscles
        .iter()
        .find(|u| u.muscle.name == name)
        .unwrap()
        .muscle
        .settings()
}

#[test]
fn a_per_muscle_setting_replaces_the_model_level_one_for_that_muscle_only() {
    use musclesim::muscle::TendonModel;
    let m = per_muscle(
        "tendon_model=\"rigid\" minimum_activation=\"0.01\"",
        "",
        &[],
    );
    assert_eq!(settings_of(&m, "soleus").tendon_model, TendonModel::Rigid);
    assert_eq!(settings_of(&m, "soleus").minimum_activation, 0.01);
    for other in ["dorsiflexors", "gastrocnemius", "other_plantarflexors"] {
        assert_eq!(settings_of(&m, other).tendon_model, TendonModel::Compliant);
        assert_eq!(settings_of(&m, other).minimum_activation, 0.0);
    }
    // An override of the setting applies to every muscle, the one with its own value too.
    let m = per_muscle(
        "tendon_model=\"rigid\"",
        "",
        &[("tendon_model", "compliant")],
    );
    assert_eq!(
        settings_of(&m, "soleus").tendon_model,
        TendonModel::Compliant
    );
}

#[test]
fn initial_activation_sets_the_activation_at_t0_raised_to_the_minimum() {
    use musclesim::simulate::{Motion, RunConfig, Simulator};
    let m = per_muscle(
        "initial_activation=\"0.2\"",
        "initial_activation=\"0.05\"",
        &[],
    );
    let mut cfg = RunConfig::new(&m, 1.0);
    cfg.motions = vec![Motion::Locked(-0.35), Motion::Locked(0.0)];
    let mut sim = Simulator::new(&m, cfg).unwrap();
    let y = sim.initial_state().unwrap();
    let a0 = |name: &str| {
        let i = m
            .muscles
            .iter()
            .position(|u| u.muscle.name == name)
            .unwrap();
        y[sim.layout().muscle_offset[i]]
    };
    assert_eq!(a0("soleus"), 0.2);
    assert_eq!(a0("dorsiflexors"), 0.05);
    // Below the activation floor the floor wins.
    let m = per_muscle(
        "minimum_activation=\"0.1\" initial_activation=\"0.05\"",
        "",
        &[],
    );
    let mut cfg = RunConfig::new(&m, 1.0);
    cfg.motions = vec![Motion::Locked(-0.35), Motion::Locked(0.0)];
    let mut sim = Simulator::new(&m, cfg).unwrap();
    let y = sim.initial_state().unwrap();
    let i = m
        .muscles
        .iter()
        .position(|u| u.muscle.name == "soleus")
        .unwrap();
    assert_eq!(y[sim.layout().muscle_offset[i]], 0.1);
}
