//! The reproduced cells are pinned bit for bit: every cell of `reproduce --json` (`table3`,
//! `table4`, `table5`, `text`, `within`) for the default variant, `--variant literal`,
//! `--variant opensim` and `--model models/delp_ankle12` against golden files in
//! tests/data/golden/. A refactoring that moves any cell by one bit fails here; a change that
//! moves cells on purpose regenerates them with `MUSCLESIM_BLESS=1 cargo test --release --test it
//! golden_cells` and says why in its commit. `inputs`, `run`, `integrator` and
//! `musclesim_version` are not compared (file hashes, timings and counts).

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

const COMPARED: &[&str] = &["table3", "table4", "table5", "text", "within", "variant"];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn cells(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_musclesim"))
        .arg("reproduce")
        .arg("--json")
        .args(args)
        .current_dir(root())
        .output()
        .expect("musclesim runs");
    assert!(
        out.status.success(),
        "reproduce --json {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let all: Value = serde_json::from_slice(&out.stdout).expect("reproduce --json prints JSON");
    let mut kept = serde_json::Map::new();
    for key in COMPARED {
        kept.insert((*key).to_string(), all[*key].clone());
    }
    Value::Object(kept)
}

/// Every number of `a` equal to `b` to the bit; the differing paths otherwise.
fn differences(path: &str, a: &Value, b: &Value, out: &mut Vec<String>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for k in x.keys().chain(y.keys().filter(|k| !x.contains_key(*k))) {
                let (va, vb) = (x.get(k), y.get(k));
                match (va, vb) {
                    (Some(va), Some(vb)) => differences(&format!("{path}.{k}"), va, vb, out),
                    _ => out.push(format!("{path}.{k}: present on one side only")),
                }
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                differences(&format!("{path}[{i}]"), va, vb, out);
            }
        }
        (Value::Number(x), Value::Number(y)) => {
            let (fx, fy) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            if fx.to_bits() != fy.to_bits() {
                out.push(format!(
                    "{path}: now {fx:e}, golden {fy:e} (diff {:e})",
                    fx - fy
                ));
            }
        }
        _ if a != b => out.push(format!("{path}: now {a}, golden {b}")),
        _ => {}
    }
}

fn check(name: &str, args: &[&str]) {
    let file: PathBuf = root()
        .join("tests/data/golden")
        .join(format!("{name}.json"));
    let now = cells(args);
    if std::env::var_os("MUSCLESIM_BLESS").is_some() {
        std::fs::create_dir_all(file.parent().unwrap()).unwrap();
        let text = serde_json::to_string_pretty(&now).unwrap() + "\n";
        std::fs::write(&file, text).unwrap();
        return;
    }
    let golden: Value = serde_json::from_str(
        &std::fs::read_to_string(&file)
            .unwrap_or_else(|e| panic!("{}: {e} (bless with MUSCLESIM_BLESS=1)", file.display())),
    )
    .unwrap();
    let mut diffs = Vec::new();
    differences(name, &now, &golden, &mut diffs);
    assert!(
        diffs.is_empty(),
        "{} cells differ from {}:\n{}",
        diffs.len(),
        file.display(),
        diffs.join("\n")
    );
}

#[test]
fn default_variant_cells_are_unchanged() {
    check("thelen2003_best-fit", &[]);
}

#[test]
fn literal_variant_cells_are_unchanged() {
    check("thelen2003_literal", &["--variant", "literal"]);
}

#[test]
fn opensim_variant_cells_are_unchanged() {
    check("thelen2003_opensim", &["--variant", "opensim"]);
}

#[test]
fn delp_ankle12_cells_are_unchanged() {
    check("delp_ankle12", &["--model", "models/delp_ankle12"]);
}

/// The comparison itself fails on a one-bit change (a guard that cannot pass vacuously).
#[test]
fn a_one_bit_change_is_caught() {
    let a: Value = serde_json::json!({"t": {"x": 1.0, "y": [2.0]}});
    let b: Value =
        serde_json::json!({"t": {"x": f64::from_bits(1.0f64.to_bits() + 1), "y": [2.0]}});
    let mut d = Vec::new();
    differences("g", &a, &b, &mut d);
    assert_eq!(d.len(), 1, "{d:?}");
    let mut same = Vec::new();
    differences("g", &a, &a, &mut same);
    assert!(same.is_empty());
}
