//! The state vector and its derivative: multibody dynamics, musculotendon paths and the
//! Thelen (2003) muscles in one place, and the run loop that drives the integrator.
//!
//! The paper integrated "the equations describing activation and contraction dynamics (Eq. 1 &
//! 6) ... along with the equations of motion" (Appendix); so does this module, for any compiled
//! model. The state is
//!
//! | block                 | per            | unit            |
//! |-----------------------|----------------|-----------------|
//! | q of free coordinates | free coordinate | rad or m       |
//! | v of free coordinates | free coordinate | rad/s or m/s   |
//! | a                     | muscle         | 1               |
//! | L^M / L0              | compliant muscle | 1 (normalised, for error control) |
//!
//! Each coordinate is free (integrated), locked at a value, or prescribed as a ramp in time.
//! Locked and prescribed coordinates have known accelerations; hybrid dynamics gives the free
//! accelerations and the generalised forces that hold the others (the dynamometer's reaction).

use nalgebra::Vector3;

use crate::dynamics::{self, Data, DynamicsError, HybridInput};
use crate::integrate::{
    AbsoluteTolerance, ErrorNorm, IntegrateError, Integrator, Method, NonFiniteQuantity,
    ObserverAction, OdeSystem, Settings, Span, Stats, StepView,
};
use crate::model::Model;
use crate::muscle::{self, MuscleEval, TendonModel};
use crate::spec::protocols::{Excitation, IntegratorMethod, IntegratorSpec};

/// How one coordinate moves during a simulation.
#[derive(Clone, Debug, PartialEq)]
pub enum Motion {
    /// Integrated from `q0`, `v0`.
    Free { q0: f64, v0: f64 },
    /// Held at a value.
    Locked(f64),
    /// Moves from `from` towards `to` at constant `speed` (> 0) starting at t = 0, then stays at
    /// `to`.
    Ramp { from: f64, to: f64, speed: f64 },
}

impl Motion {
    /// (q, v, a) at time t for non-free motions.
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        match *self {
            Motion::Free { q0, v0 } => (q0, v0, 0.0),
            Motion::Locked(q) => (q, 0.0, 0.0),
            Motion::Ramp { from, to, speed } => {
                let dir = (to - from).signum();
                let t_end = (to - from).abs() / speed;
                if t < 0.0 {
                    (from, 0.0, 0.0)
                } else if t < t_end {
                    (from + dir * speed * t, dir * speed, 0.0)
                } else {
                    (to, 0.0, 0.0)
                }
            }
        }
    }

    fn breakpoints(&self) -> Vec<f64> {
        match *self {
            Motion::Ramp { from, to, speed } => vec![(to - from).abs() / speed],
            _ => vec![],
        }
    }

    pub fn is_free(&self) -> bool {
        matches!(self, Motion::Free { .. })
    }
}

/// An excitation u(t) of one muscle.
#[derive(Clone, Debug, PartialEq)]
pub enum ExcitationFn {
    Shape(Excitation),
    /// Piecewise linear through (t, u) samples, constant outside them.
    Table {
        t: Vec<f64>,
        u: Vec<f64>,
    },
}

impl ExcitationFn {
    pub fn constant(u: f64) -> Self {
        ExcitationFn::Shape(Excitation::Constant { value: u })
    }

    pub fn value(&self, t: f64) -> f64 {
        match self {
            ExcitationFn::Shape(e) => e.value(t),
            ExcitationFn::Table { t: ts, u } => {
                if ts.is_empty() {
                    return 0.0;
                }
                if t <= ts[0] {
                    return u[0];
                }
                let n = ts.len();
                if t >= ts[n - 1] {
                    return u[n - 1];
                }
                let i = ts.partition_point(|x| *x <= t).saturating_sub(1);
                let (t0, t1) = (ts[i], ts[i + 1]);
                // Halved differences cannot overflow even for times near f64::MAX.
                let span = 0.5 * t1 - 0.5 * t0;
                if span > 0.0 {
                    let frac = ((0.5 * t - 0.5 * t0) / span).clamp(0.0, 1.0);
                    u[i] + (u[i + 1] - u[i]) * frac
                } else {
                    u[i + 1]
                }
            }
        }
    }

    fn breakpoints(&self) -> Vec<f64> {
        match self {
            ExcitationFn::Shape(e) => e.breakpoints(),
            ExcitationFn::Table { t, .. } => t.clone(),
        }
    }
}

/// Everything one simulation needs besides the model.
#[derive(Clone, Debug, PartialEq)]
pub struct RunConfig {
    /// One per coordinate, in model order.
    pub motions: Vec<Motion>,
    /// One per muscle, in model order.
    pub excitations: Vec<ExcitationFn>,
    pub t_end: f64,
    pub integrator: IntegratorSpec,
    /// Initial activation per muscle; `None` = each muscle's minimum activation.
    pub initial_activation: Option<Vec<f64>>,
    /// Largest number of integrator step attempts.
    pub max_steps: usize,
}

impl RunConfig {
    /// Every coordinate locked at 0, every excitation 0.
    pub fn new(model: &Model, t_end: f64) -> Self {
        RunConfig {
            motions: vec![Motion::Locked(0.0); model.nq()],
            excitations: vec![ExcitationFn::constant(0.0); model.muscles.len()],
            t_end,
            integrator: IntegratorSpec::default(),
            initial_activation: None,
            max_steps: 200_000,
        }
    }
}

/// A numerical or setup failure, naming the muscle, the time and the state where known.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("bad simulation setup: {0}")]
    Setup(String),
    #[error("no static equilibrium for muscle `{muscle}` at t = {t} s: {detail}")]
    Equilibrium {
        muscle: String,
        t: f64,
        detail: String,
    },
    #[error("at t = {t} s: {detail}")]
    Dynamics { t: f64, detail: String },
    #[error("integration failed at t = {t} s: {detail}; state: {state}")]
    Integration {
        t: f64,
        detail: String,
        state: String,
    },
    /// A protocol outcome the run does not determine (a crossing that never happens, a
    /// peak before the onset): an error instead of a NaN or a negative time.
    #[error("{quantity} cannot be measured: {reason}")]
    Unmeasurable { quantity: String, reason: String },
}

/// Where each state component lives.
#[derive(Clone, Debug, PartialEq)]
pub struct StateLayout {
    /// Free coordinate indices, in model order.
    pub free: Vec<usize>,
    /// Offset of each muscle's activation; its fiber length follows when compliant.
    pub muscle_offset: Vec<usize>,
    pub compliant: Vec<bool>,
    pub dim: usize,
}

impl StateLayout {
    pub fn new(model: &Model, motions: &[Motion]) -> Self {
        let free: Vec<usize> = (0..model.nq()).filter(|i| motions[*i].is_free()).collect();
        let mut off = 2 * free.len();
        let mut muscle_offset = Vec::new();
        let mut compliant = Vec::new();
        for m in &model.muscles {
            muscle_offset.push(off);
            let c = m.muscle.settings().tendon_model == TendonModel::Compliant;
            compliant.push(c);
            off += if c { 2 } else { 1 };
        }
        StateLayout {
            free,
            muscle_offset,
            compliant,
            dim: off,
        }
    }

    /// A readable name of component `i`, e.g. `soleus.fiber_length_norm` or `ankle_r.q`.
    pub fn component_name(&self, model: &Model, i: usize) -> String {
        let nf = self.free.len();
        if i < nf {
            return format!("{}.q", model.coordinates[self.free[i]].name);
        }
        if i < 2 * nf {
            return format!("{}.v", model.coordinates[self.free[i - nf]].name);
        }
        for (m, off) in self.muscle_offset.iter().enumerate() {
            if i == *off {
                return format!("{}.activation", model.muscles[m].muscle.name);
            }
            if i == off + 1 && self.compliant[m] {
                return format!("{}.fiber_length_norm", model.muscles[m].muscle.name);
            }
        }
        format!("component {i}")
    }

    /// Muscle owning component `i`, if any.
    pub fn muscle_of(&self, i: usize) -> Option<usize> {
        self.muscle_offset
            .iter()
            .enumerate()
            .rev()
            .find(|(_, off)| i >= **off)
            .map(|(m, _)| m)
    }
}

/// The mutable workspace of one simulation, sized once from the model.
pub struct Simulator<'m> {
    pub model: &'m Model,
    pub config: RunConfig,
    pub layout: StateLayout,
    data: Data,
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    qdd_known: Vec<f64>,
    free_mask: Vec<bool>,
    /// Moment arms, muscle-major: `arms[m * nq + j]`.
    pub arms: Vec<f64>,
    arm_scratch: Vec<f64>,
    /// Musculotendon length and speed per muscle.
    pub lmt: Vec<f64>,
    pub vmt: Vec<f64>,
    /// Tendon force per muscle (N), from the last evaluation.
    pub force: Vec<f64>,
    tau: Vec<f64>,
    breakpoints: Vec<f64>,
    /// Right-hand-side evaluations (for reports).
    pub evaluations: usize,
    /// Whether `arms`, `lmt`, `vmt` and the poses hold the kinematics of the current `q`, `v`.
    cached: bool,
    /// Scratch of the grouped finite-difference Jacobian.
    jac_y: Vec<f64>,
    jac_f: Vec<f64>,
}

impl<'m> Simulator<'m> {
    pub fn new(model: &'m Model, config: RunConfig) -> Result<Self, SimError> {
        let nq = model.nq();
        let nm = model.muscles.len();
        if config.motions.len() != nq {
            return Err(SimError::Setup(format!(
                "{} coordinate motions given, the model has {nq} coordinates",
                config.motions.len()
            )));
        }
        if config.excitations.len() != nm {
            return Err(SimError::Setup(format!(
                "{} excitations given, the model has {nm} muscles",
                config.excitations.len()
            )));
        }
        if !(config.t_end > 0.0 && config.t_end.is_finite()) {
            return Err(SimError::Setup(format!(
                "the end time must be positive, found {}",
                config.t_end
            )));
        }
        for (i, m) in config.motions.iter().enumerate() {
            if let Motion::Ramp { speed, .. } = m {
                if !(*speed > 0.0 && speed.is_finite()) {
                    return Err(SimError::Setup(format!(
                        "the prescribed speed of `{}` must be positive, found {speed}",
                        model.coordinates[i].name
                    )));
                }
            }
        }
        let layout = StateLayout::new(model, &config.motions);
        let mut breakpoints: Vec<f64> = config
            .excitations
            .iter()
            .flat_map(|e| e.breakpoints())
            .chain(config.motions.iter().flat_map(|m| m.breakpoints()))
            .filter(|t| *t > 0.0 && *t < config.t_end && t.is_finite())
            .collect();
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup();
        let free_mask = config.motions.iter().map(Motion::is_free).collect();
        let layout_dim = layout.dim;
        Ok(Simulator {
            model,
            layout,
            data: Data::new(&model.tree),
            q: vec![0.0; nq],
            v: vec![0.0; nq],
            qdd_known: vec![0.0; nq],
            free_mask,
            arms: vec![0.0; nm * nq],
            arm_scratch: vec![0.0; nq],
            lmt: vec![0.0; nm],
            vmt: vec![0.0; nm],
            force: vec![0.0; nm],
            tau: vec![0.0; nq],
            breakpoints,
            config,
            evaluations: 0,
            cached: false,
            jac_y: vec![0.0; layout_dim],
            jac_f: vec![0.0; layout_dim],
        })
    }

    /// Coordinates and speeds at (t, y), then kinematics and every path. When the coordinates
    /// and speeds are those of the previous call (every coordinate locked, or the same time),
    /// the previous kinematics are reused.
    fn kinematics(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        let nf = self.layout.free.len();
        let mut same = self.cached;
        for (j, m) in self.config.motions.iter().enumerate() {
            let (q, v, a) = match m {
                Motion::Free { .. } => (self.q[j], self.v[j], 0.0),
                _ => m.at(t),
            };
            same &= q == self.q[j] && v == self.v[j];
            self.q[j] = q;
            self.v[j] = v;
            self.qdd_known[j] = a;
        }
        for (k, &j) in self.layout.free.iter().enumerate() {
            same &= y[k] == self.q[j] && y[nf + k] == self.v[j];
            self.q[j] = y[k];
            self.v[j] = y[nf + k];
        }
        if same {
            return Ok(());
        }
        self.cached = false;
        dynamics::forward_kinematics(&self.model.tree, &mut self.data, &self.q).map_err(|e| {
            SimError::Dynamics {
                t,
                detail: e.to_string(),
            }
        })?;
        let nq = self.model.nq();
        for (m, unit) in self.model.muscles.iter().enumerate() {
            let e = unit
                .path
                .evaluate(&self.data, &self.q, &self.v, &mut self.arm_scratch);
            self.lmt[m] = e.length;
            self.vmt[m] = e.speed;
            self.arms[m * nq..(m + 1) * nq].copy_from_slice(&self.arm_scratch);
        }
        self.cached = true;
        Ok(())
    }

    /// The state at t = 0: free coordinates from their motions, activations at the minimum
    /// (or as configured), fibers in static equilibrium at the initial path lengths.
    pub fn initial_state(&mut self) -> Result<Vec<f64>, SimError> {
        let mut y = vec![0.0; self.layout.dim];
        let nf = self.layout.free.len();
        for (k, &j) in self.layout.free.iter().enumerate() {
            if let Motion::Free { q0, v0 } = self.config.motions[j] {
                y[k] = q0;
                y[nf + k] = v0;
            }
        }
        self.kinematics(0.0, &y)?;
        for (m, unit) in self.model.muscles.iter().enumerate() {
            let a0 = match &self.config.initial_activation {
                Some(a) => a[m],
                None => unit.muscle.settings().minimum_activation,
            };
            let off = self.layout.muscle_offset[m];
            y[off] = a0;
            if self.layout.compliant[m] {
                // Every fiber starts at rest under the regularised force-velocity relation:
                // its static equilibrium with the activation floored at `fv_activation_floor`,
                // the only state with zero fiber velocity (also for a slack tendon, where the
                // unregularised equilibrium is not unique).
                let lm = muscle::equilibrium(&unit.muscle, a0, self.lmt[m]).map_err(|e| {
                    SimError::Equilibrium {
                        muscle: unit.muscle.name.clone(),
                        t: 0.0,
                        detail: e.to_string(),
                    }
                })?;
                y[off + 1] = lm;
            }
        }
        Ok(y)
    }

    /// Evaluate muscle `m` at state `y` (after `kinematics`).
    fn eval_muscle(&self, m: usize, y: &[f64]) -> MuscleEval {
        let off = self.layout.muscle_offset[m];
        let lm = if self.layout.compliant[m] {
            y[off + 1]
        } else {
            0.0
        };
        muscle::evaluate(
            &self.model.muscles[m].muscle,
            y[off],
            lm,
            self.lmt[m],
            self.vmt[m],
        )
    }

    /// Everything at (t, y): kinematics, every muscle's evaluation and tendon force.
    pub fn evaluate(&mut self, t: f64, y: &[f64]) -> Result<Vec<MuscleEval>, SimError> {
        self.kinematics(t, y)?;
        let evals: Vec<MuscleEval> = (0..self.model.muscles.len())
            .map(|m| self.eval_muscle(m, y))
            .collect();
        for (m, e) in evals.iter().enumerate() {
            self.force[m] = e.tendon_force;
        }
        Ok(evals)
    }

    /// Net muscle moment about coordinate `j` (sum of r F over all muscles, active and
    /// passive) at (t, y): the paper's "joint torque".
    pub fn muscle_moment(&mut self, t: f64, y: &[f64], j: usize) -> Result<f64, SimError> {
        self.kinematics(t, y)?;
        let nq = self.model.nq();
        let mut tau = 0.0;
        for m in 0..self.model.muscles.len() {
            let r = self.arms[m * nq + j];
            if r != 0.0 {
                let f = if self.layout.compliant[m] {
                    let off = self.layout.muscle_offset[m];
                    muscle::tendon_force(
                        &self.model.muscles[m].muscle,
                        y[off],
                        y[off + 1],
                        self.lmt[m],
                    )
                } else {
                    self.eval_muscle(m, y).tendon_force
                };
                tau += r * f;
            }
        }
        Ok(tau)
    }

    /// Generalised muscle forces (N m or N) per coordinate, from the last `evaluate`.
    pub fn muscle_generalized_forces(&mut self) -> &[f64] {
        let nq = self.model.nq();
        self.tau.iter_mut().for_each(|x| *x = 0.0);
        for m in 0..self.model.muscles.len() {
            for j in 0..nq {
                self.tau[j] += self.arms[m * nq + j] * self.force[m];
            }
        }
        &self.tau
    }

    /// The generalised force that holds each locked or prescribed coordinate, with the
    /// segments' inertia and gravity: M qdd + h(q, v) - tau_muscle (0 for free coordinates).
    /// Also returns the free accelerations. Call after `evaluate`.
    pub fn reactions(&mut self, t: f64) -> Result<(Vec<f64>, Vec<f64>), SimError> {
        let tau = self.muscle_generalized_forces().to_vec();
        let (qdd, req) = self.hybrid(t, &tau)?;
        // The hybrid solve returns the total generalised force each non-free coordinate needs
        // (M qdd + h); the dynamometer supplies what the muscles do not.
        let react: Vec<f64> = (0..self.model.nq())
            .map(|j| {
                if self.free_mask[j] {
                    0.0
                } else {
                    req[j] - tau[j]
                }
            })
            .collect();
        Ok((qdd, react))
    }

    fn hybrid(&mut self, t: f64, tau: &[f64]) -> Result<(Vec<f64>, Vec<f64>), SimError> {
        let gravity: Vector3<f64> = self.model.gravity;
        let input = HybridInput {
            q: &self.q,
            v: &self.v,
            tau,
            known_accel: &self.qdd_known,
            free: &self.free_mask,
        };
        let out = dynamics::hybrid_dynamics(&self.model.tree, &mut self.data, &input, &gravity)
            .map_err(|e: DynamicsError| SimError::Dynamics {
                t,
                detail: e.to_string(),
            })?;
        Ok((out.0.to_vec(), out.1.to_vec()))
    }

    /// Integrator settings from the configuration: error control on the normalised states.
    fn settings(&self) -> Settings {
        let s = &self.config.integrator;
        Settings {
            rtol: s.rtol,
            atol: AbsoluteTolerance::Scalar(s.atol),
            max_steps: self.config.max_steps,
            h_max: s.max_step,
            norm: ErrorNorm::Max,
            ..Settings::default()
        }
    }

    /// A readable summary of a state vector.
    pub fn describe_state(&self, y: &[f64]) -> String {
        (0..y.len().min(self.layout.dim))
            .map(|i| {
                format!(
                    "{} = {:.6e}",
                    self.layout.component_name(self.model, i),
                    y[i]
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Integrate from `y` (overwritten with the final state) over [0, t_end], calling
    /// `observer` for every accepted step.
    pub fn run<O>(&mut self, y: &mut [f64], observer: O) -> Result<Stats, SimError>
    where
        O: FnMut(&StepView<'_>) -> ObserverAction,
    {
        let settings = self.settings();
        let bps = self.breakpoints.clone();
        let span = Span::with_breakpoints(0.0, self.config.t_end, &bps);
        let method = match self.config.integrator.method {
            IntegratorMethod::Dopri5 => Method::Dopri5,
            IntegratorMethod::Rosenbrock => Method::Rodas4,
        };
        let mut solver = Integrator::new(method, self.layout.dim);
        let y_start = y.to_vec();
        let result = solver.integrate(self, &span, y, &settings, observer);
        match result {
            Ok(o) => Ok(o.stats),
            Err(e) => Err(self.integration_error(e, &y_start)),
        }
    }

    fn integration_error(&self, e: IntegrateError<SimError>, y: &[f64]) -> SimError {
        match e {
            IntegrateError::System { source, .. } => source,
            IntegrateError::NonFinite {
                t,
                component,
                quantity,
            } => {
                let what = match quantity {
                    NonFiniteQuantity::State => "state",
                    _ => "derivative",
                };
                let name = self.layout.component_name(self.model, component);
                SimError::Integration {
                    t,
                    detail: format!("non-finite {what} of `{name}`"),
                    state: format!("initial {}", self.describe_state(y)),
                }
            }
            other => SimError::Integration {
                t: match &other {
                    IntegrateError::StepSizeUnderflow { t, .. } => *t,
                    IntegrateError::TooManySteps { t, .. } => *t,
                    _ => f64::NAN,
                },
                detail: other_message(&other),
                state: format!("initial {}", self.describe_state(y)),
            },
        }
    }
}

fn other_message(e: &IntegrateError<SimError>) -> String {
    match e {
        IntegrateError::StepSizeUnderflow { h, .. } => {
            format!(
                "step size underflow (h = {h:.3e} s): the equations are too stiff or singular here"
            )
        }
        IntegrateError::TooManySteps { count, .. } => {
            format!("step limit reached ({count} steps)")
        }
        _ => "integrator failure".to_string(),
    }
}

impl OdeSystem for Simulator<'_> {
    type Error = SimError;

    fn dim(&self) -> usize {
        self.layout.dim
    }

    /// With no free coordinate every muscle's states depend on that muscle alone, so the
    /// Jacobian is block diagonal: perturbing every activation at once, then every fiber
    /// length at once, gives all its columns in two evaluations (column grouping) instead of
    /// one per state. With free coordinates: plain forward differences.
    fn jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        dydt: &[f64],
        jac: &mut [f64],
        scratch: &mut crate::integrate::FiniteDifferenceScratch,
    ) -> Result<(), SimError> {
        let n = y.len();
        if !self.layout.free.is_empty() || n != self.layout.dim || jac.len() != n * n {
            return crate::integrate::finite_difference_jacobian(self, t, y, dydt, jac, scratch);
        }
        jac.iter_mut().for_each(|x| *x = 0.0);
        let mut ys = std::mem::take(&mut self.jac_y);
        let mut fs = std::mem::take(&mut self.jac_f);
        let offsets = self.layout.muscle_offset.clone();
        let compliant = self.layout.compliant.clone();
        let mut result = Ok(());
        for group in 0..2 {
            ys.copy_from_slice(y);
            let mut any = false;
            for (m, &off) in offsets.iter().enumerate() {
                let j = off + group;
                if group == 1 && !compliant[m] {
                    continue;
                }
                ys[j] = y[j] + (f64::EPSILON * y[j].abs().max(1e-5)).sqrt();
                any = true;
            }
            if !any {
                continue;
            }
            if let Err(e) = self.rhs(t, &ys, &mut fs) {
                result = Err(e);
                break;
            }
            scratch.rhs_evaluations += 1;
            for (m, &off) in offsets.iter().enumerate() {
                let j = off + group;
                if group == 1 && !compliant[m] {
                    continue;
                }
                let delta = ys[j] - y[j];
                let rows = if compliant[m] { 2 } else { 1 };
                for i in off..off + rows {
                    jac[i * n + j] = (fs[i] - dydt[i]) / delta;
                }
            }
        }
        self.jac_y = ys;
        self.jac_f = fs;
        result
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), SimError> {
        self.evaluations += 1;
        self.kinematics(t, y)?;
        let nf = self.layout.free.len();
        let nq = self.model.nq();
        for (m, unit) in self.model.muscles.iter().enumerate() {
            let off = self.layout.muscle_offset[m];
            let u = self.config.excitations[m].value(t);
            if self.layout.compliant[m] {
                let (da, dl) = muscle::derivative(&unit.muscle, u, y[off], y[off + 1], self.lmt[m]);
                dydt[off] = da;
                dydt[off + 1] = dl;
            } else {
                dydt[off] = muscle::activation_rate(&unit.muscle, u, y[off]);
            }
        }
        if nf > 0 {
            for m in 0..self.model.muscles.len() {
                self.force[m] = self.eval_muscle(m, y).tendon_force;
            }
            self.tau.iter_mut().for_each(|x| *x = 0.0);
            for m in 0..self.model.muscles.len() {
                for j in 0..nq {
                    self.tau[j] += self.arms[m * nq + j] * self.force[m];
                }
            }
            let tau = std::mem::take(&mut self.tau);
            let r = self.hybrid(t, &tau);
            self.tau = tau;
            let (qdd, _) = r?;
            for (k, &j) in self.layout.free.iter().enumerate() {
                dydt[k] = y[nf + k];
                dydt[nf + k] = qdd[j];
            }
        }
        Ok(())
    }
}
