//! The reproduction as text: the Markdown report, one CSV per table, the JSON object, and the
//! terminal tables.

use super::csv;
use std::fmt::Write as _;

use crate::reproduce::{cells_json, CellSpec, ConfigResult, Reproduction};

/// musclesim's version, recorded in every output.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

fn fmt_value(c: &CellSpec, v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    match c.unit() {
        "ms" | "%" => format!("{v:.1}"),
        _ => format!("{v:.1}"),
    }
}

fn fmt_diff(c: &CellSpec, v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    let (d, u) = c.difference(v);
    format!("{d:+.1} {u}")
}

/// Provenance lines (version, inputs, integrator), shared by every output.
pub fn provenance(rep: &Reproduction) -> Vec<String> {
    let mut v = vec![format!("musclesim {VERSION}")];
    for s in &rep.sources {
        v.push(format!("input {} {} sha256 {}", s.role, s.path, s.sha256));
    }
    v.push(format!(
        "integrator {:?} rtol {:e} atol {:e} (on normalised states), output interval {} s",
        rep.integrator.method,
        rep.integrator.rtol,
        rep.integrator.atol,
        rep.integrator.output_interval
    ));
    for (name, i) in &rep.protocol_integrators {
        v.push(format!(
            "integrator of protocol {name}: {:?} rtol {:e} atol {:e}",
            i.method, i.rtol, i.atol
        ));
    }
    v.push(format!(
        "default variant {}",
        rep.default_variant.as_deref().unwrap_or("none")
    ));
    v
}

fn variant_title(rep: &Reproduction, r: &ConfigResult) -> String {
    if r.config.variant == rep.default_variant {
        format!("{} (default)", r.config.name)
    } else {
        r.config.name.clone()
    }
}

/// The table of one paper table's cells, all variants side by side.
fn table_md(rep: &Reproduction, table: &str, out: &mut String) {
    let mut head = String::from("| cell | paper |");
    let mut rule = String::from("|---|---:|");
    for r in &rep.variants {
        let _ = write!(head, " {} | diff |", variant_title(rep, r));
        rule.push_str("---:|---:|");
    }
    head.push_str(" experimental mean (SD) | notes |");
    rule.push_str("---|---|");
    let _ = writeln!(out, "{head}\n{rule}");
    for (i, c) in rep.paper.cell.iter().enumerate() {
        if c.table.get_ref() != table {
            continue;
        }
        let _ = write!(out, "| {} {}, {} | {} |", c.id, c.row, c.column, c.paper);
        for r in &rep.variants {
            let v = r.cells[i];
            let mark = if c.within(&rep.paper, v) {
                ""
            } else {
                " (miss)"
            };
            let _ = write!(out, " {}{} | {} |", fmt_value(c, v), mark, fmt_diff(c, v));
        }
        let mut notes = Vec::new();
        if !c.scored {
            notes.push("not scored (repeats another cell)".to_string());
        }
        if let Some(n) = &c.inconsistency {
            notes.push(format!("paper inconsistency: {n}"));
        }
        if let Some(m) = &c.miss {
            notes.push(format!("declared miss: {}", m.reason));
        }
        let _ = writeln!(
            out,
            " {} | {} |",
            c.experimental.join("; "),
            notes.join("; ")
        );
    }
    out.push('\n');
}

/// The Markdown report.
pub fn report_md(rep: &Reproduction, figures: &[String]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# musclesim reproduction of {}\n", rep.paper.title);
    let (w, n) = rep.within_count();
    let _ = writeln!(
        out,
        "Default variant `{}`: **{w} of {n} scored cells within {} % (values) or {} points (ratios, losses) of the paper's simulated values.**\n",
        rep.default_variant.as_deref().unwrap_or("none"),
        rep.paper.tolerance_percent,
        rep.paper.tolerance_points
    );
    for r in &rep.variants {
        let (mut w, mut n) = (0, 0);
        for (c, v) in rep.paper.cell.iter().zip(&r.cells) {
            if c.scored {
                n += 1;
                w += usize::from(c.within(&rep.paper, *v));
            }
        }
        let _ = writeln!(out, "- variant `{}`: {w}/{n} within", variant_title(rep, r));
    }
    out.push_str("\nEach value column is musclesim's; `diff` is the difference from the paper's simulated value (percent for values, points for ratios and losses); `(miss)` marks a cell outside the tolerance.");
    if let Some(note) = &rep.paper.note {
        let _ = write!(out, " {note}");
    }
    out.push_str("\n\n");
    out.push_str("## Provenance\n\n");
    for p in provenance(rep) {
        let _ = writeln!(out, "- {p}");
    }
    let groups: Vec<String> = rep
        .paper
        .group
        .iter()
        .map(|g| format!("{} ({} {})", g.key, g.age, g.sex))
        .collect();
    let _ = writeln!(out, "- subjects {}", groups.join(", "));
    let s = &rep.stats;
    let _ = writeln!(
        out,
        "- work: {} simulations ({:.1} simulated seconds), {} steady-state solves, {} integrator steps ({} rejected), {} derivative evaluations\n",
        s.simulations, s.simulated_seconds, s.steady_state_solves, s.steps, s.rejected_steps, s.evaluations
    );
    for t in &rep.paper.table {
        let _ = writeln!(out, "## {}\n", t.name);
        table_md(rep, &t.name, &mut out);
    }
    misses_md(rep, &mut out);
    choices_md(rep, &mut out);
    out.push_str("## Qualitative findings\n\n");
    for (claim, ok) in qualitative(rep) {
        let _ = writeln!(
            out,
            "- {} {claim}",
            if ok { "[x]" } else { "[ ] NOT REPRODUCED:" }
        );
    }
    out.push_str("\n## Figures\n\nThe paper's figures have no tabulated data: comparing them with musclesim's is visual.\n\n");
    for f in figures {
        let _ = writeln!(out, "- `{f}.svg` / `{f}.png`");
    }
    out.push('\n');
    out
}

/// The declared misses of the default variant, when any cell declares one.
fn misses_md(rep: &Reproduction, out: &mut String) {
    let misses: Vec<&CellSpec> = rep.paper.cell.iter().filter(|c| c.miss.is_some()).collect();
    if !misses.is_empty() {
        out.push_str("## Declared misses (default variant)\n\n| cell | paper | musclesim | pinned | reason |\n|---|---:|---:|---:|---|\n");
        for c in misses {
            let i = rep
                .paper
                .cell
                .iter()
                .position(|x| x.id == c.id)
                .unwrap_or(0);
            let v = rep.default_result().cells[i];
            if let Some(m) = &c.miss {
                let _ = writeln!(
                    out,
                    "| {} | {} | {} | {} | {} |",
                    c.id,
                    c.paper,
                    fmt_value(c, v),
                    m.value,
                    m.reason
                );
            }
        }
        out.push('\n');
    }
}

/// Each modelling choice's effect on every scored cell, when the run has choices.
fn choices_md(rep: &Reproduction, out: &mut String) {
    if !rep.choices.is_empty() {
        out.push_str("## Modelling choices\n\nEach choice is applied alone on top of the default variant; the entries are its effect on each cell (musclesim's value with the choice minus without it; ms, N m, W or points), and the last row counts the cells within tolerance.\n\n");
        let mut head = String::from("| cell | default |");
        let mut rule = String::from("|---|---:|");
        for c in &rep.choices {
            let _ = write!(head, " {} |", c.config.name);
            rule.push_str("---:|");
        }
        let _ = writeln!(out, "{head}\n{rule}");
        let base = rep.default_result();
        for (i, c) in rep.paper.cell.iter().enumerate() {
            if !c.scored {
                continue;
            }
            let _ = write!(out, "| {} | {} |", c.id, fmt_value(c, base.cells[i]));
            for ch in &rep.choices {
                let d = ch.cells[i] - base.cells[i];
                let _ = write!(out, " {d:+.2} |");
            }
            out.push('\n');
        }
        let _ = write!(out, "| within |");
        let (w, _) = rep.within_count();
        let _ = write!(out, " {w} |");
        for ch in &rep.choices {
            let w = rep
                .paper
                .cell
                .iter()
                .zip(&ch.cells)
                .filter(|(c, v)| c.scored && c.within(&rep.paper, **v))
                .count();
            let _ = write!(out, " {w} |");
        }
        out.push_str("\n\n");
    }
}

fn value(rep: &Reproduction, id: &str) -> f64 {
    rep.paper
        .cell
        .iter()
        .position(|c| c.id == id)
        .map(|i| rep.default_result().cells[i])
        .unwrap_or(f64::NAN)
}

/// The paper's qualitative findings (`[[finding]]` of the paper file), checked on the default
/// variant: each claim with whether every one of its comparisons holds.
pub fn qualitative(rep: &Reproduction) -> Vec<(String, bool)> {
    rep.paper
        .finding
        .iter()
        .map(|f| {
            let holds = f.all.iter().all(|c| {
                let a = value(rep, c.cell.get_ref());
                let a = if c.complement { 100.0 - a } else { a };
                a > value(rep, c.exceeds.get_ref())
            });
            (f.claim.clone(), holds)
        })
        .collect()
}

/// One CSV for a paper table: a row per cell, a column per variant.
pub fn table_csv(rep: &Reproduction, table: &str) -> String {
    let mut out = String::new();
    for p in provenance(rep) {
        let _ = writeln!(out, "# {}", csv::comment(&p));
    }
    let _ = writeln!(
        out,
        "# {}",
        csv::comment(&format!(
            "{table} of {}; values in the unit column",
            rep.paper.title
        ))
    );
    let mut head = String::from("id,row,column,unit,paper");
    for r in &rep.variants {
        let _ = write!(head, ",{}", csv::field(&r.config.name));
    }
    let _ = writeln!(out, "{head},within_default");
    for (i, c) in rep.paper.cell.iter().enumerate() {
        if c.table.get_ref() != table {
            continue;
        }
        let _ = write!(
            out,
            "{},{},{},{},{}",
            csv::field(&c.id),
            csv::quoted(&c.row),
            csv::quoted(&c.column),
            csv::field(c.unit()),
            c.paper
        );
        for r in &rep.variants {
            let _ = write!(out, ",{}", r.cells[i]);
        }
        let _ = writeln!(
            out,
            ",{}",
            c.within(&rep.paper, rep.default_result().cells[i])
        );
    }
    out
}

/// The `--json` object: the default variant's cells under the paper's keys, every variant's
/// under `variants`, and the work done under `run`.
pub fn reproduction_json(rep: &Reproduction, wall_seconds: f64) -> serde_json::Value {
    let mut root = cells_json(&rep.paper, &rep.default_result().cells);
    let mut variants = serde_json::json!({});
    for r in &rep.variants {
        variants[&r.config.name] = cells_json(&rep.paper, &r.cells);
    }
    let (w, n) = rep.within_count();
    root["variants"] = variants;
    root["variant"] = serde_json::json!(rep.default_variant);
    root["within"] = serde_json::json!({"cells": w, "scored": n});
    root["musclesim_version"] = serde_json::json!(VERSION);
    root["inputs"] = serde_json::json!(rep.sources);
    root["integrator"] = serde_json::json!({
        "method": rep.integrator.method, "rtol": rep.integrator.rtol, "atol": rep.integrator.atol
    });
    root["units"] = serde_json::json!({"times": "ms", "torques": "N m", "powers": "W", "ratios_and_losses": "percent"});
    root["run"] = serde_json::json!({
        "wall_seconds": wall_seconds,
        "simulations": rep.stats.simulations,
        "steady_state_solves": rep.stats.steady_state_solves,
        "simulated_seconds": rep.stats.simulated_seconds,
        "integrator_steps": rep.stats.steps,
        "rejected_steps": rep.stats.rejected_steps,
        "derivative_evaluations": rep.stats.evaluations,
    });
    root
}

/// The tables as plain text for the terminal.
pub fn terminal_tables(rep: &Reproduction) -> String {
    let mut out = String::new();
    let names: Vec<String> = rep.variants.iter().map(|r| variant_title(rep, r)).collect();
    for t in rep.paper.table.iter().map(|t| t.name.as_str()) {
        let _ = writeln!(out, "{t}");
        let _ = write!(out, "  {:<58} {:>7}", "cell", "paper");
        for n in &names {
            let _ = write!(out, " {n:>20}");
        }
        out.push('\n');
        for (i, c) in rep.paper.cell.iter().enumerate() {
            if c.table.get_ref() != t {
                continue;
            }
            let label = format!("{}, {}", c.row, c.column);
            let _ = write!(out, "  {label:<58} {:>7}", c.paper);
            for r in &rep.variants {
                let v = r.cells[i];
                let s = format!(
                    "{} ({}){}",
                    fmt_value(c, v),
                    fmt_diff(c, v),
                    if c.within(&rep.paper, v) { " " } else { "*" }
                );
                let _ = write!(out, " {s:>20}");
            }
            out.push('\n');
        }
        out.push('\n');
    }
    out.push_str("  * outside the tolerance\n");
    out
}
