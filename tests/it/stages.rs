//! Issue 12 item 4: the musculoskeletal `Data` and its stages (`fwd_position`, `fwd_velocity`,
//! `fwd_actuation`) against the path and muscle functions they run, their error policy, and
//! the rule that no hand-written "kinematics, then every path" loop remains in the library.

use std::path::Path;

use musclesim::dynamics::{forward_kinematics, Data as TreeData};
use musclesim::model::{fwd_actuation, fwd_position, fwd_velocity, Data, MuscleState, StageError};
use musclesim::muscle;
use musclesim::protocol::{roles, Direction};

use super::model_files::shipped;

/// Positions and speeds of the shipped model used below (knee flexed, ankle dorsiflexed).
fn state(nq: usize, knee: usize, ankle: usize) -> (Vec<f64>, Vec<f64>) {
    let mut q = vec![0.0; nq];
    let mut v = vec![0.0; nq];
    q[knee] = (-20f64).to_radians();
    q[ankle] = 0.17;
    v[knee] = 0.4;
    v[ankle] = -1.3;
    (q, v)
}

/// The stages give, bit for bit, what the path and muscle functions give called by hand, and a
/// second call on the same `Data` gives the same again (Pinocchio's repeated-call check).
#[test]
fn stages_equal_the_path_and_muscle_functions_bit_for_bit() {
    let m = shipped("young", "male", None);
    let (nq, nm) = (m.nq(), m.muscles.len());
    let knee = m.coordinate("knee_r").unwrap().0;
    let ankle = m.coordinate("ankle_r").unwrap().0;
    let (q, v) = state(nq, knee, ankle);
    let states: Vec<MuscleState> = (0..nm)
        .map(|k| MuscleState {
            activation: 0.2 + 0.1 * k as f64,
            fiber_length: 0.9 + 0.05 * k as f64,
        })
        .collect();
    let mut data = Data::new(&m);
    for _ in 0..2 {
        fwd_position(&m, &q, &mut data).unwrap();
        fwd_velocity(&m, &v, &mut data);
        fwd_actuation(&m, &states, &mut data).unwrap();
        let mut tree = TreeData::new(&m.tree);
        forward_kinematics(&m.tree, &mut tree, &q).unwrap();
        let mut arms = vec![0.0; nq];
        let mut tau = vec![0.0; nq];
        for (k, u) in m.muscles.iter().enumerate() {
            let e = u.path.evaluate(&tree, &q, &v, &mut arms);
            assert_eq!(data.length(k).to_bits(), e.length.to_bits(), "{k}");
            assert_eq!(data.speed(k).to_bits(), e.speed.to_bits(), "{k}");
            assert_eq!(data.arms(k), &arms[..], "{k}");
            let lm = if u.muscle.settings().tendon_model == muscle::TendonModel::Compliant {
                states[k].fiber_length
            } else {
                0.0
            };
            let me = muscle::evaluate(&u.muscle, states[k].activation, lm, e.length, e.speed);
            assert_eq!(data.muscle(k), &me, "{k}");
            assert_eq!(data.tendon_force(k), me.tendon_force);
            for j in 0..nq {
                tau[j] += arms[j] * me.tendon_force;
            }
        }
        assert_eq!(data.generalized_forces(), &tau[..]);
        // The shipped muscles cross the ankle and pull on it.
        assert!(tau[ankle].abs() > 1.0, "{tau:?}");
        assert!((0..nm).all(|k| data.arm(k, ankle) != 0.0));
    }
}

/// Error policy: a position the tree cannot take is an error (naming the coordinate), never a
/// stage left half done and read as valid.
#[test]
fn fwd_position_fails_on_a_bad_position() {
    let m = shipped("young", "male", None);
    let mut data = Data::new(&m);
    let mut q = vec![0.0; m.nq()];
    q[0] = f64::NAN;
    let e = fwd_position(&m, &q, &mut data).unwrap_err();
    assert!(matches!(e, StageError::Kinematics(_)), "{e:?}");
    assert!(e.to_string().contains(&m.coordinates[0].name), "{e}");
    let e = fwd_position(&m, &[0.0], &mut data).unwrap_err();
    assert!(matches!(e, StageError::Kinematics(_)), "{e:?}");
}

/// Regression (issue 12 item 4): a failed `roles` call gave every muscle the role 0, so a
/// protocol at a position the kinematics reject excited no muscle and reported a zero torque.
/// It is an error now.
#[test]
fn roles_fail_instead_of_exciting_no_muscle() {
    let m = shipped("young", "male", None);
    let ankle = m.coordinate("ankle_r").unwrap().0;
    let dir = Direction {
        name: "df".into(),
        label: "dorsiflexion".into(),
        coordinate: ankle,
        sign: 1.0,
        agonists: None,
        antagonists: None,
    };
    let mut q = vec![0.0; m.nq()];
    let ok = roles(&m, &dir, &q).unwrap();
    assert!(ok.contains(&1) && ok.contains(&-1), "{ok:?}");
    q[ankle] = f64::INFINITY;
    let e = roles(&m, &dir, &q).unwrap_err();
    assert!(e.to_string().contains("ankle_r"), "{e}");
}

/// Item 4.2: outside the stage (src/model/data.rs), the tree algorithms (src/dynamics/) and the
/// path itself (src/path.rs), nothing in the library runs the kinematics or evaluates paths by
/// hand: every caller goes through `fwd_position`.
#[test]
fn no_hand_written_kinematics_and_paths_loop_remains() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let allowed = ["model/data.rs", "path.rs"];
    let banned = [
        "forward_kinematics(",
        ".length_and_arms(",
        "path.evaluate(",
        "path\n                .evaluate(",
    ];
    let mut found = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let p = entry.unwrap().path();
            let rel = p
                .strip_prefix(&root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            if p.is_dir() {
                if rel != "dynamics" {
                    stack.push(p);
                }
                continue;
            }
            if !rel.ends_with(".rs") || allowed.contains(&rel.as_str()) {
                continue;
            }
            let text = std::fs::read_to_string(&p).unwrap();
            for b in banned {
                if text.contains(b) {
                    found.push(format!("{rel}: {b:?}"));
                }
            }
        }
    }
    assert!(found.is_empty(), "hand-written stage loops: {found:#?}");
}
