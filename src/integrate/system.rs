//! The system of ordinary differential equations `dy/dt = f(t, y)` the integrators solve.

/// A first-order system `dy/dt = f(t, y)` of fixed dimension.
///
/// The integrators call [`OdeSystem::rhs`] with trial states that need not lie on the solution
/// (Runge-Kutta stages). At a breakpoint `t_b` the integrators evaluate `rhs` at exactly `t_b`
/// only when starting the interval that begins there, and evaluate the stages of a step that
/// ends on `t_b` at the largest `f64` below `t_b`. A right-hand side that switches with
/// `t >= t_b` (right-continuous) is therefore always seen on the correct side.
pub trait OdeSystem {
    /// The system's own error, returned from `rhs` and wrapped in
    /// [`super::IntegrateError::System`] with the time of the evaluation.
    type Error;

    /// Number of state components `n`. Constant for the life of the system.
    fn dim(&self) -> usize;

    /// Write `dydt = f(t, y)`. Both slices have length [`OdeSystem::dim`].
    ///
    /// Non-finite values written to `dydt` are detected by the integrator (reported as
    /// [`super::IntegrateError::NonFinite`] if smaller steps do not avoid them); a domain
    /// failure the system can name should be returned as `Err` instead.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), Self::Error>;

    /// Write the Jacobian `J[i][j] = d f_i / d y_j` at `(t, y)` into `jac` (row-major,
    /// `n * n`), given `dydt = f(t, y)` already evaluated.
    ///
    /// The default uses forward differences ([`finite_difference_jacobian`]), costing `n`
    /// evaluations of `rhs`; override it when an analytic Jacobian is cheaper. Used only by the
    /// Rosenbrock method.
    fn jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        dydt: &[f64],
        jac: &mut [f64],
        scratch: &mut FiniteDifferenceScratch,
    ) -> Result<(), Self::Error>
    where
        Self: Sized,
    {
        finite_difference_jacobian(self, t, y, dydt, jac, scratch)
    }
}

/// Buffers for a finite-difference Jacobian, sized once for a dimension, and the count of
/// right-hand-side evaluations spent in it (read by the integrator for its statistics).
#[derive(Debug, Clone)]
pub struct FiniteDifferenceScratch {
    y: Vec<f64>,
    f: Vec<f64>,
    /// Right-hand-side evaluations made through this scratch since it was created.
    pub rhs_evaluations: usize,
}

impl FiniteDifferenceScratch {
    /// Buffers for an `n`-dimensional system.
    pub fn new(dim: usize) -> Self {
        Self {
            y: vec![0.0; dim],
            f: vec![0.0; dim],
            rhs_evaluations: 0,
        }
    }
}

/// Forward-difference Jacobian `J[i][j] ~ (f_i(t, y + d_j e_j) - f_i(t, y)) / d_j`, row-major
/// into `jac` (`n * n`), with `d_j = sqrt(eps * max(1e-5, |y_j|))` (Hairer's RODAS choice).
///
/// Accuracy is about `sqrt(eps) ~ 1.5e-8` relative, ample for a Rosenbrock method (the
/// Jacobian only enters its stability, and the order conditions to that accuracy). If the
/// slices do not have length `n` (`n * n` for `jac`) nothing is written and `Ok` is returned;
/// the integrators always pass correct lengths.
pub fn finite_difference_jacobian<S: OdeSystem>(
    system: &mut S,
    t: f64,
    y: &[f64],
    dydt: &[f64],
    jac: &mut [f64],
    scratch: &mut FiniteDifferenceScratch,
) -> Result<(), S::Error> {
    let n = y.len();
    if dydt.len() != n || jac.len() != n * n || scratch.y.len() != n || scratch.f.len() != n {
        return Ok(());
    }
    scratch.y.copy_from_slice(y);
    for j in 0..n {
        let saved = scratch.y[j];
        let delta = (f64::EPSILON * saved.abs().max(1e-5)).sqrt();
        scratch.y[j] = saved + delta;
        // The actual increment after rounding keeps the quotient consistent.
        let delta = scratch.y[j] - saved;
        system.rhs(t, &scratch.y, &mut scratch.f)?;
        scratch.rhs_evaluations += 1;
        scratch.y[j] = saved;
        for i in 0..n {
            jac[i * n + j] = (scratch.f[i] - dydt[i]) / delta;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Quadratic;
    impl OdeSystem for Quadratic {
        type Error = ();
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), ()> {
            d[0] = y[0] * y[1];
            d[1] = 3.0 * y[0] - y[1] * y[1];
            Ok(())
        }
    }

    #[test]
    fn finite_difference_matches_analytic_jacobian() {
        let mut s = Quadratic;
        let y = [1.5, -2.0];
        let mut f = [0.0; 2];
        s.rhs(0.0, &y, &mut f).unwrap();
        let mut jac = [0.0; 4];
        let mut scratch = FiniteDifferenceScratch::new(2);
        s.jacobian(0.0, &y, &f, &mut jac, &mut scratch).unwrap();
        let exact = [y[1], y[0], 3.0, -2.0 * y[1]];
        for (a, b) in jac.iter().zip(exact) {
            assert!((a - b).abs() < 1e-7, "{a} vs {b}");
        }
        assert_eq!(scratch.rhs_evaluations, 2);
    }
}
