//! Issue: protocols and `reproduce`. Every cell of the paper's Tables 3-5 and Results text
//! against the independent implementation's per-cell values (tests/data/reference_cells.csv,
//! from tests/data/modelling_choices.md), the exact identities between groups, convergence
//! when the tolerances are tightened, and the paper's values within 5 % or declared misses.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::OnceLock;

use musclesim::reproduce::{self, ModelFiles, ReproduceOptions, Reproduction};

fn files() -> ModelFiles {
    ModelFiles::from_dir(&Path::new(env!("CARGO_MANIFEST_DIR")).join("models/thelen2003")).unwrap()
}

fn run(variant: &str, tolerance_factor: Option<f64>) -> Reproduction {
    reproduce::reproduce(
        &files(),
        &ReproduceOptions {
            only_variant: Some(variant.into()),
            skip_choices: true,
            tolerance_factor,
            parallel: true,
            ..Default::default()
        },
    )
    .unwrap()
}

fn cached(variant: &'static str) -> &'static Reproduction {
    static LITERAL: OnceLock<Reproduction> = OnceLock::new();
    static BEST: OnceLock<Reproduction> = OnceLock::new();
    match variant {
        "literal" => LITERAL.get_or_init(|| run("literal", None)),
        _ => BEST.get_or_init(|| run("best-fit", None)),
    }
}

fn cells(rep: &Reproduction) -> BTreeMap<String, f64> {
    rep.paper
        .cell
        .iter()
        .zip(&rep.default_result().cells)
        .map(|(c, v)| (c.id.clone(), *v))
        .collect()
}

/// (id, paper, literal, best_fit) rows of the reference.
fn reference() -> Vec<(String, f64, f64, f64)> {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference_cells.csv"),
    )
    .unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("id,"))
        .map(|l| {
            let p: Vec<&str> = l.split(',').collect();
            (
                p[0].to_string(),
                p[1].parse().unwrap(),
                p[2].parse().unwrap(),
                p[3].parse().unwrap(),
            )
        })
        .collect()
}

/// The tolerance for a cell: (absolute, relative).
fn tolerance(id: &str) -> (f64, f64) {
    if id.starts_with("T3_") || id.contains("T50_young") || id.contains("T50_old") {
        (0.5, 0.0) // times: 0.5 ms
    } else if id.starts_with("TX_T50") {
        (2.0, 0.0) // T50 prolongation: 2 points
    } else if id.contains("ratio") || id.contains("loss") {
        (1.0, 0.0) // ratios and losses: 1 point
    } else {
        (0.0, 0.01) // torques and powers: 1 %
    }
}

fn compare(variant: &'static str, col: usize) {
    let ours = cells(cached(variant));
    let mut bad = Vec::new();
    for (id, _paper, lit, best) in reference() {
        let r = if col == 0 { lit } else { best };
        let v = ours[&id];
        let (abs, rel) = tolerance(&id);
        let tol = abs + rel * r.abs();
        if (v - r).abs() > tol {
            bad.push(format!(
                "{id}: musclesim {v:.3}, reference {r:.3}, tolerance {tol:.3}"
            ));
        }
    }
    assert!(
        bad.is_empty(),
        "{variant}: cells disagree with the reference:\n{}",
        bad.join("\n")
    );
}

#[test]
fn literal_agrees_with_the_independent_implementation() {
    compare("literal", 0);
}

#[test]
fn best_fit_agrees_with_the_independent_implementation() {
    compare("best-fit", 1);
}

#[test]
fn females_follow_males_exactly() {
    let rep = cached("best-fit");
    let k = 0.75 * 1.62 / 1.75;
    for (young, old) in [("YM", "YF"), ("OM", "OF")] {
        let m = &rep.default_result().outcomes[young].values;
        let f = &rep.default_result().outcomes[old].values;
        for (key, vm) in m {
            let vf = f[key];
            if matches!(key.quantity().unit(), "N m" | "W") {
                assert!(
                    (vf - k * vm).abs() <= 1e-6 * vm.abs().max(1e-3),
                    "{key}: female {vf} vs male {vm} x {k}"
                );
            } else if key.quantity().unit() == "s" {
                assert!(
                    (vf - vm).abs() <= 1e-6,
                    "{key}: female {vf} s vs male {vm} s"
                );
            }
        }
    }
}

#[test]
fn tightening_the_tolerances_tenfold_changes_no_cell_beyond_the_limits() {
    // Every protocol's own tolerances, tightened tenfold.
    let base = cached("best-fit");
    let rtol = base.integrator.rtol;
    let tight = run("best-fit", Some(0.1));
    for ((c, a), b) in base
        .paper
        .cell
        .iter()
        .zip(&base.default_result().cells)
        .zip(&tight.default_result().cells)
    {
        let ok = match c.unit() {
            "ms" => (a - b).abs() < 0.1,
            "%" => (a - b).abs() < 0.1,
            _ => (a - b).abs() <= 1e-3 * b.abs(),
        };
        assert!(
            ok,
            "{}: {a} at rtol {rtol:e}, {b} at rtol {:e}",
            c.id,
            rtol / 10.0
        );
    }
}

#[test]
fn paper_cells_are_within_tolerance_or_declared_misses() {
    let rep = cached("best-fit");
    let mut bad = Vec::new();
    for (c, v) in rep.paper.cell.iter().zip(&rep.default_result().cells) {
        let within = c.within(&rep.paper, *v);
        match (&c.miss, within) {
            (None, true) => {}
            (Some(m), false) => {
                if (v - m.value).abs() > 0.01 * m.value.abs() {
                    bad.push(format!(
                        "{}: declared miss pinned at {}, measured {v:.3}",
                        c.id, m.value
                    ));
                }
            }
            (Some(m), true) => bad.push(format!(
                "{}: declared a miss ({}) but is now within tolerance ({v:.3} vs paper {})",
                c.id, m.value, c.paper
            )),
            (None, false) => bad.push(format!(
                "{}: {v:.3} vs paper {} is outside tolerance and not declared",
                c.id, c.paper
            )),
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn qualitative_findings_hold() {
    let rep = cached("best-fit");
    for (claim, ok) in musclesim::report::tables::qualitative(rep) {
        assert!(ok, "not reproduced: {claim}");
    }
}

#[test]
fn serial_and_parallel_runs_are_bit_identical() {
    let par = cached("literal");
    let ser = reproduce::reproduce(
        &files(),
        &ReproduceOptions {
            only_variant: Some("literal".into()),
            skip_choices: true,
            parallel: false,
            ..Default::default()
        },
    )
    .unwrap();
    for (a, b) in par
        .default_result()
        .cells
        .iter()
        .zip(&ser.default_result().cells)
    {
        assert_eq!(a.to_bits(), b.to_bits());
    }
    for (g, o) in &par.default_result().outcomes {
        assert_eq!(o, &ser.default_result().outcomes[g], "group {g}");
    }
}
