//! Dynamometer protocols: protocol file + model -> outcomes.
//!
//! Implements the experiments of Thelen (2003), Methods, "Ankle Simulations", with the
//! measures of `tests/data/modelling_choices.md`: twitch (contraction time, one-half relaxation
//! time: Table 3), rapid isometric (peak torque, T50: Table 4), the isometric torque-angle curve
//! (Fig. 4), isokinetic exertions (torque-angle curves, peak torque per velocity: Figs. 4-5 and
//! the Results text) and mean power (Table 5). Every angle, speed, excitation and measure comes
//! from the protocol file.
//!
//! Torque is the net moment of all muscles (active and passive) about the tested joint, signed
//! positive in the tested direction. Agonists are the muscles whose moment arm about the tested
//! joint has the direction's sign at the reference angle (the test angle, or the middle of the
//! range); the rest are antagonists, and muscles that do not cross the joint are not excited.

use std::collections::BTreeMap;

use rayon::prelude::*;

use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics};
use crate::integrate::{ObserverAction, StepView};
use crate::model::Model;
use crate::muscle;
use crate::simulate::{ExcitationFn, Motion, RunConfig, SimError, Simulator};
use crate::spec::protocols::{
    Excitation, IntegratorSpec, Mode, ProtocolFile, ProtocolKind, ProtocolSpec, TorqueReference,
};
use crate::spec::reader::one_of;
use crate::trajectory::Trajectory;

/// A tested direction, resolved against a model.
#[derive(Clone, Debug, PartialEq)]
pub struct Direction {
    pub name: String,
    pub label: String,
    pub coordinate: usize,
    pub sign: f64,
    /// Explicit agonists (muscle indices), when the file names them.
    pub agonists: Option<Vec<usize>>,
}

/// A protocol file checked against a model.
#[derive(Clone, Debug)]
pub struct Study {
    pub file: ProtocolFile,
    pub holds: Vec<(usize, f64)>,
    pub directions: Vec<Direction>,
    pub integrator: IntegratorSpec,
}

/// Check that every joint and muscle a protocol file names exists in the model.
pub fn prepare(model: &Model, file: &ProtocolFile) -> Result<(Study, Diagnostics), Diagnostics> {
    let mut d = Diagnostics::new();
    let joints = model.coordinate_names();
    let muscles = model.muscle_names();
    let find_joint = |name: &crate::spec::reader::Spanned<String>, d: &mut Diagnostics| {
        let r = model.coordinate(&name.value).map(|c| c.0);
        if r.is_none() {
            let mut diag = Diagnostic::error(
                "unknown-joint",
                Some(name.span.clone()),
                format!("the model has no moving joint `{}`", name.value),
            )
            .with_expected(one_of(&joints));
            if let Some(h) = did_you_mean(&name.value, joints.iter().copied()) {
                diag = diag.with_hint(h);
            }
            d.push(diag);
        }
        r
    };
    let mut holds = Vec::new();
    for h in &file.holds {
        if let Some(c) = find_joint(&h.joint, &mut d) {
            if let Some(w) = outside_limits(model, c, h.value, &h.value_span, "hold") {
                d.push(w);
            }
            holds.push((c, h.value));
        }
    }
    let mut directions = Vec::new();
    for dir in &file.directions {
        let Some(c) = find_joint(&dir.joint, &mut d) else {
            continue;
        };
        let agonists = dir.agonists.as_ref().map(|a| {
            a.iter()
                .filter_map(|n| {
                    let m = model.muscle(&n.value).map(|m| m.0);
                    if m.is_none() {
                        let mut diag = Diagnostic::error(
                            "unknown-muscle",
                            Some(n.span.clone()),
                            format!(
                                "direction `{}` names unknown agonist `{}`",
                                dir.name.value, n.value
                            ),
                        )
                        .with_expected(one_of(&muscles));
                        if let Some(h) = did_you_mean(&n.value, muscles.iter().copied()) {
                            diag = diag.with_hint(h);
                        }
                        d.push(diag);
                    }
                    m
                })
                .collect()
        });
        directions.push(Direction {
            name: dir.name.value.clone(),
            label: dir.label.clone(),
            coordinate: c,
            sign: dir.sign,
            agonists,
        });
    }
    // Test angles and ranges outside the URDF limits: warnings, not errors (OpenSim models
    // exceed limits by design where a coordinate is not clamped; musclesim uses the angle as
    // given).
    for p in &file.protocols {
        for t in &p.tests {
            let Some(dir) = file
                .directions
                .iter()
                .find(|x| x.name.value == t.direction.value)
            else {
                continue;
            };
            let Some(c) = model.coordinate(&dir.joint.value).map(|c| c.0) else {
                continue;
            };
            let what = format!("protocol `{}` test angle", p.name.value);
            if let Some(a) = &t.angle {
                if let Some(w) = outside_limits(model, c, a.value, &a.span, &what) {
                    d.push(w);
                }
            }
            let what = format!("protocol `{}` range", p.name.value);
            // Once per protocol and joint, not once per test of it.
            let w = [p.from, p.to]
                .into_iter()
                .flatten()
                .find_map(|v| outside_limits(model, c, v, &p.span, &what));
            if let Some(w) = w.filter(|w| !d.iter().any(|x| x == w)) {
                d.push(w);
            }
        }
    }
    if d.has_errors() {
        return Err(d);
    }
    Ok((
        Study {
            integrator: file.integrator.clone(),
            file: file.clone(),
            holds,
            directions,
        },
        d,
    ))
}

/// An `outside-limits` warning when `value` (rad or m) of coordinate `c` lies outside its
/// URDF limits.
fn outside_limits(
    model: &Model,
    c: usize,
    value: f64,
    span: &crate::diagnostics::Span,
    what: &str,
) -> Option<Diagnostic> {
    let coord = &model.coordinates[c];
    let (lo, hi) = coord.limits?;
    if (lo..=hi).contains(&value) {
        return None;
    }
    let (v, lo, hi, unit) = if coord.revolute {
        (value.to_degrees(), lo.to_degrees(), hi.to_degrees(), "deg")
    } else {
        (value, lo, hi, "m")
    };
    let fmt = |x: f64| format!("{}", (x * 1e6).round() / 1e6);
    Some(
        Diagnostic::warning(
            "outside-limits",
            Some(span.clone()),
            format!(
                "{what} {} {unit} of joint `{}` is outside its URDF limits [{}, {}] {unit}",
                fmt(v),
                coord.name,
                fmt(lo),
                fmt(hi)
            ),
        )
        .with_hint("musclesim does not clamp coordinates: the value is used as given"),
    )
}

/// Sampled curves behind a figure: named columns of equal length.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Series {
    pub columns: Vec<(String, Vec<f64>)>,
}

impl Series {
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
}

/// Work done.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct RunStats {
    pub simulations: usize,
    pub steady_state_solves: usize,
    pub steps: usize,
    pub rejected_steps: usize,
    pub evaluations: usize,
    pub simulated_seconds: f64,
}

impl RunStats {
    pub fn add(&mut self, o: &RunStats) {
        self.simulations += o.simulations;
        self.steady_state_solves += o.steady_state_solves;
        self.steps += o.steps;
        self.rejected_steps += o.rejected_steps;
        self.evaluations += o.evaluations;
        self.simulated_seconds += o.simulated_seconds;
    }
}

/// Results of one or more protocols: named values (SI: s, N m, W) and series.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Outcome {
    pub values: BTreeMap<String, f64>,
    pub series: BTreeMap<String, Series>,
    pub stats: RunStats,
}

impl Outcome {
    pub fn merge(&mut self, o: Outcome) {
        self.values.extend(o.values);
        self.series.extend(o.series);
        self.stats.add(&o.stats);
    }
}

/// A failure of one protocol run, with the protocol and test it happened in.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("protocol `{protocol}`, {test}: {source}")]
pub struct ProtocolError {
    pub protocol: String,
    pub test: String,
    #[source]
    pub source: SimError,
}

/// One independent simulation or solve of a study.
#[derive(Clone, Debug)]
struct Job {
    protocol: usize,
    test: usize,
    /// Isokinetic: (speed rad/s, mode).
    sweep: Option<(f64, Mode)>,
}

/// Options of a study run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Only the protocol with this name.
    pub protocol: Option<String>,
    /// Override the file's integrator tolerances.
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    /// Run the independent simulations in parallel (rayon); results are identical either way.
    pub parallel: bool,
    /// Override the twitch pulse's first-order lag (s) of every twitch protocol.
    pub twitch_lag: Option<f64>,
    /// Override the torque reference of every protocol.
    pub torque: Option<TorqueReference>,
    /// Multiply every protocol's tolerances by this (for convergence checks).
    pub tolerance_factor: Option<f64>,
    /// Keep only the outcome values, not the sampled series behind the figures.
    pub skip_series: bool,
}

/// Run every protocol of the study (or the one named) on the model.
pub fn run_study(
    model: &Model,
    study: &Study,
    opts: &RunOptions,
) -> Result<Outcome, ProtocolError> {
    let mut jobs = Vec::new();
    for (pi, p) in study.file.protocols.iter().enumerate() {
        if let Some(name) = &opts.protocol {
            if &p.name.value != name {
                continue;
            }
        }
        for ti in 0..p.tests.len() {
            if p.kind == ProtocolKind::Isokinetic {
                for &speed in &p.speeds {
                    for &mode in &p.modes {
                        jobs.push(Job {
                            protocol: pi,
                            test: ti,
                            sweep: Some((speed, mode)),
                        });
                    }
                }
                // The power run may use a speed not in the list.
                if let Some(pw) = &p.power {
                    if !p.speeds.iter().any(|s| (s - pw.speed).abs() < 1e-12)
                        || !p.modes.contains(&pw.mode)
                    {
                        jobs.push(Job {
                            protocol: pi,
                            test: ti,
                            sweep: Some((pw.speed, pw.mode)),
                        });
                    }
                }
            } else {
                jobs.push(Job {
                    protocol: pi,
                    test: ti,
                    sweep: None,
                });
            }
        }
    }
    let run = |j: &Job| run_job(model, study, opts, j);
    let results: Vec<Result<Outcome, ProtocolError>> = if opts.parallel {
        jobs.par_iter().map(run).collect()
    } else {
        jobs.iter().map(run).collect()
    };
    let mut out = Outcome::default();
    for r in results {
        out.merge(r?);
    }
    Ok(out)
}

/// The protocol's integrator settings (its own, else the file's), with the run's overrides:
/// absolute `rtol`/`atol`, then `tolerance_factor` on both.
fn integrator_for(study: &Study, p: &ProtocolSpec, opts: &RunOptions) -> IntegratorSpec {
    let mut s = p
        .integrator
        .clone()
        .unwrap_or_else(|| study.integrator.clone());
    if let Some(r) = opts.rtol {
        s.rtol = r;
    }
    if let Some(a) = opts.atol {
        s.atol = a;
    }
    if let Some(f) = opts.tolerance_factor {
        s.rtol *= f;
        s.atol *= f;
    }
    s
}

/// Which muscles are agonists (+1), antagonists (-1) or neither (0) in a direction at the
/// coordinates `q`.
pub fn roles(model: &Model, dir: &Direction, q: &[f64]) -> Vec<i8> {
    if let Some(a) = &dir.agonists {
        return (0..model.muscles.len())
            .map(|m| if a.contains(&m) { 1 } else { -1 })
            .collect();
    }
    let mut data = crate::dynamics::Data::new(&model.tree);
    let nq = model.nq();
    let mut arms = vec![0.0; nq];
    if crate::dynamics::forward_kinematics(&model.tree, &mut data, q).is_err() {
        return vec![0; model.muscles.len()];
    }
    model
        .muscles
        .iter()
        .map(|u| {
            u.path.evaluate(&data, q, &vec![0.0; nq], &mut arms);
            let r = arms[dir.coordinate] * dir.sign;
            if r > 0.0 {
                1
            } else if r < 0.0 {
                -1
            } else {
                0
            }
        })
        .collect()
}

fn base_q(model: &Model, study: &Study) -> Vec<f64> {
    let mut q = vec![0.0; model.nq()];
    for (c, v) in &study.holds {
        q[*c] = *v;
    }
    q
}

fn excitations(p: &ProtocolSpec, roles: &[i8], opts: &RunOptions) -> Vec<ExcitationFn> {
    let mut ag = p.agonists.clone();
    if let (Some(lag), Excitation::Pulse { lag: l, .. }) = (opts.twitch_lag, &mut ag) {
        if p.kind == ProtocolKind::Twitch {
            *l = lag;
        }
    }
    roles
        .iter()
        .map(|r| match r {
            1 => ExcitationFn::Shape(ag.clone()),
            -1 => ExcitationFn::Shape(p.antagonists.clone()),
            _ => ExcitationFn::constant(0.0),
        })
        .collect()
}

/// Onset of the agonists' excitation (s).
fn onset(e: &Excitation) -> f64 {
    match *e {
        Excitation::Constant { .. } => 0.0,
        Excitation::Pulse { start, .. } | Excitation::FilteredStep { start, .. } => start,
    }
}

fn run_job(
    model: &Model,
    study: &Study,
    opts: &RunOptions,
    job: &Job,
) -> Result<Outcome, ProtocolError> {
    let p = &study.file.protocols[job.protocol];
    let t = &p.tests[job.test];
    let dir = study
        .directions
        .iter()
        .find(|d| d.name == t.direction.value)
        .cloned()
        .ok_or_else(|| ProtocolError {
            protocol: p.name.value.clone(),
            test: t.direction.value.clone(),
            source: SimError::Setup(format!("unknown direction `{}`", t.direction.value)),
        })?;
    let test_name = match job.sweep {
        Some((s, m)) => format!("{} {} {:.0} deg/s", dir.label, m.name(), s.to_degrees()),
        None => dir.label.clone(),
    };
    let wrap = |e: SimError| ProtocolError {
        protocol: p.name.value.clone(),
        test: test_name.clone(),
        source: e,
    };
    let torque = opts.torque.unwrap_or(p.torque);
    let out = match p.kind {
        ProtocolKind::Twitch | ProtocolKind::RapidIsometric => {
            let angle = t.angle.as_ref().map(|a| a.value).unwrap_or(0.0);
            isometric(model, study, opts, p, &dir, angle, torque).map_err(wrap)
        }
        ProtocolKind::TorqueAngle => torque_angle(model, study, p, &dir).map_err(wrap),
        ProtocolKind::Isokinetic => {
            let (speed, mode) = job.sweep.unwrap_or((1.0, Mode::Shortening));
            isokinetic(model, study, opts, p, &dir, speed, mode, torque).map_err(wrap)
        }
    }?;
    // The last guard: no outcome leaves here NaN or infinite (exit 0 with a NaN is a silent
    // wrong result).
    if let Some((k, v)) = out.values.iter().find(|(_, v)| !v.is_finite()) {
        return Err(wrap(unmeasurable(k, format!("the run gave {v}"))));
    }
    Ok(out)
}

fn unmeasurable(quantity: &str, reason: String) -> SimError {
    SimError::Unmeasurable {
        quantity: quantity.to_string(),
        reason,
    }
}

/// A trajectory-recording run; returns the trajectory and work counters.
fn simulate(sim: &mut Simulator<'_>) -> Result<(Trajectory, Vec<f64>, RunStats), SimError> {
    let mut y = sim.initial_state()?;
    let y0 = y.clone();
    let mut traj = Trajectory::new(y.len());
    let stats = sim.run(&mut y, |v: &StepView<'_>| {
        traj.push(v);
        ObserverAction::Continue
    })?;
    Ok((
        traj,
        y0,
        RunStats {
            simulations: 1,
            steps: stats.accepted_steps,
            rejected_steps: stats.rejected_steps,
            evaluations: stats.rhs_evaluations,
            simulated_seconds: sim.config.t_end,
            ..Default::default()
        },
    ))
}

const EVENT_TOL: f64 = 1e-9;

fn isometric(
    model: &Model,
    study: &Study,
    opts: &RunOptions,
    p: &ProtocolSpec,
    dir: &Direction,
    angle: f64,
    torque: TorqueReference,
) -> Result<Outcome, SimError> {
    let mut q = base_q(model, study);
    q[dir.coordinate] = angle;
    let roles = roles(model, dir, &q);
    let duration = p.duration.unwrap_or(1.0);
    let mut cfg = RunConfig::new(model, duration);
    cfg.motions = q.iter().map(|v| Motion::Locked(*v)).collect();
    cfg.excitations = excitations(p, &roles, opts);
    cfg.integrator = integrator_for(study, p, opts);
    let agonist_exc = cfg
        .excitations
        .iter()
        .zip(&roles)
        .find(|(_, r)| **r == 1)
        .map(|(e, _)| e.clone())
        .unwrap_or(ExcitationFn::constant(0.0));
    let mut sim = Simulator::new(model, cfg)?;
    let (traj, y0, stats) = simulate(&mut sim)?;
    let j = dir.coordinate;
    let sign = dir.sign;
    let resting = sign * sim.muscle_moment(0.0, &y0, j)?;
    let offset = match torque {
        TorqueReference::Raw => 0.0,
        TorqueReference::MinusResting => resting,
    };
    let mut tau = |t: f64, y: &[f64]| -> Result<f64, SimError> {
        Ok(sign * sim.muscle_moment(t, y, j)? - offset)
    };
    let (t_peak, peak) = traj.maximum(1, EVENT_TOL, &mut tau)?;
    let key = format!("{}.{}", p.name.value, dir.name);
    let mut out = Outcome {
        stats,
        ..Default::default()
    };
    let t_on = match &agonist_exc {
        ExcitationFn::Shape(e) => onset(e),
        _ => 0.0,
    };
    out.values.insert(format!("{key}.peak_torque"), peak);
    out.values.insert(format!("{key}.peak_time"), t_peak);
    out.values.insert(format!("{key}.resting_torque"), resting);
    out.values.insert(format!("{key}.angle"), angle);
    // A peak at or before the onset: the excitation never raised the torque, and every time
    // measured from the onset would be zero or negative.
    if !(t_peak > t_on) {
        let quantity = match p.kind {
            ProtocolKind::Twitch => "contraction_time",
            _ => "t50",
        };
        return Err(unmeasurable(
            quantity,
            format!(
                "torque peaked at t = {t_peak} s, not after the agonists' onset at {t_on} s \
                 (the excitation never raised it)"
            ),
        ));
    }
    match p.kind {
        ProtocolKind::Twitch => {
            // A peak at the end of the run is no twitch peak: the torque was still rising.
            if t_peak >= duration * (1.0 - 1e-9) {
                return Err(unmeasurable(
                    "contraction_time",
                    format!(
                        "torque was still rising at the end of the run ({duration} s): no \
                         twitch peak inside it"
                    ),
                ));
            }
            out.values
                .insert(format!("{key}.contraction_time"), t_peak - t_on);
            let half = traj.first_crossing(t_peak, 0.5 * peak, false, 2, EVENT_TOL, &mut tau)?;
            let half = half.ok_or_else(|| {
                unmeasurable(
                    "half_relaxation_time",
                    format!(
                        "torque never fell to half its peak ({:.6} N m) before the end of the \
                         run at {duration} s",
                        0.5 * peak
                    ),
                )
            })?;
            out.values
                .insert(format!("{key}.half_relaxation_time"), half - t_peak);
        }
        _ => {
            let t50 =
                traj.first_crossing(t_on, p.t50_fraction * peak, true, 2, EVENT_TOL, &mut tau)?;
            let t50 = t50.ok_or_else(|| {
                unmeasurable(
                    "t50",
                    format!(
                        "torque never rose through {} of its peak ({:.6} N m) after the onset at \
                         {t_on} s",
                        p.t50_fraction,
                        p.t50_fraction * peak
                    ),
                )
            })?;
            out.values.insert(format!("{key}.t50"), t50 - t_on);
        }
    }
    if opts.skip_series {
        return Ok(out);
    }
    // Series on the output grid.
    let dt = study.integrator.output_interval;
    let n = (duration / dt).round() as usize;
    let mut ts = Vec::with_capacity(n + 1);
    let mut us = Vec::with_capacity(n + 1);
    let mut taus = Vec::with_capacity(n + 1);
    let mut y = vec![0.0; traj.dim()];
    for i in 0..=n {
        let t = (i as f64 * dt).min(duration);
        traj.state_at(t, &mut y);
        ts.push(t);
        us.push(agonist_exc.value(t));
        taus.push(tau(t, &y)?);
    }
    out.series.insert(
        key,
        Series {
            columns: vec![
                ("time_s".into(), ts),
                ("agonist_excitation".into(), us),
                ("torque_nm".into(), taus),
            ],
        },
    );
    Ok(out)
}

/// Steady-state torque at each angle: activation at the excitation's final value, fibers in
/// static equilibrium.
fn torque_angle(
    model: &Model,
    study: &Study,
    p: &ProtocolSpec,
    dir: &Direction,
) -> Result<Outcome, SimError> {
    let (Some(from), Some(to), Some(step)) = (p.from, p.to, p.step) else {
        return Err(SimError::Setup(
            "a torque-angle protocol needs from, to and step".into(),
        ));
    };
    let mut q = base_q(model, study);
    q[dir.coordinate] = 0.5 * (from + to);
    let roles = roles(model, dir, &q);
    let n = ((to - from).abs() / step).round() as usize;
    let dirn = (to - from).signum();
    let mut angles = Vec::with_capacity(n + 1);
    let mut torques = Vec::with_capacity(n + 1);
    let mut data = crate::dynamics::Data::new(&model.tree);
    let nq = model.nq();
    let mut arms = vec![0.0; nq];
    let zeros = vec![0.0; nq];
    for i in 0..=n {
        let angle = from + dirn * step * i as f64;
        q[dir.coordinate] = angle;
        crate::dynamics::forward_kinematics(&model.tree, &mut data, &q).map_err(|e| {
            SimError::Dynamics {
                t: 0.0,
                detail: e.to_string(),
            }
        })?;
        let mut tau = 0.0;
        for (m, unit) in model.muscles.iter().enumerate() {
            let e = unit.path.evaluate(&data, &q, &zeros, &mut arms);
            let u = match roles[m] {
                1 => p.agonists.final_value(),
                -1 => p.antagonists.final_value(),
                _ => 0.0,
            };
            let a = u.max(unit.muscle.settings.minimum_activation);
            let lm = match unit.muscle.settings.tendon_model {
                muscle::TendonModel::Compliant => muscle::equilibrium(&unit.muscle, a, e.length)
                    .map_err(|err| SimError::Equilibrium {
                        muscle: unit.muscle.name.clone(),
                        t: 0.0,
                        detail: err.to_string(),
                    })?,
                muscle::TendonModel::Rigid => 0.0,
            };
            let ev = muscle::evaluate(&unit.muscle, a, lm, e.length, 0.0);
            tau += arms[dir.coordinate] * ev.tendon_force;
        }
        angles.push(angle.to_degrees());
        torques.push(dir.sign * tau);
    }
    let key = format!("{}.{}", p.name.value, dir.name);
    let (imax, peak) =
        torques.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |b, (i, v)| if *v > b.1 { (i, *v) } else { b },
        );
    let mut out = Outcome::default();
    out.values.insert(format!("{key}.peak_torque"), peak);
    out.values.insert(
        format!("{key}.peak_angle_deg"),
        angles.get(imax).copied().unwrap_or(f64::NAN),
    );
    out.stats.steady_state_solves = (n + 1) * model.muscles.len();
    out.series.insert(
        key,
        Series {
            columns: vec![("angle_deg".into(), angles), ("torque_nm".into(), torques)],
        },
    );
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn isokinetic(
    model: &Model,
    study: &Study,
    opts: &RunOptions,
    p: &ProtocolSpec,
    dir: &Direction,
    speed: f64,
    mode: Mode,
    torque: TorqueReference,
) -> Result<Outcome, SimError> {
    let (Some(a), Some(b)) = (p.from, p.to) else {
        return Err(SimError::Setup(
            "an isokinetic protocol needs from and to".into(),
        ));
    };
    let (lo, hi) = (a.min(b), a.max(b));
    // Shortening moves the coordinate in the tested direction (agonist moment arms have the
    // direction's sign, so dL = -r dq < 0).
    let forward = (mode == Mode::Shortening) == (dir.sign > 0.0);
    let (from, to) = if forward { (lo, hi) } else { (hi, lo) };
    let mut q = base_q(model, study);
    q[dir.coordinate] = 0.5 * (lo + hi);
    let roles = roles(model, dir, &q);
    let duration = (hi - lo) / speed;
    let mut cfg = RunConfig::new(model, duration);
    cfg.motions = base_q(model, study)
        .iter()
        .map(|v| Motion::Locked(*v))
        .collect();
    cfg.motions[dir.coordinate] = Motion::Ramp { from, to, speed };
    cfg.excitations = excitations(p, &roles, opts);
    cfg.integrator = integrator_for(study, p, opts);
    let mut sim = Simulator::new(model, cfg)?;
    let (traj, y0, stats) = simulate(&mut sim)?;
    let j = dir.coordinate;
    let sign = dir.sign;
    let offset = match torque {
        TorqueReference::Raw => 0.0,
        TorqueReference::MinusResting => sign * sim.muscle_moment(0.0, &y0, j)?,
    };
    let mut tau = |t: f64, y: &[f64]| -> Result<f64, SimError> {
        Ok(sign * sim.muscle_moment(t, y, j)? - offset)
    };
    let (t_peak, peak) = traj.maximum(1, EVENT_TOL, &mut tau)?;
    let tag = format!("{}_{}", mode.name(), fmt_speed(speed));
    let key = format!("{}.{}.{tag}", p.name.value, dir.name);
    let mut out = Outcome {
        stats,
        ..Default::default()
    };
    let vdir = (to - from).signum();
    out.values.insert(format!("{key}.peak_torque"), peak);
    out.values.insert(
        format!("{key}.peak_angle_deg"),
        (from + vdir * speed * t_peak).to_degrees(),
    );
    if let Some(pw) = &p.power {
        if (pw.speed - speed).abs() < 1e-12 && pw.mode == mode {
            // Times at which the ramp passes the window's angles.
            let ta = ((pw.from - from) * vdir / speed).clamp(0.0, duration);
            let tb = ((pw.to - from) * vdir / speed).clamp(0.0, duration);
            let (t0, t1) = (ta.min(tb), ta.max(tb));
            if !(t1 > t0) {
                return Err(unmeasurable(
                    "power",
                    format!(
                        "the window {} to {} deg is not crossed by the ramp from {} to {} deg",
                        pw.from.to_degrees(),
                        pw.to.to_degrees(),
                        from.to_degrees(),
                        to.to_degrees()
                    ),
                ));
            }
            let work = traj.integral(t0, t1, &mut tau)? * speed;
            let power = work / (t1 - t0);
            out.values
                .insert(format!("{}.{}.power", p.name.value, dir.name), power);
        }
    }
    if opts.skip_series {
        return Ok(out);
    }
    let dt = study.integrator.output_interval;
    let n = (duration / dt).ceil() as usize;
    let mut ang = Vec::with_capacity(n + 1);
    let mut ts = Vec::with_capacity(n + 1);
    let mut taus = Vec::with_capacity(n + 1);
    let mut y = vec![0.0; traj.dim()];
    for i in 0..=n {
        let t = (i as f64 * dt).min(duration);
        traj.state_at(t, &mut y);
        ts.push(t);
        ang.push((from + vdir * speed * t).to_degrees());
        taus.push(tau(t, &y)?);
    }
    out.series.insert(
        key,
        Series {
            columns: vec![
                ("time_s".into(), ts),
                ("angle_deg".into(), ang),
                ("torque_nm".into(), taus),
            ],
        },
    );
    Ok(out)
}

/// `120` for 120 deg/s.
pub fn fmt_speed(speed: f64) -> String {
    let d = speed.to_degrees();
    if (d - d.round()).abs() < 1e-9 {
        format!("{}", d.round() as i64)
    } else {
        format!("{d:.3}")
    }
}
