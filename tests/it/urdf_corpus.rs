//! The URDF corpus: every file in `tests/data/urdf_bad/` must produce exactly the diagnostics
//! listed in its sibling `.expected` file (`code line column`, one a line, in position order);
//! every file in `tests/data/urdf_good/` must produce no error and load in urdf-rs. The
//! diagnostics are those of loading the URDF alone (`compile_urdf`): the text pass, then, when
//! it found no error, the tree's rules (the inertia rule among them).

use musclesim::compile::{compile_urdf, TextSource};
use musclesim::diagnostics::LineIndex;
use musclesim::spec::urdf::scan;
use musclesim::spec::xml::Limits;
use std::path::{Path, PathBuf};

fn files(dir: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(dir);
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "urdf"))
        .collect();
    v.sort();
    v
}

/// The diagnostics of `path` as `code line column` lines, and a rendering with carets.
fn run(path: &Path) -> (Vec<String>, String) {
    let text = std::fs::read_to_string(path).unwrap();
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    let idx = LineIndex::new(name.clone(), text.clone());
    let src = TextSource { name, text };
    let diags = match compile_urdf(&src, nalgebra::Vector3::new(0.0, 0.0, -9.81)) {
        Ok((_, d)) | Err(d) => d,
    };
    let mut lines = Vec::new();
    let mut shown = String::new();
    for d in diags.iter() {
        let (l, c) = d
            .span
            .as_ref()
            .map(|s| (s.line, s.column))
            .unwrap_or((0, 0));
        lines.push(format!("{} {l} {c}", d.code));
        shown.push_str(&format!(
            "{d}\n  | {}\n  | {}^\n",
            idx.line_text(l),
            " ".repeat(c.saturating_sub(1) as usize)
        ));
        if let Some(h) = &d.hint {
            shown.push_str(&format!("  = {h}\n"));
        }
    }
    (lines, shown)
}

#[test]
fn bad_files_give_the_expected_diagnostics() {
    let bad = files("urdf_bad");
    assert!(bad.len() >= 20, "corpus has only {} files", bad.len());
    let mut failures = String::new();
    for path in &bad {
        let (got, shown) = run(path);
        let exp_path = path.with_extension("expected");
        let expected: Vec<String> = std::fs::read_to_string(&exp_path)
            .unwrap_or_default()
            .lines()
            .map(|l| l.split_whitespace().collect::<Vec<_>>().join(" "))
            .filter(|l| !l.is_empty())
            .collect();
        if expected.is_empty() {
            failures.push_str(&format!("{}: no expectations\n", exp_path.display()));
        }
        if got != expected {
            failures.push_str(&format!(
                "{}:\n expected {expected:?}\n got      {got:?}\n{shown}\n",
                path.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{failures}");
}

#[test]
fn good_files_have_no_errors_and_load_in_urdf_rs() {
    let good = files("urdf_good");
    assert!(good.len() >= 3);
    for path in &good {
        let (got, shown) = run(path);
        assert!(
            got.iter()
                .all(|l| !l.starts_with("bad") && !l.contains("error")),
            "{shown}"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let idx = LineIndex::new("g", text.clone());
        let (index, diags) = scan(&idx, &Limits::default());
        assert!(!diags.has_errors(), "{}: {diags}", path.display());
        let index = index.unwrap();
        let robot = urdf_rs::read_from_string(&text)
            .unwrap_or_else(|e| panic!("{}: urdf-rs: {e}", path.display()));
        assert_eq!(robot.links.len(), index.links.len(), "{}", path.display());
        assert_eq!(robot.joints.len(), index.joints.len(), "{}", path.display());
    }
}

/// Why this pass exists: urdf-rs loads `xyz="0 0.1 O.2 0.3"` silently as three numbers.
#[test]
fn urdf_rs_silently_accepts_what_scan_rejects() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf_bad/bad_number_xyz.urdf");
    let text = std::fs::read_to_string(path).unwrap();
    let robot = urdf_rs::read_from_string(&text).unwrap();
    assert_eq!(robot.joints[0].origin.xyz.0, [0.0, 0.1, 0.3]);
    let (_, d) = scan(&LineIndex::new("f", text), &Limits::default());
    assert!(d.has_errors());
}
