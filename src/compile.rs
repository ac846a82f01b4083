//! Files -> [`Model`]: reads a URDF and a muscle file, applies the subject rules, and checks
//! everything that needs both files (links and joints named by paths, muscles that cross no
//! joint), collecting every diagnostic with its file, line and column.

mod geometry;

use std::path::Path as FsPath;

use nalgebra::Vector3;
use sha2::{Digest, Sha256};

use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, Span};
use crate::dynamics::inertia::InertiaProblem;
use crate::dynamics::{
    InertiaPolicy, Tree, TreeElement, TreeError, TreeErrorKind, TreeField, TreeWarning, MAX_MASS,
};
use crate::model::{Coordinate, Model, MuscleUnit, SourceFile};
use crate::muscle::{Muscle, MuscleSettings, PennationModel};
use crate::path::{Condition, Path, PathPoint, TreeTopology};
use crate::spec::muscles::{
    self as muscle_spec, MuscleFile, MuscleSpec, Override, PointSpec, Stage,
};
use crate::spec::params::{parse_override_name, Param, Setting};
use crate::spec::urdf::UrdfIndex;
use crate::spec::urdf_tree::{from_urdf, UrdfOptions};
use crate::spec::{ModelSpec, Sources, UrdfSpec};
use crate::subject::{self, Resolved, ResolvedMuscle, SubjectRequest};

pub use crate::spec::source::{is_content_error, read_text, LoadError, TextSource, MAX_FILE_BYTES};

mod coupling;
use coupling::CouplingSource;
pub use coupling::MimicPolicy;

/// What to build: which subject, which variant, which overrides.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    pub subject: SubjectRequest,
    /// `None` = the file's default variant; `Some("none")` = the file as written.
    pub variant: Option<String>,
    pub overrides: Vec<Override>,
    /// `--balance-inertia`: project inertias that are not physical onto the nearest physical
    /// ones (with a warning) instead of refusing them. The muscle file's `balance_inertia="true"`
    /// turns it on too.
    pub balance_inertia: bool,
    /// `--mimic`: URDF mimic joints as couplings (default) or independent coordinates.
    pub mimic: MimicPolicy,
}

impl LoadOptions {
    /// Parse `name=value` overrides as given on the command line (`--set`: before the subject
    /// rules).
    pub fn with_sets(self, sets: &[String]) -> Result<Self, Diagnostics> {
        self.with_stage_sets(sets, Stage::BeforeRules)
    }

    /// Parse `--set-after name=value` overrides: applied after the subject rules.
    pub fn with_sets_after(self, sets: &[String]) -> Result<Self, Diagnostics> {
        self.with_stage_sets(sets, Stage::AfterRules)
    }

    /// Parse `name=value` overrides of one stage.
    pub fn with_stage_sets(mut self, sets: &[String], stage: Stage) -> Result<Self, Diagnostics> {
        let mut d = Diagnostics::new();
        for s in sets {
            match parse_override(s, stage) {
                Ok(o) => self.overrides.push(o),
                Err(e) => d.push(e),
            }
        }
        if d.has_errors() {
            Err(d)
        } else {
            Ok(self)
        }
    }
}

/// One `--set name=value`.
pub fn parse_set(s: &str) -> Result<Override, Diagnostic> {
    parse_override(s, Stage::BeforeRules)
}

/// One `--set name=value` (`stage` before the rules) or `--set-after name=value`.
pub fn parse_override(s: &str, stage: Stage) -> Result<Override, Diagnostic> {
    let flag = match stage {
        Stage::BeforeRules => "--set",
        Stage::AfterRules => "--set-after",
    };
    let Some((name, value)) = s.split_once('=') else {
        return Err(
            Diagnostic::error("bad-set", None, format!("`{flag} {s}` has no `=`")).with_expected(
                "`name=value`, for example `minimum_activation=0.01` or `soleus.f0=3000`",
            ),
        );
    };
    let target = parse_override_name(name.trim()).map_err(|m| {
        let mut names: Vec<&str> = Setting::names().collect();
        names.extend(Param::names());
        let last = name.rsplit('.').next().unwrap_or(name);
        let mut d = Diagnostic::error("unknown-parameter", None, format!("{flag}: {m}"))
            .with_expected("a setting, a parameter, or `muscle.parameter`");
        if let Some(h) = did_you_mean(last, names.iter().copied()) {
            d = d.with_hint(h);
        }
        d
    })?;
    muscle_spec::check_override_value(&target, value.trim()).map_err(|what| {
        Diagnostic::error(
            "bad-setting",
            None,
            format!("{flag} {name}: `{}` is not valid", value.trim()),
        )
        .with_expected(what)
    })?;
    Ok(Override {
        target,
        value: value.trim().to_string(),
        span: None,
        origin: format!("{flag} {name}"),
        stage,
    })
}

/// Load a model from files. `urdf` = `None` takes the URDF the muscle file names.
pub fn load_files(
    muscles: &FsPath,
    urdf: Option<&FsPath>,
    options: &LoadOptions,
) -> Result<(Model, Diagnostics), LoadError> {
    load_files_from(&Sources::new(), muscles, urdf, options)
}

/// [`load_files`], each file read and parsed once through the command's `sources`.
pub fn load_files_from(
    sources: &Sources,
    muscles: &FsPath,
    urdf: Option<&FsPath>,
    options: &LoadOptions,
) -> Result<(Model, Diagnostics), LoadError> {
    let spec = ModelSpec::read(sources, muscles, urdf)?;
    compile_spec(&spec, options).map_err(LoadError::Invalid)
}

/// The hex SHA-256 of a text.
pub fn sha256_hex(text: &str) -> String {
    let h = Sha256::digest(text.as_bytes());
    h.iter().map(|b| format!("{b:02x}")).collect()
}

/// Compile a URDF and a muscle file for one subject. On success returns the model and its
/// warnings; on failure every diagnostic found (errors and warnings).
pub fn compile(
    urdf: &TextSource,
    muscles: &TextSource,
    options: &LoadOptions,
) -> Result<(Model, Diagnostics), Diagnostics> {
    // Both files are read before giving up, so one run reports the problems of both.
    let spec = ModelSpec::parse(urdf.clone(), muscles.clone())?;
    compile_spec(&spec, options)
}

/// [`compile`] on files parsed once ([`ModelSpec`]): a command that compiles several subjects
/// or variants parses its files once and compiles the spec each time.
pub fn compile_spec(
    spec: &ModelSpec,
    options: &LoadOptions,
) -> Result<(Model, Diagnostics), Diagnostics> {
    let mut d = spec.warnings();
    let file = &spec.muscles.file;
    let resolved = match subject::resolve(
        file,
        &options.subject,
        options.variant.as_deref(),
        &options.overrides,
    ) {
        Ok(r) => r,
        Err(e) => {
            d.extend(e);
            return Err(d);
        }
    };
    let policy = inertia_policy(
        options.balance_inertia || file.balance_inertia.as_ref().is_some_and(|b| b.value),
    );
    let mut sources = coupling::file_sources(&file.couplings);
    sources.extend(coupling_sources(&spec.urdf, options.mimic));
    let tree = match tree_from_spec(
        &spec.urdf,
        &TreeScale {
            length: resolved.subject.length_scale,
            mass: resolved.subject.mass_scale,
        },
        &TreeOptions {
            inertia: policy,
            dependent: &coupling::dependent_names(&sources),
        },
        &mut d,
    ) {
        Some(t) => t,
        None => return Err(d),
    };
    let model = build(
        file,
        (&tree, &sources),
        resolved,
        &spec.urdf.source,
        &spec.muscles.source,
        &mut d,
    );
    match model {
        Some(m) if !d.has_errors() => Ok((m, d)),
        _ => Err(d),
    }
}

fn inertia_policy(balance: bool) -> InertiaPolicy {
    if balance {
        InertiaPolicy::Balance
    } else {
        InertiaPolicy::Refuse
    }
}

/// The subject's scale factors of lengths and masses (1 = as written).
struct TreeScale {
    length: f64,
    mass: f64,
}

/// How to build the tree: the inertia policy and the dependent joints (numbered last).
struct TreeOptions<'a> {
    inertia: InertiaPolicy,
    dependent: &'a [String],
}

/// The couplings the files give (today the URDF's mimic joints under `mimic`).
fn coupling_sources(urdf: &UrdfSpec, mimic: MimicPolicy) -> Vec<CouplingSource> {
    match &urdf.robot {
        Ok(robot) => coupling::mimic_sources(robot, &urdf.index, mimic),
        Err(_) => Vec::new(),
    }
}

/// The independent coordinates of a tree built with `sources`' joints dependent, and the
/// couplings resolved (diagnostics in `d`); `k` is the subject's length scale.
fn coordinates_and_couplings(
    tree: &Tree,
    sources: &[CouplingSource],
    k: f64,
    d: &mut Diagnostics,
) -> (Vec<Coordinate>, Vec<crate::model::Coupling>) {
    let mut coordinates = coordinates_of(tree);
    // The dependent joints are numbered last (a source naming no moving joint took no number).
    let dependent = tree
        .coordinate_names()
        .iter()
        .filter(|n| sources.iter().any(|s| &s.joint == *n))
        .count();
    let nc = tree.nq() - dependent;
    coordinates.truncate(nc);
    let couplings = coupling::resolve(tree, nc, sources, d);
    let couplings = coupling::scaled(couplings, &coordinates, k, d);
    (coordinates, couplings)
}

/// The parsed URDF scaled and built into a tree; `None` with the errors in `d` on failure.
fn tree_from_spec(
    urdf: &UrdfSpec,
    scale: &TreeScale,
    options: &TreeOptions,
    d: &mut Diagnostics,
) -> Option<Tree> {
    let inertia = options.inertia;
    let uspans = &urdf.index;
    let robot = match &urdf.robot {
        Ok(r) => r.clone(),
        Err(e) => {
            d.push(Diagnostic::error(
                "urdf-error",
                Some(uspans.robot.clone()),
                format!("the URDF reader failed: {e}"),
            ));
            return None;
        }
    };
    let robot = scale_robot(robot, scale.length, scale.mass);
    let has_limit = |name: &str| uspans.joint(name).map(|j| j.has_limit).unwrap_or(true);
    let tree = match from_urdf(
        &robot,
        &UrdfOptions {
            has_limit: Some(&has_limit),
            inertia,
            dependent: options.dependent,
        },
    ) {
        Ok(t) => t,
        Err(errors) => {
            for e in errors {
                d.push(tree_diagnostic(&e, uspans));
            }
            return None;
        }
    };
    for w in tree.warnings() {
        match w {
            TreeWarning::MimicIgnored { joint, leader } => d.push(Diagnostic::warning(
                "mimic-joint",
                uspans
                    .joint(joint)
                    .map(|j| j.mimic.clone().unwrap_or(j.element.clone())),
                format!("joint `{joint}` mimics `{leader}`: it loads as an independent coordinate"),
            )),
            TreeWarning::InertiaBalanced {
                link,
                before: [a, b, c],
                after: [x, y, z],
                relative_change,
            } => d.push(Diagnostic::warning(
                "balanced-inertia",
                uspans
                    .link(link)
                    .map(|l| l.inertia.clone().unwrap_or(l.element.clone())),
                format!(
                    "link `{link}`: inertia balanced (principal moments {a:.6e}, {b:.6e}, {c:.6e} \
                     -> {x:.6e}, {y:.6e}, {z:.6e} kg m², principal axes kept): relative change \
                     |dI|/|I| = {relative_change:.3e} (Frobenius norms)"
                ),
            )),
            TreeWarning::InertiaTriangleInequality { link, .. } => d.push(Diagnostic::warning(
                "bad-inertia",
                uspans.link(link).and_then(|l| l.inertia.clone()),
                format!("link `{link}`: inertia kept as written, breaking the triangle inequality"),
            )),
        }
    }
    Some(tree)
}

/// Load a URDF alone (no muscles) as a model with the given gravity (m/s^2), refusing
/// inertias that are not physical beyond round-off.
pub fn compile_urdf(
    urdf: &TextSource,
    gravity: Vector3<f64>,
) -> Result<(Model, Diagnostics), Diagnostics> {
    compile_urdf_with(urdf, gravity, false)
}

/// As [`compile_urdf`]; `balance_inertia` as [`LoadOptions::balance_inertia`].
pub fn compile_urdf_with(
    urdf: &TextSource,
    gravity: Vector3<f64>,
    balance_inertia: bool,
) -> Result<(Model, Diagnostics), Diagnostics> {
    compile_urdf_spec(&UrdfSpec::parse(urdf.clone())?, gravity, balance_inertia)
}

/// [`compile_urdf_with`] on a URDF parsed once (mimic joints coupled).
pub fn compile_urdf_spec(
    urdf: &UrdfSpec,
    gravity: Vector3<f64>,
    balance_inertia: bool,
) -> Result<(Model, Diagnostics), Diagnostics> {
    compile_urdf_mimic(urdf, gravity, balance_inertia, MimicPolicy::Coupled)
}

/// [`compile_urdf_spec`] with the treatment of mimic joints (`--mimic`).
pub fn compile_urdf_mimic(
    urdf: &UrdfSpec,
    gravity: Vector3<f64>,
    balance_inertia: bool,
    mimic: MimicPolicy,
) -> Result<(Model, Diagnostics), Diagnostics> {
    let mut d = urdf.warnings.clone();
    let unscaled = TreeScale {
        length: 1.0,
        mass: 1.0,
    };
    let sources = coupling_sources(urdf, mimic);
    let options = TreeOptions {
        inertia: inertia_policy(balance_inertia),
        dependent: &coupling::dependent_names(&sources),
    };
    let Some(tree) = tree_from_spec(urdf, &unscaled, &options, &mut d) else {
        return Err(d);
    };
    let (coordinates, couplings) = coordinates_and_couplings(&tree, &sources, 1.0, &mut d);
    if d.has_errors() {
        return Err(d);
    }
    let model = Model {
        name: tree
            .bodies()
            .first()
            .map(|b| b.name.clone())
            .unwrap_or_default(),
        coordinates,
        coupling_note: coupling::note(&couplings, true),
        couplings,
        gravity,
        muscles: Vec::new(),
        muscle_groups: Vec::new(),
        subject: model_subject(&crate::subject::Subject {
            age: None,
            sex: None,
            height: None,
            mass: None,
            length_scale: 1.0,
            mass_scale: 1.0,
        }),
        variant: None,
        sources: vec![SourceFile {
            role: "urdf",
            path: urdf.source.name.clone(),
            sha256: sha256_hex(&urdf.source.text),
        }],
        tree,
    };
    Ok((model, d))
}

/// The model-level description of the resolved subject (the model layer imports nothing of
/// the subject rules).
fn model_subject(s: &crate::subject::Subject) -> crate::model::Subject {
    crate::model::Subject {
        age: s.age.clone(),
        sex: s.sex.clone(),
        height: s.height,
        mass: s.mass,
        length_scale: s.length_scale,
        mass_scale: s.mass_scale,
        label: s.label(),
    }
}

/// The coordinates (moving joints) of a tree, in URDF order.
fn coordinates_of(tree: &Tree) -> Vec<Coordinate> {
    let bodies = tree.bodies();
    let mut order: Vec<(usize, usize)> = bodies
        .iter()
        .enumerate()
        .filter_map(|(i, b)| b.coordinate.map(|c| (c, i)))
        .collect();
    order.sort_unstable();
    order
        .into_iter()
        .map(|(_, i)| {
            let b = &bodies[i];
            Coordinate {
                name: b.joint_name.clone(),
                body: i,
                revolute: matches!(b.joint, crate::dynamics::JointKind::Revolute { .. }),
                limits: b.limits,
            }
        })
        .collect()
}

/// The coordinates a muscle's length depends on: its path's tree joints, a dependent joint
/// counted as the coordinate it follows (sorted, each once).
fn muscle_coordinates(path: &Path, nc: usize, couplings: &[crate::model::Coupling]) -> Vec<usize> {
    let mut out: Vec<usize> = path
        .coordinates
        .iter()
        .map(|&j| {
            if j < nc {
                j
            } else {
                couplings
                    .iter()
                    .find(|c| c.joint == j)
                    .map_or(j, |c| c.coordinate)
            }
        })
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// Scale a robot's geometry by `k` and its masses by `ms` (inertia by ms k^2).
pub fn scale_robot(mut robot: urdf_rs::Robot, k: f64, ms: f64) -> urdf_rs::Robot {
    if k == 1.0 && ms == 1.0 {
        return robot;
    }
    for j in &mut robot.joints {
        for x in &mut j.origin.xyz.0 {
            *x *= k;
        }
        if matches!(j.joint_type, urdf_rs::JointType::Prismatic) {
            j.limit.lower *= k;
            j.limit.upper *= k;
        }
    }
    for l in &mut robot.links {
        for x in &mut l.inertial.origin.xyz.0 {
            *x *= k;
        }
        l.inertial.mass.value *= ms;
        let f = ms * k * k;
        let i = &mut l.inertial.inertia;
        for v in [
            &mut i.ixx, &mut i.ixy, &mut i.ixz, &mut i.iyy, &mut i.iyz, &mut i.izz,
        ] {
            *v *= f;
        }
    }
    robot
}

/// A refusal of the tree's rules (`Tree::new`, the one owner of physical validity) at its
/// place in the URDF text, with the code the text pass once gave it.
fn tree_diagnostic(e: &TreeError, idx: &UrdfIndex) -> Diagnostic {
    let span = tree_error_span(e, idx).or(Some(idx.robot.clone()));
    let message = e.to_string();
    match &e.kind {
        TreeErrorKind::Inertia(
            InertiaProblem::NotPositiveSemiDefinite { .. }
            | InertiaProblem::TriangleInequality { .. },
        ) => Diagnostic::error("bad-inertia", span, message)
            .with_expected("principal moments >= 0 that satisfy the triangle inequality")
            .with_hint(
                "`--balance-inertia` (or `balance_inertia=\"true\"` in the muscle file) \
                     projects it onto the nearest physical inertia with the same principal axes, \
                     with a warning giving the change",
            ),
        TreeErrorKind::InvalidMass { mass } if *mass < 0.0 => {
            Diagnostic::error("negative-mass", span, message).with_expected("a mass >= 0 kg")
        }
        TreeErrorKind::MassAboveMaximum { .. } => {
            Diagnostic::error("mass-out-of-range", span, message)
                .with_expected(format!("a mass between 0 and {MAX_MASS:e} kg"))
        }
        TreeErrorKind::InvalidAxis { .. } => Diagnostic::error("zero-axis", span, message)
            .with_expected("a non-zero direction such as `0 0 1`"),
        TreeErrorKind::LimitOrder { .. } => {
            Diagnostic::error("limit-order", span, message).with_expected("lower <= upper")
        }
        _ => Diagnostic::error("bad-tree", span, message),
    }
}

/// Where in the URDF text the field of a tree error is: the attribute value when the text pass
/// recorded it, else the element.
fn tree_error_span(e: &TreeError, idx: &UrdfIndex) -> Option<Span> {
    match &e.element {
        TreeElement::Link(n) => idx.link(n).map(|l| {
            let f = match e.field {
                TreeField::Mass => &l.mass,
                TreeField::Inertia => &l.inertia,
                TreeField::InertialOrigin => &l.inertial_origin,
                _ => &l.name_attr,
            };
            f.clone().unwrap_or(l.element.clone())
        }),
        TreeElement::Joint(n) => idx.joint(n).map(|j| {
            let f = match e.field {
                TreeField::Parent => j.parent.as_ref(),
                TreeField::Child => j.child.as_ref(),
                TreeField::Type => j.joint_type.as_ref(),
                TreeField::Axis => j.axis_xyz.as_ref().or(j.axis.as_ref()),
                TreeField::Limit => j.limit_upper.as_ref().or(j.limit.as_ref()),
                TreeField::Origin => j.origin.as_ref(),
                _ => j.name_attr.as_ref(),
            };
            f.unwrap_or(&j.element).clone()
        }),
        TreeElement::Robot => Some(idx.robot.clone()),
    }
}

/// What a muscle's path points refer to: the URDF's links and moving joints, and the
/// subject's length scale k.
struct PathContext<'a> {
    urdf_name: &'a str,
    link_names: Vec<&'a str>,
    joint_names: Vec<&'a str>,
    /// Each of `joint_names`' URDF limits (rad or m, as compiled): a moving point's functions
    /// take their coordinate clamped to them (`path::AxisFunction::range`).
    joint_limits: Vec<Option<(f64, f64)>>,
    topology: &'a TreeTopology,
    k: f64,
    /// The file's surfaces and each one placed on its link (`None`: unknown link, reported).
    surfaces: &'a [muscle_spec::SurfaceSpec],
    placed: Vec<Option<geometry::PlacedSurface>>,
}

/// One path point on its body, its condition resolved and its distance bounded; `None` (with
/// the diagnostic) for an unknown link or an out-of-range point, and `ok` false also for an
/// unknown joint (the point is still checked further).
fn path_point(
    p: &PointSpec,
    ms: &MuscleSpec,
    cx: &PathContext,
    ok: &mut bool,
    d: &mut Diagnostics,
) -> Option<PathPoint> {
    let Some(body) = cx.link_names.iter().position(|n| *n == p.link.value) else {
        let mut diag = Diagnostic::error(
            "unknown-link",
            Some(p.link.span.clone()),
            format!(
                "muscle `{}` has a point on link `{}`, which {} does not have",
                ms.name.value, p.link.value, cx.urdf_name
            ),
        )
        .with_expected(format!("a link of the URDF ({})", cx.link_names.join(", ")));
        if let Some(h) = did_you_mean(&p.link.value, cx.link_names.iter().copied()) {
            diag = diag.with_hint(h);
        }
        d.push(diag);
        return None;
    };
    if let Some(m) = &p.moving {
        let moving = geometry::moving_point(m, cx, d);
        if moving.is_none() {
            *ok = false;
        }
        return Some(PathPoint {
            body,
            local: Vector3::zeros(),
            condition: None,
            moving: Some(moving?),
        });
    }
    let condition = point_condition(p, cx, ok, d);
    let [x, y, z] = p.xyz.value;
    let local = Vector3::new(x, y, z) * cx.k;
    // A physical bound, not the far-path-point warning's 0.5 m: a point 1e300 m away
    // loaded with a warning and gave a model that cannot run (issue 11).
    let max = crate::limits::MAX_PATH_POINT_DISTANCE_M;
    if !(local.norm() <= max) {
        d.push(
            Diagnostic::error(
                "path-point-out-of-range",
                Some(p.xyz.span.clone()),
                format!(
                    "point of muscle `{}` is {:.3e} m from the origin of link `{}` (more than {max} m)",
                    ms.name.value,
                    local.norm(),
                    p.link.value
                ),
            )
            .with_expected(format!("a point within {max} m of its link's origin, in metres"))
            .with_hint("path points are in the link's frame, in metres: a point in millimetres?"),
        );
        return None;
    }
    Some(PathPoint {
        body,
        local,
        condition,
        moving: None,
    })
}

/// The joint range of a conditional point, its joint resolved (an unknown one is
/// `unknown-joint` and sets `ok` false).
fn point_condition(
    p: &PointSpec,
    cx: &PathContext,
    ok: &mut bool,
    d: &mut Diagnostics,
) -> Option<Condition> {
    match &p.condition {
        None => None,
        Some(c) => match cx.joint_names.iter().position(|x| *x == c.joint.value) {
            Some(ci) => Some(Condition {
                coordinate: ci,
                min: c.min.value,
                max: c.max.value,
            }),
            None => {
                let mut diag = Diagnostic::error(
                    "unknown-joint",
                    Some(c.joint.span.clone()),
                    format!(
                        "conditional point names joint `{}`, which is not a moving joint of {}",
                        c.joint.value, cx.urdf_name
                    ),
                )
                .with_expected(format!(
                    "a revolute, continuous or prismatic joint ({})",
                    cx.joint_names.join(", ")
                ));
                if let Some(h) = did_you_mean(&c.joint.value, cx.joint_names.iter().copied()) {
                    diag = diag.with_hint(h);
                }
                d.push(diag);
                *ok = false;
                None
            }
        },
    }
}

/// A muscle's path over the tree: its points ([`path_point`]), on at least two links, across
/// at least one moving joint; `None` with the diagnostics otherwise.
fn muscle_path(ms: &MuscleSpec, cx: &PathContext, d: &mut Diagnostics) -> Option<Path> {
    let mut ok = true;
    let points: Vec<PathPoint> = ms
        .points
        .iter()
        .filter_map(|p| path_point(p, ms, cx, &mut ok, d))
        .collect();
    if !ok || points.len() != ms.points.len() {
        return None;
    }
    if points.len() >= 2 && points.iter().all(|p| p.body == points[0].body) {
        d.push(
            Diagnostic::error(
                "single-link-path",
                Some(ms.span.clone()),
                format!(
                    "every point of muscle `{}` is on link `{}`",
                    ms.name.value, cx.link_names[points[0].body]
                ),
            )
            .with_expected("points on at least two links, across a joint"),
        );
        return None;
    }
    let wraps = geometry::link_wraps(ms, cx.surfaces, &cx.placed, d)?;
    let path = Path::with_wraps(points, wraps, cx.topology);
    if path.coordinates.is_empty() {
        d.push(
            Diagnostic::error(
                "crosses-no-joint",
                Some(ms.span.clone()),
                format!(
                    "muscle `{}` crosses no moving joint: its length never changes",
                    ms.name.value
                ),
            )
            .with_expected("a path across at least one revolute, continuous or prismatic joint"),
        );
        return None;
    }
    Some(path)
}

/// A muscle's compiled unit: its resolved parameters checked (the pennation against the
/// constant-thickness maximum, in degrees at the attribute; every range of [`Muscle::check`])
/// and built; `None` with the diagnostics otherwise.
fn muscle_unit(
    ms: &MuscleSpec,
    rm: &ResolvedMuscle,
    (path, coordinates): (Path, Vec<usize>),
    settings: &MuscleSettings,
    d: &mut Diagnostics,
) -> Option<MuscleUnit> {
    let params = rm.params.to_params();
    // Constant thickness needs the pennation below its maximum: say it in the file's
    // degrees, at the attribute (Muscle::new would say it in radians, at the muscle).
    let max_deg = settings.maximum_pennation.to_degrees();
    let pennation_deg = rm.params.pennation_deg;
    if settings.pennation_model == PennationModel::ConstantThickness && pennation_deg >= max_deg {
        let span = ms
            .params
            .get(&Param::PennationDeg)
            .map(|p| p.span.clone())
            .unwrap_or_else(|| ms.span.clone());
        d.push(
            Diagnostic::error(
                "out-of-range",
                Some(span),
                format!(
                    "muscle `{}`: `pennation_deg` = {pennation_deg} is above the maximum \
                     pennation {max_deg:.4} deg of the constant-thickness model (after the \
                     subject rules and overrides)",
                    ms.name.value
                ),
            )
            .with_expected(format!("`pennation_deg` below {max_deg:.4}"))
            .with_hint(
                "lower it, raise `maximum_pennation_deg`, or use \
                 pennation_model=\"fixed_angle\"",
            ),
        );
        return None;
    }
    // Every range was checked at its attribute; what is left is what depends on several
    // values after the rules (fv_extrapolation_threshold above 1/flen): all of it is said.
    let errors = Muscle::check(&ms.name.value, &params, settings);
    for e in &errors {
        d.push(Diagnostic::error(
            "bad-muscle",
            Some(ms.span.clone()),
            format!("{e} (after the subject rules and overrides)"),
        ));
    }
    if !errors.is_empty() {
        return None;
    }
    match Muscle::new(ms.name.value.clone(), params, settings.clone()) {
        Ok(muscle) => Some(MuscleUnit {
            muscle,
            path,
            coordinates,
            acknowledged: ms.acknowledge.clone(),
        }),
        Err(e) => {
            d.push(Diagnostic::error(
                "bad-muscle",
                Some(ms.span.clone()),
                format!("{e} (after the subject rules and overrides)"),
            ));
            None
        }
    }
}

/// The file's muscle groups as indices of the compiled muscles (the reader checked every
/// member name).
fn muscle_groups(spec: &MuscleFile, units: &[MuscleUnit]) -> Vec<crate::model::MuscleGroup> {
    spec.groups
        .iter()
        .map(|g| crate::model::MuscleGroup {
            name: g.name.value.clone(),
            muscles: g
                .muscles
                .iter()
                .filter_map(|m| units.iter().position(|u| u.muscle.name == m.value))
                .collect(),
        })
        .collect()
}

fn build(
    spec: &MuscleFile,
    (tree, sources): (&Tree, &[CouplingSource]),
    resolved: Resolved,
    urdf: &TextSource,
    muscles: &TextSource,
    d: &mut Diagnostics,
) -> Option<Model> {
    let topology = TreeTopology::new(tree);
    let bodies = tree.bodies();
    let k = resolved.subject.length_scale;
    let (coordinates, couplings) = coordinates_and_couplings(tree, sources, k, d);
    let link_names: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
    // Every moving joint, dependent ones too (a conditional point may name one).
    let joint_names: Vec<&str> = tree.coordinate_names().iter().map(|n| n.as_str()).collect();
    let joint_limits: Vec<Option<(f64, f64)>> = (0..joint_names.len())
        .map(|j| {
            bodies
                .iter()
                .find(|b| b.coordinate == Some(j))
                .and_then(|b| b.limits)
        })
        .collect();

    let mut cx = PathContext {
        urdf_name: &urdf.name,
        link_names,
        joint_names,
        joint_limits,
        topology: &topology,
        k,
        surfaces: &spec.surfaces,
        placed: Vec::new(),
    };
    cx.placed = geometry::place_surfaces(&spec.surfaces, &cx, d);
    let mut units = Vec::new();
    for (ms, rm) in spec.muscles.iter().zip(&resolved.muscles) {
        let Some(path) = muscle_path(ms, &cx, d) else {
            continue;
        };
        let coords = muscle_coordinates(&path, coordinates.len(), &couplings);
        units.extend(muscle_unit(
            ms,
            rm,
            (path, coords),
            &rm.settings.to_settings(),
            d,
        ));
    }
    for n in &resolved.notes {
        d.push(Diagnostic::warning("override-replaced", None, n.clone()));
    }
    let gravity = spec
        .gravity
        .as_ref()
        .map(|g| Vector3::new(g.value[0], g.value[1], g.value[2]))
        .unwrap_or(Vector3::new(0.0, 0.0, -9.81));
    let muscle_groups = muscle_groups(spec, &units);
    Some(Model {
        name: spec.name.clone().unwrap_or_else(|| "model".into()),
        tree: tree.clone(),
        coordinates,
        coupling_note: coupling::note(&couplings, false),
        couplings,
        gravity,
        muscles: units,
        muscle_groups,
        subject: model_subject(&resolved.subject),
        variant: resolved.variant,
        sources: vec![
            SourceFile {
                role: "urdf",
                path: urdf.name.clone(),
                sha256: sha256_hex(&urdf.text),
            },
            SourceFile {
                role: "muscles",
                path: muscles.name.clone(),
                sha256: sha256_hex(&muscles.text),
            },
        ],
    })
}
