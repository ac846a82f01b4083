//! Workspace and results of the algorithms, sized from a `Tree` once.

use super::error::DynamicsError;
use super::spatial::{Force, Motion, SpatialInertia, Transform};
use super::tree::Tree;
use nalgebra::{DMatrix, Isometry3, Vector3};

/// Everything the algorithms compute or need as scratch space, sized once from a `Tree` so
/// that no algorithm allocates. One `Data` per thread; the `Tree` is shared.
///
/// `world_pose` and `world` have one entry per body (`tree.bodies().len()`), coordinate-indexed
/// vectors `tree.nq()` entries.
#[derive(Clone, Debug)]
pub struct Data {
    /// World pose of every link frame (set by `forward_kinematics`, `potential_energy`), m.
    pub world_pose: Vec<Isometry3<f64>>,
    /// Parent-from-segment transforms at the last `q` (segments = moving joints with the
    /// fixed-joint bodies welded to them; scratch of the dynamics algorithms).
    pub(crate) segment_transform: Vec<Transform>,
    /// `aba`: world-from-segment transforms (scratch).
    pub(crate) segment_world: Vec<Transform>,
    /// `aba`: joint motion subspace of every segment in world coordinates (scratch).
    pub(crate) axis_world: Vec<Motion>,
    /// World-from-body transforms as matrices (set with `world_pose`).
    pub world: Vec<Transform>,
    /// Segment spatial velocity in the segment frame (rad/s, m/s) (scratch).
    pub(crate) velocity: Vec<Motion>,
    /// Segment spatial acceleration offset by −gravity (the root accelerates at −g so gravity
    /// acts as an inertial force), rad/s², m/s² (scratch).
    pub(crate) acceleration: Vec<Motion>,
    /// `rnea`: force the joint transmits from parent to segment, N·m and N (scratch).
    pub(crate) joint_force: Vec<Force>,
    /// Velocity-product acceleration `c = v × S qd` (scratch).
    pub(crate) bias_acceleration: Vec<Motion>,
    /// Articulated-body inertias (scratch of `aba`) or composite inertias (scratch of `crba`).
    pub(crate) articulated: Vec<SpatialInertia>,
    /// Articulated bias forces (scratch).
    pub(crate) bias_force: Vec<Force>,
    /// `U = Iᵃ S` per body (scratch).
    pub(crate) u_force: Vec<Force>,
    /// `D⁻¹ = (Sᵀ U)⁻¹` per body (scratch).
    pub(crate) inv_d: Vec<f64>,
    /// `u = τ − Sᵀ pᵃ` per body (scratch).
    pub(crate) u_scalar: Vec<f64>,
    /// Generalised forces: output of `rnea`, `gravity_forces`, `nonlinear_effects`
    /// (N·m or N per coordinate).
    pub tau: Vec<f64>,
    /// Generalised accelerations: output of `aba`, `hybrid_dynamics` (rad/s² or m/s²).
    pub qdd: Vec<f64>,
    /// `hybrid_dynamics`: the generalised force every coordinate carries; the input τ for free
    /// coordinates, the holding force for locked and prescribed ones (N·m or N).
    pub tau_required: Vec<f64>,
    /// Joint-space mass matrix, output of `crba` (both triangles filled), kg·m², kg·m, kg.
    pub mass_matrix: DMatrix<f64>,
}

impl Data {
    /// Workspace for `tree`.
    pub fn new(tree: &Tree) -> Data {
        let nb = tree.bodies().len();
        let n = tree.segments.len();
        let nq = tree.nq();
        Data {
            world_pose: vec![Isometry3::identity(); nb],
            segment_transform: vec![Transform::identity(); n],
            segment_world: vec![Transform::identity(); n],
            axis_world: vec![Motion::zero(); n],
            world: vec![Transform::identity(); nb],
            velocity: vec![Motion::zero(); n],
            acceleration: vec![Motion::zero(); n],
            joint_force: vec![Force::zero(); n],
            bias_acceleration: vec![Motion::zero(); n],
            articulated: vec![SpatialInertia::zero(); n],
            bias_force: vec![Force::zero(); n],
            u_force: vec![Force::zero(); n],
            inv_d: vec![0.0; n],
            u_scalar: vec![0.0; n],
            tau: vec![0.0; nq],
            qdd: vec![0.0; nq],
            tau_required: vec![0.0; nq],
            mass_matrix: DMatrix::zeros(nq, nq),
        }
    }

    /// Checks that this `Data` was made for a tree of `tree`'s size.
    pub(crate) fn check(&self, tree: &Tree) -> Result<(), DynamicsError> {
        let n = tree.bodies().len();
        if self.world.len() != n
            || self.velocity.len() != tree.segments.len()
            || self.tau.len() != tree.nq()
        {
            return Err(DynamicsError::Dimension {
                input: "data",
                expected: n,
                found: self.world.len(),
            });
        }
        Ok(())
    }
}

/// Checks a coordinate-sized input: length and finiteness.
pub(crate) fn check_input(
    tree: &Tree,
    input: &'static str,
    x: &[f64],
) -> Result<(), DynamicsError> {
    if x.len() != tree.nq() {
        return Err(DynamicsError::Dimension {
            input,
            expected: tree.nq(),
            found: x.len(),
        });
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(DynamicsError::NonFinite {
            input,
            name: tree.coordinate_names()[i].clone(),
        });
    }
    Ok(())
}

/// Checks a 3-vector input for finiteness.
pub(crate) fn check_vector(input: &'static str, x: &Vector3<f64>) -> Result<(), DynamicsError> {
    if x.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(DynamicsError::NonFinite {
            input,
            name: input.to_string(),
        })
    }
}
