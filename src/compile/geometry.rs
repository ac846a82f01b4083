//! The format-2 path geometry compiled: wrapping surfaces posed on their links, each muscle's
//! path wraps, and moving points with their coordinates resolved (spec ->
//! [`crate::path::LinkWrap`], [`crate::path::MovingPoint`]).
//!
//! Lengths (surface positions and dimensions, moving-point functions) are multiplied by the
//! subject's length scale k like every other path length. The surface pose is URDF's: `xyz`
//! then `rpy` (fixed-axis roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll), which is nalgebra's
//! `UnitQuaternion::from_euler_angles(roll, pitch, yaw)`).
//!
//! Errors, each positioned: `unknown-link` (a surface on a link the URDF does not have, at the
//! surface's `link`), `unknown-joint` (a moving point's `coordinate`), `unimplemented-surface`
//! (a muscle wraps over a surface kind not implemented yet, a torus, at the `<wrap>`, naming
//! the surface).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::PathContext;
use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics};
use crate::geometry::wrap::ellipsoid::{Ellipsoid, Method};
use crate::geometry::wrap::{cylinder::Cylinder, sphere::Sphere, Quadrant, Surface};
use crate::path::{AxisFunction, LinkWrap, MovingPoint};
use crate::spec::muscles::{MovingSpec, MuscleSpec, ShapeSpec, SurfaceSpec, WrapMethod, WrapSpec};

/// A surface of the file resolved against the URDF, or `None` when its link is unknown (the
/// error is pushed once, here).
pub(super) struct PlacedSurface {
    pub body: usize,
    pub pose: Isometry3<f64>,
    /// `Err(kind)` for a surface kind not implemented yet.
    pub surface: Result<Surface, &'static str>,
}

/// The URDF pose `xyz` (m, times k) `rpy` (rad) as an isometry.
pub(super) fn urdf_pose(xyz: [f64; 3], rpy: [f64; 3], k: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(Vector3::from(xyz) * k),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// Every surface of the file placed on its link (`None` for an unknown link, reported).
pub(super) fn place_surfaces(
    surfaces: &[SurfaceSpec],
    cx: &PathContext,
    d: &mut Diagnostics,
) -> Vec<Option<PlacedSurface>> {
    surfaces.iter().map(|s| place_surface(s, cx, d)).collect()
}

fn place_surface(s: &SurfaceSpec, cx: &PathContext, d: &mut Diagnostics) -> Option<PlacedSurface> {
    let Some(body) = cx.link_names.iter().position(|n| *n == s.link.value) else {
        let mut diag = Diagnostic::error(
            "unknown-link",
            Some(s.link.span.clone()),
            format!(
                "surface `{}` is on link `{}`, which {} does not have",
                s.name.value, s.link.value, cx.urdf_name
            ),
        )
        .with_expected(format!("a link of the URDF ({})", cx.link_names.join(", ")));
        if let Some(h) = did_you_mean(&s.link.value, cx.link_names.iter().copied()) {
            diag = diag.with_hint(h);
        }
        d.push(diag);
        return None;
    };
    let xyz = s.xyz.as_ref().map_or([0.0; 3], |v| v.value);
    let rpy = s.rpy.as_ref().map_or([0.0; 3], |v| v.value);
    let quadrant = s.quadrant.as_ref().map_or(Quadrant::All, |q| q.value);
    let k = cx.k;
    // The dimensions were checked positive and finite by the reader; a constructor's refusal
    // is reported rather than unwrapped.
    let surface = match &s.shape {
        ShapeSpec::Cylinder { radius, length } => {
            Cylinder::new(radius.value * k, length.value * k, quadrant).map(Surface::Cylinder)
        }
        ShapeSpec::Sphere { radius } => {
            Sphere::new(radius.value * k, quadrant).map(Surface::Sphere)
        }
        ShapeSpec::Ellipsoid { radii } => {
            Ellipsoid::new(Vector3::from(radii.value) * k, quadrant, Method::Hybrid)
                .map(Surface::Ellipsoid)
        }
        ShapeSpec::Torus { .. } => return Some(unimplemented(body, xyz, rpy, k, "torus")),
    };
    match surface {
        Ok(surface) => Some(PlacedSurface {
            body,
            pose: urdf_pose(xyz, rpy, k),
            surface: Ok(surface),
        }),
        Err(e) => {
            d.push(Diagnostic::error(
                "bad-surface",
                Some(s.span.clone()),
                format!("surface `{}`: {e}", s.name.value),
            ));
            None
        }
    }
}

fn unimplemented(
    body: usize,
    xyz: [f64; 3],
    rpy: [f64; 3],
    k: f64,
    kind: &'static str,
) -> PlacedSurface {
    PlacedSurface {
        body,
        pose: urdf_pose(xyz, rpy, k),
        surface: Err(kind),
    }
}

/// A muscle's path wraps over the placed surfaces; `None` when one cannot be used (reported:
/// an unimplemented kind here; an unknown surface or link already).
pub(super) fn link_wraps(
    ms: &MuscleSpec,
    specs: &[SurfaceSpec],
    placed: &[Option<PlacedSurface>],
    d: &mut Diagnostics,
) -> Option<Vec<LinkWrap>> {
    let mut out = Vec::with_capacity(ms.wraps.len());
    let mut ok = true;
    for w in &ms.wraps {
        match link_wrap(ms, w, specs, placed, d) {
            Some(lw) => out.push(lw),
            None => ok = false,
        }
    }
    ok.then_some(out)
}

fn link_wrap(
    ms: &MuscleSpec,
    w: &WrapSpec,
    specs: &[SurfaceSpec],
    placed: &[Option<PlacedSurface>],
    d: &mut Diagnostics,
) -> Option<LinkWrap> {
    let i = specs.iter().position(|s| s.name.value == w.surface.value)?;
    let p = placed[i].as_ref()?;
    match p.surface {
        Ok(mut surface) => {
            // The method belongs to the path wrap (OpenSim's `PathWrap`), the surface keeps it.
            if let (Surface::Ellipsoid(e), Some(m)) = (&mut surface, &w.method) {
                e.method = match m.value {
                    WrapMethod::Hybrid => Method::Hybrid,
                    WrapMethod::Midpoint => Method::Midpoint,
                    WrapMethod::Axial => Method::Axial,
                };
            }
            Some(LinkWrap {
                name: w.surface.value.clone(),
                body: p.body,
                pose: p.pose,
                surface,
                range: w.range.as_ref().map(|r| r.value),
            })
        }
        Err(kind) => {
            d.push(
                Diagnostic::error(
                    "unimplemented-surface",
                    Some(w.span.clone()),
                    format!(
                        "muscle `{}` wraps over {kind} `{}` (line {}): {kind} wrapping is not implemented",
                        ms.name.value, w.surface.value, specs[i].span.line
                    ),
                )
                .with_expected("a cylinder, sphere or ellipsoid surface")
                .with_hint("remove the `<wrap>` to run the path without it, or approximate the surface by a cylinder, sphere or ellipsoid"),
            );
            None
        }
    }
}

/// A moving point's functions with their coordinates resolved; `None` (reported,
/// `unknown-joint`) when a coordinate is not a moving joint of the URDF.
pub(super) fn moving_point(
    m: &MovingSpec,
    cx: &PathContext,
    d: &mut Diagnostics,
) -> Option<MovingPoint> {
    let mut ok = true;
    let axes = m.axes.clone().map(|a| {
        let coordinate = a.coordinate.as_ref().and_then(|c| {
            let found = cx.joint_names.iter().position(|x| *x == c.value);
            if found.is_none() {
                ok = false;
                let mut diag = Diagnostic::error(
                    "unknown-joint",
                    Some(c.span.clone()),
                    format!(
                        "moving point names coordinate `{}`, which is not a moving joint of {}",
                        c.value, cx.urdf_name
                    ),
                )
                .with_expected(format!(
                    "a revolute, continuous or prismatic joint ({})",
                    cx.joint_names.join(", ")
                ));
                if let Some(h) = did_you_mean(&c.value, cx.joint_names.iter().copied()) {
                    diag = diag.with_hint(h);
                }
                d.push(diag);
            }
            found
        });
        AxisFunction {
            range: coordinate.and_then(|c| cx.joint_limits[c]),
            coordinate,
            function: a.function.value,
            scale: cx.k,
        }
    });
    ok.then_some(MovingPoint { axes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn urdf_rpy_is_fixed_axis_roll_pitch_yaw() {
        // R = Rz(yaw) Ry(pitch) Rx(roll), applied to a point.
        let (r, p, y) = (0.3, -0.7, 1.1);
        let pose = urdf_pose([0.1, 0.2, 0.3], [r, p, y], 2.0);
        let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), r);
        let ry = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), p);
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), y);
        let v = Vector3::new(0.4, -0.5, 0.6);
        let want = rz * ry * rx * v + Vector3::new(0.2, 0.4, 0.6);
        let got = (pose * Point3::from(v)).coords;
        assert!((got - want).norm() < 1e-15, "{got} vs {want}");
    }
}
