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
//! Coupled coordinates ([`super::coupling`]): the position stage first fills every tree
//! joint's position q_J from the coordinates q (q_J = (q, f_i(q_k))) and the slopes f_i' and
//! curvatures f_i'' of the couplings, then runs the kinematics and the paths on q_J; the moment
//! arms the paths give about the tree joints are projected onto the coordinates (r = Jᵀ r_J).
//! The velocity stage fills v_J = J v. A model without couplings skips all of it (the arms are
//! computed in place, as before).
//!
//! Error policy (the one place): a stage fails with a [`StageError`] that names the muscle (for
//! a path or a muscle) and the state it failed at; the caller adds the time when there is one.
//! Nothing is skipped or replaced by a default.

use crate::dynamics::{self, DynamicsError};
use crate::model::coupling::project_row;
use crate::model::dynamics::Projected;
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
    pub(super) tree: dynamics::Data,
    /// Number of coordinates (row length of `arms`).
    nq: usize,
    /// The tree joints' state from the coordinates (empty without couplings).
    pub(super) joints: JointState,
    /// Scratch and results of the projected dynamics (empty without couplings).
    pub(super) projected: Projected,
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
    pub(super) tau: Vec<f64>,
    /// Per muscle, the buffers of a wrapped or moving path's evaluation (empty for a straight
    /// path).
    paths: Vec<crate::path::PathScratch>,
}

/// Every tree joint's state from the coordinates, for a model with couplings (all empty
/// without): one entry per tree joint (`q`, `v`, `arms` rows) or per coupling (`slope`,
/// `curvature`).
#[derive(Clone, Debug, Default)]
pub(super) struct JointState {
    /// Number of tree joints (row length of `arms`).
    pub(super) nj: usize,
    /// q_J: every joint's position, rad or m (set by [`fwd_position`] and the projected
    /// dynamics).
    pub(super) q: Vec<f64>,
    /// v_J = J v, rad/s or m/s (set by [`fwd_velocity`] and the projected dynamics).
    pub(super) v: Vec<f64>,
    /// f_i'(q_k) per coupling: the dependent row of J (joint unit per coordinate unit).
    pub(super) slope: Vec<f64>,
    /// f_i''(q_k) per coupling (J-dot v of row i = curvature_i v_k²).
    pub(super) curvature: Vec<f64>,
    /// r_J = -dL/dq_J per muscle and tree joint, muscle-major (m, or 1 for prismatic).
    pub(super) arms: Vec<f64>,
}

impl JointState {
    fn new(model: &Model) -> JointState {
        if model.couplings.is_empty() {
            return JointState::default();
        }
        let nj = model.tree.nq();
        let n = model.couplings.len();
        JointState {
            nj,
            q: vec![f64::NAN; nj],
            v: vec![f64::NAN; nj],
            slope: vec![f64::NAN; n],
            curvature: vec![f64::NAN; n],
            arms: vec![0.0; model.muscles.len() * nj],
        }
    }

    /// q_J from the coordinates `q` (rad or m), with the slope and curvature of every coupling.
    pub(super) fn set_positions(&mut self, model: &Model, q: &[f64]) -> Result<(), DynamicsError> {
        let nc = model.nq();
        if q.len() != nc {
            return Err(DynamicsError::Dimension {
                input: "q",
                expected: nc,
                found: q.len(),
            });
        }
        self.q[..nc].copy_from_slice(q);
        for (i, c) in model.couplings.iter().enumerate() {
            let f = c.function.eval(q[c.coordinate]);
            self.q[c.joint] = f.value;
            self.slope[i] = f.d1;
            self.curvature[i] = f.d2;
        }
        Ok(())
    }

    /// v_J = J v from the coordinate speeds `v` (rad/s or m/s) and the slopes of the last
    /// [`JointState::set_positions`].
    pub(super) fn set_velocities(&mut self, model: &Model, v: &[f64]) -> Result<(), DynamicsError> {
        let nc = model.nq();
        if v.len() != nc {
            return Err(DynamicsError::Dimension {
                input: "v",
                expected: nc,
                found: v.len(),
            });
        }
        self.v[..nc].copy_from_slice(v);
        for (c, s) in model.couplings.iter().zip(&self.slope) {
            self.v[c.joint] = s * v[c.coordinate];
        }
        Ok(())
    }
}

impl Data {
    /// Buffers for `model`, filled with NaN until a stage writes them (0 for the arms).
    pub fn new(model: &Model) -> Data {
        let nq = model.nq();
        let nm = model.muscles.len();
        Data {
            tree: dynamics::Data::new(&model.tree),
            nq,
            joints: JointState::new(model),
            projected: Projected::new(model),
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

    /// Every tree joint's position q_J at the last [`fwd_position`] (rad or m, tree joint
    /// order): the coordinates themselves when the model has no couplings.
    pub fn joint_positions<'a>(&'a self, q: &'a [f64]) -> &'a [f64] {
        if self.joints.nj == 0 {
            q
        } else {
            &self.joints.q
        }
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
/// path length and moment arms ([`crate::path::Path::length_and_arms`]). With couplings the
/// joints' positions come first and the arms about the joints are projected onto the
/// coordinates (module docs).
/// Errors: the kinematics' (wrong length, not finite), or a non-finite path length.
pub fn fwd_position(model: &Model, q: &[f64], data: &mut Data) -> Result<(), StageError> {
    if !model.couplings.is_empty() {
        return fwd_position_coupled(model, q, data);
    }
    dynamics::forward_kinematics(&model.tree, &mut data.tree, q)?;
    let nq = data.nq;
    for (m, unit) in model.muscles.iter().enumerate() {
        let arms = &mut data.arms[m * nq..(m + 1) * nq];
        let length = unit
            .path
            .length_and_arms_in(&data.tree, q, arms, &mut data.paths[m]);
        check_length(unit, length, q)?;
        data.length[m] = length;
    }
    Ok(())
}

/// A non-finite path length is a [`StageError::Path`] naming the muscle.
fn check_length(unit: &crate::model::MuscleUnit, length: f64, q: &[f64]) -> Result<(), StageError> {
    if length.is_finite() {
        Ok(())
    } else {
        Err(StageError::Path {
            muscle: unit.muscle.name.clone(),
            length,
            q: q.to_vec(),
        })
    }
}

/// [`fwd_position`] of a model with couplings: q_J, the kinematics and paths on it, r = Jᵀ r_J.
fn fwd_position_coupled(model: &Model, q: &[f64], data: &mut Data) -> Result<(), StageError> {
    let j = &mut data.joints;
    j.set_positions(model, q)?;
    dynamics::forward_kinematics(&model.tree, &mut data.tree, &j.q)?;
    let (nq, nj) = (data.nq, j.nj);
    for (m, unit) in model.muscles.iter().enumerate() {
        let joint_arms = &mut j.arms[m * nj..(m + 1) * nj];
        let length = unit
            .path
            .length_and_arms_in(&data.tree, &j.q, joint_arms, &mut data.paths[m]);
        check_length(unit, length, q)?;
        data.length[m] = length;
        let arms = &mut data.arms[m * nq..(m + 1) * nq];
        project_row(&model.couplings, &j.slope, joint_arms, arms);
    }
    Ok(())
}

/// Velocity stage: every muscle's lengthening speed dL^MT/dt = -sum_j r_j v_j at the speeds `v`
/// (rad/s or m/s, coordinate order), from the arms of the last [`fwd_position`]
/// ([`crate::path::Path::speed`]). `v` must have one entry per coordinate.
pub fn fwd_velocity(model: &Model, v: &[f64], data: &mut Data) {
    if !model.couplings.is_empty() {
        // Σ_J r_J v_J = Σ_k (Jᵀ r_J)_k v_k: the speed from the joints' arms and speeds.
        let j = &mut data.joints;
        if j.set_velocities(model, v).is_err() {
            data.speed.iter_mut().for_each(|s| *s = f64::NAN);
            return;
        }
        for (m, unit) in model.muscles.iter().enumerate() {
            data.speed[m] = unit.path.speed(&j.arms[m * j.nj..(m + 1) * j.nj], &j.v);
        }
        return;
    }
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
