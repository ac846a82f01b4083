//! Wrapping surfaces: one function per surface that wraps the straight segment P-S over it.
//!
//! Inputs are in the **surface frame** (the frame OpenSim's `WrapObject` places with its
//! `translation` and `xyz_body_rotation`): the cylinder's axis is z, centred on the origin; the
//! sphere and the ellipsoid are centred on the origin. The ellipsoid ([`ellipsoid`]) follows
//! OpenSim's plane construction, not a geodesic, and gives the gradient of that length; what
//! follows is about the cylinder and the sphere. Outputs are in the same frame, in metres.
//!
//! Each surface follows OpenSim 4.6's `wrapLine` for *when* a segment engages and on *which
//! side* it wraps (`OpenSim/Simulation/Wrap/WrapObject.cpp`, `WrapCylinder.cpp`,
//! `WrapSphere.cpp`, read to learn the method; the code is written anew), and computes the
//! wrapped path as the **geodesic**: straight tangent lines from P and S and the shortest
//! on-surface curve between the tangent points (a great-circle arc on the sphere; a helix on
//! the cylinder, which unrolls to a straight line). Because the total length
//! L = |P - T1| + arc(T1, T2) + |T2 - S| is minimal over the tangent points, the envelope
//! theorem gives its gradient without differentiating the tangent points: dL/dP is the unit
//! vector from T1 to P and dL/dS the unit vector from T2 to S (`tests/it/geometry.rs` holds
//! both to central differences of the length to 1e-8 m).
//!
//! Departures from OpenSim 4.6, measured in `tests/it/geometry.rs` against
//! `tests/data/opensim/opensim_wrap_fixtures.csv` (733 samples; elsewhere the lengths agree to
//! 1e-16 m):
//! - OpenSim's cylinder slides the 2-D tangent points along the axis by a plane construction
//!   through an "apex" point and iterates them towards tangency ("within 1 degree",
//!   `_adjust_tangent_point`) only when a path has several wraps or is being drawn. Its length
//!   is therefore the geodesic only when P and S are at the same height along the axis; with
//!   an axial offset of 40 mm it is longer by up to 1.9e-5 m (quadrant `all`) and up to
//!   3.6e-3 m for wraps of more than half a turn (quadrant `x`). musclesim uses the geodesic.
//! - Both points on the inactive side of a quadrant: OpenSim's cylinder takes the long sweep
//!   as 2 pi - theta with theta in (-pi, pi], so a negative theta wraps more than a full turn
//!   (0.18 m too long in the fixture); its sphere picks T1 and T2 independently, from both ways
//!   round, a path that is not a geodesic (up to 65 mm longer). musclesim wraps the geodesic
//!   over the active side, never longer than OpenSim's path.
//!
//! **Active quadrant.** [`Quadrant::All`] wraps only when the straight segment crosses the
//! surface between P and S (OpenSim's `mandatoryWrap`). A half-space quadrant (`x`, `-x`,
//! ...) follows OpenSim's rules per surface (see each file), under which a path can be
//! forced over the active half even when the straight segment misses the surface; where a
//! quadrant decides, the length can jump as a point crosses the quadrant's plane.

pub mod cylinder;
pub mod ellipsoid;
pub mod sphere;

use nalgebra::Vector3;

/// The active part of a wrapping surface (OpenSim's `quadrant` property).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quadrant {
    /// The whole surface.
    All,
    /// The half where the coordinate `axis` (0 = x, 1 = y, 2 = z) has the sign `positive`.
    Half {
        /// 0, 1 or 2.
        axis: usize,
        /// true for `x`, `y`, `z`; false for `-x`, `-y`, `-z`.
        positive: bool,
    },
}

impl Quadrant {
    /// OpenSim's spellings: `all`, `x`, `+x`, `-x`, ... (either case), as `WrapObject.cpp`
    /// accepts them. None for anything else.
    pub fn parse(text: &str) -> Option<Self> {
        let t = text.to_ascii_lowercase();
        if t == "all" {
            return Some(Quadrant::All);
        }
        let (positive, axis) = match t.strip_prefix('-') {
            Some(rest) => (false, rest),
            None => (true, t.strip_prefix('+').unwrap_or(&t)),
        };
        let axis = ["x", "y", "z"].iter().position(|a| *a == axis)?;
        Some(Quadrant::Half { axis, positive })
    }

    /// Whether `v` is on the active side (OpenSim's `DSIGN`: zero counts as positive).
    pub(crate) fn is_active(axis: usize, positive: bool, v: &Vector3<f64>) -> bool {
        (v[axis] >= 0.0) == positive
    }
}

/// Why a segment engaged (OpenSim's `WrapObject` return codes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engagement {
    /// The straight segment crosses the active surface: the wrap must be taken.
    Mandatory,
    /// A quadrant forces the wrap though the straight segment need not cross the surface; the
    /// path algorithm takes it on the segment where it lengthens the path least.
    Wrapped,
}

/// The on-surface part of a wrapped path, to draw it or sample it (see [`WrapResult::surface_point`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Arc {
    /// A helix on a cylinder of radius `radius` about z: angle `start_angle + sweep t` (rad,
    /// from +x towards +y), height `z_start + (z_end - z_start) t`, t in \[0, 1\].
    Helix {
        /// m.
        radius: f64,
        /// rad.
        start_angle: f64,
        /// Signed, rad (positive: counter-clockwise seen from +z).
        sweep: f64,
        /// m.
        z_start: f64,
        /// m.
        z_end: f64,
    },
    /// A great-circle arc on a sphere about the origin: `start` rotated about the unit `axis`
    /// by `angle t` (rad), t in \[0, 1\].
    GreatCircle {
        /// The first tangent point, m.
        start: Vector3<f64>,
        /// Unit rotation axis.
        axis: Vector3<f64>,
        /// rad, positive.
        angle: f64,
    },
    /// An arc of the ellipse `centre + cos(a) u + sin(a) v` (u ⟂ v, m): angle
    /// `start + sweep t` (rad), t in \[0, 1\] (OpenSim's plane curve on an ellipsoid).
    Ellipse {
        /// m.
        centre: Vector3<f64>,
        /// m.
        u: Vector3<f64>,
        /// m.
        v: Vector3<f64>,
        /// rad.
        start: f64,
        /// Signed, rad.
        sweep: f64,
    },
    /// A geodesic on the ellipsoid with `radii` about the origin, from `start` along the unit
    /// tangent `direction` for `length t` (m), t in \[0, 1\].
    Geodesic {
        /// m.
        radii: Vector3<f64>,
        /// The first tangent point, m.
        start: Vector3<f64>,
        /// Unit tangent at `start`.
        direction: Vector3<f64>,
        /// m.
        length: f64,
    },
}

/// A wrapped segment P-S, in the surface frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WrapResult {
    /// Where the path from P touches the surface, m.
    pub t1: Vector3<f64>,
    /// Where the path leaves the surface towards S, m.
    pub t2: Vector3<f64>,
    /// Length of the on-surface part between T1 and T2, m.
    pub surface_length: f64,
    /// |P - T1| + surface_length + |T2 - S|, m.
    pub length: f64,
    /// dL/dP, a unit vector (dimensionless).
    pub grad_p: Vector3<f64>,
    /// dL/dS, a unit vector.
    pub grad_s: Vector3<f64>,
    /// Why it engaged.
    pub engagement: Engagement,
    /// The on-surface curve.
    pub arc: Arc,
}

impl WrapResult {
    /// The point at fraction `t` (0 = T1, 1 = T2) along the on-surface curve, m, surface frame.
    pub fn surface_point(&self, t: f64) -> Vector3<f64> {
        match self.arc {
            Arc::Helix {
                radius,
                start_angle,
                sweep,
                z_start,
                z_end,
            } => {
                let a = start_angle + sweep * t;
                Vector3::new(
                    radius * a.cos(),
                    radius * a.sin(),
                    z_start + (z_end - z_start) * t,
                )
            }
            Arc::GreatCircle { start, axis, angle } => {
                // Rodrigues' rotation of `start` (perpendicular to `axis`).
                let a = angle * t;
                start * a.cos() + axis.cross(&start) * a.sin()
            }
            Arc::Ellipse {
                centre,
                u,
                v,
                start,
                sweep,
            } => {
                let a = start + sweep * t;
                centre + u * a.cos() + v * a.sin()
            }
            Arc::Geodesic {
                radii,
                start,
                direction,
                length,
            } => {
                let s = length * t;
                let steps = ellipsoid::geodesic_steps(&radii, s);
                ellipsoid::geodesic(&radii, &start, &direction, s, steps).0
            }
        }
    }
}

/// Which end of the segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Endpoint {
    /// P, the point before the surface along the path.
    First,
    /// S, the point after it.
    Second,
}

/// A segment that cannot be wrapped.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum WrapError {
    /// An end of the segment is inside the surface (OpenSim's `insideRadius`: OpenSim then
    /// leaves the segment straight; the path algorithm does the same).
    #[error("the {which:?} point of the segment is inside the surface by {depth} m")]
    Inside {
        /// Which end.
        which: Endpoint,
        /// How far inside, m.
        depth: f64,
    },
    /// The surface or method is not implemented.
    #[error("{0} wrapping is not implemented")]
    Unimplemented(&'static str),
    /// A number is NaN or infinite, or a dimension is not positive.
    #[error("invalid input: {0}")]
    Invalid(&'static str),
}

/// A wrapping surface with its dimensions and active quadrant, in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Surface {
    /// OpenSim's `WrapCylinder`.
    Cylinder(cylinder::Cylinder),
    /// OpenSim's `WrapSphere`.
    Sphere(sphere::Sphere),
    /// OpenSim's `WrapEllipsoid` with the wrap's method.
    Ellipsoid(ellipsoid::Ellipsoid),
    /// OpenSim's `WrapTorus` (inner and outer radius, m): not implemented yet.
    Torus {
        /// m.
        inner_radius: f64,
        /// m.
        outer_radius: f64,
        /// Active part.
        quadrant: Quadrant,
    },
}

impl Surface {
    /// Wrap the segment from `p` to `s` (surface frame, m): `Ok(None)` when it stays
    /// straight.
    pub fn wrap(
        &self,
        p: &Vector3<f64>,
        s: &Vector3<f64>,
    ) -> Result<Option<WrapResult>, WrapError> {
        match self {
            Surface::Cylinder(c) => c.wrap(p, s),
            Surface::Sphere(b) => b.wrap(p, s),
            Surface::Ellipsoid(e) => e.wrap(p, s),
            Surface::Torus { .. } => Err(WrapError::Unimplemented("torus")),
        }
    }

    /// The active part.
    pub fn quadrant(&self) -> Quadrant {
        match self {
            Surface::Cylinder(c) => c.quadrant,
            Surface::Sphere(b) => b.quadrant,
            Surface::Ellipsoid(e) => e.quadrant,
            Surface::Torus { quadrant, .. } => *quadrant,
        }
    }
}

fn finite(v: &Vector3<f64>) -> bool {
    v.iter().all(|a| a.is_finite())
}

/// Checks shared by every surface: finite inputs.
pub(crate) fn check_points(p: &Vector3<f64>, s: &Vector3<f64>) -> Result<(), WrapError> {
    if finite(p) && finite(s) {
        Ok(())
    } else {
        Err(WrapError::Invalid("a path point is not finite"))
    }
}

/// Check shared by the cylinder and the sphere: each end point's distance from the surface's
/// axis or centre (`dp`, `ds`, m) is at least the radius `r`; else `Inside` with the depth.
pub(crate) fn check_outside(dp: f64, ds: f64, r: f64) -> Result<(), WrapError> {
    for (which, dist) in [(Endpoint::First, dp), (Endpoint::Second, ds)] {
        if dist < r {
            return Err(WrapError::Inside {
                which,
                depth: r - dist,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadrant_spellings_are_opensims() {
        assert_eq!(Quadrant::parse("all"), Some(Quadrant::All));
        assert_eq!(Quadrant::parse("ALL"), Some(Quadrant::All));
        assert_eq!(
            Quadrant::parse("-y"),
            Some(Quadrant::Half {
                axis: 1,
                positive: false
            })
        );
        assert_eq!(
            Quadrant::parse("+Z"),
            Some(Quadrant::Half {
                axis: 2,
                positive: true
            })
        );
        assert_eq!(
            Quadrant::parse("x"),
            Some(Quadrant::Half {
                axis: 0,
                positive: true
            })
        );
        assert_eq!(Quadrant::parse("w"), None);
        assert_eq!(Quadrant::parse("--x"), None);
    }

    #[test]
    fn unimplemented_surfaces_say_so() {
        let e = Surface::Torus {
            inner_radius: 0.01,
            outer_radius: 0.05,
            quadrant: Quadrant::All,
        };
        let r = e.wrap(&Vector3::new(1.0, 0.0, 0.0), &Vector3::new(-1.0, 0.0, 0.0));
        assert_eq!(r, Err(WrapError::Unimplemented("torus")));
    }
}
