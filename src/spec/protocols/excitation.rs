//! `<agonists>` and `<antagonists>`: exactly one excitation shape each (`<constant>`,
//! `<pulse>`, `<filtered_step>`), every value checked at its attribute: excitations in
//! [0, 1], times non-negative (widths and time constants positive), an onset inside the run.

use super::{err, Excitation};
use crate::diagnostics::Diagnostics;
use crate::spec::reader::{check_children, AttrReader, Spanned};
use crate::spec::xml::Element;

const SHAPES: [&str; 3] = ["constant", "pulse", "filtered_step"];

/// When a protocol's run ends (s), and what sets it (said in an `outside-run` message).
#[derive(Clone, Debug)]
pub(super) struct RunEnd {
    end: f64,
    why: String,
}

impl RunEnd {
    /// The end of an isometric run: its positive `duration`.
    pub(super) fn duration(du: &Spanned<f64>) -> Option<RunEnd> {
        (du.value > 0.0).then(|| RunEnd {
            end: du.value,
            why: format!("the run ends at {} s (`duration`)", du.value),
        })
    }

    /// The end of an isokinetic protocol's shortest run: the range `from`..`to` (deg, as
    /// written) at the `fastest` speed (rad/s), the power run's included.
    pub(super) fn ramp(from: &Spanned<f64>, to: &Spanned<f64>, fastest: f64) -> Option<RunEnd> {
        if !(fastest > 0.0 && from.value != to.value) {
            return None;
        }
        let range = (from.value - to.value).abs();
        let end = range.to_radians() / fastest;
        Some(RunEnd {
            end,
            why: format!(
                "the shortest run ends at {end} s ({range} deg at {} deg/s)",
                fastest.to_degrees()
            ),
        })
    }
}

/// The excitation of `<which>` in the protocol `c` (`None` when it has none or it is faulty);
/// an onset at or after `run_end` is `outside-run`.
pub(super) fn read_excitation(
    c: &Element,
    which: &str,
    run_end: Option<&RunEnd>,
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
    let [s] = shapes[..] else {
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
    };
    let shape = ShapeReader {
        which,
        run_end,
        r: AttrReader::new(s),
        d,
    };
    let out = match s.name.as_str() {
        "constant" => shape.constant(),
        "pulse" => shape.pulse(),
        _ => shape.filtered_step(),
    };
    check_children(s, &[], d);
    out
}

/// Reads one shape element's attributes and checks each value where it is written.
struct ShapeReader<'a, 'd> {
    /// `agonists` or `antagonists`.
    which: &'a str,
    run_end: Option<&'a RunEnd>,
    r: AttrReader<'a>,
    d: &'d mut Diagnostics,
}

impl ShapeReader<'_, '_> {
    /// `<constant value>`.
    fn constant(mut self) -> Option<Excitation> {
        let v = self.r.required_number("value", self.d);
        self.r.finish(&["value"], self.d);
        let value = unit(v?, self.d)?;
        Some(Excitation::Constant { value })
    }

    /// `<pulse start width amplitude lag>`: start 0, amplitude 1 and no lag by default.
    fn pulse(mut self) -> Option<Excitation> {
        let start = self.r.number("start", self.d);
        let width = self.r.required_number("width", self.d);
        let amp = self.r.number("amplitude", self.d);
        let lag = self.r.number("lag", self.d);
        self.r
            .finish(&["start", "width", "amplitude", "lag"], self.d);
        late_onset(self.which, self.run_end, start.as_ref(), self.d);
        let start = start.map_or(Some(0.0), |s| time(s, Time::NonNegative, self.d));
        let width = width.and_then(|w| time(w, Time::Positive, self.d));
        let amplitude = amp.map_or(Some(1.0), |a| unit(a, self.d));
        let lag = lag.map_or(Some(0.0), |l| time(l, Time::NonNegative, self.d));
        Some(Excitation::Pulse {
            start: start?,
            width: width?,
            amplitude: amplitude?,
            lag: lag?,
        })
    }

    /// `<filtered_step start tau amplitude>`: start 0 and amplitude 1 by default.
    fn filtered_step(mut self) -> Option<Excitation> {
        let start = self.r.number("start", self.d);
        let tau = self.r.required_number("tau", self.d);
        let amp = self.r.number("amplitude", self.d);
        self.r.finish(&["start", "tau", "amplitude"], self.d);
        late_onset(self.which, self.run_end, start.as_ref(), self.d);
        let start = start.map_or(Some(0.0), |s| time(s, Time::NonNegative, self.d));
        let tau = tau.and_then(|t| time(t, Time::Positive, self.d));
        let amplitude = amp.map_or(Some(1.0), |a| unit(a, self.d));
        Some(Excitation::FilteredStep {
            start: start?,
            tau: tau?,
            amplitude: amplitude?,
        })
    }
}

/// `outside-run` at `start` when the `<which>` excitation starts at or after the run's end.
fn late_onset(
    which: &str,
    run_end: Option<&RunEnd>,
    start: Option<&Spanned<f64>>,
    d: &mut Diagnostics,
) {
    let (Some(v), Some(run)) = (start, run_end) else {
        return;
    };
    if v.value >= run.end {
        d.push(
            err(
                "outside-run",
                &v.span,
                format!(
                    "the `<{which}>` excitation starts at {} s, after the run: {}",
                    v.value, run.why
                ),
            )
            .with_expected(format!("a start before {} s", run.end)),
        );
    }
}

/// An excitation value in [0, 1], else `out-of-range` at it.
fn unit(v: Spanned<f64>, d: &mut Diagnostics) -> Option<f64> {
    if (0.0..=1.0).contains(&v.value) {
        return Some(v.value);
    }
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

/// Which times a shape attribute takes.
#[derive(Clone, Copy, PartialEq)]
enum Time {
    /// A width or time constant.
    Positive,
    /// A start or lag.
    NonNegative,
}

/// A time (s) of the kind `which`, else `out-of-range` at it.
fn time(v: Spanned<f64>, which: Time, d: &mut Diagnostics) -> Option<f64> {
    let pos = which == Time::Positive;
    if v.value > 0.0 || (!pos && v.value == 0.0) {
        return Some(v.value);
    }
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
