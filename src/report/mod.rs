//! Outputs: the reproduction report, tables as CSV and JSON, figures as SVG and PNG, time
//! series as CSV and OpenSim storage (`.sto`) files, all written whole or not at all.

pub mod csv;
pub mod figures;
pub mod output;
pub mod tables;
pub mod timeseries;

use crate::model::{fwd_position, Data, Model, StageError};
use crate::reproduce::Reproduction;
use output::{FolderWriter, OutputError};

/// Per muscle: its name and (angle in degrees, moment arm in m, musculotendon length in m) rows.
pub type MomentArmCurves = Vec<(String, Vec<(f64, f64, f64)>)>;

/// Moment arm (m) and musculotendon length (m) of every muscle about coordinate `joint` over
/// [from, to] degrees in `step_deg` steps, at the posture `q` for the other coordinates.
/// Errors: the position stage's at an angle.
pub fn moment_arm_curves(
    model: &Model,
    q: &[f64],
    joint: usize,
    from_deg: f64,
    to_deg: f64,
    step_deg: f64,
) -> Result<MomentArmCurves, StageError> {
    let mut q = q.to_vec();
    let mut data = Data::new(model);
    let n = ((to_deg - from_deg).abs() / step_deg).round() as usize;
    let dir = (to_deg - from_deg).signum();
    let mut out: MomentArmCurves = model
        .muscles
        .iter()
        .map(|m| (m.muscle.name.clone(), Vec::with_capacity(n + 1)))
        .collect();
    for i in 0..=n {
        let deg = from_deg + dir * step_deg * i as f64;
        q[joint] = deg.to_radians();
        fwd_position(model, &q, &mut data)?;
        for (m, curve) in out.iter_mut().enumerate() {
            curve.1.push((deg, data.arm(m, joint), data.length(m)));
        }
    }
    Ok(out)
}

/// Write the whole results folder (report, CSVs, JSON, figures) by the results-folder rule of
/// [`output`] (never over or around one of `inputs`); the folder is replaced atomically.
/// Returns the relative names of the files written.
pub fn write_results(
    rep: &Reproduction,
    dir: &std::path::Path,
    inputs: &[std::path::PathBuf],
) -> Result<Vec<String>, OutputError> {
    let mut w = FolderWriter::with_inputs(dir, inputs)?;
    let mut files = Vec::new();
    let header = tables::provenance(rep);
    let drawn = figures::figures(rep, &header).map_err(|e| OutputError {
        path: format!("{}.svg", e.file),
        message: e.to_string(),
    })?;
    let names: Vec<String> = drawn.iter().map(|d| d.file.clone()).collect();
    let mut put = |w: &mut FolderWriter, name: String, bytes: &[u8]| -> Result<(), OutputError> {
        w.write(&name, bytes)?;
        files.push(name);
        Ok(())
    };
    put(
        &mut w,
        "report.md".into(),
        tables::report_md(rep, &names).as_bytes(),
    )?;
    for t in &rep.paper.table {
        let csv = tables::table_csv(rep, &t.name);
        put(&mut w, format!("{}.csv", t.file), csv.as_bytes())?;
    }
    if !rep.reference {
        let csv = tables::outcomes_csv(rep);
        put(&mut w, "outcomes.csv".into(), csv.as_bytes())?;
    }
    let json =
        serde_json::to_string_pretty(&tables::reproduction_json(rep, f64::NAN)).map_err(|e| {
            OutputError {
                path: "results.json".into(),
                message: e.to_string(),
            }
        })?;
    put(&mut w, "results.json".into(), json.as_bytes())?;
    for d in &drawn {
        put(&mut w, format!("{}.csv", d.file), d.csv.as_bytes())?;
        let svg = crate::plot::render_svg(&d.figure).map_err(|e| OutputError {
            path: format!("{}.svg", d.file),
            message: e.to_string(),
        })?;
        put(&mut w, format!("{}.svg", d.file), svg.as_bytes())?;
        let png = crate::plot::render_png(&d.figure).map_err(|e| OutputError {
            path: format!("{}.png", d.file),
            message: e.to_string(),
        })?;
        put(&mut w, format!("{}.png", d.file), &png)?;
    }
    // The time series behind every figure: every series of every group, default variant.
    for (g, o) in &rep.default_result().outcomes {
        for (key, s) in &o.series {
            let csv = timeseries::series_csv(&header, &format!("{key} ({g})"), s);
            put(&mut w, format!("series/{g}/{key}.csv"), csv.as_bytes())?;
        }
    }
    w.commit()?;
    Ok(files)
}
