//! Timing of the muscle hot path: `derivative` (per call) and `equilibrium`.
//! Run with `cargo bench --bench muscle -- --noplot`.

use criterion::{criterion_group, criterion_main, Criterion};
use musclesim::muscle::{derivative, equilibrium, Muscle, MuscleParams, MuscleSettings};
use std::hint::black_box;

fn soleus(settings: MuscleSettings) -> Option<Muscle> {
    let p = MuscleParams::young_adult(3150.0, 0.030, 8.8 * 0.030, 25f64.to_radians());
    Muscle::new("soleus", p, settings).ok()
}

fn bench(c: &mut Criterion) {
    let Some(m) = soleus(MuscleSettings::default()) else {
        return;
    };
    let lmt = 0.264 + 0.030 * 0.9 + 0.005;
    c.bench_function("derivative (soleus, toe region)", |b| {
        b.iter(|| {
            derivative(
                black_box(&m),
                black_box(0.7),
                black_box(0.4),
                black_box(0.95),
                black_box(lmt),
            )
        })
    });
    c.bench_function("derivative (soleus, linear tendon)", |b| {
        b.iter(|| {
            derivative(
                black_box(&m),
                black_box(1.0),
                black_box(1.0),
                black_box(0.8),
                black_box(lmt + 0.01),
            )
        })
    });
    c.bench_function("equilibrium (soleus, a = 0.5)", |b| {
        b.iter(|| equilibrium(black_box(&m), black_box(0.5), black_box(lmt)))
    });
    c.bench_function("equilibrium (soleus, a = 0)", |b| {
        b.iter(|| equilibrium(black_box(&m), black_box(0.0), black_box(lmt)))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
