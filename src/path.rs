//! Musculotendon paths: length, lengthening speed, moment arms and the forces a tendon applies
//! to the bodies it crosses.
//!
//! A path is an ordered list of points fixed in link frames; a conditional point is part of the
//! path only while a coordinate is inside a range (Delp's gastrocnemius has one at the knee).
//! The musculotendon length is the sum of the straight segments between consecutive active
//! points (no wrapping surfaces).
//!
//! | symbol      | Rust                 | unit            |
//! |-------------|----------------------|-----------------|
//! | L^MT        | `PathEval::length`   | m               |
//! | dL^MT/dt    | `PathEval::speed`    | m/s             |
//! | r_j         | `arms[j]`            | m (or 1 for prismatic) |
//!
//! Convention (README): the moment arm about coordinate q_j is r_j = -dL/dq_j, computed
//! analytically: for a segment from p_a (body A) to p_b (body B) with unit vector
//! u = (p_b - p_a)/|p_b - p_a|, dL/dq_j = u . (dp_b/dq_j - dp_a/dq_j), and only the joints on the
//! tree path between A and B contribute (a joint that moves both points moves them rigidly
//! together, which leaves the segment's length unchanged). The generalised force of a tendon
//! force F is r F, the same as applying F u at p_a and -F u at p_b on their bodies (tested).

use nalgebra::Vector3;

use crate::dynamics::{Data, JointKind, Tree};

/// A point of a path.
#[derive(Clone, Debug, PartialEq)]
pub struct PathPoint {
    /// Body (link) index in the tree.
    pub body: usize,
    /// Position in the link frame, m.
    pub local: Vector3<f64>,
    /// Active only while `min <= q[coordinate] <= max`.
    pub condition: Option<Condition>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Condition {
    pub coordinate: usize,
    /// rad or m
    pub min: f64,
    pub max: f64,
}

impl Condition {
    pub fn active(&self, q: &[f64]) -> bool {
        let v = q[self.coordinate];
        v >= self.min && v <= self.max
    }
}

/// The path of one musculotendon unit, with what it needs precomputed.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    pub points: Vec<PathPoint>,
    /// Coordinates that can change this path's length (sorted).
    pub coordinates: Vec<usize>,
}

/// Length and speed of a path at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathEval {
    /// L^MT, m.
    pub length: f64,
    /// dL^MT/dt, m/s (positive = lengthening).
    pub speed: f64,
}

/// Per-tree constants the path computations need: each body's depth, parent and coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeTopology {
    parent: Vec<usize>,
    depth: Vec<usize>,
    /// (coordinate, revolute?) of the joint above each body.
    joint: Vec<Option<(usize, bool, Vector3<f64>)>>,
}

impl TreeTopology {
    pub fn new(tree: &Tree) -> Self {
        let bodies = tree.bodies();
        let mut parent = vec![0; bodies.len()];
        let mut depth = vec![0; bodies.len()];
        let mut joint = vec![None; bodies.len()];
        for (i, b) in bodies.iter().enumerate() {
            if let Some(p) = b.parent {
                parent[i] = p;
                depth[i] = depth[p] + 1;
            }
            joint[i] = match (&b.joint, b.coordinate) {
                (JointKind::Revolute { axis }, Some(c)) => Some((c, true, axis.into_inner())),
                (JointKind::Prismatic { axis }, Some(c)) => Some((c, false, axis.into_inner())),
                _ => None,
            };
        }
        TreeTopology {
            parent,
            depth,
            joint,
        }
    }

    /// Coordinates on the tree path between bodies `a` and `b`.
    pub fn coordinates_between(&self, mut a: usize, mut b: usize, out: &mut Vec<usize>) {
        while a != b {
            if self.depth[a] >= self.depth[b] {
                if let Some((c, _, _)) = self.joint[a] {
                    out.push(c);
                }
                a = self.parent[a];
            } else {
                if let Some((c, _, _)) = self.joint[b] {
                    out.push(c);
                }
                b = self.parent[b];
            }
        }
    }

    /// Add u . dp/dq_j to `grad[j]` for every joint j between `body` and the common ancestor
    /// `stop`, for the world point `p` on `body`, times `sign`.
    #[allow(clippy::too_many_arguments)]
    fn add_gradient(
        &self,
        data: &Data,
        mut body: usize,
        stop: usize,
        p: &Vector3<f64>,
        u: &Vector3<f64>,
        sign: f64,
        grad: &mut [f64],
    ) {
        while body != stop {
            if let Some((c, revolute, axis)) = self.joint[body] {
                let w = &data.world[body];
                let a = w.rotation * axis;
                let dp = if revolute {
                    a.cross(&(p - w.translation))
                } else {
                    a
                };
                grad[c] += sign * u.dot(&dp);
            }
            body = self.parent[body];
        }
    }

    fn common_ancestor(&self, mut a: usize, mut b: usize) -> usize {
        while a != b {
            if self.depth[a] >= self.depth[b] {
                a = self.parent[a];
            } else {
                b = self.parent[b];
            }
        }
        a
    }
}

impl Path {
    /// A path over `points`; `coordinates` is filled from the topology.
    pub fn new(points: Vec<PathPoint>, topo: &TreeTopology) -> Path {
        let mut coords = Vec::new();
        for (i, a) in points.iter().enumerate() {
            // Any later point may follow `a` when the points between are conditional.
            for b in &points[i + 1..] {
                topo.coordinates_between(a.body, b.body, &mut coords);
                if b.condition.is_none() {
                    break;
                }
            }
            if let Some(c) = &a.condition {
                coords.push(c.coordinate);
            }
        }
        coords.sort_unstable();
        coords.dedup();
        Path {
            points,
            coordinates: coords,
        }
    }

    /// Length, speed and the moment arms `arms[j] = -dL/dq_j` for every coordinate
    /// (`arms.len()` = nq; entries of coordinates the path does not cross are set to 0).
    /// `data` must hold the world poses of `q` (forward kinematics done).
    pub fn evaluate(
        &self,
        topo: &TreeTopology,
        data: &Data,
        q: &[f64],
        v: &[f64],
        arms: &mut [f64],
    ) -> PathEval {
        arms.iter_mut().for_each(|a| *a = 0.0);
        let mut length = 0.0;
        let mut prev: Option<(usize, Vector3<f64>)> = None;
        for p in &self.points {
            if let Some(c) = &p.condition {
                if !c.active(q) {
                    continue;
                }
            }
            let w = data.world[p.body].point(&p.local);
            if let Some((pb, pw)) = prev {
                let d = w - pw;
                let l = d.norm();
                length += l;
                if l > 0.0 {
                    let u = d / l;
                    let stop = topo.common_ancestor(pb, p.body);
                    // dL/dq accumulated in `arms`, negated below.
                    topo.add_gradient(data, p.body, stop, &w, &u, 1.0, arms);
                    topo.add_gradient(data, pb, stop, &pw, &u, -1.0, arms);
                }
            }
            prev = Some((p.body, w));
        }
        let mut speed = 0.0;
        for c in &self.coordinates {
            speed += arms[*c] * v[*c];
            arms[*c] = -arms[*c];
        }
        PathEval { length, speed }
    }

    /// The forces a tendon tension `force` (N) applies to the bodies, as (body, world point,
    /// world force) triples: at each segment end the force pulls towards the other end.
    pub fn body_forces(
        &self,
        data: &Data,
        q: &[f64],
        force: f64,
    ) -> Vec<(usize, Vector3<f64>, Vector3<f64>)> {
        let mut out = Vec::new();
        let mut prev: Option<(usize, Vector3<f64>)> = None;
        for p in &self.points {
            if let Some(c) = &p.condition {
                if !c.active(q) {
                    continue;
                }
            }
            let w = data.world[p.body].point(&p.local);
            if let Some((pb, pw)) = prev {
                let d = w - pw;
                let l = d.norm();
                if l > 0.0 {
                    let u = d / l;
                    out.push((pb, pw, u * force));
                    out.push((p.body, w, -u * force));
                }
            }
            prev = Some((p.body, w));
        }
        out
    }
}
