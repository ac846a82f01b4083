//! Inverse dynamics by the recursive Newton-Euler algorithm (Featherstone 2008, Table 5.1).

use super::data::{check_input, check_vector, Data};
use super::error::DynamicsError;
use super::spatial::Motion;
use super::tree::Tree;
use nalgebra::Vector3;

/// Inverse dynamics: the generalised forces `τ = M(q) a + h(q, v)` (N·m or N per coordinate)
/// that produce accelerations `a` (rad/s² or m/s²) at positions `q` and velocities `v`, under
/// gravity `gravity` (m/s², world frame). Writes and returns `data.tau`.
///
/// Forward pass: `vᵢ = Xᵢ⁻¹ v_λ + S q̇ᵢ`, `aᵢ = Xᵢ⁻¹ a_λ + S q̈ᵢ + vᵢ × S q̇ᵢ` with `a₀ = −g`;
/// `fᵢ = Iᵢ aᵢ + vᵢ ×* Iᵢ vᵢ`. Backward pass: `τᵢ = Sᵀ fᵢ`, `f_λ += Xᵢ* fᵢ`.
pub fn rnea<'d>(
    tree: &Tree,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    gravity: &Vector3<f64>,
) -> Result<&'d [f64], DynamicsError> {
    check_input(tree, "v", v)?;
    check_input(tree, "a", a)?;
    rnea_impl(tree, data, q, Some(v), Some(a), gravity)?;
    Ok(&data.tau)
}

/// Generalised gravity forces `g(q) = rnea(q, 0, 0)` (N·m or N): the forces that hold the tree
/// still at `q`. Writes and returns `data.tau`.
pub fn gravity_forces<'d>(
    tree: &Tree,
    data: &'d mut Data,
    q: &[f64],
    gravity: &Vector3<f64>,
) -> Result<&'d [f64], DynamicsError> {
    rnea_impl(tree, data, q, None, None, gravity)?;
    Ok(&data.tau)
}

/// Nonlinear effects `h(q, v) = rnea(q, v, 0)` (N·m or N): Coriolis, centrifugal and gravity
/// forces. Writes and returns `data.tau`.
pub fn nonlinear_effects<'d>(
    tree: &Tree,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    gravity: &Vector3<f64>,
) -> Result<&'d [f64], DynamicsError> {
    check_input(tree, "v", v)?;
    rnea_impl(tree, data, q, Some(v), None, gravity)?;
    Ok(&data.tau)
}

/// RNEA with absent velocity or acceleration meaning zero (no allocation for the zeros).
fn rnea_impl(
    tree: &Tree,
    data: &mut Data,
    q: &[f64],
    v: Option<&[f64]>,
    a: Option<&[f64]>,
    gravity: &Vector3<f64>,
) -> Result<(), DynamicsError> {
    data.check(tree)?;
    check_input(tree, "q", q)?;
    check_vector("gravity", gravity)?;
    data.velocity[0] = Motion::zero();
    data.acceleration[0] = Motion {
        angular: Vector3::zeros(),
        linear: -gravity,
    };
    for (i, b) in tree.segments.iter().enumerate().skip(1) {
        let c = b.coordinate;
        let moving = c < q.len();
        let qi = if moving { q[c] } else { 0.0 };
        let x = b.joint_transform(qi);
        data.segment_transform[i] = x;
        let p = b.parent;
        let mut vel = x.motion_to_child(&data.velocity[p]);
        let mut acc = x.motion_to_child(&data.acceleration[p]);
        if moving {
            if let Some(v) = v {
                let s_qd = b.subspace_times(v[c]);
                vel = vel.add(&s_qd);
                acc = acc.add(&vel.cross_motion(&s_qd));
            }
            if let Some(a) = a {
                acc = acc.add(&b.subspace_times(a[c]));
            }
        }
        data.velocity[i] = vel;
        data.acceleration[i] = acc;
        data.joint_force[i] = b
            .rigid_times(&acc)
            .add(&vel.cross_force(&b.rigid_times(&vel)));
    }
    for (i, b) in tree.segments.iter().enumerate().skip(1).rev() {
        let f = data.joint_force[i];
        if b.coordinate < q.len() {
            data.tau[b.coordinate] = b.project(&f);
        }
        let fp = data.segment_transform[i].force_to_parent(&f);
        let parent = &mut data.joint_force[b.parent];
        *parent = parent.add(&fp);
    }
    Ok(())
}
