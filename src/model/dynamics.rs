//! The skeleton's dynamics in the model's coordinates: inverse dynamics, gravity forces, the
//! mass matrix, forward and hybrid dynamics of a [`Model`], on the tree algorithms of
//! [`crate::dynamics`] (RNEA, CRBA, ABA; Featherstone 2008).
//!
//! A model without couplings is the tree itself: every function here calls the tree algorithm
//! directly (the identity map; the same numbers, bit for bit, and the same cost). With
//! couplings ([`super::coupling`]) the tree algorithms run on the joints' state q_J, v_J,
//! a_J = J a + J-dot v and their results are projected onto the coordinates:
//!
//! | quantity | in the coordinates | tree algorithm |
//! |---|---|---|
//! | inverse dynamics tau | Jᵀ RNEA(q_J, v_J, J a + J-dot v) | `rnea` |
//! | gravity forces g | Jᵀ g_J(q_J) | `gravity_forces` |
//! | mass matrix M | Jᵀ M_J(q_J) J | `crba` |
//! | bias b | Jᵀ (h_J + M_J J-dot v) = Jᵀ RNEA(q_J, v_J, J-dot v) | `rnea` |
//! | forward dynamics | M a = tau - b (Cholesky) | - |
//! | hybrid dynamics | M_ff a_f = tau_f - b_f - M_fk a_k; tau_k = M_k. a + b_k | - |
//!
//! Departure: with couplings, forward and hybrid dynamics solve the projected mass matrix
//! (O(n³) in the coordinates, small for a musculoskeletal model) instead of running the O(n)
//! articulated-body algorithm, which has no form for joints that follow other joints. A free
//! coordinate whose projected inertia is not positive (Cholesky pivot at most 1e-12 of the
//! largest diagonal entry of the free block) is a `SingularInertia` error naming it.
//!
//! Every function takes the coordinates and fills the joints' state itself: nothing depends on
//! an earlier call. No function allocates (the scratch lives in [`Data`]).

use nalgebra::DMatrix;

use super::data::{Data, JointState};
use super::Model;
use crate::dynamics::{self, DynamicsError, HybridInput};

/// Scratch and results of the projected dynamics, sized once from the model (empty without
/// couplings): vectors per coordinate unless said.
#[derive(Clone, Debug)]
pub(crate) struct Projected {
    /// a_J = J a + J-dot v per tree joint, rad/s² or m/s².
    a_joint: Vec<f64>,
    /// Generalised forces in the coordinates (inverse dynamics, gravity), N m or N.
    tau: Vec<f64>,
    /// Bias b = Jᵀ (h_J + M_J J-dot v), N m or N.
    bias: Vec<f64>,
    /// Accelerations (forward and hybrid dynamics), rad/s² or m/s².
    qdd: Vec<f64>,
    /// Hybrid dynamics: the generalised force each coordinate carries, N m or N.
    tau_required: Vec<f64>,
    /// M = Jᵀ M_J J (both triangles), kg m², kg m, kg.
    mass: DMatrix<f64>,
    /// Cholesky factor of the free block (lower triangle, free-block indices).
    factor: DMatrix<f64>,
    /// Right-hand side, then solution, of the free block.
    rhs: Vec<f64>,
    /// The free coordinates' indices (first `n_free` entries used).
    free: Vec<usize>,
    /// Every coordinate free, and zero known accelerations: [`forward_dynamics`]'s input.
    all_free: Vec<bool>,
    zeros: Vec<f64>,
}

impl Projected {
    pub(crate) fn new(model: &Model) -> Projected {
        let (nc, nj) = if model.couplings.is_empty() {
            (0, 0)
        } else {
            (model.nq(), model.tree.nq())
        };
        Projected {
            a_joint: vec![0.0; nj],
            tau: vec![0.0; nc],
            bias: vec![0.0; nc],
            qdd: vec![0.0; nc],
            tau_required: vec![0.0; nc],
            mass: DMatrix::zeros(nc, nc),
            factor: DMatrix::zeros(nc, nc),
            rhs: vec![0.0; nc],
            free: vec![0; nc],
            all_free: vec![true; nc],
            zeros: vec![0.0; nc],
        }
    }
}

/// Checks a coordinate-sized input's length.
fn check_len(model: &Model, input: &'static str, x: &[f64]) -> Result<(), DynamicsError> {
    if x.len() == model.nq() {
        Ok(())
    } else {
        Err(DynamicsError::Dimension {
            input,
            expected: model.nq(),
            found: x.len(),
        })
    }
}

/// a_J = J a + J-dot v (with `a` = None meaning zero): independent rows copy `a`, dependent row
/// i is slope_i a_k + curvature_i v_k².
fn joint_accelerations(
    model: &Model,
    joints: &JointState,
    v: &[f64],
    a: Option<&[f64]>,
    out: &mut [f64],
) {
    let nc = model.nq();
    match a {
        Some(a) => out[..nc].copy_from_slice(a),
        None => out[..nc].iter_mut().for_each(|x| *x = 0.0),
    }
    for (i, c) in model.couplings.iter().enumerate() {
        let (k, vk) = (c.coordinate, v[c.coordinate]);
        let ak = a.map_or(0.0, |a| a[k]);
        out[c.joint] = joints.slope[i] * ak + joints.curvature[i] * vk * vk;
    }
}

/// Inverse dynamics in the coordinates: the generalised forces (N m or N) that give
/// accelerations `a` at positions `q` and speeds `v` under the model's gravity.
pub fn inverse_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    let g = model.gravity;
    if model.couplings.is_empty() {
        return dynamics::rnea(&model.tree, &mut data.tree, q, v, a, &g);
    }
    check_len(model, "a", a)?;
    let (j, p) = (&mut data.joints, &mut data.projected);
    j.set_positions(model, q)?;
    j.set_velocities(model, v)?;
    joint_accelerations(model, j, v, Some(a), &mut p.a_joint);
    let tau_j = dynamics::rnea(&model.tree, &mut data.tree, &j.q, &j.v, &p.a_joint, &g)?;
    super::coupling::project_row(&model.couplings, &j.slope, tau_j, &mut p.tau);
    Ok(&p.tau)
}

/// Generalised gravity forces in the coordinates at `q` (N m or N): the forces that hold the
/// skeleton still.
pub fn gravity_forces<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    let g = model.gravity;
    if model.couplings.is_empty() {
        return dynamics::gravity_forces(&model.tree, &mut data.tree, q, &g);
    }
    let (j, p) = (&mut data.joints, &mut data.projected);
    j.set_positions(model, q)?;
    let tau_j = dynamics::gravity_forces(&model.tree, &mut data.tree, &j.q, &g)?;
    super::coupling::project_row(&model.couplings, &j.slope, tau_j, &mut p.tau);
    Ok(&p.tau)
}

/// The mass matrix in the coordinates at `q`: M = Jᵀ M_J J (both triangles), kg m², kg m or
/// kg.
pub fn mass_matrix<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d DMatrix<f64>, DynamicsError> {
    if model.couplings.is_empty() {
        return dynamics::crba(&model.tree, &mut data.tree, q);
    }
    data.joints.set_positions(model, q)?;
    project_mass(model, data)?;
    Ok(&data.projected.mass)
}

/// M = Jᵀ M_J J at the joints' positions already in `data.joints`.
fn project_mass(model: &Model, data: &mut Data) -> Result<(), DynamicsError> {
    let j = &data.joints;
    let mj = dynamics::crba(&model.tree, &mut data.tree, &j.q)?;
    let nc = model.nq();
    // Row i of J: (coordinate, slope).
    let row = |i: usize| -> (usize, f64) {
        if i < nc {
            (i, 1.0)
        } else {
            let c = i - nc;
            (model.couplings[c].coordinate, j.slope[c])
        }
    };
    let m = &mut data.projected.mass;
    m.fill(0.0);
    for a in 0..j.nj {
        let (ka, sa) = row(a);
        for b in 0..j.nj {
            let (kb, sb) = row(b);
            m[(ka, kb)] += sa * sb * mj[(a, b)];
        }
    }
    Ok(())
}

/// The bias b = Jᵀ RNEA(q_J, v_J, J-dot v) at the joints' state already in `data.joints`.
fn project_bias(model: &Model, data: &mut Data, v: &[f64]) -> Result<(), DynamicsError> {
    let g = model.gravity;
    let (j, p) = (&data.joints, &mut data.projected);
    joint_accelerations(model, j, v, None, &mut p.a_joint);
    let h = dynamics::rnea(&model.tree, &mut data.tree, &j.q, &j.v, &p.a_joint, &g)?;
    super::coupling::project_row(&model.couplings, &j.slope, h, &mut p.bias);
    Ok(())
}

/// Forward dynamics in the coordinates: the accelerations (rad/s² or m/s²) that generalised
/// forces `tau` (N m or N) give at `q`, `v` under the model's gravity.
pub fn forward_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    if model.couplings.is_empty() {
        return dynamics::aba(&model.tree, &mut data.tree, q, v, tau, &model.gravity);
    }
    // The flags live in `data`; taken out for the call so that `data` can be borrowed.
    let free = std::mem::take(&mut data.projected.all_free);
    let known = std::mem::take(&mut data.projected.zeros);
    let input = HybridInput {
        q,
        v,
        tau,
        known_accel: &known,
        free: &free,
    };
    let r = hybrid_coupled(model, data, &input, None);
    data.projected.all_free = free;
    data.projected.zeros = known;
    r?;
    Ok(&data.projected.qdd)
}

/// Hybrid dynamics in the coordinates ([`dynamics::hybrid_dynamics`] on the model): free
/// coordinates get accelerations from `input.tau`, locked and prescribed ones follow
/// `input.known_accel` and get the force that holds them. Returns (q̈, τ) per coordinate.
pub fn hybrid_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    input: &HybridInput<'_>,
) -> Result<(&'d [f64], &'d [f64]), DynamicsError> {
    if model.couplings.is_empty() {
        return dynamics::hybrid_dynamics(&model.tree, &mut data.tree, input, &model.gravity);
    }
    hybrid_coupled(model, data, input, None)?;
    Ok((&data.projected.qdd, &data.projected.tau_required))
}

/// [`hybrid_dynamics`] with the generalised muscle forces of the last
/// [`super::fwd_actuation`] as the applied forces (`input.tau` is ignored): what the simulator
/// integrates.
pub fn hybrid_dynamics_with_muscles<'d>(
    model: &Model,
    data: &'d mut Data,
    input: &HybridInput<'_>,
) -> Result<(&'d [f64], &'d [f64]), DynamicsError> {
    if model.couplings.is_empty() {
        let with_muscles = HybridInput {
            tau: &data.tau,
            ..*input
        };
        return dynamics::hybrid_dynamics(
            &model.tree,
            &mut data.tree,
            &with_muscles,
            &model.gravity,
        );
    }
    let mut tau = std::mem::take(&mut data.tau);
    let r = hybrid_coupled(model, data, input, Some(&tau));
    std::mem::swap(&mut data.tau, &mut tau);
    r?;
    Ok((&data.projected.qdd, &data.projected.tau_required))
}

/// The partitioned solve of the projected equations (module docs); `tau` overrides
/// `input.tau` when given.
fn hybrid_coupled(
    model: &Model,
    data: &mut Data,
    input: &HybridInput<'_>,
    tau: Option<&[f64]>,
) -> Result<(), DynamicsError> {
    let tau = tau.unwrap_or(input.tau);
    for (name, x) in [("tau", tau), ("known_accel", input.known_accel)] {
        check_len(model, name, x)?;
    }
    if input.free.len() != model.nq() {
        return Err(DynamicsError::Dimension {
            input: "free",
            expected: model.nq(),
            found: input.free.len(),
        });
    }
    data.joints.set_positions(model, input.q)?;
    data.joints.set_velocities(model, input.v)?;
    project_mass(model, data)?;
    project_bias(model, data, input.v)?;
    let p = &mut data.projected;
    let nc = model.nq();
    let mut nf = 0;
    for (k, &f) in input.free.iter().enumerate() {
        if f {
            p.free[nf] = k;
            nf += 1;
        } else {
            p.qdd[k] = input.known_accel[k];
        }
    }
    // rhs_f = tau_f - b_f - Σ_known M_fl a_l.
    for r in 0..nf {
        let f = p.free[r];
        let mut x = tau[f] - p.bias[f];
        for l in (0..nc).filter(|&l| !input.free[l]) {
            x -= p.mass[(f, l)] * p.qdd[l];
        }
        p.rhs[r] = x;
    }
    solve_free_block(model, p, nf)?;
    for r in 0..nf {
        p.qdd[p.free[r]] = p.rhs[r];
    }
    for (k, &t) in tau.iter().enumerate() {
        p.tau_required[k] = if input.free[k] {
            t
        } else {
            (0..nc).map(|l| p.mass[(k, l)] * p.qdd[l]).sum::<f64>() + p.bias[k]
        };
    }
    Ok(())
}

/// Solves M_ff x = rhs in place (`p.rhs`, first `nf` entries) by Cholesky, M_ff the block of
/// the free coordinates `p.free[..nf]`.
fn solve_free_block(model: &Model, p: &mut Projected, nf: usize) -> Result<(), DynamicsError> {
    let scale = (0..nf)
        .map(|r| p.mass[(p.free[r], p.free[r])].abs())
        .fold(0.0, f64::max);
    let l = &mut p.factor;
    for r in 0..nf {
        for c in 0..=r {
            let mut s = p.mass[(p.free[r], p.free[c])];
            for k in 0..c {
                s -= l[(r, k)] * l[(c, k)];
            }
            if r == c {
                if !(s > 1e-12 * scale && s.is_finite()) {
                    let k = p.free[r];
                    return Err(DynamicsError::SingularInertia {
                        joint: model.coordinates[k].name.clone(),
                        coordinate: k,
                        pivot: s,
                    });
                }
                l[(r, r)] = s.sqrt();
            } else {
                l[(r, c)] = s / l[(c, c)];
            }
        }
    }
    // L y = rhs, then Lᵀ x = y.
    for r in 0..nf {
        let mut s = p.rhs[r];
        for k in 0..r {
            s -= l[(r, k)] * p.rhs[k];
        }
        p.rhs[r] = s / l[(r, r)];
    }
    for r in (0..nf).rev() {
        let mut s = p.rhs[r];
        for k in r + 1..nf {
            s -= l[(k, r)] * p.rhs[k];
        }
        p.rhs[r] = s / l[(r, r)];
    }
    Ok(())
}
