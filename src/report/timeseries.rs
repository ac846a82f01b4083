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

/// Every output of a simulation sampled every `dt` seconds from its dense solution: time,
/// coordinates and speeds, each muscle's excitation, activation, fiber length and velocity,
/// pennation, tendon, active and passive fiber force and moment arms, and per coordinate the
/// net muscle moment (the paper's "joint torque": sum of r F over all muscles) and the
/// reaction (the generalised force that holds a locked or prescribed coordinate, including the
/// segments' inertia and gravity; 0 for free coordinates, whose acceleration is given instead).
pub fn record_outputs(
    sim: &mut crate::simulate::Simulator<'_>,
    traj: &crate::integrate::Trajectory,
    dt: f64,
) -> Result<Table, crate::simulate::SimError> {
    let model = sim.model();
    let nq = model.nq();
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
    let t_end = traj.t_end();
    let n = if dt > 0.0 {
        (t_end / dt).round() as usize
    } else {
        0
    };
    let mut rows = Vec::with_capacity(n + 1);
    let mut y = vec![0.0; traj.dim()];
    for i in 0..=n {
        let t = (i as f64 * dt).min(t_end);
        traj.state_at(t, &mut y);
        let evals = sim.evaluate(t, &y)?;
        let (qdd, react) = sim.reactions(t)?;
        let tau = sim.muscle_generalized_forces().to_vec();
        let mut row = Vec::with_capacity(columns.len());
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
    Ok(Table { columns, rows })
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
