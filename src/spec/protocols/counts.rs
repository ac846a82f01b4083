//! The counts each protocol derives from the file's numbers (series rows, sweep angles,
//! simulations), refused beyond [`crate::limits`] at the attribute that makes them large: the
//! `output_interval` when the file gives one, else the `duration`, `speeds_deg_s` or
//! `step_deg` (a protocol's own `<integrator>` is checked against its own interval too).

use super::{err, ProtocolSpec, TorqueAngle};
use crate::diagnostics::{Diagnostics, Span};
use crate::limits::{
    grid_points, round_up_3, MAX_SERIES_ROWS, MAX_SIMULATIONS_PER_PROTOCOL, MAX_SWEEP_POINTS,
};
use crate::spec::xml::Element;

/// An output interval in force (s) and where it is written (`None`: the default).
#[derive(Clone, Debug)]
pub(super) struct Interval {
    pub dt: f64,
    pub span: Option<Span>,
}

impl Interval {
    /// The interval an `<integrator>` element sets (`dt` when in force), with its span.
    pub(super) fn of(el: Option<&Element>, dt: f64) -> Interval {
        Interval {
            dt,
            span: el
                .and_then(|e| e.attr("output_interval"))
                .map(|a| a.value_span.clone()),
        }
    }
}

/// Every count of protocol `p` (the element `c`) under the file's interval `file`.
pub(super) fn check_counts(p: &ProtocolSpec, c: &Element, file: &Interval, d: &mut Diagnostics) {
    series_rows(p, c, file, d);
    if let ProtocolSpec::TorqueAngle(t) = p {
        sweep_points(t, d);
    }
    simulations(p, d);
}

/// The longest run of a time-domain protocol (s) and the attribute that sets it.
fn longest_run(p: &ProtocolSpec) -> Option<(f64, Span)> {
    match p {
        ProtocolSpec::Twitch(t) => Some((t.duration.value, t.duration.span.clone())),
        ProtocolSpec::RapidIsometric(r) => Some((r.duration.value, r.duration.span.clone())),
        ProtocolSpec::Isokinetic(k) => {
            let slowest = k.speeds.iter().copied().reduce(f64::min)?;
            let t = (k.range.to - k.range.from).abs() / slowest;
            Some((t, k.speeds_span.clone()))
        }
        ProtocolSpec::TorqueAngle(_) => None,
    }
}

/// The series of the longest run at the file's interval and at the protocol's own.
fn series_rows(p: &ProtocolSpec, c: &Element, file: &Interval, d: &mut Diagnostics) {
    let Some((t, run_span)) = longest_run(p) else {
        return;
    };
    let own = p
        .common()
        .integrator
        .as_ref()
        .map(|i| Interval::of(c.child("integrator"), i.output_interval));
    for dt in std::iter::once(file.clone()).chain(own) {
        if grid_points(t, dt.dt, MAX_SERIES_ROWS).is_some() {
            continue;
        }
        let span = dt.span.unwrap_or(run_span.clone());
        d.push(
            err(
                "too-many-samples",
                &span,
                format!(
                    "protocol `{}` runs {t} s; at an output interval of {} s its series would \
                     have {:.3e} rows, more than the limit of {MAX_SERIES_ROWS}",
                    p.name().value,
                    dt.dt,
                    t / dt.dt
                ),
            )
            .with_expected(format!(
                "an output_interval of at least {:.2e} s for this run",
                round_up_3(t / (MAX_SERIES_ROWS - 1) as f64)
            )),
        );
        break;
    }
}

/// The angles of a torque-angle sweep.
fn sweep_points(p: &TorqueAngle, d: &mut Diagnostics) {
    let (range, step) = ((p.range.to - p.range.from).abs(), p.step.value);
    if grid_points(range, step, MAX_SWEEP_POINTS).is_some() {
        return;
    }
    d.push(
        err(
            "too-many-samples",
            &p.step.span,
            format!(
                "protocol `{}` sweeps {} deg in steps of {} deg: {:.3e} angles, more than the \
                 limit of {MAX_SWEEP_POINTS}",
                p.common.name.value,
                range.to_degrees(),
                step.to_degrees(),
                range / step
            ),
        )
        .with_expected(format!(
            "a step_deg of at least {:.2e}",
            round_up_3(range.to_degrees() / (MAX_SWEEP_POINTS - 1) as f64)
        )),
    );
}

/// The simulations a protocol asks for: one per test, times speeds and modes for an
/// isokinetic one.
fn simulations(p: &ProtocolSpec, d: &mut Diagnostics) {
    let (per_test, span) = match p {
        ProtocolSpec::Isokinetic(k) => (
            k.speeds.len().saturating_mul(k.modes.len()),
            k.speeds_span.clone(),
        ),
        _ => (1, p.common().span.clone()),
    };
    let tests = p.tests().len();
    let sims = tests.saturating_mul(per_test);
    if sims <= MAX_SIMULATIONS_PER_PROTOCOL {
        return;
    }
    d.push(
        err(
            "too-many-simulations",
            &span,
            format!(
                "protocol `{}` asks for {sims} simulations ({tests} test(s) x {per_test}), more \
                 than the limit of {MAX_SIMULATIONS_PER_PROTOCOL}",
                p.name().value
            ),
        )
        .with_expected("fewer tests, speeds or modes"),
    );
}
