//! The study file as written (issue 17; `schemas/study.xsd`): the model (muscle file, protocol
//! file, optionally a URDF and a variant, relative to the study file), the outcomes of
//! interest (keys as `musclesim run --json` prints them), the base subject, and any of a
//! virtual cohort (`<cohort>`: group variables, continuous parameters with distributions,
//! correlations, N, seed), an attribution of one group difference to the other group's subject
//! rules (`<attribution>`), local elasticities (`<elasticity>`) and Sobol indices (`<sobol>`).
//!
//! Read like the protocol file: strict (unknown elements and attributes are errors), every
//! problem positioned, all of them collected in one run. Distributions and correlation
//! matrices are checked here by the study numerics ([`crate::study`]), so a non-positive-
//! definite matrix or an empty truncation is a load error at its line and column.
//!
//! **Parameter names** are those of `--set` (`vmax`, `soleus.f0`, `minimum_activation`) plus
//! `height` (m) and `mass` (kg) of the subject. A muscle parameter says its **stage**:
//! `before` edits the muscle file's value before the subject rules (the young-male base, what
//! `--set` does), `after` edits the value the subject rules produced. With `factor="true"` the
//! drawn value multiplies the parameter instead of replacing it (a per-muscle strength factor).

use super::params::{parse_override_name, OverrideTarget, Param, Setting};
use super::reader::{check_children, check_root, one_of, token_spans, AttrReader, Spanned};
use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, LineIndex, Span};
use crate::spec::xml::{self, Element};
use crate::study::distribution::{Bounds, Continuous, Discrete, Shape};
use crate::study::elasticity::Steps;
use crate::study::sampling::{Cohort, ContinuousVariable, SamplingError};
use crate::study::sobol_indices::{Bootstrap, MAX_PARAMETERS};

/// The format version this musclesim reads.
pub const FORMAT_VERSION: u32 = 1;
/// Most subjects of a cohort (a bound on untrusted input, not on the method).
pub const MAX_SUBJECTS: u64 = 10_000_000;
/// Largest Saltelli base N (N (d + 2) model runs).
pub const MAX_SOBOL_BASE: u64 = 1 << 20;
/// Most bootstrap resamples.
pub const MAX_RESAMPLES: u64 = 100_000;

/// A whole study file.
#[derive(Clone, Debug)]
pub struct StudyFile {
    pub index: LineIndex,
    pub model: ModelRef,
    /// The subject every sensitivity analysis starts from (the cohort draws its own).
    pub subject: SubjectSpec,
    /// Outcomes of interest, in file order; empty = every outcome of the protocols.
    pub outcomes: Vec<Spanned<String>>,
    pub cohort: Option<CohortSpec>,
    pub attribution: Option<AttributionSpec>,
    pub elasticity: Option<ElasticitySpec>,
    pub sobol: Option<SobolSpec>,
}

/// The model files, as written (relative to the study file).
#[derive(Clone, Debug)]
pub struct ModelRef {
    pub muscles: Spanned<String>,
    pub protocols: Spanned<String>,
    /// `None`: the URDF the muscle file names.
    pub urdf: Option<Spanned<String>>,
    /// `None`: the muscle file's default variant; `none`: the file as written.
    pub variant: Option<Spanned<String>>,
}

/// A subject: each `None` takes the muscle file's default.
#[derive(Clone, Debug, Default)]
pub struct SubjectSpec {
    pub age: Option<Spanned<String>>,
    pub sex: Option<Spanned<String>>,
    /// m.
    pub height: Option<Spanned<f64>>,
    /// kg.
    pub mass: Option<Spanned<f64>>,
}

/// When a muscle-parameter edit applies (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// On the muscle file's values, before the subject rules.
    Before,
    /// On the values the subject rules produced.
    After,
}

/// What a parameter of a study varies.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// Body height, m.
    Height,
    /// Body mass, kg.
    Mass,
    /// A numeric modelling setting (no subject rule touches settings: no stage).
    Setting(Setting),
    /// A muscle parameter of every muscle (`muscle` = None) or of one.
    Param {
        muscle: Option<String>,
        param: Param,
        stage: Stage,
        /// The value multiplies the parameter instead of replacing it.
        factor: bool,
    },
}

/// One varied parameter: its name, target and (for cohorts and Sobol) distribution.
#[derive(Clone, Debug)]
pub struct ParameterSpec {
    pub name: Spanned<String>,
    pub target: Target,
    /// `None` for an elasticity parameter (a point, not a distribution).
    pub distribution: Option<Continuous>,
    /// The element, for errors found later (a value refused on every redraw).
    pub span: Span,
}

/// Which subject rules a group variable picks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GroupKind {
    Age,
    Sex,
}

/// A discrete group variable of a cohort: age group or sex with proportions.
#[derive(Clone, Debug)]
pub struct GroupSpec {
    pub kind: GroupKind,
    pub span: Span,
    /// Category names (age groups or sexes of the muscle file), in file order.
    pub categories: Vec<Spanned<String>>,
    pub proportions: Discrete,
}

/// A virtual cohort.
#[derive(Clone, Debug)]
pub struct CohortSpec {
    pub span: Span,
    pub subjects: u64,
    pub seed: u64,
    pub groups: Vec<GroupSpec>,
    pub parameters: Vec<ParameterSpec>,
    /// The full correlation matrix of `parameters` (identity plus the file's entries), when
    /// the file gives any correlation.
    pub correlation: Option<Vec<Vec<f64>>>,
}

/// One-at-a-time attribution of the `other` group's difference from `baseline` to each of
/// the other group's subject rules.
#[derive(Clone, Debug)]
pub struct AttributionSpec {
    pub span: Span,
    pub baseline: Spanned<String>,
    pub other: Spanned<String>,
    /// A statement to check on the attribution (the paper's, for the shipped study).
    pub claim: Option<Claim>,
}

/// `<claim largest="vmax tau_deact" outcomes="..." source="..."/>`: the changes of the named
/// parameters are the largest shares of each named outcome's difference.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Claim {
    /// Parameter names (`vmax`, `soleus.f0`) whose changes should be the largest shares.
    pub largest: Vec<String>,
    /// Outcome keys it is about.
    pub outcomes: Vec<String>,
    /// Where the statement comes from.
    pub source: String,
}

/// Local elasticities of every outcome to each parameter (all muscle parameters, as factors).
#[derive(Clone, Debug)]
pub struct ElasticitySpec {
    pub span: Span,
    pub steps: Steps,
    pub parameters: Vec<ParameterSpec>,
}

/// Sobol first- and total-order indices over the parameters' distributions.
#[derive(Clone, Debug)]
pub struct SobolSpec {
    pub span: Span,
    /// Saltelli base N.
    pub base: u64,
    /// Seed of the scrambled Sobol sequence.
    pub seed: u64,
    pub bootstrap: Bootstrap,
    pub parameters: Vec<ParameterSpec>,
}

/// Read and check a study file's text. `file` is the name used in diagnostics.
pub fn parse(file: &str, text: &str) -> Result<(StudyFile, Diagnostics), Diagnostics> {
    let index = LineIndex::new(file, text);
    let root = xml::parse_strict(&index, &xml::Limits::default())?;
    let mut d = Diagnostics::new();
    let spec = read_root(&index, &root, &mut d);
    match spec {
        Some(s) if !d.has_errors() => Ok((s, d)),
        _ => Err(d),
    }
}

fn err(code: &'static str, span: &Span, msg: impl Into<String>) -> Diagnostic {
    Diagnostic::error(code, Some(span.clone()), msg)
}

const ROOT_CHILDREN: [&str; 7] = [
    "model",
    "subject",
    "outcome",
    "cohort",
    "attribution",
    "elasticity",
    "sobol",
];

fn read_root(index: &LineIndex, root: &Element, d: &mut Diagnostics) -> Option<StudyFile> {
    if !check_root(root, "musclesim-study", d) {
        return None;
    }
    let mut r = AttrReader::new(root);
    if let Some(f) = r.required_number("format", d) {
        if f.value != FORMAT_VERSION as f64 {
            d.push(
                err(
                    "unsupported-format",
                    &f.span,
                    format!("format version {} is not supported", f.value),
                )
                .with_expected(format!("format=\"{FORMAT_VERSION}\"")),
            );
        }
    }
    r.finish(&["format"], d);
    check_children(root, &ROOT_CHILDREN, d);
    check_once(root, d);
    let model = match root.child("model") {
        Some(m) => read_model(m, d),
        None => {
            d.push(
                err(
                    "missing-element",
                    &root.name_span,
                    "the study names no model",
                )
                .with_expected("`<model muscles=\"...\" protocols=\"...\"/>`"),
            );
            None
        }
    };
    let subject = root
        .child("subject")
        .map(|s| read_subject(s, d))
        .unwrap_or_default();
    let outcomes = read_outcomes(root, d);
    let study = StudyFile {
        index: index.clone(),
        model: model?,
        subject,
        outcomes,
        cohort: root.child("cohort").and_then(|c| read_cohort(c, d)),
        attribution: root
            .child("attribution")
            .and_then(|a| read_attribution(a, d)),
        elasticity: root.child("elasticity").map(|e| read_elasticity(e, d)),
        sobol: root.child("sobol").and_then(|s| read_sobol(s, d)),
    };
    let analyses = ["cohort", "attribution", "elasticity", "sobol"];
    if !analyses.iter().any(|a| root.child(a).is_some()) {
        d.push(
            err(
                "no-analysis",
                &root.name_span,
                "the study asks for nothing: no cohort and no sensitivity analysis",
            )
            .with_expected(one_of(&analyses)),
        );
    }
    Some(study)
}

/// Every child of the root but `<outcome>` at most once.
fn check_once(root: &Element, d: &mut Diagnostics) {
    for name in ROOT_CHILDREN.iter().filter(|n| **n != "outcome") {
        for extra in root.children_named(name).skip(1) {
            d.push(
                err(
                    "duplicate-element",
                    &extra.name_span,
                    format!("`<{name}>` may appear only once"),
                )
                .with_expected(format!("at most one `<{name}>`")),
            );
        }
    }
}

fn read_model(m: &Element, d: &mut Diagnostics) -> Option<ModelRef> {
    let mut r = AttrReader::new(m);
    let muscles = r.required_string("muscles", d);
    let protocols = r.required_string("protocols", d);
    let urdf = r.string("urdf");
    let variant = r.string("variant");
    r.finish(&["muscles", "protocols", "urdf", "variant"], d);
    check_children(m, &[], d);
    Some(ModelRef {
        muscles: muscles?,
        protocols: protocols?,
        urdf,
        variant,
    })
}

fn read_subject(s: &Element, d: &mut Diagnostics) -> SubjectSpec {
    let mut r = AttrReader::new(s);
    let spec = SubjectSpec {
        age: r.string("age"),
        sex: r.string("sex"),
        height: r.number("height", d),
        mass: r.number("mass", d),
    };
    r.finish(&["age", "sex", "height", "mass"], d);
    check_children(s, &[], d);
    for v in [&spec.height, &spec.mass].into_iter().flatten() {
        if v.value <= 0.0 {
            d.push(err("out-of-range", &v.span, "must be positive").with_expected("a number > 0"));
        }
    }
    spec
}

fn read_outcomes(root: &Element, d: &mut Diagnostics) -> Vec<Spanned<String>> {
    let mut out: Vec<Spanned<String>> = Vec::new();
    for o in root.children_named("outcome") {
        let mut r = AttrReader::new(o);
        let key = r.required_string("key", d);
        r.finish(&["key"], d);
        check_children(o, &[], d);
        let Some(key) = key else { continue };
        if out.iter().any(|k| k.value == key.value) {
            d.push(
                err(
                    "duplicate",
                    &key.span,
                    format!("outcome `{}` is listed twice", key.value),
                )
                .with_expected("each outcome once"),
            );
            continue;
        }
        out.push(key);
    }
    out
}

/// A non-negative integer attribute in `[min, max]`.
fn integer(
    r: &mut AttrReader,
    name: &str,
    (min, max): (u64, u64),
    d: &mut Diagnostics,
) -> Option<Spanned<u64>> {
    let s = r.string(name)?;
    let ok = !s.value.is_empty() && s.value.bytes().all(|b| b.is_ascii_digit());
    match s.value.parse::<u64>() {
        Ok(v) if ok && (min..=max).contains(&v) => Some(Spanned {
            value: v,
            span: s.span,
        }),
        _ => {
            d.push(
                err(
                    "bad-integer",
                    &s.span,
                    format!(
                        "`{name}` is `{}`, not an integer in [{min}, {max}]",
                        s.value
                    ),
                )
                .with_expected(format!("a whole number from {min} to {max}")),
            );
            None
        }
    }
}

fn required_integer(
    r: &mut AttrReader,
    el: &Element,
    name: &str,
    range: (u64, u64),
    d: &mut Diagnostics,
) -> Option<u64> {
    if el.attr(name).is_none() {
        d.push(
            err(
                "missing-attribute",
                &el.span,
                format!("`<{}>` has no `{name}` attribute", el.name),
            )
            .with_expected(format!("`{name}=\"<integer>\"`")),
        );
        return None;
    }
    integer(r, name, range, d).map(|v| v.value)
}

fn read_cohort(c: &Element, d: &mut Diagnostics) -> Option<CohortSpec> {
    let mut r = AttrReader::new(c);
    let subjects = required_integer(&mut r, c, "subjects", (1, MAX_SUBJECTS), d);
    let seed = required_integer(&mut r, c, "seed", (0, u64::MAX), d);
    r.finish(&["subjects", "seed"], d);
    check_children(c, &["group", "parameter", "correlation"], d);
    let mut groups: Vec<GroupSpec> = Vec::new();
    for g in c.children_named("group") {
        if let Some(g) = read_group(g, d) {
            if groups.iter().any(|x| x.kind == g.kind) {
                d.push(
                    err("duplicate", &g.span, "this group variable is given twice")
                        .with_expected("one `age` and one `sex` group at most"),
                );
            }
            groups.push(g);
        }
    }
    let parameters = read_parameters(c, true, d);
    let correlation = read_correlations(c, &parameters, d);
    Some(CohortSpec {
        span: c.span.clone(),
        subjects: subjects?,
        seed: seed?,
        groups,
        parameters,
        correlation,
    })
}

fn read_group(g: &Element, d: &mut Diagnostics) -> Option<GroupSpec> {
    let mut r = AttrReader::new(g);
    let name = r.required_string("name", d);
    r.finish(&["name"], d);
    check_children(g, &["category"], d);
    let kind = match name?.value.as_str() {
        "age" => GroupKind::Age,
        "sex" => GroupKind::Sex,
        other => {
            let mut e = err(
                "bad-group",
                &g.span,
                format!(
                    "a group variable `{other}`: groups pick the muscle file's age groups or sexes"
                ),
            )
            .with_expected("`age` or `sex`");
            if let Some(h) = did_you_mean(other, ["age", "sex"]) {
                e = e.with_hint(h);
            }
            d.push(e);
            return None;
        }
    };
    let mut categories: Vec<Spanned<String>> = Vec::new();
    let mut proportions = Vec::new();
    for c in g.children_named("category") {
        let mut r = AttrReader::new(c);
        let name = r.required_string("name", d);
        let p = r.required_number("proportion", d);
        r.finish(&["name", "proportion"], d);
        check_children(c, &[], d);
        if let (Some(n), Some(p)) = (name, p) {
            if categories.iter().any(|x| x.value == n.value) {
                d.push(err(
                    "duplicate",
                    &n.span,
                    format!("category `{}` is given twice", n.value),
                ));
            }
            categories.push(n);
            proportions.push(p.value);
        }
    }
    match Discrete::new(&proportions) {
        Ok(p) => Some(GroupSpec {
            kind,
            span: g.span.clone(),
            categories,
            proportions: p,
        }),
        Err(e) => {
            d.push(
                err("bad-distribution", &g.span, e.to_string())
                    .with_expected("`<category name=\"...\" proportion=\"...\"/>` summing to 1"),
            );
            None
        }
    }
}

/// Every `<parameter>` of `el`; `distribution`: whether each must have one.
fn read_parameters(el: &Element, distribution: bool, d: &mut Diagnostics) -> Vec<ParameterSpec> {
    let mut out: Vec<ParameterSpec> = Vec::new();
    for p in el.children_named("parameter") {
        let Some(spec) = read_parameter(p, distribution, d) else {
            continue;
        };
        if out.iter().any(|x| x.name.value == spec.name.value) {
            d.push(
                err(
                    "duplicate",
                    &spec.name.span,
                    format!("parameter `{}` is given twice", spec.name.value),
                )
                .with_expected("each parameter once"),
            );
            continue;
        }
        out.push(spec);
    }
    out
}

const DISTRIBUTION_ATTRS: [&str; 9] = [
    "distribution",
    "mean",
    "sd",
    "mu",
    "sigma",
    "low",
    "high",
    "min",
    "max",
];

fn read_parameter(p: &Element, distribution: bool, d: &mut Diagnostics) -> Option<ParameterSpec> {
    let mut r = AttrReader::new(p);
    let name = r.required_string("name", d);
    let stage = r.string("stage");
    let factor = r.boolean("factor", d);
    let dist = if distribution {
        read_distribution(p, &mut r, d)
    } else {
        None
    };
    let mut known = vec!["name", "stage", "factor"];
    if distribution {
        known.extend(DISTRIBUTION_ATTRS);
    }
    r.finish(&known, d);
    check_children(p, &[], d);
    let name = name?;
    let target = read_target(&name, stage.as_ref(), factor.as_ref(), d)?;
    if distribution && dist.is_none() {
        return None;
    }
    Some(ParameterSpec {
        name,
        target,
        distribution: dist,
        span: p.span.clone(),
    })
}

fn read_target(
    name: &Spanned<String>,
    stage: Option<&Spanned<String>>,
    factor: Option<&Spanned<bool>>,
    d: &mut Diagnostics,
) -> Option<Target> {
    let subject_or_setting = match name.value.as_str() {
        "height" => Some(Target::Height),
        "mass" => Some(Target::Mass),
        _ => None,
    };
    let target = match subject_or_setting {
        Some(t) => t,
        None => match parse_override_name(&name.value) {
            Ok(OverrideTarget::Setting(s)) => Target::Setting(s),
            Ok(OverrideTarget::Param { muscle, param }) => {
                let stage = read_stage(name, stage, d)?;
                return Some(Target::Param {
                    muscle,
                    param,
                    stage,
                    factor: factor.is_some_and(|f| f.value),
                });
            }
            Err(m) => {
                let mut names: Vec<&str> = Setting::names().collect();
                names.extend(Param::names());
                names.extend(["height", "mass"]);
                let last = name.value.rsplit('.').next().unwrap_or(&name.value);
                let mut e = err("unknown-parameter", &name.span, m).with_expected(
                    "`height`, `mass`, a setting, a parameter, or `muscle.parameter`",
                );
                if let Some(h) = did_you_mean(last, names.iter().copied()) {
                    e = e.with_hint(h);
                }
                d.push(e);
                return None;
            }
        },
    };
    // Height, mass and settings: no subject rule edits them, so neither stage nor factor.
    for (attr, span) in [
        ("stage", stage.map(|s| &s.span)),
        ("factor", factor.map(|f| &f.span)),
    ] {
        if let Some(span) = span {
            d.push(
                err(
                    "not-applicable",
                    span,
                    format!(
                        "`{attr}` applies to muscle parameters, not to `{}`",
                        name.value
                    ),
                )
                .with_expected(format!("no `{attr}` on `{}`", name.value)),
            );
            return None;
        }
    }
    Some(target)
}

/// A muscle parameter's stage: required, `before` or `after`.
fn read_stage(
    name: &Spanned<String>,
    stage: Option<&Spanned<String>>,
    d: &mut Diagnostics,
) -> Option<Stage> {
    let Some(stage) = stage else {
        d.push(
            err(
                "missing-stage",
                &name.span,
                format!("muscle parameter `{}` does not say its stage", name.value),
            )
            .with_expected("`stage=\"before\"` or `stage=\"after\"`")
            .with_hint(
                "`before` edits the file's value before the subject rules, `after` the subject's value",
            ),
        );
        return None;
    };
    match stage.value.as_str() {
        "before" => Some(Stage::Before),
        "after" => Some(Stage::After),
        other => {
            d.push(
                err("bad-stage", &stage.span, format!("stage `{other}`"))
                    .with_expected("`before` or `after`"),
            );
            None
        }
    }
}

fn read_distribution(p: &Element, r: &mut AttrReader, d: &mut Diagnostics) -> Option<Continuous> {
    let kind = r.string("distribution");
    let mut num = |name: &str| r.number(name, d).map(|v| v.value);
    let (mean, sd, mu, sigma) = (num("mean"), num("sd"), num("mu"), num("sigma"));
    let (low, high, min, max) = (num("low"), num("high"), num("min"), num("max"));
    let Some(kind) = kind else {
        d.push(
            err(
                "missing-attribute",
                &p.span,
                "`<parameter>` has no `distribution` attribute",
            )
            .with_expected("`distribution=\"normal\"`, `\"lognormal\"` or `\"uniform\"`"),
        );
        return None;
    };
    let need = |a: Option<f64>, b: Option<f64>, names: &str, d: &mut Diagnostics| match (a, b) {
        (Some(a), Some(b)) => Some((a, b)),
        _ => {
            d.push(
                err(
                    "missing-attribute",
                    &p.span,
                    format!("a {} distribution needs {names}", kind.value),
                )
                .with_expected(names.to_string()),
            );
            None
        }
    };
    let shape =
        match kind.value.as_str() {
            "normal" => {
                need(mean, sd, "`mean` and `sd`", d).map(|(mean, sd)| Shape::Normal { mean, sd })
            }
            "lognormal" => need(mu, sigma, "`mu` and `sigma`", d)
                .map(|(mu, sigma)| Shape::LogNormal { mu, sigma }),
            "uniform" => need(low, high, "`low` and `high`", d)
                .map(|(low, high)| Shape::Uniform { low, high }),
            other => {
                let names = ["normal", "lognormal", "uniform"];
                let mut e = err(
                    "bad-distribution",
                    &kind.span,
                    format!("unknown distribution `{other}`"),
                )
                .with_expected(one_of(&names));
                if let Some(h) = did_you_mean(other, names) {
                    e = e.with_hint(h);
                }
                d.push(e);
                None
            }
        }?;
    match Continuous::new(
        shape,
        Bounds {
            low: min,
            high: max,
        },
    ) {
        Ok(c) => Some(c),
        Err(e) => {
            d.push(err("bad-distribution", &p.span, e.to_string()));
            None
        }
    }
}

/// The correlation matrix of the cohort's parameters, checked by the copula's Cholesky
/// factorisation (a non-positive-definite matrix is refused at the entry that completes the
/// offending row).
fn read_correlations(
    c: &Element,
    params: &[ParameterSpec],
    d: &mut Diagnostics,
) -> Option<Vec<Vec<f64>>> {
    let n = params.len();
    let mut m: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    let mut last_span_of_row: Vec<Option<Span>> = vec![None; n];
    let mut any = false;
    for e in c.children_named("correlation") {
        let mut r = AttrReader::new(e);
        let between = r.required_string("between", d);
        let value = r.required_number("value", d);
        r.finish(&["between", "value"], d);
        check_children(e, &[], d);
        let (Some(between), Some(value)) = (between, value) else {
            continue;
        };
        let Some((i, j)) = correlation_pair(&between, params, d) else {
            continue;
        };
        if !(-1.0..=1.0).contains(&value.value) || m[i][j] != 0.0 {
            let msg = if m[i][j] != 0.0 {
                format!("the correlation of `{}` is given twice", between.value)
            } else {
                format!("correlation {} is outside [-1, 1]", value.value)
            };
            d.push(
                err("bad-correlation", &value.span, msg)
                    .with_expected("one value in [-1, 1] per pair"),
            );
            continue;
        }
        m[i][j] = value.value;
        m[j][i] = value.value;
        last_span_of_row[i.max(j)] = Some(e.span.clone());
        any = true;
    }
    if !any {
        return None;
    }
    let vars = params
        .iter()
        .filter_map(|p| {
            Some(ContinuousVariable {
                name: p.name.value.clone(),
                distribution: p.distribution?,
                valid: None,
            })
        })
        .collect();
    if let Err(e) = Cohort::new(0, Vec::new(), vars, Some(&m)) {
        let row = match &e {
            SamplingError::Correlation { row, .. } => *row,
            _ => 0,
        };
        let span = (row..n)
            .find_map(|r| last_span_of_row[r].clone())
            .unwrap_or_else(|| c.span.clone());
        d.push(
            err("not-positive-definite", &span, e.to_string())
                .with_hint("the correlations together must form a positive-definite matrix: reduce some of them"),
        );
        return None;
    }
    Some(m)
}

/// `between="a b"`: two distinct parameters of the cohort, by index.
fn correlation_pair(
    between: &Spanned<String>,
    params: &[ParameterSpec],
    d: &mut Diagnostics,
) -> Option<(usize, usize)> {
    let tokens = token_spans(between);
    if tokens.len() != 2 || tokens[0].1 == tokens[1].1 {
        d.push(
            err(
                "bad-correlation",
                &between.span,
                format!("`between` is `{}`", between.value),
            )
            .with_expected("two different parameter names of this cohort"),
        );
        return None;
    }
    let names: Vec<&str> = params.iter().map(|p| p.name.value.as_str()).collect();
    let mut idx = [0usize; 2];
    for (k, (span, tok)) in tokens.iter().enumerate() {
        match names.iter().position(|n| n == tok) {
            Some(i) => idx[k] = i,
            None => {
                let mut e = err(
                    "unknown-parameter",
                    span,
                    format!("the cohort has no parameter `{tok}`"),
                )
                .with_expected(one_of(&names));
                if let Some(h) = did_you_mean(tok, names.iter().copied()) {
                    e = e.with_hint(h);
                }
                d.push(e);
                return None;
            }
        }
    }
    Some((idx[0], idx[1]))
}

fn read_attribution(a: &Element, d: &mut Diagnostics) -> Option<AttributionSpec> {
    let mut r = AttrReader::new(a);
    let baseline = r.required_string("baseline", d);
    let other = r.required_string("other", d);
    r.finish(&["baseline", "other"], d);
    check_children(a, &["claim"], d);
    let claim = a.child("claim").map(|c| {
        let mut r = AttrReader::new(c);
        let list = |v: Option<Spanned<String>>| -> Vec<String> {
            v.map(|v| v.value.split_whitespace().map(str::to_string).collect())
                .unwrap_or_default()
        };
        let largest = list(r.required_string("largest", d));
        let outcomes = list(r.required_string("outcomes", d));
        let source = r.string("source").map(|s| s.value).unwrap_or_default();
        r.finish(&["largest", "outcomes", "source"], d);
        check_children(c, &[], d);
        Claim {
            largest,
            outcomes,
            source,
        }
    });
    let (baseline, other) = (baseline?, other?);
    if baseline.value == other.value {
        d.push(
            err(
                "bad-group",
                &other.span,
                "the attribution compares a group with itself",
            )
            .with_expected("two different age groups of the muscle file"),
        );
        return None;
    }
    Some(AttributionSpec {
        span: a.span.clone(),
        baseline,
        other,
        claim,
    })
}

fn read_elasticity(e: &Element, d: &mut Diagnostics) -> ElasticitySpec {
    let mut r = AttrReader::new(e);
    let mut steps = Steps::default();
    for (name, slot) in [
        ("step", &mut steps.initial_step),
        ("tolerance", &mut steps.tolerance),
    ] {
        if let Some(v) = r.number(name, d) {
            if v.value > 0.0 && v.value < 1.0 {
                *slot = v.value;
            } else {
                d.push(
                    err(
                        "out-of-range",
                        &v.span,
                        format!("`{name}` must be in (0, 1)"),
                    )
                    .with_expected("a number such as 0.01"),
                );
            }
        }
    }
    if let Some(h) = integer(&mut r, "max_halvings", (1, 30), d) {
        steps.max_halvings = h.value as u32;
    }
    r.finish(&["step", "tolerance", "max_halvings"], d);
    check_children(e, &["parameter"], d);
    let parameters = read_parameters(e, false, d);
    for p in &parameters {
        if !matches!(
            p.target,
            Target::Param { .. } | Target::Height | Target::Mass
        ) {
            d.push(
                err(
                    "not-applicable",
                    &p.name.span,
                    format!("an elasticity to setting `{}`: settings are choices, not positive quantities", p.name.value),
                )
                .with_expected("a muscle parameter, `height` or `mass`"),
            );
        }
    }
    empty_check(e, &parameters, d);
    ElasticitySpec {
        span: e.span.clone(),
        steps,
        parameters,
    }
}

fn empty_check(el: &Element, parameters: &[ParameterSpec], d: &mut Diagnostics) {
    if el.children_named("parameter").next().is_none() {
        d.push(
            err(
                "missing-element",
                &el.name_span,
                format!("`<{}>` has no `<parameter>`", el.name),
            )
            .with_expected("at least one `<parameter name=\"...\"/>`"),
        );
    }
    if parameters.len() > MAX_PARAMETERS {
        d.push(
            err(
                "too-many",
                &el.name_span,
                format!(
                    "{} parameters, more than {MAX_PARAMETERS}",
                    parameters.len()
                ),
            )
            .with_expected(format!("at most {MAX_PARAMETERS} parameters")),
        );
    }
}

fn read_sobol(s: &Element, d: &mut Diagnostics) -> Option<SobolSpec> {
    let mut r = AttrReader::new(s);
    let base = required_integer(&mut r, s, "base", (2, MAX_SOBOL_BASE), d);
    let seed = integer(&mut r, "seed", (0, u64::MAX), d)
        .map(|v| v.value)
        .unwrap_or(0);
    let mut bootstrap = Bootstrap {
        seed,
        ..Bootstrap::default()
    };
    if let Some(n) = integer(&mut r, "resamples", (2, MAX_RESAMPLES), d) {
        bootstrap.resamples = n.value as u32;
    }
    if let Some(c) = r.number("confidence", d) {
        if c.value > 0.0 && c.value < 1.0 {
            bootstrap.confidence = c.value;
        } else {
            d.push(
                err("out-of-range", &c.span, "`confidence` must be in (0, 1)")
                    .with_expected("0.95"),
            );
        }
    }
    r.finish(&["base", "seed", "resamples", "confidence"], d);
    check_children(s, &["parameter"], d);
    let parameters = read_parameters(s, true, d);
    empty_check(s, &parameters, d);
    Some(SobolSpec {
        span: s.span.clone(),
        base: base?,
        seed,
        bootstrap,
        parameters,
    })
}
