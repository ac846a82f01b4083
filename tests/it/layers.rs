//! The layer rule of the architecture (README "Architecture"; ../shared/STYLE.md: dependencies
//! run one way). Every top-level module of `src/` has a layer; a module may name another
//! (`crate::other`) only when the other is in a lower layer, or when the pair is one of the
//! few same-layer edges listed below. The test reads the sources, so a new upward import, a new
//! module without a layer, or a stale entry in the tables fails it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Lowest first. `cli` and `main` are the binary.
const LAYERS: &[(&str, u32)] = &[
    // 0. What every layer reports with.
    ("diagnostics", 0),
    // 1. Foundations: pure numerics and physics, no file text, no model.
    ("names", 1),
    ("limits", 1),
    ("integrate", 1),
    ("geometry", 1),
    ("muscle", 1),
    ("dynamics", 1),
    ("study", 1),
    // 2. Every text reader (URDF, muscle file, protocols, paper.toml, study, CSV values).
    ("spec", 2),
    ("values", 2),
    ("osim", 2),
    // 3. Subject rules: spec -> spec.
    ("subject", 3),
    // 4. The compiled model, its Data and its stages.
    ("model", 4),
    ("path", 4),
    // 5. Spec -> Model, and the simulator on a Model.
    ("compile", 5),
    ("simulate", 5),
    // 6. Experiments and checks.
    ("protocol", 6),
    ("check", 6),
    // 7. Whole jobs that compute: the paper's cells, scaled files.
    ("reproduce", 7),
    ("scale", 7),
    ("import", 7),
    ("export", 7),
    // 8. Output: tables, CSV, JSON, figures.
    ("report", 8),
    ("plot", 8),
    // 9. Study commands: many runs, their reports and shards.
    ("studies", 9),
    // 10. The binary.
    ("cli", 10),
    ("main", 10),
];

/// Edges between modules of the same layer, each with its reason.
const SAME_LAYER: &[(&str, &str, &str)] = &[
    ("model", "path", "a muscle unit owns its path"),
    ("report", "plot", "reports draw figures"),
    (
        "protocol",
        "check",
        "a direction's moment-arm sign warnings use validate's sign threshold and formatting",
    ),
    (
        "osim",
        "spec",
        "the .osim reader reads on the spec layer's positioned XML reader",
    ),
];

/// Edges that exist and break the rule, each waiting for the change that removes it.
/// Empty when the rule holds everywhere.
const KNOWN_VIOLATIONS: &[(&str, &str)] = &[];

fn layer(module: &str) -> Option<u32> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|(_, l)| *l)
}

/// The top-level modules a source text names through `crate::`, without comments and
/// without a trailing `#[cfg(test)] mod ... { }` block (unit tests may use anything).
fn named_modules(source: &str) -> BTreeSet<String> {
    let code = strip_test_module(source);
    let code: String = code
        .lines()
        .map(|line| match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        })
        .collect::<Vec<_>>()
        .join("\n");
    let mut found = BTreeSet::new();
    let mut rest = code.as_str();
    while let Some(i) = rest.find("crate::") {
        let before_ok = i == 0 || {
            let c = rest.as_bytes()[i - 1];
            !(c.is_ascii_alphanumeric() || c == b'_' || c == b'$')
        };
        rest = &rest[i + "crate::".len()..];
        if !before_ok {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            found.extend(group_heads(group));
        } else {
            let ident: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !ident.is_empty() {
                found.insert(ident);
            }
        }
    }
    found
}

/// The first path segment of each item of a `use crate::{a::b, c, d::{e, f}}` group, given
/// the text after the opening brace.
fn group_heads(group: &str) -> Vec<String> {
    let mut heads = Vec::new();
    let mut depth = 0usize;
    let mut at_item_start = true;
    let mut ident = String::new();
    for c in group.chars() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => break,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                if !ident.is_empty() {
                    heads.push(std::mem::take(&mut ident));
                }
                at_item_start = true;
            }
            c if at_item_start && (c.is_ascii_alphanumeric() || c == '_') => ident.push(c),
            _ => {
                if at_item_start && !ident.is_empty() {
                    heads.push(std::mem::take(&mut ident));
                    at_item_start = false;
                }
            }
        }
    }
    if !ident.is_empty() {
        heads.push(ident);
    }
    heads
}

fn strip_test_module(source: &str) -> &str {
    let mut from = 0;
    while let Some(i) = source[from..].find("#[cfg(test)]") {
        let at = from + i;
        let after = source[at + "#[cfg(test)]".len()..].trim_start();
        if after.starts_with("mod ") || after.starts_with("pub mod ") {
            return &source[..at];
        }
        from = at + 1;
    }
    source
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src/ is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Module -> the modules it names, over every non-test source file of `src/`.
fn edges(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in files {
        let rel = file.strip_prefix(src).expect("under src/");
        if rel
            .file_name()
            .is_some_and(|n| n == "tests.rs" || n == "test_problems.rs")
        {
            continue;
        }
        let first = rel.components().next().expect("a component");
        let module = first
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if module == "lib" {
            continue;
        }
        let text = std::fs::read_to_string(&file).expect("a readable source file");
        let named = named_modules(&text);
        let entry = edges.entry(module.clone()).or_default();
        entry.extend(named.into_iter().filter(|m| *m != module));
    }
    edges
}

/// Every edge that breaks the rule, as "from -> to (why)".
fn violations(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<String> {
    let mut out = Vec::new();
    for (from, tos) in edges {
        let Some(lf) = layer(from) else {
            out.push(format!("{from}: a module with no layer in LAYERS"));
            continue;
        };
        for to in tos {
            let Some(lt) = layer(to) else {
                out.push(format!("{from} -> {to}: {to} has no layer in LAYERS"));
                continue;
            };
            let listed = SAME_LAYER.iter().any(|(a, b, _)| a == from && b == to)
                || KNOWN_VIOLATIONS.iter().any(|(a, b)| a == from && b == to);
            if lt > lf || (lt == lf && !listed) {
                out.push(format!("{from} (layer {lf}) -> {to} (layer {lt})"));
            }
        }
    }
    out
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn every_module_imports_only_from_lower_layers() {
    let edges = edges(&src_dir());
    let bad = violations(&edges);
    assert!(bad.is_empty(), "layer rule broken:\n{}", bad.join("\n"));
}

#[test]
fn the_tables_name_only_real_modules_and_real_edges() {
    let edges = edges(&src_dir());
    for (module, _) in LAYERS {
        assert!(
            edges.contains_key(*module) || *module == "main",
            "LAYERS lists `{module}`, which is not a module of src/"
        );
    }
    for (a, b, why) in SAME_LAYER {
        assert_eq!(
            layer(a),
            layer(b),
            "SAME_LAYER {a} -> {b} ({why}) crosses layers"
        );
        assert!(
            edges.get(*a).is_some_and(|t| t.contains(*b)),
            "SAME_LAYER lists {a} -> {b} ({why}), an edge the sources no longer have"
        );
    }
    for (a, b) in KNOWN_VIOLATIONS {
        assert!(
            edges.get(*a).is_some_and(|t| t.contains(*b)),
            "KNOWN_VIOLATIONS lists {a} -> {b}, which is gone: remove it from the table"
        );
    }
}

#[test]
fn the_scanner_sees_single_grouped_and_nested_imports_and_skips_tests_and_comments() {
    let source = "use crate::model::Model;\n\
                  use crate::{spec::{a, b}, subject, dynamics::Tree};\n\
                  fn f() -> crate::report::X { todo!() }\n\
                  // use crate::cli::Nothing;\n\
                  let s = mycrate::plot::x;\n\
                  #[cfg(test)]\nmod tests {\n use crate::protocol::P;\n}\n";
    let named: Vec<String> = named_modules(source).into_iter().collect();
    assert_eq!(named, ["dynamics", "model", "report", "spec", "subject"]);
}

#[test]
fn an_upward_import_is_reported() {
    let mut edges = BTreeMap::new();
    edges.insert(
        "dynamics".to_string(),
        BTreeSet::from([
            "report".to_string(),
            "diagnostics".to_string(),
            "muscle".to_string(),
        ]),
    );
    edges.insert("nowhere".to_string(), BTreeSet::new());
    let bad = violations(&edges);
    assert_eq!(
        bad,
        [
            "dynamics (layer 1) -> muscle (layer 1)".to_string(),
            "dynamics (layer 1) -> report (layer 8)".to_string(),
            "nowhere: a module with no layer in LAYERS".to_string(),
        ]
    );
}
