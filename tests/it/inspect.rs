//! `musclesim inspect` and the semantic checks of `musclesim validate`: moment arms against
//! OpenSim's gait2392 table, the warnings of the shipped models, a misplaced path point, and
//! acknowledged warnings.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use musclesim::check::{self, Ranges};
use musclesim::compile::{self, LoadOptions, TextSource};
use musclesim::diagnostics::Diagnostics;
use musclesim::model::Model;
use musclesim::spec::{muscles, protocols};

const URDF: &str = "models/thelen2003/ankle.urdf";
const REFERENCE: &str = "tests/data/delp1990/delp1990_ankle_moment_arms.csv";
const THELEN_MAP: [(&str, &str); 4] = [
    ("dorsiflexors", "tib_ant_r"),
    ("soleus", "soleus_r"),
    ("gastrocnemius", "med_gas_r"),
    ("other_plantarflexors", "tib_post_r"),
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn source(path: &str) -> TextSource {
    TextSource {
        name: path.to_string(),
        text: std::fs::read_to_string(root().join(path)).unwrap(),
    }
}

fn load(muscles_text: &TextSource) -> Model {
    compile::compile(&source(URDF), muscles_text, &LoadOptions::default())
        .unwrap()
        .0
}

/// The semantic warnings of a muscle file, over its protocols' angles when given.
fn warnings(muscles_text: &TextSource, protocols_path: Option<&str>) -> Diagnostics {
    let model = load(muscles_text);
    let (file, _) = muscles::parse(&muscles_text.name, &muscles_text.text).unwrap();
    let ranges = match protocols_path {
        Some(p) => {
            let p = source(p);
            let (pf, _) = protocols::parse(&p.name, &p.text).unwrap();
            let (study, _) = musclesim::protocol::prepare(&model, &pf).unwrap();
            let directions = study
                .directions
                .iter()
                .map(|d| (d.name.as_str(), d.coordinate))
                .collect();
            let angles = check::ProtocolAngles {
                file: &study.file,
                holds: &study.holds,
                directions,
            };
            Ranges::from_protocols(&model, &angles)
        }
        None => Ranges::from_limits(&model),
    };
    check::semantic_warnings(&model, &file, &ranges)
}

/// (code, muscle named in the message) of every warning.
fn summary(d: &Diagnostics) -> Vec<(String, String)> {
    d.iter()
        .map(|w| {
            let muscle = w.message.split('`').nth(1).unwrap_or_default().to_string();
            (w.code.to_string(), muscle)
        })
        .collect()
}

fn max_difference(muscles_path: &str, map: &[(&str, &str)]) -> Vec<(String, usize, f64)> {
    let model = load(&source(muscles_path));
    let knee = model.coordinate("knee_r").unwrap().0;
    let ankle = model.coordinate("ankle_r").unwrap().0;
    let mut q = vec![0.0; model.nq()];
    q[knee] = (-20f64).to_radians();
    let rows = check::parse_moment_arm_reference(&source(REFERENCE).text).unwrap();
    let map: BTreeMap<String, String> = map
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
    check::compare_moment_arms(&model, ankle, &q, &rows, &map)
        .unwrap()
        .into_iter()
        .map(|c| (c.muscle, c.points, c.max_difference))
        .collect()
}

#[test]
fn moment_arms_match_opensim_for_both_shipped_models() {
    let four = max_difference("models/thelen2003/muscles.xml", &THELEN_MAP);
    assert_eq!(four.len(), 4, "{four:?}");
    let twelve = max_difference("models/delp_ankle12/muscles.xml", &[]);
    assert_eq!(twelve.len(), 12, "{twelve:?}");
    for (m, n, d) in four.iter().chain(&twelve) {
        assert_eq!(*n, 61, "{m}: 61 angles from -45 to 15 deg");
        assert!(*d < 1e-9, "{m}: largest moment-arm difference {d:e} m");
    }
}

#[test]
fn a_shorter_subject_differs_by_the_height_ratio() {
    let text = source("models/thelen2003/muscles.xml");
    let opts = LoadOptions {
        subject: musclesim::subject::SubjectRequest::new("young", "female"),
        ..Default::default()
    };
    let model = compile::compile(&source(URDF), &text, &opts).unwrap().0;
    let mut q = vec![0.0; model.nq()];
    q[model.coordinate("knee_r").unwrap().0] = (-20f64).to_radians();
    let rows = check::parse_moment_arm_reference(&source(REFERENCE).text).unwrap();
    let map = THELEN_MAP
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
    let ankle = model.coordinate("ankle_r").unwrap().0;
    let k = 1.62 / 1.75;
    for c in check::compare_moment_arms(&model, ankle, &q, &rows, &map).unwrap() {
        // Every moment arm scales by k, so the largest difference is (1 - k) |r| at most.
        assert!(
            c.max_difference <= (1.0 - k) * c.max_reference + 1e-12,
            "{c:?}"
        );
        assert!(
            c.max_difference >= 0.5 * (1.0 - k) * c.max_reference,
            "{c:?}"
        );
    }
}

#[test]
fn shipped_thelen2003_warnings_over_its_protocols() {
    let d = warnings(
        &source("models/thelen2003/muscles.xml"),
        Some("models/thelen2003/protocols.xml"),
    );
    assert!(!d.has_errors());
    let s = summary(&d);
    let expected = [
        ("tendon-slack", "soleus"),
        ("fiber-length-range", "soleus"),
        ("fiber-length-range", "soleus"),
        ("fiber-length-range", "gastrocnemius"),
        ("fiber-length-range", "gastrocnemius"),
    ];
    let expected: Vec<(String, String)> = expected
        .iter()
        .map(|(c, m)| (c.to_string(), m.to_string()))
        .collect();
    assert_eq!(s, expected, "{d}");
    // The soleus tendon is slack below about 32 deg plantarflexion (the reference README: its
    // musculotendon length is shorter than Ls below about -33 deg).
    let slack = &d.0[0];
    assert!(
        slack.message.contains("from -45 deg to -32 deg"),
        "{}",
        slack.message
    );
    assert!(!slack.acknowledged);
    // Positioned at the soleus `<muscle>` element.
    assert_eq!(slack.span.as_ref().map(|s| s.line), Some(44));
}

#[test]
fn shipped_models_give_no_errors_with_or_without_protocols() {
    for (m, p) in [
        (
            "models/thelen2003/muscles.xml",
            "models/thelen2003/protocols.xml",
        ),
        (
            "models/delp_ankle12/muscles.xml",
            "models/delp_ankle12/protocols.xml",
        ),
    ] {
        let text = source(m);
        for d in [warnings(&text, None), warnings(&text, Some(p))] {
            assert!(!d.has_errors(), "{d}");
            assert!(
                d.iter().all(|w| w.code != "far-path-point"
                    && w.code != "large-moment-arm"
                    && w.code != "no-equilibrium"),
                "{d}"
            );
        }
        // Over the protocols (ankle -45..15 deg) no moment arm changes sign.
        assert!(warnings(&text, Some(p))
            .iter()
            .all(|w| w.code != "moment-arm-sign"));
    }
}

/// The thelen2003 file with one more muscle: the dorsiflexor path with its calcaneus point
/// misplaced 0.6 m behind the heel.
fn with_misplaced_point(acknowledge: &str) -> TextSource {
    let mut s = source("models/thelen2003/muscles.xml");
    let extra = format!(
        r#"<muscle name="misplaced" f0="1400" l0="0.090" tendon_slack_ratio="2.4" pennation_deg="7"{acknowledge}>
    <point link="tibia_r" xyz="0.0179 -0.1624 0.0115"/>
    <point link="calcn_r" xyz="-0.6 0.0178 -0.0305"/>
  </muscle>
  <subjects "#
    );
    s.text = s.text.replacen("<subjects ", &extra, 1);
    s
}

#[test]
fn a_misplaced_point_gives_sign_change_and_far_point() {
    let d = warnings(&with_misplaced_point(""), None);
    let mine: Vec<_> = d
        .iter()
        .filter(|w| w.message.contains("`misplaced`"))
        .collect();
    let codes: Vec<&str> = mine.iter().map(|w| w.code).collect();
    assert!(codes.contains(&"moment-arm-sign"), "{codes:?}");
    assert!(codes.contains(&"far-path-point"), "{codes:?}");
    let far = mine.iter().find(|w| w.code == "far-path-point").unwrap();
    assert!(far.message.contains("point 2"), "{}", far.message);
    assert!(far.message.contains("calcn_r"), "{}", far.message);
    // Positioned at the `<point>`, not at the `<muscle>`.
    let muscle_line = mine
        .iter()
        .find(|w| w.code == "moment-arm-sign")
        .and_then(|w| w.span.as_ref())
        .map(|s| s.line)
        .unwrap();
    assert_eq!(far.span.as_ref().map(|s| s.line), Some(muscle_line + 2));
    assert!(mine.iter().all(|w| !w.acknowledged));
}

#[test]
fn acknowledged_warnings_are_flagged() {
    let d = warnings(
        &with_misplaced_point(r#" acknowledge="far-path-point moment-arm-sign""#),
        None,
    );
    let mine: Vec<_> = d
        .iter()
        .filter(|w| w.message.contains("`misplaced`"))
        .collect();
    for code in ["far-path-point", "moment-arm-sign"] {
        let w = mine.iter().find(|w| w.code == code).unwrap();
        assert!(w.acknowledged, "{w}");
        assert!(w.to_string().ends_with("[acknowledged]"), "{w}");
    }
    // Other codes of the same muscle are not acknowledged.
    assert!(mine
        .iter()
        .filter(|w| w.code != "far-path-point" && w.code != "moment-arm-sign")
        .all(|w| !w.acknowledged));
}

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_musclesim"))
}

#[test]
fn validate_prints_semantic_warnings_and_exits_0() {
    let o = Command::new(bin())
        .args([
            "validate",
            URDF,
            "models/thelen2003/muscles.xml",
            "models/thelen2003/protocols.xml",
            "--json",
        ])
        .current_dir(root())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["errors"], 0);
    assert_eq!(v["warnings"], 5);
    let codes: Vec<&str> = v["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|d| d["code"].as_str())
        .collect();
    assert!(codes.contains(&"tendon-slack"), "{codes:?}");
}

#[test]
fn inspect_compares_and_writes_csv_and_svg() {
    let dir = std::env::temp_dir().join(format!("musclesim-inspect-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("sweep.csv");
    let svg = dir.join("arms.svg");
    let o = Command::new(bin())
        .args([
            "inspect",
            URDF,
            "models/thelen2003/muscles.xml",
            "--joint",
            "ankle_r",
            "--posture",
            "knee_r=-20deg",
            "--from-deg",
            "-45",
            "--to-deg",
            "15",
            "--compare",
            REFERENCE,
            "--map",
            "dorsiflexors=tib_ant_r,soleus=soleus_r,gastrocnemius=med_gas_r,other_plantarflexors=tib_post_r",
        ])
        .arg("--csv")
        .arg(&csv)
        .arg("--svg")
        .arg(&svg)
        .current_dir(root())
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("revolute joint `ankle_r`"), "{out}");
    let line = out
        .lines()
        .find(|l| l.trim_start().starts_with("soleus ") && l.contains("soleus_r"))
        .unwrap();
    let diff: f64 = line.split_whitespace().nth(3).unwrap().parse().unwrap();
    assert!(diff < 1e-9, "{line}");
    let table = std::fs::read_to_string(&csv).unwrap();
    // 13 angles (-45..15 deg in 5 deg steps) x 4 muscles, a comment and a header.
    assert_eq!(table.lines().count(), 13 * 4 + 2);
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let _ = std::fs::remove_dir_all(&dir);
}
