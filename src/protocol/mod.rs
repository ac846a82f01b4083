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
//! positive in the tested direction. A direction's `agonists="..."` and `antagonists="..."`
//! (muscles or muscle-file groups) name the roles; muscles in neither list get no excitation
//! (0: their activation decays from its initial value to the floor, `minimum_activation`, as
//! every unexcited muscle's does). `agonists` alone makes every other muscle an antagonist.
//! Without lists, agonists are the muscles whose moment arm about the tested joint has the
//! direction's sign at the reference angle (the test angle, or the middle of the range); the
//! rest are antagonists, and muscles that do not cross the joint are not excited ([`roles`];
//! [`signs`] warns where the rule or a list disagrees with the moment arms).

//!
//! One file per kind: [`twitch`], [`isometric`] (rapid isometric, and the run both isometric
//! kinds share), [`torque_angle`], [`isokinetic`] and [`power`]; [`measure`] is the shared
//! simulation and the measures on its recorded solution; [`key`] names every outcome.

use std::collections::BTreeMap;

use rayon::prelude::*;

use crate::model::{fwd_position, Data, Model, StageError};
use crate::simulate::SimError;
use crate::spec::protocols::{Isokinetic, Mode, ProtocolSpec, TestSpec, TorqueReference};

pub mod isokinetic;
pub mod isometric;
pub mod key;
pub mod measure;
pub mod power;
mod prepare;
mod signs;
pub mod torque_angle;
pub mod twitch;

pub use key::{fmt_speed, MeasureKey, Quantity, SeriesKey, Sweep};
pub use prepare::{prepare, Direction, Study};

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

/// Results of one or more protocols: measured values (in their [`Quantity`]'s unit) and
/// series, each under its typed key.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Outcome {
    pub values: BTreeMap<MeasureKey, f64>,
    pub series: BTreeMap<SeriesKey, Series>,
    pub stats: RunStats,
}

impl Outcome {
    /// Record a measured value.
    pub fn insert(&mut self, key: MeasureKey, value: f64) {
        self.values.insert(key, value);
    }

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
            if &p.name().value != name {
                continue;
            }
        }
        for ti in 0..p.tests().len() {
            let job = |sweep| Job {
                protocol: pi,
                test: ti,
                sweep,
            };
            match p {
                ProtocolSpec::Isokinetic(k) => jobs.extend(sweeps(k).map(|s| job(Some(s)))),
                _ => jobs.push(job(None)),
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

/// The runs of one test of an isokinetic protocol: every speed in every mode, and the power
/// run when its speed or mode is not among them.
fn sweeps(k: &Isokinetic) -> impl Iterator<Item = (f64, Mode)> + '_ {
    let listed = k
        .speeds
        .iter()
        .flat_map(|&s| k.modes.iter().map(move |&m| (s, m)));
    let power = k
        .power
        .as_ref()
        .filter(|pw| !listed.clone().any(|(s, m)| pw.measures(s, m)))
        .map(|pw| (pw.speed, pw.mode));
    listed.chain(power)
}

/// The angle (rad) of a test of an isometric kind (the reader requires it there).
fn test_angle(t: &TestSpec) -> Result<f64, SimError> {
    t.angle
        .as_ref()
        .map(|a| a.value)
        .ok_or_else(|| SimError::Setup("an isometric test without `angle_deg`".into()))
}

/// Which muscles are agonists (+1), antagonists (-1) or neither (0) in a direction at the
/// coordinates `q`. With the direction's lists: `agonists` +1, `antagonists` -1 and the rest 0
/// (no excitation); `agonists` alone makes every other muscle -1. Without them (the sign rule):
/// the sign of each muscle's moment arm (position stage) times the direction's, 0 where the arm
/// is exactly 0 (a muscle that does not cross the joint). Errors: the position stage's, at
/// t = 0.
pub fn roles(model: &Model, dir: &Direction, q: &[f64]) -> Result<Vec<i8>, SimError> {
    if let Some(a) = &dir.agonists {
        // Listed antagonists: the rest are neither. Without the list: every other muscle.
        let rest = if dir.antagonists.is_some() { 0 } else { -1 };
        let an = dir.antagonists.as_deref().unwrap_or(&[]);
        return Ok((0..model.muscles.len())
            .map(|m| {
                if a.contains(&m) {
                    1
                } else if an.contains(&m) {
                    -1
                } else {
                    rest
                }
            })
            .collect());
    }
    let mut data = Data::new(model);
    fwd_position(model, q, &mut data).map_err(|e| stage_error(0.0, e))?;
    Ok((0..model.muscles.len())
        .map(|m| {
            let r = data.arm(m, dir.coordinate) * dir.sign;
            if r > 0.0 {
                1
            } else if r < 0.0 {
                -1
            } else {
                0
            }
        })
        .collect())
}

/// A stage failure at time `t` (s), as the protocols report it.
fn stage_error(t: f64, e: StageError) -> SimError {
    SimError::Dynamics {
        t,
        detail: e.to_string(),
    }
}

fn run_job(
    model: &Model,
    study: &Study,
    opts: &RunOptions,
    job: &Job,
) -> Result<Outcome, ProtocolError> {
    let p = &study.file.protocols[job.protocol];
    let t = &p.tests()[job.test];
    let name = &p.name().value;
    let dir = study
        .directions
        .iter()
        .find(|d| d.name == t.direction.value)
        .cloned()
        .ok_or_else(|| ProtocolError {
            protocol: name.clone(),
            test: t.direction.value.clone(),
            source: SimError::Setup(format!("unknown direction `{}`", t.direction.value)),
        })?;
    let test_name = match job.sweep {
        Some((s, m)) => format!("{} {} {:.0} deg/s", dir.label, m.name(), s.to_degrees()),
        None => dir.label.clone(),
    };
    let wrap = |e: SimError| ProtocolError {
        protocol: name.clone(),
        test: test_name.clone(),
        source: e,
    };
    let cx = measure::Context {
        model,
        study,
        opts,
        protocol: p,
        direction: &dir,
        // A torque-angle sweep has no reference: its steady torques have no resting offset.
        torque: opts.torque.or(p.torque()).unwrap_or(TorqueReference::Raw),
    };
    let out = match (p, job.sweep) {
        (ProtocolSpec::Twitch(tw), _) => test_angle(t).and_then(|a| twitch::twitch(&cx, tw, a)),
        (ProtocolSpec::RapidIsometric(r), _) => {
            test_angle(t).and_then(|a| isometric::rapid(&cx, r, a))
        }
        (ProtocolSpec::TorqueAngle(ta), _) => torque_angle::torque_angle(&cx, ta),
        (ProtocolSpec::Isokinetic(k), Some((speed, mode))) => {
            isokinetic::isokinetic(&cx, k, speed, mode)
        }
        (ProtocolSpec::Isokinetic(_), None) => Err(SimError::Setup(
            "an isokinetic run without its speed and mode".into(),
        )),
    }
    .map_err(wrap)?;
    // The last guard: no outcome leaves here NaN or infinite (exit 0 with a NaN is a silent
    // wrong result).
    if let Some((k, v)) = out.values.iter().find(|(_, v)| !v.is_finite()) {
        return Err(wrap(measure::unmeasurable(
            k.as_str(),
            format!("the run gave {v}"),
        )));
    }
    Ok(out)
}
