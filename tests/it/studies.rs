//! The study commands (issue 17): `cohort`, `merge` (and their shard rules).

use std::path::{Path, PathBuf};

use crate::cli::{root, run, text};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("musclesim-studies-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every file of a folder, name and bytes, sorted.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().to_string(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

const COHORT: &str = "examples/studies/cohort.xml";

fn shards(dir: &Path, n: u32) -> Vec<PathBuf> {
    (0..n)
        .map(|i| {
            let d = dir.join(format!("shard{i}"));
            let o = run(&[
                "cohort",
                COHORT,
                "--out",
                s(&d),
                "--shard",
                &format!("{i}/{n}"),
                "--quiet",
            ]);
            assert!(o.status.success(), "{}", text(&o));
            d
        })
        .collect()
}

#[test]
fn cohort_in_three_shards_merges_to_the_bytes_of_one_run() {
    let dir = tmp("bytes");
    let one = dir.join("one");
    let o = run(&["cohort", COHORT, "--out", s(&one), "--quiet", "--jobs", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    let parts = shards(&dir, 3);
    let merged = dir.join("merged");
    // Any order of the shard folders.
    let o = run(&[
        "merge",
        s(&parts[2]),
        s(&parts[0]),
        s(&parts[1]),
        "--out",
        s(&merged),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let (a, b) = (files(&one), files(&merged));
    let names: Vec<&str> = a.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            ".musclesim-files",
            "fig_outcomes.png",
            "fig_outcomes.svg",
            "report.md",
            "study.json",
            "subjects.csv",
            "summary.csv"
        ]
    );
    for ((na, ba), (nb, bb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(
            ba == bb,
            "{na} differs between the one-machine run and the merge"
        );
    }
    // One row per subject, subject i in row i, outcome columns with units.
    let table = std::fs::read_to_string(one.join("subjects.csv")).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 41);
    assert!(
        lines[0].starts_with(
            "subject,age,sex,height [m],f0 [1],vmax [1],twitch.df.contraction_time [s]"
        ),
        "{}",
        lines[0]
    );
    assert!(
        lines[0].ends_with("isokinetic.df.power [W]"),
        "{}",
        lines[0]
    );
    for (i, l) in lines[1..].iter().enumerate() {
        assert!(l.starts_with(&format!("{i},")), "{l}");
    }
    // No wall time, host or command line in any output.
    let host = std::fs::read_to_string("/etc/hostname").unwrap_or_default();
    for (n, bytes) in &a {
        let t = String::from_utf8_lossy(bytes);
        assert!(!t.contains(s(&one)), "{n} holds the output path");
        let host = host.trim();
        if !host.is_empty() && n != "fig_outcomes.png" {
            let words = t.split(|c: char| !c.is_ascii_alphanumeric() && c != '-');
            assert!(
                !words.into_iter().any(|w| w == host),
                "{n} holds the host name"
            );
        }
    }
}

#[test]
fn subject_i_is_the_same_whatever_the_shard() {
    let dir = tmp("same");
    let parts = shards(&dir, 4);
    let rows = |d: &Path| std::fs::read_to_string(d.join("rows.csv")).unwrap();
    let whole = dir.join("whole");
    let o = run(&[
        "cohort",
        COHORT,
        "--out",
        s(&whole),
        "--shard",
        "0/1",
        "--quiet",
        "--jobs",
        "1",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let all: Vec<String> = rows(&whole).lines().skip(1).map(str::to_string).collect();
    let mut joined = Vec::new();
    for p in &parts {
        joined.extend(rows(p).lines().skip(1).map(str::to_string));
    }
    assert_eq!(all.len(), 40);
    assert_eq!(all, joined);
}

#[test]
fn merge_refuses_missing_duplicate_and_foreign_shards() {
    let dir = tmp("refuse");
    let parts = shards(&dir, 3);
    let out = dir.join("out");
    let o = run(&["merge", s(&parts[0]), s(&parts[2]), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("shard 1/3 is missing"), "{}", text(&o));
    let o = run(&[
        "merge",
        s(&parts[0]),
        s(&parts[1]),
        s(&parts[1]),
        s(&parts[2]),
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("shard 1/3 is given twice"),
        "{}",
        text(&o)
    );
    // A shard of another seed, another study file and another musclesim version.
    let info = parts[2].join("shard.json");
    let json = std::fs::read_to_string(&info).unwrap();
    let edited = json
        .replace("\"seed\": 2003", "\"seed\": 2004")
        .replace("\"musclesim\": \"", "\"musclesim\": \"9.");
    let sha = json.split("\"study_sha256\": \"").nth(1).unwrap()[..64].to_string();
    let edited = edited.replace(&sha, &"0".repeat(64));
    std::fs::write(&info, edited).unwrap();
    let o = run(&[
        "merge",
        s(&parts[0]),
        s(&parts[1]),
        s(&parts[2]),
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let t = text(&o);
    for what in ["seed: 2003 vs 2004", "study sha256", "musclesim version"] {
        assert!(t.contains(what), "{what}: {t}");
    }
    assert!(t.contains(s(&parts[2])), "names the shard: {t}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn study_outputs_follow_the_file_set_rule() {
    let dir = tmp("fileset");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("summary.csv"), "mine\n").unwrap();
    let o = run(&[
        "cohort",
        COHORT,
        "--out",
        s(&out),
        "--shard",
        "0/40",
        "--quiet",
    ]);
    assert!(
        o.status.success(),
        "a shard writes other names: {}",
        text(&o)
    );
    // A merge into a folder holding a file musclesim did not write: refused, file kept.
    let shard = dir.join("shard");
    let o = run(&[
        "cohort",
        COHORT,
        "--out",
        s(&shard),
        "--shard",
        "0/1",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = run(&["merge", s(&shard), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("musclesim did not write it"),
        "{}",
        text(&o)
    );
    assert_eq!(
        std::fs::read_to_string(out.join("summary.csv")).unwrap(),
        "mine\n"
    );
    // Its output is no input.
    let o = run(&["merge", s(&shard), "--out", s(&shard)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

#[test]
fn shard_argument_errors_are_usage_errors() {
    let dir = tmp("shardargs");
    let out = dir.join("out");
    for bad in ["3/3", "1", "a/b", "0/1048577"] {
        let o = run(&["cohort", COHORT, "--out", s(&out), "--shard", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", text(&o));
    }
    // A count merge could not place is refused before anything runs (issue 12).
    let o = run(&["cohort", COHORT, "--out", s(&out), "--shard", "5/2000000"]);
    assert!(
        text(&o).contains("shard count 2000000 is above the 1048576 shards"),
        "{}",
        text(&o)
    );
    // `--shard slurm` outside an array job.
    let o = std::process::Command::new(crate::cli::bin())
        .args(["cohort", COHORT, "--out", s(&out), "--shard", "slurm"])
        .current_dir(root())
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("not inside a Slurm job array"),
        "{}",
        text(&o)
    );
    assert!(!out.exists());
}

const SMALL: &str = "tests/data/studies/sensitivity_small.xml";

#[test]
fn sensitivity_in_three_shards_merges_to_the_bytes_of_one_run() {
    let dir = tmp("sens");
    let one = dir.join("one");
    let o = run(&["sensitivity", SMALL, "--out", s(&one), "--quiet"]);
    assert!(o.status.success(), "{}", text(&o));
    let parts: Vec<PathBuf> = (0..3)
        .map(|i| {
            let d = dir.join(format!("shard{i}"));
            let o = run(&[
                "sensitivity",
                SMALL,
                "--out",
                s(&d),
                "--shard",
                &format!("{i}/3"),
                "--quiet",
            ]);
            assert!(o.status.success(), "{}", text(&o));
            d
        })
        .collect();
    let merged = dir.join("merged");
    let o = run(&[
        "merge",
        s(&parts[1]),
        s(&parts[2]),
        s(&parts[0]),
        "--out",
        s(&merged),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let (a, b) = (files(&one), files(&merged));
    let names: Vec<&str> = a.iter().map(|(n, _)| n.as_str()).collect();
    for want in [
        "attribution.csv",
        "elasticity.csv",
        "sobol.csv",
        "sobol_rows.csv",
        "report.md",
        "fig_attribution.png",
        "fig_elasticity.png",
        "fig_sobol.png",
    ] {
        assert!(names.contains(&want), "{want} in {names:?}");
    }
    assert_eq!(a.len(), b.len());
    for ((na, ba), (nb, bb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(
            ba == bb,
            "{na} differs between the one-machine run and the merge"
        );
    }
    let sobol_rows = std::fs::read_to_string(one.join("sobol_rows.csv")).unwrap();
    assert_eq!(sobol_rows.lines().count(), 1 + 8 * 4);
}

/// The attribution shares of the shipped study, pinned to 1e-6 relative in a reviewed golden
/// file (`MUSCLESIM_BLESS=1` rewrites it).
#[test]
fn attribution_shares_of_the_shipped_model_are_pinned() {
    use musclesim::studies::{sensitivity, sensitivity_report, StudyModel};
    let path = root().join("examples/studies/attribution.xml");
    let sources = musclesim::spec::Sources::new();
    let (mut m, _) = StudyModel::load(&sources, &path).unwrap_or_else(|e| panic!("{e}"));
    m.study.elasticity = None;
    let csv = sensitivity::attribution_csv(&m).unwrap().unwrap();
    let rows = sensitivity_report::share_rows(&csv).unwrap();
    let mut got = String::from("outcome,change,share_apply,share_remove\n");
    for r in &rows {
        got.push_str(&format!(
            "{},{},{:.9e},{:.9e}\n",
            r.outcome, r.change, r.share_apply, r.share_remove
        ));
    }
    let golden = root().join("tests/data/golden/attribution_shares.csv");
    if std::env::var_os("MUSCLESIM_BLESS").is_some() {
        std::fs::write(&golden, &got).unwrap();
    }
    let want = std::fs::read_to_string(&golden)
        .unwrap_or_else(|e| panic!("{}: {e} (bless with MUSCLESIM_BLESS=1)", golden.display()));
    let (gl, wl): (Vec<&str>, Vec<&str>) = (got.lines().collect(), want.lines().collect());
    assert_eq!(gl.len(), wl.len(), "got:\n{got}\nwant:\n{want}");
    for (g, w) in gl.iter().zip(&wl).skip(1) {
        let (g, w): (Vec<&str>, Vec<&str>) = (g.split(',').collect(), w.split(',').collect());
        assert_eq!(g[..2], w[..2], "got:\n{got}\nwant:\n{want}");
        for k in 2..4 {
            let (a, b): (f64, f64) = (g[k].parse().unwrap(), w[k].parse().unwrap());
            assert!(
                (a - b).abs() <= 1e-6 * b.abs().max(1e-3),
                "{} {}: {a} vs {b}\ngot:\n{got}",
                g[0],
                g[1]
            );
        }
    }
    // The five Table 1 changes of the muscle file, in file order, and the interaction.
    let changes: Vec<&str> = rows.iter().take(6).map(|r| r.change.as_str()).collect();
    assert_eq!(
        changes,
        [
            "tau_deact = 0.06",
            "vmax = 8",
            "eps0_muscle = 0.5",
            "flen = 1.8",
            "f0 x 0.7",
            "interaction"
        ]
    );
}

/// `place_rules` dropped the rules placed after a subject's age rules (an attribution's cells)
/// without a word when the subject had no age group: the cell then ran without the rules it
/// names. Now an error at the first such rule; with an age group they follow its own rules.
#[test]
fn rules_after_the_age_rules_need_an_age_group() {
    use musclesim::studies::{Point, StudyError, StudyModel};
    use musclesim::subject::SubjectRequest;
    let path = root().join("tests/data/studies/sensitivity_small.xml");
    let (mut m, _) =
        StudyModel::load(&musclesim::spec::Sources::new(), &path).unwrap_or_else(|e| panic!("{e}"));
    let ages = |m: &StudyModel, name: &str| {
        let rules = m.spec.muscles.file.subjects.as_ref().unwrap();
        let group = rules.ages.iter().find(|g| g.name.value == name).unwrap();
        group.rules.clone()
    };
    let old = ages(&m, "old");
    let young = ages(&m, "young");
    assert!(!old.is_empty());
    let point = |age: Option<&str>| Point {
        subject: SubjectRequest {
            age: age.map(str::to_string),
            sex: Some("male".into()),
            ..SubjectRequest::default()
        },
        edits: Vec::new(),
        extra_rules: old.clone(),
    };
    let (spec, _) = m
        .edited(&point(Some("young")))
        .unwrap_or_else(|e| panic!("{e}"));
    let edited = spec.muscles.file.subjects.unwrap();
    let chain = &edited
        .ages
        .iter()
        .find(|g| g.name.value == "young")
        .unwrap()
        .rules;
    assert_eq!(chain.len(), young.len() + old.len());
    let spans = |r: &[musclesim::spec::muscles::Rule]| -> Vec<_> {
        r.iter().map(|r| r.span.clone()).collect()
    };
    assert_eq!(spans(&chain[young.len()..]), spans(&old));
    // A file whose subject gets no age group (no default, none asked for): refused.
    m.spec.muscles.file.subjects.as_mut().unwrap().default_age = None;
    match m.edited(&point(None)) {
        Err(StudyError::Invalid(d)) => {
            assert_eq!(d.0.len(), 1, "{d}");
            assert_eq!(d.0[0].code, "not-applicable");
            assert_eq!(d.0[0].span, Some(old[0].span.clone()));
            assert!(d.0[0].message.contains("no age group"), "{d}");
        }
        other => panic!("expected not-applicable, got {:?}", other.map(|_| ())),
    }
    // Without extra rules the same subject is fine (its sex rules only).
    let plain = Point {
        extra_rules: Vec::new(),
        ..point(None)
    };
    assert!(m.edited(&plain).is_ok());
}

#[test]
fn stage_before_is_replaced_by_the_subject_rule_and_after_is_not() {
    use musclesim::spec::params::Param;
    use musclesim::spec::study::{Stage, Target};
    use musclesim::studies::{Edit, Point, StudyModel};
    let path = root().join("tests/data/studies/sensitivity_small.xml");
    let (m, _) =
        StudyModel::load(&musclesim::spec::Sources::new(), &path).unwrap_or_else(|e| panic!("{e}"));
    let at = |age: &str, stage: Stage| {
        let point = Point {
            subject: musclesim::subject::SubjectRequest::new(age, "male"),
            edits: vec![Edit {
                target: Target::Param {
                    muscle: None,
                    param: Param::TauDeact,
                    stage,
                    factor: false,
                },
                value: 0.06,
                span: m.study.index.span(0, 0),
            }],
            extra_rules: Vec::new(),
        };
        m.evaluate(&point).unwrap()[0]
    };
    let plain = |age: &str| {
        m.evaluate(&Point {
            subject: musclesim::subject::SubjectRequest::new(age, "male"),
            ..Point::default()
        })
        .unwrap()[0]
    };
    // Before the rules: the young rule sets tau_deact = 0.05 again.
    assert_eq!(at("young", Stage::Before), plain("young"));
    // After the rules: young with the old deactivation, which prolongs the twitch.
    let after = at("young", Stage::After);
    assert!(
        after > plain("young") * 1.01,
        "{after} vs {}",
        plain("young")
    );
    // The old group already has 0.06: after changes nothing.
    assert_eq!(at("old", Stage::After), plain("old"));
}
