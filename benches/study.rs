//! Timing of the studies: the numerical core (Sobol index estimation with N = 1024, d = 5, a
//! trivial model, 1000 bootstrap resamples; 1000 cohort draws) and the commands' work on the
//! shipped ankle model (the attribution table of `examples/studies/attribution.xml`, 12 model
//! runs; 8 subjects of `tests/data/studies/cohort_1000.xml`, every outcome of the five ankle protocols).
//! Run with `cargo bench --bench study -- --noplot`. The 1000-subject cohort is timed with the
//! command itself (README, "Performance": `time musclesim cohort ... --jobs 2`).

use criterion::{criterion_group, criterion_main, Criterion};
use musclesim::study::sobol_indices::{estimate, Bootstrap, SaltelliDesign};
use musclesim::study::{
    Bounds, Cohort, Continuous, ContinuousVariable, Discrete, GroupVariable, Shape,
};
use std::hint::black_box;

fn sobol(c: &mut Criterion) {
    let Ok(design) = SaltelliDesign::new(1024, 5, 1) else {
        return;
    };
    let model = |x: &[f64]| x[0] + 2.0 * x[1] * x[2] + x[3].powi(2) - x[4];
    c.bench_function(
        "sobol indices (N=1024, d=5, design + model + 1000 resamples)",
        |b| {
            b.iter(|| {
                let Ok(m) = design.matrix(0..design.rows()) else {
                    return;
                };
                let y: Vec<f64> = m.chunks_exact(5).map(model).collect();
                black_box(estimate(&design, &y, &Bootstrap::default()).ok());
            })
        },
    );
}

fn cohort(c: &mut Criterion) {
    let var = |name: &str, shape, valid| -> Option<ContinuousVariable> {
        Some(ContinuousVariable {
            name: name.into(),
            distribution: Continuous::new(shape, Bounds::default()).ok()?,
            valid,
        })
    };
    let (Some(h), Some(m), Some(s), Ok(sex), Ok(age)) = (
        var(
            "height",
            Shape::Normal { mean: 1.7, sd: 0.1 },
            Some((1.2, 2.2)),
        ),
        var(
            "mass",
            Shape::Normal {
                mean: 70.0,
                sd: 12.0,
            },
            Some((35.0, 150.0)),
        ),
        var(
            "strength",
            Shape::LogNormal {
                mu: 0.0,
                sigma: 0.2,
            },
            None,
        ),
        Discrete::new(&[0.5, 0.5]),
        Discrete::new(&[0.5, 0.5]),
    ) else {
        return;
    };
    let groups = vec![
        GroupVariable {
            name: "sex".into(),
            distribution: sex,
        },
        GroupVariable {
            name: "age".into(),
            distribution: age,
        },
    ];
    let r = vec![
        vec![1.0, 0.6, 0.0],
        vec![0.6, 1.0, 0.3],
        vec![0.0, 0.3, 1.0],
    ];
    let Ok(cohort) = Cohort::new(2026, groups, vec![h, m, s], Some(&r)) else {
        return;
    };
    c.bench_function(
        "1000 cohort draws (2 groups, 3 correlated variables)",
        |b| b.iter(|| black_box(cohort.subjects(0..1000).ok())),
    );
}

fn commands(c: &mut Criterion) {
    use musclesim::studies::{cohort as study_cohort, sensitivity, StudyModel};
    let load = |name: &str| {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
        StudyModel::load(&musclesim::spec::Sources::new(), &path)
            .map(|(m, _)| m)
            .ok()
    };
    let (Some(attribution), Some(cohort)) = (
        load("examples/studies/attribution.xml"),
        load("tests/data/studies/cohort_1000.xml"),
    ) else {
        return;
    };
    let mut g = c.benchmark_group("study commands");
    g.sample_size(10);
    g.bench_function(
        "attribution table (shipped model, 12 runs of 10 outcomes)",
        |b| b.iter(|| black_box(sensitivity::attribution_csv(&attribution).ok())),
    );
    let Some(spec) = cohort.study.cohort.as_ref() else {
        return;
    };
    g.bench_function(
        "8 cohort subjects (every outcome of the five ankle protocols)",
        |b| b.iter(|| black_box(study_cohort::run_range(&cohort, spec, 0..8, &|| {}).ok())),
    );
    g.finish();
}

criterion_group!(benches, sobol, cohort, commands);
criterion_main!(benches);
