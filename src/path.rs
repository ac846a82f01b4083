//! Musculotendon paths: length, lengthening speed, moment arms and the forces a tendon applies
//! to the bodies it crosses.
//!
//! A path is an ordered list of points fixed in link frames; a conditional point is part of the
//! path only while a coordinate is inside a range (Delp's gastrocnemius has one at the knee); a
//! moving point's x, y and z in its link frame are functions of coordinates (OpenSim's
//! `MovingPathPoint`, [`crate::geometry::function`]). Path wraps (surfaces fixed on links) are
//! applied in their order by OpenSim's path-level algorithm ([`crate::geometry::path`]). The
//! musculotendon length is the sum of the straight pieces between consecutive active points
//! and tangent points, plus the on-surface arcs.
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
//!
//! **Wrapped and moving paths** (a path with a wrap or a moving point; straight paths keep the
//! segment table above and pay nothing for this): the geometry stage
//! ([`crate::geometry::path::wrap_path`], or the straight sum) gives the length and its
//! gradient with respect to every active point's world position (g_i = dL/dP_i) and every
//! surface's world pose (g_T, translation; g_R, small rotation about the surface origin c).
//! Then, by the chain rule,
//! dL/dq_j = sum_i g_i . dP_i/dq_j + sum_w (g_T,w . dc_w/dq_j + g_R,w . omega_w/dq_j), where for
//! a joint j above the body (axis a, origin o, world frame): dP/dq_j = a x (P - o) (revolute) or
//! a (prismatic), dc/dq_j likewise, omega_w/dq_j = a (revolute) or 0, and a moving point adds
//! R e_k f_k'(q_j) for each axis k whose function takes q_j (R its link's rotation). Only the
//! joints below the common ancestor of every body the path uses are summed (the ones above move
//! it rigidly). The tangent points need no derivative: the wrapped length is stationary in
//! them (envelope theorem, [`crate::geometry::wrap`]); `tests/it/wrapping.rs` holds the arms
//! to central differences of the length.

use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::dynamics::{Data, JointKind, Tree};
use crate::geometry::function::Function;
use crate::geometry::path::{wrap_path, PathWorkspace, PathWrap, WrappedPath};
use crate::geometry::wrap::Surface;

/// A point of a path.
#[derive(Clone, Debug, PartialEq)]
pub struct PathPoint {
    /// Body (link) index in the tree.
    pub body: usize,
    /// Position in the link frame, m.
    pub local: Vector3<f64>,
    /// Active only while `min <= q[coordinate] <= max`.
    pub condition: Option<Condition>,
    /// A moving point: `local` is unused (zero) and the position is these functions.
    pub moving: Option<MovingPoint>,
}

/// A point whose x, y, z in its link frame are functions of coordinates (OpenSim's
/// `MovingPathPoint`).
#[derive(Clone, Debug, PartialEq)]
pub struct MovingPoint {
    /// x, y, z.
    pub axes: [AxisFunction; 3],
}

/// One axis of a moving point: `scale * function(clamp(q[coordinate], range))`, m.
///
/// OpenSim 4.6's `MovingPathPoint::getLocation` (OpenSim/Simulation/Model/MovingPathPoint.cpp)
/// evaluates each axis's function at the coordinate clamped to the coordinate's range
/// (`SimTK::clamp(getRangeMin(), value, getRangeMax())`), so beyond the range the point stays
/// where it is at the range end; musclesim does the same with the joint's URDF limits (the
/// importer writes the coordinate's range there). The derivative is then 0 beyond the range, so
/// the moment arm stays -dL/dq of the length. OpenSim's own `getdPointdQ`, which its
/// `computeMomentArm` uses, takes the function's slope at the unclamped value instead: beyond
/// the range its moment arm departs from -dL/dq of its own length (measured on gait2392's
/// knee extensors in `tests/it/moving_range.rs`).
#[derive(Clone, Debug, PartialEq)]
pub struct AxisFunction {
    /// The coordinate the function takes; `None` for a constant.
    pub coordinate: Option<usize>,
    /// The coordinate's range (its URDF limits, rad or m) the value is clamped to; `None`
    /// when unlimited.
    pub range: Option<(f64, f64)>,
    /// Position along the axis (m, before `scale`) as a function of the coordinate.
    pub function: Function,
    /// The subject's length scale k (dimensionless).
    pub scale: f64,
}

impl MovingPoint {
    /// The position in the link frame (m) and each axis's derivative d(position_k)/dq (m per
    /// unit of its coordinate; 0 for a constant).
    pub fn position(&self, q: &[f64]) -> (Vector3<f64>, [f64; 3]) {
        let mut p = Vector3::zeros();
        let mut d = [0.0; 3];
        for (k, a) in self.axes.iter().enumerate() {
            let x = a.coordinate.map_or(0.0, |c| q[c]);
            let (x, inside) = match a.range {
                Some((lo, _)) if x < lo => (lo, false),
                Some((_, hi)) if x > hi => (hi, false),
                _ => (x, true),
            };
            let v = a.function.eval(x);
            p[k] = a.scale * v.value;
            if a.coordinate.is_some() && inside {
                d[k] = a.scale * v.d1;
            }
        }
        (p, d)
    }
}

/// A path wrap with its surface fixed on a link.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkWrap {
    /// The surface's name in the muscle file.
    pub name: String,
    /// Body (link) index in the tree.
    pub body: usize,
    /// The surface frame in the link frame: x_link = pose * x_surface (m).
    pub pose: Isometry3<f64>,
    /// Kind, dimensions (m) and active quadrant.
    pub surface: Surface,
    /// OpenSim's `range`: 1-based first and last active path point; `None` for the whole path.
    pub range: Option<(u32, u32)>,
}

/// Buffers of one path's wrapped evaluation, sized once by [`Path::scratch`] (so that the
/// position stage allocates nothing).
#[derive(Clone, Debug, Default)]
pub struct PathScratch {
    /// World positions of the active points, m.
    world: Vec<Vector3<f64>>,
    /// Index in `points` of each active point.
    active: Vec<usize>,
    /// Each wrap posed in the world frame.
    wraps: Vec<PathWrap>,
    ws: PathWorkspace,
    /// The wrapped path of the last evaluation, world frame.
    out: WrappedPath,
}

/// A link's world transform composed with a pose in the link frame, as an isometry.
fn world_pose(link: &crate::dynamics::spatial::Transform, pose: &Isometry3<f64>) -> Isometry3<f64> {
    let r = link.rotation * pose.rotation.to_rotation_matrix().into_inner();
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    let translation = link.point(&pose.translation.vector);
    Isometry3::from_parts(Translation3::from(translation), rotation)
}

/// A path as drawn by [`Path::drawn`], world frame (m).
#[derive(Clone, Debug)]
pub struct DrawnPath {
    /// Points and tangent points in order, the length and its gradient.
    pub path: WrappedPath,
    /// Each engaged wrap (index in [`Path::wraps`]) with its on-surface curve from T1 to T2.
    pub arcs: Vec<(usize, Vec<Vector3<f64>>)>,
}

/// One joint above a body (the body's world position moves with it).
#[derive(Clone, Copy, Debug, PartialEq)]
struct ChainTerm {
    /// The body below the joint.
    body: usize,
    coordinate: usize,
    revolute: bool,
    /// Axis in `body`'s frame (unit).
    axis: Vector3<f64>,
}

/// A conditional path point's rule: on the path while its coordinate lies in [min, max],
/// widened by [`CONDITION_TOLERANCE`] at both ends as OpenSim 4.6 does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Condition {
    pub coordinate: usize,
    /// rad or m, as written (the tolerance is not folded in).
    pub min: f64,
    pub max: f64,
}

/// How far beyond its range (rad or m, whatever the coordinate) a conditional point stays on
/// the path: OpenSim 4.6's `ConditionalPathPoint::isActive`
/// (OpenSim/Simulation/Model/ConditionalPathPoint.cpp) tests
/// `range_min - 1e-5 <= q <= range_max + 1e-5`, so that a point at a range end written to
/// six digits (the gait models' -0.785398 for -45 deg) is on the path at the exact end.
pub const CONDITION_TOLERANCE: f64 = 1e-5;

impl Condition {
    /// Whether the point is on the path at `q`: `min - 1e-5 <= q <= max + 1e-5`
    /// ([`CONDITION_TOLERANCE`], OpenSim 4.6's rule).
    pub fn active(&self, q: &[f64]) -> bool {
        let v = q[self.coordinate];
        v >= self.min - CONDITION_TOLERANCE && v <= self.max + CONDITION_TOLERANCE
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
    /// The path wraps, in the order they are applied (empty for a straight path).
    pub wraps: Vec<LinkWrap>,
    /// For a wrapped or moving path: the range of `chain_terms` of each point, then of each
    /// wrap (the joints between its body and the path's common ancestor). Empty otherwise.
    chains: Vec<(u32, u32)>,
    chain_terms: Vec<ChainTerm>,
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

    /// Push the chain terms from `body` up to `stop`.
    fn push_chain(&self, mut body: usize, stop: usize, out: &mut Vec<ChainTerm>) {
        while body != stop {
            if let Some((coordinate, revolute, axis)) = self.joint[body] {
                out.push(ChainTerm {
                    body,
                    coordinate,
                    revolute,
                    axis,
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
            wraps: Vec::new(),
            chains: Vec::new(),
            chain_terms: Vec::new(),
        }
    }

    /// A path over `points` wrapped by `wraps` (in order). A path with neither wraps nor
    /// moving points is [`Path::new`]'s straight path.
    pub fn with_wraps(points: Vec<PathPoint>, wraps: Vec<LinkWrap>, topo: &TreeTopology) -> Path {
        let mut path = Path::new(points, topo);
        if wraps.is_empty() && path.points.iter().all(|p| p.moving.is_none()) {
            return path;
        }
        path.wraps = wraps;
        let bodies: Vec<usize> = path
            .points
            .iter()
            .map(|p| p.body)
            .chain(path.wraps.iter().map(|w| w.body))
            .collect();
        let top = bodies
            .iter()
            .fold(bodies[0], |a, &b| topo.common_ancestor(a, b));
        for &b in &bodies {
            let start = path.chain_terms.len() as u32;
            topo.push_chain(b, top, &mut path.chain_terms);
            path.chains.push((start, path.chain_terms.len() as u32));
        }
        let mut coords: Vec<usize> = path.chain_terms.iter().map(|t| t.coordinate).collect();
        for p in &path.points {
            coords.extend(p.condition.map(|c| c.coordinate));
            if let Some(m) = &p.moving {
                coords.extend(m.axes.iter().filter_map(|a| a.coordinate));
            }
        }
        coords.sort_unstable();
        coords.dedup();
        path.coordinates = coords;
        path
    }

    /// Whether the path is straight (no wrap, no moving point): the segment-table evaluation.
    pub fn is_straight(&self) -> bool {
        self.chains.is_empty()
    }

    /// Buffers for [`Path::length_and_arms_in`], sized for this path.
    pub fn scratch(&self) -> PathScratch {
        if self.is_straight() {
            return PathScratch::default();
        }
        let n = self.points.len();
        let m = self.wraps.len();
        let mut s = PathScratch {
            world: Vec::with_capacity(n),
            active: Vec::with_capacity(n),
            wraps: Vec::with_capacity(m),
            ws: PathWorkspace::with_capacity(n, m),
            out: WrappedPath::default(),
        };
        s.out.reserve(n, m);
        s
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
        if self.is_straight() {
            return self.straight_length_and_arms(data, q, arms);
        }
        self.wrapped_length_and_arms(data, q, arms, &mut self.scratch())
    }

    /// [`Path::length_and_arms`] with the buffers `scratch` (from [`Path::scratch`]): no
    /// allocation. A wrap that cannot be evaluated (a non-finite pose) gives a NaN length.
    pub fn length_and_arms_in(
        &self,
        data: &Data,
        q: &[f64],
        arms: &mut [f64],
        scratch: &mut PathScratch,
    ) -> f64 {
        if self.is_straight() {
            return self.straight_length_and_arms(data, q, arms);
        }
        self.wrapped_length_and_arms(data, q, arms, scratch)
    }

    /// The straight path's length and arms, by the segment table.
    fn straight_length_and_arms(&self, data: &Data, q: &[f64], arms: &mut [f64]) -> f64 {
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

    /// The active points' world positions (into `s.world`, `s.active`) and the geometry
    /// stage: the wrapped path or the straight sum into `s.out` (length and gradients).
    fn geometry(&self, data: &Data, q: &[f64], s: &mut PathScratch) -> f64 {
        s.world.clear();
        s.active.clear();
        for (i, p) in self.points.iter().enumerate() {
            if p.condition.is_some_and(|c| !c.active(q)) {
                continue;
            }
            let local = match &p.moving {
                Some(m) => m.position(q).0,
                None => p.local,
            };
            s.world.push(data.world[p.body].point(&local));
            s.active.push(i);
        }
        let n = s.world.len();
        if n < 2 {
            s.out.set_straight(&s.world);
            return 0.0;
        }
        if self.wraps.is_empty() {
            s.out.set_straight(&s.world);
            return s.out.length;
        }
        s.wraps.clear();
        for w in &self.wraps {
            // OpenSim's range counts the active points; one beyond them wraps nothing.
            let range = w.range.map(|(a, b)| {
                let last = (b as usize).min(n);
                ((a as usize).min(last) as i64, last as i64)
            });
            s.wraps.push(PathWrap {
                surface: w.surface,
                pose: world_pose(&data.world[w.body], &w.pose),
                range,
            });
        }
        match wrap_path(&s.world, &s.wraps, &mut s.ws, &mut s.out) {
            Ok(()) => s.out.length,
            Err(_) => f64::NAN,
        }
    }

    /// A wrapped or moving path's length and arms, by the chain rule of the module docs.
    fn wrapped_length_and_arms(
        &self,
        data: &Data,
        q: &[f64],
        arms: &mut [f64],
        s: &mut PathScratch,
    ) -> f64 {
        arms.iter_mut().for_each(|a| *a = 0.0);
        let length = self.geometry(data, q, s);
        if !length.is_finite() || s.world.len() < 2 {
            return length;
        }
        for (k, &i) in s.active.iter().enumerate() {
            let g = s.out.d_points[k];
            let w = s.world[k];
            let (t0, t1) = self.chains[i];
            for t in &self.chain_terms[t0 as usize..t1 as usize] {
                let f = &data.world[t.body];
                let a = f.rotation * t.axis;
                let dp = if t.revolute {
                    a.cross(&(w - f.translation))
                } else {
                    a
                };
                arms[t.coordinate] += g.dot(&dp);
            }
            let p = &self.points[i];
            if let Some(m) = &p.moving {
                let (_, d) = m.position(q);
                let r = data.world[p.body].rotation;
                for (axis, a) in m.axes.iter().enumerate() {
                    if let Some(c) = a.coordinate {
                        arms[c] += g.dot(&(r * Vector3::ith(axis, d[axis])));
                    }
                }
            }
        }
        let np = self.points.len();
        for (wi, grad) in s.out.d_poses.iter().enumerate() {
            let c = s.wraps[wi].pose.translation.vector;
            let (t0, t1) = self.chains[np + wi];
            for t in &self.chain_terms[t0 as usize..t1 as usize] {
                let f = &data.world[t.body];
                let a = f.rotation * t.axis;
                arms[t.coordinate] += if t.revolute {
                    grad.translation.dot(&a.cross(&(c - f.translation))) + grad.rotation.dot(&a)
                } else {
                    grad.translation.dot(&a)
                };
            }
        }
        for c in &self.coordinates {
            arms[*c] = -arms[*c];
        }
        length
    }

    /// The path as drawn at `q` (world frame): every active point and tangent point in order,
    /// with the wrap each tangent point belongs to, the length, and each engaged wrap's
    /// on-surface curve sampled at `arc_samples + 1` points; `None` when the geometry cannot be
    /// evaluated. Allocates (for figures and listings, not the stage).
    pub fn drawn(&self, data: &Data, q: &[f64], arc_samples: usize) -> Option<DrawnPath> {
        let mut s = self.scratch();
        let length = if self.is_straight() {
            s.world.clear();
            for p in &self.points {
                if p.condition.is_none_or(|c| c.active(q)) {
                    s.world.push(data.world[p.body].point(&p.local));
                }
            }
            s.out.set_straight(&s.world);
            s.out.length
        } else {
            self.geometry(data, q, &mut s)
        };
        if !length.is_finite() {
            return None;
        }
        let mut arcs = Vec::new();
        for (w, pw) in s.wraps.iter().enumerate() {
            if let Some(r) = s.ws.result(w) {
                let n = arc_samples.max(1);
                let curve = (0..=n)
                    .map(|k| {
                        let t = k as f64 / n as f64;
                        (pw.pose * nalgebra::Point3::from(r.surface_point(t))).coords
                    })
                    .collect();
                arcs.push((w, curve));
            }
        }
        Some(DrawnPath { path: s.out, arcs })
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
