//! Systems with known solutions, shared by the integrator tests.

use super::system::OdeSystem;

/// `y' = -k y`, `y = y0 exp(-k t)`.
pub struct Decay {
    pub k: f64,
}
impl OdeSystem for Decay {
    type Error = String;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), String> {
        d[0] = -self.k * y[0];
        Ok(())
    }
}

/// `x' = v, v' = -x`: `x = cos t, v = -sin t` from `(1, 0)`.
pub struct Oscillator;
impl OdeSystem for Oscillator {
    type Error = String;
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), String> {
        d[0] = y[1];
        d[1] = -y[0];
        Ok(())
    }
}

/// Van der Pol oscillator `x'' = mu (1 - x^2) x' - x`.
pub struct VanDerPol {
    pub mu: f64,
}
impl OdeSystem for VanDerPol {
    type Error = String;
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), String> {
        d[0] = y[1];
        d[1] = self.mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
        Ok(())
    }
}

/// `y' = -y + u(t)`, `u = amplitude` for `t_on <= t < t_off`, else 0 (right-continuous).
pub struct Switched {
    pub t_on: f64,
    pub t_off: f64,
    pub amplitude: f64,
    pub decay: f64,
}
impl Switched {
    pub fn input(&self, t: f64) -> f64 {
        if t >= self.t_on && t < self.t_off {
            self.amplitude
        } else {
            0.0
        }
    }
    /// Exact solution from y(0) = y0 with `t_on >= 0`.
    pub fn exact(&self, y0: f64, t: f64) -> f64 {
        let k = self.decay;
        let u = self.amplitude;
        if t < self.t_on {
            return y0 * (-k * t).exp();
        }
        let y_on = y0 * (-k * self.t_on).exp();
        let steady = u / k;
        if t < self.t_off {
            return steady + (y_on - steady) * (-k * (t - self.t_on)).exp();
        }
        let y_off = steady + (y_on - steady) * (-k * (self.t_off - self.t_on)).exp();
        y_off * (-k * (t - self.t_off)).exp()
    }
}
impl OdeSystem for Switched {
    type Error = String;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), String> {
        d[0] = -self.decay * y[0] + self.input(t);
        Ok(())
    }
}

/// Prothero-Robinson-type stiff problem `y' = -lambda (y - cos t) - sin t`, `y = cos t`.
pub struct StiffCosine {
    pub lambda: f64,
}
impl OdeSystem for StiffCosine {
    type Error = String;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), String> {
        d[0] = -self.lambda * (y[0] - t.cos()) - t.sin();
        Ok(())
    }
}

/// Robertson's chemical kinetics (Hairer & Wanner II, Eq. IV.1.3), very stiff.
pub struct Robertson;
impl OdeSystem for Robertson {
    type Error = String;
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), String> {
        d[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        d[2] = 3e7 * y[1] * y[1];
        d[1] = -d[0] - d[2];
        Ok(())
    }
}

/// Returns NaN for `y[1]` once `t > t_nan` (component 1 of the derivative).
pub struct NanAfter {
    pub t_nan: f64,
}
impl OdeSystem for NanAfter {
    type Error = String;
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), String> {
        d[0] = -y[0];
        d[1] = if t > self.t_nan { f64::NAN } else { -y[1] };
        Ok(())
    }
}

/// `y' = y^2` from `y(0) = 1`: blows up at `t = 1`.
pub struct BlowUp;
impl OdeSystem for BlowUp {
    type Error = String;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), String> {
        d[0] = y[0] * y[0];
        Ok(())
    }
}

/// Fails with its own error once `t > t_fail`.
pub struct FailsAfter {
    pub t_fail: f64,
}
impl OdeSystem for FailsAfter {
    type Error = String;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, _y: &[f64], d: &mut [f64]) -> Result<(), String> {
        if t > self.t_fail {
            return Err("fiber length out of range".to_string());
        }
        d[0] = 1.0;
        Ok(())
    }
}
