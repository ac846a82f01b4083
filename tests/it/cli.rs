//! The command line as a user runs it: exit codes, output formats, error messages. Its helpers
//! (`bin`, `root`, `run`, `text`) serve the other command-line test modules too.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub(crate) fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_musclesim"))
}

pub(crate) fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

pub(crate) fn run(args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .current_dir(root())
        .output()
        .expect("musclesim runs")
}

pub(crate) fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("musclesim-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn validate_exit_codes() {
    let ok = run(&[
        "validate",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
        "models/thelen2003/protocols.xml",
    ]);
    assert_eq!(ok.status.code(), Some(0), "{}", text(&ok));
    let bad = run(&[
        "validate",
        "tests/data/muscles_bad/ankle.urdf",
        "tests/data/muscles_bad/unknown_link.xml",
    ]);
    assert_eq!(bad.status.code(), Some(1), "{}", text(&bad));
    // The contract line: file:line:column: code: message.
    let out = String::from_utf8_lossy(&bad.stdout);
    let first = out.lines().next().unwrap_or("");
    let parts: Vec<&str> = first.splitn(5, ':').collect();
    assert!(
        parts.len() == 5 && parts[1].parse::<u32>().is_ok() && parts[2].parse::<u32>().is_ok(),
        "{first}"
    );
    assert_eq!(parts[3].trim(), "unknown-link");
    // Source excerpt and hint follow.
    assert!(out.contains('^') && out.contains("hint"), "{out}");
    let missing = run(&["validate", "nope.urdf", "models/thelen2003/muscles.xml"]);
    assert_eq!(missing.status.code(), Some(2), "{}", text(&missing));
    let usage = run(&["validate"]);
    assert_eq!(usage.status.code(), Some(2));
}

#[test]
fn validate_json_lists_diagnostics() {
    let o = run(&[
        "validate",
        "--json",
        "tests/data/muscles_bad/ankle.urdf",
        "tests/data/muscles_bad/unknown_link.xml",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["errors"].as_u64().unwrap() >= 1);
    let d = &v["diagnostics"][0];
    assert_eq!(d["code"], "unknown-link");
    assert!(d["span"]["line"].as_u64().unwrap() > 0);
}

#[test]
fn reproduce_json_has_the_papers_keys() {
    let o = run(&["reproduce", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in ["ct_young", "ct_old", "rt_young", "rt_old"] {
        assert!(
            v["table3"]["df"][k].is_number() && v["table3"]["pf"][k].is_number(),
            "table3 {k}"
        );
    }
    for k in ["YF", "OF", "YM", "OM", "t50_young", "t50_old"] {
        assert!(v["table4"]["pf"][k].is_number(), "table4 {k}");
    }
    for k in [
        "YF",
        "OF",
        "YM",
        "OM",
        "f_old_over_young",
        "m_old_over_young",
    ] {
        assert!(v["table5"]["df"][k].is_number(), "table5 {k}");
    }
    assert!(v["text"]["isokinetic_pf_young_male"]["shortening_120"].is_number());
    assert!(v["text"]["isokinetic_pf_old_male_loss_percent"]["isometric"].is_number());
    assert!(v["text"]["t50_prolonged_old_percent"]["df"].is_number());
    assert!(v["run"]["simulations"].as_u64().unwrap() > 0);
    assert!(v["run"]["integrator_steps"].as_u64().unwrap() > 0);
    // Units: times in ms.
    let ct = v["table3"]["df"]["ct_young"].as_f64().unwrap();
    assert!(ct > 20.0 && ct < 100.0, "{ct}");
}

#[test]
fn reproduce_writes_a_whole_results_folder() {
    let d = tmp("reproduce");
    let out = d.join("results");
    let o = run(&[
        "reproduce",
        "--quiet",
        "--no-choices",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    for f in [
        "report.md",
        "table3.csv",
        "table4.csv",
        "table5.csv",
        "results.json",
        "fig2_rapid_isometric.svg",
        "fig5_normalised_torque_velocity.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("Table 3") && report.contains("sha256") && report.contains("(default)")
    );
    // An interrupted second run leaves the first results intact.
    let o = Command::new(bin())
        .args([
            "reproduce",
            "--quiet",
            "--no-choices",
            "--out",
            out.to_str().unwrap(),
        ])
        .env("MUSCLESIM_FAIL_AFTER_FILES", "3")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert_eq!(
        std::fs::read_to_string(out.join("report.md")).unwrap(),
        report
    );
    let left: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
    assert_eq!(left.len(), 1, "a staging folder was left behind");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn simulate_a_double_pendulum_to_csv_and_sto() {
    let d = tmp("simulate");
    for ext in ["csv", "sto"] {
        let out = d.join(format!("run.{ext}"));
        let o = run(&[
            "simulate",
            "tests/data/dynamics/double_pendulum.urdf",
            "--t-end",
            "1",
            "--q0",
            "shoulder=0.5",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        let t = std::fs::read_to_string(&out).unwrap();
        if ext == "sto" {
            assert!(
                t.contains("endheader") && t.contains("nRows=1001"),
                "{}",
                &t[..200.min(t.len())]
            );
        } else {
            let table = musclesim::report::timeseries::Table::from_csv(&t).unwrap();
            assert_eq!(table.columns[0], "time");
            assert_eq!(table.rows.len(), 1001);
            assert!(table.columns.iter().any(|c| c == "shoulder.speed"));
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn simulate_rejects_bad_arguments_clearly() {
    let cases: &[(&[&str], &str)] = &[
        (&["--t-end", "0"], "--t-end"),
        (&["--t-end", "1", "--lock", "ankle=0"], "ankle_r"),
        (&["--t-end", "1", "--excitation", "solues=0.5"], "soleus"),
        (
            &["--t-end", "1", "--prescribe", "ankle_r=0:1"],
            "joint=start:end:speed",
        ),
    ];
    for (extra, needle) in cases {
        let mut args = vec![
            "simulate",
            "models/thelen2003/ankle.urdf",
            "models/thelen2003/muscles.xml",
            "--out",
            "/tmp/never-written.csv",
        ];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", text(&o));
        assert!(text(&o).contains(needle), "{extra:?}: {}", text(&o));
    }
    // An excitation CSV with non-increasing time.
    let d = tmp("exc");
    let csv = d.join("u.csv");
    std::fs::write(&csv, "time,u\n0,0\n0.1,1\n0.05,0.5\n").unwrap();
    let spec = format!("soleus={}", csv.display());
    let o = run(&[
        "simulate",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
        "--t-end",
        "0.2",
        "--excitation",
        &spec,
        "--out",
        "/tmp/never-written.csv",
    ]);
    // Content, not I/O: exit 1, with the code, line and column of the time.
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains(&format!(
            "{}:4:1: time-not-increasing: time 0.05 does not increase (previous 0.1)",
            csv.display()
        )),
        "{}",
        text(&o)
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn simulate_the_ankle_with_muscles_and_a_prescribed_ramp() {
    let d = tmp("ramp");
    let out = d.join("run.csv");
    let o = run(&[
        "simulate",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
        "--t-end",
        "0.5",
        "--lock",
        "knee_r=-20deg",
        "--prescribe",
        "ankle_r=15deg:-45deg:120deg",
        "--excitation",
        "soleus=1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let t = musclesim::report::timeseries::Table::from_csv(&std::fs::read_to_string(&out).unwrap())
        .unwrap();
    let col = |n: &str| {
        t.columns
            .iter()
            .position(|c| c == n)
            .unwrap_or_else(|| panic!("no column {n}"))
    };
    let (ia, im, ir) = (
        col("ankle_r"),
        col("ankle_r.muscle_moment"),
        col("ankle_r.reaction"),
    );
    let last = t.rows.last().unwrap();
    assert!((last[ia] - (-45f64).to_radians()).abs() < 1e-12);
    // The soleus pulls the foot into plantarflexion (negative moment).
    assert!(t.rows[200][im] < -20.0, "{}", t.rows[200][im]);
    assert!(t.rows[200][ir].is_finite());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn dynamics_json_names_joints_and_links() {
    let o = run(&[
        "dynamics",
        "tests/data/dynamics/double_pendulum.urdf",
        "--q",
        "shoulder=0.3",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let joints = v["joints"].as_array().unwrap();
    assert!(!joints.is_empty());
    for k in ["inverse_dynamics", "gravity_forces", "forward_dynamics"] {
        assert!(v[k][joints[0].as_str().unwrap()].is_number(), "{k}");
    }
    assert!(v["links"]
        .as_object()
        .unwrap()
        .values()
        .all(|l| l["rotation"].as_array().unwrap().len() == 3));
    let n = joints.len();
    assert_eq!(v["mass_matrix"]["matrix"].as_array().unwrap().len(), n);
    let bad = run(&[
        "dynamics",
        "tests/data/dynamics/double_pendulum.urdf",
        "--q",
        "nope=1",
    ]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn run_with_set_overrides_and_unknown_names() {
    let o = run(&[
        "run",
        "models/thelen2003/protocols.xml",
        "--age",
        "old",
        "--sex",
        "female",
        "--protocol",
        "twitch",
        "--set",
        "minimum_activation=0.01",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["values"]["twitch.df.contraction_time"].is_number());
    let bad = run(&[
        "run",
        "models/thelen2003/protocols.xml",
        "--set",
        "soleus.bogus=1",
    ]);
    assert_eq!(bad.status.code(), Some(1), "{}", text(&bad));
    assert!(text(&bad).contains("unknown parameter"));
    let bad = run(&["run", "models/thelen2003/protocols.xml", "--age", "ancient"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(text(&bad).contains("`young`"), "{}", text(&bad));
}

/// A protocol file in a fresh folder whose muscle file is the shipped model (absolute path),
/// with one twitch protocol whose `<protocol>` attributes and agonist pulse are given.
fn twitch_protocol_file(name: &str, protocol_attrs: &str, pulse: &str) -> PathBuf {
    let dir = tmp(name);
    let muscles = root().join("models/thelen2003/muscles.xml");
    let text = format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<musclesim-protocols format="1" muscles="{}">
  <integrator method="dopri5" rtol="1e-9" atol="1e-11" output_interval="0.001"/>
  <hold joint="knee_r" angle_deg="-20"/>
  <direction name="df" label="dorsiflexion" joint="ankle_r" sign="1"/>
  <protocol name="twitch" kind="twitch" {protocol_attrs}>
    <test direction="df" angle_deg="-10"/>
    <agonists><pulse {pulse}/></agonists>
    <antagonists><constant value="0"/></antagonists>
  </protocol>
</musclesim-protocols>
"#,
        muscles.display()
    );
    let path = dir.join("protocols.xml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Twitch runs that end before the measures are defined gave a NaN half-relaxation time
/// (and a contraction time equal to the run's length) with exit 0; now each fails (exit 1)
/// naming protocol, direction, quantity and why.
#[test]
fn an_unmeasurable_outcome_is_an_error_not_a_nan() {
    // 0.03 s: the torque still rises at the end (the old contraction time was 0.03 s).
    // 0.06 s: it peaks (about 39 ms) but does not fall to half before the end.
    for (name, duration, quantity, why) in [
        (
            "rising",
            "0.03",
            "contraction_time",
            "still rising at the end of the run",
        ),
        (
            "no-relaxation",
            "0.06",
            "half_relaxation_time",
            "never fell to half its peak",
        ),
    ] {
        let p = twitch_protocol_file(
            name,
            &format!(r#"duration="{duration}""#),
            r#"start="0" width="0.005" amplitude="1""#,
        );
        let o = run(&["run", p.to_str().unwrap(), "--json"]);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(1), "{name}: {t}");
        assert!(!t.contains("NaN") && !t.contains("null"), "{name}: {t}");
        for part in [
            "protocol `twitch`",
            "dorsiflexion",
            &format!("{quantity} cannot be measured"),
            why,
        ] {
            assert!(t.contains(part), "{name}: `{part}` missing from: {t}");
        }
    }
}

/// A pulse after the end of the run gave a contraction time of -4.98 s and a NaN with exit
/// 0; now `validate` reports it at the pulse's `start` and `run` refuses it up front.
#[test]
fn a_pulse_after_the_end_is_refused_by_validate_and_run() {
    let p = twitch_protocol_file(
        "late-pulse",
        r#"duration="0.6""#,
        r#"start="5" width="0.005" amplitude="1""#,
    );
    let ps = p.to_str().unwrap();
    let v = run(&[
        "validate",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
        ps,
    ]);
    let t = text(&v);
    assert_eq!(v.status.code(), Some(1), "{t}");
    assert!(t.contains(&format!("{ps}:8:29: outside-run:")), "{t}");
    let r = run(&["run", ps, "--json"]);
    let t = text(&r);
    assert_eq!(r.status.code(), Some(1), "{t}");
    assert!(t.contains("outside-run") && !t.contains("-4.98"), "{t}");
}

/// Simulate the shipped ankle for 0.05 s with the soleus excitation from `csv_text`.
fn simulate_with_excitation_csv(name: &str, csv_text: &str) -> (Output, PathBuf) {
    let d = tmp(name);
    let csv = d.join("u.csv");
    std::fs::write(&csv, csv_text).unwrap();
    let spec = format!("soleus={}", csv.display());
    let out = d.join("run.csv");
    let o = run(&[
        "simulate",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
        "--t-end",
        "0.05",
        "--lock",
        "ankle_r=0",
        "--excitation",
        &spec,
        "--out",
        out.to_str().unwrap(),
    ]);
    (o, csv)
}

/// An excitation CSV whose first data row has a typo was taken as a second header and the
/// sample dropped silently (exit 0); now it is a positioned bad-number (exit 1).
#[test]
fn excitation_csv_typo_in_the_first_data_row_is_an_error() {
    let (o, csv) = simulate_with_excitation_csv("exc-typo", "time,u\n0,O.5\n0.1,1\n");
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains(&format!("{}:2:3: bad-number:", csv.display())),
        "{t}"
    );
    // A header alone is fine, and so is no header; two header rows are not.
    let (o, _) = simulate_with_excitation_csv("exc-header", "# u\ntime,u\n0,0.5\n0.1,1\n");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let (o, _) = simulate_with_excitation_csv("exc-noheader", "0,0.5\n0.1,1\n");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let (o, csv) = simulate_with_excitation_csv("exc-2headers", "time,u\ns,1\n0,0.5\n");
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains(&format!("{}:2:1: bad-number:", csv.display())),
        "{t}"
    );
    // Wrong field counts and out-of-range values name their line and column too.
    let (o, csv) = simulate_with_excitation_csv("exc-count", "0,0.5\n0.1,1,2\n0.2, 1.5\n");
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains(&format!("{}:2:1: wrong-count:", csv.display())),
        "{t}"
    );
    assert!(
        t.contains(&format!("{}:3:6: out-of-range:", csv.display())),
        "{t}"
    );
}

/// A file that is not UTF-8 exited 2 (I/O) with a byte offset; it is input: exit 1 with the
/// line and column of the first bad byte.
#[test]
fn not_utf8_gives_line_and_column_and_exit_1() {
    let d = tmp("not-utf8");
    let m = d.join("muscles.xml");
    let mut bytes = std::fs::read(root().join("models/thelen2003/muscles.xml")).unwrap();
    // Line 3, column 7 (the `f` of "  The four").
    let at = bytes
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'\n')
        .nth(1)
        .unwrap()
        .0
        + 7;
    bytes[at] = 0xff;
    std::fs::write(&m, &bytes).unwrap();
    let o = run(&[
        "validate",
        "models/thelen2003/ankle.urdf",
        m.to_str().unwrap(),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains(&format!("{}:3:7: not-utf8:", m.display())),
        "{t}"
    );
    assert!(t.contains("line 3, column 7"), "{t}");
}

/// UTF-16 without a byte-order mark was read as UTF-8 (it is valid UTF-8, with NULs) and the
/// XML errors printed raw NUL bytes; now it says UTF-16, prints no NUL and exits 1.
#[test]
fn utf16_without_bom_says_utf16() {
    let d = tmp("utf16");
    let src = std::fs::read_to_string(root().join("models/thelen2003/muscles.xml")).unwrap();
    for (name, bytes) in [
        (
            "le.xml",
            src.encode_utf16()
                .flat_map(|u| u.to_le_bytes())
                .collect::<Vec<u8>>(),
        ),
        (
            "be.xml",
            src.encode_utf16()
                .flat_map(|u| u.to_be_bytes())
                .collect::<Vec<u8>>(),
        ),
    ] {
        let m = d.join(name);
        std::fs::write(&m, &bytes).unwrap();
        let o = run(&[
            "validate",
            "models/thelen2003/ankle.urdf",
            m.to_str().unwrap(),
        ]);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(1), "{name}: {t}");
        assert!(
            t.contains("UTF-16") && t.contains("not-utf8"),
            "{name}: {t}"
        );
        assert!(
            !o.stdout.contains(&0) && !o.stderr.contains(&0),
            "{name}: raw NUL"
        );
    }
}

/// A 20 MB line was echoed whole under each diagnostic; excerpts are clipped around the
/// column.
#[test]
fn a_huge_line_is_not_echoed_whole() {
    let d = tmp("huge-line");
    let m = d.join("muscles.xml");
    let src = std::fs::read_to_string(root().join("models/thelen2003/muscles.xml")).unwrap();
    let huge = format!(
        r#"<gravity xyz="-9.81 0 0" note="{}"/>"#,
        "x".repeat(20_000_000)
    );
    let text_in = src.replacen(r#"<gravity xyz="-9.81 0 0"/>"#, &huge, 1);
    assert_ne!(text_in, src);
    std::fs::write(&m, text_in).unwrap();
    let o = run(&[
        "validate",
        "models/thelen2003/ankle.urdf",
        m.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        o.stdout.len() + o.stderr.len() < 20_000,
        "{} bytes of output",
        o.stdout.len() + o.stderr.len()
    );
    let t = text(&o);
    assert!(t.contains("unknown-attribute") && t.contains("note"), "{t}");
}

/// `--variant bestfit` named the variants but gave no "did you mean" outside `validate`
/// (the CLI printed diagnostics without their hints).
#[test]
fn an_unknown_variant_gets_a_did_you_mean() {
    let o = run(&[
        "run",
        "models/thelen2003/protocols.xml",
        "--protocol",
        "twitch",
        "--variant",
        "bestfit",
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains("unknown-variant") && t.contains("did you mean `best-fit`?"),
        "{t}"
    );
}

/// `--set soleus.tendon_slack=...` said "unknown parameter" though the README lists
/// `tendon_slack`: it is a `<muscle>` attribute only, and the message now says so.
#[test]
fn tendon_slack_override_explains_the_ratio() {
    let o = run(&[
        "run",
        "models/thelen2003/protocols.xml",
        "--protocol",
        "twitch",
        "--set",
        "soleus.tendon_slack=0.3",
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(t.contains("take `tendon_slack_ratio`"), "{t}");
}

/// `validate URDF MUSCLES` checked the URDF given and said nothing when the muscle file's
/// `urdf=` (which `run` follows) names another; now a warning says so (and likewise for the
/// protocol file's `muscles=`).
#[test]
fn validate_says_when_the_named_urdf_differs() {
    let same = run(&[
        "validate",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
        "models/thelen2003/protocols.xml",
    ]);
    let t = text(&same);
    assert_eq!(same.status.code(), Some(0), "{t}");
    assert!(!t.contains("mismatch"), "{t}");
    let other = run(&[
        "validate",
        "tests/data/muscles_bad/ankle.urdf",
        "models/thelen2003/muscles.xml",
        "tests/data/protocols_bad/hold_unknown_joint.xml",
    ]);
    let t = text(&other);
    assert!(
        t.contains("models/thelen2003/muscles.xml:")
            && t.contains("urdf-mismatch: warning:")
            && t.contains("validate was given `tests/data/muscles_bad/ankle.urdf`"),
        "{t}"
    );
    assert!(t.contains("muscles-mismatch: warning:"), "{t}");
}

/// `musclesim inspect ... | head -1`: a reader that goes away ends the command quietly (by
/// SIGPIPE, as any Unix filter), never with a panic on the broken pipe (exit 101 before).
#[test]
fn a_closed_stdout_pipe_ends_the_command_without_a_panic() {
    use std::io::Read;
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let mut child = Command::new(bin())
        .args([
            "inspect",
            "models/thelen2003/ankle.urdf",
            "models/thelen2003/muscles.xml",
            "--joint",
            "ankle_r",
            "--from-deg",
            "-90",
            "--to-deg",
            "90",
            "--step-deg",
            "0.01",
        ])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The read end is dropped here: the next writes hit a broken pipe.
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_ne!(out.status.code(), Some(101), "{stderr}");
    assert_eq!(
        out.status.signal(),
        Some(13),
        "ended by SIGPIPE: {:?}",
        out.status
    );
}

/// Issue 15 item 7: `validate` printed its diagnostics on stdout and its summary line on
/// stderr, so `validate ... > log` split one report over two streams.
#[test]
fn validate_writes_diagnostics_and_summary_to_one_stream() {
    let bad = run(&[
        "validate",
        "tests/data/muscles_bad/ankle.urdf",
        "tests/data/muscles_bad/unknown_link.xml",
    ]);
    assert_eq!(bad.status.code(), Some(1), "{}", text(&bad));
    let out = String::from_utf8_lossy(&bad.stdout);
    assert!(out.contains(": unknown-link:"), "{out}");
    let last = out.lines().last().unwrap_or("");
    assert!(
        last.ends_with("warning(s)") && last.contains("error(s)"),
        "{out}"
    );
    assert_eq!(String::from_utf8_lossy(&bad.stderr), "", "stderr");
    let ok = run(&[
        "validate",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
    ]);
    assert_eq!(ok.status.code(), Some(0), "{}", text(&ok));
    let out = String::from_utf8_lossy(&ok.stdout);
    assert!(out.contains("ok: both files load ("), "{out}");
    assert_eq!(String::from_utf8_lossy(&ok.stderr), "", "stderr");
}
