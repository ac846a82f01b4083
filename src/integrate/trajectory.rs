//! A whole solution kept as its integrator steps with their dense output, so that outputs on
//! any grid, peaks, threshold crossings and integrals are taken from the continuous solution
//! after the run, without forcing steps.
//!
//! Each step stores `t_old`, `t_new`, `y_old` and the four coefficient vectors of the
//! integrator's continuous extension `u(t) = y_old + s (q1 + (1 - s) (q2 + s (q3 + (1 - s) q4)))`
//! with `s = (t - t_old) / h` (see [`StepView`]).
//!
//! This is musclesim's one implementation of event searches on a solution (it replaced a
//! per-step set, `integrate/events.rs`, that only tests used): a search here sees the steps on
//! both sides of a step end, so a peak or crossing that falls on a step boundary, where a
//! per-step search looks at two half-brackets and finds neither, is still located. The
//! protocols' measures (`protocol::measure`) are built on it. Accuracy: the interpolant's
//! (4th order for DOPRI5, 3rd for RODAS) plus the search tolerance `t_tol`.

use super::dense::StepView;

/// Dense solution of one run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    dim: usize,
    /// (t_old, t_new) per step.
    times: Vec<(f64, f64)>,
    /// Per step: y_old, q1, q2, q3, q4 (5 * dim values).
    coeffs: Vec<f64>,
}

/// Nodes and weights of 3-point Gauss-Legendre quadrature on [0, 1] (exact for degree 5).
const GAUSS3: [(f64, f64); 3] = [
    (0.112_701_665_379_258_3, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

impl Trajectory {
    pub fn new(dim: usize) -> Self {
        Trajectory {
            dim,
            times: Vec::new(),
            coeffs: Vec::new(),
        }
    }

    pub fn clear(&mut self) {
        self.times.clear();
        self.coeffs.clear();
    }

    /// Record one accepted step.
    pub fn push(&mut self, view: &StepView<'_>) {
        self.times.push((view.t_old(), view.t_new()));
        self.coeffs.extend_from_slice(view.y_old());
        for q in view.coefficients() {
            self.coeffs.extend_from_slice(q);
        }
    }

    pub fn dim(&self) -> usize {
        self.dim
    }

    pub fn steps(&self) -> usize {
        self.times.len()
    }

    pub fn t_start(&self) -> f64 {
        self.times.first().map(|t| t.0).unwrap_or(0.0)
    }

    pub fn t_end(&self) -> f64 {
        self.times.last().map(|t| t.1).unwrap_or(0.0)
    }

    /// (t_old, t_new) of step `k`.
    pub fn step_times(&self, k: usize) -> (f64, f64) {
        self.times[k]
    }

    /// Index of the step containing t (the first one whose end is >= t).
    pub fn step_at(&self, t: f64) -> usize {
        let k = self.times.partition_point(|(_, b)| *b < t);
        k.min(self.times.len().saturating_sub(1))
    }

    /// The state at time t (clamped to the solution's span), into `out`.
    pub fn state_at(&self, t: f64, out: &mut [f64]) {
        if self.times.is_empty() {
            return;
        }
        let k = self.step_at(t);
        self.state_in_step(k, t, out);
    }

    /// The state at t using step k's interpolant (t clamped to the step).
    pub fn state_in_step(&self, k: usize, t: f64, out: &mut [f64]) {
        let (t0, t1) = self.times[k];
        let h = t1 - t0;
        let s = if h > 0.0 {
            ((t - t0) / h).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let n = self.dim;
        let base = 5 * n * k;
        let c = &self.coeffs[base..base + 5 * n];
        for i in 0..n.min(out.len()) {
            let (y0, q1, q2, q3, q4) = (c[i], c[n + i], c[2 * n + i], c[3 * n + i], c[4 * n + i]);
            out[i] = y0 + s * (q1 + (1.0 - s) * (q2 + s * (q3 + (1.0 - s) * q4)));
        }
    }

    /// The global maximum of g(t, y(t)) over the solution: g is evaluated at every step end
    /// (plus `samples - 1` interior points per step when `samples > 1`), then the best sample's
    /// neighbourhood (the steps on both sides of it) is refined by golden-section search on the
    /// interpolant to `t_tol`. For a function that is unimodal around its maximum, the best step
    /// end is an end of the step holding the maximum, so the search cannot miss it. Returns (t, g).
    pub fn maximum<G, E>(&self, samples: usize, t_tol: f64, mut g: G) -> Result<(f64, f64), E>
    where
        G: FnMut(f64, &[f64]) -> Result<f64, E>,
    {
        let mut y = vec![0.0; self.dim];
        if self.steps() == 0 {
            return Ok((self.t_start(), f64::NEG_INFINITY));
        }
        let samples = samples.max(1);
        // (t, value, step index)
        let mut best = (self.t_start(), f64::NEG_INFINITY, 0usize);
        for k in 0..self.steps() {
            let (t0, t1) = self.times[k];
            let first = if k == 0 { 0 } else { 1 };
            for j in first..=samples {
                let t = t0 + (t1 - t0) * j as f64 / samples as f64;
                self.state_in_step(k, t, &mut y);
                let v = g(t, &y)?;
                if v > best.1 {
                    best = (t, v, k);
                }
            }
        }
        let k = best.2;
        let (t0, t1) = self.times[k];
        let dt = (t1 - t0) / samples as f64;
        let mut a = (best.0 - dt).max(t0);
        let mut b = (best.0 + dt).min(t1);
        if best.0 <= t0 + 0.5 * dt && k > 0 {
            let (p0, p1) = self.times[k - 1];
            a = (p1 - (p1 - p0) / samples as f64).max(p0);
        }
        if best.0 >= t1 - 0.5 * dt && k + 1 < self.steps() {
            let (n0, n1) = self.times[k + 1];
            b = (n0 + (n1 - n0) / samples as f64).min(n1);
        }
        let inv_phi = (5f64.sqrt() - 1.0) / 2.0;
        let mut eval = |t: f64| -> Result<f64, E> {
            let k = self.step_at(t);
            self.state_in_step(k, t, &mut y);
            g(t, &y)
        };
        let mut c = b - inv_phi * (b - a);
        let mut d = a + inv_phi * (b - a);
        let mut fc = eval(c)?;
        let mut fd = eval(d)?;
        let mut iter = 0;
        while (b - a) > t_tol && iter < 200 {
            if fc > fd {
                b = d;
                d = c;
                fd = fc;
                c = b - inv_phi * (b - a);
                fc = eval(c)?;
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + inv_phi * (b - a);
                fd = eval(d)?;
            }
            iter += 1;
        }
        let (t, v) = if fc > fd { (c, fc) } else { (d, fd) };
        if v >= best.1 {
            Ok((t, v))
        } else {
            Ok((best.0, best.1))
        }
    }

    /// The first time after `after` where g(t, y(t)) crosses `level` in the given direction
    /// (`rising`: from below to at-or-above), located by bisection on the interpolant to
    /// `t_tol`. `None` when it never does.
    pub fn first_crossing<G, E>(
        &self,
        after: f64,
        level: f64,
        rising: bool,
        samples: usize,
        t_tol: f64,
        mut g: G,
    ) -> Result<Option<f64>, E>
    where
        G: FnMut(f64, &[f64]) -> Result<f64, E>,
    {
        let mut y = vec![0.0; self.dim];
        let samples = samples.max(1);
        let crossed = |v: f64| if rising { v >= level } else { v <= level };
        let first = self.step_at(after);
        let mut prev: Option<(f64, f64)> = None;
        for k in first..self.steps() {
            let (t0, t1) = self.times[k];
            for j in 0..=samples {
                let t = t0 + (t1 - t0) * j as f64 / samples as f64;
                if t < after {
                    continue;
                }
                self.state_in_step(k, t, &mut y);
                let v = g(t, &y)?;
                if crossed(v) {
                    let Some((ta, _)) = prev else {
                        return Ok(Some(t));
                    };
                    // Bisection in [ta, t] on this step's interpolant.
                    let (mut a, mut b) = (ta, t);
                    while b - a > t_tol {
                        let m = 0.5 * (a + b);
                        let km = self.step_at(m);
                        self.state_in_step(km, m, &mut y);
                        if crossed(g(m, &y)?) {
                            b = m;
                        } else {
                            a = m;
                        }
                    }
                    return Ok(Some(0.5 * (a + b)));
                }
                prev = Some((t, v));
            }
        }
        Ok(None)
    }

    /// The integral of g(t, y(t)) over [a, b] by 3-point Gauss-Legendre on every step piece.
    pub fn integral<G, E>(&self, a: f64, b: f64, mut g: G) -> Result<f64, E>
    where
        G: FnMut(f64, &[f64]) -> Result<f64, E>,
    {
        let mut y = vec![0.0; self.dim];
        let mut sum = 0.0;
        for k in 0..self.steps() {
            let (t0, t1) = self.times[k];
            let (lo, hi) = (t0.max(a), t1.min(b));
            if hi <= lo {
                continue;
            }
            for (x, w) in GAUSS3 {
                let t = lo + (hi - lo) * x;
                self.state_in_step(k, t, &mut y);
                sum += w * (hi - lo) * g(t, &y)?;
            }
        }
        Ok(sum)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One step on [t0, t1] whose interpolant is `y0 + s (q1 + (1 - s) q2)` (q3 = q4 = 0).
    fn push_step(traj: &mut Trajectory, t0: f64, t1: f64, y0: f64, q1: f64, q2: f64) {
        let (ys, y1, a, b, z) = ([y0], [y0 + q1], [q1], [q2], [0.0]);
        traj.push(&StepView {
            t_old: t0,
            t_new: t1,
            y_old: &ys,
            y_new: &y1,
            q: [&a, &b, &z, &z],
        });
    }

    fn value(_: f64, y: &[f64]) -> Result<f64, ()> {
        Ok(y[0])
    }

    #[test]
    fn crossing_of_linear_interpolant_is_exact() {
        // u(t) = t on [0, 1].
        let mut traj = Trajectory::new(1);
        push_step(&mut traj, 0.0, 1.0, 0.0, 1.0, 0.0);
        let level = |t: f64, y: &[f64]| -> Result<f64, ()> { value(t, y).map(|v| v - 0.3) };
        let t = traj
            .first_crossing(0.0, 0.0, true, 1, 1e-13, level)
            .unwrap();
        assert!((t.unwrap() - 0.3).abs() < 1e-12, "{t:?}");
        // After 0.5 it never falls back through 0.3.
        let none = traj
            .first_crossing(0.5, 0.0, false, 4, 1e-13, level)
            .unwrap();
        assert_eq!(none, None);
    }

    #[test]
    fn double_crossing_inside_one_step_needs_samples() {
        // u(s) = 4 s (1 - s): peak 1 at s = 0.5, back to 0 at the step end.
        let mut traj = Trajectory::new(1);
        push_step(&mut traj, 0.0, 1.0, 0.0, 0.0, 4.0);
        let one = traj
            .first_crossing(0.0, 0.75, true, 1, 1e-13, value)
            .unwrap();
        assert_eq!(one, None, "the ends alone do not bracket it");
        let t = traj
            .first_crossing(0.0, 0.75, true, 4, 1e-13, value)
            .unwrap();
        // 4 s (1 - s) = 0.75 -> s = 0.25.
        assert!((t.unwrap() - 0.25).abs() < 1e-12, "{t:?}");
        let (tm, m) = traj.maximum(4, 1e-12, value).unwrap();
        assert!((tm - 0.5).abs() < 1e-7, "{tm}");
        assert!((m - 1.0).abs() < 1e-15, "{m}");
    }

    #[test]
    fn peak_on_a_step_boundary_is_found() {
        // u = t on [0, 1], then 2 - t on [1, 2]: the peak 1 is the shared step end, where a
        // per-step search sees a monotone half in each step.
        let mut traj = Trajectory::new(1);
        push_step(&mut traj, 0.0, 1.0, 0.0, 1.0, 0.0);
        push_step(&mut traj, 1.0, 2.0, 1.0, -1.0, 0.0);
        let (t, v) = traj.maximum(1, 1e-12, value).unwrap();
        assert!((t - 1.0).abs() < 1e-9 && (v - 1.0).abs() < 1e-9, "{t} {v}");
        // The fall through 0.5 lies in the second step, after the peak.
        let half = traj.first_crossing(t, 0.5, false, 2, 1e-13, value).unwrap();
        assert!((half.unwrap() - 1.5).abs() < 1e-12, "{half:?}");
    }

    #[test]
    fn integral_is_exact_for_a_quadratic_over_steps() {
        // u(s) = 4 s (1 - s) on [0, 2] in one step (s = t / 2): integral 4/3.
        let mut traj = Trajectory::new(1);
        push_step(&mut traj, 0.0, 2.0, 0.0, 0.0, 4.0);
        let i = traj.integral(0.0, 2.0, value).unwrap();
        assert!((i - 4.0 / 3.0).abs() < 1e-14, "{i}");
        // Over part of the step: int_0^1 4 (t/2)(1 - t/2) dt = 2/3.
        let i = traj.integral(0.0, 1.0, value).unwrap();
        assert!((i - 2.0 / 3.0).abs() < 1e-14, "{i}");
    }
}
