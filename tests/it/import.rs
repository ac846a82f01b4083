//! `musclesim import` (issue 14): the `.osim` reader's bad-input corpus (tests/data/osim_bad/,
//! code, line and column of every diagnostic), and the imported OpenSim models against
//! OpenSim 4.6 on the source file (the fixtures of tools/opensim_model_fixtures.py in
//! tests/data/opensim/models/): body poses (1e-9), mass matrix and gravity forces (1e-8
//! relative), straight-path lengths and moment arms (1e-6 m / 1e-5 m), byte determinism.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use musclesim::compile::{compile, LoadOptions, TextSource};
use musclesim::dynamics::{crba, forward_kinematics, gravity_forces, Data, Tree};
use musclesim::import::{import, ImportOptions, Imported, Provenance, Selection};
use musclesim::spec::urdf_tree::{from_urdf, UrdfOptions};
use nalgebra::Vector3;

use super::cli::{run, text};

pub(super) fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub(super) fn options(selection: Selection, weld_base: bool) -> ImportOptions {
    ImportOptions {
        selection,
        locks: Vec::new(),
        weld_base,
        provenance: Provenance {
            file_name: "x.osim".into(),
            sha256: "0".into(),
            musclesim_version: "test".into(),
        },
    }
}

pub(super) fn import_model(name: &str, o: &ImportOptions) -> Imported {
    let path = root().join("tests/data/opensim_models").join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    let osim = musclesim::osim::parse(name, &text).unwrap_or_else(|d| panic!("{d}"));
    import(&osim, o).unwrap_or_else(|d| panic!("{d}"))
}

fn tree_of(imported: &Imported) -> Tree {
    let robot = urdf_rs::read_from_string(&imported.urdf).unwrap();
    from_urdf(&robot, &UrdfOptions::default()).unwrap_or_else(|e| panic!("{e:?}"))
}

/// A fixture CSV of tests/data/opensim/models as rows of named fields (after the `#` header).
pub(super) fn fixture(name: &str) -> Vec<BTreeMap<String, String>> {
    csv_rows(&root().join("tests/data/opensim/models").join(name))
}

/// A CSV file as rows of named fields (`#` lines are comments, then the header).
pub(super) fn csv_rows(path: &std::path::Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let cols: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            cols.iter()
                .cloned()
                .zip(l.split(',').map(str::to_string))
                .collect()
        })
        .collect()
}

pub(super) fn f(row: &BTreeMap<String, String>, col: &str) -> f64 {
    row[col].parse().unwrap()
}

/// q in the tree's coordinate order from a fixture row keyed by coordinate name.
fn q_of(tree: &Tree, values: &BTreeMap<String, f64>) -> Vec<f64> {
    let names = tree.coordinate_names();
    names.iter().map(|n| values[n]).collect()
}

pub(super) fn postures(model: &str) -> Vec<BTreeMap<String, f64>> {
    fixture(&format!("{model}_postures.csv"))
        .iter()
        .map(|r| {
            r.iter()
                .filter(|(k, _)| k.as_str() != "posture")
                .map(|(k, v)| (k.clone(), v.parse().unwrap()))
                .collect()
        })
        .collect()
}

#[test]
fn arm26_body_poses_match_opensim_to_1e_9() {
    let imported = import_model("arm26.osim", &options(Selection::All, false));
    let tree = tree_of(&imported);
    let mut data = Data::new(&tree);
    let poses = fixture("arm26_body_poses.csv");
    let mut worst: f64 = 0.0;
    for (k, q) in postures("arm26").iter().enumerate() {
        forward_kinematics(&tree, &mut data, &q_of(&tree, q)).unwrap();
        for row in poses.iter().filter(|r| r["posture"] == k.to_string()) {
            let b = tree.body_index(&row["body"]).unwrap();
            let pose = &data.world[b];
            for (i, c) in ["px", "py", "pz"].iter().enumerate() {
                worst = worst.max((pose.translation[i] - f(row, c)).abs());
            }
            for i in 0..3 {
                for j in 0..3 {
                    let e = pose.rotation[(i, j)] - f(row, &format!("r{i}{j}"));
                    worst = worst.max(e.abs());
                }
            }
        }
    }
    assert!(worst < 1e-9, "largest pose difference {worst:e}");
}

#[test]
fn arm26_mass_matrix_and_gravity_match_opensim_to_1e_8() {
    let imported = import_model("arm26.osim", &options(Selection::All, false));
    let tree = tree_of(&imported);
    let mut data = Data::new(&tree);
    let names: Vec<String> = tree
        .coordinate_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    let dynamics = fixture("arm26_dynamics.csv");
    let mass = fixture("arm26_mass_matrix.csv");
    let g = Vector3::new(0.0, -9.8066, 0.0);
    let states: Vec<String> = dynamics.iter().map(|r| r["state"].clone()).collect();
    let mut checked = 0;
    for s in states.iter().collect::<std::collections::BTreeSet<_>>() {
        let q: BTreeMap<String, f64> = dynamics
            .iter()
            .filter(|r| &r["state"] == s)
            .map(|r| (r["coordinate"].clone(), f(r, "q")))
            .collect();
        let q = q_of(&tree, &q);
        let m = crba(&tree, &mut data, &q).unwrap().clone();
        let scale = m.amax();
        for r in mass.iter().filter(|r| &r["state"] == s) {
            let i = names.iter().position(|n| n == &r["row"]).unwrap();
            let j = names.iter().position(|n| n == &r["column"]).unwrap();
            let e = (m[(i, j)] - f(r, "value")).abs() / scale;
            assert!(
                e < 1e-8,
                "state {s} M[{i},{j}]: {} vs {} ({e:e})",
                m[(i, j)],
                f(r, "value")
            );
            checked += 1;
        }
        let tau = gravity_forces(&tree, &mut data, &q, &g).unwrap().to_vec();
        let gscale = tau.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for r in dynamics.iter().filter(|r| &r["state"] == s) {
            let i = names.iter().position(|n| n == &r["coordinate"]).unwrap();
            let e = (tau[i] - f(r, "gravity")).abs() / gscale;
            assert!(
                e < 1e-8,
                "state {s} gravity {}: {} vs {} ({e:e})",
                r["coordinate"],
                tau[i],
                f(r, "gravity")
            );
        }
    }
    assert_eq!(checked, 5 * 4);
}

/// The imported arm26 with only the wrap-free BICshort: it compiles (`validate` has no
/// error), and its length and moment arms match OpenSim's over the 40 postures.
#[test]
fn arm26_bicshort_lengths_and_moment_arms_match_opensim() {
    let imported = import_model(
        "arm26.osim",
        &options(Selection::Named(vec!["BICshort".into()]), false),
    );
    let (model, _) = compile(
        &TextSource {
            name: "arm26.urdf".into(),
            text: imported.urdf.clone(),
        },
        &TextSource {
            name: "muscles.xml".into(),
            text: imported.muscles.clone(),
        },
        &LoadOptions::default(),
    )
    .unwrap_or_else(|d| panic!("{d}"));
    let mut data = musclesim::model::Data::new(&model);
    let lengths = fixture("arm26_lengths.csv");
    let arms = fixture("arm26_moment_arms.csv");
    let names = model.coordinate_names();
    let (mut worst_l, mut worst_r): (f64, f64) = (0.0, 0.0);
    for (k, q) in postures("arm26").iter().enumerate() {
        let qv: Vec<f64> = names.iter().map(|n| q[*n]).collect();
        musclesim::model::fwd_position(&model, &qv, &mut data).unwrap();
        let key = k.to_string();
        let l = lengths
            .iter()
            .find(|r| r["posture"] == key && r["muscle"] == "BICshort")
            .unwrap();
        worst_l = worst_l.max((data.length(0) - f(l, "length_m")).abs());
        for r in arms
            .iter()
            .filter(|r| r["posture"] == key && r["muscle"] == "BICshort")
        {
            let j = names.iter().position(|n| *n == r["coordinate"]).unwrap();
            worst_r = worst_r.max((data.arm(0, j) - f(r, "opensim_m")).abs());
        }
    }
    assert!(worst_l < 1e-6, "length {worst_l:e} m");
    assert!(worst_r < 1e-5, "moment arm {worst_r:e} m");
}

#[test]
fn import_is_byte_deterministic() {
    let o = options(Selection::All, false);
    let a = import_model("arm26.osim", &o);
    let b = import_model("arm26.osim", &o);
    assert_eq!(a, b);
    let o = options(Selection::Side('r'), true);
    assert_eq!(
        import_model("gait2392_thelen2003muscle.osim", &o),
        import_model("gait2392_thelen2003muscle.osim", &o)
    );
}

#[test]
fn names_follow_opensim_coordinates_and_joints() {
    let a = import_model("arm26.osim", &options(Selection::All, false));
    // Coordinates name the URDF joints; a fixed joint keeps the OpenSim joint's name.
    for j in ["r_shoulder_elev", "r_elbow_flex", "offset"] {
        assert!(
            a.urdf.contains(&format!("<joint name=\"{j}\"")),
            "{j}:\n{}",
            a.urdf
        );
    }
    let g = import_model(
        "gait2392_thelen2003muscle.osim",
        &options(Selection::Side('r'), true),
    );
    assert!(g
        .urdf
        .contains("<joint name=\"knee_r_translation1\" type=\"prismatic\">"));
    assert!(g
        .muscles
        .contains("<coupling joint=\"knee_r_translation1\" coordinate=\"knee_angle_r\">"));
    assert!(!g.muscles.contains("name=\"glut_med1_l\""));
    assert!(g.muscles.contains("<muscle name=\"glut_med1_r\""));
    // The left leg is not needed by the right muscles.
    assert!(!g.urdf.contains("femur_l"));
}

#[test]
fn a_floating_base_is_refused_with_a_hint_naming_weld_base() {
    let path = root().join("tests/data/opensim_models/leg6dof9musc.osim");
    let text = std::fs::read_to_string(&path).unwrap();
    let osim = musclesim::osim::parse("leg6dof9musc.osim", &text).unwrap();
    let d = import(&osim, &options(Selection::All, false)).unwrap_err();
    let e = d.iter().next().unwrap();
    assert_eq!(e.code, "floating-base");
    assert!(
        e.hint.as_deref().unwrap_or("").contains("--weld-base"),
        "{e}"
    );
}

/// OpenSim's inertia order `Ixx Iyy Izz Ixy Ixz Iyz` lands on the named URDF attributes.
#[test]
fn inertia_order_is_not_swapped() {
    let text = std::fs::read_to_string(root().join("tests/data/osim_bad/bad_number.osim"))
        .unwrap()
        .replace("<mass>1.5kg</mass>", "<mass>1.5</mass>")
        .replace("0.01 0.002 0.01 0 0 0", "0.01 0.02 0.03 0.004 0.005 0.006");
    let osim = musclesim::osim::parse("arm1.osim", &text).unwrap_or_else(|d| panic!("{d}"));
    let a = import(&osim, &options(Selection::All, false)).unwrap();
    assert!(
        a.urdf.contains(
            "ixx=\"0.01\" iyy=\"0.02\" izz=\"0.03\" ixy=\"0.004\" ixz=\"0.005\" iyz=\"0.006\""
        ),
        "{}",
        a.urdf
    );
}

/// `code line column` of every diagnostic of importing `path` with no options.
fn diagnostics_of(path: &Path) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    let result = std::panic::catch_unwind(|| match musclesim::osim::parse(&name, &text) {
        Err(d) => d,
        Ok(o) => match import(&o, &options(Selection::All, false)) {
            Err(d) => d,
            Ok(_) => musclesim::diagnostics::Diagnostics::new(),
        },
    });
    let d = result.unwrap_or_else(|_| panic!("{name}: the importer panicked"));
    d.iter()
        .map(|x| {
            let pos = x
                .span
                .as_ref()
                .map(|s| format!("{} {}", s.line, s.column))
                .unwrap_or_else(|| "- -".into());
            (format!("{} {pos}", x.code), x.render(None, false))
        })
        .collect()
}

#[test]
fn bad_osim_files_give_the_expected_diagnostics() {
    let dir = root().join("tests/data/osim_bad");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "osim"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "{} files", files.len());
    let mut failures = String::new();
    for p in &files {
        let got = diagnostics_of(p);
        let expected = std::fs::read_to_string(p.with_extension("expected")).unwrap_or_default();
        let want: Vec<(String, String)> = expected
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
            .map(|l| {
                let parts: Vec<&str> = l.splitn(4, ' ').collect();
                (
                    parts[..3.min(parts.len())].join(" "),
                    parts.get(3).unwrap_or(&"").to_string(),
                )
            })
            .collect();
        let same = got.len() == want.len()
            && got
                .iter()
                .zip(&want)
                .all(|(g, w)| g.0 == w.0 && g.1.contains(&w.1));
        if !same {
            failures.push_str(&format!(
                "{}:\n  expected {want:?}\n  got      {got:?}\n",
                p.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{failures}");
}

#[test]
fn cli_import_writes_the_files_check_writes_nothing() {
    let out = std::env::temp_dir().join(format!("musclesim-import-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = run(&[
        "import",
        "tests/data/opensim_models/arm26.osim",
        "--check",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("| CustomJoint | `r_elbow` | exact |"));
    assert!(!out.exists());
    let o = run(&[
        "import",
        "tests/data/opensim_models/arm26.osim",
        "--muscles",
        "BICshort",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let muscles = std::fs::read_to_string(out.join("muscles.xml")).unwrap();
    assert!(muscles.contains("arm26.osim (sha256 e2224d0044eb393b05d64926c3fa1682c451a9adc7f510e5517ef9958d3d41b9), OpenSim file Version 40000"));
    let v = run(&[
        "validate",
        out.join("arm26.urdf").to_str().unwrap(),
        out.join("muscles.xml").to_str().unwrap(),
    ]);
    assert_eq!(v.status.code(), Some(0), "{}", text(&v));
    // A second import over its own files is allowed; JSON is the report's rows.
    let j = run(&[
        "import",
        "tests/data/opensim_models/arm26.osim",
        "--muscles",
        "BICshort",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(j.status.code(), Some(0), "{}", text(&j));
    let rows: serde_json::Value = serde_json::from_slice(&j.stdout).unwrap();
    assert!(rows
        .as_array()
        .unwrap()
        .iter()
        .any(|r| r["name"] == "TRIlong" && r["fate"] == "dropped"));
    let bad = run(&[
        "import",
        "tests/data/opensim_models/leg6dof9musc.osim",
        "--check",
    ]);
    assert_eq!(bad.status.code(), Some(1), "{}", text(&bad));
    assert!(
        text(&bad).contains("floating-base") && text(&bad).contains("--weld-base"),
        "{}",
        text(&bad)
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// Body poses of an imported model over the fixture's postures: coupled joints (the knee
/// translations, the patella) take their coupling's value, as the coupling loader will.
fn poses_match(osim: &str, model: &str, o: &ImportOptions) -> f64 {
    let imported = import_model(osim, o);
    // Poses do not depend on inertias; leg6dof9musc's toes_r (0, 0, 0.0009) is not physical.
    let robot = urdf_rs::read_from_string(&imported.urdf).unwrap();
    let balance = UrdfOptions {
        inertia: musclesim::dynamics::InertiaPolicy::Balance,
        ..UrdfOptions::default()
    };
    let tree = from_urdf(&robot, &balance).unwrap_or_else(|e| panic!("{e:?}"));
    let mut data = Data::new(&tree);
    let poses = fixture(&format!("{model}_body_poses.csv"));
    let mut worst: f64 = 0.0;
    for (k, posture) in postures(model).iter().enumerate() {
        let mut values = posture.clone();
        for (joint, coordinate, f) in &imported.couplings {
            values.insert(joint.clone(), f.eval(posture[coordinate]).value);
        }
        forward_kinematics(&tree, &mut data, &q_of(&tree, &values)).unwrap();
        for row in poses.iter().filter(|r| r["posture"] == k.to_string()) {
            let Some(b) = tree.body_index(&row["body"]) else {
                continue;
            };
            let pose = &data.world[b];
            for (i, c) in ["px", "py", "pz"].iter().enumerate() {
                worst = worst.max((pose.translation[i] - f(row, c)).abs());
            }
            for i in 0..3 {
                for j in 0..3 {
                    worst = worst.max((pose.rotation[(i, j)] - f(row, &format!("r{i}{j}"))).abs());
                }
            }
        }
    }
    worst
}

#[test]
fn gait2392_and_leg6dof9musc_body_poses_match_opensim_to_1e_9() {
    // gait2392 --side r --weld-base: the knee's SimmSpline translations are coupled joints.
    let w = poses_match(
        "gait2392_thelen2003muscle.osim",
        "gait2392",
        &options(Selection::Side('r'), true),
    );
    assert!(w < 1e-9, "gait2392: largest pose difference {w:e}");
    // leg6dof9musc --weld-base: the planar pelvis welded, the patella coupled to the knee.
    let w = poses_match(
        "leg6dof9musc.osim",
        "leg6dof9musc",
        &options(Selection::All, true),
    );
    assert!(w < 1e-9, "leg6dof9musc: largest pose difference {w:e}");
}
