//! The protocol file as written: the dynamometer experiments of Thelen (2003), Methods,
//! "Ankle Simulations" (twitch, rapid isometric, isometric torque-angle, isokinetic and power),
//! as data. Nothing about the paper's angles, speeds, excitation shapes or measures is in Rust:
//! it is all here, with source spans for diagnostics.

use super::reader::{check_children, check_root, one_of, token_spans, AttrReader, Spanned};
use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, LineIndex, Span};
use crate::integrate::{DEFAULT_ATOL, DEFAULT_OUTPUT_INTERVAL, DEFAULT_RTOL};
use crate::names::check_path_name;
use crate::spec::xml::{self, Element};

mod counts;
mod excitation;
mod protocol;

use counts::{check_counts, Interval};
use protocol::read_protocol;
pub use protocol::{
    AngleRange, Common, Isokinetic, PowerSpec, ProtocolSpec, RapidIsometric, TestSpec, TorqueAngle,
    Twitch,
};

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
    /// Explicit agonists (overrides the moment-arm rule), when given: muscle or muscle-group
    /// names, each with its span.
    pub agonists: Option<Vec<Spanned<String>>>,
    /// Explicit antagonists (format 2; only with `agonists`), when given: muscle or group
    /// names. With them, muscles in neither list are not excited; without them, every muscle
    /// not listed as an agonist is an antagonist.
    pub antagonists: Option<Vec<Spanned<String>>>,
    /// The element's start tag (where warnings about the direction point).
    pub span: Span,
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
    // Each protocol with its element (its own `<integrator>` is read against the file's).
    let mut protocols: Vec<(&Element, ProtocolSpec)> = Vec::new();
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
                    let name = p.name();
                    if protocols.iter().any(|(_, x)| x.name().value == name.value) {
                        d.push(err(
                            "duplicate-protocol",
                            &name.span,
                            format!("protocol `{}` is defined twice", name.value),
                        ));
                    }
                    protocols.push((c, p));
                }
            }
            _ => {}
        }
    }
    let file_interval = Interval::of(
        root.children_named("integrator")
            .filter(|e| e.attr("output_interval").is_some())
            .last(),
        integrator.output_interval,
    );
    for (c, p) in &mut protocols {
        if let Some(el) = c.child("integrator") {
            p.common_mut().integrator = Some(read_integrator(el, &integrator, d));
        }
        check_counts(p, c, &file_interval, d);
    }
    let protocols: Vec<ProtocolSpec> = protocols.into_iter().map(|(_, p)| p).collect();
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
            p.tests().iter().find_map(|t| {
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
                        h.joint.value,
                        p.name().value,
                        dir.name.value,
                        t.span.line
                    ),
                )
                .with_expected("holds only of joints that no tested direction moves")
                .with_hint("remove the `<hold>`, or test a direction of another joint"),
            );
        }
    }
    for p in protocols {
        for t in p.tests() {
            if !names.contains(&t.direction.value.as_str()) {
                let mut diag = err(
                    "unknown-direction",
                    &t.direction.span,
                    format!(
                        "protocol `{}` tests unknown direction `{}`",
                        p.name().value,
                        t.direction.value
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
    let list = |s: Spanned<String>| -> Vec<Spanned<String>> {
        token_spans(&s)
            .into_iter()
            .map(|(span, value)| Spanned { value, span })
            .collect()
    };
    let agonists = r.string("agonists").map(list);
    // `joint_label` and `antagonists` are format 2; in a format 1 file they are unknown
    // attributes.
    let (joint_label, antagonists) = if format >= 2 {
        (r.string("joint_label"), r.string("antagonists"))
    } else {
        (None, None)
    };
    if let (Some(a), None) = (&antagonists, &agonists) {
        d.push(
            err(
                "antagonists-without-agonists",
                &a.span,
                "`antagonists` needs `agonists` on the same direction (the moment-arm sign rule \
                 picks both lists or neither)",
            )
            .with_hint("list the agonists too, or drop `antagonists` to use the sign rule"),
        );
    }
    let antagonists = antagonists.map(list);
    let attrs = [
        "name",
        "label",
        "joint",
        "sign",
        "agonists",
        "joint_label",
        "antagonists",
    ];
    r.finish(&attrs[..if format >= 2 { 7 } else { 5 }], d);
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
            antagonists,
            joint_label,
            span: c.span.clone(),
        });
    }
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

    /// The shipped file reads into one variant per kind, each with its own fields.
    #[test]
    fn the_shipped_protocols_read_into_their_kinds() {
        let text = include_str!("../../models/thelen2003/protocols.xml");
        let (f, _) = parse("protocols.xml", text).expect("the shipped file loads");
        let kinds: Vec<ProtocolKind> = f.protocols.iter().map(|p| p.kind()).collect();
        assert_eq!(
            kinds,
            [
                ProtocolKind::Twitch,
                ProtocolKind::RapidIsometric,
                ProtocolKind::TorqueAngle,
                ProtocolKind::Isokinetic,
                ProtocolKind::TorqueAngle
            ]
        );
        let ProtocolSpec::Twitch(t) = &f.protocols[0] else {
            panic!("not a twitch")
        };
        assert_eq!((t.duration.value, t.torque), (0.6, TorqueReference::Raw));
        assert_eq!(
            t.common.tests[0].angle.as_ref().map(|a| a.value),
            Some((-10.0f64).to_radians())
        );
        let ProtocolSpec::RapidIsometric(r) = &f.protocols[1] else {
            panic!("not a rapid isometric exertion")
        };
        assert_eq!((r.duration.value, r.t50_fraction), (1.0, 0.5));
        let ProtocolSpec::TorqueAngle(ta) = &f.protocols[2] else {
            panic!("not a torque-angle sweep")
        };
        assert_eq!(
            (ta.range, ta.step.value),
            (
                AngleRange {
                    from: 15f64.to_radians(),
                    to: (-45f64).to_radians()
                },
                1f64.to_radians()
            )
        );
        assert!(ta.common.tests.iter().all(|t| t.angle.is_none()));
        let ProtocolSpec::Isokinetic(k) = &f.protocols[3] else {
            panic!("not isokinetic")
        };
        let deg_s: Vec<f64> = k.speeds.iter().map(|v| v.to_degrees().round()).collect();
        assert_eq!(deg_s, [30.0, 60.0, 120.0, 180.0, 240.0]);
        assert_eq!(k.modes, [Mode::Shortening, Mode::Lengthening]);
        let pw = k.power.as_ref().expect("the Table 5 window");
        assert_eq!((pw.speed, pw.mode), (120f64.to_radians(), Mode::Shortening));
        let own = k.common.integrator.as_ref().expect("its own integrator");
        assert_eq!(
            (own.rtol, own.atol, own.output_interval),
            (1e-7, 1e-9, 1e-3)
        );
        assert_eq!(
            f.protocols[3].power().map(|p| p.mode),
            Some(Mode::Shortening)
        );
        assert_eq!(f.protocols[0].power().map(|p| p.mode), None);
        assert_eq!(f.protocols[0].torque(), Some(TorqueReference::Raw));
        assert_eq!(f.protocols[2].torque(), None);
    }

    /// An attribute of another kind is refused where it is written, with the kind's own list.
    #[test]
    fn an_attribute_of_another_kind_is_misplaced_at_its_name() {
        let text = r#"<musclesim-protocols format="2" muscles="m.xml">
  <direction name="df" joint="ankle_r" sign="1"/>
  <protocol name="t" kind="torque_angle" from_deg="10" to_deg="-10" step_deg="1" duration="1">
    <test direction="df"/>
  </protocol>
</musclesim-protocols>"#;
        let d = parse("p.xml", text).expect_err("a duration on a sweep is refused");
        let e: Vec<_> = d.iter().collect();
        assert_eq!(e.len(), 1, "{d}");
        assert_eq!(e[0].code, "misplaced-attribute");
        let span = e[0].span.as_ref().expect("a place");
        assert_eq!((span.line, span.column), (3, 82));
        assert!(
            e[0].to_string().contains(
                "`duration` is an attribute of a `twitch` protocol, not of a `torque_angle` one"
            ),
            "{}",
            e[0]
        );
    }
}
