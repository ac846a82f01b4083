//! Timing of one wrap: cylinder and sphere (`geometry::wrap`), and one SimmSpline evaluation.
//! Run with `cargo bench --bench geometry -- --noplot`.

use criterion::{criterion_group, criterion_main, Criterion};
use musclesim::geometry::function::Function;
use musclesim::geometry::wrap::{cylinder::Cylinder, sphere::Sphere, Quadrant};
use nalgebra::Vector3;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let (p, s) = (
        Vector3::new(0.004, 0.06, -0.015),
        Vector3::new(-0.02, -0.045, 0.025),
    );
    if let Ok(cyl) = Cylinder::new(0.03, 0.2, Quadrant::All) {
        c.bench_function("cylinder wrap (oblique, engaged)", |b| {
            b.iter(|| cyl.wrap(black_box(&p), black_box(&s)))
        });
    }
    if let Ok(sph) = Sphere::new(0.03, Quadrant::All) {
        c.bench_function("sphere wrap (engaged)", |b| {
            b.iter(|| sph.wrap(black_box(&p), black_box(&s)))
        });
    }
    let x = [
        -2.0944, -1.74533, -1.39626, -1.04, -0.698132, -0.349066, -0.174533, 0.197344,
    ];
    let y = [
        -0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227,
    ];
    if let Ok(f) = Function::simm_spline(&x, &y) {
        c.bench_function("SimmSpline eval (8 knots)", |b| {
            b.iter(|| f.eval(black_box(-0.5)))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
