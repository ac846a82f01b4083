//! Issue: `musclesim scale`. The written URDF and muscle file of one subject load, validate,
//! carry the hand-derived values of Thelen (2003) (Table 2 and its caption, Table 1), refuse to
//! be scaled twice, and simulate exactly like the subject built in memory; a scaled female
//! simulates every twitch and rapid-isometric time equal to the male's (Table 4).

use std::path::{Path, PathBuf};
use std::process::Command;

use musclesim::compile::{self, load_files, LoadOptions, TextSource};
use musclesim::model::Model;
use musclesim::protocol::{prepare, run_study, Outcome, RunOptions};
use musclesim::scale::{scale_files, ScaledFiles};
use musclesim::spec::protocols;
use musclesim::subject::SubjectRequest;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn source(rel: &str) -> TextSource {
    let p = root().join(rel);
    TextSource {
        name: p.display().to_string(),
        text: std::fs::read_to_string(&p).unwrap(),
    }
}

fn opts(age: &str, sex: &str, variant: Option<&str>) -> LoadOptions {
    LoadOptions {
        subject: SubjectRequest::new(age, sex),
        variant: variant.map(str::to_string),
        ..Default::default()
    }
}

/// Scale the shipped model for (age, sex) and write the files into a fresh folder.
fn scaled(age: &str, sex: &str, tag: &str) -> (ScaledFiles, PathBuf) {
    let files = scale_files(
        &source("models/thelen2003/ankle.urdf"),
        &source("models/thelen2003/muscles.xml"),
        &opts(age, sex, None),
        "ankle.urdf",
    )
    .unwrap_or_else(|d| panic!("scale failed:\n{d}"));
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("scale-{tag}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("ankle.urdf"), &files.urdf_text).unwrap();
    std::fs::write(dir.join("muscles.xml"), &files.muscles_text).unwrap();
    (files, dir)
}

fn load(dir: &Path, o: &LoadOptions) -> Model {
    load_files(&dir.join("muscles.xml"), None, o)
        .unwrap_or_else(|e| panic!("written files do not load:\n{e}"))
        .0
}

fn shipped(o: &LoadOptions) -> Model {
    load_files(&root().join("models/thelen2003/muscles.xml"), None, o)
        .unwrap()
        .0
}

fn muscle<'a>(m: &'a Model, name: &str) -> &'a musclesim::muscle::Muscle {
    &m.muscles[m.muscle(name).unwrap().0].muscle
}

fn study(model: &Model, only: Option<&str>) -> Outcome {
    let text = std::fs::read_to_string(root().join("models/thelen2003/protocols.xml")).unwrap();
    let (file, _) = protocols::parse("protocols.xml", &text).unwrap();
    let (study, _) = prepare(model, &file).unwrap_or_else(|d| panic!("prepare:\n{d}"));
    run_study(
        model,
        &study,
        &RunOptions {
            protocol: only.map(str::to_string),
            parallel: true,
            skip_series: true,
            ..Default::default()
        },
    )
    .unwrap()
}

fn assert_same_model(a: &Model, b: &Model) {
    assert_eq!(format!("{:?}", a.tree), format!("{:?}", b.tree));
    assert_eq!(format!("{:?}", a.muscles), format!("{:?}", b.muscles));
    assert_eq!(a.gravity, b.gravity);
}

#[test]
fn young_female_hand_values() {
    let (_, dir) = scaled("young", "female", "young-female");
    let m = load(&dir, &LoadOptions::default());
    let df = muscle(&m, "dorsiflexors");
    // Table 2: L0 = 0.09 m for the 1.75 m male, scaled by 1.62 / 1.75; F0 = 1400 N x 0.75.
    assert!(
        (df.params().l0 - 0.083314).abs() < 5e-7,
        "{}",
        df.params().l0
    );
    assert!((df.params().l0 - 0.09 * 1.62 / 1.75).abs() < 1e-15);
    assert!((df.params().f0 - 1050.0).abs() < 1e-9, "{}", df.params().f0);
    // The tendon slack / fiber length ratio is invariant: 2.4 L0.
    assert!((df.params().tendon_slack - 2.4 * 0.09 * 1.62 / 1.75).abs() < 1e-15);
    assert_eq!(df.params().tau_deact, 0.050);
    assert_eq!(m.subject.sex.as_deref(), Some("female"));
    assert_eq!(m.subject.height, Some(1.62));
}

#[test]
fn old_female_hand_values() {
    let (files, dir) = scaled("old", "female", "old-female-values");
    let m = load(&dir, &LoadOptions::default());
    let df = muscle(&m, "dorsiflexors");
    // F0 = 1400 x 0.70 (old) x 0.75 (female) = 735 N; Table 1: tau_deact = 60 ms, vmax 8.
    assert!(
        (df.params().f0 - 735.0).abs() < 1e-9 * 735.0,
        "{}",
        df.params().f0
    );
    assert!((df.params().tau_deact - 0.060).abs() < 1e-15);
    assert_eq!(df.params().vmax, 8.0);
    assert_eq!(df.params().eps0_muscle, 0.5);
    assert_eq!(df.params().flen, 1.8);
    // The written file carries its subject record and every parameter on every muscle.
    assert!(files
        .muscles_text
        .contains("<subject age=\"old\" sex=\"female\""));
    assert!(!files.muscles_text.contains("<subjects"));
    assert!(!files.muscles_text.contains("<defaults"));
    for p in musclesim::spec::params::Param::names() {
        assert_eq!(
            files.muscles_text.matches(&format!(" {p}=\"")).count(),
            4,
            "parameter {p} on each of the 4 muscles"
        );
    }
    // Provenance: musclesim version and the sources' hashes.
    for t in [&files.urdf_text, &files.muscles_text] {
        assert!(t.contains(&format!("musclesim {}", env!("CARGO_PKG_VERSION"))));
        let h = compile::sha256_hex(&source("models/thelen2003/muscles.xml").text);
        assert!(t.contains(&h));
    }
}

#[test]
fn written_files_load_and_refuse_subject_options() {
    let (files, dir) = scaled("old", "male", "old-male-refuse");
    let u = TextSource {
        name: "ankle.urdf".into(),
        text: files.urdf_text.clone(),
    };
    let mu = TextSource {
        name: "muscles.xml".into(),
        text: files.muscles_text.clone(),
    };
    compile::compile(&u, &mu, &LoadOptions::default())
        .unwrap_or_else(|d| panic!("written files do not compile:\n{d}"));
    for request in [
        SubjectRequest::new("old", "male"),
        SubjectRequest {
            height: Some(1.8),
            ..Default::default()
        },
    ] {
        let o = LoadOptions {
            subject: request,
            ..Default::default()
        };
        let e = compile::compile(&u, &mu, &o).unwrap_err();
        assert!(e.iter().any(|d| d.code == "no-subject-rules"), "{e}");
        // Scaling the written file again is the same error.
        let e = scale_files(&u, &mu, &o, "ankle.urdf").unwrap_err();
        assert!(e.iter().any(|d| d.code == "no-subject-rules"), "{e}");
    }
    // The command line: exit 1 with the diagnostic.
    let out = Command::new(env!("CARGO_BIN_EXE_musclesim"))
        .arg("scale")
        .arg(dir.join("ankle.urdf"))
        .arg(dir.join("muscles.xml"))
        .args(["--age", "old", "--sex", "male", "--out"])
        .arg(dir.join("again"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no-subject-rules"));
    assert!(!dir.join("again").exists());
}

#[test]
fn cli_writes_both_files() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scale-cli");
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_musclesim"))
        .arg("scale")
        .arg(root().join("models/thelen2003/ankle.urdf"))
        .arg(root().join("models/thelen2003/muscles.xml"))
        .args(["--age", "young", "--sex", "female", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (files, _) = scaled("young", "female", "cli-compare");
    // Byte for byte what the library writes, except the source names in the header.
    let written = std::fs::read_to_string(dir.join("muscles.xml")).unwrap();
    let body = |t: &str| t[t.find("-->").unwrap()..].to_string();
    assert_eq!(body(&written), body(&files.muscles_text));
    assert!(dir.join("ankle.urdf").exists());
    // A missing --sex is a usage error (exit 2).
    let out = Command::new(env!("CARGO_BIN_EXE_musclesim"))
        .arg("scale")
        .arg(root().join("models/thelen2003/ankle.urdf"))
        .arg(root().join("models/thelen2003/muscles.xml"))
        .args(["--age", "young", "--out"])
        .arg(dir.join("x"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn written_muscle_file_matches_the_schema() {
    let (_, dir) = scaled("old", "female", "old-female-xsd");
    let r = Command::new("xmllint")
        .arg("--noout")
        .arg("--schema")
        .arg(root().join("schemas/muscles.xsd"))
        .arg(dir.join("muscles.xml"))
        .output();
    match r {
        Err(e) => println!("note: xmllint not available ({e}); schema check skipped"),
        Ok(out) => assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        ),
    }
}

#[test]
fn variants_resolve_like_the_source_for_this_subject() {
    let (_, dir) = scaled("old", "female", "old-female-variants");
    for v in [
        None,
        Some("literal"),
        Some("best-fit"),
        Some("opensim"),
        Some("none"),
    ] {
        let written = load(
            &dir,
            &LoadOptions {
                variant: v.map(str::to_string),
                ..Default::default()
            },
        );
        let source = shipped(&opts("old", "female", v));
        assert_same_model(&written, &source);
    }
    // One protocol under the literal variant, on both.
    let lit = LoadOptions {
        variant: Some("literal".into()),
        ..Default::default()
    };
    let a = study(&load(&dir, &lit), Some("twitch"));
    let b = study(
        &shipped(&opts("old", "female", Some("literal"))),
        Some("twitch"),
    );
    assert!(!a.values.is_empty());
    assert_eq!(a.values, b.values);
}

#[test]
fn scaled_old_female_simulates_like_the_in_memory_one_and_times_match_the_male() {
    let (_, dir) = scaled("old", "female", "old-female-study");
    let written = study(&load(&dir, &LoadOptions::default()), None);
    let memory = study(&shipped(&opts("old", "female", None)), None);
    assert_eq!(
        written.values.keys().collect::<Vec<_>>(),
        memory.values.keys().collect::<Vec<_>>()
    );
    assert!(written.values.len() > 20, "{}", written.values.len());
    for (k, a) in &written.values {
        let b = memory.values[k];
        let same = (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
        assert!(same, "{k}: written {a} vs in memory {b}");
    }
    // Table 4: the female's twitch and rapid-isometric times equal the male's.
    let male = shipped(&opts("old", "male", None));
    let mut times = study(&male, Some("twitch"));
    times.merge(study(&male, Some("rapid_isometric")));
    let mut compared = 0;
    let mut worst = 0.0f64;
    for (k, m) in &times.values {
        use musclesim::protocol::Quantity;
        if !matches!(
            k.quantity(),
            Quantity::ContractionTime | Quantity::HalfRelaxationTime | Quantity::T50
        ) {
            continue;
        }
        let f = written.values[k];
        assert!((f - m).abs() < 1e-6, "{k}: female {f} s vs male {m} s");
        worst = worst.max((f - m).abs());
        compared += 1;
    }
    println!(
        "{} outcome values identical; {compared} times female = male within {worst:e} s",
        written.values.len()
    );
    assert!(compared >= 4, "{compared} times compared");
}
