//! What `reproduce --model DIR` takes from the model's own files when the folder has no
//! reference file (`paper.toml`), or when the reference file lists no groups or figures: the
//! model's subject groups (from its `<subjects>` rules) and figures built from its protocols.
//!
//! This module implements no equation of Thelen (2003). Every word it produces comes from the
//! files (protocol names, direction and joint names, the muscle file's age and sex names); the
//! figure kinds are those of [`super::FigureSpec`].

use crate::spec::muscles::MuscleFile;
use crate::spec::protocols::{Mode, ProtocolFile, ProtocolSpec};

use super::{
    FigureSpec, GroupSpec, MomentArmsFigure, PowerFigure, SeriesKey, TimeFigure, TorqueAngleFigure,
    TorqueVelocityFigure,
};

/// The key of the one group of a model without `<subjects>` rules.
pub const SUBJECT_KEY: &str = "subject";

/// A file or key name from `parts` joined by `_` when it is a path name ([`crate::names`]),
/// else `fallback`.
fn path_name(parts: &[&str], fallback: String) -> String {
    let joined = parts.join("_");
    match crate::names::path_name_problem(&joined) {
        None => joined,
        Some(_) => fallback,
    }
}

/// The model's groups: every age with every sex its `<subjects>` rules name (in the file's
/// order; an age alone or a sex alone when the file names only one kind), or one group,
/// [`SUBJECT_KEY`], with no rules, for a model without `<subjects>`.
pub fn model_groups(file: &MuscleFile) -> Vec<GroupSpec> {
    let group = |key: String, age: Option<&str>, sex: Option<&str>| {
        let label = [age, sex]
            .into_iter()
            .flatten()
            .collect::<Vec<_>>()
            .join(" ");
        GroupSpec {
            key,
            label: if label.is_empty() {
                SUBJECT_KEY.to_string()
            } else {
                label
            },
            age: age.map(str::to_string),
            sex: sex.map(str::to_string),
        }
    };
    let Some(rules) = &file.subjects else {
        return vec![group(SUBJECT_KEY.into(), None, None)];
    };
    let ages: Vec<Option<&str>> = match rules.ages.is_empty() {
        true => vec![None],
        false => rules
            .ages
            .iter()
            .map(|g| Some(g.name.value.as_str()))
            .collect(),
    };
    let sexes: Vec<Option<&str>> = match rules.sexes.is_empty() {
        true => vec![None],
        false => rules
            .sexes
            .iter()
            .map(|g| Some(g.name.value.as_str()))
            .collect(),
    };
    let mut out = Vec::new();
    for a in &ages {
        for s in &sexes {
            let parts: Vec<&str> = [*a, *s].into_iter().flatten().collect();
            let fallback = format!("group{}", out.len() + 1);
            let key = if parts.is_empty() {
                SUBJECT_KEY.to_string()
            } else {
                path_name(&parts, fallback)
            };
            out.push(group(key, *a, *s));
        }
    }
    out
}

/// Figures built from the protocols, in the file's order: for a twitch, the torque over time;
/// for a rapid isometric exertion, the agonist excitation and the torque over time; for an
/// isometric torque-angle sweep, the torque over the angle; for an isokinetic protocol, its
/// torque-angle curves (first group), its peak torque over velocity (normalised by the first
/// rapid isometric protocol that tests the same directions, when there is one) and its power
/// over the angle on the shortening runs; then every tested joint's moment arms over the
/// protocols' angles.
pub fn protocol_figures(file: &ProtocolFile, groups: &[GroupSpec]) -> Vec<FigureSpec> {
    let all: Vec<String> = groups.iter().map(|g| g.key.clone()).collect();
    let first: Vec<String> = all.iter().take(1).cloned().collect();
    let mut out = Vec::new();
    for p in &file.protocols {
        let name = p.name().value.as_str();
        let dirs: Vec<String> = p
            .tests()
            .iter()
            .map(|t| t.direction.value.clone())
            .collect();
        let series: Vec<SeriesKey> = dirs.iter().map(|d| SeriesKey::new(name, d, None)).collect();
        let n = out.len() + 1;
        let file_name = |what: &str| path_name(&[name, what], format!("figure{n}_{what}"));
        let time = |title: &str, columns: &[&str]| {
            FigureSpec::Time(TimeFigure {
                file: file_name("time"),
                title: format!("{name}: {title}"),
                series: series.clone(),
                groups: all.clone(),
                columns: columns.iter().map(|c| c.to_string()).collect(),
            })
        };
        match p {
            ProtocolSpec::Twitch(_) => out.push(time("torque over time", &["torque_nm"])),
            ProtocolSpec::RapidIsometric(_) => out.push(time(
                "torque over time",
                &["agonist_excitation", "torque_nm"],
            )),
            ProtocolSpec::TorqueAngle(_) => out.push(FigureSpec::TorqueAngle(TorqueAngleFigure {
                file: file_name("torque_angle"),
                title: format!("{name}: steady torque over the angle"),
                directions: dirs.clone(),
                groups: all.clone(),
                isometric: Some(name.to_string()),
                isokinetic: None,
                speeds: Vec::new(),
            })),
            ProtocolSpec::Isokinetic(k) => {
                // The speeds as the outcome keys write them (60, not 59.99999999999999).
                let speeds: Vec<f64> = k
                    .speeds
                    .iter()
                    .map(|s| {
                        crate::protocol::fmt_speed(*s)
                            .parse()
                            .unwrap_or(s.to_degrees())
                    })
                    .collect();
                out.push(FigureSpec::TorqueAngle(TorqueAngleFigure {
                    file: file_name("torque_angle"),
                    title: format!("{name}: torque over the angle, {}", first.join(", ")),
                    directions: dirs.clone(),
                    groups: first.clone(),
                    isometric: None,
                    isokinetic: Some(name.to_string()),
                    speeds: speeds.clone(),
                }));
                let normalise_by = rapid_isometric_for(file, &dirs);
                out.push(FigureSpec::TorqueVelocity(TorqueVelocityFigure {
                    file: file_name("torque_velocity"),
                    title: format!("{name}: peak torque over velocity"),
                    directions: dirs.clone(),
                    groups: all.clone(),
                    isokinetic: name.to_string(),
                    normalise_by,
                    note: None,
                }));
                if k.modes.contains(&Mode::Shortening) {
                    out.push(FigureSpec::Power(PowerFigure {
                        file: file_name("power"),
                        title: format!("{name}: power over the angle, shortening"),
                        directions: dirs.clone(),
                        groups: first.clone(),
                        isokinetic: name.to_string(),
                        speeds,
                    }));
                }
            }
        }
    }
    out.extend(moment_arm_figures(file));
    out
}

/// The first rapid isometric protocol that tests every one of `dirs`.
fn rapid_isometric_for(file: &ProtocolFile, dirs: &[String]) -> Option<String> {
    file.protocols
        .iter()
        .filter(|p| matches!(p, ProtocolSpec::RapidIsometric(_)))
        .find(|p| {
            dirs.iter()
                .all(|d| p.tests().iter().any(|t| &t.direction.value == d))
        })
        .map(|p| p.name().value.clone())
}

/// One moment-arm figure per tested joint (in the order of the directions), over the angles
/// its protocols use: the union of their ranges and test angles, widened to 60 deg around a
/// single test angle.
fn moment_arm_figures(file: &ProtocolFile) -> Vec<FigureSpec> {
    // Each joint once, with its label (the first `joint_label` its directions give).
    let mut joints: Vec<(&str, &str)> = Vec::new();
    for d in &file.directions {
        let label = d.joint_label.as_ref().map(|l| l.value.as_str());
        match joints.iter_mut().find(|j| j.0 == d.joint.value) {
            Some(j) if j.1 == j.0 => j.1 = label.unwrap_or(j.1),
            Some(_) => {}
            None => joints.push((&d.joint.value, label.unwrap_or(&d.joint.value))),
        }
    }
    let mut out = Vec::new();
    for (i, (joint, label)) in joints.into_iter().enumerate() {
        let mut angles: Vec<f64> = Vec::new();
        for p in &file.protocols {
            for t in p.tests() {
                let tested = file
                    .directions
                    .iter()
                    .any(|d| d.name.value == t.direction.value && d.joint.value == joint);
                if !tested {
                    continue;
                }
                if let Some(a) = &t.angle {
                    angles.push(a.value);
                }
                if let Some(r) = p.range() {
                    angles.extend([r.from, r.to]);
                }
            }
        }
        if angles.is_empty() {
            continue;
        }
        let lo = angles.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = angles.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if hi - lo < 1e-9 {
            (lo - 30f64.to_radians(), hi + 30f64.to_radians())
        } else {
            (lo, hi)
        };
        out.push(FigureSpec::MomentArms(MomentArmsFigure {
            file: path_name(&["moment_arms", joint], format!("moment_arms_{}", i + 1)),
            title: match label == joint {
                true => format!("moment arms about {joint}"),
                false => format!("moment arms about the {label}"),
            },
            joint: joint.to_string(),
            from_deg: lo.to_degrees().round(),
            to_deg: hi.to_degrees().round(),
            y_title: None,
        }));
    }
    out
}
