//! Agreement with Pinocchio on real URDFs (fixtures from tools/pinocchio_fixtures.py):
//! |a − b| ≤ 1e-9 (|b| + 1) for every link pose, generalised force, acceleration and
//! mass-matrix entry.

#![allow(clippy::needless_range_loop)] // index loops compare several parallel arrays
use musclesim::dynamics::inertia::InertiaProblem;
use musclesim::dynamics::{
    aba, crba, forward_kinematics, gravity_forces, rnea, Data, InertiaPolicy, Tree, TreeElement,
    TreeErrorKind, TreeWarning,
};
use musclesim::spec::urdf_tree::{from_urdf, UrdfOptions};
use nalgebra::{Matrix3, Vector3};
use serde_json::Value;
use std::path::Path;

const TOL: f64 = 1e-9;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= TOL * (b.abs() + 1.0)
}

fn load(urdf: &str, options: &UrdfOptions) -> Tree {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(urdf);
    let robot = urdf_rs::read_file(&path).unwrap_or_else(|e| panic!("{urdf}: {e}"));
    from_urdf(&robot, options).unwrap_or_else(|e| panic!("{urdf}: {e:?}"))
}

fn by_coordinate(tree: &Tree, map: &Value) -> Vec<f64> {
    tree.coordinate_names()
        .iter()
        .map(|n| {
            map[n.as_str()]
                .as_f64()
                .unwrap_or_else(|| panic!("no value for {n}"))
        })
        .collect()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn check_robot(name: &str) {
    check_robot_with(name, &UrdfOptions::default());
}

fn check_robot_with(name: &str, options: &UrdfOptions) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("tests/data/dynamics/fixtures/{name}.json"));
    let text = std::fs::read_to_string(&path).expect("fixture");
    let doc: Value = serde_json::from_str(&text).expect("json");
    let tree = load(doc["urdf"].as_str().expect("urdf"), options);
    let g = floats(&doc["gravity"]);
    let gravity = Vector3::new(g[0], g[1], g[2]);
    let joints: Vec<&str> = doc["joints"]
        .as_array()
        .expect("joints")
        .iter()
        .map(|j| j.as_str().expect("name"))
        .collect();
    assert_eq!(joints.len(), tree.nq(), "{name}: coordinate count");
    let order: Vec<usize> = joints
        .iter()
        .map(|j| tree.coordinate_index(j).expect("joint"))
        .collect();
    let mut data = Data::new(&tree);
    let mut checked = 0usize;
    for (s, state) in doc["states"].as_array().expect("states").iter().enumerate() {
        let q = by_coordinate(&tree, &state["q"]);
        let v = by_coordinate(&tree, &state["v"]);
        let a = by_coordinate(&tree, &state["a"]);
        let tau = by_coordinate(&tree, &state["tau"]);
        forward_kinematics(&tree, &mut data, &q).expect("fk");
        for (link, pose) in state["poses"].as_object().expect("poses") {
            let Some(b) = tree.body_index(link) else {
                // Pinocchio's universe frame has no URDF link.
                assert!(link == "universe", "{name}: link {link} missing");
                continue;
            };
            let t = floats(&pose["translation"]);
            let r = Matrix3::from_row_slice(&floats(&pose["rotation"]));
            let w = &data.world[b];
            for k in 0..3 {
                assert!(
                    close(w.translation[k], t[k]),
                    "{name} state {s} link {link} p[{k}]: {} vs {}",
                    w.translation[k],
                    t[k]
                );
            }
            for k in 0..9 {
                let (i, j) = (k / 3, k % 3);
                assert!(
                    close(w.rotation[(i, j)], r[(i, j)]),
                    "{name} state {s} link {link} R[{i},{j}]"
                );
            }
            let iso = data.world_pose[b].rotation.to_rotation_matrix();
            assert!((iso.matrix() - r).abs().max() < TOL);
            checked += 12;
        }
        let expected = by_coordinate(&tree, &state["rnea"]);
        let got = rnea(&tree, &mut data, &q, &v, &a, &gravity).expect("rnea");
        for k in 0..tree.nq() {
            assert!(
                close(got[k], expected[k]),
                "{name} state {s} rnea {}: {} vs {}",
                tree.coordinate_names()[k],
                got[k],
                expected[k]
            );
        }
        let expected = by_coordinate(&tree, &state["gravity_forces"]);
        let got = gravity_forces(&tree, &mut data, &q, &gravity).expect("gravity");
        for k in 0..tree.nq() {
            assert!(close(got[k], expected[k]), "{name} state {s} gravity {k}");
        }
        let expected = by_coordinate(&tree, &state["aba"]);
        let got = aba(&tree, &mut data, &q, &v, &tau, &gravity).expect("aba");
        for k in 0..tree.nq() {
            assert!(
                close(got[k], expected[k]),
                "{name} state {s} aba {}: {} vs {}",
                tree.coordinate_names()[k],
                got[k],
                expected[k]
            );
        }
        let m = crba(&tree, &mut data, &q).expect("crba");
        let rows = state["crba"].as_array().expect("crba");
        for (i, row) in rows.iter().enumerate() {
            for (j, x) in floats(row).iter().enumerate() {
                let got = m[(order[i], order[j])];
                assert!(
                    close(got, *x),
                    "{name} state {s} M[{},{}]: {got} vs {x}",
                    joints[i],
                    joints[j]
                );
            }
        }
        checked += 3 * tree.nq() + tree.nq() * tree.nq();
    }
    assert!(checked > 0);
}

#[test]
fn pendulum_matches_pinocchio() {
    check_robot("pendulum");
}

#[test]
fn double_pendulum_with_fixed_joint_matches_pinocchio() {
    check_robot("double_pendulum");
}

#[test]
fn panda_matches_pinocchio() {
    check_robot("panda");
}

#[test]
fn panda_arm7_matches_pinocchio() {
    check_robot("panda_arm7");
}

#[test]
fn ur5_matches_pinocchio() {
    check_robot("ur5");
}

#[test]
fn solo12_matches_pinocchio() {
    check_robot("solo12");
}

#[test]
fn anymal_c_matches_pinocchio() {
    // Five of ANYmal C's links have principal moments no rigid body has: refused by default,
    // every one named; kept as written (as Pinocchio does) with warnings on request.
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/dynamics/robots/anymal_c/anymal_c.urdf");
    let robot = urdf_rs::read_file(&path).expect("parse");
    let errors = from_urdf(&robot, &UrdfOptions::default()).expect_err("nonphysical inertia");
    let mut links: Vec<String> = errors
        .iter()
        .map(|e| match (&e.element, &e.kind) {
            (
                TreeElement::Link(l),
                TreeErrorKind::Inertia(InertiaProblem::TriangleInequality { .. }),
            ) => l.clone(),
            other => panic!("unexpected {other:?}"),
        })
        .collect();
    links.sort();
    assert_eq!(
        links,
        [
            "depth_camera_front_camera",
            "depth_camera_left_camera",
            "depth_camera_rear_camera",
            "depth_camera_right_camera",
            "hatch"
        ]
    );
    let options = UrdfOptions {
        inertia: InertiaPolicy::KeepTriangleViolation,
        ..UrdfOptions::default()
    };
    let tree = from_urdf(&robot, &options).expect("accepted");
    assert_eq!(tree.warnings().len(), 5);
    check_robot_with("anymal_c", &options);
}

#[test]
fn panda_mimic_finger_is_an_independent_coordinate_with_a_warning() {
    let tree = load(
        "tests/data/dynamics/robots/panda/panda.urdf",
        &UrdfOptions::default(),
    );
    assert_eq!(
        tree.warnings(),
        [TreeWarning::MimicIgnored {
            joint: "panda_finger_joint2".into(),
            leader: "panda_finger_joint1".into()
        }]
    );
    assert_eq!(tree.nq(), 9);
    assert_eq!(tree.coordinate_names()[8], "panda_finger_joint2");
    // Talos' mimic tags sit on fixed joints: no coordinate, no warning.
    let talos = load(
        "tests/data/dynamics/robots/talos_reduced/talos_reduced.urdf",
        &UrdfOptions::default(),
    );
    assert!(talos.warnings().is_empty());
    assert_eq!(talos.nq(), 32);
}
