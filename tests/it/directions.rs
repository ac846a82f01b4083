//! A direction's agonists and antagonists (issue 15): `agonists="..."` and `antagonists="..."`
//! by muscle and by muscle-file `<group>`, muscles in neither list unexcited, and the two sign
//! warnings (`sign-change` where the moment-arm sign rule is in force, `wrong-sign` for listed
//! muscles). The real case is OpenSim's arm26 imported with the four muscles that wrap over the
//! TRI cylinder or none (`--muscles BICshort,BRA,TRIlat,TRImed`). Over the TRI cylinder the
//! brachialis keeps the flexors' sign over the whole elbow range (measured: 12.4 to 24.0 mm);
//! without that wrap, the path issue 15 met (arm26 translated by hand without wrap objects), its
//! moment arm changes sign near full extension, which is what the sign rule silently turned
//! into an extensor.

use musclesim::compile::{compile, LoadOptions, TextSource};
use musclesim::diagnostics::Diagnostic;
use musclesim::import::Selection;
use musclesim::model::{fwd_position, Data, Model};
use musclesim::protocol::{prepare, roles, run_study, RunOptions};
use musclesim::spec::protocols;

use super::import::{import_model, options};

/// arm26 imported with BICshort, BRA, TRIlat, TRImed, with `extra` inserted before the muscle
/// file's closing tag (for `<group>`s).
pub(super) fn arm26(extra: &str) -> Model {
    arm26_with(extra, true)
}

/// [`arm26`], with or without BRA's `<wrap surface="TRI"/>`.
fn arm26_with(extra: &str, bra_wraps: bool) -> Model {
    let names = ["BICshort", "BRA", "TRIlat", "TRImed"];
    let sel = Selection::Named(names.iter().map(|s| s.to_string()).collect());
    let imported = import_model("arm26.osim", &options(sel, false));
    let mut muscles = imported
        .muscles
        .replace("</musclesim-model>", &format!("{extra}</musclesim-model>"));
    if !bra_wraps {
        let bra = muscles.find("<muscle name=\"BRA\"").unwrap();
        let wrap = bra + muscles[bra..].find("<wrap surface=\"TRI\"/>").unwrap();
        muscles.replace_range(wrap..wrap + "<wrap surface=\"TRI\"/>".len(), "");
    }
    let (model, _) = compile(
        &TextSource {
            name: imported.urdf_name.clone(),
            text: imported.urdf.clone(),
        },
        &TextSource {
            name: "muscles.xml".into(),
            text: muscles,
        },
        &LoadOptions::default(),
    )
    .unwrap_or_else(|d| panic!("{d}"));
    model
}

/// A protocol file on arm26's elbow: direction `flex` with `attrs`, an isometric torque-angle
/// sweep over 0..130 deg (agonists at `ag`, antagonists at `an`) and a rapid isometric test at
/// 90 deg.
fn elbow_protocols(attrs: &str, ag: f64, an: f64) -> protocols::ProtocolFile {
    let text = format!(
        r#"<musclesim-protocols format="2" muscles="muscles.xml">
  <direction name="flex" label="flexion" joint="r_elbow_flex" sign="1" {attrs}/>
  <protocol name="ta" kind="torque_angle" from_deg="0" to_deg="130" step_deg="5">
    <test direction="flex"/>
    <agonists><constant value="{ag}"/></agonists>
    <antagonists><constant value="{an}"/></antagonists>
  </protocol>
</musclesim-protocols>
"#
    );
    protocols::parse("elbow.xml", &text)
        .unwrap_or_else(|d| panic!("{d}"))
        .0
}

fn with_code<'a>(w: &'a [Diagnostic], code: &str) -> Vec<&'a Diagnostic> {
    w.iter().filter(|d| d.code == code).collect()
}

/// BRA's signed moment arm (m) about the elbow at `deg`, every other coordinate at 0.
fn bra_arm(model: &Model, deg: f64) -> f64 {
    let mut data = Data::new(model);
    let mut q = model.default_q();
    let elbow = model.coordinate("r_elbow_flex").unwrap().0;
    q[elbow] = deg.to_radians();
    fwd_position(model, &q, &mut data).unwrap();
    data.arm(model.muscle("BRA").unwrap().0, elbow)
}

/// The number after `before` in `text` (up to the next space).
fn number_after(text: &str, before: &str) -> f64 {
    let i = text
        .find(before)
        .unwrap_or_else(|| panic!("`{before}` in {text}"))
        + before.len();
    text[i..].split(' ').next().unwrap().parse().unwrap()
}

#[test]
fn the_sign_rule_warns_where_brachialis_changes_sign_on_arm26() {
    // Over the TRI cylinder: no muscle changes sign, no warning.
    let file = elbow_protocols("", 1.0, 0.05);
    let (_, w) = prepare(&arm26(""), &file).unwrap_or_else(|d| panic!("{d}"));
    assert!(with_code(&w.0, "sign-change").is_empty(), "{w}");
    let model = arm26_with("", false);
    let (_, w) = prepare(&model, &file).unwrap_or_else(|d| panic!("{d}"));
    let w = w.0;
    let changes = with_code(&w, "sign-change");
    assert_eq!(changes.len(), 1, "only BRA: {w:?}");
    let msg = &changes[0].message;
    assert!(msg.contains("muscle `BRA`"), "{msg}");
    // The angle given is where BRA's own moment arm changes sign: the arm has the flexors' sign
    // 0.1 deg above it and the other below.
    let at = number_after(msg, "changes sign at ");
    assert!(at > 0.0 && at < 130.0, "{msg}");
    let (below, above) = (bra_arm(&model, at - 0.1), bra_arm(&model, at + 0.1));
    eprintln!("arm26 BRA: sign change at {at} deg ({below:e} m below, {above:e} m above)");
    assert!(below < 0.0 && above > 0.0, "{below} {above}");
    // At the direction element (line 2 of the file).
    assert_eq!(changes[0].span.as_ref().unwrap().line, 2);
}

#[test]
fn a_listed_agonist_with_the_wrong_sign_is_warned_with_its_angle_and_arm() {
    let model = arm26_with("", false);
    let file = elbow_protocols(
        r#"agonists="BICshort BRA" antagonists="TRIlat TRImed""#,
        1.0,
        0.05,
    );
    let (_, w) = prepare(&model, &file).unwrap_or_else(|d| panic!("{d}"));
    let w = w.0;
    assert!(
        with_code(&w, "sign-change").is_empty(),
        "the lists are given"
    );
    let wrong = with_code(&w, "wrong-sign");
    assert_eq!(wrong.len(), 1, "BRA only: {w:?}");
    let msg = &wrong[0].message;
    assert!(msg.contains("`BRA` as an agonist"), "{msg}");
    // The arm and angle given are BRA's own there (printed to 0.1 deg and 1e-4 mm).
    let (mm, deg) = (number_after(msg, "): "), number_after(msg, " mm at "));
    assert!(mm < 0.0, "{msg}");
    // The angle is printed to 0.1 deg: allow half of that times the local slope of the arm.
    let slope = (bra_arm(&model, deg + 1.0) - bra_arm(&model, (deg - 1.0).max(0.0))).abs() * 1e3;
    let arm = bra_arm(&model, deg) * 1e3;
    assert!(
        (arm - mm).abs() <= 1e-4 + 0.05 * slope,
        "{arm} {mm} (slope {slope} mm/deg)"
    );
    // Within the joint's range [0, 130] deg, where the sign is wrong.
    assert!((0.0..=130.0).contains(&deg), "{msg}");
    // Listing the triceps as agonists of flexion warns for both, and for nothing else.
    let file = elbow_protocols(r#"agonists="TRIlat TRImed BICshort""#, 1.0, 0.05);
    let (_, w) = prepare(&model, &file).unwrap();
    let names: Vec<String> = with_code(&w.0, "wrong-sign")
        .iter()
        .map(|d| d.message.split('`').nth(3).unwrap().to_string())
        .collect();
    assert_eq!(names, ["TRIlat", "TRImed"]);
}

#[test]
fn lists_take_groups_and_leave_unlisted_muscles_unexcited() {
    let groups = r#"  <group name="flexors" muscles="BICshort BRA"/>
  <group name="triceps" muscles="TRIlat TRImed"/>
"#;
    let model = arm26(groups);
    let q = model.default_q();
    // Each muscle's role, in the order BICshort, BRA, TRIlat, TRImed.
    let role = |attrs: &str| -> Vec<i8> {
        let file = elbow_protocols(attrs, 1.0, 0.05);
        let (study, _) = prepare(&model, &file).unwrap_or_else(|d| panic!("{d}"));
        let r = roles(&model, &study.directions[0], &q).unwrap();
        ["BICshort", "BRA", "TRIlat", "TRImed"]
            .iter()
            .map(|n| r[model.muscle(n).unwrap().0])
            .collect()
    };
    assert_eq!(
        role(r#"agonists="flexors" antagonists="triceps""#),
        [1, 1, -1, -1]
    );
    assert_eq!(
        role(r#"agonists="BICshort" antagonists="TRIlat""#),
        [1, 0, -1, 0]
    );
    // `agonists` alone: every other muscle is an antagonist (the behaviour before the list).
    assert_eq!(role(r#"agonists="BICshort""#), [1, -1, -1, -1]);
    assert_eq!(role(r#"agonists="BICshort flexors""#), [1, 1, -1, -1]);
    // The sign rule at the reference posture (the middle of the range).
    assert_eq!(role(""), [1, 1, -1, -1]);

    // A muscle in neither list gets no excitation: with antagonists at 0 it is the same as an
    // antagonist, to the bit; with antagonists at 0.05 it is not.
    let run = |attrs: &str, an: f64| {
        let file = elbow_protocols(attrs, 1.0, an);
        let (study, _) = prepare(&model, &file).unwrap();
        run_study(&model, &study, &RunOptions::default()).unwrap()
    };
    let neither = run(r#"agonists="flexors" antagonists="TRIlat""#, 0.0);
    let antagonist = run(r#"agonists="flexors" antagonists="triceps""#, 0.0);
    assert_eq!(neither.values, antagonist.values);
    let neither = run(r#"agonists="flexors" antagonists="TRIlat""#, 0.05);
    let antagonist = run(r#"agonists="flexors" antagonists="triceps""#, 0.05);
    let key = |o: &musclesim::protocol::Outcome| {
        o.values
            .iter()
            .find(|(k, _)| k.to_string().ends_with("peak_torque"))
            .map(|(_, v)| *v)
            .unwrap()
    };
    let (a, b) = (key(&neither), key(&antagonist));
    eprintln!("arm26 peak flexion torque: TRImed unexcited {a} N m, at 0.05 {b} N m");
    assert!(a > b, "TRImed's 5 % excitation opposes flexion: {a} {b}");
}

#[test]
fn the_shipped_ankle_protocols_give_no_sign_warnings() {
    for dir in ["models/thelen2003", "models/delp_ankle12"] {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
        let (model, _) = musclesim::compile::load_files(
            &root.join("muscles.xml"),
            None,
            &LoadOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let text = std::fs::read_to_string(root.join("protocols.xml")).unwrap();
        let file = protocols::parse("protocols.xml", &text).unwrap().0;
        let (_, w) = prepare(&model, &file).unwrap_or_else(|d| panic!("{d}"));
        let signs: Vec<_> = w
            .iter()
            .filter(|d| d.code == "sign-change" || d.code == "wrong-sign")
            .collect();
        assert!(signs.is_empty(), "{dir}: {signs:?}");
    }
}
