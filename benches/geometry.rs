//! Timing of one wrap: cylinder and sphere (`geometry::wrap`), one SimmSpline evaluation, and
//! one position stage (`model::fwd_position`) of arm26 in our formats
//! (tests/data/opensim_models/arm26/muscles_cylinders.xml: 6 muscles, its two cylinders; the
//! ellipsoid path wraps left out until ellipsoid wrapping exists) at a posture where TRI engages.
//! `musclesim export` (issue 14: under 20 ms): parse + compile + write of models/thelen2003
//! (`--variant opensim`), and of gait2392's right leg imported in-process (`--side r
//! --weld-base`, 46 muscles).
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

fn spec(urdf: (&str, String), muscles: String) -> Option<musclesim::spec::ModelSpec> {
    use musclesim::compile::TextSource;
    musclesim::spec::ModelSpec::parse(
        TextSource {
            name: urdf.0.into(),
            text: urdf.1,
        },
        TextSource {
            name: "muscles.xml".into(),
            text: muscles,
        },
    )
    .ok()
}

/// gait2392's right leg, imported as `import --side r --weld-base` does.
fn gait2392_leg() -> Option<musclesim::spec::ModelSpec> {
    use musclesim::import::{import, ImportOptions, Provenance, Selection};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/opensim_models/gait2392_thelen2003muscle.osim");
    let text = std::fs::read_to_string(path).ok()?;
    let osim = musclesim::osim::parse("gait2392.osim", &text).ok()?;
    let imported = import(
        &osim,
        &ImportOptions {
            selection: Selection::Side('r'),
            locks: Vec::new(),
            weld_base: true,
            provenance: Provenance {
                file_name: "gait2392.osim".into(),
                sha256: "0".into(),
                musclesim_version: "bench".into(),
            },
        },
    )
    .ok()?;
    spec((&imported.urdf_name, imported.urdf), imported.muscles)
}

fn export(c: &mut Criterion) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/thelen2003");
    let read = |f: &str| std::fs::read_to_string(dir.join(f)).ok();
    let opts = musclesim::compile::LoadOptions {
        variant: Some("opensim".into()),
        ..Default::default()
    };
    if let (Some(u), Some(m)) = (read("ankle.urdf"), read("muscles.xml")) {
        if let Some(s) = spec(("ankle.urdf", u), m) {
            c.bench_function("export thelen2003 (compile + write, 4 muscles)", |b| {
                b.iter(|| musclesim::export::export_spec(black_box(&s), &opts))
            });
        }
    }
    if let Some(s) = gait2392_leg() {
        let opts = musclesim::compile::LoadOptions::default();
        c.bench_function("export gait2392 leg (compile + write, 46 muscles)", |b| {
            b.iter(|| musclesim::export::export_spec(black_box(&s), &opts))
        });
    }
}

/// `musclesim import` without its file writes: read the .osim text (positioned XML reader),
/// hash it for the provenance, and build the URDF, the muscle file and the report. Issue 14
/// asks for gait2392 (92 muscles) under 50 ms.
fn import_bench(c: &mut Criterion) {
    use musclesim::import::{import, ImportOptions, Provenance, Selection};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/opensim_models/gait2392_thelen2003muscle.osim");
    let Ok(text) = std::fs::read_to_string(path) else {
        return;
    };
    let run = |text: &str| {
        let osim = musclesim::osim::parse("gait2392.osim", text).ok()?;
        import(
            &osim,
            &ImportOptions {
                selection: Selection::All,
                locks: Vec::new(),
                weld_base: true,
                provenance: Provenance {
                    file_name: "gait2392.osim".into(),
                    sha256: musclesim::compile::sha256_hex(text),
                    musclesim_version: "bench".into(),
                },
            },
        )
        .ok()
    };
    let n = run(&text).map(|i| i.muscles.matches("<muscle ").count());
    assert_eq!(n, Some(92), "gait2392 imports whole with --weld-base");
    c.bench_function(
        "import gait2392 (parse + sha256 + import, 92 muscles)",
        |b| b.iter(|| run(black_box(&text))),
    );
}

criterion_group!(benches, bench, position_stage, export, import_bench);
criterion_main!(benches);
