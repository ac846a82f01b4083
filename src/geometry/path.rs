//! OpenSim's path-level wrapping: every path wrap applied, in the order listed, to the path
//! segments inside its point range, one surface at a time, inserting its two tangent points
//! (`GeometryPath::applyWrapObjects`, `OpenSim/Simulation/Model/GeometryPath.cpp`, read to
//! learn the method; written anew here).
//!
//! For each wrap in turn: its previous tangent points are removed; each segment of the current
//! path (path points and other wraps' tangent points) between its range's first and last point
//! is offered to the surface, skipping a segment between two tangent points of one surface; the
//! first segment whose straight line crosses the surface (`Mandatory`) is taken, else the
//! `Wrapped` segment that lengthens the path least; its tangent points are inserted. With two
//! or more wraps the sweep repeats, up to 8 times, until the length changes by less than
//! 0.5 mm; after the first sweep, if the first wrap missed and the second had a point inside
//! its surface, the two swap places (OpenSim's rule). A point inside a surface leaves that
//! segment straight, as OpenSim does. Departure: OpenSim's cylinder and sphere reuse the
//! previous evaluation's tangent points in degenerate poses; this function keeps no state.
//!
//! **Gradient.** The length's gradient is the tension of a unit string: for each straight
//! piece, its unit vector pulls on both ends; a path point receives the pull of its pieces
//! (dL/dP = sum of unit vectors from its neighbours to P), and a surface the pull at its
//! tangent points as if they were fixed to it (dL/dc = sum of the pulls, dL/dtheta = sum of
//! (T - c) x pull, for a translation c and a small rotation theta about the surface origin, in
//! the common frame). For an ellipsoid, whose wrap (OpenSim's plane construction) is not
//! stationary in its tangent points, the wrap's own dL/dP and dL/dS replace the tangent lines'
//! pulls on the segment's ends and the surface takes the opposite of moving those ends in its
//! frame. This is exact (envelope theorem) when each wrapped segment runs between
//! path points, as in every path whose wraps do not share a segment; when a surface wraps a
//! segment that ends at another surface's tangent point it is exact only where OpenSim's
//! iteration has converged. Cost: O(wraps x segments in range x sweeps), no allocation once
//! the [`PathWorkspace`] and [`WrappedPath`] have grown to the path's size.

use super::wrap::{Engagement, Surface, WrapError, WrapResult};
use nalgebra::{Isometry3, Point3, Vector3};

/// One path wrap: a surface, its pose and the path points it may wrap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathWrap {
    /// The surface, in its own frame.
    pub surface: Surface,
    /// The surface frame in the common frame: x_common = pose * x_surface.
    pub pose: Isometry3<f64>,
    /// OpenSim's `range`: 1-based first and last path point; None (or an index below 1) for
    /// the path's ends.
    pub range: Option<(i64, i64)>,
}

/// dL with respect to a surface's pose, in the common frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PoseGradient {
    /// dL/d(translation of the surface origin), dimensionless.
    pub translation: Vector3<f64>,
    /// dL/d(small rotation about the surface origin, as a rotation vector), m/rad.
    pub rotation: Vector3<f64>,
}

/// The wrapped path, in the common frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WrappedPath {
    /// Path points with the tangent points inserted, in order, m.
    pub points: Vec<Vector3<f64>>,
    /// For each entry of `points`: the index of the wrap whose tangent point it is, or None.
    pub wrap_of: Vec<Option<usize>>,
    /// Total length: straight pieces plus the on-surface lengths, m.
    pub length: f64,
    /// dL/d(each input path point).
    pub d_points: Vec<Vector3<f64>>,
    /// dL/d(each wrap's pose), in the order of the wraps given.
    pub d_poses: Vec<PoseGradient>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Node {
    Point(usize),
    /// First (T1) or second (T2) tangent point of a wrap.
    Tangent {
        wrap: usize,
        second: bool,
    },
}

/// OpenSim's per-wrap outcome of the last segment it tried (for the order-swap rule).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Outcome {
    NoWrap,
    Inside,
    Wrapped,
}

/// Buffers reused between evaluations.
#[derive(Clone, Debug, Default)]
pub struct PathWorkspace {
    nodes: Vec<Node>,
    results: Vec<Option<WrapResult>>,
    order: Vec<usize>,
    outcome: Vec<Outcome>,
}

impl PathWorkspace {
    /// Buffers for a path of `points` points and `wraps` wraps: [`wrap_path`] on such a path
    /// allocates nothing.
    pub fn with_capacity(points: usize, wraps: usize) -> Self {
        PathWorkspace {
            nodes: Vec::with_capacity(points + 2 * wraps),
            results: Vec::with_capacity(wraps),
            order: Vec::with_capacity(wraps),
            outcome: Vec::with_capacity(wraps),
        }
    }
}

impl PathWorkspace {
    /// Wrap `w`'s result of the last [`wrap_path`] (surface frame), if it engaged.
    pub fn result(&self, w: usize) -> Option<&WrapResult> {
        self.results.get(w).and_then(|r| r.as_ref())
    }
}

impl WrappedPath {
    /// Room for a path of `points` points and `wraps` wraps (no allocation afterwards).
    pub fn reserve(&mut self, points: usize, wraps: usize) {
        self.points.reserve(points + 2 * wraps);
        self.wrap_of.reserve(points + 2 * wraps);
        self.d_points.reserve(points);
        self.d_poses.reserve(wraps);
    }

    /// The straight path through `points` (no wraps): its length and gradient, the same
    /// pulls as [`wrap_path`]'s with no tangent points.
    pub fn set_straight(&mut self, points: &[Vector3<f64>]) {
        self.points.clear();
        self.points.extend_from_slice(points);
        self.wrap_of.clear();
        self.wrap_of.resize(points.len(), None);
        self.d_poses.clear();
        self.d_points.clear();
        self.d_points.resize(points.len(), Vector3::zeros());
        self.length = 0.0;
        for k in 1..points.len() {
            let d = points[k] - points[k - 1];
            let len = d.norm();
            self.length += len;
            if len > 0.0 {
                let u = d / len;
                self.d_points[k] += u;
                self.d_points[k - 1] -= u;
            }
        }
    }
}

fn position(
    points: &[Vector3<f64>],
    wraps: &[PathWrap],
    results: &[Option<WrapResult>],
    n: Node,
) -> Vector3<f64> {
    match n {
        Node::Point(i) => points[i],
        Node::Tangent { wrap, second } => match &results[wrap] {
            Some(r) => (wraps[wrap].pose * Point3::from(if second { r.t2 } else { r.t1 })).coords,
            None => Vector3::repeat(f64::NAN),
        },
    }
}

fn path_length(points: &[Vector3<f64>], wraps: &[PathWrap], ws: &PathWorkspace) -> f64 {
    let mut length = 0.0;
    for pair in ws.nodes.windows(2) {
        length += match pair {
            [Node::Tangent {
                wrap: a,
                second: false,
            }, Node::Tangent {
                wrap: b,
                second: true,
            }] if a == b => ws.results[*a].map_or(0.0, |r| r.surface_length),
            _ => {
                let (p, q) = (
                    position(points, wraps, &ws.results, pair[0]),
                    position(points, wraps, &ws.results, pair[1]),
                );
                (p - q).norm()
            }
        };
    }
    length
}

/// Wraps the path `points` (common frame, m; at least two) over `wraps` as OpenSim does and
/// fills `out` with the wrapped points, the length and its gradient.
pub fn wrap_path(
    points: &[Vector3<f64>],
    wraps: &[PathWrap],
    ws: &mut PathWorkspace,
    out: &mut WrappedPath,
) -> Result<(), WrapError> {
    let n = points.len();
    if n < 2 {
        return Err(WrapError::Invalid("a path needs at least two points"));
    }
    let m = wraps.len();
    ws.nodes.clear();
    ws.nodes.extend((0..n).map(Node::Point));
    ws.results.clear();
    ws.results.resize(m, None);
    ws.order.clear();
    ws.order.extend(0..m);
    ws.outcome.clear();
    ws.outcome.resize(m, Outcome::NoWrap);
    let sweeps = if m < 2 { 1 } else { 8 };
    let mut last_length = f64::INFINITY;
    for sweep in 0..sweeps {
        for i in 0..m {
            apply_wrap(points, wraps, ws, i)?;
        }
        let length = path_length(points, wraps, ws);
        if (length - last_length).abs() < 5e-4 {
            break;
        }
        last_length = length;
        if sweep == 0
            && m > 1
            && ws.outcome[0] == Outcome::NoWrap
            && ws.outcome[1] == Outcome::Inside
        {
            ws.order.swap(0, 1);
            remove_wrap(ws, 0);
        }
    }
    fill_output(points, wraps, ws, out);
    Ok(())
}

/// Take wrap `w`'s tangent points out of the current path.
fn remove_wrap(ws: &mut PathWorkspace, w: usize) {
    ws.nodes
        .retain(|nd| !matches!(nd, Node::Tangent { wrap, .. } if *wrap == w));
    ws.results[w] = None;
}

/// The 0-based first and last path point of `wrap`'s range on a path of `n` points.
fn point_range(wrap: &PathWrap, n: usize) -> Result<(usize, usize), WrapError> {
    let (first, last) = match wrap.range {
        Some((a, b)) => (
            if a < 1 { 0 } else { (a - 1) as usize },
            if b < 1 { n - 1 } else { (b - 1) as usize },
        ),
        None => (0, n - 1),
    };
    if first >= n || last >= n || first > last {
        return Err(WrapError::Invalid(
            "a path wrap's range is outside the path",
        ));
    }
    Ok((first, last))
}

/// The `i`-th wrap of the current order: its old tangent points removed, every segment of its
/// range offered to it, the chosen segment's tangent points inserted.
fn apply_wrap(
    points: &[Vector3<f64>],
    wraps: &[PathWrap],
    ws: &mut PathWorkspace,
    i: usize,
) -> Result<(), WrapError> {
    let w = ws.order[i];
    ws.outcome[i] = Outcome::NoWrap;
    remove_wrap(ws, w);
    let (first, last) = point_range(&wraps[w], points.len())?;
    let start = ws.nodes.iter().position(|nd| *nd == Node::Point(first));
    let end = ws.nodes.iter().position(|nd| *nd == Node::Point(last));
    let (Some(start), Some(end)) = (start, end) else {
        return Ok(());
    };
    if let Some((j, r)) = best_segment(points, wraps, ws, i, start..end)? {
        ws.results[w] = Some(r);
        ws.nodes.insert(
            j + 1,
            Node::Tangent {
                wrap: w,
                second: false,
            },
        );
        ws.nodes.insert(
            j + 2,
            Node::Tangent {
                wrap: w,
                second: true,
            },
        );
    }
    Ok(())
}

/// Among the segments (node j to j + 1, j in `segments`) the `i`-th wrap of the order is
/// offered, the first it must wrap, else the wrapped one that lengthens the path least; sets
/// the wrap's outcome.
fn best_segment(
    points: &[Vector3<f64>],
    wraps: &[PathWrap],
    ws: &mut PathWorkspace,
    i: usize,
    segments: std::ops::Range<usize>,
) -> Result<Option<(usize, WrapResult)>, WrapError> {
    let w = ws.order[i];
    let inverse = wraps[w].pose.inverse();
    let mut best: Option<(usize, WrapResult)> = None;
    let mut least_change = f64::INFINITY;
    for j in segments {
        let (a, b) = (ws.nodes[j], ws.nodes[j + 1]);
        if let (Node::Tangent { wrap: x, .. }, Node::Tangent { wrap: y, .. }) = (a, b) {
            if x == y {
                continue;
            }
        }
        let pa = (inverse * Point3::from(position(points, wraps, &ws.results, a))).coords;
        let pb = (inverse * Point3::from(position(points, wraps, &ws.results, b))).coords;
        match wraps[w].surface.wrap(&pa, &pb) {
            Ok(Some(r)) if r.engagement == Engagement::Mandatory => {
                ws.outcome[i] = Outcome::Wrapped;
                return Ok(Some((j, r)));
            }
            Ok(Some(r)) => {
                ws.outcome[i] = Outcome::Wrapped;
                let change = r.length - (pa - pb).norm();
                if change < least_change {
                    least_change = change;
                    best = Some((j, r));
                }
            }
            Ok(None) => ws.outcome[i] = Outcome::NoWrap,
            Err(WrapError::Inside { .. }) => ws.outcome[i] = Outcome::Inside,
            Err(e) => return Err(e),
        }
    }
    Ok(best)
}

fn fill_output(
    points: &[Vector3<f64>],
    wraps: &[PathWrap],
    ws: &PathWorkspace,
    out: &mut WrappedPath,
) {
    out.points.clear();
    out.wrap_of.clear();
    for nd in &ws.nodes {
        out.points.push(position(points, wraps, &ws.results, *nd));
        out.wrap_of.push(match nd {
            Node::Point(_) => None,
            Node::Tangent { wrap, .. } => Some(*wrap),
        });
    }
    out.length = path_length(points, wraps, ws);
    out.d_points.clear();
    out.d_points.resize(points.len(), Vector3::zeros());
    out.d_poses.clear();
    out.d_poses.resize(wraps.len(), PoseGradient::default());
    for (k, pair) in ws.nodes.windows(2).enumerate() {
        if let [Node::Tangent {
            wrap: a,
            second: false,
        }, Node::Tangent {
            wrap: b,
            second: true,
        }] = pair
        {
            if a == b {
                continue;
            }
        }
        let (p, q) = (out.points[k], out.points[k + 1]);
        let d = q - p;
        let len = d.norm();
        if !(len > 0.0) {
            continue;
        }
        let u = d / len;
        // dL/dq = +u, dL/dp = -u.
        pull(out, wraps, pair[0], p, -u);
        pull(out, wraps, pair[1], q, u);
    }
    correct_planar_wraps(wraps, ws, out);
}

/// Adds `g` (a pull at `at`, common frame) to the node's point or, for a tangent point, to its
/// surface's pose gradient as if the point were fixed to the surface.
fn pull(out: &mut WrappedPath, wraps: &[PathWrap], nd: Node, at: Vector3<f64>, g: Vector3<f64>) {
    match nd {
        Node::Point(i) => out.d_points[i] += g,
        Node::Tangent { wrap, .. } => {
            let c = wraps[wrap].pose.translation.vector;
            out.d_poses[wrap].translation += g;
            out.d_poses[wrap].rotation += (at - c).cross(&g);
        }
    }
}

/// The pulls above are the gradient of a wrap whose length is stationary in its tangent points
/// (cylinder, sphere: the envelope theorem). An ellipsoid's wrap (OpenSim's plane construction,
/// `wrap::ellipsoid`) is not: its `grad_p`, `grad_s` differ from the tangent lines' directions.
/// For each, the difference pulls on the segment's ends A and B, and the surface takes the
/// opposite of moving A and B in its frame (dL/dc = -(g_A + g_B), dL/dtheta =
/// -((A - c) x g_A + (B - c) x g_B)).
fn correct_planar_wraps(wraps: &[PathWrap], ws: &PathWorkspace, out: &mut WrappedPath) {
    for (w, r) in ws.results.iter().enumerate() {
        let (Some(r), Surface::Ellipsoid(_)) = (r, &wraps[w].surface) else {
            continue;
        };
        let first = Node::Tangent {
            wrap: w,
            second: false,
        };
        let Some(k) = ws.nodes.iter().position(|nd| *nd == first) else {
            continue;
        };
        if k == 0 || k + 2 >= ws.nodes.len() {
            continue;
        }
        let (pa, pb) = (out.points[k - 1], out.points[k + 2]);
        let (t1, t2) = (out.points[k], out.points[k + 1]);
        let unit = |v: Vector3<f64>| v.try_normalize(0.0).unwrap_or_else(Vector3::zeros);
        let rot = wraps[w].pose.rotation;
        let ca = rot * r.grad_p - unit(pa - t1);
        let cb = rot * r.grad_s - unit(pb - t2);
        pull(out, wraps, ws.nodes[k - 1], pa, ca);
        pull(out, wraps, ws.nodes[k + 2], pb, cb);
        let c = wraps[w].pose.translation.vector;
        out.d_poses[w].translation -= ca + cb;
        out.d_poses[w].rotation -= (pa - c).cross(&ca) + (pb - c).cross(&cb);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::wrap::{cylinder::Cylinder, sphere::Sphere, Quadrant};
    use nalgebra::{Translation3, UnitQuaternion};

    fn cylinder_at(pose: Isometry3<f64>, range: Option<(i64, i64)>) -> PathWrap {
        PathWrap {
            surface: Surface::Cylinder(Cylinder::new(0.03, 0.2, Quadrant::All).unwrap()),
            pose,
            range,
        }
    }

    fn tilted() -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(0.01, -0.02, 0.005),
            UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5),
        )
    }

    fn eval(points: &[Vector3<f64>], wraps: &[PathWrap]) -> WrappedPath {
        let mut out = WrappedPath::default();
        wrap_path(points, wraps, &mut PathWorkspace::default(), &mut out).unwrap();
        out
    }

    /// The path's gradient (`d_points`, `d_poses`) against central differences of its length,
    /// step `h`, every point and every wrap's translation and rotation within `tol` (m).
    fn assert_gradients_match_central_differences(
        pts: &[Vector3<f64>],
        wraps: &[PathWrap],
        h: f64,
        tol: f64,
    ) {
        let out = eval(pts, wraps);
        let length = |pts: &[Vector3<f64>], wraps: &[PathWrap]| eval(pts, wraps).length;
        for i in 0..pts.len() {
            for k in 0..3 {
                let (mut a, mut b) = (pts.to_vec(), pts.to_vec());
                a[i][k] += h;
                b[i][k] -= h;
                let fd = (length(&a, wraps) - length(&b, wraps)) / (2.0 * h);
                assert!(
                    (fd - out.d_points[i][k]).abs() < tol,
                    "point {i}[{k}]: {fd} vs {}",
                    out.d_points[i][k]
                );
            }
        }
        for w in 0..wraps.len() {
            for k in 0..3 {
                let e = Vector3::ith(k, h);
                let moved = |sign: f64, rotate: bool| {
                    let mut ws = wraps.to_vec();
                    let pose = ws[w].pose;
                    ws[w].pose = if rotate {
                        let r = UnitQuaternion::from_scaled_axis(e * sign);
                        Isometry3::from_parts(pose.translation, r * pose.rotation)
                    } else {
                        Isometry3::from_parts(
                            Translation3::from(pose.translation.vector + e * sign),
                            pose.rotation,
                        )
                    };
                    length(pts, &ws)
                };
                let ft = (moved(1.0, false) - moved(-1.0, false)) / (2.0 * h);
                let fr = (moved(1.0, true) - moved(-1.0, true)) / (2.0 * h);
                let g = out.d_poses[w];
                assert!(
                    (ft - g.translation[k]).abs() < tol,
                    "wrap {w} translation[{k}]: {ft} vs {}",
                    g.translation[k]
                );
                assert!(
                    (fr - g.rotation[k]).abs() < tol,
                    "wrap {w} rotation[{k}]: {fr} vs {}",
                    g.rotation[k]
                );
            }
        }
    }

    #[test]
    fn one_wrap_inserts_its_tangent_points() {
        let pose = tilted();
        let (p, s) = (
            Vector3::new(0.004, 0.06, -0.01),
            Vector3::new(0.01, -0.05, 0.02),
        );
        let (gp, gs) = (
            (pose * Point3::from(p)).coords,
            (pose * Point3::from(s)).coords,
        );
        let wrap = cylinder_at(pose, None);
        let out = eval(&[gp, gs], &[wrap]);
        let single = wrap.surface.wrap(&p, &s).unwrap().unwrap();
        assert!((out.length - single.length).abs() < 1e-15);
        assert_eq!(out.points.len(), 4);
        assert_eq!(out.wrap_of, vec![None, Some(0), Some(0), None]);
        assert!((out.points[1] - (pose * Point3::from(single.t1)).coords).norm() < 1e-15);
        // The gradient is the wrap's, rotated into the common frame.
        assert!((out.d_points[0] - pose.rotation * single.grad_p).norm() < 1e-12);
        assert!((out.d_points[1] - pose.rotation * single.grad_s).norm() < 1e-12);
    }

    #[test]
    fn range_limits_the_segments_a_wrap_may_take() {
        // Both segments cross the cylinder; range (2, 3) leaves the first straight.
        let pts = [
            Vector3::new(0.0, 0.08, 0.0),
            Vector3::new(0.005, -0.06, 0.0),
            Vector3::new(-0.05, 0.05, 0.0),
        ];
        let all = eval(&pts, &[cylinder_at(Isometry3::identity(), None)]);
        assert_eq!(all.wrap_of, vec![None, Some(0), Some(0), None, None]);
        let ranged = eval(&pts, &[cylinder_at(Isometry3::identity(), Some((2, 3)))]);
        assert_eq!(ranged.wrap_of, vec![None, None, Some(0), Some(0), None]);
        let bad = wrap_path(
            &pts,
            &[cylinder_at(Isometry3::identity(), Some((2, 7)))],
            &mut PathWorkspace::default(),
            &mut WrappedPath::default(),
        );
        assert!(bad.is_err());
    }

    #[test]
    fn gradient_matches_central_differences() {
        // Three points, a cylinder on the first segment and a sphere on the second.
        let pts = [
            Vector3::new(0.004, 0.07, -0.01),
            Vector3::new(0.012, -0.06, 0.015),
            Vector3::new(0.1, -0.05, 0.02),
        ];
        let sphere_pose = Isometry3::translation(0.06, -0.045, 0.018);
        let wraps = [
            cylinder_at(tilted(), None),
            PathWrap {
                surface: Surface::Sphere(Sphere::new(0.012, Quadrant::All).unwrap()),
                pose: sphere_pose,
                range: None,
            },
        ];
        let out = eval(&pts, &wraps);
        assert_eq!(
            out.points.len(),
            7,
            "both surfaces engage: {:?}",
            out.wrap_of
        );
        assert_gradients_match_central_differences(&pts, &wraps, 1e-6, 1e-8);
    }

    #[test]
    fn inside_points_leave_the_segment_straight() {
        let pts = [Vector3::new(0.01, 0.0, 0.0), Vector3::new(-0.06, 0.0, 0.0)];
        let out = eval(&pts, &[cylinder_at(Isometry3::identity(), None)]);
        assert_eq!(out.points.len(), 2);
        assert!((out.length - 0.07).abs() < 1e-15);
    }

    #[test]
    fn ellipsoid_gradient_matches_central_differences() {
        // OpenSim's plane construction is not length-stationary in its tangent points: the
        // path takes the wrap's own gradient (and the surface the opposite pull).
        use crate::geometry::wrap::ellipsoid::{Ellipsoid, Method};
        let pts = [
            Vector3::new(0.006, 0.05, -0.012),
            Vector3::new(0.012, -0.045, 0.02),
            Vector3::new(0.05, -0.08, 0.03),
        ];
        let e = Ellipsoid::new(
            Vector3::new(0.035, 0.02, 0.02),
            Quadrant::parse("z").unwrap(),
            Method::Hybrid,
        )
        .unwrap();
        let wraps = [PathWrap {
            surface: Surface::Ellipsoid(e),
            pose: tilted(),
            range: None,
        }];
        let out = eval(&pts, &wraps);
        assert_eq!(out.points.len(), 5, "{:?}", out.wrap_of);
        assert_gradients_match_central_differences(&pts, &wraps, 1e-5, 1e-7);
    }
}
