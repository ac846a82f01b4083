//! `musclesim export` (issue 14): the round trip `import(export(M, S))` compiles to the model M
//! for subject S (every parameter and setting to 1e-12 relative; body masses, centres and
//! inertias, gravity; every muscle's length and moment arms and every body's pose over a
//! posture grid to 1e-12 m), compared by body, coordinate and muscle name, for
//! models/thelen2003 (default variant, `--variant opensim`, an old female), arm26 in our
//! formats (cylinder wraps) and gait2392's right leg imported with `--weld-base` (couplings,
//! conditional and moving points); the refusals and warnings of what Thelen2003Muscle cannot
//! hold; musclesim's own lengths and moment arms against OpenSim 4.6 on the exported ankle
//! (tests/data/opensim/export/, tools/opensim_export_fixtures.py); the CLI's output rule and
//! byte determinism.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use musclesim::compile::{compile, compile_spec, LoadOptions, TextSource};
use musclesim::export::export_spec;
use musclesim::import::{import, ImportOptions, Provenance, Selection};
use musclesim::model::{fwd_position, Data, Model};
use musclesim::spec::ModelSpec;
use musclesim::subject::SubjectRequest;

use super::cli::{run, text};
use super::import::csv_rows;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn source(path: &Path) -> TextSource {
    TextSource {
        name: path.file_name().unwrap().to_string_lossy().to_string(),
        text: std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    }
}

fn spec_of(urdf: &Path, muscles: &Path) -> ModelSpec {
    ModelSpec::parse(source(urdf), source(muscles)).unwrap_or_else(|d| panic!("{d}"))
}

fn ankle() -> ModelSpec {
    let d = root().join("models/thelen2003");
    spec_of(&d.join("ankle.urdf"), &d.join("muscles.xml"))
}

fn variant(v: &str) -> LoadOptions {
    LoadOptions {
        variant: Some(v.into()),
        ..Default::default()
    }
}

/// The model of `spec` for `opts`, and the model its exported `.osim` imports into.
fn round_trip(spec: &ModelSpec, opts: &LoadOptions) -> (Model, Model, String) {
    let (original, _) = compile_spec(spec, opts).unwrap_or_else(|d| panic!("{d}"));
    let exported = export_spec(spec, opts).unwrap_or_else(|d| panic!("{d}"));
    let back = import_text(&exported.text);
    (original, back, exported.text)
}

fn import_text(osim_text: &str) -> Model {
    let osim = musclesim::osim::parse("exported.osim", osim_text).unwrap_or_else(|d| panic!("{d}"));
    let imported = import(
        &osim,
        &ImportOptions {
            selection: Selection::All,
            locks: Vec::new(),
            weld_base: false,
            provenance: Provenance {
                file_name: "exported.osim".into(),
                sha256: "0".into(),
                musclesim_version: "test".into(),
            },
        },
    )
    .unwrap_or_else(|d| panic!("{d}"));
    let (m, _) = compile(
        &TextSource {
            name: imported.urdf_name.clone(),
            text: imported.urdf.clone(),
        },
        &TextSource {
            name: "muscles.xml".into(),
            text: imported.muscles.clone(),
        },
        &LoadOptions::default(),
    )
    .unwrap_or_else(|d| panic!("{d}"));
    m
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

/// Every parameter and setting of every muscle, by name (relative difference).
fn worst_parameter(a: &Model, b: &Model) -> f64 {
    assert_eq!(a.muscles.len(), b.muscles.len());
    let mut worst: f64 = 0.0;
    for u in &a.muscles {
        let m = &u.muscle;
        let v = &b.muscles[b.muscle(&m.name).unwrap_or_else(|| panic!("{}", m.name)).0].muscle;
        let (p, q) = (m.params(), v.params());
        for (x, y) in [
            (p.f0, q.f0),
            (p.l0, q.l0),
            (p.tendon_slack, q.tendon_slack),
            (p.pennation, q.pennation),
            (p.vmax, q.vmax),
            (p.tau_act, q.tau_act),
            (p.tau_deact, q.tau_deact),
            (p.eps0_muscle, q.eps0_muscle),
            (p.flen, q.flen),
            (p.k_pe, q.k_pe),
            (p.gamma, q.gamma),
            (p.a_f, q.a_f),
            (p.eps0_tendon, q.eps0_tendon),
            (p.f_toe, q.f_toe),
            (p.k_toe, q.k_toe),
        ] {
            worst = worst.max(rel(x, y));
        }
        let (s, t) = (m.settings(), v.settings());
        assert_eq!(s.pennation_model, t.pennation_model, "{}", m.name);
        assert_eq!(s.tendon_model, t.tendon_model, "{}", m.name);
        assert_eq!(
            s.passive_force_below_optimal, t.passive_force_below_optimal,
            "{}",
            m.name
        );
        for (x, y) in [
            (s.minimum_activation, t.minimum_activation),
            (s.fv_extrapolation_threshold, t.fv_extrapolation_threshold),
            (s.fv_activation_floor, t.fv_activation_floor),
            (s.minimum_fiber_length_ratio, t.minimum_fiber_length_ratio),
            (s.maximum_pennation, t.maximum_pennation),
            // The activation a run starts from: export writes the floored value as OpenSim's
            // default_activation (OpenSim integrates from the value as written).
            (s.starting_activation(), t.starting_activation()),
            (s.equilibrium_tolerance, t.equilibrium_tolerance),
        ] {
            // Zero stays zero exactly (minimum_activation 0 of the default variant).
            worst = worst.max(if x == 0.0 && y == 0.0 { 0.0 } else { rel(x, y) });
        }
    }
    worst
}

/// Masses, mass centres and inertias of every body of `a`, by name, and gravity (absolute,
/// kg, m, kg m^2, m/s^2).
fn worst_body(a: &Model, b: &Model) -> f64 {
    let mut worst = (a.gravity - b.gravity).norm();
    for x in a.tree.bodies() {
        let y = &b.tree.bodies()[b.body(&x.name).unwrap_or_else(|| panic!("{}", x.name))];
        worst = worst
            .max((x.mass - y.mass).abs())
            .max((x.com - y.com).norm())
            .max((x.inertia_com - y.inertia_com).abs().max());
    }
    worst
}

/// Coordinates by name: same kind and limits (relative).
fn worst_coordinate(a: &Model, b: &Model) -> f64 {
    assert_eq!(a.coordinates.len(), b.coordinates.len());
    let mut worst: f64 = 0.0;
    for c in &a.coordinates {
        let d = &b.coordinates[b
            .coordinate(&c.name)
            .unwrap_or_else(|| panic!("{}", c.name))
            .0];
        assert_eq!(c.revolute, d.revolute, "{}", c.name);
        let (x, y) = (c.limits.unwrap(), d.limits.unwrap());
        worst = worst.max(rel(x.0, y.0)).max(rel(x.1, y.1));
    }
    worst
}

/// Postures of a Kronecker sequence inside the coordinates' limits (frac((k + 1) sqrt(p_i))).
fn postures(a: &Model, n: usize) -> Vec<Vec<f64>> {
    const PRIMES: [f64; 12] = [2., 3., 5., 7., 11., 13., 17., 19., 23., 29., 31., 37.];
    (0..n)
        .map(|k| {
            a.coordinates
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    let (lo, hi) = c.limits.unwrap();
                    let t = ((k + 1) as f64 * PRIMES[i % 12].sqrt()).fract();
                    lo + (hi - lo) * t
                })
                .collect()
        })
        .collect()
}

/// Over the postures: the largest |length difference|, |moment-arm difference| (m) and body
/// origin distance (m), by muscle, coordinate and body name.
fn worst_geometry(a: &Model, b: &Model, grid: &[Vec<f64>]) -> (f64, f64, f64) {
    let (mut da, mut db) = (Data::new(a), Data::new(b));
    let to_b: Vec<usize> = a
        .coordinates
        .iter()
        .map(|c| b.coordinate(&c.name).unwrap().0)
        .collect();
    let (mut wl, mut wr, mut wp): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for q in grid {
        let mut qb = vec![0.0; b.nq()];
        for (i, &j) in to_b.iter().enumerate() {
            qb[j] = q[i];
        }
        fwd_position(a, q, &mut da).unwrap();
        fwd_position(b, &qb, &mut db).unwrap();
        for (i, u) in a.muscles.iter().enumerate() {
            let k = b.muscle(&u.muscle.name).unwrap().0;
            wl = wl.max((da.length(i) - db.length(k)).abs());
            for (c, &j) in to_b.iter().enumerate() {
                wr = wr.max((da.arm(i, c) - db.arm(k, j)).abs());
            }
        }
        let (pa, pb) = (&da.kinematics().world_pose, &db.kinematics().world_pose);
        for (i, x) in a.tree.bodies().iter().enumerate() {
            let k = b.body(&x.name).unwrap();
            let d = pa[i].translation.vector - pb[k].translation.vector;
            let r = (pa[i].rotation.to_rotation_matrix().matrix()
                - pb[k].rotation.to_rotation_matrix().matrix())
            .abs()
            .max();
            wp = wp.max(d.norm()).max(r);
        }
    }
    (wl, wr, wp)
}

fn assert_same(spec: &ModelSpec, opts: &LoadOptions, n: usize, what: &str) -> String {
    let (a, b, text) = round_trip(spec, opts);
    let p = worst_parameter(&a, &b);
    let body = worst_body(&a, &b);
    let c = worst_coordinate(&a, &b);
    let (l, r, pose) = worst_geometry(&a, &b, &postures(&a, n));
    eprintln!(
        "{what}: parameters {p:e} rel, bodies {body:e}, limits {c:e} rel, lengths {l:e} m, \
         moment arms {r:e} m, poses {pose:e} over {n} postures"
    );
    assert!(p <= 1e-12, "{what}: parameter {p:e}");
    assert!(body <= 1e-12, "{what}: body {body:e}");
    assert!(c <= 1e-12, "{what}: limits {c:e}");
    assert!(l <= 1e-12, "{what}: length {l:e} m");
    assert!(r <= 1e-12, "{what}: moment arm {r:e} m");
    assert!(pose <= 1e-12, "{what}: pose {pose:e}");
    text
}

#[test]
fn thelen2003_round_trips_default_opensim_and_old_female() {
    let spec = ankle();
    assert_same(&spec, &LoadOptions::default(), 400, "thelen2003 default");
    assert_same(&spec, &variant("opensim"), 400, "thelen2003 opensim");
    let old_female = LoadOptions {
        subject: SubjectRequest::new("old", "female"),
        ..variant("opensim")
    };
    let text = assert_same(&spec, &old_female, 400, "thelen2003 old female");
    assert!(text.contains("old female"), "the subject is named");
    assert!(text.contains("Subject rules (age, sex, height, mass) are not carried"));
    assert!(text.contains("Variants are not carried"));
}

#[test]
fn arm26_with_cylinders_round_trips() {
    let d = root().join("tests/data/opensim_models/arm26");
    let spec = spec_of(&d.join("arm26.urdf"), &d.join("muscles_cylinders.xml"));
    let (a, _, _) = round_trip(&spec, &LoadOptions::default());
    assert!(a.muscles.iter().any(|u| !u.path.wraps.is_empty()));
    assert_same(&spec, &LoadOptions::default(), 300, "arm26 cylinders");
}

#[test]
fn imported_gait2392_leg_round_trips_with_couplings_and_moving_points() {
    let spec = imported_gait2392_leg("round-trip");
    let (a, _, _) = round_trip(&spec, &LoadOptions::default());
    assert!(
        !a.couplings.is_empty(),
        "the knee translations are couplings"
    );
    assert!(a
        .muscles
        .iter()
        .any(|u| u.path.points.iter().any(|p| p.moving.is_some())));
    assert!(a
        .muscles
        .iter()
        .any(|u| u.path.points.iter().any(|p| p.condition.is_some())));
    assert_same(&spec, &LoadOptions::default(), 300, "gait2392 leg");
}

/// gait2392's right leg as `musclesim import --side r --weld-base` writes it (the command line,
/// into a temporary folder named by `tag`, removed again), parsed.
fn imported_gait2392_leg(tag: &str) -> ModelSpec {
    let dir = std::env::temp_dir().join(format!("musclesim-export-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = run(&[
        "import",
        "tests/data/opensim_models/gait2392_thelen2003muscle.osim",
        "--side",
        "r",
        "--weld-base",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let spec = spec_of(&dir.join("3DGaitModel2392.urdf"), &dir.join("muscles.xml"));
    let _ = std::fs::remove_dir_all(&dir);
    spec
}

#[test]
fn export_is_byte_deterministic() {
    let spec = ankle();
    let a = export_spec(&spec, &variant("opensim")).unwrap();
    let b = export_spec(&ankle(), &variant("opensim")).unwrap();
    assert_eq!(a.text, b.text);
    assert!(
        !a.text.contains(&*root().to_string_lossy()),
        "no absolute path"
    );
}

#[test]
fn fixed_pennation_and_printed_passive_force_are_refused_with_a_set_hint() {
    let spec = ankle();
    let e = export_spec(&spec, &variant("literal")).unwrap_err();
    let d: Vec<_> = e.iter().filter(|d| d.code == "not-representable").collect();
    assert_eq!(d.len(), 4, "one per muscle: {e}");
    assert!(d[0].message.contains("pennation_model"), "{}", d[0].message);
    assert!(d[0]
        .hint
        .as_deref()
        .unwrap()
        .contains("--set pennation_model=constant_thickness"));
    // Positioned where the refused value was given: the literal variant's <set> (line 92 of
    // models/thelen2003/muscles.xml), each muscle's refusal at that one element.
    let line = spec
        .muscles
        .source
        .text
        .lines()
        .position(|l| l.contains(r#"<set name="pennation_model" value="fixed_angle"/>"#))
        .unwrap()
        + 1;
    for x in &d {
        let span = x.span.as_ref().unwrap_or_else(|| panic!("positioned: {x}"));
        assert_eq!(span.line as usize, line, "{x}");
        assert!(
            x.message.contains("given by variant `literal`"),
            "{}",
            x.message
        );
    }
    let o = LoadOptions::default()
        .with_sets(&["passive_force_below_optimal=as_printed".into()])
        .unwrap();
    let e = export_spec(&spec, &o).unwrap_err();
    let x = e
        .iter()
        .find(|d| {
            d.code == "not-representable" && d.message.contains("passive_force_below_optimal")
        })
        .unwrap_or_else(|| panic!("{e}"));
    // The command line has no position; the message names the flag.
    assert!(x.span.is_none());
    assert!(
        x.message
            .contains("given by --set passive_force_below_optimal"),
        "{}",
        x.message
    );
    let o = LoadOptions::default()
        .with_sets(&["k_toe=2.5".into()])
        .unwrap();
    let e = export_spec(&spec, &o).unwrap_err();
    assert!(e
        .iter()
        .any(|d| d.code == "not-representable" && d.message.contains("k_toe")));
}

#[test]
fn regularisations_without_a_property_are_warned_and_written_without() {
    let spec = ankle();
    let o = variant("opensim")
        .with_sets(&["fv_activation_floor=0.01".into()])
        .unwrap();
    let e = export_spec(&spec, &o).unwrap();
    let w: Vec<_> = e
        .warnings
        .iter()
        .filter(|d| d.code == "not-exported")
        .collect();
    assert_eq!(w.len(), 4, "one per muscle");
    assert!(w[0].message.contains("fv_activation_floor"));
    // Read back, the floor is the importer's 0.001.
    let back = import_text(&e.text);
    assert_eq!(back.muscles[0].muscle.settings().fv_activation_floor, 0.001);
    // The default variant's minimum activation 0 is written, with OpenSim's refusal named.
    let e = export_spec(&spec, &LoadOptions::default()).unwrap();
    let w: Vec<_> = e
        .warnings
        .iter()
        .filter(|d| d.code == "opensim-refuses")
        .collect();
    assert_eq!(w.len(), 1);
    assert!(w[0].message.contains("minimum_activation"));
    let e = export_spec(&spec, &variant("opensim")).unwrap();
    assert!(!e.warnings.iter().any(|d| d.code == "opensim-refuses"));
}

/// OpenSim 4.6's lengths and moment arms on the exported ankle (tools/opensim_export_fixtures.py)
/// against musclesim's own on the same model (1e-6 m).
#[test]
fn exported_ankle_matches_opensim_lengths_and_moment_arms() {
    let path = root().join("tests/data/opensim/export/thelen2003_opensim.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let cols: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<BTreeMap<&str, &str>> = lines
        .map(|l| cols.iter().copied().zip(l.split(',')).collect())
        .collect();
    let (model, _) = compile_spec(&ankle(), &variant("opensim")).unwrap();
    let mut data = Data::new(&model);
    let (knee, ank) = (
        model.coordinate("knee_r").unwrap().0,
        model.coordinate("ankle_r").unwrap().0,
    );
    let postures: std::collections::BTreeSet<&str> = rows.iter().map(|r| r["posture"]).collect();
    assert!(postures.len() >= 20, "{} postures", postures.len());
    // OpenSim keeps a ConditionalPathPoint active up to 1e-5 beyond its range
    // (`conditional_points_are_active_within_1e5_rad_beyond_their_range` in opensim_fixtures),
    // and so does `path::Condition::active`: knee_r = -45 deg, 1.6e-7 rad below the
    // gastrocnemius point's -0.785398, has the point in both. Every row agrees.
    let (mut wl, mut wr): (f64, f64) = (0.0, 0.0);
    let mut band_rows = 0;
    for r in &rows {
        let mut q = vec![0.0; model.nq()];
        q[knee] = r["knee_r"].parse().unwrap();
        q[ank] = r["ankle_r"].parse().unwrap();
        fwd_position(&model, &q, &mut data).unwrap();
        let m = model.muscle(r["muscle"]).unwrap().0;
        let f = |c: &str| -> f64 { r[c].parse().unwrap() };
        band_rows += usize::from(model.muscles[m].path.points.iter().any(|p| {
            p.condition.as_ref().is_some_and(|c| {
                let v = q[c.coordinate];
                (v < c.min && v >= c.min - 1e-5) || (v > c.max && v <= c.max + 1e-5)
            })
        }));
        wl = wl.max((data.length(m) - f("length_m")).abs());
        wr = wr
            .max((data.arm(m, ank) - f("arm_ankle_r_m")).abs())
            .max((data.arm(m, knee) - f("arm_knee_r_m")).abs());
    }
    eprintln!(
        "exported ankle vs OpenSim 4.6 ({} rows, {band_rows} in OpenSim's 1e-5 conditional \
         band): length {wl:e} m, moment arm {wr:e} m",
        rows.len()
    );
    assert_eq!(
        band_rows, 7,
        "gastrocnemius at knee -45 deg, 7 ankle angles"
    );
    assert!(wl < 1e-12, "length {wl:e} m");
    assert!(wr < 1e-12, "moment arm {wr:e} m");
}

#[test]
fn cli_export_writes_once_refuses_a_foreign_file_and_notes_what_is_not_carried() {
    let dir = std::env::temp_dir().join(format!("musclesim-export-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("ankle.osim");
    let args = |out: &Path| {
        vec![
            "export".to_string(),
            "models/thelen2003/ankle.urdf".into(),
            "models/thelen2003/muscles.xml".into(),
            "--variant".into(),
            "opensim".into(),
            "--out".into(),
            out.to_string_lossy().to_string(),
        ]
    };
    let call = |a: &[String]| run(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let o = call(&args(&out));
    assert!(o.status.success(), "{}", text(&o));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("note: Subject rules"), "{stderr}");
    assert!(
        stderr.contains("note: Variants are not carried"),
        "{stderr}"
    );
    let first = std::fs::read(&out).unwrap();
    // Again over its own file: allowed, same bytes.
    let o = call(&args(&out));
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(std::fs::read(&out).unwrap(), first);
    // Over a file musclesim did not write: exit 2, the file untouched.
    let foreign = dir.join("mine.osim");
    std::fs::write(&foreign, "user data").unwrap();
    let o = call(&args(&foreign));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert_eq!(std::fs::read_to_string(&foreign).unwrap(), "user data");
    // A refusal writes nothing: exit 1.
    let refused = dir.join("literal.osim");
    let mut a = args(&refused);
    a[4] = "literal".into();
    let o = call(&a);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("not-representable"), "{}", text(&o));
    assert!(!refused.exists());
    // Only a `.osim` name: never the folder's manifest or another command's file (review).
    for name in [".musclesim-files", "IMPORT.md", "ankle.urdf", ".osim"] {
        let o = call(&args(&dir.join(name)));
        assert_eq!(o.status.code(), Some(2), "{name}: {}", text(&o));
        assert!(
            text(&o).contains("ending in `.osim`"),
            "{name}: {}",
            text(&o)
        );
    }
    assert_eq!(
        std::fs::read(&out).unwrap(),
        first,
        "the earlier export is untouched"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// An OpenSim MovingPathPoint takes one coordinate for its three axes (its
/// `extendConnectToModel` refuses others): a constant axis of ours is written on the point's
/// coordinate as a constant (the round trip keeps every length), and axes on two coordinates
/// are refused (review of the first version, which wrote sockets only where an axis had one).
#[test]
fn moving_points_take_one_coordinate_for_their_three_axes() {
    let dir = root().join("tests/data/muscles_bad");
    let base = std::fs::read_to_string(dir.join("moving_missing_axis.xml")).unwrap();
    let with_z = |z: &str| {
        base.replace(
            "<y><constant value=\"-0.3\"/></y>",
            &format!("<y><constant value=\"-0.3\"/></y>{z}"),
        )
    };
    let spec = |text: String| {
        ModelSpec::parse(
            source(&dir.join("ankle.urdf")),
            TextSource {
                name: "moving.xml".into(),
                text,
            },
        )
        .unwrap_or_else(|d| panic!("{d}"))
    };
    // z constant: exported with the knee on every axis, and the same lengths come back.
    let one = spec(with_z("<z><constant value=\"0.004\"/></z>"));
    let text = assert_same(
        &one,
        &LoadOptions::default(),
        50,
        "moving point, constant axes",
    );
    assert_eq!(text.matches("<socket_x_coordinate>").count(), 1, "{text}");
    for tag in ["x", "y", "z"] {
        let socket =
            format!("<socket_{tag}_coordinate>/jointset/knee_r/knee_r</socket_{tag}_coordinate>");
        assert!(text.contains(&socket), "{tag}: {text}");
    }
    // z on the ankle while x is on the knee: refused.
    let two = spec(with_z(
        "<z coordinate=\"ankle_r\"><linear slope=\"0.001\" intercept=\"0\"/></z>",
    ));
    let e = export_spec(&two, &LoadOptions::default()).unwrap_err();
    assert!(
        e.iter().any(|d| d.code == "not-representable"
            && (d.message.contains("knee_r, ankle_r") || d.message.contains("ankle_r, knee_r"))),
        "{e}"
    );
}

/// Issue 14 "Agreement": `export --variant opensim` of models/thelen2003 loads in OpenSim 4.6 and
/// its rapid isometric plantarflexion (OpenSim's forward simulation on the exported file,
/// tools/opensim_export_fixtures.py) agrees with musclesim's run of the shipped protocol on the
/// shipped model to 0.1 % of the peak, over the whole 1 s on the 1 ms grid.
#[test]
fn exported_ankle_rapid_isometric_plantarflexion_matches_opensims_forward_simulation() {
    use musclesim::protocol::{prepare, run_study, RunOptions};
    let path = root().join("tests/data/opensim/export/thelen2003_opensim_rapid_isometric_pf.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let cols: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| cols.iter().position(|c| *c == name).unwrap();
    let (ti, mi) = (col("t"), col("moment_nm"));
    let theirs: Vec<(f64, f64)> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[ti], v[mi])
        })
        .collect();
    let (model, _) = compile_spec(&ankle(), &variant("opensim")).unwrap();
    let protocols = root().join("models/thelen2003/protocols.xml");
    let ptext = std::fs::read_to_string(&protocols).unwrap();
    let (file, _) = musclesim::spec::protocols::parse("protocols.xml", &ptext)
        .unwrap_or_else(|d| panic!("{d}"));
    let (study, _) = prepare(&model, &file).unwrap_or_else(|d| panic!("{d}"));
    let opts = RunOptions {
        protocol: Some("rapid_isometric".into()),
        ..RunOptions::default()
    };
    let out = run_study(&model, &study, &opts).expect("runs");
    let series = out
        .series
        .iter()
        .find(|(k, _)| k.as_str() == "rapid_isometric.pf")
        .map(|(_, s)| s)
        .unwrap_or_else(|| panic!("series: {:?}", out.series.keys().collect::<Vec<_>>()));
    let t = series.column("time_s").unwrap();
    let tau = series.column("torque_nm").unwrap();
    assert_eq!(t.len(), theirs.len(), "the same 1 ms grid");
    let peak = theirs.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
    assert!(peak > 100.0, "a real plantarflexion: {peak} N m");
    // `torque_nm` is the net moment in the direction's sense: pf has sign="-1" in
    // protocols.xml, OpenSim's moment is about +ankle_r (dorsiflexion).
    assert!(ptext.contains(r#"<direction name="pf" label="plantarflexion" joint="ankle_r" joint_label="ankle" sign="-1"/>"#));
    let (mut worst, mut at) = (0.0f64, 0.0);
    for ((ti, ours), (tt, m)) in t.iter().zip(tau).zip(&theirs) {
        assert!((ti - tt).abs() < 1e-9, "time {ti} vs {tt}");
        let e = (ours + m).abs() / peak;
        if e > worst {
            (worst, at) = (e, *ti);
        }
    }
    eprintln!(
        "exported ankle rapid isometric PF vs OpenSim 4.6: largest difference {worst:.2e} of the \
         peak {peak:.4} N m, at t = {at:.3} s"
    );
    // The issue asks 0.1 %; measured 8.4e-6 of the peak. The guard is 1e-4 because the bug it
    // found (default_activation written below the activation floor: OpenSim's run started from
    // activation 0, ours from 0.01) cost 8.2e-4, under 0.1 %.
    assert!(worst < 1e-4, "{:.4} % of the peak", 100.0 * worst);
}

/// OpenSim 4.6 on the export of the imported gait2392 right leg (couplings as
/// CoordinateCouplerConstraints, moving and conditional points; tools/opensim_export_fixtures.py)
/// against musclesim on the imported leg itself: every muscle's length and its moment arms about
/// the hip, knee and ankle flexion at 24 random postures, to the geometry issue's 1e-6 m /
/// 1e-5 m (no wraps on this leg).
#[test]
fn exported_gait2392_leg_matches_opensim_lengths_and_moment_arms() {
    let spec = imported_gait2392_leg("opensim");
    let (model, _) = compile_spec(&spec, &LoadOptions::default()).unwrap();
    let fixtures = root().join("tests/data/opensim/export");
    let postures = csv_rows(&fixtures.join("gait2392_leg_opensim_postures.csv"));
    let rows = csv_rows(&fixtures.join("gait2392_leg_opensim.csv"));
    assert_eq!(postures.len(), 24);
    assert_eq!(
        rows.len(),
        24 * model.muscles.len(),
        "every muscle at every posture"
    );
    let mut data = Data::new(&model);
    let arms = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
        .map(|c| (c, model.coordinate(c).unwrap_or_else(|| panic!("{c}")).0));
    let (mut wl, mut wr): (f64, f64) = (0.0, 0.0);
    for p in &postures {
        let mut q = model.default_q();
        for (c, v) in p.iter().filter(|(c, _)| *c != "posture") {
            let j = model.coordinate(c).unwrap_or_else(|| panic!("{c}")).0;
            q[j] = v.parse().unwrap();
        }
        fwd_position(&model, &q, &mut data).unwrap();
        for r in rows.iter().filter(|r| r["posture"] == p["posture"]) {
            let m = model.muscle(&r["muscle"]).unwrap().0;
            let f = |c: &str| -> f64 { r[c].parse().unwrap() };
            wl = wl.max((data.length(m) - f("length_m")).abs());
            for (c, j) in &arms {
                wr = wr.max((data.arm(m, *j) - f(&format!("arm_{c}_m"))).abs());
            }
        }
    }
    eprintln!("exported gait2392 leg vs OpenSim 4.6: length {wl:e} m, moment arm {wr:e} m");
    assert!(wl < 1e-6, "length {wl:e} m");
    assert!(wr < 1e-5, "moment arm {wr:e} m");
}
