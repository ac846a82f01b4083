//! Forward and hybrid dynamics by the articulated-body algorithm (Featherstone 2008, Table 7.1,
//! and §9.2 for the hybrid form).

use super::data::{check_input, check_vector, Data};
use super::error::DynamicsError;
use super::spatial::{mat_vec, rotate_symmetric, skew, Force, Motion, SpatialInertia, Transform};
use super::tree::{JointMotion, Tree};
use nalgebra::{Matrix3, Vector3};

/// Forward dynamics: the accelerations `q̈ = M(q)⁻¹ (τ − h(q, v))` (rad/s² or m/s²) produced by
/// generalised forces `tau` (N·m or N) at positions `q` and velocities `v`, under gravity
/// `gravity` (m/s², world frame). Writes and returns `data.qdd`.
///
/// Errors with `SingularInertia` naming the joint when a coordinate moves no inertia along its
/// axis (`D = Sᵀ Iᵃ S ≤ 1e-12 · trace` of the relevant block of the articulated inertia).
pub fn aba<'d>(
    tree: &Tree,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    gravity: &Vector3<f64>,
) -> Result<&'d [f64], DynamicsError> {
    articulated_body(tree, data, q, v, tau, None, gravity)?;
    Ok(&data.qdd)
}

/// Inputs of `hybrid_dynamics`: which coordinates are free and the known quantities.
#[derive(Clone, Copy, Debug)]
pub struct HybridInput<'a> {
    /// Joint positions, rad or m.
    pub q: &'a [f64],
    /// Joint velocities, rad/s or m/s.
    pub v: &'a [f64],
    /// Applied generalised forces, N·m or N; used for free coordinates, ignored for the others.
    pub tau: &'a [f64],
    /// Known accelerations, rad/s² or m/s²; used for locked (0) and prescribed coordinates,
    /// ignored for free ones.
    pub known_accel: &'a [f64],
    /// `true` for coordinates integrated from `tau`; `false` for locked and prescribed ones.
    pub free: &'a [bool],
}

/// Hybrid dynamics: free coordinates get accelerations from their applied forces, locked and
/// prescribed coordinates follow their known accelerations and get the generalised force that
/// makes them do so. Solves the partitioned `M q̈ = τ − h` (free rows: `τ_f` known, `q̈_f`
/// unknown; other rows: `q̈_p` known, `τ_p` unknown) in O(n) without forming `M`.
///
/// Returns `(q̈, τ)`, both per coordinate: `q̈` is `known_accel` on non-free coordinates; `τ` is
/// the input `tau` on free coordinates and the holding force (N·m or N) on the others. They live
/// in `data.qdd` and `data.tau_required`.
///
/// A non-free joint passes its subtree's inertia to its parent rigidly, so massless links are
/// fine where no free coordinate needs their inertia; a free coordinate that moves no inertia is
/// a `SingularInertia` error naming its joint.
pub fn hybrid_dynamics<'d>(
    tree: &Tree,
    data: &'d mut Data,
    input: &HybridInput<'_>,
    gravity: &Vector3<f64>,
) -> Result<(&'d [f64], &'d [f64]), DynamicsError> {
    if input.free.len() != tree.nq() {
        return Err(DynamicsError::Dimension {
            input: "free",
            expected: tree.nq(),
            found: input.free.len(),
        });
    }
    check_input(tree, "known_accel", input.known_accel)?;
    articulated_body(
        tree,
        data,
        input.q,
        input.v,
        input.tau,
        Some((input.known_accel, input.free)),
        gravity,
    )?;
    Ok((&data.qdd, &data.tau_required))
}

/// The articulated-body algorithm; `prescribed = Some((q̈_known, free))` makes it hybrid.
///
/// Every spatial quantity is held in world coordinates about the world origin (as Pinocchio
/// does): the articulated inertias and bias forces then pass to the parent without a frame
/// change, and only the rigid inertia of each segment is rotated (once per call).
fn articulated_body(
    tree: &Tree,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    prescribed: Option<(&[f64], &[bool])>,
    gravity: &Vector3<f64>,
) -> Result<(), DynamicsError> {
    data.check(tree)?;
    check_input(tree, "q", q)?;
    check_input(tree, "v", v)?;
    check_input(tree, "tau", tau)?;
    check_vector("gravity", gravity)?;
    let nq = q.len();
    let is_free = |c: usize| prescribed.is_none_or(|(_, free)| free[c]);

    // Pass 1, root to leaves: world poses and axes, velocities, velocity-product accelerations
    // cᵢ = vᵢ × Sᵢ q̇ᵢ, rigid inertias and bias forces pᵢ = vᵢ ×* Iᵢ vᵢ.
    data.velocity[0] = Motion::zero();
    data.segment_world[0] = Transform::identity();
    for (i, b) in tree.segments.iter().enumerate().skip(1) {
        let c = b.coordinate;
        let moving = c < nq;
        let local = b.joint_transform(if moving { q[c] } else { 0.0 });
        let w = data.segment_world[b.parent].compose(&local);
        let s = b.world_axis(&w);
        let mut vel = data.velocity[b.parent];
        if moving {
            let s_qd = s.scale(v[c]);
            data.bias_acceleration[i] = vel.cross_motion(&s_qd);
            vel = vel.add(&s_qd);
        } else {
            data.bias_acceleration[i] = Motion::zero();
        }
        // Rigid inertia about the world origin: A = I_c + m (|c|² 1 − c cᵀ), B = m [c]×, C = m 1.
        let r = &w.rotation;
        let m = b.mass;
        let com = mat_vec(r, &b.com) + w.translation;
        let ic = rotate_symmetric(r, &b.inertia_com);
        let mc = com * m;
        let inertia = SpatialInertia {
            angular: ic + Matrix3::from_diagonal_element(mc.dot(&com)) - mc * com.transpose(),
            coupling: skew(&mc),
            linear: Matrix3::from_diagonal_element(m),
        };
        // Momentum (h, l) about the origin: l = m (v + ω × c), h = I_c ω + c × l.
        let l = (vel.linear + vel.angular.cross(&com)) * m;
        let h = mat_vec(&ic, &vel.angular) + com.cross(&l);
        data.bias_force[i] = Force {
            moment: vel.angular.cross(&h) + vel.linear.cross(&l),
            force: vel.angular.cross(&l),
        };
        data.articulated[i] = inertia;
        data.velocity[i] = vel;
        data.segment_world[i] = w;
        data.axis_world[i] = s;
    }

    // Pass 2, leaves to root: articulated inertias and bias forces.
    for (i, b) in tree.segments.iter().enumerate().skip(1).rev() {
        let c = b.coordinate;
        let s = data.axis_world[i];
        let cb = data.bias_acceleration[i];
        let mut ia = data.articulated[i];
        let mut pa = data.bias_force[i];
        if c < nq && is_free(c) {
            let u = ia.mul_motion(&s);
            let d = s.dot(&u);
            let trace = match b.motion {
                JointMotion::Prismatic(_) => ia.linear.trace(),
                _ => ia.angular.trace(),
            };
            if !(d > 1e-12 * trace && d.is_finite()) {
                return Err(DynamicsError::SingularInertia {
                    joint: tree.bodies()[b.body].joint_name.clone(),
                    coordinate: c,
                    pivot: d,
                });
            }
            let inv_d = 1.0 / d;
            let u_s = tau[c] - s.dot(&pa);
            data.u_force[i] = u;
            data.inv_d[i] = inv_d;
            data.u_scalar[i] = u_s;
            if b.parent == 0 {
                continue;
            }
            ia.sub_rank_one(&u, inv_d);
            pa = pa.add(&ia.mul_motion(&cb)).add(&u.scale(u_s * inv_d));
        } else {
            if b.parent == 0 {
                continue;
            }
            // Fixed, locked or prescribed: the subtree's inertia passes rigidly; a prescribed
            // acceleration adds to the bias like the velocity product does.
            let mut acc = cb;
            if c < nq {
                if let Some((known, _)) = prescribed {
                    acc = acc.add(&s.scale(known[c]));
                }
            }
            pa = pa.add(&ia.mul_motion(&acc));
        }
        data.articulated[b.parent].add_assign(&ia);
        data.bias_force[b.parent] = data.bias_force[b.parent].add(&pa);
    }

    // Pass 3, root to leaves: accelerations.
    data.acceleration[0] = Motion {
        angular: Vector3::zeros(),
        linear: -gravity,
    };
    for (i, b) in tree.segments.iter().enumerate().skip(1) {
        let c = b.coordinate;
        let s = &data.axis_world[i];
        let mut acc = data.acceleration[b.parent].add(&data.bias_acceleration[i]);
        if c < nq {
            if is_free(c) {
                let qdd = (data.u_scalar[i] - acc.dot(&data.u_force[i])) * data.inv_d[i];
                data.qdd[c] = qdd;
                data.tau_required[c] = tau[c];
                acc = acc.add(&s.scale(qdd));
            } else if let Some((known, _)) = prescribed {
                let qdd = known[c];
                data.qdd[c] = qdd;
                acc = acc.add(&s.scale(qdd));
                // The force the joint transmits: fᵢ = Iᵃᵢ aᵢ + pᵃᵢ (RBDA Eq. 7.36).
                let f = data.articulated[i]
                    .mul_motion(&acc)
                    .add(&data.bias_force[i]);
                data.tau_required[c] = s.dot(&f);
            }
        }
        data.acceleration[i] = acc;
    }
    Ok(())
}
