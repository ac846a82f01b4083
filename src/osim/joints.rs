//! Bodies, offset frames, joints with their coordinates and spatial transforms, and
//! coordinate coupler constraints of an OpenSim 4 model.
//!
//! Every joint kind is read into one form, the CustomJoint's six [`TransformAxis`] (three
//! rotations, then three translations, as OpenSim's `SpatialTransform`), so the importer has a
//! single case: a PinJoint is a rotation about z of its coordinate, a SliderJoint a translation
//! along x, Universal rotations about x then y, Ball and Gimbal about x, y, z (body-fixed),
//! Planar a rotation about z and translations along x and y, Free three rotations and three
//! translations. Ellipsoid, Scapulothoracic and ConstantCurvature joints are refused by name
//! (`unsupported-joint`): their motion is no chain of axes.

use super::function::{self, FunctionSpec, OsimFunction};
use super::text::{
    child_flag, child_number, child_numbers, child_text, last_segment, object_name, objects,
    required, value_span,
};
use crate::diagnostics::{Diagnostic, Diagnostics, Span};
use crate::geometry::function::Function;
use crate::spec::xml::Element;

/// A body: mass (kg), mass centre in the body frame (m), inertia about the mass centre in
/// the body frame, OpenSim's order `Ixx Iyy Izz Ixy Ixz Iyz` (kg m^2).
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    pub name: String,
    pub span: Span,
    pub mass: f64,
    pub mass_center: [f64; 3],
    pub inertia: [f64; 6],
}

/// A frame fixed in a body (`ground` for the ground): translation (m) and OpenSim's
/// body-fixed X-Y-Z orientation (rad) of the frame in the body.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub body: String,
    pub span: Span,
    pub translation: [f64; 3],
    pub orientation: [f64; 3],
}

/// Whether a coordinate turns or slides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    Rotational,
    Translational,
}

/// A generalised coordinate (rad or m).
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinate {
    pub name: String,
    pub span: Span,
    pub default_value: f64,
    pub range: [f64; 2],
    pub clamped: bool,
    pub locked: bool,
}

/// One axis of a spatial transform: `rotation1..3`, `translation1..3`.
#[derive(Clone, Debug, PartialEq)]
pub struct TransformAxis {
    pub name: String,
    pub span: Span,
    pub motion: Motion,
    /// Unit axis in the joint's frame (rotations body-fixed in order, translations in the
    /// parent offset frame).
    pub axis: [f64; 3],
    /// The coordinates it is a function of (none, or one: several are refused).
    pub coordinate: Option<String>,
    pub function: OsimFunction,
}

/// The OpenSim joint kinds read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Weld,
    Pin,
    Slider,
    Universal,
    Ball,
    Gimbal,
    Planar,
    Free,
    Custom,
}

/// Joint element names read, with their kind.
pub const JOINTS: &[(&str, JointKind)] = &[
    ("WeldJoint", JointKind::Weld),
    ("PinJoint", JointKind::Pin),
    ("SliderJoint", JointKind::Slider),
    ("UniversalJoint", JointKind::Universal),
    ("BallJoint", JointKind::Ball),
    ("GimbalJoint", JointKind::Gimbal),
    ("PlanarJoint", JointKind::Planar),
    ("FreeJoint", JointKind::Free),
    ("CustomJoint", JointKind::Custom),
];

/// Joint kinds OpenSim has that are refused.
pub const REFUSED_JOINTS: &[&str] = &[
    "EllipsoidJoint",
    "ScapulothoracicJoint",
    "ConstantCurvatureJoint",
];

#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub span: Span,
    pub kind: JointKind,
    /// The element name (`CustomJoint`).
    pub class: String,
    pub parent: Frame,
    pub child: Frame,
    pub coordinates: Vec<Coordinate>,
    /// Rotations first, then translations (empty for a WeldJoint).
    pub axes: Vec<TransformAxis>,
}

/// `dependent = scale_factor * f(independent)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Coupler {
    pub name: String,
    pub span: Span,
    pub independent: String,
    pub dependent: String,
    pub function: OsimFunction,
    pub enforced: bool,
}

/// A constraint other than a coordinate coupler: reported as dropped.
#[derive(Clone, Debug, PartialEq)]
pub struct OtherConstraint {
    pub name: String,
    pub class: String,
    pub span: Span,
}

/// Read `<BodySet>`.
pub fn read_bodies(model: &Element, d: &mut Diagnostics) -> Vec<Body> {
    let mut out = Vec::new();
    for b in objects(model, "BodySet") {
        if b.name != "Body" {
            continue;
        }
        let Some(name) = object_name(b, d) else {
            continue;
        };
        // A bad number is reported and read as 0, so that the body still exists for the
        // joints and paths naming it (one diagnostic, not a cascade).
        let mass = child_number(b, "mass", 0.0, d).unwrap_or(0.0);
        let mass_center = child_numbers(b, "mass_center", [0.0; 3], d).unwrap_or([0.0; 3]);
        let inertia = child_numbers(b, "inertia", [0.0; 6], d).unwrap_or([0.0; 6]);
        {
            if mass < 0.0 {
                d.push(
                    Diagnostic::error(
                        "bad-number",
                        b.child("mass").map(value_span),
                        format!("body `{name}` has mass {mass} kg"),
                    )
                    .with_expected("a mass >= 0 kg"),
                );
            }
            out.push(Body {
                name,
                span: b.span.clone(),
                mass,
                mass_center,
                inertia,
            });
        }
    }
    out
}

/// A socket's target frame: one of the joint's own offset frames by name, else a path to a
/// body or the ground (identity offset).
fn resolve_frame(
    socket: &Element,
    frames: &[(String, Frame)],
    bodies: &[Body],
    d: &mut Diagnostics,
) -> Option<Frame> {
    let target = socket.text.trim();
    let leaf = last_segment(target);
    if let Some((_, f)) = frames.iter().find(|(n, _)| n == leaf) {
        return Some(f.clone());
    }
    body_frame(target, &value_span(socket), bodies, d)
}

/// The body a frame path names, at identity (`/bodyset/tibia_r`, `/ground`, `ground`).
pub fn body_frame(path: &str, span: &Span, bodies: &[Body], d: &mut Diagnostics) -> Option<Frame> {
    let leaf = last_segment(path);
    let known = leaf == "ground" || bodies.iter().any(|b| b.name == leaf);
    let shaped = path.starts_with("/bodyset/") || path == "/ground" || !path.contains('/');
    if known && shaped {
        return Some(Frame {
            body: leaf.to_string(),
            span: span.clone(),
            translation: [0.0; 3],
            orientation: [0.0; 3],
        });
    }
    let mut diag = Diagnostic::error(
        "unknown-frame",
        Some(span.clone()),
        format!("`{path}` names no body, ground or offset frame of this joint"),
    )
    .with_expected("`/bodyset/<body>`, `/ground` or the name of a frame in `<frames>`");
    if let Some(h) = crate::diagnostics::did_you_mean(leaf, bodies.iter().map(|b| b.name.as_str()))
    {
        diag = diag.with_hint(h);
    }
    d.push(diag);
    None
}

/// A `PhysicalOffsetFrame` of a joint's `<frames>`.
fn read_offset_frame(f: &Element, bodies: &[Body], d: &mut Diagnostics) -> Option<(String, Frame)> {
    let name = object_name(f, d)?;
    let parent = required(f, "socket_parent", d)?;
    let base = body_frame(parent.text.trim(), &value_span(parent), bodies, d)?;
    let translation = child_numbers(f, "translation", [0.0; 3], d)?;
    let orientation = child_numbers(f, "orientation", [0.0; 3], d)?;
    Some((
        name,
        Frame {
            span: f.span.clone(),
            translation,
            orientation,
            ..base
        },
    ))
}

fn read_coordinate(c: &Element, d: &mut Diagnostics) -> Option<Coordinate> {
    let name = object_name(c, d)?;
    let default_value = child_number(c, "default_value", 0.0, d)?;
    let range = child_numbers(c, "range", [-std::f64::consts::PI, std::f64::consts::PI], d)?;
    if range[0] > range[1] {
        d.push(
            Diagnostic::error(
                "range-order",
                c.child("range").map(value_span),
                format!("coordinate `{name}` has range {} > {}", range[0], range[1]),
            )
            .with_expected("min <= max"),
        );
        return None;
    }
    Some(Coordinate {
        name,
        span: c.span.clone(),
        default_value,
        range,
        clamped: child_flag(c, "clamped", true, d)?,
        locked: child_flag(c, "locked", false, d)?,
    })
}

/// Read `<JointSet>`; refused kinds are `unsupported-joint` at their element.
pub fn read_joints(model: &Element, bodies: &[Body], d: &mut Diagnostics) -> Vec<Joint> {
    let mut out = Vec::new();
    for j in objects(model, "JointSet") {
        let Some(&(_, kind)) = JOINTS.iter().find(|(n, _)| *n == j.name) else {
            d.push(refused_joint(j));
            continue;
        };
        if let Some(joint) = read_joint(j, kind, bodies, d) {
            out.push(joint);
        }
    }
    out
}

fn refused_joint(j: &Element) -> Diagnostic {
    let what = if REFUSED_JOINTS.contains(&j.name.as_str()) {
        format!(
            "`{}` is not supported: its motion is no chain of axes",
            j.name
        )
    } else {
        format!("`<{}>` is no joint kind musclesim reads", j.name)
    };
    let kinds: Vec<&str> = JOINTS.iter().map(|(n, _)| *n).collect();
    Diagnostic::error("unsupported-joint", Some(j.name_span.clone()), what)
        .with_expected(format!("one of {}", kinds.join(", ")))
        .with_hint("replace it by a CustomJoint in OpenSim, then import")
}

fn read_joint(j: &Element, kind: JointKind, bodies: &[Body], d: &mut Diagnostics) -> Option<Joint> {
    let name = object_name(j, d)?;
    let frames: Vec<(String, Frame)> = j
        .child("frames")
        .into_iter()
        .flat_map(|f| f.children.iter())
        .filter(|f| f.name == "PhysicalOffsetFrame")
        .filter_map(|f| read_offset_frame(f, bodies, d))
        .collect();
    let parent = resolve_frame(required(j, "socket_parent_frame", d)?, &frames, bodies, d);
    let child = resolve_frame(required(j, "socket_child_frame", d)?, &frames, bodies, d);
    let coordinates: Vec<Coordinate> = j
        .child("coordinates")
        .into_iter()
        .flat_map(|c| c.children_named("Coordinate"))
        .filter_map(|c| read_coordinate(c, d))
        .collect();
    let axes = match kind {
        JointKind::Custom => read_spatial_transform(j, &coordinates, d)?,
        _ => standard_axes(j, kind, &coordinates, d)?,
    };
    Some(Joint {
        name,
        span: j.span.clone(),
        kind,
        class: j.name.clone(),
        parent: parent?,
        child: child?,
        coordinates,
        axes,
    })
}

/// The axes of a joint with a fixed layout, each the identity of its coordinate.
fn standard_axes(
    j: &Element,
    kind: JointKind,
    coordinates: &[Coordinate],
    d: &mut Diagnostics,
) -> Option<Vec<TransformAxis>> {
    use Motion::{Rotational as R, Translational as T};
    const X: [f64; 3] = [1.0, 0.0, 0.0];
    const Y: [f64; 3] = [0.0, 1.0, 0.0];
    const Z: [f64; 3] = [0.0, 0.0, 1.0];
    let layout: &[(Motion, [f64; 3])] = match kind {
        JointKind::Weld => &[],
        JointKind::Pin => &[(R, Z)],
        JointKind::Slider => &[(T, X)],
        JointKind::Universal => &[(R, X), (R, Y)],
        JointKind::Ball | JointKind::Gimbal => &[(R, X), (R, Y), (R, Z)],
        JointKind::Planar => &[(R, Z), (T, X), (T, Y)],
        JointKind::Free | JointKind::Custom => &[(R, X), (R, Y), (R, Z), (T, X), (T, Y), (T, Z)],
    };
    if coordinates.len() != layout.len() {
        d.push(
            Diagnostic::error(
                "coordinate-count",
                Some(j.span.clone()),
                format!("`{}` has {} coordinate(s)", j.name, coordinates.len()),
            )
            .with_expected(format!("{} coordinate(s)", layout.len())),
        );
        return None;
    }
    let identity = Function::linear(1.0, 0.0).ok()?;
    let mut out = Vec::new();
    let (mut r, mut t) = (0, 0);
    for ((motion, axis), c) in layout.iter().zip(coordinates) {
        let name = match motion {
            R => {
                r += 1;
                format!("rotation{r}")
            }
            T => {
                t += 1;
                format!("translation{t}")
            }
        };
        out.push(TransformAxis {
            name,
            span: c.span.clone(),
            motion: *motion,
            axis: *axis,
            coordinate: Some(c.name.clone()),
            function: OsimFunction {
                spec: FunctionSpec::Linear {
                    slope: 1.0,
                    intercept: 0.0,
                },
                function: identity.clone(),
                span: c.span.clone(),
            },
        });
    }
    Some(out)
}

const AXES: [(&str, Motion); 6] = [
    ("rotation1", Motion::Rotational),
    ("rotation2", Motion::Rotational),
    ("rotation3", Motion::Rotational),
    ("translation1", Motion::Translational),
    ("translation2", Motion::Translational),
    ("translation3", Motion::Translational),
];

fn read_spatial_transform(
    j: &Element,
    coordinates: &[Coordinate],
    d: &mut Diagnostics,
) -> Option<Vec<TransformAxis>> {
    let st = required(j, "SpatialTransform", d)?;
    let mut out = Vec::new();
    for (name, motion) in AXES {
        let Some(ta) = st
            .children_named("TransformAxis")
            .find(|t| t.attr("name").is_some_and(|a| a.value == name))
        else {
            continue;
        };
        out.extend(read_transform_axis(ta, name, motion, coordinates, d));
    }
    Some(out)
}

fn read_transform_axis(
    ta: &Element,
    name: &str,
    motion: Motion,
    coordinates: &[Coordinate],
    d: &mut Diagnostics,
) -> Option<TransformAxis> {
    let names: Vec<&str> = child_text(ta, "coordinates").split_whitespace().collect();
    if names.len() > 1 {
        d.push(
            Diagnostic::error(
                "unsupported-function",
                ta.child("coordinates").map(value_span),
                format!("`{name}` is a function of {} coordinates", names.len()),
            )
            .with_expected("a function of at most one coordinate"),
        );
        return None;
    }
    let coordinate = names.first().map(|s| s.to_string());
    if let Some(c) = &coordinate {
        if !coordinates.iter().any(|x| &x.name == c) {
            d.push(unknown_coordinate(
                c,
                ta.child("coordinates").map(value_span),
                coordinates.iter().map(|x| x.name.as_str()),
            ));
            return None;
        }
    }
    let axis = unit_axis(ta, d)?;
    let function = match ta
        .children
        .iter()
        .find(|c| c.name != "coordinates" && c.name != "axis")
    {
        Some(f) => function::read(f, d)?,
        None => OsimFunction {
            spec: FunctionSpec::Constant(0.0),
            function: Function::constant(0.0).ok()?,
            span: ta.span.clone(),
        },
    };
    Some(TransformAxis {
        name: name.to_string(),
        span: ta.span.clone(),
        motion,
        axis,
        coordinate,
        function,
    })
}

fn unit_axis(ta: &Element, d: &mut Diagnostics) -> Option<[f64; 3]> {
    let a = child_numbers(ta, "axis", [0.0; 3], d)?;
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if n == 0.0 || !n.is_finite() {
        d.push(
            Diagnostic::error(
                "bad-axis",
                ta.child("axis").map(value_span).or(Some(ta.span.clone())),
                "a transform axis of zero length",
            )
            .with_expected("a non-zero axis"),
        );
        return None;
    }
    Some([a[0] / n, a[1] / n, a[2] / n])
}

/// `unknown-coordinate` naming the candidates.
pub fn unknown_coordinate<'a>(
    name: &str,
    span: Option<Span>,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Diagnostic {
    let mut diag = Diagnostic::error(
        "unknown-coordinate",
        span,
        format!("no coordinate `{name}` in the model"),
    )
    .with_expected("the name of a coordinate of a joint");
    if let Some(h) = crate::diagnostics::did_you_mean(name, candidates) {
        diag = diag.with_hint(h);
    }
    diag
}

/// Read `<ConstraintSet>`: couplers, and the rest for the report.
pub fn read_constraints(
    model: &Element,
    d: &mut Diagnostics,
) -> (Vec<Coupler>, Vec<OtherConstraint>) {
    let mut couplers = Vec::new();
    let mut others = Vec::new();
    for c in objects(model, "ConstraintSet") {
        let Some(name) = object_name(c, d) else {
            continue;
        };
        if c.name != "CoordinateCouplerConstraint" {
            others.push(OtherConstraint {
                name,
                class: c.name.clone(),
                span: c.span.clone(),
            });
            continue;
        }
        couplers.extend(read_coupler(c, name, d));
    }
    (couplers, others)
}

fn read_coupler(c: &Element, name: String, d: &mut Diagnostics) -> Option<Coupler> {
    let independent = child_text(c, "independent_coordinate_names");
    if independent.split_whitespace().count() != 1 {
        d.push(
            Diagnostic::error(
                "unsupported-function",
                c.child("independent_coordinate_names")
                    .map(value_span)
                    .or(Some(c.span.clone())),
                format!(
                    "coupler `{name}` has {} independent coordinates",
                    independent.split_whitespace().count()
                ),
            )
            .with_expected("exactly one independent coordinate"),
        );
        return None;
    }
    let mut f = function::read_in(required(c, "coupled_coordinates_function", d)?, d)?;
    let scale = child_number(c, "scale_factor", 1.0, d)?;
    if scale != 1.0 {
        let spec = FunctionSpec::Multiplier {
            scale,
            inner: Box::new(f.spec.clone()),
        };
        f.function = Function::multiplier(scale, f.function).ok()?;
        f.spec = spec;
    }
    Some(Coupler {
        name,
        span: c.span.clone(),
        independent: independent.trim().to_string(),
        dependent: child_text(c, "dependent_coordinate_name").to_string(),
        function: f,
        enforced: child_flag(c, "isEnforced", true, d)?,
    })
}
