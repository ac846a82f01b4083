//! Time series as CSV (with `#` header comments) and as OpenSim storage text (`.sto`), so that
//! results open in OpenSim's plotter.

use std::fmt::Write as _;

use super::csv;
use crate::protocol::Series;

/// Named columns of equal length; the first is the independent variable.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

fn num(v: f64) -> String {
    if v.is_finite() {
        // Shortest representation that reads back to the same f64.
        format!("{v:?}")
    } else {
        "nan".into()
    }
}

impl Table {
    /// CSV with the header comments first.
    pub fn to_csv(&self, header: &[String]) -> String {
        let mut out = String::new();
        for h in header {
            let _ = writeln!(out, "# {}", csv::comment(h));
        }
        let _ = writeln!(
            out,
            "{}",
            csv::record(self.columns.iter().map(String::as_str))
        );
        for r in &self.rows {
            let line: Vec<String> = r.iter().map(|v| num(*v)).collect();
            let _ = writeln!(out, "{}", line.join(","));
        }
        out
    }

    /// OpenSim storage format, version 1 (tab-separated, `endheader`).
    pub fn to_sto(&self, name: &str, header: &[String], in_degrees: bool) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "{name}");
        let _ = writeln!(out, "version=1");
        let _ = writeln!(out, "nRows={}", self.rows.len());
        let _ = writeln!(out, "nColumns={}", self.columns.len());
        let _ = writeln!(out, "inDegrees={}", if in_degrees { "yes" } else { "no" });
        for h in header {
            let _ = writeln!(out, "{}", h.replace('\n', " "));
        }
        let _ = writeln!(out, "endheader");
        let _ = writeln!(out, "{}", self.columns.join("\t"));
        for r in &self.rows {
            let line: Vec<String> = r.iter().map(|v| num(*v)).collect();
            let _ = writeln!(out, "{}", line.join("\t"));
        }
        out
    }

    /// Read back an OpenSim storage file written by [`Table::to_sto`] (header up to
    /// `endheader`, then tab-separated columns).
    pub fn from_sto(text: &str) -> Result<Table, String> {
        let mut lines = text.lines();
        for l in lines.by_ref() {
            if l.trim() == "endheader" {
                break;
            }
        }
        let head = lines.next().ok_or("no column header after `endheader`")?;
        parse_rows(head, lines, '\t')
    }

    /// Read back a CSV written by [`Table::to_csv`] (comments skipped; fields by RFC 4180, so
    /// a column name may hold commas, quotes and line breaks).
    pub fn from_csv(text: &str) -> Result<Table, String> {
        let mut records = csv::records(text, ',')?.into_iter();
        let (_, head) = records.next().ok_or("empty CSV")?;
        let rows = records.map(|(_, r)| r);
        table_of(
            head.into_iter().map(|s| s.trim().to_string()).collect(),
            rows,
        )
    }
}

/// Column names and rows of number fields into a table (every row as long as the header).
fn table_of(
    columns: Vec<String>,
    records: impl Iterator<Item = Vec<String>>,
) -> Result<Table, String> {
    let mut rows = Vec::new();
    for (i, fields) in records.enumerate() {
        let r: Result<Vec<f64>, _> = fields.iter().map(|s| s.trim().parse::<f64>()).collect();
        let r = r.map_err(|e| format!("row {}: {e}", i + 1))?;
        if r.len() != columns.len() {
            return Err(format!(
                "row {} has {} values, the header {}",
                i + 1,
                r.len(),
                columns.len()
            ));
        }
        rows.push(r);
    }
    Ok(Table { columns, rows })
}

/// A header line and rows of numbers separated by `sep` (blank lines skipped).
fn parse_rows<'a>(
    head: &str,
    lines: impl Iterator<Item = &'a str>,
    sep: char,
) -> Result<Table, String> {
    let columns: Vec<String> = head.split(sep).map(|s| s.trim().to_string()).collect();
    table_of(
        columns,
        lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split(sep).map(str::to_string).collect()),
    )
}

/// A protocol series as CSV.
pub fn series_csv(header: &[String], title: &str, s: &Series) -> String {
    let mut h = header.to_vec();
    h.push(title.to_string());
    let n = s.columns.first().map(|c| c.1.len()).unwrap_or(0);
    let t = Table {
        columns: s.columns.iter().map(|c| c.0.clone()).collect(),
        rows: (0..n)
            .map(|i| {
                s.columns
                    .iter()
                    .map(|c| c.1.get(i).copied().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect(),
    };
    t.to_csv(&h)
}

/// The output columns of a simulation of `model`, in the order [`record_rows`] fills them:
/// `time`, every coordinate, every coordinate's `.speed`, per muscle its `.excitation`,
/// `.activation`, `.fiber_length`, `.fiber_velocity`, `.pennation`, `.tendon_force`,
/// `.active_fiber_force`, `.passive_fiber_force` and `.moment_arm.<coordinate>` per coordinate
/// it spans, then per coordinate `.muscle_moment`, `.reaction` and `.acceleration`. They
/// depend on the model only: a caller that simulates one model many times (the Python package)
/// names them once.
pub fn output_columns(model: &crate::model::Model) -> Vec<String> {
    let mut columns = vec!["time".to_string()];
    for c in &model.coordinates {
        columns.push(c.name.clone());
    }
    for c in &model.coordinates {
        columns.push(format!("{}.speed", c.name));
    }
    for u in &model.muscles {
        let n = &u.muscle.name;
        for q in [
            "excitation",
            "activation",
            "fiber_length",
            "fiber_velocity",
            "pennation",
            "tendon_force",
            "active_fiber_force",
            "passive_fiber_force",
        ] {
            columns.push(format!("{n}.{q}"));
        }
        for c in &u.coordinates {
            columns.push(format!("{n}.moment_arm.{}", model.coordinates[*c].name));
        }
    }
    for c in &model.coordinates {
        columns.push(format!("{}.muscle_moment", c.name));
        columns.push(format!("{}.reaction", c.name));
        columns.push(format!("{}.acceleration", c.name));
    }
    columns
}

/// The states of a run at the output times `t_i = min(i dt, t_end)`, `i = 0..=round(t_end /
/// dt)` (only `t = 0` when `dt` is not positive), taken from the integrator's dense output
/// while it runs ([`GridSampler::observe`] in the observer), so that no step of the solution is
/// kept. Each time is interpolated in the first step whose end reaches it, the step
/// [`crate::integrate::Trajectory::state_at`] would use, so the samples are the ones a kept
/// trajectory gives, bit for bit.
#[derive(Clone, Debug)]
pub struct GridSampler {
    dt: f64,
    t_end: f64,
    dim: usize,
    /// Output times not yet reached.
    next: usize,
    /// The last step's end state, for times past a run that stopped early.
    last: Vec<f64>,
    /// `dim` values per output time reached, in time order.
    states: Vec<f64>,
}

impl GridSampler {
    /// A sampler every `dt` seconds over [0, t_end] of a state of `dim` values.
    pub fn new(dt: f64, t_end: f64, dim: usize) -> Self {
        GridSampler {
            dt,
            t_end,
            dim,
            next: 0,
            last: vec![0.0; dim],
            // Reserved up to a modest size: a long series grows as the run reaches it.
            states: Vec::with_capacity(dim * (Self::count(dt, t_end).min(4096) + 1)),
        }
    }

    /// round(t_end / dt): the index of the last output time.
    fn count(dt: f64, t_end: f64) -> usize {
        if dt > 0.0 && t_end > 0.0 {
            // Every caller checks the ratio against `limits::MAX_SERIES_ROWS` before the run
            // (`limits::grid_points`); the cap keeps an unchecked one from growing without end.
            (t_end / dt)
                .round()
                .min(crate::limits::MAX_SERIES_ROWS as f64) as usize
        } else {
            0
        }
    }

    fn time(&self, i: usize) -> f64 {
        (i as f64 * self.dt).min(self.t_end)
    }

    /// Take the output times that fall in this step (its end at or after them).
    pub fn observe(&mut self, view: &crate::integrate::StepView<'_>) {
        let n = Self::count(self.dt, self.t_end);
        while self.next <= n {
            let t = self.time(self.next);
            if t > view.t_new() {
                break;
            }
            let k = self.states.len();
            self.states.resize(k + self.dim, 0.0);
            view.interpolate(t, &mut self.states[k..]);
            self.next += 1;
        }
        self.last.copy_from_slice(&view.y_new()[..self.dim]);
    }

    /// Every output time with its state: the ones the run reached, then (for a run that
    /// stopped before `t_end`) the later ones at the last state, as a kept trajectory clamps.
    fn samples(&self) -> impl Iterator<Item = (f64, &[f64])> {
        let n = Self::count(self.dt, self.t_end);
        let reached = self.states.len() / self.dim.max(1);
        (0..=n).map(move |i| {
            let y = if i < reached {
                &self.states[i * self.dim..(i + 1) * self.dim]
            } else {
                &self.last[..]
            };
            (self.time(i), y)
        })
    }
}

/// Every output of a simulation at the sampler's times: one row per time, in the order of
/// [`output_columns`]: time, coordinates and speeds, each muscle's excitation, activation,
/// fiber length and velocity, pennation, tendon, active and passive fiber force and moment
/// arms, and per coordinate the net muscle moment (the paper's "joint torque": sum of r F over
/// all muscles) and the reaction (the generalised force that holds a locked or prescribed
/// coordinate, including the segments' inertia and gravity; 0 for free coordinates, whose
/// acceleration is given instead).
pub fn record_rows(
    sim: &mut crate::simulate::Simulator<'_>,
    grid: &GridSampler,
) -> Result<Vec<Vec<f64>>, crate::simulate::SimError> {
    let model = sim.model();
    let nq = model.nq();
    let width: usize = 1
        + 5 * nq
        + model
            .muscles
            .iter()
            .map(|u| 8 + u.coordinates.len())
            .sum::<usize>();
    let mut rows = Vec::with_capacity(GridSampler::count(grid.dt, grid.t_end).min(4096) + 1);
    for (t, y) in grid.samples() {
        let evals = sim.evaluate(t, y)?;
        let (qdd, react) = sim.reactions(t)?;
        let tau = sim.muscle_generalized_forces().to_vec();
        let mut row = Vec::with_capacity(width);
        row.push(t);
        row.extend_from_slice(sim.q());
        row.extend_from_slice(sim.v());
        for (m, u) in model.muscles.iter().enumerate() {
            let e = &evals[m];
            row.push(sim.excitation(m, t));
            row.extend([
                e.activation,
                e.fiber_length,
                e.fiber_velocity,
                e.pennation,
                e.tendon_force,
                e.active_fiber_force,
                e.passive_fiber_force,
            ]);
            for c in &u.coordinates {
                row.push(sim.data().arm(m, *c));
            }
        }
        for j in 0..nq {
            row.push(tau[j]);
            row.push(react[j]);
            row.push(qdd[j]);
        }
        rows.push(row);
    }
    Ok(rows)
}

/// [`output_columns`] and [`record_rows`] together: the table `musclesim simulate` writes.
pub fn record_outputs(
    sim: &mut crate::simulate::Simulator<'_>,
    grid: &GridSampler,
) -> Result<Table, crate::simulate::SimError> {
    let rows = record_rows(sim, grid)?;
    Ok(Table {
        columns: output_columns(sim.model()),
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips_exactly() {
        let t = Table {
            columns: vec!["time".into(), "x".into()],
            rows: vec![vec![0.0, 0.1 + 0.2], vec![1e-300, -3.5e12]],
        };
        let back = Table::from_csv(&t.to_csv(&["made by a test".into()])).unwrap();
        assert_eq!(back, t);
    }

    /// The grid sampler takes each output time from the step a kept trajectory would use, by
    /// the same interpolant: the samples agree bit for bit, output times on step ends included
    /// (t = 0 and t_end always are), for a grid finer and one coarser than the steps.
    #[test]
    fn grid_sampler_gives_the_trajectorys_states_bit_for_bit() {
        use crate::compile::{compile, LoadOptions};
        use crate::integrate::{ObserverAction, Trajectory};
        use crate::simulate::{ExcitationFn, Motion, RunConfig, Simulator};
        let f = crate::reproduce::ModelFiles::embedded();
        let model = compile(&f.urdf, &f.muscles, &LoadOptions::default())
            .unwrap()
            .0;
        for dt in [1e-3, 0.07, 1.0] {
            let mut cfg = RunConfig::new(&model, 0.5);
            cfg.motions = vec![Motion::Locked(0.1); model.nq()];
            cfg.excitations = vec![ExcitationFn::constant(0.7); model.muscles.len()];
            let mut sim = Simulator::new(&model, cfg).unwrap();
            let mut y = sim.initial_state().unwrap();
            let mut traj = Trajectory::new(y.len());
            let mut grid = GridSampler::new(dt, 0.5, y.len());
            sim.run(&mut y, |v| {
                traj.push(v);
                grid.observe(v);
                ObserverAction::Continue
            })
            .unwrap();
            let n = (0.5 / dt).round() as usize;
            let samples: Vec<(f64, Vec<f64>)> =
                grid.samples().map(|(t, y)| (t, y.to_vec())).collect();
            assert_eq!(samples.len(), n + 1, "dt {dt}");
            assert!(traj.steps() > 3);
            let mut expect = vec![0.0; y.len()];
            for (i, (t, got)) in samples.iter().enumerate() {
                assert_eq!(*t, (i as f64 * dt).min(0.5));
                traj.state_at(*t, &mut expect);
                for (a, b) in got.iter().zip(&expect) {
                    assert_eq!(a.to_bits(), b.to_bits(), "dt {dt}, t {t}");
                }
            }
            let (t_last, y_last) = samples.last().unwrap();
            if *t_last == 0.5 {
                assert_eq!(
                    y_last, &y,
                    "dt {dt}: the sample at t_end is the final state"
                );
            }
        }
    }

    #[test]
    fn sto_has_opensim_header() {
        let t = Table {
            columns: vec!["time".into(), "q".into()],
            rows: vec![vec![0.0, 1.0]],
        };
        let s = t.to_sto("run", &[], false);
        assert!(s.starts_with(
            "run\nversion=1\nnRows=1\nnColumns=2\ninDegrees=no\nendheader\ntime\tq\n0.0\t1.0\n"
        ));
    }
}
