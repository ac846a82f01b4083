//! Locating threshold crossings and extrema inside one accepted step, on its dense output.
//!
//! These work on the continuous extension of a [`StepView`], so they cost no right-hand-side
//! evaluations and force no steps. Their answers are as accurate as the interpolant (4th order
//! for DOPRI5, local error `O(h^5)`) plus the search tolerance.

use super::dense::StepView;

/// Which sign changes count as crossings of `g = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// `g` goes from `< 0` to `>= 0`.
    Rising,
    /// `g` goes from `> 0` to `<= 0`.
    Falling,
    /// Either of the above.
    Either,
}

/// How to search a step for a crossing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossingSearch {
    /// Which sign changes count.
    pub direction: Direction,
    /// Number of equal sub-intervals the step is cut into to bracket sign changes (`>= 1`;
    /// `0` is taken as `1`). With `1` only the end values are compared, so two crossings inside
    /// one step are missed; the DOPRI5 interpolant is a quartic, so 4 brackets every isolated
    /// crossing of a single component.
    pub samples: usize,
    /// Width of the final bracket (unit of `t`); floored at `4 eps |t|`.
    pub t_tol: f64,
}

impl Default for CrossingSearch {
    /// Either direction, 4 sub-intervals, `t_tol = 1e-12`.
    fn default() -> Self {
        Self {
            direction: Direction::Either,
            samples: 4,
            t_tol: 1e-12,
        }
    }
}

/// A located crossing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Time of the crossing: the end of the final bracket on the far side of the threshold,
    /// so `g(t)` has already crossed; within `t_tol` of the crossing of the interpolant.
    pub t: f64,
    /// `true` for a rising crossing, `false` for a falling one.
    pub rising: bool,
}

/// Whether a located extremum is a maximum or a minimum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExtremumKind {
    /// Local maximum.
    Maximum,
    /// Local minimum.
    Minimum,
}

/// A located extremum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremum {
    /// Time of the extremum.
    pub t: f64,
    /// Value of the function there.
    pub value: f64,
}

fn crosses(direction: Direction, ga: f64, gb: f64) -> Option<bool> {
    let rising = ga < 0.0 && gb >= 0.0;
    let falling = ga > 0.0 && gb <= 0.0;
    match direction {
        Direction::Rising if rising => Some(true),
        Direction::Falling if falling => Some(false),
        Direction::Either if rising || falling => Some(rising),
        _ => None,
    }
}

/// Illinois (modified regula falsi) on a bracket `[a, b]` with `g(a)`, `g(b)` of opposite
/// sign or `g(b) = 0`; returns the end of the final bracket on `b`'s side. A bisection step is
/// taken whenever an iteration fails to halve the bracket, so it terminates in at most
/// ~2 log2((b - a) / tol) evaluations.
fn illinois<F: FnMut(f64) -> f64>(
    mut f: F,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    t_tol: f64,
) -> f64 {
    if fb == 0.0 {
        return b;
    }
    let mut side = 0i8;
    let mut bisect = false;
    for _ in 0..200 {
        let width = b - a;
        let tol = t_tol.max(4.0 * f64::EPSILON * a.abs().max(b.abs()));
        if width <= tol {
            break;
        }
        let mut m = if bisect {
            0.5 * (a + b)
        } else {
            b - fb * (b - a) / (fb - fa)
        };
        if !(m > a && m < b) {
            m = 0.5 * (a + b);
        }
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if (fm > 0.0) == (fb > 0.0) {
            b = m;
            fb = fm;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = m;
            fa = fm;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
        bisect = b - a > 0.5 * width;
    }
    b
}

/// First crossing of `g(t, u(t)) = 0` inside the step (`u` the dense output), or `None`.
///
/// `g` receives the time and the interpolated state (in `scratch`, which must have length
/// `dim`; a shorter one returns `None`). Crossings are counted in `(t_old, t_new]`, so one
/// exactly at a step end is reported once, by the step that ends there. Accuracy: `t_tol`
/// plus the interpolant's error divided by `|dg/dt|`.
pub fn locate_crossing<G>(
    view: &StepView<'_>,
    search: &CrossingSearch,
    scratch: &mut [f64],
    mut g: G,
) -> Option<Crossing>
where
    G: FnMut(f64, &[f64]) -> f64,
{
    if scratch.len() < view.dim() {
        return None;
    }
    let scratch = &mut scratch[..view.dim()];
    let mut eval = |t: f64| {
        view.interpolate(t, scratch);
        g(t, scratch)
    };
    let samples = search.samples.max(1);
    let (t0, h) = (view.t_old(), view.h());
    let mut ta = t0;
    let mut ga = eval(ta);
    for k in 1..=samples {
        let tb = if k == samples {
            view.t_new()
        } else {
            t0 + h * k as f64 / samples as f64
        };
        let gb = eval(tb);
        if let Some(rising) = crosses(search.direction, ga, gb) {
            let t = illinois(&mut eval, ta, tb, ga, gb, search.t_tol);
            return Some(Crossing { t, rising });
        }
        ta = tb;
        ga = gb;
    }
    None
}

/// Interior local extremum of `g(t, u(t))` inside the step, or `None` when the largest
/// (smallest) sampled value lies at an end of the step.
///
/// Samples `g` at `samples + 1` equally spaced times (`samples >= 2`; fewer are taken as 2),
/// then refines around the best sample by golden-section search to a bracket of
/// `max(t_tol, sqrt(eps) (t_new - t_old))`. Accuracy: near a smooth extremum `g` is flat, so
/// the time is only resolved to about `sqrt(eps)` relative to the step, but the value is
/// correct to rounding plus the interpolant's error, which is what peak values need. For the
/// time of an extremum of one state component to full precision use
/// [`locate_component_extremum`].
pub fn locate_extremum<G>(
    view: &StepView<'_>,
    kind: ExtremumKind,
    samples: usize,
    t_tol: f64,
    scratch: &mut [f64],
    mut g: G,
) -> Option<Extremum>
where
    G: FnMut(f64, &[f64]) -> f64,
{
    if scratch.len() < view.dim() || view.h() <= 0.0 {
        return None;
    }
    let scratch = &mut scratch[..view.dim()];
    let sign = match kind {
        ExtremumKind::Maximum => -1.0,
        ExtremumKind::Minimum => 1.0,
    };
    // Minimise sign * g.
    let mut cost = |t: f64| {
        view.interpolate(t, scratch);
        sign * g(t, scratch)
    };
    let samples = samples.max(2);
    let (t0, h) = (view.t_old(), view.h());
    let time = |k: usize| {
        if k == samples {
            view.t_new()
        } else {
            t0 + h * k as f64 / samples as f64
        }
    };
    let mut best = (0usize, f64::INFINITY);
    for k in 0..=samples {
        let c = cost(time(k));
        if c < best.1 {
            best = (k, c);
        }
    }
    let k = best.0;
    if k == 0 || k == samples || !best.1.is_finite() {
        return None;
    }
    let (mut a, mut b) = (time(k - 1), time(k + 1));
    let tol = t_tol.max(f64::EPSILON.sqrt() * h);
    let inv_phi = (5f64.sqrt() - 1.0) / 2.0;
    let mut x1 = b - inv_phi * (b - a);
    let mut x2 = a + inv_phi * (b - a);
    let (mut f1, mut f2) = (cost(x1), cost(x2));
    while b - a > tol {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - inv_phi * (b - a);
            f1 = cost(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + inv_phi * (b - a);
            f2 = cost(x2);
        }
    }
    let (t, c) = if f1 <= f2 { (x1, f1) } else { (x2, f2) };
    // The best sample can beat the refined point only through rounding; keep the better.
    let (t, c) = if best.1 < c {
        (time(k), best.1)
    } else {
        (t, c)
    };
    Some(Extremum { t, value: sign * c })
}

/// Interior local extremum of state component `i` inside the step, located as the root of
/// the derivative of the interpolant (sign change of `du_i/dt` from `+` to `-` for a maximum),
/// bracketed on `samples` sub-intervals and refined by Illinois to `t_tol`.
///
/// Accuracy: `t` to `t_tol` as an extremum of the interpolant; against the true solution the
/// error is the derivative error of the interpolant (`O(h^4)` for DOPRI5) divided by
/// `|u_i''|`. `None` if `i >= dim` or no such sign change exists inside the step.
pub fn locate_component_extremum(
    view: &StepView<'_>,
    i: usize,
    kind: ExtremumKind,
    samples: usize,
    t_tol: f64,
) -> Option<Extremum> {
    if i >= view.dim() || view.h() <= 0.0 {
        return None;
    }
    let direction = match kind {
        ExtremumKind::Maximum => Direction::Falling,
        ExtremumKind::Minimum => Direction::Rising,
    };
    let d = |t: f64| view.derivative_component(i, t);
    let samples = samples.max(1);
    let (t0, h) = (view.t_old(), view.h());
    let mut ta = t0;
    let mut da = d(ta);
    for k in 1..=samples {
        let tb = if k == samples {
            view.t_new()
        } else {
            t0 + h * k as f64 / samples as f64
        };
        let db = d(tb);
        if crosses(direction, da, db).is_some() {
            // A derivative root at the very end is the next step's business.
            if db == 0.0 && k == samples {
                return None;
            }
            let t = illinois(d, ta, tb, da, db, t_tol);
            return Some(Extremum {
                t,
                value: view.interpolate_component(i, t),
            });
        }
        ta = tb;
        da = db;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step whose interpolant is `u(t) = y_old + s q1 + s(1-s) q2 + ...` with chosen q's.
    fn view_of<'a>(
        y0: &'a [f64],
        y1: &'a [f64],
        q: [&'a [f64]; 4],
        t0: f64,
        t1: f64,
    ) -> StepView<'a> {
        StepView {
            t_old: t0,
            t_new: t1,
            y_old: y0,
            y_new: y1,
            q,
        }
    }

    #[test]
    fn crossing_of_linear_interpolant_is_exact() {
        // u(t) = t on [0, 1]: q1 = 1, rest 0.
        let (y0, y1, q1, z) = ([0.0], [1.0], [1.0], [0.0]);
        let v = view_of(&y0, &y1, [&q1, &z, &z, &z], 0.0, 1.0);
        let mut s = [0.0];
        let c = locate_crossing(&v, &CrossingSearch::default(), &mut s, |_, u| u[0] - 0.3).unwrap();
        assert!((c.t - 0.3).abs() < 1e-12, "{}", c.t);
        assert!(c.rising);
        // Wrong direction: none.
        let search = CrossingSearch {
            direction: Direction::Falling,
            ..CrossingSearch::default()
        };
        assert!(locate_crossing(&v, &search, &mut s, |_, u| u[0] - 0.3).is_none());
    }

    #[test]
    fn double_crossing_inside_one_step_needs_samples() {
        // u(s) = s(1-s) * 4 (peak 1 at s = 0.5): q1 = 0, q2 = 4.
        let (y0, y1, q1, q2, z) = ([0.0], [0.0], [0.0], [4.0], [0.0]);
        let v = view_of(&y0, &y1, [&q1, &q2, &z, &z], 0.0, 1.0);
        let mut s = [0.0];
        let one = CrossingSearch {
            samples: 1,
            ..CrossingSearch::default()
        };
        assert!(locate_crossing(&v, &one, &mut s, |_, u| u[0] - 0.75).is_none());
        let c =
            locate_crossing(&v, &CrossingSearch::default(), &mut s, |_, u| u[0] - 0.75).unwrap();
        // 4 s (1 - s) = 0.75 -> s = 0.25.
        assert!((c.t - 0.25).abs() < 1e-12, "{}", c.t);
        let m = locate_extremum(&v, ExtremumKind::Maximum, 8, 0.0, &mut s, |_, u| u[0]).unwrap();
        assert!((m.t - 0.5).abs() < 1e-7, "{}", m.t);
        assert!((m.value - 1.0).abs() < 1e-15);
        let m = locate_component_extremum(&v, 0, ExtremumKind::Maximum, 4, 1e-14).unwrap();
        assert!((m.t - 0.5).abs() < 1e-13, "{}", m.t);
        assert!(locate_component_extremum(&v, 0, ExtremumKind::Minimum, 4, 1e-14).is_none());
        assert!(locate_component_extremum(&v, 1, ExtremumKind::Maximum, 4, 1e-14).is_none());
    }
}
