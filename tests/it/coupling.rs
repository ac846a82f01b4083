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

/// A CSV of tests/data/opensim/models/ without its `#` lines: the header and the rows.
fn opensim_csv(name: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(root().join("tests/data/opensim/models").join(name))
        .expect("fixture");
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty());
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn gait_leg() -> Model {
    let m = root().join("tests/data/opensim_models/gait2392_leg/gait2392_leg.xml");
    let (model, _) = compile::load_files(&m, None, &Default::default()).expect("compiles");
    model
}

fn num(s: &str) -> f64 {
    s.parse().expect("number")
}

#[test]
fn gait2392_leg_body_poses_agree_with_opensim() {
    let model = gait_leg();
    assert_eq!(
        model.coordinate_names(),
        [
            "hip_flexion_r",
            "hip_adduction_r",
            "hip_rotation_r",
            "knee_angle_r",
            "ankle_angle_r",
            "subtalar_angle_r",
            "mtp_angle_r"
        ]
    );
    let (ph, postures) = opensim_csv("gait2392_postures.csv");
    let (_, poses) = opensim_csv("gait2392_body_poses.csv");
    let mut data = Data::new(&model);
    let mut worst = 0.0f64;
    let mut checked = 0;
    for p in &postures {
        let q: Vec<f64> = model
            .coordinate_names()
            .iter()
            .map(|n| num(&p[ph.iter().position(|h| h == n).expect("column")]))
            .collect();
        fwd_position(&model, &q, &mut data).unwrap();
        for row in poses.iter().filter(|r| r[0] == p[0]) {
            let Some(b) = model.body(&row[1]) else {
                continue;
            };
            let w = &data.kinematics().world[b];
            for k in 0..3 {
                worst = worst.max((w.translation[k] - num(&row[2 + k])).abs());
                for l in 0..3 {
                    worst = worst.max((w.rotation[(k, l)] - num(&row[5 + 3 * k + l])).abs());
                }
            }
            checked += 1;
        }
    }
    assert!(checked >= 40 * 6, "{checked} poses");
    assert!(worst < 1e-12, "largest pose difference {worst:e}");
}

#[test]
fn gait2392_leg_dynamics_agree_with_opensim_to_1e9_relative() {
    let model = gait_leg();
    let (h, rows) = opensim_csv("gait2392_dynamics.csv");
    let (_, mm) = opensim_csv("gait2392_mass_matrix.csv");
    let col = |n: &str| h.iter().position(|x| x == n).expect("column");
    let names = model.coordinate_names();
    let index = |n: &str| names.iter().position(|x| *x == n).expect("coordinate");
    let mut data = Data::new(&model);
    let mut worst = 0.0f64;
    for state in ["0", "1", "2", "3", "4"] {
        let mine: Vec<&Vec<String>> = rows.iter().filter(|r| r[0] == state).collect();
        let [mut q, mut v, mut a] = [
            vec![0.0; model.nq()],
            vec![0.0; model.nq()],
            vec![0.0; model.nq()],
        ];
        for r in &mine {
            let k = index(&r[col("coordinate")]);
            q[k] = num(&r[col("q")]);
            v[k] = num(&r[col("qdot")]);
            a[k] = num(&r[col("qddot")]);
        }
        let id = inverse_dynamics(&model, &mut data, &q, &v, &a)
            .unwrap()
            .to_vec();
        let bias = inverse_dynamics(&model, &mut data, &q, &v, &[0.0; 7])
            .unwrap()
            .to_vec();
        let g = gravity_forces(&model, &mut data, &q).unwrap().to_vec();
        // Relative to the largest entry of each vector (an entry near zero has no relative
        // error of its own).
        let rel = |ours: &[f64], theirs: &[(usize, f64)]| {
            let scale = theirs.iter().map(|(_, x)| x.abs()).fold(0.0, f64::max);
            theirs
                .iter()
                .map(|&(k, x)| (ours[k] - x).abs() / scale)
                .fold(0.0, f64::max)
        };
        for (quantity, ours) in [("inverse_dynamics", &id), ("bias", &bias), ("gravity", &g)] {
            let theirs: Vec<(usize, f64)> = mine
                .iter()
                .map(|r| (index(&r[col("coordinate")]), num(&r[col(quantity)])))
                .collect();
            let e = rel(ours, &theirs);
            assert!(e < 1e-9, "state {state} {quantity}: relative {e:e}");
            worst = worst.max(e);
        }
        let m = mass_matrix(&model, &mut data, &q).unwrap().clone();
        let entries: Vec<(usize, usize, f64)> = mm
            .iter()
            .filter(|r| r[0] == state)
            .map(|r| (index(&r[2]), index(&r[3]), num(&r[4])))
            .collect();
        assert_eq!(entries.len(), 25);
        let scale = entries.iter().map(|e| e.2.abs()).fold(0.0, f64::max);
        for (i, j, x) in entries {
            let e = (m[(i, j)] - x).abs() / scale;
            assert!(
                e < 1e-9,
                "state {state} M[{i},{j}] {} vs {x}: relative {e:e}",
                m[(i, j)]
            );
            worst = worst.max(e);
        }
    }
    eprintln!("gait2392 leg: largest relative difference {worst:e}");
}

#[test]
fn gait2392_passive_knee_swing_agrees_with_opensim_to_1e6_rad() {
    use musclesim::integrate::trajectory::Trajectory;
    use musclesim::integrate::{ObserverAction, StepView};
    use musclesim::simulate::{Motion, RunConfig, Simulator};
    let model = gait_leg();
    let knee = model.coordinate("knee_angle_r").unwrap().0;
    let hip = model.coordinate("hip_flexion_r").unwrap().0;
    let mut cfg = RunConfig::new(&model, 1.0);
    cfg.motions[hip] = Motion::Locked(45f64.to_radians());
    cfg.motions[knee] = Motion::Free {
        q0: (-10f64).to_radians(),
        v0: 0.0,
    };
    cfg.integrator.rtol = 1e-12;
    cfg.integrator.atol = 1e-12;
    let mut sim = Simulator::new(&model, cfg).unwrap();
    let mut y = sim.initial_state().unwrap();
    let mut traj = Trajectory::new(y.len());
    sim.run(&mut y, |v: &StepView<'_>| {
        traj.push(v);
        ObserverAction::Continue
    })
    .unwrap();
    let (h, rows) = opensim_csv("gait2392_knee_swing.csv");
    let (tc, qc) = (0, h.iter().position(|x| x == "knee_angle_r").unwrap());
    let mut state = vec![0.0; traj.dim()];
    let mut worst = 0.0f64;
    for r in &rows {
        traj.state_at(num(&r[tc]), &mut state);
        worst = worst.max((state[0] - num(&r[qc])).abs());
    }
    assert!(rows.len() > 1000);
    eprintln!("gait2392 knee swing, 1 s: largest |dq| {worst:e} rad");
    assert!(worst < 1e-6, "largest knee difference {worst:e} rad");
}
