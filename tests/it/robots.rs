//! Every URDF of example-robot-data 6.0.0 (tests/data/robots/erd-6.0.0/, copied byte for byte
//! by tools/import_robots.py) through the command line: each one loads; or is refused with the
//! `--balance-inertia` hint and loads with the flag; or is refused cleanly (exit 1, a positioned
//! diagnostic, no panic) for a reason musclesim does not model (floating or planar joints, no
//! links). The list below says which, so a change in either direction fails.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use musclesim::compile::{compile_urdf_with, TextSource};
use nalgebra::Vector3;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Expect {
    /// `musclesim dynamics FILE` exits 0.
    Loads,
    /// Refused with this many `bad-inertia` errors naming `--balance-inertia`; with the flag it
    /// exits 0 with as many `balanced-inertia` warnings.
    NeedsBalance(usize),
    /// Refused (exit 1) with this error code, with or without the flag.
    Refused(&'static str),
}
use Expect::*;

use crate::cli::text;

/// Measured on 6.0.0 with the rule of src/dynamics/inertia.rs. iCub (both files) has inertias
/// within round-off of physical (the head: mass 1.34 kg, principal moments ±2.4e-35 kg m²) and
/// loads; the rest that need the flag have placeholder or hand-written tensors far from
/// physical (ANYmal B, B1, Go1, HyQ: ixx = ixy = ... = 1e-6 on a 1e-6 kg link; Tiago's antennas,
/// PR2's, Romeo's, Allegro's and Alex's Psyonic finger links: triangle violations of 1-80 % of
/// the largest moment). ur3.urdf is an empty `<robot>` (its xacro expanded to nothing).
const EXPECTED: &[(&str, Expect)] = &[
    ("robots/a1_description/urdf/a1.urdf", Loads),
    ("robots/alex_description/urdf/alex_nub_hands.urdf", Loads),
    (
        "robots/alex_description/urdf/alex_psyonic_hands.urdf",
        NeedsBalance(4),
    ),
    ("robots/alex_description/urdf/alex_sake_hands.urdf", Loads),
    (
        "robots/alexander_description/urdf/alexander_v1.lowerBodyOnly.urdf",
        Loads,
    ),
    (
        "robots/allegro_hand_description/urdf/allegro_left_hand.urdf",
        NeedsBalance(4),
    ),
    (
        "robots/allegro_hand_description/urdf/allegro_right_hand.urdf",
        NeedsBalance(4),
    ),
    (
        "robots/anymal_b_simple_description/robots/anymal-kinova.urdf",
        NeedsBalance(1),
    ),
    (
        "robots/anymal_b_simple_description/robots/anymal.urdf",
        NeedsBalance(1),
    ),
    (
        "robots/anymal_c_simple_description/urdf/anymal.urdf",
        NeedsBalance(5),
    ),
    ("robots/asr_twodof_description/urdf/TwoDofs.urdf", Loads),
    ("robots/b1_description/urdf/b1-z1.urdf", NeedsBalance(1)),
    ("robots/b1_description/urdf/b1.urdf", NeedsBalance(1)),
    ("robots/baxter_description/urdf/baxter.urdf", Loads),
    ("robots/bolt_description/robots/bolt.urdf", Loads),
    (
        "robots/borinot_description/urdf/borinot_flying_arm_2.urdf",
        Loads,
    ),
    ("robots/centauro_description/urdf/centauro.urdf", Loads),
    (
        "robots/double_pendulum_description/urdf/double_pendulum.urdf",
        Loads,
    ),
    (
        "robots/double_pendulum_description/urdf/double_pendulum_continuous.urdf",
        Loads,
    ),
    (
        "robots/double_pendulum_description/urdf/double_pendulum_simple.urdf",
        Loads,
    ),
    (
        "robots/finger_edu_description/robots/finger_edu.urdf",
        Loads,
    ),
    ("robots/g1_description/urdf/g1_29dof_rev_1_0.urdf", Loads),
    (
        "robots/g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf",
        Loads,
    ),
    ("robots/go1_description/urdf/go1.urdf", NeedsBalance(1)),
    ("robots/go2_description/urdf/go2.urdf", Loads),
    (
        "robots/hector_description/robots/quadrotor_base.urdf",
        Loads,
    ),
    (
        "robots/hextilt_description/urdf/hextilt_flying_arm_5.urdf",
        Loads,
    ),
    ("robots/human_description/robots/human.urdf", Loads),
    (
        "robots/hyq_description/robots/hyq_no_sensors.urdf",
        NeedsBalance(5),
    ),
    ("robots/icub_description/robots/icub.urdf", Loads),
    ("robots/icub_description/robots/icub_reduced.urdf", Loads),
    ("robots/iris_description/robots/iris.urdf", Loads),
    ("robots/iris_description/robots/iris_simple.urdf", Loads),
    ("robots/kinova_description/robots/kinova.urdf", Loads),
    ("robots/laikago_description/urdf/laikago.urdf", Loads),
    ("robots/panda_description/urdf/panda.urdf", Loads),
    ("robots/panda_description/urdf/panda_collision.urdf", Loads),
    ("robots/pr2_description/urdf/pr2.urdf", NeedsBalance(2)),
    ("robots/quadruped_description/urdf/quadruped.urdf", Loads),
    ("robots/romeo_description/urdf/romeo.urdf", Loads),
    (
        "robots/romeo_description/urdf/romeo_laas_small.urdf",
        NeedsBalance(5),
    ),
    (
        "robots/romeo_description/urdf/romeo_small.urdf",
        NeedsBalance(2),
    ),
    (
        "robots/simple_humanoid_description/urdf/simple_humanoid.urdf",
        Loads,
    ),
    (
        "robots/simple_humanoid_description/urdf/simple_humanoid_classical.urdf",
        Loads,
    ),
    ("robots/so_arm_description/urdf/so100.urdf", Loads),
    ("robots/so_arm_description/urdf/so101.urdf", Loads),
    ("robots/solo_description/robots/solo.urdf", Loads),
    ("robots/solo_description/robots/solo12.urdf", Loads),
    ("robots/talos_data/robots/talos_full_v2.urdf", Loads),
    ("robots/talos_data/robots/talos_full_v2_box.urdf", Loads),
    ("robots/talos_data/robots/talos_left_arm.urdf", Loads),
    ("robots/talos_data/robots/talos_reduced.urdf", Loads),
    ("robots/talos_data/robots/talos_reduced_box.urdf", Loads),
    (
        "robots/talos_data/robots/talos_reduced_corrected.urdf",
        Loads,
    ),
    (
        "robots/tiago_description/robots/tiago.urdf",
        NeedsBalance(2),
    ),
    (
        "robots/tiago_description/robots/tiago_dual.urdf",
        NeedsBalance(2),
    ),
    (
        "robots/tiago_description/robots/tiago_no_hand.urdf",
        NeedsBalance(2),
    ),
    ("robots/tiago_pro_description/robots/tiago_pro.urdf", Loads),
    (
        "robots/ur_description/urdf/ur10_joint_limited_robot.urdf",
        Loads,
    ),
    ("robots/ur_description/urdf/ur10_robot.urdf", Loads),
    ("robots/ur_description/urdf/ur3.urdf", Refused("no-links")),
    ("robots/ur_description/urdf/ur3_gripper.urdf", Loads),
    (
        "robots/ur_description/urdf/ur3_joint_limited_robot.urdf",
        Loads,
    ),
    ("robots/ur_description/urdf/ur3_robot.urdf", Loads),
    ("robots/ur_description/urdf/ur5_gripper.urdf", Loads),
    (
        "robots/ur_description/urdf/ur5_joint_limited_robot.urdf",
        Loads,
    ),
    ("robots/ur_description/urdf/ur5_robot.urdf", Loads),
    ("robots/xarm_description/urdf/xarm7.urdf", Loads),
    ("robots/z1_description/urdf/z1.urdf", Loads),
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn corpus() -> PathBuf {
    root().join("tests/data/robots/erd-6.0.0")
}

fn urdfs(dir: &Path, out: &mut Vec<String>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            urdfs(&p, out);
        } else if p.extension().is_some_and(|e| e == "urdf") {
            let rel = p.strip_prefix(corpus()).expect("under the corpus");
            out.push(rel.to_string_lossy().replace('\\', "/"));
        }
    }
}

fn musclesim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_musclesim"))
        .args(args)
        .current_dir(corpus())
        .output()
        .expect("musclesim runs")
}

/// Diagnostic lines `file:line:column: code: ...` with this code.
fn count(out: &str, code: &str) -> usize {
    let tag = format!(": {code}: ");
    out.lines().filter(|l| l.contains(&tag)).count()
}

#[test]
fn the_expectation_list_names_every_urdf_of_the_corpus() {
    let mut found = Vec::new();
    urdfs(&corpus(), &mut found);
    let listed: Vec<String> = EXPECTED.iter().map(|(p, _)| p.to_string()).collect();
    assert_eq!(found, listed);
    assert_eq!(found.len(), 69);
}

#[test]
fn every_robot_loads_needs_the_flag_or_is_refused_cleanly() {
    let mut failures = String::new();
    for &(path, expect) in EXPECTED {
        let plain = musclesim(&["dynamics", path]);
        let out = text(&plain);
        let code = plain.status.code();
        if out.contains("panicked") || code.is_none() {
            failures.push_str(&format!("{path}: crashed ({code:?}):\n{out}\n"));
            continue;
        }
        match expect {
            Loads => {
                if code != Some(0) || count(&out, "bad-inertia") > 0 {
                    failures.push_str(&format!("{path}: expected to load, got {code:?}:\n{out}\n"));
                }
            }
            NeedsBalance(n) => {
                let hinted = out.contains("--balance-inertia");
                if code != Some(1) || count(&out, "bad-inertia") != n || !hinted {
                    failures.push_str(&format!(
                        "{path}: expected exit 1 with {n} bad-inertia errors and the hint, got \
                         {code:?}:\n{out}\n"
                    ));
                }
                let balanced = musclesim(&["dynamics", "--balance-inertia", path]);
                let bout = text(&balanced);
                if balanced.status.code() != Some(0) || count(&bout, "balanced-inertia") != n {
                    failures.push_str(&format!(
                        "{path}: expected exit 0 with {n} balanced-inertia warnings with the flag, \
                         got {:?}:\n{bout}\n",
                        balanced.status.code()
                    ));
                }
            }
            Refused(c) => {
                let again = musclesim(&["dynamics", "--balance-inertia", path]);
                if code != Some(1) || count(&out, c) == 0 || again.status.code() != Some(1) {
                    failures.push_str(&format!(
                        "{path}: expected refusal `{c}`, got {code:?}:\n{out}\n"
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures}");
}

#[test]
fn every_robot_loads_in_under_a_second() {
    // In process, the slowest first: reading, the text pass, urdf-rs, the tree.
    let mut times: Vec<(Duration, &str)> = Vec::new();
    for &(path, expect) in EXPECTED {
        let text = std::fs::read_to_string(corpus().join(path)).expect("read");
        let src = TextSource {
            name: path.to_string(),
            text,
        };
        let start = Instant::now();
        let result = compile_urdf_with(&src, Vector3::new(0.0, 0.0, -9.81), true);
        times.push((start.elapsed(), path));
        assert_eq!(result.is_ok(), !matches!(expect, Refused(_)), "{path}");
    }
    times.sort();
    let (slowest, path) = times[times.len() - 1];
    assert!(slowest < Duration::from_secs(1), "{path}: {slowest:?}");
}

#[test]
fn validate_takes_the_flag_and_the_muscle_file_setting() {
    // PR2's two 1e-3 + 1e-3 < 1e-2 links, through `validate` with a muscle file without muscles.
    let dir = std::env::temp_dir().join(format!("musclesim-robots-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let urdf = corpus().join("robots/pr2_description/urdf/pr2.urdf");
    let write = |name: &str, attr: &str| {
        let p = dir.join(name);
        std::fs::write(
            &p,
            format!(
                "<musclesim-model format=\"1\" urdf=\"{}\"{attr}/>\n",
                urdf.display()
            ),
        )
        .expect("write");
        p
    };
    let plain = write("plain.xml", "");
    let on = write("on.xml", " balance_inertia=\"true\"");
    let off = write("off.xml", " balance_inertia=\"false\"");
    let bad = write("bad.xml", " balance_inertia=\"yes\"");
    let u = urdf.to_string_lossy().to_string();
    let v = |m: &Path, flag: bool| {
        let mut args = vec!["validate", u.as_str(), m.to_str().expect("utf-8 path")];
        if flag {
            args.push("--balance-inertia");
        }
        musclesim(&args)
    };
    let o = v(&plain, false);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert_eq!(count(&text(&o), "bad-inertia"), 2, "{}", text(&o));
    let o = v(&plain, true);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(count(&text(&o), "balanced-inertia"), 2, "{}", text(&o));
    let o = v(&on, false);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(count(&text(&o), "balanced-inertia"), 2, "{}", text(&o));
    let o = v(&off, false);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let o = v(&bad, false);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert_eq!(count(&text(&o), "bad-value"), 1, "{}", text(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_large_violation_is_refused_at_the_inertia_tag_with_the_hint() {
    let path = root().join("tests/data/urdf_bad/inertia_beyond_round_off.urdf");
    let src = TextSource {
        name: "inertia_beyond_round_off.urdf".into(),
        text: std::fs::read_to_string(&path).expect("read"),
    };
    let Err(d) = compile_urdf_with(&src, Vector3::zeros(), false) else {
        panic!("accepted")
    };
    let e = d.errors().next().expect("an error");
    let span = e.span.as_ref().expect("positioned");
    assert_eq!((e.code, span.line, span.column), ("bad-inertia", 10, 7));
    assert!(e.message.contains("by 1.000e-8 kg m²"), "{}", e.message);
    assert!(e
        .hint
        .as_deref()
        .is_some_and(|h| h.contains("--balance-inertia")));
    let (_, w) = compile_urdf_with(&src, Vector3::zeros(), true).expect("balanced");
    let b: Vec<_> = w.iter().filter(|x| x.code == "balanced-inertia").collect();
    assert_eq!(b.len(), 1);
    // delta = 1e-8 spread over three moments: |change| = 1e-8/sqrt(3) of |I| = 2.449e-3.
    assert!(
        b[0].message.contains("|dI|/|I| = 2.357e-6"),
        "{}",
        b[0].message
    );
}
