//! The bad-input corpus of the muscle and protocol files.
//!
//! Every `X.xml` in `tests/data/muscles_bad/` must fail to load with
//! `compile::load_files(X.xml, None, &LoadOptions::default())`; every `X.xml` in
//! `tests/data/protocols_bad/` (except the shared `muscles.xml`) must fail in
//! `spec::protocols::parse` or, once parsed, in `protocol::prepare` against the model of the
//! muscle file it names. Each file tests one failure mode, derived from the shipped
//! `models/thelen2003/` files so that the rest is valid.
//!
//! The sibling `X.expected` lists the diagnostics (errors and warnings) in the order the
//! library reports them, one a line:
//!
//! ```text
//! # what the file tests
//! code line column [text]
//! ```
//!
//! `line` and `column` are 1-based (`0 0` for a diagnostic without a place). The optional
//! `text` after the column must occur in the rendered diagnostic (its `Display` followed by
//! ` = hint`), for example `did you mean \`soleus\`?`. Lines starting with `#` are comments,
//! except `# current: ...` lines, which record what the library does today for a case in
//! [`KNOWN_BUGS`] (`code line column`, or `loaded` when the file loads, or `panic`); a
//! `# KNOWN BUG:` line says what is wrong.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use musclesim::compile::{load_files, LoadError, LoadOptions};
use musclesim::diagnostics::Diagnostic;
use musclesim::protocol::prepare;
use musclesim::spec::{motion, protocols};
use musclesim::studies::{StudyError, StudyModel};
use musclesim::subject::SubjectRequest;

/// Cases whose `.expected` states the correct behaviour but where the library does something
/// else today. For these the test asserts the `# current:` lines instead (and that the correct
/// expectations still fail, so a fix is noticed), and prints a note. Remove a name when its bug
/// is fixed. Each `.expected` says what is wrong in its `# KNOWN BUG:` line.
const KNOWN_BUGS: &[&str] = &["protocols_bad/malformed_xml.xml"];

fn data(dir: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(dir)
}

/// The cases of a corpus folder (`.xml`, or for `motion_bad` `.mot`, `.sto` and `.csv`),
/// sorted, without the files named in `skip`.
fn cases(dir: &str, skip: &[&str]) -> Vec<PathBuf> {
    let exts: &[&str] = if dir == "motion_bad" {
        &["mot", "sto", "csv"]
    } else {
        &["xml"]
    };
    let mut v: Vec<PathBuf> = std::fs::read_dir(data(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| exts.iter().any(|x| e == *x)))
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            !skip.contains(&name.as_ref())
        })
        .collect();
    v.sort();
    v
}

/// What one case produced: `code line column` items (plus `loaded` or `panic`) and the
/// diagnostics behind them.
#[derive(Default)]
struct Got {
    items: Vec<String>,
    diags: Vec<Diagnostic>,
    panic: Option<String>,
}

impl Got {
    fn add(&mut self, diags: impl IntoIterator<Item = Diagnostic>) {
        for d in diags {
            let (l, c) = d
                .span
                .as_ref()
                .map(|s| (s.line, s.column))
                .unwrap_or((0, 0));
            self.items.push(format!("{} {l} {c}", d.code));
            self.diags.push(d);
        }
    }

    fn loaded(&mut self) {
        self.items.push("loaded".into());
    }

    fn from_panic(p: Box<dyn std::any::Any + Send>) -> Got {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "(no message)".into());
        Got {
            items: vec!["panic".into()],
            diags: Vec::new(),
            panic: Some(msg),
        }
    }

    /// Each diagnostic with its source line, a caret under the column, and its hint.
    fn render(&self) -> String {
        let mut out = String::new();
        for d in &self.diags {
            out.push_str(&format!("  {d}\n"));
            if let Some(s) = &d.span {
                let line = std::fs::read_to_string(&*s.file)
                    .ok()
                    .and_then(|t| t.lines().nth(s.line as usize - 1).map(str::to_string))
                    .unwrap_or_default();
                out.push_str(&format!(
                    "    | {line}\n    | {}^\n",
                    " ".repeat(s.column.saturating_sub(1) as usize)
                ));
            }
            if let Some(h) = &d.hint {
                out.push_str(&format!("    = {h}\n"));
            }
        }
        if let Some(p) = &self.panic {
            out.push_str(&format!("  PANIC: {p}\n"));
        }
        out
    }
}

/// The text a `.expected` line's trailing `text` is looked for in.
fn rendered(d: &Diagnostic) -> String {
    match &d.hint {
        Some(h) => format!("{d} = {h}"),
        None => d.to_string(),
    }
}

/// A parsed `.expected` file.
struct Expected {
    header: bool,
    items: Vec<String>,
    /// (index into items, text that must occur in that diagnostic).
    texts: Vec<(usize, String)>,
    current: Vec<String>,
    /// What is wrong, for a known bug.
    bug: String,
}

fn read_expected(path: &Path) -> Expected {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: cannot read: {e}", path.display()));
    let mut e = Expected {
        header: text.starts_with('#'),
        items: Vec::new(),
        texts: Vec::new(),
        current: Vec::new(),
        bug: String::new(),
    };
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if let Some(c) = line.strip_prefix("# current:") {
            e.current
                .push(c.split_whitespace().collect::<Vec<_>>().join(" "));
        } else if let Some(b) = line.strip_prefix("# KNOWN BUG:") {
            e.bug = b.trim().to_string();
        } else if line.starts_with('#') {
            continue;
        } else {
            let mut parts = line.splitn(4, char::is_whitespace);
            let head: Vec<&str> = parts.by_ref().take(3).collect();
            let rest = parts.next().map(str::trim).unwrap_or("");
            if !rest.is_empty() {
                e.texts.push((e.items.len(), rest.to_string()));
            }
            e.items.push(head.join(" "));
        }
    }
    e
}

/// Whether `got` matches `exp` exactly; the reasons when not.
fn compare(got: &Got, exp: &Expected) -> Result<(), String> {
    let mut why = String::new();
    if got.items != exp.items {
        why.push_str("  the code/line/column lists differ\n");
    }
    for (i, t) in &exp.texts {
        match got.diags.get(*i) {
            Some(d) if rendered(d).contains(t.as_str()) => {}
            Some(d) => why.push_str(&format!(
                "  diagnostic {} does not contain `{t}`: {}\n",
                i + 1,
                rendered(d)
            )),
            None => why.push_str(&format!("  no diagnostic {} to contain `{t}`\n", i + 1)),
        }
    }
    if why.is_empty() {
        Ok(())
    } else {
        Err(why)
    }
}

/// Check every case of a corpus with `run`; panics with a full report of every mismatch.
fn check_corpus(dir: &str, skip: &[&str], min: usize, run: fn(&Path) -> Got) {
    let files = cases(dir, skip);
    assert!(
        files.len() >= min,
        "{dir} has {} cases, fewer than {min}",
        files.len()
    );
    let mut failures = String::new();
    let mut notes = String::new();
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let exp = read_expected(&path.with_extension("expected"));
        let got = run(path);
        let show = |why: &str| {
            format!(
                "{}:\n{why}  expected {:?}\n  current  {:?}\n  got      {:?}\n{}\n",
                path.display(),
                exp.items,
                exp.current,
                got.items,
                got.render()
            )
        };
        if !exp.header {
            failures.push_str(&show("  the .expected file has no `#` header line\n"));
            continue;
        }
        if exp.items.is_empty() || exp.items.iter().any(|i| i == "loaded") {
            failures.push_str(&show("  a bad file must expect at least one error\n"));
            continue;
        }
        let verdict = compare(&got, &exp);
        if KNOWN_BUGS.contains(&format!("{dir}/{name}").as_str()) {
            if exp.current.is_empty() || exp.bug.is_empty() {
                failures.push_str(&show(
                    "  known bug without `# KNOWN BUG:` and `# current:` lines\n",
                ));
            } else if got.items != exp.current {
                failures.push_str(&show("  known bug: the current output changed\n"));
            } else if verdict.is_ok() {
                failures.push_str(&show(
                    "  known bug now gives the expected output: remove it from KNOWN_BUGS\n",
                ));
            } else {
                notes.push_str(&format!(
                    "note: known bug {dir}/{name}: {}\n  expected {:?}, got {:?}\n",
                    exp.bug, exp.items, got.items
                ));
            }
        } else if let Err(why) = verdict {
            failures.push_str(&show(&why));
        }
    }
    for k in KNOWN_BUGS {
        if !data(k).exists() {
            failures.push_str(&format!("KNOWN_BUGS names `{k}`, which does not exist\n"));
        }
    }
    eprint!("{notes}");
    assert!(failures.is_empty(), "\n{failures}");
}

fn catching(f: impl FnOnce() -> Got) -> Got {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(Got::from_panic)
}

fn run_muscles(path: &Path) -> Got {
    catching(|| {
        let mut got = Got::default();
        match load_files(path, None, &LoadOptions::default()) {
            Ok((_, warnings)) => {
                got.add(warnings.0);
                got.loaded();
            }
            Err(LoadError::Invalid(d)) => got.add(d.0),
            Err(LoadError::Io(d)) => got.add([d]),
        }
        got
    })
}

fn run_protocols(path: &Path) -> Got {
    let text = std::fs::read_to_string(path).unwrap();
    let name = path.display().to_string();
    catching(|| {
        let mut got = Got::default();
        let file = match protocols::parse(&name, &text) {
            Ok((f, warnings)) => {
                got.add(warnings.0);
                f
            }
            Err(d) => {
                got.add(d.0);
                return got;
            }
        };
        let muscles = path.parent().unwrap().join(&file.muscles.value);
        let model = match load_files(&muscles, None, &LoadOptions::default()) {
            Ok((m, warnings)) => {
                got.add(warnings.0);
                m
            }
            Err(LoadError::Invalid(d)) => {
                got.add(d.0);
                return got;
            }
            Err(LoadError::Io(d)) => {
                got.add([d]);
                return got;
            }
        };
        match prepare(&model, &file) {
            Ok((_, warnings)) => {
                got.add(warnings.0);
                got.loaded();
            }
            Err(d) => got.add(d.0),
        }
        got
    })
}

#[test]
fn bad_muscle_files_give_the_expected_diagnostics() {
    check_corpus("muscles_bad", &[], 30, run_muscles);
}

/// A study file must fail to load ([`StudyModel::load`]) or, for a cohort, to draw its
/// subjects (a value refused on every redraw).
fn run_study(path: &Path) -> Got {
    catching(|| {
        let mut got = Got::default();
        match StudyModel::load(&musclesim::spec::Sources::new(), path) {
            Ok((m, warnings)) => {
                got.add(warnings.0);
                let drawn = match m.study.cohort.as_ref() {
                    Some(c) => musclesim::studies::cohort::check_draws(c, 0..c.subjects),
                    None => Ok(()),
                };
                match drawn {
                    Ok(()) => got.loaded(),
                    Err(StudyError::Invalid(d)) => got.add(d.0),
                    Err(e) => got.items.push(format!("failed: {e}")),
                }
            }
            Err(StudyError::Invalid(d)) => got.add(d.0),
            Err(StudyError::Io(d)) => got.add([d]),
            Err(StudyError::Failed(m)) => got.items.push(format!("failed: {m}")),
        }
        got
    })
}

#[test]
fn bad_study_files_give_the_expected_diagnostics() {
    check_corpus("study_bad", &[], 20, run_study);
}

/// A recorded motion of `tests/data/motion_bad/` read as `simulate --prescribe
/// ankle_r=FILE --t-end 0.5` reads it (the column `ankle_r`, for CSV also `ankle_r_deg`) must
/// fail in `spec::motion::parse_motion` or in its range check.
fn run_motion(path: &Path) -> Got {
    let text = std::fs::read_to_string(path).unwrap();
    let name = path.display().to_string();
    catching(|| {
        let mut got = Got::default();
        let format = motion::MotionFormat::of_path(path).expect("a motion file");
        let candidates = ["ankle_r".to_string(), "ankle_r_deg".to_string()];
        let n = if format == motion::MotionFormat::Csv {
            2
        } else {
            1
        };
        match motion::parse_motion(&text, &name, format, &candidates[..n]) {
            Ok(series) => match series.check_covers(0.5, "the simulation (--t-end)") {
                Ok(()) => got.loaded(),
                Err(d) => got.add([d]),
            },
            Err(d) => got.add(d.0),
        }
        got
    })
}

#[test]
fn bad_motion_files_give_the_expected_diagnostics() {
    check_corpus("motion_bad", &[], 15, run_motion);
}

#[test]
fn bad_protocol_files_give_the_expected_diagnostics() {
    check_corpus(
        "protocols_bad",
        &["muscles.xml", "muscles_groups.xml"],
        10,
        run_protocols,
    );
}

fn shipped() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models/thelen2003")
}

fn load_shipped(options: &LoadOptions) -> musclesim::model::Model {
    match load_files(&shipped().join("muscles.xml"), None, options) {
        Ok((m, warnings)) => {
            assert!(warnings.is_empty(), "{warnings}");
            m
        }
        Err(e) => panic!("the shipped model does not load ({options:?}):\n{e}"),
    }
}

#[test]
fn shipped_model_and_protocols_load_without_diagnostics() {
    let model = load_shipped(&LoadOptions::default());
    assert_eq!(
        model.muscle_names(),
        [
            "dorsiflexors",
            "soleus",
            "gastrocnemius",
            "other_plantarflexors"
        ]
    );
    let path = shipped().join("protocols.xml");
    let text = std::fs::read_to_string(&path).unwrap();
    let (file, warnings) = protocols::parse(&path.display().to_string(), &text)
        .unwrap_or_else(|d| panic!("protocols.xml:\n{d}"));
    assert!(warnings.is_empty(), "{warnings}");
    assert_eq!(file.muscles.value, "muscles.xml");
    let (study, warnings) = prepare(&model, &file).unwrap_or_else(|d| panic!("prepare:\n{d}"));
    assert!(warnings.is_empty(), "{warnings}");
    assert_eq!(study.directions.len(), 2);
    assert_eq!(study.holds.len(), 1);
    // Every subject and variant of the file builds too.
    for (age, sex) in [
        ("young", "male"),
        ("young", "female"),
        ("old", "male"),
        ("old", "female"),
    ] {
        for variant in [None, Some("none"), Some("literal"), Some("opensim")] {
            load_shipped(&LoadOptions {
                subject: SubjectRequest::new(age, sex),
                variant: variant.map(str::to_string),
                ..Default::default()
            });
        }
    }
}

/// The protocol corpus' own muscle file is the shipped one with the URDF beside it.
#[test]
fn protocol_corpus_model_loads() {
    let (m, warnings) = load_files(
        &data("protocols_bad").join("muscles.xml"),
        None,
        &LoadOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.is_empty(), "{warnings}");
    assert_eq!(m.muscles.len(), 4);
}

/// The errors of a load of the shipped model with `subject`; fails if it loads.
fn subject_errors(subject: SubjectRequest) -> Vec<Diagnostic> {
    let options = LoadOptions {
        subject: subject.clone(),
        ..Default::default()
    };
    match load_files(&shipped().join("muscles.xml"), None, &options) {
        Ok(_) => panic!("{subject:?} loaded"),
        Err(LoadError::Io(d)) => panic!("{subject:?}: {d}"),
        Err(LoadError::Invalid(d)) => d.0,
    }
}

#[test]
fn undefined_age_group_names_the_defined_ones() {
    let d = subject_errors(SubjectRequest::new("middle", "male"));
    assert_eq!(d.len(), 1, "{d:?}");
    assert_eq!(d[0].code, "unknown-group");
    assert!(d[0].is_error());
    let shown = d[0].to_string();
    assert!(shown.contains("age group `middle`"), "{shown}");
    assert!(
        shown.contains("`young`") && shown.contains("`old`"),
        "{shown}"
    );
    assert_eq!(d[0].hint, None);
    // A near miss gets a hint.
    let d = subject_errors(SubjectRequest::new("yung", "male"));
    assert_eq!(d[0].code, "unknown-group");
    assert_eq!(d[0].hint.as_deref(), Some("did you mean `young`?"));
}

#[test]
fn undefined_sex_names_the_defined_ones() {
    let d = subject_errors(SubjectRequest::new("old", "femal"));
    assert_eq!(d.len(), 1, "{d:?}");
    assert_eq!(d[0].code, "unknown-group");
    let shown = d[0].to_string();
    assert!(shown.contains("sex `femal`"), "{shown}");
    assert!(
        shown.contains("`male`") && shown.contains("`female`"),
        "{shown}"
    );
    assert_eq!(d[0].hint.as_deref(), Some("did you mean `female`?"));
}

#[test]
fn undefined_age_and_sex_are_both_reported() {
    let d = subject_errors(SubjectRequest::new("middle", "other"));
    let codes: Vec<&str> = d.iter().map(|x| x.code).collect();
    assert_eq!(codes, ["unknown-group", "unknown-group"]);
    assert!(d[0].to_string().contains("`middle`"));
    assert!(d[1].to_string().contains("`other`"));
}

#[test]
fn non_positive_or_non_finite_height_is_refused() {
    for h in [0.0, -1.75, f64::NAN, f64::INFINITY] {
        let d = subject_errors(SubjectRequest {
            height: Some(h),
            ..Default::default()
        });
        assert_eq!(d.len(), 1, "height {h}: {d:?}");
        assert_eq!(d[0].code, "bad-height", "height {h}");
        assert!(d[0].to_string().contains("height"), "{}", d[0]);
    }
}

#[test]
fn non_positive_mass_is_refused() {
    for m in [0.0, -70.0, f64::NAN] {
        let d = subject_errors(SubjectRequest {
            mass: Some(m),
            ..Default::default()
        });
        assert_eq!(d.len(), 1, "mass {m}: {d:?}");
        assert_eq!(d[0].code, "bad-mass", "mass {m}");
    }
}

/// Hold and test angles outside the URDF limits load with an `outside-limits` warning each,
/// positioned at the angle (c2efe07 said nothing).
#[test]
fn angles_outside_the_urdf_limits_are_warnings() {
    let dir = data("protocols_bad");
    let text = std::fs::read_to_string(dir.join("hold_unknown_joint.xml"))
        .unwrap()
        .replace(
            r#"<hold joint="knee_l" angle_deg="-20"/>"#,
            r#"<hold joint="knee_r" angle_deg="30"/>"#,
        )
        .replace(
            r#"<test direction="pf" angle_deg="5"/>"#,
            r#"<test direction="pf" angle_deg="100"/>"#,
        )
        .replace(r#"to_deg="-45""#, r#"to_deg="-95""#);
    let name = dir.join("limits.xml").display().to_string();
    let (file, w) = protocols::parse(&name, &text).expect("parses");
    assert!(w.is_empty(), "{w}");
    let (model, _) =
        load_files(&dir.join("muscles.xml"), None, &LoadOptions::default()).expect("loads");
    let (_, w) = prepare(&model, &file).expect("prepares: limits are warnings");
    // A test at 100 deg of dorsiflexion is past where every ankle muscle's moment arm changes
    // sign (69-81 deg): the sign rule warns at pf's `<direction>` (line 7), once per muscle.
    let signs: Vec<(u32, u32)> = w
        .iter()
        .filter(|d| d.code == "sign-change")
        .map(|d| d.span.as_ref().map_or((0, 0), |s| (s.line, s.column)))
        .collect();
    assert_eq!(signs, [(7, 3); 4], "{w}");
    let got: Vec<(&str, u32, u32)> = w
        .iter()
        .filter(|d| d.code != "sign-change")
        .map(|d| {
            let s = d.span.as_ref().unwrap();
            (d.code, s.line, s.column)
        })
        .collect();
    assert_eq!(
        got,
        [
            ("outside-limits", 5, 35),
            ("outside-limits", 10, 37),
            ("outside-limits", 14, 3),
        ],
        "{w}"
    );
    assert!(w.iter().all(|d| !d.is_error()));
    let all = w.to_string();
    assert!(
        all.contains("hold 30 deg of joint `knee_r` is outside its URDF limits [-120, 10] deg"),
        "{all}"
    );
    assert!(
        all.contains("test angle 100 deg of joint `ankle_r`"),
        "{all}"
    );
}
