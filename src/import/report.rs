//! The import report (IMPORT.md, `--json`, `--check`): one row per source element, with what
//! became of it.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

use super::chain::{CoordinateFate, Kind, UrdfJoint};
use super::Provenance;
use crate::osim::{JointKind, Muscle, Osim};

/// What became of a source element.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Fate {
    Exact,
    Approximated,
    Dropped,
}

impl Fate {
    fn word(self) -> &'static str {
        match self {
            Fate::Exact => "exact",
            Fate::Approximated => "approximated",
            Fate::Dropped => "dropped",
        }
    }
}

/// One row of the report.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Row {
    /// The source element's class (`CustomJoint`, `Thelen2003Muscle`, `Coordinate`).
    pub element: String,
    pub name: String,
    pub fate: Fate,
    pub detail: String,
}

impl Row {
    pub fn new(element: &str, name: &str, fate: Fate, detail: impl Into<String>) -> Row {
        Row {
            element: element.to_string(),
            name: name.to_string(),
            fate,
            detail: detail.into(),
        }
    }
}

/// A muscle's rows: its mapping, and each OpenSim default it took.
pub fn muscle_rows(m: &Muscle, rows: &mut Vec<Row>) {
    let defaults: Vec<String> = m
        .properties
        .iter()
        .filter(|p| !p.given)
        .map(|p| format!("{} = {}", p.name, super::urdf::num(p.value)))
        .collect();
    let mut detail = match m.class.as_str() {
        "Thelen2003Muscle" => "every property one to one".to_string(),
        other => format!(
            "{other}: architecture (F0, L0, tendon slack, pennation, Vmax) on Thelen 2003 curves; \
             the curves differ (the isometric difference is not measured by this import)"
        ),
    };
    if !defaults.is_empty() {
        let _ = write!(
            detail,
            "; OpenSim 4.6 defaults applied: {}",
            defaults.join(", ")
        );
    }
    if !m.applies_force {
        detail.push_str("; appliesForce=false in the source: imported as an active muscle");
    }
    let fate = if m.class == "Thelen2003Muscle" && m.applies_force {
        Fate::Exact
    } else {
        Fate::Approximated
    };
    rows.push(Row::new(&m.class, &m.name, fate, detail));
}

/// Rows of bodies, joints and coordinates.
pub fn structure_rows(
    o: &Osim,
    bodies: &BTreeSet<&str>,
    joints: &[usize],
    fates: &BTreeMap<String, CoordinateFate>,
    urdf: &[UrdfJoint],
    rows: &mut Vec<Row>,
) {
    for b in o.bodies.iter().filter(|b| bodies.contains(b.name.as_str())) {
        rows.push(Row::new(
            "Body",
            &b.name,
            Fate::Exact,
            "mass, mass centre and inertia (Ixx Iyy Izz Ixy Ixz Iyz about the mass centre) as a URDF link",
        ));
    }
    for &j in joints {
        let joint = &o.joints[j];
        let made: Vec<&str> = urdf
            .iter()
            .filter(|u| u.source == joint.name)
            .map(|u| u.name.as_str())
            .collect();
        let mut detail = format!("URDF joints: {}", made.join(", "));
        if joint.kind == JointKind::Ball {
            detail.push_str("; BallJoint as X-Y-Z body-fixed angles");
        }
        rows.push(Row::new(&joint.class, &joint.name, Fate::Exact, detail));
        for c in &joint.coordinates {
            rows.push(coordinate_row(c, fates.get(&c.name)));
        }
    }
    for u in urdf
        .iter()
        .filter(|u| u.kind != Kind::Fixed && u.coupling.is_some())
    {
        if let Some((c, _)) = &u.coupling {
            rows.push(Row::new(
                "TransformAxis",
                &u.name,
                Fate::Exact,
                format!("coupled joint, a function of `{c}` (a <coupling>)"),
            ));
        }
    }
}

fn coordinate_row(c: &crate::osim::Coordinate, fate: Option<&CoordinateFate>) -> Row {
    let flags = format!(
        "range [{}, {}], default {}{}{}",
        super::urdf::num(c.range[0]),
        super::urdf::num(c.range[1]),
        super::urdf::num(c.default_value),
        if c.clamped { ", clamped" } else { "" },
        if c.locked { ", locked" } else { "" }
    );
    match fate {
        Some(CoordinateFate::Joint) => Row::new(
            "Coordinate",
            &c.name,
            if c.locked {
                Fate::Approximated
            } else {
                Fate::Exact
            },
            format!(
                "URDF joint `{}` with limits = range; {flags}{}",
                c.name,
                if c.locked {
                    "; OpenSim's locked flag is not kept: the joint is free (use --lock)"
                } else {
                    ""
                }
            ),
        ),
        Some(CoordinateFate::Coupled { independent }) => Row::new(
            "Coordinate",
            &c.name,
            Fate::Exact,
            format!("coupled to `{independent}` (CoordinateCouplerConstraint); {flags}"),
        ),
        Some(CoordinateFate::Fixed { value, why }) => Row::new(
            "Coordinate",
            &c.name,
            Fate::Approximated,
            format!(
                "held at {} by {why}: a fixed offset; {flags}",
                super::urdf::num(*value)
            ),
        ),
        None => Row::new(
            "Coordinate",
            &c.name,
            Fate::Dropped,
            "not in the kept chain",
        ),
    }
}

/// Rows of what is not imported.
pub fn dropped_rows(o: &Osim, kept: &[usize], bodies: &BTreeSet<&str>, rows: &mut Vec<Row>) {
    for (i, m) in o.muscles.iter().enumerate() {
        if !kept.contains(&i) {
            rows.push(Row::new(
                &m.class,
                &m.name,
                Fate::Dropped,
                "not selected (--muscles / --side)",
            ));
        }
    }
    for b in o
        .bodies
        .iter()
        .filter(|b| !bodies.contains(b.name.as_str()))
    {
        rows.push(Row::new(
            "Body",
            &b.name,
            Fate::Dropped,
            "not needed by the kept muscles",
        ));
    }
    for f in &o.dropped_forces {
        rows.push(Row::new(
            &f.class,
            &f.name,
            Fate::Dropped,
            "musclesim models Thelen 2003 muscles only (no actuators, ligaments, limit forces or springs)",
        ));
    }
    for c in &o.other_constraints {
        rows.push(Row::new(
            &c.class,
            &c.name,
            Fate::Dropped,
            "only CoordinateCouplerConstraint is imported",
        ));
    }
    for c in &o.couplers {
        if !c.enforced {
            rows.push(Row::new(
                "CoordinateCouplerConstraint",
                &c.name,
                Fate::Approximated,
                "isEnforced=false in the source, imported as an enforced coupling",
            ));
        }
    }
}

/// IMPORT.md.
pub fn markdown(o: &Osim, p: &Provenance, rows: &[Row]) -> String {
    let mut out = format!(
        "# Import of {}\n\nSource: `{}` (sha256 `{}`), OpenSim file Version {}; musclesim {}.\n\n\
         | element | name | fate | detail |\n|---|---|---|---|\n",
        o.name, p.file_name, p.sha256, o.version, p.musclesim_version
    );
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | `{}` | {} | {} |",
            r.element,
            r.name,
            r.fate.word(),
            r.detail.replace('|', "\\|")
        );
    }
    out
}
