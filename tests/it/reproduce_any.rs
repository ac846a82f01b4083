//! Issue 15, "What a new user met" item 1: `reproduce --model DIR` on any model folder. Without
//! a reference file (`paper.toml`) every protocol is run for the model's groups and the report,
//! the CSVs and the figures come from the protocols; with one, its tables, cells, groups and
//! source are free-form data. Checked on tests/data/generic/ (no `<subjects>`), on a copy of the
//! shipped ankle with a small reference file (a table that is none of the paper's, groups that
//! are not age x sex), and on the arm26 subset a user imports.

use std::path::{Path, PathBuf};

use super::cli::{root, run, text};

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("reproduce-any-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The words of the paper that must not appear in a report unless a data file says them.
const PAPER_WORDS: &[&str] = &[
    "female",
    "old adult",
    "Table 3",
    "Results text",
    "dorsiflexion",
    "plantarflexion",
    "the paper",
    "paper's",
    "NaN",
];

/// The fields of a CSV record (double-quoted fields may hold commas; `""` is a quote).
fn fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// The value of `key` in column `column` of a CSV with `#` comment lines.
fn csv_value(csv: &str, key: &str, column: &str) -> f64 {
    let mut rows = csv.lines().filter(|l| !l.starts_with('#')).map(fields);
    let head = rows.next().unwrap();
    let col = head.iter().position(|h| h == column).unwrap();
    let row = rows
        .find(|r| r[0] == key)
        .unwrap_or_else(|| panic!("no row {key} in\n{csv}"));
    row[col].parse().unwrap()
}

/// tests/data/generic/ has a URDF, a muscle file and a protocol file, no `<subjects>` and no
/// reference file: one group, "height: not given", the protocols' outcomes (the same values
/// as `run` gives), and the twitch and moment-arm figures.
#[test]
fn a_folder_without_a_reference_file_is_run_not_compared() {
    let out = tmp("generic");
    let o = run(&[
        "reproduce",
        "--model",
        "tests/data/generic",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("no reference file"), "{}", text(&o));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("subject (height: not given)"), "{report}");
    assert!(
        report
            .contains("| flexion, twitch: contraction time (`twitch.flex.contraction_time`) | s |"),
        "{report}"
    );
    for w in PAPER_WORDS {
        assert!(!report.contains(w), "`{w}` in\n{report}");
    }
    for f in ["twitch_time", "moment_arms_elbow"] {
        for ext in ["svg", "png", "csv"] {
            assert!(out.join(format!("{f}.{ext}")).is_file(), "{f}.{ext}");
        }
        assert!(
            report.contains(&format!("- `{f}.svg` / `{f}.png`")),
            "{report}"
        );
    }
    // The same outcomes as `run` on the protocol file (one subject, the same model).
    let r = run(&["run", "tests/data/generic/protocols.xml", "--json"]);
    assert_eq!(r.status.code(), Some(0), "{}", text(&r));
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let csv = std::fs::read_to_string(out.join("outcomes.csv")).unwrap();
    let values = v["values"].as_object().unwrap();
    assert!(values.len() >= 6, "{values:?}");
    for (k, want) in values {
        assert_eq!(csv_value(&csv, k, "subject"), want.as_f64().unwrap(), "{k}");
    }
    // `--json`: the outcomes under the group's key, and nothing scored.
    let j = run(&["reproduce", "--model", "tests/data/generic", "--json"]);
    assert_eq!(j.status.code(), Some(0), "{}", text(&j));
    let j: serde_json::Value = serde_json::from_slice(&j.stdout).unwrap();
    assert_eq!(
        j["outcomes"]["subject"]["twitch.flex.peak_torque"],
        v["values"]["twitch.flex.peak_torque"]
    );
    assert_eq!(j["within"]["scored"], 0);
}

/// A copy of the shipped ankle (URDF, muscle file, protocol file) with the reference file
/// `paper` beside them.
fn ankle_with(name: &str, paper: &str) -> PathBuf {
    let dir = tmp(name);
    for f in ["ankle.urdf", "muscles.xml", "protocols.xml"] {
        std::fs::copy(root().join("models/thelen2003").join(f), dir.join(f)).unwrap();
    }
    std::fs::write(dir.join("paper.toml"), paper).unwrap();
    dir
}

/// A free-form reference file: a source that is not a paper, a table none of the paper's,
/// a group with only an age and one with no rule at all. Its cells are printed beside
/// musclesim's in report.md and in the table's CSV, and they agree with the embedded run's
/// (an age-only group is the old subject of the file's default sex; a group without rules is
/// the file's default subject, young male).
#[test]
fn a_free_form_reference_file_is_printed_side_by_side() {
    let paper = r#"format = 2
title = "A bench check of the ankle twitch"
source = "the bench"
variants = ["best-fit"]

[[table]]
name = "Bench twitch check"
file = "bench_twitch"

[[group]]
key = "older"
label = "older subject"
age = "old"
[[group]]
key = "reference"
label = "the file's default subject"

[[cell]]
id = "ct_older"
table = "Bench twitch check"
row = "twitch at the shipped test angle"
column = "contraction time, older (ms)"
json = "bench.ct_older"
paper = 47.74
unit = "ms"
measure = "twitch.df.contraction_time"
group = "older"

[[cell]]
id = "ct_prolonged"
table = "Bench twitch check"
row = "twitch at the shipped test angle"
column = "older / reference - 1 (%)"
json = "bench.ct_prolonged"
paper = 21.8
kind = "prolonged"
a = { measure = "twitch.df.contraction_time", group = "older" }
b = { measure = "twitch.df.contraction_time", group = "reference" }
"#;
    let dir = ankle_with("free-form", paper);
    let out = dir.join("results");
    let o = run(&[
        "reproduce",
        "--model",
        dir.to_str().unwrap(),
        "--no-choices",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        text(&o).contains("scored cells within 5 % / 2 points of the bench"),
        "{}",
        text(&o)
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## Bench twitch check\n"), "{report}");
    assert!(
        report.contains("| cell | the bench | best-fit (default) | diff |"),
        "{report}"
    );
    assert!(report.contains("of the values of the bench"), "{report}");
    assert!(
        report.contains("older (old), reference (young male 1.75 m)"),
        "{report}"
    );
    for w in ["female", "old adult", "Table 3", "the paper", "paper's"] {
        assert!(!report.contains(w), "`{w}` in\n{report}");
    }
    let csv = std::fs::read_to_string(out.join("bench_twitch.csv")).unwrap();
    let ct = csv_value(&csv, "ct_older", "best-fit");
    let prolonged = csv_value(&csv, "ct_prolonged", "best-fit");
    assert_eq!(csv_value(&csv, "ct_older", "the bench"), 47.74);
    for id in ["ct_older", "ct_prolonged"] {
        assert!(
            report.contains(&format!("| {id} twitch at the shipped test angle")),
            "{report}"
        );
    }
    // The embedded run of the paper's groups: old male and young male.
    let e = run(&["reproduce", "--json", "--variant", "best-fit"]);
    assert_eq!(e.status.code(), Some(0), "{}", text(&e));
    let e: serde_json::Value = serde_json::from_slice(&e.stdout).unwrap();
    let old = e["table3"]["df"]["ct_old"].as_f64().unwrap();
    let young = e["table3"]["df"]["ct_young"].as_f64().unwrap();
    assert!((ct - old).abs() <= 1e-9 * old, "{ct} vs {old}");
    let want = 100.0 * (old / young - 1.0);
    assert!(
        (prolonged - want).abs() <= 1e-9 * want,
        "{prolonged} vs {want}"
    );
    // The figures come from the protocols: the file lists none.
    assert!(out.join("twitch_time.png").is_file());
    assert!(out.join("isokinetic_power.png").is_file());
    assert!(out.join("moment_arms_ankle_r.png").is_file());
}

/// A reference file without `[[group]]` takes the model's groups (every age with every sex);
/// a cell naming a group the model does not make is `unknown-group` at the cell's line.
#[test]
fn a_cell_of_a_group_the_model_does_not_make_is_positioned() {
    let paper = "format = 2\ntitle = \"t\"\n\n[[table]]\nname = \"check\"\nfile = \"check\"\n\n[[cell]]\nid = \"c\"\ntable = \"check\"\nrow = \"r\"\ncolumn = \"c\"\njson = \"c\"\npaper = 1\nunit = \"N m\"\nmeasure = \"twitch.df.peak_torque\"\ngroup = \"YM\"\n";
    let dir = ankle_with("unknown-group", paper);
    let o = run(&["reproduce", "--model", dir.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let t = text(&o);
    assert!(t.contains("paper.toml:17:9: "), "{t}");
    assert!(t.contains("unknown-group"), "{t}");
    assert!(
        t.contains("one of `young_male`, `young_female`, `old_male`, `old_female`"),
        "{t}"
    );
}

/// The arm26 subset as a user imports it, with the elbow protocols of
/// tests/data/reproduce_any/arm26_protocols.xml: every figure kind is written, and the power
/// figure agrees with the protocol's mean power (the mean of P = tau omega over the window's
/// samples against the outcome's integral of the torque, independent code paths).
#[test]
fn an_imported_arm26_subset_gets_every_figure() {
    let dir = tmp("arm26");
    let model = dir.join("a26");
    let o = run(&[
        "import",
        "tests/data/opensim_models/arm26.osim",
        "--out",
        model.to_str().unwrap(),
        "--muscles",
        "BICshort,BRA,TRIlat,TRImed",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    std::fs::copy(
        root().join("tests/data/reproduce_any/arm26_protocols.xml"),
        model.join("protocols.xml"),
    )
    .unwrap();
    let out = dir.join("results");
    let o = run(&[
        "reproduce",
        "--model",
        model.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for w in PAPER_WORDS {
        assert!(!report.contains(w), "`{w}` in\n{report}");
    }
    for f in [
        "twitch_time",
        "rapid_isometric_time",
        "torque_angle_torque_angle",
        "isokinetic_torque_angle",
        "isokinetic_torque_velocity",
        "isokinetic_power",
        "moment_arms_r_elbow_flex",
    ] {
        assert!(out.join(format!("{f}.png")).is_file(), "{f}.png");
        assert!(report.contains(&format!("`{f}.svg`")), "{f} in\n{report}");
    }
    let outcomes = std::fs::read_to_string(out.join("outcomes.csv")).unwrap();
    let power = csv_value(&outcomes, "isokinetic.flex.power", "subject");
    let curves = std::fs::read_to_string(out.join("isokinetic_power.csv")).unwrap();
    let window: Vec<f64> = curves
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(fields)
        .filter(|f| f[0] == "elbow flexion" && f[1] == "subject: 120 deg/s")
        .filter_map(|f| {
            let (x, y) = (f[2].parse::<f64>().ok()?, f[3].parse::<f64>().ok()?);
            (40.0..=90.0).contains(&x).then_some(y)
        })
        .collect();
    assert!(window.len() > 300, "{} samples", window.len());
    let mean = window.iter().sum::<f64>() / window.len() as f64;
    assert!(
        (mean - power).abs() <= 0.005 * power,
        "figure mean {mean} W vs outcome {power} W"
    );
}
