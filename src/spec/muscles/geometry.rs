//! The format-2 geometry of the muscle file, as written: wrapping surfaces (`<wrap_cylinder>`,
//! `<wrap_sphere>`, `<wrap_ellipsoid>`, `<wrap_torus>`, children of the root), moving points
//! (`<moving_point>` in a `<muscle>`, one function per axis) and path wraps (`<wrap>` in a
//! `<muscle>`), after the format contract (`/work/wt/FORMATS.md`; documented in
//! `schemas/muscles.xsd`).
//!
//! This module implements no equation of Thelen (2003); it is input plumbing. Units are SI
//! (m; angles rad); `rpy` is URDF's fixed-axis roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll).
//!
//! What is checked here (every fault positioned): dimensions positive and finite
//! (`out-of-range`, at the attribute), a torus's `inner_radius < outer_radius`, the quadrant's
//! spelling (`bad-value`), surface names unique (`duplicate-surface`) and each `<wrap>`'s surface
//! one of the file's (`unknown-surface`), a `range` of two whole numbers `1 <= first <= last <=`
//! the muscle's number of points (`bad-range`), a `method` only on an ellipsoid's wrap
//! (`method-not-ellipsoid`), a moving point with each of `<x>`, `<y>`, `<z>` once
//! (`missing-axis`, `duplicate-axis`), an axis without `coordinate` holding a `<constant>`
//! (`missing-coordinate`), OpenSim's obstacle-set surfaces refused by name
//! (`unsupported-surface`). Links and coordinates are resolved in `compile`, against the URDF.

use super::super::function::read_function_child;
use super::super::reader::{check_children, one_of, AttrReader, Spanned};
use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, Span};
use crate::geometry::function::Function;
use crate::geometry::wrap::Quadrant;
use crate::names::check_model_name;
use crate::spec::xml::Element;

/// The root elements that define a surface.
pub const SURFACE_ELEMENTS: &[&str] = &[
    "wrap_cylinder",
    "wrap_sphere",
    "wrap_ellipsoid",
    "wrap_torus",
];

/// OpenSim's obstacle-set surfaces (Garner & Pandy 2000), under the names a file might use:
/// refused by name (`unsupported-surface`), with the OpenSim class.
pub const OBSTACLE_ELEMENTS: &[(&str, &str)] = &[
    ("wrap_cylinder_obst", "WrapCylinderObst"),
    ("wrap_sphere_obst", "WrapSphereObst"),
    ("wrap_double_cylinder_obst", "WrapDoubleCylinderObst"),
];

/// Elements that exist only in format 2 (a format-1 file using one is `format-too-old`).
pub const FORMAT2_ROOT_ELEMENTS: &[&str] = &[
    "wrap_cylinder",
    "wrap_sphere",
    "wrap_ellipsoid",
    "wrap_torus",
    "wrap_cylinder_obst",
    "wrap_sphere_obst",
    "wrap_double_cylinder_obst",
];

/// The format-2 children of a `<muscle>`.
pub const FORMAT2_MUSCLE_ELEMENTS: &[&str] = &["moving_point", "wrap"];

/// A wrapping surface on a link, as written.
#[derive(Clone, Debug)]
pub struct SurfaceSpec {
    /// The element.
    pub span: Span,
    /// Unique among the file's surfaces.
    pub name: Spanned<String>,
    /// The URDF link it is fixed to.
    pub link: Spanned<String>,
    /// The surface frame's origin in the link frame, m (default 0).
    pub xyz: Option<Spanned<[f64; 3]>>,
    /// The surface frame's orientation in the link frame, URDF rpy, rad (default 0).
    pub rpy: Option<Spanned<[f64; 3]>>,
    /// Kind and dimensions.
    pub shape: ShapeSpec,
    /// The active part (default [`Quadrant::All`]).
    pub quadrant: Option<Spanned<Quadrant>>,
}

/// A surface's kind and dimensions (m), each checked positive and finite.
#[derive(Clone, Debug)]
pub enum ShapeSpec {
    /// Axis z of the surface frame, centred on its origin.
    Cylinder {
        radius: Spanned<f64>,
        /// Along z, centred on the origin.
        length: Spanned<f64>,
    },
    /// Centred on the origin.
    Sphere { radius: Spanned<f64> },
    /// Semi-axes along x, y, z of the surface frame.
    Ellipsoid { radii: Spanned<[f64; 3]> },
    /// About z of the surface frame: tube radius `inner_radius`, centre-line radius
    /// `outer_radius` (OpenSim's `WrapTorus` names).
    Torus {
        inner_radius: Spanned<f64>,
        outer_radius: Spanned<f64>,
    },
}

impl ShapeSpec {
    /// `cylinder`, `sphere`, `ellipsoid`, `torus`.
    pub fn kind(&self) -> &'static str {
        match self {
            ShapeSpec::Cylinder { .. } => "cylinder",
            ShapeSpec::Sphere { .. } => "sphere",
            ShapeSpec::Ellipsoid { .. } => "ellipsoid",
            ShapeSpec::Torus { .. } => "torus",
        }
    }
}

/// A path point whose x, y and z in its link frame are each a function of a coordinate.
#[derive(Clone, Debug)]
pub struct MovingSpec {
    /// x, y, z.
    pub axes: [AxisSpec; 3],
}

/// One axis of a moving point.
#[derive(Clone, Debug)]
pub struct AxisSpec {
    /// The `<x>`, `<y>` or `<z>` element.
    pub span: Span,
    /// The URDF joint whose coordinate the function takes (rad or m); `None` for a constant.
    pub coordinate: Option<Spanned<String>>,
    /// The position along the axis, m, as a function of the coordinate.
    pub function: Spanned<Function>,
}

/// OpenSim's `WrapEllipsoid` methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WrapMethod {
    /// `hybrid` (the default).
    Hybrid,
    /// `midpoint`.
    Midpoint,
    /// `axial`.
    Axial,
}

impl WrapMethod {
    /// The file's spelling.
    pub fn name(self) -> &'static str {
        match self {
            WrapMethod::Hybrid => "hybrid",
            WrapMethod::Midpoint => "midpoint",
            WrapMethod::Axial => "axial",
        }
    }
}

/// One path wrap of a muscle, in file order.
#[derive(Clone, Debug)]
pub struct WrapSpec {
    /// The element.
    pub span: Span,
    /// The surface's name.
    pub surface: Spanned<String>,
    /// 1-based first and last path point (OpenSim's `range`); `None` for the whole path.
    pub range: Option<Spanned<(u32, u32)>>,
    /// Ellipsoids only; `None` = hybrid.
    pub method: Option<Spanned<WrapMethod>>,
}

/// `<wrap_*>`: one surface; `None` when its name, link or a dimension is missing or bad.
pub fn read_surface(c: &Element, d: &mut Diagnostics) -> Option<SurfaceSpec> {
    let mut r = AttrReader::new(c);
    let name = r.required_string("name", d);
    if let Some(n) = &name {
        check_model_name("surface name", &n.value, &n.span, d);
    }
    let link = r.required_string("link", d);
    let xyz = r.vector3("xyz", d);
    let rpy = r.vector3("rpy", d);
    let quadrant = r.string("quadrant").and_then(|q| read_quadrant(&q, d));
    let mut known = vec!["name", "link", "xyz", "rpy", "quadrant"];
    let shape = match c.name.as_str() {
        "wrap_cylinder" => {
            known.extend(["radius", "length"]);
            let radius = positive(&mut r, "radius", d);
            let length = positive(&mut r, "length", d);
            Some(ShapeSpec::Cylinder {
                radius: radius?,
                length: length?,
            })
        }
        "wrap_sphere" => {
            known.push("radius");
            positive(&mut r, "radius", d).map(|radius| ShapeSpec::Sphere { radius })
        }
        "wrap_ellipsoid" => {
            known.push("radii");
            read_radii(c, &mut r, d).map(|radii| ShapeSpec::Ellipsoid { radii })
        }
        _ => {
            known.extend(["inner_radius", "outer_radius"]);
            read_torus(&mut r, d)
        }
    };
    r.finish(&known, d);
    check_children(c, &[], d);
    Some(SurfaceSpec {
        span: c.span.clone(),
        name: name?,
        link: link?,
        xyz,
        rpy,
        shape: shape?,
        quadrant,
    })
}

/// A torus's two radii: each positive, the tube's (`inner_radius`) below the centre line's.
fn read_torus(r: &mut AttrReader, d: &mut Diagnostics) -> Option<ShapeSpec> {
    let inner = positive(r, "inner_radius", d)?;
    let outer = positive(r, "outer_radius", d)?;
    if inner.value >= outer.value {
        d.push(
            Diagnostic::error(
                "out-of-range",
                Some(inner.span.clone()),
                format!(
                    "`inner_radius` {} is not below `outer_radius` {}",
                    inner.value, outer.value
                ),
            )
            .with_expected("inner_radius (the tube) < outer_radius (the centre line), in m"),
        );
        return None;
    }
    Some(ShapeSpec::Torus {
        inner_radius: inner,
        outer_radius: outer,
    })
}

/// An ellipsoid's `radii`: three positive numbers (m).
fn read_radii(c: &Element, r: &mut AttrReader, d: &mut Diagnostics) -> Option<Spanned<[f64; 3]>> {
    if c.attr("radii").is_none() {
        missing(c, "radii", d);
        return None;
    }
    let radii = r.vector3("radii", d)?;
    if radii.value.iter().all(|x| *x > 0.0) {
        return Some(radii);
    }
    d.push(
        Diagnostic::error(
            "out-of-range",
            Some(radii.span.clone()),
            format!("`radii` {:?} are not all positive", radii.value),
        )
        .with_expected("three positive semi-axes, in m"),
    );
    None
}

/// A required dimension, positive (m).
fn positive(r: &mut AttrReader, name: &str, d: &mut Diagnostics) -> Option<Spanned<f64>> {
    let v = r.required_number(name, d)?;
    if v.value > 0.0 {
        return Some(v);
    }
    d.push(
        Diagnostic::error(
            "out-of-range",
            Some(v.span.clone()),
            format!("`{name}` is {}, not positive", v.value),
        )
        .with_expected(format!("`{name}` > 0, in m")),
    );
    None
}

fn missing(el: &Element, attr: &str, d: &mut Diagnostics) {
    d.push(
        Diagnostic::error(
            "missing-attribute",
            Some(el.span.clone()),
            format!("`<{}>` has no `{attr}` attribute", el.name),
        )
        .with_expected(format!("`{attr}=\"...\"`")),
    );
}

const QUADRANTS: &[&str] = &["all", "x", "-x", "y", "-y", "z", "-z"];

/// `quadrant`: one of [`QUADRANTS`] (OpenSim's `+x` and capitals are not this format's).
fn read_quadrant(q: &Spanned<String>, d: &mut Diagnostics) -> Option<Spanned<Quadrant>> {
    let parsed = QUADRANTS
        .contains(&q.value.as_str())
        .then(|| Quadrant::parse(&q.value))
        .flatten();
    if let Some(value) = parsed {
        return Some(Spanned {
            value,
            span: q.span.clone(),
        });
    }
    let mut diag = Diagnostic::error(
        "bad-value",
        Some(q.span.clone()),
        format!("`quadrant` is `{}`", q.value),
    )
    .with_expected(one_of(QUADRANTS));
    if let Some(h) = did_you_mean(&q.value, QUADRANTS.iter().copied()) {
        diag = diag.with_hint(h);
    }
    d.push(diag);
    None
}

/// `unsupported-surface` for an obstacle-set element.
pub fn refuse_obstacle(c: &Element, d: &mut Diagnostics) {
    let class = OBSTACLE_ELEMENTS
        .iter()
        .find(|(n, _)| *n == c.name)
        .map_or("an obstacle set", |(_, k)| k);
    d.push(
        Diagnostic::error(
            "unsupported-surface",
            Some(c.name_span.clone()),
            format!(
                "`<{}>` (OpenSim's {class}, an obstacle-set surface) is not supported",
                c.name
            ),
        )
        .with_expected(one_of(SURFACE_ELEMENTS))
        .with_hint("obstacle-set wrapping (Garner & Pandy 2000) is not implemented: use the wrap surface of the same shape"),
    );
}

/// `<moving_point link>`: its three axes, each once.
pub fn read_moving(c: &Element, d: &mut Diagnostics) -> Option<MovingSpec> {
    check_children(c, &["x", "y", "z"], d);
    let mut axes: [Option<AxisSpec>; 3] = [None, None, None];
    let mut ok = true;
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        let mut found = c.children_named(name);
        match found.next() {
            Some(a) => match read_axis(a, d) {
                Some(axis) => axes[k] = Some(axis),
                None => ok = false,
            },
            None => {
                ok = false;
                d.push(
                    Diagnostic::error(
                        "missing-axis",
                        Some(c.span.clone()),
                        format!("`<moving_point>` has no `<{name}>`"),
                    )
                    .with_expected("`<x>`, `<y>` and `<z>`, each holding one function")
                    .with_hint("a fixed coordinate is `<z><constant value=\"...\"/></z>`"),
                );
            }
        }
        for extra in found {
            ok = false;
            d.push(
                Diagnostic::error(
                    "duplicate-axis",
                    Some(extra.name_span.clone()),
                    format!("`<moving_point>` has a second `<{name}>`"),
                )
                .with_expected(format!("one `<{name}>`")),
            );
        }
    }
    let [Some(x), Some(y), Some(z)] = axes else {
        return None;
    };
    ok.then_some(MovingSpec { axes: [x, y, z] })
}

/// `<x coordinate>`: its one function; a function of no coordinate must be a constant.
fn read_axis(a: &Element, d: &mut Diagnostics) -> Option<AxisSpec> {
    let mut r = AttrReader::new(a);
    let coordinate = r.string("coordinate");
    r.finish(&["coordinate"], d);
    let function = read_function_child(a, d)?;
    if coordinate.is_none() && !matches!(function.value, Function::Constant(_)) {
        d.push(
            Diagnostic::error(
                "missing-coordinate",
                Some(a.span.clone()),
                format!(
                    "`<{}>` holds a function that is not a constant but names no coordinate",
                    a.name
                ),
            )
            .with_expected("`coordinate=\"<joint>\"`, or a `<constant>`"),
        );
        return None;
    }
    Some(AxisSpec {
        span: a.span.clone(),
        coordinate,
        function,
    })
}

const METHODS: &[&str] = &["hybrid", "midpoint", "axial"];

/// `<wrap surface range method>` of a muscle with `points` path points.
pub fn read_wrap(c: &Element, points: usize, d: &mut Diagnostics) -> Option<WrapSpec> {
    let mut r = AttrReader::new(c);
    let surface = r.required_string("surface", d);
    let range = r.string("range").and_then(|s| read_range(&s, points, d));
    let method = r.string("method").and_then(|m| {
        let value = match m.value.as_str() {
            "hybrid" => WrapMethod::Hybrid,
            "midpoint" => WrapMethod::Midpoint,
            "axial" => WrapMethod::Axial,
            other => {
                d.push(
                    Diagnostic::error(
                        "bad-value",
                        Some(m.span.clone()),
                        format!("`method` is `{other}`"),
                    )
                    .with_expected(one_of(METHODS)),
                );
                return None;
            }
        };
        Some(Spanned {
            value,
            span: m.span,
        })
    });
    r.finish(&["surface", "range", "method"], d);
    check_children(c, &[], d);
    Some(WrapSpec {
        span: c.span.clone(),
        surface: surface?,
        range,
        method,
    })
}

/// `range="first last"`: whole numbers, 1 <= first <= last <= points.
fn read_range(
    s: &Spanned<String>,
    points: usize,
    d: &mut Diagnostics,
) -> Option<Spanned<(u32, u32)>> {
    let nums: Vec<Option<u32>> = s
        .value
        .split_whitespace()
        .map(|t| t.parse::<u32>().ok())
        .collect();
    if let [Some(a), Some(b)] = nums[..] {
        if a >= 1 && a <= b && (b as usize) <= points {
            return Some(Spanned {
                value: (a, b),
                span: s.span.clone(),
            });
        }
    }
    d.push(
        Diagnostic::error(
            "bad-range",
            Some(s.span.clone()),
            format!("`range` is `{}` on a path of {points} points", s.value),
        )
        .with_expected(format!(
            "two whole numbers `first last` with 1 <= first <= last <= {points} (1-based point indices)"
        ))
        .with_hint("leave `range` out to wrap the whole path"),
    );
    None
}

/// Surface names unique (`duplicate-surface`); every wrap names a surface
/// (`unknown-surface`), with `method` only on an ellipsoid's (`method-not-ellipsoid`).
pub fn check_wraps<'a>(
    root: &Element,
    surfaces: &[SurfaceSpec],
    wraps: impl Iterator<Item = (&'a str, &'a WrapSpec)>,
    d: &mut Diagnostics,
) {
    // Every surface element's name, also of one refused for a bad dimension (reported there):
    // a wrap naming it is not an unknown surface.
    let written: Vec<&str> = root
        .children
        .iter()
        .filter(|c| SURFACE_ELEMENTS.contains(&c.name.as_str()))
        .filter_map(|c| c.attr("name").map(|a| a.value.as_str()))
        .collect();
    for (i, s) in surfaces.iter().enumerate() {
        if let Some(prev) = surfaces[..i].iter().find(|p| p.name.value == s.name.value) {
            d.push(
                Diagnostic::error(
                    "duplicate-surface",
                    Some(s.name.span.clone()),
                    format!(
                        "surface `{}` is defined twice (first at line {})",
                        s.name.value, prev.name.span.line
                    ),
                )
                .with_expected("unique surface names"),
            );
        }
    }
    let names: Vec<&str> = surfaces.iter().map(|s| s.name.value.as_str()).collect();
    for (muscle, w) in wraps {
        let Some(s) = surfaces.iter().find(|s| s.name.value == w.surface.value) else {
            if written.contains(&w.surface.value.as_str()) {
                continue;
            }
            let mut diag = Diagnostic::error(
                "unknown-surface",
                Some(w.surface.span.clone()),
                format!(
                    "muscle `{muscle}` wraps over surface `{}`, which the file does not define",
                    w.surface.value
                ),
            )
            .with_expected(if names.is_empty() {
                "a `<wrap_cylinder>`, `<wrap_sphere>`, ... of that name".to_string()
            } else {
                one_of(&names)
            });
            if let Some(h) = did_you_mean(&w.surface.value, names.iter().copied()) {
                diag = diag.with_hint(h);
            }
            d.push(diag);
            continue;
        };
        if let (Some(m), false) = (&w.method, matches!(s.shape, ShapeSpec::Ellipsoid { .. })) {
            d.push(
                Diagnostic::error(
                    "method-not-ellipsoid",
                    Some(m.span.clone()),
                    format!(
                        "`method` is for ellipsoids; surface `{}` is a {}",
                        s.name.value,
                        s.shape.kind()
                    ),
                )
                .with_expected("no `method` on a cylinder's, sphere's or torus's wrap"),
            );
        }
    }
}

/// `<moving_point link>`: its link and three axes (`xyz` zero, at the element).
pub fn read_moving_point(c: &Element, d: &mut Diagnostics) -> Option<super::PointSpec> {
    let mut r = AttrReader::new(c);
    let link = r.required_string("link", d);
    r.finish(&["link"], d);
    let moving = read_moving(c, d);
    Some(super::PointSpec {
        span: c.span.clone(),
        link: link?,
        xyz: Spanned {
            value: [0.0; 3],
            span: c.span.clone(),
        },
        condition: None,
        moving: Some(moving?),
    })
}

/// `format-too-old` at every format-2 element of a format-1 file.
pub fn check_format1(root: &Element, d: &mut Diagnostics) {
    let muscle_children = root
        .children_named("muscle")
        .flat_map(|m| m.children.iter())
        .filter(|c| FORMAT2_MUSCLE_ELEMENTS.contains(&c.name.as_str()));
    let root_children = root
        .children
        .iter()
        .filter(|c| FORMAT2_ROOT_ELEMENTS.contains(&c.name.as_str()));
    let mut found: Vec<&Element> = root_children.chain(muscle_children).collect();
    found.sort_by_key(|c| c.span.offset);
    for c in found {
        d.push(super::too_old(
            c.name_span.clone(),
            &format!("`<{}>`", c.name),
        ));
    }
}
