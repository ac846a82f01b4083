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
//! Each coordinate is free (integrated), locked at a value, or prescribed: a ramp in time or a
//! recorded motion through a cubic spline.
//! Locked and prescribed coordinates have known accelerations; hybrid dynamics gives the free
//! accelerations and the generalised forces that hold the others (the dynamometer's reaction).

use std::sync::Arc;

use crate::dynamics::{DynamicsError, HybridInput};
use crate::geometry::function::{Function, FunctionError};
use crate::integrate::{
    AbsoluteTolerance, ErrorNorm, IntegrateError, Integrator, Method, NonFiniteQuantity,
    ObserverAction, OdeSystem, Settings, Span, Stats, StepView,
};
use crate::model::{
    fwd_actuation, fwd_position, fwd_velocity, Data, Model, MuscleState, StageError,
};
use crate::muscle::{self, MuscleEval, TendonModel};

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
    /// Follows a function of time (a recorded motion through a C2 cubic spline, built by
    /// [`Motion::spline`]): q = f(t), v = f'(t), a = f''(t).
    Spline(Arc<Function>),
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
            Motion::Spline(ref f) => {
                let v = f.eval(t);
                (v.value, v.d1, v.d2)
            }
        }
    }

    /// A recorded motion: samples `q` (rad or m) at times `t` (s, strictly increasing, at
    /// least four) interpolated by the cubic spline of Forsythe, Malcolm & Moler (1977, Sec.
    /// 4.4; [`Function::SimmSpline`], the one cubic spline of `geometry::function`): C2, with
    /// the third derivative at each end matched to that of the cubic through the four end
    /// samples, so it reproduces any cubic exactly and converges as O(h^4) in q, O(h^3) in v
    /// and O(h^2) in a. Beyond the samples it is linear; callers refuse runs that leave them.
    pub fn spline(t: &[f64], q: &[f64]) -> Result<Motion, FunctionError> {
        Ok(Motion::Spline(Arc::new(Function::simm_spline(t, q)?)))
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

/// The shape of an excitation u(t) in [0, 1]: the simulator's own type (a protocol file's
/// `<excitation>` is read into the reader's type, with its spans, and converted by the caller).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Constant {
        value: f64,
    },
    /// `amplitude` for start <= t < start + width; optionally through a first-order lag `lag`
    /// (s; 0 for none).
    Pulse {
        start: f64,
        width: f64,
        amplitude: f64,
        lag: f64,
    },
    /// amplitude (1 - exp(-(t - start) / tau)) for t >= start: a step through a first-order
    /// low-pass filter.
    FilteredStep {
        start: f64,
        tau: f64,
        amplitude: f64,
    },
}

impl Shape {
    /// The value u(t) settles to as t grows.
    pub fn final_value(&self) -> f64 {
        match *self {
            Shape::Constant { value } => value,
            Shape::Pulse { .. } => 0.0,
            Shape::FilteredStep { amplitude, .. } => amplitude,
        }
    }

    /// u(t).
    pub fn value(&self, t: f64) -> f64 {
        match *self {
            Shape::Constant { value } => value,
            Shape::Pulse {
                start,
                width,
                amplitude,
                lag,
            } => {
                let s = t - start;
                if s < 0.0 {
                    0.0
                } else if lag <= 0.0 {
                    if s < width {
                        amplitude
                    } else {
                        0.0
                    }
                } else if s < width {
                    amplitude * (1.0 - (-s / lag).exp())
                } else {
                    amplitude * (1.0 - (-width / lag).exp()) * (-(s - width) / lag).exp()
                }
            }
            Shape::FilteredStep {
                start,
                tau,
                amplitude,
            } => {
                let s = t - start;
                if s <= 0.0 {
                    0.0
                } else {
                    amplitude * (1.0 - (-s / tau).exp())
                }
            }
        }
    }

    /// Times where u(t) or its derivative jumps (the integrator restarts there).
    pub fn breakpoints(&self) -> Vec<f64> {
        match *self {
            Shape::Constant { .. } => vec![],
            Shape::Pulse { start, width, .. } => vec![start, start + width],
            Shape::FilteredStep { start, .. } => vec![start],
        }
    }

    /// When the excitation starts (0 for a constant), s.
    pub fn onset(&self) -> f64 {
        match *self {
            Shape::Constant { .. } => 0.0,
            Shape::Pulse { start, .. } | Shape::FilteredStep { start, .. } => start,
        }
    }
}

/// A caller's function u(t), for bindings (the Python package's callables). The simulator
/// evaluates it as it evaluates the other shapes; it has no breakpoints. What it returns is used
/// as is: a caller that must report a failure (an exception, a NaN) records it itself, returns
/// NaN, and stops the run from its observer.
#[derive(Clone)]
pub struct ExcitationCallback(pub std::sync::Arc<dyn Fn(f64) -> f64 + Send + Sync>);

impl std::fmt::Debug for ExcitationCallback {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ExcitationCallback(..)")
    }
}

/// Two callbacks are equal when they are the same function object.
impl PartialEq for ExcitationCallback {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

/// An excitation u(t) of one muscle.
#[derive(Clone, Debug, PartialEq)]
pub enum ExcitationFn {
    Shape(Shape),
    /// Piecewise linear through (t, u) samples, constant outside them.
    Table {
        t: Vec<f64>,
        u: Vec<f64>,
    },
    /// A caller's function (see [`ExcitationCallback`]).
    Callback(ExcitationCallback),
}

impl ExcitationFn {
    pub fn constant(u: f64) -> Self {
        ExcitationFn::Shape(Shape::Constant { value: u })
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
            ExcitationFn::Callback(f) => (f.0)(t),
        }
    }

    fn breakpoints(&self) -> Vec<f64> {
        match self {
            ExcitationFn::Shape(e) => e.breakpoints(),
            ExcitationFn::Table { t, .. } => t.clone(),
            ExcitationFn::Callback(_) => vec![],
        }
    }
}

/// Which integrator runs the simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorMethod {
    /// Dormand-Prince 5(4), explicit.
    Dopri5,
    /// RODAS4, linearly implicit (Rosenbrock).
    Rosenbrock,
}

/// The integrator and its tolerances (on the normalised states).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorSettings {
    pub method: IntegratorMethod,
    pub rtol: f64,
    pub atol: f64,
    /// Largest step, s (infinite for none).
    pub max_step: f64,
}

impl Default for IntegratorSettings {
    /// DOPRI5 at musclesim's default tolerances ([`crate::integrate::DEFAULT_RTOL`],
    /// [`crate::integrate::DEFAULT_ATOL`]), no step limit.
    fn default() -> Self {
        IntegratorSettings {
            method: IntegratorMethod::Dopri5,
            rtol: crate::integrate::DEFAULT_RTOL,
            atol: crate::integrate::DEFAULT_ATOL,
            max_step: f64::INFINITY,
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
    pub integrator: IntegratorSettings,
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
            integrator: IntegratorSettings::default(),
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

/// The configuration fits the model: one motion per coordinate, one excitation per muscle, a
/// positive end time and positive prescribed speeds.
fn check_config(model: &Model, config: &RunConfig) -> Result<(), SimError> {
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
    Ok(())
}

/// The positions, speeds and known accelerations of every coordinate at the current time.
struct Coordinates {
    /// rad or m.
    q: Vec<f64>,
    /// rad/s or m/s.
    v: Vec<f64>,
    /// Known accelerations of locked (0) and prescribed coordinates, rad/s^2 or m/s^2.
    qdd_known: Vec<f64>,
    /// `true` for a free (integrated) coordinate.
    free: Vec<bool>,
}

/// The mutable workspace of one simulation, sized once from the model: nothing in
/// [`OdeSystem::rhs`] allocates (tested with a counting allocator).
pub struct Simulator<'m> {
    model: &'m Model,
    config: RunConfig,
    layout: StateLayout,
    /// Kinematics, paths and forces: filled by the stages of [`crate::model`].
    data: Data,
    coords: Coordinates,
    /// The muscle states [`fwd_actuation`] reads, copied from the state vector.
    states: Vec<MuscleState>,
    breakpoints: Vec<f64>,
    /// Right-hand-side evaluations (for reports).
    evaluations: usize,
    /// Whether `data` holds the positions and speeds of the current `coords`.
    cached: bool,
    /// Scratch of the grouped finite-difference Jacobian.
    jac_y: Vec<f64>,
    jac_f: Vec<f64>,
}

/// A stage failure at time `t`, as the simulator reports it.
fn stage_error(t: f64) -> impl Fn(StageError) -> SimError {
    move |e| SimError::Dynamics {
        t,
        detail: e.to_string(),
    }
}

/// Hybrid dynamics on the poses in `data` with the generalised muscle forces of the last
/// [`fwd_actuation`]: (free accelerations, generalised forces every coordinate needs).
fn hybrid<'d>(
    model: &Model,
    data: &'d mut Data,
    coords: &Coordinates,
    t: f64,
) -> Result<(&'d [f64], &'d [f64]), SimError> {
    let input = HybridInput {
        q: &coords.q,
        v: &coords.v,
        tau: &[],
        known_accel: &coords.qdd_known,
        free: &coords.free,
    };
    crate::model::dynamics::hybrid_dynamics_with_muscles(model, data, &input).map_err(
        |e: DynamicsError| SimError::Dynamics {
            t,
            detail: e.to_string(),
        },
    )
}

impl<'m> Simulator<'m> {
    pub fn new(model: &'m Model, config: RunConfig) -> Result<Self, SimError> {
        check_config(model, &config)?;
        let nq = model.nq();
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
        let free = config.motions.iter().map(Motion::is_free).collect();
        let layout_dim = layout.dim;
        Ok(Simulator {
            model,
            layout,
            data: Data::new(model),
            coords: Coordinates {
                q: vec![0.0; nq],
                v: vec![0.0; nq],
                qdd_known: vec![0.0; nq],
                free,
            },
            states: vec![MuscleState::default(); model.muscles.len()],
            breakpoints,
            config,
            evaluations: 0,
            cached: false,
            jac_y: vec![0.0; layout_dim],
            jac_f: vec![0.0; layout_dim],
        })
    }

    /// The model simulated.
    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// The run's configuration.
    pub fn config(&self) -> &RunConfig {
        &self.config
    }

    /// Where each state component lives.
    pub fn layout(&self) -> &StateLayout {
        &self.layout
    }

    /// Coordinates (rad or m) at the last evaluation.
    pub fn q(&self) -> &[f64] {
        &self.coords.q
    }

    /// Coordinate speeds (rad/s or m/s) at the last evaluation.
    pub fn v(&self) -> &[f64] {
        &self.coords.v
    }

    /// Lengths, speeds, moment arms and forces at the last evaluation.
    pub fn data(&self) -> &Data {
        &self.data
    }

    /// Right-hand-side evaluations so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// The excitation of muscle `m` at time `t`.
    pub fn excitation(&self, m: usize, t: f64) -> f64 {
        self.config.excitations[m].value(t)
    }

    /// Coordinates and speeds at (t, y), then the position and velocity stages. When the
    /// coordinates and speeds are those of the previous call (every coordinate locked, or the
    /// same time), the previous stages are reused.
    fn kinematics(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        let nf = self.layout.free.len();
        let c = &mut self.coords;
        let mut same = self.cached;
        for (j, m) in self.config.motions.iter().enumerate() {
            let (q, v, a) = match m {
                Motion::Free { .. } => (c.q[j], c.v[j], 0.0),
                _ => m.at(t),
            };
            same &= q == c.q[j] && v == c.v[j];
            c.q[j] = q;
            c.v[j] = v;
            c.qdd_known[j] = a;
        }
        for (k, &j) in self.layout.free.iter().enumerate() {
            same &= y[k] == c.q[j] && y[nf + k] == c.v[j];
            c.q[j] = y[k];
            c.v[j] = y[nf + k];
        }
        if same {
            return Ok(());
        }
        self.cached = false;
        fwd_position(self.model, &self.coords.q, &mut self.data).map_err(stage_error(t))?;
        fwd_velocity(self.model, &self.coords.v, &mut self.data);
        self.cached = true;
        Ok(())
    }

    /// The state at t = 0: free coordinates from their motions, activations as configured, else
    /// each muscle's `initial_activation` raised to its minimum, fibers in static equilibrium at the initial path lengths.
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
                // The file's initial activation, raised to the activation floor (the
                // default 0 gives the floor, as before initial_activation existed).
                None => unit.muscle.settings().starting_activation(),
            };
            let off = self.layout.muscle_offset[m];
            y[off] = a0;
            if self.layout.compliant[m] {
                // Every fiber starts at rest under the regularised force-velocity relation:
                // its static equilibrium with the activation floored at `fv_activation_floor`,
                // the only state with zero fiber velocity (also for a slack tendon, where the
                // unregularised equilibrium is not unique).
                let lm =
                    muscle::equilibrium(&unit.muscle, a0, self.data.length(m)).map_err(|e| {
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

    /// Copy every muscle's state out of `y` (0 fiber length for a rigid tendon).
    fn read_states(&mut self, y: &[f64]) {
        for (m, s) in self.states.iter_mut().enumerate() {
            let off = self.layout.muscle_offset[m];
            s.activation = y[off];
            s.fiber_length = if self.layout.compliant[m] {
                y[off + 1]
            } else {
                0.0
            };
        }
    }

    /// The actuation stage at state `y` (after `kinematics`).
    fn actuation(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        self.read_states(y);
        fwd_actuation(self.model, &self.states, &mut self.data).map_err(stage_error(t))
    }

    /// Everything at (t, y): the position, velocity and actuation stages; every muscle's
    /// evaluation (tendon forces and generalised forces are then in [`Simulator::data`]).
    pub fn evaluate(&mut self, t: f64, y: &[f64]) -> Result<Vec<MuscleEval>, SimError> {
        self.kinematics(t, y)?;
        self.actuation(t, y)?;
        Ok(self.data.muscles().to_vec())
    }

    /// Net muscle moment about coordinate `j` (sum of r F over all muscles, active and
    /// passive) at (t, y): the paper's "joint torque".
    pub fn muscle_moment(&mut self, t: f64, y: &[f64], j: usize) -> Result<f64, SimError> {
        self.kinematics(t, y)?;
        let mut tau = 0.0;
        for (m, unit) in self.model.muscles.iter().enumerate() {
            let r = self.data.arm(m, j);
            if r != 0.0 {
                let off = self.layout.muscle_offset[m];
                let lmt = self.data.length(m);
                let f = if self.layout.compliant[m] {
                    muscle::tendon_force(&unit.muscle, y[off], y[off + 1], lmt)
                } else {
                    muscle::evaluate(&unit.muscle, y[off], 0.0, lmt, self.data.speed(m))
                        .tendon_force
                };
                tau += r * f;
            }
        }
        Ok(tau)
    }

    /// Generalised muscle forces (N m or N) per coordinate, from the last `evaluate`.
    pub fn muscle_generalized_forces(&self) -> &[f64] {
        self.data.generalized_forces()
    }

    /// The generalised force that holds each locked or prescribed coordinate, with the
    /// segments' inertia and gravity: M qdd + h(q, v) - tau_muscle (0 for free coordinates).
    /// Also returns the free accelerations. Call after `evaluate`.
    pub fn reactions(&mut self, t: f64) -> Result<(Vec<f64>, Vec<f64>), SimError> {
        let tau = self.data.generalized_forces().to_vec();
        let (qdd, req) = hybrid(self.model, &mut self.data, &self.coords, t)?;
        // The hybrid solve returns the total generalised force each non-free coordinate needs
        // (M qdd + h); the dynamometer supplies what the muscles do not.
        let react: Vec<f64> = (0..self.model.nq())
            .map(|j| {
                if self.coords.free[j] {
                    0.0
                } else {
                    req[j] - tau[j]
                }
            })
            .collect();
        Ok((qdd.to_vec(), react))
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
        let nm = self.layout.muscle_offset.len();
        let mut result = Ok(());
        for group in 0..2 {
            ys.copy_from_slice(y);
            let mut any = false;
            for m in 0..nm {
                let j = self.layout.muscle_offset[m] + group;
                if group == 1 && !self.layout.compliant[m] {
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
            for m in 0..nm {
                let (off, compliant) = (self.layout.muscle_offset[m], self.layout.compliant[m]);
                let j = off + group;
                if group == 1 && !compliant {
                    continue;
                }
                let delta = ys[j] - y[j];
                let rows = if compliant { 2 } else { 1 };
                for i in off..off + rows {
                    jac[i * n + j] = (fs[i] - dydt[i]) / delta;
                }
            }
        }
        self.jac_y = ys;
        self.jac_f = fs;
        result
    }

    /// The derivative: kinematics and paths (when q or v changed), every muscle's activation
    /// and fiber rates, and with free coordinates the actuation stage and hybrid dynamics.
    /// Allocates nothing.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), SimError> {
        self.evaluations += 1;
        self.kinematics(t, y)?;
        let nf = self.layout.free.len();
        for (m, unit) in self.model.muscles.iter().enumerate() {
            let off = self.layout.muscle_offset[m];
            let u = self.config.excitations[m].value(t);
            if self.layout.compliant[m] {
                let lmt = self.data.length(m);
                let (da, dl) = muscle::derivative(&unit.muscle, u, y[off], y[off + 1], lmt);
                dydt[off] = da;
                dydt[off + 1] = dl;
            } else {
                dydt[off] = muscle::activation_rate(&unit.muscle, u, y[off]);
            }
        }
        if nf > 0 {
            self.actuation(t, y)?;
            let (qdd, _) = hybrid(self.model, &mut self.data, &self.coords, t)?;
            for (k, &j) in self.layout.free.iter().enumerate() {
                dydt[k] = y[nf + k];
                dydt[nf + k] = qdd[j];
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The recorded-motion spline (Forsythe, Malcolm & Moler's end conditions) reproduces a
    /// cubic exactly in q, v and a at interior points, on uneven samples.
    #[test]
    fn spline_motion_reproduces_a_cubic() {
        let f = |t: f64| {
            (
                1.0 - 2.0 * t + 0.5 * t * t - 0.3 * t * t * t,
                -2.0 + t - 0.9 * t * t,
                1.0 - 1.8 * t,
            )
        };
        let t = [0.0, 0.1, 0.35, 0.4, 0.7, 1.0, 1.2];
        let q: Vec<f64> = t.iter().map(|t| f(*t).0).collect();
        let m = Motion::spline(&t, &q).unwrap();
        for i in 0..=120 {
            let s = i as f64 * 0.01;
            let (q, v, a) = m.at(s);
            let (qe, ve, ae) = f(s);
            assert!(
                (q - qe).abs() < 1e-12 && (v - ve).abs() < 1e-11 && (a - ae).abs() < 1e-9,
                "{s}: {q} {v} {a} vs {qe} {ve} {ae}"
            );
        }
    }

    /// q, v and a are continuous at every knot (C2), while the third derivative jumps.
    #[test]
    fn spline_motion_is_c2_at_the_knots() {
        let t: Vec<f64> = (0..12).map(|i| i as f64 * 0.1).collect();
        let q: Vec<f64> = t
            .iter()
            .map(|t| (3.0 * t).sin() + (t * 7.0).cos().powi(3))
            .collect();
        let m = Motion::spline(&t, &q).unwrap();
        let eps = 1e-9;
        let mut jump3: f64 = 0.0;
        for k in &t[1..t.len() - 1] {
            let (l, r) = (m.at(k - eps), m.at(k + eps));
            // Across 2 eps, q moves by 2 eps v and v by 2 eps a; a jump in a would be O(1).
            let dq = r.0 - l.0 - 2.0 * eps * l.1;
            let dv = r.1 - l.1 - 2.0 * eps * l.2;
            assert!(
                dq.abs() < 1e-12 && dv.abs() < 1e-10 && (r.2 - l.2).abs() < 1e-4,
                "{k}: {l:?} {r:?}"
            );
            let third = |s: f64| (m.at(s + 1e-4).2 - m.at(s).2) / 1e-4;
            jump3 = jump3.max((third(k + 2e-4) - third(k - 3e-4)).abs());
        }
        // A cubic spline is not C3: a real jump is seen, so the test can fail.
        assert!(jump3 > 1.0, "{jump3}");
    }

    /// On sin(t) over [0, 2], halving the sample step divides the largest error of q by 16,
    /// of v by 8 and of a by 4 (O(h^4), O(h^3), O(h^2)), within 15 %.
    #[test]
    fn spline_motion_converges_at_fourth_order_on_sin() {
        let errors = |n: usize| {
            let h = 2.0 / n as f64;
            let t: Vec<f64> = (0..=n).map(|i| i as f64 * h).collect();
            let q: Vec<f64> = t.iter().map(|t| t.sin()).collect();
            let m = Motion::spline(&t, &q).unwrap();
            let mut e = [0.0f64; 3];
            for i in 0..=4000 {
                let s = i as f64 * 2.0 / 4000.0;
                let (q, v, a) = m.at(s);
                e[0] = e[0].max((q - s.sin()).abs());
                e[1] = e[1].max((v - s.cos()).abs());
                e[2] = e[2].max((a + s.sin()).abs());
            }
            e
        };
        let (coarse, fine) = (errors(40), errors(80));
        for (k, order) in [4.0, 3.0, 2.0].iter().enumerate() {
            let ratio = coarse[k] / fine[k];
            let want = 2f64.powf(*order);
            assert!(
                (ratio / want - 1.0).abs() < 0.15,
                "derivative {k}: ratio {ratio}, want {want} ({coarse:?} {fine:?})"
            );
        }
        // The error of q is below h^4 max|d4 sin| = h^4 (h = 0.025).
        assert!(fine[0] < 0.025f64.powi(4), "{fine:?}");
    }

    /// A caller's function is evaluated as given and adds no breakpoint; a clone is the same
    /// function (equal), another function with the same values is not.
    #[test]
    fn excitation_callback_value() {
        let f = ExcitationFn::Callback(ExcitationCallback(std::sync::Arc::new(|t| 0.5 * t)));
        assert_eq!(f.value(0.3), 0.15);
        assert!(f.breakpoints().is_empty());
        assert_eq!(f.clone(), f);
        let g = ExcitationFn::Callback(ExcitationCallback(std::sync::Arc::new(|t| 0.5 * t)));
        assert_ne!(f, g);
    }

    /// Moved from the protocol reader with the formula (one owner: the simulator's `Shape`).
    #[test]
    fn excitation_shapes_value() {
        let p = Shape::Pulse {
            start: 0.0,
            width: 0.005,
            amplitude: 1.0,
            lag: 0.0,
        };
        assert_eq!(p.value(0.0), 1.0);
        assert_eq!(p.value(0.004999), 1.0);
        assert_eq!(p.value(0.005), 0.0);
        let lagged = Shape::Pulse {
            start: 0.0,
            width: 0.005,
            amplitude: 1.0,
            lag: 0.01,
        };
        // Continuous at the end of the pulse.
        let a = lagged.value(0.005 - 1e-12);
        let b = lagged.value(0.005);
        assert!((a - b).abs() < 1e-9);
        assert!((b - (1.0 - (-0.5f64).exp())).abs() < 1e-12);
        let f = Shape::FilteredStep {
            start: 0.0,
            tau: 0.04,
            amplitude: 0.05,
        };
        assert!((f.value(0.04) - 0.05 * (1.0 - (-1.0f64).exp())).abs() < 1e-15);
        assert_eq!(f.value(-1.0), 0.0);
    }
}
