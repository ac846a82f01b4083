//! The coupling bits of `compile` (issue 13 §3): which joints are dependent (URDF `<mimic>`
//! unless `--mimic independent`, and later the muscle file's `<coupling>` elements), and their
//! names resolved against the tree into [`Coupling`]s, each problem a positioned diagnostic.

use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, Span};
use crate::dynamics::{JointKind, Tree};
use crate::geometry::function::Function;
use crate::model::{Coordinate, Coupling};
use crate::spec::coupling::CouplingSpec;
use crate::spec::urdf::UrdfIndex;

/// Whether URDF `<mimic>` joints are couplings (the default) or independent coordinates
/// (`--mimic independent`: the behaviour before couplings existed, with a `mimic-joint`
/// warning).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MimicPolicy {
    /// A mimic joint follows its leader: q = multiplier q_leader + offset.
    #[default]
    Coupled,
    /// A mimic joint is a coordinate of its own.
    Independent,
}

/// A coupling as a file gives it, names not yet resolved.
#[derive(Clone, Debug)]
pub(crate) struct CouplingSource {
    /// The dependent joint.
    pub(crate) joint: String,
    /// The independent joint it follows.
    pub(crate) coordinate: String,
    pub(crate) function: Function,
    /// Where a diagnostic about it as a whole points (`<coupling>` or `<mimic>`).
    pub(crate) span: Option<Span>,
    /// Where a diagnostic about the joint, and about the coordinate, points.
    pub(crate) joint_span: Option<Span>,
    pub(crate) coordinate_span: Option<Span>,
    /// Where it came from, for messages ("URDF `<mimic>`", "muscle file `<coupling>`").
    pub(crate) origin: &'static str,
}

/// The couplings the URDF's `<mimic>` elements give under `policy`: one per moving joint whose
/// mimic names an existing joint (a mimic naming a missing joint stays independent; the text
/// pass warns `unknown-joint`), q = multiplier q_leader + offset (defaults 1 and 0, as URDF).
pub(crate) fn mimic_sources(
    robot: &urdf_rs::Robot,
    idx: &UrdfIndex,
    policy: MimicPolicy,
) -> Vec<CouplingSource> {
    if policy == MimicPolicy::Independent {
        return Vec::new();
    }
    let moving = |t: &urdf_rs::JointType| {
        matches!(
            t,
            urdf_rs::JointType::Revolute
                | urdf_rs::JointType::Continuous
                | urdf_rs::JointType::Prismatic
        )
    };
    robot
        .joints
        .iter()
        .filter(|j| moving(&j.joint_type))
        .filter_map(|j| {
            let m = j.mimic.as_ref()?;
            let leader = m.joint.trim();
            robot.joints.iter().find(|k| k.name == leader)?;
            let function = Function::Linear {
                slope: m.multiplier.unwrap_or(1.0),
                intercept: m.offset.unwrap_or(0.0),
            };
            let span = idx.joint(&j.name).and_then(|s| s.mimic.clone());
            Some(CouplingSource {
                joint: j.name.clone(),
                coordinate: leader.to_string(),
                function,
                joint_span: span.clone(),
                coordinate_span: span.clone(),
                span,
                origin: "URDF `<mimic>`",
            })
        })
        .collect()
}

/// The muscle file's `<coupling>` elements as sources.
pub(crate) fn file_sources(couplings: &[CouplingSpec]) -> Vec<CouplingSource> {
    couplings
        .iter()
        .map(|c| CouplingSource {
            joint: c.joint.value.clone(),
            coordinate: c.coordinate.value.clone(),
            function: c.function.value.clone(),
            span: Some(c.span.clone()),
            joint_span: Some(c.joint.span.clone()),
            coordinate_span: Some(c.coordinate.span.clone()),
            origin: "`<coupling>`",
        })
        .collect()
}

/// The dependent joints' names, to number them last in the tree.
pub(crate) fn dependent_names(sources: &[CouplingSource]) -> Vec<String> {
    sources.iter().map(|s| s.joint.clone()).collect()
}

/// The sources resolved against `tree` (built with their joints dependent), in joint order;
/// `nc` is the number of independent coordinates. Errors: a joint that is not a moving joint of
/// the tree, a coordinate that is unknown or itself dependent (chains), a joint coupled twice
/// (`unknown-joint`, `coupling-chain`, `duplicate-coupling`, `fixed-joint-coupling`).
pub(crate) fn resolve(
    tree: &Tree,
    nc: usize,
    sources: &[CouplingSource],
    d: &mut Diagnostics,
) -> Vec<Coupling> {
    let mut out: Vec<Coupling> = Vec::new();
    for (i, s) in sources.iter().enumerate() {
        if sources[..i].iter().any(|p| p.joint == s.joint) {
            d.push(
                Diagnostic::error(
                    "duplicate-coupling",
                    s.span.clone(),
                    format!("joint `{}` is coupled twice ({})", s.joint, s.origin),
                )
                .with_hint("a joint follows one coordinate: remove one of the couplings"),
            );
            continue;
        }
        if let Some(c) = resolve_one(tree, nc, s, d) {
            out.push(c);
        }
    }
    out.sort_by_key(|c| c.joint);
    out
}

/// One source resolved, or `None` with its diagnostic.
fn resolve_one(
    tree: &Tree,
    nc: usize,
    s: &CouplingSource,
    d: &mut Diagnostics,
) -> Option<Coupling> {
    let body = tree.bodies().iter().find(|b| b.joint_name == s.joint);
    let Some(body) = body else {
        d.push(
            Diagnostic::error(
                "unknown-joint",
                s.joint_span.clone(),
                format!(
                    "{} couples joint `{}`, which the URDF does not have",
                    s.origin, s.joint
                ),
            )
            .with_expected("a revolute, continuous or prismatic joint of the URDF")
            .with_hint(hint(tree, &s.joint)),
        );
        return None;
    };
    if matches!(body.joint, JointKind::Fixed) {
        d.push(
            Diagnostic::error(
                "fixed-joint-coupling",
                s.joint_span.clone(),
                format!("{} couples joint `{}`, which is fixed", s.origin, s.joint),
            )
            .with_expected("a revolute, continuous or prismatic dependent joint"),
        );
        return None;
    }
    let joint = body.coordinate?;
    let coordinate = match tree.coordinate_index(&s.coordinate) {
        Some(k) if k < nc => k,
        Some(_) => {
            d.push(
                Diagnostic::error(
                    "coupling-chain",
                    s.coordinate_span.clone(),
                    format!(
                        "{} makes joint `{}` follow `{}`, which itself follows another joint",
                        s.origin, s.joint, s.coordinate
                    ),
                )
                .with_expected("an independent coordinate (chains of couplings are not supported)")
                .with_hint("couple both joints to the first joint's coordinate directly"),
            );
            return None;
        }
        None => {
            d.push(
                Diagnostic::error(
                    "unknown-joint",
                    s.coordinate_span.clone(),
                    format!(
                        "{} makes joint `{}` follow `{}`, which is not a moving joint of the URDF",
                        s.origin, s.joint, s.coordinate
                    ),
                )
                .with_expected("a revolute, continuous or prismatic joint of the URDF")
                .with_hint(hint(tree, &s.coordinate)),
            );
            return None;
        }
    };
    Some(Coupling {
        name: s.joint.clone(),
        joint,
        coordinate,
        function: s.function.clone(),
        revolute: matches!(body.joint, JointKind::Revolute { .. }),
    })
}

/// The couplings under the subject's length scale `k` (every length was multiplied by it): a
/// prismatic dependent joint's function is multiplied by k (`Multiplier`). A coupling driven by
/// a prismatic coordinate would need its argument divided by k, which no function kind does:
/// with k != 1 it is an error (`scaled-coupling`) rather than a silent unscaled input.
pub(crate) fn scaled(
    couplings: Vec<Coupling>,
    coordinates: &[Coordinate],
    k: f64,
    d: &mut Diagnostics,
) -> Vec<Coupling> {
    if k == 1.0 {
        return couplings;
    }
    let mut out = Vec::with_capacity(couplings.len());
    for mut c in couplings {
        if !coordinates[c.coordinate].revolute {
            d.push(Diagnostic::error(
                "scaled-coupling",
                None,
                format!(
                    "joint `{}` follows the prismatic coordinate `{}`: a length scale k = {k} \
                     (subject height) cannot be applied to such a coupling",
                    c.name, coordinates[c.coordinate].name
                ),
            ));
            continue;
        }
        if !c.revolute {
            match Function::multiplier(k, c.function.clone()) {
                Ok(f) => c.function = f,
                Err(e) => {
                    d.push(Diagnostic::error("scaled-coupling", None, e.to_string()));
                    continue;
                }
            }
        }
        out.push(c);
    }
    out
}

/// "did you mean" among the tree's moving joints, else the list of them.
fn hint(tree: &Tree, name: &str) -> String {
    let names = tree.coordinate_names().iter().map(|n| n.as_str());
    did_you_mean(name, names.clone()).unwrap_or_else(|| {
        format!(
            "the moving joints are {}",
            names.collect::<Vec<_>>().join(", ")
        )
    })
}

/// The note reports print about the couplings: "no couplings: URDF only" for a URDF alone
/// without mimic couplings.
pub(crate) fn note(couplings: &[Coupling], urdf_only: bool) -> String {
    match (couplings.len(), urdf_only) {
        (0, true) => "no couplings: URDF only".into(),
        (0, false) => "no couplings".into(),
        (n, _) => format!(
            "{n} coupled joint{}: {}",
            if n == 1 { "" } else { "s" },
            couplings
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}
