//! Whole-model benchmarks: loading the shipped model, one second of simulated time of the ankle
//! model, the whole reproduction (`reproduce --json` work without process start), the ankle
//! model's dynamics and model stages, and how the cost grows with muscles and links.
//! Run with `cargo bench --bench simulate`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use musclesim::compile::{compile, compile_urdf, LoadOptions, TextSource};
use musclesim::dynamics::{aba, crba, forward_kinematics, rnea, Data};
use musclesim::integrate::ObserverAction;
use musclesim::model::{self, Model, MuscleState};
use musclesim::reproduce::{self, ModelFiles, ReproduceOptions};
use musclesim::simulate::{ExcitationFn, Motion, RunConfig, Simulator};
use nalgebra::Vector3;

fn shipped() -> (TextSource, TextSource) {
    let f = ModelFiles::embedded();
    (f.urdf, f.muscles)
}

fn ankle() -> Model {
    let (u, m) = shipped();
    compile(&u, &m, &LoadOptions::default()).unwrap().0
}

/// One second, ankle and knee locked (5 deg DF, 20 deg flexion), every muscle excited at 1.
fn one_second(model: &Model, rtol: f64) -> usize {
    let mut cfg = RunConfig::new(model, 1.0);
    cfg.motions = vec![Motion::Locked((-20f64).to_radians()); model.nq()];
    if let Some(a) = model.coordinate("ankle_r") {
        cfg.motions[a.0] = Motion::Locked((5f64).to_radians());
    }
    cfg.excitations = vec![ExcitationFn::constant(1.0); model.muscles.len()];
    cfg.integrator.rtol = rtol;
    cfg.integrator.atol = rtol * 1e-2;
    let mut sim = Simulator::new(model, cfg).unwrap();
    let mut y = sim.initial_state().unwrap();
    sim.run(&mut y, |_| ObserverAction::Continue)
        .unwrap()
        .accepted_steps
}

fn load(c: &mut Criterion) {
    let (u, m) = shipped();
    c.bench_function("load and compile the shipped model", |b| {
        b.iter(|| compile(black_box(&u), black_box(&m), &LoadOptions::default()).is_ok())
    });
}

fn simulate(c: &mut Criterion) {
    let model = ankle();
    let mut g = c.benchmark_group("ankle model, 1 s simulated, all muscles excited, locked");
    for rtol in [1e-6, 1e-9] {
        g.bench_with_input(
            BenchmarkId::from_parameter(format!("rtol {rtol:e}")),
            &rtol,
            |b, r| b.iter(|| one_second(&model, *r)),
        );
    }
    g.finish();
}

fn ankle_dynamics(c: &mut Criterion) {
    let model = ankle();
    let tree = &model.tree;
    let mut data = Data::new(tree);
    let q = [(-20f64).to_radians(), 0.1];
    let v = [0.3, -1.0];
    let a = [1.0, 2.0];
    let g = Vector3::new(-9.81, 0.0, 0.0);
    c.bench_function("ankle forward_kinematics", |b| {
        b.iter(|| forward_kinematics(tree, &mut data, black_box(&q)).is_ok())
    });
    c.bench_function("ankle rnea", |b| {
        b.iter(|| rnea(tree, &mut data, black_box(&q), &v, &a, &g).is_ok())
    });
    c.bench_function("ankle aba", |b| {
        b.iter(|| aba(tree, &mut data, black_box(&q), &v, &a, &g).is_ok())
    });
    c.bench_function("ankle crba", |b| {
        b.iter(|| crba(tree, &mut data, black_box(&q)).is_ok())
    });
}

/// The model stages of the shipped ankle (two coordinates, four muscles): one position stage
/// (kinematics, every path's length and moment arms) and one actuation stage (every muscle's
/// evaluation, tendon forces, generalised muscle forces).
fn ankle_stages(c: &mut Criterion) {
    let model = ankle();
    let mut data = model::Data::new(&model);
    let q = [(-20f64).to_radians(), 0.1];
    let v = [0.3, -1.0];
    let states: Vec<MuscleState> = (0..model.muscles.len())
        .map(|_| MuscleState {
            activation: 0.5,
            fiber_length: 1.0,
        })
        .collect();
    model::fwd_position(&model, &q, &mut data).unwrap();
    model::fwd_velocity(&model, &v, &mut data);
    c.bench_function("ankle fwd_position + fwd_actuation", |b| {
        b.iter(|| {
            model::fwd_position(&model, black_box(&q), &mut data).is_ok()
                && model::fwd_actuation(&model, black_box(&states), &mut data).is_ok()
        })
    });
}

fn reproduction(c: &mut Criterion) {
    let files = ModelFiles::embedded();
    let mut g = c.benchmark_group("whole reproduction (default variant, 4 groups)");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    for parallel in [false, true] {
        let opts = ReproduceOptions {
            only_variant: Some("best-fit".into()),
            skip_choices: true,
            skip_series: true,
            parallel,
            ..Default::default()
        };
        g.bench_function(if parallel { "parallel" } else { "serial" }, |b| {
            b.iter(|| reproduce::reproduce(&files, &opts).is_ok())
        });
    }
    g.finish();
}

/// The ankle model with its four muscles repeated `copies` times (4, 40, 400 muscles).
fn many_muscles(copies: usize) -> Model {
    let (u, m) = shipped();
    let text = &m.text;
    let start = text.find("  <muscle name=").unwrap();
    let end = text.rfind("</muscle>").unwrap() + "</muscle>".len();
    let block = &text[start..end];
    let mut body = String::new();
    for i in 0..copies {
        body.push_str(&block.replace("<muscle name=\"", &format!("<muscle name=\"c{i}_")));
        body.push('\n');
    }
    let mut out = format!("{}{}{}", &text[..start], body, &text[end..]);
    // The variants name the original muscles: drop them.
    if let (Some(a), Some(b)) = (out.find("<variants"), out.find("</variants>")) {
        out.replace_range(a..b + "</variants>".len(), "");
    }
    let src = TextSource {
        name: "many.xml".into(),
        text: out,
    };
    compile(&u, &src, &LoadOptions::default()).unwrap().0
}

/// A chain of `n` revolute links under gravity, all free.
fn chain(n: usize) -> Model {
    let mut s = String::from("<robot name=\"chain\"><link name=\"l0\"/>\n");
    for i in 1..=n {
        s.push_str(&format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"0 0 -0.25\"/><mass value=\"1\"/><inertia ixx=\"0.02\" iyy=\"0.02\" izz=\"0.001\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n\
             <joint name=\"j{i}\" type=\"continuous\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0 0 -0.5\"/><axis xyz=\"{}\"/></joint>\n",
            i - 1,
            if i % 2 == 0 { "1 0 0" } else { "0 1 0" }
        ));
    }
    s.push_str("</robot>");
    let src = TextSource {
        name: "chain.urdf".into(),
        text: s,
    };
    compile_urdf(&src, Vector3::new(0.0, 0.0, -9.81)).unwrap().0
}

fn scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("1 s simulated vs number of muscles (rtol 1e-6)");
    g.sample_size(10);
    for copies in [1, 10, 100] {
        let model = many_muscles(copies);
        g.bench_with_input(BenchmarkId::from_parameter(4 * copies), &model, |b, m| {
            b.iter(|| one_second(m, 1e-6))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("0.1 s simulated passive chain vs number of links (rtol 1e-6)");
    g.sample_size(10);
    for n in [1, 2, 4, 8, 16, 32, 64] {
        let model = chain(n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &model, |b, m| {
            b.iter(|| {
                let mut cfg = RunConfig::new(m, 0.1);
                cfg.motions = (0..m.nq())
                    .map(|i| Motion::Free {
                        q0: 0.1 * (i as f64 + 1.0).sin(),
                        v0: 0.0,
                    })
                    .collect();
                cfg.integrator.rtol = 1e-6;
                cfg.integrator.atol = 1e-8;
                let mut sim = Simulator::new(m, cfg).unwrap();
                let mut y = sim.initial_state().unwrap();
                sim.run(&mut y, |_| ObserverAction::Continue)
                    .unwrap()
                    .accepted_steps
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = load, simulate, ankle_dynamics, ankle_stages, reproduction, scaling
}
criterion_main!(benches);
