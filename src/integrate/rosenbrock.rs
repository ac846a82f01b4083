//! RODAS: the stiffly accurate, L-stable Rosenbrock method of order 4(3) with 6 stages of
//! Hairer & Wanner, *Solving ODEs II*, VI.4 (Table 4.2-type coefficients, `METH = 1` of their
//! `RODAS` code), with its embedded 3rd-order error estimate and 3rd-order dense output.
//!
//! Each stage solves `(I / (gamma h) - J) k_i = f(t + c_i h, y + sum_j a_ij k_j)
//! + sum_j (c_ij / h) k_j + h d_i df/dt` with one LU of the step matrix; the new state is
//! `y + sum a_6j k_j + k_6` and the error estimate is `k_6`. The Jacobian `J` comes from
//! [`OdeSystem::jacobian`] (finite differences by default) once per accepted state and is
//! reused after a rejection; `df/dt` is a forward difference inside the step.

use super::dense::StepView;
use super::driver::{drive, eval, first_non_finite, Attempt, Scheme, StepTimes, Workspace};
use super::error::{IntegrateError, NonFiniteQuantity};
use super::lu::DenseLu;
use super::settings::{ObserverAction, Outcome, Settings, Span, Stats};
use super::system::{FiniteDifferenceScratch, OdeSystem};

const GAMMA: f64 = 0.25;
const C2: f64 = 0.386;
const C3: f64 = 0.21;
const C4: f64 = 0.63;
const D1: f64 = 0.25;
const D2: f64 = -0.1043;
const D3: f64 = 0.1035;
const D4: f64 = -0.362_000_000_000_002_3e-1;
const A21: f64 = 0.1544e1;
const A31: f64 = 0.946_678_528_081_582_6;
const A32: f64 = 0.255_701_169_898_328_4;
const A41: f64 = 0.331_482_518_706_852_1e1;
const A42: f64 = 0.289_612_401_597_220_1e1;
const A43: f64 = 0.998_641_913_997_781_7;
const A51: f64 = 0.122_122_450_922_664_1e1;
const A52: f64 = 0.601_913_448_128_862_9e1;
const A53: f64 = 0.125_370_833_293_208_7e2;
const A54: f64 = -0.687_886_036_105_895;
const C21: f64 = -0.56688e1;
const C31: f64 = -0.243_009_335_683_387_5e1;
const C32: f64 = -0.206_359_915_709_191_5;
const C41: f64 = -0.107_352_905_815_137_5;
const C42: f64 = -0.959_456_225_102_335_5e1;
const C43: f64 = -0.204_702_861_480_961_6e2;
const C51: f64 = 0.749_644_331_396_764_7e1;
const C52: f64 = -0.102_468_043_146_435_2e2;
const C53: f64 = -0.339_999_035_281_990_5e2;
const C54: f64 = 0.117_089_089_320_616e2;
const C61: f64 = 0.808_324_679_592_152_2e1;
const C62: f64 = -0.798_113_298_806_489_3e1;
const C63: f64 = -0.315_215_943_287_437_1e2;
const C64: f64 = 0.163_193_054_312_313_6e2;
const C65: f64 = -0.605_881_823_883_405_4e1;
// Dense output.
const H21: f64 = 0.101_262_350_834_458_6e2;
const H22: f64 = -0.748_799_587_761_016_7e1;
const H23: f64 = -0.348_009_186_155_574_7e2;
const H24: f64 = -0.799_277_170_756_882_3e1;
const H25: f64 = 0.102_513_772_329_566_2e1;
const H31: f64 = -0.676_280_339_280_125_3;
const H32: f64 = 0.608_771_465_168_001_5e1;
const H33: f64 = 0.164_308_432_089_247_8e2;
const H34: f64 = 0.247_672_251_141_838_6e2;
const H35: f64 = -0.659_438_912_571_687_2e1;

// Step-size control (Hairer's RODAS defaults): h_new / h in [0.2, 6], safety 0.9,
// Gustafsson's predictive controller.
const SAFE: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 6.0;

#[derive(Debug, Clone)]
struct Stages {
    jac: Vec<f64>,
    dfdt: Vec<f64>,
    lu: DenseLu,
    k: [Vec<f64>; 6],
    ys: Vec<f64>,
    fs: Vec<f64>,
    fd: FiniteDifferenceScratch,
    jacobian_current: bool,
    first: bool,
    last_rejected: bool,
    h_acc: f64,
    err_acc: f64,
}

/// RODAS Rosenbrock integrator for stiff systems: a workspace sized once for a dimension;
/// repeated calls of [`Rodas4::integrate`] allocate nothing.
///
/// Per accepted step: 6 right-hand-side evaluations, one Jacobian (`n` evaluations by finite
/// differences), one `df/dt` evaluation and one `n x n` LU. Worth it when stiffness makes
/// DOPRI5's step size stability-limited.
#[derive(Debug, Clone)]
pub struct Rodas4 {
    ws: Workspace,
    stages: Stages,
}

impl Rodas4 {
    /// Workspace for systems of dimension `dim`.
    pub fn new(dim: usize) -> Self {
        Self {
            ws: Workspace::new(dim),
            stages: Stages {
                jac: vec![0.0; dim * dim],
                dfdt: vec![0.0; dim],
                lu: DenseLu::new(dim),
                k: std::array::from_fn(|_| vec![0.0; dim]),
                ys: vec![0.0; dim],
                fs: vec![0.0; dim],
                fd: FiniteDifferenceScratch::new(dim),
                jacobian_current: false,
                first: true,
                last_rejected: false,
                h_acc: 0.0,
                err_acc: 1e-2,
            },
        }
    }

    /// Dimension the workspace was built for.
    pub fn dim(&self) -> usize {
        self.ws.dim()
    }

    /// Counters of the last (or current, if it failed) run.
    pub fn stats(&self) -> Stats {
        self.ws.stats
    }

    /// Integrate `system` over `span` starting from `y` (length `dim`, overwritten with the
    /// final state), calling `observer` once per accepted step with its dense output (3rd
    /// order). Breakpoints are handled as by [`super::Dopri5::integrate`].
    pub fn integrate<S, O>(
        &mut self,
        system: &mut S,
        span: &Span<'_>,
        y: &mut [f64],
        settings: &Settings,
        observer: O,
    ) -> Result<Outcome, IntegrateError<S::Error>>
    where
        S: OdeSystem,
        O: FnMut(&StepView<'_>) -> ObserverAction,
    {
        self.stages.jacobian_current = false;
        drive(
            &mut self.stages,
            &mut self.ws,
            system,
            span,
            y,
            settings,
            observer,
        )
    }
}

impl Stages {
    /// Jacobian and `df/dt` at the accepted state `(t, ws.y)`.
    fn update_jacobian<S: OdeSystem>(
        &mut self,
        ws: &mut Workspace,
        system: &mut S,
        t: f64,
        h: f64,
    ) -> Result<(), IntegrateError<S::Error>> {
        let before = self.fd.rhs_evaluations;
        let result = system.jacobian(t, &ws.y, &ws.f0, &mut self.jac, &mut self.fd);
        ws.stats.rhs_evaluations += self.fd.rhs_evaluations - before;
        ws.stats.jacobian_evaluations += 1;
        result.map_err(|source| IntegrateError::System { t, source })?;
        let n = ws.dim();
        if let Some(idx) = first_non_finite(&self.jac) {
            return Err(IntegrateError::NonFinite {
                t,
                component: idx / n.max(1),
                quantity: NonFiniteQuantity::Derivative,
            });
        }
        // Forward difference in t, kept inside the step (hence inside the segment).
        let delta = (f64::EPSILON * t.abs().max(1e-5)).sqrt().min(0.5 * h);
        let t_probe = t + delta;
        let delta = t_probe - t;
        eval(system, &mut ws.stats, t_probe, &ws.y, &mut self.fs)?;
        for i in 0..n {
            self.dfdt[i] = (self.fs[i] - ws.f0[i]) / delta;
        }
        if let Some(i) = first_non_finite(&self.dfdt) {
            return Err(IntegrateError::NonFinite {
                t: t_probe,
                component: i,
                quantity: NonFiniteQuantity::Derivative,
            });
        }
        self.jacobian_current = true;
        Ok(())
    }

    /// `fs = f(ts, ys)`; `Some(component)` if non-finite.
    fn stage<S: OdeSystem>(
        &mut self,
        ws: &mut Workspace,
        system: &mut S,
        ts: f64,
    ) -> Result<Option<usize>, IntegrateError<S::Error>> {
        eval(system, &mut ws.stats, ts, &self.ys, &mut self.fs)?;
        Ok(first_non_finite(&self.fs))
    }
}

impl Scheme for Stages {
    const ESTIMATOR_ORDER: i32 = 4;

    fn reset(&mut self) {
        self.first = true;
        self.last_rejected = false;
        self.jacobian_current = false;
    }

    fn attempt<S: OdeSystem>(
        &mut self,
        ws: &mut Workspace,
        system: &mut S,
        times: &StepTimes,
        rtol: f64,
    ) -> Result<Attempt, IntegrateError<S::Error>> {
        let n = ws.dim();
        let (t, h) = (times.t, times.h);
        if !self.jacobian_current {
            self.update_jacobian(ws, system, t, h)?;
        }
        // Step matrix W = I / (gamma h) - J.
        let diag = 1.0 / (GAMMA * h);
        self.lu.a.copy_from_slice(&self.jac);
        for v in self.lu.a.iter_mut() {
            *v = -*v;
        }
        for i in 0..n {
            self.lu.a[i * n + i] += diag;
        }
        ws.stats.lu_decompositions += 1;
        if self.lu.factor().is_err() {
            return Ok(Attempt::Failed(None));
        }
        let inv_h = 1.0 / h;

        // Stage 1.
        for i in 0..n {
            self.k[0][i] = ws.f0[i] + h * D1 * self.dfdt[i];
        }
        self.lu.solve(&mut self.k[0]);
        // Stage 2.
        for i in 0..n {
            self.ys[i] = ws.y[i] + A21 * self.k[0][i];
        }
        if let Some(c) = self.stage(ws, system, t + C2 * h)? {
            return Ok(Attempt::Failed(Some((t + C2 * h, c))));
        }
        for i in 0..n {
            self.k[1][i] = self.fs[i] + h * D2 * self.dfdt[i] + inv_h * C21 * self.k[0][i];
        }
        self.lu.solve(&mut self.k[1]);
        // Stage 3.
        for i in 0..n {
            self.ys[i] = ws.y[i] + A31 * self.k[0][i] + A32 * self.k[1][i];
        }
        if let Some(c) = self.stage(ws, system, t + C3 * h)? {
            return Ok(Attempt::Failed(Some((t + C3 * h, c))));
        }
        for i in 0..n {
            self.k[2][i] = self.fs[i]
                + h * D3 * self.dfdt[i]
                + inv_h * (C31 * self.k[0][i] + C32 * self.k[1][i]);
        }
        self.lu.solve(&mut self.k[2]);
        // Stage 4.
        for i in 0..n {
            self.ys[i] = ws.y[i] + A41 * self.k[0][i] + A42 * self.k[1][i] + A43 * self.k[2][i];
        }
        if let Some(c) = self.stage(ws, system, t + C4 * h)? {
            return Ok(Attempt::Failed(Some((t + C4 * h, c))));
        }
        for i in 0..n {
            self.k[3][i] = self.fs[i]
                + h * D4 * self.dfdt[i]
                + inv_h * (C41 * self.k[0][i] + C42 * self.k[1][i] + C43 * self.k[2][i]);
        }
        self.lu.solve(&mut self.k[3]);
        // Stage 5 (c5 = 1, d5 = 0).
        for i in 0..n {
            self.ys[i] = ws.y[i]
                + A51 * self.k[0][i]
                + A52 * self.k[1][i]
                + A53 * self.k[2][i]
                + A54 * self.k[3][i];
        }
        if let Some(c) = self.stage(ws, system, times.t_end_eval)? {
            return Ok(Attempt::Failed(Some((times.t_end_eval, c))));
        }
        for i in 0..n {
            self.k[4][i] = self.fs[i]
                + inv_h
                    * (C51 * self.k[0][i]
                        + C52 * self.k[1][i]
                        + C53 * self.k[2][i]
                        + C54 * self.k[3][i]);
        }
        self.lu.solve(&mut self.k[4]);
        // Stage 6 (c6 = 1, d6 = 0), at the embedded solution ys + k5.
        for i in 0..n {
            self.ys[i] += self.k[4][i];
        }
        if let Some(c) = self.stage(ws, system, times.t_end_eval)? {
            return Ok(Attempt::Failed(Some((times.t_end_eval, c))));
        }
        for i in 0..n {
            self.k[5][i] = self.fs[i]
                + inv_h
                    * (C61 * self.k[0][i]
                        + C62 * self.k[1][i]
                        + C63 * self.k[2][i]
                        + C64 * self.k[3][i]
                        + C65 * self.k[4][i]);
        }
        self.lu.solve(&mut self.k[5]);
        for i in 0..n {
            ws.y_new[i] = self.ys[i] + self.k[5][i];
        }
        let err = ws.error_norm(&self.k[5], rtol);
        if err.is_finite() {
            Ok(Attempt::Error(err))
        } else {
            Ok(Attempt::Failed(None))
        }
    }

    fn accept<S: OdeSystem>(
        &mut self,
        ws: &mut Workspace,
        system: &mut S,
        times: &StepTimes,
    ) -> Result<(), IntegrateError<S::Error>> {
        let [k1, k2, k3, k4, k5, _] = &self.k;
        let [q1, q2, q3, q4] = &mut ws.q;
        for i in 0..ws.y.len() {
            q1[i] = ws.y_new[i] - ws.y[i];
            q2[i] = H21 * k1[i] + H22 * k2[i] + H23 * k3[i] + H24 * k4[i] + H25 * k5[i];
            q3[i] = H31 * k1[i] + H32 * k2[i] + H33 * k3[i] + H34 * k4[i] + H35 * k5[i];
            q4[i] = 0.0;
        }
        self.jacobian_current = false;
        if !times.ends_segment {
            let t_new = times.t_end_eval;
            eval(system, &mut ws.stats, t_new, &ws.y_new, &mut ws.f0)?;
            if let Some(i) = first_non_finite(&ws.f0) {
                return Err(IntegrateError::NonFinite {
                    t: t_new,
                    component: i,
                    quantity: NonFiniteQuantity::Derivative,
                });
            }
        }
        Ok(())
    }

    fn next_after_accept(&mut self, err: f64, h: f64) -> f64 {
        let mut fac = (err.powf(0.25) / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
        if !self.first {
            // Gustafsson's predictive controller (Hairer's RODAS).
            let pred = (self.h_acc / h) * (err * err / self.err_acc).powf(0.25) / SAFE;
            fac = fac.max(pred.clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN));
        }
        self.first = false;
        self.h_acc = h;
        self.err_acc = err.max(1e-2);
        let mut h_new = h / fac;
        if self.last_rejected {
            h_new = h_new.min(h);
        }
        self.last_rejected = false;
        h_new
    }

    fn next_after_reject(&mut self, err: f64, h: f64) -> f64 {
        self.last_rejected = true;
        if self.first {
            return 0.1 * h;
        }
        let fac = (err.powf(0.25) / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
        h / fac
    }
}

#[cfg(test)]
mod tests {
    use super::super::dopri5::Dopri5;
    use super::super::method::{Integrator, Method};
    use super::super::settings::AbsoluteTolerance;
    use super::super::test_problems::*;
    use super::*;

    fn solve<S: OdeSystem<Error = String>>(
        method: Method,
        sys: &mut S,
        span: &Span<'_>,
        y: &mut [f64],
        settings: &Settings,
    ) -> Outcome {
        let mut integ = Integrator::new(method, sys.dim());
        assert_eq!(integ.method(), method);
        integ
            .integrate(sys, span, y, settings, |_| ObserverAction::Continue)
            .unwrap()
    }

    #[test]
    fn stiff_cosine_needs_far_fewer_steps_than_dopri5() {
        // Prothero-Robinson problem, lambda = 1000, exact solution cos t.
        let mut sys = StiffCosine { lambda: 1000.0 };
        let span = Span::new(0.0, 10.0);
        let steps = |o: &Outcome| o.stats.accepted_steps + o.stats.rejected_steps;
        // Measured: rtol 1e-4: 23 vs 3034 attempts; 1e-6: 357 vs 3324 (RODAS's error
        // estimate shows order reduction on this problem: ~h^2 in the stiff regime).
        for (rtol, ratio) in [(1e-4, 50), (1e-6, 5)] {
            let s = Settings::with_tolerances(rtol, rtol);
            let mut yr = [1.0];
            let r = solve(Method::Rodas4, &mut sys, &span, &mut yr, &s);
            let mut yd = [1.0];
            let d = solve(Method::Dopri5, &mut sys, &span, &mut yd, &s);
            let exact = 10f64.cos();
            eprintln!(
                "PR lambda=1000 on [0, 10], rtol {rtol:e}: RODAS {} acc {} rej {} rhs {} LU, err {:.1e}; DOPRI5 {} acc {} rej {} rhs, err {:.1e}",
                r.stats.accepted_steps,
                r.stats.rejected_steps,
                r.stats.rhs_evaluations,
                r.stats.lu_decompositions,
                (yr[0] - exact).abs(),
                d.stats.accepted_steps,
                d.stats.rejected_steps,
                d.stats.rhs_evaluations,
                (yd[0] - exact).abs()
            );
            assert!((yr[0] - exact).abs() < 10.0 * rtol);
            assert!((yd[0] - exact).abs() < 10.0 * rtol);
            assert!(
                ratio * steps(&r) < steps(&d),
                "{:?} vs {:?}",
                r.stats,
                d.stats
            );
        }
    }

    #[test]
    fn robertson_conserves_mass_and_beats_dopri5() {
        let mut sys = Robertson;
        let s = Settings {
            atol: AbsoluteTolerance::PerComponent(vec![1e-8, 1e-12, 1e-8]),
            ..Settings::with_tolerances(1e-6, 0.0)
        };
        let span = Span::new(0.0, 40.0);
        let mut y = [1.0, 0.0, 0.0];
        let r = solve(Method::Rodas4, &mut sys, &span, &mut y, &s);
        let reference_settings = Settings {
            atol: AbsoluteTolerance::PerComponent(vec![1e-12, 1e-16, 1e-12]),
            ..Settings::with_tolerances(1e-11, 0.0)
        };
        let mut y_ref = [1.0, 0.0, 0.0];
        solve(
            Method::Rodas4,
            &mut sys,
            &span,
            &mut y_ref,
            &reference_settings,
        );
        // Published value (Hairer & Wanner II, IV.10): y1(40) = 0.7158270687...
        assert!((y_ref[0] - 0.715_827_068_7).abs() < 1e-8, "{}", y_ref[0]);
        assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        for i in 0..3 {
            let scale = y_ref[i].abs().max([1e-8, 1e-12, 1e-8][i] / 1e-6);
            assert!(
                (y[i] - y_ref[i]).abs() < 10.0 * 1e-6 * scale,
                "component {i}"
            );
        }
        let mut yd = [1.0, 0.0, 0.0];
        let d = solve(Method::Dopri5, &mut sys, &span, &mut yd, &s);
        eprintln!(
            "Robertson to t = 40: RODAS {:?}; DOPRI5 {:?}",
            r.stats, d.stats
        );
        assert!(20 * r.stats.accepted_steps < d.stats.accepted_steps);
    }

    /// Largest grid error of a method on Van der Pol mu = 1 over [0, 2] against DOPRI5 at 1e-12.
    fn grid(method: Method, rtol: f64) -> (Vec<[f64; 2]>, Stats) {
        let mut sys = VanDerPol { mu: 1.0 };
        let mut integ = Integrator::new(method, 2);
        let mut y = [2.0, 0.0];
        let mut out = Vec::new();
        let mut k = 0;
        integ
            .integrate(
                &mut sys,
                &Span::new(0.0, 2.0),
                &mut y,
                &Settings::with_tolerances(rtol, rtol),
                |v| {
                    while k as f64 * 0.125 <= v.t_new() {
                        let mut u = [0.0; 2];
                        v.interpolate(k as f64 * 0.125, &mut u);
                        out.push(u);
                        k += 1;
                    }
                    ObserverAction::Continue
                },
            )
            .unwrap();
        (out, integ.stats())
    }

    #[test]
    fn both_methods_agree_and_rodas_converges() {
        let (reference, _) = grid(Method::Dopri5, 1e-12);
        for rtol in [1e-4, 1e-6, 1e-8] {
            let (g, stats) = grid(Method::Rodas4, rtol);
            let err = g
                .iter()
                .zip(&reference)
                .flat_map(|(a, b)| [(a[0] - b[0]).abs(), (a[1] - b[1]).abs()])
                .fold(0.0, f64::max);
            eprintln!(
                "RODAS van der pol [0,2] rtol {rtol:e}: max grid error {err:.2e} ({:.2} x rtol), {} acc {} rej {} rhs",
                err / rtol,
                stats.accepted_steps,
                stats.rejected_steps,
                stats.rhs_evaluations
            );
            assert!(err < 10.0 * rtol, "rtol {rtol}: {err}");
        }
        let (rodas_tight, _) = grid(Method::Rodas4, 1e-11);
        for (a, b) in rodas_tight.iter().zip(&reference) {
            assert!((a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9);
        }
    }

    fn one_step_dense_error(h: f64) -> f64 {
        let mut sys = Oscillator;
        let mut r = Rodas4::new(2);
        let settings = Settings {
            initial_step: Some(h),
            ..Settings::with_tolerances(1.0, 1e10)
        };
        let mut y = [1.0, 0.0];
        let mut worst = 0.0f64;
        r.integrate(&mut sys, &Span::new(0.0, 10.0), &mut y, &settings, |v| {
            for j in 1..20 {
                let t = h * j as f64 / 20.0;
                worst = worst.max((v.interpolate_component(0, t) - t.cos()).abs());
                worst = worst.max((v.interpolate_component(1, t) + t.sin()).abs());
            }
            ObserverAction::Stop
        })
        .unwrap();
        worst
    }

    #[test]
    fn dense_output_is_third_order() {
        // Local error O(h^4): halving h divides it by ~16.
        let errs: Vec<f64> = [0.2, 0.1, 0.05, 0.025]
            .iter()
            .map(|&h| one_step_dense_error(h))
            .collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            eprintln!(
                "RODAS dense output: {:.3e} -> {:.3e}, local order {order:.2}",
                w[0], w[1]
            );
            assert!(order > 3.6 && order < 5.2, "{order}");
        }
    }

    #[test]
    fn pulse_breakpoints_are_respected() {
        let sys_def = || Switched {
            t_on: 0.6,
            t_off: 0.605,
            amplitude: 100.0,
            decay: 5.0,
        };
        let mut sys = sys_def();
        let bps = [0.6, 0.605];
        let mut y = [0.0];
        let mut r = Rodas4::new(1);
        let mut hits = 0;
        let out = r
            .integrate(
                &mut sys,
                &Span::with_breakpoints(0.0, 1.0, &bps),
                &mut y,
                &Settings::with_tolerances(1e-6, 1e-8),
                |v| {
                    hits += bps.iter().filter(|b| v.t_new() == **b).count();
                    assert!(!bps.iter().any(|b| v.t_old() < *b && v.t_new() > *b));
                    ObserverAction::Continue
                },
            )
            .unwrap();
        assert_eq!(hits, 2);
        let exact = sys_def().exact(0.0, 1.0);
        assert!((y[0] - exact).abs() < 1e-5 * exact, "{} vs {exact}", y[0]);
        eprintln!("RODAS pulse: {:?}", out.stats);
    }

    #[test]
    fn nan_and_system_errors() {
        let mut sys = NanAfter { t_nan: 0.5 };
        let mut r = Rodas4::new(2);
        let mut y = [1.0, 1.0];
        let e = r
            .integrate(
                &mut sys,
                &Span::new(0.0, 1.0),
                &mut y,
                &Settings::default(),
                |_| ObserverAction::Continue,
            )
            .unwrap_err();
        assert!(
            matches!(e, IntegrateError::NonFinite { component: 1, t, .. } if t > 0.5 && t < 0.5 + 1e-6),
            "{e:?}"
        );
        let mut sys = FailsAfter { t_fail: 0.5 };
        let mut r = Rodas4::new(1);
        let mut y = [0.0];
        let e = r
            .integrate(
                &mut sys,
                &Span::new(0.0, 1.0),
                &mut y,
                &Settings::default(),
                |_| ObserverAction::Continue,
            )
            .unwrap_err();
        assert!(matches!(e, IntegrateError::System { t, .. } if t > 0.5));
        let mut sys = BlowUp;
        let mut r = Rodas4::new(1);
        let mut y = [1.0];
        let e = r
            .integrate(
                &mut sys,
                &Span::new(0.0, 2.0),
                &mut y,
                &Settings::default(),
                |_| ObserverAction::Continue,
            )
            .unwrap_err();
        assert!(
            matches!(e, IntegrateError::StepSizeUnderflow { t, .. } if (t - 1.0).abs() < 1e-3),
            "{e:?}"
        );
    }

    #[test]
    fn dopri5_workspace_through_the_enum_matches_direct_use() {
        let mut sys = VanDerPol { mu: 1.0 };
        let s = Settings::default();
        let mut a = [2.0, 0.0];
        solve(Method::Dopri5, &mut sys, &Span::new(0.0, 1.0), &mut a, &s);
        let mut b = [2.0, 0.0];
        Dopri5::new(2)
            .integrate(&mut sys, &Span::new(0.0, 1.0), &mut b, &s, |_| {
                ObserverAction::Continue
            })
            .unwrap();
        assert_eq!(a, b);
    }
}
