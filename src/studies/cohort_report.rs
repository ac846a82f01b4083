//! The complete outputs of a cohort, from its rows alone (so that a one-machine run and a merge
//! of shards write the same bytes): `study.json`, `subjects.csv`, `summary.csv`, `report.md`
//! and the figure `fig_outcomes.svg/png`.

use std::collections::BTreeMap;

use super::shards::{table, Column, Meta};
use crate::plot::{self, palette, Chart, Figure, Series};
use crate::report::csv as rcsv;
use crate::study::sobol_indices::quantile;

/// Most outcomes drawn in the figure (every outcome is in the tables).
pub const MAX_FIGURE_PANELS: usize = 24;
/// Percentiles of `summary.csv`.
pub const PERCENTILES: [f64; 5] = [5.0, 25.0, 50.0, 75.0, 95.0];

/// Summary statistics of one quantity in one group.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub n: usize,
    pub mean: f64,
    /// Sample SD (n - 1); NaN for one subject.
    pub sd: f64,
    /// At [`PERCENTILES`] (Hyndman & Fan type 7).
    pub percentiles: [f64; 5],
}

/// Mean, SD and percentiles of `x` (non-finite values are left out).
pub fn summarise(x: &[f64]) -> Summary {
    let mut v: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n as f64;
    let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n as f64 - 1.0);
    Summary {
        n,
        mean,
        sd: if n > 1 { var.sqrt() } else { f64::NAN },
        percentiles: PERCENTILES.map(|p| quantile(&v, p / 100.0)),
    }
}

/// The table as columns: the group label of each row, and each value column.
struct Parsed {
    labels: Vec<String>,
    columns: Vec<Vec<f64>>,
}

fn parse(meta: &Meta, header: &str, rows: &[String]) -> Result<Parsed, String> {
    let text = table(header, rows);
    let recs = rcsv::records(&text, ',')?;
    let ng = meta.groups.len();
    let nv = meta.parameters.len() + meta.outcomes.len();
    let mut p = Parsed {
        labels: Vec::new(),
        columns: vec![Vec::new(); nv],
    };
    for (line, r) in recs.iter().skip(1) {
        if r.len() != 1 + ng + nv {
            return Err(format!(
                "subjects table line {line}: {} fields, expected {}",
                r.len(),
                1 + ng + nv
            ));
        }
        p.labels.push(r[1..1 + ng].join(" "));
        for (c, f) in p.columns.iter_mut().zip(&r[1 + ng..]) {
            c.push(
                f.parse()
                    .map_err(|_| format!("subjects table line {line}: `{f}` is not a number"))?,
            );
        }
    }
    Ok(p)
}

/// The header of `subjects.csv`.
pub fn header(meta: &Meta) -> String {
    let mut h = vec!["subject".to_string()];
    h.extend(meta.groups.iter().cloned());
    h.extend(
        meta.parameters
            .iter()
            .chain(&meta.outcomes)
            .map(Column::header),
    );
    rcsv::record(h.iter().map(String::as_str))
}

/// Every complete output, in file-name order of writing.
pub fn complete(
    meta: &Meta,
    header: &str,
    rows: &[String],
) -> Result<Vec<(String, Vec<u8>)>, String> {
    let p = parse(meta, header, rows)?;
    let mut groups: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    if !meta.groups.is_empty() {
        for (i, l) in p.labels.iter().enumerate() {
            groups.entry(l.as_str()).or_default().push(i);
        }
    }
    let mut sets: Vec<(&str, Vec<usize>)> = vec![("all", (0..p.labels.len()).collect())];
    sets.extend(groups);
    let columns: Vec<&Column> = meta.parameters.iter().chain(&meta.outcomes).collect();
    let mut summary = String::from("group,quantity,unit,n,mean,sd,p5,p25,p50,p75,p95\n");
    let mut md_rows = String::new();
    for (ci, col) in columns.iter().enumerate() {
        for (label, idx) in &sets {
            let x: Vec<f64> = idx.iter().map(|&i| p.columns[ci][i]).collect();
            let s = summarise(&x);
            let pct: Vec<String> = s.percentiles.iter().map(|v| format!("{v:?}")).collect();
            summary.push_str(&format!(
                "{},{},{},{},{:?},{:?},{}\n",
                rcsv::field(label),
                rcsv::field(&col.key),
                rcsv::field(&col.unit),
                s.n,
                s.mean,
                s.sd,
                pct.join(",")
            ));
            md_rows.push_str(&format!(
                "| {} | {} | {} | {} | {:.6} | {:.6} | {:.6} | {:.6} | {:.6} |\n",
                col.key,
                col.unit,
                label,
                s.n,
                s.mean,
                s.sd,
                s.percentiles[0],
                s.percentiles[2],
                s.percentiles[4]
            ));
        }
    }
    let fig = figure(meta, &p, &sets[1..]);
    let svg = plot::render_svg(&fig).map_err(|e| e.to_string())?;
    let png = plot::render_png(&fig).map_err(|e| e.to_string())?;
    let json = serde_json::to_string_pretty(meta).unwrap_or_default() + "\n";
    Ok(vec![
        ("study.json".into(), json.into_bytes()),
        ("subjects.csv".into(), table(header, rows).into_bytes()),
        ("summary.csv".into(), summary.into_bytes()),
        (
            "report.md".into(),
            report(meta, rows.len(), &md_rows).into_bytes(),
        ),
        ("fig_outcomes.svg".into(), svg.into_bytes()),
        ("fig_outcomes.png".into(), png),
    ])
}

fn report(meta: &Meta, n: usize, rows: &str) -> String {
    let mut s = format!(
        "# Virtual cohort\n\n{n} subjects of the study with sha256 `{}` (seed {}, generator `{}`, \
         musclesim {}), on `{}` with `{}`.\n\n",
        meta.study_sha256, meta.seed, meta.generator, meta.musclesim, meta.model, meta.protocols
    );
    s.push_str(
        "Every subject's sampled values and outcomes are in `subjects.csv`; every group's \
                mean, SD and percentiles (5, 25, 50, 75, 95) of every column in `summary.csv`; \
                the outcomes' empirical distribution functions by group in `fig_outcomes.svg`.\n\n",
    );
    s.push_str("| quantity | unit | group | n | mean | SD | p5 | p50 | p95 |\n|---|---|---|---:|---:|---:|---:|---:|---:|\n");
    s.push_str(rows);
    s
}

/// One panel per outcome (at most [`MAX_FIGURE_PANELS`]): the empirical distribution function
/// of each group (all subjects when the cohort has no groups).
fn figure(meta: &Meta, p: &Parsed, groups: &[(&str, Vec<usize>)]) -> Figure {
    let all: Vec<(&str, Vec<usize>)> = vec![("all", (0..p.labels.len()).collect())];
    let groups = if groups.is_empty() { &all[..] } else { groups };
    let first = meta.parameters.len();
    let panels: Vec<Chart> = meta
        .outcomes
        .iter()
        .take(MAX_FIGURE_PANELS)
        .enumerate()
        .map(|(k, col)| {
            let mut c = Chart::new(
                col.key.clone(),
                format!("{} ({})", col.key, col.unit),
                "fraction of subjects",
            );
            for (gi, (label, idx)) in groups.iter().enumerate() {
                let mut x: Vec<f64> = idx
                    .iter()
                    .map(|&i| p.columns[first + k][i])
                    .filter(|v| v.is_finite())
                    .collect();
                x.sort_by(f64::total_cmp);
                let n = x.len() as f64;
                // A step function: up by 1/n at each value.
                let pts = x
                    .iter()
                    .enumerate()
                    .flat_map(|(i, &v)| [(v, i as f64 / n), (v, (i + 1) as f64 / n)])
                    .collect();
                c.series
                    .push(Series::line(label.to_string(), pts, palette(gi)));
            }
            c.y_range = Some((0.0, 1.0));
            c
        })
        .collect();
    let columns = panels.len().clamp(1, 3);
    let rows = panels.len().div_ceil(columns).max(1);
    Figure {
        panels,
        columns,
        width: 600 * columns as u32,
        height: 400 * rows as u32,
    }
}
