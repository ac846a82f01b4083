//! A sphere of radius R centred on the origin of its frame (OpenSim's `WrapSphere`,
//! `OpenSim/Simulation/Wrap/WrapSphere.cpp`).
//!
//! **Geodesic.** P, S and the centre span a plane (normal n = P x S); in it the path leaves P
//! along its tangent to the great circle, at the angle alpha_P = acos(R / |P|) from P's
//! direction, follows the circle and leaves it alpha_S before S's direction. The short way
//! sweeps Delta = gamma - alpha_P - alpha_S (gamma: the angle between P and S seen from the
//! centre), the long way round the other side 2 pi - gamma - alpha_P - alpha_S; the length is
//! sqrt(|P|^2 - R^2) + R Delta + sqrt(|S|^2 - R^2). When P, S and the centre are collinear
//! (|P x S| below 1e-5 |P| |S|, where OpenSim reuses the previous wrap's points) any plane
//! through them gives the same length; the plane through the coordinate axis least aligned
//! with P is taken.
//!
//! **Engagement** (OpenSim's `WrapSphere::wrapLine`): the straight segment must cross the
//! sphere between P and S, whatever the quadrant. With quadrant `all` the path takes the short
//! way. With a half quadrant, if both P and S are on the active side the path takes the short
//! way (mandatory); otherwise it takes the way whose tangent lines, (T1 - P) + (T2 - S), point
//! into the active half (mandatory if P or S is active, "wrapped" if neither is).
//!
//! **Departures.** OpenSim's far-side wrap sets the arc angle to -(2 pi - angle), a negative
//! length, and with a quadrant it picks T1 and T2 each by its own test, which can join tangent
//! points of the two different ways round (measured in [`super`]'s docs); musclesim's long way
//! is a geodesic with the positive arc length R (2 pi - gamma - alpha_P - alpha_S).

use super::{check_outside, check_points, Arc, Engagement, Quadrant, WrapError, WrapResult};
use nalgebra::Vector3;
use std::f64::consts::TAU;

/// A wrapping sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// m, > 0.
    pub radius: f64,
    /// Active part.
    pub quadrant: Quadrant,
}

impl Sphere {
    /// Checks that the radius is positive and finite.
    pub fn new(radius: f64, quadrant: Quadrant) -> Result<Self, WrapError> {
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(WrapError::Invalid("sphere radius must be positive"));
        }
        Ok(Sphere { radius, quadrant })
    }

    /// Wrap the segment P-S (sphere frame, m). `Ok(None)`: it stays straight.
    pub fn wrap(
        &self,
        p: &Vector3<f64>,
        s: &Vector3<f64>,
    ) -> Result<Option<WrapResult>, WrapError> {
        check_points(p, s)?;
        let r = self.radius;
        let (np, ns) = (p.norm(), s.norm());
        check_outside(np, ns, r)?;
        let d = s - p;
        let dd = d.norm_squared();
        if !(dd > 0.0) {
            return Ok(None);
        }
        let t = -p.dot(&d) / dd;
        if !((p + d * t).norm_squared() < r * r && t > 0.0 && t < 1.0) {
            return Ok(None);
        }
        // The plane of the path: e1 along P, e2 towards S, n = e1 x e2.
        let e1 = p / np;
        let mut n = p.cross(s);
        if n.norm() < 1e-5 * np * ns {
            let k = e1.iamin();
            n = e1.cross(&Vector3::ith(k, 1.0));
        }
        let n = n.normalize();
        let e2 = n.cross(&e1);
        let gamma = s.dot(&e2).atan2(s.dot(&e1));
        let (ap, as_) = ((r / np).acos(), (r / ns).acos());
        let on_circle = |a: f64| (e1 * a.cos() + e2 * a.sin()) * r;
        let short = (on_circle(ap), on_circle(gamma - as_), gamma - ap - as_, n);
        let long = (
            on_circle(-ap),
            on_circle(gamma + as_),
            TAU - gamma - ap - as_,
            -n,
        );
        let ((t1, t2, sweep, axis), engagement) = match self.quadrant {
            Quadrant::All => (short, Engagement::Mandatory),
            Quadrant::Half { axis, positive } => {
                let active = |v: &Vector3<f64>| Quadrant::is_active(axis, positive, v);
                let engagement = if active(p) || active(s) {
                    Engagement::Mandatory
                } else {
                    Engagement::Wrapped
                };
                let sign = if positive { 1.0 } else { -1.0 };
                let into_active = |c: &(Vector3<f64>, Vector3<f64>, f64, Vector3<f64>)| {
                    ((c.0 - p) + (c.1 - s))[axis] * sign >= 0.0
                };
                if (active(p) && active(s)) || into_active(&short) {
                    (short, engagement)
                } else {
                    (long, engagement)
                }
            }
        };
        let sweep = sweep.max(0.0);
        let (l1, l2) = (
            (np * np - r * r).max(0.0).sqrt(),
            (ns * ns - r * r).max(0.0).sqrt(),
        );
        let arc = r * sweep;
        // Directions of travel at P and S (along the tangent lines, or the circle's tangent
        // when a point is on the sphere).
        let tangent = |at: &Vector3<f64>| axis.cross(at) / r;
        let u1 = if l1 > 0.0 {
            (t1 - p) / l1
        } else {
            tangent(&t1)
        };
        let u2 = if l2 > 0.0 {
            (s - t2) / l2
        } else {
            tangent(&t2)
        };
        Ok(Some(WrapResult {
            t1,
            t2,
            surface_length: arc,
            length: l1 + arc + l2,
            grad_p: -u1,
            grad_s: u2,
            engagement,
            arc: Arc::GreatCircle {
                start: t1,
                axis,
                angle: sweep,
            },
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn great_circle_in_closed_form() {
        // P and S on opposite sides at distance D: tangent sqrt(D^2 - R^2) each, sweep
        // pi - 2 acos(R/D).
        let (r, dd) = (0.03, 0.05);
        let b = Sphere::new(r, Quadrant::All).unwrap();
        let beta: f64 = 0.02;
        let (p, s) = (
            Vector3::new(0.0, dd * beta.cos(), dd * beta.sin()),
            Vector3::new(0.0, -dd * beta.cos(), dd * beta.sin()),
        );
        let w = b.wrap(&p, &s).unwrap().unwrap();
        let gamma = std::f64::consts::PI - 2.0 * beta;
        let sweep = gamma - 2.0 * (r / dd).acos();
        assert!((w.surface_length - r * sweep).abs() < 1e-15);
        assert!((w.length - (2.0 * (dd * dd - r * r).sqrt() + r * sweep)).abs() < 1e-15);
        assert!((w.t1.norm() - r).abs() < 1e-15 && (p - w.t1).dot(&w.t1).abs() < 1e-15);
        assert!((w.surface_point(1.0) - w.t2).norm() < 1e-15);
        assert!((w.surface_point(0.5).norm() - r).abs() < 1e-15);
    }

    #[test]
    fn collinear_through_the_centre_still_wraps() {
        let b = Sphere::new(0.03, Quadrant::All).unwrap();
        let w = b
            .wrap(
                &Vector3::new(0.05, 0.0, 0.0),
                &Vector3::new(-0.05, 0.0, 0.0),
            )
            .unwrap()
            .unwrap();
        let want = 2.0 * 0.04 + 0.03 * (std::f64::consts::PI - 2.0 * (0.6f64).acos());
        assert!((w.length - want).abs() < 1e-15);
    }

    #[test]
    fn quadrant_sends_the_path_over_the_active_half() {
        let (p, s) = (
            Vector3::new(-0.01, 0.05, 0.0),
            Vector3::new(-0.01, -0.05, 0.0),
        );
        let free = Sphere::new(0.03, Quadrant::All)
            .unwrap()
            .wrap(&p, &s)
            .unwrap()
            .unwrap();
        assert!(free.surface_point(0.5).x < 0.0);
        let forced = Sphere::new(0.03, Quadrant::parse("x").unwrap())
            .unwrap()
            .wrap(&p, &s)
            .unwrap()
            .unwrap();
        assert!(
            forced.surface_point(0.5).x > 0.0,
            "{:?}",
            forced.surface_point(0.5)
        );
        assert_eq!(forced.engagement, Engagement::Wrapped);
        // A miss is a miss whatever the quadrant.
        let miss = Sphere::new(0.03, Quadrant::parse("x").unwrap()).unwrap();
        assert_eq!(
            miss.wrap(
                &Vector3::new(-0.04, 0.05, 0.0),
                &Vector3::new(-0.04, -0.05, 0.0)
            ),
            Ok(None)
        );
    }
}
