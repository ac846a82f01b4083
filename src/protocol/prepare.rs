//! A protocol file checked against a model: every joint and muscle it names resolved, test
//! angles and ranges outside the URDF limits warned about.

use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, Span};
use crate::model::Model;
use crate::spec::protocols::{DirectionSpec, IntegratorSpec, ProtocolFile};
use crate::spec::reader::{one_of, Spanned};

/// A tested direction, resolved against a model.
#[derive(Clone, Debug, PartialEq)]
pub struct Direction {
    pub name: String,
    pub label: String,
    pub coordinate: usize,
    pub sign: f64,
    /// Explicit agonists (muscle indices, groups expanded), when the file names them.
    pub agonists: Option<Vec<usize>>,
    /// Explicit antagonists (muscle indices), when the file names them (only with
    /// `agonists`): then muscles in neither list are not excited.
    pub antagonists: Option<Vec<usize>>,
}

/// A protocol file checked against a model.
#[derive(Clone, Debug)]
pub struct Study {
    pub file: ProtocolFile,
    pub holds: Vec<(usize, f64)>,
    pub directions: Vec<Direction>,
    pub integrator: IntegratorSpec,
}

impl Study {
    /// The coordinates no hold and no direction names: they sit at their default value
    /// ([`Model::default_q`]) in every run of the file.
    pub fn at_default(&self, model: &Model) -> Vec<usize> {
        (0..model.nq())
            .filter(|c| {
                !self.holds.iter().any(|(h, _)| h == c)
                    && !self.directions.iter().any(|d| d.coordinate == *c)
            })
            .collect()
    }
}

/// Check that every joint and muscle a protocol file names exists in the model.
pub fn prepare(model: &Model, file: &ProtocolFile) -> Result<(Study, Diagnostics), Diagnostics> {
    let mut d = Diagnostics::new();
    let joints = model.coordinate_names();
    let find_joint = |name: &crate::spec::reader::Spanned<String>, d: &mut Diagnostics| {
        let r = model.coordinate(&name.value).map(|c| c.0);
        if r.is_none() {
            let mut diag = Diagnostic::error(
                "unknown-joint",
                Some(name.span.clone()),
                format!("the model has no moving joint `{}`", name.value),
            )
            .with_expected(one_of(&joints));
            if let Some(h) = did_you_mean(&name.value, joints.iter().copied()) {
                diag = diag.with_hint(h);
            }
            d.push(diag);
        }
        r
    };
    let mut holds = Vec::new();
    for h in &file.holds {
        if let Some(c) = find_joint(&h.joint, &mut d) {
            if let Some(w) = outside_limits(model, c, h.value, &h.value_span, "hold") {
                d.push(w);
            }
            holds.push((c, h.value));
        }
    }
    let mut directions = Vec::new();
    for dir in &file.directions {
        let Some(c) = find_joint(&dir.joint, &mut d) else {
            continue;
        };
        let (agonists, antagonists) = lists(model, dir, &mut d);
        directions.push((
            dir,
            Direction {
                name: dir.name.value.clone(),
                label: dir.label.clone(),
                coordinate: c,
                sign: dir.sign,
                agonists,
                antagonists,
            },
        ));
    }
    if !d.has_errors() {
        let mut q = model.default_q();
        for (c, v) in &holds {
            q[*c] = *v;
        }
        super::signs::warnings(model, file, &directions, &q, &mut d);
    }
    let directions = directions.into_iter().map(|(_, x)| x).collect();
    limit_warnings(model, file, &mut d);
    if d.has_errors() {
        return Err(d);
    }
    Ok((
        Study {
            integrator: file.integrator.clone(),
            file: file.clone(),
            holds,
            directions,
        },
        d,
    ))
}

/// A direction's `agonists` and `antagonists` as muscle indices (groups expanded, each muscle
/// once): an unknown name is `unknown-muscle` (with a did-you-mean over muscles and groups), a
/// muscle in both lists `agonist-and-antagonist` at its antagonist entry.
fn lists(
    model: &Model,
    dir: &DirectionSpec,
    d: &mut Diagnostics,
) -> (Option<Vec<usize>>, Option<Vec<usize>>) {
    let ag = dir
        .agonists
        .as_ref()
        .map(|a| resolve(model, &dir.name.value, "agonist", a, d));
    let an = dir
        .antagonists
        .as_ref()
        .map(|a| resolve(model, &dir.name.value, "antagonist", a, d));
    if let (Some(ag), Some(an)) = (&ag, &an) {
        for (m, span) in an {
            if ag.iter().any(|(x, _)| x == m) {
                d.push(
                    Diagnostic::error(
                        "agonist-and-antagonist",
                        Some(span.clone()),
                        format!(
                            "direction `{}` lists muscle `{}` as an agonist and as an antagonist",
                            dir.name.value, model.muscles[*m].muscle.name
                        ),
                    )
                    .with_hint("a muscle takes one role: remove it from one list (or its group)"),
                );
            }
        }
    }
    let ids = |v: Option<Vec<(usize, Span)>>| v.map(|v| v.into_iter().map(|(m, _)| m).collect());
    (ids(ag), ids(an))
}

/// The muscles one list names, each once, with the span of the name that brought it in (a
/// muscle, or a group of the muscle file).
fn resolve(
    model: &Model,
    dir: &str,
    role: &str,
    list: &[Spanned<String>],
    d: &mut Diagnostics,
) -> Vec<(usize, Span)> {
    let mut out: Vec<(usize, Span)> = Vec::new();
    for n in list {
        let found: Vec<usize> = match (model.muscle(&n.value), model.muscle_group(&n.value)) {
            (Some(m), _) => vec![m.0],
            (None, Some(g)) => g.muscles.clone(),
            (None, None) => {
                d.push(unknown_name(model, dir, role, n));
                continue;
            }
        };
        for m in found {
            if !out.iter().any(|(x, _)| *x == m) {
                out.push((m, n.span.clone()));
            }
        }
    }
    out
}

/// `unknown-muscle`: a list entry that is neither a muscle nor a group of the model.
fn unknown_name(model: &Model, dir: &str, role: &str, n: &Spanned<String>) -> Diagnostic {
    let mut names = model.muscle_names();
    names.extend(model.muscle_groups.iter().map(|g| g.name.as_str()));
    let mut diag = Diagnostic::error(
        "unknown-muscle",
        Some(n.span.clone()),
        format!("direction `{dir}` names unknown {role} `{}`", n.value),
    )
    .with_expected(one_of(&names));
    if let Some(h) = did_you_mean(&n.value, names.iter().copied()) {
        diag = diag.with_hint(h);
    }
    diag
}

/// Test angles and ranges outside the URDF limits: warnings, not errors (OpenSim models
/// exceed limits by design where a coordinate is not clamped; musclesim uses the angle as
/// given).
fn limit_warnings(model: &Model, file: &ProtocolFile, d: &mut Diagnostics) {
    for p in &file.protocols {
        for t in p.tests() {
            let Some(dir) = file
                .directions
                .iter()
                .find(|x| x.name.value == t.direction.value)
            else {
                continue;
            };
            let Some(c) = model.coordinate(&dir.joint.value).map(|c| c.0) else {
                continue;
            };
            let what = format!("protocol `{}` test angle", p.name().value);
            if let Some(a) = &t.angle {
                if let Some(w) = outside_limits(model, c, a.value, &a.span, &what) {
                    d.push(w);
                }
            }
            let what = format!("protocol `{}` range", p.name().value);
            // Once per protocol and joint, not once per test of it.
            let w = p
                .range()
                .into_iter()
                .flat_map(|r| [r.from, r.to])
                .find_map(|v| outside_limits(model, c, v, &p.common().span, &what));
            if let Some(w) = w.filter(|w| !d.iter().any(|x| x == w)) {
                d.push(w);
            }
        }
    }
}

/// An `outside-limits` warning when `value` (rad or m) of coordinate `c` lies outside its
/// URDF limits.
fn outside_limits(
    model: &Model,
    c: usize,
    value: f64,
    span: &crate::diagnostics::Span,
    what: &str,
) -> Option<Diagnostic> {
    let coord = &model.coordinates[c];
    let (lo, hi) = coord.limits?;
    if (lo..=hi).contains(&value) {
        return None;
    }
    let (v, lo, hi, unit) = if coord.revolute {
        (value.to_degrees(), lo.to_degrees(), hi.to_degrees(), "deg")
    } else {
        (value, lo, hi, "m")
    };
    let fmt = |x: f64| format!("{}", (x * 1e6).round() / 1e6);
    Some(
        Diagnostic::warning(
            "outside-limits",
            Some(span.clone()),
            format!(
                "{what} {} {unit} of joint `{}` is outside its URDF limits [{}, {}] {unit}",
                fmt(v),
                coord.name,
                fmt(lo),
                fmt(hi)
            ),
        )
        .with_hint("musclesim does not clamp coordinates: the value is used as given"),
    )
}
