//! The complete outputs of a sensitivity study, from its tables alone (so that a one-machine
//! run and a merge of shards write the same bytes): `study.json`, `attribution.csv`,
//! `elasticity.csv`, `sobol_rows.csv` and `sobol.csv`, `report.md`, and the figures
//! `fig_attribution` (stacked bars of each change's share), `fig_elasticity` (tornado chart) and
//! `fig_sobol` (first- and total-order indices with their bootstrap intervals), SVG and PNG.

use std::collections::BTreeMap;

use super::shards::{table, Meta};
use crate::plot::{self, palette, Chart, Color, Figure, Legend, Series, SeriesStyle};
use crate::report::csv as rcsv;
use crate::study::sobol_indices::{estimate, Bootstrap, SaltelliDesign, SobolIndices};

/// The figures number the outcomes; report.md lists them.
const INDEX_NOTE: &str = "outcome i as numbered in report.md";

/// One row of `attribution.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct ShareRow {
    pub outcome: String,
    pub change: String,
    pub total: f64,
    pub share_apply: f64,
    pub share_remove: f64,
}

impl ShareRow {
    /// The mean of the two one-at-a-time shares (from the baseline and from the other group).
    pub fn share(&self) -> f64 {
        0.5 * (self.share_apply + self.share_remove)
    }
}

fn records(text: &str) -> Result<Vec<Vec<String>>, String> {
    Ok(rcsv::records(text, ',')?
        .into_iter()
        .skip(1)
        .map(|(_, r)| r)
        .collect())
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or(f64::NAN)
}

/// The rows of `attribution.csv`.
pub fn share_rows(text: &str) -> Result<Vec<ShareRow>, String> {
    records(text)?
        .into_iter()
        .map(|r| match r.as_slice() {
            [outcome, _, change, _, _, total, _, _, sa, sr] => Ok(ShareRow {
                outcome: outcome.clone(),
                change: change.clone(),
                total: num(total),
                share_apply: num(sa),
                share_remove: num(sr),
            }),
            _ => Err(format!("attribution.csv: a row of {} fields", r.len())),
        })
        .collect()
}

/// Whether `change` (`vmax = 8`, `soleus.f0 x 0.7`) changes parameter `name`.
fn changes_parameter(change: &str, name: &str) -> bool {
    change.split_whitespace().next() == Some(name)
}

/// The claim's verdict on one outcome, as a report line.
fn verdict(rows: &[&ShareRow], largest: &[String]) -> (bool, String) {
    let mut changes: Vec<&&ShareRow> = rows.iter().filter(|r| r.change != "interaction").collect();
    changes.sort_by(|a, b| b.share().total_cmp(&a.share()));
    let top: Vec<&str> = changes
        .iter()
        .take(largest.len())
        .map(|r| r.change.as_str())
        .collect();
    let holds = largest
        .iter()
        .all(|p| top.iter().any(|c| changes_parameter(c, p)));
    let shares: Vec<String> = changes
        .iter()
        .map(|r| format!("{} {:.1} %", r.change, 100.0 * r.share()))
        .collect();
    let mut line = shares.join(", ");
    if !holds {
        if let (Some(first), Some(second)) = (changes.first(), changes.get(1)) {
            line.push_str(&format!(
                "; `{}` dominates, {:.1} points above `{}`",
                first.change,
                100.0 * (first.share() - second.share()),
                second.change
            ));
        }
    }
    (holds, line)
}

/// The report's section on the attribution and the study's claim.
fn attribution_section(meta: &Meta, rows: &[ShareRow]) -> String {
    let (baseline, other) = meta.attribution.clone().unwrap_or_default();
    let mut s = format!(
        "## Attribution of the {other} - {baseline} differences\n\nEach change of the `{other}` \
         rules applied alone to the `{baseline}` model (share_apply) and removed alone from the \
         `{other}` model (share_remove), as shares of the difference; `interaction` is what the \
         one-at-a-time effects leave out. Every row is in `attribution.csv`.\n\n\
         | outcome | change | difference | share applied | share removed |\n|---|---|---:|---:|---:|\n"
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {:.6} | {:.4} | {:.4} |\n",
            r.outcome, r.change, r.total, r.share_apply, r.share_remove
        ));
    }
    let Some(claim) = &meta.claim else {
        return s;
    };
    let mut all = true;
    let mut lines = String::new();
    for o in &claim.outcomes {
        let mine: Vec<&ShareRow> = rows.iter().filter(|r| &r.outcome == o).collect();
        let (holds, line) = verdict(&mine, &claim.largest);
        all &= holds && !mine.is_empty();
        let word = if holds { "holds" } else { "does not hold" };
        lines.push_str(&format!(
            "- `{o}`: {word} (mean of the two shares: {line})\n"
        ));
    }
    s.push_str(&format!(
        "\n### The claim: the changes of {} are the {} largest shares\n\n{}\n\n**{}** on this model.\n\n{lines}",
        claim.largest.iter().map(|p| format!("`{p}`")).collect::<Vec<_>>().join(" and "),
        claim.largest.len(),
        claim.source,
        if all { "It holds" } else { "It does not hold" }
    ));
    s
}

/// Stacked bars: one bar per outcome, a segment per change (mean share), the interaction last.
fn attribution_figure(rows: &[ShareRow]) -> Chart {
    let mut outcomes: Vec<&str> = Vec::new();
    let mut changes: Vec<&str> = Vec::new();
    for r in rows {
        if !outcomes.contains(&r.outcome.as_str()) {
            outcomes.push(&r.outcome);
        }
        if !changes.contains(&r.change.as_str()) {
            changes.push(&r.change);
        }
    }
    let mut c = Chart::new(
        "Attribution: share of each change (mean of applied and removed)",
        "outcome (index, see the note)",
        "share of the difference",
    );
    c.note = Some(INDEX_NOTE.into());
    let mut pos = vec![0.0; outcomes.len()];
    let mut neg = vec![0.0; outcomes.len()];
    for (ci, ch) in changes.iter().enumerate() {
        let mut pts = Vec::new();
        for r in rows.iter().filter(|r| r.change == *ch) {
            let Some(i) = outcomes.iter().position(|o| *o == r.outcome) else {
                continue;
            };
            let v = r.share();
            let slot = if v >= 0.0 { &mut pos[i] } else { &mut neg[i] };
            let (lo, hi) = (*slot, *slot + v);
            *slot = hi;
            pts.extend([(i as f64, lo), (i as f64, hi), (f64::NAN, f64::NAN)]);
        }
        c.series.push(bar(ch, pts, palette(ci), 24));
    }
    c.x_range = Some((-0.7, outcomes.len() as f64 - 0.3));
    c.legend = Legend::Right;
    c
}

/// A series of thick segments (bars) between NaN-separated point pairs.
fn bar(label: &str, points: Vec<(f64, f64)>, color: Color, width: u32) -> Series {
    Series {
        label: label.to_string(),
        points,
        style: SeriesStyle::Line {
            color,
            width,
            dashed: false,
        },
    }
}

/// Tornado chart: each outcome's elasticities to each parameter as horizontal bars.
fn elasticity_figure(text: &str) -> Result<Chart, String> {
    let rows = records(text)?;
    let mut c = Chart::new(
        "Local elasticities d ln(outcome) / d ln(parameter)",
        "elasticity",
        "outcome (index, see the note)",
    );
    let mut outcomes: Vec<String> = Vec::new();
    let mut params: Vec<String> = Vec::new();
    for r in &rows {
        if !outcomes.contains(&r[0]) {
            outcomes.push(r[0].clone());
        }
        if !params.contains(&r[2]) {
            params.push(r[2].clone());
        }
    }
    let np = params.len().max(1) as f64;
    for (pi, p) in params.iter().enumerate() {
        let mut pts = Vec::new();
        for r in rows.iter().filter(|r| &r[2] == p) {
            let Some(i) = outcomes.iter().position(|o| o == &r[0]) else {
                continue;
            };
            let y = i as f64 + (pi as f64 + 0.5) / np * 0.8 - 0.4;
            pts.extend([(0.0, y), (num(&r[3]), y), (f64::NAN, f64::NAN)]);
        }
        c.series
            .push(bar(p, pts, palette(pi), (12.0 / np).max(3.0) as u32));
    }
    c.note = Some(INDEX_NOTE.into());
    c.y_range = Some((-0.7, outcomes.len() as f64 - 0.3));
    c.vlines.push((0.0, String::new()));
    c.legend = Legend::Right;
    Ok(c)
}

/// The Sobol indices of every outcome from the design rows (`row,outcome...`).
pub fn sobol_indices(meta: &Meta, rows: &[String]) -> Result<Vec<SobolIndices>, String> {
    let Some(s) = &meta.sobol else {
        return Ok(Vec::new());
    };
    let d = meta.parameters.len();
    let design = SaltelliDesign::new(s.base, d, s.seed).map_err(|e| e.to_string())?;
    let mut outputs: Vec<Vec<f64>> = vec![Vec::with_capacity(rows.len()); meta.outcomes.len()];
    for r in rows {
        for (k, f) in r.split(',').skip(1).enumerate() {
            if let Some(o) = outputs.get_mut(k) {
                o.push(num(f));
            }
        }
    }
    let b = Bootstrap {
        resamples: s.resamples,
        seed: s.seed,
        confidence: s.confidence,
    };
    outputs
        .iter()
        .zip(&meta.outcomes)
        .map(|(o, c)| {
            estimate(&design, o, &b).map_err(|e| format!("Sobol indices of {}: {e}", c.key))
        })
        .collect()
}

fn sobol_csv(meta: &Meta, idx: &[SobolIndices]) -> String {
    let mut s = String::from(
        "outcome,unit,parameter,first,first_low,first_high,total,total_low,total_high,variance\n",
    );
    for (o, x) in meta.outcomes.iter().zip(idx) {
        for (p, (f, t)) in meta.parameters.iter().zip(x.first.iter().zip(&x.total)) {
            s.push_str(&format!(
                "{},{},{},{:?},{:?},{:?},{:?},{:?},{:?},{:?}\n",
                rcsv::field(&o.key),
                rcsv::field(&o.unit),
                rcsv::field(&p.key),
                f.estimate,
                f.low,
                f.high,
                t.estimate,
                t.low,
                t.high,
                x.variance
            ));
        }
    }
    s
}

/// One panel per outcome (at most 12): first (circle) and total (right of it) order with the
/// bootstrap interval as a vertical segment.
fn sobol_figure(meta: &Meta, idx: &[SobolIndices]) -> Vec<Chart> {
    let names: Vec<String> = meta.parameters.iter().map(|p| p.key.clone()).collect();
    meta.outcomes
        .iter()
        .zip(idx)
        .take(12)
        .map(|(o, x)| {
            let mut c = Chart::new(
                o.key.clone(),
                "parameter (index, see the note)",
                "Sobol index",
            );
            for (k, (label, list, dx)) in [
                ("first order", &x.first, -0.1),
                ("total order", &x.total, 0.1),
            ]
            .into_iter()
            .enumerate()
            {
                let pts: Vec<(f64, f64)> = list
                    .iter()
                    .enumerate()
                    .map(|(i, v)| (i as f64 + dx, v.estimate))
                    .collect();
                let seg = list
                    .iter()
                    .enumerate()
                    .flat_map(|(i, v)| {
                        [
                            (i as f64 + dx, v.low),
                            (i as f64 + dx, v.high),
                            (f64::NAN, f64::NAN),
                        ]
                    })
                    .collect();
                c.series.push(bar("", seg, palette(k), 2));
                c.series.push(Series::markers(label, pts, palette(k), None));
            }
            c.note = Some(
                names
                    .iter()
                    .enumerate()
                    .map(|(i, n)| format!("{i}: {n}"))
                    .collect::<Vec<_>>()
                    .join("; "),
            );
            c.x_range = Some((-0.5, names.len() as f64 - 0.5));
            c
        })
        .collect()
}

fn render(
    name: &str,
    panels: Vec<Chart>,
    files: &mut Vec<(String, Vec<u8>)>,
) -> Result<(), String> {
    if panels.is_empty() {
        return Ok(());
    }
    let columns = panels.len().clamp(1, 3);
    let rows = panels.len().div_ceil(columns);
    let fig = Figure {
        panels,
        columns,
        width: 900 * columns as u32,
        height: 600 * rows as u32,
    };
    files.push((
        format!("{name}.svg"),
        plot::render_svg(&fig)
            .map_err(|e| e.to_string())?
            .into_bytes(),
    ));
    files.push((
        format!("{name}.png"),
        plot::render_png(&fig).map_err(|e| e.to_string())?,
    ));
    Ok(())
}

/// The tables of a sensitivity run: attribution and elasticity CSV texts (when asked for) and
/// the Sobol design rows.
pub struct Tables<'a> {
    pub attribution: Option<&'a str>,
    pub elasticity: Option<&'a str>,
    pub sobol_header: &'a str,
    pub sobol_rows: &'a [String],
}

/// Every complete output.
pub fn complete(meta: &Meta, t: &Tables) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut files = vec![(
        "study.json".to_string(),
        (serde_json::to_string_pretty(meta).unwrap_or_default() + "\n").into_bytes(),
    )];
    let mut report = format!(
        "# Sensitivity study\n\nStudy sha256 `{}`, musclesim {}, on `{}` with `{}`.\n\n",
        meta.study_sha256, meta.musclesim, meta.model, meta.protocols
    );
    report.push_str("Outcomes, as the figures number them:\n\n");
    for (i, o) in meta.outcomes.iter().enumerate() {
        report.push_str(&format!("{i}. `{}` ({})\n", o.key, o.unit));
    }
    report.push('\n');
    let mut figures: BTreeMap<&str, Vec<Chart>> = BTreeMap::new();
    if let Some(a) = t.attribution {
        let rows = share_rows(a)?;
        report.push_str(&attribution_section(meta, &rows));
        figures.insert("fig_attribution", vec![attribution_figure(&rows)]);
        files.push(("attribution.csv".into(), a.as_bytes().to_vec()));
    }
    if let Some(e) = t.elasticity {
        report.push_str("\n## Local elasticities\n\nCentral differences in log space, the step halved until two estimates agree; every value, step and agreement in `elasticity.csv`.\n\n| outcome | parameter | elasticity | step |\n|---|---|---:|---:|\n");
        for r in records(e)? {
            report.push_str(&format!(
                "| {} | {} | {} | {} |\n",
                r[0],
                r[2],
                short(&r[3]),
                short(&r[4])
            ));
        }
        figures.insert("fig_elasticity", vec![elasticity_figure(e)?]);
        files.push(("elasticity.csv".into(), e.as_bytes().to_vec()));
    }
    if meta.sobol.is_some() {
        let idx = sobol_indices(meta, t.sobol_rows)?;
        let csv = sobol_csv(meta, &idx);
        report.push_str(&format!("\n## Sobol indices\n\nSaltelli 2010 first order and Jansen total order on a scrambled Sobol design of {} rows, with percentile bootstrap intervals; every index in `sobol.csv`, every model run in `sobol_rows.csv`.\n\n| outcome | parameter | first | 95 % interval | total | 95 % interval |\n|---|---|---:|---|---:|---|\n", t.sobol_rows.len()));
        for r in records(&csv)? {
            report.push_str(&format!(
                "| {} | {} | {} | {} .. {} | {} | {} .. {} |\n",
                r[0],
                r[2],
                short(&r[3]),
                short(&r[4]),
                short(&r[5]),
                short(&r[6]),
                short(&r[7]),
                short(&r[8])
            ));
        }
        figures.insert("fig_sobol", sobol_figure(meta, &idx));
        files.push(("sobol.csv".into(), csv.into_bytes()));
        files.push((
            "sobol_rows.csv".into(),
            table(t.sobol_header, t.sobol_rows).into_bytes(),
        ));
    }
    files.push(("report.md".into(), report.into_bytes()));
    for (name, panels) in figures {
        render(name, panels, &mut files)?;
    }
    Ok(files)
}

/// A CSV number for the report: 4 significant decimals, or the text as is.
fn short(s: &str) -> String {
    match s.parse::<f64>() {
        Ok(v) => format!("{v:.4}"),
        Err(_) => s.to_string(),
    }
}
