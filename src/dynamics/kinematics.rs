//! Forward kinematics, point kinematics for muscle paths, external point forces, energies.

use super::data::{check_input, check_vector, Data};
use super::error::DynamicsError;
use super::spatial::{Motion, Transform};
use super::tree::{JointMotion, Tree};
use nalgebra::{Translation3, Unit, UnitQuaternion, Vector3};

/// Forward kinematics: the world pose of every link frame at joint positions `q` (rad or m,
/// one per coordinate). Writes `data.world_pose` and `data.world`.
///
/// `world(i) = world(parent(i)) · placement(i) · joint(i, qᵢ)`; the root is the world frame.
pub fn forward_kinematics(tree: &Tree, data: &mut Data, q: &[f64]) -> Result<(), DynamicsError> {
    data.check(tree)?;
    check_input(tree, "q", q)?;
    // Compose unit quaternions (cheap, stay normalised) and read matrices off them.
    for (i, (b, c)) in tree
        .bodies()
        .iter()
        .zip(&tree.constants)
        .enumerate()
        .skip(1)
    {
        let local = match c.motion {
            JointMotion::Fixed => b.placement,
            JointMotion::Revolute(a) => {
                b.placement
                    * UnitQuaternion::from_axis_angle(&Unit::new_unchecked(a), q[c.coordinate])
            }
            JointMotion::Prismatic(a) => b.placement * Translation3::from(a * q[c.coordinate]),
        };
        let pose = data.world_pose[c.parent] * local;
        data.world_pose[i] = pose;
        data.world[i] = Transform {
            rotation: pose.rotation.to_rotation_matrix().into_inner(),
            translation: pose.translation.vector,
        };
    }
    Ok(())
}

fn check_body(tree: &Tree, body: usize) -> Result<(), DynamicsError> {
    if body < tree.bodies().len() {
        Ok(())
    } else {
        Err(DynamicsError::BodyOutOfRange {
            body,
            bodies: tree.bodies().len(),
        })
    }
}

/// World position (m) of a point fixed in `body` at `local` (m, link frame). Uses the poses of
/// the last `forward_kinematics`.
pub fn point_world(
    tree: &Tree,
    data: &Data,
    body: usize,
    local: &Vector3<f64>,
) -> Result<Vector3<f64>, DynamicsError> {
    check_body(tree, body)?;
    data.check(tree)?;
    Ok(data.world[body].point(local))
}

/// Columns `∂p/∂q_j` (m/rad or m/m) of the world position `p` of a point moving with `body`,
/// written into `out[j]` for every coordinate j; zero for coordinates that do not move `body`.
/// `world_point` is the point's current world position (m). Uses the poses of the last
/// `forward_kinematics`.
///
/// Revolute joint j with world axis `a_j` through the joint origin `o_j`: `a_j × (p − o_j)`;
/// prismatic: `a_j`.
pub fn point_jacobian_into(
    tree: &Tree,
    data: &Data,
    body: usize,
    world_point: &Vector3<f64>,
    out: &mut [Vector3<f64>],
) -> Result<(), DynamicsError> {
    check_body(tree, body)?;
    data.check(tree)?;
    if out.len() != tree.nq() {
        return Err(DynamicsError::Dimension {
            input: "out",
            expected: tree.nq(),
            found: out.len(),
        });
    }
    out.iter_mut().for_each(|c| *c = Vector3::zeros());
    let mut j = body;
    while j != 0 {
        let b = &tree.constants[j];
        let w = &data.world[j];
        match b.motion {
            JointMotion::Fixed => {}
            JointMotion::Revolute(a) => {
                out[b.coordinate] = (w.rotation * a).cross(&(world_point - w.translation));
            }
            JointMotion::Prismatic(a) => out[b.coordinate] = w.rotation * a,
        }
        j = b.parent;
    }
    Ok(())
}

/// World velocity (m/s) of the point at world position `world_point` moving with `body`, at
/// joint velocities `v` (rad/s or m/s): `Σ_j ∂p/∂q_j v_j`. Uses the poses of the last
/// `forward_kinematics`.
pub fn point_velocity(
    tree: &Tree,
    data: &Data,
    body: usize,
    world_point: &Vector3<f64>,
    v: &[f64],
) -> Result<Vector3<f64>, DynamicsError> {
    check_body(tree, body)?;
    data.check(tree)?;
    check_input(tree, "v", v)?;
    let mut vel = Vector3::zeros();
    let mut j = body;
    while j != 0 {
        let b = &tree.constants[j];
        let w = &data.world[j];
        match b.motion {
            JointMotion::Fixed => {}
            JointMotion::Revolute(a) => {
                vel += (w.rotation * a).cross(&(world_point - w.translation)) * v[b.coordinate];
            }
            JointMotion::Prismatic(a) => vel += w.rotation * a * v[b.coordinate],
        }
        j = b.parent;
    }
    Ok(vel)
}

/// Adds to `tau` (N·m or N per coordinate) the generalised forces `Jᵀ F` of a world force `force`
/// (N) applied at world position `world_point` (m) on `body`. Accumulates, so several point
/// forces (muscle path points) can be summed; zero `tau` first. Uses the poses of the last
/// `forward_kinematics`.
pub fn accumulate_point_force(
    tree: &Tree,
    data: &Data,
    body: usize,
    world_point: &Vector3<f64>,
    force: &Vector3<f64>,
    tau: &mut [f64],
) -> Result<(), DynamicsError> {
    check_body(tree, body)?;
    data.check(tree)?;
    check_vector("point", world_point)?;
    check_vector("force", force)?;
    if tau.len() != tree.nq() {
        return Err(DynamicsError::Dimension {
            input: "tau",
            expected: tree.nq(),
            found: tau.len(),
        });
    }
    let mut j = body;
    while j != 0 {
        let b = &tree.constants[j];
        let w = &data.world[j];
        match b.motion {
            JointMotion::Fixed => {}
            JointMotion::Revolute(a) => {
                // (a × r) · F = a · (r × F): the moment of F about the joint axis.
                tau[b.coordinate] +=
                    (w.rotation * a).dot(&(world_point - w.translation).cross(force));
            }
            JointMotion::Prismatic(a) => tau[b.coordinate] += (w.rotation * a).dot(force),
        }
        j = b.parent;
    }
    Ok(())
}

/// Kinetic energy (J) at joint positions `q` and velocities `v`: `½ Σ vᵢᵀ Iᵢ vᵢ` over bodies.
/// Overwrites the velocity scratch of `data`.
pub fn kinetic_energy(
    tree: &Tree,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<f64, DynamicsError> {
    data.check(tree)?;
    check_input(tree, "q", q)?;
    check_input(tree, "v", v)?;
    let mut energy = 0.0;
    for (i, b) in tree.segments.iter().enumerate().skip(1) {
        let (qi, vi) = if b.coordinate < q.len() {
            (q[b.coordinate], v[b.coordinate])
        } else {
            (0.0, 0.0)
        };
        let x = b.joint_transform(qi);
        data.segment_transform[i] = x;
        let vel: Motion = x
            .motion_to_child(&data.velocity[b.parent])
            .add(&b.subspace_times(vi));
        data.velocity[i] = vel;
        energy += 0.5 * vel.dot(&b.inertia.mul_motion(&vel));
    }
    Ok(energy)
}

/// Potential energy (J) of gravity `gravity` (m/s², world frame) at joint positions `q`:
/// `−Σ mᵢ g · cᵢ` with `cᵢ` the world centre of mass; zero at the world origin. Runs
/// `forward_kinematics`.
pub fn potential_energy(
    tree: &Tree,
    data: &mut Data,
    q: &[f64],
    gravity: &Vector3<f64>,
) -> Result<f64, DynamicsError> {
    check_vector("gravity", gravity)?;
    forward_kinematics(tree, data, q)?;
    Ok(tree
        .bodies()
        .iter()
        .zip(&data.world)
        .map(|(b, w)| -b.mass * gravity.dot(&w.point(&b.com)))
        .sum())
}

/// World position of the centre of mass of the whole tree (m), after `forward_kinematics`.
/// Returns the world origin for a massless tree.
pub fn center_of_mass(tree: &Tree, data: &Data) -> Result<Vector3<f64>, DynamicsError> {
    data.check(tree)?;
    let m = tree.total_mass();
    if m <= 0.0 {
        return Ok(Vector3::zeros());
    }
    let s: Vector3<f64> = tree
        .bodies()
        .iter()
        .zip(&data.world)
        .map(|(b, w)| w.point(&b.com) * b.mass)
        .sum();
    Ok(s / m)
}
