//! FK, RNEA, CRBA and ABA on the 7-dof Panda arm (fingers fixed), and the coupled-coordinate
//! model of gait2392's right leg (issue 13 §3: 7 coordinates, the knee's two translations
//! coupled by splines): one position stage (the joints' state from the coordinates, then the
//! kinematics) and the projected forward dynamics. Run with
//! `cargo bench --bench dynamics -- --noplot`.

use criterion::{criterion_group, criterion_main, Criterion};
use musclesim::dynamics::{aba, crba, forward_kinematics, rnea, Data};
use musclesim::spec::urdf_tree::{from_urdf, UrdfOptions};
use nalgebra::Vector3;
use std::hint::black_box;

fn arm(c: &mut Criterion) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/dynamics/robots/panda/panda_arm7.urdf"
    );
    let robot = match urdf_rs::read_file(path) {
        Ok(r) => r,
        Err(e) => panic!("{path}: {e}"),
    };
    let tree = match from_urdf(&robot, &UrdfOptions::default()) {
        Ok(t) => t,
        Err(e) => panic!("{path}: {e:?}"),
    };
    assert_eq!(tree.nq(), 7);
    let mut data = Data::new(&tree);
    let q = [0.1, -0.4, 0.3, -1.9, 0.2, 1.4, 0.5];
    let v = [0.3, -0.2, 0.5, 0.1, -0.6, 0.4, 0.2];
    let a = [1.0, -0.5, 0.2, 0.3, -0.1, 0.8, -0.7];
    let tau = [2.0, -10.0, 1.0, 5.0, 0.5, 1.5, -0.2];
    let g = Vector3::new(0.0, 0.0, -9.81);
    c.bench_function("panda7 forward_kinematics", |b| {
        b.iter(|| forward_kinematics(&tree, &mut data, black_box(&q)).is_ok())
    });
    c.bench_function("panda7 rnea", |b| {
        b.iter(|| {
            rnea(
                &tree,
                &mut data,
                black_box(&q),
                black_box(&v),
                black_box(&a),
                &g,
            )
            .map(|t| t[0])
            .ok()
        })
    });
    c.bench_function("panda7 crba", |b| {
        b.iter(|| {
            crba(&tree, &mut data, black_box(&q))
                .map(|m| m[(0, 0)])
                .ok()
        })
    });
    c.bench_function("panda7 aba", |b| {
        b.iter(|| {
            aba(
                &tree,
                &mut data,
                black_box(&q),
                black_box(&v),
                black_box(&tau),
                &g,
            )
            .map(|t| t[0])
            .ok()
        })
    });
}

fn gait2392_leg(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/opensim_models/gait2392_leg/gait2392_leg.xml");
    let model = match musclesim::compile::load_files(&path, None, &Default::default()) {
        Ok((m, _)) => m,
        Err(e) => panic!("{}: {e:?}", path.display()),
    };
    assert_eq!((model.nq(), model.couplings.len()), (7, 2));
    let mut data = musclesim::model::Data::new(&model);
    let q = [0.4, -0.2, 0.1, -0.9, 0.2, 0.1, -0.3];
    let v = [0.3, -0.2, 0.5, 0.1, -0.6, 0.4, 0.2];
    let tau = [2.0, -10.0, 1.0, 5.0, 0.5, 1.5, -0.2];
    c.bench_function("gait2392 leg position stage", |b| {
        b.iter(|| musclesim::model::fwd_position(&model, black_box(&q), &mut data).is_ok())
    });
    c.bench_function("gait2392 leg projected forward dynamics", |b| {
        b.iter(|| {
            musclesim::model::dynamics::forward_dynamics(
                &model,
                &mut data,
                black_box(&q),
                black_box(&v),
                black_box(&tau),
            )
            .map(|x| x[0])
            .ok()
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = arm, gait2392_leg
}
criterion_main!(benches);
