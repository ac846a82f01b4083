//! Issue 15: commands on any model, not only on the paper's ankle. The model is a generic
//! two-joint arm (tests/data/generic/: no `<subjects>`, y-up gravity, shoulder and elbow, three
//! straight muscles) and OpenSim's arm26 as translated into our formats
//! (tests/data/opensim_models/arm26/muscles_cylinders.xml: no `<subjects>` either).

use std::path::{Path, PathBuf};

use super::cli::{root, run, text};

const ARM26_URDF: &str = "tests/data/opensim_models/arm26/arm26.urdf";
const ARM26: &str = "tests/data/opensim_models/arm26/muscles_cylinders.xml";
const ARM_URDF: &str = "tests/data/generic/arm.urdf";
const ARM: &str = "tests/data/generic/muscles.xml";

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("generic-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A twitch of the elbow flexors at 90 deg on arm26 (its shoulder neither held nor tested).
fn arm26_protocols(dir: &Path) -> PathBuf {
    let text = format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<musclesim-protocols format="2" muscles="{}">
  <integrator method="dopri5" rtol="1e-7" atol="1e-9" output_interval="0.001"/>
  <direction name="flex" label="flexion" joint="r_elbow_flex" joint_label="elbow" sign="1"/>
  <protocol name="twitch" kind="twitch" duration="0.4">
    <test direction="flex" angle_deg="90"/>
    <agonists><pulse start="0" width="0.01" amplitude="1"/></agonists>
    <antagonists><constant value="0"/></antagonists>
  </protocol>
</musclesim-protocols>
"#,
        root().join(ARM26).display()
    );
    let p = dir.join("protocols.xml");
    std::fs::write(&p, text).unwrap();
    p
}

fn read_all(dir: &Path) -> String {
    let mut out = String::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.push_str(&read_all(&p));
        } else if let Ok(t) = std::fs::read_to_string(&p) {
            out.push_str(&t);
        }
    }
    out
}

/// Issue 15 §2: `height NaN m` in `inspect`, `run` and the CSV headers of a model without
/// `<subjects>`. It is one subject of unknown height: "height: not given", JSON null.
#[test]
fn a_model_without_subjects_has_no_nan_height() {
    let dir = tmp("no-height");
    let protocols = arm26_protocols(&dir);
    let p = protocols.to_str().unwrap();
    let o = run(&["run", p]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let out = text(&o);
    assert!(out.contains("(height: not given)"), "{out}");
    assert!(!out.contains("NaN"), "{out}");

    let o = run(&["run", p, "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["subject"]["height"].is_null(), "{}", v["subject"]);
    assert_eq!(v["subject"]["length_scale"], 1.0);

    let results = dir.join("results");
    let o = run(&["run", p, "--out", results.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let written = read_all(&results);
    assert!(
        written.contains("# subject height: not given\n"),
        "{written}"
    );
    assert!(!written.contains("NaN"));

    let sto = dir.join("run.sto");
    let o = run(&[
        "simulate",
        ARM26_URDF,
        ARM26,
        "--t-end",
        "0.01",
        "--out",
        sto.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let s = std::fs::read_to_string(&sto).unwrap();
    assert!(s.contains("subject height: not given"), "{s}");
    assert!(!s.contains("NaN"), "{s}");

    let o = run(&["inspect", ARM26_URDF, ARM26, "--joint", "r_elbow_flex"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let out = text(&o);
    assert!(
        out.contains("for the subject: age -, sex -, height: not given, length scale 1.0000"),
        "{out}"
    );
    assert!(!out.contains("NaN"), "{out}");
}

/// The `l0` of `<muscle name="NAME" ...>` in a muscle file.
fn l0_of(text: &str, muscle: &str) -> f64 {
    let at = text
        .find(&format!("<muscle name=\"{muscle}\""))
        .unwrap_or_else(|| panic!("no {muscle}"));
    let rest = &text[at..];
    let v = &rest[rest.find(" l0=\"").unwrap() + 5..];
    v[..v.find('"').unwrap()].parse().unwrap()
}

/// Issue 15 §3: `scale` needed `--age`, `--sex` and subject rules, so a generic model could not
/// be scaled to a height. Now `--height H` with `--reference-height H0` scales any model
/// (lengths by k = H / H0), and without a reference height it is refused, saying how to give
/// one.
#[test]
fn scale_any_model_to_a_height() {
    let dir = tmp("scale");
    let out = dir.join("arm-1.9");
    let o = run(&[
        "scale",
        ARM_URDF,
        ARM,
        "--height",
        "1.9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("no-reference-height"), "{}", text(&o));
    assert!(text(&o).contains("--reference-height"), "{}", text(&o));
    assert!(!out.join("muscles.xml").exists());

    let o = run(&[
        "scale",
        ARM_URDF,
        ARM,
        "--height",
        "1.9",
        "--reference-height",
        "1.75",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("(1.90 m)"), "{}", text(&o));
    let source = std::fs::read_to_string(root().join(ARM)).unwrap();
    let written = std::fs::read_to_string(out.join("muscles.xml")).unwrap();
    let k = 1.9 / 1.75;
    for m in ["flexor", "extensor", "deltoid"] {
        let (a, b) = (l0_of(&source, m), l0_of(&written, m));
        assert!((b - a * k).abs() <= 1e-15 * b, "{m}: {b} != {a} x {k}");
    }
    // The written file describes one subject: it loads, and is not scaled twice.
    let urdf = out.join("arm.urdf");
    let o = run(&[
        "validate",
        urdf.to_str().unwrap(),
        out.join("muscles.xml").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));

    // Neither an age group nor a sex exists in this model.
    let o = run(&[
        "scale",
        ARM_URDF,
        ARM,
        "--age",
        "old",
        "--height",
        "1.9",
        "--reference-height",
        "1.75",
        "--out",
        dir.join("old").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("no-subject-rules"), "{}", text(&o));
    // Nothing to scale to.
    let o = run(&[
        "scale",
        ARM_URDF,
        ARM,
        "--out",
        dir.join("none").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("give --height"), "{}", text(&o));
    // A model with age and sex rules still needs both said.
    let o = run(&[
        "scale",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
        "--age",
        "old",
        "--out",
        dir.join("ankle").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("give --sex"), "{}", text(&o));
}

/// `--reference-height` replaces the file's `<subjects reference_height>`: the shipped ankle
/// (reference 1.75 m) scaled to 1.80 m as if it were written for 1.80 m keeps its lengths.
#[test]
fn reference_height_replaces_the_files() {
    let dir = tmp("reference");
    let out = dir.join("k1");
    let o = run(&[
        "scale",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
        "--age",
        "young",
        "--sex",
        "male",
        "--height",
        "1.8",
        "--reference-height",
        "1.8",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let source = std::fs::read_to_string(root().join("models/thelen2003/muscles.xml")).unwrap();
    let written = std::fs::read_to_string(out.join("muscles.xml")).unwrap();
    assert_eq!(l0_of(&written, "soleus"), l0_of(&source, "soleus"));
    let o = run(&[
        "run",
        "models/thelen2003/protocols.xml",
        "--reference-height",
        "0.1",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--reference-height 0.1 is not a plausible body height"));
}

const DELP_TABLE: &str = "tests/data/delp1990/delp1990_ankle_moment_arms.csv";
const ANKLE_MAP: &str =
    "dorsiflexors=tib_ant_r,soleus=soleus_r,gastrocnemius=med_gas_r,other_plantarflexors=tib_post_r";

fn inspect_compare(reference: &str, tolerance: &str) -> std::process::Output {
    run(&[
        "inspect",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
        "--joint",
        "ankle_r",
        "--posture",
        "knee_r=-20deg",
        "--compare",
        reference,
        "--map",
        ANKLE_MAP,
        "--tolerance",
        tolerance,
    ])
}

/// Issue 15 §7: `inspect --compare` compared moment arms only and always exited 0. It compares
/// the lengths too (the table's `mt_length_m`), and `--tolerance METRES` makes it a test: the
/// ankle's Delp paths against OpenSim's own table agree to 1e-9 m (exit 0); one length moved
/// by 1 mm in a copy of the table is found, named and fails (exit 1).
#[test]
fn inspect_compare_checks_lengths_against_a_tolerance() {
    let o = inspect_compare(DELP_TABLE, "1e-9");
    let out = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(
        out.contains("Moment arms and lengths about ankle_r"),
        "{out}"
    );
    assert!(out.contains("length diff m"), "{out}");
    assert!(out.contains("within the tolerance of 1e-9 m"), "{out}");
    let soleus = out
        .lines()
        .find(|l| l.trim_start().starts_with("soleus ") && l.contains("soleus_r"))
        .unwrap();
    let cols: Vec<&str> = soleus.split_whitespace().collect();
    let dl: f64 = cols[6].parse().unwrap();
    assert!(dl < 1e-9, "{soleus}");

    // One soleus length 1 mm longer: found at its angle, beyond a 0.1 mm tolerance.
    let dir = tmp("compare");
    let text_in = std::fs::read_to_string(root().join(DELP_TABLE)).unwrap();
    let mut moved = false;
    let edited: Vec<String> = text_in
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            if !moved && f.len() > 4 && f[2] == "soleus_r" && f[0] == "-10" {
                moved = true;
                let mut g: Vec<String> = f.iter().map(|s| s.to_string()).collect();
                g[4] = format!("{:?}", f[4].parse::<f64>().unwrap() + 1e-3);
                return g.join(",");
            }
            l.to_string()
        })
        .collect();
    assert!(moved);
    let copy = dir.join("moved.csv");
    std::fs::write(&copy, edited.join("\n")).unwrap();
    let o = inspect_compare(copy.to_str().unwrap(), "1e-4");
    let out = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(out.contains("beyond the tolerance of 1e-4 m"), "{out}");
    assert!(out.contains("(soleus)"), "{out}");
    let soleus = out
        .lines()
        .find(|l| l.trim_start().starts_with("soleus ") && l.contains("soleus_r"))
        .unwrap();
    let cols: Vec<&str> = soleus.split_whitespace().collect();
    let (dl, at): (f64, f64) = (cols[6].parse().unwrap(), cols[7].parse().unwrap());
    assert!((dl - 1e-3).abs() < 1e-9 && at == -10.0, "{soleus}");
    // Moment arms only (no length column): the same copy without it passes.
    let no_length: Vec<String> = edited
        .iter()
        .map(|l| {
            if l.starts_with('#') {
                return l.clone();
            }
            let mut f: Vec<&str> = l.split(',').collect();
            if f.len() > 4 {
                f.remove(4);
            }
            f.join(",")
        })
        .collect();
    let arms = dir.join("arms.csv");
    std::fs::write(&arms, no_length.join("\n")).unwrap();
    let o = inspect_compare(arms.to_str().unwrap(), "1e-4");
    let out = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(!out.contains("length diff m"), "{out}");
    // --tolerance needs --compare, and a number of metres.
    let o = run(&[
        "inspect",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
        "--tolerance",
        "1e-3",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = inspect_compare(DELP_TABLE, "NaN");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

/// Issue 15 §5: joints neither held nor tested were locked at 0 without a word, and the gravity
/// in force was said nowhere. `run` (its table, `--json` and every header), `simulate`,
/// `inspect` and `dynamics` say both. The generic arm's shoulder is neither held nor tested.
#[test]
fn every_command_says_the_gravity_and_the_coordinates_at_their_default() {
    let p = "tests/data/generic/protocols.xml";
    let o = run(&["run", p]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(
        out.contains("gravity (0, -9.81, 0) m/s^2 (world frame)"),
        "{out}"
    );
    assert!(
        out.contains(
            "coordinates at their default value (neither held nor tested): shoulder = 0 deg"
        ),
        "{out}"
    );
    let o = run(&["run", p, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["gravity"], serde_json::json!([0.0, -9.81, 0.0]));
    assert_eq!(
        v["coordinates_at_default"],
        serde_json::json!({"shoulder": 0.0})
    );
    let dir = tmp("defaults");
    let results = dir.join("results");
    let o = run(&["run", p, "--out", results.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let csv = std::fs::read_to_string(results.join("outcomes.csv")).unwrap();
    assert!(
        csv.contains("# gravity (0, -9.81, 0) m/s^2 (world frame)\n"),
        "{csv}"
    );
    assert!(
        csv.contains("(neither held nor tested): shoulder = 0 deg\n"),
        "{csv}"
    );

    let sto = dir.join("run.sto");
    let o = run(&[
        "simulate",
        ARM_URDF,
        ARM,
        "--t-end",
        "0.01",
        "--q0",
        "elbow=1",
        "--out",
        sto.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let s = std::fs::read_to_string(&sto).unwrap();
    assert!(s.contains("gravity (0, -9.81, 0) m/s^2"), "{s}");
    assert!(
        s.contains("(at t = 0: no --q0, --lock or --prescribe): shoulder = 0 deg\n"),
        "{s}"
    );

    let o = run(&["inspect", ARM_URDF, ARM, "--joint", "elbow"]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(out.contains("gravity (0, -9.81, 0) m/s^2"), "{out}");
    assert!(
        out.contains("(not swept, not given by --posture): shoulder = 0 deg\n"),
        "{out}"
    );
    let o = run(&["dynamics", ARM_URDF, ARM, "--q", "elbow=1"]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(out.contains("gravity (0, -9.81, 0) m/s^2"), "{out}");
    assert!(
        out.contains("(not given by --q): shoulder = 0 deg\n"),
        "{out}"
    );
}
