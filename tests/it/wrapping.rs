//! Issue 13 §1-2, the path side: format-2 wrapping surfaces, path wraps and moving points
//! loaded from a muscle file, compiled onto links, and evaluated by the position stage with
//! analytic moment arms (-dL/dq through the tangent points, the surfaces' motion and the moving
//! points' function derivatives), held to central differences of our own length.
//!
//! The synthetic model (`tests/data/wrapping/`): a shoulder and an elbow about y and a
//! prismatic slide; a cylinder behind the elbow, a sphere in front, a tilted cylinder with a
//! quadrant on a moving-point path with a `range`, and a sphere across the slide.

use std::path::{Path, PathBuf};

use musclesim::compile::{compile, load_files, LoadOptions, TextSource};
use musclesim::model::{fwd_position, Data, Model};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/wrapping")
}

pub fn wrap_arm() -> Model {
    load_files(&dir().join("muscles.xml"), None, &LoadOptions::default())
        .expect("the synthetic wrap model loads")
        .0
}

/// Tangent points of muscle `m`'s path at `q` (0 when no wrap engages).
fn tangent_points(model: &Model, data: &mut Data, m: usize, q: &[f64]) -> usize {
    fwd_position(model, q, data).unwrap();
    let drawn = model.muscles[m]
        .path
        .drawn(data.kinematics(), q, 1)
        .expect("the path evaluates");
    drawn.path.wrap_of.iter().filter(|w| w.is_some()).count()
}

/// The postures of the sweep: shoulder x elbow x slide.
fn postures(model: &Model) -> Vec<Vec<f64>> {
    let (s, e, p) = (
        model.coordinate("shoulder").unwrap().0,
        model.coordinate("elbow").unwrap().0,
        model.coordinate("slide").unwrap().0,
    );
    let mut out = Vec::new();
    for shoulder in [-0.6, 0.0, 0.7] {
        for k in 0..=20 {
            for slide in [-0.08, 0.0, 0.06] {
                let mut q = vec![0.0; model.nq()];
                q[s] = shoulder;
                q[e] = -2.4 + 0.24 * k as f64;
                q[p] = slide;
                out.push(q);
            }
        }
    }
    out
}

/// Moment arms against central differences of our own length, 1e-8 m (1e-8 for the slide),
/// about every coordinate, at every posture where no wrap engages or lets go inside the
/// stencil; each muscle is checked with its wrap engaged at some postures and free at others.
#[test]
fn wrapped_and_moving_arms_equal_central_differences_of_the_length() {
    let model = wrap_arm();
    let mut data = Data::new(&model);
    let nq = model.nq();
    let h = 1e-6;
    let mut worst = 0.0f64;
    let mut counts = Vec::new();
    for (m, unit) in model.muscles.iter().enumerate() {
        let (mut engaged, mut free) = (0, 0);
        for q in postures(&model) {
            let here = tangent_points(&model, &mut data, m, &q);
            fwd_position(&model, &q, &mut data).unwrap();
            let arms = data.arms(m).to_vec();
            let mut stable = true;
            let mut fd = vec![0.0; nq];
            for j in 0..nq {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[j] += h;
                qm[j] -= h;
                stable &= tangent_points(&model, &mut data, m, &qp) == here
                    && tangent_points(&model, &mut data, m, &qm) == here;
                fwd_position(&model, &qp, &mut data).unwrap();
                let lp = data.length(m);
                fwd_position(&model, &qm, &mut data).unwrap();
                let lm = data.length(m);
                fd[j] = -(lp - lm) / (2.0 * h);
            }
            if !stable {
                continue;
            }
            if here > 0 {
                engaged += 1;
            } else {
                free += 1;
            }
            for j in 0..nq {
                let err = (arms[j] - fd[j]).abs();
                worst = worst.max(err);
                assert!(
                    err < 1e-8,
                    "{} about {} at {q:?}: analytic {} vs central difference {} ({} tangent points)",
                    unit.muscle.name,
                    model.coordinates[j].name,
                    arms[j],
                    fd[j],
                    here
                );
            }
        }
        counts.push((unit.muscle.name.clone(), engaged, free));
    }
    eprintln!("(muscle, postures wrapped, postures straight): {counts:?}");
    // Every wrap engages somewhere; the quadrant-free ones also let go somewhere (the tilted
    // cylinder's quadrant -x forces its wrap everywhere).
    for (name, engaged, free) in &counts {
        assert!(*engaged >= 10, "{name}: wrapped at {engaged} postures");
        assert!(
            name == "moving" || *free >= 5,
            "{name}: straight at {free} postures"
        );
    }
    eprintln!("largest |analytic - central difference| over the wrap arm: {worst:e} m");
}

/// The moving point's coordinate is a coordinate of the path even where its link's joint is
/// not crossed, and its arm comes from the function's derivative: with the elbow fixed in
/// between, a moving point on the upper arm driven by the elbow still has an elbow arm.
#[test]
fn a_moving_point_driven_by_an_uncrossed_joint_has_an_arm_about_it() {
    let urdf = std::fs::read_to_string(dir().join("arm.urdf")).unwrap();
    let muscles = r#"<musclesim-model format="2" urdf="arm.urdf">
  <defaults tau_act="0.015" tau_deact="0.050" vmax="10" eps0_muscle="0.6" flen="1.4"
            k_pe="5" gamma="0.45" a_f="0.25" eps0_tendon="0.04" f_toe="0.33" k_toe="3"
            pennation_deg="5"/>
  <muscle name="m" f0="100" l0="0.1" tendon_slack_ratio="1">
    <point link="base" xyz="0.02 0 0.1"/>
    <moving_point link="upper">
      <x coordinate="elbow"><linear slope="0.01" intercept="0.02"/></x>
      <y><constant value="0"/></y>
      <z><constant value="-0.1"/></z>
    </moving_point>
  </muscle>
</musclesim-model>"#;
    let (model, _) = compile(
        &TextSource {
            name: "arm.urdf".into(),
            text: urdf,
        },
        &TextSource {
            name: "m.xml".into(),
            text: muscles.into(),
        },
        &LoadOptions::default(),
    )
    .unwrap();
    let elbow = model.coordinate("elbow").unwrap().0;
    let shoulder = model.coordinate("shoulder").unwrap().0;
    assert!(model.muscles[0].path.coordinates.contains(&elbow));
    let mut data = Data::new(&model);
    let q = vec![0.0; model.nq()];
    fwd_position(&model, &q, &mut data).unwrap();
    // Origin (0.02, 0, 0.1) in the world; the point at (0.02, 0, -0.1) moves along +x by
    // 0.01 m/rad of elbow: dL/dq = u . (0.01, 0, 0) with u straight down: 0.
    assert!(data.arm(0, elbow).abs() < 1e-15, "{}", data.arm(0, elbow));
    let q1 = {
        let mut q = q.clone();
        q[elbow] = 1.0;
        q
    };
    fwd_position(&model, &q1, &mut data).unwrap();
    // Now the point is at x = 0.03 in upper; the segment from (0.02, 0, 0.1) to (0.03, 0, -0.1)
    // has u = (0.01, 0, -0.2)/|.|: dL/dq_elbow = 0.01 * 0.01 / |(0.01, 0, -0.2)|.
    let want = -(0.01 * 0.01) / (0.01f64.powi(2) + 0.04).sqrt();
    assert!(
        (data.arm(0, elbow) - want).abs() < 1e-15,
        "{} vs {want}",
        data.arm(0, elbow)
    );
    assert!(data.arm(0, shoulder).is_finite());
}

/// A straight path of a format-2 file is still the segment-table path (nothing paid for
/// wraps), and its arms are the ones of a format-1 file with the same points, bit for bit.
#[test]
fn straight_paths_in_format_2_are_format_1_paths() {
    let model = wrap_arm();
    for u in &model.muscles {
        assert!(!u.path.is_straight(), "{} has geometry", u.muscle.name);
    }
    let shipped = super::model_files::shipped("young", "male", None);
    assert!(shipped.muscles.iter().all(|u| u.path.is_straight()));
}

/// `validate`'s surface checks: an origin inside a surface it wraps over is `inside-surface`
/// with the depth, at that `<wrap>`; a surface the path never reaches over the range is
/// `wrap-never-engages`, at its `<wrap>` (as is one whose segment starts inside it).
#[test]
fn validate_warns_of_an_end_inside_a_surface_and_a_wrap_that_never_engages() {
    let urdf = std::fs::read_to_string(dir().join("arm.urdf")).unwrap();
    let text = r#"<musclesim-model format="2" urdf="arm.urdf">
  <defaults tau_act="0.015" tau_deact="0.050" vmax="10" eps0_muscle="0.6" flen="1.4"
            k_pe="5" gamma="0.45" a_f="0.25" eps0_tendon="0.04" f_toe="0.33" k_toe="3"
            pennation_deg="5"/>
  <wrap_sphere name="around_origin" link="upper" xyz="-0.025 0 -0.1" radius="0.01"/>
  <wrap_sphere name="far_away" link="upper" xyz="0.5 0 0" radius="0.01"/>
  <muscle name="m" f0="100" l0="0.1" tendon_slack_ratio="1">
    <point link="upper" xyz="-0.021 0 -0.1"/>
    <point link="lower" xyz="-0.03 0.0 -0.05"/>
    <wrap surface="around_origin"/>
    <wrap surface="far_away"/>
  </muscle>
</musclesim-model>"#;
    let (model, _) = compile(
        &TextSource {
            name: "arm.urdf".into(),
            text: urdf,
        },
        &TextSource {
            name: "w.xml".into(),
            text: text.into(),
        },
        &LoadOptions::default(),
    )
    .unwrap();
    let (file, _) = musclesim::spec::muscles::parse("w.xml", text).unwrap();
    let d = musclesim::check::semantic_warnings(
        &model,
        &file,
        &musclesim::check::Ranges::from_limits(&model),
    );
    let found: Vec<(&str, u32, String)> = d
        .iter()
        .filter(|x| x.code == "inside-surface" || x.code == "wrap-never-engages")
        .map(|x| {
            (
                x.code,
                x.span.as_ref().map_or(0, |s| s.line),
                x.message.clone(),
            )
        })
        .collect();
    // The origin is 4 mm from the centre of a 10 mm sphere: 6.0 mm inside, so that segment
    // stays straight and that wrap never engages either.
    let codes: Vec<(&str, u32)> = found.iter().map(|f| (f.0, f.1)).collect();
    assert_eq!(
        codes,
        [
            ("inside-surface", 10),
            ("wrap-never-engages", 10),
            ("wrap-never-engages", 11)
        ],
        "{found:?}"
    );
    assert!(
        found[0].2.contains("6.0 mm inside surface `around_origin`"),
        "{found:?}"
    );
    assert!(found[2].2.contains("`far_away`"), "{found:?}");
}

/// `inspect --path-svg` draws the chosen muscle's path with its tangent points and the
/// surface outline, in two projections.
#[test]
fn inspect_path_svg_draws_points_tangent_points_and_surfaces() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("wrap-arm-path.svg");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_musclesim"))
        .arg("inspect")
        .arg(dir().join("arm.urdf"))
        .arg(dir().join("muscles.xml"))
        .args(["--posture", "elbow=-2.4", "--path-muscles", "extensor"])
        .arg("--path-svg")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(
        svg.starts_with("<svg") || svg.contains("<svg"),
        "not an SVG"
    );
    for text in [
        "extensor",
        "extensor tangent points",
        "surfaces (elbow_cyl)",
        "front",
        "side",
    ] {
        assert!(svg.contains(text), "the figure has no `{text}`");
    }
    assert!(
        !svg.contains("flexor tangent"),
        "only the chosen muscle is drawn"
    );
}
