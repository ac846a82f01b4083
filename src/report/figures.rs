//! The figures of the reference file, or those built from the protocols
//! ([`crate::reproduce::derived`]): torque over time, torque over the angle, peak torque over
//! velocity, power over the angle, one series' columns, moment arms; as
//! [`crate::plot::Figure`]s, with the CSV of the curves behind each.

use std::fmt::Write as _;

use super::csv;

use crate::plot::{palette, Chart, Figure, Series};
use crate::protocol::{Outcome, Quantity, Series as DataSeries, SeriesKey, Sweep};
use crate::reproduce::{
    FigureSpec, MomentArmsFigure, PowerFigure, Reproduction, SeriesXyFigure, TimeFigure,
    TorqueAngleFigure, TorqueVelocityFigure,
};
use crate::spec::protocols::Mode;

/// A figure of the paper file that cannot be built, and why (never skipped silently: the
/// results folder is not written without it).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("figure `{file}` cannot be drawn: {reason}")]
pub struct FigureError {
    /// The figure's `file` in `paper.toml`.
    pub file: String,
    pub reason: String,
}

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

/// Build every figure of the paper spec; the first that cannot be built is the error.
pub fn figures(rep: &Reproduction, header: &[String]) -> Result<Vec<Drawn>, FigureError> {
    rep.paper
        .figure
        .iter()
        .map(|f| {
            figure(rep, f, header).map_err(|reason| FigureError {
                file: f.file().to_string(),
                reason,
            })
        })
        .collect()
}

/// The charts of a figure and the names of its CSV's x and y columns.
type Charts = (Vec<Chart>, &'static str, &'static str);

/// One figure, or why it cannot be built.
fn figure(rep: &Reproduction, f: &FigureSpec, header: &[String]) -> Result<Drawn, String> {
    let mut header = header.to_vec();
    header.push(format!(
        "{} (variant {})",
        f.title(),
        rep.default_result().config.name
    ));
    let (charts, x, y) = match f {
        FigureSpec::Time(t) => time_charts(rep, t),
        FigureSpec::TorqueAngle(t) => torque_angle_charts(rep, t),
        FigureSpec::Power(p) => power_charts(rep, p),
        FigureSpec::TorqueVelocity(t) => torque_velocity_charts(rep, t),
        FigureSpec::SeriesXy(s) => series_xy_chart(rep, s),
        FigureSpec::MomentArms(m) => moment_arm_chart(rep, m)?,
    };
    let csv = curves_csv(&header, x, y, &charts);
    let mut fig = Figure::row(charts, W, H);
    let single = fig.panels.len() == 1;
    if let Some(first) = fig.panels.first_mut() {
        if single {
            first.title = f.title().to_string();
        } else {
            first.title = format!("{} | {}", f.title(), first.title);
        }
    }
    Ok(Drawn {
        file: f.file().to_string(),
        figure: fig,
        csv,
    })
}

/// The label of the joint a direction moves (`joint` when the file has no such direction).
fn joint_of<'a>(rep: &'a Reproduction, direction: &str) -> &'a str {
    rep.labels.joint_of(direction).unwrap_or("joint")
}

/// One panel per series: the chosen columns of every group over time.
fn time_charts(rep: &Reproduction, f: &TimeFigure) -> Charts {
    let excitation = f.columns.iter().any(|c| c.contains("excitation"));
    let charts = f
        .series
        .iter()
        .map(|key| {
            let dir = key.direction();
            let joint = rep.labels.joint(joint_of(rep, dir));
            let mut c = Chart::new(
                format!("{} ({})", rep.labels.direction(dir), key.protocol()),
                "time (s)",
                if excitation {
                    "torque (N m) / excitation x 100"
                } else {
                    "torque (N m)"
                },
            );
            let mut k = 0;
            for g in &f.groups {
                let Some(s) = outcome(rep, g).and_then(|o| o.series.get(key)) else {
                    continue;
                };
                for col in &f.columns {
                    let mut pts = xy(s, "time_s", col);
                    let series = if col.contains("excitation") {
                        for p in &mut pts {
                            p.1 *= 100.0;
                        }
                        let label = format!("{}: agonist excitation x 100", group_label(rep, g));
                        Series::dashed(label, pts, palette(k))
                    } else {
                        let label = format!("{}: net {joint} torque", group_label(rep, g));
                        Series::line(label, pts, palette(k))
                    };
                    c.series.push(series);
                    k += 1;
                }
            }
            c
        })
        .collect();
    (charts, "time_s", "value")
}

/// One panel per direction: every group's isometric curve and isokinetic runs.
fn torque_angle_charts(rep: &Reproduction, f: &TorqueAngleFigure) -> Charts {
    let charts = f
        .directions
        .iter()
        .map(|d| {
            let mut c = Chart::new(
                rep.labels.direction(d).to_string(),
                rep.labels.angle_axis(joint_of(rep, d)),
                "peak-effort torque (N m)",
            );
            let mut k = 0;
            for g in &f.groups {
                let Some(o) = outcome(rep, g) else { continue };
                let isometric = f.isometric.as_ref().map(|p| SeriesKey::new(p, d, None));
                if let Some(s) = isometric.and_then(|k| o.series.get(&k)) {
                    c.series.push(Series::line(
                        format!("{}: isometric", group_label(rep, g)),
                        xy(s, "angle_deg", "torque_nm"),
                        palette(k),
                    ));
                    k += 1;
                }
                let Some(isokinetic) = &f.isokinetic else {
                    continue;
                };
                for sp in &f.speeds {
                    for mode in [Mode::Shortening, Mode::Lengthening] {
                        let sweep = Sweep {
                            mode,
                            speed: sp.to_radians(),
                        };
                        let Some(s) = o.series.get(&SeriesKey::new(isokinetic, d, Some(sweep)))
                        else {
                            continue;
                        };
                        let label = format!("{}: {sp} deg/s {}", group_label(rep, g), mode.name());
                        let pts = xy(s, "angle_deg", "torque_nm");
                        c.series.push(match mode {
                            Mode::Lengthening => Series::dashed(label, pts, palette(k)),
                            Mode::Shortening => Series::line(label, pts, palette(k)),
                        });
                        k += 1;
                    }
                }
            }
            c
        })
        .collect();
    (charts, "angle_deg", "torque_nm")
}

/// One panel per direction: each group's isokinetic peak torques over the signed speed,
/// divided by the normalising protocol's peak torque (the isometric point at speed 0), or the
/// peak torques themselves without one.
fn torque_velocity_charts(rep: &Reproduction, f: &TorqueVelocityFigure) -> Charts {
    let charts = f
        .directions
        .iter()
        .map(|d| {
            let joint = rep.labels.joint(joint_of(rep, d));
            let mut c = Chart::new(
                rep.labels.direction(d).to_string(),
                format!("{joint} velocity (deg/s, + = lengthening, - = shortening)"),
                match &f.normalise_by {
                    Some(n) => format!("peak torque / {} peak torque", n.replace('_', "-")),
                    None => "peak torque (N m)".to_string(),
                },
            );
            c.note = f.note.clone();
            for (k, g) in f.groups.iter().enumerate() {
                let Some(o) = outcome(rep, g) else { continue };
                let (iso, mut pts) = match &f.normalise_by {
                    Some(n) => {
                        let key = SeriesKey::new(n, d, None).measure(Quantity::PeakTorque);
                        let Some(iso) = o.values.get(&key) else {
                            continue;
                        };
                        (*iso, vec![(0.0, 1.0)])
                    }
                    None => (1.0, Vec::new()),
                };
                for (key, v) in &o.values {
                    let s = key.series();
                    let Some(sweep) = s.sweep() else { continue };
                    if s.protocol() != f.isokinetic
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
    let y = match f.normalise_by {
        Some(_) => "normalised_peak_torque",
        None => "peak_torque_nm",
    };
    (charts, "velocity_deg_s", y)
}

/// One panel per direction: the power P = tau omega (W; the torque in the direction times the
/// joint's angular speed, the mechanical power of a rotation, positive when the agonists do
/// work: the "joint power" of Winter, Biomechanics and Motor Control of Human Movement, chapter
/// "Mechanical work, energy, and power") over the angle of each isokinetic shortening run
/// (which moves the joint in the tested direction, so omega is the run's speed), for each
/// group.
fn power_charts(rep: &Reproduction, f: &PowerFigure) -> Charts {
    let charts = f
        .directions
        .iter()
        .map(|d| {
            let mut c = Chart::new(
                rep.labels.direction(d).to_string(),
                rep.labels.angle_axis(joint_of(rep, d)),
                "power (W)",
            );
            let mut k = 0;
            for g in &f.groups {
                let Some(o) = outcome(rep, g) else { continue };
                for sp in &f.speeds {
                    let sweep = Sweep {
                        mode: Mode::Shortening,
                        speed: sp.to_radians(),
                    };
                    let key = SeriesKey::new(&f.isokinetic, d, Some(sweep));
                    let Some(s) = o.series.get(&key) else {
                        continue;
                    };
                    let pts = xy(s, "angle_deg", "torque_nm")
                        .into_iter()
                        .map(|(a, tau)| (a, tau * sweep.speed))
                        .collect();
                    let label = format!("{}: {sp} deg/s", group_label(rep, g));
                    c.series.push(Series::line(label, pts, palette(k)));
                    k += 1;
                }
            }
            c
        })
        .collect();
    (charts, "angle_deg", "power_w")
}

/// One series' columns `x` and `y`, a curve per group.
fn series_xy_chart(rep: &Reproduction, f: &SeriesXyFigure) -> Charts {
    let joint = joint_of(rep, f.series.direction());
    let y_title = f
        .y_title
        .clone()
        .unwrap_or_else(|| match rep.labels.positive(joint) {
            Some(p) => format!("net torque (N m, + = {p})"),
            None => "net torque (N m)".into(),
        });
    let mut c = Chart::new(f.title.clone(), rep.labels.angle_axis(joint), y_title);
    for (k, g) in f.groups.iter().enumerate() {
        if let Some(s) = outcome(rep, g).and_then(|o| o.series.get(&f.series)) {
            c.series.push(Series::line(
                group_label(rep, g),
                xy(s, &f.x, &f.y),
                palette(k),
            ));
        }
    }
    (vec![c], "angle_deg", "torque_nm")
}

/// Every muscle's moment arm about the joint over the range, on the model of the paper file's
/// first group (the reference subject), at the protocols' held posture. Errors: no group, a
/// joint the model does not have, or a posture of the range the position stage refuses.
fn moment_arm_chart(rep: &Reproduction, f: &MomentArmsFigure) -> Result<Charts, String> {
    let first = rep
        .paper
        .group
        .first()
        .ok_or("the paper file has no group, whose model it would draw")?;
    let model = rep
        .default_result()
        .models
        .get(&first.key)
        .ok_or_else(|| format!("no model was built for group `{}`", first.key))?;
    let joint = model
        .coordinate(&f.joint)
        .ok_or_else(|| {
            let names = model.coordinate_names();
            format!(
                "the model has no moving joint `{}` (it has {})",
                f.joint,
                names.join(", ")
            )
        })?
        .0;
    let name = &model.coordinates[joint].name;
    let y_title = f
        .y_title
        .clone()
        .unwrap_or_else(|| match rep.labels.positive(name) {
            Some(p) => format!("moment arm (mm, + = {p} moment)"),
            None => "moment arm (mm)".into(),
        });
    let mut c = Chart::new(
        format!("moment arms about {name}"),
        rep.labels.angle_axis(name),
        y_title,
    );
    let mut q = model.default_q();
    for (name, v) in &rep.holds {
        if let Some(c) = model.coordinate(name) {
            q[c.0] = *v;
        }
    }
    let curves = crate::report::moment_arm_curves(model, &q, joint, f.from_deg, f.to_deg, 1.0)
        .map_err(|e| {
            format!(
                "the moment arms about `{name}` from {} to {} deg: {e}",
                f.from_deg, f.to_deg
            )
        })?;
    for (k, (name, pts)) in curves.into_iter().enumerate() {
        c.series.push(Series::line(
            name,
            pts.into_iter().map(|(a, r, _)| (a, r * 1000.0)).collect(),
            palette(k),
        ));
    }
    Ok((vec![c], "angle_deg", "moment_arm_mm"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{reproduce, ModelFiles, ReproduceOptions};

    /// The shipped model's cells only (no series, one variant): the moment-arm figure needs
    /// only the models.
    fn shipped() -> Reproduction {
        let opts = ReproduceOptions {
            only_variant: Some("best-fit".into()),
            skip_choices: true,
            skip_series: true,
            parallel: true,
            ..Default::default()
        };
        reproduce(&ModelFiles::embedded(), &opts).expect("the shipped model reproduces")
    }

    /// Regression: a moment-arm figure whose joint the model lacks was dropped with `.ok()?`,
    /// and the results folder was written without it and without a word.
    #[test]
    fn a_figure_that_cannot_be_drawn_is_an_error_not_a_missing_file() {
        let mut rep = shipped();
        let all = figures(&rep, &[]).expect("the shipped figures draw");
        assert_eq!(all.len(), rep.paper.figure.len());
        assert!(all.iter().any(|d| d.file == "fig_moment_arms"));
        for f in &mut rep.paper.figure {
            if let FigureSpec::MomentArms(m) = f {
                m.joint = "ankle_x".into();
            }
        }
        let e = figures(&rep, &[])
            .err()
            .expect("an unknown joint is an error");
        assert_eq!(e.file, "fig_moment_arms");
        assert_eq!(
            e.reason,
            "the model has no moving joint `ankle_x` (it has knee_r, ankle_r)"
        );
        // Nothing is written: the folder would lack the figure the paper file asks for.
        let dir =
            std::env::temp_dir().join(format!("musclesim-figure-error-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let w = crate::report::write_results(&rep, &dir, &[]).expect_err("no results folder");
        assert_eq!(w.path, "fig_moment_arms.svg");
        assert!(w.message.contains("`ankle_x`"), "{}", w.message);
        assert!(!dir.exists());
    }
}
