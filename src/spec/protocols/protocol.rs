//! A `<protocol>` element as written: one variant per kind, each with only its own fields, so
//! that an attribute or element another kind takes is a load error at its line and column
//! (`misplaced-attribute`, `misplaced-element`) instead of a value nothing reads.
//!
//! | kind | attributes besides `name`, `kind` | children besides `<test>`, `<agonists>`, `<antagonists>` |
//! |---|---|---|
//! | `twitch` | `duration`, `torque` | `<integrator>` |
//! | `rapid_isometric` | `duration`, `torque`, `t50_fraction` | `<integrator>` |
//! | `torque_angle` | `from_deg`, `to_deg`, `step_deg` | none (a steady-state sweep: no integrator) |
//! | `isokinetic` | `from_deg`, `to_deg`, `speeds_deg_s`, `modes`, `torque` | `<integrator>`, `<power>` |
//!
//! A test of an isometric kind (twitch, rapid isometric) needs `angle_deg`; a test of a sweep
//! (torque-angle, isokinetic) takes none.

use super::excitation::{read_excitation, RunEnd};
use super::{err, once, Excitation, IntegratorSpec, Mode, ProtocolKind, TorqueReference};
use crate::diagnostics::{did_you_mean, Diagnostics, Span};
use crate::names::check_path_name;
use crate::spec::reader::{check_children, one_of, token_spans, AttrReader, Spanned};
use crate::spec::xml::Element;

/// One `<protocol>`, by its kind.
#[derive(Clone, Debug)]
pub enum ProtocolSpec {
    Twitch(Twitch),
    RapidIsometric(RapidIsometric),
    TorqueAngle(TorqueAngle),
    Isokinetic(Isokinetic),
}

/// What every kind has.
#[derive(Clone, Debug)]
pub struct Common {
    pub name: Spanned<String>,
    /// The `<protocol>` element.
    pub span: Span,
    /// At least one. `angle` is given for exactly the isometric kinds.
    pub tests: Vec<TestSpec>,
    pub agonists: Excitation,
    pub antagonists: Excitation,
    /// This protocol's integrator settings, when it gives its own `<integrator>` (its
    /// attributes override the file-level ones; set once the whole file is read).
    pub integrator: Option<IntegratorSpec>,
}

/// A twitch (Table 3): a pulse on the agonists of a locked joint.
#[derive(Clone, Debug)]
pub struct Twitch {
    pub common: Common,
    /// The run's length, s (> 0).
    pub duration: Spanned<f64>,
    pub torque: TorqueReference,
}

/// A rapid isometric exertion (Table 4).
#[derive(Clone, Debug)]
pub struct RapidIsometric {
    pub common: Common,
    /// The run's length, s (> 0).
    pub duration: Spanned<f64>,
    pub torque: TorqueReference,
    /// The fraction of the peak whose first crossing is T50, in (0, 1) (default 0.5).
    pub t50_fraction: f64,
}

/// The isometric torque-angle curve (Fig. 4): steady states over a range.
#[derive(Clone, Debug)]
pub struct TorqueAngle {
    pub common: Common,
    pub range: AngleRange,
    /// The sweep's step, rad (> 0), where `step_deg` is written.
    pub step: Spanned<f64>,
}

/// Isokinetic exertions (Figs. 4-5, Table 5): the joint driven across the range at each speed
/// in each mode.
#[derive(Clone, Debug)]
pub struct Isokinetic {
    pub common: Common,
    pub range: AngleRange,
    /// rad/s, each > 0, each once, in the file's order.
    pub speeds: Vec<f64>,
    /// Where `speeds_deg_s` is written.
    pub speeds_span: Span,
    /// Each once, in the file's order.
    pub modes: Vec<Mode>,
    pub torque: TorqueReference,
    pub power: Option<PowerSpec>,
}

/// An angle range in coordinate values (rad), in the file's order; never empty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleRange {
    pub from: f64,
    pub to: f64,
}

#[derive(Clone, Debug)]
pub struct TestSpec {
    /// The `<test>` element.
    pub span: Span,
    pub direction: Spanned<String>,
    /// Test angle (rad): given for the isometric kinds, absent for the sweeps.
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

impl ProtocolSpec {
    pub fn common(&self) -> &Common {
        match self {
            ProtocolSpec::Twitch(p) => &p.common,
            ProtocolSpec::RapidIsometric(p) => &p.common,
            ProtocolSpec::TorqueAngle(p) => &p.common,
            ProtocolSpec::Isokinetic(p) => &p.common,
        }
    }

    pub(super) fn common_mut(&mut self) -> &mut Common {
        match self {
            ProtocolSpec::Twitch(p) => &mut p.common,
            ProtocolSpec::RapidIsometric(p) => &mut p.common,
            ProtocolSpec::TorqueAngle(p) => &mut p.common,
            ProtocolSpec::Isokinetic(p) => &mut p.common,
        }
    }

    pub fn kind(&self) -> ProtocolKind {
        match self {
            ProtocolSpec::Twitch(_) => ProtocolKind::Twitch,
            ProtocolSpec::RapidIsometric(_) => ProtocolKind::RapidIsometric,
            ProtocolSpec::TorqueAngle(_) => ProtocolKind::TorqueAngle,
            ProtocolSpec::Isokinetic(_) => ProtocolKind::Isokinetic,
        }
    }

    pub fn name(&self) -> &Spanned<String> {
        &self.common().name
    }

    pub fn tests(&self) -> &[TestSpec] {
        &self.common().tests
    }

    /// The torque reference of the kinds that measure a run's torque (none for a
    /// torque-angle sweep, whose steady torques have no resting offset).
    pub fn torque(&self) -> Option<TorqueReference> {
        match self {
            ProtocolSpec::Twitch(p) => Some(p.torque),
            ProtocolSpec::RapidIsometric(p) => Some(p.torque),
            ProtocolSpec::TorqueAngle(_) => None,
            ProtocolSpec::Isokinetic(p) => Some(p.torque),
        }
    }

    /// The angle range of a sweep (torque-angle, isokinetic).
    pub fn range(&self) -> Option<AngleRange> {
        match self {
            ProtocolSpec::TorqueAngle(p) => Some(p.range),
            ProtocolSpec::Isokinetic(p) => Some(p.range),
            _ => None,
        }
    }

    /// The power window of an isokinetic protocol, when it has one.
    pub fn power(&self) -> Option<&PowerSpec> {
        match self {
            ProtocolSpec::Isokinetic(p) => p.power.as_ref(),
            _ => None,
        }
    }
}

impl ProtocolKind {
    pub(super) const NAMES: [&'static str; 4] =
        ["twitch", "rapid_isometric", "torque_angle", "isokinetic"];
    const ALL: [ProtocolKind; 4] = [
        ProtocolKind::Twitch,
        ProtocolKind::RapidIsometric,
        ProtocolKind::TorqueAngle,
        ProtocolKind::Isokinetic,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ProtocolKind::Twitch => "twitch",
            ProtocolKind::RapidIsometric => "rapid_isometric",
            ProtocolKind::TorqueAngle => "torque_angle",
            ProtocolKind::Isokinetic => "isokinetic",
        }
    }

    fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }

    /// Whether the kind locks the joint at each test's angle.
    pub fn is_isometric(self) -> bool {
        matches!(self, ProtocolKind::Twitch | ProtocolKind::RapidIsometric)
    }

    /// The `<protocol>` attributes of this kind.
    fn attributes(self) -> &'static [&'static str] {
        match self {
            ProtocolKind::Twitch => &["name", "kind", "duration", "torque"],
            ProtocolKind::RapidIsometric => &["name", "kind", "duration", "torque", "t50_fraction"],
            ProtocolKind::TorqueAngle => &["name", "kind", "from_deg", "to_deg", "step_deg"],
            ProtocolKind::Isokinetic => &[
                "name",
                "kind",
                "from_deg",
                "to_deg",
                "speeds_deg_s",
                "modes",
                "torque",
            ],
        }
    }

    /// The children of a `<protocol>` of this kind besides `<test>` and the excitations.
    fn own_children(self) -> &'static [&'static str] {
        match self {
            ProtocolKind::Twitch | ProtocolKind::RapidIsometric => &["integrator"],
            ProtocolKind::TorqueAngle => &[],
            ProtocolKind::Isokinetic => &["integrator", "power"],
        }
    }
}

/// Every child any kind takes (the ones of another kind are `misplaced-element`).
const CHILDREN: [&str; 5] = ["test", "agonists", "antagonists", "power", "integrator"];

/// A `<protocol>`: its name and kind, then the kind's own attributes and children, the tests
/// and the excitations; `None` (with the diagnostics) when it cannot be built.
pub(super) fn read_protocol(c: &Element, d: &mut Diagnostics) -> Option<ProtocolSpec> {
    let mut r = AttrReader::new(c);
    let name = r.required_string("name", d);
    if let Some(n) = &name {
        check_path_name("protocol name", &n.value, &n.span, d);
    }
    let kind_s = r.required_string("kind", d);
    check_children(c, &CHILDREN, d);
    // Each of these once: the reader takes the first, so a second one would be ignored.
    for name in ["agonists", "antagonists", "power", "integrator"] {
        for (i, el) in c.children_named(name).enumerate() {
            once(el, i > 0, d);
        }
    }
    let kind = read_kind(kind_s.as_ref()?, d)?;
    misplaced(c, kind, &mut r, d);
    let mut p = KindReader { c, kind, r, d };
    match kind {
        ProtocolKind::Twitch => p.twitch(name),
        ProtocolKind::RapidIsometric => p.rapid_isometric(name),
        ProtocolKind::TorqueAngle => p.torque_angle(name),
        ProtocolKind::Isokinetic => p.isokinetic(name),
    }
}

/// The protocol kind `kind="..."` names, else `unknown-kind` at it.
fn read_kind(k: &Spanned<String>, d: &mut Diagnostics) -> Option<ProtocolKind> {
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
}

/// `misplaced-attribute` at each attribute of `c` that another kind takes and `kind` does
/// not (consumed, so it is not also unknown), and `misplaced-element` at each such child
/// (`<power>` has its own message in [`read_power`]).
fn misplaced(c: &Element, kind: ProtocolKind, r: &mut AttrReader<'_>, d: &mut Diagnostics) {
    let own = kind.attributes();
    let others = ProtocolKind::ALL
        .into_iter()
        .filter(|k| *k != kind)
        .flat_map(|k| k.attributes().iter().map(move |a| (k, *a)));
    let mut seen: Vec<&str> = Vec::new();
    for (other, a) in others {
        if own.contains(&a) || seen.contains(&a) {
            continue;
        }
        seen.push(a);
        let Some(attr) = c.attr(a) else { continue };
        r.string(a);
        d.push(
            err(
                "misplaced-attribute",
                &attr.name_span,
                format!(
                    "`{a}` is an attribute of a `{}` protocol, not of a `{}` one: nothing would read it",
                    other.name(),
                    kind.name()
                ),
            )
            .with_expected(format!("for `{}`: {}", kind.name(), one_of(own))),
        );
    }
    for el in c.children.iter().filter(|e| e.name == "integrator") {
        if !kind.own_children().contains(&"integrator") {
            d.push(
                err(
                    "misplaced-element",
                    &el.name_span,
                    format!(
                        "`<integrator>` in a `{}` protocol: its steady states are solved, not integrated",
                        kind.name()
                    ),
                )
                .with_expected("`<integrator>` only in a protocol that simulates (twitch, rapid_isometric, isokinetic)"),
            );
        }
    }
}

/// `from_deg` and `to_deg` as written (deg).
type Written = (Spanned<f64>, Spanned<f64>);

/// Reads the attributes of one kind of `<protocol>` and what every kind has.
struct KindReader<'a, 'd> {
    c: &'a Element,
    kind: ProtocolKind,
    r: AttrReader<'a>,
    d: &'d mut Diagnostics,
}

impl KindReader<'_, '_> {
    fn twitch(&mut self, name: Option<Spanned<String>>) -> Option<ProtocolSpec> {
        let duration = self.duration();
        let torque = self.torque();
        self.finish_attributes();
        self.misplaced_power();
        let common = self.common(name, duration.as_ref().and_then(RunEnd::duration));
        Some(ProtocolSpec::Twitch(Twitch {
            duration: duration?,
            torque,
            common: common?,
        }))
    }

    fn rapid_isometric(&mut self, name: Option<Spanned<String>>) -> Option<ProtocolSpec> {
        let duration = self.duration();
        let torque = self.torque();
        let t50 = self.r.number("t50_fraction", self.d);
        if let Some(t) = &t50 {
            if !(t.value > 0.0 && t.value < 1.0) {
                self.d.push(
                    err("out-of-range", &t.span, "t50_fraction must be in (0, 1)")
                        .with_expected("a fraction such as 0.5"),
                );
            }
        }
        self.finish_attributes();
        self.misplaced_power();
        let common = self.common(name, duration.as_ref().and_then(RunEnd::duration));
        Some(ProtocolSpec::RapidIsometric(RapidIsometric {
            duration: duration?,
            torque,
            t50_fraction: t50.map(|t| t.value).unwrap_or(0.5),
            common: common?,
        }))
    }

    fn torque_angle(&mut self, name: Option<Spanned<String>>) -> Option<ProtocolSpec> {
        let (range, written) = self.range();
        let step = self.r.number("step_deg", self.d);
        if let Some(s) = &step {
            if !(s.value > 0.0) {
                self.d.push(
                    err("out-of-range", &s.span, "step_deg must be positive")
                        .with_expected("a positive angle step"),
                );
            }
        }
        self.finish_attributes();
        self.misplaced_power();
        let common = self.common(name, None);
        self.need(
            written.is_some() && step.is_some(),
            "`from_deg`, `to_deg` and `step_deg`",
        );
        Some(ProtocolSpec::TorqueAngle(TorqueAngle {
            range: range?,
            step: step.map(|s| Spanned {
                value: s.value.to_radians(),
                span: s.span,
            })?,
            common: common?,
        }))
    }

    fn isokinetic(&mut self, name: Option<Spanned<String>>) -> Option<ProtocolSpec> {
        let (range, written) = self.range();
        let speeds = self.r.string("speeds_deg_s");
        let speed_values = speeds.as_ref().map(|s| read_speeds(s, self.d));
        let modes = self.r.string("modes").map(|m| read_modes(&m, self.d));
        let torque = self.torque();
        self.finish_attributes();
        let power = self.c.child("power").and_then(|p| {
            let window = Window::Isokinetic(written.as_ref().map(|(a, b)| (a, b)));
            read_power(p, window, self.d)
        });
        let fastest = speed_values
            .iter()
            .flatten()
            .copied()
            .chain(power.as_ref().map(|p| p.speed))
            .fold(0.0f64, f64::max);
        let run_end = written
            .as_ref()
            .and_then(|(f, t)| RunEnd::ramp(f, t, fastest));
        let common = self.common(name, run_end);
        self.need(written.is_some(), "`from_deg` and `to_deg`");
        let speeds_ok = speed_values.as_ref().is_some_and(|v| !v.is_empty());
        self.need(speeds_ok, "`speeds_deg_s`");
        let modes_ok = modes.as_ref().is_some_and(|m| !m.is_empty());
        self.need(modes_ok, "`modes`");
        Some(ProtocolSpec::Isokinetic(Isokinetic {
            range: range?,
            speeds: speed_values.filter(|v| !v.is_empty())?,
            speeds_span: speeds?.span,
            modes: modes.filter(|m| !m.is_empty())?,
            torque,
            power,
            common: common?,
        }))
    }

    /// `duration` (s), required and positive.
    fn duration(&mut self) -> Option<Spanned<f64>> {
        let du = self.r.number("duration", self.d);
        if let Some(du) = &du {
            if !(du.value > 0.0) {
                self.d.push(
                    err("out-of-range", &du.span, "duration must be positive")
                        .with_expected("a positive time in s"),
                );
            }
        }
        self.need(du.is_some(), "`duration`");
        du
    }

    /// `torque`: `raw` (the default) or `minus_resting`.
    fn torque(&mut self) -> TorqueReference {
        let Some(t) = self.r.string("torque") else {
            return TorqueReference::Raw;
        };
        match t.value.as_str() {
            "raw" => TorqueReference::Raw,
            "minus_resting" => TorqueReference::MinusResting,
            _ => {
                self.d.push(
                    err(
                        "bad-setting",
                        &t.span,
                        format!("unknown torque reference `{}`", t.value),
                    )
                    .with_expected("`raw` or `minus_resting`"),
                );
                TorqueReference::Raw
            }
        }
    }

    /// The sweep's range (rad), and `from_deg`, `to_deg` as written (deg) when both are; an
    /// empty range is `empty-range` at `to_deg` (and no range).
    fn range(&mut self) -> (Option<AngleRange>, Option<Written>) {
        let from = self.r.number("from_deg", self.d);
        let to = self.r.number("to_deg", self.d);
        let Some((f, t)) = from.zip(to) else {
            return (None, None);
        };
        let empty = empty_range(&f, &t, "", "range", self.d);
        let range = (!empty).then(|| AngleRange {
            from: f.value.to_radians(),
            to: t.value.to_radians(),
        });
        (range, Some((f, t)))
    }

    /// Every attribute read: the ones left are `unknown-attribute`.
    fn finish_attributes(&mut self) {
        let r = std::mem::replace(&mut self.r, AttrReader::new(self.c));
        r.finish(self.kind.attributes(), self.d);
    }

    /// A `<power>` outside an isokinetic protocol: read (its own faults reported) and
    /// `misplaced-element`.
    fn misplaced_power(&mut self) {
        if let Some(p) = self.c.child("power") {
            read_power(p, Window::Misplaced, self.d);
        }
    }

    /// `missing-attribute` at the protocol when the kind's `what` is not all given.
    fn need(&mut self, ok: bool, what: &str) {
        if !ok {
            self.d.push(
                err(
                    "missing-attribute",
                    &self.c.span,
                    format!("a `{}` protocol needs {what}", self.kind.name()),
                )
                .with_expected(what.to_string()),
            );
        }
    }

    /// The rest of every kind: the tests and the excitations (an onset at or after `run_end`
    /// is `outside-run`).
    fn common(&mut self, name: Option<Spanned<String>>, run_end: Option<RunEnd>) -> Option<Common> {
        let tests = self.tests();
        let agonists = read_excitation(self.c, "agonists", run_end.as_ref(), self.d);
        let antagonists = read_excitation(self.c, "antagonists", run_end.as_ref(), self.d);
        let name = name?;
        if tests.is_empty() {
            self.d.push(
                err(
                    "missing-element",
                    &self.c.span,
                    format!("protocol `{}` has no `<test>`", name.value),
                )
                .with_expected("at least one `<test direction=\"...\"/>`"),
            );
        }
        Some(Common {
            name,
            span: self.c.span.clone(),
            tests,
            agonists: agonists.unwrap_or(Excitation::Constant { value: 0.0 }),
            antagonists: antagonists.unwrap_or(Excitation::Constant { value: 0.0 }),
            integrator: None,
        })
    }

    /// The `<test>`s: a direction each, and `angle_deg` exactly for the isometric kinds.
    fn tests(&mut self) -> Vec<TestSpec> {
        let mut tests = Vec::new();
        for t in self.c.children_named("test") {
            let mut r = AttrReader::new(t);
            let direction = r.required_string("direction", self.d);
            let angle = if self.kind.is_isometric() {
                r.number("angle_deg", self.d).map(|a| Spanned {
                    value: a.value.to_radians(),
                    span: a.span,
                })
            } else {
                None
            };
            let attrs: &[&str] = if self.kind.is_isometric() {
                &["direction", "angle_deg"]
            } else {
                &["direction"]
            };
            self.test_angle(t, &mut r);
            r.finish(attrs, self.d);
            check_children(t, &[], self.d);
            if let Some(direction) = direction {
                tests.push(TestSpec {
                    span: t.span.clone(),
                    direction,
                    angle,
                });
            }
        }
        tests
    }

    /// An isometric test needs `angle_deg` (`missing-attribute` at the test); a sweep's test
    /// takes none (`misplaced-attribute` at it, consumed from `r`).
    fn test_angle(&mut self, t: &Element, r: &mut AttrReader<'_>) {
        match (self.kind.is_isometric(), t.attr("angle_deg")) {
            (true, None) => self.d.push(
                err(
                    "missing-attribute",
                    &t.span,
                    "an isometric test needs `angle_deg`",
                )
                .with_expected("`angle_deg=\"...\"`"),
            ),
            (false, Some(a)) => {
                r.string("angle_deg");
                self.d.push(
                    err(
                        "misplaced-attribute",
                        &a.name_span,
                        format!(
                            "a `{}` protocol sweeps its range: its tests take no `angle_deg`",
                            self.kind.name()
                        ),
                    )
                    .with_expected("`<test direction=\"...\"/>`"),
                );
            }
            _ => {}
        }
    }
}

/// `speeds_deg_s`: positive speeds (rad/s), each once; a bad or repeated one is reported at
/// its token.
fn read_speeds(s: &Spanned<String>, d: &mut Diagnostics) -> Vec<f64> {
    let mut speeds: Vec<f64> = Vec::new();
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
    speeds
}

/// `modes`: `shortening` and/or `lengthening`, each once.
fn read_modes(s: &Spanned<String>, d: &mut Diagnostics) -> Vec<Mode> {
    let mut modes = Vec::new();
    for (span, tok) in token_spans(s) {
        match mode_of(&tok) {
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
    modes
}

fn mode_of(s: &str) -> Option<Mode> {
    match s {
        "shortening" => Some(Mode::Shortening),
        "lengthening" => Some(Mode::Lengthening),
        _ => None,
    }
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

/// Where a `<power>` window stands.
enum Window<'a> {
    /// In an isokinetic protocol, with its range as written (deg) when it has one.
    Isokinetic(Option<(&'a Spanned<f64>, &'a Spanned<f64>)>),
    /// In a protocol of another kind: nothing would measure it.
    Misplaced,
}

/// A `<power>` window, checked against where it stands.
fn read_power(p: &Element, window: Window<'_>, d: &mut Diagnostics) -> Option<PowerSpec> {
    let mut r = AttrReader::new(p);
    let speed = r.required_number("speed_deg_s", d);
    let mode = r.required_string("mode", d);
    let from = r.required_number("from_deg", d);
    let to = r.required_number("to_deg", d);
    r.finish(&["speed_deg_s", "mode", "from_deg", "to_deg"], d);
    check_children(p, &[], d);
    let range = match window {
        Window::Isokinetic(range) => range,
        Window::Misplaced => {
            d.push(
                err(
                    "misplaced-element",
                    &p.name_span,
                    "`<power>` in a protocol that is not isokinetic: nothing would measure it",
                )
                .with_expected("`<power>` only in a `kind=\"isokinetic\"` protocol"),
            );
            None
        }
    };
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
            window_inside(f, t, (a, b), d);
        }
    }
    let mode = mode.and_then(|m| {
        let v = mode_of(&m.value);
        if v.is_none() {
            d.push(
                err(
                    "bad-setting",
                    &m.span,
                    format!("unknown mode `{}`", m.value),
                )
                .with_expected("`shortening` or `lengthening`"),
            );
        }
        v
    });
    Some(PowerSpec {
        speed: speed?.value.to_radians(),
        mode: mode?,
        from: from?.value.to_radians(),
        to: to?.value.to_radians(),
        span: p.span.clone(),
    })
}

/// `outside-run` at the first end of the window `f`..`t` outside the range `a`..`b` (deg).
fn window_inside(
    f: &Spanned<f64>,
    t: &Spanned<f64>,
    (a, b): (&Spanned<f64>, &Spanned<f64>),
    d: &mut Diagnostics,
) {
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
