//! An ellipsoid with radii a = (a_x, a_y, a_z) along the axes of its frame, centred on the
//! origin (OpenSim's `WrapEllipsoid`, `OpenSim/Simulation/Wrap/WrapEllipsoid.cpp`,
//! `WrapEllipsoid::wrapLine` and the functions it calls, read to learn the method; written
//! anew here).
//!
//! **OpenSim's construction** ([`Ellipsoid::wrap`]). A segment P-S engages only when
//! its straight line enters the ellipsoid strictly between P and S (both roots l of
//! |(S + l (P - S)) / a|^2 = 1 in (0, 1)), whatever the quadrant; it stays straight when P and
//! S are seen from the centre in one direction (1 - P^.S^ < 1e-4). A point c1 on the surface
//! chooses the side: `midpoint` takes the closest surface point to the chord's midpoint;
//! `axial` ("Frans' technique") takes the point sv where the chord crosses the principal plane
//! of the coordinate axis most parallel to it, and c1 the closest point to sv within that
//! plane; `hybrid` takes the "fan" (the mean of the unit vectors from 298 chord points to
//! their closest surface points, added to the chord's midpoint in units of the mean radius,
//! and projected onto the surface) when the chord's largest direction cosine mu is at most
//! 0.7073, Frans' point when it exceeds 0.9, and in between the closest point to the blend
//! of the two with weight (mu - 0.7073) / (0.9 - 0.7073) on Frans' (fading Frans' out when sv
//! lies within 30 % of the chord's length of its ends or off the chord). With a half
//! quadrant, a c1 on the inactive side is mirrored across the quadrant's plane and, by the fan's
//! weight, pulled back towards that plane and projected onto the surface. The path then lies
//! in the plane through P, S and c1: straight tangent lines from P and S to the plane's
//! section of the ellipsoid (the tangent points nearest c1), joined by the section's arc that
//! is shorter as seen from a0, the plane's point on the coordinate axis most normal to it; with
//! a half quadrant, when that arc leaves a tangent point back towards P or S (and the tangent
//! points are at least 2 mm apart, OpenSim's sampling), the other way round the section.
//!
//! **Gradient.** That curve is no geodesic, and its plane moves with P and S through c1 (the
//! fan's heuristic), so its length is not stationary in the tangent points and the envelope
//! theorem does not give its gradient: [`Ellipsoid::wrap`] returns dL/dP and dL/dS as central
//! differences of this length (steps of 3e-5 of the mean radius; consistent with central
//! differences of our own length at a 10x step to 1e-7, the tests below and
//! `geometry::path`'s), and `geometry::path` takes them in place of the tangent lines' pulls.
//! The construction is smooth except where the blend of its methods switches branch, a
//! coordinate of a chord point crosses 2e-13 of a principal plane, or the quadrant's far-side
//! test flips.
//!
//! **Why not the geodesic** ([`Ellipsoid::wrap_geodesic`], kept to measure it): from OpenSim's
//! plane solution, T1 slides along P's horizon (the polar plane's section) and the on-surface
//! length changes until the geodesic leaving T1 along P -> T1 ends at a point whose tangent line
//! passes through S (Newton's method; the geodesic x'' = -(x'ᵀ A x') / |A x|^2 A x,
//! A = diag(1 / a^2), by the classical Runge-Kutta method; do Carmo, *Differential Geometry of
//! Curves and Surfaces*, 1976, section 4-4). Its length is stationary, but on the synthetic
//! fixtures it misses OpenSim by up to 4.2e-3 m where a quadrant forces the side (OpenSim's
//! plane then is far from the geodesic), against the 1e-4 m.
//!
//! **Measured** (`tests/it/geometry.rs`, 1201 OpenSim 4.6 cases of
//! `tools/opensim_wrap_fixtures.py`; `tests/it/arm26.rs`, arm26's 14 x 13 grid): lengths within
//! 1.4e-5 m of OpenSim with the same engagement except one insertion on the sphere-shaped
//! ellipsoid with quadrant `-y` (both poses), where OpenSim's iterative tangent-point search
//! converges to P's other tangent point (23.5 mm); arm26's BIClong over BIClonghh 3.0e-6 m in
//! length and 9.7e-6 m in moment arm against -dL/dq of OpenSim's lengths. OpenSim's
//! `WrapEllipsoid` is not the geodesic either: on a prolate 35 x 20 x 20 mm shape the geodesic is
//! up to 1.0e-5 m shorter where no quadrant decides.
//!
//! **Departures.** OpenSim sums its arc as a polyline of 1 mm chords (at most 499), musclesim
//! integrates the section's arc exactly (Gauss-Legendre quadrature): up to 3.4e-6 m here.
//! OpenSim's closest-point Newton iteration stops at a residual of 1e-9 of its sextic;
//! musclesim's is solved to round-off. OpenSim's tangent points come from a damped
//! Gauss-Newton iteration started at c1; musclesim takes them in closed form (the section's
//! affine image is the unit circle), the pair wrapping one way round the side of c1 or else
//! each nearest the start. A point within 1e-4 of the surface (|P/a|^2 - 1 between -1e-4 and 0)
//! is refused as inside here; OpenSim wraps from the point itself. OpenSim reuses nothing from
//! its previous wrap here (its state is overwritten), so neither does musclesim.

use super::{check_points, Arc, Endpoint, Engagement, Quadrant, WrapError, WrapResult};
use nalgebra::{Matrix2, Vector2, Vector3};
use std::f64::consts::{PI, TAU};

/// OpenSim's `WrapEllipsoid` methods for choosing the wrap's side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Fan and Frans blended by the chord's direction (OpenSim's default).
    Hybrid,
    /// The closest surface point to the chord's midpoint.
    Midpoint,
    /// Frans' principal-plane point.
    Axial,
}

/// A wrapping ellipsoid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipsoid {
    /// Radii along x, y, z, m, each > 0.
    pub radii: Vector3<f64>,
    /// Active part.
    pub quadrant: Quadrant,
    /// How the side is chosen (a property of the path wrap in OpenSim; set per wrap).
    pub method: Method,
}

/// OpenSim's `p1e < -0.0001`: a point this far inside (in |x/a|^2 - 1) is inside.
const INSIDE: f64 = 1e-4;
const MU_BLEND_MIN: f64 = 0.7073;
const MU_BLEND_MAX: f64 = 0.9;
const FAN_SAMPLES: usize = 300;
const SV_BOUNDARY_BLEND: f64 = 0.3;
/// OpenSim's wrong-way test needs at least three sample points (1 mm chords).
const WRONG_WAY_MIN_CHORD: f64 = 0.002;

/// An ellipse in space: centre + cos(t) u + sin(t) v, with u ⟂ v.
#[derive(Clone, Copy, Debug)]
struct Section {
    centre: Vector3<f64>,
    u: Vector3<f64>,
    v: Vector3<f64>,
}

impl Section {
    fn at(&self, t: f64) -> Vector3<f64> {
        self.centre + self.u * t.cos() + self.v * t.sin()
    }
    fn tangent(&self, t: f64) -> Vector3<f64> {
        self.v * t.cos() - self.u * t.sin()
    }
    /// Affine coordinates of `x` (the unit circle's plane).
    fn local(&self, x: &Vector3<f64>) -> Vector2<f64> {
        let r = x - self.centre;
        Vector2::new(
            r.dot(&self.u) / self.u.norm_squared(),
            r.dot(&self.v) / self.v.norm_squared(),
        )
    }
    fn param(&self, x: &Vector3<f64>) -> f64 {
        let w = self.local(x);
        w.y.atan2(w.x)
    }
    /// Length of the arc from t0 through the signed `sweep` (Gauss-Legendre, 8 nodes on
    /// panels of at most pi/16: the integrand is analytic).
    fn arc_length(&self, t0: f64, sweep: f64) -> f64 {
        const X: [f64; 4] = [
            0.183_434_642_495_649_8,
            0.525_532_409_916_329,
            0.796_666_477_413_626_7,
            0.960_289_856_497_536_3,
        ];
        const W: [f64; 4] = [
            0.362_683_783_378_362,
            0.313_706_645_877_887_3,
            0.222_381_034_453_374_5,
            0.101_228_536_290_376_3,
        ];
        // A sweep is an angle of one turn at most; a non-finite one (never expected: the inputs
        // are checked finite) must not size the loop.
        if !(sweep.is_finite() && sweep.abs() <= 4.0 * PI) {
            return f64::NAN;
        }
        let panels = ((sweep.abs() / (PI / 16.0)).ceil() as usize).max(1);
        let h = sweep / panels as f64;
        let mut sum = 0.0;
        for k in 0..panels {
            let mid = t0 + h * (k as f64 + 0.5);
            for (x, w) in X.iter().zip(W) {
                for s in [-1.0, 1.0] {
                    sum += w * self.tangent(mid + s * x * h / 2.0).norm();
                }
            }
        }
        sum * h.abs() / 2.0
    }
}

/// The surface in an ellipsoid's frame: |x / a|^2 - 1 (negative inside).
fn level(a: &Vector3<f64>, x: &Vector3<f64>) -> f64 {
    x.component_div(a).norm_squared() - 1.0
}

/// A x with A = diag(1 / a^2): half the gradient of [`level`].
fn a_times(a: &Vector3<f64>, x: &Vector3<f64>) -> Vector3<f64> {
    x.component_div(&a.component_mul(a))
}

/// The closest point of the ellipsoid to `u` (inside or outside): x_i = a_i^2 u_i / (t + a_i^2)
/// with t the root of sum (a_i u_i / (t + a_i^2))^2 = 1 above -min a_i^2 (Eberly, "Distance
/// from a point to an ellipse, an ellipsoid, or a hyperellipsoid", 2013, sections 2-3; the
/// method OpenSim's `findClosestPoint` takes from Graphics Gems IV), by safeguarded Newton.
/// As OpenSim's: `plane` (or, when None, the principal plane that `u` lies on within 2e-13 in
/// OpenSim's scaled coordinates, the narrowest section if several) restricts the search to the
/// principal plane through `u` normal to that axis; a coordinate of `u` that is zero (within
/// the same 2e-13) takes the
/// off-plane solution x_i = +a_i sqrt(1 - sum_j (x_j / a_j)^2) when the root lies below
/// -a_i^2 (an inside point nearer that axis's pole, OpenSim's `closestPointToEllipse`).
fn closest_point(a: &Vector3<f64>, u: &Vector3<f64>, plane: Option<usize>) -> Vector3<f64> {
    let scale = 3.0 / a.sum();
    let plane = plane.or_else(|| {
        (0..3)
            .filter(|&i| (u[i] * scale).abs() <= 2e-13)
            .min_by(|&i, &j| (a.sum() - a[i]).total_cmp(&(a.sum() - a[j])))
    });
    let free = |i: usize| plane != Some(i);
    let used = |i: usize| free(i) && (u[i] * scale).abs() > 2e-13;
    let a2 = a.component_mul(a);
    // The zero coordinate with the smallest radius: its pole bounds the root from below.
    let pole = (0..3)
        .filter(|&i| free(i) && !used(i))
        .min_by(|&i, &j| a[i].total_cmp(&a[j]));
    let f = |t: f64| {
        let (mut f, mut df) = (-1.0, 0.0);
        for i in (0..3).filter(|&i| used(i)) {
            let q = a[i] * u[i] / (t + a2[i]);
            f += q * q;
            df -= 2.0 * q * q / (t + a2[i]);
        }
        (f, df)
    };
    let mut x = *u;
    if let Some(k) = pole {
        if !(0..3).any(used) || f(-a2[k]).0 <= 0.0 {
            let mut sum = 0.0;
            for i in (0..3).filter(|&i| used(i)) {
                x[i] = a2[i] * u[i] / (a2[i] - a2[k]);
                sum += (x[i] / a[i]).powi(2);
            }
            x[k] = a[k] * (1.0 - sum).max(0.0).sqrt();
            return x;
        }
    }
    let mut lo = -(0..3)
        .filter(|&i| used(i))
        .map(|i| a2[i])
        .fold(f64::INFINITY, f64::min);
    if let Some(k) = pole {
        lo = lo.max(-a2[k]);
    }
    let mut hi = a.max() * u.norm();
    let mut t = hi;
    for _ in 0..200 {
        let (ft, dft) = f(t);
        if ft > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let mut next = t - ft / dft;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - t).abs() <= 1e-16 * a2.max() || ft == 0.0 {
            t = next;
            break;
        }
        t = next;
    }
    for i in (0..3).filter(|&i| free(i)) {
        x[i] = a2[i] * u[i] / (t + a2[i]);
    }
    x
}

/// The ellipse where the plane n . x = d (n a unit vector) cuts the ellipsoid; `None` when it
/// misses. Right-handed about n (u x v along n).
fn section(a: &Vector3<f64>, n: &Vector3<f64>, d: f64) -> Option<Section> {
    let k = n.iamin();
    let e1 = n.cross(&Vector3::ith(k, 1.0)).normalize();
    let e2 = n.cross(&e1);
    let o = n * d;
    let (ae1, ae2, ao) = (a_times(a, &e1), a_times(a, &e2), a_times(a, &o));
    let m = Matrix2::new(e1.dot(&ae1), e1.dot(&ae2), e2.dot(&ae1), e2.dot(&ae2));
    let b = Vector2::new(e1.dot(&ao), e2.dot(&ao));
    let c = o.dot(&ao) - 1.0;
    let w0 = -m.try_inverse()? * b;
    let kk = w0.dot(&(m * w0)) - c;
    if !(kk > 0.0) {
        return None;
    }
    let eig = m.symmetric_eigen();
    let q = eig.eigenvectors;
    let axis = |j: usize| (e1 * q[(0, j)] + e2 * q[(1, j)]) * (kk / eig.eigenvalues[j]).sqrt();
    let (u, mut v) = (axis(0), axis(1));
    if u.cross(&v).dot(n) < 0.0 {
        v = -v;
    }
    Some(Section {
        centre: o + e1 * w0.x + e2 * w0.y,
        u,
        v,
    })
}

/// The section's tangent point from `p` (in its plane, outside it) nearest `near`.
fn tangent_point(sec: &Section, p: &Vector3<f64>, near: &Vector3<f64>) -> Option<f64> {
    let w = sec.local(p);
    let r = w.norm();
    if !(r >= 1.0) {
        return None;
    }
    let (phi, alpha) = (w.y.atan2(w.x), (1.0 / r).acos());
    let (ta, tb) = (phi + alpha, phi - alpha);
    Some(
        if (sec.at(ta) - near).norm() <= (sec.at(tb) - near).norm() {
            ta
        } else {
            tb
        },
    )
}

/// The tangent points from P and to S that wrap the section in one sense round the side of
/// `c1` (on the section): the sense whose arc holds c1, or `None` when neither or both do.
fn consistent_pair(
    sec: &Section,
    p: &Vector3<f64>,
    s: &Vector3<f64>,
    c1: &Vector3<f64>,
) -> Option<(f64, f64)> {
    let (wp, ws) = (sec.local(p), sec.local(s));
    if !(wp.norm() >= 1.0 && ws.norm() >= 1.0) {
        return None;
    }
    let (fp, ap) = (wp.y.atan2(wp.x), (1.0 / wp.norm()).acos());
    let (fs, as_) = (ws.y.atan2(ws.x), (1.0 / ws.norm()).acos());
    let tc = sec.param(c1);
    let holds = |sigma: f64| {
        let (t1, t2) = (fp + sigma * ap, fs - sigma * as_);
        let span = (sigma * (t2 - t1)).rem_euclid(TAU);
        ((sigma * (tc - t1)).rem_euclid(TAU) < span).then_some((t1, t2))
    };
    match (holds(1.0), holds(-1.0)) {
        (Some(x), None) | (None, Some(x)) => Some(x),
        _ => None,
    }
}

/// OpenSim's side point c1 for the chord r1 -> r2 (the line's entry and exit points) by
/// `method`, before the quadrant; with the weight of its pull towards a quadrant's plane (the
/// fan's weight, or 1 - (mu - 0.7073) / (0.9 - 0.7073) where no fan was used, at most 1).
fn side_point(
    a: &Vector3<f64>,
    r1: &Vector3<f64>,
    r2: &Vector3<f64>,
    dir: &Vector3<f64>,
    method: Method,
) -> (Vector3<f64>, f64) {
    let chord = r2 - r1;
    let mid = r1 + chord * 0.5;
    let best = dir.abs().imax();
    let mut mu = dir[best].abs();
    let no_fan = |mu: f64| (1.0 - (mu - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN)).min(1.0);
    if method == Method::Midpoint {
        return (closest_point(a, &mid, None), no_fan(mu));
    }
    let t = -r1[best] / chord[best];
    let mut sv = r1 + chord * t;
    sv[best] = 0.0;
    let frans = closest_point(a, &sv, Some(best));
    if method == Method::Axial {
        return (frans, no_fan(mu));
    }
    if mu > MU_BLEND_MIN {
        let s = if !(0.0..=1.0).contains(&t) {
            0.0
        } else if t < SV_BOUNDARY_BLEND {
            t / SV_BOUNDARY_BLEND
        } else if t > 1.0 - SV_BOUNDARY_BLEND {
            (1.0 - t) / SV_BOUNDARY_BLEND
        } else {
            1.0
        };
        if s < 1.0 {
            mu = MU_BLEND_MIN + s * (mu - MU_BLEND_MIN);
        }
    }
    if mu >= MU_BLEND_MAX {
        return (frans, no_fan(mu));
    }
    // The fan: the mean direction from chord points to their closest surface points, added
    // to the midpoint in units of the mean radius (OpenSim works in coordinates scaled by
    // 3 / (a_x + a_y + a_z)).
    let mut sum = Vector3::zeros();
    for i in 1..FAN_SAMPLES - 1 {
        let x = r1 + chord * (i as f64 / FAN_SAMPLES as f64);
        let v = closest_point(a, &x, None) - x;
        let n = v.norm();
        if n > 0.0 {
            sum += v / n;
        }
    }
    let n = sum.norm();
    let fan_dir = if n > 0.0 { sum / n } else { sum };
    let fan_point = mid + fan_dir * (a.sum() / 3.0);
    if mu <= MU_BLEND_MIN {
        return (closest_point(a, &fan_point, None), 1.0);
    }
    let tt = (mu - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN);
    let fan = closest_point(a, &fan_point, None);
    let blend = frans * tt + fan * (1.0 - tt);
    (closest_point(a, &blend, None), 1.0 - tt)
}

/// The geodesic from `x` along the unit tangent `v` for the length `s`, in `steps` classical
/// Runge-Kutta steps, each projected back onto the surface: the end point and unit tangent.
pub(crate) fn geodesic(
    a: &Vector3<f64>,
    x: &Vector3<f64>,
    v: &Vector3<f64>,
    s: f64,
    steps: usize,
) -> (Vector3<f64>, Vector3<f64>) {
    let accel = |x: &Vector3<f64>, v: &Vector3<f64>| {
        let ax = a_times(a, x);
        -ax * (v.dot(&a_times(a, v)) / ax.norm_squared())
    };
    let (mut x, mut v) = (*x, *v);
    let h = s / steps.max(1) as f64;
    for _ in 0..steps.max(1) {
        let (k1x, k1v) = (v, accel(&x, &v));
        let (x2, v2) = (x + k1x * (h / 2.0), v + k1v * (h / 2.0));
        let (k2x, k2v) = (v2, accel(&x2, &v2));
        let (x3, v3) = (x + k2x * (h / 2.0), v + k2v * (h / 2.0));
        let (k3x, k3v) = (v3, accel(&x3, &v3));
        let (x4, v4) = (x + k3x * h, v + k3v * h);
        let (k4x, k4v) = (v4, accel(&x4, &v4));
        x += (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * (h / 6.0);
        v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        x /= (level(a, &x) + 1.0).sqrt();
        let n = a_times(a, &x).normalize();
        v = (v - n * v.dot(&n)).normalize();
    }
    (x, v)
}

/// Runge-Kutta steps for a geodesic of length `s` (at most a_min / 48 each).
pub(crate) fn geodesic_steps(a: &Vector3<f64>, s: f64) -> usize {
    ((s.abs() * 48.0 / a.min()).ceil() as usize).clamp(8, 4000)
}

/// Where the straight segment enters and leaves the ellipsoid (OpenSim's r1, r2).
type Chord = (Vector3<f64>, Vector3<f64>);

/// OpenSim's plane solution: tangent points, on-surface arc and its drawing.
struct Planar {
    t1: Vector3<f64>,
    t2: Vector3<f64>,
    arc: f64,
    section: Section,
    start: f64,
    sweep: f64,
}

impl Ellipsoid {
    /// Checks that the radii are positive and finite.
    pub fn new(radii: Vector3<f64>, quadrant: Quadrant, method: Method) -> Result<Self, WrapError> {
        if !radii.iter().all(|r| *r > 0.0 && r.is_finite()) {
            return Err(WrapError::Invalid("ellipsoid radii must be positive"));
        }
        Ok(Ellipsoid {
            radii,
            quadrant,
            method,
        })
    }

    /// OpenSim's engagement tests; `Ok(None)`: straight. Else the chord's entry and exit.
    fn engage(&self, p: &Vector3<f64>, s: &Vector3<f64>) -> Result<Option<Chord>, WrapError> {
        check_points(p, s)?;
        let a = &self.radii;
        for (which, x) in [(Endpoint::First, p), (Endpoint::Second, s)] {
            if level(a, x) < 0.0 {
                let depth = (closest_point(a, x, None) - x).norm();
                return Err(WrapError::Inside { which, depth });
            }
        }
        let (pn, sn) = (p.norm(), s.norm());
        if !(pn > 0.0 && sn > 0.0) || (p.dot(s) / (pn * sn) - 1.0).abs() < INSIDE {
            return Ok(None);
        }
        let d = p - s;
        let (f1, f2) = (d.component_div(a), s.component_div(a));
        let (qa, qb, qc) = (
            f1.norm_squared(),
            2.0 * f1.dot(&f2),
            f2.norm_squared() - 1.0,
        );
        let disc = qb * qb - 4.0 * qa * qc;
        if !(disc >= 0.0 && qa > 0.0) {
            return Ok(None);
        }
        let l1 = (-qb + disc.sqrt()) / (2.0 * qa);
        let l2 = (-qb - disc.sqrt()) / (2.0 * qa);
        if !(l1 > 0.0 && l1 < 1.0 && l2 > 0.0 && l2 < 1.0) {
            return Ok(None);
        }
        Ok(Some((s + d * l1, s + d * l2)))
    }

    /// OpenSim's c1 after the quadrant's mirror and pull (the plane's third point), and the
    /// point the tangent points are sought from (c1 mirrored but not pulled), with whether it
    /// was mirrored.
    fn c1(
        &self,
        r1: &Vector3<f64>,
        r2: &Vector3<f64>,
        dir: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>, bool) {
        let a = &self.radii;
        let (mut c1, weight) = side_point(a, r1, r2, dir, self.method);
        if let Quadrant::Half { axis, positive } = self.quadrant {
            if !Quadrant::is_active(axis, positive, &c1) {
                // Mirrored, then pulled by the weight towards the plane (the bisection of the
                // two, at 0) and put back on the surface.
                c1[axis] = -c1[axis];
                let start = c1;
                if weight > 0.0 {
                    c1[axis] *= 1.0 - weight;
                    c1 = closest_point(a, &c1, None);
                }
                return (c1, start, true);
            }
        }
        (c1, c1, false)
    }

    /// OpenSim's plane construction (see the module docs), or `None` when it degenerates.
    fn planar(
        &self,
        p: &Vector3<f64>,
        s: &Vector3<f64>,
        r1: &Vector3<f64>,
        r2: &Vector3<f64>,
    ) -> Option<Planar> {
        let a = &self.radii;
        let dir = (p - s).normalize();
        let (c1, start, mirrored) = self.c1(r1, r2, &dir);
        let n = (p - s).cross(&(p - c1));
        let n = n.try_normalize(0.0)?;
        let sec = section(a, &n, n.dot(&c1))?;
        let start1 = if self.method == Method::Axial && !mirrored {
            let best = dir.abs().imax();
            let t = -r1[best] / (r2 - r1)[best];
            if t > 0.0 && t < 1.0 {
                start
            } else {
                *r1
            }
        } else {
            start
        };
        let start2 = if start1 == start { start } else { *r2 };
        let (th1, th2) = match consistent_pair(&sec, p, s, &c1) {
            Some(pair) => pair,
            None => (
                tangent_point(&sec, p, &start1)?,
                tangent_point(&sec, s, &start2)?,
            ),
        };
        let (t1, t2) = (sec.at(th1), sec.at(th2));
        // The short way as seen from a0 (the plane's point on the axis most normal to it),
        // or from the section's centre when a0 lies outside the ellipsoid.
        let k = n.abs().imax();
        let mut a0 = Vector3::zeros();
        a0[k] = n.dot(&c1) / n[k];
        if level(a, &a0) >= 0.0 {
            a0 = sec.centre;
        }
        let orient = (t1 - a0).cross(&(t2 - a0)).dot(&n);
        let plus = (th2 - th1).rem_euclid(TAU);
        let mut sense = if orient >= 0.0 { 1.0 } else { -1.0 };
        let sweep_of = |sense: f64| if sense > 0.0 { plus } else { plus - TAU };
        if matches!(self.quadrant, Quadrant::Half { .. }) && (t1 - t2).norm() >= WRONG_WAY_MIN_CHORD
        {
            let (d1, d2) = (sec.tangent(th1) * sense, sec.tangent(th2) * sense);
            if (p - t1).dot(&d1) > 0.0 || (s - t2).dot(&d2) < 0.0 {
                sense = -sense;
            }
        }
        let sweep = sweep_of(sense);
        Some(Planar {
            t1,
            t2,
            arc: sec.arc_length(th1, sweep),
            section: sec,
            start: th1,
            sweep,
        })
    }

    /// OpenSim's plane curve without the gradient (`grad_p`, `grad_s` are the tangent lines'
    /// directions). `Ok(None)`: straight.
    fn wrap_plane(
        &self,
        p: &Vector3<f64>,
        s: &Vector3<f64>,
    ) -> Result<Option<WrapResult>, WrapError> {
        let Some((r1, r2)) = self.engage(p, s)? else {
            return Ok(None);
        };
        let Some(w) = self.planar(p, s, &r1, &r2) else {
            return Ok(None);
        };
        let (l1, l2) = ((p - w.t1).norm(), (s - w.t2).norm());
        Ok(Some(WrapResult {
            t1: w.t1,
            t2: w.t2,
            surface_length: w.arc,
            length: l1 + w.arc + l2,
            grad_p: unit_or_zero(p - w.t1),
            grad_s: unit_or_zero(s - w.t2),
            engagement: Engagement::Mandatory,
            arc: Arc::Ellipse {
                centre: w.section.centre,
                u: w.section.u,
                v: w.section.v,
                start: w.start,
                sweep: w.sweep,
            },
        }))
    }

    /// The wrap of P-S by OpenSim's plane construction (module docs), with dL/dP and dL/dS
    /// by central differences of this length (steps of 3e-5 of the mean radius; the plane
    /// moves with P and S, so the tangent lines' directions are not the gradient).
    /// `Ok(None)`: straight.
    pub fn wrap(
        &self,
        p: &Vector3<f64>,
        s: &Vector3<f64>,
    ) -> Result<Option<WrapResult>, WrapError> {
        let Some(mut w) = self.wrap_plane(p, s)? else {
            return Ok(None);
        };
        let h = 1e-5 * self.radii.sum();
        let length = |p: &Vector3<f64>, s: &Vector3<f64>| match self.wrap_plane(p, s) {
            Ok(Some(w)) => w.length,
            _ => (p - s).norm(),
        };
        for k in 0..3 {
            let e = Vector3::ith(k, h);
            w.grad_p[k] = (length(&(p + e), s) - length(&(p - e), s)) / (2.0 * h);
            w.grad_s[k] = (length(p, &(s + e)) - length(p, &(s - e))) / (2.0 * h);
        }
        Ok(Some(w))
    }

    /// The geodesic from OpenSim's plane solution (module docs), kept to measure how far
    /// OpenSim's curve is from it. `Ok(None)`: straight.
    pub fn wrap_geodesic(
        &self,
        p: &Vector3<f64>,
        s: &Vector3<f64>,
    ) -> Result<Option<WrapResult>, WrapError> {
        let Some((r1, r2)) = self.engage(p, s)? else {
            return Ok(None);
        };
        let Some(w) = self.planar(p, s, &r1, &r2) else {
            return Ok(None);
        };
        let a = &self.radii;
        let ap = a_times(a, p);
        let Some(horizon) = section(a, &ap.normalize(), 1.0 / ap.norm()) else {
            return Ok(None);
        };
        let steps = geodesic_steps(a, w.arc);
        let end = |th: f64, len: f64| {
            let t1 = horizon.at(th);
            let v0 = (t1 - p).normalize();
            let (x, v) = geodesic(a, &t1, &v0, len, steps);
            (t1, v0, x, v)
        };
        let residual = |th: f64, len: f64| {
            let (_, _, x, v) = end(th, len);
            let n = a_times(a, &x).normalize();
            let w = s - x;
            Vector2::new(w.dot(&n), w.dot(&n.cross(&v)))
        };
        let (mut th, mut len) = (horizon.param(&w.t1), w.arc);
        let mut f = residual(th, len);
        let scale = a.max();
        for _ in 0..30 {
            if f.norm() < 1e-13 * scale {
                break;
            }
            let (dth, dl) = (1e-7, 1e-7 * scale);
            let j = Matrix2::from_columns(&[
                (residual(th + dth, len) - f) / dth,
                (residual(th, len + dl) - f) / dl,
            ]);
            let Some(step) = j.try_inverse().map(|ji| -(ji * f)) else {
                break;
            };
            // Backtrack while the residual grows.
            let mut k = 1.0;
            loop {
                let trial = residual(th + k * step.x, len + k * step.y);
                if trial.norm() < f.norm() || k < 1e-4 {
                    th += k * step.x;
                    len += k * step.y;
                    f = trial;
                    break;
                }
                k *= 0.5;
            }
        }
        let (t1, v0, t2, _) = end(th, len);
        if !(len >= 0.0) || (s - t2).dot(&(t2 - t1)).is_nan() {
            return Ok(None);
        }
        let (l1, l2) = ((p - t1).norm(), (s - t2).norm());
        Ok(Some(WrapResult {
            t1,
            t2,
            surface_length: len,
            length: l1 + len + l2,
            grad_p: unit_or_zero(p - t1),
            grad_s: unit_or_zero(s - t2),
            engagement: Engagement::Mandatory,
            arc: Arc::Geodesic {
                radii: *a,
                start: t1,
                direction: v0,
                length: len,
            },
        }))
    }
}

fn unit_or_zero(v: Vector3<f64>) -> Vector3<f64> {
    v.try_normalize(0.0).unwrap_or_else(Vector3::zeros)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_point_is_on_the_surface_along_the_normal() {
        let a = Vector3::new(0.035, 0.02, 0.015);
        for u in [
            Vector3::new(0.05, 0.03, -0.02),
            Vector3::new(0.01, 0.004, 0.002),
            Vector3::new(0.0, 0.03, 0.01),
        ] {
            let x = closest_point(&a, &u, None);
            assert!(level(&a, &x).abs() < 1e-14, "{x}");
            let n = a_times(&a, &x).normalize();
            let d = u - x;
            assert!((d - n * d.dot(&n)).norm() < 1e-14, "{u}: {d}");
        }
    }

    #[test]
    fn section_of_a_principal_plane_has_the_radii() {
        let a = Vector3::new(0.035, 0.02, 0.015);
        let s = section(&a, &Vector3::z(), 0.0).unwrap();
        let mut r = [s.u.norm(), s.v.norm()];
        r.sort_by(f64::total_cmp);
        assert!((r[0] - 0.02).abs() < 1e-15 && (r[1] - 0.035).abs() < 1e-15);
        // The whole perimeter of a circle section.
        let c = section(
            &Vector3::repeat(0.02),
            &Vector3::new(1.0, 1.0, 0.0).normalize(),
            0.01,
        )
        .unwrap();
        let radius = (0.02f64 * 0.02 - 0.01 * 0.01).sqrt();
        assert!((c.arc_length(0.3, TAU) - TAU * radius).abs() < 1e-15);
    }

    #[test]
    fn a_sphere_shaped_ellipsoid_is_the_sphere_wrap() {
        use crate::geometry::wrap::sphere::Sphere;
        let r = 0.025;
        let b = Sphere::new(r, Quadrant::All).unwrap();
        for method in [Method::Hybrid, Method::Midpoint, Method::Axial] {
            let e = Ellipsoid::new(Vector3::repeat(r), Quadrant::All, method).unwrap();
            for (p, s) in [
                (
                    Vector3::new(0.004, 0.06, -0.015),
                    Vector3::new(0.01, -0.05, 0.02),
                ),
                (
                    Vector3::new(0.03, 0.04, 0.01),
                    Vector3::new(-0.02, -0.045, 0.0),
                ),
            ] {
                let (we, ws) = (
                    e.wrap(&p, &s).unwrap().unwrap(),
                    b.wrap(&p, &s).unwrap().unwrap(),
                );
                // The plane through P, S and c1 holds the centre (c1 is radial from a chord
                // point): a great circle, to the closest-point round-off.
                assert!(
                    (we.length - ws.length).abs() < 1e-12,
                    "{method:?}: {} vs {}",
                    we.length,
                    ws.length
                );
                assert!((we.t1 - ws.t1).norm() < 1e-9 && (we.t2 - ws.t2).norm() < 1e-9);
                assert!((we.surface_point(0.5).norm() - r).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn symmetric_wrap_over_a_principal_section() {
        // P and S symmetric about the x axis in the z = 0 plane, the chord along y (Frans'
        // technique, axis y): the path stays in the xy section, tangent lines symmetric.
        let e = Ellipsoid::new(
            Vector3::new(0.035, 0.02, 0.015),
            Quadrant::All,
            Method::Hybrid,
        )
        .unwrap();
        let (p, s) = (
            Vector3::new(0.03, 0.05, 0.0),
            Vector3::new(0.03, -0.05, 0.0),
        );
        let w = e.wrap(&p, &s).unwrap().unwrap();
        assert!(w.t1.z.abs() < 1e-15 && w.t2.z.abs() < 1e-15);
        assert!((w.t1.x - w.t2.x).abs() < 1e-12 && (w.t1.y + w.t2.y).abs() < 1e-12);
        assert!((w.grad_p.y + w.grad_s.y).abs() < 1e-8 && (w.grad_p.x - w.grad_s.x).abs() < 1e-8);
        let l = (p - w.t1).norm() + w.surface_length + (s - w.t2).norm();
        assert!((l - w.length).abs() < 1e-15);
    }

    #[test]
    fn gradient_is_the_lengths_central_differences() {
        // Checked with a step 10x the one the wrap uses (an independent stencil).
        let e = Ellipsoid::new(
            Vector3::new(0.035, 0.02, 0.02),
            Quadrant::parse("z").unwrap(),
            Method::Hybrid,
        )
        .unwrap();
        let (p, s) = (
            Vector3::new(0.006, 0.05, -0.012),
            Vector3::new(0.012, -0.045, 0.02),
        );
        let w = e.wrap(&p, &s).unwrap().unwrap();
        let len = |p: &Vector3<f64>, s: &Vector3<f64>| e.wrap(p, s).unwrap().unwrap().length;
        let h = 1e-5;
        for k in 0..3 {
            let d = Vector3::ith(k, h);
            let gp = (len(&(p + d), &s) - len(&(p - d), &s)) / (2.0 * h);
            let gs = (len(&p, &(s + d)) - len(&p, &(s - d))) / (2.0 * h);
            assert!(
                (gp - w.grad_p[k]).abs() < 1e-7,
                "P[{k}]: {gp} vs {}",
                w.grad_p[k]
            );
            assert!(
                (gs - w.grad_s[k]).abs() < 1e-7,
                "S[{k}]: {gs} vs {}",
                w.grad_s[k]
            );
        }
        // Not the tangent lines' directions: the plane moves with P and S.
        eprintln!(
            "|grad_p - tangent direction| = {:.2e}",
            (w.grad_p - (p - w.t1).normalize()).norm()
        );
    }

    #[test]
    fn misses_collinear_and_inside_points() {
        let e = Ellipsoid::new(
            Vector3::new(0.035, 0.02, 0.02),
            Quadrant::All,
            Method::Hybrid,
        )
        .unwrap();
        // Beside the ellipsoid.
        let miss = e.wrap(
            &Vector3::new(0.05, 0.05, 0.0),
            &Vector3::new(0.05, -0.05, 0.0),
        );
        assert_eq!(miss, Ok(None));
        // P and S on one ray from the centre.
        let ray = e.wrap(&Vector3::new(0.0, 0.05, 0.0), &Vector3::new(0.0, 0.09, 0.0));
        assert_eq!(ray, Ok(None));
        let inside = e.wrap(&Vector3::new(0.0, 0.05, 0.0), &Vector3::new(0.01, 0.0, 0.0));
        assert!(matches!(
            inside,
            Err(WrapError::Inside {
                which: Endpoint::Second,
                ..
            })
        ));
        assert!(
            Ellipsoid::new(Vector3::new(0.0, 0.02, 0.02), Quadrant::All, Method::Hybrid).is_err()
        );
    }
}
