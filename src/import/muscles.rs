//! The muscle file of an import (format 2, FORMATS.md): provenance, gravity, settings (model
//! level where every muscle agrees, else per muscle), couplings, wrap surfaces, muscles.
//!
//! `Thelen2003Muscle` maps one to one onto the paper's parameters (Thelen 2003, Appendix):
//!
//! | OpenSim property | musclesim | unit |
//! | --- | --- | --- |
//! | `max_isometric_force` | `f0` | N |
//! | `optimal_fiber_length` | `l0` | m |
//! | `tendon_slack_length` | `tendon_slack` (a length) | m |
//! | `pennation_angle_at_optimal` | `pennation_deg` | rad -> deg |
//! | `max_contraction_velocity` | `vmax` | L0/s |
//! | `activation_time_constant`, `deactivation_time_constant` | `tau_act`, `tau_deact` | s |
//! | `FmaxTendonStrain`, `FmaxMuscleStrain` | `eps0_tendon`, `eps0_muscle` | 1 |
//! | `KshapeActive`, `KshapePassive`, `Af`, `Flen` | `gamma`, `k_pe`, `a_f`, `flen` | 1 |
//! | (OpenSim's fixed tendon toe constants) | `f_toe` 0.33, `k_toe` 3 | 1 |
//! | `minimum_activation`, `fv_linear_extrap_threshold` | same-named settings | 1 |
//! | `maximum_pennation_angle` | `maximum_pennation_deg` | rad -> deg |
//! | `default_activation` | `initial_activation` | 1 |
//! | `ignore_tendon_compliance` | `tendon_model` rigid / compliant | - |
//!
//! The degree attributes round-trip to the radian values within one unit in the last place.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::chain::UrdfJoint;
use super::report::{Fate, Row};
use super::urdf::{attr, num, vec3};
use super::Provenance;
use crate::osim::function::FunctionSpec;
use crate::osim::{Muscle, Osim, PathPoint, Shape, WrapObject};
use crate::path::CONDITION_TOLERANCE;

/// Parameters written on every muscle: (musclesim name, OpenSim property, factor).
const PARAMS: &[(&str, &str)] = &[
    ("f0", "max_isometric_force"),
    ("l0", "optimal_fiber_length"),
    ("tendon_slack", "tendon_slack_length"),
    ("pennation_deg", "pennation_angle_at_optimal"),
    ("vmax", "max_contraction_velocity"),
    ("tau_act", "activation_time_constant"),
    ("tau_deact", "deactivation_time_constant"),
    ("eps0_muscle", "FmaxMuscleStrain"),
    ("flen", "Flen"),
    ("k_pe", "KshapePassive"),
    ("gamma", "KshapeActive"),
    ("a_f", "Af"),
    ("eps0_tendon", "FmaxTendonStrain"),
];

/// OpenSim's Thelen2003Muscle tendon toe constants (fixed in its tendon force-strain curve).
const F_TOE: f64 = 0.33;
const K_TOE: f64 = 3.0;

/// What [`write`] needs.
pub struct MuscleInput<'a> {
    pub osim: &'a Osim,
    pub muscles: &'a [usize],
    pub urdf_name: &'a str,
    pub joints: &'a [UrdfJoint],
    pub fixed: &'a BTreeMap<String, (f64, String)>,
    pub provenance: &'a Provenance,
}

/// One muscle's settings, as attribute name and text.
fn settings_of(m: &Muscle) -> Vec<(&'static str, String)> {
    vec![
        ("minimum_activation", num(m.get("minimum_activation"))),
        ("pennation_model", "constant_thickness".into()),
        (
            "tendon_model",
            if m.ignore_tendon_compliance {
                "rigid"
            } else {
                "compliant"
            }
            .into(),
        ),
        (
            "fv_extrapolation_threshold",
            num(m.get("fv_linear_extrap_threshold")),
        ),
        (
            "maximum_pennation_deg",
            num(m.get("maximum_pennation_angle").to_degrees()),
        ),
        ("passive_force_below_optimal", "zero".into()),
        ("initial_activation", num(m.get("default_activation"))),
    ]
}

/// The muscle file's text; its rows go to `rows`.
pub fn write(input: &MuscleInput, rows: &mut Vec<Row>) -> String {
    let o = input.osim;
    let p = input.provenance;
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<!--\n  Imported by musclesim {} from {} (sha256 {}), OpenSim file Version {}.\n  \
         Every source element and what became of it: IMPORT.md.\n-->",
        attr(&p.musclesim_version),
        attr(&p.file_name),
        p.sha256,
        o.version
    );
    let _ = writeln!(
        out,
        "<musclesim-model format=\"2\" name=\"{}\" urdf=\"{}\">",
        attr(&o.name),
        attr(input.urdf_name)
    );
    let _ = writeln!(out, "  <gravity xyz=\"{}\"/>", vec3(&o.gravity));
    let kept: Vec<&Muscle> = input.muscles.iter().map(|&i| &o.muscles[i]).collect();
    let per_muscle = write_settings(&mut out, &kept);
    write_couplings(&mut out, input.joints);
    write_surfaces(&mut out, o, &kept, rows);
    for m in &kept {
        write_muscle(&mut out, m, &per_muscle, input, rows);
    }
    out.push_str("</musclesim-model>\n");
    out
}

/// `<settings>` with every setting the muscles agree on; the names of the others.
fn write_settings(out: &mut String, kept: &[&Muscle]) -> Vec<&'static str> {
    let all: Vec<Vec<(&'static str, String)>> = kept.iter().map(|m| settings_of(m)).collect();
    let Some(first) = all.first() else {
        return Vec::new();
    };
    let mut shared = Vec::new();
    let mut differ = Vec::new();
    for (k, (name, value)) in first.iter().enumerate() {
        if all.iter().all(|s| &s[k].1 == value) {
            shared.push(format!("{name}=\"{value}\""));
        } else {
            differ.push(*name);
        }
    }
    let _ = writeln!(out, "  <settings {}/>", shared.join(" "));
    differ
}

fn function_xml(f: &FunctionSpec) -> String {
    let list = |v: &[f64]| v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(" ");
    match f {
        FunctionSpec::Constant(v) => format!("<constant value=\"{}\"/>", num(*v)),
        FunctionSpec::Linear { slope, intercept } => format!(
            "<linear slope=\"{}\" intercept=\"{}\"/>",
            num(*slope),
            num(*intercept)
        ),
        FunctionSpec::PiecewiseLinear { x, y } => {
            format!("<piecewise_linear x=\"{}\" y=\"{}\"/>", list(x), list(y))
        }
        FunctionSpec::SimmSpline { x, y } => {
            format!("<simm_spline x=\"{}\" y=\"{}\"/>", list(x), list(y))
        }
        FunctionSpec::Polynomial(c) => format!("<polynomial coefficients=\"{}\"/>", list(c)),
        FunctionSpec::Multiplier { scale, inner } => format!(
            "<multiplier scale=\"{}\">{}</multiplier>",
            num(*scale),
            function_xml(inner)
        ),
    }
}

fn write_couplings(out: &mut String, joints: &[UrdfJoint]) {
    for j in joints {
        if let Some((c, f)) = &j.coupling {
            let _ = writeln!(
                out,
                "  <coupling joint=\"{}\" coordinate=\"{}\">{}</coupling>",
                attr(&j.name),
                attr(c),
                function_xml(f)
            );
        }
    }
}

/// The wrap objects the kept muscles use, in body order.
fn write_surfaces(out: &mut String, o: &Osim, kept: &[&Muscle], rows: &mut Vec<Row>) {
    for w in &o.wrap_objects {
        let used = kept
            .iter()
            .any(|m| m.wraps.iter().any(|x| x.wrap_object == w.name));
        if !used {
            continue;
        }
        if !w.active {
            rows.push(Row::new(
                "WrapObject",
                &w.name,
                Fate::Approximated,
                "inactive in OpenSim (active=false); musclesim has no inactive surface: written active",
            ));
        }
        surface(out, w);
        rows.push(Row::new(
            "WrapObject",
            &w.name,
            Fate::Exact,
            "xyz_body_rotation converted to URDF rpy (same rotation)",
        ));
    }
}

fn surface(out: &mut String, w: &WrapObject) {
    let q = super::chain::body_xyz(w.xyz_body_rotation);
    let rpy = super::chain::rpy(&q);
    let (tag, dims) = match &w.shape {
        Shape::Cylinder { radius, length } => (
            "wrap_cylinder",
            format!("radius=\"{}\" length=\"{}\"", num(*radius), num(*length)),
        ),
        Shape::Sphere { radius } => ("wrap_sphere", format!("radius=\"{}\"", num(*radius))),
        Shape::Ellipsoid { radii } => ("wrap_ellipsoid", format!("radii=\"{}\"", vec3(radii))),
        Shape::Torus { inner, outer } => (
            "wrap_torus",
            format!(
                "inner_radius=\"{}\" outer_radius=\"{}\"",
                num(*inner),
                num(*outer)
            ),
        ),
    };
    let _ = writeln!(
        out,
        "  <{tag} name=\"{}\" link=\"{}\" xyz=\"{}\" rpy=\"{}\" {dims} quadrant=\"{}\"/>",
        attr(&w.name),
        attr(&w.body),
        vec3(&w.translation),
        vec3(&rpy),
        attr(&w.quadrant)
    );
}

fn write_muscle(
    out: &mut String,
    m: &Muscle,
    per_muscle: &[&'static str],
    input: &MuscleInput,
    rows: &mut Vec<Row>,
) {
    let _ = write!(out, "  <muscle name=\"{}\"", attr(&m.name));
    for (ours, theirs) in PARAMS {
        let v = m.get(theirs);
        let v = if *ours == "pennation_deg" {
            v.to_degrees()
        } else {
            v
        };
        let _ = write!(out, " {ours}=\"{}\"", num(v));
    }
    let _ = write!(out, " f_toe=\"{}\" k_toe=\"{}\"", num(F_TOE), num(K_TOE));
    for (name, value) in settings_of(m) {
        if per_muscle.contains(&name) {
            let _ = write!(out, " {name}=\"{value}\"");
        }
    }
    out.push_str(">\n");
    for p in &m.path {
        point(out, p, input);
    }
    for w in &m.wraps {
        let range = w
            .range
            .map(|[a, b]| format!(" range=\"{a} {b}\""))
            .unwrap_or_default();
        let is_ellipsoid = input
            .osim
            .wrap_objects
            .iter()
            .any(|x| x.name == w.wrap_object && matches!(x.shape, Shape::Ellipsoid { .. }));
        let method = if is_ellipsoid {
            format!(" method=\"{}\"", attr(&w.method))
        } else {
            String::new()
        };
        let _ = writeln!(
            out,
            "    <wrap surface=\"{}\"{range}{method}/>",
            attr(&w.wrap_object)
        );
    }
    out.push_str("  </muscle>\n");
    super::report::muscle_rows(m, rows);
}

fn point(out: &mut String, p: &PathPoint, input: &MuscleInput) {
    match p {
        PathPoint::Fixed { body, location, .. } => {
            let _ = writeln!(
                out,
                "    <point link=\"{}\" xyz=\"{}\"/>",
                attr(body),
                vec3(location)
            );
        }
        PathPoint::Conditional {
            body,
            location,
            coordinate,
            range,
            ..
        } => match input.fixed.get(coordinate) {
            // A held coordinate decides once: on the path, or not (OpenSim's rule, with its
            // tolerance: `path::Condition::active`).
            Some((v, _))
                if *v < range[0] - CONDITION_TOLERANCE || *v > range[1] + CONDITION_TOLERANCE => {}
            Some(_) => {
                let _ = writeln!(
                    out,
                    "    <point link=\"{}\" xyz=\"{}\"/>",
                    attr(body),
                    vec3(location)
                );
            }
            None => {
                let _ = writeln!(
                    out,
                    "    <point link=\"{}\" xyz=\"{}\" joint=\"{}\" min=\"{}\" max=\"{}\"/>",
                    attr(body),
                    vec3(location),
                    attr(coordinate),
                    num(range[0]),
                    num(range[1])
                );
            }
        },
        PathPoint::Moving { body, axes, .. } => {
            let _ = writeln!(out, "    <moving_point link=\"{}\">", attr(body));
            for ((c, f), tag) in axes.iter().zip(["x", "y", "z"]) {
                match c.as_ref().filter(|c| !input.fixed.contains_key(*c)) {
                    Some(c) if f.spec.constant().is_none() => {
                        let _ = writeln!(
                            out,
                            "      <{tag} coordinate=\"{}\">{}</{tag}>",
                            attr(c),
                            function_xml(&f.spec)
                        );
                    }
                    _ => {
                        // A held coordinate's value, clamped to its range as OpenSim's
                        // MovingPathPoint clamps it (`path::AxisFunction`).
                        let at = c
                            .as_ref()
                            .and_then(|c| input.fixed.get(c).map(|(v, _)| (c, *v)))
                            .map(|(c, v)| {
                                let range = input.osim.coordinates().find(|x| &x.name == c);
                                range.map_or(v, |r| v.clamp(r.range[0], r.range[1]))
                            })
                            .unwrap_or(0.0);
                        let v = f.function.eval(at).value;
                        let _ =
                            writeln!(out, "      <{tag}><constant value=\"{}\"/></{tag}>", num(v));
                    }
                }
            }
            out.push_str("    </moving_point>\n");
        }
    }
}
