//! Multibody dynamics of a fixed-base kinematic tree (issue #4): forward kinematics, inverse
//! dynamics (recursive Newton-Euler), the joint-space mass matrix (composite rigid body),
//! forward and hybrid dynamics (articulated body), and point kinematics for muscle paths.
//!
//! This is not in Thelen (2003): the paper's Appendix gives the muscle model only; the skeleton
//! that muscles drive follows Featherstone, *Rigid Body Dynamics Algorithms* (2008), whose
//! equation and table numbers the functions cite. Design after Pinocchio: an immutable `Tree`
//! built once, a `Data` workspace sized from it once, and free functions
//! `f(&Tree, &mut Data, inputs)` that never allocate.
//!
//! # Conventions
//! - Equations of motion `M(q) q̈ + h(q, v) = τ`, `h` = Coriolis, centrifugal and gravity terms.
//! - Joint frame = child link frame (URDF); a joint's axis is in that frame. Revolute joints
//!   rotate by q about the axis (right-handed), prismatic joints translate by q along it.
//! - Spatial vectors are 3-vector pairs in each body's frame about its origin: motion
//!   `(ω, v)`, force `(n, f)` (see `spatial`). Gravity enters as a root acceleration `−g`.
//! - The root body (index 0) is the world frame. Floating bases are not modelled.
//!
//! # Symbols
//! | symbol | Rust | unit |
//! |---|---|---|
//! | q, q̇ (v), q̈ (a) | `q`, `v`, `a` / `data.qdd` | rad, rad/s, rad/s² (m, m/s, m/s² prismatic) |
//! | τ | `tau` | N·m (N prismatic) |
//! | M(q) | `data.mass_matrix` | kg·m², kg·m, kg |
//! | g | `gravity` | m/s², world frame |
//! | world pose of link i | `data.world_pose[i]`, `data.world[i]` | m |
//! | Sᵢ | joint axis as a motion subspace | - |
//! | Iᵢ, Iᵃᵢ | `SpatialInertia` | kg, kg·m, kg·m² |
//!
//! # Departures from the textbook
//! - Spatial inertias are kept as 3x3 blocks and transforms as (R, p) pairs instead of 6x6
//!   Plücker matrices: the same algebra with fewer operations.
//! - Hybrid dynamics (RBDA §9.2): a non-free joint passes its subtree's articulated inertia to
//!   its parent unreduced and its known acceleration into the bias force; its holding force is
//!   `Sᵀ (Iᵃ a + pᵃ)`. This equals solving the free block of the partitioned mass matrix.
//! - Bodies welded by fixed joints are merged into one segment when the tree is built (as
//!   Pinocchio does), so the dynamics loop over moving joints only.
//! - `aba` and `hybrid_dynamics` hold every spatial quantity in world coordinates about the world
//!   origin (as Pinocchio does), not in body frames: articulated inertias then pass to the parent
//!   without the `X* Iᵃ X⁻¹` change of frame, and only each segment's rigid inertia is rotated.
//!   RNEA and CRBA stay in body frames, where they need fewer operations.
//! - Singular articulated inertia of a free coordinate is an error naming the joint (relative
//!   threshold 1e-12 of the trace of the world-frame block about the world origin, angular for
//!   revolute, linear for prismatic joints), not a NaN.
//! - URDF `<dynamics damping friction>`, safety controllers, calibration, visual and collision
//!   geometry (mesh files are never opened) are ignored. A tree knows nothing of couplings: every
//!   moving joint is one of its coordinates. Mimic joints and `<coupling>`s are the model's
//!   (`crate::model::coupling`, `crate::model::dynamics`), which runs these algorithms on the
//!   joints' state and projects their results onto the independent coordinates.

mod aba;
mod crba;
mod data;
mod error;
pub mod inertia;
mod kinematics;
mod rnea;
pub mod spatial;
mod tree;

#[cfg(test)]
mod tests;

pub use aba::{aba, hybrid_dynamics, HybridInput};
pub use crba::crba;
pub use data::Data;
pub use error::DynamicsError;
pub use inertia::InertiaPolicy;
pub use kinematics::{
    accumulate_point_force, center_of_mass, forward_kinematics, kinetic_energy,
    point_jacobian_into, point_velocity, point_world, potential_energy,
};
pub use rnea::{gravity_forces, nonlinear_effects, rnea};
pub use tree::{
    Body, JointKind, Tree, TreeElement, TreeError, TreeErrorKind, TreeField, TreeWarning, MAX_MASS,
};
// The tree is built from a URDF in `spec::urdf_tree`: `dynamics` knows nothing of files.
pub(crate) use tree::physical_errors;
