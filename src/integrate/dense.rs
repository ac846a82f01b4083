//! The view of one accepted step handed to observers, with its continuous extension.

/// One accepted step `[t_old, t_new]` with the states at both ends and the dense output.
///
/// The continuous extension is, with `s = (t - t_old) / h` and `h = t_new - t_old`,
/// `u(t) = y_old + s (q1 + (1 - s) (q2 + s (q3 + (1 - s) q4)))`
/// (the Horner form of Hairer's `CONTD5`, Solving ODEs I, II.6). For DOPRI5 the `q`s are
/// Hairer's `RCONT2..5` and `u` is 4th-order accurate (local error `O(h^5)`); for the
/// Rosenbrock method `q4 = 0` and `u` is Hairer's RODAS interpolant, 3rd-order accurate.
/// `u(t_old) = y_old` exactly and `u(t_new) = y_new` up to rounding.
#[derive(Debug, Clone, Copy)]
pub struct StepView<'a> {
    pub(crate) t_old: f64,
    pub(crate) t_new: f64,
    pub(crate) y_old: &'a [f64],
    pub(crate) y_new: &'a [f64],
    pub(crate) q: [&'a [f64]; 4],
}

impl<'a> StepView<'a> {
    /// Time at the start of the step.
    pub fn t_old(&self) -> f64 {
        self.t_old
    }

    /// Time at the end of the step.
    pub fn t_new(&self) -> f64 {
        self.t_new
    }

    /// Step size `t_new - t_old`.
    pub fn h(&self) -> f64 {
        self.t_new - self.t_old
    }

    /// State at `t_old`.
    pub fn y_old(&self) -> &'a [f64] {
        self.y_old
    }

    /// State at `t_new`.
    pub fn y_new(&self) -> &'a [f64] {
        self.y_new
    }

    /// The four coefficient vectors `q1..q4` of the continuous extension (see the type's
    /// docs), for storing a step and interpolating it later.
    pub fn coefficients(&self) -> [&'a [f64]; 4] {
        self.q
    }

    /// Number of state components.
    pub fn dim(&self) -> usize {
        self.y_new.len()
    }

    fn s(&self, t: f64) -> f64 {
        let h = self.h();
        if h > 0.0 {
            ((t - self.t_old) / h).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// Dense-output state at `t`, written to `out` (the first `min(out.len(), dim)`
    /// components). `t` outside `[t_old, t_new]` is clamped to the interval (no
    /// extrapolation).
    pub fn interpolate(&self, t: f64, out: &mut [f64]) {
        let s = self.s(t);
        let s1 = 1.0 - s;
        let [q1, q2, q3, q4] = self.q;
        for (i, o) in out.iter_mut().enumerate().take(self.dim()) {
            *o = self.y_old[i] + s * (q1[i] + s1 * (q2[i] + s * (q3[i] + s1 * q4[i])));
        }
    }

    /// Dense-output value of component `i` at `t` (clamped to `[t_old, t_new]`).
    /// Returns NaN if `i >= dim`.
    pub fn interpolate_component(&self, i: usize, t: f64) -> f64 {
        if i >= self.dim() {
            return f64::NAN;
        }
        let s = self.s(t);
        let s1 = 1.0 - s;
        let [q1, q2, q3, q4] = self.q;
        self.y_old[i] + s * (q1[i] + s1 * (q2[i] + s * (q3[i] + s1 * q4[i])))
    }

    /// Time derivative of the dense output at `t` (clamped), written to `out`.
    /// One order less accurate than [`StepView::interpolate`] (3rd order for DOPRI5).
    pub fn interpolate_derivative(&self, t: f64, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate().take(self.dim()) {
            *o = self.derivative_component(i, t);
        }
    }

    /// Time derivative of component `i` of the dense output at `t` (clamped); NaN if
    /// `i >= dim`.
    pub fn derivative_component(&self, i: usize, t: f64) -> f64 {
        let h = self.h();
        if i >= self.dim() || h <= 0.0 {
            return f64::NAN;
        }
        let s = self.s(t);
        let s1 = 1.0 - s;
        let [q1, q2, q3, q4] = self.q;
        // d/ds of s q1 + s s1 q2 + s^2 s1 q3 + s^2 s1^2 q4.
        let dp = q1[i]
            + (1.0 - 2.0 * s) * q2[i]
            + s * (2.0 - 3.0 * s) * q3[i]
            + 2.0 * s * s1 * (1.0 - 2.0 * s) * q4[i];
        dp / h
    }
}
