//! Subject rules as pure functions: (muscle file, subject, overrides) -> resolved values.
//!
//! Implements the subject groups of Thelen (2003): the age adjustments of Table 1 (and the 30 %
//! loss of F0 of the Methods, "Isometric Strength"), the sex rule of the Table 2 caption (female
//! F0 x 0.75) and height scaling (Methods, "Ankle Simulations": segment lengths, origins,
//! insertions and fiber lengths scale with stature; tendon-slack / fiber-length ratios are
//! invariant). None of those numbers live here: they are the `<subjects>` rules of the file.
//!
//! Stages, in order ([`resolve`]):
//! 1. the file's values ([`settings_as_written`], [`params_as_written`]: `<defaults>`, then the
//!    muscle's own attributes);
//! 2. the variant's `<set>`s and `--set` ([`Stage::BeforeRules`]: they edit the file as written,
//!    the young-male base; [`apply_override`]);
//! 3. the age group's rules, then the sex's rules, each in document order ([`apply_group`],
//!    [`apply_rule`]); a rule that replaces a stage-2 override is a warning;
//! 4. height scaling by k = height / reference_height of every length ([`subject_scales`],
//!    [`crate::muscle::ParamSet::scale_lengths`]: L0 and an absolute tendon slack length; path
//!    points and the URDF geometry in `compile`); masses scale by k^mass_exponent unless a body
//!    mass is given, inertias by the mass ratio times k^2;
//! 5. `--set-after` ([`Stage::AfterRules`]): the subject's final values, replaced as given (so
//!    `--age old --set-after tau_deact=0.05` is old with the young deactivation, and
//!    `--set-after l0=0.05` is 0.05 m whatever the height).

use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics};
use crate::muscle::{ParamSet, SettingSet, TendonSlack};
use crate::spec::muscles::{Group, MuscleFile, Override, Rule, RuleOp, Stage, SubjectRules};
use crate::spec::params::{OverrideTarget, Param, Setting};
use crate::spec::reader::{one_of, Spanned};

/// Which subject to build; `None` fields take the file's defaults.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SubjectRequest {
    pub age: Option<String>,
    pub sex: Option<String>,
    /// Body height, m.
    pub height: Option<f64>,
    /// Body mass, kg.
    pub mass: Option<f64>,
    /// Body height the model's geometry and parameters are written for, m: replaces the
    /// `<subjects reference_height>` of the file, and lets `height` scale a model without
    /// `<subjects>`.
    pub reference_height: Option<f64>,
}

impl SubjectRequest {
    pub fn new(age: &str, sex: &str) -> Self {
        SubjectRequest {
            age: Some(age.into()),
            sex: Some(sex.into()),
            ..Default::default()
        }
    }
    fn is_empty(&self) -> bool {
        self == &SubjectRequest::default()
    }
}

/// The subject a model was built for.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Subject {
    pub age: Option<String>,
    pub sex: Option<String>,
    /// Body height, m; `None` when not given (a model without `<subjects>` describes one
    /// subject of unknown height).
    pub height: Option<f64>,
    /// Body mass, kg, when known.
    pub mass: Option<f64>,
    /// k = height / reference height: every length is multiplied by it.
    pub length_scale: f64,
    /// Every segment mass is multiplied by it.
    pub mass_scale: f64,
}

impl Subject {
    /// "young male 1.75 m"; "height: not given" in place of the height when it is unknown.
    pub fn label(&self) -> String {
        let mut parts = Vec::new();
        if let Some(a) = &self.age {
            parts.push(a.clone());
        }
        if let Some(s) = &self.sex {
            parts.push(s.clone());
        }
        parts.push(height_text(self.height));
        parts.join(" ")
    }
}

/// A height as every output prints it: "1.75 m", or "height: not given".
pub fn height_text(height: Option<f64>) -> String {
    match height {
        Some(h) => format!("{h:.2} m"),
        None => "height: not given".into(),
    }
}

/// The resolved values of one muscle, before the muscle model is built.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedMuscle {
    pub name: String,
    /// Every parameter in the files' units (L0 and an absolute slack already scaled by k;
    /// pennation in degrees; the slack in the form the file gave it).
    pub params: ParamSet,
    /// The muscle's settings: the model-level ones (after the overrides), except those the
    /// muscle element gives and no override names.
    pub settings: SettingSet,
}

/// Everything the subject rules and overrides decide.
#[derive(Clone, Debug, PartialEq)]
pub struct Resolved {
    pub subject: Subject,
    pub variant: Option<String>,
    pub settings: SettingSet,
    pub muscles: Vec<ResolvedMuscle>,
    /// Warnings (for example an override replaced by a subject rule).
    pub notes: Vec<String>,
}

/// The model's settings as written: the file's `<settings>`, the declared defaults elsewhere.
pub fn settings_as_written(file: &MuscleFile) -> SettingSet {
    let mut s = SettingSet::default();
    for v in file.settings.values() {
        s.set(v.value);
    }
    s
}

/// Each muscle's parameters as written (`<defaults>`, then the muscle's attributes); a muscle
/// missing one is the positioned error `missing-parameter` (the reader reports it already, so
/// a parsed file never has one).
pub fn params_as_written(file: &MuscleFile, d: &mut Diagnostics) -> Vec<ParamSet> {
    let mut out = Vec::new();
    for (i, m) in file.muscles.iter().enumerate() {
        match file.params_as_written(i) {
            Ok(p) => out.push(p),
            Err(missing) => {
                for p in missing {
                    d.push(crate::spec::muscles::missing_parameter(m, p));
                }
            }
        }
    }
    out
}

/// The variant to apply: `None` = the file's default, `Some("none")` = the file as written.
fn variant_name(file: &MuscleFile, variant: Option<&str>) -> Option<String> {
    match variant {
        Some("none") => None,
        Some(v) => Some(v.to_string()),
        None => file.default_variant.as_ref().map(|s| s.value.clone()),
    }
}

/// The `<set>`s of variant `name` (an `unknown-variant` error when the file has none).
fn variant_sets(file: &MuscleFile, name: &str, d: &mut Diagnostics) -> Vec<Override> {
    if let Some(v) = file.variants.iter().find(|v| v.name.value == name) {
        return v.sets.clone();
    }
    let mut names: Vec<&str> = file
        .variants
        .iter()
        .map(|v| v.name.value.as_str())
        .collect();
    names.push("none");
    let mut diag = Diagnostic::error(
        "unknown-variant",
        None,
        format!("{} defines no variant `{name}`", file.index.file()),
    )
    .with_expected(one_of(&names));
    if let Some(h) = did_you_mean(name, names.iter().copied()) {
        diag = diag.with_hint(h);
    }
    d.push(diag);
    Vec::new()
}

/// A parameter an override replaced: (muscle index or every muscle, parameter, origin).
pub type Overridden = (Option<usize>, Param, String);

/// The muscles an override or rule naming `muscle` applies to (every muscle for `None`);
/// `None` when no muscle has that name.
fn targets(file: &MuscleFile, muscle: Option<&str>) -> Option<Vec<usize>> {
    match muscle {
        None => Some((0..file.muscles.len()).collect()),
        Some(m) => file
            .muscles
            .iter()
            .position(|x| x.name.value == m)
            .map(|i| vec![i]),
    }
}

/// Apply one override to the settings or the parameters; what it replaced is returned (for the
/// `override-replaced` warning). A bad value or an unknown muscle is a diagnostic.
pub fn apply_override(
    o: &Override,
    file: &MuscleFile,
    settings: &mut SettingSet,
    params: &mut [ParamSet],
    d: &mut Diagnostics,
) -> Vec<Overridden> {
    let name = match &o.target {
        OverrideTarget::Setting(s) => s.name(),
        OverrideTarget::Param { param, .. } => param.name(),
    };
    let bad = |what: String, d: &mut Diagnostics| {
        d.push(
            Diagnostic::error(
                "bad-setting",
                o.span.clone(),
                format!("{}: `{name}` = `{}` is not valid", o.origin, o.value),
            )
            .with_expected(what),
        )
    };
    let (muscle, param) = match &o.target {
        OverrideTarget::Setting(s) => {
            match s.parse(&o.value) {
                Ok(v) => settings.set(v),
                Err(what) => bad(what, d),
            }
            return Vec::new();
        }
        OverrideTarget::Param { muscle, param } => (muscle, *param),
    };
    let v: f64 = match o.value.trim().parse() {
        Ok(v) if param.check(v).is_ok() => v,
        _ => {
            bad(param.check(f64::NAN).err().unwrap_or_default(), d);
            return Vec::new();
        }
    };
    let Some(ids) = targets(file, muscle.as_deref()) else {
        d.push(unknown_muscle(o, file, muscle.as_deref().unwrap_or("")));
        return Vec::new();
    };
    ids.into_iter()
        .map(|i| {
            params[i].set(param, v);
            (muscle.as_ref().map(|_| i), param, o.origin.clone())
        })
        .collect()
}

fn unknown_muscle(o: &Override, file: &MuscleFile, m: &str) -> Diagnostic {
    let names: Vec<&str> = file.muscles.iter().map(|x| x.name.value.as_str()).collect();
    let mut diag = Diagnostic::error(
        "unknown-muscle",
        o.span.clone(),
        format!("{}: no muscle `{m}` in {}", o.origin, file.index.file()),
    )
    .with_expected(one_of(&names));
    if let Some(h) = did_you_mean(m, names.iter().copied()) {
        diag = diag.with_hint(h);
    }
    diag
}

/// One subject rule on one muscle's parameters: `<set>` replaces, `<scale>` multiplies (a
/// tendon slack in the form it has: a ratio stays a ratio, a length a length).
pub fn apply_rule(op: RuleOp, param: Param, p: &mut ParamSet) {
    match op {
        RuleOp::Set(v) => p.set(param, v),
        RuleOp::Scale(f) => p.scale(param, f),
    }
}

/// Every rule of one group (an age group or a sex), in document order; a `<set>` that replaces
/// a stage-2 override adds a note.
pub fn apply_group(
    g: &Group,
    file: &MuscleFile,
    params: &mut [ParamSet],
    overridden: &[Overridden],
    notes: &mut Vec<String>,
) {
    for rule in &g.rules {
        let p = rule.param.value;
        let muscle = rule.muscle.as_ref().map(|m| m.value.as_str());
        for i in targets(file, muscle).unwrap_or_default() {
            if matches!(rule.op, RuleOp::Set(_)) {
                note_replaced(rule, g, file, i, overridden, notes);
            }
            apply_rule(rule.op, p, &mut params[i]);
        }
    }
}

fn note_replaced(
    rule: &Rule,
    g: &Group,
    file: &MuscleFile,
    i: usize,
    overridden: &[Overridden],
    notes: &mut Vec<String>,
) {
    let p = rule.param.value;
    if let Some((_, _, origin)) = overridden
        .iter()
        .find(|(m, q, _)| *q == p && m.is_none_or(|m| m == i))
    {
        let note = format!(
            "{origin} sets `{p}`, which the `{}` rule replaces for `{}`",
            g.name.value, file.muscles[i].name.value
        );
        if !notes.contains(&note) {
            notes.push(note);
        }
    }
}

/// The group named `want` (else the file's default) among `groups`; `Ok(None)` when the file
/// has no such groups and none is asked for.
fn pick_group(
    file: &MuscleFile,
    want: &Option<String>,
    default: &Option<Spanned<String>>,
    groups: &[Group],
    what: &str,
    d: &mut Diagnostics,
) -> Result<Option<usize>, ()> {
    let name = want
        .clone()
        .or_else(|| default.as_ref().map(|s| s.value.clone()));
    let names: Vec<&str> = groups.iter().map(|g| g.name.value.as_str()).collect();
    let file_name = file.index.file();
    let Some(n) = name else {
        if groups.is_empty() {
            return Ok(None);
        }
        d.push(
            Diagnostic::error(
                "no-group",
                None,
                format!("no {what} given and {file_name} sets no default"),
            )
            .with_expected(one_of(&names)),
        );
        return Err(());
    };
    if let Some(i) = groups.iter().position(|g| g.name.value == n) {
        return Ok(Some(i));
    }
    let mut diag = Diagnostic::error(
        "unknown-group",
        None,
        format!("{file_name} defines no {what} `{n}`"),
    )
    .with_expected(one_of(&names));
    if let Some(h) = did_you_mean(&n, names.iter().copied()) {
        diag = diag.with_hint(h);
    }
    d.push(diag);
    Err(())
}

/// The subject the model's geometry and parameters are written for: `<subjects
/// reference_height reference_mass mass_exponent>`, or `--reference-height` (which replaces the
/// file's reference height, and is the only one of a model without `<subjects>`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// Body height of the reference subject, m; `None`: not given (no height scaling).
    pub height: Option<f64>,
    /// Body mass of the reference subject, kg.
    pub mass: Option<f64>,
    /// Masses scale by k^mass_exponent when no body mass is given.
    pub mass_exponent: f64,
}

impl Reference {
    /// The file's rules, with the request's reference height in place of the file's.
    fn of(rules: &SubjectRules, request: &SubjectRequest) -> Self {
        Reference {
            height: request
                .reference_height
                .or(Some(rules.reference_height.value)),
            mass: rules.reference_mass.as_ref().map(|m| m.value),
            mass_exponent: rules.mass_exponent.value,
        }
    }
}

/// The scales of one subject: height (when known), k, body mass (when known), mass scale.
pub type Scales = (Option<f64>, f64, Option<f64>, f64);

/// Height, length scale k and mass scale of the subject: the requested height, else the sex's
/// height, else the reference height (else unknown, k = 1); a requested body mass over the
/// reference mass, else k^mass_exponent. A height to scale to without a reference height is
/// the error `no-reference-height`.
pub fn subject_scales(
    reference: &Reference,
    request: &SubjectRequest,
    sex_height: Option<f64>,
    file_name: &str,
    d: &mut Diagnostics,
) -> Option<Scales> {
    let err = |code: &'static str, msg: String| Diagnostic::error(code, None, msg);
    let asked = request.height.or(sex_height);
    for h in [asked, reference.height].into_iter().flatten() {
        if !(h > 0.0 && h.is_finite()) {
            d.push(
                err("bad-height", format!("height {h} m is not positive"))
                    .with_expected("a positive height in m"),
            );
            return None;
        }
    }
    let k = match (asked, reference.height) {
        (Some(h), Some(h0)) => h / h0,
        (Some(h), None) => {
            d.push(
                err(
                    "no-reference-height",
                    format!(
                        "{file_name} gives no reference height (`<subjects reference_height>`), \
                         so it cannot be scaled to a height of {h} m"
                    ),
                )
                .with_hint(
                    "give the height the model is written for with --reference-height H0 \
                     (m), or add <subjects reference_height=\"H0\"> to the muscle file",
                ),
            );
            return None;
        }
        (None, _) => 1.0,
    };
    let height = asked.or(reference.height);
    let (mass, mass_scale) = match (request.mass, reference.mass) {
        (Some(m), _) if !(m > 0.0 && m.is_finite()) => {
            d.push(
                err("bad-mass", format!("body mass {m} kg is not positive"))
                    .with_expected("a positive mass in kg"),
            );
            return None;
        }
        (Some(m), Some(rm)) => (Some(m), m / rm),
        (Some(_), None) => {
            d.push(err(
                "no-reference-mass",
                format!("{file_name} gives no reference_mass, so a body mass cannot scale it"),
            ));
            return None;
        }
        (None, rm) => {
            let s = k.powf(reference.mass_exponent);
            (rm.map(|rm| rm * s), s)
        }
    };
    Some((height, k, mass, mass_scale))
}

/// A model without `<subjects>` and without a `<subject>` record is one subject of unknown
/// height; `--height` with `--reference-height` scales it (masses by k^3), and an age group or
/// sex is the error `no-subject-rules`.
fn generic_subject(
    file: &MuscleFile,
    request: &SubjectRequest,
    d: &mut Diagnostics,
) -> Option<Subject> {
    if request.age.is_some() || request.sex.is_some() {
        d.push(
            Diagnostic::error(
                "no-subject-rules",
                None,
                format!(
                    "{} has no subject rules (`<subjects>`): an age group or sex cannot be \
                     applied to it",
                    file.index.file()
                ),
            )
            .with_hint("drop --age and --sex; --height with --reference-height scales any model"),
        );
        return None;
    }
    let reference = Reference {
        height: request.reference_height,
        mass: None,
        mass_exponent: 3.0,
    };
    let (height, k, mass, mass_scale) =
        subject_scales(&reference, request, None, file.index.file(), d)?;
    Some(Subject {
        age: None,
        sex: None,
        height,
        mass,
        length_scale: k,
        mass_scale,
    })
}

/// The subject of a file without rules (one written by `scale`): its record, unscaled; asking
/// for a subject is the error `no-subject-rules`.
fn recorded_subject(file: &MuscleFile, request: &SubjectRequest, d: &mut Diagnostics) -> Subject {
    let rec = file.subject.as_ref();
    if !request.is_empty() {
        let made = rec
            .map(|s| {
                format!(
                    " (it was made for {} {} {} m)",
                    s.age.as_deref().unwrap_or("?"),
                    s.sex.as_deref().unwrap_or("?"),
                    s.height
                        .map(|h| h.to_string())
                        .unwrap_or_else(|| "?".into())
                )
            })
            .unwrap_or_default();
        d.push(
            Diagnostic::error(
                "no-subject-rules",
                None,
                format!(
                    "{} describes one subject and has no subject rules{made}: subject options \
                     (age, sex, height, mass) cannot be applied to it",
                    file.index.file()
                ),
            )
            .with_hint("drop the subject options, or scale the original model file instead"),
        );
    }
    Subject {
        age: rec.and_then(|s| s.age.clone()),
        sex: rec.and_then(|s| s.sex.clone()),
        height: rec.and_then(|s| s.height),
        mass: rec.and_then(|s| s.mass),
        length_scale: 1.0,
        mass_scale: 1.0,
    }
}

/// Stage 3 and 4's subject: pick the age group and sex, apply their rules to `params`, and
/// work out the scales. `None` with the errors in `d` when a group or a scale is wrong.
fn apply_subject_rules(
    file: &MuscleFile,
    rules: &SubjectRules,
    request: &SubjectRequest,
    params: &mut [ParamSet],
    overridden: &[Overridden],
    notes: &mut Vec<String>,
    d: &mut Diagnostics,
) -> Option<Subject> {
    let age = pick_group(
        file,
        &request.age,
        &rules.default_age,
        &rules.ages,
        "age group",
        d,
    );
    let sex = pick_group(
        file,
        &request.sex,
        &rules.default_sex,
        &rules.sexes,
        "sex",
        d,
    );
    let (Ok(age), Ok(sex)) = (age, sex) else {
        return None;
    };
    let age = age.map(|i| &rules.ages[i]);
    let sex = sex.map(|i| &rules.sexes[i]);
    for g in age.into_iter().chain(sex) {
        apply_group(g, file, params, overridden, notes);
    }
    let sex_height = sex.and_then(|g| g.height.as_ref().map(|h| h.value));
    let file_name = file.index.file().to_string();
    let reference = Reference::of(rules, request);
    let (height, k, mass, mass_scale) =
        subject_scales(&reference, request, sex_height, &file_name, d)?;
    Some(Subject {
        age: age.map(|g| g.name.value.clone()),
        sex: sex.map(|g| g.name.value.clone()),
        height,
        mass,
        length_scale: k,
        mass_scale,
    })
}

/// Apply the variant, the overrides of both stages and the subject rules (module doc).
/// `variant`: `None` = the file's default variant, `Some("none")` = the file as written.
pub fn resolve(
    file: &MuscleFile,
    request: &SubjectRequest,
    variant: Option<&str>,
    overrides: &[Override],
) -> Result<Resolved, Diagnostics> {
    let mut d = Diagnostics::new();
    let mut settings = settings_as_written(file);
    let mut params = params_as_written(file, &mut d);
    if d.has_errors() {
        return Err(d);
    }
    let variant_name = variant_name(file, variant);
    let mut before = match &variant_name {
        Some(v) => variant_sets(file, v, &mut d),
        None => Vec::new(),
    };
    before.extend(
        overrides
            .iter()
            .filter(|o| o.stage == Stage::BeforeRules)
            .cloned(),
    );
    let mut overridden = Vec::new();
    for o in &before {
        overridden.extend(apply_override(o, file, &mut settings, &mut params, &mut d));
    }
    let mut notes = Vec::new();
    let subject = match &file.subjects {
        None if file.subject.is_none() => {
            generic_subject(file, request, &mut d).ok_or_else(|| d.clone())?
        }
        None => recorded_subject(file, request, &mut d),
        Some(rules) => {
            let s = apply_subject_rules(
                file,
                rules,
                request,
                &mut params,
                &overridden,
                &mut notes,
                &mut d,
            );
            s.ok_or_else(|| d.clone())?
        }
    };
    for p in &mut params {
        p.scale_lengths(subject.length_scale);
    }
    for o in overrides.iter().filter(|o| o.stage == Stage::AfterRules) {
        apply_override(o, file, &mut settings, &mut params, &mut d);
    }
    if d.has_errors() {
        return Err(d);
    }
    let muscles = per_muscle(file, &settings, params, &before, overrides);
    Ok(Resolved {
        subject,
        variant: variant_name,
        settings,
        muscles,
        notes,
    })
}

/// Each muscle's resolved parameters with its own settings: the model-level settings, replaced
/// by the muscle's own where it gives one, unless an override (of either stage) set that
/// setting, which then reaches every muscle.
fn per_muscle(
    file: &MuscleFile,
    settings: &SettingSet,
    params: Vec<ParamSet>,
    before: &[Override],
    overrides: &[Override],
) -> Vec<ResolvedMuscle> {
    let overridden_settings: Vec<Setting> = before
        .iter()
        .chain(overrides.iter().filter(|o| o.stage == Stage::AfterRules))
        .filter_map(|o| match o.target {
            OverrideTarget::Setting(s) => Some(s),
            OverrideTarget::Param { .. } => None,
        })
        .collect();
    file.muscles
        .iter()
        .zip(params)
        .map(|(m, params)| {
            let mut own = settings.clone();
            for (s, v) in &m.settings {
                if !overridden_settings.contains(s) {
                    own.set(v.value);
                }
            }
            ResolvedMuscle {
                name: m.name.value.clone(),
                params,
                settings: own,
            }
        })
        .collect()
}

/// Whether the resolved slack of a muscle is a length (m), as `scale` writes it back.
pub fn slack_is_length(m: &ResolvedMuscle) -> bool {
    matches!(m.params.tendon_slack, TendonSlack::Length(_))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::parse_override;
    use crate::muscle::{PennationModel, TendonSlack};
    use crate::spec::muscles::parse;

    const MUSCLES: &str = include_str!("../models/thelen2003/muscles.xml");

    fn file() -> MuscleFile {
        parse("muscles.xml", MUSCLES).unwrap().0
    }

    fn soleus(r: &Resolved) -> &ParamSet {
        &r.muscles[1].params
    }

    fn request(age: &str, sex: &str, height: Option<f64>) -> SubjectRequest {
        SubjectRequest {
            height,
            ..SubjectRequest::new(age, sex)
        }
    }

    #[test]
    fn sex_rule_scales_f0_and_keeps_the_rest() {
        let f = file();
        let mut d = Diagnostics::new();
        let mut p = params_as_written(&f, &mut d);
        let before = p.clone();
        let female = &f.subjects.as_ref().unwrap().sexes[1];
        apply_group(female, &f, &mut p, &[], &mut Vec::new());
        assert_eq!(p[1].f0, 3150.0 * 0.75);
        assert_eq!(p[0].f0, 1400.0 * 0.75);
        assert_eq!(
            ParamSet {
                f0: 3150.0,
                ..p[1].clone()
            },
            before[1]
        );
        assert!(d.is_empty());
    }

    #[test]
    fn age_rule_sets_table_1_and_scales_f0() {
        let f = file();
        let r = resolve(&f, &request("old", "male", None), Some("none"), &[]).unwrap();
        let s = soleus(&r);
        assert_eq!(
            (s.tau_deact, s.vmax, s.eps0_muscle, s.flen),
            (0.06, 8.0, 0.5, 1.8)
        );
        assert_eq!(s.f0, 3150.0 * 0.70);
        assert!(r.notes.is_empty());
    }

    #[test]
    fn rules_keep_the_slack_form() {
        let mut p = file().params_as_written(1).unwrap();
        apply_rule(RuleOp::Scale(2.0), Param::TendonSlackRatio, &mut p);
        assert_eq!(p.tendon_slack, TendonSlack::Ratio(17.6));
        p.tendon_slack = TendonSlack::Length(0.2);
        apply_rule(RuleOp::Scale(1.5), Param::TendonSlackRatio, &mut p);
        assert_eq!(p.tendon_slack, TendonSlack::Length(0.2 * 1.5));
        // A <set> of the ratio replaces a length: it was ignored before (the length won).
        apply_rule(RuleOp::Set(9.0), Param::TendonSlackRatio, &mut p);
        assert_eq!(p.tendon_slack, TendonSlack::Ratio(9.0));
    }

    #[test]
    fn height_scales_lengths_and_masses() {
        let f = file();
        let rules = f.subjects.as_ref().unwrap();
        let young = request("young", "male", None);
        let reference = Reference::of(rules, &young);
        let mut d = Diagnostics::new();
        let (h, k, mass, ms) = subject_scales(&reference, &young, Some(1.62), "m", &mut d).unwrap();
        assert_eq!((h, k), (Some(1.62), 1.62 / 1.75));
        assert_eq!(ms, k.powf(3.0));
        assert_eq!(mass, Some(75.16 * k.powf(3.0)));
        let with_mass = SubjectRequest {
            mass: Some(60.0),
            ..request("young", "male", Some(1.9))
        };
        let (h, _, mass, ms) = subject_scales(&reference, &with_mass, None, "m", &mut d).unwrap();
        assert_eq!((h, mass, ms), (Some(1.9), Some(60.0), 60.0 / 75.16));
        let r = resolve(&f, &request("young", "female", None), Some("none"), &[]).unwrap();
        assert_eq!(soleus(&r).l0, 0.030 * (1.62 / 1.75));
        assert_eq!(soleus(&r).tendon_slack, TendonSlack::Ratio(8.8));
        assert!(d.is_empty());
    }

    #[test]
    fn overrides_apply_in_their_stage() {
        let f = file();
        let old = request("old", "male", Some(1.5));
        let set = |s: &str, stage| parse_override(s, stage).unwrap();
        // Before the rules: the old rule replaces it (with a warning).
        let before = [set("tau_deact=0.05", Stage::BeforeRules)];
        let r = resolve(&f, &old, Some("none"), &before).unwrap();
        assert_eq!(soleus(&r).tau_deact, 0.06);
        assert_eq!(r.notes.len(), 4, "{:?}", r.notes);
        // After the rules: old with the young deactivation, no warning.
        let after = [set("tau_deact=0.05", Stage::AfterRules)];
        let r = resolve(&f, &old, Some("none"), &after).unwrap();
        assert_eq!(soleus(&r).tau_deact, 0.05);
        assert!(r.notes.is_empty());
        // A scaled rule applies to a before-stage value; after-stage values are final.
        let f0 = [
            set("soleus.f0=1000", Stage::BeforeRules),
            set("dorsiflexors.f0=1000", Stage::AfterRules),
        ];
        let r = resolve(&f, &old, Some("none"), &f0).unwrap();
        assert_eq!(soleus(&r).f0, 1000.0 * 0.70);
        assert_eq!(r.muscles[0].params.f0, 1000.0);
        // Lengths given after the rules are not height-scaled; before, they are.
        let l0 = [
            set("soleus.l0=0.04", Stage::BeforeRules),
            set("dorsiflexors.l0=0.04", Stage::AfterRules),
        ];
        let r = resolve(&f, &old, Some("none"), &l0).unwrap();
        assert_eq!(soleus(&r).l0, 0.04 * (1.5 / 1.75));
        assert_eq!(r.muscles[0].params.l0, 0.04);
        // Settings, after the variant: the last stage wins.
        let s = [set("pennation_model=constant_thickness", Stage::AfterRules)];
        let r = resolve(&f, &old, Some("literal"), &s).unwrap();
        assert_eq!(
            r.settings.pennation_model,
            PennationModel::ConstantThickness
        );
        let r = resolve(&f, &old, Some("literal"), &[]).unwrap();
        assert_eq!(r.settings.pennation_model, PennationModel::FixedAngle);
    }
}
