//! Coupled coordinates (issue 13 §3): URDF mimic joints as linear couplings against Pinocchio's
//! own mimic support (fixtures `tests/data/dynamics/fixtures/*_mimic.json` from
//! `tools/pinocchio_fixtures.py`, `buildModelFromUrdf(path, mimic=True)`), `--mimic independent`
//! against the old fixture, the projected dynamics against each other, and moment arms about the
//! coordinates against central differences of the path length.

#![allow(clippy::needless_range_loop)] // index loops compare several parallel arrays
use musclesim::compile::{self, compile_urdf_mimic, MimicPolicy, TextSource};
use musclesim::dynamics::HybridInput;
use musclesim::model::dynamics::{
    forward_dynamics, gravity_forces, hybrid_dynamics, inverse_dynamics, mass_matrix,
};
use musclesim::model::{fwd_position, fwd_velocity, Data, Model};
use musclesim::spec::UrdfSpec;
use nalgebra::Vector3;
use serde_json::Value;
use std::path::Path;

const TOL: f64 = 1e-9;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= TOL * (b.abs() + 1.0)
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn urdf_model(urdf: &str, mimic: MimicPolicy) -> (Model, musclesim::diagnostics::Diagnostics) {
    let path = root().join(urdf);
    let src = TextSource {
        name: urdf.to_string(),
        text: std::fs::read_to_string(&path).expect("urdf"),
    };
    let spec = UrdfSpec::parse(src).expect("parses");
    compile_urdf_mimic(&spec, Vector3::new(0.0, 0.0, -9.81), false, mimic).expect("compiles")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn by_coordinate(model: &Model, map: &Value) -> Vec<f64> {
    model
        .coordinate_names()
        .iter()
        .map(|n| {
            map[*n]
                .as_f64()
                .unwrap_or_else(|| panic!("no value for {n}"))
        })
        .collect()
}

/// Every pose, inverse dynamics, gravity force, mass-matrix entry and forward acceleration of
/// the model (coordinates named as the fixture's) against the Pinocchio fixture `name`.
fn check_fixture(model: &Model, name: &str) -> usize {
    let path = root().join(format!("tests/data/dynamics/fixtures/{name}.json"));
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("fixture")).expect("json");
    let joints: Vec<&str> = doc["joints"]
        .as_array()
        .expect("joints")
        .iter()
        .map(|j| j.as_str().expect("name"))
        .collect();
    assert_eq!(joints, model.coordinate_names(), "{name}: coordinates");
    let mut data = Data::new(model);
    let mut checked = 0;
    for (s, state) in doc["states"].as_array().expect("states").iter().enumerate() {
        let [q, v, a, tau] = ["q", "v", "a", "tau"].map(|k| by_coordinate(model, &state[k]));
        fwd_position(model, &q, &mut data).expect("position stage");
        for (link, pose) in state["poses"].as_object().expect("poses") {
            let Some(b) = model.body(link) else { continue };
            let w = &data.kinematics().world[b];
            let t = floats(&pose["translation"]);
            let r = floats(&pose["rotation"]);
            for k in 0..3 {
                assert!(
                    close(w.translation[k], t[k]),
                    "{name} state {s} {link} p{k}"
                );
                for l in 0..3 {
                    assert!(
                        close(w.rotation[(k, l)], r[3 * k + l]),
                        "{name} {s} {link} R"
                    );
                }
            }
            checked += 12;
        }
        let n = model.nq();
        let id = inverse_dynamics(model, &mut data, &q, &v, &a)
            .expect("id")
            .to_vec();
        let g = gravity_forces(model, &mut data, &q).expect("g").to_vec();
        let m = mass_matrix(model, &mut data, &q).expect("m").clone();
        let fd = forward_dynamics(model, &mut data, &q, &v, &tau)
            .expect("fd")
            .to_vec();
        let [rnea, grav, aba] =
            ["rnea", "gravity_forces", "aba"].map(|k| by_coordinate(model, &state[k]));
        for i in 0..n {
            assert!(
                close(id[i], rnea[i]),
                "{name} {s} rnea {i}: {} vs {}",
                id[i],
                rnea[i]
            );
            assert!(
                close(g[i], grav[i]),
                "{name} {s} gravity {i}: {} vs {}",
                g[i],
                grav[i]
            );
            assert!(
                close(fd[i], aba[i]),
                "{name} {s} aba {i}: {} vs {}",
                fd[i],
                aba[i]
            );
            let row = floats(&state["crba"][i]);
            for j in 0..n {
                assert!(close(m[(i, j)], row[j]), "{name} {s} M[{i},{j}]");
            }
        }
        checked += 3 * n + n * n;
    }
    checked
}

#[test]
fn mimic_joints_are_couplings_that_agree_with_pinocchio_mimic() {
    let (arm, d) = urdf_model("tests/data/dynamics/mimic_arm.urdf", MimicPolicy::Coupled);
    assert!(d.iter().next().is_none(), "no warnings: {d}");
    assert_eq!(
        arm.coordinate_names(),
        ["shoulder", "slide_a", "wrist", "elbow2"]
    );
    let names: Vec<&str> = arm.couplings.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["elbow", "slide_b"]);
    assert_eq!(arm.coupling_note, "2 coupled joints: elbow, slide_b");
    assert!(check_fixture(&arm, "mimic_arm_mimic") > 300);
    let (panda, _) = urdf_model(
        "tests/data/dynamics/robots/panda/panda.urdf",
        MimicPolicy::Coupled,
    );
    assert_eq!(panda.nq(), 8);
    assert!(check_fixture(&panda, "panda_mimic") > 300);
}

#[test]
fn mimic_independent_keeps_the_old_coordinates_and_warns() {
    let (panda, d) = urdf_model(
        "tests/data/dynamics/robots/panda/panda.urdf",
        MimicPolicy::Independent,
    );
    assert_eq!(panda.nq(), 9);
    assert!(panda.couplings.is_empty());
    assert_eq!(panda.coupling_note, "no couplings: URDF only");
    let w: Vec<_> = d
        .iter()
        .filter(|x| x.code != "unknown-attribute")
        .map(|x| (x.code, x.span.as_ref().map(|s| s.line)))
        .collect();
    assert_eq!(w, [("mimic-joint", Some(186))]);
    // The fixture of Pinocchio without mimic support (every joint a coordinate).
    assert!(check_fixture(&panda, "panda") > 300);
}

/// A state of the mimic arm: (q, v, a) per coordinate.
fn arm_state(seed: f64) -> [Vec<f64>; 3] {
    let f = |k: usize, s: f64| (seed * (k as f64 + 1.0) * s).sin();
    [
        (0..4).map(|k| 1.2 * f(k, 1.3)).collect(),
        (0..4).map(|k| 2.0 * f(k, 2.1)).collect(),
        (0..4).map(|k| 3.0 * f(k, 0.7)).collect(),
    ]
}

#[test]
fn projected_forward_hybrid_and_inverse_dynamics_agree() {
    let (arm, _) = urdf_model("tests/data/dynamics/mimic_arm.urdf", MimicPolicy::Coupled);
    let mut data = Data::new(&arm);
    for seed in [0.3, 1.1, 2.7] {
        let [q, v, a] = arm_state(seed);
        let tau = inverse_dynamics(&arm, &mut data, &q, &v, &a)
            .unwrap()
            .to_vec();
        let fd = forward_dynamics(&arm, &mut data, &q, &v, &tau)
            .unwrap()
            .to_vec();
        for k in 0..4 {
            assert!((fd[k] - a[k]).abs() < 1e-10 * (1.0 + a[k].abs()), "fd {k}");
        }
        // Locked/prescribed shoulder and wrist, free slide_a and elbow2.
        let free = [false, true, false, true];
        let input = HybridInput {
            q: &q,
            v: &v,
            tau: &tau,
            known_accel: &a,
            free: &free,
        };
        let (qdd, held) = hybrid_dynamics(&arm, &mut data, &input).unwrap();
        for k in 0..4 {
            assert!(
                (qdd[k] - a[k]).abs() < 1e-10 * (1.0 + a[k].abs()),
                "hybrid qdd {k}"
            );
            assert!(
                (held[k] - tau[k]).abs() < 1e-10 * (1.0 + tau[k].abs()),
                "held {k}"
            );
        }
        // Every coordinate locked: the holding forces are inverse dynamics at a = 0.
        let zero = [0.0; 4];
        let input = HybridInput {
            known_accel: &zero,
            free: &[false; 4],
            ..input
        };
        let held = hybrid_dynamics(&arm, &mut data, &input).unwrap().1.to_vec();
        let id0 = inverse_dynamics(&arm, &mut data, &q, &v, &zero).unwrap();
        for k in 0..4 {
            assert!(
                (held[k] - id0[k]).abs() < 1e-12 * (1.0 + id0[k].abs()),
                "locked {k}"
            );
        }
    }
}

fn arm_with_muscles() -> Model {
    let dir = root().join("tests/data/dynamics");
    let m = dir.join("mimic_arm_muscles.xml");
    compile::load_files(&m, None, &Default::default())
        .expect("compiles")
        .0
}

#[test]
fn moment_arms_about_coupled_coordinates_are_minus_dl_dq() {
    let model = arm_with_muscles();
    assert_eq!(model.couplings.len(), 2);
    // `long` crosses elbow (follows shoulder), slide_a, slide_b (follows slide_a) and wrist;
    // `short` crosses shoulder and elbow.
    assert_eq!(model.muscles[0].coordinates, [0, 1, 2]);
    assert_eq!(model.muscles[1].coordinates, [0]);
    let mut data = Data::new(&model);
    let h = 1e-6;
    for seed in [0.4, 1.9] {
        let [q, v, _] = arm_state(seed);
        fwd_position(&model, &q, &mut data).unwrap();
        fwd_velocity(&model, &v, &mut data);
        let arms: Vec<Vec<f64>> = (0..2).map(|m| data.arms(m).to_vec()).collect();
        let speeds = data.speeds().to_vec();
        for k in 0..4 {
            let mut qp = q.clone();
            qp[k] += h;
            fwd_position(&model, &qp, &mut data).unwrap();
            let lp = data.lengths().to_vec();
            qp[k] -= 2.0 * h;
            fwd_position(&model, &qp, &mut data).unwrap();
            let lm = data.lengths().to_vec();
            for m in 0..2 {
                let numeric = -(lp[m] - lm[m]) / (2.0 * h);
                assert!(
                    (arms[m][k] - numeric).abs() < 1e-8,
                    "muscle {m} coordinate {k}: {} vs {numeric}",
                    arms[m][k]
                );
            }
        }
        assert!(arms[0][0].abs() > 1e-3, "the dependent elbow moves `long`");
        for m in 0..2 {
            let expected: f64 = -(0..4).map(|k| arms[m][k] * v[k]).sum::<f64>();
            assert!((speeds[m] - expected).abs() < 1e-12, "speed {m}");
        }
    }
}

#[test]
fn a_urdf_without_mimic_says_no_couplings() {
    let (m, _) = urdf_model("tests/data/dynamics/pendulum.urdf", MimicPolicy::Coupled);
    assert!(m.couplings.is_empty());
    assert_eq!(m.coupling_note, "no couplings: URDF only");
    let o = crate::cli::run(&["dynamics", "tests/data/dynamics/pendulum.urdf"]);
    assert!(
        crate::cli::text(&o).contains("no couplings: URDF only"),
        "{}",
        crate::cli::text(&o)
    );
}

#[test]
fn dynamics_and_simulate_refuse_a_dependent_joint() {
    let o = crate::cli::run(&[
        "dynamics",
        "tests/data/dynamics/mimic_arm.urdf",
        "--q",
        "shoulder=0.1,elbow=0.2",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", crate::cli::text(&o));
    assert!(
        crate::cli::text(&o).contains("joint `elbow` is not a coordinate: it follows `shoulder`"),
        "{}",
        crate::cli::text(&o)
    );
    let ok = crate::cli::run(&[
        "dynamics",
        "tests/data/dynamics/mimic_arm.urdf",
        "--mimic",
        "independent",
        "--q",
        "shoulder=0.1,elbow=0.2",
    ]);
    assert_eq!(ok.status.code(), Some(0), "{}", crate::cli::text(&ok));
}
