//! The shared body of the time-domain protocols (twitch, rapid isometric, isokinetic): one
//! simulation recorded whole as an [`Trajectory`], and the measures taken on it afterwards with
//! the trajectory's searches (peak, threshold crossing, integral), so no step is forced.
//!
//! The measured torque is `tau(t) = sign * sum_m r_m F_m - offset`: the net moment of all
//! muscles about the tested coordinate, signed positive in the tested direction, less the
//! resting torque when the protocol's torque reference asks for it.

use crate::integrate::{ObserverAction, StepView, Trajectory};
use crate::model::Model;
use crate::simulate::{
    ExcitationFn, IntegratorMethod, IntegratorSettings, Motion, RunConfig, Shape, SimError,
    Simulator,
};
use crate::spec::protocols::TorqueReference;
use crate::spec::protocols::{Excitation, IntegratorSpec, ProtocolKind, ProtocolSpec};

use super::{Direction, RunOptions, RunStats, Study};

/// Width (s) to which peak and crossing times are searched.
pub const EVENT_TOL: f64 = 1e-9;

/// What every protocol run of one test sees: the model, the checked study, the run's options,
/// the protocol and the tested direction, and the torque reference in force.
#[derive(Clone, Copy)]
pub struct Context<'a> {
    pub model: &'a Model,
    pub study: &'a Study,
    pub opts: &'a RunOptions,
    pub protocol: &'a ProtocolSpec,
    pub direction: &'a Direction,
    pub torque: TorqueReference,
}

impl Context<'_> {
    /// The held coordinates (the default value, [`Model::default_q`], where nothing holds them).
    pub fn base_q(&self) -> Vec<f64> {
        let mut q = self.model.default_q();
        for (c, v) in &self.study.holds {
            q[*c] = *v;
        }
        q
    }

    /// The protocol's integrator settings (its own, else the file's), with the run's
    /// overrides: absolute `rtol`/`atol`, then `tolerance_factor` on both.
    pub fn integrator(&self) -> IntegratorSpec {
        let (p, opts) = (self.protocol, self.opts);
        let mut s = p
            .common()
            .integrator
            .clone()
            .unwrap_or_else(|| self.study.integrator.clone());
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

    /// Each muscle's excitation from its role (+1 agonist, -1 antagonist, 0 neither), with
    /// the run's twitch-lag override.
    pub fn excitations(&self, roles: &[i8]) -> Vec<ExcitationFn> {
        let p = self.protocol;
        let mut ag = p.common().agonists.clone();
        if let (Some(lag), Excitation::Pulse { lag: l, .. }) = (self.opts.twitch_lag, &mut ag) {
            if p.kind() == ProtocolKind::Twitch {
                *l = lag;
            }
        }
        roles
            .iter()
            .map(|r| match r {
                1 => ExcitationFn::Shape(shape(&ag)),
                -1 => ExcitationFn::Shape(shape(&p.common().antagonists)),
                _ => ExcitationFn::constant(0.0),
            })
            .collect()
    }
}

/// The simulator's excitation shape of a protocol file's excitation.
pub(super) fn shape(e: &Excitation) -> Shape {
    match *e {
        Excitation::Constant { value } => Shape::Constant { value },
        Excitation::Pulse {
            start,
            width,
            amplitude,
            lag,
        } => Shape::Pulse {
            start,
            width,
            amplitude,
            lag,
        },
        Excitation::FilteredStep {
            start,
            tau,
            amplitude,
        } => Shape::FilteredStep {
            start,
            tau,
            amplitude,
        },
    }
}

/// The simulator's integrator settings of a protocol file's `<integrator>`.
fn integrator_settings(i: &IntegratorSpec) -> IntegratorSettings {
    IntegratorSettings {
        method: match i.method {
            crate::spec::protocols::IntegratorMethod::Dopri5 => IntegratorMethod::Dopri5,
            crate::spec::protocols::IntegratorMethod::Rosenbrock => IntegratorMethod::Rosenbrock,
        },
        rtol: i.rtol,
        atol: i.atol,
        max_step: i.max_step,
    }
}

/// How one exertion moves the model.
pub struct Exertion {
    /// The posture at which agonists and antagonists are told apart.
    pub reference_q: Vec<f64>,
    /// One per coordinate.
    pub motions: Vec<Motion>,
    /// s
    pub duration: f64,
}

/// A finished exertion: the whole solution and the torque on it.
pub struct Exerted<'a> {
    sim: Simulator<'a>,
    pub traj: Trajectory,
    pub stats: RunStats,
    /// Muscle roles at the reference posture (+1, -1, 0).
    pub roles: Vec<i8>,
    /// `sign * sum r F` at t = 0 (N m), whatever the torque reference.
    pub resting: f64,
    offset: f64,
    coordinate: usize,
    sign: f64,
}

/// Simulate one exertion: roles at the reference posture, the protocol's excitations, the
/// driven motions; the run recorded whole.
pub fn exert<'a>(cx: &Context<'a>, ex: Exertion) -> Result<Exerted<'a>, SimError> {
    let roles = super::roles(cx.model, cx.direction, &ex.reference_q)?;
    let mut cfg = RunConfig::new(cx.model, ex.duration);
    cfg.motions = ex.motions;
    cfg.excitations = cx.excitations(&roles);
    cfg.integrator = integrator_settings(&cx.integrator());
    let mut sim = Simulator::new(cx.model, cfg)?;
    let mut y = sim.initial_state()?;
    let y0 = y.clone();
    let mut traj = Trajectory::new(y.len());
    let stats = sim.run(&mut y, |v: &StepView<'_>| {
        traj.push(v);
        ObserverAction::Continue
    })?;
    let stats = RunStats {
        simulations: 1,
        steps: stats.accepted_steps,
        rejected_steps: stats.rejected_steps,
        evaluations: stats.rhs_evaluations,
        simulated_seconds: sim.config().t_end,
        ..Default::default()
    };
    let (coordinate, sign) = (cx.direction.coordinate, cx.direction.sign);
    let resting = sign * sim.muscle_moment(0.0, &y0, coordinate)?;
    let offset = match cx.torque {
        TorqueReference::Raw => 0.0,
        TorqueReference::MinusResting => resting,
    };
    Ok(Exerted {
        sim,
        traj,
        stats,
        roles,
        resting,
        offset,
        coordinate,
        sign,
    })
}

impl Exerted<'_> {
    /// The measured torque at (t, y) (N m).
    pub fn torque(&mut self, t: f64, y: &[f64]) -> Result<f64, SimError> {
        Ok(self.sign * self.sim.muscle_moment(t, y, self.coordinate)? - self.offset)
    }

    /// The time and value of the largest torque.
    pub fn peak(&mut self) -> Result<(f64, f64), SimError> {
        let Exerted { sim, traj, .. } = self;
        let (sign, j, offset) = (self.sign, self.coordinate, self.offset);
        traj.maximum(1, EVENT_TOL, |t, y| {
            Ok(sign * sim.muscle_moment(t, y, j)? - offset)
        })
    }

    /// The first time after `after` at which the torque rises (`rising`) or falls through
    /// `level`; `None` when it never does.
    pub fn crossing(
        &mut self,
        after: f64,
        level: f64,
        rising: bool,
    ) -> Result<Option<f64>, SimError> {
        let Exerted { sim, traj, .. } = self;
        let (sign, j, offset) = (self.sign, self.coordinate, self.offset);
        traj.first_crossing(after, level, rising, 2, EVENT_TOL, |t, y| {
            Ok(sign * sim.muscle_moment(t, y, j)? - offset)
        })
    }

    /// The integral of the torque over [a, b] (N m s).
    pub fn torque_integral(&mut self, a: f64, b: f64) -> Result<f64, SimError> {
        let Exerted { sim, traj, .. } = self;
        let (sign, j, offset) = (self.sign, self.coordinate, self.offset);
        traj.integral(a, b, |t, y| Ok(sign * sim.muscle_moment(t, y, j)? - offset))
    }

    /// (t, torque) at `t_i = min(i dt, end)` for i = 0..=n.
    pub fn sampled_torque(
        &mut self,
        dt: f64,
        n: usize,
        end: f64,
    ) -> Result<(Vec<f64>, Vec<f64>), SimError> {
        let mut ts = Vec::with_capacity(n + 1);
        let mut taus = Vec::with_capacity(n + 1);
        let mut y = vec![0.0; self.traj.dim()];
        for i in 0..=n {
            let t = (i as f64 * dt).min(end);
            self.traj.state_at(t, &mut y);
            ts.push(t);
            taus.push(self.torque(t, &y)?);
        }
        Ok((ts, taus))
    }

    /// The excitation of the first agonist (zero when there is none).
    pub fn agonist_excitation(&self) -> ExcitationFn {
        self.sim
            .config()
            .excitations
            .iter()
            .zip(&self.roles)
            .find(|(_, r)| **r == 1)
            .map(|(e, _)| e.clone())
            .unwrap_or(ExcitationFn::constant(0.0))
    }
}

/// An unmeasurable outcome: the quantity and why.
pub fn unmeasurable(quantity: &str, reason: String) -> SimError {
    SimError::Unmeasurable {
        quantity: quantity.to_string(),
        reason,
    }
}
