//! Semantic checks of a compiled model: the warnings a modeller needs beyond what the loader
//! rejects, each computed over the range of every joint a muscle crosses, and the comparison of
//! a model's moment arms with a published moment-arm table.
//!
//! The checks sample the Thelen (2003) musculotendon model (Appendix, Eqs. 3-5 and the static
//! fiber-tendon equilibrium of [`crate::muscle::equilibrium`]) on the paths of
//! [`crate::path`]; they implement no new equation.
//!
//! # Ranges
//! [`Ranges::from_protocols`] takes, for each coordinate, the union of every value the protocols
//! use: test angles (0 when a test gives none, as the protocol runner does), the `from`/`to`
//! of torque-angle, isokinetic and power windows, and the holds. A coordinate the protocols do
//! not use stays at 0 clamped into its URDF limits. [`Ranges::from_limits`] sweeps every
//! coordinate over its URDF limits (unlimited: [-pi, pi] rad, or [-1, 1] m for prismatic) with
//! the other coordinates at 0 clamped into their limits. A coordinate is sampled in steps of
//! [`REVOLUTE_STEP`] (1 deg) or [`PRISMATIC_STEP`] (1 mm), both ends included, while every
//! other coordinate is held at the posture.
//!
//! # Warnings (stable codes)
//!
//! | code | condition at a sample |
//! |---|---|
//! | `tendon-slack` | at rest (a = minimum activation, static equilibrium) the tendon strain is <= 0: the tendon carries no force (L^MT shorter than L_s^T plus the shortest fiber along the tendon) |
//! | `fiber-length-range` | L^M / L0 at rest or at full activation (a = 1) outside [0.5, 1.5], at samples where that state's tendon is taut (one warning per state) |
//! | `moment-arm-sign` | the moment arm is above +1e-6 m at some samples and below -1e-6 m at others |
//! | `large-moment-arm` | the moment arm's magnitude exceeds 0.15 m (revolute coordinates only) |
//! | `far-path-point` | a path point is more than 0.5 m from its link's origin (as scaled for the subject) |
//! | `no-equilibrium` | [`crate::muscle::equilibrium`] fails at rest or at full activation |
//! | `quadrant-jump` | a wrap over a surface with a half-space quadrant switches between two samples and the length jumps by more than 1e-6 m there ([`quadrant`]; at the `<wrap>`) |
//! | `checks-incomplete` | (once per model, no place) the sweeps beyond [`CHECK_BUDGET`] were skipped |
//!
//! One warning per muscle, coordinate and code (per state for the fiber-length and equilibrium
//! warnings), at the `<muscle>` element (the `<point>` for far points), naming the intervals of
//! the coordinate where it happens (degrees for revolute coordinates) and the extreme value.
//! A code listed in the muscle's `acknowledge` attribute gives an acknowledged warning.
//!
//! | symbol | Rust | unit |
//! |---|---|---|
//! | L^MT | `lmt` | m |
//! | L_s^T | `tendon_slack` | m |
//! | L^M / L0 | `fiber_rest`, `fiber_active` | - |
//! | r_j = -dL^MT/dq_j | `arm` | m (1 for prismatic) |
//!
//! Departure: a slack tendon leaves the fiber at its minimum length in the static equilibrium
//! (the fiber length is then not determined by the path), so such samples are reported once as
//! `tendon-slack` and left out of `fiber-length-range`.

use std::collections::BTreeMap;

mod quadrant;

use crate::diagnostics::{Diagnostic, Diagnostics, Span};
use crate::model::{fwd_position, Data, Model, MuscleUnit, StageError};
use crate::muscle::{equilibrium, evaluate, MuscleError};
use crate::spec::muscles::{MuscleFile, MuscleSpec};
use crate::spec::protocols::{ProtocolFile, ProtocolKind};

/// Sampling step of a revolute coordinate, rad (1 deg).
pub const REVOLUTE_STEP: f64 = std::f64::consts::PI / 180.0;
/// Sampling step of a prismatic coordinate, m.
pub const PRISMATIC_STEP: f64 = 1e-3;
/// Most samples per coordinate (a wider range is sampled more coarsely).
pub const MAX_SAMPLES: usize = 10_001;
/// Normalised fiber lengths (L0) outside which `fiber-length-range` warns.
pub const FIBER_LENGTH_BOUNDS: (f64, f64) = (0.5, 1.5);
/// Moment-arm magnitude (m) above which `large-moment-arm` warns.
pub const LARGE_MOMENT_ARM: f64 = 0.15;
/// Distance (m) of a path point from its link's origin above which `far-path-point` warns.
pub const FAR_POINT: f64 = 0.5;
/// Moment arms (m) smaller than this in magnitude have no sign for `moment-arm-sign`.
pub const SIGN_THRESHOLD: f64 = 1e-6;
/// Work budget of [`semantic_warnings`], in body and path-term evaluations. A sample of one
/// coordinate costs the tree's bodies (kinematics) plus the path's coordinates plus
/// [`EQUILIBRIUM_COST`]; sweeping every coordinate a muscle crosses is quadratic in a long
/// chain (a 1000-joint chain crossed by one muscle took 45 s, issue 11), so beyond the budget
/// the remaining (muscle, coordinate) sweeps are skipped and one `checks-incomplete` warning
/// says how many. The shipped models use under 1 % of it.
pub const CHECK_BUDGET: usize = 5_000_000;
/// The two static equilibria of one sample, in the units of [`CHECK_BUDGET`].
pub const EQUILIBRIUM_COST: usize = 50;

/// Where the ranges of the checks came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RangeSource {
    /// The URDF joint limits.
    Limits,
    /// The angles a protocol file uses.
    Protocols,
}

/// What [`Ranges::from_protocols`] reads of a protocol file resolved against the model (the
/// protocol layer's `Study` gives it; the checks do not depend on the protocols).
pub struct ProtocolAngles<'a> {
    pub file: &'a ProtocolFile,
    /// (coordinate, value) of every hold, rad or m.
    pub holds: &'a [(usize, f64)],
    /// (name, coordinate) of every tested direction.
    pub directions: Vec<(&'a str, usize)>,
}

/// The range (rad or m) of every coordinate that the checks sample, and the posture of the
/// coordinates not being swept.
#[derive(Clone, Debug, PartialEq)]
pub struct Ranges {
    /// (lower, upper) per coordinate, in model order; lower <= upper.
    pub ranges: Vec<(f64, f64)>,
    /// Value of each coordinate while another one is swept.
    pub posture: Vec<f64>,
    pub source: RangeSource,
}

fn limits_of(model: &Model, c: usize) -> (f64, f64) {
    let co = &model.coordinates[c];
    match co.limits {
        Some((lo, hi)) if lo <= hi => (lo, hi),
        _ if co.revolute => (-std::f64::consts::PI, std::f64::consts::PI),
        _ => (-1.0, 1.0),
    }
}

fn rest_posture(model: &Model) -> Vec<f64> {
    (0..model.nq())
        .map(|c| {
            let (lo, hi) = limits_of(model, c);
            0.0f64.clamp(lo, hi)
        })
        .collect()
}

impl Ranges {
    /// Every coordinate over its URDF limits ([-pi, pi] rad or [-1, 1] m when unlimited), the
    /// others at 0 clamped into their limits.
    pub fn from_limits(model: &Model) -> Ranges {
        Ranges {
            ranges: (0..model.nq()).map(|c| limits_of(model, c)).collect(),
            posture: rest_posture(model),
            source: RangeSource::Limits,
        }
    }

    /// The union of the values every protocol of `study` gives each coordinate (see the module
    /// doc); coordinates the protocols leave alone stay at 0 clamped into their limits.
    pub fn from_protocols(model: &Model, study: &ProtocolAngles) -> Ranges {
        let nq = model.nq();
        let mut span: Vec<Option<(f64, f64)>> = vec![None; nq];
        let mut add = |c: usize, a: f64, b: f64| {
            if c >= nq || !a.is_finite() || !b.is_finite() {
                return;
            }
            let (lo, hi) = (a.min(b), a.max(b));
            span[c] = Some(match span[c] {
                Some((l, h)) => (l.min(lo), h.max(hi)),
                None => (lo, hi),
            });
        };
        for (c, v) in study.holds {
            add(*c, *v, *v);
        }
        for p in &study.file.protocols {
            for t in p.tests() {
                let Some(&(_, c)) = study
                    .directions
                    .iter()
                    .find(|(name, _)| *name == t.direction.value)
                else {
                    continue;
                };
                match p.kind() {
                    ProtocolKind::Twitch | ProtocolKind::RapidIsometric => {
                        let a = t.angle.as_ref().map(|a| a.value).unwrap_or(0.0);
                        add(c, a, a);
                    }
                    ProtocolKind::TorqueAngle | ProtocolKind::Isokinetic => {
                        if let Some(r) = p.range() {
                            add(c, r.from, r.to);
                        }
                        if let Some(pw) = p.power() {
                            add(c, pw.from, pw.to);
                        }
                    }
                }
            }
        }
        let rest = rest_posture(model);
        let mut ranges = Vec::with_capacity(nq);
        let mut posture = Vec::with_capacity(nq);
        for c in 0..nq {
            match span[c] {
                Some((lo, hi)) => {
                    ranges.push((lo, hi));
                    // A held coordinate sits at its hold; a swept one at 0 inside its range.
                    posture.push(0.0f64.clamp(lo, hi));
                }
                None => {
                    ranges.push((rest[c], rest[c]));
                    posture.push(rest[c]);
                }
            }
        }
        Ranges {
            ranges,
            posture,
            source: RangeSource::Protocols,
        }
    }

    /// The sampled values of coordinate `c`: from the lower to the upper end in steps of 1 deg
    /// (revolute) or 1 mm (prismatic), both ends included, at most [`MAX_SAMPLES`].
    pub fn samples(&self, model: &Model, c: usize) -> Vec<f64> {
        let Some(&(lo, hi)) = self.ranges.get(c) else {
            return Vec::new();
        };
        let step = if model.coordinates[c].revolute {
            REVOLUTE_STEP
        } else {
            PRISMATIC_STEP
        };
        // A range of a whole number of steps (up to rounding) gets exactly that many.
        let n = (((hi - lo) / step - 1e-6).ceil().max(0.0) as usize).min(MAX_SAMPLES - 1);
        if n == 0 {
            return vec![lo];
        }
        let h = (hi - lo) / n as f64;
        (0..=n).map(|i| lo + h * i as f64).collect()
    }
}

/// A muscle in static equilibrium at one activation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticState {
    /// L^M / L0.
    pub fiber_length: f64,
    /// Tendon force, N.
    pub tendon_force: f64,
    /// Tendon strain (<= 0: slack).
    pub tendon_strain: f64,
    pub tendon_slack: bool,
}

/// The static fiber-tendon equilibrium of `unit` at activation `a` and musculotendon length
/// `lmt` (m); errors are the equilibrium solver's.
pub fn static_state(unit: &MuscleUnit, a: f64, lmt: f64) -> Result<StaticState, MuscleError> {
    let m = &unit.muscle;
    let lm = equilibrium(m, a, lmt)?;
    let e = evaluate(m, a, lm, lmt, 0.0);
    Ok(StaticState {
        fiber_length: e.normalized_fiber_length,
        tendon_force: e.tendon_force,
        tendon_strain: e.tendon_strain,
        tendon_slack: e.tendon_slack,
    })
}

/// One muscle at one posture.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleSample {
    /// Musculotendon length L^MT, m.
    pub lmt: f64,
    /// Moment arm about every coordinate (m, or 1 for prismatic; 0 for those not crossed).
    pub arms: Vec<f64>,
    /// Static equilibrium at the minimum activation.
    pub rest: Result<StaticState, MuscleError>,
    /// Static equilibrium at a = 1.
    pub active: Result<StaticState, MuscleError>,
}

impl MuscleSample {
    /// Maximum isometric moment about coordinate `c` (N m, or N for prismatic): the moment
    /// arm times the tendon force at full activation; NaN without an equilibrium.
    pub fn max_isometric_moment(&self, c: usize) -> f64 {
        match &self.active {
            Ok(s) => self.arms.get(c).copied().unwrap_or(f64::NAN) * s.tendon_force,
            Err(_) => f64::NAN,
        }
    }
}

/// Every muscle of `model` at the coordinates `q` (rad or m, model order), after the
/// position stage. Errors: the position stage's (a `q` of the wrong length or not finite, a
/// non-finite path length).
pub fn sample_muscles(
    model: &Model,
    data: &mut Data,
    q: &[f64],
) -> Result<Vec<MuscleSample>, StageError> {
    fwd_position(model, q, data)?;
    Ok(model
        .muscles
        .iter()
        .enumerate()
        .map(|(m, u)| {
            let lmt = data.length(m);
            MuscleSample {
                lmt,
                arms: data.arms(m).to_vec(),
                rest: static_state(u, u.muscle.settings().minimum_activation, lmt),
                active: static_state(u, 1.0, lmt),
            }
        })
        .collect())
}

/// A coordinate value for messages: degrees for revolute coordinates, m otherwise.
pub fn format_coordinate(revolute: bool, v: f64) -> String {
    if revolute {
        let d = v.to_degrees();
        let r = (d * 10.0).round() / 10.0;
        if r == r.trunc() {
            format!("{} deg", r as i64)
        } else {
            format!("{r:.1} deg")
        }
    } else {
        format!("{v:.3} m")
    }
}

/// "from A to B, at C" for the runs of samples where `flag` holds.
fn intervals(revolute: bool, xs: &[f64], flag: &[bool]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < xs.len() {
        if !flag[i] {
            i += 1;
            continue;
        }
        let start = i;
        while i + 1 < xs.len() && flag[i + 1] {
            i += 1;
        }
        if start == i {
            parts.push(format!("at {}", format_coordinate(revolute, xs[i])));
        } else {
            parts.push(format!(
                "from {} to {}",
                format_coordinate(revolute, xs[start]),
                format_coordinate(revolute, xs[i])
            ));
        }
        i += 1;
    }
    parts.join(", ")
}

/// Index of the extreme (by `key`, largest first) among the flagged samples.
fn extreme(flag: &[bool], key: impl Fn(usize) -> f64) -> Option<usize> {
    (0..flag.len())
        .filter(|i| flag[*i])
        .max_by(|a, b| key(*a).total_cmp(&key(*b)))
}

struct Emitter<'a> {
    out: &'a mut Diagnostics,
    acknowledged: &'a [String],
    span: Option<Span>,
}

impl Emitter<'_> {
    fn warn(&mut self, code: &'static str, message: String, hint: &str, span: Option<Span>) {
        let mut d =
            Diagnostic::warning(code, span.or_else(|| self.span.clone()), message).with_hint(hint);
        d.acknowledged = self.acknowledged.iter().any(|a| a == code);
        self.out.push(d);
    }
}

/// The samples of one muscle over one coordinate: the coordinate values, the moment arm about
/// it, and the static equilibria at rest and at full activation.
struct Sweep {
    xs: Vec<f64>,
    arm: Vec<f64>,
    rest: Vec<Result<StaticState, MuscleError>>,
    active: Vec<Result<StaticState, MuscleError>>,
}

/// What every warning of one sweep names: the muscle, the coordinate and its kind.
struct Sweeping<'a> {
    name: &'a str,
    joint: &'a str,
    revolute: bool,
    sweep: Sweep,
}

impl Sweeping<'_> {
    fn at(&self, i: usize) -> String {
        format_coordinate(self.revolute, self.sweep.xs[i])
    }

    fn over(&self, flag: &[bool]) -> String {
        intervals(self.revolute, &self.sweep.xs, flag)
    }
}

/// Muscle `m` sampled over coordinate `c` (the others at the posture). Errors: the position
/// stage's at the sample (coordinate value) where it failed.
fn sweep(
    model: &Model,
    data: &mut Data,
    m: usize,
    c: usize,
    ranges: &Ranges,
) -> Result<Sweep, (f64, StageError)> {
    let unit = &model.muscles[m];
    let a_rest = unit.muscle.settings().minimum_activation;
    let xs = ranges.samples(model, c);
    let mut q = ranges.posture.clone();
    let mut sw = Sweep {
        arm: Vec::with_capacity(xs.len()),
        rest: Vec::with_capacity(xs.len()),
        active: Vec::with_capacity(xs.len()),
        xs: Vec::new(),
    };
    for &x in &xs {
        q[c] = x;
        fwd_position(model, &q, data).map_err(|e| (x, e))?;
        let lmt = data.length(m);
        sw.arm.push(data.arm(m, c));
        sw.rest.push(static_state(unit, a_rest, lmt));
        sw.active.push(static_state(unit, 1.0, lmt));
    }
    sw.xs = xs;
    Ok(sw)
}

/// `far-path-point`: every point of `unit` farther than [`FAR_POINT`] from its link's origin.
fn warn_far_points(model: &Model, unit: &MuscleUnit, spec: Option<&MuscleSpec>, em: &mut Emitter) {
    let name = &unit.muscle.name;
    let bodies = model.tree.bodies();
    for (k, p) in unit.path.points.iter().enumerate() {
        let dist = p.local.norm();
        if dist > FAR_POINT {
            let link = bodies.get(p.body).map(|b| b.name.as_str()).unwrap_or("?");
            let span = spec.and_then(|s| s.points.get(k)).map(|p| p.span.clone());
            em.warn(
                "far-path-point",
                format!(
                    "point {} of muscle `{name}` is {dist:.3} m from the origin of link `{link}` (more than {FAR_POINT} m)",
                    k + 1
                ),
                "path points are in the link's frame, in metres: a point in millimetres or in another link's frame?",
                span,
            );
        }
    }
}

/// How deep `p` (world, m) is inside wrap `w`'s surface at the current poses (m, > 0 inside),
/// `None` when outside or for a surface without a depth rule here (torus; an ellipsoid's depth is measured along the ray from its centre).
fn depth_inside(data: &Data, w: &crate::path::LinkWrap, p: &nalgebra::Vector3<f64>) -> Option<f64> {
    use crate::geometry::wrap::Surface;
    let f = &data.kinematics().world[w.body];
    let local = f.rotation.transpose() * (p - f.translation);
    let x = w
        .pose
        .inverse_transform_point(&nalgebra::Point3::from(local))
        .coords;
    let depth = match w.surface {
        Surface::Cylinder(c) if x.z.abs() <= c.length / 2.0 => c.radius - x.xy().norm(),
        Surface::Sphere(s) => s.radius - x.norm(),
        Surface::Ellipsoid(e) if x.component_div(&e.radii).norm() < 1.0 => {
            // Along the ray from the centre: the scale to the surface (an upper bound of the
            // distance to it, exact on a sphere).
            x.norm() * (1.0 / x.component_div(&e.radii).norm() - 1.0)
        }
        _ => return None,
    };
    (depth > 0.0).then_some(depth)
}

/// `inside-surface`: the origin or insertion inside a surface the muscle wraps over, at the
/// rest posture (with the depth); `wrap-never-engages`: a path wrap whose surface the path
/// never touches over the sampled range of any coordinate it crosses.
fn warn_wraps(
    model: &Model,
    data: &mut Data,
    m: usize,
    ranges: &Ranges,
    spec: Option<&MuscleSpec>,
    em: &mut Emitter,
) {
    let unit = &model.muscles[m];
    let wraps = &unit.path.wraps;
    if wraps.is_empty() {
        return;
    }
    let name = &unit.muscle.name;
    let span_of = |k: usize| spec.and_then(|s| s.wraps.get(k)).map(|w| w.span.clone());
    let mut engaged = vec![false; wraps.len()];
    let mut q = ranges.posture.clone();
    if fwd_position(model, &q, data).is_ok() {
        if let Some(d) = unit
            .path
            .drawn(data.kinematics(), data.joint_positions(&q), 1)
        {
            let ends = [
                ("origin", d.path.points.first()),
                ("insertion", d.path.points.last()),
            ];
            for (k, w) in wraps.iter().enumerate() {
                for (which, p) in ends {
                    if let Some(depth) = p.and_then(|p| depth_inside(data, w, p)) {
                        em.warn(
                            "inside-surface",
                            format!(
                                "the {which} of muscle `{name}` is {:.1} mm inside surface `{}` at the rest posture: that segment stays straight there",
                                depth * 1e3,
                                w.name
                            ),
                            "a path point inside a surface is not wrapped (OpenSim does the same): move the point or the surface",
                            span_of(k),
                        );
                    }
                }
            }
        }
    }
    for &c in &unit.coordinates {
        for x in ranges.samples(model, c) {
            q.clone_from(&ranges.posture);
            q[c] = x;
            if fwd_position(model, &q, data).is_err() {
                continue;
            }
            if let Some(d) = unit
                .path
                .drawn(data.kinematics(), data.joint_positions(&q), 1)
            {
                for w in d.path.wrap_of.iter().flatten() {
                    engaged[*w] = true;
                }
            }
        }
    }
    for (k, w) in wraps.iter().enumerate() {
        if !engaged[k] {
            em.warn(
                "wrap-never-engages",
                format!(
                    "muscle `{name}` never touches surface `{}` over the checked range of its coordinates",
                    w.name
                ),
                "check the surface's place, size and quadrant, or remove the `<wrap>`",
                span_of(k),
            );
        }
    }
}

/// `tendon-slack`: the samples where the tendon is slack at rest (tendon slack length `ls`, m).
fn warn_tendon_slack(s: &Sweeping, ls: f64, em: &mut Emitter) {
    let (name, joint, rest) = (s.name, s.joint, &s.sweep.rest);
    let slack: Vec<bool> = rest
        .iter()
        .map(|r| matches!(r, Ok(s) if s.tendon_slack))
        .collect();
    let Some(i) = extreme(&slack, |i| match &rest[i] {
        Ok(s) => -s.tendon_strain,
        Err(_) => f64::NEG_INFINITY,
    }) else {
        return;
    };
    let by = match &rest[i] {
        Ok(s) => -s.tendon_strain * ls,
        Err(_) => f64::NAN,
    };
    em.warn(
        "tendon-slack",
        format!(
            "the tendon of muscle `{name}` is slack at rest over {joint} {} (the musculotendon unit is shorter than the tendon slack length {ls:.4} m plus the shortest fiber; most slack by {:.1} mm at {})",
            s.over(&slack),
            by * 1e3,
            s.at(i)
        ),
        "a slack tendon carries no force, so the muscle gives no moment there; check the tendon slack length and the path (it may be right for the model)",
        None,
    );
}

/// `fiber-length-range`: the fiber at rest and at full activation outside
/// [`FIBER_LENGTH_BOUNDS`] where the tendon is taut.
fn warn_fiber_length(s: &Sweeping, em: &mut Emitter) {
    let (name, joint, n) = (s.name, s.joint, s.sweep.xs.len());
    let (fmin, fmax) = FIBER_LENGTH_BOUNDS;
    for (label, states) in [
        ("at rest", &s.sweep.rest),
        ("at full activation", &s.sweep.active),
    ] {
        let len = |i: usize| match &states[i] {
            Ok(s) if !s.tendon_slack => Some(s.fiber_length),
            _ => None,
        };
        let out_of: Vec<bool> = (0..n)
            .map(|i| len(i).is_some_and(|l| !(fmin..=fmax).contains(&l)))
            .collect();
        if let Some(i) = extreme(&out_of, |i| {
            len(i).map(|l| (l - 1.0).abs()).unwrap_or(f64::NEG_INFINITY)
        }) {
            let l = len(i).unwrap_or(f64::NAN);
            em.warn(
                "fiber-length-range",
                format!(
                    "the fiber of muscle `{name}` {label} is outside [{fmin}, {fmax}] L0 over {joint} {} (extreme {l:.3} L0 at {})",
                    s.over(&out_of),
                    s.at(i)
                ),
                "the fiber works far from its optimal length: check L0, the tendon slack length and the path",
                None,
            );
        }
    }
}

/// `moment-arm-sign` and (revolute coordinates) `large-moment-arm`.
fn warn_moment_arms(s: &Sweeping, em: &mut Emitter) {
    let (name, joint, arm) = (s.name, s.joint, &s.sweep.arm);
    let pos: Vec<bool> = arm.iter().map(|r| *r > SIGN_THRESHOLD).collect();
    let neg: Vec<bool> = arm.iter().map(|r| *r < -SIGN_THRESHOLD).collect();
    if pos.iter().any(|b| *b) && neg.iter().any(|b| *b) {
        let imax = extreme(&pos, |i| arm[i]).unwrap_or(0);
        let imin = extreme(&neg, |i| -arm[i]).unwrap_or(0);
        em.warn(
            "moment-arm-sign",
            format!(
                "the moment arm of muscle `{name}` about {joint} changes sign: positive {}, negative {} (from {:.4} m at {} to {:.4} m at {})",
                s.over(&pos),
                s.over(&neg),
                arm[imin],
                s.at(imin),
                arm[imax],
                s.at(imax)
            ),
            "sometimes right (a path crossing the joint axis), often a misplaced path point",
            None,
        );
    }
    if !s.revolute {
        return;
    }
    let big: Vec<bool> = arm.iter().map(|r| r.abs() > LARGE_MOMENT_ARM).collect();
    if let Some(i) = extreme(&big, |i| arm[i].abs()) {
        em.warn(
            "large-moment-arm",
            format!(
                "the moment arm of muscle `{name}` about {joint} is larger than {LARGE_MOMENT_ARM} m {} (extreme {:.4} m at {})",
                s.over(&big),
                arm[i],
                s.at(i)
            ),
            "no muscle of the human body has a moment arm this large: a misplaced path point, or a point in millimetres?",
            None,
        );
    }
}

/// `no-equilibrium`: the samples without a static equilibrium at rest or at full activation.
fn warn_equilibrium(s: &Sweeping, em: &mut Emitter) {
    let (name, joint) = (s.name, s.joint);
    for (label, states) in [
        ("at rest", &s.sweep.rest),
        ("at full activation", &s.sweep.active),
    ] {
        let failed: Vec<bool> = states.iter().map(|s| s.is_err()).collect();
        if let Some(i) = failed.iter().position(|b| *b) {
            let why = match &states[i] {
                Err(e) => e.to_string(),
                Ok(_) => String::new(),
            };
            em.warn(
                "no-equilibrium",
                format!(
                    "muscle `{name}` has no static fiber-tendon equilibrium {label} over {joint} {} (first at {}: {why})",
                    s.over(&failed),
                    s.at(i)
                ),
                "the muscle cannot start at rest there: check its parameters",
                None,
            );
        }
    }
}

/// `checks-incomplete` for a sweep the position stage stopped (at coordinate value `x`).
fn stopped_sweep(name: &str, co: &crate::model::Coordinate, x: f64, e: &StageError) -> Diagnostic {
    Diagnostic::warning(
        "checks-incomplete",
        None,
        format!(
            "the semantic checks of muscle `{name}` over {} stopped at {}: {e}",
            co.name,
            format_coordinate(co.revolute, x)
        ),
    )
    .with_hint(
        "the model's kinematics or this path fail there: check the joint and the path points",
    )
}

/// The semantic warnings of `model` (compiled from `file`) over `ranges`: see the module doc
/// for the codes and what each means. Muscles are matched to the file's `<muscle>` elements by
/// name for positions. Never fails: a sweep whose position stage fails stops there with a
/// `checks-incomplete` warning naming the muscle, the coordinate, the value and the reason.
pub fn semantic_warnings(model: &Model, file: &MuscleFile, ranges: &Ranges) -> Diagnostics {
    let mut out = Diagnostics::new();
    let nq = model.nq();
    if ranges.ranges.len() != nq || ranges.posture.len() != nq {
        return out;
    }
    let mut data = Data::new(model);
    let bodies = model.tree.bodies().len();
    let (mut spent, mut swept, mut skipped) = (0usize, 0usize, 0usize);
    for (m, unit) in model.muscles.iter().enumerate() {
        let name = &unit.muscle.name;
        let spec = file.muscles.iter().find(|s| &s.name.value == name);
        let mut em = Emitter {
            out: &mut out,
            acknowledged: &unit.acknowledged,
            span: spec.map(|s| s.span.clone()),
        };
        warn_far_points(model, unit, spec, &mut em);
        warn_wraps(model, &mut data, m, ranges, spec, &mut em);
        quadrant::warn_quadrant_jumps(model, &mut data, m, ranges, spec, &mut em);
        let ls = unit.muscle.params().tendon_slack;
        for &c in &unit.coordinates {
            let co = &model.coordinates[c];
            let cost = ranges
                .samples(model, c)
                .len()
                .saturating_mul(bodies + unit.coordinates.len() + EQUILIBRIUM_COST);
            if spent.saturating_add(cost) > CHECK_BUDGET {
                skipped += 1;
                continue;
            }
            spent += cost;
            swept += 1;
            let sweep = match sweep(model, &mut data, m, c, ranges) {
                Ok(s) if !s.xs.is_empty() => s,
                Ok(_) => continue,
                Err((x, e)) => {
                    em.out.push(stopped_sweep(name, co, x, &e));
                    continue;
                }
            };
            let s = Sweeping {
                name,
                joint: &co.name,
                revolute: co.revolute,
                sweep,
            };
            warn_tendon_slack(&s, ls, &mut em);
            warn_fiber_length(&s, &mut em);
            warn_moment_arms(&s, &mut em);
            warn_equilibrium(&s, &mut em);
        }
    }
    if skipped > 0 {
        out.push(over_budget(swept, skipped));
    }
    out
}

/// `checks-incomplete` for the (muscle, joint) sweeps beyond [`CHECK_BUDGET`].
fn over_budget(swept: usize, skipped: usize) -> Diagnostic {
    Diagnostic::warning(
        "checks-incomplete",
        None,
        format!(
            "the semantic checks swept {swept} of the {} (muscle, joint) pairs: the model is too large for their budget of {CHECK_BUDGET} evaluations; the other {skipped} were not checked",
            swept + skipped
        ),
    )
    .with_hint("check a large model's muscles in parts, or over the protocols' angles (give a protocol file)")
}

/// One row of a reference moment-arm table.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceRow {
    /// Coordinate value, rad.
    pub angle: f64,
    pub muscle: String,
    /// Moment arm, m.
    pub moment_arm: f64,
    /// Musculotendon length, m, when the table has a length column.
    pub length: Option<f64>,
}

/// Read a reference moment-arm CSV: `#` lines are comments, the first other line is the header
/// with a `muscle` column, a `moment_arm_m` column, an angle column (the first whose name
/// ends in `_deg`, else in `_rad`) and optionally a musculotendon length column (`length_m`,
/// else `mt_length_m` as `inspect --csv` writes it). Errors name the line.
pub fn parse_moment_arm_reference(text: &str) -> Result<Vec<ReferenceRow>, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim_start().starts_with('#') && !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err("the reference table has no header line".into());
    };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let find = |name: &str| cols.iter().position(|c| *c == name);
    let muscle = find("muscle").ok_or("the reference table has no `muscle` column")?;
    let arm = find("moment_arm_m").ok_or("the reference table has no `moment_arm_m` column")?;
    let (angle, scale) = match cols.iter().position(|c| c.ends_with("_deg")) {
        Some(i) => (i, std::f64::consts::PI / 180.0),
        None => (
            cols.iter()
                .position(|c| c.ends_with("_rad"))
                .ok_or("the reference table has no angle column (`..._deg` or `..._rad`)")?,
            1.0,
        ),
    };
    let length = find("length_m").or_else(|| find("mt_length_m"));
    let mut rows = Vec::new();
    for (ln, line) in lines {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |i: usize, what: &str| -> Result<f64, String> {
            let v = f
                .get(i)
                .ok_or_else(|| format!("line {}: no {what} value", ln + 1))?;
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("line {}: {what} `{v}` is not a finite number", ln + 1))
        };
        rows.push(ReferenceRow {
            angle: get(angle, cols[angle])? * scale,
            muscle: f
                .get(muscle)
                .ok_or_else(|| format!("line {}: no muscle name", ln + 1))?
                .to_string(),
            moment_arm: get(arm, "moment_arm_m")?,
            length: length.map(|i| get(i, cols[i])).transpose()?,
        });
    }
    Ok(rows)
}

/// The largest difference between a model's moment arms and a reference for one muscle.
#[derive(Clone, Debug, PartialEq)]
pub struct MomentArmComparison {
    pub muscle: String,
    /// The reference's name for it.
    pub reference: String,
    /// Reference rows compared.
    pub points: usize,
    /// Largest |ours - reference|, m.
    pub max_difference: f64,
    /// Where it is, rad.
    pub at: f64,
    /// Largest |reference| moment arm, m (for a relative figure).
    pub max_reference: f64,
    /// Largest |ours - reference| musculotendon length, m, and where it is (rad), when the
    /// reference has lengths.
    pub length: Option<(f64, f64)>,
}

impl MomentArmComparison {
    /// The largest difference of either kind, m: what `inspect --tolerance` bounds.
    /// A NaN of either kind is the worst (`f64::max` would drop it).
    pub fn worst(&self) -> f64 {
        let l = self.length.map_or(0.0, |(d, _)| d);
        if l.is_nan() || self.max_difference.is_nan() {
            f64::NAN
        } else {
            l.max(self.max_difference)
        }
    }
}

/// Compare the moment arms of every muscle of `model` about coordinate `joint`, at the posture
/// `q` for the other coordinates, with `rows`. `map` gives the reference name of a muscle
/// (default: its own name). Muscles without reference rows are left out. Errors: the position
/// stage's at a reference angle.
pub fn compare_moment_arms(
    model: &Model,
    joint: usize,
    q: &[f64],
    rows: &[ReferenceRow],
    map: &BTreeMap<String, String>,
) -> Result<Vec<MomentArmComparison>, StageError> {
    let nq = model.nq();
    if joint >= nq || q.len() != nq {
        return Ok(Vec::new());
    }
    let mut data = Data::new(model);
    let mut q = q.to_vec();
    let mut out = Vec::new();
    for (m, unit) in model.muscles.iter().enumerate() {
        let name = &unit.muscle.name;
        let reference = map.get(name).cloned().unwrap_or_else(|| name.clone());
        let mut cmp = MomentArmComparison {
            muscle: name.clone(),
            reference: reference.clone(),
            points: 0,
            max_difference: 0.0,
            at: f64::NAN,
            max_reference: 0.0,
            length: None,
        };
        for r in rows.iter().filter(|r| r.muscle == reference) {
            q[joint] = r.angle;
            fwd_position(model, &q, &mut data)?;
            let d = (data.arm(m, joint) - r.moment_arm).abs();
            cmp.points += 1;
            cmp.max_reference = cmp.max_reference.max(r.moment_arm.abs());
            // A NaN difference (never expected) wins and stays.
            if !cmp.max_difference.is_nan() && (!(d <= cmp.max_difference) || cmp.at.is_nan()) {
                cmp.max_difference = d;
                cmp.at = r.angle;
            }
            if let Some(l) = r.length {
                // A NaN difference (never expected) wins, as for the moment arms.
                let dl = (data.length(m) - l).abs();
                if cmp
                    .length
                    .is_none_or(|(worst, _)| !worst.is_nan() && !(dl <= worst))
                {
                    cmp.length = Some((dl, r.angle));
                }
            }
        }
        if cmp.points > 0 {
            out.push(cmp);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod comparison_tests {
    use super::MomentArmComparison;

    /// A NaN difference is the worst, so `inspect --tolerance` never calls it within.
    #[test]
    fn a_nan_difference_is_the_worst() {
        let mut c = MomentArmComparison {
            muscle: "m".into(),
            reference: "m".into(),
            points: 2,
            max_difference: 1e-3,
            at: 0.0,
            max_reference: 0.05,
            length: Some((f64::NAN, 0.1)),
        };
        assert!(c.worst().is_nan());
        assert!(!(c.worst() <= 1.0));
        c.length = Some((2e-3, 0.1));
        assert_eq!(c.worst(), 2e-3);
        c.max_difference = f64::NAN;
        assert!(c.worst().is_nan());
    }
}

#[cfg(test)]
mod acknowledge_tests {
    /// The codes `acknowledge` accepts are exactly the codes this module (and its submodule)
    /// warns with.
    #[test]
    fn acknowledgeable_codes_are_the_warning_codes() {
        let src = [include_str!("check.rs"), include_str!("check/quadrant.rs")].concat();
        let mut codes: Vec<&str> = Vec::new();
        let mut lines = src.lines();
        while let Some(l) = lines.next() {
            if l.trim_start().starts_with("em.warn(") {
                let next = lines.next().unwrap_or("").trim();
                codes.push(next.trim_end_matches(',').trim_matches('"'));
            }
        }
        codes.sort_unstable();
        codes.dedup();
        let mut known = crate::spec::muscles::ACKNOWLEDGEABLE.to_vec();
        known.sort_unstable();
        assert_eq!(codes, known);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_name_runs() {
        let xs: Vec<f64> = (0..6).map(|i| (i as f64).to_radians()).collect();
        let f = [true, true, false, true, false, false];
        assert_eq!(intervals(true, &xs, &f), "from 0 deg to 1 deg, at 3 deg");
        assert_eq!(intervals(true, &xs, &[false; 6]), "");
        assert_eq!(format_coordinate(true, 0.5f64.to_radians()), "0.5 deg");
        assert_eq!(format_coordinate(false, 0.0125), "0.013 m");
    }

    #[test]
    fn reference_csv_reads_degrees_and_rejects_bad_numbers() {
        let text = "# c\nankle_angle_deg,ankle_angle_rad,muscle,moment_arm_m\n-45,-0.78,a,0.02\n10,0.17,b,-0.05\n";
        let rows = parse_moment_arm_reference(text).unwrap();
        assert_eq!(rows.len(), 2);
        assert!((rows[0].angle - (-45f64).to_radians()).abs() < 1e-15);
        assert_eq!(rows[1].muscle, "b");
        assert_eq!(rows[1].moment_arm, -0.05);
        let bad = parse_moment_arm_reference("angle_deg,muscle,moment_arm_m\n1,a,x\n");
        assert_eq!(
            bad.unwrap_err(),
            "line 2: moment_arm_m `x` is not a finite number"
        );
        assert!(parse_moment_arm_reference("muscle,moment_arm_m\n").is_err());
    }
}
