//! One subject written out: a URDF and a muscle file with every parameter resolved.
//!
//! Implements, as files, the subject groups of Thelen (2003): the age adjustments of Table 1,
//! the sex rule of the Table 2 caption and the height scaling of the Methods ("Ankle
//! Simulations"). Nothing is computed here that [`crate::subject::resolve`] and
//! [`crate::compile::scale_robot`] do not already compute for an in-memory model: this module
//! only prints their results, with every number in Rust's shortest round-trip form (`{:?}`),
//! so the written files load into a model that is bit-for-bit the in-memory one. That is
//! checked before anything is returned (see [`scale_spec`]).
//!
//! | Paper / file symbol        | Rust name                         | Unit          |
//! |----------------------------|-----------------------------------|---------------|
//! | k = height / ref. height   | `Subject::length_scale`           | 1             |
//! | mass ratio (k^3 or m/m_ref)| `Subject::mass_scale`             | 1             |
//! | L0^M (scaled by k)         | `ParamSet::l0`                    | m             |
//! | L_s^T / L0^M (invariant)   | `TendonSlack::Ratio`              | 1             |
//! | L_s^T (scaled by k)        | `TendonSlack::Length`             | m             |
//! | F0^M (after age, sex)      | `Param::F0`                       | N             |
//! | tau_deact, V_max, ...      | `Param::TauDeact`, `Param::Vmax`  | s, L0/s       |
//! | path point                 | `<point xyz>` (scaled by k)       | m             |
//! | segment mass, inertia      | `<mass>`, `<inertia>`             | kg, kg m^2    |
//!
//! What the written files hold, and how they depart from the sources:
//! - The muscle file has a `<subject>` record and no `<subjects>` rules: loading it with
//!   subject options is the `no-subject-rules` error, so nothing is ever scaled twice.
//!   `<defaults>` is not written: every muscle carries all fifteen parameters.
//! - Each tendon slack is written in the form the resolved parameters carry
//!   ([`crate::muscle::TendonSlack`]): a length given in metres (`tendon_slack`) that no
//!   override or rule turned into a ratio is written as `tendon_slack` (scaled), a ratio as
//!   `tendon_slack_ratio` (invariant): nothing is guessed from the numbers.
//! - Variants are kept with each override re-expressed as the value it resolves to for this
//!   subject (a variant's `f0` override becomes the F0 after the age and sex rules), so
//!   `--variant V` on the written file equals `--variant V` on the source for this subject.
//!   An override of every muscle becomes one override per muscle. When a variant is chosen
//!   for scaling, it is applied to the written values and no variants are written.
//! - Conditional path points keep their joint ranges unscaled (as the in-memory model does).
//! - The URDF keeps links' `<inertial>` and joints' type, origin, parent, child, axis,
//!   `<limit>` (only where the source had one; prismatic bounds scaled) and `<mimic>` (the
//!   offset of a prismatic joint scaled). Visual and collision geometry, materials,
//!   `<dynamics>`, calibration and safety controllers are dropped (musclesim reads none of
//!   them; mesh file names would not resolve from the output folder anyway), and the file's
//!   header comment says how many were dropped.
//! - No date is written: the same inputs give the same bytes.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use crate::compile::{self, scale_robot, sha256_hex, LoadOptions, TextSource};
use crate::diagnostics::{Diagnostic, Diagnostics};
use crate::model::Model;
use crate::muscle::TendonSlack;
use crate::spec::muscles::{self as muscle_spec, MuscleFile, MuscleSpec, Override};
use crate::spec::params::{OverrideTarget, Param, Setting};
use crate::spec::urdf::UrdfIndex;
use crate::spec::{ModelSpec, UrdfSpec};
use crate::subject::SubjectRequest;
use crate::subject::{self, Resolved, Subject};

/// The two files written for one subject.
#[derive(Clone, Debug, PartialEq)]
pub struct ScaledFiles {
    /// The scaled URDF.
    pub urdf_text: String,
    /// The muscle file (it names the URDF as `out_urdf_name`).
    pub muscles_text: String,
    /// The subject they describe.
    pub subject: Subject,
    /// The variants kept in the muscle file (empty when a variant was applied).
    pub variants: Vec<String>,
}

/// What the subject of a `scale` must say, not leave to the file's defaults, and is missing from
/// `req`: `"age"` when the model has age groups, `"sex"` when it has sexes, and `"height"` when
/// it has neither (a model without `<subjects>` is scaled to a height only). A scaled file (a
/// `<subject>` record) and an age or sex on a model without rules are [`scale_spec`]'s
/// `no-subject-rules`, so they are not reported here. The one owner of this rule: the CLI's
/// `scale` and Python's `musclesim.scale` word its answer as flags or keywords.
pub fn missing_subject(file: &MuscleFile, req: &SubjectRequest) -> Vec<&'static str> {
    let rules = file.subjects.as_ref();
    let ages = rules.is_some_and(|r| !r.ages.is_empty());
    let sexes = rules.is_some_and(|r| !r.sexes.is_empty());
    let mut missing = Vec::new();
    if ages && req.age.is_none() {
        missing.push("age");
    }
    if sexes && req.sex.is_none() {
        missing.push("sex");
    }
    let record = file.subject.is_some();
    if !ages && !sexes && !record && req.height.is_none() && req.age.is_none() && req.sex.is_none()
    {
        missing.push("height");
    }
    missing
}

/// Write the URDF and the muscle file of the subject `opts` asks for, from the two texts:
/// [`scale_spec`] on them parsed once.
pub fn scale_files(
    urdf: &TextSource,
    muscles: &TextSource,
    opts: &LoadOptions,
    out_urdf_name: &str,
) -> Result<ScaledFiles, Diagnostics> {
    scale_spec(
        &ModelSpec::parse(urdf.clone(), muscles.clone())?,
        opts,
        out_urdf_name,
    )
}

/// Write the URDF and the muscle file of the subject `opts` asks for, from the files parsed
/// once (`spec`): every compilation (the sources, each kept variant) and the written URDF take
/// this one parse; only the written files are parsed, once, to check them.
///
/// `opts.subject` picks the subject (the file's defaults where `None`); `opts.overrides`
/// (`--set`) are applied to the written values; `opts.variant`: `None` keeps every variant of
/// the file (re-expressed for this subject) and writes the file's own values (variant `none`)
/// as the base, `Some(v)` applies variant `v` (or `none`) to the written values and keeps no
/// variants. `out_urdf_name` is the `urdf` attribute of the written muscle file.
///
/// Errors: every diagnostic of compiling the sources (as [`compile::compile_spec`] reports
/// them); `no-subject-rules` when the muscle file has no subject rules (it already describes
/// one subject); `scale-mismatch` if the written files would not load into the same model as
/// the sources (a bug, never expected).
pub fn scale_spec(
    spec: &ModelSpec,
    opts: &LoadOptions,
    out_urdf_name: &str,
) -> Result<ScaledFiles, Diagnostics> {
    // The sources as the simulator sees them; every problem of theirs is reported from here.
    let (original, _) = compile::compile_spec(spec, opts)?;
    let file = &spec.muscles.file;
    if file.subjects.is_none() && file.subject.is_some() {
        return Err(no_subject_rules(&spec.muscles.source));
    }
    // The reference height the subject was resolved with (`subject::Reference`).
    let reference_height = opts
        .subject
        .reference_height
        .or(file.subjects.as_ref().map(|r| r.reference_height.value));
    let base_variant = opts.variant.clone().unwrap_or_else(|| "none".into());
    let base = subject::resolve(file, &opts.subject, Some(&base_variant), &opts.overrides)?;
    let kept = kept_variants(file, opts)?;

    let header = Header {
        urdf: &spec.urdf.source,
        muscles: &spec.muscles.source,
        subject: &base.subject,
        reference_height,
        overrides: &opts.overrides,
        variant: opts.variant.as_deref(),
        kept: kept
            .iter()
            .map(|(i, _)| file.variants[*i].name.value.as_str())
            .collect(),
    };
    let urdf_text = write_urdf(&spec.urdf, &base.subject, &header)?;
    // The URDF keeps its inertias as written (scaled); a balancing the sources asked for is
    // recorded in the written muscle file, which then loads into the same model.
    let balance = opts.balance_inertia || file.balance_inertia.as_ref().is_some_and(|b| b.value);
    let muscles_text = write_muscles(file, &base, &kept, out_urdf_name, &header, balance);
    let written = ModelSpec::parse(
        TextSource {
            name: out_urdf_name.to_string(),
            text: urdf_text.clone(),
        },
        TextSource {
            name: format!("{} (scaled)", spec.muscles.source.name),
            text: muscles_text.clone(),
        },
    )?;
    same_models(spec, &written, opts, &original, &kept)?;
    let variants = header.kept.iter().map(|s| s.to_string()).collect();
    Ok(ScaledFiles {
        urdf_text,
        muscles_text,
        subject: base.subject.clone(),
        variants,
    })
}

/// The written files (`written`, without subject options) must load into the model of the
/// sources (`original`, with `opts`), for the default variant and for each kept one.
fn same_models(
    spec: &ModelSpec,
    written: &ModelSpec,
    opts: &LoadOptions,
    original: &Model,
    kept: &[(usize, Resolved)],
) -> Result<(), Diagnostics> {
    let (scaled, _) = compile::compile_spec(written, &LoadOptions::default())?;
    same_model(original, &scaled, "the default variant")?;
    for (i, _) in kept {
        let name = &spec.muscles.file.variants[*i].name.value;
        let with = |o: &LoadOptions| LoadOptions {
            variant: Some(name.clone()),
            ..o.clone()
        };
        let (a, _) = compile::compile_spec(spec, &with(opts))?;
        let (b, _) = compile::compile_spec(written, &with(&LoadOptions::default()))?;
        same_model(&a, &b, &format!("variant `{name}`"))?;
    }
    Ok(())
}

/// `no-subject-rules`: a file that describes one subject has nothing to scale.
fn no_subject_rules(muscles: &TextSource) -> Diagnostics {
    let mut d = Diagnostics::new();
    d.push(
        Diagnostic::error(
            "no-subject-rules",
            None,
            format!(
                "{} describes one subject and has no subject rules: there is nothing to scale",
                muscles.name
            ),
        )
        .with_hint("scale the original model file instead"),
    );
    d
}

/// Every variant of the file resolved for this subject (none when `opts` applies one).
fn kept_variants(
    spec: &MuscleFile,
    opts: &LoadOptions,
) -> Result<Vec<(usize, Resolved)>, Diagnostics> {
    if opts.variant.is_some() {
        return Ok(Vec::new());
    }
    let resolve = |v: &str| subject::resolve(spec, &opts.subject, Some(v), &opts.overrides);
    spec.variants
        .iter()
        .enumerate()
        .map(|(i, v)| resolve(&v.name.value).map(|r| (i, r)))
        .collect()
}

/// Whether two models are the same to the last bit in everything a simulation reads.
fn same_model(a: &Model, b: &Model, what: &str) -> Result<(), Diagnostics> {
    let parts = |m: &Model| {
        [
            ("the body tree", format!("{:?}", m.tree)),
            ("the coordinates", format!("{:?}", m.coordinates)),
            ("gravity", format!("{:?}", m.gravity)),
            // Each muscle holds its settings: comparing the muscles compares them.
            ("the muscles", format!("{:?}", m.muscles)),
        ]
    };
    let (pa, pb) = (parts(a), parts(b));
    for ((name, x), (_, y)) in pa.iter().zip(&pb) {
        if x != y {
            let mut d = Diagnostics::new();
            d.push(Diagnostic::error(
                "scale-mismatch",
                None,
                format!(
                    "internal error: with {what}, the written files load into a model whose \
                     {name} differ from the source model's"
                ),
            ));
            return Err(d);
        }
    }
    Ok(())
}

/// What the header comments of both files say.
struct Header<'a> {
    urdf: &'a TextSource,
    muscles: &'a TextSource,
    subject: &'a Subject,
    reference_height: Option<f64>,
    overrides: &'a [Override],
    variant: Option<&'a str>,
    kept: Vec<&'a str>,
}

impl Header<'_> {
    fn lines(&self) -> Vec<String> {
        let s = self.subject;
        let mut out = vec![
            format!(
                "Written by musclesim {} (`musclesim scale`) for one subject, every parameter resolved.",
                env!("CARGO_PKG_VERSION")
            ),
            "Sources:".to_string(),
            format!(
                "  urdf    {}  sha256 {}",
                self.urdf.name,
                sha256_hex(&self.urdf.text)
            ),
            format!(
                "  muscles {}  sha256 {}",
                self.muscles.name,
                sha256_hex(&self.muscles.text)
            ),
        ];
        let mass = s
            .mass
            .map(|m| format!(", body mass {m:?} kg"))
            .unwrap_or_default();
        out.push(format!(
            "Subject: age group {}, sex {}, {}{mass}.",
            s.age.as_deref().unwrap_or("(none)"),
            s.sex.as_deref().unwrap_or("(none)"),
            s.height
                .map(|h| format!("height {h:?} m"))
                .unwrap_or_else(|| "height: not given".into())
        ));
        out.push(match (s.height, self.reference_height) {
            (Some(h), Some(h0)) => format!(
                "  Lengths scaled by k = {h:?} / {h0:?} = {:?}; masses by {:?}; inertias by the mass ratio x k^2.",
                s.length_scale, s.mass_scale
            ),
            _ => format!(
                "  No reference height: lengths unscaled (k = {:?}); masses by {:?}.",
                s.length_scale, s.mass_scale
            ),
        });
        if self.overrides.is_empty() {
            out.push("Command-line overrides: none.".into());
        } else {
            let list: Vec<String> = self
                .overrides
                .iter()
                .map(|o| format!("{}={}", o.target.name(), o.value))
                .collect();
            out.push(format!(
                "Command-line overrides (applied to the values below): {}.",
                list.join(", ")
            ));
        }
        match self.variant {
            Some(v) => out.push(format!(
                "Variant `{v}` applied to the values below; no variants are kept."
            )),
            None if self.kept.is_empty() => {
                out.push("The source defines no variants.".into());
            }
            None => {
                out.push(format!(
                    "Values below: the source as written (variant `none`). Variants kept: {}, each",
                    self.kept.join(", ")
                ));
                out.push(
                    "  override re-expressed as the value it resolves to for this subject.".into(),
                );
            }
        }
        out.push(
            "This file has no subject rules: loading it with subject options is an error.".into(),
        );
        out
    }
}

/// A number in Rust's shortest form that parses back to the same `f64`.
fn num(v: f64) -> String {
    format!("{v:?}")
}

fn vec3(v: &[f64; 3]) -> String {
    format!("{} {} {}", num(v[0]), num(v[1]), num(v[2]))
}

/// Text escaped for a double-quoted XML attribute value (the one escape, `spec::xml`).
fn attr(s: &str) -> String {
    crate::spec::xml::escape(s)
}

/// An XML comment holding `lines` (`--` cannot appear inside a comment: it is split).
fn comment(lines: &[String], indent: &str) -> String {
    let mut out = format!("{indent}<!--\n");
    for l in lines {
        let mut t = l.replace("--", "- -");
        while t.contains("--") {
            t = t.replace("--", "- -");
        }
        let _ = writeln!(out, "{indent}  {}", t.trim_end().trim_end_matches('-'));
    }
    let _ = writeln!(out, "{indent}-->");
    out
}

/// The scaled URDF, from the parse of the source (`urdf.robot`, with the spans of its links
/// and joints).
fn write_urdf(urdf: &UrdfSpec, subject: &Subject, header: &Header) -> Result<String, Diagnostics> {
    let robot = urdf.robot.clone().map_err(|e| {
        let mut d = Diagnostics::new();
        d.push(Diagnostic::error(
            "urdf-error",
            Some(urdf.index.robot.clone()),
            format!("the URDF reader failed: {e}"),
        ));
        d
    })?;
    let dropped = Dropped::of(&robot);
    // The same scaling, in the same arithmetic, as the in-memory model.
    let robot = scale_robot(robot, subject.length_scale, subject.mass_scale);
    Ok(urdf_xml(
        &robot,
        &urdf.index,
        subject.length_scale,
        header,
        &dropped,
    ))
}

/// Counts of what the written URDF leaves out.
struct Dropped {
    visual: usize,
    collision: usize,
    materials: usize,
    other: usize,
}

impl Dropped {
    fn of(robot: &urdf_rs::Robot) -> Self {
        Dropped {
            visual: robot.links.iter().map(|l| l.visual.len()).sum(),
            collision: robot.links.iter().map(|l| l.collision.len()).sum(),
            materials: robot.materials.len(),
            other: robot
                .joints
                .iter()
                .map(|j| {
                    usize::from(j.dynamics.is_some())
                        + usize::from(j.calibration.is_some())
                        + usize::from(j.safety_controller.is_some())
                })
                .sum(),
        }
    }

    fn line(&self) -> String {
        format!(
            "Not written (musclesim reads none of them): {} visual and {} collision element(s), \
             {} material(s), {} joint dynamics/calibration/safety element(s).",
            self.visual, self.collision, self.materials, self.other
        )
    }
}

/// One `<link>`: its `<inertial>` when the source had one.
fn link_xml(out: &mut String, l: &urdf_rs::Link, spans: &UrdfIndex) {
    let has_inertial = spans
        .link(&l.name)
        .map(|s| s.inertial.is_some())
        .unwrap_or(true);
    if !has_inertial {
        let _ = writeln!(out, "  <link name=\"{}\"/>", attr(&l.name));
        return;
    }
    let i = &l.inertial;
    let m = &i.inertia;
    let _ = writeln!(out, "  <link name=\"{}\">", attr(&l.name));
    out.push_str("    <inertial>\n");
    let _ = writeln!(
        out,
        "      <origin xyz=\"{}\" rpy=\"{}\"/>",
        vec3(&i.origin.xyz.0),
        vec3(&i.origin.rpy.0)
    );
    let _ = writeln!(out, "      <mass value=\"{}\"/>", num(i.mass.value));
    let _ = writeln!(
        out,
        "      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
        num(m.ixx),
        num(m.ixy),
        num(m.ixz),
        num(m.iyy),
        num(m.iyz),
        num(m.izz)
    );
    out.push_str("    </inertial>\n  </link>\n");
}

/// One `<joint>`: type, origin, parent, child, axis, `<limit>` where the source had one (a
/// prismatic joint's bounds and mimic offset scaled by `k`), `<mimic>`.
fn joint_xml(out: &mut String, j: &urdf_rs::Joint, spans: &UrdfIndex, k: f64) {
    let ty = match j.joint_type {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    };
    let _ = writeln!(out, "  <joint name=\"{}\" type=\"{ty}\">", attr(&j.name));
    let _ = writeln!(
        out,
        "    <origin xyz=\"{}\" rpy=\"{}\"/>",
        vec3(&j.origin.xyz.0),
        vec3(&j.origin.rpy.0)
    );
    let _ = writeln!(out, "    <parent link=\"{}\"/>", attr(&j.parent.link));
    let _ = writeln!(out, "    <child link=\"{}\"/>", attr(&j.child.link));
    let _ = writeln!(out, "    <axis xyz=\"{}\"/>", vec3(&j.axis.xyz.0));
    let has_limit = spans.joint(&j.name).map(|s| s.has_limit).unwrap_or(false);
    if has_limit {
        let lim = &j.limit;
        let mut a = String::new();
        for (name, v) in [
            ("lower", lim.lower),
            ("upper", lim.upper),
            ("effort", lim.effort),
            ("velocity", lim.velocity),
            ("acceleration", lim.acceleration),
            ("deceleration", lim.deceleration),
            ("jerk", lim.jerk),
        ] {
            // Omitted bounds are infinite (URDF >= 1.2); they stay omitted.
            if v.is_finite() {
                let _ = write!(a, " {name}=\"{}\"", num(v));
            }
        }
        let _ = writeln!(out, "    <limit{a}/>");
    }
    if let Some(mm) = &j.mimic {
        let mut a = format!(" joint=\"{}\"", attr(&mm.joint));
        if let Some(x) = mm.multiplier {
            let _ = write!(a, " multiplier=\"{}\"", num(x));
        }
        if let Some(x) = mm.offset {
            let x = if matches!(j.joint_type, urdf_rs::JointType::Prismatic) {
                x * k
            } else {
                x
            };
            let _ = write!(a, " offset=\"{}\"", num(x));
        }
        let _ = writeln!(out, "    <mimic{a}/>");
    }
    out.push_str("  </joint>\n");
}

fn urdf_xml(
    robot: &urdf_rs::Robot,
    spans: &UrdfIndex,
    k: f64,
    header: &Header,
    dropped: &Dropped,
) -> String {
    let mut out = String::from("<?xml version=\"1.0\"?>\n");
    let mut lines = header.lines();
    lines.push(dropped.line());
    lines.push(
        "Links keep their <inertial>; joints their type, origin, parent, child, axis, <limit> \
         (where the source had one) and <mimic>."
            .into(),
    );
    out.push_str(&comment(&lines, ""));
    let version = robot
        .version
        .as_ref()
        .map(|v| format!(" version=\"{}\"", attr(v)))
        .unwrap_or_default();
    let _ = writeln!(out, "<robot name=\"{}\"{version}>", attr(&robot.name));
    for l in &robot.links {
        link_xml(&mut out, l, spans);
    }
    for j in &robot.joints {
        joint_xml(&mut out, j, spans, k);
    }
    out.push_str("</robot>\n");
    out
}

/// One `<muscle>` with every parameter (the slack in its form) and its points scaled by `k`.
fn muscle_xml(out: &mut String, ms: &MuscleSpec, rm: &subject::ResolvedMuscle, k: f64) {
    let _ = write!(out, "  <muscle name=\"{}\"", attr(&ms.name.value));
    for p in Param::ALL {
        // The slack in the form the file gave it (a length stays a length).
        let (name, v) = match (p, rm.params.tendon_slack) {
            (Param::TendonSlackRatio, TendonSlack::Length(l)) => ("tendon_slack", l),
            (Param::TendonSlackRatio, TendonSlack::Ratio(r)) => (p.name(), r),
            _ => (p.name(), rm.params.get(p)),
        };
        let _ = write!(out, " {name}=\"{}\"", num(v));
    }
    if !ms.acknowledge.is_empty() {
        let _ = write!(out, " acknowledge=\"{}\"", attr(&ms.acknowledge.join(" ")));
    }
    // The muscle's own settings (format 2), as resolved for this subject.
    for s in ms.settings.keys() {
        let _ = write!(out, " {}=\"{}\"", s.name(), rm.settings.get(*s));
    }
    out.push_str(">\n");
    for p in &ms.points {
        let [x, y, z] = p.xyz.value;
        let xyz = [x * k, y * k, z * k];
        let _ = write!(
            out,
            "    <point link=\"{}\" xyz=\"{}\"",
            attr(&p.link.value),
            vec3(&xyz)
        );
        if let Some(c) = &p.condition {
            let _ = write!(
                out,
                " joint=\"{}\" min=\"{}\" max=\"{}\"",
                attr(&c.joint.value),
                num(c.min.value),
                num(c.max.value)
            );
        }
        out.push_str("/>\n");
    }
    out.push_str("  </muscle>\n");
}

/// `<variants>` with each kept variant's overrides re-expressed for this subject.
fn variants_xml(out: &mut String, spec: &MuscleFile, kept: &[(usize, Resolved)]) {
    if !kept.is_empty() {
        let default = spec
            .default_variant
            .as_ref()
            .map(|d| format!(" default=\"{}\"", attr(&d.value)))
            .unwrap_or_default();
        let _ = writeln!(out, "  <variants{default}>");
        for (i, r) in kept {
            let v = &spec.variants[*i];
            let desc = v
                .description
                .as_ref()
                .map(|d| format!(" description=\"{}\"", attr(d)))
                .unwrap_or_default();
            let _ = writeln!(out, "    <variant name=\"{}\"{desc}>", attr(&v.name.value));
            for (n, val) in variant_sets(spec, &v.sets, r) {
                let _ = writeln!(
                    out,
                    "      <set name=\"{}\" value=\"{}\"/>",
                    attr(&n),
                    attr(&val)
                );
            }
            out.push_str("    </variant>\n");
        }
        out.push_str("  </variants>\n");
    }
}

fn write_muscles(
    spec: &MuscleFile,
    base: &Resolved,
    kept: &[(usize, Resolved)],
    out_urdf_name: &str,
    header: &Header,
    balance_inertia: bool,
) -> String {
    let k = base.subject.length_scale;
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    out.push_str(&comment(&header.lines(), ""));
    let name = spec
        .name
        .as_ref()
        .map(|n| format!(" name=\"{}\"", attr(n)))
        .unwrap_or_default();
    let balance = if balance_inertia {
        " balance_inertia=\"true\""
    } else {
        ""
    };
    let _ = writeln!(
        out,
        "<musclesim-model format=\"{}\"{name} urdf=\"{}\"{balance}>",
        muscle_spec::FORMAT_VERSION,
        attr(out_urdf_name)
    );
    let g = spec
        .gravity
        .as_ref()
        .map(|g| g.value)
        .unwrap_or([0.0, 0.0, -9.81]);
    let _ = writeln!(out, "  <gravity xyz=\"{}\"/>", vec3(&g));
    out.push_str("  <settings");
    for s in Setting::ALL {
        let v = base.settings.get(s);
        let _ = write!(out, "\n            {}=\"{v}\"", s.name());
    }
    out.push_str("/>\n");
    let s = &base.subject;
    let mut rec = String::new();
    if let Some(a) = &s.age {
        let _ = write!(rec, " age=\"{}\"", attr(a));
    }
    if let Some(x) = &s.sex {
        let _ = write!(rec, " sex=\"{}\"", attr(x));
    }
    if let Some(h) = s.height {
        let _ = write!(rec, " height=\"{}\"", num(h));
    }
    if let Some(m) = s.mass.filter(|m| m.is_finite()) {
        let _ = write!(rec, " mass=\"{}\"", num(m));
    }
    let _ = writeln!(out, "  <subject{rec}/>");

    for (ms, rm) in spec.muscles.iter().zip(&base.muscles) {
        muscle_xml(&mut out, ms, rm, k);
    }
    for g in &spec.groups {
        let members: Vec<&str> = g.muscles.iter().map(|m| m.value.as_str()).collect();
        let _ = writeln!(
            out,
            "  <group name=\"{}\" muscles=\"{}\"/>",
            attr(&g.name.value),
            attr(&members.join(" "))
        );
    }
    variants_xml(&mut out, spec, kept);
    out.push_str("</musclesim-model>\n");
    out
}

/// A variant's overrides as the values they resolve to (`resolved` = the source resolved with
/// the variant for this subject): one entry per setting and per (muscle, parameter) it
/// touches, in first-mention order.
fn variant_sets(
    spec: &MuscleFile,
    sets: &[Override],
    resolved: &Resolved,
) -> Vec<(String, String)> {
    let mut seen: BTreeMap<String, ()> = BTreeMap::new();
    let mut out = Vec::new();
    let mut push = |n: String, v: String, out: &mut Vec<(String, String)>| {
        if seen.insert(n.clone(), ()).is_none() {
            out.push((n, v));
        }
    };
    for o in sets {
        match &o.target {
            OverrideTarget::Setting(s) => {
                let v = resolved.settings.get(*s);
                push(s.name().to_string(), v.to_string(), &mut out);
            }
            OverrideTarget::Param { muscle, param } => {
                for (ms, rm) in spec.muscles.iter().zip(&resolved.muscles) {
                    if muscle.as_ref().is_some_and(|m| m != &ms.name.value) {
                        continue;
                    }
                    push(
                        format!("{}.{}", ms.name.value, param.name()),
                        num(rm.params.get(*param)),
                        &mut out,
                    );
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::subject::SubjectRequest;

    const URDF: &str = include_str!("../models/thelen2003/ankle.urdf");
    const MUSCLES: &str = include_str!("../models/thelen2003/muscles.xml");

    fn sources() -> (TextSource, TextSource) {
        (
            TextSource {
                name: "ankle.urdf".into(),
                text: URDF.into(),
            },
            TextSource {
                name: "muscles.xml".into(),
                text: MUSCLES.into(),
            },
        )
    }

    #[test]
    fn numbers_round_trip() {
        for v in [
            0.09 * 1.62 / 1.75,
            1e-300,
            -0.0,
            1.0 / 3.0,
            123456789.123,
            f64::MIN_POSITIVE,
        ] {
            let t = num(v);
            assert_eq!(t.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{t}");
        }
        assert_eq!(num(1050.0), "1050.0");
    }

    #[test]
    fn attributes_and_comments_are_escaped() {
        assert_eq!(attr("a<b&\"c\""), "a&lt;b&amp;&quot;c&quot;");
        let c = comment(&["x --- y--".to_string()], "");
        let body = &c["<!--".len()..c.len() - "-->\n".len()];
        assert!(!body.contains("--"), "{c}");
    }

    #[test]
    fn young_female_values_and_determinism() {
        let (u, m) = sources();
        let opts = LoadOptions {
            subject: SubjectRequest::new("young", "female"),
            ..Default::default()
        };
        let a = scale_files(&u, &m, &opts, "ankle.urdf").unwrap();
        let b = scale_files(&u, &m, &opts, "ankle.urdf").unwrap();
        assert_eq!(a, b);
        assert!((a.subject.length_scale - 1.62 / 1.75).abs() < 1e-15);
        assert_eq!(a.variants, ["literal", "best-fit", "opensim"]);
        assert!(!a.muscles_text.contains("<subjects"));
        assert!(a
            .muscles_text
            .contains("<subject age=\"young\" sex=\"female\" height=\"1.62\""));
        let l0 = num(0.09 * (1.62 / 1.75));
        assert!(a.muscles_text.contains(&format!("l0=\"{l0}\"")), "{l0}");
        assert!(a.muscles_text.contains("f0=\"1050.0\""));
        // The gastrocnemius override of best-fit is a ratio: invariant with height.
        assert!(a
            .muscles_text
            .contains("<set name=\"gastrocnemius.tendon_slack_ratio\" value=\"8.051\"/>"));
        // Joints keep their limits; the fixed joints have none in the source.
        assert_eq!(a.urdf_text.matches("<limit ").count(), 2);
    }

    /// Issue 12: `scale` parsed its sources again and again (to compile, for the muscle file's
    /// rules, for the URDF it writes, twice per kept variant). It now takes the one parse: with
    /// the source texts replaced after parsing, it writes the same files (a parse of a source
    /// text would fail), and only the texts' hashes in the headers change.
    #[test]
    fn scale_takes_the_one_parse_of_its_sources() {
        let (u, m) = sources();
        let opts = LoadOptions {
            subject: SubjectRequest::new("old", "female"),
            ..Default::default()
        };
        let want = scale_files(&u, &m, &opts, "ankle.urdf").unwrap();
        let mut spec = ModelSpec::parse(u, m).unwrap();
        spec.urdf.source.text = "not a URDF".into();
        spec.muscles.source.text = "not a muscle file".into();
        let got = scale_spec(&spec, &opts, "ankle.urdf").unwrap_or_else(|d| panic!("{d}"));
        assert_eq!(got.variants, ["literal", "best-fit", "opensim"]);
        let unhashed = |t: &str| -> Vec<String> {
            t.lines()
                .filter(|l| !l.contains("sha256"))
                .map(str::to_string)
                .collect()
        };
        for (a, b) in [
            (&got.urdf_text, &want.urdf_text),
            (&got.muscles_text, &want.muscles_text),
        ] {
            assert_eq!(unhashed(a), unhashed(b));
            assert_ne!(a, b, "the headers hash the texts given");
            assert!(a.contains(&sha256_hex("not a URDF")));
        }
    }

    #[test]
    fn one_subject_file_cannot_be_scaled() {
        let (u, m) = sources();
        let opts = LoadOptions {
            subject: SubjectRequest::new("old", "male"),
            ..Default::default()
        };
        let a = scale_files(&u, &m, &opts, "ankle.urdf").unwrap();
        let again = scale_files(
            &TextSource {
                name: "ankle.urdf".into(),
                text: a.urdf_text.clone(),
            },
            &TextSource {
                name: "scaled.xml".into(),
                text: a.muscles_text.clone(),
            },
            &LoadOptions::default(),
            "ankle.urdf",
        )
        .unwrap_err();
        assert!(again.iter().any(|d| d.code == "no-subject-rules"));
    }

    const ODD_URDF: &str = r#"<?xml version="1.0"?>
<robot name="odd &amp; ends">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base">
    <inertial><origin xyz="0 0 0.1" rpy="0.1 0 0"/><mass value="2"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial>
    <visual><geometry><mesh filename="base.stl" scale="1 1 1"/></geometry></visual>
  </link>
  <link name="slider">
    <inertial><origin xyz="0.05 0 0" rpy="0 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <link name="arm">
    <inertial><origin xyz="0.2 0 0" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="tip">
    <inertial><origin xyz="0.01 0 0" rpy="0 0 0"/><mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="slider"/><origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.1" upper="0.2" effort="10" velocity="1"/>
    <dynamics damping="0.1"/>
  </joint>
  <joint name="swing" type="revolute">
    <parent link="slider"/><child link="arm"/><origin xyz="0.1 0 0" rpy="0 0 0.2"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="arm"/><child link="tip"/><origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
</robot>
"#;

    const ODD_MUSCLES: &str = r#"<musclesim-model format="1" name="odd" urdf="odd.urdf">
  <defaults tau_act="0.015" tau_deact="0.05" vmax="10" eps0_muscle="0.6" flen="1.4" k_pe="5"
            gamma="0.45" a_f="0.25" eps0_tendon="0.04" f_toe="0.33" k_toe="3"/>
  <muscle name="a" f0="500" l0="0.1" tendon_slack="0.13" pennation_deg="5" acknowledge="moment-arm-sign">
    <point link="base" xyz="0.02 0.03 0.05"/>
    <point link="arm" xyz="0.25 0.02 0" joint="swing" min="-1" max="1"/>
    <point link="arm" xyz="0.3 0.03 0"/>
  </muscle>
  <muscle name="b" f0="300" l0="0.07" tendon_slack_ratio="1.5" pennation_deg="0">
    <point link="slider" xyz="0.0 0.04 0"/>
    <point link="arm" xyz="0.2 0.04 0"/>
  </muscle>
  <subjects reference_height="1.8" reference_mass="80" default_age="young" default_sex="m">
    <age name="young"/>
    <age name="old"><scale param="f0" factor="0.7"/><scale param="tendon_slack_ratio" factor="1.1"/></age>
    <sex name="m" height="1.8"/>
    <sex name="f" height="1.6"><scale param="f0" factor="0.75"/></sex>
  </subjects>
  <variants default="strong">
    <variant name="strong"><set name="f0" value="900"/><set name="minimum_activation" value="0.01"/></variant>
    <variant name="ratio"><set name="a.tendon_slack_ratio" value="1.2"/></variant>
  </variants>
</musclesim-model>
"#;

    #[test]
    fn odd_urdf_and_absolute_slack_survive_scaling() {
        let u = TextSource {
            name: "odd.urdf".into(),
            text: ODD_URDF.into(),
        };
        let m = TextSource {
            name: "odd.xml".into(),
            text: ODD_MUSCLES.into(),
        };
        for request in [
            SubjectRequest::new("old", "f"),
            SubjectRequest {
                age: Some("old".into()),
                sex: Some("m".into()),
                height: Some(1.93),
                mass: Some(91.0),
                reference_height: None,
            },
        ] {
            let opts = LoadOptions {
                subject: request,
                ..Default::default()
            }
            .with_sets(&[
                "b.f0=350".to_string(),
                "minimum_activation=0.02".to_string(),
            ])
            .unwrap();
            // scale_files itself checks that every variant loads into the source's model.
            let f = scale_files(&u, &m, &opts, "odd.urdf").unwrap_or_else(|d| panic!("{d}"));
            let k = f.subject.length_scale;
            assert_eq!(f.variants, ["strong", "ratio"]);
            // The slack length given in metres: 0.13 m x 1.1 (old) x k, exactly as in memory.
            let (mem, _) = compile::compile(&u, &m, &opts).unwrap();
            let (written, _) = compile::compile(
                &TextSource {
                    name: "odd.urdf".into(),
                    text: f.urdf_text.clone(),
                },
                &TextSource {
                    name: "scaled.xml".into(),
                    text: f.muscles_text.clone(),
                },
                &LoadOptions::default(),
            )
            .unwrap();
            let slack = |x: &Model| x.muscles[0].muscle.params().tendon_slack;
            assert_eq!(slack(&written).to_bits(), slack(&mem).to_bits());
            assert!((slack(&written) - 0.13 * 1.1 * k).abs() < 1e-15);
            assert!(f.muscles_text.contains("acknowledge=\"moment-arm-sign\""));
            assert!(f
                .muscles_text
                .contains("joint=\"swing\" min=\"-1.0\" max=\"1.0\""));
            // Only the prismatic joint had a limit; its bounds scale with k.
            assert_eq!(f.urdf_text.matches("<limit ").count(), 1);
            assert!(f
                .urdf_text
                .contains(&format!("lower=\"{}\"", num(-0.1 * k))));
            assert!(f
                .urdf_text
                .contains("1 visual and 1 collision element(s), 1 material(s)"));
            assert!(f.urdf_text.contains("<robot name=\"odd &amp; ends\">"));
            assert!(!f.urdf_text.contains("<visual"));
            // An override of every muscle is re-expressed per muscle (the old rule scales it,
            // and `--set b.f0` wins over the variant for b).
            let female = f.subject.sex.as_deref() == Some("f");
            let rules = |x: f64| if female { x * 0.7 * 0.75 } else { x * 0.7 };
            assert!(f.muscles_text.contains(&format!(
                "<set name=\"a.f0\" value=\"{}\"/>",
                num(rules(900.0))
            )));
            assert!(f.muscles_text.contains(&format!(
                "<set name=\"b.f0\" value=\"{}\"/>",
                num(rules(350.0))
            )));
            assert!(f
                .muscles_text
                .contains("<set name=\"minimum_activation\" value=\"0.02\"/>"));
        }
    }

    #[test]
    fn the_self_check_sees_a_different_model() {
        let (u, m) = sources();
        let young = compile::compile(&u, &m, &LoadOptions::default()).unwrap().0;
        let old = compile::compile(
            &u,
            &m,
            &LoadOptions {
                subject: SubjectRequest::new("old", "male"),
                ..Default::default()
            },
        )
        .unwrap()
        .0;
        assert!(same_model(&young, &young.clone(), "x").is_ok());
        let e = same_model(&young, &old, "x").unwrap_err();
        assert!(e.iter().any(|d| d.code == "scale-mismatch"));
    }
}
