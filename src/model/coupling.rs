//! Coupled coordinates (issue 13 §3): tree joints whose position is a function of one
//! independent coordinate, `q_j = f(q_k)`, and the map between the tree's joints and the
//! model's coordinates.
//!
//! The tree's moving joints are numbered with the independent ones first, in URDF order
//! (joint index = coordinate index for them), then the dependent ones in URDF order
//! (`spec::urdf_tree::from_urdf`). With `n_c` coordinates and `n_j` joints the map is
//!
//! | symbol | meaning | Rust | unit |
//! |---|---|---|---|
//! | q (n_c) | independent coordinates | `q` | rad or m |
//! | q_J (n_j) | every joint's position: q_J = (q, f_i(q_k(i))) | [`super::Data`] `q_joint` | rad or m |
//! | J (n_j x n_c) | dq_J/dq: identity on the independent rows, f_i'(q_k) in column k(i) of dependent row i | `slope` | joint unit per coordinate unit |
//! | J-dot v (n_j) | 0 on the independent rows, f_i''(q_k) v_k² on dependent row i | `curvature` x v_k² | rad/s² or m/s² |
//!
//! J has one non-zero per row (chains of couplings are refused when the model is compiled), so
//! it is kept as the slope of each dependent joint. Velocities and accelerations of the joints:
//! v_J = J v, a_J = J a + J-dot v (chain rule). Generalised forces, mass matrix and bias:
//! tau = Jᵀ tau_J, M = Jᵀ M_J J, b = Jᵀ (b_J + M_J J-dot v) (virtual work; Featherstone,
//! *Rigid Body Dynamics Algorithms* 2008, §3.2 and §8.1 on constrained systems with an explicit
//! constraint q_J = γ(q)). Muscle moment arms about the coordinates: r = Jᵀ r_J, since
//! r = -dL/dq = -(dL/dq_J) J.
//!
//! A URDF `<mimic joint="K" multiplier="m" offset="o"/>` on joint J is the coupling
//! q_J = m q_K + o, as Pinocchio's `buildModelFromUrdf(.., mimic=True)` reads it.

use crate::geometry::function::Function;

/// One dependent joint: `q_joint = function(q_coordinate)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Coupling {
    /// The dependent joint's name (a revolute or prismatic URDF joint).
    pub name: String,
    /// Its index among the tree's moving joints (at least the number of coordinates; a
    /// model's couplings are in joint order, `couplings[i].joint == n_c + i`).
    pub joint: usize,
    /// The independent coordinate it follows (index in `Model::coordinates`, which is also its
    /// tree joint index).
    pub coordinate: usize,
    /// q_joint as a function of q_coordinate, with its two derivatives (joint unit per
    /// coordinate unit).
    pub function: Function,
    /// Whether the dependent joint is revolute (rad) rather than prismatic (m).
    pub revolute: bool,
}

/// Applies `r = Jᵀ r_J` to one row of joint-space quantities (moment arms or generalised
/// forces): `out[k] = joint[k] + Σ_{i: k(i) = k} slope_i joint[n_c + i]`.
///
/// `joint` has one entry per tree joint, `out` one per coordinate, `slope` one per coupling.
pub fn project_row(couplings: &[Coupling], slope: &[f64], joint: &[f64], out: &mut [f64]) {
    let nc = out.len();
    out.copy_from_slice(&joint[..nc]);
    for (c, s) in couplings.iter().zip(slope) {
        out[c.coordinate] += s * joint[c.joint];
    }
}
