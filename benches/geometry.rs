//! Timing of one wrap: cylinder and sphere (`geometry::wrap`), one SimmSpline evaluation, and
//! one position stage (`model::fwd_position`) of arm26 in our formats
//! (tests/data/opensim_models/arm26/muscles_cylinders.xml: 6 muscles, its two cylinders; the
//! ellipsoid path wraps left out until ellipsoid wrapping exists) at a posture where TRI engages.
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

/// arm26 with its cylinder wraps (muscles_cylinders.xml: no ellipsoid path wrap).
fn arm26() -> Option<musclesim::model::Model> {
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/opensim_models/arm26");
    musclesim::compile::load_files(
        &dir.join("muscles_cylinders.xml"),
        None,
        &musclesim::compile::LoadOptions::default(),
    )
    .ok()
    .map(|(m, _)| m)
}

fn position_stage(c: &mut Criterion) {
    let Some(model) = arm26() else {
        return;
    };
    let mut data = musclesim::model::Data::new(&model);
    // Elbow 120 deg, shoulder 30 deg: TRI wraps TRIlong, TRIlat, TRImed (and BRA not).
    let q = [30f64.to_radians(), 120f64.to_radians()];
    c.bench_function("arm26 position stage (6 muscles, TRI engaged)", |b| {
        b.iter(|| musclesim::model::fwd_position(&model, black_box(&q), &mut data))
    });
}

criterion_group!(benches, bench, position_stage);
criterion_main!(benches);
