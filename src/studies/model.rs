//! A study's model: the files read once, and the evaluation of one point (a subject plus edits
//! of its parameters) into the outcomes of interest.
//!
//! **Stages** (module docs of [`crate::spec::study`]). A value `after` the rules is an override
//! of the subject API's after stage (`--set-after`: the subject's final value, after height
//! scaling). A factor needs the value it multiplies, so it becomes a subject rule of the parsed
//! muscle file: `before` = first rule of the subject's chain (age group rules, then sex rules),
//! so it scales the file's value and a later rule that sets the same parameter wins, as with
//! `--set`; `after` = last rule of the chain (height scaling of L0 follows). A value `before`
//! is the first rule of the chain too. The attribution's cells put the other group's rules
//! right after the subject's own age rules. A file without subject rules has one value per
//! parameter, so both stages are the same there (a plain override). Settings, height and mass
//! are never touched by subject rules and have no stage.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::compile::{self, LoadOptions};
use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, Span};
use crate::protocol::{self, RunOptions};
use crate::spec::muscles::{
    self as muscle_spec, MuscleFile, Override, Rule, RuleOp, Stage as OverrideStage,
};
use crate::spec::params::{OverrideTarget, Param};
use crate::spec::protocols::{self, ProtocolFile};
use crate::spec::reader::{one_of, Spanned};
use crate::spec::study::{self, Stage, StudyFile, Target};
use crate::spec::{ModelSpec, Sources};
use crate::subject::SubjectRequest;

/// Why a study could not be loaded.
#[derive(Debug)]
pub enum StudyError {
    /// A file could not be read (exit 2).
    Io(Diagnostic),
    /// A file's content is wrong (exit 1, positioned).
    Invalid(Diagnostics),
    /// A model evaluation failed (exit 1).
    Failed(String),
}

impl std::fmt::Display for StudyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StudyError::Io(d) => write!(f, "{d}"),
            StudyError::Invalid(d) => write!(f, "{d}"),
            StudyError::Failed(m) => f.write_str(m),
        }
    }
}

impl From<Diagnostics> for StudyError {
    fn from(d: Diagnostics) -> Self {
        StudyError::Invalid(d)
    }
}

/// One edit of a point: a target and its value (a factor when the target says so).
#[derive(Clone, Debug)]
pub struct Edit {
    pub target: Target,
    pub value: f64,
    /// The study file's `<parameter>`, the span of the rule made from it.
    pub span: Span,
}

/// A point of a study: which subject, and which edits.
#[derive(Clone, Debug, Default)]
pub struct Point {
    pub subject: SubjectRequest,
    pub edits: Vec<Edit>,
    /// Subject rules of another age group, placed after the subject's own age rules (and
    /// before its sex rules): the cells of an attribution.
    pub extra_rules: Vec<Rule>,
}

/// The files of a study, read and parsed once.
#[derive(Clone, Debug)]
pub struct StudyModel {
    pub study: StudyFile,
    /// The study file's text (its sha256 names the study in every output).
    pub study_text: String,
    /// The URDF and the muscle file, parsed once; every point edits a copy of the muscle file.
    pub spec: ModelSpec,
    pub protocols: ProtocolFile,
    /// Every input file, for the output rule (no output is an input).
    pub inputs: Vec<PathBuf>,
    /// The protocols to run (those the outcomes name, else all), in file order.
    pub run_protocols: Vec<String>,
    /// The outcome keys, in study order (every key of the protocols when the study lists none).
    pub outcomes: Vec<String>,
    /// The base subject of the sensitivity analyses.
    pub base: SubjectRequest,
}

fn io(d: Diagnostic) -> StudyError {
    if compile::is_content_error(&d) {
        StudyError::Invalid(Diagnostics(vec![d]))
    } else {
        StudyError::Io(d)
    }
}

impl From<compile::LoadError> for StudyError {
    fn from(e: compile::LoadError) -> Self {
        match e {
            compile::LoadError::Io(d) => io(d),
            compile::LoadError::Invalid(d) => StudyError::Invalid(d),
        }
    }
}

impl StudyModel {
    /// Read the study file and the files it names; check its names against the model and
    /// evaluate the base subject once (which checks the outcome keys).
    pub fn load(sources: &Sources, path: &Path) -> Result<(StudyModel, Diagnostics), StudyError> {
        let study_text = sources.read(path).map_err(io)?.text;
        let (study, mut warnings) = study::parse(&path.display().to_string(), &study_text)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let mpath = dir.join(&study.model.muscles.value);
        let ppath = dir.join(&study.model.protocols.value);
        let upath = study.model.urdf.as_ref().map(|u| dir.join(&u.value));
        let spec = ModelSpec::read(sources, &mpath, upath.as_deref())?;
        warnings.extend(spec.warnings());
        let upath = upath.unwrap_or_else(|| spec.muscles.urdf_path(&mpath));
        let ptext = sources.read(&ppath).map_err(io)?;
        let (protocols, w) = protocols::parse(&ptext.name, &ptext.text)?;
        warnings.extend(w);
        let base = subject_request(&study.subject);
        let mut m = StudyModel {
            inputs: vec![path.to_path_buf(), mpath, upath, ppath],
            run_protocols: Vec::new(),
            outcomes: Vec::new(),
            study,
            study_text,
            spec,
            protocols,
            base,
        };
        m.check_names()?;
        m.run_protocols = m.protocols_named()?;
        let all = m.run(&Point {
            subject: m.base.clone(),
            ..Point::default()
        })?;
        m.outcomes = m.check_outcomes(&all)?;
        Ok((m, warnings))
    }

    /// The sha256 of the study file's text.
    pub fn study_sha256(&self) -> String {
        compile::sha256_hex(&self.study_text)
    }

    /// Every muscle and group the study names exists in the muscle file.
    fn check_names(&self) -> Result<(), StudyError> {
        let mut d = Diagnostics::new();
        let muscles: Vec<&str> = self
            .spec
            .muscles
            .file
            .muscles
            .iter()
            .map(|m| m.name.value.as_str())
            .collect();
        let s = &self.study;
        let params = s.cohort.iter().flat_map(|c| &c.parameters);
        let params = params
            .chain(s.elasticity.iter().flat_map(|e| &e.parameters))
            .chain(s.sobol.iter().flat_map(|x| &x.parameters));
        for p in params {
            if let Target::Param {
                muscle: Some(m), ..
            } = &p.target
            {
                if !muscles.contains(&m.as_str()) {
                    push_unknown(&mut d, &p.name.span, "muscle", m, &muscles);
                }
            }
        }
        let (ages, sexes) = self.group_names();
        for g in s.cohort.iter().flat_map(|c| &c.groups) {
            let names = match g.kind {
                study::GroupKind::Age => &ages,
                study::GroupKind::Sex => &sexes,
            };
            for c in &g.categories {
                if !names.contains(&c.value.as_str()) {
                    push_unknown(&mut d, &c.span, "group", &c.value, names);
                }
            }
        }
        let named = [&s.subject.age]
            .into_iter()
            .flatten()
            .map(|a| (a, &ages))
            .chain(s.subject.sex.iter().map(|x| (x, &sexes)))
            .chain(
                s.attribution
                    .iter()
                    .flat_map(|a| [(&a.baseline, &ages), (&a.other, &ages)]),
            );
        for (v, names) in named {
            if !names.contains(&v.value.as_str()) {
                push_unknown(&mut d, &v.span, "group", &v.value, names);
            }
        }
        if d.has_errors() {
            Err(d.into())
        } else {
            Ok(())
        }
    }

    /// The muscle file's age groups and sexes.
    pub fn group_names(&self) -> (Vec<&str>, Vec<&str>) {
        fn names(g: &[muscle_spec::Group]) -> Vec<&str> {
            g.iter().map(|x| x.name.value.as_str()).collect()
        }
        match &self.spec.muscles.file.subjects {
            Some(r) => (names(&r.ages), names(&r.sexes)),
            None => (Vec::new(), Vec::new()),
        }
    }

    /// The protocols the outcome keys name (the key's first component), else all.
    fn protocols_named(&self) -> Result<Vec<String>, StudyError> {
        let all: Vec<&str> = self
            .protocols
            .protocols
            .iter()
            .map(|p| p.name().value.as_str())
            .collect();
        let mut d = Diagnostics::new();
        let mut want: Vec<&str> = Vec::new();
        for o in &self.study.outcomes {
            let p = o.value.split('.').next().unwrap_or("");
            if !all.contains(&p) {
                push_unknown(&mut d, &o.span, "protocol", p, &all);
            } else if !want.contains(&p) {
                want.push(p);
            }
        }
        if d.has_errors() {
            return Err(d.into());
        }
        let keep = |p: &&str| want.is_empty() || want.contains(p);
        Ok(all.into_iter().filter(keep).map(str::to_string).collect())
    }

    /// The outcome keys: the study's, each checked against what the protocols measure.
    fn check_outcomes(&self, all: &BTreeMap<String, f64>) -> Result<Vec<String>, StudyError> {
        if self.study.outcomes.is_empty() {
            return Ok(all.keys().cloned().collect());
        }
        let names: Vec<&str> = all.keys().map(String::as_str).collect();
        let mut d = Diagnostics::new();
        for o in &self.study.outcomes {
            if !all.contains_key(&o.value) {
                push_unknown(&mut d, &o.span, "outcome", &o.value, &names);
            }
        }
        if d.has_errors() {
            return Err(d.into());
        }
        Ok(self
            .study
            .outcomes
            .iter()
            .map(|o| o.value.clone())
            .collect())
    }

    /// The outcomes of interest at `point`, in [`Self::outcomes`] order.
    pub fn evaluate(&self, point: &Point) -> Result<Vec<f64>, StudyError> {
        let all = self.run(point)?;
        Ok(self
            .outcomes
            .iter()
            .map(|k| all.get(k).copied().unwrap_or(f64::NAN))
            .collect())
    }

    /// The muscle file with `point`'s rules, and the load options with its overrides.
    pub fn edited(&self, point: &Point) -> Result<(ModelSpec, LoadOptions), StudyError> {
        let mut spec = self.spec.clone();
        let mut opts = LoadOptions {
            subject: point.subject.clone(),
            variant: self.study.model.variant.as_ref().map(|v| v.value.clone()),
            ..Default::default()
        };
        let mut rules = Placed {
            before: Vec::new(),
            age_end: point.extra_rules.clone(),
            after: Vec::new(),
        };
        for e in &point.edits {
            match &e.target {
                Target::Height => opts.subject.height = Some(e.value),
                Target::Mass => opts.subject.mass = Some(e.value),
                Target::Setting(s) => opts.overrides.push(Override {
                    target: OverrideTarget::Setting(*s),
                    value: format!("{}", e.value),
                    span: Some(e.span.clone()),
                    origin: format!("study parameter {s}"),
                    stage: OverrideStage::BeforeRules,
                }),
                Target::Param {
                    muscle,
                    param,
                    stage,
                    factor,
                } => {
                    // A value after the rules is the subject API's own after stage
                    // (`--set-after`); a factor needs the subject's value, so it is a rule.
                    if *stage == Stage::After && !*factor {
                        opts.overrides.push(Override {
                            target: OverrideTarget::Param {
                                muscle: muscle.clone(),
                                param: *param,
                            },
                            value: format!("{}", e.value),
                            span: Some(e.span.clone()),
                            origin: format!("study parameter {}", param),
                            stage: OverrideStage::AfterRules,
                        });
                        continue;
                    }
                    let rule = rule(*param, muscle.as_deref(), *factor, e);
                    match stage {
                        Stage::Before => rules.before.push(rule),
                        Stage::After => rules.after.push(rule),
                    }
                }
            }
        }
        place_rules(
            &mut spec.muscles.file,
            &opts.subject,
            rules,
            &mut opts.overrides,
        )?;
        Ok((spec, opts))
    }

    /// Every outcome of the protocols to run at `point`.
    pub fn run(&self, point: &Point) -> Result<BTreeMap<String, f64>, StudyError> {
        let (spec, opts) = self.edited(point)?;
        let (model, _) = compile::compile_spec(&spec, &opts)?;
        let (prepared, _) = protocol::prepare(&model, &self.protocols)?;
        let mut out = BTreeMap::new();
        for name in &self.run_protocols {
            let ropts = RunOptions {
                protocol: Some(name.clone()),
                skip_series: true,
                ..Default::default()
            };
            let o = protocol::run_study(&model, &prepared, &ropts)
                .map_err(|e| StudyError::Failed(format!("{}: {e}", model.subject.label())))?;
            // Keyed as `run --json` prints them (the typed key's Display).
            out.extend(o.values.into_iter().map(|(k, v)| (k.to_string(), v)));
        }
        Ok(out)
    }
}

fn subject_request(s: &study::SubjectSpec) -> SubjectRequest {
    SubjectRequest {
        age: s.age.as_ref().map(|a| a.value.clone()),
        sex: s.sex.as_ref().map(|a| a.value.clone()),
        height: s.height.as_ref().map(|h| h.value),
        mass: s.mass.as_ref().map(|m| m.value),
        reference_height: None,
    }
}

fn push_unknown(d: &mut Diagnostics, span: &Span, what: &str, name: &str, names: &[&str]) {
    let mut e = Diagnostic::error(
        "unknown-name",
        Some(span.clone()),
        format!("the model has no {what} `{name}`"),
    )
    .with_expected(one_of(names));
    if let Some(h) = did_you_mean(name, names.iter().copied()) {
        e = e.with_hint(h);
    }
    d.push(e);
}

fn rule(param: Param, muscle: Option<&str>, factor: bool, e: &Edit) -> Rule {
    Rule {
        span: e.span.clone(),
        param: Spanned {
            value: param,
            span: e.span.clone(),
        },
        muscle: muscle.map(|m| Spanned {
            value: m.to_string(),
            span: e.span.clone(),
        }),
        op: if factor {
            RuleOp::Scale(e.value)
        } else {
            RuleOp::Set(e.value)
        },
    }
}

/// Rules to put into a subject's chain.
struct Placed {
    /// First of the chain.
    before: Vec<Rule>,
    /// After the age group's own rules.
    age_end: Vec<Rule>,
    /// Last of the chain.
    after: Vec<Rule>,
}

impl Placed {
    fn is_empty(&self) -> bool {
        self.before.is_empty() && self.age_end.is_empty() && self.after.is_empty()
    }
}

/// `not-applicable` at `span`.
fn not_applicable(span: Option<Span>, message: &str) -> Diagnostic {
    Diagnostic::error("not-applicable", span, message.to_string())
}

/// Put the rules where [`Placed`] says in the chain of rules `subject` gets (module docs). A
/// file without subject rules takes plain values as overrides and refuses factors. Rules to
/// place after the age rules need the subject to have an age group (an error otherwise: they
/// used to be dropped without a word, and an attribution cell then ran without them).
fn place_rules(
    spec: &mut MuscleFile,
    subject: &SubjectRequest,
    placed: Placed,
    overrides: &mut Vec<Override>,
) -> Result<(), StudyError> {
    if placed.is_empty() {
        return Ok(());
    }
    let Some(rules) = spec.subjects.as_mut() else {
        return rules_as_overrides(placed, overrides);
    };
    let Placed {
        before,
        age_end,
        after,
    } = placed;
    let age = group_index(&subject.age, &rules.default_age, &rules.ages);
    let sex = group_index(&subject.sex, &rules.default_sex, &rules.sexes);
    let first_span = |rs: &[&Vec<Rule>]| {
        rs.iter()
            .flat_map(|r| r.iter())
            .map(|r| r.span.clone())
            .next()
    };
    let chain_first = match (age, sex) {
        (Some(i), _) => &mut rules.ages[i].rules,
        (None, Some(i)) => &mut rules.sexes[i].rules,
        (None, None) => {
            return Err(StudyError::Invalid(Diagnostics(vec![not_applicable(
                first_span(&[&before, &after, &age_end]),
                "the subject has neither an age group nor a sex, so no rule chain to edit",
            )])));
        }
    };
    for (k, r) in before.into_iter().enumerate() {
        chain_first.insert(k, r);
    }
    match age {
        Some(i) => rules.ages[i].rules.extend(age_end),
        None if !age_end.is_empty() => {
            let groups: Vec<&str> = rules.ages.iter().map(|g| g.name.value.as_str()).collect();
            return Err(StudyError::Invalid(Diagnostics(vec![not_applicable(
                first_span(&[&age_end]),
                "rules placed after the subject's age rules, but the subject has no age group",
            )
            .with_expected(one_of(&groups))])));
        }
        None => {}
    }
    let chain_last = match (sex, age) {
        (Some(i), _) => &mut rules.sexes[i].rules,
        (None, Some(i)) => &mut rules.ages[i].rules,
        (None, None) => return Ok(()),
    };
    chain_last.extend(after);
    Ok(())
}

/// The group the subject asks for (`want`), else the file's default, by index in `groups`.
fn group_index(
    want: &Option<String>,
    default: &Option<Spanned<String>>,
    groups: &[muscle_spec::Group],
) -> Option<usize> {
    let name = want
        .clone()
        .or_else(|| default.as_ref().map(|d| d.value.clone()))?;
    groups.iter().position(|g| g.name.value == name)
}

/// A file without subject rules has one value per parameter: plain values become overrides
/// (before the rules), and a factor, with nothing to act on, is `not-applicable`.
fn rules_as_overrides(placed: Placed, overrides: &mut Vec<Override>) -> Result<(), StudyError> {
    let Placed {
        before,
        age_end,
        after,
    } = placed;
    for r in before.into_iter().chain(age_end).chain(after) {
        let RuleOp::Set(v) = r.op else {
            return Err(StudyError::Invalid(Diagnostics(vec![not_applicable(
                Some(r.span.clone()),
                "a factor needs subject rules to act on, and the muscle file has none",
            )
            .with_expected("a plain value (no `factor`)")])));
        };
        overrides.push(Override {
            target: OverrideTarget::Param {
                muscle: r.muscle.map(|m| m.value),
                param: r.param.value,
            },
            value: format!("{v}"),
            span: Some(r.span),
            origin: "study parameter".into(),
            stage: OverrideStage::BeforeRules,
        });
    }
    Ok(())
}
