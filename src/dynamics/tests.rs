//! Hand-derived cases and cross-checks of the algorithms.
#![allow(clippy::needless_range_loop)] // index loops compare several parallel arrays

use super::*;
use crate::dynamics::inertia::InertiaProblem;
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

const G: f64 = 9.81;

fn gravity() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, -G)
}

fn root() -> Body {
    Body {
        name: "world".into(),
        parent: None,
        joint_name: String::new(),
        placement: Isometry3::identity(),
        joint: JointKind::Fixed,
        coordinate: None,
        limits: None,
        mass: 0.0,
        com: Vector3::zeros(),
        inertia_com: Matrix3::zeros(),
    }
}

#[allow(clippy::too_many_arguments)]
fn body(
    name: &str,
    parent: usize,
    joint: JointKind,
    coordinate: Option<usize>,
    origin: Vector3<f64>,
    mass: f64,
    com: Vector3<f64>,
    inertia_com: Matrix3<f64>,
) -> Body {
    Body {
        name: name.into(),
        parent: Some(parent),
        joint_name: format!("{name}_joint"),
        placement: Isometry3::from_parts(Translation3::from(origin), UnitQuaternion::identity()),
        joint,
        coordinate,
        limits: None,
        mass,
        com,
        inertia_com,
    }
}

fn revolute_y() -> JointKind {
    JointKind::Revolute {
        axis: Vector3::y_axis(),
    }
}

/// Double pendulum in the x-z plane: joints about y, link 1 of length l1, coms c1, c2 below
/// the joints, inertias i1, i2 about the coms (y axis).
struct DoublePendulum {
    m1: f64,
    m2: f64,
    l1: f64,
    c1: f64,
    c2: f64,
    i1: f64,
    i2: f64,
}

impl DoublePendulum {
    fn standard() -> Self {
        DoublePendulum {
            m1: 1.3,
            m2: 0.8,
            l1: 0.7,
            c1: 0.35,
            c2: 0.4,
            i1: 0.05,
            i2: 0.03,
        }
    }

    fn tree(&self) -> Tree {
        let inertia = |i: f64| Matrix3::from_diagonal(&Vector3::new(i, i, i));
        Tree::new(vec![
            root(),
            body(
                "upper",
                0,
                revolute_y(),
                Some(0),
                Vector3::zeros(),
                self.m1,
                Vector3::new(0.0, 0.0, -self.c1),
                inertia(self.i1),
            ),
            body(
                "lower",
                1,
                revolute_y(),
                Some(1),
                Vector3::new(0.0, 0.0, -self.l1),
                self.m2,
                Vector3::new(0.0, 0.0, -self.c2),
                inertia(self.i2),
            ),
        ])
        .expect("valid test tree")
    }

    /// Closed-form inverse dynamics (Lagrange, relative angles).
    fn inverse(&self, q: [f64; 2], v: [f64; 2], a: [f64; 2]) -> [f64; 2] {
        let DoublePendulum {
            m1,
            m2,
            l1,
            c1,
            c2,
            i1,
            i2,
        } = *self;
        let (s2, co2) = q[1].sin_cos();
        let m11 = i1 + i2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * co2);
        let m12 = i2 + m2 * (c2 * c2 + l1 * c2 * co2);
        let m22 = i2 + m2 * c2 * c2;
        let h = m2 * l1 * c2 * s2;
        let th1 = q[0];
        let th2 = q[0] + q[1];
        let g1 = G * (m1 * c1 * th1.sin() + m2 * (l1 * th1.sin() + c2 * th2.sin()));
        let g2 = G * m2 * c2 * th2.sin();
        [
            m11 * a[0] + m12 * a[1] - h * (2.0 * v[0] * v[1] + v[1] * v[1]) + g1,
            m12 * a[0] + m22 * a[1] + h * v[0] * v[0] + g2,
        ]
    }
}

#[test]
fn single_pendulum_inverse_dynamics_closed_form() {
    // (I_c + m l²) q̈ + m g l sin q = τ for a body hanging l below a y-axis hinge.
    let (m, l, ic) = (2.0, 0.5, 0.02);
    let tree = Tree::new(vec![
        root(),
        body(
            "bob",
            0,
            revolute_y(),
            Some(0),
            Vector3::zeros(),
            m,
            Vector3::new(0.0, 0.0, -l),
            Matrix3::from_diagonal_element(ic),
        ),
    ])
    .expect("valid");
    let mut data = Data::new(&tree);
    for (q, v, a) in [(0.3, 1.0, -2.0), (-1.2, -0.5, 0.7), (2.9, 3.0, 0.0)] {
        let tau = rnea(&tree, &mut data, &[q], &[v], &[a], &gravity()).expect("ok")[0];
        let expected = (ic + m * l * l) * a + m * G * l * f64::sin(q);
        assert!((tau - expected).abs() < 1e-12, "{tau} vs {expected}");
        let qdd = aba(&tree, &mut data, &[q], &[v], &[expected], &gravity()).expect("ok")[0];
        assert!((qdd - a).abs() < 1e-12);
    }
}

#[test]
fn double_pendulum_inverse_dynamics_closed_form() {
    let p = DoublePendulum::standard();
    let tree = p.tree();
    let mut data = Data::new(&tree);
    for (q, v, a) in [
        ([0.3, -0.4], [1.0, 2.0], [0.5, -1.5]),
        ([2.0, 1.1], [-3.0, 0.7], [0.0, 0.0]),
        ([-0.9, 2.7], [0.2, -1.4], [4.0, 1.0]),
    ] {
        let tau = rnea(&tree, &mut data, &q, &v, &a, &gravity()).expect("ok");
        let expected = p.inverse(q, v, a);
        for k in 0..2 {
            assert!(
                (tau[k] - expected[k]).abs() < 1e-12,
                "{k}: {} vs {}",
                tau[k],
                expected[k]
            );
        }
    }
}

fn total_energy(tree: &Tree, data: &mut Data, x: &[f64; 4]) -> f64 {
    kinetic_energy(tree, data, &x[..2], &x[2..]).expect("ok")
        + potential_energy(tree, data, &x[..2], &gravity()).expect("ok")
}

#[test]
fn double_pendulum_conserves_energy_with_rk4() {
    // Undamped, unforced: RK4 at h = 1 ms over 10 s; energy error below 1e-6 of the range the
    // kinetic energy sweeps.
    let p = DoublePendulum::standard();
    let tree = p.tree();
    let mut data = Data::new(&tree);
    let mut deriv = |x: &[f64; 4]| -> [f64; 4] {
        let qdd = aba(&tree, &mut data, &x[..2], &x[2..], &[0.0, 0.0], &gravity()).expect("ok");
        [x[2], x[3], qdd[0], qdd[1]]
    };
    let h = 1e-3;
    let mut x = [1.2, -0.6, 0.0, 0.5];
    let mut states = vec![x];
    for _ in 0..10_000 {
        let k1 = deriv(&x);
        let step = |x: &[f64; 4], k: &[f64; 4], s: f64| {
            [
                x[0] + s * k[0],
                x[1] + s * k[1],
                x[2] + s * k[2],
                x[3] + s * k[3],
            ]
        };
        let k2 = deriv(&step(&x, &k1, h / 2.0));
        let k3 = deriv(&step(&x, &k2, h / 2.0));
        let k4 = deriv(&step(&x, &k3, h));
        for i in 0..4 {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        states.push(x);
    }
    let mut data = Data::new(&tree);
    let e0 = total_energy(&tree, &mut data, &states[0]);
    let (mut ke_min, mut ke_max, mut drift) = (f64::MAX, f64::MIN, 0.0f64);
    for s in &states {
        let ke = kinetic_energy(&tree, &mut data, &s[..2], &s[2..]).expect("ok");
        ke_min = ke_min.min(ke);
        ke_max = ke_max.max(ke);
        drift = drift.max((total_energy(&tree, &mut data, s) - e0).abs());
    }
    let range = ke_max - ke_min;
    assert!(range > 1.0, "the pendulum must really swing: {range}");
    assert!(drift < 1e-6 * range, "drift {drift} vs range {range}");
}

#[test]
fn prismatic_under_gravity() {
    // A vertical slider: τ = m (q̈ + g); with τ = 0 it falls at g.
    let m = 3.0;
    let tree = Tree::new(vec![
        root(),
        body(
            "slider",
            0,
            JointKind::Prismatic {
                axis: Vector3::z_axis(),
            },
            Some(0),
            Vector3::new(0.1, 0.2, 0.3),
            m,
            Vector3::new(0.05, 0.0, 0.0),
            Matrix3::from_diagonal_element(0.01),
        ),
    ])
    .expect("valid");
    let mut data = Data::new(&tree);
    let tau = rnea(&tree, &mut data, &[0.4], &[1.5], &[0.25], &gravity()).expect("ok")[0];
    assert!((tau - m * (0.25 + G)).abs() < 1e-12);
    let qdd = aba(&tree, &mut data, &[0.4], &[1.5], &[0.0], &gravity()).expect("ok")[0];
    assert!((qdd + G).abs() < 1e-12);
    let mm = crba(&tree, &mut data, &[0.4]).expect("ok");
    assert!((mm[(0, 0)] - m).abs() < 1e-12);
}

#[test]
fn prismatic_on_rotating_arm_coriolis() {
    // Turntable about z (inertia J) carrying a point mass on a radial slider along x:
    // τ_θ = (J + m r²) θ̈ + 2 m r ṙ θ̇,  τ_r = m (r̈ − r θ̇²).
    let (j, m) = (0.2, 1.5);
    let tree = Tree::new(vec![
        root(),
        body(
            "table",
            0,
            JointKind::Revolute {
                axis: Vector3::z_axis(),
            },
            Some(0),
            Vector3::zeros(),
            1.0,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(0.1, 0.1, j)),
        ),
        body(
            "bead",
            1,
            JointKind::Prismatic {
                axis: Vector3::x_axis(),
            },
            Some(1),
            Vector3::zeros(),
            m,
            Vector3::zeros(),
            Matrix3::zeros(),
        ),
    ])
    .expect("valid");
    let mut data = Data::new(&tree);
    let (r, rd, th_d, th_dd, r_dd) = (0.6, -0.8, 2.0, 0.3, 1.1);
    let tau = rnea(
        &tree,
        &mut data,
        &[0.7, r],
        &[th_d, rd],
        &[th_dd, r_dd],
        &gravity(),
    )
    .expect("ok");
    let t_theta = (j + m * r * r) * th_dd + 2.0 * m * r * rd * th_d;
    let t_r = m * (r_dd - r * th_d * th_d);
    assert!((tau[0] - t_theta).abs() < 1e-12, "{} vs {t_theta}", tau[0]);
    assert!((tau[1] - t_r).abs() < 1e-12, "{} vs {t_r}", tau[1]);
}

/// A small deterministic generator for test trees and states.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn vector(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(self.range(-s, s), self.range(-s, s), self.range(-s, s))
    }
    fn values(&mut self, n: usize, s: f64) -> Vec<f64> {
        (0..n).map(|_| self.range(-s, s)).collect()
    }
}

/// A random branching tree: revolute, prismatic and fixed joints, random axes, placements and
/// inertias; coordinates numbered in reverse body order to exercise the mapping.
fn random_tree(seed: u64, n: usize) -> Tree {
    let mut rng = Lcg(seed);
    let mut bodies = vec![root()];
    let mut kinds = Vec::new();
    for i in 1..n {
        let r = rng.next();
        kinds.push(if i == 1 || r < 0.6 {
            0
        } else if r < 0.8 {
            1
        } else {
            2
        });
    }
    let nq = kinds.iter().filter(|&&k| k != 2).count();
    let mut next_coord = nq;
    for (i, &kind) in kinds.iter().enumerate() {
        let i = i + 1;
        let parent = (rng.next() * i as f64) as usize;
        let mut axis = rng.vector(1.0);
        if axis.norm() < 0.1 {
            axis = Vector3::z();
        }
        let axis = Unit::new_normalize(axis);
        let (joint, coordinate) = match kind {
            0 => {
                next_coord -= 1;
                (JointKind::Revolute { axis }, Some(next_coord))
            }
            1 => {
                next_coord -= 1;
                (JointKind::Prismatic { axis }, Some(next_coord))
            }
            _ => (JointKind::Fixed, None),
        };
        // Principal moments from a random point-mass cloud always satisfy the triangle rule.
        let (x2, y2, z2) = (
            rng.range(0.01, 0.1),
            rng.range(0.01, 0.1),
            rng.range(0.01, 0.1),
        );
        let principal = Matrix3::from_diagonal(&Vector3::new(y2 + z2, x2 + z2, x2 + y2));
        let rot = UnitQuaternion::from_euler_angles(
            rng.range(-3.0, 3.0),
            rng.range(-1.5, 1.5),
            rng.range(-3.0, 3.0),
        );
        let rm = rot.to_rotation_matrix();
        let mut b = body(
            &format!("b{i}"),
            parent,
            joint,
            coordinate,
            rng.vector(0.5),
            rng.range(0.5, 3.0),
            rng.vector(0.3),
            rm.matrix() * principal * rm.matrix().transpose(),
        );
        b.placement.rotation = UnitQuaternion::from_euler_angles(
            rng.range(-3.0, 3.0),
            rng.range(-1.5, 1.5),
            rng.range(-3.0, 3.0),
        );
        bodies.push(b);
    }
    Tree::new(bodies).expect("valid random tree")
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (b.abs() + 1.0)
}

#[test]
fn mass_matrix_symmetric_positive_definite_and_equals_rnea_columns() {
    for seed in 1..20u64 {
        let tree = random_tree(seed, 9);
        let nq = tree.nq();
        let mut rng = Lcg(seed * 7 + 3);
        let q = rng.values(nq, 2.0);
        let mut data = Data::new(&tree);
        let m = crba(&tree, &mut data, &q).expect("ok").clone();
        assert!((&m - m.transpose()).abs().max() < 1e-14);
        assert!(m.clone().cholesky().is_some(), "seed {seed}: not PD");
        let zero = vec![0.0; nq];
        let none = Vector3::zeros();
        for j in 0..nq {
            let mut e = zero.clone();
            e[j] = 1.0;
            let col = rnea(&tree, &mut data, &q, &zero, &e, &none).expect("ok");
            for i in 0..nq {
                assert!(close(m[(i, j)], col[i], 1e-12), "seed {seed} ({i},{j})");
            }
        }
        // Kinetic energy = ½ vᵀ M v.
        let v = rng.values(nq, 2.0);
        let ke = kinetic_energy(&tree, &mut data, &q, &v).expect("ok");
        let vv = DVector::from_column_slice(&v);
        assert!(close(ke, 0.5 * vv.dot(&(&m * &vv)), 1e-12));
    }
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics() {
    for seed in 1..30u64 {
        let tree = random_tree(seed, 10);
        let nq = tree.nq();
        let mut rng = Lcg(seed * 13 + 5);
        let (q, v, a) = (
            rng.values(nq, 3.0),
            rng.values(nq, 3.0),
            rng.values(nq, 3.0),
        );
        let mut data = Data::new(&tree);
        let tau = rnea(&tree, &mut data, &q, &v, &a, &gravity())
            .expect("ok")
            .to_vec();
        let qdd = aba(&tree, &mut data, &q, &v, &tau, &gravity())
            .expect("ok")
            .to_vec();
        for k in 0..nq {
            assert!(
                close(qdd[k], a[k], 1e-9),
                "seed {seed} coord {k}: {} vs {}",
                qdd[k],
                a[k]
            );
        }
        // ABA agrees with CRBA + Cholesky: M q̈ = τ − h.
        let m = crba(&tree, &mut data, &q).expect("ok").clone();
        let h = nonlinear_effects(&tree, &mut data, &q, &v, &gravity())
            .expect("ok")
            .to_vec();
        let rhs = DVector::from_iterator(nq, tau.iter().zip(&h).map(|(t, h)| t - h));
        let sol = m.cholesky().expect("PD").solve(&rhs);
        for k in 0..nq {
            assert!(close(sol[k], a[k], 1e-9));
        }
        // The same call on a reused Data gives the same answer.
        let again = aba(&tree, &mut data, &q, &v, &tau, &gravity()).expect("ok");
        assert_eq!(again, qdd.as_slice());
    }
}

#[test]
fn gravity_forces_are_potential_gradient() {
    let tree = random_tree(42, 8);
    let nq = tree.nq();
    let q = Lcg(9).values(nq, 2.0);
    let mut data = Data::new(&tree);
    let g = gravity_forces(&tree, &mut data, &q, &gravity())
        .expect("ok")
        .to_vec();
    for j in 0..nq {
        let eps = 1e-6;
        let mut qp = q.clone();
        let mut qm = q.clone();
        qp[j] += eps;
        qm[j] -= eps;
        let dv = (potential_energy(&tree, &mut data, &qp, &gravity()).expect("ok")
            - potential_energy(&tree, &mut data, &qm, &gravity()).expect("ok"))
            / (2.0 * eps);
        assert!((dv - g[j]).abs() < 1e-7, "{j}: {dv} vs {}", g[j]);
    }
}

#[test]
fn fixed_joint_chain_equals_merged_body() {
    // upper —(revolute)— a —(fixed)— b —(revolute)— c  versus  a+b merged into one body.
    let mut rng = Lcg(77);
    let placement_b = Isometry3::from_parts(
        Translation3::new(0.1, -0.2, -0.4),
        UnitQuaternion::from_euler_angles(0.3, 0.5, -0.2),
    );
    let (ma, ca, ia) = (
        1.2,
        Vector3::new(0.0, 0.05, -0.2),
        Matrix3::new(0.03, 0.001, 0.0, 0.001, 0.04, 0.002, 0.0, 0.002, 0.02),
    );
    let (mb, cb, ib) = (
        0.7,
        Vector3::new(0.02, 0.0, -0.1),
        Matrix3::new(0.01, 0.0, 0.001, 0.0, 0.012, 0.0, 0.001, 0.0, 0.008),
    );
    let axis = Unit::new_normalize(Vector3::new(0.2, 1.0, 0.1));
    let c_body = |parent, origin: Isometry3<f64>| Body {
        placement: origin,
        ..body(
            "c",
            parent,
            JointKind::Revolute { axis },
            Some(1),
            Vector3::zeros(),
            0.9,
            Vector3::new(0.0, 0.0, -0.25),
            Matrix3::from_diagonal(&Vector3::new(0.02, 0.02, 0.005)),
        )
    };
    let c_origin = Isometry3::from_parts(
        Translation3::new(0.0, 0.1, -0.3),
        UnitQuaternion::from_euler_angles(-0.4, 0.1, 0.6),
    );
    let split = Tree::new(vec![
        root(),
        body("a", 0, revolute_y(), Some(0), Vector3::zeros(), ma, ca, ia),
        Body {
            placement: placement_b,
            ..body("b", 1, JointKind::Fixed, None, Vector3::zeros(), mb, cb, ib)
        },
        c_body(2, c_origin),
    ])
    .expect("valid");
    // Merged body: b's mass, com and inertia expressed in a's frame, combined about the joint
    // com by the parallel-axis theorem.
    let rb = placement_b.rotation.to_rotation_matrix();
    let cb_in_a = placement_b * nalgebra::Point3::from(cb);
    let m = ma + mb;
    let c = (ca * ma + cb_in_a.coords * mb) / m;
    let shift =
        |mass: f64, d: Vector3<f64>| (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * mass;
    let i = ia
        + shift(ma, ca - c)
        + rb.matrix() * ib * rb.matrix().transpose()
        + shift(mb, cb_in_a.coords - c);
    let merged = Tree::new(vec![
        root(),
        body("a", 0, revolute_y(), Some(0), Vector3::zeros(), m, c, i),
        c_body(1, placement_b * c_origin),
    ])
    .expect("valid");
    let (mut ds, mut dm) = (Data::new(&split), Data::new(&merged));
    for _ in 0..5 {
        let (q, v, a) = (rng.values(2, 3.0), rng.values(2, 3.0), rng.values(2, 3.0));
        let ts = rnea(&split, &mut ds, &q, &v, &a, &gravity())
            .expect("ok")
            .to_vec();
        let tm = rnea(&merged, &mut dm, &q, &v, &a, &gravity())
            .expect("ok")
            .to_vec();
        let fs = aba(&split, &mut ds, &q, &v, &ts, &gravity())
            .expect("ok")
            .to_vec();
        let fm = aba(&merged, &mut dm, &q, &v, &ts, &gravity())
            .expect("ok")
            .to_vec();
        let ms = crba(&split, &mut ds, &q).expect("ok").clone();
        let mm = crba(&merged, &mut dm, &q).expect("ok").clone();
        for k in 0..2 {
            assert!(close(ts[k], tm[k], 1e-12));
            assert!(close(fs[k], fm[k], 1e-12));
            for l in 0..2 {
                assert!(close(ms[(k, l)], mm[(k, l)], 1e-12));
            }
        }
        forward_kinematics(&split, &mut ds, &q).expect("ok");
        forward_kinematics(&merged, &mut dm, &q).expect("ok");
        let d = ds.world_pose[3].inverse() * dm.world_pose[2];
        assert!(d.translation.vector.norm() < 1e-12 && d.rotation.angle() < 1e-12);
    }
}

#[test]
fn hybrid_matches_all_free_dynamics_with_computed_torques() {
    for seed in 1..25u64 {
        let tree = random_tree(seed, 10);
        let nq = tree.nq();
        let mut rng = Lcg(seed * 31 + 1);
        let (q, v) = (rng.values(nq, 2.0), rng.values(nq, 2.0));
        let tau = rng.values(nq, 5.0);
        let known = rng.values(nq, 2.0);
        let free: Vec<bool> = (0..nq).map(|_| rng.next() < 0.5).collect();
        let mut data = Data::new(&tree);
        let input = HybridInput {
            q: &q,
            v: &v,
            tau: &tau,
            known_accel: &known,
            free: &free,
        };
        let (qdd, tau_req) = hybrid_dynamics(&tree, &mut data, &input, &gravity()).expect("ok");
        let (qdd, tau_req) = (qdd.to_vec(), tau_req.to_vec());
        for k in 0..nq {
            if free[k] {
                assert_eq!(tau_req[k], tau[k]);
            } else {
                assert_eq!(qdd[k], known[k]);
            }
        }
        // All-free dynamics driven by the computed torques produces the same motion.
        let all = aba(&tree, &mut data, &q, &v, &tau_req, &gravity()).expect("ok");
        for k in 0..nq {
            assert!(
                close(all[k], qdd[k], 1e-9),
                "seed {seed} {k}: {} vs {}",
                all[k],
                qdd[k]
            );
        }
        // And inverse dynamics of the motion gives the torques back.
        let back = rnea(&tree, &mut data, &q, &v, &qdd, &gravity()).expect("ok");
        for k in 0..nq {
            assert!(close(back[k], tau_req[k], 1e-9));
        }
    }
}

fn arm_with_massless_tip(tip_mass: f64) -> Tree {
    let inertia = |m: f64| Matrix3::from_diagonal_element(0.01 * m);
    Tree::new(vec![
        root(),
        body(
            "l1",
            0,
            revolute_y(),
            Some(0),
            Vector3::zeros(),
            1.0,
            Vector3::new(0.0, 0.0, -0.3),
            inertia(1.0),
        ),
        body(
            "l2",
            1,
            revolute_y(),
            Some(1),
            Vector3::new(0.0, 0.0, -0.6),
            tip_mass,
            Vector3::zeros(),
            inertia(tip_mass),
        ),
    ])
    .expect("valid")
}

#[test]
fn massless_link_is_an_error_only_when_free() {
    let tree = arm_with_massless_tip(0.0);
    let mut data = Data::new(&tree);
    match aba(
        &tree,
        &mut data,
        &[0.1, 0.2],
        &[0.0, 0.0],
        &[0.0, 0.0],
        &gravity(),
    ) {
        Err(DynamicsError::SingularInertia {
            joint, coordinate, ..
        }) => {
            assert_eq!(joint, "l2_joint");
            assert_eq!(coordinate, 1);
        }
        other => panic!("expected a singular-inertia error, got {other:?}"),
    }
    // Prescribing the massless joint's motion leaves a well-posed problem.
    let input = HybridInput {
        q: &[0.1, 0.2],
        v: &[0.5, 0.0],
        tau: &[0.3, 0.0],
        known_accel: &[0.0, 1.0],
        free: &[true, false],
    };
    let (qdd, tau) = hybrid_dynamics(&tree, &mut data, &input, &gravity()).expect("ok");
    // Only link 1 has inertia: (I + m c²) q̈ = τ − m g c sin q.
    let expected = (0.3 - G * 0.3 * f64::sin(0.1)) / (0.01 + 0.09);
    assert!((qdd[0] - expected).abs() < 1e-12);
    assert!(tau[1].abs() < 1e-14);
}

#[test]
fn point_jacobian_matches_finite_differences_and_forces_match_virtual_work() {
    let tree = random_tree(5, 9);
    let nq = tree.nq();
    let mut rng = Lcg(11);
    let q = rng.values(nq, 2.0);
    let v = rng.values(nq, 2.0);
    let local = Vector3::new(0.1, -0.2, 0.3);
    let body = tree.bodies().len() - 1;
    let mut data = Data::new(&tree);
    forward_kinematics(&tree, &mut data, &q).expect("ok");
    let p = point_world(&tree, &data, body, &local).expect("ok");
    let mut jac = vec![Vector3::zeros(); nq];
    point_jacobian_into(&tree, &data, body, &p, &mut jac).expect("ok");
    let mut data2 = Data::new(&tree);
    for j in 0..nq {
        let eps = 1e-6;
        let mut qp = q.clone();
        qp[j] += eps;
        forward_kinematics(&tree, &mut data2, &qp).expect("ok");
        let pp = point_world(&tree, &data2, body, &local).expect("ok");
        qp[j] -= 2.0 * eps;
        forward_kinematics(&tree, &mut data2, &qp).expect("ok");
        let pm = point_world(&tree, &data2, body, &local).expect("ok");
        assert!(
            ((pp - pm) / (2.0 * eps) - jac[j]).norm() < 1e-8,
            "column {j}"
        );
    }
    let vel = point_velocity(&tree, &data, body, &p, &v).expect("ok");
    let jv: Vector3<f64> = jac.iter().zip(&v).map(|(c, vi)| c * *vi).sum();
    assert!((vel - jv).norm() < 1e-12);
    let f = Vector3::new(3.0, -1.0, 2.0);
    let mut tau = vec![0.0; nq];
    accumulate_point_force(&tree, &data, body, &p, &f, &mut tau).expect("ok");
    for j in 0..nq {
        assert!((tau[j] - jac[j].dot(&f)).abs() < 1e-12);
    }
}

#[test]
fn input_errors_are_typed() {
    let tree = DoublePendulum::standard().tree();
    let mut data = Data::new(&tree);
    assert_eq!(
        rnea(
            &tree,
            &mut data,
            &[0.0],
            &[0.0, 0.0],
            &[0.0, 0.0],
            &gravity()
        )
        .map(|t| t.to_vec()),
        Err(DynamicsError::Dimension {
            input: "q",
            expected: 2,
            found: 1
        })
    );
    assert_eq!(
        aba(
            &tree,
            &mut data,
            &[0.0, f64::NAN],
            &[0.0, 0.0],
            &[0.0, 0.0],
            &gravity()
        )
        .map(|t| t.to_vec()),
        Err(DynamicsError::NonFinite {
            input: "q",
            name: "lower_joint".into()
        })
    );
    assert!(point_world(&tree, &data, 3, &Vector3::zeros()).is_err());
    let other = random_tree(3, 6);
    assert!(crba(&other, &mut data, &vec![0.0; other.nq()]).is_err());
}

#[test]
fn tree_and_data_are_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<Tree>();
    check::<Data>();
}

#[test]
fn hand_built_tree_errors_are_collected() {
    let mut bad = body(
        "b",
        5,
        revolute_y(),
        Some(3),
        Vector3::zeros(),
        -1.0,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0)),
    );
    bad.limits = Some((1.0, -1.0));
    let errors = Tree::new(vec![root(), bad]).expect_err("invalid");
    let kinds: Vec<_> = errors.iter().map(|e| (e.field, e.kind.clone())).collect();
    assert!(kinds.iter().any(|(f, _)| *f == TreeField::Parent));
    assert!(kinds.iter().any(|(f, _)| *f == TreeField::Coordinate));
    assert!(kinds.contains(&(
        TreeField::Limit,
        TreeErrorKind::LimitOrder {
            lower: 1.0,
            upper: -1.0
        }
    )));
    assert!(kinds.contains(&(TreeField::Mass, TreeErrorKind::InvalidMass { mass: -1.0 })));
    assert!(kinds.iter().any(|(_, k)| matches!(
        k,
        TreeErrorKind::Inertia(InertiaProblem::TriangleInequality { .. })
    )));
    let _ = DMatrix::<f64>::zeros(1, 1);
}
