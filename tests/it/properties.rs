//! Property tests on generated valid models: random trees of 1 to 20 links with random joint
//! types, axes, placements and inertias, and random muscle sets on them.

use nalgebra::{DMatrix, Vector3};
use proptest::prelude::*;

use musclesim::compile::{compile, LoadOptions, TextSource};
use musclesim::dynamics::{aba, crba, forward_kinematics, rnea, Data};
use musclesim::muscle;
use musclesim::report::timeseries::Table;

#[derive(Clone, Debug)]
struct Link {
    parent: usize,
    kind: u8, // 0 revolute, 1 continuous, 2 prismatic, 3 fixed
    origin: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
    mass: f64,
    com: [f64; 3],
    moments: [f64; 3],
    inertial_rpy: [f64; 3],
}

fn link(i: usize) -> impl Strategy<Value = Link> {
    (
        0..i.max(1),
        0u8..4,
        prop::array::uniform3(-0.4f64..0.4),
        prop::array::uniform3(-1.5f64..1.5),
        prop::array::uniform3(-1.0f64..1.0),
        0.1f64..5.0,
        prop::array::uniform3(-0.2f64..0.2),
        (0.01f64..0.5, 0.01f64..0.5, 0.0f64..1.0),
        prop::array::uniform3(-1.5f64..1.5),
    )
        .prop_map(
            |(parent, kind, origin, rpy, axis, mass, com, (a, b, c), inertial_rpy)| {
                // Principal moments obeying the triangle inequality: the third between |a-b| and a+b.
                let lo = (a - b).abs();
                let moments = [a, b, lo + c * (a + b - lo)];
                let axis = if axis.iter().map(|x| x * x).sum::<f64>() < 1e-3 {
                    [0.0, 0.0, 1.0]
                } else {
                    axis
                };
                Link {
                    parent,
                    kind,
                    origin,
                    rpy,
                    axis,
                    mass,
                    com,
                    moments,
                    inertial_rpy,
                }
            },
        )
}

fn tree() -> impl Strategy<Value = Vec<Link>> {
    (1usize..=20).prop_flat_map(|n| (1..=n).map(link).collect::<Vec<_>>())
}

fn v3(v: &[f64; 3]) -> String {
    format!("{:?} {:?} {:?}", v[0], v[1], v[2])
}

fn urdf(links: &[Link]) -> String {
    let mut s = String::from("<robot name=\"random\">\n<link name=\"l0\"/>\n");
    for (k, l) in links.iter().enumerate() {
        let i = k + 1;
        s.push_str(&format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"{}\" rpy=\"{}\"/><mass value=\"{:?}\"/>\
             <inertia ixx=\"{:?}\" iyy=\"{:?}\" izz=\"{:?}\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n",
            v3(&l.com), v3(&l.inertial_rpy), l.mass, l.moments[0], l.moments[1], l.moments[2]
        ));
        let ty = ["revolute", "continuous", "prismatic", "fixed"][l.kind as usize];
        let limit = match l.kind {
            0 => "<limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/>",
            2 => "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>",
            _ => "",
        };
        s.push_str(&format!(
            "<joint name=\"j{i}\" type=\"{ty}\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"{}\" rpy=\"{}\"/><axis xyz=\"{}\"/>{limit}</joint>\n",
            l.parent,
            v3(&l.origin),
            v3(&l.rpy),
            v3(&l.axis)
        ));
    }
    s.push_str("</robot>\n");
    s
}

/// A muscle between two links (indices taken modulo the link count) with its two points.
type Pick = (usize, usize, [f64; 3], [f64; 3]);

/// Muscles between random pairs of links that a moving joint separates.
fn muscles(links: &[Link], picks: &[Pick]) -> String {
    let n = links.len() + 1;
    let ancestors = |mut b: usize| {
        let mut v = vec![b];
        while b != 0 {
            b = links[b - 1].parent;
            v.push(b);
        }
        v
    };
    let moving_between = |a: usize, b: usize| {
        let (pa, pb) = (ancestors(a), ancestors(b));
        pa.iter()
            .chain(pb.iter())
            .any(|x| *x != 0 && !(pa.contains(x) && pb.contains(x)) && links[*x - 1].kind != 3)
    };
    let mut s = String::from(
        "<musclesim-model format=\"1\" urdf=\"random.urdf\">\n<gravity xyz=\"0 0 -9.81\"/>\n\
         <defaults tau_act=\"0.015\" tau_deact=\"0.05\" vmax=\"10\" eps0_muscle=\"0.6\" flen=\"1.4\" k_pe=\"5\" \
         gamma=\"0.45\" a_f=\"0.25\" eps0_tendon=\"0.04\" f_toe=\"0.33\" k_toe=\"3\"/>\n",
    );
    let mut count = 0;
    for (k, (a, b, pa, pb)) in picks.iter().enumerate() {
        let (a, b) = (a % n, b % n);
        if a == b || !moving_between(a, b) {
            continue;
        }
        s.push_str(&format!(
            "<muscle name=\"m{k}\" f0=\"{:?}\" l0=\"0.05\" tendon_slack_ratio=\"2\" pennation_deg=\"10\">\
             <point link=\"l{a}\" xyz=\"{}\"/><point link=\"l{b}\" xyz=\"{}\"/></muscle>\n",
            500.0 + 100.0 * k as f64,
            v3(pa),
            v3(pb)
        ));
        count += 1;
    }
    s.push_str("</musclesim-model>\n");
    let _ = count;
    s
}

fn model_strategy() -> impl Strategy<Value = (Vec<Link>, Vec<Pick>)> {
    (
        tree(),
        prop::collection::vec(
            (
                0usize..21,
                0usize..21,
                prop::array::uniform3(-0.1f64..0.1),
                prop::array::uniform3(-0.1f64..0.1),
            ),
            0..6,
        ),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, .. ProptestConfig::default() })]

    #[test]
    fn generated_models_load_and_their_dynamics_agree((links, picks) in model_strategy(), seed in 0u64..1000) {
        let u = TextSource { name: "random.urdf".into(), text: urdf(&links) };
        let m = TextSource { name: "random.xml".into(), text: muscles(&links, &picks) };
        let (model, _) = compile(&u, &m, &LoadOptions::default())
            .map_err(|d| TestCaseError::fail(format!("{d}\n{}\n{}", u.text, m.text)))?;
        let nq = model.nq();
        let tree = &model.tree;
        let mut data = Data::new(tree);
        let r = |k: u64| ((seed.wrapping_mul(2654435761).wrapping_add(k * 40503)) % 1000) as f64 / 500.0 - 1.0;
        let q: Vec<f64> = (0..nq).map(|i| r(i as u64)).collect();
        let v: Vec<f64> = (0..nq).map(|i| r(100 + i as u64)).collect();
        let a: Vec<f64> = (0..nq).map(|i| r(200 + i as u64)).collect();
        let g = Vector3::new(0.0, 0.0, -9.81);
        if nq > 0 {
            let tau = rnea(tree, &mut data, &q, &v, &a, &g).unwrap().to_vec();
            let back = aba(tree, &mut data, &q, &v, &tau, &g).unwrap().to_vec();
            for i in 0..nq {
                prop_assert!((back[i] - a[i]).abs() <= 1e-8 * (1.0 + a[i].abs()), "qdd {i}: {} vs {}", back[i], a[i]);
            }
            let mm: DMatrix<f64> = crba(tree, &mut data, &q).unwrap().clone();
            prop_assert!((&mm - mm.transpose()).amax() <= 1e-12 * (1.0 + mm.amax()));
            prop_assert!(mm.clone().cholesky().is_some(), "mass matrix not positive definite");
        }
        // Moment arms equal -dL/dq; static equilibrium residuals are tiny.
        let mut arms = vec![0.0; nq];
        let mut tmp = vec![0.0; nq];
        let zeros = vec![0.0; nq];
        for u in &model.muscles {
            forward_kinematics(tree, &mut data, &q).unwrap();
            let e = u.path.evaluate(&data, &q, &zeros, &mut arms);
            for j in 0..nq {
                let h = 1e-6;
                let mut qp = q.clone();
                qp[j] += h;
                forward_kinematics(tree, &mut data, &qp).unwrap();
                let lp = u.path.evaluate(&data, &qp, &zeros, &mut tmp).length;
                let mut qm = q.clone();
                qm[j] -= h;
                forward_kinematics(tree, &mut data, &qm).unwrap();
                let lm = u.path.evaluate(&data, &qm, &zeros, &mut tmp).length;
                let fd = -(lp - lm) / (2.0 * h);
                prop_assert!((arms[j] - fd).abs() < 1e-6, "{}: arm {j} {} vs {fd}", u.muscle.name, arms[j]);
            }
            for act in [0.0, 0.3, 1.0] {
                let lmn = muscle::equilibrium(&u.muscle, act, e.length).unwrap();
                let res = muscle::equilibrium_residual(&u.muscle, act, lmn, e.length);
                prop_assert!(res.abs() < 1e-9, "{}: residual {res}", u.muscle.name);
            }
        }
    }

    #[test]
    fn passive_random_trees_conserve_energy(links in tree()) {
        use musclesim::integrate::ObserverAction;
        use musclesim::simulate::{Motion, RunConfig, Simulator};
        let u = TextSource { name: "random.urdf".into(), text: urdf(&links) };
        let g = Vector3::new(0.0, 0.0, -9.81);
        let (model, _) = musclesim::compile::compile_urdf(&u, g).unwrap();
        let nq = model.nq();
        prop_assume!(nq > 0);
        let mut cfg = RunConfig::new(&model, 0.1);
        cfg.motions = (0..nq).map(|i| Motion::Free { q0: 0.3 * (i as f64).cos(), v0: 0.0 }).collect();
        cfg.integrator.rtol = 1e-10;
        cfg.integrator.atol = 1e-12;
        let mut sim = Simulator::new(&model, cfg).unwrap();
        let mut y = sim.initial_state().unwrap();
        let mut data = Data::new(&model.tree);
        let mut energies = Vec::new();
        let tree = &model.tree;
        sim.run(&mut y, |v| {
            let s = v.y_new();
            let (q, qd) = (&s[..nq], &s[nq..2 * nq]);
            let k = musclesim::dynamics::kinetic_energy(tree, &mut data, q, qd).unwrap();
            let p = musclesim::dynamics::potential_energy(tree, &mut data, q, &g).unwrap();
            energies.push((k + p, k));
            ObserverAction::Continue
        })
        .unwrap();
        let e_max = energies.iter().map(|e| e.0).fold(f64::MIN, f64::max);
        let e_min = energies.iter().map(|e| e.0).fold(f64::MAX, f64::min);
        let k_max = energies.iter().map(|e| e.1).fold(0.0, f64::max);
        prop_assert!(e_max - e_min <= 1e-6 * k_max.max(1e-3), "energy spread {:e} J, largest kinetic energy {k_max} J", e_max - e_min);
    }

    #[test]
    fn csv_tables_round_trip(rows in prop::collection::vec(prop::collection::vec(-1e12f64..1e12, 3), 1..20)) {
        let t = Table { columns: vec!["time".into(), "a".into(), "b".into()], rows };
        let back = Table::from_csv(&t.to_csv(&["header".into()])).unwrap();
        prop_assert_eq!(&back, &t);
        let back = Table::from_sto(&t.to_sto("run", &["header".into()], false)).unwrap();
        prop_assert_eq!(&back, &t);
    }

    #[test]
    fn outcome_json_round_trips(values in prop::collection::btree_map("[a-z_]{1,9}\\.[a-z_.]{1,9}", -1e12f64..1e12, 0..20)) {
        // Every key the protocols write has a quantity last.
        let values = values
            .into_iter()
            .map(|(k, v)| (format!("{k}.peak_torque").parse().unwrap(), v))
            .collect();
        let o = musclesim::protocol::Outcome { values, ..Default::default() };
        let text = serde_json::to_string(&o).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        for (k, x) in &o.values {
            prop_assert_eq!(v["values"][k.as_str()].as_f64(), Some(*x));
        }
    }
}
