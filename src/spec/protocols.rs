//! The protocol file as written: the dynamometer experiments of Thelen (2003), Methods,
//! "Ankle Simulations" (twitch, rapid isometric, isometric torque-angle, isokinetic and power),
//! as data. Nothing about the paper's angles, speeds, excitation shapes or measures is in Rust:
//! it is all here, with source spans for diagnostics.

use super::reader::{check_children, check_root, one_of, token_spans, AttrReader, Spanned};
use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, LineIndex, Span};
use crate::integrate::{DEFAULT_ATOL, DEFAULT_OUTPUT_INTERVAL, DEFAULT_RTOL};
use crate::limits::{grid_points, MAX_SERIES_ROWS, MAX_SIMULATIONS_PER_PROTOCOL, MAX_SWEEP_POINTS};
use crate::names::check_path_name;
use crate::spec::xml::{self, Element};

/// The format written by this musclesim: 2 adds `joint_label` on `<direction>`.
pub const FORMAT_VERSION: u32 = 2;
/// The oldest format read: a format 1 file loads unchanged (without `joint_label`).
pub const OLDEST_FORMAT: u32 = 1;

#[derive(Clone, Debug)]
pub struct ProtocolFile {
    pub index: LineIndex,
    /// The format version the file declares (read: [`OLDEST_FORMAT`]..=[`FORMAT_VERSION`]).
    pub format: u32,
    /// The muscle file, relative to the protocol file.
    pub muscles: Spanned<String>,
    pub integrator: IntegratorSpec,
    pub holds: Vec<Hold>,
    pub directions: Vec<DirectionSpec>,
    pub protocols: Vec<ProtocolSpec>,
}

/// Integrator choice and tolerances (on normalised states); what the file leaves out is
/// musclesim's default ([`crate::integrate::DEFAULT_RTOL`] and the others beside it).
#[derive(Clone, Debug, PartialEq)]
pub struct IntegratorSpec {
    pub method: IntegratorMethod,
    pub rtol: f64,
    pub atol: f64,
    /// Output sampling interval, s.
    pub output_interval: f64,
    /// Largest step, s (infinite when not given).
    pub max_step: f64,
    pub span: Option<Span>,
}

impl Default for IntegratorSpec {
    fn default() -> Self {
        IntegratorSpec {
            method: IntegratorMethod::Dopri5,
            rtol: DEFAULT_RTOL,
            atol: DEFAULT_ATOL,
            output_interval: DEFAULT_OUTPUT_INTERVAL,
            max_step: f64::INFINITY,
            span: None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorMethod {
    Dopri5,
    Rosenbrock,
}

/// A joint held at a fixed coordinate value in every protocol.
#[derive(Clone, Debug)]
pub struct Hold {
    pub joint: Spanned<String>,
    /// rad (or m for a prismatic joint, given as `value`).
    pub value: f64,
    /// Where the value (`angle_deg` or `value`) is written.
    pub value_span: Span,
}

#[derive(Clone, Debug)]
pub struct DirectionSpec {
    pub name: Spanned<String>,
    pub label: String,
    pub joint: Spanned<String>,
    /// +1 or -1: the sign of the coordinate's motion in this direction.
    pub sign: f64,
    /// Explicit agonists (overrides the moment-arm rule), when given, each with its span.
    pub agonists: Option<Vec<Spanned<String>>>,
    /// The joint's name in reports (format 2), when given.
    pub joint_label: Option<Spanned<String>>,
}

/// What the protocol file says of its directions and joints, in the words reports use.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Labels {
    /// (direction name, label, joint, joint label when given, sign)
    directions: Vec<(String, String, String, Option<String>, f64)>,
}

impl Labels {
    /// The labels of a protocol file.
    pub fn of(file: &ProtocolFile) -> Self {
        Labels {
            directions: file
                .directions
                .iter()
                .map(|d| {
                    (
                        d.name.value.clone(),
                        d.label.clone(),
                        d.joint.value.clone(),
                        d.joint_label.as_ref().map(|l| l.value.clone()),
                        d.sign,
                    )
                })
                .collect(),
        }
    }

    /// The label of direction `name` (the name itself when the file has no such direction).
    pub fn direction<'a>(&'a self, name: &'a str) -> &'a str {
        self.directions
            .iter()
            .find(|d| d.0 == name)
            .map(|d| d.1.as_str())
            .unwrap_or(name)
    }

    /// The joint direction `name` moves, when the file has the direction.
    pub fn joint_of(&self, name: &str) -> Option<&str> {
        self.directions
            .iter()
            .find(|d| d.0 == name)
            .map(|d| d.2.as_str())
    }

    /// The label of `joint`: the `joint_label` of one of its directions, else its name.
    pub fn joint<'a>(&'a self, joint: &'a str) -> &'a str {
        self.directions
            .iter()
            .filter(|d| d.2 == joint)
            .find_map(|d| d.3.as_deref())
            .unwrap_or(joint)
    }

    /// The label of the direction that moves `joint` positively, when the file has one.
    pub fn positive(&self, joint: &str) -> Option<&str> {
        self.directions
            .iter()
            .find(|d| d.2 == joint && d.4 > 0.0)
            .map(|d| d.1.as_str())
    }

    /// The title of an axis of `joint`'s angle: `ankle angle (deg, + = dorsiflexion)`.
    pub fn angle_axis(&self, joint: &str) -> String {
        match self.positive(joint) {
            Some(p) => format!("{} angle (deg, + = {p})", self.joint(joint)),
            None => format!("{} angle (deg)", self.joint(joint)),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ProtocolKind {
    Twitch,
    RapidIsometric,
    TorqueAngle,
    Isokinetic,
}

impl ProtocolKind {
    const NAMES: [&'static str; 4] = ["twitch", "rapid_isometric", "torque_angle", "isokinetic"];
    fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "twitch" => ProtocolKind::Twitch,
            "rapid_isometric" => ProtocolKind::RapidIsometric,
            "torque_angle" => ProtocolKind::TorqueAngle,
            "isokinetic" => ProtocolKind::Isokinetic,
            _ => return None,
        })
    }
}

/// How the measured torque is taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TorqueReference {
    /// The net moment of all muscles, active and passive.
    Raw,
    /// The net moment minus its value at t = 0 (the resting torque).
    MinusResting,
}

/// An excitation u(t) in [0, 1].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
pub enum Excitation {
    Constant {
        value: f64,
    },
    /// `amplitude` for start <= t < start + width; optionally through a first-order lag `lag` (s).
    Pulse {
        start: f64,
        width: f64,
        amplitude: f64,
        lag: f64,
    },
    /// amplitude (1 - exp(-(t - start) / tau)) for t >= start: a step through a first-order
    /// low-pass filter.
    FilteredStep {
        start: f64,
        tau: f64,
        amplitude: f64,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    Shortening,
    Lengthening,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Shortening => "shortening",
            Mode::Lengthening => "lengthening",
        }
    }
}

#[derive(Clone, Debug)]
pub struct TestSpec {
    /// The `<test>` element.
    pub span: Span,
    pub direction: Spanned<String>,
    /// Test angle (rad), for isometric kinds.
    pub angle: Option<Spanned<f64>>,
}

#[derive(Clone, Debug)]
pub struct PowerSpec {
    /// rad/s
    pub speed: f64,
    pub mode: Mode,
    /// Window in coordinate values (rad), in either order.
    pub from: f64,
    pub to: f64,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct ProtocolSpec {
    pub name: Spanned<String>,
    pub kind: ProtocolKind,
    pub span: Span,
    /// s (time-domain kinds).
    pub duration: Option<f64>,
    pub torque: TorqueReference,
    pub t50_fraction: f64,
    pub tests: Vec<TestSpec>,
    pub agonists: Excitation,
    pub antagonists: Excitation,
    /// Angle range (rad) for torque-angle and isokinetic kinds.
    pub from: Option<f64>,
    pub to: Option<f64>,
    pub step: Option<f64>,
    /// rad/s
    pub speeds: Vec<f64>,
    pub modes: Vec<Mode>,
    pub power: Option<PowerSpec>,
    /// This protocol's integrator settings, when it gives its own `<integrator>` (its
    /// attributes override the file-level ones).
    pub integrator: Option<IntegratorSpec>,
    /// The element, resolved against the file-level settings once the file is read.
    integrator_element: Option<Element>,
}

pub fn parse(file: &str, text: &str) -> Result<(ProtocolFile, Diagnostics), Diagnostics> {
    let index = LineIndex::new(file, text);
    let root = xml::parse_strict(&index, &xml::Limits::default())?;
    let mut d = Diagnostics::new();
    let spec = read_root(&index, &root, &mut d);
    match spec {
        Some(s) if !d.has_errors() => Ok((s, d)),
        _ => Err(d),
    }
}

/// An `<integrator>` element: the settings of `base` with the attributes it gives.
fn read_integrator(c: &Element, base: &IntegratorSpec, d: &mut Diagnostics) -> IntegratorSpec {
    let mut integrator = base.clone();
    let mut r = AttrReader::new(c);
    if let Some(m) = r.string("method") {
        integrator.method = match m.value.as_str() {
            "dopri5" => IntegratorMethod::Dopri5,
            "rosenbrock" => IntegratorMethod::Rosenbrock,
            _ => {
                d.push(
                    err(
                        "bad-setting",
                        &m.span,
                        format!("unknown integrator `{}`", m.value),
                    )
                    .with_expected("`dopri5` or `rosenbrock`"),
                );
                integrator.method
            }
        }
    }
    for (name, slot) in [
        ("rtol", &mut integrator.rtol),
        ("atol", &mut integrator.atol),
        ("output_interval", &mut integrator.output_interval),
        ("max_step", &mut integrator.max_step),
    ] {
        if let Some(v) = r.number(name, d) {
            if v.value > 0.0 {
                *slot = v.value;
            } else {
                d.push(
                    err(
                        "out-of-range",
                        &v.span,
                        format!("`{name}` must be positive"),
                    )
                    .with_expected("a positive number"),
                );
            }
        }
    }
    integrator.span = Some(c.span.clone());
    r.finish(
        &["method", "rtol", "atol", "output_interval", "max_step"],
        d,
    );
    check_children(c, &[], d);
    integrator
}

/// The counts each protocol derives from the file's numbers (series rows, sweep angles,
/// simulations), refused beyond [`crate::limits`] at the attribute that makes them large: the
/// `output_interval` when the file gives one, else the `duration`, `speeds_deg_s` or
/// `step_deg` (a protocol's own `<integrator>` is checked against its own interval too).
fn check_counts(
    root: &Element,
    integrator: &IntegratorSpec,
    protocols: &[ProtocolSpec],
    d: &mut Diagnostics,
) {
    let attr_span = |el: Option<&Element>, name: &str| {
        el.and_then(|e| e.attr(name)).map(|a| a.value_span.clone())
    };
    let file_dt_span = attr_span(
        root.children_named("integrator")
            .filter(|e| e.attr("output_interval").is_some())
            .last(),
        "output_interval",
    );
    for c in root.children_named("protocol") {
        let Some(p) = protocols.iter().find(|p| p.span == c.span) else {
            continue;
        };
        let name = &p.name.value;
        // The longest run of the protocol and the attribute that sets it.
        let run = match p.kind {
            ProtocolKind::Twitch | ProtocolKind::RapidIsometric => {
                p.duration.map(|t| (t, attr_span(Some(c), "duration")))
            }
            ProtocolKind::Isokinetic => match (p.from, p.to) {
                (Some(from), Some(to)) => p
                    .speeds
                    .iter()
                    .copied()
                    .reduce(f64::min)
                    .map(|v| ((to - from).abs() / v, attr_span(Some(c), "speeds_deg_s"))),
                _ => None,
            },
            ProtocolKind::TorqueAngle => None,
        };
        if let Some((t, run_span)) = run {
            let own = p.integrator.as_ref().map(|i| {
                let el = c.child("integrator");
                (i.output_interval, attr_span(el, "output_interval"))
            });
            for (dt, dt_span) in [(integrator.output_interval, file_dt_span.clone())]
                .into_iter()
                .chain(own)
            {
                if grid_points(t, dt, MAX_SERIES_ROWS).is_none() {
                    let span = dt_span
                        .or_else(|| run_span.clone())
                        .unwrap_or(c.span.clone());
                    d.push(
                        err(
                            "too-many-samples",
                            &span,
                            format!(
                                "protocol `{name}` runs {t} s; at an output interval of {dt} s \
                                 its series would have {:.3e} rows, more than the limit of {MAX_SERIES_ROWS}",
                                t / dt
                            ),
                        )
                        .with_expected(format!(
                            "an output_interval of at least {:.2e} s for this run",
                            crate::limits::round_up_3(t / (MAX_SERIES_ROWS - 1) as f64)
                        )),
                    );
                    break;
                }
            }
        }
        if let (ProtocolKind::TorqueAngle, Some(from), Some(to), Some(step)) =
            (p.kind, p.from, p.to, p.step)
        {
            if grid_points((to - from).abs(), step, MAX_SWEEP_POINTS).is_none() {
                let span = attr_span(Some(c), "step_deg").unwrap_or(c.span.clone());
                d.push(
                    err(
                        "too-many-samples",
                        &span,
                        format!(
                            "protocol `{name}` sweeps {} deg in steps of {} deg: {:.3e} angles, \
                             more than the limit of {MAX_SWEEP_POINTS}",
                            (to - from).abs().to_degrees(),
                            step.to_degrees(),
                            (to - from).abs() / step
                        ),
                    )
                    .with_expected(format!(
                        "a step_deg of at least {:.2e}",
                        crate::limits::round_up_3(
                            (to - from).abs().to_degrees() / (MAX_SWEEP_POINTS - 1) as f64
                        )
                    )),
                );
            }
        }
        let per_test = match p.kind {
            ProtocolKind::Isokinetic => p.speeds.len().saturating_mul(p.modes.len()),
            _ => 1,
        };
        let sims = p.tests.len().saturating_mul(per_test);
        if sims > MAX_SIMULATIONS_PER_PROTOCOL {
            let span = match p.kind {
                ProtocolKind::Isokinetic => attr_span(Some(c), "speeds_deg_s"),
                _ => None,
            }
            .unwrap_or(c.span.clone());
            d.push(
                err(
                    "too-many-simulations",
                    &span,
                    format!(
                        "protocol `{name}` asks for {sims} simulations ({} test(s) x {per_test}), \
                         more than the limit of {MAX_SIMULATIONS_PER_PROTOCOL}",
                        p.tests.len()
                    ),
                )
                .with_expected("fewer tests, speeds or modes"),
            );
        }
    }
}

/// `duplicate-element` at `el` when an element of its kind was seen before.
fn once(el: &Element, seen: bool, d: &mut Diagnostics) {
    if seen {
        d.push(
            err(
                "duplicate-element",
                &el.name_span,
                format!("`<{}>` may appear only once here", el.name),
            )
            .with_expected(format!("at most one `<{}>`", el.name)),
        );
    }
}

fn err(code: &'static str, span: &Span, msg: impl Into<String>) -> Diagnostic {
    Diagnostic::error(code, Some(span.clone()), msg)
}

fn read_root(index: &LineIndex, root: &Element, d: &mut Diagnostics) -> Option<ProtocolFile> {
    if !check_root(root, "musclesim-protocols", d) {
        return None;
    }
    let mut r = AttrReader::new(root);
    let format = read_format(&mut r, d);
    let muscles = r.required_string("muscles", d);
    r.finish(&["format", "muscles"], d);
    check_children(root, &["integrator", "hold", "direction", "protocol"], d);

    let mut integrator = IntegratorSpec::default();
    let mut integrator_seen = false;
    let mut holds: Vec<Hold> = Vec::new();
    let mut directions: Vec<DirectionSpec> = Vec::new();
    let mut protocols: Vec<ProtocolSpec> = Vec::new();
    for c in &root.children {
        match c.name.as_str() {
            "integrator" => {
                once(c, integrator_seen, d);
                integrator_seen = true;
                integrator = read_integrator(c, &integrator, d);
            }
            "hold" => {
                read_hold(c, &mut holds, d);
            }
            "direction" => {
                read_direction(c, format, &mut directions, d);
            }
            "protocol" => {
                if let Some(p) = read_protocol(c, d) {
                    if protocols.iter().any(|x| x.name.value == p.name.value) {
                        d.push(err(
                            "duplicate-protocol",
                            &p.name.span,
                            format!("protocol `{}` is defined twice", p.name.value),
                        ));
                    }
                    protocols.push(p);
                }
            }
            _ => {}
        }
    }
    for p in &mut protocols {
        if let Some(el) = p.integrator_element.take() {
            p.integrator = Some(read_integrator(&el, &integrator, d));
        }
    }
    check_counts(root, &integrator, &protocols, d);
    check_joint_labels(&directions, d);
    check_tests(&holds, &directions, &protocols, d);
    Some(ProtocolFile {
        index: index.clone(),
        format,
        muscles: muscles?,
        integrator,
        holds,
        directions,
        protocols,
    })
}

/// Directions of one joint that give it different `joint_label`s: `conflicting-joint-label`
/// at the later one (reports would take one of them silently).
fn check_joint_labels(directions: &[DirectionSpec], d: &mut Diagnostics) {
    for (i, b) in directions.iter().enumerate() {
        let Some(lb) = &b.joint_label else { continue };
        let first = directions[..i].iter().find(|a| {
            a.joint.value == b.joint.value
                && a.joint_label
                    .as_ref()
                    .is_some_and(|la| la.value != lb.value)
        });
        if let Some(a) = first {
            let la = a
                .joint_label
                .as_ref()
                .map(|l| l.value.as_str())
                .unwrap_or("");
            d.push(
                err(
                    "conflicting-joint-label",
                    &lb.span,
                    format!(
                        "direction `{}` labels joint `{}` `{}`, but direction `{}` labels it `{la}`",
                        b.name.value, b.joint.value, lb.value, a.name.value
                    ),
                )
                .with_expected(format!("joint_label=\"{la}\" (one label per joint)")),
            );
        }
    }
}

/// The root's `format`: a version this reader reads, else `unsupported-format` (and the
/// file is read as the newest).
fn read_format(r: &mut AttrReader<'_>, d: &mut Diagnostics) -> u32 {
    let mut format = FORMAT_VERSION;
    if let Some(f) = r.required_number("format", d) {
        if (OLDEST_FORMAT..=FORMAT_VERSION).any(|v| f.value == v as f64) {
            format = f.value as u32;
        } else {
            d.push(
                err(
                    "unsupported-format",
                    &f.span,
                    format!("format version {} is not supported", f.value),
                )
                .with_expected(format!(
                    "format=\"{FORMAT_VERSION}\" (format {OLDEST_FORMAT} files are read too)"
                )),
            );
        }
    }
    format
}

/// Tests must name defined directions, and a tested joint cannot also be held (the protocol
/// drives it: the hold would be ignored for that protocol and kept for the others).
fn check_tests(
    holds: &[Hold],
    directions: &[DirectionSpec],
    protocols: &[ProtocolSpec],
    d: &mut Diagnostics,
) {
    let names: Vec<&str> = directions.iter().map(|x| x.name.value.as_str()).collect();
    for h in holds {
        let tested = protocols.iter().find_map(|p| {
            p.tests.iter().find_map(|t| {
                directions
                    .iter()
                    .find(|x| x.name.value == t.direction.value && x.joint.value == h.joint.value)
                    .map(|dir| (p, t, dir))
            })
        });
        if let Some((p, t, dir)) = tested {
            d.push(
                err(
                    "held-tested-joint",
                    &h.joint.span,
                    format!(
                        "joint `{}` is held, but protocol `{}` tests it (direction `{}`, line {})",
                        h.joint.value, p.name.value, dir.name.value, t.span.line
                    ),
                )
                .with_expected("holds only of joints that no tested direction moves")
                .with_hint("remove the `<hold>`, or test a direction of another joint"),
            );
        }
    }
    for p in protocols {
        for t in &p.tests {
            if !names.contains(&t.direction.value.as_str()) {
                let mut diag = err(
                    "unknown-direction",
                    &t.direction.span,
                    format!(
                        "protocol `{}` tests unknown direction `{}`",
                        p.name.value, t.direction.value
                    ),
                )
                .with_expected(one_of(&names));
                if let Some(h) = did_you_mean(&t.direction.value, names.iter().copied()) {
                    diag = diag.with_hint(h);
                }
                d.push(diag);
            }
        }
    }
}

/// A `<hold>`: the joint and exactly one of `angle_deg` / `value`, once per joint.
fn read_hold(c: &Element, holds: &mut Vec<Hold>, d: &mut Diagnostics) {
    let mut r = AttrReader::new(c);
    let joint = r.required_string("joint", d);
    let deg = r.number("angle_deg", d);
    let val = r.number("value", d);
    r.finish(&["joint", "angle_deg", "value"], d);
    check_children(c, &[], d);
    // Presence decides, not the parse: a bad number is already reported once.
    let value = match (c.attr("angle_deg").is_some(), c.attr("value").is_some()) {
        (true, false) => deg.map(|a| (a.value.to_radians(), a.span)),
        (false, true) => val.map(|v| (v.value, v.span)),
        _ => {
            d.push(
                err(
                    "missing-attribute",
                    &c.span,
                    "`<hold>` needs exactly one of `angle_deg` or `value`",
                )
                .with_expected("`angle_deg=\"...\"` (revolute) or `value=\"...\"` (rad or m)"),
            );
            None
        }
    };
    if let (Some(joint), Some((value, value_span))) = (joint, value) {
        // Two holds of one joint: the second would silently win.
        if let Some(first) = holds.iter().find(|h| h.joint.value == joint.value) {
            d.push(
                err(
                    "duplicate-hold",
                    &joint.span,
                    format!(
                        "joint `{}` is held twice (first at line {}, column {})",
                        joint.value, first.joint.span.line, first.joint.span.column
                    ),
                )
                .with_expected("one `<hold>` per joint"),
            );
        } else {
            holds.push(Hold {
                joint,
                value,
                value_span,
            });
        }
    }
}

/// A `<direction>` of the file of format `format`, once per name.
fn read_direction(
    c: &Element,
    format: u32,
    directions: &mut Vec<DirectionSpec>,
    d: &mut Diagnostics,
) {
    let mut r = AttrReader::new(c);
    let name = r.required_string("name", d);
    if let Some(n) = &name {
        check_path_name("direction name", &n.value, &n.span, d);
    }
    let label = r.string("label");
    let joint = r.required_string("joint", d);
    let sign = r.required_number("sign", d);
    let agonists = r.string("agonists").map(|s| {
        token_spans(&s)
            .into_iter()
            .map(|(span, value)| Spanned { value, span })
            .collect()
    });
    // `joint_label` is format 2; in a format 1 file it is an unknown attribute.
    let joint_label = if format >= 2 {
        r.string("joint_label")
    } else {
        None
    };
    let attrs = ["name", "label", "joint", "sign", "agonists", "joint_label"];
    r.finish(&attrs[..if format >= 2 { 6 } else { 5 }], d);
    check_children(c, &[], d);
    if let Some(s) = &sign {
        if s.value != 1.0 && s.value != -1.0 {
            d.push(
                err(
                    "out-of-range",
                    &s.span,
                    format!("sign {} is not +1 or -1", s.value),
                )
                .with_expected("`1` or `-1`"),
            );
        }
    }
    if let (Some(name), Some(joint), Some(sign)) = (name, joint, sign) {
        if directions.iter().any(|x| x.name.value == name.value) {
            d.push(err(
                "duplicate-direction",
                &name.span,
                format!("direction `{}` is defined twice", name.value),
            ));
        }
        directions.push(DirectionSpec {
            label: label.map(|l| l.value).unwrap_or_else(|| name.value.clone()),
            name,
            joint,
            sign: sign.value,
            agonists,
            joint_label,
        });
    }
}
const PROTOCOL_ATTRS: &[&str] = &[
    "name",
    "kind",
    "duration",
    "torque",
    "t50_fraction",
    "from_deg",
    "to_deg",
    "step_deg",
    "speeds_deg_s",
    "modes",
];

fn read_protocol(c: &Element, d: &mut Diagnostics) -> Option<ProtocolSpec> {
    let mut r = AttrReader::new(c);
    let name = r.required_string("name", d);
    if let Some(n) = &name {
        check_path_name("protocol name", &n.value, &n.span, d);
    }
    let kind_s = r.required_string("kind", d);
    let duration = r.number("duration", d);
    let torque_s = r.string("torque");
    let t50 = r.number("t50_fraction", d);
    let from = r.number("from_deg", d);
    let to = r.number("to_deg", d);
    let step = r.number("step_deg", d);
    let speeds_s = r.string("speeds_deg_s");
    let modes_s = r.string("modes");
    r.finish(PROTOCOL_ATTRS, d);
    check_children(
        c,
        &["test", "agonists", "antagonists", "power", "integrator"],
        d,
    );
    // Each of these once: the reader takes the first, so a second one would be ignored.
    for name in ["agonists", "antagonists", "power", "integrator"] {
        for (i, el) in c.children_named(name).enumerate() {
            once(el, i > 0, d);
        }
    }

    let kind = kind_s.as_ref().and_then(|k| {
        let v = ProtocolKind::from_name(&k.value);
        if v.is_none() {
            let mut diag = err(
                "unknown-kind",
                &k.span,
                format!("unknown protocol kind `{}`", k.value),
            )
            .with_expected(one_of(&ProtocolKind::NAMES));
            if let Some(h) = did_you_mean(&k.value, ProtocolKind::NAMES) {
                diag = diag.with_hint(h);
            }
            d.push(diag);
        }
        v
    });
    let torque = match torque_s {
        None => TorqueReference::Raw,
        Some(t) => match t.value.as_str() {
            "raw" => TorqueReference::Raw,
            "minus_resting" => TorqueReference::MinusResting,
            _ => {
                d.push(
                    err(
                        "bad-setting",
                        &t.span,
                        format!("unknown torque reference `{}`", t.value),
                    )
                    .with_expected("`raw` or `minus_resting`"),
                );
                TorqueReference::Raw
            }
        },
    };
    if let Some(t) = &t50 {
        if !(t.value > 0.0 && t.value < 1.0) {
            d.push(
                err("out-of-range", &t.span, "t50_fraction must be in (0, 1)")
                    .with_expected("a fraction such as 0.5"),
            );
        }
    }
    if let Some(du) = &duration {
        if !(du.value > 0.0) {
            d.push(
                err("out-of-range", &du.span, "duration must be positive")
                    .with_expected("a positive time in s"),
            );
        }
    }
    if let Some(s) = &step {
        if !(s.value > 0.0) {
            d.push(
                err("out-of-range", &s.span, "step_deg must be positive")
                    .with_expected("a positive angle step"),
            );
        }
    }
    let mut speeds: Vec<f64> = Vec::new();
    if let Some(s) = &speeds_s {
        for (span, tok) in token_spans(s) {
            match tok.parse::<f64>() {
                Ok(v) if v > 0.0 && v.is_finite() && speeds.contains(&v.to_radians()) => d.push(
                    err(
                        "duplicate-speed",
                        &span,
                        format!("speed {tok} deg/s is listed twice"),
                    )
                    .with_expected("each speed once (it would be simulated twice)"),
                ),
                Ok(v) if v > 0.0 && v.is_finite() => speeds.push(v.to_radians()),
                _ => d.push(
                    err(
                        "bad-number",
                        &span,
                        format!("speed `{tok}` is not a positive number"),
                    )
                    .with_expected("positive speeds in deg/s separated by spaces"),
                ),
            }
        }
    }
    let mut modes = Vec::new();
    if let Some(s) = &modes_s {
        for (span, tok) in token_spans(s) {
            let mode = match tok.as_str() {
                "shortening" => Some(Mode::Shortening),
                "lengthening" => Some(Mode::Lengthening),
                _ => None,
            };
            match mode {
                Some(m) if modes.contains(&m) => d.push(
                    err(
                        "duplicate-mode",
                        &span,
                        format!("mode `{tok}` is listed twice"),
                    )
                    .with_expected("each mode once (it would be simulated twice)"),
                ),
                Some(m) => modes.push(m),
                None => d.push(
                    err("bad-setting", &span, format!("unknown mode `{tok}`"))
                        .with_expected("`shortening` and/or `lengthening`"),
                ),
            }
        }
    }

    let mut tests = Vec::new();
    for t in c.children_named("test") {
        let mut r = AttrReader::new(t);
        let direction = r.required_string("direction", d);
        let angle = r.number("angle_deg", d).map(|a| Spanned {
            value: a.value.to_radians(),
            span: a.span,
        });
        r.finish(&["direction", "angle_deg"], d);
        check_children(t, &[], d);
        if let Some(direction) = direction {
            tests.push(TestSpec {
                span: t.span.clone(),
                direction,
                angle,
            });
        }
    }
    // The range of a torque-angle or isokinetic protocol must not be empty.
    if let (Some(f), Some(t)) = (&from, &to) {
        empty_range(f, t, "", "range", d);
    }
    let power = c
        .child("power")
        .and_then(|p| read_power(p, kind, from.as_ref().zip(to.as_ref()), d));
    // When the run ends: the duration of an isometric kind; for an isokinetic one the
    // shortest ramp (the range at the fastest speed, the power run's included).
    let run_end = match kind {
        Some(ProtocolKind::Twitch | ProtocolKind::RapidIsometric) => {
            duration.as_ref().filter(|du| du.value > 0.0).map(|du| {
                (
                    du.value,
                    format!("the run ends at {} s (`duration`)", du.value),
                )
            })
        }
        Some(ProtocolKind::Isokinetic) => {
            let fastest = speeds
                .iter()
                .copied()
                .chain(power.as_ref().map(|p| p.speed))
                .fold(0.0f64, f64::max);
            match (&from, &to) {
                (Some(f), Some(t)) if fastest > 0.0 && f.value != t.value => {
                    let end = (f.value - t.value).abs().to_radians() / fastest;
                    Some((
                        end,
                        format!(
                            "the shortest run ends at {end} s ({} deg at {} deg/s)",
                            (f.value - t.value).abs(),
                            fastest.to_degrees()
                        ),
                    ))
                }
                _ => None,
            }
        }
        _ => None,
    };
    let agonists = read_excitation(c, "agonists", run_end.as_ref(), d);
    let antagonists = read_excitation(c, "antagonists", run_end.as_ref(), d);

    let name = name?;
    let kind = kind?;
    // What each kind needs.
    let need = |ok: bool, what: &str, d: &mut Diagnostics| {
        if !ok {
            d.push(
                err(
                    "missing-attribute",
                    &c.span,
                    format!(
                        "a `{}` protocol needs {what}",
                        kind_s.as_ref().map(|k| k.value.as_str()).unwrap_or("")
                    ),
                )
                .with_expected(what.to_string()),
            );
        }
    };
    match kind {
        ProtocolKind::Twitch | ProtocolKind::RapidIsometric => {
            need(duration.is_some(), "`duration`", d);
            for t in &tests {
                if t.angle.is_none() {
                    d.push(
                        err(
                            "missing-attribute",
                            &t.span,
                            "an isometric test needs `angle_deg`",
                        )
                        .with_expected("`angle_deg=\"...\"`"),
                    );
                }
            }
        }
        ProtocolKind::TorqueAngle => {
            need(
                from.is_some() && to.is_some() && step.is_some(),
                "`from_deg`, `to_deg` and `step_deg`",
                d,
            );
        }
        ProtocolKind::Isokinetic => {
            need(from.is_some() && to.is_some(), "`from_deg` and `to_deg`", d);
            need(!speeds.is_empty(), "`speeds_deg_s`", d);
            need(!modes.is_empty(), "`modes`", d);
        }
    }
    if tests.is_empty() {
        d.push(
            err(
                "missing-element",
                &c.span,
                format!("protocol `{}` has no `<test>`", name.value),
            )
            .with_expected("at least one `<test direction=\"...\"/>`"),
        );
    }
    Some(ProtocolSpec {
        name,
        kind,
        span: c.span.clone(),
        duration: duration.map(|x| x.value),
        torque,
        t50_fraction: t50.map(|t| t.value).unwrap_or(0.5),
        tests,
        agonists: agonists.unwrap_or(Excitation::Constant { value: 0.0 }),
        antagonists: antagonists.unwrap_or(Excitation::Constant { value: 0.0 }),
        from: from.map(|x| x.value.to_radians()),
        to: to.map(|x| x.value.to_radians()),
        step: step.map(|x| x.value.to_radians()),
        speeds,
        modes,
        power,
        integrator: None,
        integrator_element: c.child("integrator").cloned(),
    })
}

/// `empty-range` at `to` when `to_deg` equals `from_deg` (`whose`: "" or "the power window's ";
/// `noun`: what is empty). Returns whether it is empty.
fn empty_range(
    from: &Spanned<f64>,
    to: &Spanned<f64>,
    whose: &str,
    noun: &str,
    d: &mut Diagnostics,
) -> bool {
    if from.value != to.value {
        return false;
    }
    let its = if whose.is_empty() { "" } else { "its " };
    d.push(
        err(
            "empty-range",
            &to.span,
            format!(
                "{whose}`to_deg` equals {its}`from_deg` ({} deg): the {noun} is empty",
                to.value
            ),
        )
        .with_expected("`to_deg` different from `from_deg`"),
    );
    true
}

/// A `<power>` window, checked against the protocol's kind and range (`from_deg`, `to_deg`).
fn read_power(
    p: &Element,
    kind: Option<ProtocolKind>,
    range: Option<(&Spanned<f64>, &Spanned<f64>)>,
    d: &mut Diagnostics,
) -> Option<PowerSpec> {
    let mut r = AttrReader::new(p);
    let speed = r.required_number("speed_deg_s", d);
    let mode = r.required_string("mode", d);
    let from = r.required_number("from_deg", d);
    let to = r.required_number("to_deg", d);
    r.finish(&["speed_deg_s", "mode", "from_deg", "to_deg"], d);
    check_children(p, &[], d);
    if kind.is_some_and(|k| k != ProtocolKind::Isokinetic) {
        d.push(
            err(
                "misplaced-element",
                &p.name_span,
                "`<power>` in a protocol that is not isokinetic: nothing would measure it",
            )
            .with_expected("`<power>` only in a `kind=\"isokinetic\"` protocol"),
        );
    }
    let speed = speed.filter(|v| {
        let ok = v.value > 0.0;
        if !ok {
            d.push(
                err(
                    "out-of-range",
                    &v.span,
                    format!("power speed {} deg/s is not positive", v.value),
                )
                .with_expected("a positive speed in deg/s"),
            );
        }
        ok
    });
    if let (Some(f), Some(t)) = (&from, &to) {
        let empty = empty_range(f, t, "the power window's ", "window", d);
        if let Some((a, b)) = range.filter(|(a, b)| !empty && a.value != b.value) {
            let (lo, hi) = (a.value.min(b.value), a.value.max(b.value));
            if let Some(out) = [f, t].into_iter().find(|x| !(lo..=hi).contains(&x.value)) {
                d.push(
                    err(
                        "outside-run",
                        &out.span,
                        format!(
                            "the power window reaches {} deg, outside the protocol's range {} to {} deg",
                            out.value, a.value, b.value
                        ),
                    )
                    .with_expected(format!("a window within [{lo}, {hi}] deg")),
                );
            }
        }
    }
    let mode = mode.and_then(|m| match m.value.as_str() {
        "shortening" => Some(Mode::Shortening),
        "lengthening" => Some(Mode::Lengthening),
        _ => {
            d.push(
                err(
                    "bad-setting",
                    &m.span,
                    format!("unknown mode `{}`", m.value),
                )
                .with_expected("`shortening` or `lengthening`"),
            );
            None
        }
    });
    Some(PowerSpec {
        speed: speed?.value.to_radians(),
        mode: mode?,
        from: from?.value.to_radians(),
        to: to?.value.to_radians(),
        span: p.span.clone(),
    })
}

const SHAPES: [&str; 3] = ["constant", "pulse", "filtered_step"];

/// The excitation of `<which>`; an onset at or after `run_end` (s, with what sets it) is
/// `outside-run`.
fn read_excitation(
    c: &Element,
    which: &str,
    run_end: Option<&(f64, String)>,
    d: &mut Diagnostics,
) -> Option<Excitation> {
    let el = c.child(which)?;
    AttrReader::new(el).finish(&[], d);
    check_children(el, &SHAPES, d);
    let shapes: Vec<&Element> = el
        .children
        .iter()
        .filter(|x| SHAPES.contains(&x.name.as_str()))
        .collect();
    if shapes.len() != 1 {
        d.push(
            err(
                "excitation-shape",
                &el.span,
                format!("`<{which}>` has {} excitation shapes", shapes.len()),
            )
            .with_expected(format!(
                "exactly one of {}",
                SHAPES.map(|x| format!("`{x}`")).join(", ")
            )),
        );
        return None;
    }
    let s = shapes[0];
    let mut r = AttrReader::new(s);
    let unit = |v: Option<Spanned<f64>>, d: &mut Diagnostics| -> Option<f64> {
        let v = v?;
        if (0.0..=1.0).contains(&v.value) {
            Some(v.value)
        } else {
            d.push(
                err(
                    "out-of-range",
                    &v.span,
                    format!("excitation {} is outside [0, 1]", v.value),
                )
                .with_expected("a value in [0, 1]"),
            );
            None
        }
    };
    let nonneg = |v: Option<Spanned<f64>>, pos: bool, d: &mut Diagnostics| -> Option<f64> {
        let v = v?;
        if v.value > 0.0 || (!pos && v.value == 0.0) {
            Some(v.value)
        } else {
            d.push(
                err(
                    "out-of-range",
                    &v.span,
                    format!(
                        "{} must be {}",
                        v.value,
                        if pos { "positive" } else { "non-negative" }
                    ),
                )
                .with_expected(if pos {
                    "a positive time in s"
                } else {
                    "a time >= 0 in s"
                }),
            );
            None
        }
    };
    let late_onset = |start: Option<&Spanned<f64>>, d: &mut Diagnostics| {
        if let (Some(v), Some((end, why))) = (start, run_end) {
            if v.value >= *end {
                d.push(
                    err(
                        "outside-run",
                        &v.span,
                        format!(
                            "the `<{which}>` excitation starts at {} s, after the run: {why}",
                            v.value
                        ),
                    )
                    .with_expected(format!("a start before {end} s")),
                );
            }
        }
    };
    let out = match s.name.as_str() {
        "constant" => {
            let v = r.required_number("value", d);
            r.finish(&["value"], d);
            unit(v, d).map(|value| Excitation::Constant { value })
        }
        "pulse" => {
            let start = r.number("start", d);
            let width = r.required_number("width", d);
            let amp = r.number("amplitude", d);
            let lag = r.number("lag", d);
            r.finish(&["start", "width", "amplitude", "lag"], d);
            late_onset(start.as_ref(), d);
            let start = match start {
                Some(s) => nonneg(Some(s), false, d),
                None => Some(0.0),
            };
            let width = nonneg(width, true, d);
            let amplitude = match amp {
                Some(a) => unit(Some(a), d),
                None => Some(1.0),
            };
            let lag = match lag {
                Some(l) => nonneg(Some(l), false, d),
                None => Some(0.0),
            };
            Some(Excitation::Pulse {
                start: start?,
                width: width?,
                amplitude: amplitude?,
                lag: lag?,
            })
        }
        _ => {
            let start = r.number("start", d);
            let tau = r.required_number("tau", d);
            let amp = r.number("amplitude", d);
            r.finish(&["start", "tau", "amplitude"], d);
            late_onset(start.as_ref(), d);
            let start = match start {
                Some(s) => nonneg(Some(s), false, d),
                None => Some(0.0),
            };
            let tau = nonneg(tau, true, d);
            let amplitude = match amp {
                Some(a) => unit(Some(a), d),
                None => Some(1.0),
            };
            Some(Excitation::FilteredStep {
                start: start?,
                tau: tau?,
                amplitude: amplitude?,
            })
        }
    };
    check_children(s, &[], d);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The XSD's words, whitespace collapsed.
    fn schema_text() -> String {
        include_str!("../../schemas/protocols.xsd")
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// One owner of the integrator defaults: the file's defaults, the simulator's and the
    /// schema's words are `integrate`'s constants.
    #[test]
    fn integrator_defaults_are_the_integrate_constants_everywhere() {
        let spec = IntegratorSpec::default();
        assert_eq!(
            (spec.rtol, spec.atol, spec.output_interval),
            (1e-7, 1e-9, 1e-3)
        );
        assert_eq!(spec.rtol, DEFAULT_RTOL);
        assert_eq!(spec.atol, DEFAULT_ATOL);
        assert_eq!(spec.output_interval, DEFAULT_OUTPUT_INTERVAL);
        let sim = crate::simulate::IntegratorSettings::default();
        assert_eq!((sim.rtol, sim.atol), (spec.rtol, spec.atol));
        assert_eq!(sim.max_step, spec.max_step);
        let xsd = schema_text();
        for doc in [
            format!("default {DEFAULT_RTOL:e}"),
            format!("default {DEFAULT_ATOL:e}"),
            format!("default {DEFAULT_OUTPUT_INTERVAL})"),
        ] {
            assert!(
                xsd.contains(&doc),
                "schemas/protocols.xsd does not say `{doc}`"
            );
        }
    }

    /// A file without `<integrator>` runs at the defaults.
    #[test]
    fn a_file_without_integrator_gets_the_defaults() {
        let text = r#"<musclesim-protocols format="2" muscles="m.xml"/>"#;
        let (f, _) = parse("p.xml", text).expect("an empty protocol file loads");
        assert_eq!(f.integrator, IntegratorSpec::default());
    }
}
