//! The musculoskeletal `Data` of a [`Model`] and the stage functions that fill it, after
//! MuJoCo's `mj_fwdPosition` / `mj_fwdVelocity` / `mj_fwdActuation` and Pinocchio's
//! `(model, data, inputs)` algorithms: [`Data::new`] sizes every buffer once from the model,
//! and the stages only write into it (no allocation).
//!
//! | stage                | reads                      | writes                                   |
//! |----------------------|----------------------------|------------------------------------------|
//! | [`fwd_position`]     | q                          | link poses, L^MT and r_j of every muscle  |
//! | [`fwd_velocity`]     | v (and the arms at q)      | dL^MT/dt of every muscle                 |
//! | [`fwd_actuation`]    | a, L^M/L0 (and L^MT, dL^MT/dt) | every muscle's evaluation, F^T, tau   |
//!
//! | symbol      | Rust                         | unit                      |
//! |-------------|------------------------------|---------------------------|
//! | L^MT        | [`Data::length`]             | m                         |
//! | dL^MT/dt    | [`Data::speed`]              | m/s (positive lengthening)|
//! | r_j         | [`Data::arms`]               | m (1 for prismatic)       |
//! | F^T F0      | [`Data::tendon_force`]       | N                         |
//! | tau_j = sum_m r_mj F_m | [`Data::generalized_forces`] | N m (N for prismatic) |
//!
//! The equations are those of [`crate::path`] (lengths, speeds and moment arms, r_j = -dL/dq_j)
//! and of the Thelen (2003) Appendix in [`crate::muscle::evaluate`] (tendon force); the stages
//! only run them for every muscle in model order, in the floating-point order the simulator
//! always used.
//!
//! Error policy (the one place): a stage fails with a [`StageError`] that names the muscle (for
//! a path or a muscle) and the state it failed at; the caller adds the time when there is one.
//! Nothing is skipped or replaced by a default.

use crate::dynamics::{self, DynamicsError};
use crate::model::Model;
use crate::muscle::{self, MuscleEval};

/// The state of one muscle that [`fwd_actuation`] reads.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MuscleState {
    /// Activation a (dimensionless; clamped to [a_min, 1] by the muscle).
    pub activation: f64,
    /// Normalised fiber length L^M / L0 (compliant tendon; ignored for a rigid tendon).
    pub fiber_length: f64,
}

/// Why a stage failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StageError {
    /// The tree kinematics (a `q` of the wrong length or not finite).
    #[error("{0}")]
    Kinematics(#[from] DynamicsError),
    /// A path whose length is not finite at the positions `q`.
    #[error("the path of muscle `{muscle}` has a non-finite length ({length} m) at q = {q:?}")]
    Path {
        muscle: String,
        length: f64,
        q: Vec<f64>,
    },
    /// A muscle whose tendon force is not finite at its state.
    #[error("muscle `{muscle}` has a non-finite tendon force at activation {activation}, fiber length {fiber_length} L0, musculotendon length {length} m and speed {speed} m/s")]
    Muscle {
        muscle: String,
        activation: f64,
        fiber_length: f64,
        length: f64,
        speed: f64,
    },
}

/// A muscle evaluation not computed yet: NaN everywhere.
const NAN_EVAL: MuscleEval = MuscleEval {
    activation: f64::NAN,
    fiber_length: f64::NAN,
    normalized_fiber_length: f64::NAN,
    pennation: f64::NAN,
    tendon_length: f64::NAN,
    tendon_strain: f64::NAN,
    fiber_velocity: f64::NAN,
    normalized_fiber_velocity: f64::NAN,
    tendon_velocity: f64::NAN,
    tendon_force: f64::NAN,
    active_fiber_force: f64::NAN,
    passive_fiber_force: f64::NAN,
    active_force_length: f64::NAN,
    force_velocity: f64::NAN,
    fiber_at_lower_bound: false,
    tendon_slack: false,
};

/// Everything that changes with the state of one [`Model`], sized once by [`Data::new`].
/// Muscle-indexed buffers are in model order; coordinate-indexed ones in coordinate order.
#[derive(Clone, Debug)]
pub struct Data {
    /// Tree kinematics and the dynamics algorithms' scratch.
    tree: dynamics::Data,
    /// Number of coordinates (row length of `arms`).
    nq: usize,
    /// L^MT per muscle, m (set by [`fwd_position`]).
    length: Vec<f64>,
    /// dL^MT/dt per muscle, m/s (set by [`fwd_velocity`]).
    speed: Vec<f64>,
    /// r_j = -dL^MT/dq_j, muscle-major: `arms[m * nq + j]`, m (or 1 for prismatic), 0 for a
    /// coordinate the path does not cross (set by [`fwd_position`]).
    arms: Vec<f64>,
    /// Every muscle's evaluation at the last [`fwd_actuation`].
    muscle: Vec<MuscleEval>,
    /// Tendon force per muscle, N (set by [`fwd_actuation`]).
    tendon_force: Vec<f64>,
    /// Generalised muscle force per coordinate, sum over muscles of r_mj F_m: N m or N (set by
    /// [`fwd_actuation`]).
    tau: Vec<f64>,
    /// Per muscle, the buffers of a wrapped or moving path's evaluation (empty for a straight
    /// path).
    paths: Vec<crate::path::PathScratch>,
}

impl Data {
    /// Buffers for `model`, filled with NaN until a stage writes them (0 for the arms).
    pub fn new(model: &Model) -> Data {
        let nq = model.nq();
        let nm = model.muscles.len();
        Data {
            tree: dynamics::Data::new(&model.tree),
            nq,
            length: vec![f64::NAN; nm],
            speed: vec![f64::NAN; nm],
            arms: vec![0.0; nm * nq],
            muscle: vec![NAN_EVAL; nm],
            tendon_force: vec![f64::NAN; nm],
            tau: vec![f64::NAN; nq],
            paths: model.muscles.iter().map(|u| u.path.scratch()).collect(),
        }
    }

    /// The tree kinematics (link poses) of the last [`fwd_position`].
    pub fn kinematics(&self) -> &dynamics::Data {
        &self.tree
    }

    /// The tree data, for the dynamics algorithms (hybrid dynamics, inverse dynamics) that run
    /// after [`fwd_position`] on the same poses.
    pub fn kinematics_mut(&mut self) -> &mut dynamics::Data {
        &mut self.tree
    }

    /// The tree data with the generalised muscle forces of the last [`fwd_actuation`], for a
    /// dynamics algorithm that applies them (hybrid dynamics).
    pub fn kinematics_and_forces(&mut self) -> (&mut dynamics::Data, &[f64]) {
        (&mut self.tree, &self.tau)
    }

    /// L^MT of muscle `m`, m.
    pub fn length(&self, m: usize) -> f64 {
        self.length[m]
    }

    /// Every muscle's L^MT, m.
    pub fn lengths(&self) -> &[f64] {
        &self.length
    }

    /// dL^MT/dt of muscle `m`, m/s.
    pub fn speed(&self, m: usize) -> f64 {
        self.speed[m]
    }

    /// Every muscle's dL^MT/dt, m/s.
    pub fn speeds(&self) -> &[f64] {
        &self.speed
    }

    /// The moment arms of muscle `m` about every coordinate (m, or 1 for prismatic).
    pub fn arms(&self, m: usize) -> &[f64] {
        &self.arms[m * self.nq..(m + 1) * self.nq]
    }

    /// The moment arm of muscle `m` about coordinate `j`.
    pub fn arm(&self, m: usize, j: usize) -> f64 {
        self.arms[m * self.nq + j]
    }

    /// Muscle `m`'s evaluation at the last [`fwd_actuation`].
    pub fn muscle(&self, m: usize) -> &MuscleEval {
        &self.muscle[m]
    }

    /// Every muscle's evaluation at the last [`fwd_actuation`].
    pub fn muscles(&self) -> &[MuscleEval] {
        &self.muscle
    }

    /// Tendon force of muscle `m`, N.
    pub fn tendon_force(&self, m: usize) -> f64 {
        self.tendon_force[m]
    }

    /// Generalised muscle force per coordinate (N m or N).
    pub fn generalized_forces(&self) -> &[f64] {
        &self.tau
    }
}

/// Position stage: the tree kinematics at `q` (rad or m, coordinate order), then every muscle's
/// path length and moment arms ([`crate::path::Path::length_and_arms`]).
/// Errors: the kinematics' (wrong length, not finite), or a non-finite path length.
pub fn fwd_position(model: &Model, q: &[f64], data: &mut Data) -> Result<(), StageError> {
    dynamics::forward_kinematics(&model.tree, &mut data.tree, q)?;
    let nq = data.nq;
    for (m, unit) in model.muscles.iter().enumerate() {
        let arms = &mut data.arms[m * nq..(m + 1) * nq];
        let length = unit
            .path
            .length_and_arms_in(&data.tree, q, arms, &mut data.paths[m]);
        if !length.is_finite() {
            return Err(StageError::Path {
                muscle: unit.muscle.name.clone(),
                length,
                q: q.to_vec(),
            });
        }
        data.length[m] = length;
    }
    Ok(())
}

/// Velocity stage: every muscle's lengthening speed dL^MT/dt = -sum_j r_j v_j at the speeds `v`
/// (rad/s or m/s, coordinate order), from the arms of the last [`fwd_position`]
/// ([`crate::path::Path::speed`]). `v` must have one entry per coordinate.
pub fn fwd_velocity(model: &Model, v: &[f64], data: &mut Data) {
    let nq = data.nq;
    for (m, unit) in model.muscles.iter().enumerate() {
        data.speed[m] = unit.path.speed(&data.arms[m * nq..(m + 1) * nq], v);
    }
}

/// Actuation stage: every muscle evaluated at its state (`states`, model order) and the
/// lengths and speeds of the last [`fwd_position`] / [`fwd_velocity`]
/// ([`crate::muscle::evaluate`], Thelen 2003 Appendix), its tendon force, and the generalised
/// muscle forces tau_j = sum_m r_mj F_m (summed muscle by muscle, from 0).
/// Errors: a non-finite tendon force, naming the muscle and its state.
pub fn fwd_actuation(
    model: &Model,
    states: &[MuscleState],
    data: &mut Data,
) -> Result<(), StageError> {
    for (m, unit) in model.muscles.iter().enumerate() {
        let s = states[m];
        let e = muscle::evaluate(
            &unit.muscle,
            s.activation,
            s.fiber_length,
            data.length[m],
            data.speed[m],
        );
        if !e.tendon_force.is_finite() {
            return Err(StageError::Muscle {
                muscle: unit.muscle.name.clone(),
                activation: s.activation,
                fiber_length: s.fiber_length,
                length: data.length[m],
                speed: data.speed[m],
            });
        }
        data.muscle[m] = e;
        data.tendon_force[m] = e.tendon_force;
    }
    let nq = data.nq;
    data.tau.iter_mut().for_each(|x| *x = 0.0);
    for m in 0..model.muscles.len() {
        for j in 0..nq {
            data.tau[j] += data.arms[m * nq + j] * data.tendon_force[m];
        }
    }
    Ok(())
}
