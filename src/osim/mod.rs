//! The OpenSim `.osim` reader: an OpenSim 4.x model file as written, every element with its
//! source span, on the positioned XML reader of the spec layer ([`crate::spec::xml`]), so
//! that every problem is a diagnostic at file:line:column and nothing in a file can make it
//! panic. Sizes are bounded by [`crate::spec::xml::Limits`] (64 MiB, nesting 256).
//!
//! This module implements no equation of Thelen (2003); it reads what OpenSim's model holds
//! for [`crate::import`] to convert.
//!
//! | OpenSim element | Rust |
//! | --- | --- |
//! | `Body` (mass, mass_center, inertia `Ixx Iyy Izz Ixy Ixz Iyz`) | [`Body`] |
//! | `PhysicalOffsetFrame` | [`Frame`] |
//! | `WeldJoint` ... `CustomJoint` (`SpatialTransform`) | [`Joint`] with [`TransformAxis`] |
//! | `Coordinate` (range, default_value, clamped, locked) | [`Coordinate`] |
//! | functions of one coordinate | [`function::OsimFunction`] |
//! | `CoordinateCouplerConstraint` | [`Coupler`] |
//! | `Thelen2003Muscle` (also Millard2012, DeGrooteFregly2016) | [`Muscle`] |
//! | `PathPoint`, `ConditionalPathPoint`, `MovingPathPoint` | [`PathPoint`] |
//! | `PathWrap`, `WrapCylinder/Sphere/Ellipsoid/Torus` | [`PathWrap`], [`WrapObject`] |
//!
//! Versions: `Version` 40000 and above (OpenSim 4.x). A 3.x file (30000-39999) is refused
//! (`unsupported-osim-version`): 3.x keeps each joint inside its child body
//! (`location_in_parent`, `orientation_in_parent`) and has no PhysicalOffsetFrame, and its
//! paths name bodies, not frames; OpenSim 4 converts such a file on load and save.

pub mod forces;
pub mod function;
pub mod joints;
pub mod text;

pub use forces::{DroppedForce, Muscle, PathPoint, PathWrap, Property, Shape, WrapObject};
pub use joints::{
    Body, Coordinate, Coupler, Frame, Joint, JointKind, Motion, OtherConstraint, TransformAxis,
};

use crate::diagnostics::{Diagnostic, Diagnostics, LineIndex, Span};
use crate::spec::xml::{self, Element};
use text::{child_numbers, value_span};

/// The oldest `Version` read (OpenSim 4.0).
pub const OLDEST_VERSION: u32 = 40000;

/// A whole `.osim` model as written.
#[derive(Clone, Debug)]
pub struct Osim {
    pub index: LineIndex,
    /// The document's `Version` attribute.
    pub version: u32,
    pub name: String,
    /// m/s^2 in ground.
    pub gravity: [f64; 3],
    pub bodies: Vec<Body>,
    pub joints: Vec<Joint>,
    pub couplers: Vec<Coupler>,
    pub other_constraints: Vec<OtherConstraint>,
    pub muscles: Vec<Muscle>,
    pub dropped_forces: Vec<DroppedForce>,
    pub wrap_objects: Vec<WrapObject>,
}

impl Osim {
    /// Every coordinate of every joint, in file order.
    pub fn coordinates(&self) -> impl Iterator<Item = &Coordinate> {
        self.joints.iter().flat_map(|j| j.coordinates.iter())
    }
}

/// Read an `.osim` text. `file` names it in diagnostics.
pub fn parse(file: &str, text: &str) -> Result<Osim, Diagnostics> {
    let index = LineIndex::new(file, text);
    let root = xml::parse(&index, &xml::Limits::default())?;
    let mut d = Diagnostics::new();
    let osim = read_document(&index, &root, &mut d);
    match osim {
        Some(o) if !d.has_errors() => Ok(o),
        _ => Err(d),
    }
}

fn read_document(index: &LineIndex, root: &Element, d: &mut Diagnostics) -> Option<Osim> {
    if root.name != "OpenSimDocument" {
        d.push(
            Diagnostic::error(
                "not-osim",
                Some(root.name_span.clone()),
                format!("the root element is `<{}>`", root.name),
            )
            .with_expected("`<OpenSimDocument Version=\"40000\">` (an OpenSim 4 model file)"),
        );
        return None;
    }
    let version = read_version(root, d)?;
    let Some(model) = root.child("Model") else {
        d.push(
            Diagnostic::error(
                "missing-element",
                Some(root.span.clone()),
                "`<OpenSimDocument>` holds no `<Model>`",
            )
            .with_expected("one `<Model name=\"...\">`"),
        );
        return None;
    };
    let name = text::object_name(model, d)?;
    let gravity = child_numbers(model, "gravity", [0.0, -9.80665, 0.0], d)?;
    let bodies = joints::read_bodies(model, d);
    let joints = joints::read_joints(model, &bodies, d);
    let (couplers, other_constraints) = joints::read_constraints(model, d);
    let (muscles, dropped_forces) = forces::read_forces(model, &bodies, d);
    let wrap_objects = forces::read_wrap_objects(model, d);
    let osim = Osim {
        index: index.clone(),
        version,
        name,
        gravity,
        bodies,
        joints,
        couplers,
        other_constraints,
        muscles,
        dropped_forces,
        wrap_objects,
    };
    check_references(&osim, d);
    Some(osim)
}

fn read_version(root: &Element, d: &mut Diagnostics) -> Option<u32> {
    let Some(v) = root.attr("Version") else {
        d.push(
            Diagnostic::error(
                "missing-attribute",
                Some(root.span.clone()),
                "`<OpenSimDocument>` has no `Version`",
            )
            .with_expected("`Version=\"40000\"` or later"),
        );
        return None;
    };
    let n: Option<u32> = v.value.trim().parse().ok();
    match n {
        Some(n) if n >= OLDEST_VERSION => Some(n),
        _ => {
            let old = n.is_some_and(|n| n >= 30000);
            d.push(
                Diagnostic::error(
                    "unsupported-osim-version",
                    Some(v.value_span.clone()),
                    format!("OpenSim file Version `{}` is not read", v.value),
                )
                .with_expected(format!("Version {OLDEST_VERSION} or later (OpenSim 4.x)"))
                .with_hint(if old {
                    "an OpenSim 3.x file keeps joints inside bodies (location_in_parent) and \
                     has no PhysicalOffsetFrame: open and save it in OpenSim 4, then import"
                } else {
                    "this is not a Version of an OpenSim 4 model file"
                }),
            );
            None
        }
    }
}

/// Every name a path, coupler or wrap refers to exists; names are unique.
fn check_references(o: &Osim, d: &mut Diagnostics) {
    let coords: Vec<&str> = o.coordinates().map(|c| c.name.as_str()).collect();
    let known = |name: &str, span: &Span, d: &mut Diagnostics| {
        if !coords.contains(&name) {
            d.push(joints::unknown_coordinate(
                name,
                Some(span.clone()),
                coords.iter().copied(),
            ));
        }
    };
    for c in &o.couplers {
        known(&c.independent, &c.span, d);
        known(&c.dependent, &c.span, d);
    }
    for m in &o.muscles {
        for p in &m.path {
            match p {
                PathPoint::Conditional {
                    coordinate,
                    coordinate_span,
                    ..
                } => known(coordinate, coordinate_span, d),
                PathPoint::Moving { axes, span, .. } => {
                    for c in axes.iter().filter_map(|(c, _)| c.as_ref()) {
                        known(c, span, d);
                    }
                }
                PathPoint::Fixed { .. } => {}
            }
        }
        check_path(m, o, d);
    }
    unique(
        o.bodies.iter().map(|b| (b.name.as_str(), &b.span)),
        "body",
        d,
    );
    unique(
        o.joints.iter().map(|j| (j.name.as_str(), &j.span)),
        "joint",
        d,
    );
    unique(
        o.muscles.iter().map(|m| (m.name.as_str(), &m.span)),
        "muscle",
        d,
    );
    unique(
        o.joints
            .iter()
            .flat_map(|j| j.coordinates.iter().map(|c| (c.name.as_str(), &c.span))),
        "coordinate",
        d,
    );
}

fn check_path(m: &Muscle, o: &Osim, d: &mut Diagnostics) {
    if m.path.len() < 2 {
        d.push(
            Diagnostic::error(
                "short-path",
                Some(m.span.clone()),
                format!("muscle `{}` has {} path point(s)", m.name, m.path.len()),
            )
            .with_expected("at least two path points"),
        );
    }
    for w in &m.wraps {
        if !o.wrap_objects.iter().any(|x| x.name == w.wrap_object) {
            d.push(
                Diagnostic::error(
                    "unknown-wrap-object",
                    Some(w.span.clone()),
                    format!(
                        "muscle `{}` wraps over `{}`, which no body has",
                        m.name, w.wrap_object
                    ),
                )
                .with_expected("the name of a wrap object of a body's WrapObjectSet"),
            );
        }
    }
}

fn unique<'a>(items: impl Iterator<Item = (&'a str, &'a Span)>, what: &str, d: &mut Diagnostics) {
    let mut seen: std::collections::BTreeSet<&str> = std::collections::BTreeSet::new();
    for (name, span) in items {
        if !seen.insert(name) {
            d.push(
                Diagnostic::error(
                    "duplicate-name",
                    Some(span.clone()),
                    format!("a second {what} named `{name}`"),
                )
                .with_expected(format!("unique {what} names")),
            );
        }
    }
}

/// Where an element's value is (for callers positioning their own checks).
pub fn span_of(el: &Element) -> Span {
    value_span(el)
}
