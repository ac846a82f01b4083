//! Muscles (Thelen2003Muscle with every property and OpenSim 4.6's defaults; Millard2012 and
//! DeGrooteFregly2016 architecture), their GeometryPaths (PathPoint, ConditionalPathPoint,
//! MovingPathPoint, PathWrapSet) and the wrap objects of every body's WrapObjectSet.

use super::function::{self, OsimFunction};
use super::joints::{body_frame, Body};
use super::text::{
    child_flag, child_number, child_numbers, child_text, last_segment, numbers, object_name,
    objects, required, value_span,
};
use crate::diagnostics::{Diagnostic, Diagnostics, Span};
use crate::spec::xml::Element;

/// OpenSim 4.6 `Thelen2003Muscle` property defaults (`Thelen2003Muscle.cpp`
/// `setNull`/`constructProperties`, `Muscle.cpp`), in the file's units (rad, s, m).
pub const THELEN_DEFAULTS: &[(&str, f64)] = &[
    ("max_isometric_force", 1000.0),
    ("optimal_fiber_length", 0.1),
    ("tendon_slack_length", 0.2),
    ("pennation_angle_at_optimal", 0.0),
    ("max_contraction_velocity", 10.0),
    ("activation_time_constant", 0.015),
    ("deactivation_time_constant", 0.05),
    ("FmaxTendonStrain", 0.04),
    ("FmaxMuscleStrain", 0.6),
    ("KshapeActive", 0.45),
    ("KshapePassive", 5.0),
    ("Af", 0.25),
    ("Flen", 1.4),
    ("fv_linear_extrap_threshold", 0.95),
    // acos(0.1)
    ("maximum_pennation_angle", 1.470_628_905_633_336_8),
    ("minimum_activation", 0.01),
    ("default_activation", 0.05),
];

/// Muscle classes read (Millard and DeGroote only their architecture).
pub const MUSCLES: &[&str] = &[
    "Thelen2003Muscle",
    "Millard2012EquilibriumMuscle",
    "DeGrooteFregly2016Muscle",
];

/// A muscle's property: the value, and whether the file gave it (else OpenSim's default).
#[derive(Clone, Debug, PartialEq)]
pub struct Property {
    pub name: &'static str,
    pub value: f64,
    pub given: bool,
    pub span: Option<Span>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Muscle {
    pub name: String,
    pub class: String,
    pub span: Span,
    /// Every entry of [`THELEN_DEFAULTS`], in that order.
    pub properties: Vec<Property>,
    pub ignore_tendon_compliance: bool,
    pub ignore_activation_dynamics: Option<Span>,
    pub applies_force: bool,
    pub path: Vec<PathPoint>,
    pub wraps: Vec<PathWrap>,
}

impl Muscle {
    /// The value of property `name` (one of [`THELEN_DEFAULTS`]).
    pub fn get(&self, name: &str) -> f64 {
        self.properties
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.value)
            .unwrap_or(f64::NAN)
    }
}

/// A point of a path, in file order.
#[derive(Clone, Debug, PartialEq)]
pub enum PathPoint {
    Fixed {
        body: String,
        span: Span,
        location: [f64; 3],
    },
    /// On the path while `range[0] <= q(coordinate) <= range[1]`.
    Conditional {
        body: String,
        span: Span,
        location: [f64; 3],
        coordinate: String,
        /// Where `socket_coordinate` is.
        coordinate_span: Span,
        range: [f64; 2],
    },
    /// Each location component a function of a coordinate (or a constant when none).
    Moving {
        body: String,
        span: Span,
        axes: Box<[(Option<String>, OsimFunction); 3]>,
    },
}

impl PathPoint {
    pub fn body(&self) -> &str {
        match self {
            PathPoint::Fixed { body, .. }
            | PathPoint::Conditional { body, .. }
            | PathPoint::Moving { body, .. } => body,
        }
    }
}

/// One entry of a PathWrapSet.
#[derive(Clone, Debug, PartialEq)]
pub struct PathWrap {
    pub span: Span,
    pub wrap_object: String,
    pub method: String,
    /// 1-based point range, `None` for OpenSim's `-1 -1` (the whole path).
    pub range: Option<[i64; 2]>,
}

/// The shape of a wrap object, m.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Cylinder { radius: f64, length: f64 },
    Sphere { radius: f64 },
    Ellipsoid { radii: [f64; 3] },
    Torus { inner: f64, outer: f64 },
}

#[derive(Clone, Debug, PartialEq)]
pub struct WrapObject {
    pub name: String,
    pub span: Span,
    pub body: String,
    pub shape: Shape,
    pub translation: [f64; 3],
    /// OpenSim's body-fixed X-Y-Z angles, rad.
    pub xyz_body_rotation: [f64; 3],
    pub quadrant: String,
    pub active: bool,
}

/// A force that is not imported: its class and name, for the report.
#[derive(Clone, Debug, PartialEq)]
pub struct DroppedForce {
    pub name: String,
    pub class: String,
    pub span: Span,
}

/// Read `<ForceSet>`: the muscles, and every other force as dropped.
pub fn read_forces(
    model: &Element,
    bodies: &[Body],
    d: &mut Diagnostics,
) -> (Vec<Muscle>, Vec<DroppedForce>) {
    let mut muscles = Vec::new();
    let mut dropped = Vec::new();
    for f in objects(model, "ForceSet") {
        let Some(name) = object_name(f, d) else {
            continue;
        };
        if !MUSCLES.contains(&f.name.as_str()) {
            dropped.push(DroppedForce {
                name,
                class: f.name.clone(),
                span: f.span.clone(),
            });
            continue;
        }
        muscles.extend(read_muscle(f, name, bodies, d));
    }
    (muscles, dropped)
}

fn read_muscle(f: &Element, name: String, bodies: &[Body], d: &mut Diagnostics) -> Option<Muscle> {
    let mut properties = Vec::new();
    for &(p, default) in THELEN_DEFAULTS {
        let value = child_number(f, p, default, d)?;
        properties.push(Property {
            name: p,
            value,
            given: f.child(p).is_some(),
            span: f.child(p).map(value_span),
        });
    }
    let ignore_activation = child_flag(f, "ignore_activation_dynamics", false, d)?;
    let gp = required(f, "GeometryPath", d)?;
    let path = read_path_points(gp, bodies, d)?;
    let wraps = objects(gp, "PathWrapSet")
        .filter(|w| w.name == "PathWrap")
        .filter_map(|w| read_path_wrap(w, d))
        .collect();
    Some(Muscle {
        name,
        class: f.name.clone(),
        span: f.span.clone(),
        properties,
        ignore_tendon_compliance: child_flag(f, "ignore_tendon_compliance", false, d)?,
        ignore_activation_dynamics: ignore_activation
            .then(|| f.child("ignore_activation_dynamics").map(value_span))
            .flatten(),
        applies_force: child_flag(f, "appliesForce", true, d)?,
        path,
        wraps,
    })
}

fn point_body(p: &Element, bodies: &[Body], d: &mut Diagnostics) -> Option<String> {
    let s = required(p, "socket_parent_frame", d)?;
    body_frame(s.text.trim(), &value_span(s), bodies, d).map(|f| f.body)
}

fn read_path_points(gp: &Element, bodies: &[Body], d: &mut Diagnostics) -> Option<Vec<PathPoint>> {
    let mut out = Vec::new();
    let mut ok = true;
    for p in objects(gp, "PathPointSet") {
        match read_point(p, bodies, d) {
            Some(pt) => out.push(pt),
            None => ok = false,
        }
    }
    ok.then_some(out)
}

fn read_point(p: &Element, bodies: &[Body], d: &mut Diagnostics) -> Option<PathPoint> {
    let body = point_body(p, bodies, d)?;
    let span = p.span.clone();
    match p.name.as_str() {
        "PathPoint" => Some(PathPoint::Fixed {
            body,
            span,
            location: child_numbers(p, "location", [0.0; 3], d)?,
        }),
        "ConditionalPathPoint" => {
            let coordinate = last_segment(child_text(p, "socket_coordinate")).to_string();
            let coordinate_span = p
                .child("socket_coordinate")
                .map(value_span)
                .unwrap_or(span.clone());
            Some(PathPoint::Conditional {
                body,
                coordinate_span,
                span,
                location: child_numbers(p, "location", [0.0; 3], d)?,
                coordinate,
                range: child_numbers(p, "range", [0.0; 2], d)?,
            })
        }
        "MovingPathPoint" => {
            let axis = |loc: &str, sock: &str, d: &mut Diagnostics| {
                let f = function::read_in(required(p, loc, d)?, d)?;
                let c =
                    Some(last_segment(child_text(p, sock)).to_string()).filter(|c| !c.is_empty());
                Some((c, f))
            };
            let x = axis("x_location", "socket_x_coordinate", d);
            let y = axis("y_location", "socket_y_coordinate", d);
            let z = axis("z_location", "socket_z_coordinate", d);
            Some(PathPoint::Moving {
                body,
                span,
                axes: Box::new([x?, y?, z?]),
            })
        }
        other => {
            d.push(
                Diagnostic::error(
                    "unsupported-path-point",
                    Some(p.name_span.clone()),
                    format!("`<{other}>` is no path point musclesim reads"),
                )
                .with_expected("PathPoint, ConditionalPathPoint or MovingPathPoint"),
            );
            None
        }
    }
}

fn read_path_wrap(w: &Element, d: &mut Diagnostics) -> Option<PathWrap> {
    let range = match w.child("range") {
        Some(r) => {
            let v = numbers(r, 2, d)?;
            (v != [-1.0, -1.0]).then_some([v[0] as i64, v[1] as i64])
        }
        None => None,
    };
    let method = match child_text(w, "method") {
        "" => "hybrid".to_string(),
        m => m.to_string(),
    };
    Some(PathWrap {
        span: w.span.clone(),
        wrap_object: child_text(w, "wrap_object").to_string(),
        method,
        range,
    })
}

/// Every body's `WrapObjectSet`.
pub fn read_wrap_objects(model: &Element, d: &mut Diagnostics) -> Vec<WrapObject> {
    let mut out = Vec::new();
    for b in objects(model, "BodySet") {
        let body = b.attr("name").map(|a| a.value.clone()).unwrap_or_default();
        for w in objects(b, "WrapObjectSet") {
            out.extend(read_wrap_object(w, &body, d));
        }
    }
    out
}

fn read_wrap_object(w: &Element, body: &str, d: &mut Diagnostics) -> Option<WrapObject> {
    let name = object_name(w, d)?;
    let shape = match w.name.as_str() {
        "WrapCylinder" => Shape::Cylinder {
            radius: child_number(w, "radius", 1.0, d)?,
            length: child_number(w, "length", 1.0, d)?,
        },
        "WrapSphere" => Shape::Sphere {
            radius: child_number(w, "radius", 1.0, d)?,
        },
        "WrapEllipsoid" => Shape::Ellipsoid {
            radii: child_numbers(w, "dimensions", [1.0; 3], d)?,
        },
        "WrapTorus" => Shape::Torus {
            inner: child_number(w, "inner_radius", 0.01, d)?,
            outer: child_number(w, "outer_radius", 0.05, d)?,
        },
        other => {
            d.push(
                Diagnostic::error(
                    "unsupported-wrap",
                    Some(w.name_span.clone()),
                    format!("`<{other}>` is no wrap object musclesim reads"),
                )
                .with_expected("WrapCylinder, WrapSphere, WrapEllipsoid or WrapTorus"),
            );
            return None;
        }
    };
    let quadrant = match child_text(w, "quadrant") {
        "" => "all".to_string(),
        q => q.trim_start_matches('+').to_string(),
    };
    Some(WrapObject {
        name,
        span: w.span.clone(),
        body: body.to_string(),
        shape,
        translation: child_numbers(w, "translation", [0.0; 3], d)?,
        xyz_body_rotation: child_numbers(w, "xyz_body_rotation", [0.0; 3], d)?,
        quadrant,
        active: child_flag(w, "active", true, d)?,
    })
}
