//! Steps per second of both integrators on small systems (criterion; run with
//! `cargo bench --bench integrate -- --noplot`). Throughput is reported in accepted steps.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use musclesim::integrate::{Integrator, Method, ObserverAction, OdeSystem, Settings, Span};
use std::hint::black_box;

/// Van der Pol, mu = 1.
struct VanDerPol;
impl OdeSystem for VanDerPol {
    type Error = ();
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), ()> {
        d[0] = y[1];
        d[1] = (1.0 - y[0] * y[0]) * y[1] - y[0];
        Ok(())
    }
}

/// Eight first-order lags driven by a 5 ms pulse (the shape of activation dynamics: time
/// constants 15-50 ms), weakly coupled, with a slow second-order mode.
struct PulsedLags;
impl PulsedLags {
    const PULSE: [f64; 2] = [0.1, 0.105];
}
impl OdeSystem for PulsedLags {
    type Error = ();
    fn dim(&self) -> usize {
        8
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), ()> {
        let u = if (Self::PULSE[0]..Self::PULSE[1]).contains(&t) {
            1.0
        } else {
            0.01
        };
        for i in 0..6 {
            let tau = if u > y[i] { 0.015 } else { 0.05 } * (1.0 + 0.1 * i as f64);
            d[i] = (u - y[i]) / tau + 0.1 * (y[(i + 1) % 6] - y[i]);
        }
        d[6] = y[7];
        d[7] = -40.0 * y[6] - 2.0 * y[7] + 50.0 * (y[0] + y[1] + y[2] - y[3] - y[4] - y[5]);
        Ok(())
    }
}

fn run<S: OdeSystem>(
    integ: &mut Integrator,
    sys: &mut S,
    y0: &[f64],
    y: &mut [f64],
    span: &Span<'_>,
    settings: &Settings,
) -> usize {
    y.copy_from_slice(y0);
    integ
        .integrate(sys, span, y, settings, |v| {
            black_box(v.t_new());
            ObserverAction::Continue
        })
        .map(|o| o.stats.accepted_steps)
        .unwrap_or(0)
}

fn bench(c: &mut Criterion) {
    let settings = Settings::with_tolerances(1e-6, 1e-8);
    for method in [Method::Dopri5, Method::Rodas4] {
        let mut group = c.benchmark_group(format!("{method:?}"));
        // Van der Pol over 1 s.
        let span = Span::new(0.0, 1.0);
        let mut integ = Integrator::new(method, 2);
        let mut y = [0.0; 2];
        let steps = run(
            &mut integ,
            &mut VanDerPol,
            &[2.0, 0.0],
            &mut y,
            &span,
            &settings,
        );
        eprintln!("{method:?} van der pol 1 s: {:?}", integ.stats());
        group.throughput(Throughput::Elements(steps as u64));
        group.bench_function("van_der_pol_1s", |b| {
            b.iter(|| {
                run(
                    &mut integ,
                    &mut VanDerPol,
                    &[2.0, 0.0],
                    &mut y,
                    &span,
                    &settings,
                )
            })
        });
        // Pulsed lags over 1 s with breakpoints at the pulse edges.
        let span = Span::with_breakpoints(0.0, 1.0, &PulsedLags::PULSE);
        let mut integ = Integrator::new(method, 8);
        let mut y = [0.0; 8];
        let y0 = [0.01; 8];
        let steps = run(&mut integ, &mut PulsedLags, &y0, &mut y, &span, &settings);
        eprintln!("{method:?} pulsed lags 1 s: {:?}", integ.stats());
        group.throughput(Throughput::Elements(steps as u64));
        group.bench_function("pulsed_lags_8_1s", |b| {
            b.iter(|| run(&mut integ, &mut PulsedLags, &y0, &mut y, &span, &settings))
        });
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
