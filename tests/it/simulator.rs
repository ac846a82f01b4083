//! Issue: simulator. Passive multibody energy, consistency of free motion with inverse dynamics,
//! convergence of the muscle states as the tolerance is tightened, and outputs.

use std::path::Path;

use musclesim::compile::{compile_urdf, TextSource};
use musclesim::dynamics::{self, Data};
use musclesim::integrate::trajectory::Trajectory;
use musclesim::integrate::{ObserverAction, StepView};
use musclesim::simulate::{ExcitationFn, IntegratorMethod, Motion, RunConfig, Shape, Simulator};

use super::model_files::shipped;

fn run(sim: &mut Simulator<'_>) -> Trajectory {
    let mut y = sim.initial_state().unwrap();
    let mut traj = Trajectory::new(y.len());
    sim.run(&mut y, |v: &StepView<'_>| {
        traj.push(v);
        ObserverAction::Continue
    })
    .unwrap();
    traj
}

#[test]
fn double_pendulum_conserves_energy() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dynamics/double_pendulum.urdf");
    let src = TextSource {
        name: path.display().to_string(),
        text: std::fs::read_to_string(&path).unwrap(),
    };
    let g = nalgebra::Vector3::new(0.0, 0.0, -9.81);
    let (m, _) = compile_urdf(&src, g).unwrap();
    let mut cfg = RunConfig::new(&m, 10.0);
    cfg.motions = (0..m.nq())
        .map(|i| Motion::Free {
            q0: if i == 0 { 1.0 } else { 0.3 },
            v0: 0.0,
        })
        .collect();
    cfg.integrator.rtol = 1e-9;
    cfg.integrator.atol = 1e-12;
    let mut sim = Simulator::new(&m, cfg).unwrap();
    let traj = run(&mut sim);
    let nf = m.nq();
    let mut data = Data::new(&m.tree);
    let mut y = vec![0.0; traj.dim()];
    let (mut e_min, mut e_max, mut k_min, mut k_max) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for i in 0..=1000 {
        traj.state_at(i as f64 * 0.01, &mut y);
        let (q, v) = (&y[..nf], &y[nf..2 * nf]);
        let k = dynamics::kinetic_energy(&m.tree, &mut data, q, v).unwrap();
        let p = dynamics::potential_energy(&m.tree, &mut data, q, &g).unwrap();
        e_min = e_min.min(k + p);
        e_max = e_max.max(k + p);
        k_min = k_min.min(k);
        k_max = k_max.max(k);
    }
    let drift = (e_max - e_min) / (k_max - k_min);
    eprintln!(
        "double pendulum, 10 s at rtol 1e-9: energy drift {drift:e} of the kinetic-energy range"
    );
    assert!(k_max - k_min > 0.1, "the pendulum hardly moved");
    assert!(
        drift < 1e-6,
        "energy drift {drift:e} of the kinetic-energy range"
    );
}

/// A free ankle driven by passive muscles and gravity: its computed motion, fed back as a
/// prescribed motion, needs no holding force (hybrid dynamics agrees with free dynamics).
#[test]
fn free_motion_satisfies_inverse_dynamics() {
    let m = shipped("young", "male", None);
    let knee = m.coordinate("knee_r").unwrap().0;
    let ankle = m.coordinate("ankle_r").unwrap().0;
    let mut cfg = RunConfig::new(&m, 0.3);
    cfg.motions[knee] = Motion::Locked((-20f64).to_radians());
    cfg.motions[ankle] = Motion::Free { q0: 0.2, v0: 0.0 };
    cfg.excitations = vec![ExcitationFn::constant(0.2); m.muscles.len()];
    cfg.integrator.rtol = 1e-10;
    cfg.integrator.atol = 1e-12;
    let mut sim = Simulator::new(&m, cfg).unwrap();
    let traj = run(&mut sim);
    let mut y = vec![0.0; traj.dim()];
    let mut moved = 0.0f64;
    for i in 1..30 {
        let t = i as f64 * 0.01;
        traj.state_at(t, &mut y);
        sim.evaluate(t, &y).unwrap();
        let (qdd, _) = sim.reactions(t).unwrap();
        let tau_muscle = sim.muscle_generalized_forces().to_vec();
        // The same state with every coordinate prescribed at these accelerations.
        let mut data = Data::new(&m.tree);
        let input = dynamics::HybridInput {
            q: sim.q(),
            v: sim.v(),
            tau: &tau_muscle,
            known_accel: &qdd,
            free: &[false, false],
        };
        let (_, tau_req) =
            dynamics::hybrid_dynamics(&m.tree, &mut data, &input, &m.gravity).unwrap();
        let residual = tau_req[ankle] - tau_muscle[ankle];
        assert!(
            residual.abs() < 1e-9 * (1.0 + tau_muscle[ankle].abs()),
            "t = {t}: holding force {residual}"
        );
        moved = moved.max((y[0] - 0.2).abs());
    }
    assert!(moved > 0.01, "the ankle did not move");
}

/// Rapid isometric plantarflexion of the ankle model: the largest error of the normalised
/// states (activation, fiber length / L0) at rtol 1e-4, 1e-6, 1e-8 against rtol 1e-12.
/// The Rosenbrock method keeps it below 10 x rtol. DOPRI5 reaches 13 x rtol at 1e-8 (measured:
/// the low-activation antagonist fibers are stiff in the first milliseconds and the global
/// error accumulates there), so it is held to 20 x rtol.
fn convergence(method: IntegratorMethod, factor: f64) {
    let m = shipped("young", "male", None);
    let mk = |rtol: f64| {
        let mut cfg = RunConfig::new(&m, 0.5);
        cfg.motions = vec![
            Motion::Locked((-20f64).to_radians()),
            Motion::Locked((5f64).to_radians()),
        ];
        cfg.excitations = m
            .muscles
            .iter()
            .map(|u| {
                let amp = if u.muscle.name == "dorsiflexors" {
                    0.05
                } else {
                    1.0
                };
                ExcitationFn::Shape(Shape::FilteredStep {
                    start: 0.0,
                    tau: 0.04,
                    amplitude: amp,
                })
            })
            .collect();
        cfg.integrator.rtol = rtol;
        cfg.integrator.atol = rtol * 1e-2;
        cfg.integrator.method = method;
        cfg
    };
    let mut reference = Simulator::new(&m, mk(1e-12)).unwrap();
    let rtraj = run(&mut reference);
    for rtol in [1e-4, 1e-6, 1e-8] {
        let mut sim = Simulator::new(&m, mk(rtol)).unwrap();
        let traj = run(&mut sim);
        let mut a = vec![0.0; traj.dim()];
        let mut b = vec![0.0; traj.dim()];
        let mut worst = (0.0f64, 0.0, 0);
        for i in 0..=500 {
            let t = i as f64 * 1e-3;
            traj.state_at(t, &mut a);
            rtraj.state_at(t, &mut b);
            for k in 0..a.len() {
                if (a[k] - b[k]).abs() > worst.0 {
                    worst = ((a[k] - b[k]).abs(), t, k);
                }
            }
        }
        let name = sim.layout().component_name(&m, worst.2);
        assert!(
            worst.0 < factor * rtol,
            "{method:?} rtol {rtol:e}: largest error {:e} in {name} at t = {} s ({} steps)",
            worst.0,
            worst.1,
            traj.steps()
        );
    }
}

#[test]
fn muscle_states_converge_with_the_tolerance_rosenbrock() {
    convergence(IntegratorMethod::Rosenbrock, 10.0);
}

#[test]
fn muscle_states_converge_with_the_tolerance_dopri5() {
    convergence(IntegratorMethod::Dopri5, 20.0);
}

#[test]
fn a_five_ms_pulse_is_never_stepped_over() {
    let m = shipped("young", "male", None);
    let mut cfg = RunConfig::new(&m, 0.6);
    cfg.motions = vec![
        Motion::Locked((-20f64).to_radians()),
        Motion::Locked((-10f64).to_radians()),
    ];
    let df = m.muscle("dorsiflexors").unwrap().0;
    cfg.excitations[df] = ExcitationFn::Shape(Shape::Pulse {
        start: 0.0,
        width: 0.005,
        amplitude: 1.0,
        lag: 0.0,
    });
    let mut sim = Simulator::new(&m, cfg).unwrap();
    let traj = run(&mut sim);
    let landed = (0..traj.steps()).any(|k| traj.step_times(k).1 == 0.005);
    assert!(landed, "no step ends exactly at the end of the pulse");
    let mut y = vec![0.0; traj.dim()];
    traj.state_at(0.005, &mut y);
    let a = y[sim.layout().muscle_offset[df]];
    // Eq. 1-2 from a = 0 with u = 1 for 5 ms: about 0.26.
    assert!(
        a > 0.2 && a < 0.35,
        "activation at the end of the pulse {a}"
    );
}

#[test]
fn bad_setups_are_errors_not_panics() {
    let m = shipped("young", "male", None);
    let mut cfg = RunConfig::new(&m, -1.0);
    assert!(Simulator::new(&m, cfg.clone()).is_err());
    cfg.t_end = 1.0;
    cfg.motions.pop();
    assert!(Simulator::new(&m, cfg.clone()).is_err());
    let mut cfg = RunConfig::new(&m, 1.0);
    cfg.motions[1] = Motion::Ramp {
        from: 0.0,
        to: 1.0,
        speed: 0.0,
    };
    let e = Simulator::new(&m, cfg).err().unwrap().to_string();
    assert!(e.contains("ankle_r"), "{e}");
}

/// Real URDFs written by others simulate, not only load: every robot of the Pinocchio
/// fixtures falls passively under gravity for 0.2 s with energy conserved.
#[test]
fn real_robots_simulate_passively() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dynamics/robots");
    let mut n = 0;
    for robot in [
        "panda/panda_arm7.urdf",
        "ur5/ur5.urdf",
        "solo12/solo12.urdf",
        "talos_reduced/talos_reduced.urdf",
    ] {
        let path = root.join(robot);
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let src = TextSource {
            name: path.display().to_string(),
            text,
        };
        let g = nalgebra::Vector3::new(0.0, 0.0, -9.81);
        let (m, _) = compile_urdf(&src, g).unwrap_or_else(|d| panic!("{robot}: {d}"));
        let mut cfg = RunConfig::new(&m, 0.2);
        cfg.motions = (0..m.nq())
            .map(|i| Motion::Free {
                q0: 0.1 * (i as f64).sin(),
                v0: 0.0,
            })
            .collect();
        cfg.integrator.rtol = 1e-10;
        cfg.integrator.atol = 1e-12;
        let mut sim = Simulator::new(&m, cfg).unwrap_or_else(|e| panic!("{robot}: {e}"));
        let traj = run(&mut sim);
        let nf = m.nq();
        let mut data = Data::new(&m.tree);
        let mut y = vec![0.0; traj.dim()];
        let mut energies = Vec::new();
        for i in 0..=20 {
            traj.state_at(i as f64 * 0.01, &mut y);
            let (q, v) = (&y[..nf], &y[nf..2 * nf]);
            energies.push(
                dynamics::kinetic_energy(&m.tree, &mut data, q, v).unwrap()
                    + dynamics::potential_energy(&m.tree, &mut data, q, &g).unwrap(),
            );
        }
        traj.state_at(0.2, &mut y);
        let ke = dynamics::kinetic_energy(&m.tree, &mut data, &y[..nf], &y[nf..2 * nf]).unwrap();
        let spread = energies.iter().cloned().fold(f64::MIN, f64::max)
            - energies.iter().cloned().fold(f64::MAX, f64::min);
        assert!(ke > 1e-3, "{robot} did not move");
        assert!(
            spread < 1e-6 * ke.max(1.0),
            "{robot}: energy spread {spread:e} J, kinetic energy {ke} J"
        );
        n += 1;
    }
    assert_eq!(n, 4, "robots missing");
}
