//! Issue: simulator, musculotendon paths. Lengths and moment arms of the shipped model against
//! OpenSim's on the full gait2392 model (tests/data/delp1990/delp1990_ankle_moment_arms.csv),
//! analytic moment arms against finite differences, and the tendon's forces on the bodies.

use musclesim::dynamics::{accumulate_point_force, forward_kinematics, Data};

use super::model_files::{csv_rows, shipped};

#[test]
fn lengths_and_moment_arms_match_opensim_to_1e9() {
    let m = shipped("young", "male", Some("literal"));
    let map = [
        ("tib_ant_r", "dorsiflexors"),
        ("soleus_r", "soleus"),
        ("med_gas_r", "gastrocnemius"),
        ("tib_post_r", "other_plantarflexors"),
    ];
    let nq = m.nq();
    let knee = m.coordinate("knee_r").unwrap().0;
    let ankle = m.coordinate("ankle_r").unwrap().0;
    let mut data = Data::new(&m.tree);
    let mut arms = vec![0.0; nq];
    let mut worst = (0.0f64, 0.0f64);
    let mut n = 0;
    for r in csv_rows("delp1990_ankle_moment_arms.csv") {
        let Some((_, ours)) = map.iter().find(|(d, _)| *d == r["muscle"]) else {
            continue;
        };
        let mut q = vec![0.0; nq];
        q[knee] = (-20f64).to_radians();
        q[ankle] = r["ankle_angle_rad"].parse().unwrap();
        forward_kinematics(&m.tree, &mut data, &q).unwrap();
        let u = &m.muscles[m.muscle(ours).unwrap().0];
        let e = u.path.evaluate(&data, &q, &vec![0.0; nq], &mut arms);
        let l: f64 = r["mt_length_m"].parse().unwrap();
        let ma: f64 = r["moment_arm_m"].parse().unwrap();
        worst.0 = worst.0.max((e.length - l).abs());
        worst.1 = worst.1.max((arms[ankle] - ma).abs());
        n += 1;
    }
    assert_eq!(n, 4 * 61);
    eprintln!(
        "against OpenSim: largest length difference {:e} m, moment arm {:e} m",
        worst.0, worst.1
    );
    assert!(
        worst.0 < 1e-9 && worst.1 < 1e-9,
        "largest differences: length {:e} m, moment arm {:e} m",
        worst.0,
        worst.1
    );
}

#[test]
fn moment_arms_equal_minus_dl_dq_by_central_differences() {
    let m = shipped("young", "male", None);
    let nq = m.nq();
    let mut data = Data::new(&m.tree);
    let mut arms = vec![0.0; nq];
    let mut tmp = vec![0.0; nq];
    let zeros = vec![0.0; nq];
    let h = 1e-6;
    for knee_deg in [-40.0, -20.0, 0.0] {
        for ankle_deg in [-45.0, -20.0, 0.0, 15.0] {
            let q = [f64::to_radians(knee_deg), f64::to_radians(ankle_deg)];
            for (mi, u) in m.muscles.iter().enumerate() {
                forward_kinematics(&m.tree, &mut data, &q).unwrap();
                u.path.evaluate(&data, &q, &zeros, &mut arms);
                for j in 0..nq {
                    let mut qp = q;
                    qp[j] += h;
                    forward_kinematics(&m.tree, &mut data, &qp).unwrap();
                    let lp = u.path.evaluate(&data, &qp, &zeros, &mut tmp).length;
                    let mut qm = q;
                    qm[j] -= h;
                    forward_kinematics(&m.tree, &mut data, &qm).unwrap();
                    let lm = u.path.evaluate(&data, &qm, &zeros, &mut tmp).length;
                    let fd = -(lp - lm) / (2.0 * h);
                    assert!(
                        (arms[j] - fd).abs() < 1e-7,
                        "muscle {mi} coord {j} at {q:?}: {} vs {fd}",
                        arms[j]
                    );
                }
            }
        }
    }
}

#[test]
fn path_speed_is_moment_arms_times_speeds() {
    let m = shipped("young", "male", None);
    let nq = m.nq();
    let mut data = Data::new(&m.tree);
    let mut arms = vec![0.0; nq];
    let q = [(-25f64).to_radians(), (5f64).to_radians()];
    let v = [0.7, -2.1];
    forward_kinematics(&m.tree, &mut data, &q).unwrap();
    for u in &m.muscles {
        let e = u.path.evaluate(&data, &q, &v, &mut arms);
        let expect = -(arms[0] * v[0] + arms[1] * v[1]);
        assert!((e.speed - expect).abs() < 1e-15);
    }
}

/// The generalised force of a tendon force F applied along the path on each body (equal and
/// opposite at each segment end) equals r F for every coordinate.
#[test]
fn tendon_forces_on_bodies_give_moment_arm_times_force() {
    let m = shipped("young", "male", None);
    let nq = m.nq();
    let mut data = Data::new(&m.tree);
    let mut arms = vec![0.0; nq];
    for ankle_deg in [-30.0, 0.0, 10.0] {
        let q = [(-20f64).to_radians(), f64::to_radians(ankle_deg)];
        forward_kinematics(&m.tree, &mut data, &q).unwrap();
        for u in &m.muscles {
            u.path.evaluate(&data, &q, &[0.0, 0.0], &mut arms);
            let f = 1234.5;
            let mut tau = vec![0.0; nq];
            for (body, p, force) in u.path.body_forces(&data, &q, f) {
                accumulate_point_force(&m.tree, &data, body, &p, &force, &mut tau).unwrap();
            }
            for j in 0..nq {
                assert!(
                    (tau[j] - arms[j] * f).abs() < 1e-9 * f,
                    "{}: {} vs {}",
                    u.muscle.name,
                    tau[j],
                    arms[j] * f
                );
            }
        }
    }
}
