//! `musclesim import`: an OpenSim 4 model ([`crate::osim::Osim`]) to a URDF and a muscle file
//! (format 2, FORMATS.md), with a report of every source element: exact, approximated (with
//! the effect) or dropped (with the reason).
//!
//! This module implements no equation of Thelen (2003); it maps OpenSim's `Thelen2003Muscle`
//! properties one to one onto the paper's parameters (the table in [`muscles`]) and OpenSim's
//! joints onto URDF joint chains ([`chain`]). Output is deterministic: the same model and
//! options give the same bytes (no time, no absolute path; numbers in Rust's shortest
//! round-trip form; file order kept).
//!
//! Selection (`--muscles`, `--side`): the kept muscles, the bodies their points, wrap objects
//! and conditional/moving coordinates need, and every ancestor of those bodies. The base: a
//! joint from the ground whose coordinates translate is a floating base, refused
//! (`floating-base`) unless `weld_base`, which holds every coordinate of that joint at its
//! default value.

pub mod chain;
pub mod muscles;
pub mod report;
pub mod urdf;

use std::collections::{BTreeMap, BTreeSet};

use crate::diagnostics::{Diagnostic, Diagnostics};
use crate::osim::{Motion, Osim, PathPoint};
pub use report::{Fate, Row};

/// Which muscles to keep.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Selection {
    All,
    /// These names.
    Named(Vec<String>),
    /// Names ending in `_r` or `_l`.
    Side(char),
}

/// The options of one import.
#[derive(Clone, Debug)]
pub struct ImportOptions {
    pub selection: Selection,
    /// Coordinates to hold, with their value (rad or m).
    pub locks: Vec<(String, f64)>,
    pub weld_base: bool,
    /// The provenance written into the muscle file.
    pub provenance: Provenance,
}

/// Where the model came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Provenance {
    /// The source's file name, without its directory.
    pub file_name: String,
    pub sha256: String,
    pub musclesim_version: String,
}

/// The files of an import and its report.
#[derive(Clone, Debug, PartialEq)]
pub struct Imported {
    /// `<model name>.urdf`.
    pub urdf_name: String,
    pub urdf: String,
    pub muscles: String,
    pub rows: Vec<Row>,
    /// IMPORT.md.
    pub markdown: String,
    /// The couplings written: (dependent URDF joint, independent coordinate, function), the
    /// `<coupling>` elements of the muscle file.
    pub couplings: Vec<(String, String, crate::geometry::function::Function)>,
}

/// Import `o` with `options`; every refusal is a positioned diagnostic in the `.osim`.
pub fn import(o: &Osim, options: &ImportOptions) -> Result<Imported, Diagnostics> {
    let mut d = Diagnostics::new();
    let kept_muscles = select_muscles(o, &options.selection, &mut d);
    refuse_unheld_settings(o, &kept_muscles, &mut d);
    let mut fixed = locks(o, &options.locks, &mut d);
    check_base(o, options.weld_base, &mut fixed, &mut d);
    if d.has_errors() {
        return Err(d);
    }
    let bodies = needed_bodies(o, &kept_muscles);
    let joints: Vec<usize> = (0..o.joints.len())
        .filter(|&j| bodies.contains(o.joints[j].child.body.as_str()))
        .collect();
    let input = chain::ChainInput {
        osim: o,
        joints: &joints,
        fixed: &fixed,
    };
    let (urdf_joints, fates) = chain::build(&input, &mut d);
    check_coordinates(o, &joints, &fates, &mut d);
    if d.has_errors() {
        return Err(d);
    }
    let urdf_name = format!("{}.urdf", o.name);
    let urdf = urdf::write(o, &bodies, &urdf_joints, &options.provenance);
    let mut rows = Vec::new();
    let muscles = muscles::write(
        &muscles::MuscleInput {
            osim: o,
            muscles: &kept_muscles,
            urdf_name: &urdf_name,
            joints: &urdf_joints,
            fixed: &fixed,
            provenance: &options.provenance,
        },
        &mut rows,
    );
    report::structure_rows(o, &bodies, &joints, &fates, &urdf_joints, &mut rows);
    report::dropped_rows(o, &kept_muscles, &bodies, &mut rows);
    let markdown = report::markdown(o, &options.provenance, &rows);
    let couplings = urdf_joints
        .iter()
        .filter_map(|j| {
            let (c, f) = j.coupling.as_ref()?;
            let f = crate::osim::function::build(f).ok()?;
            Some((j.name.clone(), c.clone(), f))
        })
        .collect();
    Ok(Imported {
        urdf_name,
        urdf,
        muscles,
        rows,
        markdown,
        couplings,
    })
}

fn select_muscles(o: &Osim, selection: &Selection, d: &mut Diagnostics) -> Vec<usize> {
    match selection {
        Selection::All => (0..o.muscles.len()).collect(),
        Selection::Side(s) => {
            let suffix = format!("_{s}");
            (0..o.muscles.len())
                .filter(|&i| o.muscles[i].name.ends_with(&suffix))
                .collect()
        }
        Selection::Named(names) => {
            let mut out = Vec::new();
            for n in names {
                match o.muscles.iter().position(|m| &m.name == n) {
                    Some(i) => out.push(i),
                    None => {
                        let mut diag = Diagnostic::error(
                            "unknown-muscle",
                            None,
                            format!("--muscles: {} has no muscle `{n}`", o.index.file()),
                        )
                        .with_expected("names of muscles of the ForceSet");
                        if let Some(h) = crate::diagnostics::did_you_mean(
                            n,
                            o.muscles.iter().map(|m| m.name.as_str()),
                        ) {
                            diag = diag.with_hint(h);
                        }
                        d.push(diag);
                    }
                }
            }
            out.sort_unstable();
            out.dedup();
            out
        }
    }
}

/// What a kept muscle sets that musclesim's muscle cannot hold: `ignore_activation_dynamics`
/// true (OpenSim then takes activation equal to the excitation; musclesim integrates Thelen's
/// activation dynamics, Eq. 1, for every muscle), a positioned refusal rather than a muscle that
/// silently responds more slowly than in OpenSim.
fn refuse_unheld_settings(o: &Osim, kept: &[usize], d: &mut Diagnostics) {
    for m in kept.iter().map(|&i| &o.muscles[i]) {
        if let Some(span) = &m.ignore_activation_dynamics {
            d.push(
                Diagnostic::error(
                    "unsupported-setting",
                    Some(span.clone()),
                    format!(
                        "muscle `{}` sets ignore_activation_dynamics true (activation = \
                         excitation): musclesim integrates the activation dynamics of every \
                         muscle (Thelen 2003, Eq. 1)",
                        m.name
                    ),
                )
                .with_hint(
                    "set it false in the file (the muscle then lags its excitation by \
                     activation_time_constant), or leave the muscle out with --muscles",
                ),
            );
        }
    }
}

/// The `--lock` values by coordinate (an unknown coordinate is an error naming the known).
fn locks(
    o: &Osim,
    given: &[(String, f64)],
    d: &mut Diagnostics,
) -> BTreeMap<String, (f64, String)> {
    let mut out = BTreeMap::new();
    for (c, v) in given {
        if !o.coordinates().any(|x| &x.name == c) {
            d.push(crate::osim::joints::unknown_coordinate(
                c,
                None,
                o.coordinates().map(|x| x.name.as_str()),
            ));
            continue;
        }
        out.insert(c.clone(), (*v, format!("--lock {c}={v}")));
    }
    out
}

/// A joint from the ground with a free translation is a floating base: refused, or with
/// `weld_base` held at its coordinates' defaults.
fn check_base(
    o: &Osim,
    weld_base: bool,
    fixed: &mut BTreeMap<String, (f64, String)>,
    d: &mut Diagnostics,
) {
    for j in o.joints.iter().filter(|j| j.parent.body == "ground") {
        let floating = j.axes.iter().any(|a| {
            a.motion == Motion::Translational
                && a.coordinate
                    .as_ref()
                    .is_some_and(|c| !fixed.contains_key(c))
        });
        if !floating {
            continue;
        }
        if !weld_base {
            d.push(
                Diagnostic::error(
                    "floating-base",
                    Some(j.span.clone()),
                    format!(
                        "joint `{}` lets `{}` translate freely on the ground: floating bases \
                         are not supported",
                        j.name, j.child.body
                    ),
                )
                .with_expected("a base fixed to the ground")
                .with_hint("--weld-base fixes it at its coordinates' default values"),
            );
            continue;
        }
        for c in &j.coordinates {
            fixed
                .entry(c.name.clone())
                .or_insert((c.default_value, format!("--weld-base (joint `{}`)", j.name)));
        }
    }
}

/// The bodies the kept muscles need, with every ancestor (and the ground).
fn needed_bodies<'a>(o: &'a Osim, kept: &[usize]) -> BTreeSet<&'a str> {
    let mut need: BTreeSet<&str> = BTreeSet::new();
    let everything = kept.len() == o.muscles.len();
    if everything {
        need.extend(o.bodies.iter().map(|b| b.name.as_str()));
    }
    let coord_body = |c: &str| {
        o.joints
            .iter()
            .find(|j| j.coordinates.iter().any(|x| x.name == c))
            .map(|j| j.child.body.as_str())
    };
    for &m in kept {
        let m = &o.muscles[m];
        for p in &m.path {
            need.insert(p.body());
            let coords: Vec<&str> = match p {
                PathPoint::Conditional { coordinate, .. } => vec![coordinate.as_str()],
                PathPoint::Moving { axes, .. } => {
                    axes.iter().filter_map(|(c, _)| c.as_deref()).collect()
                }
                PathPoint::Fixed { .. } => Vec::new(),
            };
            need.extend(coords.into_iter().filter_map(coord_body));
        }
        for w in &m.wraps {
            if let Some(x) = o.wrap_objects.iter().find(|x| x.name == w.wrap_object) {
                need.insert(x.body.as_str());
            }
        }
    }
    // Ancestors, through the joints' parent frames (bounded by the number of joints).
    for _ in 0..=o.joints.len() {
        let parents: Vec<&str> = o
            .joints
            .iter()
            .filter(|j| need.contains(j.child.body.as_str()))
            .map(|j| j.parent.body.as_str())
            .collect();
        let before = need.len();
        need.extend(parents);
        if need.len() == before {
            break;
        }
    }
    need.insert("ground");
    need
}

/// Every coordinate of a kept joint became a joint, a coupling or a fixed value.
fn check_coordinates(
    o: &Osim,
    joints: &[usize],
    fates: &BTreeMap<String, chain::CoordinateFate>,
    d: &mut Diagnostics,
) {
    for c in joints.iter().flat_map(|&j| o.joints[j].coordinates.iter()) {
        if !fates.contains_key(&c.name) {
            d.push(
                Diagnostic::error(
                    "no-coordinate-axis",
                    Some(c.span.clone()),
                    format!(
                        "coordinate `{}` is the identity of no transform axis: musclesim's \
                         coordinates are joints",
                        c.name
                    ),
                )
                .with_expected("one axis whose function is LinearFunction(1, 0) of it")
                .with_hint("--lock it at a value, or reparametrise the joint in OpenSim"),
            );
        }
    }
}
