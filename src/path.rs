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
    /// The points, in order. The segment table below is built from their bodies and
    /// conditions by [`Path::new`]: build a new path rather than change those.
    pub points: Vec<PathPoint>,
    /// Coordinates that can change this path's length (sorted).
    pub coordinates: Vec<usize>,
    /// For every pair (i, j) of points that can be consecutive (only conditional points
    /// between them), `segment_terms[i * n + j]` is the range of `terms` holding the joints
    /// between their bodies; other entries are empty. Precomputed so that evaluation does not
    /// walk the tree.
    segment_terms: Vec<(u32, u32)>,
    /// Joint terms of all segments, in the order the tree walk visits them.
    terms: Vec<JointTerm>,
}

/// One joint between the two ends of a segment: the end's point moves with `body`'s joint.
#[derive(Clone, Copy, Debug, PartialEq)]
struct JointTerm {
    /// The body below the joint (its world frame carries the joint axis and origin).
    body: usize,
    /// The joint's coordinate.
    coordinate: usize,
    /// Revolute (else prismatic).
    revolute: bool,
    /// Joint axis in the body frame (unit).
    axis: Vector3<f64>,
    /// +1 for the segment's end point, -1 for its start point.
    sign: f64,
    /// The term belongs to the end point (else to the start point).
    at_end: bool,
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

    /// Push the joint terms between `body` and the common ancestor `stop`, walking up.
    fn push_terms(&self, mut body: usize, stop: usize, at_end: bool, out: &mut Vec<JointTerm>) {
        while body != stop {
            if let Some((coordinate, revolute, axis)) = self.joint[body] {
                out.push(JointTerm {
                    body,
                    coordinate,
                    revolute,
                    axis,
                    sign: if at_end { 1.0 } else { -1.0 },
                    at_end,
                });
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
    /// A path over `points`; `coordinates` and the segment table are filled from the topology.
    pub fn new(points: Vec<PathPoint>, topo: &TreeTopology) -> Path {
        let n = points.len();
        let mut coords = Vec::new();
        let mut segment_terms = vec![(0u32, 0u32); n * n];
        let mut terms = Vec::new();
        for (i, a) in points.iter().enumerate() {
            // Any later point may follow `a` when the points between are conditional.
            for (j, b) in points.iter().enumerate().skip(i + 1) {
                let start = terms.len();
                let stop = topo.common_ancestor(a.body, b.body);
                // Same order as the gradient sums: the end point's joints, then the start's.
                topo.push_terms(b.body, stop, true, &mut terms);
                topo.push_terms(a.body, stop, false, &mut terms);
                segment_terms[i * n + j] = (start as u32, terms.len() as u32);
                if b.condition.is_none() {
                    break;
                }
            }
            if let Some(c) = &a.condition {
                coords.push(c.coordinate);
            }
        }
        // The coordinates the path depends on: every joint between neighbouring points, and
        // the coordinates of the conditions.
        coords.extend(terms.iter().map(|t| t.coordinate));
        coords.sort_unstable();
        coords.dedup();
        Path {
            points,
            coordinates: coords,
            segment_terms,
            terms,
        }
    }

    /// Length, speed and the moment arms `arms[j] = -dL/dq_j` for every coordinate
    /// (`arms.len()` = nq; entries of coordinates the path does not cross are set to 0):
    /// [`Path::length_and_arms`], then [`Path::speed`].
    pub fn evaluate(&self, data: &Data, q: &[f64], v: &[f64], arms: &mut [f64]) -> PathEval {
        let length = self.length_and_arms(data, q, arms);
        PathEval {
            length,
            speed: self.speed(arms, v),
        }
    }

    /// The length L^MT (m), with the moment arms `arms[j] = -dL/dq_j` written for every
    /// coordinate (`arms.len()` = nq; entries of coordinates the path does not cross are set to
    /// 0). `data` must hold the world poses of `q` (forward kinematics done); the joints between
    /// neighbouring points come from the segment table built by [`Path::new`].
    pub fn length_and_arms(&self, data: &Data, q: &[f64], arms: &mut [f64]) -> f64 {
        arms.iter_mut().for_each(|a| *a = 0.0);
        let n = self.points.len();
        let mut length = 0.0;
        // (point index, world position) of the last active point.
        let mut prev: Option<(usize, Vector3<f64>)> = None;
        for (i, p) in self.points.iter().enumerate() {
            if let Some(c) = &p.condition {
                if !c.active(q) {
                    continue;
                }
            }
            let w = data.world[p.body].point(&p.local);
            if let Some((ia, pw)) = prev {
                let d = w - pw;
                let l = d.norm();
                length += l;
                if l > 0.0 {
                    let u = d / l;
                    let (t0, t1) = self
                        .segment_terms
                        .get(ia * n + i)
                        .copied()
                        .unwrap_or((0, 0));
                    // dL/dq accumulated in `arms`, negated below.
                    for t in &self.terms[t0 as usize..t1 as usize] {
                        let f = &data.world[t.body];
                        let a = f.rotation * t.axis;
                        let dp = if t.revolute {
                            let x = if t.at_end { &w } else { &pw };
                            a.cross(&(x - f.translation))
                        } else {
                            a
                        };
                        arms[t.coordinate] += t.sign * u.dot(&dp);
                    }
                }
            }
            prev = Some((i, w));
        }
        for c in &self.coordinates {
            arms[*c] = -arms[*c];
        }
        length
    }

    /// The lengthening speed dL^MT/dt = sum_j (dL/dq_j) v_j = -sum_j r_j v_j (m/s) at the
    /// speeds `v`, from the moment arms `arms` of [`Path::length_and_arms`] (summed over the
    /// path's coordinates in order, from 0; negating r_j back is exact).
    pub fn speed(&self, arms: &[f64], v: &[f64]) -> f64 {
        let mut speed = 0.0;
        for c in &self.coordinates {
            speed += -arms[*c] * v[*c];
        }
        speed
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
