//! The muscle file as written: muscles (Table 2 parameters, path points on URDF links),
//! modelling settings, model-level defaults (Appendix constants), subject rules (Table 1, sex and
//! height scaling) and named variants. Every element keeps its source span so that later checks
//! in `compile` still point at file:line:column.
//!
//! The reader is strict: unknown elements and attributes are errors (XML namespace and
//! schema-instance attributes excepted). All problems of a file are collected in one run.

use std::collections::BTreeMap;

mod geometry;
mod group;
pub use geometry::{
    AxisSpec, MovingSpec, ShapeSpec, SurfaceSpec, WrapMethod, WrapSpec, OBSTACLE_ELEMENTS,
    SURFACE_ELEMENTS,
};
pub use group::MuscleGroupSpec;

use super::format::FormatVersions;
use super::params::{parse_override_name, OverrideTarget, Param, Setting, SettingValue};
use super::reader::{check_children, check_root, AttrReader, Spanned};
use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, LineIndex, Span};
use crate::muscle::{ParamSet, TendonSlack, TENDON_SLACK_LENGTH};
use crate::names::{check_model_name, check_path_name};
use crate::spec::xml::{self, Element};

/// The muscle file's format versions (see [`crate::spec::format`]). Version 2 (the format
/// contract of the geometry, coupling and import work) adds per-muscle settings,
/// `initial_activation` and the geometry elements (wrapping surfaces, moving points, path
/// wraps; [`geometry`]); a format-1 file using them is `format-too-old`
/// ([`check_format_features`], `geometry::check_format1`). Older versions stay read.
pub const FORMATS: FormatVersions = FormatVersions {
    what: "muscle file",
    oldest: 1,
    current: 2,
};

/// The format version this musclesim writes.
pub const FORMAT_VERSION: u32 = FORMATS.current;

/// A whole muscle file.
#[derive(Clone, Debug)]
pub struct MuscleFile {
    pub index: LineIndex,
    /// The format version the file declares (one of [`FORMATS`]).
    pub format: u32,
    pub root: Span,
    pub name: Option<String>,
    /// The URDF, relative to the muscle file.
    pub urdf: Spanned<String>,
    /// `balance_inertia`: balance the URDF's non-physical inertias instead of refusing them
    /// (see [`crate::dynamics::inertia`]).
    pub balance_inertia: Option<Spanned<bool>>,
    pub gravity: Option<Spanned<[f64; 3]>>,
    pub settings: BTreeMap<Setting, Spanned<SettingValue>>,
    pub defaults: BTreeMap<Param, Spanned<f64>>,
    pub muscles: Vec<MuscleSpec>,
    /// The wrapping surfaces (format 2), in file order.
    pub surfaces: Vec<SurfaceSpec>,
    pub subjects: Option<SubjectRules>,
    /// Set in files written by `musclesim scale`: the one subject they describe.
    pub subject: Option<SubjectRecord>,
    pub variants: Vec<Variant>,
    pub default_variant: Option<Spanned<String>>,
    /// `<coupling>` elements (format 2): dependent joints as functions of coordinates.
    pub couplings: Vec<super::coupling::CouplingSpec>,
    /// `<group>` elements (format 2): named sets of muscles, in file order.
    pub groups: Vec<MuscleGroupSpec>,
}

#[derive(Clone, Debug)]
pub struct MuscleSpec {
    pub name: Spanned<String>,
    pub span: Span,
    /// Parameters given on the muscle element.
    pub params: BTreeMap<Param, Spanned<f64>>,
    /// The tendon slack as written: `tendon_slack_ratio` (a ratio) or `tendon_slack` (m).
    pub tendon_slack: Option<Spanned<TendonSlack>>,
    /// Settings given on the muscle element (format 2): they replace the model-level ones for
    /// this muscle (an override of a setting still applies to every muscle).
    pub settings: BTreeMap<Setting, Spanned<SettingValue>>,
    /// The path points (`<point>` and `<moving_point>`), in file order.
    pub points: Vec<PointSpec>,
    /// The path wraps (format 2), in file order (the order they are applied in).
    pub wraps: Vec<WrapSpec>,
    /// Warning codes the file acknowledges for this muscle.
    pub acknowledge: Vec<String>,
}

#[derive(Clone, Debug)]
pub struct PointSpec {
    pub span: Span,
    pub link: Spanned<String>,
    /// Position in the link frame (m); zero for a moving point (at the element), whose
    /// position is `moving`'s functions.
    pub xyz: Spanned<[f64; 3]>,
    pub condition: Option<ConditionSpec>,
    /// A `<moving_point>` (format 2): x, y, z as functions of coordinates.
    pub moving: Option<MovingSpec>,
}

/// The point is part of the path while `min <= q(joint) <= max` (rad or m).
#[derive(Clone, Debug)]
pub struct ConditionSpec {
    pub joint: Spanned<String>,
    pub min: Spanned<f64>,
    pub max: Spanned<f64>,
}

#[derive(Clone, Debug)]
pub struct SubjectRules {
    pub span: Span,
    pub reference_height: Spanned<f64>,
    pub reference_mass: Option<Spanned<f64>>,
    pub mass_exponent: Spanned<f64>,
    pub default_age: Option<Spanned<String>>,
    pub default_sex: Option<Spanned<String>>,
    pub ages: Vec<Group>,
    pub sexes: Vec<Group>,
}

/// A named age group or sex with its rules.
#[derive(Clone, Debug)]
pub struct Group {
    pub name: Spanned<String>,
    pub span: Span,
    pub description: Option<String>,
    /// Default height of the group (sexes only), m.
    pub height: Option<Spanned<f64>>,
    pub rules: Vec<Rule>,
}

#[derive(Clone, Debug)]
pub struct Rule {
    pub span: Span,
    pub param: Spanned<Param>,
    /// Applies to one muscle, or all when `None`.
    pub muscle: Option<Spanned<String>>,
    pub op: RuleOp,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RuleOp {
    Set(f64),
    Scale(f64),
}

/// The subject a scaled file was made for (informational; it carries no rules).
#[derive(Clone, Debug)]
pub struct SubjectRecord {
    pub span: Span,
    pub age: Option<String>,
    pub sex: Option<String>,
    pub height: Option<f64>,
    pub mass: Option<f64>,
}

#[derive(Clone, Debug)]
pub struct Variant {
    pub name: Spanned<String>,
    pub description: Option<String>,
    pub sets: Vec<Override>,
}

/// One `name=value` override, from a variant, `--set` or `--set-after`.
#[derive(Clone, Debug)]
pub struct Override {
    pub target: OverrideTarget,
    pub value: String,
    /// Where it came from (a variant's `<set>`); `None` for the command line.
    pub span: Option<Span>,
    pub origin: String,
    /// When it applies, relative to the subject rules.
    pub stage: Stage,
}

/// When an override applies (see [`crate::subject`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Stage {
    /// Before the subject rules, on the file as written (a variant's `<set>`, `--set`): a rule
    /// may replace it.
    #[default]
    BeforeRules,
    /// After the subject rules and height scaling (`--set-after`): the subject's final value.
    AfterRules,
}

impl MuscleFile {
    /// Muscle `i`'s parameters as written: its own attributes, else `<defaults>`. `Err` lists
    /// the parameters neither gives (the reader reports them as `missing-parameter`).
    pub fn params_as_written(&self, i: usize) -> Result<ParamSet, Vec<Param>> {
        let m = &self.muscles[i];
        let get = |p: Param| {
            m.params
                .get(&p)
                .or_else(|| self.defaults.get(&p))
                .map(|s| s.value)
        };
        match &m.tendon_slack {
            Some(slack) => ParamSet::from_lookup(get, slack.value),
            None => match ParamSet::from_lookup(get, TendonSlack::Ratio(f64::NAN)) {
                Ok(_) => Err(vec![Param::TendonSlackRatio]),
                Err(mut missing) => {
                    missing.insert(0, Param::TendonSlackRatio);
                    Err(missing)
                }
            },
        }
    }
}

/// `missing-parameter` at the muscle: neither it nor `<defaults>` gives `p`.
pub fn missing_parameter(m: &MuscleSpec, p: Param) -> Diagnostic {
    Diagnostic::error(
        "missing-parameter",
        Some(m.span.clone()),
        format!("muscle `{}` has no value for `{p}`", m.name.value),
    )
    .with_expected(format!("`{p}` on the muscle or in `<defaults>`"))
}

/// Read and check a muscle file's text. `file` is the name used in diagnostics.
pub fn parse(file: &str, text: &str) -> Result<(MuscleFile, Diagnostics), Diagnostics> {
    let index = LineIndex::new(file, text);
    let root = xml::parse_strict(&index, &xml::Limits::default())?;
    let mut d = Diagnostics::new();
    let spec = read_root(&index, &root, &mut d);
    match spec {
        Some(s) if !d.has_errors() => Ok((s, d)),
        _ => Err(d),
    }
}

const ROOT_ATTRS: &[&str] = &["format", "name", "urdf", "balance_inertia"];
const ROOT_CHILDREN: &[&str] = &[
    "gravity",
    "settings",
    "defaults",
    "wrap_cylinder",
    "wrap_sphere",
    "wrap_ellipsoid",
    "wrap_torus",
    "wrap_cylinder_obst",
    "wrap_sphere_obst",
    "wrap_double_cylinder_obst",
    "muscle",
    "subjects",
    "subject",
    "variants",
    "coupling",
    "group",
];

fn read_root(index: &LineIndex, root: &Element, d: &mut Diagnostics) -> Option<MuscleFile> {
    if !check_root(root, "musclesim-model", d) {
        return None;
    }
    let mut r = AttrReader::new(root);
    let format = FORMATS.read(&mut r, d);
    let name = r.string("name").map(|s| s.value);
    let urdf = r.required_string("urdf", d);
    let balance_inertia = r.boolean("balance_inertia", d);
    r.finish(ROOT_ATTRS, d);
    check_children(root, ROOT_CHILDREN, d);
    if format == Some(1) {
        geometry::check_format1(root, d);
    }

    let Children {
        gravity,
        settings,
        defaults,
        muscles,
        surfaces,
        subjects,
        subject,
        variants,
        default_variant,
        couplings,
        groups,
    } = read_children(root, d);
    geometry::check_wraps(
        root,
        &surfaces,
        muscles
            .iter()
            .flat_map(|m| m.wraps.iter().map(|w| (m.name.value.as_str(), w))),
        d,
    );

    let file = MuscleFile {
        index: index.clone(),
        format: format.unwrap_or(FORMAT_VERSION),
        root: root.span.clone(),
        name,
        urdf: urdf.clone().unwrap_or(Spanned {
            value: String::new(),
            span: root.span.clone(),
        }),
        balance_inertia,
        gravity,
        settings,
        defaults,
        muscles,
        surfaces,
        subjects,
        subject,
        variants,
        default_variant,
        couplings,
        groups,
    };
    group::check_groups(&file.groups, &file.muscles, file.format, d);
    check_default_variant(&file, d);
    check_subject_kind(&file, &root.name_span, d);
    check_variant_muscles(&file, d);
    check_rule_muscles(&file, d);
    check_format_features(&file, d);
    // Only on an otherwise clean file: a parameter written with a bad value, or a missing
    // required attribute, is reported already.
    if !d.has_errors() {
        check_complete(&file, d);
    }
    // A missing `urdf` is reported already; the file is unusable without it.
    urdf?;
    Some(file)
}

/// What the root's children hold, as read.
struct Children {
    gravity: Option<Spanned<[f64; 3]>>,
    settings: BTreeMap<Setting, Spanned<SettingValue>>,
    defaults: BTreeMap<Param, Spanned<f64>>,
    muscles: Vec<MuscleSpec>,
    surfaces: Vec<SurfaceSpec>,
    subjects: Option<SubjectRules>,
    subject: Option<SubjectRecord>,
    variants: Vec<Variant>,
    default_variant: Option<Spanned<String>>,
    couplings: Vec<super::coupling::CouplingSpec>,
    groups: Vec<MuscleGroupSpec>,
}

/// Every child of the root, in document order (a repeated once-only element is reported).
fn read_children(root: &Element, d: &mut Diagnostics) -> Children {
    let mut gravity = None;
    let mut settings = BTreeMap::new();
    let mut defaults = BTreeMap::new();
    let mut muscles: Vec<MuscleSpec> = Vec::new();
    let mut surfaces = Vec::new();
    let mut subjects = None;
    let mut subject = None;
    let mut variants = Vec::new();
    let mut default_variant = None;
    let mut seen_variants = false;
    let mut couplings = Vec::new();
    let mut groups = Vec::new();

    for c in &root.children {
        match c.name.as_str() {
            "gravity" => {
                once(c, gravity.is_some(), d);
                gravity = read_gravity(c, d);
            }
            "settings" => {
                once(c, !settings.is_empty(), d);
                read_settings(c, &mut settings, d);
            }
            "defaults" => {
                once(c, !defaults.is_empty(), d);
                read_defaults(c, &mut defaults, d);
            }
            "muscle" => push_muscle(&mut muscles, read_muscle(c, d), d),
            n if SURFACE_ELEMENTS.contains(&n) => surfaces.extend(geometry::read_surface(c, d)),
            n if OBSTACLE_ELEMENTS.iter().any(|(o, _)| *o == n) => geometry::refuse_obstacle(c, d),
            "subjects" => {
                once(c, subjects.is_some(), d);
                subjects = read_subjects(c, d);
            }
            "subject" => {
                once(c, subject.is_some(), d);
                subject = Some(read_subject_record(c, d));
            }
            "variants" => {
                once(c, seen_variants, d);
                seen_variants = true;
                default_variant = read_variants(c, &mut variants, d);
            }
            "coupling" => couplings.extend(super::coupling::read_coupling(c, d)),
            "group" => groups.extend(group::read_group(c, d)),
            _ => {}
        }
    }
    Children {
        gravity,
        settings,
        defaults,
        muscles,
        surfaces,
        subjects,
        subject,
        variants,
        default_variant,
        couplings,
        groups,
    }
}

/// What format 2 added, each at its attribute, is `format-too-old` in a format-1 file: the
/// per-muscle settings and `initial_activation` (model level or per muscle), and `<coupling>`.
pub fn check_format_features(file: &MuscleFile, d: &mut Diagnostics) {
    if file.format >= 2 {
        return;
    }
    let model_level = file
        .settings
        .get(&Setting::InitialActivation)
        .map(|v| (v.span.clone(), Setting::InitialActivation.name()));
    let per_muscle = file
        .muscles
        .iter()
        .flat_map(|m| m.settings.iter())
        .map(|(s, v)| (v.span.clone(), s.name()));
    for (span, what) in model_level.into_iter().chain(per_muscle) {
        d.push(too_old(span, &format!("`{what}` here")));
    }
    for c in &file.couplings {
        d.push(too_old(c.span.clone(), "`<coupling>`"));
    }
}

/// `format-too-old` at `span`: `what` needs format 2.
pub fn too_old(span: Span, what: &str) -> Diagnostic {
    Diagnostic::error(
        "format-too-old",
        Some(span),
        format!("{what} needs muscle file format 2; the file declares format 1"),
    )
    .with_expected("format=\"2\" on `<musclesim-model>`")
    .with_hint("set format=\"2\"")
}

/// The default variant is one of the file's (else `unknown-variant`).
fn check_default_variant(file: &MuscleFile, d: &mut Diagnostics) {
    if let Some(dv) = &file.default_variant {
        if !file.variants.iter().any(|v| v.name.value == dv.value) {
            let names: Vec<&str> = file
                .variants
                .iter()
                .map(|v| v.name.value.as_str())
                .collect();
            let mut diag = Diagnostic::error(
                "unknown-variant",
                Some(dv.span.clone()),
                format!("the default variant `{}` is not defined", dv.value),
            )
            .with_expected(super::reader::one_of(&names));
            if let Some(h) = did_you_mean(&dv.value, names.iter().copied()) {
                diag = diag.with_hint(h);
            }
            d.push(diag);
        }
    }
}

/// A file has `<subject>` or `<subjects>`, not both; a file without muscles is a warning.
fn check_subject_kind(file: &MuscleFile, file_root_name: &Span, d: &mut Diagnostics) {
    if file.subjects.is_some() && file.subject.is_some() {
        if let Some(s) = &file.subject {
            d.push(Diagnostic::error(
                "subject-and-rules",
                Some(s.span.clone()),
                "a file describes either one subject (`<subject>`) or subject rules (`<subjects>`), not both",
            ));
        }
    }
    if file.muscles.is_empty() && !d.has_errors() {
        d.push(Diagnostic::warning(
            "no-muscles",
            Some(file_root_name.clone()),
            "the file defines no muscle",
        ));
    }
}

/// Variant overrides that name a muscle name one of the file's (else `unknown-muscle`).
fn check_variant_muscles(file: &MuscleFile, d: &mut Diagnostics) {
    // Variant overrides that name a muscle must name one of the file's.
    for v in &file.variants {
        for o in &v.sets {
            if let OverrideTarget::Param {
                muscle: Some(m), ..
            } = &o.target
            {
                if !file.muscles.iter().any(|x| &x.name.value == m) {
                    let names: Vec<&str> =
                        file.muscles.iter().map(|x| x.name.value.as_str()).collect();
                    let mut diag = Diagnostic::error(
                        "unknown-muscle",
                        o.span.clone(),
                        format!(
                            "variant `{}` sets a parameter of unknown muscle `{m}`",
                            v.name.value
                        ),
                    )
                    .with_expected(super::reader::one_of(&names));
                    if let Some(h) = did_you_mean(m, names.iter().copied()) {
                        diag = diag.with_hint(h);
                    }
                    d.push(diag);
                }
            }
        }
    }
}

/// Subject rules that name a muscle name one of the file's (else `unknown-muscle`).
fn check_rule_muscles(file: &MuscleFile, d: &mut Diagnostics) {
    if let Some(s) = &file.subjects {
        for g in s.ages.iter().chain(&s.sexes) {
            for rule in &g.rules {
                if let Some(m) = &rule.muscle {
                    if !file.muscles.iter().any(|x| x.name.value == m.value) {
                        let names: Vec<&str> =
                            file.muscles.iter().map(|x| x.name.value.as_str()).collect();
                        let mut diag = Diagnostic::error(
                            "unknown-muscle",
                            Some(m.span.clone()),
                            format!(
                                "rule of `{}` names unknown muscle `{}`",
                                g.name.value, m.value
                            ),
                        )
                        .with_expected(super::reader::one_of(&names));
                        if let Some(h) = did_you_mean(&m.value, names.iter().copied()) {
                            diag = diag.with_hint(h);
                        }
                        d.push(diag);
                    }
                }
            }
        }
    }
}

/// Every muscle has every parameter, on itself or in `<defaults>` (a muscle without any slack
/// is `missing-attribute` already).
fn check_complete(file: &MuscleFile, d: &mut Diagnostics) {
    for (i, m) in file.muscles.iter().enumerate() {
        if let Err(missing) = file.params_as_written(i) {
            for p in missing {
                if p != Param::TendonSlackRatio {
                    d.push(missing_parameter(m, p));
                }
            }
        }
    }
}

/// `<gravity xyz>` (m/s^2).
fn read_gravity(c: &Element, d: &mut Diagnostics) -> Option<Spanned<[f64; 3]>> {
    let mut r = AttrReader::new(c);
    if c.attr("xyz").is_none() {
        missing(c, "xyz", d);
    }
    let gravity = r.vector3("xyz", d);
    r.finish(&["xyz"], d);
    check_children(c, &[], d);
    gravity
}

/// `<defaults>`: model-level parameter values, each range-checked at its attribute.
fn read_defaults(c: &Element, defaults: &mut BTreeMap<Param, Spanned<f64>>, d: &mut Diagnostics) {
    let mut r = AttrReader::new(c);
    for p in Param::ALL {
        if let Some(v) = r.number(p.name(), d) {
            check_param(p, &v, d);
            defaults.insert(p, v);
        }
    }
    let known: Vec<&str> = Param::names().collect();
    r.finish(&known, d);
    check_children(c, &[], d);
}

/// Add a read muscle (a second of the same name is `duplicate-muscle`).
fn push_muscle(muscles: &mut Vec<MuscleSpec>, m: Option<MuscleSpec>, d: &mut Diagnostics) {
    if let Some(m) = m {
        if let Some(prev) = muscles.iter().find(|p| p.name.value == m.name.value) {
            d.push(
                Diagnostic::error(
                    "duplicate-muscle",
                    Some(m.name.span.clone()),
                    format!(
                        "muscle `{}` is defined twice (first at line {})",
                        m.name.value, prev.name.span.line
                    ),
                )
                .with_expected("unique muscle names"),
            );
        }
        muscles.push(m);
    }
}

/// `<subject>`: the one subject a scaled file describes.
fn read_subject_record(c: &Element, d: &mut Diagnostics) -> SubjectRecord {
    let mut r = AttrReader::new(c);
    let age = r.string("age").map(|s| s.value);
    let sex = r.string("sex").map(|s| s.value);
    let height = r.number("height", d).map(|s| s.value);
    let mass = r.number("mass", d).map(|s| s.value);
    r.finish(&["age", "sex", "height", "mass"], d);
    check_children(c, &[], d);
    SubjectRecord {
        span: c.span.clone(),
        age,
        sex,
        height,
        mass,
    }
}

/// `<variants>`: each `<variant>` (a repeated name is `duplicate-variant`); the default's name.
fn read_variants(
    c: &Element,
    variants: &mut Vec<Variant>,
    d: &mut Diagnostics,
) -> Option<Spanned<String>> {
    let mut r = AttrReader::new(c);
    let default_variant = r.string("default");
    r.finish(&["default"], d);
    check_children(c, &["variant"], d);
    for v in c.children_named("variant") {
        if let Some(v) = read_variant(v, d) {
            if variants
                .iter()
                .any(|x: &Variant| x.name.value == v.name.value)
            {
                d.push(Diagnostic::error(
                    "duplicate-variant",
                    Some(v.name.span.clone()),
                    format!("variant `{}` is defined twice", v.name.value),
                ));
            }
            variants.push(v);
        }
    }
    default_variant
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

fn once(el: &Element, seen: bool, d: &mut Diagnostics) {
    if seen {
        d.push(Diagnostic::error(
            "duplicate-element",
            Some(el.name_span.clone()),
            format!("`<{}>` may appear only once", el.name),
        ));
    }
}

fn check_param(p: Param, v: &Spanned<f64>, d: &mut Diagnostics) {
    if let Err(what) = p.check(v.value) {
        d.push(
            Diagnostic::error(
                "out-of-range",
                Some(v.span.clone()),
                format!("`{p}` = {} is out of range", v.value),
            )
            .with_expected(what),
        );
    }
}

fn read_settings(
    c: &Element,
    out: &mut BTreeMap<Setting, Spanned<SettingValue>>,
    d: &mut Diagnostics,
) {
    let mut r = AttrReader::new(c);
    read_setting_attrs(&mut r, out, d);
    let known: Vec<&str> = Setting::names().collect();
    r.finish(&known, d);
    check_children(c, &[], d);
}

/// Every setting attribute `r` holds (of `<settings>` or a `<muscle>`), parsed and
/// range-checked (`bad-setting` at the value).
fn read_setting_attrs(
    r: &mut AttrReader,
    out: &mut BTreeMap<Setting, Spanned<SettingValue>>,
    d: &mut Diagnostics,
) {
    for s in Setting::ALL {
        if let Some(v) = r.string(s.name()) {
            match s.parse(&v.value) {
                Ok(val) => {
                    out.insert(
                        s,
                        Spanned {
                            value: val,
                            span: v.span,
                        },
                    );
                }
                Err(what) => d.push(
                    Diagnostic::error(
                        "bad-setting",
                        Some(v.span),
                        format!("`{s}` = `{}` is not valid", v.value),
                    )
                    .with_expected(what),
                ),
            }
        }
    }
}

const MUSCLE_EXTRA: &[&str] = &["name", "tendon_slack", "acknowledge"];

/// The warning codes a muscle's `acknowledge` may name: the per-muscle warnings of
/// `check::semantic_warnings` (a test there keeps this list and its codes equal).
pub const ACKNOWLEDGEABLE: &[&str] = &[
    "far-path-point",
    "tendon-slack",
    "fiber-length-range",
    "moment-arm-sign",
    "large-moment-arm",
    "no-equilibrium",
    "inside-surface",
    "wrap-never-engages",
    "quadrant-jump",
];

/// The muscle's tendon slack: its `tendon_slack_ratio` (in `params`) or its `tendon_slack`
/// length, range-checked; `None` when neither or both are given (reported by the caller).
fn read_slack(
    r: &mut AttrReader,
    params: &BTreeMap<Param, Spanned<f64>>,
    d: &mut Diagnostics,
) -> Option<Spanned<TendonSlack>> {
    let slack_length = r.number(TENDON_SLACK_LENGTH.name, d);
    if let Some(ts) = &slack_length {
        if !TENDON_SLACK_LENGTH.range.contains(ts.value) {
            d.push(
                Diagnostic::error(
                    "out-of-range",
                    Some(ts.span.clone()),
                    format!("`tendon_slack` = {} is out of range", ts.value),
                )
                .with_expected(format!("a length {} m", TENDON_SLACK_LENGTH.range)),
            );
        }
    }
    match (params.get(&Param::TendonSlackRatio), slack_length) {
        (Some(r), None) => Some(Spanned {
            value: TendonSlack::Ratio(r.value),
            span: r.span.clone(),
        }),
        (None, Some(l)) => Some(Spanned {
            value: TendonSlack::Length(l.value),
            span: l.span,
        }),
        _ => None,
    }
}

/// The `acknowledge` codes of a muscle (an unknown one is `unknown-code` at its token).
fn read_acknowledge(r: &mut AttrReader, d: &mut Diagnostics) -> Vec<String> {
    let mut acknowledge = Vec::new();
    if let Some(a) = r.string("acknowledge") {
        for (span, code) in super::reader::token_spans(&a) {
            if ACKNOWLEDGEABLE.contains(&code.as_str()) {
                acknowledge.push(code);
                continue;
            }
            let mut diag = Diagnostic::error(
                "unknown-code",
                Some(span),
                format!("`acknowledge` names `{code}`, which is no warning a muscle can have"),
            )
            .with_expected(super::reader::one_of(ACKNOWLEDGEABLE));
            if let Some(h) = did_you_mean(&code, ACKNOWLEDGEABLE.iter().copied()) {
                diag = diag.with_hint(h);
            }
            d.push(diag);
        }
    }
    acknowledge
}

fn read_muscle(c: &Element, d: &mut Diagnostics) -> Option<MuscleSpec> {
    let mut r = AttrReader::new(c);
    let name = r.required_string("name", d);
    if let Some(n) = &name {
        check_model_name("muscle name", &n.value, &n.span, d);
    }
    let mut params = BTreeMap::new();
    for p in Param::ALL {
        if let Some(v) = r.number(p.name(), d) {
            check_param(p, &v, d);
            params.insert(p, v);
        }
    }
    let tendon_slack = read_slack(&mut r, &params, d);
    let acknowledge = read_acknowledge(&mut r, d);
    let mut settings = BTreeMap::new();
    read_setting_attrs(&mut r, &mut settings, d);
    let mut known: Vec<&str> = Param::names().collect();
    known.extend_from_slice(MUSCLE_EXTRA);
    known.extend(Setting::names());
    r.finish(&known, d);
    check_children(c, &["point", "moving_point", "wrap"], d);

    check_required(c, &params, d);

    let (points, wraps, written) = read_path(c, d);
    let name = name?;
    if written < 2 {
        d.push(
            Diagnostic::error(
                "short-path",
                Some(c.span.clone()),
                format!("muscle `{}` has {} path point(s)", name.value, written),
            )
            .with_expected("at least two `<point>` elements"),
        );
    }
    Some(MuscleSpec {
        name,
        span: c.span.clone(),
        params,
        tendon_slack,
        settings,
        points,
        wraps,
        acknowledge,
    })
}

/// F0 and L0 must be given, and exactly one of the two tendon slack forms.
fn check_required(c: &Element, params: &BTreeMap<Param, Spanned<f64>>, d: &mut Diagnostics) {
    for req in [Param::F0, Param::L0] {
        if !params.contains_key(&req) && c.attr(req.name()).is_none() {
            missing(c, req.name(), d);
        }
    }
    let has_ratio = c.attr("tendon_slack_ratio").is_some();
    let has_abs = c.attr("tendon_slack").is_some();
    if has_ratio == has_abs {
        d.push(
            Diagnostic::error(
                if has_ratio {
                    "conflicting-attributes"
                } else {
                    "missing-attribute"
                },
                Some(c.span.clone()),
                if has_ratio {
                    "`<muscle>` gives both `tendon_slack_ratio` and `tendon_slack`".to_string()
                } else {
                    "`<muscle>` has no tendon slack length".to_string()
                },
            )
            .with_expected(
                "exactly one of `tendon_slack_ratio` (L_s^T / L0) or `tendon_slack` (m)",
            ),
        );
    }
}

/// A muscle's path: its points (plain, conditional and moving, in file order) and its wraps;
/// also how many points the file wrote (a wrap's range counts them).
fn read_path(c: &Element, d: &mut Diagnostics) -> (Vec<PointSpec>, Vec<WrapSpec>, usize) {
    let written = c
        .children
        .iter()
        .filter(|p| p.name == "point" || p.name == "moving_point")
        .count();
    let points = c
        .children
        .iter()
        .filter_map(|p| match p.name.as_str() {
            "point" => read_point(p, d),
            "moving_point" => geometry::read_moving_point(p, d),
            _ => None,
        })
        .collect();
    let wraps = c
        .children_named("wrap")
        .filter_map(|w| geometry::read_wrap(w, written, d))
        .collect();
    (points, wraps, written)
}

/// One `<point>` of a path (`None` when its link or position is missing or bad: reported).
fn read_point(p: &Element, d: &mut Diagnostics) -> Option<PointSpec> {
    let mut r = AttrReader::new(p);
    let link = r.required_string("link", d);
    if p.attr("xyz").is_none() {
        missing(p, "xyz", d);
    }
    let xyz = r.vector3("xyz", d);
    let joint = r.string("joint");
    let min = r.number("min", d);
    let max = r.number("max", d);
    r.finish(&["link", "xyz", "joint", "min", "max"], d);
    check_children(p, &[], d);
    let condition = match (joint, min, max) {
        (None, None, None) => None,
        (Some(joint), Some(min), Some(max)) => {
            if min.value > max.value {
                d.push(
                    Diagnostic::error(
                        "range-order",
                        Some(min.span.clone()),
                        format!(
                            "conditional range has min {} > max {}",
                            min.value, max.value
                        ),
                    )
                    .with_expected("min <= max"),
                );
            }
            Some(ConditionSpec { joint, min, max })
        }
        // All three written but one a bad number: that is reported already, once.
        _ if ["joint", "min", "max"].iter().all(|a| p.attr(a).is_some()) => None,
        _ => {
            d.push(
                Diagnostic::error(
                    "incomplete-condition",
                    Some(p.span.clone()),
                    "a conditional point needs all of `joint`, `min` and `max`",
                )
                .with_expected("`joint=\"...\" min=\"...\" max=\"...\"` together"),
            );
            None
        }
    };
    Some(PointSpec {
        span: p.span.clone(),
        link: link?,
        xyz: xyz?,
        condition,
        moving: None,
    })
}

fn read_subjects(c: &Element, d: &mut Diagnostics) -> Option<SubjectRules> {
    let mut r = AttrReader::new(c);
    let reference_height = r.required_number("reference_height", d);
    let reference_mass = r.number("reference_mass", d);
    let mass_exponent = r.number("mass_exponent", d);
    let default_age = r.string("default_age");
    let default_sex = r.string("default_sex");
    r.finish(
        &[
            "reference_height",
            "reference_mass",
            "mass_exponent",
            "default_age",
            "default_sex",
        ],
        d,
    );
    check_children(c, &["age", "sex"], d);
    for (name, v) in [
        ("reference_height", &reference_height),
        ("reference_mass", &reference_mass),
    ] {
        if let Some(v) = v {
            if !(v.value > 0.0) {
                d.push(
                    Diagnostic::error(
                        "out-of-range",
                        Some(v.span.clone()),
                        format!("`{name}` = {} must be positive", v.value),
                    )
                    .with_expected(if name == "reference_height" {
                        "a positive height in m"
                    } else {
                        "a positive mass in kg"
                    }),
                );
            }
        }
    }
    let mut ages: Vec<Group> = Vec::new();
    let mut sexes: Vec<Group> = Vec::new();
    for g in &c.children {
        let is_sex = match g.name.as_str() {
            "age" => false,
            "sex" => true,
            _ => continue,
        };
        if let Some(group) = read_group(g, is_sex, d) {
            let list = if is_sex { &mut sexes } else { &mut ages };
            if list.iter().any(|x| x.name.value == group.name.value) {
                d.push(Diagnostic::error(
                    "duplicate-group",
                    Some(group.name.span.clone()),
                    format!("`{}` is defined twice", group.name.value),
                ));
            }
            list.push(group);
        }
    }
    check_default_groups(
        [
            (&default_age, &ages, "age group"),
            (&default_sex, &sexes, "sex"),
        ],
        d,
    );
    Some(SubjectRules {
        span: c.span.clone(),
        reference_height: reference_height?,
        reference_mass,
        mass_exponent: mass_exponent.unwrap_or(Spanned {
            value: 3.0,
            span: c.span.clone(),
        }),
        default_age,
        default_sex,
        ages,
        sexes,
    })
}

/// A default group's name (if given), the groups it must name, and what they are.
type DefaultGroup<'a> = (&'a Option<Spanned<String>>, &'a Vec<Group>, &'a str);

/// Each `default_age` / `default_sex` names a group of its list (else `unknown-group`).
fn check_default_groups(defaults: [DefaultGroup; 2], d: &mut Diagnostics) {
    for (def, list, what) in defaults {
        if let Some(dv) = def {
            if !list.iter().any(|g| g.name.value == dv.value) {
                let names: Vec<&str> = list.iter().map(|g| g.name.value.as_str()).collect();
                d.push(
                    Diagnostic::error(
                        "unknown-group",
                        Some(dv.span.clone()),
                        format!("default {what} `{}` is not defined", dv.value),
                    )
                    .with_expected(super::reader::one_of(&names)),
                );
            }
        }
    }
}

/// One `<age>` or `<sex>` (`is_sex`) group with its rules (`None` without a name: reported).
fn read_group(g: &Element, is_sex: bool, d: &mut Diagnostics) -> Option<Group> {
    let mut r = AttrReader::new(g);
    let name = r.required_string("name", d);
    if let Some(n) = &name {
        let what = if is_sex { "sex name" } else { "age group name" };
        check_path_name(what, &n.value, &n.span, d);
    }
    let description = r.string("description").map(|s| s.value);
    let height = if is_sex { r.number("height", d) } else { None };
    if let Some(h) = &height {
        if !(h.value > 0.0) {
            d.push(
                Diagnostic::error(
                    "out-of-range",
                    Some(h.span.clone()),
                    "height must be positive",
                )
                .with_expected("a positive height in m"),
            );
        }
    }
    r.finish(
        if is_sex {
            &["name", "description", "height"]
        } else {
            &["name", "description"]
        },
        d,
    );
    check_children(g, &["set", "scale"], d);
    let mut rules = Vec::new();
    for rule in &g.children {
        let is_scale = match rule.name.as_str() {
            "set" => false,
            "scale" => true,
            _ => continue,
        };
        rules.extend(read_rule(rule, is_scale, d));
    }
    Some(Group {
        name: name?,
        span: g.span.clone(),
        description,
        height,
        rules,
    })
}

/// One `<set>` (`is_scale` false) or `<scale>` rule of a group (`None` when its parameter or
/// value is missing or unknown: reported).
fn read_rule(rule: &Element, is_scale: bool, d: &mut Diagnostics) -> Option<Rule> {
    let mut r = AttrReader::new(rule);
    let param = r.required_string("param", d);
    let muscle = r.string("muscle");
    let key = if is_scale { "factor" } else { "value" };
    let val = r.required_number(key, d);
    r.finish(&["param", "muscle", key], d);
    check_children(rule, &[], d);
    let param = param.and_then(|p| match Param::from_name(&p.value) {
        Some(x) => Some(Spanned {
            value: x,
            span: p.span,
        }),
        None => {
            let mut diag = Diagnostic::error(
                "unknown-parameter",
                Some(p.span.clone()),
                format!("rule names unknown parameter `{}`", p.value),
            )
            .with_expected(super::reader::one_of(&Param::names().collect::<Vec<_>>()));
            if p.value == "tendon_slack" {
                diag = diag.with_hint(super::params::TENDON_SLACK_NOTE);
            } else if let Some(h) = did_you_mean(&p.value, Param::names()) {
                diag = diag.with_hint(h);
            }
            d.push(diag);
            None
        }
    });
    let (param, val) = (param?, val?);
    if is_scale && !(val.value > 0.0) {
        d.push(
            Diagnostic::error(
                "out-of-range",
                Some(val.span.clone()),
                "a scale factor must be positive",
            )
            .with_expected("a positive factor"),
        );
    } else if !is_scale {
        check_param(param.value, &val, d);
    }
    Some(Rule {
        span: rule.span.clone(),
        param,
        muscle,
        op: if is_scale {
            RuleOp::Scale(val.value)
        } else {
            RuleOp::Set(val.value)
        },
    })
}

fn read_variant(c: &Element, d: &mut Diagnostics) -> Option<Variant> {
    let mut r = AttrReader::new(c);
    let name = r.required_string("name", d);
    if let Some(n) = &name {
        check_path_name("variant name", &n.value, &n.span, d);
    }
    let description = r.string("description").map(|s| s.value);
    r.finish(&["name", "description"], d);
    check_children(c, &["set"], d);
    let mut sets = Vec::new();
    for s in c.children_named("set") {
        let mut r = AttrReader::new(s);
        let n = r.required_string("name", d);
        let v = r.required_string("value", d);
        r.finish(&["name", "value"], d);
        check_children(s, &[], d);
        if let (Some(n), Some(v)) = (n, v) {
            match parse_override_name(&n.value) {
                Ok(target) => {
                    if let Err(what) = check_override_value(&target, &v.value) {
                        d.push(
                            Diagnostic::error(
                                "bad-setting",
                                Some(v.span.clone()),
                                format!("`{}` = `{}` is not valid", n.value, v.value),
                            )
                            .with_expected(what),
                        );
                    }
                    sets.push(Override {
                        target,
                        value: v.value,
                        span: Some(n.span),
                        origin: String::new(),
                        stage: Stage::BeforeRules,
                    });
                }
                Err(msg) => {
                    let mut names: Vec<&str> = Setting::names().collect();
                    names.extend(Param::names());
                    let last = n.value.rsplit('.').next().unwrap_or(&n.value);
                    let mut diag =
                        Diagnostic::error("unknown-parameter", Some(n.span.clone()), msg)
                            .with_expected("a setting, a parameter, or `muscle.parameter`");
                    if let Some(h) = did_you_mean(last, names.iter().copied()) {
                        diag = diag.with_hint(h);
                    }
                    d.push(diag);
                }
            }
        }
    }
    let name = name?;
    let origin = format!("variant `{}`", name.value);
    for s in &mut sets {
        s.origin = origin.clone();
    }
    Some(Variant {
        name,
        description,
        sets,
    })
}

/// Check an override's value text for its target.
pub fn check_override_value(target: &OverrideTarget, value: &str) -> Result<(), String> {
    match target {
        OverrideTarget::Setting(s) => s.parse(value).map(|_| ()),
        OverrideTarget::Param { param, .. } => {
            let v: f64 = value.trim().parse().map_err(|_| "a number".to_string())?;
            param.check(v)
        }
    }
}
