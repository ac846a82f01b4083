//! The step loop shared by both methods: validation, segments between breakpoints, step-size
//! clipping, initial step estimation, observer calls and statistics.

use super::dense::StepView;
use super::error::{IntegrateError, NonFiniteQuantity};
use super::settings::{
    AbsoluteTolerance, ErrorNorm, ObserverAction, Outcome, Settings, Span, Stats,
};
use super::system::OdeSystem;

/// Buffers every method needs, sized once for the dimension.
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    /// Accepted state at the current time.
    pub y: Vec<f64>,
    /// State at the start of the last accepted step.
    pub y_old: Vec<f64>,
    /// Candidate state at the end of the step being attempted.
    pub y_new: Vec<f64>,
    /// `f(t, y)` at the current accepted state.
    pub f0: Vec<f64>,
    /// Absolute tolerance per component for the current run.
    pub atol: Vec<f64>,
    /// Norm of the scaled error estimate for the current run.
    pub norm: ErrorNorm,
    /// Dense-output coefficients of the last accepted step.
    pub q: [Vec<f64>; 4],
    /// Scratch for the initial-step estimate.
    pub scratch_y: Vec<f64>,
    /// Scratch for the initial-step estimate.
    pub scratch_f: Vec<f64>,
    /// Counters of the current (or last) run.
    pub stats: Stats,
}

impl Workspace {
    pub fn new(n: usize) -> Self {
        Self {
            y: vec![0.0; n],
            y_old: vec![0.0; n],
            y_new: vec![0.0; n],
            f0: vec![0.0; n],
            atol: vec![0.0; n],
            norm: ErrorNorm::Rms,
            q: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            scratch_y: vec![0.0; n],
            scratch_f: vec![0.0; n],
            stats: Stats::default(),
        }
    }

    pub fn dim(&self) -> usize {
        self.y.len()
    }

    /// Weighted RMS norm `sqrt(mean (e_i / sc_i)^2)` or max norm `max |e_i / sc_i|`, with
    /// `sc_i = atol_i + rtol max(|y_i|, |y_new_i|)`.
    pub fn error_norm(&self, err: &[f64], rtol: f64) -> f64 {
        let n = self.dim();
        if n == 0 {
            return 0.0;
        }
        let mut sum = 0.0;
        let mut max = 0.0f64;
        for i in 0..n {
            let sc = self.atol[i] + rtol * self.y[i].abs().max(self.y_new[i].abs());
            let r = err[i] / sc;
            sum += r * r;
            max = max.max(r.abs());
        }
        match self.norm {
            ErrorNorm::Rms => (sum / n as f64).sqrt(),
            // NaN stays NaN (rejected as a non-finite error estimate).
            ErrorNorm::Max => {
                if sum.is_nan() {
                    f64::NAN
                } else {
                    max
                }
            }
        }
    }
}

/// Times of one step attempt.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepTimes {
    /// Start of the step.
    pub t: f64,
    /// Step size.
    pub h: f64,
    /// Time the right-hand side is evaluated at for stages with `c = 1`: `t + h`, or the
    /// largest `f64` below `t + h` when the step ends on a breakpoint.
    pub t_end_eval: f64,
    /// Whether the step ends exactly on the end of its segment (breakpoint or final time).
    pub ends_segment: bool,
}

/// Result of one step attempt.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Attempt {
    /// Finite weighted error norm of the candidate in `Workspace::y_new`.
    Error(f64),
    /// A trial stage gave a non-finite value, or the step matrix was singular; retry smaller.
    Failed(Option<(f64, usize)>),
}

/// One integration method plugged into [`drive`].
pub(crate) trait Scheme {
    /// Order used by the initial-step estimate (order of the error estimator + 1).
    const ESTIMATOR_ORDER: i32;

    /// Forget controller history (at the start of a run and after each breakpoint).
    fn reset(&mut self);

    /// Compute the candidate `ws.y_new` for the step `times` from `ws.y`, `ws.f0`.
    fn attempt<S: OdeSystem>(
        &mut self,
        ws: &mut Workspace,
        system: &mut S,
        times: &StepTimes,
        rtol: f64,
    ) -> Result<Attempt, IntegrateError<S::Error>>;

    /// The attempt was accepted: fill `ws.q` (dense output, using `ws.y` as the old state and
    /// `ws.y_new` as the new one) and prepare `ws.f0` for the next step inside the segment
    /// (`f(t+h, y_new)`); not needed when `times.ends_segment`.
    fn accept<S: OdeSystem>(
        &mut self,
        ws: &mut Workspace,
        system: &mut S,
        times: &StepTimes,
    ) -> Result<(), IntegrateError<S::Error>>;

    /// Next step size after an accepted step of size `h` with error norm `err`.
    fn next_after_accept(&mut self, err: f64, h: f64) -> f64;

    /// Step size to retry with after a rejected step of size `h` with error norm `err`.
    fn next_after_reject(&mut self, err: f64, h: f64) -> f64;
}

/// Evaluate `dydt = f(t, y)`, counting it and wrapping the system's error.
pub(crate) fn eval<S: OdeSystem>(
    system: &mut S,
    stats: &mut Stats,
    t: f64,
    y: &[f64],
    dydt: &mut [f64],
) -> Result<(), IntegrateError<S::Error>> {
    stats.rhs_evaluations += 1;
    system
        .rhs(t, y, dydt)
        .map_err(|source| IntegrateError::System { t, source })
}

/// Index of the first non-finite entry.
pub(crate) fn first_non_finite(v: &[f64]) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

/// Largest `f64` strictly below a finite `x` (`f64::next_down`, written out for older Rust).
pub(crate) fn next_below(x: f64) -> f64 {
    if x == 0.0 {
        return -f64::from_bits(1);
    }
    let bits = x.to_bits();
    if x > 0.0 {
        f64::from_bits(bits - 1)
    } else {
        f64::from_bits(bits + 1)
    }
}

fn validate<S: OdeSystem>(
    ws: &mut Workspace,
    system: &S,
    span: &Span<'_>,
    y: &[f64],
    settings: &Settings,
) -> Result<(), IntegrateError<S::Error>> {
    let n = ws.dim();
    let mismatch = |what, found| IntegrateError::DimensionMismatch {
        what,
        expected: n,
        found,
    };
    if system.dim() != n {
        return Err(mismatch("system", system.dim()));
    }
    if y.len() != n {
        return Err(mismatch("initial state", y.len()));
    }
    let invalid = |reason| Err(IntegrateError::InvalidSettings { reason });
    if !(span.t_start.is_finite() && span.t_end.is_finite()) {
        return invalid("start and end times must be finite");
    }
    if span.t_end < span.t_start {
        return invalid("end time is before start time (only forward integration)");
    }
    if span.breakpoints.iter().any(|b| !b.is_finite()) {
        return invalid("breakpoints must be finite");
    }
    if span.breakpoints.windows(2).any(|w| w[1] < w[0]) {
        return invalid("breakpoints must be sorted ascending");
    }
    if !(settings.rtol.is_finite() && settings.rtol >= 0.0) {
        return invalid("relative tolerance must be finite and >= 0");
    }
    ws.norm = settings.norm;
    match &settings.atol {
        AbsoluteTolerance::Scalar(a) => ws.atol.iter_mut().for_each(|x| *x = *a),
        AbsoluteTolerance::PerComponent(v) => {
            if v.len() != n {
                return Err(mismatch("absolute tolerance", v.len()));
            }
            ws.atol.copy_from_slice(v);
        }
    }
    if ws.atol.iter().any(|a| !(a.is_finite() && *a >= 0.0)) {
        return invalid("absolute tolerances must be finite and >= 0");
    }
    if settings.rtol == 0.0 && ws.atol.contains(&0.0) {
        return invalid("relative and absolute tolerance are both zero for a component");
    }
    if !(settings.h_min >= 0.0 && settings.h_min.is_finite()) {
        return invalid("minimum step must be finite and >= 0");
    }
    if settings.h_max.is_nan() || settings.h_max <= 0.0 || settings.h_max < settings.h_min {
        return invalid("maximum step must be > 0 and >= the minimum step");
    }
    if let Some(h) = settings.initial_step {
        if !(h.is_finite() && h > 0.0) {
            return invalid("initial step must be finite and > 0");
        }
    }
    if let Some(i) = first_non_finite(y) {
        return Err(IntegrateError::NonFinite {
            t: span.t_start,
            component: i,
            quantity: NonFiniteQuantity::State,
        });
    }
    Ok(())
}

/// The stretch between breakpoints (or the final time) a step loop runs through without a
/// restart: the right-hand side is smooth inside it.
#[derive(Debug, Clone, Copy)]
struct Segment {
    /// Where the segment starts (the current time).
    start: f64,
    /// Where it ends: the next breakpoint or the final time.
    end: f64,
}

/// Initial step estimate (Hairer's `HINIT`, Solving ODEs I, II.4): a first guess from
/// `||y|| / ||f||`, one explicit Euler probe for the second derivative, then
/// `h = (0.01 / max(||f'||, ||f||))^(1/p)`. Returns `None` when both derivative norms vanish
/// (no information: the caller picks a fallback). `order` is the method's
/// [`Scheme::ESTIMATOR_ORDER`]; the estimate stays inside `segment` and below `settings.h_max`.
fn estimate_initial_step<S: OdeSystem>(
    ws: &mut Workspace,
    system: &mut S,
    segment: Segment,
    order: i32,
    settings: &Settings,
) -> Result<Option<f64>, IntegrateError<S::Error>> {
    let (t, t_limit) = (segment.start, segment.end);
    let (rtol, h_max) = (settings.rtol, settings.h_max);
    let n = ws.dim();
    if n == 0 {
        return Ok(None);
    }
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..n {
        let sc = ws.atol[i] + rtol * ws.y[i].abs();
        dnf += (ws.f0[i] / sc).powi(2);
        dny += (ws.y[i] / sc).powi(2);
    }
    let (dnf, dny) = ((dnf / n as f64).sqrt(), (dny / n as f64).sqrt());
    let mut h = if dnf <= 1e-5 || dny <= 1e-5 {
        1e-6
    } else {
        0.01 * dny / dnf
    };
    h = h.min(h_max).min(t_limit - t);
    for i in 0..n {
        ws.scratch_y[i] = ws.y[i] + h * ws.f0[i];
    }
    // The probe must stay inside the segment, where f is smooth.
    let t_probe = (t + h).min(next_below(t_limit));
    eval(
        system,
        &mut ws.stats,
        t_probe,
        &ws.scratch_y,
        &mut ws.scratch_f,
    )?;
    let mut der2 = 0.0;
    for i in 0..n {
        let sc = ws.atol[i] + rtol * ws.y[i].abs();
        der2 += ((ws.scratch_f[i] - ws.f0[i]) / sc).powi(2);
    }
    let der2 = (der2 / n as f64).sqrt() / h;
    let der12 = der2.max(dnf);
    if !der12.is_finite() || der12 <= 1e-15 {
        return Ok(None);
    }
    let h1 = (0.01 / der12).powf(1.0 / f64::from(order));
    Ok(Some((100.0 * h).min(h1).min(h_max)))
}

/// Fresh `f0 = f(t, y)` at the start of a segment, checked for finiteness.
fn start_segment<S: OdeSystem>(
    ws: &mut Workspace,
    system: &mut S,
    t: f64,
) -> Result<(), IntegrateError<S::Error>> {
    eval(system, &mut ws.stats, t, &ws.y, &mut ws.f0)?;
    if let Some(i) = first_non_finite(&ws.f0) {
        return Err(IntegrateError::NonFinite {
            t,
            component: i,
            quantity: NonFiniteQuantity::Derivative,
        });
    }
    Ok(())
}

/// Integrate `system` over `span` from the state `y` (overwritten with the final state),
/// calling `observer` after every accepted step.
pub(crate) fn drive<M, S, O>(
    method: &mut M,
    ws: &mut Workspace,
    system: &mut S,
    span: &Span<'_>,
    y: &mut [f64],
    settings: &Settings,
    mut observer: O,
) -> Result<Outcome, IntegrateError<S::Error>>
where
    M: Scheme,
    S: OdeSystem,
    O: FnMut(&StepView<'_>) -> ObserverAction,
{
    ws.stats = Stats::default();
    validate(ws, system, span, y, settings)?;
    ws.y.copy_from_slice(y);
    let mut t = span.t_start;
    let mut attempts = 0usize;
    // Proposal carried over a breakpoint (the unclipped step size before landing on it).
    let mut carried: Option<f64> = settings.initial_step;
    let mut first_segment = true;
    let mut bp_iter = span
        .breakpoints
        .iter()
        .copied()
        .filter(|b| *b > span.t_start && *b < span.t_end)
        .peekable();

    while t < span.t_end {
        // Segment end: next distinct breakpoint, or the final time.
        let (seg_end, is_breakpoint) = loop {
            match bp_iter.next() {
                Some(b) if b <= t => continue,
                Some(b) => break (b, true),
                None => break (span.t_end, false),
            }
        };
        if !first_segment {
            ws.stats.restarts += 1;
        }
        start_segment(ws, system, t)?;
        method.reset();
        let segment = Segment {
            start: t,
            end: seg_end,
        };
        let estimate = estimate_initial_step(ws, system, segment, M::ESTIMATOR_ORDER, settings)?;
        let mut h = match (first_segment, carried, estimate) {
            (true, Some(h0), _) => h0,
            (_, Some(hc), Some(he)) => hc.min(he),
            (_, Some(hc), None) => hc,
            (_, None, Some(he)) => he,
            (_, None, None) => 1e-6_f64.max(1e-3 * (seg_end - t)),
        }
        .min(settings.h_max);
        first_segment = false;
        let mut last_failure: Option<(f64, usize)> = None;

        while t < seg_end {
            if h < settings.h_min || h <= 10.0 * f64::EPSILON * t.abs() || !h.is_finite() {
                return Err(match last_failure {
                    Some((tf, component)) => IntegrateError::NonFinite {
                        t: tf,
                        component,
                        quantity: NonFiniteQuantity::Derivative,
                    },
                    None => IntegrateError::StepSizeUnderflow { t, h },
                });
            }
            if attempts >= settings.max_steps {
                return Err(IntegrateError::TooManySteps { t, count: attempts });
            }
            attempts += 1;
            let h_unclipped = h;
            let ends_segment = t + 1.01 * h >= seg_end;
            let (h_try, t_new) = if ends_segment {
                (seg_end - t, seg_end)
            } else {
                (h, t + h)
            };
            let times = StepTimes {
                t,
                h: h_try,
                t_end_eval: if ends_segment && is_breakpoint {
                    next_below(seg_end)
                } else {
                    t_new
                },
                ends_segment,
            };
            match method.attempt(ws, system, &times, settings.rtol)? {
                Attempt::Error(err) if err <= 1.0 => {
                    method.accept(ws, system, &times)?;
                    std::mem::swap(&mut ws.y_old, &mut ws.y);
                    std::mem::swap(&mut ws.y, &mut ws.y_new);
                    ws.stats.accepted_steps += 1;
                    last_failure = None;
                    let h_next = method.next_after_accept(err, h_try);
                    h = if ends_segment {
                        h_next.max(h_unclipped)
                    } else {
                        h_next
                    }
                    .min(settings.h_max);
                    let view = StepView {
                        t_old: t,
                        t_new,
                        y_old: &ws.y_old,
                        y_new: &ws.y,
                        q: [&ws.q[0], &ws.q[1], &ws.q[2], &ws.q[3]],
                    };
                    t = t_new;
                    if observer(&view) == ObserverAction::Stop {
                        y.copy_from_slice(&ws.y);
                        return Ok(Outcome {
                            t,
                            stopped_by_observer: true,
                            stats: ws.stats,
                        });
                    }
                }
                Attempt::Error(err) => {
                    ws.stats.rejected_steps += 1;
                    h = method.next_after_reject(err, h_try);
                }
                Attempt::Failed(info) => {
                    ws.stats.rejected_steps += 1;
                    last_failure = info;
                    h = 0.1 * h_try;
                }
            }
        }
        carried = Some(h);
    }
    y.copy_from_slice(&ws.y);
    Ok(Outcome {
        t,
        stopped_by_observer: false,
        stats: ws.stats,
    })
}
