//! A cylinder of radius R about the z axis of its frame, centred on the origin, `length` long
//! (OpenSim's `WrapCylinder`, `OpenSim/Simulation/Wrap/WrapCylinder.cpp`).
//!
//! **Geodesic.** Project P and S on the xy plane (p, s, at distances r_p, r_s > R from the
//! axis). Wrapping in the sense sigma (+1 counter-clockwise seen from +z), the path leaves p
//! along its tangent to the circle at the angle theta_1 = phi_p + sigma alpha_p
//! (alpha_p = acos(R / r_p)), follows the circle through the sweep
//! Delta = sigma (theta_2 - theta_1) mod 2 pi and leaves it at theta_2 = phi_s - sigma alpha_s
//! towards s. Unrolled, the cylinder's surface and the two tangent planes are one plane in
//! which the geodesic is a straight line from (0, P_z) to (L_p, S_z), with the planar length
//! L_p = sqrt(r_p^2 - R^2) + R Delta + sqrt(r_s^2 - R^2): the length is
//! L = sqrt(L_p^2 + (S_z - P_z)^2), and the tangent points' heights divide S_z - P_z in the
//! ratio of the planar lengths (a helix between them).
//!
//! **Engagement** (OpenSim's rules, learnt from `WrapCylinder::wrapLine`):
//! - quadrant `all`: only when the straight segment passes within R of the axis at a point
//!   strictly between P and S (the axis counts as infinite here); the sense is the one in which
//!   P sweeps round the axis towards S (the sign of p x s);
//! - a half quadrant (`axis`, sign): if P or S is on the active side, the segment must cross
//!   the cylinder (mandatory) or, failing that, P and S must lie on opposite sides of the
//!   quadrant plane with the segment's closest approach to the axis on the inactive side (a
//!   "potential" wrap); if neither P nor S is on the active side, the path always wraps, round
//!   the active side. The sense is OpenSim's choice among its four preliminary tangent points
//!   by which of them lie on the active side ([`Cylinder::wrap`] comments the table).
//!
//! **Length bound.** OpenSim discards the wrap only when *both* tangent points lie beyond the
//! cylinder's ends (|z| > length / 2): a wrap with one tangent point on the cylinder and the
//! other past an end is kept as if the cylinder were infinite. musclesim does the same, with its
//! geodesic tangent points.
//!
//! **Departure.** OpenSim's tangent heights come from a plane construction through an "apex"
//! point, iterated towards tangency (to 1 degree) only when a path has several wraps or is
//! drawn; its length equals this geodesic when P_z = S_z and exceeds it otherwise
//! (measured against OpenSim in `tests/it/geometry.rs`).

use super::{check_outside, check_points, Arc, Engagement, Quadrant, WrapError, WrapResult};
use nalgebra::{Vector2, Vector3};
use std::f64::consts::TAU;

/// A wrapping cylinder about z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// m, > 0.
    pub radius: f64,
    /// m, > 0: the wrap is dropped when both tangent points lie beyond |z| = length / 2.
    pub length: f64,
    /// Active part.
    pub quadrant: Quadrant,
}

fn angle_of(v: &Vector3<f64>) -> f64 {
    v.y.atan2(v.x)
}

impl Cylinder {
    /// Checks that radius and length are positive and finite.
    pub fn new(radius: f64, length: f64, quadrant: Quadrant) -> Result<Self, WrapError> {
        if !(radius > 0.0 && radius.is_finite() && length > 0.0 && length.is_finite()) {
            return Err(WrapError::Invalid(
                "cylinder radius and length must be positive",
            ));
        }
        Ok(Cylinder {
            radius,
            length,
            quadrant,
        })
    }

    /// Wrap the segment P-S (cylinder frame, m). `Ok(None)`: it stays straight.
    pub fn wrap(
        &self,
        p: &Vector3<f64>,
        s: &Vector3<f64>,
    ) -> Result<Option<WrapResult>, WrapError> {
        check_points(p, s)?;
        let r = self.radius;
        let (pp, ss) = (p.xy(), s.xy());
        let (rp, rs) = (pp.norm(), ss.norm());
        check_outside(rp, rs, r)?;
        // Closest approach of the segment's line to the axis (a segment parallel to the axis
        // never engages, as in OpenSim, whose line intersection fails then).
        let d = ss - pp;
        let dd = d.norm_squared();
        if !(dd > 0.0) {
            return Ok(None);
        }
        let t = -pp.dot(&d) / dd;
        let crosses = (pp + d * t).norm_squared() < r * r && t > 0.0 && t < 1.0;
        let (ap, as_) = ((r / rp).acos(), (r / rs).acos());
        let (phi_p, phi_s) = (angle_of(p), angle_of(s));
        let (sigma, engagement) = match self.quadrant {
            Quadrant::All => {
                if !crosses {
                    return Ok(None);
                }
                let cross = pp.x * ss.y - pp.y * ss.x;
                (if cross >= 0.0 { 1.0 } else { -1.0 }, Engagement::Mandatory)
            }
            Quadrant::Half { axis, positive } => {
                let active = |v: &Vector3<f64>| Quadrant::is_active(axis, positive, v);
                let engagement = if active(p) || active(s) {
                    let near = p + (s - p) * t;
                    if crosses {
                        Engagement::Mandatory
                    } else if (p[axis] >= 0.0) != (s[axis] >= 0.0) && !active(&near) {
                        Engagement::Wrapped
                    } else {
                        return Ok(None);
                    }
                } else {
                    Engagement::Wrapped
                };
                // OpenSim's four preliminary tangent points, at the heights of P and S:
                // r1a (sense +1 from P), r1b (-1), r2a (the end of sense -1 at S), r2b (+1).
                let at = |a: f64, z: f64| Vector3::new(r * a.cos(), r * a.sin(), z);
                let (r1a, r1b) = (at(phi_p + ap, p.z), at(phi_p - ap, p.z));
                let (r2a, r2b) = (at(phi_s + as_, s.z), at(phi_s - as_, s.z));
                let planar = |a: &Vector3<f64>, b: &Vector3<f64>| {
                    let (u, v) = (a.xy(), b.xy());
                    (u.dot(&v) / (u.norm() * v.norm())).clamp(-1.0, 1.0).acos()
                };
                // alpha: angle between the sense +1 pair, beta: the sense -1 pair.
                let (alpha, beta) = (planar(&r1a, &r2b), planar(&r1b, &r2a));
                // The table of WrapCylinder::wrapLine: take the first tangent point on the
                // active side, deciding by the second ones when both or neither are.
                let plus = match (active(&r1a), active(&r1b)) {
                    (true, false) => true,
                    (false, true) => false,
                    (true, true) => !active(&r2a),
                    (false, false) => {
                        if active(&r2a) {
                            false
                        } else if active(&r2b) {
                            true
                        } else {
                            alpha > beta
                        }
                    }
                };
                (if plus { 1.0 } else { -1.0 }, engagement)
            }
        };
        let theta1 = phi_p + sigma * ap;
        let theta2 = phi_s - sigma * as_;
        let mut sweep = (sigma * (theta2 - theta1)).rem_euclid(TAU);
        if sweep > TAU - 1e-9 {
            // Rounding at the onset of engagement, where the sweep is zero.
            sweep = 0.0;
        }
        let (l1, l2) = (
            (rp * rp - r * r).max(0.0).sqrt(),
            (rs * rs - r * r).max(0.0).sqrt(),
        );
        let arc = r * sweep;
        let planar_length = l1 + arc + l2;
        if !(planar_length > 0.0) {
            return Ok(None);
        }
        let h = s.z - p.z;
        let z1 = p.z + h * l1 / planar_length;
        let z2 = p.z + h * (l1 + arc) / planar_length;
        let half = 0.5 * self.length;
        if z1.abs() > half && z2.abs() > half {
            return Ok(None);
        }
        let length = planar_length.hypot(h);
        let t1 = Vector3::new(r * theta1.cos(), r * theta1.sin(), z1);
        let t2 = Vector3::new(r * theta2.cos(), r * theta2.sin(), z2);
        // Directions of travel at P and S: planar part along the tangent lines (or the
        // circle's tangent, when a point is on the surface), scaled as in the unrolled line.
        let circle_tangent = |a: f64| Vector2::new(-a.sin(), a.cos()) * sigma;
        let u1 = if l1 > 0.0 {
            (t1.xy() - pp) / l1
        } else {
            circle_tangent(theta1)
        };
        let u2 = if l2 > 0.0 {
            (ss - t2.xy()) / l2
        } else {
            circle_tangent(theta2)
        };
        let travel = |u: Vector2<f64>| {
            Vector3::new(
                u.x * planar_length / length,
                u.y * planar_length / length,
                h / length,
            )
        };
        Ok(Some(WrapResult {
            t1,
            t2,
            surface_length: arc * (1.0 + (h / planar_length).powi(2)).sqrt(),
            length,
            grad_p: -travel(u1),
            grad_s: travel(u2),
            engagement,
            arc: Arc::Helix {
                radius: r,
                start_angle: theta1,
                sweep: sigma * sweep,
                z_start: z1,
                z_end: z2,
            },
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::wrap::Endpoint;

    fn cyl(q: Quadrant) -> Cylinder {
        Cylinder::new(0.02, 0.1, q).unwrap()
    }

    #[test]
    fn symmetric_wrap_in_closed_form() {
        // P and S at distance D from the axis, symmetric about the x axis, with the straight
        // segment crossing the cylinder: tangent length sqrt(D^2 - R^2), sweep
        // pi - 2 acos(R/D) - (angle between P and S's directions seen from the axis).
        let (r, dd) = (0.02, 0.05);
        let half_angle: f64 = 1.2; // P at +1.2 rad, S at -1.2 rad: segment at x = D cos 1.2 > 0
        let p = Vector3::new(dd * half_angle.cos(), dd * half_angle.sin(), 0.0);
        let s = Vector3::new(dd * half_angle.cos(), -dd * half_angle.sin(), 0.0);
        assert!(dd * half_angle.cos() < r); // the chord crosses the circle
        let w = cyl(Quadrant::All).wrap(&p, &s).unwrap().unwrap();
        let tangent = (dd * dd - r * r).sqrt();
        let sweep = 2.0 * half_angle - 2.0 * (r / dd).acos();
        assert!((w.surface_length - r * sweep).abs() < 1e-15);
        assert!((w.length - (2.0 * tangent + r * sweep)).abs() < 1e-15);
        // Wraps clockwise (from +1.2 rad down to -1.2 rad) round +x.
        let a1 = half_angle - (r / dd).acos();
        assert!((w.t1 - Vector3::new(r * a1.cos(), r * a1.sin(), 0.0)).norm() < 1e-15);
        assert!(w.surface_point(0.5).x > 0.0 && (w.surface_point(0.5).norm() - r).abs() < 1e-15);
        assert_eq!(w.engagement, Engagement::Mandatory);
    }

    #[test]
    fn helix_unrolls_to_a_straight_line() {
        let p = Vector3::new(0.01, 0.04, -0.02);
        let s = Vector3::new(0.015, -0.04, 0.03);
        let w = cyl(Quadrant::All).wrap(&p, &s).unwrap().unwrap();
        let l = (p - w.t1).norm() + w.surface_length + (w.t2 - s).norm();
        assert!((l - w.length).abs() < 1e-15, "{l} vs {}", w.length);
        // Tangent lift-off: the line P-T1 is perpendicular to the radius at T1.
        assert!((p - w.t1).xy().dot(&w.t1.xy()).abs() < 1e-15);
    }

    #[test]
    fn misses_and_inside_points() {
        let c = cyl(Quadrant::All);
        // The segment passes beside the cylinder.
        assert_eq!(
            c.wrap(
                &Vector3::new(0.05, 0.05, 0.0),
                &Vector3::new(0.05, -0.05, 0.0)
            ),
            Ok(None)
        );
        // The line would cross, but not between the points.
        assert_eq!(
            c.wrap(&Vector3::new(0.05, 0.0, 0.0), &Vector3::new(0.1, 0.0, 0.0)),
            Ok(None)
        );
        assert_eq!(
            c.wrap(
                &Vector3::new(0.01, 0.0, 0.0),
                &Vector3::new(-0.05, 0.0, 0.0)
            ),
            Err(WrapError::Inside {
                which: Endpoint::First,
                depth: 0.01
            })
        );
        assert!(c
            .wrap(&Vector3::new(f64::NAN, 0.0, 0.0), &Vector3::zeros())
            .is_err());
        assert!(Cylinder::new(-0.01, 0.1, Quadrant::All).is_err());
    }

    #[test]
    fn length_bounds_the_wrap_only_when_both_tangent_points_are_beyond_it() {
        let c = cyl(Quadrant::All);
        // Beyond the +z end (half length 0.05): both tangent points at z = 0.08.
        let (p, s) = (
            Vector3::new(0.05, 0.01, 0.08),
            Vector3::new(-0.05, 0.01, 0.08),
        );
        assert_eq!(c.wrap(&p, &s), Ok(None));
        // P at z = 0, S at z = 0.1: T1 at z = 0.046 on the cylinder, T2 at 0.054 past its end.
        let w = c
            .wrap(
                &Vector3::new(0.05, 0.01, 0.0),
                &Vector3::new(-0.05, 0.01, 0.1),
            )
            .unwrap()
            .unwrap();
        assert!(w.t1.z.abs() < 0.05 && w.t2.z > 0.05);
    }

    #[test]
    fn quadrant_forces_the_active_side() {
        // The segment crosses the cylinder over -x; quadrant +x sends it round +x instead.
        let (p, s) = (
            Vector3::new(-0.01, 0.05, 0.0),
            Vector3::new(-0.01, -0.05, 0.0),
        );
        let free = cyl(Quadrant::All).wrap(&p, &s).unwrap().unwrap();
        assert!(free.surface_point(0.5).x < 0.0);
        let forced = cyl(Quadrant::parse("x").unwrap())
            .wrap(&p, &s)
            .unwrap()
            .unwrap();
        assert!(forced.surface_point(0.5).x > 0.0);
        assert!(forced.length > free.length);
        assert_eq!(forced.engagement, Engagement::Wrapped);
        // Quadrant -x: the free path is already on the active side.
        let same = cyl(Quadrant::parse("-x").unwrap())
            .wrap(&p, &s)
            .unwrap()
            .unwrap();
        assert!((same.length - free.length).abs() < 1e-15);
    }
}
