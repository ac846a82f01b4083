//! Subject rules as a pure function: (muscle file, subject, overrides) -> resolved values.
//!
//! Implements the subject groups of Thelen (2003): the age adjustments of Table 1 (and the 30 %
//! loss of F0 of the Methods, "Isometric Strength"), the sex rule of the Table 2 caption (female
//! F0 x 0.75) and height scaling (Methods, "Ankle Simulations": segment lengths, origins,
//! insertions and fiber lengths scale with stature; tendon-slack / fiber-length ratios are
//! invariant). None of those numbers live here: they are the `<subjects>` rules of the file.
//!
//! Order: the file's values (defaults, then the muscle's own attributes), then the variant's
//! and the command line's overrides (they edit the file as written, the young-male base), then
//! the age group's rules, then the sex's rules, each in document order. Height scaling by
//! k = height / reference_height is applied last to every length (L0, an absolute tendon slack
//! length, path points and the URDF geometry); masses scale by k^mass_exponent unless a body
//! mass is given, inertias by the mass ratio times k^2.

use std::collections::BTreeMap;

use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics};
use crate::spec::muscles::{MuscleFile, Override, RuleOp};
use crate::spec::params::{OverrideTarget, Param, Setting, SettingValue};
use crate::spec::reader::one_of;

/// Which subject to build; `None` fields take the file's defaults.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SubjectRequest {
    pub age: Option<String>,
    pub sex: Option<String>,
    /// Body height, m.
    pub height: Option<f64>,
    /// Body mass, kg.
    pub mass: Option<f64>,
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
    /// Body height, m.
    pub height: f64,
    /// Body mass, kg, when known.
    pub mass: Option<f64>,
    /// k = height / reference height: every length is multiplied by it.
    pub length_scale: f64,
    /// Every segment mass is multiplied by it.
    pub mass_scale: f64,
}

impl Subject {
    /// "young male, 1.75 m".
    pub fn label(&self) -> String {
        let mut parts = Vec::new();
        if let Some(a) = &self.age {
            parts.push(a.clone());
        }
        if let Some(s) = &self.sex {
            parts.push(s.clone());
        }
        parts.push(format!("{:.2} m", self.height));
        parts.join(" ")
    }
}

/// The resolved values of one muscle, before the muscle model is built.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedMuscle {
    pub name: String,
    /// Every parameter of [`Param::ALL`] (L0 already scaled by k; pennation in degrees).
    pub values: BTreeMap<Param, f64>,
    /// Tendon slack length, m (scaled).
    pub tendon_slack: f64,
}

impl ResolvedMuscle {
    pub fn get(&self, p: Param) -> f64 {
        self.values.get(&p).copied().unwrap_or(f64::NAN)
    }
}

/// Everything the subject rules and overrides decide.
#[derive(Clone, Debug, PartialEq)]
pub struct Resolved {
    pub subject: Subject,
    pub variant: Option<String>,
    pub settings: BTreeMap<Setting, SettingValue>,
    pub muscles: Vec<ResolvedMuscle>,
    /// Warnings (for example an override replaced by a subject rule).
    pub notes: Vec<String>,
}

/// Built-in setting defaults (the independent implementation's regularisation, see
/// `tests/data/modelling_choices.md`), used where the file says nothing.
pub fn default_setting(s: Setting) -> SettingValue {
    use crate::spec::params::{PassiveChoice, PennationChoice, TendonChoice};
    match s {
        Setting::MinimumActivation => SettingValue::Number(0.0),
        Setting::PennationModel => SettingValue::Pennation(PennationChoice::ConstantThickness),
        Setting::TendonModel => SettingValue::Tendon(TendonChoice::Compliant),
        Setting::FvExtrapolationThreshold => SettingValue::Number(0.95),
        Setting::FvActivationFloor => SettingValue::Number(0.001),
        Setting::MinimumFiberLengthRatio => SettingValue::Number(0.01),
        Setting::MaximumPennationDeg => SettingValue::Number(0.1f64.acos().to_degrees()),
        Setting::PassiveForceBelowOptimal => SettingValue::PassiveBelowOptimal(PassiveChoice::Zero),
    }
}

/// Apply variant, overrides and subject rules. `variant`: `None` = the file's default variant,
/// `Some("none")` = the file as written.
pub fn resolve(
    file: &MuscleFile,
    request: &SubjectRequest,
    variant: Option<&str>,
    overrides: &[Override],
) -> Result<Resolved, Diagnostics> {
    let mut d = Diagnostics::new();
    let file_name = file.index.file().clone();
    let err = |code: &'static str, msg: String| Diagnostic::error(code, None, msg);

    // Settings and base parameters as written.
    let mut settings: BTreeMap<Setting, SettingValue> = Setting::ALL
        .iter()
        .map(|s| {
            (
                *s,
                file.settings
                    .get(s)
                    .map(|v| v.value)
                    .unwrap_or_else(|| default_setting(*s)),
            )
        })
        .collect();
    let mut values: Vec<BTreeMap<Param, f64>> = Vec::new();
    let mut slack_abs: Vec<Option<f64>> = Vec::new();
    for m in &file.muscles {
        let mut v: BTreeMap<Param, f64> =
            file.defaults.iter().map(|(p, s)| (*p, s.value)).collect();
        for (p, s) in &m.params {
            v.insert(*p, s.value);
        }
        values.push(v);
        slack_abs.push(m.tendon_slack.as_ref().map(|s| s.value));
    }

    // Variant, then command-line overrides.
    let variant_name = match variant {
        Some("none") => None,
        Some(v) => Some(v.to_string()),
        None => file.default_variant.as_ref().map(|s| s.value.clone()),
    };
    let mut all: Vec<Override> = Vec::new();
    if let Some(vn) = &variant_name {
        match file.variants.iter().find(|v| &v.name.value == vn) {
            Some(v) => all.extend(v.sets.iter().cloned()),
            None => {
                let mut names: Vec<&str> = file
                    .variants
                    .iter()
                    .map(|v| v.name.value.as_str())
                    .collect();
                names.push("none");
                let mut diag = err(
                    "unknown-variant",
                    format!("{file_name} defines no variant `{vn}`"),
                )
                .with_expected(one_of(&names));
                if let Some(h) = did_you_mean(vn, names.iter().copied()) {
                    diag = diag.with_hint(h);
                }
                d.push(diag);
            }
        }
    }
    all.extend(overrides.iter().cloned());
    let mut overridden: Vec<(Option<usize>, Param, String)> = Vec::new();
    for o in &all {
        match &o.target {
            OverrideTarget::Setting(s) => match s.parse(&o.value) {
                Ok(v) => {
                    settings.insert(*s, v);
                }
                Err(what) => d.push(
                    Diagnostic::error(
                        "bad-setting",
                        o.span.clone(),
                        format!("{}: `{s}` = `{}` is not valid", o.origin, o.value),
                    )
                    .with_expected(what),
                ),
            },
            OverrideTarget::Param { muscle, param } => {
                let v: f64 = match o.value.trim().parse() {
                    Ok(v) if param.check(v).is_ok() => v,
                    _ => {
                        d.push(
                            Diagnostic::error(
                                "bad-setting",
                                o.span.clone(),
                                format!("{}: `{param}` = `{}` is not valid", o.origin, o.value),
                            )
                            .with_expected(param.check(f64::NAN).err().unwrap_or("a number")),
                        );
                        continue;
                    }
                };
                let targets: Vec<usize> = match muscle {
                    None => (0..file.muscles.len()).collect(),
                    Some(m) => match file.muscles.iter().position(|x| &x.name.value == m) {
                        Some(i) => vec![i],
                        None => {
                            let names: Vec<&str> =
                                file.muscles.iter().map(|x| x.name.value.as_str()).collect();
                            let mut diag = Diagnostic::error(
                                "unknown-muscle",
                                o.span.clone(),
                                format!("{}: no muscle `{m}` in {file_name}", o.origin),
                            )
                            .with_expected(one_of(&names));
                            if let Some(h) = did_you_mean(m, names.iter().copied()) {
                                diag = diag.with_hint(h);
                            }
                            d.push(diag);
                            continue;
                        }
                    },
                };
                for i in targets {
                    values[i].insert(*param, v);
                    if *param == Param::TendonSlackRatio {
                        slack_abs[i] = None;
                    }
                    overridden.push((muscle.as_ref().map(|_| i), *param, o.origin.clone()));
                }
            }
        }
    }

    // Subject rules.
    let mut notes = Vec::new();
    let subject = match &file.subjects {
        None => {
            if !request.is_empty() {
                let made = file
                    .subject
                    .as_ref()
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
                    err(
                        "no-subject-rules",
                        format!(
                            "{file_name} describes one subject and has no subject rules{made}: \
                             subject options (age, sex, height, mass) cannot be applied to it"
                        ),
                    )
                    .with_hint(
                        "drop the subject options, or scale the original model file instead",
                    ),
                );
            }
            let rec = file.subject.as_ref();
            Subject {
                age: rec.and_then(|s| s.age.clone()),
                sex: rec.and_then(|s| s.sex.clone()),
                height: rec.and_then(|s| s.height).unwrap_or(f64::NAN),
                mass: rec.and_then(|s| s.mass),
                length_scale: 1.0,
                mass_scale: 1.0,
            }
        }
        Some(rules) => {
            let pick = |want: &Option<String>,
                        def: &Option<crate::spec::reader::Spanned<String>>,
                        groups: &[crate::spec::muscles::Group],
                        what: &str,
                        d: &mut Diagnostics| {
                let name = want
                    .clone()
                    .or_else(|| def.as_ref().map(|s| s.value.clone()));
                let names: Vec<&str> = groups.iter().map(|g| g.name.value.as_str()).collect();
                match name {
                    None if groups.is_empty() => Ok(None),
                    None => {
                        d.push(
                            err(
                                "no-group",
                                format!("no {what} given and {file_name} sets no default"),
                            )
                            .with_expected(one_of(&names)),
                        );
                        Err(())
                    }
                    Some(n) => match groups.iter().position(|g| g.name.value == n) {
                        Some(i) => Ok(Some(i)),
                        None => {
                            let mut diag = err(
                                "unknown-group",
                                format!("{file_name} defines no {what} `{n}`"),
                            )
                            .with_expected(one_of(&names));
                            if let Some(h) = did_you_mean(&n, names.iter().copied()) {
                                diag = diag.with_hint(h);
                            }
                            d.push(diag);
                            Err(())
                        }
                    },
                }
            };
            let age = pick(
                &request.age,
                &rules.default_age,
                &rules.ages,
                "age group",
                &mut d,
            );
            let sex = pick(
                &request.sex,
                &rules.default_sex,
                &rules.sexes,
                "sex",
                &mut d,
            );
            let (Ok(age), Ok(sex)) = (age, sex) else {
                return Err(d);
            };
            let groups = age
                .map(|i| &rules.ages[i])
                .into_iter()
                .chain(sex.map(|i| &rules.sexes[i]));
            for g in groups {
                for rule in &g.rules {
                    let p = rule.param.value;
                    let targets: Vec<usize> = match &rule.muscle {
                        None => (0..file.muscles.len()).collect(),
                        Some(m) => file
                            .muscles
                            .iter()
                            .position(|x| x.name.value == m.value)
                            .into_iter()
                            .collect(),
                    };
                    for i in targets {
                        match rule.op {
                            RuleOp::Set(v) => {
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
                                values[i].insert(p, v);
                            }
                            RuleOp::Scale(f) => {
                                if let Some(x) = values[i].get_mut(&p) {
                                    *x *= f;
                                } else if p == Param::TendonSlackRatio {
                                    if let Some(a) = &mut slack_abs[i] {
                                        *a *= f;
                                    }
                                }
                            }
                        }
                    }
                }
            }
            let sex_height = sex.and_then(|i| rules.sexes[i].height.as_ref().map(|h| h.value));
            let height = request
                .height
                .or(sex_height)
                .unwrap_or(rules.reference_height.value);
            if !(height > 0.0 && height.is_finite()) {
                d.push(
                    err("bad-height", format!("height {height} m is not positive"))
                        .with_expected("a positive height in m"),
                );
                return Err(d);
            }
            let k = height / rules.reference_height.value;
            let (mass, mass_scale) = match request.mass {
                Some(m) if !(m > 0.0 && m.is_finite()) => {
                    d.push(
                        err("bad-mass", format!("body mass {m} kg is not positive"))
                            .with_expected("a positive mass in kg"),
                    );
                    return Err(d);
                }
                Some(m) => match &rules.reference_mass {
                    Some(rm) => (Some(m), m / rm.value),
                    None => {
                        d.push(err(
                            "no-reference-mass",
                            format!("{file_name} gives no reference_mass, so a body mass cannot scale it"),
                        ));
                        return Err(d);
                    }
                },
                None => {
                    let s = k.powf(rules.mass_exponent.value);
                    (rules.reference_mass.as_ref().map(|rm| rm.value * s), s)
                }
            };
            Subject {
                age: age.map(|i| rules.ages[i].name.value.clone()),
                sex: sex.map(|i| rules.sexes[i].name.value.clone()),
                height,
                mass,
                length_scale: k,
                mass_scale,
            }
        }
    };

    // Every parameter must now have a value; apply height scaling.
    let k = subject.length_scale;
    let mut muscles = Vec::new();
    for (i, m) in file.muscles.iter().enumerate() {
        let mut v = values[i].clone();
        for p in Param::ALL {
            let given_as_length = p == Param::TendonSlackRatio && slack_abs[i].is_some();
            if !v.contains_key(&p) && !given_as_length {
                d.push(
                    Diagnostic::error(
                        "missing-parameter",
                        Some(m.span.clone()),
                        format!("muscle `{}` has no value for `{p}`", m.name.value),
                    )
                    .with_expected(format!("`{p}` on the muscle or in `<defaults>`")),
                );
            }
        }
        if let Some(l0) = v.get_mut(&Param::L0) {
            *l0 *= k;
        }
        let l0 = v.get(&Param::L0).copied().unwrap_or(f64::NAN);
        let tendon_slack = match slack_abs[i] {
            Some(a) => {
                v.insert(Param::TendonSlackRatio, a * k / l0);
                a * k
            }
            None => v.get(&Param::TendonSlackRatio).copied().unwrap_or(f64::NAN) * l0,
        };
        muscles.push(ResolvedMuscle {
            name: m.name.value.clone(),
            values: v,
            tendon_slack,
        });
    }
    if d.has_errors() {
        return Err(d);
    }
    Ok(Resolved {
        subject,
        variant: variant_name,
        settings,
        muscles,
        notes,
    })
}
