//! Issue: model files and the loader. The compiled shipped model against the Delp (1990)
//! reference tables (tests/data/delp1990/), and the subject rules applied for the four groups.

use std::path::Path;

use musclesim::compile::{load_files, LoadOptions};
use musclesim::dynamics::{forward_kinematics, Data, JointKind};
use musclesim::model::Model;
use musclesim::subject::SubjectRequest;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

pub fn shipped(age: &str, sex: &str, variant: Option<&str>) -> Model {
    let opts = LoadOptions {
        subject: SubjectRequest::new(age, sex),
        variant: variant.map(str::to_string),
        ..Default::default()
    };
    load_files(&root().join("models/thelen2003/muscles.xml"), None, &opts)
        .unwrap()
        .0
}

/// Rows of a reference CSV (comment lines skipped) as column name -> text maps.
pub fn csv_rows(file: &str) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(root().join("tests/data/delp1990").join(file)).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let head: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(str::to_string))
                .collect()
        })
        .collect()
}

fn num(r: &std::collections::HashMap<String, String>, k: &str) -> f64 {
    r[k].parse().unwrap()
}

#[test]
fn body_poses_at_knee_20_match_opensim() {
    let m = shipped("young", "male", None);
    let mut data = Data::new(&m.tree);
    let mut q = vec![0.0; m.nq()];
    q[m.coordinate("knee_r").unwrap().0] = (-20f64).to_radians();
    forward_kinematics(&m.tree, &mut data, &q).unwrap();
    for r in csv_rows("delp1990_frames_knee20.csv") {
        if r["expressed_in"] != "femur_r" {
            continue;
        }
        let b = m.body(&r["body"]).unwrap();
        let pose = &data.world_pose[b];
        let p = pose.translation.vector;
        let o = [
            num(&r, "origin_x_m"),
            num(&r, "origin_y_m"),
            num(&r, "origin_z_m"),
        ];
        for k in 0..3 {
            assert!(
                (p[k] - o[k]).abs() < 1e-9,
                "{}: origin {k}: {} vs {}",
                r["body"],
                p[k],
                o[k]
            );
        }
        let rot = pose.rotation.to_rotation_matrix();
        for (i, name) in [
            "R11", "R12", "R13", "R21", "R22", "R23", "R31", "R32", "R33",
        ]
        .iter()
        .enumerate()
        {
            let v = rot.matrix()[(i / 3, i % 3)];
            assert!((v - num(&r, name)).abs() < 1e-9, "{}: {name}", r["body"]);
        }
    }
}

#[test]
fn joint_axes_and_masses_match_the_reference() {
    let m = shipped("young", "male", None);
    let bodies = m.tree.bodies();
    let ankle = &bodies[m.coordinates[m.coordinate("ankle_r").unwrap().0].body];
    let JointKind::Revolute { axis } = &ankle.joint else {
        panic!("ankle is not revolute")
    };
    let want = nalgebra::Vector3::new(-0.10501355, -0.17402245, 0.97912632).normalize();
    assert!((axis.into_inner() - want).norm() < 1e-12);
    for r in csv_rows("delp1990_bodies.csv") {
        let b = &bodies[m.body(&r["body"]).unwrap()];
        assert!((b.mass - num(&r, "mass_kg")).abs() < 1e-12, "{}", r["body"]);
        let com = [num(&r, "com_x_m"), num(&r, "com_y_m"), num(&r, "com_z_m")];
        for (k, c) in com.iter().enumerate() {
            assert!((b.com[k] - c).abs() < 1e-12);
        }
        assert!((b.inertia_com[(0, 0)] - num(&r, "ixx_kg_m2")).abs() < 1e-12);
        assert!((b.inertia_com[(1, 1)] - num(&r, "iyy_kg_m2")).abs() < 1e-12);
        assert!((b.inertia_com[(2, 2)] - num(&r, "izz_kg_m2")).abs() < 1e-12);
    }
    assert_eq!(m.coordinate_names(), vec!["knee_r", "ankle_r"]);
    // Supine: gravity along -x of femur_r.
    assert_eq!(m.gravity, nalgebra::Vector3::new(-9.81, 0.0, 0.0));
}

#[test]
fn path_points_match_the_delp_paths() {
    let m = shipped("young", "male", None);
    let map = [
        ("dorsiflexors", "tib_ant_r"),
        ("soleus", "soleus_r"),
        ("gastrocnemius", "med_gas_r"),
        ("other_plantarflexors", "tib_post_r"),
    ];
    let rows = csv_rows("delp1990_muscle_paths.csv");
    for (ours, delp) in map {
        let u = &m.muscles[m.muscle(ours).unwrap().0];
        let pts: Vec<_> = rows.iter().filter(|r| r["muscle"] == delp).collect();
        assert_eq!(u.path.points.len(), pts.len(), "{ours}");
        for (p, r) in u.path.points.iter().zip(pts) {
            assert_eq!(m.tree.bodies()[p.body].name, r["body"]);
            for (k, c) in ["x_m", "y_m", "z_m"].iter().enumerate() {
                assert!((p.local[k] - num(r, c)).abs() < 1e-15);
            }
            assert_eq!(p.condition.is_some(), r["point_type"] == "conditional");
        }
    }
}

/// The Table 1 and Table 2 figures as loaded for the four groups, with the hand values of the
/// issue: young female dorsiflexors L0 = 0.09 x 1.62/1.75 and F0 = 1400 x 0.75; old female F0
/// 735 N and tau_deact 60 ms.
#[test]
fn subject_rules_give_the_papers_groups() {
    let df = |m: &Model| {
        m.muscles[m.muscle("dorsiflexors").unwrap().0]
            .muscle
            .params()
            .clone()
    };
    let ym = df(&shipped("young", "male", None));
    assert_eq!(
        (ym.f0, ym.l0, ym.tau_deact, ym.vmax, ym.eps0_muscle, ym.flen),
        (1400.0, 0.09, 0.05, 10.0, 0.6, 1.4)
    );
    assert!((ym.tendon_slack - 0.216).abs() < 1e-15);
    assert!((ym.pennation - 7f64.to_radians()).abs() < 1e-15);
    let yf = df(&shipped("young", "female", None));
    assert!((yf.l0 - 0.09 * 1.62 / 1.75).abs() < 1e-15);
    assert!((yf.l0 - 0.083314).abs() < 1e-6);
    assert!((yf.f0 - 1050.0).abs() < 1e-9);
    assert!((yf.tendon_slack / yf.l0 - 2.4).abs() < 1e-12);
    let om = df(&shipped("old", "male", None));
    assert!((om.f0 - 980.0).abs() < 1e-9);
    assert_eq!(
        (om.tau_deact, om.vmax, om.eps0_muscle, om.flen),
        (0.06, 8.0, 0.5, 1.8)
    );
    let of = df(&shipped("old", "female", None));
    assert!((of.f0 - 735.0).abs() < 1e-9);
    assert_eq!(of.tau_deact, 0.06);
    // The best-fit variant (default) changes only the gastrocnemius slack ratio.
    let g = |v: Option<&str>| {
        let m = shipped("young", "male", v);
        let p = &m.muscles[m.muscle("gastrocnemius").unwrap().0]
            .muscle
            .params();
        p.tendon_slack / p.l0
    };
    assert!((g(None) - 8.051).abs() < 1e-12);
    assert!((g(Some("literal")) - 8.3).abs() < 1e-12);
    // Segment geometry scales with height: the ankle centre of the female is 1.62/1.75 as far.
    let f = shipped("young", "female", None);
    let ankle_body = f.coordinates[f.coordinate("ankle_r").unwrap().0].body;
    let y = f.tree.bodies()[ankle_body].placement.translation.vector.y;
    assert!((y + 0.43 * 1.62 / 1.75).abs() < 1e-15);
    // Mass scales with k^3.
    let tib = f.body("tibia_r").unwrap();
    let k: f64 = 1.62 / 1.75;
    assert!((f.tree.bodies()[tib].mass - 3.7075 * k.powi(3)).abs() < 1e-12);
}

#[test]
fn an_undefined_group_names_the_defined_ones() {
    let opts = LoadOptions {
        subject: SubjectRequest::new("ancient", "male"),
        ..Default::default()
    };
    let e = load_files(&root().join("models/thelen2003/muscles.xml"), None, &opts).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("unknown-group") && text.contains("`young`") && text.contains("`old`"),
        "{text}"
    );
}
