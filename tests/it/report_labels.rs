//! Everything the report says about the joint and the paper comes from the model's files
//! (issue 12 item 7): the shipped model with its joint, directions, labels and paper words
//! renamed (an "elbow" with "extension" and "flexion") gives a results folder in which no
//! ankle, dorsiflexion or plantarflexion word, and no `df`/`pf` key, appears.

use std::path::{Path, PathBuf};

use musclesim::report;
use musclesim::reproduce::{self, ModelFiles, ReproduceOptions};

/// Word pairs replaced in every file of the model (longest first where one contains another).
const WORDS: &[(&str, &str)] = &[
    ("dorsiflexion", "extension"),
    ("Dorsiflexion", "Extension"),
    ("plantarflexion", "flexion"),
    ("Plantarflexion", "Flexion"),
    ("dorsiflexor", "extensor"),
    ("Dorsiflexor", "Extensor"),
    ("plantarflexor", "flexor"),
    ("Plantarflexor", "Flexor"),
    ("ankle", "elbow"),
    ("Ankle", "Elbow"),
    ("ANKLE", "ELBOW"),
];

/// Short tokens replaced where they stand alone (between characters that are not letters or
/// digits: `twitch.df`, `T3_DF_CT`, `(10 deg PF)`).
const TOKENS: &[(&str, &str)] = &[("df", "ex"), ("pf", "fl"), ("DF", "EX"), ("PF", "FL")];

fn is_word_char(c: Option<char>) -> bool {
    c.is_some_and(|c| c.is_ascii_alphanumeric())
}

/// `text` with `token` replaced by `by` wherever it stands alone.
fn replace_token(text: &str, token: &str, by: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find(token) {
        let before = if i > 0 {
            rest[..i].chars().last()
        } else {
            out.chars().last()
        };
        let after = rest[i + token.len()..].chars().next();
        out.push_str(&rest[..i]);
        if is_word_char(before) || is_word_char(after) {
            out.push_str(token);
        } else {
            out.push_str(by);
        }
        rest = &rest[i + token.len()..];
    }
    out.push_str(rest);
    out
}

fn renamed(text: &str) -> String {
    let mut s = text.to_string();
    for (a, b) in WORDS {
        s = s.replace(a, b);
    }
    for (a, b) in TOKENS {
        s = replace_token(&s, a, b);
    }
    s
}

/// The ankle words found in `text` (case-insensitive), with some context.
fn ankle_words(text: &str) -> Vec<String> {
    let lower = text.to_lowercase();
    let mut found = Vec::new();
    for w in ["ankle", "dorsi", "plantar"] {
        if let Some(i) = lower.find(w) {
            let s = lower[i.saturating_sub(30)..(i + 30).min(lower.len())].to_string();
            found.push(format!("`{w}` in ...{s}..."));
        }
    }
    for t in ["df", "pf"] {
        if replace_token(&lower, t, "##") != lower {
            found.push(format!("token `{t}`"));
        }
    }
    found
}

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files_under(&p, out);
        } else {
            out.push(p);
        }
    }
}

#[test]
fn a_model_whose_joint_is_not_an_ankle_gets_no_ankle_words() {
    let shipped = ModelFiles::embedded();
    // The finder finds what it must: the shipped files are full of ankle words.
    assert!(!ankle_words(&shipped.protocols.text).is_empty());
    assert!(ankle_words(&renamed(&shipped.protocols.text)).is_empty());
    assert_eq!(
        renamed("twitch.df T3_DF_CT pdf dfx"),
        "twitch.ex T3_EX_CT pdf dfx"
    );
    let model = std::env::temp_dir().join(format!("musclesim-elbow-{}", std::process::id()));
    std::fs::create_dir_all(&model).unwrap();
    for (name, s) in [
        ("elbow.urdf", &shipped.urdf),
        ("muscles.xml", &shipped.muscles),
        ("protocols.xml", &shipped.protocols),
        ("paper.toml", shipped.paper.as_ref().unwrap()),
    ] {
        std::fs::write(model.join(name), renamed(&s.text)).unwrap();
    }
    let files = ModelFiles::from_dir(&model).expect("the renamed model loads");
    let opts = ReproduceOptions {
        only_variant: Some("best-fit".into()),
        skip_choices: true,
        parallel: true,
        ..Default::default()
    };
    let rep = reproduce::reproduce(&files, &opts).expect("the renamed model reproduces");
    let dir = std::env::temp_dir().join(format!("musclesim-report-labels-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    report::write_results(&rep, &dir, &[]).expect("results written");
    let mut paths = Vec::new();
    files_under(&dir, &mut paths);
    let mut problems = Vec::new();
    let mut texts = String::new();
    for p in &paths {
        let rel = p.strip_prefix(&dir).unwrap().display().to_string();
        for w in ankle_words(&rel) {
            problems.push(format!("file name {rel}: {w}"));
        }
        // PNGs are not text; their words are the SVGs'.
        let Ok(text) = std::fs::read_to_string(p) else {
            continue;
        };
        for w in ankle_words(&text) {
            problems.push(format!("{rel}: {w}"));
        }
        texts.push_str(&text);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&model);
    assert!(paths.len() > 20, "{} files", paths.len());
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    // The labels came from the files: the joint's and the directions'.
    for label in [
        "elbow angle (deg, + = extension)",
        "net elbow torque",
        "flexion (twitch)",
    ] {
        assert!(texts.contains(label), "no `{label}` in the results");
    }
}
