//! Dormand-Prince 5(4) with FSAL, Hairer's PI step-size control and 4th-order dense output.
//!
//! The tableau and the dense-output coefficients are those of Dormand & Prince (1980) and
//! Hairer, Norsett & Wanner, *Solving ODEs I*, II.5 (Table 5.2) and II.6 (Eq. 6.12, the
//! continuous extension of order 4 printed in Hairer's `DOPRI5` code, `CONTD5`).

use super::dense::StepView;
use super::driver::{drive, eval, first_non_finite, Attempt, Scheme, StepTimes, Workspace};
use super::error::IntegrateError;
use super::settings::{ObserverAction, Outcome, Settings, Span, Stats};
use super::system::OdeSystem;

// Nodes.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
// Coupling coefficients.
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// 5th-order weights (also row 7: FSAL).
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Difference between the 5th- and 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output of order 4 (Hairer's DOPRI5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// Step-size control (Hairer's DOPRI5 defaults): safety factor, bounds on h_new / h, PI
// stabilisation exponent beta.
const SAFE: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;

/// Stage buffers and controller memory of DOPRI5.
#[derive(Debug, Clone)]
struct Stages {
    k: [Vec<f64>; 6], // k2..k7 (k1 is the workspace's f0)
    y_stage: Vec<f64>,
    err: Vec<f64>,
    fac_old: f64,
    last_rejected: bool,
}

/// Dormand-Prince 5(4) integrator: a workspace sized once for a dimension. Repeated calls of
/// [`Dopri5::integrate`] allocate nothing.
///
/// Per accepted step: 6 right-hand-side evaluations (the 7th stage is reused as the first of
/// the next step, FSAL), except after a breakpoint, where the derivative is evaluated afresh.
#[derive(Debug, Clone)]
pub struct Dopri5 {
    ws: Workspace,
    stages: Stages,
}

impl Dopri5 {
    /// Workspace for systems of dimension `dim`.
    pub fn new(dim: usize) -> Self {
        Self {
            ws: Workspace::new(dim),
            stages: Stages {
                k: std::array::from_fn(|_| vec![0.0; dim]),
                y_stage: vec![0.0; dim],
                err: vec![0.0; dim],
                fac_old: 1e-4,
                last_rejected: false,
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
    /// final state), calling `observer` once per accepted step with its dense output.
    ///
    /// Never steps across a breakpoint of `span`: lands on it, evaluates the derivative there
    /// afresh and continues with the smaller of the step proposed before the breakpoint and a
    /// new initial-step estimate.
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

impl Scheme for Stages {
    const ESTIMATOR_ORDER: i32 = 5;

    fn reset(&mut self) {
        self.fac_old = 1e-4;
        self.last_rejected = false;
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
        let y = &ws.y;
        let k1 = &ws.f0;
        let ys = &mut self.y_stage;
        let [k2, k3, k4, k5, k6, k7] = &mut self.k;
        let st = &mut ws.stats;

        for i in 0..n {
            ys[i] = y[i] + h * A21 * k1[i];
        }
        eval(system, st, t + C2 * h, ys, k2)?;
        for i in 0..n {
            ys[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        eval(system, st, t + C3 * h, ys, k3)?;
        for i in 0..n {
            ys[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        eval(system, st, t + C4 * h, ys, k4)?;
        for i in 0..n {
            ys[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        eval(system, st, t + C5 * h, ys, k5)?;
        for i in 0..n {
            ys[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        eval(system, st, times.t_end_eval, ys, k6)?;
        for i in 0..n {
            ws.y_new[i] =
                y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        eval(system, st, times.t_end_eval, &ws.y_new, k7)?;
        for i in 0..n {
            self.err[i] =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        }
        let err = ws.error_norm(&self.err, rtol);
        if err.is_finite() {
            return Ok(Attempt::Error(err));
        }
        let stage_times = [
            t + C2 * h,
            t + C3 * h,
            t + C4 * h,
            t + C5 * h,
            times.t_end_eval,
            times.t_end_eval,
        ];
        let culprit = self
            .k
            .iter()
            .zip(stage_times)
            .find_map(|(k, ts)| first_non_finite(k).map(|i| (ts, i)));
        Ok(Attempt::Failed(culprit))
    }

    fn accept<S: OdeSystem>(
        &mut self,
        ws: &mut Workspace,
        _system: &mut S,
        times: &StepTimes,
    ) -> Result<(), IntegrateError<S::Error>> {
        let h = times.h;
        let [_, k3, k4, k5, k6, k7] = &self.k;
        let k1 = &ws.f0;
        let [q1, q2, q3, q4] = &mut ws.q;
        for i in 0..ws.y.len() {
            let dy = ws.y_new[i] - ws.y[i];
            let bspl = h * k1[i] - dy;
            q1[i] = dy;
            q2[i] = bspl;
            q3[i] = dy - h * k7[i] - bspl;
            q4[i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        // FSAL: the last stage is f(t + h, y_new), the first stage of the next step.
        std::mem::swap(&mut ws.f0, &mut self.k[5]);
        Ok(())
    }

    fn next_after_accept(&mut self, err: f64, h: f64) -> f64 {
        // Lund-stabilised PI controller (Hairer's DOPRI5).
        let fac11 = err.powf(EXPO1);
        let fac = (fac11 / self.fac_old.powf(BETA) / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
        let mut h_new = h / fac;
        self.fac_old = err.max(1e-4);
        if self.last_rejected {
            h_new = h_new.min(h);
        }
        self.last_rejected = false;
        h_new
    }

    fn next_after_reject(&mut self, err: f64, h: f64) -> f64 {
        let fac11 = err.powf(EXPO1);
        self.last_rejected = true;
        h / (fac11 / SAFE).min(1.0 / FAC_MIN)
    }
}

#[cfg(test)]
mod tests {
    use super::super::error::NonFiniteQuantity;
    use super::super::settings::AbsoluteTolerance;
    use super::super::test_problems::*;
    use super::super::trajectory::Trajectory;
    use super::*;
    use std::f64::consts::PI;

    fn run<S: OdeSystem<Error = String>>(
        sys: &mut S,
        span: &Span<'_>,
        y: &mut [f64],
        rtol: f64,
    ) -> Outcome {
        let mut d = Dopri5::new(sys.dim());
        let settings = Settings::with_tolerances(rtol, rtol);
        d.integrate(sys, span, y, &settings, |_| ObserverAction::Continue)
            .unwrap()
    }

    #[test]
    fn exponential_decay_end_and_dense_output() {
        let mut sys = Decay { k: 1.0 };
        let mut d = Dopri5::new(1);
        let settings = Settings::with_tolerances(1e-8, 1e-10);
        let mut y = [1.0];
        let mut worst_dense = 0.0f64;
        let out = d
            .integrate(&mut sys, &Span::new(0.0, 2.0), &mut y, &settings, |v| {
                let tm = 0.5 * (v.t_old() + v.t_new());
                let e = (v.interpolate_component(0, tm) - (-tm).exp()).abs();
                worst_dense = worst_dense.max(e);
                ObserverAction::Continue
            })
            .unwrap();
        let err = (y[0] - (-2.0f64).exp()).abs();
        assert!(err < 1e-8, "end error {err}");
        assert!(worst_dense < 1e-8, "dense error {worst_dense}");
        assert_eq!(out.t, 2.0);
        // FSAL accounting: 6 evaluations per attempt, plus the initial derivative and the
        // initial-step probe.
        let s = out.stats;
        assert_eq!(
            s.rhs_evaluations,
            6 * (s.accepted_steps + s.rejected_steps) + 2
        );
    }

    #[test]
    fn harmonic_oscillator_energy_and_phase() {
        let mut sys = Oscillator;
        for rtol in [1e-6, 1e-9] {
            let mut y = [1.0, 0.0];
            let t_end = 20.0 * PI; // ten periods
            let out = run(&mut sys, &Span::new(0.0, t_end), &mut y, rtol);
            let energy_err = (0.5 * (y[0] * y[0] + y[1] * y[1]) - 0.5).abs();
            // Phase of (x, v) = (cos t, -sin t) is -t; at 20 pi it is 0.
            let phase_err = (-y[1]).atan2(y[0]).abs();
            eprintln!(
                "oscillator rtol {rtol:e}: energy error {energy_err:.2e}, phase error {phase_err:.2e} rad, {} steps",
                out.stats.accepted_steps
            );
            assert!(energy_err < 100.0 * rtol, "energy {energy_err}");
            assert!(phase_err < 100.0 * rtol, "phase {phase_err}");
        }
    }

    /// Van der Pol (mu = 1) from (2, 0) on a grid of spacing `dt` over `[0, t_end]`, sampled
    /// from dense output.
    fn van_der_pol_grid(rtol: f64, t_end: f64, dt: f64) -> (Vec<[f64; 2]>, Outcome) {
        let mut sys = VanDerPol { mu: 1.0 };
        let mut d = Dopri5::new(2);
        let settings = Settings::with_tolerances(rtol, rtol);
        let mut y = [2.0, 0.0];
        let mut grid = Vec::new();
        let mut k = 0;
        let out = d
            .integrate(&mut sys, &Span::new(0.0, t_end), &mut y, &settings, |v| {
                while k as f64 * dt <= v.t_new() {
                    let mut u = [0.0; 2];
                    v.interpolate(k as f64 * dt, &mut u);
                    grid.push(u);
                    k += 1;
                }
                ObserverAction::Continue
            })
            .unwrap();
        (grid, out)
    }

    /// Largest grid error against a run at rtol = atol = 1e-12, for rtol = 1e-4, 1e-6, 1e-8.
    fn van_der_pol_errors(t_end: f64, dt: f64) -> Vec<f64> {
        let (reference, _) = van_der_pol_grid(1e-12, t_end, dt);
        let mut errors = Vec::new();
        for rtol in [1e-4, 1e-6, 1e-8] {
            let (grid, out) = van_der_pol_grid(rtol, t_end, dt);
            assert_eq!(grid.len(), reference.len());
            let err = grid
                .iter()
                .zip(&reference)
                .flat_map(|(a, b)| [(a[0] - b[0]).abs(), (a[1] - b[1]).abs()])
                .fold(0.0, f64::max);
            eprintln!(
                "van der pol mu=1, t in [0,{t_end}], rtol=atol={rtol:e}: max grid error {err:.2e} ({:.2} x rtol), {} accepted, {} rejected, {} rhs",
                err / rtol,
                out.stats.accepted_steps,
                out.stats.rejected_steps,
                out.stats.rhs_evaluations
            );
            errors.push(err);
        }
        errors
    }

    #[test]
    fn van_der_pol_global_error_below_ten_rtol_over_two_seconds() {
        // Two time units: the length of musclesim's runs (~1 s) with margin.
        let errors = van_der_pol_errors(2.0, 0.125);
        for (err, rtol) in errors.iter().zip([1e-4, 1e-6, 1e-8]) {
            assert!(*err < 10.0 * rtol, "rtol {rtol}: error {err}");
        }
    }

    #[test]
    fn van_der_pol_error_proportional_to_tolerance_over_ten_seconds() {
        // Over 1.5 limit cycles the phase error accumulates: measured 39, 22 and 8 x rtol.
        let errors = van_der_pol_errors(10.0, 0.5);
        for (err, rtol) in errors.iter().zip([1e-4, 1e-6, 1e-8]) {
            assert!(*err < 50.0 * rtol, "rtol {rtol}: error {err}");
        }
        // Tolerance proportionality: 100 x tighter tolerance, > 30 x smaller error.
        assert!(errors[0] / errors[1] > 30.0 && errors[1] / errors[2] > 30.0);
    }

    /// Largest dense-output error over a single step of size h on the oscillator.
    fn one_step_dense_error(h: f64) -> f64 {
        let mut sys = Oscillator;
        let mut d = Dopri5::new(2);
        // Huge tolerance: the step of size h is always accepted.
        let settings = Settings {
            initial_step: Some(h),
            ..Settings::with_tolerances(1.0, 1e10)
        };
        let mut y = [1.0, 0.0];
        let mut worst = 0.0f64;
        d.integrate(&mut sys, &Span::new(0.0, 10.0), &mut y, &settings, |v| {
            assert_eq!(v.h(), h);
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
    fn dense_output_is_fourth_order() {
        // Local error of a 4th-order interpolant is O(h^5): halving h divides it by 32.
        let hs = [0.4, 0.2, 0.1, 0.05];
        let errs: Vec<f64> = hs.iter().map(|&h| one_step_dense_error(h)).collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            eprintln!(
                "dense output: error {:.3e} -> {:.3e}, observed local order {order:.2}",
                w[0], w[1]
            );
            assert!(order > 4.6 && order < 5.6, "observed local order {order}");
        }
    }

    #[test]
    fn lands_exactly_on_a_breakpoint_at_5_ms() {
        let mut sys = Switched {
            t_on: 0.005,
            t_off: f64::INFINITY,
            amplitude: 1.0,
            decay: 1.0,
        };
        let mut d = Dopri5::new(1);
        let rtol = 1e-6;
        let settings = Settings::with_tolerances(rtol, rtol);
        let bps = [0.005];
        let mut landed = false;
        let mut worst = 0.0f64;
        let mut y = [0.5];
        let out = d
            .integrate(
                &mut sys,
                &Span::with_breakpoints(0.0, 1.0, &bps),
                &mut y,
                &settings,
                |v| {
                    landed |= v.t_new() == 0.005;
                    assert!(!(v.t_old() < 0.005 && v.t_new() > 0.005), "stepped across");
                    let e = (v.y_new()[0]
                        - Switched::exact(
                            &Switched {
                                t_on: 0.005,
                                t_off: f64::INFINITY,
                                amplitude: 1.0,
                                decay: 1.0,
                            },
                            0.5,
                            v.t_new(),
                        ))
                    .abs();
                    worst = worst.max(e);
                    ObserverAction::Continue
                },
            )
            .unwrap();
        assert!(landed);
        assert!(worst < 10.0 * rtol, "error {worst}");
        assert_eq!(out.stats.restarts, 1);
        eprintln!(
            "step at 5 ms with breakpoint: max error {worst:.2e}, {} accepted {} rejected",
            out.stats.accepted_steps, out.stats.rejected_steps
        );
        // Without the breakpoint the controller must grind through the kink.
        let mut y2 = [0.5];
        let out2 = run(&mut sys, &Span::new(0.0, 1.0), &mut y2, rtol);
        eprintln!(
            "step at 5 ms without breakpoint: end error {:.2e}, {} accepted {} rejected",
            (y2[0] - sys.exact(0.5, 1.0)).abs(),
            out2.stats.accepted_steps,
            out2.stats.rejected_steps
        );
    }

    #[test]
    fn short_pulse_in_a_long_interval_is_never_stepped_over() {
        let mut sys = Switched {
            t_on: 0.6,
            t_off: 0.605,
            amplitude: 100.0,
            decay: 1e-3,
        };
        let bps = [0.6, 0.605];
        let mut y = [0.0];
        let mut d = Dopri5::new(1);
        let settings = Settings::with_tolerances(1e-6, 1e-8);
        let mut hits = [false; 2];
        let out = d
            .integrate(
                &mut sys,
                &Span::with_breakpoints(0.0, 2.0, &bps),
                &mut y,
                &settings,
                |v| {
                    for (k, b) in bps.iter().enumerate() {
                        hits[k] |= v.t_new() == *b;
                    }
                    ObserverAction::Continue
                },
            )
            .unwrap();
        assert_eq!(hits, [true, true]);
        let exact = sys.exact(0.0, 2.0);
        assert!((y[0] - exact).abs() < 1e-6 * exact, "{} vs {exact}", y[0]);
        assert_eq!(out.stats.restarts, 2);
        // The first step after each restart is not tiny: the whole run stays short.
        assert!(out.stats.accepted_steps < 40, "{:?}", out.stats);
        eprintln!("pulse 5 ms in 2 s: {:?}", out.stats);
        // Without breakpoints the pulse is stepped over entirely.
        let mut y2 = [0.0];
        run(&mut sys, &Span::new(0.0, 2.0), &mut y2, 1e-6);
        eprintln!(
            "pulse without breakpoints: y(2) = {} (exact {exact})",
            y2[0]
        );
    }

    #[test]
    fn event_located_to_1e_10() {
        // x = cos t crosses 0 falling at pi/2 and rising at 3 pi/2.
        let mut sys = Oscillator;
        let mut d = Dopri5::new(2);
        let settings = Settings::with_tolerances(1e-12, 1e-12);
        let mut y = [1.0, 0.0];
        let mut traj = Trajectory::new(2);
        d.integrate(&mut sys, &Span::new(0.0, 5.0), &mut y, &settings, |v| {
            traj.push(v);
            ObserverAction::Continue
        })
        .unwrap();
        let x = |_: f64, u: &[f64]| -> Result<f64, ()> { Ok(u[0]) };
        let fall = traj.first_crossing(0.0, 0.0, false, 4, 1e-13, x).unwrap();
        let fall = fall.expect("x falls through 0 at pi/2");
        let rise = traj
            .first_crossing(fall + 0.1, 0.0, true, 4, 1e-13, x)
            .unwrap();
        let rise = rise.expect("x rises through 0 at 3 pi/2");
        let e0 = (fall - PI / 2.0).abs();
        let e1 = (rise - 1.5 * PI).abs();
        eprintln!("event errors: {e0:.2e}, {e1:.2e}");
        assert!(e0 < 1e-10 && e1 < 1e-10, "{e0} {e1}");
    }

    #[test]
    fn observer_can_stop() {
        let mut sys = Decay { k: 1.0 };
        let mut d = Dopri5::new(1);
        let mut y = [1.0];
        let out = d
            .integrate(
                &mut sys,
                &Span::new(0.0, 10.0),
                &mut y,
                &Settings::default(),
                |v| {
                    if v.t_new() > 1.0 {
                        ObserverAction::Stop
                    } else {
                        ObserverAction::Continue
                    }
                },
            )
            .unwrap();
        assert!(out.stopped_by_observer);
        assert!(out.t > 1.0 && out.t < 10.0);
        assert!((y[0] - (-out.t).exp()).abs() < 1e-6);
    }

    #[test]
    fn workspace_reuse_gives_identical_runs() {
        let mut sys = VanDerPol { mu: 1.0 };
        let mut d = Dopri5::new(2);
        let s = Settings::default();
        let mut a = [2.0, 0.0];
        let oa = d
            .integrate(&mut sys, &Span::new(0.0, 3.0), &mut a, &s, |_| {
                ObserverAction::Continue
            })
            .unwrap();
        let mut b = [2.0, 0.0];
        let ob = d
            .integrate(&mut sys, &Span::new(0.0, 3.0), &mut b, &s, |_| {
                ObserverAction::Continue
            })
            .unwrap();
        assert_eq!(a, b);
        assert_eq!(oa, ob);
    }

    #[test]
    fn nan_derivative_is_an_error_naming_time_and_component() {
        let mut sys = NanAfter { t_nan: 0.5 };
        let mut d = Dopri5::new(2);
        let mut y = [1.0, 1.0];
        let err = d
            .integrate(
                &mut sys,
                &Span::new(0.0, 1.0),
                &mut y,
                &Settings::default(),
                |_| ObserverAction::Continue,
            )
            .unwrap_err();
        match err {
            IntegrateError::NonFinite {
                t,
                component,
                quantity,
            } => {
                assert_eq!(component, 1);
                assert_eq!(quantity, NonFiniteQuantity::Derivative);
                assert!(t > 0.5 && t < 0.5 + 1e-9, "t = {t}");
            }
            e => panic!("unexpected {e:?}"),
        }
        // NaN in the initial state.
        let mut y = [1.0, f64::NAN];
        let err = d
            .integrate(
                &mut sys,
                &Span::new(0.0, 1.0),
                &mut y,
                &Settings::default(),
                |_| ObserverAction::Continue,
            )
            .unwrap_err();
        assert_eq!(
            err,
            IntegrateError::NonFinite {
                t: 0.0,
                component: 1,
                quantity: NonFiniteQuantity::State
            }
        );
    }

    #[test]
    fn step_underflow_at_blow_up() {
        let mut sys = BlowUp;
        let mut d = Dopri5::new(1);
        let mut y = [1.0];
        let err = d
            .integrate(
                &mut sys,
                &Span::new(0.0, 2.0),
                &mut y,
                &Settings::default(),
                |_| ObserverAction::Continue,
            )
            .unwrap_err();
        match err {
            IntegrateError::StepSizeUnderflow { t, h } => {
                assert!((t - 1.0).abs() < 1e-3, "t = {t}");
                assert!(h < 1e-10, "h = {h}");
            }
            e => panic!("unexpected {e:?}"),
        }
        // With a minimum step the failure comes earlier and names it.
        let s = Settings {
            h_min: 1e-3,
            ..Settings::default()
        };
        let mut y = [1.0];
        let err = d
            .integrate(&mut sys, &Span::new(0.0, 2.0), &mut y, &s, |_| {
                ObserverAction::Continue
            })
            .unwrap_err();
        match err {
            IntegrateError::StepSizeUnderflow { t, h } => {
                assert!(h < 1e-3 && t < 1.0 && t > 0.9, "t = {t}, h = {h}");
            }
            e => panic!("unexpected {e:?}"),
        }
    }

    #[test]
    fn max_steps_and_system_errors() {
        let mut sys = VanDerPol { mu: 1.0 };
        let mut d = Dopri5::new(2);
        let s = Settings {
            max_steps: 5,
            ..Settings::default()
        };
        let mut y = [2.0, 0.0];
        let err = d
            .integrate(&mut sys, &Span::new(0.0, 10.0), &mut y, &s, |_| {
                ObserverAction::Continue
            })
            .unwrap_err();
        assert!(matches!(err, IntegrateError::TooManySteps { count: 5, t } if t > 0.0 && t < 10.0));

        let mut sys = FailsAfter { t_fail: 0.5 };
        let mut d = Dopri5::new(1);
        let mut y = [0.0];
        let err = d
            .integrate(
                &mut sys,
                &Span::new(0.0, 1.0),
                &mut y,
                &Settings::default(),
                |_| ObserverAction::Continue,
            )
            .unwrap_err();
        match err {
            IntegrateError::System { t, source } => {
                assert!(t > 0.5);
                assert_eq!(source, "fiber length out of range");
            }
            e => panic!("unexpected {e:?}"),
        }
    }

    #[test]
    fn invalid_inputs_are_errors() {
        let mut sys = Decay { k: 1.0 };
        let mut d = Dopri5::new(1);
        let mut y2 = [1.0, 2.0];
        let e = d
            .integrate(
                &mut sys,
                &Span::new(0.0, 1.0),
                &mut y2,
                &Settings::default(),
                |_| ObserverAction::Continue,
            )
            .unwrap_err();
        assert!(matches!(
            e,
            IntegrateError::DimensionMismatch {
                expected: 1,
                found: 2,
                ..
            }
        ));
        let mut y = [1.0];
        let bad_bps = [0.5, 0.2];
        let e = d
            .integrate(
                &mut sys,
                &Span::with_breakpoints(0.0, 1.0, &bad_bps),
                &mut y,
                &Settings::default(),
                |_| ObserverAction::Continue,
            )
            .unwrap_err();
        assert!(matches!(e, IntegrateError::InvalidSettings { .. }));
        let e = d
            .integrate(
                &mut sys,
                &Span::new(1.0, 0.0),
                &mut y,
                &Settings::default(),
                |_| ObserverAction::Continue,
            )
            .unwrap_err();
        assert!(matches!(e, IntegrateError::InvalidSettings { .. }));
        let s = Settings {
            atol: AbsoluteTolerance::PerComponent(vec![1e-6, 1e-6]),
            ..Settings::default()
        };
        let e = d
            .integrate(&mut sys, &Span::new(0.0, 1.0), &mut y, &s, |_| {
                ObserverAction::Continue
            })
            .unwrap_err();
        assert!(matches!(
            e,
            IntegrateError::DimensionMismatch {
                expected: 1,
                found: 2,
                ..
            }
        ));
        // Zero-length span: no step, state untouched.
        let out = d
            .integrate(
                &mut sys,
                &Span::new(1.0, 1.0),
                &mut y,
                &Settings::default(),
                |_| ObserverAction::Continue,
            )
            .unwrap();
        assert_eq!(out.stats.accepted_steps, 0);
        assert_eq!(y, [1.0]);
    }
}
