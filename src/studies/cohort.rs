//! `musclesim cohort`: a virtual cohort drawn from the study's distributions, every subject run
//! through the outcomes of interest.
//!
//! Subject `i` is drawn from its own ChaCha8 stream `(seed, i)` ([`crate::study::sampling`]),
//! so it is the same whatever N's split into shards or the number of threads. A draw outside
//! its parameter's valid range is redrawn from the same stream up to 100 times, then refused
//! with the `<parameter>`'s line and column.
//!
//! Outputs (a function of the study and the subject rows only, so a merge of shards gives the
//! same bytes as one run): `subjects.csv` (one row per subject: its groups, sampled values and
//! every outcome, each column named `key [unit]`), `summary.csv` (per group and overall:
//! n, mean, SD, percentiles 5/25/50/75/95 of every sampled value and outcome), `report.md`
//! and `fig_outcomes.svg/png` (the empirical distribution function of each outcome by group).

use std::ops::Range;

use rayon::prelude::*;

use super::model::{Edit, Point, StudyError, StudyModel};
use super::shards::{Column, Meta};
use crate::diagnostics::{Diagnostic, Diagnostics};
use crate::limits;
use crate::spec::params::Param;
use crate::spec::study::{CohortSpec, GroupKind, Target};
use crate::study::sampling::{Cohort, ContinuousVariable, GroupVariable, SamplingError, Subject};

/// The cohort part of the study, or an error at the study's root.
pub fn spec(m: &StudyModel) -> Result<&CohortSpec, StudyError> {
    m.study.cohort.as_ref().ok_or_else(|| {
        StudyError::Invalid(Diagnostics(vec![Diagnostic::error(
            "no-analysis",
            None,
            format!("{} has no `<cohort>`", m.study.index.file()),
        )
        .with_expected("`<cohort subjects=\"...\" seed=\"...\">`")]))
    })
}

/// The valid range of a drawn value (inclusive), as [`Param::check`] accepts it: a draw
/// outside is redrawn. Settings are checked when the model is built.
pub fn valid_range(target: &Target) -> Option<(f64, f64)> {
    match target {
        Target::Height => Some(limits::SUBJECT_HEIGHT_M),
        Target::Mass => Some(limits::SUBJECT_MASS_KG),
        Target::Setting(_) => None,
        Target::Param { factor: true, .. } => Some((f64::MIN_POSITIVE, f64::MAX)),
        Target::Param { param, .. } => Some(match param {
            Param::PennationDeg => (0.0, 90.0 * (1.0 - f64::EPSILON)),
            Param::FToe => (f64::MIN_POSITIVE, 1.0 - f64::EPSILON),
            _ => (f64::MIN_POSITIVE, f64::MAX),
        }),
    }
}

/// The unit of a drawn value.
pub fn unit_of(target: &Target) -> &'static str {
    match target {
        Target::Height => "m",
        Target::Mass => "kg",
        Target::Setting(_) | Target::Param { factor: true, .. } => "1",
        Target::Param { param, .. } => param.unit(),
    }
}

/// The unit of an outcome key as `run` reports it (SI: s, N m, W, rad; `_deg` keys degrees).
pub fn outcome_unit(key: &str) -> &'static str {
    let last = key.rsplit('.').next().unwrap_or(key);
    if last.ends_with("_deg") {
        "deg"
    } else if last == "angle" {
        "rad"
    } else if last.contains("torque") {
        "N m"
    } else if last.contains("power") {
        "W"
    } else if last.contains("time") || last == "t50" {
        "s"
    } else {
        "1"
    }
}

/// The study numerics' cohort for the spec.
pub fn sampler(c: &CohortSpec) -> Result<Cohort, SamplingError> {
    let groups = c
        .groups
        .iter()
        .map(|g| GroupVariable {
            name: kind_name(g.kind).into(),
            distribution: g.proportions.clone(),
        })
        .collect();
    let vars = c
        .parameters
        .iter()
        .filter_map(|p| {
            Some(ContinuousVariable {
                name: p.name.value.clone(),
                distribution: p.distribution?,
                valid: valid_range(&p.target),
            })
        })
        .collect();
    Cohort::new(c.seed, groups, vars, c.correlation.as_deref())
}

fn kind_name(k: GroupKind) -> &'static str {
    match k {
        GroupKind::Age => "age",
        GroupKind::Sex => "sex",
    }
}

/// What the shard and merged outputs of this cohort say about the study.
pub fn meta(m: &StudyModel, c: &CohortSpec) -> Meta {
    Meta {
        kind: "cohort".into(),
        musclesim: crate::report::tables::VERSION.into(),
        study_sha256: m.study_sha256(),
        generator: crate::study::sampling::GENERATOR.into(),
        seed: c.seed,
        tasks: c.subjects,
        groups: c
            .groups
            .iter()
            .map(|g| kind_name(g.kind).to_string())
            .collect(),
        parameters: c
            .parameters
            .iter()
            .map(|p| Column {
                key: p.name.value.clone(),
                unit: unit_of(&p.target).into(),
            })
            .collect(),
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
        sobol: None,
        claim: None,
        attribution: None,
    }
}

/// Draw every subject of `range` (cheap: no simulation), so that a subject refused on every
/// redraw stops the run before any simulation.
pub fn check_draws(c: &CohortSpec, range: Range<u64>) -> Result<(), StudyError> {
    let cohort = sampler(c).map_err(|e| StudyError::Failed(e.to_string()))?;
    for i in range {
        cohort.subject(i).map_err(|e| refusal(c, e))?;
    }
    Ok(())
}

/// The subjects `range` drawn and evaluated (in parallel), as table rows in index order;
/// `done` is called after each subject.
pub fn run_range(
    m: &StudyModel,
    c: &CohortSpec,
    range: Range<u64>,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<String>, StudyError> {
    let cohort = sampler(c).map_err(|e| StudyError::Failed(e.to_string()))?;
    let indices: Vec<u64> = range.collect();
    indices
        .par_iter()
        .map(|&i| {
            let s = cohort.subject(i).map_err(|e| refusal(c, e))?;
            let line = evaluate(m, c, &s)?;
            done();
            Ok(line)
        })
        .collect()
}

/// A subject refused on every redraw, at its `<parameter>`'s line and column.
fn refusal(c: &CohortSpec, e: SamplingError) -> StudyError {
    let span = match &e {
        SamplingError::OutOfRange { variable, .. } => c
            .parameters
            .iter()
            .find(|p| &p.name.value == variable)
            .map(|p| p.span.clone()),
        _ => None,
    };
    StudyError::Invalid(Diagnostics(vec![Diagnostic::error("redraws-exhausted", span, e.to_string())
        .with_hint("the distribution puts almost no probability inside the parameter's valid range: truncate it (`min`, `max`) or move it")]))
}

/// One subject's table row: index, groups, sampled values, outcomes.
fn evaluate(m: &StudyModel, c: &CohortSpec, s: &Subject) -> Result<String, StudyError> {
    let mut point = Point {
        subject: m.base.clone(),
        ..Point::default()
    };
    let mut cells = vec![s.index.to_string()];
    for (g, &k) in c.groups.iter().zip(&s.groups) {
        let name = g
            .categories
            .get(k)
            .map(|x| x.value.clone())
            .unwrap_or_default();
        match g.kind {
            GroupKind::Age => point.subject.age = Some(name.clone()),
            GroupKind::Sex => point.subject.sex = Some(name.clone()),
        }
        cells.push(crate::report::csv::field(&name).into_owned());
    }
    for (p, &v) in c.parameters.iter().zip(&s.values) {
        point.edits.push(Edit {
            target: p.target.clone(),
            value: v,
            span: p.span.clone(),
        });
        cells.push(format!("{v:?}"));
    }
    let outcomes = m
        .evaluate(&point)
        .map_err(|e| StudyError::Failed(format!("subject {}: {e}", s.index)))?;
    cells.extend(outcomes.iter().map(|v| format!("{v:?}")));
    Ok(cells.join(","))
}
