//! The reproduction as text: the Markdown report, one CSV per table, the CSV of every outcome,
//! the JSON object, and the terminal tables. Every word about the reference values comes from
//! the reference file (`source`, `title`, tables, cells, findings); without a reference file
//! the report is the protocols' outcomes for the model's groups.

use super::csv;
use std::fmt::Write as _;

use crate::protocol::MeasureKey;
use crate::reproduce::{cells_json, CellSpec, ConfigResult, GroupSpec, Reproduction};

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

/// The head of the reference-value column: the reference file's `source`, else `paper`.
fn reference_head(rep: &Reproduction) -> &str {
    rep.paper.source.as_deref().unwrap_or("paper")
}

/// The reference values in a sentence: `the values of SOURCE`, else the paper's simulated
/// values.
fn reference_values(rep: &Reproduction) -> String {
    match &rep.paper.source {
        Some(s) => format!("the values of {s}"),
        None => "the paper's simulated values".into(),
    }
}

/// One reference value in a sentence.
fn reference_value(rep: &Reproduction) -> String {
    match &rep.paper.source {
        Some(s) => format!("the value of {s}"),
        None => "the paper's simulated value".into(),
    }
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
    let mut head = format!("| cell | {} |", reference_head(rep));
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
            notes.push(format!("{} inconsistency: {n}", reference_head(rep)));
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

/// The Markdown report: the reference file's tables beside musclesim's values, or (without a
/// reference file) every outcome of the protocols for each group.
pub fn report_md(rep: &Reproduction, figures: &[String]) -> String {
    if !rep.reference {
        return outcomes_report_md(rep, figures);
    }
    let mut out = String::new();
    let _ = writeln!(out, "# musclesim reproduction of {}\n", rep.paper.title);
    let (w, n) = rep.within_count();
    let _ = writeln!(
        out,
        "Default variant `{}`: **{w} of {n} scored cells within {} % (values) or {} points (ratios, losses) of {}.**\n",
        rep.default_variant.as_deref().unwrap_or("none"),
        rep.paper.tolerance_percent,
        rep.paper.tolerance_points,
        reference_values(rep)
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
    let _ = write!(out, "\nEach value column is musclesim's; `diff` is the difference from {} (percent for values, points for ratios and losses); `(miss)` marks a cell outside the tolerance.", reference_value(rep));
    if let Some(note) = &rep.paper.note {
        let _ = write!(out, " {note}");
    }
    out.push_str("\n\n");
    provenance_md(rep, &mut out);
    for t in &rep.paper.table {
        let _ = writeln!(out, "## {}\n", t.name);
        table_md(rep, &t.name, &mut out);
    }
    misses_md(rep, &mut out);
    choices_md(rep, &mut out);
    if !rep.paper.finding.is_empty() {
        out.push_str("## Qualitative findings\n\n");
        for (claim, ok) in qualitative(rep) {
            let _ = writeln!(
                out,
                "- {} {claim}",
                if ok { "[x]" } else { "[ ] NOT REPRODUCED:" }
            );
        }
        out.push('\n');
    }
    figures_md(rep, figures, &mut out);
    out
}

/// The report of a folder without a reference file: the protocols' outcomes per group.
fn outcomes_report_md(rep: &Reproduction, figures: &[String]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# musclesim results of {}\n", rep.paper.title);
    let _ = writeln!(
        out,
        "Every protocol of the protocol file, run for {} group{} of the model (variant `{}`). The folder has no reference file (`paper.toml`), so nothing is compared; `outcomes.csv` holds every value at full precision.\n",
        rep.paper.group.len(),
        if rep.paper.group.len() == 1 { "" } else { "s" },
        rep.default_result().config.name
    );
    provenance_md(rep, &mut out);
    out.push_str("## Outcomes\n\n");
    let mut head = String::from("| outcome | unit |");
    let mut rule = String::from("|---|---|");
    for g in &rep.paper.group {
        let _ = write!(head, " {} |", g.label);
        rule.push_str("---:|");
    }
    let _ = writeln!(out, "{head}\n{rule}");
    for key in outcome_keys(rep) {
        let _ = write!(
            out,
            "| {} (`{key}`) | {} |",
            outcome_label(rep, &key),
            key.quantity().unit()
        );
        for g in &rep.paper.group {
            let v = group_value(rep, &g.key, &key);
            let _ = write!(out, " {} |", fmt_outcome(v));
        }
        out.push('\n');
    }
    out.push('\n');
    figures_md(rep, figures, &mut out);
    out
}

/// Every outcome key of the default variant, over all groups, in key order.
fn outcome_keys(rep: &Reproduction) -> Vec<MeasureKey> {
    let mut keys: Vec<MeasureKey> = Vec::new();
    for o in rep.default_result().outcomes.values() {
        for k in o.values.keys() {
            if !keys.contains(k) {
                keys.push(k.clone());
            }
        }
    }
    keys.sort();
    keys
}

/// `flexion, isokinetic shortening_120: peak_torque`: the direction's label, the protocol and
/// sweep, and the quantity, in the protocol file's words.
fn outcome_label(rep: &Reproduction, key: &MeasureKey) -> String {
    let s = key.series();
    let sweep = s.sweep().map(|w| format!(" {w}")).unwrap_or_default();
    format!(
        "{}, {}{sweep}: {}",
        rep.labels.direction(s.direction()),
        s.protocol(),
        key.quantity().name().replace('_', " ")
    )
}

fn group_value(rep: &Reproduction, group: &str, key: &MeasureKey) -> f64 {
    rep.default_result()
        .outcomes
        .get(group)
        .and_then(|o| o.values.get(key))
        .copied()
        .unwrap_or(f64::NAN)
}

/// Five significant digits (values of s, N m, W and deg alike).
fn fmt_outcome(v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    let digits = 4 - (v.abs().max(1e-300).log10().floor() as i32).clamp(-6, 4);
    format!("{v:.*}", digits.max(0) as usize)
}

/// The provenance list, with the groups run and the work done.
fn provenance_md(rep: &Reproduction, out: &mut String) {
    out.push_str("## Provenance\n\n");
    for p in provenance(rep) {
        let _ = writeln!(out, "- {p}");
    }
    let groups: Vec<String> = rep
        .paper
        .group
        .iter()
        .map(|g| format!("{} ({})", g.key, group_subject(rep, g)))
        .collect();
    let _ = writeln!(out, "- subjects {}", groups.join(", "));
    let s = &rep.stats;
    let _ = writeln!(
        out,
        "- work: {} simulations ({:.1} simulated seconds), {} steady-state solves, {} integrator steps ({} rejected), {} derivative evaluations\n",
        s.simulations, s.simulated_seconds, s.steady_state_solves, s.steps, s.rejected_steps, s.evaluations
    );
}

/// A group's rules as written (`old male`), or, for a group without rules, the subject its
/// model was built for (`young male 1.75 m`, `height: not given`).
fn group_subject(rep: &Reproduction, g: &GroupSpec) -> String {
    let rules: Vec<&str> = [g.age.as_deref(), g.sex.as_deref()]
        .into_iter()
        .flatten()
        .collect();
    if !rules.is_empty() {
        return rules.join(" ");
    }
    rep.default_result()
        .models
        .get(&g.key)
        .map(|m| m.subject.label())
        .unwrap_or_else(|| crate::subject::height_text(None))
}

/// The list of figures, with where they come from.
fn figures_md(rep: &Reproduction, figures: &[String], out: &mut String) {
    out.push_str("## Figures\n\n");
    if rep.figures_from_protocols {
        let why = match rep.reference {
            true => "the reference file lists no `[[figure]]`",
            false => "no reference file",
        };
        let _ = writeln!(
            out,
            "Built from the protocols ({why}); each CSV beside its figure holds the curves.\n"
        );
    } else if rep.paper.source.is_none() {
        out.push_str("The paper's figures have no tabulated data: comparing them with musclesim's is visual.\n\n");
    } else {
        out.push_str(
            "As the reference file lists them; each CSV beside its figure holds the curves.\n\n",
        );
    }
    for f in figures {
        let _ = writeln!(out, "- `{f}.svg` / `{f}.png`");
    }
    out.push('\n');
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

/// Every outcome of the default variant: a row per outcome key, a column per group (full
/// precision; empty where a group has no such outcome).
pub fn outcomes_csv(rep: &Reproduction) -> String {
    let mut out = String::new();
    for p in provenance(rep) {
        let _ = writeln!(out, "# {}", csv::comment(&p));
    }
    let _ = writeln!(
        out,
        "# {}",
        csv::comment(&format!(
            "every outcome of the protocols, variant {}; values in the unit column",
            rep.default_result().config.name
        ))
    );
    let mut head = String::from("key,protocol,direction,sweep,quantity,unit");
    for g in &rep.paper.group {
        let _ = write!(head, ",{}", csv::field(&g.key));
    }
    let _ = writeln!(out, "{head}");
    for key in outcome_keys(rep) {
        let s = key.series();
        let sweep = s.sweep().map(|w| w.to_string()).unwrap_or_default();
        let _ = write!(
            out,
            "{},{},{},{},{},{}",
            csv::field(&key.to_string()),
            csv::field(s.protocol()),
            csv::field(s.direction()),
            csv::field(&sweep),
            key.quantity().name(),
            csv::field(key.quantity().unit())
        );
        for g in &rep.paper.group {
            let v = group_value(rep, &g.key, &key);
            if v.is_finite() {
                let _ = write!(out, ",{v}");
            } else {
                out.push(',');
            }
        }
        out.push('\n');
    }
    out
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
    let mut head = format!("id,row,column,unit,{}", csv::field(reference_head(rep)));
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
    if !rep.reference {
        let mut outcomes = serde_json::json!({});
        for (g, o) in &rep.default_result().outcomes {
            let mut values = serde_json::json!({});
            for (k, v) in &o.values {
                values[k.to_string()] = if v.is_finite() {
                    serde_json::json!(v)
                } else {
                    serde_json::Value::Null
                };
            }
            outcomes[g] = values;
        }
        root["outcomes"] = outcomes;
        root["units"] = serde_json::json!({"outcomes": "each key's own, as `run --json` gives them: times s, torques N m, powers W, `angle` rad, `peak_angle_deg` deg"});
    }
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
    if !rep.reference {
        return terminal_outcomes(rep);
    }
    let names: Vec<String> = rep.variants.iter().map(|r| variant_title(rep, r)).collect();
    for t in rep.paper.table.iter().map(|t| t.name.as_str()) {
        let _ = writeln!(out, "{t}");
        let _ = write!(out, "  {:<58} {:>7}", "cell", reference_head(rep));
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

/// The outcomes of a folder without a reference file, for the terminal: a line per outcome, a
/// column per group.
fn terminal_outcomes(rep: &Reproduction) -> String {
    let mut out = String::new();
    let _ = write!(out, "  {:<58} {:>5}", "outcome", "unit");
    for g in &rep.paper.group {
        let _ = write!(out, " {:>14}", g.key);
    }
    out.push('\n');
    for key in outcome_keys(rep) {
        let _ = write!(
            out,
            "  {:<58} {:>5}",
            key.to_string(),
            key.quantity().unit()
        );
        for g in &rep.paper.group {
            let _ = write!(out, " {:>14}", fmt_outcome(group_value(rep, &g.key, &key)));
        }
        out.push('\n');
    }
    out
}
