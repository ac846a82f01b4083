//! `musclesim export`: one compiled subject ([`crate::model::Model`]) written as an OpenSim 4
//! model file (`.osim`, `Version` 40000, the layout OpenSim 4.6 writes), for OpenSim 4.6 to load
//! and for [`crate::import`] to read back into the same model.
//!
//! This module implements no equation of Thelen (2003): it prints the parameters the subject
//! rules resolved (`Muscle::params`, SI) under the names of OpenSim's `Thelen2003Muscle`, the
//! inverse of the importer's table (`crate::import::muscles`):
//!
//! | musclesim (SI)                  | Thelen2003Muscle property       | unit |
//! |---------------------------------|---------------------------------|------|
//! | `f0`                            | `max_isometric_force`           | N    |
//! | `l0`                            | `optimal_fiber_length`          | m    |
//! | tendon slack L_s^T (a length)   | `tendon_slack_length`           | m    |
//! | pennation alpha_0               | `pennation_angle_at_optimal`    | rad  |
//! | `vmax`                          | `max_contraction_velocity`      | L0/s |
//! | `tau_act`, `tau_deact`          | `activation_time_constant`, `deactivation_time_constant` | s |
//! | `eps0_muscle`, `eps0_tendon`    | `FmaxMuscleStrain`, `FmaxTendonStrain` | 1 |
//! | `k_pe`, `gamma`, `a_f`, `flen`  | `KshapePassive`, `KshapeActive`, `Af`, `Flen` | 1 |
//! | `minimum_activation`            | `minimum_activation`            | 1    |
//! | `fv_extrapolation_threshold`    | `fv_linear_extrap_threshold`    | 1    |
//! | `maximum_pennation_deg`         | `maximum_pennation_angle`       | rad  |
//! | `initial_activation`, raised to `minimum_activation` (`MuscleSettings::starting_activation`) | `default_activation` | 1 |
//! | `tendon_model` rigid            | `ignore_tendon_compliance` true | -    |
//!
//! What Thelen2003Muscle cannot hold (the decision, [`check_muscle`]): a setting that changes a
//! force curve everywhere is refused (`not-representable`), with a hint naming the `--set` that
//! makes it exportable: `pennation_model="fixed_angle"` (OpenSim's Thelen muscle keeps the fiber
//! thickness constant), `passive_force_below_optimal="as_printed"` (OpenSim's passive curve is
//! zero below L0), `f_toe` other than 0.33 and `k_toe` other than 3 (OpenSim's toe constants
//! are fixed). A setting that only regularises an extreme is written without it and warned
//! (`not-exported`): `fv_activation_floor` other than 0.001 and `minimum_fiber_length_ratio`
//! other than 0.01 (the values the importer gives a Thelen2003Muscle).
//!
//! Bodies and joints (`osim`): the URDF root link is OpenSim's `ground` when it is called
//! `ground`, else a body of its own welded to the ground (`<root>_ground`); a fixed joint is a
//! `WeldJoint`; a revolute or prismatic joint a `CustomJoint` of the same name with one
//! coordinate of the same name, its parent frame the URDF origin, its child frame the child
//! link, its first rotation (or translation) the URDF axis as `LinearFunction(1, 0)` and the
//! other axes constant zero; a coupled joint (URDF mimic or `<coupling>`) a coordinate of its
//! own with a `CoordinateCouplerConstraint` holding the coupling's function. That is the
//! shape the importer maps back one to one (a CustomJoint axis that is its coordinate's
//! identity is a joint of that name).
//!
//! Not carried: subject rules and variants (the file is one subject, which its opening comment
//! names, as does [`Exported::notes`]); `acknowledge=` lists; a continuous joint's unlimited
//! range (OpenSim coordinates have a range: written as +-2 pi, unclamped, warned). Output is
//! deterministic: the same model gives the same bytes (no time, no absolute path; numbers in
//! Rust's shortest round-trip form).

mod osim;

use crate::compile::{self, sha256_hex, LoadOptions};
use crate::diagnostics::{Diagnostic, Diagnostics, Span};
use crate::model::Model;
use crate::muscle::{Muscle, PassiveForceBelowOptimal, PennationModel};
use crate::spec::params::OverrideTarget;
use crate::spec::ModelSpec;

/// OpenSim's fixed toe-region constants (Thelen2003Muscle has no property for them).
const OPENSIM_F_TOE: f64 = 0.33;
const OPENSIM_K_TOE: f64 = 3.0;
/// The importer's values of the two regularisations OpenSim has no property for.
const IMPORTED_FV_ACTIVATION_FLOOR: f64 = 0.001;
const IMPORTED_MINIMUM_FIBER_LENGTH_RATIO: f64 = 0.01;

/// Characters OpenSim 4 does not accept in a component name (`ComponentPath`'s invalid
/// characters).
const OSIM_INVALID_NAME_CHARS: &[char] = &['\\', '/', '*', '+'];

/// The written model and what the user must be told.
#[derive(Clone, Debug, PartialEq)]
pub struct Exported {
    /// The `.osim` text.
    pub text: String,
    /// Lines for the user: what is not carried (subject rules, variants), in the words of the
    /// file's opening comment.
    pub notes: Vec<String>,
    /// The compilation's warnings and the export's own (`not-exported`).
    pub warnings: Diagnostics,
}

/// What the file's opening comment records about its sources.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    /// (role, file name without its directory, sha256).
    pub sources: Vec<(String, String, String)>,
    /// `--variant` as given (None: the file's default).
    pub variant: Option<String>,
    /// The command-line overrides, `name=value`.
    pub overrides: Vec<String>,
    /// Whether the muscle file had subject rules or variants (they are not carried).
    pub had_rules: bool,
    pub had_variants: bool,
}

/// Compile `spec` for the subject `opts` asks for and write it as a `.osim`.
///
/// Errors: every diagnostic of compiling the sources; `not-representable` for a setting or
/// parameter Thelen2003Muscle cannot hold; `bad-osim-name` for a name OpenSim refuses.
pub fn export_spec(spec: &ModelSpec, opts: &LoadOptions) -> Result<Exported, Diagnostics> {
    let (model, mut warnings) = compile::compile_spec(spec, opts)?;
    let file = &spec.muscles.file;
    let name_only = |p: &str| {
        std::path::Path::new(p)
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default()
    };
    let provenance = Provenance {
        sources: [
            ("urdf", &spec.urdf.source),
            ("muscles", &spec.muscles.source),
        ]
        .iter()
        .map(|(role, s)| (role.to_string(), name_only(&s.name), sha256_hex(&s.text)))
        .collect(),
        variant: opts.variant.clone(),
        overrides: opts
            .overrides
            .iter()
            .map(|o| format!("{}={}", o.target.name(), o.value))
            .collect(),
        had_rules: file.subjects.is_some(),
        had_variants: !file.variants.is_empty(),
    };
    let exported = export_located(&model, &provenance, &locator(spec, opts))?;
    warnings.extend(exported.warnings.clone());
    Ok(Exported {
        warnings,
        ..exported
    })
}

/// Where the value of a setting or parameter a refusal names came from, for muscle `muscle`:
/// the span (None for the command line) and a phrase naming the source.
type Locate<'a> = dyn Fn(&str, &str) -> Option<(Option<Span>, String)> + 'a;

/// The last source that gives `name` for a muscle, in the order the loader applies them: the
/// muscle file's `<settings>`/`<defaults>`, the muscle's own element, the chosen (or default)
/// variant's `<set>`s, then `--set`/`--set-after`. Subject rules change parameters of the
/// Thelen model, not the settings and toe constants export refuses, so they are not searched.
fn locator<'a>(
    spec: &'a ModelSpec,
    opts: &'a LoadOptions,
) -> impl Fn(&str, &str) -> Option<(Option<Span>, String)> + 'a {
    let file = &spec.muscles.file;
    let chosen = opts
        .variant
        .clone()
        .or_else(|| file.default_variant.as_ref().map(|v| v.value.clone()));
    let sets: &[crate::spec::muscles::Override] = file
        .variants
        .iter()
        .find(|v| Some(&v.name.value) == chosen.as_ref())
        .map(|v| &v.sets[..])
        .unwrap_or(&[]);
    move |name: &str, muscle: &str| {
        let mut found: Option<(Option<Span>, String)> = None;
        let model_level = file
            .settings
            .iter()
            .find(|(k, _)| k.name() == name)
            .map(|(_, v)| v.span.clone())
            .or_else(|| {
                file.defaults
                    .iter()
                    .find(|(k, _)| k.name() == name)
                    .map(|(_, v)| v.span.clone())
            });
        if let Some(span) = model_level {
            found = Some((Some(span), "the muscle file".into()));
        }
        if let Some(m) = file.muscles.iter().find(|m| m.name.value == muscle) {
            let own = m
                .settings
                .iter()
                .find(|(k, _)| k.name() == name)
                .map(|(_, v)| v.span.clone())
                .or_else(|| {
                    m.params
                        .iter()
                        .find(|(k, _)| k.name() == name)
                        .map(|(_, v)| v.span.clone())
                });
            if let Some(span) = own {
                found = Some((Some(span), format!("muscle `{muscle}`'s element")));
            }
        }
        for o in sets.iter().chain(&opts.overrides) {
            let hit = match &o.target {
                OverrideTarget::Setting(s) => s.name() == name,
                OverrideTarget::Param { muscle: m, param } => {
                    param.name() == name && m.as_deref().is_none_or(|m| m == muscle)
                }
            };
            if hit {
                let origin = if o.origin.is_empty() {
                    format!("variant `{}`", chosen.as_deref().unwrap_or(""))
                } else {
                    o.origin.clone()
                };
                found = Some((o.span.clone(), origin));
            }
        }
        found
    }
}

/// Write a compiled model as a `.osim` (see the module docs for the mapping and refusals).
pub fn export_model(model: &Model, provenance: &Provenance) -> Result<Exported, Diagnostics> {
    export_located(model, provenance, &|_, _| None)
}

/// [`export_model`], with refusals positioned where the refused value was given.
fn export_located(
    model: &Model,
    provenance: &Provenance,
    locate: &Locate,
) -> Result<Exported, Diagnostics> {
    let mut d = Diagnostics::new();
    check_names(model, &mut d);
    for unit in &model.muscles {
        check_muscle(&unit.muscle, locate, &mut d);
    }
    check_minimum_activation(model, &mut d);
    check_moving_points(model, &mut d);
    for c in &model.coordinates {
        if c.limits.is_none() {
            d.push(Diagnostic::warning(
                "not-exported",
                None,
                format!(
                    "joint `{}` is unlimited: OpenSim coordinates have a range, written as \
                     [-2 pi, 2 pi] with clamped=false",
                    c.name
                ),
            ));
        }
    }
    if d.has_errors() {
        return Err(d);
    }
    let notes = notes(model, provenance);
    let text = osim::write(
        model,
        &osim::Header {
            provenance,
            notes: &notes,
        },
    );
    Ok(Exported {
        text,
        notes,
        warnings: d,
    })
}

/// What the written file does not carry, for its opening comment and standard error.
fn notes(model: &Model, p: &Provenance) -> Vec<String> {
    let variant = match (&model.variant, &p.variant) {
        (Some(v), _) | (None, Some(v)) => format!("variant `{v}`"),
        (None, None) => "no variant".to_string(),
    };
    let mut out = vec![if p.had_rules {
        format!(
            "One subject: {}, {variant}; every parameter resolved.",
            model.subject.label()
        )
    } else {
        format!("The model as written (it has no subject rules), {variant}.")
    }];
    if p.had_rules {
        out.push(
            "Subject rules (age, sex, height, mass) are not carried: OpenSim has none; export \
             another subject with the subject options."
                .into(),
        );
    }
    if p.had_variants {
        out.push(
            "Variants are not carried: only the chosen one is applied; export another with \
             the variant option."
                .into(),
        );
    }
    out
}

/// OpenSim 4.6's lower bound of `minimum_activation` (Thelen2003Muscle.cpp,
/// `extendFinalizeFromProperties`: "Minimum activation cannot be less than 0.01").
const OPENSIM_MINIMUM_ACTIVATION: f64 = 0.01;

/// `opensim-refuses`: one warning naming every muscle whose minimum activation OpenSim 4.6
/// refuses to load. The file is still written (musclesim reads it back exactly).
fn check_minimum_activation(model: &Model, d: &mut Diagnostics) {
    let low: Vec<String> = model
        .muscles
        .iter()
        .filter(|u| u.muscle.settings().minimum_activation < OPENSIM_MINIMUM_ACTIVATION)
        .map(|u| {
            format!(
                "{} ({:?})",
                u.muscle.name,
                u.muscle.settings().minimum_activation
            )
        })
        .collect();
    if low.is_empty() {
        return;
    }
    d.push(
        Diagnostic::warning(
            "opensim-refuses",
            None,
            format!(
                "minimum_activation below OpenSim 4.6's lower bound 0.01 for {}: OpenSim \
                 refuses to load the file (musclesim reads it back exactly)",
                low.join(", ")
            ),
        )
        .with_hint(
            "export with --set minimum_activation=0.01 (models/thelen2003: --variant opensim)",
        ),
    );
}

/// `not-representable` (a force curve OpenSim's Thelen2003Muscle cannot hold) and
/// `not-exported` (a regularisation written without).
fn check_muscle(m: &Muscle, locate: &Locate, d: &mut Diagnostics) {
    let s = m.settings();
    let p = m.params();
    let refuse = |d: &mut Diagnostics, what: String, set: &str| {
        let name = set.split('=').next().unwrap_or(set);
        let (span, origin) = match locate(name, &m.name) {
            Some((span, origin)) => (span, format!(" (given by {origin})")),
            None => (None, String::new()),
        };
        d.push(
            Diagnostic::error(
                "not-representable",
                span,
                format!("muscle `{}`: {what}{origin}", m.name),
            )
            .with_expected("a setting OpenSim's Thelen2003Muscle holds")
            .with_hint(format!(
                "export with --set {set} (or choose a variant that has it)"
            )),
        );
    };
    if s.pennation_model == PennationModel::FixedAngle {
        refuse(
            d,
            "pennation_model=\"fixed_angle\": OpenSim's Thelen2003Muscle keeps the fiber \
             thickness constant"
                .into(),
            "pennation_model=constant_thickness",
        );
    }
    if s.passive_force_below_optimal == PassiveForceBelowOptimal::AsPrinted {
        refuse(
            d,
            "passive_force_below_optimal=\"as_printed\": OpenSim's passive force is zero \
             below L0"
                .into(),
            "passive_force_below_optimal=zero",
        );
    }
    if p.f_toe != OPENSIM_F_TOE {
        refuse(
            d,
            format!(
                "f_toe = {:?}: OpenSim's toe region ends at 0.33 F0, fixed",
                p.f_toe
            ),
            "f_toe=0.33",
        );
    }
    if p.k_toe != OPENSIM_K_TOE {
        refuse(
            d,
            format!(
                "k_toe = {:?}: OpenSim's toe shape factor is 3, fixed",
                p.k_toe
            ),
            "k_toe=3",
        );
    }
    let dropped = |d: &mut Diagnostics, setting: &str, value: f64, written: f64| {
        d.push(Diagnostic::warning(
            "not-exported",
            None,
            format!(
                "muscle `{}`: {setting} = {value:?} has no Thelen2003Muscle property and is not \
                 written (reading the file back gives {written:?})",
                m.name
            ),
        ));
    };
    if s.fv_activation_floor != IMPORTED_FV_ACTIVATION_FLOOR {
        dropped(
            d,
            "fv_activation_floor",
            s.fv_activation_floor,
            IMPORTED_FV_ACTIVATION_FLOOR,
        );
    }
    if s.minimum_fiber_length_ratio != IMPORTED_MINIMUM_FIBER_LENGTH_RATIO {
        dropped(
            d,
            "minimum_fiber_length_ratio",
            s.minimum_fiber_length_ratio,
            IMPORTED_MINIMUM_FIBER_LENGTH_RATIO,
        );
    }
}

/// Every body, joint, muscle and surface name OpenSim accepts, and no clash with the ground
/// or the root's weld joint.
/// OpenSim 4's MovingPathPoint takes one coordinate for its three axes (its
/// `extendConnectToModel` refuses x, y and z sockets naming different coordinates); ours may
/// give each axis its own. One coordinate (constant axes aside) is written on every axis; two
/// or more are refused.
fn check_moving_points(model: &Model, d: &mut Diagnostics) {
    for u in &model.muscles {
        for (k, pt) in u.path.points.iter().enumerate() {
            let Some(mp) = &pt.moving else { continue };
            let mut named: Vec<usize> = mp.axes.iter().filter_map(|a| a.coordinate).collect();
            named.sort_unstable();
            named.dedup();
            if named.len() > 1 {
                let names: Vec<&str> = named
                    .iter()
                    .map(|c| model.coordinates[*c].name.as_str())
                    .collect();
                d.push(
                    Diagnostic::error(
                        "not-representable",
                        None,
                        format!(
                            "muscle `{}`: moving point {} takes the coordinates {}, and an \
                             OpenSim MovingPathPoint takes one for all three axes",
                            u.muscle.name,
                            k + 1,
                            names.join(", ")
                        ),
                    )
                    .with_expected("the axes of a moving point on one coordinate"),
                );
            }
        }
    }
}

fn check_names(model: &Model, d: &mut Diagnostics) {
    let bodies = model.tree.bodies();
    let mut names: Vec<(&str, &str)> = Vec::new();
    for b in bodies {
        names.push(("link", &b.name));
        if b.parent.is_some() {
            names.push(("joint", &b.joint_name));
        }
    }
    for u in &model.muscles {
        names.push(("muscle", &u.muscle.name));
        for w in &u.path.wraps {
            names.push(("surface", &w.name));
        }
    }
    for (what, n) in names {
        if let Some(c) = n.chars().find(|c| OSIM_INVALID_NAME_CHARS.contains(c)) {
            d.push(
                Diagnostic::error(
                    "bad-osim-name",
                    None,
                    format!("{what} `{n}` holds `{c}`, which OpenSim does not accept in a name"),
                )
                .with_expected("a name without \\ / * +")
                .with_hint("rename it in the URDF or muscle file, then export"),
            );
        }
    }
    let root = &bodies[0].name;
    if let Some(b) = bodies[1..].iter().find(|b| b.name == "ground") {
        d.push(Diagnostic::error(
            "bad-osim-name",
            None,
            format!(
                "link `{}` is not the root but is called `ground`, OpenSim's name of the world \
                 frame (the root is `{root}`)",
                b.name
            ),
        ));
    }
    let weld = osim::root_weld_name(root);
    if root != "ground" && bodies.iter().any(|b| b.joint_name == weld) {
        d.push(Diagnostic::error(
            "bad-osim-name",
            None,
            format!("joint `{weld}` exists: export names the root's weld to the ground so"),
        ));
    }
}

#[cfg(test)]
mod tests;
