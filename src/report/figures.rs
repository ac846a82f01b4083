//! The paper's figures (Figs. 2-5) and two more (passive torque-angle, moment arms) as
//! [`crate::plot::Figure`]s, with the CSV of the curves behind each.

use std::fmt::Write as _;

use super::csv;

use crate::plot::{palette, Chart, Figure, Series};
use crate::protocol::{fmt_speed, Outcome, Quantity, Series as DataSeries, SeriesKey};
use crate::reproduce::{FigureSpec, Reproduction};
use crate::spec::protocols::Mode;

/// A figure and the CSV of its curves.
pub struct Drawn {
    pub file: String,
    pub figure: Figure,
    pub csv: String,
}

const W: u32 = 900;
const H: u32 = 600;

fn group_label(rep: &Reproduction, key: &str) -> String {
    rep.paper
        .group
        .iter()
        .find(|g| g.key == key)
        .map(|g| g.label.clone())
        .unwrap_or_else(|| key.to_string())
}

fn outcome<'a>(rep: &'a Reproduction, group: &str) -> Option<&'a Outcome> {
    rep.default_result().outcomes.get(group)
}

fn xy(s: &DataSeries, x: &str, y: &str) -> Vec<(f64, f64)> {
    match (s.column(x), s.column(y)) {
        (Some(a), Some(b)) => a.iter().copied().zip(b.iter().copied()).collect(),
        _ => Vec::new(),
    }
}

/// Curves to CSV: one block per curve, `curve,x,y`.
fn curves_csv(header: &[String], x: &str, y: &str, charts: &[Chart]) -> String {
    let mut out = String::new();
    for h in header {
        let _ = writeln!(out, "# {}", csv::comment(h));
    }
    let _ = writeln!(out, "panel,curve,{},{}", csv::field(x), csv::field(y));
    for c in charts {
        for s in &c.series {
            let (title, label) = (csv::quoted(&c.title), csv::quoted(&s.label));
            for (a, b) in &s.points {
                let _ = writeln!(out, "{title},{label},{a},{b}");
            }
        }
    }
    out
}

/// Build every figure of the paper spec.
pub fn figures(rep: &Reproduction, header: &[String]) -> Vec<Drawn> {
    rep.paper
        .figure
        .iter()
        .filter_map(|f| figure(rep, f, header))
        .collect()
}

fn figure(rep: &Reproduction, f: &FigureSpec, header: &[String]) -> Option<Drawn> {
    let mut header = header.to_vec();
    header.push(format!(
        "{} (variant {})",
        f.title,
        rep.default_result().config.name
    ));
    let (charts, x, y) = match f.kind.as_str() {
        "time" => {
            let series: Vec<&str> = f
                .series
                .as_deref()
                .unwrap_or("")
                .split_whitespace()
                .collect();
            let charts: Vec<Chart> = series
                .iter()
                .map(|key| {
                    let key: SeriesKey = key
                        .parse()
                        .unwrap_or_else(|_| SeriesKey::new(key, "", None));
                    let dir = key.direction();
                    let joint = rep
                        .labels
                        .joint(rep.labels.joint_of(dir).unwrap_or("joint"));
                    let mut c = Chart::new(
                        format!("{} ({})", rep.labels.direction(dir), key.protocol()),
                        "time (s)",
                        if f.columns.iter().any(|c| c.contains("excitation")) {
                            "torque (N m) / excitation x 100"
                        } else {
                            "torque (N m)"
                        },
                    );
                    let mut k = 0;
                    for g in &f.groups {
                        let Some(s) = outcome(rep, g).and_then(|o| o.series.get(&key)) else {
                            continue;
                        };
                        for col in &f.columns {
                            let mut pts = xy(s, "time_s", col);
                            let label = if col.contains("excitation") {
                                for p in &mut pts {
                                    p.1 *= 100.0;
                                }
                                format!("{}: agonist excitation x 100", group_label(rep, g))
                            } else {
                                format!("{}: net {joint} torque", group_label(rep, g))
                            };
                            c.series.push(if col.contains("excitation") {
                                Series::dashed(label, pts, palette(k))
                            } else {
                                Series::line(label, pts, palette(k))
                            });
                            k += 1;
                        }
                    }
                    c
                })
                .collect();
            (charts, "time_s", "value")
        }
        "torque_angle" => {
            let iso = f.isometric.as_deref().unwrap_or("isometric_torque_angle");
            let kin = f.isokinetic.as_deref().unwrap_or("isokinetic");
            let charts = f
                .directions
                .iter()
                .map(|d| {
                    let mut c = Chart::new(
                        rep.labels.direction(d).to_string(),
                        rep.labels
                            .angle_axis(rep.labels.joint_of(d).unwrap_or("joint")),
                        "peak-effort torque (N m)",
                    );
                    let mut k = 0;
                    for g in &f.groups {
                        let Some(o) = outcome(rep, g) else { continue };
                        if let Some(s) = o.series.get(format!("{iso}.{d}").as_str()) {
                            c.series.push(Series::line(
                                format!("{}: isometric", group_label(rep, g)),
                                xy(s, "angle_deg", "torque_nm"),
                                palette(k),
                            ));
                            k += 1;
                        }
                        for sp in &f.speeds {
                            for mode in ["shortening", "lengthening"] {
                                let key =
                                    format!("{kin}.{d}.{mode}_{}", fmt_speed(sp.to_radians()));
                                if let Some(s) = o.series.get(key.as_str()) {
                                    let label =
                                        format!("{}: {sp} deg/s {mode}", group_label(rep, g));
                                    let pts = xy(s, "angle_deg", "torque_nm");
                                    c.series.push(if mode == "lengthening" {
                                        Series::dashed(label, pts, palette(k))
                                    } else {
                                        Series::line(label, pts, palette(k))
                                    });
                                    k += 1;
                                }
                            }
                        }
                    }
                    c
                })
                .collect();
            (charts, "angle_deg", "torque_nm")
        }
        "torque_velocity" => {
            let kin = f.isokinetic.as_deref().unwrap_or("isokinetic");
            let norm = f.normalise_by.as_deref().unwrap_or("rapid_isometric");
            let charts = f
                .directions
                .iter()
                .map(|d| {
                    let joint = rep.labels.joint(rep.labels.joint_of(d).unwrap_or("joint"));
                    let mut c = Chart::new(
                        rep.labels.direction(d).to_string(),
                        format!("{joint} velocity (deg/s, + = lengthening, - = shortening)"),
                        format!("peak torque / {} peak torque", norm.replace('_', "-")),
                    );
                    c.note = f.note.clone();
                    for (k, g) in f.groups.iter().enumerate() {
                        let Some(o) = outcome(rep, g) else { continue };
                        let iso_key = SeriesKey::new(norm, d, None).measure(Quantity::PeakTorque);
                        let Some(iso) = o.values.get(&iso_key) else {
                            continue;
                        };
                        let mut pts = vec![(0.0, 1.0)];
                        for (key, v) in &o.values {
                            let s = key.series();
                            let Some(sweep) = s.sweep() else { continue };
                            if s.protocol() != kin
                                || s.direction() != d
                                || key.quantity() != Quantity::PeakTorque
                            {
                                continue;
                            }
                            let sp = sweep.speed_deg_s();
                            let x = match sweep.mode {
                                Mode::Lengthening => sp,
                                Mode::Shortening => -sp,
                            };
                            pts.push((x, v / iso));
                        }
                        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                        c.series
                            .push(Series::line(group_label(rep, g), pts, palette(k)));
                    }
                    c
                })
                .collect();
            (charts, "velocity_deg_s", "normalised_peak_torque")
        }
        "series_xy" => {
            let key = f.series.clone().unwrap_or_default();
            let (xk, yk) = (
                f.x.clone().unwrap_or_default(),
                f.y.clone().unwrap_or_default(),
            );
            let joint = key
                .parse::<SeriesKey>()
                .ok()
                .and_then(|k| rep.labels.joint_of(k.direction()).map(str::to_string))
                .unwrap_or_else(|| "joint".into());
            let mut c = Chart::new(
                f.title.clone(),
                rep.labels.angle_axis(&joint),
                f.y_title
                    .clone()
                    .unwrap_or_else(|| match rep.labels.positive(&joint) {
                        Some(p) => format!("net torque (N m, + = {p})"),
                        None => "net torque (N m)".into(),
                    }),
            );
            for (k, g) in f.groups.iter().enumerate() {
                if let Some(s) = outcome(rep, g).and_then(|o| o.series.get(key.as_str())) {
                    c.series.push(Series::line(
                        group_label(rep, g),
                        xy(s, &xk, &yk),
                        palette(k),
                    ));
                }
            }
            (vec![c], "angle_deg", "torque_nm")
        }
        "moment_arms" => {
            // The first group of the paper file (the reference subject: young male).
            let first = rep.paper.group.first()?;
            let model = rep.default_result().models.get(&first.key)?;
            let joint = model.coordinate(f.joint.as_deref().unwrap_or(""))?.0;
            let (from, to) = (f.from_deg.unwrap_or(15.0), f.to_deg.unwrap_or(-45.0));
            let name = &model.coordinates[joint].name;
            let mut c = Chart::new(
                format!("moment arms about {name}"),
                rep.labels.angle_axis(name),
                f.y_title
                    .clone()
                    .unwrap_or_else(|| match rep.labels.positive(name) {
                        Some(p) => format!("moment arm (mm, + = {p} moment)"),
                        None => "moment arm (mm)".into(),
                    }),
            );
            let mut q = vec![0.0; model.nq()];
            for (name, v) in &rep.holds {
                if let Some(c) = model.coordinate(name) {
                    q[c.0] = *v;
                }
            }
            let curves = crate::report::moment_arm_curves(model, &q, joint, from, to, 1.0).ok()?;
            for (k, (name, pts)) in curves.into_iter().enumerate() {
                c.series.push(Series::line(
                    name,
                    pts.into_iter().map(|(a, r, _)| (a, r * 1000.0)).collect(),
                    palette(k),
                ));
            }
            (vec![c], "angle_deg", "moment_arm_mm")
        }
        _ => return None,
    };
    let csv = curves_csv(&header, x, y, &charts);
    let mut fig = Figure::row(charts, W, H);
    let single = fig.panels.len() == 1;
    if let Some(first) = fig.panels.first_mut() {
        if single {
            first.title = f.title.clone();
        } else {
            first.title = format!("{} | {}", f.title, first.title);
        }
    }
    Some(Drawn {
        file: f.file.clone(),
        figure: fig,
        csv,
    })
}
