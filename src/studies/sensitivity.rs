//! `musclesim sensitivity`: attribution of a group difference to the other group's subject
//! rules, local elasticities, and Sobol indices, on the study's model.
//!
//! **Attribution** ([`crate::study::attribution`]): the changes are the rules of the `other`
//! age group of the muscle file (Table 1 for the shipped model), in file order, each named by
//! what it does (`vmax = 8`, `f0 x 0.7`). A cell applies a set of them after the `baseline`
//! group's rules (the subject's sex as the study says): none is the baseline group, all of them
//! must rebuild the other group, which is checked on every outcome (else the rules do not
//! override each other and the attribution is refused).
//!
//! **Elasticities** ([`crate::study::elasticity`]): each parameter is multiplied by a factor
//! `e^{±h}` at its stage (height and mass too), so `d ln y / d ln factor = d ln y / d ln p`.
//! Model runs are cached per parameter, so the outcomes share them. An outcome that is not
//! positive (a signed angle, a resting torque) has no elasticity: its row says why.
//!
//! **Sobol** ([`crate::study::sobol_indices`]): the Saltelli design's unit-cube coordinates are
//! mapped through each parameter's distribution (`u -> F^-1(u)` by the standard normal
//! quantile and the distribution's normal-scale inverse); its rows are the tasks that
//! `--shard` splits.

use std::collections::HashMap;
use std::sync::Mutex;

use rayon::prelude::*;

use super::cohort::{outcome_unit, unit_of};
use super::model::{Edit, Point, StudyError, StudyModel};
use super::shards::{Column, Meta};
use crate::report::csv as rcsv;
use crate::spec::muscles::{Rule, RuleOp};
use crate::spec::study::{ParameterSpec, SobolSpec, Target};
use crate::study::attribution::{self, Attribution};
use crate::study::distribution::normal_quantile;
use crate::study::elasticity::{elasticities, ElasticityError};
use crate::study::sobol_indices::SaltelliDesign;

/// The settings of a Sobol analysis that its merge needs.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SobolSettings {
    pub base: u64,
    pub seed: u64,
    pub resamples: u32,
    pub confidence: f64,
}

/// A change's name: what the rule does.
pub fn change_name(r: &Rule) -> String {
    let target = match &r.muscle {
        Some(m) => format!("{}.{}", m.value, r.param.value),
        None => r.param.value.to_string(),
    };
    match r.op {
        RuleOp::Set(v) => format!("{target} = {v}"),
        RuleOp::Scale(f) => format!("{target} x {f}"),
    }
}

/// The attribution of every outcome, as `attribution.csv` text; `None` without `<attribution>`.
pub fn attribution_csv(m: &StudyModel) -> Result<Option<String>, StudyError> {
    let Some(a) = &m.study.attribution else {
        return Ok(None);
    };
    let rules = m
        .spec
        .muscles
        .file
        .subjects
        .as_ref()
        .and_then(|s| s.ages.iter().find(|g| g.name.value == a.other.value))
        .map(|g| g.rules.clone())
        .unwrap_or_default();
    let names: Vec<String> = rules.iter().map(change_name).collect();
    let at = |age: &str, extra: Vec<Rule>| Point {
        subject: crate::subject::SubjectRequest {
            age: Some(age.to_string()),
            ..m.base.clone()
        },
        edits: Vec::new(),
        extra_rules: extra,
    };
    let mut points: Vec<Point> = attribution::cells(rules.len())
        .iter()
        .map(|applied| {
            let extra = rules
                .iter()
                .zip(applied)
                .filter(|(_, on)| **on)
                .map(|(r, _)| r.clone());
            at(&a.baseline.value, extra.collect())
        })
        .collect();
    points.push(at(&a.other.value, Vec::new()));
    let outputs: Vec<Vec<f64>> = points
        .par_iter()
        .map(|p| m.evaluate(p))
        .collect::<Result<_, _>>()?;
    let other = outputs.last().cloned().unwrap_or_default();
    let mut csv = String::from(
        "outcome,unit,change,baseline,other,total,apply_alone,remove_alone,share_apply,share_remove\n",
    );
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    for (k, key) in m.outcomes.iter().enumerate() {
        let y: Vec<f64> = outputs[..outputs.len() - 1].iter().map(|o| o[k]).collect();
        check_rebuilt(key, y[1], other[k], &a.other.value)?;
        let at = attribution::from_outputs::<String>(&refs, &y)
            .map_err(|e| StudyError::Failed(format!("attribution of {key}: {e}")))?;
        push_attribution(&mut csv, key, &at);
    }
    Ok(Some(csv))
}

/// Every change applied to the baseline must give the other group (else the rules do not
/// replace each other and the shares mean nothing).
fn check_rebuilt(key: &str, rebuilt: f64, other: f64, group: &str) -> Result<(), StudyError> {
    if (rebuilt - other).abs() <= 1e-9 * other.abs().max(1e-300) {
        return Ok(());
    }
    Err(StudyError::Failed(format!(
        "attribution: {key} is {rebuilt:?} with every rule of `{group}` applied to the baseline \
         but {other:?} for `{group}` itself: the two groups' rules do not replace each other \
         (a baseline rule the other group does not set again?)"
    )))
}

fn push_attribution(csv: &mut String, key: &str, a: &Attribution) {
    let unit = outcome_unit(key);
    let f = |x: Option<f64>| x.map(|v| format!("{v:?}")).unwrap_or_default();
    let share = |x: f64| (a.total != 0.0).then(|| x / a.total);
    let mut row = |name: &str, apply: f64, remove: f64, sa: Option<f64>, sr: Option<f64>| {
        csv.push_str(&format!(
            "{},{},{},{:?},{:?},{:?},{apply:?},{remove:?},{},{}\n",
            rcsv::field(key),
            unit,
            rcsv::field(name),
            a.baseline,
            a.other,
            a.total,
            f(sa),
            f(sr)
        ));
    };
    for c in &a.changes {
        row(
            &c.name,
            c.apply_alone,
            c.remove_alone,
            c.share_apply,
            c.share_remove,
        );
    }
    let (ia, ir) = (a.interaction_apply, a.interaction_remove);
    row("interaction", ia, ir, share(ia), share(ir));
}

/// The edit of parameter `p` by `factor` at the base subject.
fn factor_edit(p: &ParameterSpec, factor: f64, base: (f64, f64)) -> Edit {
    let (target, value) = match &p.target {
        Target::Height => (Target::Height, base.0 * factor),
        Target::Mass => (Target::Mass, base.1 * factor),
        Target::Param {
            muscle,
            param,
            stage,
            ..
        } => (
            Target::Param {
                muscle: muscle.clone(),
                param: *param,
                stage: *stage,
                factor: true,
            },
            factor,
        ),
        Target::Setting(s) => (Target::Setting(*s), factor),
    };
    Edit {
        target,
        value,
        span: p.span.clone(),
    }
}

/// The elasticities of every outcome to every parameter, as `elasticity.csv` text.
pub fn elasticity_csv(m: &StudyModel) -> Result<Option<String>, StudyError> {
    let Some(e) = &m.study.elasticity else {
        return Ok(None);
    };
    let (model, _) = {
        let (spec, opts) = m.edited(&Point {
            subject: m.base.clone(),
            ..Point::default()
        })?;
        crate::compile::compile_spec(&spec, &opts)?
    };
    let base = (
        model.subject.height.unwrap_or(f64::NAN),
        model.subject.mass.unwrap_or(f64::NAN),
    );
    let rows: Vec<Vec<String>> = e
        .parameters
        .par_iter()
        .map(|p| elasticity_rows(m, p, &e.steps, base))
        .collect::<Result<_, _>>()?;
    let mut csv =
        String::from("outcome,unit,parameter,elasticity,step,difference,evaluations,note\n");
    for k in 0..m.outcomes.len() {
        for r in &rows {
            csv.push_str(&r[k]);
        }
    }
    Ok(Some(csv))
}

/// One parameter's row for every outcome (model runs cached across the outcomes).
fn elasticity_rows(
    m: &StudyModel,
    p: &ParameterSpec,
    steps: &crate::study::elasticity::Steps,
    base: (f64, f64),
) -> Result<Vec<String>, StudyError> {
    let cache: Mutex<HashMap<u64, Vec<f64>>> = Mutex::new(HashMap::new());
    let run = |factor: f64| -> Result<Vec<f64>, StudyError> {
        if let Some(v) = cache
            .lock()
            .ok()
            .and_then(|c| c.get(&factor.to_bits()).cloned())
        {
            return Ok(v);
        }
        let point = Point {
            subject: m.base.clone(),
            edits: vec![factor_edit(p, factor, base)],
            extra_rules: Vec::new(),
        };
        let v = m.evaluate(&point)?;
        if let Ok(mut c) = cache.lock() {
            c.insert(factor.to_bits(), v.clone());
        }
        Ok(v)
    };
    let name = p.name.value.as_str();
    let mut out = Vec::new();
    for (k, key) in m.outcomes.iter().enumerate() {
        let r = elasticities(&[name], &[1.0], steps, |x| run(x[0]).map(|v| v[k]));
        let unit = outcome_unit(key);
        let head = format!("{},{unit},{}", rcsv::field(key), rcsv::field(name));
        out.push(match r {
            Ok(e) => format!(
                "{head},{:?},{:?},{:?},{},\n",
                e[0].value, e[0].step, e[0].difference, e[0].evaluations
            ),
            Err(ElasticityError::Model { source, .. }) => return Err(source),
            Err(e) => format!("{head},,,,,{}\n", rcsv::field(&e.to_string())),
        });
    }
    Ok(out)
}

/// The Saltelli design of the study's Sobol analysis.
pub fn design(s: &SobolSpec) -> Result<SaltelliDesign, StudyError> {
    SaltelliDesign::new(s.base, s.parameters.len(), s.seed)
        .map_err(|e| StudyError::Failed(e.to_string()))
}

/// Rows `range` of the Sobol design evaluated (in parallel): `row,outcome...` lines.
pub fn sobol_rows(
    m: &StudyModel,
    s: &SobolSpec,
    range: std::ops::Range<u64>,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<String>, StudyError> {
    let d = design(s)?;
    let rows: Vec<u64> = range.collect();
    rows.par_iter()
        .map(|&r| {
            let mut u = vec![0.0; s.parameters.len()];
            d.row(r, &mut u)
                .map_err(|e| StudyError::Failed(e.to_string()))?;
            let edits = s
                .parameters
                .iter()
                .zip(&u)
                .map(|(p, &u)| Edit {
                    target: p.target.clone(),
                    value: p
                        .distribution
                        .map(|dist| dist.from_normal(normal_quantile(u)))
                        .unwrap_or(f64::NAN),
                    span: p.span.clone(),
                })
                .collect();
            let point = Point {
                subject: m.base.clone(),
                edits,
                extra_rules: Vec::new(),
            };
            let v = m
                .evaluate(&point)
                .map_err(|e| StudyError::Failed(format!("Sobol row {r}: {e}")))?;
            done();
            let mut line = r.to_string();
            for x in v {
                line.push_str(&format!(",{x:?}"));
            }
            Ok(line)
        })
        .collect()
}

/// What the outputs of this sensitivity study say about it.
pub fn meta(m: &StudyModel) -> Meta {
    let s = m.study.sobol.as_ref();
    Meta {
        kind: "sensitivity".into(),
        musclesim: crate::report::tables::VERSION.into(),
        study_sha256: m.study_sha256(),
        generator: "sobol-joe-kuo-6.21201-lms-shift".into(),
        seed: s.map(|s| s.seed).unwrap_or(0),
        tasks: s
            .map(|s| s.base * (s.parameters.len() as u64 + 2))
            .unwrap_or(0),
        groups: Vec::new(),
        parameters: s
            .map(|s| {
                s.parameters
                    .iter()
                    .map(|p| Column {
                        key: p.name.value.clone(),
                        unit: unit_of(&p.target).into(),
                    })
                    .collect()
            })
            .unwrap_or_default(),
        outcomes: m
            .outcomes
            .iter()
            .map(|k| Column {
                key: k.clone(),
                unit: outcome_unit(k).into(),
            })
            .collect(),
        model: m.study.model.muscles.value.clone(),
        protocols: m.study.model.protocols.value.clone(),
        sobol: s.map(|s| SobolSettings {
            base: s.base,
            seed: s.seed,
            resamples: s.bootstrap.resamples,
            confidence: s.bootstrap.confidence,
        }),
        claim: m.study.attribution.as_ref().and_then(|a| a.claim.clone()),
        attribution: m
            .study
            .attribution
            .as_ref()
            .map(|a| (a.baseline.value.clone(), a.other.value.clone())),
    }
}
