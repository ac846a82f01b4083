//! Isometric exertions (Thelen 2003, Methods, "Ankle Simulations"): the joint locked at the
//! test angle, the agonists excited from their onset. [`hold`] is the run and the measures
//! every isometric kind shares (peak torque and its time, resting torque); [`rapid`] adds the
//! rapid-isometric T50 (Table 4: onset to the first rise through `t50_fraction` of the peak,
//! Fig. 2); the twitch measures are in [`super::twitch`].

use crate::simulate::{ExcitationFn, Motion, SimError};
use crate::spec::protocols::RapidIsometric;

use super::key::{Quantity, SeriesKey};
use super::measure::{exert, unmeasurable, Context, Exerted, Exertion};
use super::{Outcome, Series};

/// An isometric run with its shared measures in `out`.
pub struct Held<'a> {
    pub run: Exerted<'a>,
    pub key: SeriesKey,
    pub out: Outcome,
    /// Time (s) and value (N m) of the peak torque.
    pub t_peak: f64,
    pub peak: f64,
    /// Onset of the agonists' excitation (s).
    pub t_on: f64,
    /// s
    pub duration: f64,
}

/// Onset of an excitation (s).
fn onset(e: &ExcitationFn) -> f64 {
    match e {
        ExcitationFn::Shape(s) => s.onset(),
        ExcitationFn::Table { .. } | ExcitationFn::Callback(_) => 0.0,
    }
}

/// Lock the tested joint at `angle` (rad), run for `duration` (s), and measure the peak torque,
/// its time, the resting torque and the angle. A peak at or before the agonists' onset makes every time
/// measured from the onset meaningless: `timed` (the kind's first timed quantity) is then
/// unmeasurable.
pub fn hold<'a>(
    cx: &Context<'a>,
    angle: f64,
    duration: f64,
    timed: Quantity,
) -> Result<Held<'a>, SimError> {
    let mut q = cx.base_q();
    q[cx.direction.coordinate] = angle;
    let motions = q.iter().map(|v| Motion::Locked(*v)).collect();
    let mut run = exert(
        cx,
        Exertion {
            reference_q: q,
            motions,
            duration,
        },
    )?;
    let (t_peak, peak) = run.peak()?;
    let key = SeriesKey::new(&cx.protocol.name().value, &cx.direction.name, None);
    let mut out = Outcome {
        stats: run.stats,
        ..Default::default()
    };
    let t_on = onset(&run.agonist_excitation());
    out.insert(key.measure(Quantity::PeakTorque), peak);
    out.insert(key.measure(Quantity::PeakTime), t_peak);
    out.insert(key.measure(Quantity::RestingTorque), run.resting);
    out.insert(key.measure(Quantity::Angle), angle);
    if !(t_peak > t_on) {
        return Err(unmeasurable(
            timed.name(),
            format!(
                "torque peaked at t = {t_peak} s, not after the agonists' onset at {t_on} s \
                 (the excitation never raised it)"
            ),
        ));
    }
    Ok(Held {
        run,
        key,
        out,
        t_peak,
        peak,
        t_on,
        duration,
    })
}

/// A rapid isometric exertion of `p` at `angle` (rad): the shared measures and T50.
pub fn rapid(cx: &Context<'_>, p: &RapidIsometric, angle: f64) -> Result<Outcome, SimError> {
    let mut h = hold(cx, angle, p.duration.value, Quantity::T50)?;
    let fraction = p.t50_fraction;
    let level = fraction * h.peak;
    let t50 = h.run.crossing(h.t_on, level, true)?.ok_or_else(|| {
        unmeasurable(
            Quantity::T50.name(),
            format!(
                "torque never rose through {fraction} of its peak ({level:.6} N m) after the \
                 onset at {} s",
                h.t_on
            ),
        )
    })?;
    h.out.insert(h.key.measure(Quantity::T50), t50 - h.t_on);
    finish(cx, h)
}

/// The outcome with the series on the file's output grid (time, agonist excitation, torque),
/// unless the run skips series.
pub fn finish(cx: &Context<'_>, mut h: Held<'_>) -> Result<Outcome, SimError> {
    if cx.opts.skip_series {
        return Ok(h.out);
    }
    let dt = cx.study.integrator.output_interval;
    let n = (h.duration / dt).round() as usize;
    let (ts, taus) = h.run.sampled_torque(dt, n, h.duration)?;
    let exc = h.run.agonist_excitation();
    let us = ts.iter().map(|t| exc.value(*t)).collect();
    h.out.series.insert(
        h.key,
        Series {
            columns: vec![
                ("time_s".into(), ts),
                ("agonist_excitation".into(), us),
                ("torque_nm".into(), taus),
            ],
        },
    );
    Ok(h.out)
}
