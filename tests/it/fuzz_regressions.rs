//! Inputs the fuzz targets in `fuzz/` (see `.ci/fuzz-smoke`) found or were seeded with,
//! replayed through the same calls and checks as the targets, under `cargo test`.
//!
//! Every file `tests/data/fuzz/TARGET-NAME` is an input of fuzz target `TARGET`
//! (`fuzz/fuzz_targets/TARGET.rs`), and every file in `fuzz/seeds/TARGET/` is a hand-written
//! seed of it; the XML targets also replay the bad-input corpus they are seeded with. Each must run without a panic and keep the target's checks: a failed load
//! returns at least one error, every diagnostic span is 1-based and inside its file, every
//! value the value parsers accept is finite, and an excitation table evaluates to a value in
//! [0, 1] everywhere. Inputs of a bug that is not fixed yet are listed in
//! `tests/data/fuzz/KNOWN_BUGS` (which `.ci/fuzz-smoke` also reads) and have their own
//! `#[ignore]`d test here.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use musclesim::compile::{compile, compile_urdf, LoadOptions, TextSource};
use musclesim::diagnostics::Diagnostics;
use musclesim::protocol::prepare;
use musclesim::simulate::ExcitationFn;
use musclesim::spec::protocols;
use musclesim::values::{
    parse_assignment, parse_excitation_csv, parse_joint_list, parse_value, parse_vector3,
};
use nalgebra::Vector3;

const ANKLE_URDF: &str = include_str!("../../models/thelen2003/ankle.urdf");
const MUSCLES_XML: &str = include_str!("../../models/thelen2003/muscles.xml");
const NAMES: &[&str] = &["knee_r", "ankle_r", "subtalar_r", "hüfte"];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The regression inputs that still fail: the names in `tests/data/fuzz/KNOWN_BUGS`.
fn known_bugs() -> Vec<String> {
    std::fs::read_to_string(root().join("tests/data/fuzz/KNOWN_BUGS"))
        .unwrap_or_default()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(str::to_string)
        .collect()
}

/// The regression inputs and hand-written seeds of `target`, sorted, without the known bugs.
fn inputs(target: &str) -> Vec<PathBuf> {
    let known = known_bugs();
    let mut v = Vec::new();
    let prefix = format!("{target}-");
    if let Ok(dir) = std::fs::read_dir(root().join("tests/data/fuzz")) {
        for e in dir.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with(&prefix) && !known.contains(&name) {
                v.push(e.path());
            }
        }
    }
    if let Ok(dir) = std::fs::read_dir(root().join("fuzz/seeds").join(target)) {
        v.extend(dir.flatten().map(|e| e.path()));
    }
    let corpus = match target {
        "urdf" => Some(("tests/data/urdf_bad", "urdf")),
        "muscles" => Some(("tests/data/muscles_bad", "xml")),
        "protocols" => Some(("tests/data/protocols_bad", "xml")),
        _ => None,
    };
    if let Some((dir, ext)) = corpus {
        if let Ok(dir) = std::fs::read_dir(root().join(dir)) {
            v.extend(
                dir.flatten()
                    .map(|e| e.path())
                    .filter(|p| p.extension().is_some_and(|e| e == ext)),
            );
        }
    }
    v.sort();
    v
}

fn source(name: &str, text: &str) -> TextSource {
    TextSource {
        name: name.to_string(),
        text: text.to_string(),
    }
}

/// The span contract of `check_diagnostics` in `fuzz/src/lib.rs`.
fn check_diagnostics(d: &Diagnostics, texts: &[(&str, &str)]) {
    for diag in d.iter() {
        assert!(!diag.to_string().is_empty(), "empty diagnostic {diag:?}");
        if let Some(s) = &diag.span {
            assert!(s.line >= 1 && s.column >= 1, "not 1-based: {diag:?}");
            if let Some((_, text)) = texts.iter().find(|(n, _)| *n == s.file.as_ref()) {
                assert!(s.offset <= text.len(), "offset past the end: {diag:?}");
            }
        }
    }
}

/// A load result: errors on failure, the span contract either way.
fn check_load<T>(r: &Result<(T, Diagnostics), Diagnostics>, texts: &[(&str, &str)]) {
    match r {
        Ok((_, w)) => check_diagnostics(w, texts),
        Err(d) => {
            assert!(d.has_errors(), "failed without an error: {d:?}");
            check_diagnostics(d, texts);
        }
    }
}

fn urdf_case(text: &str) {
    let texts = [("ankle.urdf", text), ("muscles.xml", MUSCLES_XML)];
    let urdf = source("ankle.urdf", text);
    check_load(&compile_urdf(&urdf, Vector3::new(0.0, 0.0, -9.81)), &texts);
    let muscles = source("muscles.xml", MUSCLES_XML);
    check_load(&compile(&urdf, &muscles, &LoadOptions::default()), &texts);
}

fn muscles_case(text: &str) {
    let texts = [("ankle.urdf", ANKLE_URDF), ("muscles.xml", text)];
    let urdf = source("ankle.urdf", ANKLE_URDF);
    let muscles = source("muscles.xml", text);
    check_load(&compile(&urdf, &muscles, &LoadOptions::default()), &texts);
}

fn protocols_case(text: &str) {
    let (model, _) = compile(
        &source("ankle.urdf", ANKLE_URDF),
        &source("muscles.xml", MUSCLES_XML),
        &LoadOptions::default(),
    )
    .expect("the shipped model compiles");
    let texts = [("protocols.xml", text)];
    let parsed = protocols::parse("protocols.xml", text);
    check_load(&parsed, &texts);
    if let Ok((file, _)) = parsed {
        check_load(&prepare(&model, &file), &texts);
    }
}

fn values_case(text: &str) {
    if let Ok(q) = parse_joint_list(Some(text), NAMES, "--q") {
        assert_eq!(q.len(), NAMES.len());
        assert!(q.iter().all(|x| x.is_finite()), "{text:?} -> {q:?}");
    }
    if let Ok((_, v)) = parse_assignment(text, "--set") {
        assert!(v.is_finite(), "{text:?} -> {v}");
    }
    if let Ok(v) = parse_value(text, "--angle") {
        assert!(v.is_finite(), "{text:?} -> {v}");
    }
    if let Ok(g) = parse_vector3(text, "--gravity") {
        assert!(g.iter().all(|x| x.is_finite()), "{text:?} -> {g:?}");
    }
}

fn excitation_csv_case(text: &str) {
    let Ok(table) = parse_excitation_csv(text, "excitation.csv") else {
        return;
    };
    let (t, u) = (&table.t, &table.u);
    let f = ExcitationFn::Table {
        t: t.clone(),
        u: u.clone(),
    };
    assert!(!t.is_empty() && t.len() == u.len());
    assert!(
        t.windows(2).all(|w| w[0] < w[1]),
        "times not increasing: {t:?}"
    );
    assert!(u.iter().all(|x| (0.0..=1.0).contains(x)), "{u:?}");
    let mut probes = vec![f64::NEG_INFINITY, f64::MIN, 0.0, f64::MAX, f64::INFINITY];
    for w in t.windows(2) {
        for a in [0.1, 0.5, 0.9] {
            probes.push(w[0] * (1.0 - a) + w[1] * a);
        }
    }
    probes.extend(t.iter().copied());
    for p in probes {
        let v = f.value(p);
        assert!((0.0..=1.0).contains(&v), "value({p}) = {v} for {t:?} {u:?}");
    }
}

/// The `motion` target: the first byte picks CSV (`c`) or storage; a parsed series is long
/// enough, increasing and finite, and its spline is finite at and between the samples.
fn motion_case(text: &str) {
    use musclesim::simulate::Motion;
    use musclesim::spec::motion::{parse_motion, MotionFormat, MIN_ROWS, MIN_TIME_STEP};
    let (format, body) = match text.strip_prefix('c') {
        Some(rest) => (MotionFormat::Csv, rest),
        None => (MotionFormat::Storage, text.get(1..).unwrap_or("")),
    };
    let columns = ["q".to_string(), "q_deg".to_string()];
    let s = match parse_motion(body, "motion", format, &columns) {
        Ok(s) => s,
        Err(e) => {
            assert!(e.has_errors());
            return;
        }
    };
    assert!(s.t.len() >= MIN_ROWS && s.t.len() == s.values.len());
    assert!(s.t.windows(2).all(|w| w[1] - w[0] >= MIN_TIME_STEP));
    let m = Motion::spline(&s.t, &s.values).expect("a valid series makes a spline");
    let mids = s.t.windows(2).map(|w| 0.5 * (w[0] + w[1]));
    for p in s.t.iter().copied().chain(mids) {
        let (q, v, a) = m.at(p);
        assert!(
            q.is_finite() && v.is_finite() && a.is_finite(),
            "at {p}: {q} {v} {a}"
        );
    }
}

/// Run `case` on every input of `target`; fail naming each input that panicked.
fn replay(target: &str, case: fn(&str)) {
    let files = inputs(target);
    assert!(!files.is_empty(), "no inputs for fuzz target {target}");
    let mut failed = Vec::new();
    for f in &files {
        let bytes = std::fs::read(f).expect("readable input");
        // The targets skip invalid UTF-8.
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue;
        };
        if catch_unwind(AssertUnwindSafe(|| case(text))).is_err() {
            failed.push(f.display().to_string());
        }
    }
    assert!(
        failed.is_empty(),
        "inputs of `{target}` that fail: {failed:#?}"
    );
}

#[test]
fn urdf_inputs_keep_the_target_checks() {
    replay("urdf", urdf_case);
}

#[test]
fn muscles_inputs_keep_the_target_checks() {
    replay("muscles", muscles_case);
}

#[test]
fn protocols_inputs_keep_the_target_checks() {
    replay("protocols", protocols_case);
}

#[test]
fn values_inputs_keep_the_target_checks() {
    replay("values", values_case);
}

#[test]
fn motion_inputs_keep_the_target_checks() {
    replay("motion", motion_case);
}

#[test]
fn excitation_csv_inputs_keep_the_target_checks() {
    replay("excitation_csv", excitation_csv_case);
}

fn data_text(name: &str) -> String {
    std::fs::read_to_string(root().join("tests/data/fuzz").join(name)).expect("readable input")
}

#[test]
fn known_bugs_name_existing_inputs() {
    for name in known_bugs() {
        assert!(
            root().join("tests/data/fuzz").join(&name).is_file(),
            "tests/data/fuzz/KNOWN_BUGS names a missing file `{name}`"
        );
    }
}

/// Regression: the table `-1e308,0` / `1.7e308,1` parsed, and `ExcitationFn::value` at
/// t = 1.43e308 computed `(t - t0) / (t1 - t0)` = inf / inf = NaN (an excitation outside [0, 1]
/// that would reach the activation dynamics). Found by reading the interpolation and confirmed
/// with the `excitation_csv` target's checks. Fixed: the interpolation works on halved
/// differences, which cannot overflow.
#[test]
fn excitation_table_with_overflowing_interval_stays_in_range() {
    let text = data_text("excitation_csv-overflowing_interval.csv");
    match parse_excitation_csv(&text, "excitation.csv") {
        // Rejecting the table is a fix too.
        Err(e) => assert!(e.to_string().contains("excitation.csv"), "{e}"),
        Ok(table) => {
            let f = ExcitationFn::Table {
                t: table.t,
                u: table.u,
            };
            let t = -1e308 * 0.1 + 1.7e308 * 0.9;
            let v = f.value(t);
            assert!((0.0..=1.0).contains(&v), "value({t}) = {v}");
            excitation_csv_case(&text);
        }
    }
}

/// The `output_paths` target's scenario, included from the fuzz crate so that both run the
/// same checks.
#[path = "../../fuzz/src/output_scenario.rs"]
mod output_scenario;

/// Every pre-existing state x every writer, with the hostile names (and the seeds of
/// `fuzz/seeds/output_paths/` and `tests/data/fuzz/output_paths-*`): no write outside the
/// output folder, nothing of the user's changed, no staging entry left.
#[test]
fn output_paths_scenarios_keep_the_output_rules() {
    use output_scenario::{check, Scenario};
    let sandbox = std::env::temp_dir().join(format!("musclesim-it-out-{}", std::process::id()));
    let hostile: &[&[u8]] = &[
        b"x/../../../../victim_data",
        b"../../../../escaped_twitch/twitch.df.csv",
        b"/tmp/absolute.csv",
        b"ok.csv",
        b"series/YM/twitch.df.csv",
        b".",
        b"..",
        b"",
        b"a\0b",
        b"name\nwith newline",
        b".musclesim-results",
        b"thesis.tex",
        b"trailing/",
        b"sub/./x.csv",
    ];
    let mut n = 0;
    for head in 0u8..21 {
        // Each head byte, with the hostile names eight at a time (the decoder keeps eight).
        for chunk in [0, 8] {
            let mut data = vec![head];
            let parts: Vec<&[u8]> = hostile.iter().skip(chunk).take(8).copied().collect();
            data.extend(parts.join(&0xFF));
            check(&Scenario::from_bytes(&data), &sandbox);
            n += 1;
        }
    }
    for f in inputs("output_paths") {
        check(&Scenario::from_bytes(&std::fs::read(&f).unwrap()), &sandbox);
        n += 1;
    }
    assert!(n >= 42 + 21, "{n} scenarios");
}
