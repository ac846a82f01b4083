//! The bad-input corpus of `paper.toml`: every `X.toml` in `tests/data/paper_bad/` (each one
//! fault in a copy of `models/thelen2003/paper.toml`) must fail `reproduce::parse_paper` with
//! the diagnostic its `X.expected` gives: `code line column text` (`0 0` without a place; the
//! text must occur in the diagnostic or its hint), after `#` comment lines.

use std::path::Path;

use musclesim::compile::TextSource;
use musclesim::reproduce::parse_paper;

#[test]
fn every_bad_paper_file_fails_where_its_expected_says() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/paper_bad");
    let mut cases: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 5, "{} cases", cases.len());
    let mut failures = Vec::new();
    for p in &cases {
        let src = TextSource {
            name: p.display().to_string(),
            text: std::fs::read_to_string(p).unwrap(),
        };
        let expected = std::fs::read_to_string(p.with_extension("expected")).unwrap();
        let want = expected
            .lines()
            .find(|l| !l.starts_with('#') && !l.trim().is_empty())
            .unwrap_or("");
        let mut parts = want.splitn(4, ' ');
        let (code, line, column, text) = (
            parts.next().unwrap_or(""),
            parts.next().unwrap_or(""),
            parts.next().unwrap_or(""),
            parts.next().unwrap_or("").trim(),
        );
        let got = match parse_paper(&src) {
            Ok(_) => {
                failures.push(format!("{}: loaded", p.display()));
                continue;
            }
            Err(d) => d,
        };
        let (l, c) = got
            .span
            .as_ref()
            .map(|s| (s.line, s.column))
            .unwrap_or((0, 0));
        let rendered = match &got.hint {
            Some(h) => format!("{got} = {h}"),
            None => got.to_string(),
        };
        if got.code != code
            || l.to_string() != line
            || c.to_string() != column
            || !rendered.contains(text)
        {
            failures.push(format!(
                "{}: expected `{want}`, got `{} {l} {c}`: {rendered}",
                p.display(),
                got.code
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_shipped_paper_files_load_with_their_tables_and_findings() {
    for m in ["thelen2003", "delp_ankle12"] {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("models/{m}/paper.toml"));
        let src = TextSource {
            name: p.display().to_string(),
            text: std::fs::read_to_string(&p).unwrap(),
        };
        let spec = parse_paper(&src).unwrap_or_else(|d| panic!("{m}: {d}"));
        let tables: Vec<&str> = spec.table.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(
            tables,
            ["Table 3", "Table 4", "Table 5", "Results text"],
            "{m}"
        );
        assert_eq!(spec.finding.len(), 4, "{m}");
        assert_eq!(spec.figure.len(), 6, "{m}");
    }
}
