//! The `.osim` text of a compiled model: OpenSim 4's document layout (`Version` 40000, the
//! element names and order OpenSim 4.6 writes), with only the properties musclesim has; every
//! other property takes OpenSim's default when it loads the file.
//!
//! Frames: a joint's parent offset frame is the URDF joint origin, with its rotation as
//! OpenSim's body-fixed X-Y-Z angles (R = Rx(a) Ry(b) Rz(c), [`body_xyz`]); a wrap surface's
//! `xyz_body_rotation` is the same convention. Inertias are about the mass centre in the link
//! frame, `Ixx Iyy Izz Ixy Ixz Iyz` (the tensor's entries, as URDF's named attributes).

use std::fmt::Write as _;

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use super::Provenance;
use crate::dynamics::{Body, JointKind};
use crate::geometry::function::Function;
use crate::geometry::wrap::ellipsoid::Method;
use crate::geometry::wrap::{Quadrant, Surface};
use crate::model::Model;
use crate::muscle::TendonModel;
use crate::path::{LinkWrap, PathPoint};

/// The opening comment's contents.
pub struct Header<'a> {
    pub provenance: &'a Provenance,
    pub notes: &'a [String],
}

/// The weld joint that fixes a root link not called `ground` to OpenSim's ground.
pub fn root_weld_name(root: &str) -> String {
    format!("{root}_ground")
}

/// A number in Rust's shortest form that parses back to the same `f64`.
fn num(v: f64) -> String {
    // -0 prints as 0: the same value, and the same bytes whatever the sign of a zero.
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:?}")
    }
}

fn nums(v: &[f64]) -> String {
    v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(" ")
}

fn vec3(v: &Vector3<f64>) -> String {
    nums(&[v.x, v.y, v.z])
}

/// Text escaped for XML element content and attributes (the one escape, `spec::xml`).
fn esc(s: &str) -> String {
    crate::spec::xml::escape(s)
}

/// OpenSim's body-fixed X-Y-Z angles (a, b, c) of R = Rx(a) Ry(b) Rz(c): R\[0,2\] = sin b,
/// R\[1,2\] = -sin a cos b, R\[2,2\] = cos a cos b, R\[0,1\] = -cos b sin c, R\[0,0\] = cos b cos c.
/// At gimbal lock (cos b = 0, where those four entries are round-off) only a ± c is defined:
/// c = 0 and a from R\[2,1\] = sin a, R\[1,1\] = cos a, which hold for b = +pi/2 and -pi/2 alike.
pub fn body_xyz(q: &UnitQuaternion<f64>) -> [f64; 3] {
    let r: Rotation3<f64> = q.to_rotation_matrix();
    let m = r.matrix();
    let cb = m[(0, 0)].hypot(m[(0, 1)]);
    let b = m[(0, 2)].atan2(cb);
    if cb < 1e-9 {
        return [m[(2, 1)].atan2(m[(1, 1)]), b, 0.0];
    }
    let a = (-m[(1, 2)]).atan2(m[(2, 2)]);
    let c = (-m[(0, 1)]).atan2(m[(0, 0)]);
    [a, b, c]
}

/// The OpenSim path of a link's frame.
fn frame_path(model: &Model, body: usize) -> String {
    let name = &model.tree.bodies()[body].name;
    if body == 0 && name == "ground" {
        "/ground".into()
    } else {
        format!("/bodyset/{}", esc(name))
    }
}

/// The OpenSim path of the coordinate of tree joint `j` (its joint and coordinate share the
/// URDF joint's name).
fn coordinate_path(model: &Model, j: usize) -> String {
    let n = esc(&model.tree.coordinate_names()[j]);
    format!("/jointset/{n}/{n}")
}

/// A line at `depth` tabs.
fn line(out: &mut String, depth: usize, text: &str) {
    for _ in 0..depth {
        out.push('\t');
    }
    out.push_str(text);
    out.push('\n');
}

/// A function element named `tag` (OpenSim's class name) with an optional `name`.
pub fn function_xml(out: &mut String, depth: usize, f: &Function, name: Option<&str>) {
    let open = |class: &str| match name {
        Some(n) => format!("<{class} name=\"{n}\">"),
        None => format!("<{class}>"),
    };
    let knots = |out: &mut String, class: &str, x: &[f64], y: &[f64]| {
        line(out, depth, &open(class));
        line(out, depth + 1, &format!("<x>{}</x>", nums(x)));
        line(out, depth + 1, &format!("<y>{}</y>", nums(y)));
        line(out, depth, &format!("</{class}>"));
    };
    match f {
        Function::Constant(v) => {
            line(out, depth, &open("Constant"));
            line(out, depth + 1, &format!("<value>{}</value>", num(*v)));
            line(out, depth, "</Constant>");
        }
        Function::Linear { slope, intercept } => {
            line(out, depth, &open("LinearFunction"));
            line(
                out,
                depth + 1,
                &format!(
                    "<coefficients>{}</coefficients>",
                    nums(&[*slope, *intercept])
                ),
            );
            line(out, depth, "</LinearFunction>");
        }
        Function::PiecewiseLinear(p) => {
            let (x, y) = p.knots();
            knots(out, "PiecewiseLinearFunction", x, y);
        }
        Function::SimmSpline(s) => {
            let (x, y) = s.knots();
            knots(out, "SimmSpline", x, y);
        }
        Function::NaturalCubicSpline(s) => {
            let (x, y) = s.knots();
            knots(out, "NaturalCubicSpline", x, y);
        }
        Function::Polynomial { coefficients } => {
            line(out, depth, &open("PolynomialFunction"));
            line(
                out,
                depth + 1,
                &format!("<coefficients>{}</coefficients>", nums(coefficients)),
            );
            line(out, depth, "</PolynomialFunction>");
        }
        Function::Multiplier { scale, inner } => {
            line(out, depth, &open("MultiplierFunction"));
            line(out, depth + 1, "<function>");
            function_xml(out, depth + 2, inner, None);
            line(out, depth + 1, "</function>");
            line(out, depth + 1, &format!("<scale>{}</scale>", num(*scale)));
            line(out, depth, "</MultiplierFunction>");
        }
    }
}

/// The whole document.
pub fn write(model: &Model, header: &Header) -> String {
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n");
    out.push_str(&opening_comment(header));
    line(&mut out, 0, "<OpenSimDocument Version=\"40000\">");
    line(
        &mut out,
        1,
        &format!("<Model name=\"{}\">", esc(&model.name)),
    );
    let root = &model.tree.bodies()[0];
    let root_is_ground = root.name == "ground";
    line(&mut out, 2, "<Ground name=\"ground\">");
    let ground_wraps = if root_is_ground {
        surfaces_on(model, 0)
    } else {
        Vec::new()
    };
    wrap_object_set(&mut out, 3, &ground_wraps);
    line(&mut out, 2, "</Ground>");
    line(
        &mut out,
        2,
        &format!("<gravity>{}</gravity>", vec3(&model.gravity)),
    );
    line(&mut out, 2, "<length_units>meters</length_units>");
    line(&mut out, 2, "<force_units>N</force_units>");
    bodies(&mut out, model, root_is_ground);
    joints(&mut out, model, root_is_ground);
    constraints(&mut out, model);
    forces(&mut out, model);
    line(&mut out, 1, "</Model>");
    line(&mut out, 0, "</OpenSimDocument>");
    out
}

fn opening_comment(h: &Header) -> String {
    let mut lines = vec![format!(
        "Written by musclesim {} (`musclesim export`).",
        env!("CARGO_PKG_VERSION")
    )];
    for (role, name, sha) in &h.provenance.sources {
        lines.push(format!("  {role:<8}{name}  sha256 {sha}"));
    }
    if h.provenance.overrides.is_empty() {
        lines.push("Command-line overrides: none.".into());
    } else {
        lines.push(format!(
            "Command-line overrides (applied): {}.",
            h.provenance.overrides.join(", ")
        ));
    }
    lines.extend(h.notes.iter().cloned());
    let mut out = String::from("<!--\n");
    for l in lines {
        let mut t = l;
        while t.contains("--") {
            t = t.replace("--", "- -");
        }
        let _ = writeln!(out, "  {}", t.trim_end().trim_end_matches('-'));
    }
    out.push_str("-->\n");
    out
}

/// The distinct surfaces (by name, first use) on `body`, over every muscle's wraps.
fn surfaces_on(model: &Model, body: usize) -> Vec<&LinkWrap> {
    let mut out: Vec<&LinkWrap> = Vec::new();
    for w in model.muscles.iter().flat_map(|u| u.path.wraps.iter()) {
        if w.body == body && !out.iter().any(|x| x.name == w.name) {
            out.push(w);
        }
    }
    out
}

fn quadrant(q: &Quadrant) -> String {
    match q {
        Quadrant::All => "all".into(),
        Quadrant::Half { axis, positive } => {
            format!(
                "{}{}",
                if *positive { "" } else { "-" },
                ["x", "y", "z"][*axis]
            )
        }
    }
}

fn wrap_object_set(out: &mut String, depth: usize, wraps: &[&LinkWrap]) {
    line(out, depth, "<WrapObjectSet name=\"wrapobjectset\">");
    if wraps.is_empty() {
        line(out, depth + 1, "<objects />");
    } else {
        line(out, depth + 1, "<objects>");
        for w in wraps {
            wrap_object(out, depth + 2, w);
        }
        line(out, depth + 1, "</objects>");
    }
    line(out, depth + 1, "<groups />");
    line(out, depth, "</WrapObjectSet>");
}

fn wrap_object(out: &mut String, depth: usize, w: &LinkWrap) {
    let (class, dims, q): (&str, Vec<String>, Quadrant) = match &w.surface {
        Surface::Cylinder(c) => (
            "WrapCylinder",
            vec![
                format!("<radius>{}</radius>", num(c.radius)),
                format!("<length>{}</length>", num(c.length)),
            ],
            c.quadrant,
        ),
        Surface::Sphere(s) => (
            "WrapSphere",
            vec![format!("<radius>{}</radius>", num(s.radius))],
            s.quadrant,
        ),
        Surface::Ellipsoid(e) => (
            "WrapEllipsoid",
            vec![format!("<dimensions>{}</dimensions>", vec3(&e.radii))],
            e.quadrant,
        ),
        Surface::Torus {
            inner_radius,
            outer_radius,
            quadrant,
        } => (
            "WrapTorus",
            vec![
                format!("<inner_radius>{}</inner_radius>", num(*inner_radius)),
                format!("<outer_radius>{}</outer_radius>", num(*outer_radius)),
            ],
            *quadrant,
        ),
    };
    line(out, depth, &format!("<{class} name=\"{}\">", esc(&w.name)));
    line(out, depth + 1, "<active>true</active>");
    line(
        out,
        depth + 1,
        &format!(
            "<xyz_body_rotation>{}</xyz_body_rotation>",
            nums(&body_xyz(&w.pose.rotation))
        ),
    );
    line(
        out,
        depth + 1,
        &format!(
            "<translation>{}</translation>",
            vec3(&w.pose.translation.vector)
        ),
    );
    line(
        out,
        depth + 1,
        &format!("<quadrant>{}</quadrant>", quadrant(&q)),
    );
    for d in dims {
        line(out, depth + 1, &d);
    }
    line(out, depth, &format!("</{class}>"));
}

fn inertia(m: &Matrix3<f64>) -> String {
    nums(&[
        m[(0, 0)],
        m[(1, 1)],
        m[(2, 2)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 2)],
    ])
}

fn bodies(out: &mut String, model: &Model, root_is_ground: bool) {
    line(out, 2, "<BodySet name=\"bodyset\">");
    line(out, 3, "<objects>");
    for (i, b) in model.tree.bodies().iter().enumerate() {
        if i == 0 && root_is_ground {
            continue;
        }
        line(out, 4, &format!("<Body name=\"{}\">", esc(&b.name)));
        wrap_object_set(out, 5, &surfaces_on(model, i));
        line(out, 5, &format!("<mass>{}</mass>", num(b.mass)));
        line(
            out,
            5,
            &format!("<mass_center>{}</mass_center>", vec3(&b.com)),
        );
        line(
            out,
            5,
            &format!("<inertia>{}</inertia>", inertia(&b.inertia_com)),
        );
        line(out, 4, "</Body>");
    }
    line(out, 3, "</objects>");
    line(out, 3, "<groups />");
    line(out, 2, "</BodySet>");
}

/// Two unit vectors completing `a` (unit) to a right-handed orthonormal basis.
fn complement(a: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let e = [Vector3::x(), Vector3::y(), Vector3::z()]
        .into_iter()
        .min_by(|p, q| a.dot(p).abs().total_cmp(&a.dot(q).abs()))
        .unwrap_or_else(Vector3::x);
    let u = a.cross(&e).normalize();
    let w = a.cross(&u);
    (u, w)
}

/// One `PhysicalOffsetFrame` named `name` on the link frame at `parent` with pose `iso`.
fn offset_frame(out: &mut String, name: &str, parent: &str, iso: &nalgebra::Isometry3<f64>) {
    line(
        out,
        6,
        &format!("<PhysicalOffsetFrame name=\"{}\">", esc(name)),
    );
    line(out, 7, &format!("<socket_parent>{parent}</socket_parent>"));
    line(
        out,
        7,
        &format!(
            "<translation>{}</translation>",
            vec3(&iso.translation.vector)
        ),
    );
    line(
        out,
        7,
        &format!(
            "<orientation>{}</orientation>",
            nums(&body_xyz(&iso.rotation))
        ),
    );
    line(out, 6, "</PhysicalOffsetFrame>");
}

fn joints(out: &mut String, model: &Model, root_is_ground: bool) {
    line(out, 2, "<JointSet name=\"jointset\">");
    line(out, 3, "<objects>");
    let bodies = model.tree.bodies();
    if !root_is_ground {
        let root = &bodies[0].name;
        line(
            out,
            4,
            &format!("<WeldJoint name=\"{}\">", esc(&root_weld_name(root))),
        );
        line(out, 5, "<socket_parent_frame>/ground</socket_parent_frame>");
        line(
            out,
            5,
            &format!(
                "<socket_child_frame>/bodyset/{}</socket_child_frame>",
                esc(root)
            ),
        );
        line(out, 4, "</WeldJoint>");
    }
    for (i, b) in bodies.iter().enumerate().skip(1) {
        joint(out, model, i, b);
    }
    line(out, 3, "</objects>");
    line(out, 3, "<groups />");
    line(out, 2, "</JointSet>");
}

/// One URDF joint: a WeldJoint, or a CustomJoint with one coordinate.
fn joint(out: &mut String, model: &Model, i: usize, b: &Body) {
    let parent = b.parent.unwrap_or(0);
    let parent_name = &model.tree.bodies()[parent].name;
    let class = match b.joint {
        JointKind::Fixed => "WeldJoint",
        _ => "CustomJoint",
    };
    let (pf, cf) = (
        format!("{parent_name}_offset"),
        format!("{}_offset", b.name),
    );
    line(
        out,
        4,
        &format!("<{class} name=\"{}\">", esc(&b.joint_name)),
    );
    line(
        out,
        5,
        &format!("<socket_parent_frame>{}</socket_parent_frame>", esc(&pf)),
    );
    line(
        out,
        5,
        &format!("<socket_child_frame>{}</socket_child_frame>", esc(&cf)),
    );
    if !matches!(b.joint, JointKind::Fixed) {
        coordinate(out, b);
    }
    line(out, 5, "<frames>");
    offset_frame(out, &pf, &frame_path(model, parent), &b.placement);
    offset_frame(
        out,
        &cf,
        &frame_path(model, i),
        &nalgebra::Isometry3::identity(),
    );
    line(out, 5, "</frames>");
    match &b.joint {
        JointKind::Fixed => {}
        JointKind::Revolute { axis } => spatial_transform(out, &b.joint_name, axis, true),
        JointKind::Prismatic { axis } => spatial_transform(out, &b.joint_name, axis, false),
    }
    line(out, 4, &format!("</{class}>"));
}

fn coordinate(out: &mut String, b: &Body) {
    // An unlimited (continuous) joint gets +-2 pi, unclamped (a `not-exported` warning).
    let (lo, hi) = b
        .limits
        .unwrap_or((-2.0 * std::f64::consts::PI, 2.0 * std::f64::consts::PI));
    line(out, 5, "<coordinates>");
    line(
        out,
        6,
        &format!("<Coordinate name=\"{}\">", esc(&b.joint_name)),
    );
    line(
        out,
        7,
        &format!(
            "<default_value>{}</default_value>",
            num(0.0_f64.clamp(lo, hi))
        ),
    );
    line(out, 7, &format!("<range>{}</range>", nums(&[lo, hi])));
    line(out, 7, "<clamped>false</clamped>");
    line(out, 7, "<locked>false</locked>");
    line(out, 6, "</Coordinate>");
    line(out, 5, "</coordinates>");
}

/// The six transform axes: the URDF axis as the identity of the coordinate `c` (a rotation
/// when `revolute`, else a translation), the rest constant zero about or along axes that
/// complete it (OpenSim needs three independent rotation axes).
fn spatial_transform(out: &mut String, c: &str, axis: &Vector3<f64>, revolute: bool) {
    let (u, w) = complement(axis);
    let basis = [Vector3::x(), Vector3::y(), Vector3::z()];
    let moving = [*axis, u, w];
    let (rot, trans) = if revolute {
        (moving, basis)
    } else {
        (basis, moving)
    };
    line(out, 5, "<SpatialTransform>");
    let zero = Function::Constant(0.0);
    let identity = Function::Linear {
        slope: 1.0,
        intercept: 0.0,
    };
    for (k, (name, a)) in ["rotation1", "rotation2", "rotation3"]
        .iter()
        .zip(rot)
        .chain(
            ["translation1", "translation2", "translation3"]
                .iter()
                .zip(trans),
        )
        .enumerate()
    {
        let own = k == if revolute { 0 } else { 3 };
        line(out, 6, &format!("<TransformAxis name=\"{name}\">"));
        line(
            out,
            7,
            &format!(
                "<coordinates>{}</coordinates>",
                if own { esc(c) } else { String::new() }
            ),
        );
        line(out, 7, &format!("<axis>{}</axis>", vec3(&a)));
        function_xml(
            out,
            7,
            if own { &identity } else { &zero },
            Some("function"),
        );
        line(out, 6, "</TransformAxis>");
    }
    line(out, 5, "</SpatialTransform>");
}

fn constraints(out: &mut String, model: &Model) {
    line(out, 2, "<ConstraintSet name=\"constraintset\">");
    if model.couplings.is_empty() {
        line(out, 3, "<objects />");
    } else {
        line(out, 3, "<objects>");
        for c in &model.couplings {
            line(
                out,
                4,
                &format!(
                    "<CoordinateCouplerConstraint name=\"{}_coupler\">",
                    esc(&c.name)
                ),
            );
            line(out, 5, "<isEnforced>true</isEnforced>");
            line(out, 5, "<coupled_coordinates_function>");
            function_xml(out, 6, &c.function, None);
            line(out, 5, "</coupled_coordinates_function>");
            line(
                out,
                5,
                &format!(
                    "<independent_coordinate_names>{}</independent_coordinate_names>",
                    esc(&model.coordinates[c.coordinate].name)
                ),
            );
            line(
                out,
                5,
                &format!(
                    "<dependent_coordinate_name>{}</dependent_coordinate_name>",
                    esc(&c.name)
                ),
            );
            line(out, 5, "<scale_factor>1</scale_factor>");
            line(out, 4, "</CoordinateCouplerConstraint>");
        }
        line(out, 3, "</objects>");
    }
    line(out, 3, "<groups />");
    line(out, 2, "</ConstraintSet>");
}

fn forces(out: &mut String, model: &Model) {
    line(out, 2, "<ForceSet name=\"forceset\">");
    if model.muscles.is_empty() {
        line(out, 3, "<objects />");
    } else {
        line(out, 3, "<objects>");
        for u in &model.muscles {
            muscle(out, model, u);
        }
        line(out, 3, "</objects>");
    }
    line(out, 3, "<groups />");
    line(out, 2, "</ForceSet>");
}

fn muscle(out: &mut String, model: &Model, u: &crate::model::MuscleUnit) {
    let m = &u.muscle;
    let p = m.params();
    let s = m.settings();
    line(
        out,
        4,
        &format!("<Thelen2003Muscle name=\"{}\">", esc(&m.name)),
    );
    line(out, 5, "<appliesForce>true</appliesForce>");
    line(out, 5, "<GeometryPath name=\"geometrypath\">");
    line(out, 6, "<PathPointSet>");
    line(out, 7, "<objects>");
    for (k, pt) in u.path.points.iter().enumerate() {
        path_point(out, model, &format!("{}-P{}", m.name, k + 1), pt);
    }
    line(out, 7, "</objects>");
    line(out, 7, "<groups />");
    line(out, 6, "</PathPointSet>");
    line(out, 6, "<PathWrapSet>");
    if u.path.wraps.is_empty() {
        line(out, 7, "<objects />");
    } else {
        line(out, 7, "<objects>");
        for (k, w) in u.path.wraps.iter().enumerate() {
            let (a, b) = w
                .range
                .map_or((-1, -1), |(a, b)| (i64::from(a), i64::from(b)));
            line(
                out,
                8,
                &format!("<PathWrap name=\"{}-wrap{}\">", esc(&m.name), k + 1),
            );
            line(
                out,
                9,
                &format!("<wrap_object>{}</wrap_object>", esc(&w.name)),
            );
            let method = match &w.surface {
                Surface::Ellipsoid(e) => match e.method {
                    Method::Hybrid => "hybrid",
                    Method::Midpoint => "midpoint",
                    Method::Axial => "axial",
                },
                _ => "hybrid",
            };
            line(out, 9, &format!("<method>{method}</method>"));
            line(out, 9, &format!("<range>{a} {b}</range>"));
            line(out, 8, "</PathWrap>");
        }
        line(out, 7, "</objects>");
    }
    line(out, 7, "<groups />");
    line(out, 6, "</PathWrapSet>");
    line(out, 5, "</GeometryPath>");
    let props: [(&str, f64); 16] = [
        ("max_isometric_force", p.f0),
        ("optimal_fiber_length", p.l0),
        ("tendon_slack_length", p.tendon_slack),
        ("pennation_angle_at_optimal", p.pennation),
        ("max_contraction_velocity", p.vmax),
        ("FmaxTendonStrain", p.eps0_tendon),
        ("FmaxMuscleStrain", p.eps0_muscle),
        ("KshapeActive", p.gamma),
        ("KshapePassive", p.k_pe),
        ("Af", p.a_f),
        ("Flen", p.flen),
        ("fv_linear_extrap_threshold", s.fv_extrapolation_threshold),
        ("maximum_pennation_angle", s.maximum_pennation),
        ("activation_time_constant", p.tau_act),
        ("deactivation_time_constant", p.tau_deact),
        ("minimum_activation", s.minimum_activation),
    ];
    for (name, v) in props {
        line(out, 5, &format!("<{name}>{}</{name}>", num(v)));
    }
    line(
        out,
        5,
        &format!(
            "<default_activation>{}</default_activation>",
            num(s.starting_activation())
        ),
    );
    line(
        out,
        5,
        &format!(
            "<ignore_tendon_compliance>{}</ignore_tendon_compliance>",
            s.tendon_model == TendonModel::Rigid
        ),
    );
    line(out, 4, "</Thelen2003Muscle>");
}

fn path_point(out: &mut String, model: &Model, name: &str, pt: &PathPoint) {
    let name = esc(name);
    let frame = format!(
        "<socket_parent_frame>{}</socket_parent_frame>",
        frame_path(model, pt.body)
    );
    if let Some(mp) = &pt.moving {
        line(out, 8, &format!("<MovingPathPoint name=\"{name}\">"));
        line(out, 9, &frame);
        // OpenSim takes one coordinate for the three axes (`check_moving_points` refused
        // two): every axis names it, and an axis of ours that names none (its function at 0)
        // is written as that constant.
        let common = mp.axes.iter().find_map(|a| a.coordinate);
        if let Some(c) = common {
            for tag in ["x", "y", "z"] {
                line(
                    out,
                    9,
                    &format!(
                        "<socket_{tag}_coordinate>{}</socket_{tag}_coordinate>",
                        coordinate_path(model, c)
                    ),
                );
            }
        }
        for (a, tag) in mp.axes.iter().zip(["x", "y", "z"]) {
            line(out, 9, &format!("<{tag}_location>"));
            let f = if a.coordinate.is_none() && common.is_some() {
                Function::Constant(a.scale * a.function.eval(0.0).value)
            } else if a.scale == 1.0 {
                // The subject's length scale multiplies the function (1: the function itself).
                a.function.clone()
            } else {
                Function::Multiplier {
                    scale: a.scale,
                    inner: Box::new(a.function.clone()),
                }
            };
            function_xml(out, 10, &f, None);
            line(out, 9, &format!("</{tag}_location>"));
        }
        line(out, 8, "</MovingPathPoint>");
        return;
    }
    let location = format!("<location>{}</location>", vec3(&pt.local));
    match &pt.condition {
        None => {
            line(out, 8, &format!("<PathPoint name=\"{name}\">"));
            line(out, 9, &frame);
            line(out, 9, &location);
            line(out, 8, "</PathPoint>");
        }
        Some(c) => {
            line(out, 8, &format!("<ConditionalPathPoint name=\"{name}\">"));
            line(out, 9, &frame);
            line(out, 9, &location);
            line(
                out,
                9,
                &format!(
                    "<socket_coordinate>{}</socket_coordinate>",
                    coordinate_path(model, c.coordinate)
                ),
            );
            line(out, 9, &format!("<range>{}</range>", nums(&[c.min, c.max])));
            line(out, 8, "</ConditionalPathPoint>");
        }
    }
}
