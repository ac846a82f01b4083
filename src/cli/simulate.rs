//! `musclesim simulate URDF [MUSCLES] --t-end T ...`: a general forward simulation.

use std::path::{Path, PathBuf};

use clap::Args;

use musclesim::compile::LoadOptions;
use musclesim::integrate::{self, ObserverAction, Stats, StepView};
use musclesim::limits::{grid_points, MAX_SERIES_ROWS};
use musclesim::model::Model;
use musclesim::report::output::write_file;
use musclesim::report::tables::VERSION;
use musclesim::report::timeseries::{record_outputs, GridSampler};
use musclesim::simulate::{ExcitationFn, Motion, RunConfig, Simulator};
use musclesim::spec::motion::{parse_motion, MotionFormat};
use musclesim::spec::Sources;

use super::args::{
    load_options, load_urdf_or_model, parse_assignment, parse_value, parse_vector3, CliError,
};
use super::{ModelArgs, SubjectArgs};

#[derive(Args, Debug)]
pub struct SimulateArgs {
    pub urdf: PathBuf,
    pub muscles: Option<PathBuf>,
    /// End time, s.
    #[arg(long)]
    pub t_end: f64,
    /// Initial position of a free joint, `joint=value` (rad or m; `deg` suffix converts).
    #[arg(long, value_name = "JOINT=VALUE", allow_hyphen_values = true)]
    pub q0: Vec<String>,
    /// Initial speed of a free joint, `joint=value` (rad/s or m/s).
    #[arg(long, value_name = "JOINT=VALUE", allow_hyphen_values = true)]
    pub v0: Vec<String>,
    /// Lock a joint at a value, `joint=value` (rad or m; `deg` suffix converts); repeatable
    /// and comma lists (`a=0,b=10deg`), parsed as `import --lock`.
    #[arg(long, value_name = "JOINT=VALUE", allow_hyphen_values = true)]
    pub lock: Vec<String>,
    /// Prescribe a constant-speed ramp, `joint=start:end:speed` (speed > 0, rad/s or m/s;
    /// `deg` suffixes convert), held at `end` afterwards; or a recorded motion,
    /// `joint=FILE[:COLUMN]` (`.mot`/`.sto`/`.csv`; the column named as the joint unless
    /// given), through a C2 cubic spline, covering 0 to --t-end.
    #[arg(
        long,
        value_name = "JOINT=START:END:SPEED|JOINT=FILE[:COLUMN]",
        allow_hyphen_values = true
    )]
    pub prescribe: Vec<String>,
    /// A muscle's excitation: `muscle=0.5` (constant) or `muscle=file.csv` (two columns,
    /// time in s and excitation in [0, 1], increasing times, linear between samples).
    #[arg(long, value_name = "MUSCLE=VALUE|CSV")]
    pub excitation: Vec<String>,
    /// Relative tolerance (on normalised states).
    #[arg(long, default_value_t = integrate::DEFAULT_RTOL)]
    pub rtol: f64,
    /// Absolute tolerance.
    #[arg(long, default_value_t = integrate::DEFAULT_ATOL)]
    pub atol: f64,
    /// Output sampling interval, s.
    #[arg(long, default_value_t = integrate::DEFAULT_OUTPUT_INTERVAL)]
    pub output_interval: f64,
    /// Gravity `x,y,z` in m/s^2 (default: the muscle file's, else 0,0,-9.81).
    #[arg(long, allow_hyphen_values = true)]
    pub gravity: Option<String>,
    /// Output file: `.csv`, or `.sto` (OpenSim storage).
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub subject: SubjectArgs,
    #[command(flatten)]
    pub model: ModelArgs,
}

fn usage(m: impl Into<String>) -> CliError {
    CliError::Usage(m.into())
}

fn joint_index(model: &Model, name: &str, flag: &str) -> Result<usize, CliError> {
    if let Some(c) = model.coupling(name) {
        let leader = &model.coordinates[c.coordinate].name;
        return Err(usage(format!(
            "{flag}: joint `{name}` is not a coordinate: it follows `{leader}` through a \
             coupling; give `{leader}` instead (or load with `--mimic independent` for a URDF \
             mimic joint)"
        )));
    }
    model.coordinate(name).map(|c| c.0).ok_or_else(|| {
        let names = model.coordinate_names();
        let hint = musclesim::diagnostics::did_you_mean(name, names.iter().copied())
            .map(|h| format!(" ({h})"))
            .unwrap_or_default();
        usage(format!(
            "{flag}: no moving joint `{name}`{hint}; the joints are {}",
            names.join(", ")
        ))
    })
}

/// Read an excitation CSV: `time,excitation` rows (one header line and `#` comments allowed).
/// Its content errors are input errors (exit 1) with their code, line and column.
pub fn read_excitation_csv(sources: &Sources, path: &Path) -> Result<ExcitationFn, CliError> {
    let text = sources.read(path).map_err(CliError::from_read)?.text;
    let table = musclesim::values::parse_excitation_csv(&text, &path.display().to_string())
        .map_err(CliError::Invalid)?;
    Ok(ExcitationFn::Table {
        t: table.t,
        u: table.u,
    })
}

/// The checks of the arguments that need no model; returns the output's extension.
fn check_args(a: &SimulateArgs) -> Result<&str, CliError> {
    if !(a.t_end > 0.0 && a.t_end.is_finite()) {
        return Err(usage(format!(
            "--t-end must be positive, found {}",
            a.t_end
        )));
    }
    let tolerances_ok = a.rtol > 0.0 && a.rtol < 1.0 && a.atol > 0.0;
    if !tolerances_ok {
        return Err(usage("--rtol must be in (0, 1) and --atol positive"));
    }
    if !(a.output_interval > 0.0) {
        return Err(usage("--output-interval must be positive"));
    }
    if grid_points(a.t_end, a.output_interval, MAX_SERIES_ROWS).is_none() {
        return Err(usage(format!(
            "--output-interval {} with --t-end {} gives {:.3e} output rows, more than the limit of {MAX_SERIES_ROWS}: use an --output-interval of at least {:.2e} s",
            a.output_interval,
            a.t_end,
            a.t_end / a.output_interval,
            musclesim::limits::round_up_3(a.t_end / (MAX_SERIES_ROWS - 1) as f64)
        )));
    }
    let ext = a.out.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext != "csv" && ext != "sto" {
        return Err(usage(format!(
            "--out `{}`: the file must end in .csv or .sto",
            a.out.display()
        )));
    }
    Ok(ext)
}

/// `joint=start:end:speed` of `--prescribe`: (joint, the ramp).
fn parse_ramp(s: &str) -> Result<(&str, Motion), CliError> {
    let bad = || usage(format!("--prescribe: `{s}` is not `joint=start:end:speed`"));
    let (j, rest) = s.split_once('=').ok_or_else(bad)?;
    let parts: Vec<&str> = rest.split(':').collect();
    let [from, to, speed] = parts.as_slice() else {
        return Err(bad());
    };
    let (from, to, speed) = (
        parse_value(from, "--prescribe")?,
        parse_value(to, "--prescribe")?,
        parse_value(speed, "--prescribe")?,
    );
    if !(speed > 0.0) {
        return Err(usage(format!(
            "--prescribe: the speed must be positive in `{s}`"
        )));
    }
    Ok((j.trim(), Motion::Ramp { from, to, speed }))
}

/// What `--prescribe joint=...` gives: a ramp, or a motion file with its optional column.
enum Prescription<'a> {
    Ramp(Motion),
    File {
        path: &'a str,
        column: Option<&'a str>,
    },
}

/// `joint=FILE` or `joint=FILE:COLUMN` (FILE ending in `.mot`, `.sto` or `.csv`), else
/// `joint=start:end:speed`.
fn parse_prescription(s: &str) -> Result<(&str, Prescription<'_>), CliError> {
    if let Some((j, rest)) = s.split_once('=') {
        let rest = rest.trim();
        if MotionFormat::of_path(Path::new(rest)).is_some() {
            let file = Prescription::File {
                path: rest,
                column: None,
            };
            return Ok((j.trim(), file));
        }
        if let Some((path, column)) = rest.rsplit_once(':') {
            if MotionFormat::of_path(Path::new(path)).is_some() && !column.trim().is_empty() {
                let column = Some(column.trim());
                return Ok((j.trim(), Prescription::File { path, column }));
            }
        }
    }
    let (j, ramp) = parse_ramp(s)?;
    Ok((j, Prescription::Ramp(ramp)))
}

/// The recorded motion of coordinate `i` from `path` (`column`, else the coordinate's name, or
/// for CSV its name with `_deg`), covering 0 to --t-end, in rad or m.
fn recorded_motion(
    sources: &Sources,
    model: &Model,
    i: usize,
    (path, column): (&str, Option<&str>),
    t_end: f64,
) -> Result<Motion, CliError> {
    let p = Path::new(path);
    let format = MotionFormat::of_path(p).ok_or_else(|| {
        usage(format!(
            "--prescribe: `{path}` is not a .mot, .sto or .csv file"
        ))
    })?;
    let src = sources.read(p).map_err(CliError::from_read)?;
    let coord = &model.coordinates[i];
    let candidates = match column {
        Some(c) => vec![c.to_string()],
        None if format == MotionFormat::Csv => {
            vec![coord.name.clone(), format!("{}_deg", coord.name)]
        }
        None => vec![coord.name.clone()],
    };
    let series =
        parse_motion(&src.text, &src.name, format, &candidates).map_err(CliError::Invalid)?;
    let one = |d| CliError::Invalid(musclesim::diagnostics::Diagnostics(vec![d]));
    series
        .check_covers(t_end, "the simulation (--t-end)")
        .map_err(one)?;
    // Degrees are converted for rotations; OpenSim's inDegrees leaves translations in metres.
    let scale = match (series.in_degrees, coord.revolute) {
        (true, true) => std::f64::consts::PI / 180.0,
        (true, false) if format == MotionFormat::Csv => {
            return Err(usage(format!(
                "--prescribe {}={path}: column `{}` is in degrees but `{}` is a translation (m)",
                coord.name, series.column, coord.name
            )))
        }
        _ => 1.0,
    };
    let q: Vec<f64> = series.values.iter().map(|v| v * scale).collect();
    Motion::spline(&series.t, &q).map_err(|e| CliError::Failed(e.to_string()))
}

/// Every joint's motion: free from 0 unless `--lock`ed or `--prescribe`d. A second setting of
/// one joint is a usage error naming both, never a silent last-one-wins.
fn locks_and_ramps(
    sources: &Sources,
    a: &SimulateArgs,
    model: &Model,
) -> Result<Vec<Motion>, CliError> {
    let mut motions: Vec<Motion> = model
        .default_q()
        .into_iter()
        .map(|q0| Motion::Free { q0, v0: 0.0 })
        .collect();
    let mut motion_by: Vec<Option<String>> = vec![None; model.nq()];
    let mut claim = |i: usize, given: String| -> Result<(), CliError> {
        if let Some(first) = &motion_by[i] {
            return Err(usage(format!(
                "joint `{}` is set twice: `{first}` and `{given}`",
                model.coordinate_names()[i]
            )));
        }
        motion_by[i] = Some(given);
        Ok(())
    };
    for s in &a.lock {
        let list = musclesim::values::parse_assignments(s, "--lock").map_err(CliError::Usage)?;
        for (j, v) in list {
            let i = joint_index(model, j, "--lock")?;
            claim(i, format!("--lock {s}"))?;
            motions[i] = Motion::Locked(v);
        }
    }
    for s in &a.prescribe {
        let (j, p) = parse_prescription(s)?;
        let i = joint_index(model, j, "--prescribe")?;
        claim(i, format!("--prescribe {s}"))?;
        motions[i] = match p {
            Prescription::Ramp(ramp) => ramp,
            Prescription::File { path, column } => {
                recorded_motion(sources, model, i, (path, column), a.t_end)?
            }
        };
    }
    Ok(motions)
}

/// The motions with the `--q0` / `--v0` of the free joints.
fn motions(sources: &Sources, a: &SimulateArgs, model: &Model) -> Result<Vec<Motion>, CliError> {
    let mut motions = locks_and_ramps(sources, a, model)?;
    for (flag, list, is_q) in [("--q0", &a.q0, true), ("--v0", &a.v0, false)] {
        let mut seen: Vec<Option<&str>> = vec![None; model.nq()];
        for s in list {
            let (j, v) = parse_assignment(s, flag)?;
            let i = joint_index(model, j, flag)?;
            if let Some(first) = seen[i] {
                return Err(usage(format!(
                    "{flag}: joint `{j}` is given twice (`{flag} {first}` and `{flag} {s}`)"
                )));
            }
            seen[i] = Some(s);
            match &mut motions[i] {
                Motion::Free { q0, v0 } => {
                    if is_q {
                        *q0 = v;
                    } else {
                        *v0 = v;
                    }
                }
                _ => {
                    return Err(usage(format!(
                        "{flag}: joint `{j}` is locked or prescribed"
                    )))
                }
            }
        }
    }
    Ok(motions)
}

/// The index of muscle `m` (as given on the command line), or a usage error naming the muscles.
fn muscle_index(model: &Model, m: &str) -> Result<usize, CliError> {
    model.muscle(m).map(|x| x.0).ok_or_else(|| {
        let names = model.muscle_names();
        let hint = musclesim::diagnostics::did_you_mean(m, names.iter().copied())
            .map(|h| format!(" ({h})"))
            .unwrap_or_default();
        usage(format!(
            "--excitation: no muscle `{m}`{hint}; the muscles are {}",
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        ))
    })
}

/// Every muscle's excitation: 0 unless `--excitation` gives a constant or a CSV table; a
/// muscle given twice is a usage error naming both.
fn excitations(
    sources: &Sources,
    a: &SimulateArgs,
    model: &Model,
) -> Result<Vec<ExcitationFn>, CliError> {
    let mut out = vec![ExcitationFn::constant(0.0); model.muscles.len()];
    let mut excited: Vec<Option<&str>> = vec![None; model.muscles.len()];
    for s in &a.excitation {
        let (m, v) = s.split_once('=').ok_or_else(|| {
            usage(format!(
                "--excitation: `{s}` is not `muscle=value` or `muscle=file.csv`"
            ))
        })?;
        let i = muscle_index(model, m.trim())?;
        if let Some(first) = excited[i] {
            return Err(usage(format!(
                "--excitation: muscle `{}` is given twice (`--excitation {first}` and `--excitation {s}`)",
                m.trim()
            )));
        }
        excited[i] = Some(s);
        let v = v.trim();
        out[i] = match v.parse::<f64>() {
            Ok(x) if (0.0..=1.0).contains(&x) => ExcitationFn::constant(x),
            Ok(x) => return Err(usage(format!("--excitation: {x} is outside [0, 1]"))),
            Err(_) => read_excitation_csv(sources, Path::new(v))?,
        };
    }
    Ok(out)
}

/// The coordinates no `--q0`, `--lock` or `--prescribe` names: they start at their default
/// value (the arguments were checked when the motions were built).
fn at_default(model: &Model, a: &SimulateArgs) -> Vec<usize> {
    let mut named: Vec<String> = Vec::new();
    for s in a.q0.iter().chain(&a.lock) {
        if let Ok(list) = musclesim::values::parse_assignments(s, "--q0") {
            named.extend(list.into_iter().map(|(j, _)| j.to_string()));
        }
    }
    for s in &a.prescribe {
        if let Ok((j, _)) = parse_prescription(s) {
            named.push(j.to_string());
        }
    }
    (0..model.nq())
        .filter(|&i| !named.iter().any(|n| n == &model.coordinates[i].name))
        .collect()
}

/// The output file's header lines: command, inputs, subject, integrator, units.
fn header(model: &Model, a: &SimulateArgs, stats: &Stats) -> Vec<String> {
    let mut header = vec![format!("musclesim {VERSION} simulate")];
    for s in &model.sources {
        header.push(format!("input {} {} sha256 {}", s.role, s.path, s.sha256));
    }
    if !model.muscles.is_empty() {
        header.push(format!("subject {}", model.subject.label()));
        header.push(format!(
            "variant {}",
            model.variant.as_deref().unwrap_or("none")
        ));
    }
    header.push(model.coupling_note.clone());
    header.push(model.gravity_text());
    header.push(model.defaults_text(
        &at_default(model, a),
        "at t = 0: no --q0, --lock or --prescribe",
    ));
    for p in &a.prescribe {
        header.push(format!("prescribe {p}"));
    }
    header.push(format!(
        "integrator dopri5 rtol {:e} atol {:e}; {} steps, {} derivative evaluations",
        a.rtol, a.atol, stats.accepted_steps, stats.rhs_evaluations
    ));
    header.push("units: s, rad, m, N, N m; <joint>.muscle_moment = net muscle moment (sum of r F, the paper's joint torque); <joint>.reaction = generalised force holding a locked or prescribed joint (with inertia and gravity)".into());
    header
}

/// The files the output must never replace: the URDF, the muscle file, every source, every
/// excitation CSV and every motion file.
fn inputs(model: &Model, a: &SimulateArgs) -> Vec<PathBuf> {
    let mut inputs = vec![a.urdf.clone()];
    inputs.extend(a.muscles.clone());
    inputs.extend(model.sources.iter().map(|s| PathBuf::from(&s.path)));
    inputs.extend(
        a.excitation
            .iter()
            .filter_map(|s| s.split_once('=').map(|(_, v)| v))
            .filter(|v| v.parse::<f64>().is_err())
            .map(PathBuf::from),
    );
    inputs.extend(
        a.prescribe
            .iter()
            .filter_map(|s| match parse_prescription(s) {
                Ok((_, Prescription::File { path, .. })) => Some(PathBuf::from(path)),
                _ => None,
            }),
    );
    inputs
}

pub fn run(sources: &Sources, a: SimulateArgs) -> Result<i32, CliError> {
    let ext = check_args(&a)?;
    let gravity = a
        .gravity
        .as_deref()
        .map(|g| parse_vector3(g, "--gravity"))
        .transpose()?;
    let opts: LoadOptions = load_options(&a.subject, &a.model)?;
    let model: Model = load_urdf_or_model(sources, &a.urdf, a.muscles.as_deref(), &opts, gravity)?;
    let mut cfg = RunConfig::new(&model, a.t_end);
    cfg.motions = motions(sources, &a, &model)?;
    cfg.excitations = excitations(sources, &a, &model)?;
    cfg.integrator.rtol = a.rtol;
    cfg.integrator.atol = a.atol;
    let fail = |e: musclesim::simulate::SimError| CliError::Failed(e.to_string());
    let mut sim = Simulator::new(&model, cfg).map_err(fail)?;
    let mut y = sim.initial_state().map_err(fail)?;
    let mut grid = GridSampler::new(a.output_interval, a.t_end, y.len());
    let stats = sim
        .run(&mut y, |v: &StepView<'_>| {
            grid.observe(v);
            ObserverAction::Continue
        })
        .map_err(fail)?;
    let table = record_outputs(&mut sim, &grid).map_err(fail)?;
    let header = header(&model, &a, &stats);
    let text = if ext == "sto" {
        table.to_sto("musclesim", &header, false)
    } else {
        table.to_csv(&header)
    };
    // The single-file rule, never over an input (the URDF, muscle file or an excitation CSV).
    write_file(&a.out, text.as_bytes(), &inputs(&model, &a))
        .map_err(|e| CliError::Io(e.to_string()))?;
    eprintln!(
        "wrote {} rows x {} columns to {} ({} steps)",
        table.rows.len(),
        table.columns.len(),
        a.out.display(),
        stats.accepted_steps
    );
    Ok(0)
}
