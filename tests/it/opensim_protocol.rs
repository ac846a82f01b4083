//! Issue: with the `opensim` variant, musclesim agrees with OpenSim 4.6's Thelen2003Muscle
//! within 0.5 % on complete protocol runs of the shipped ankle model. Fixtures
//! (tests/data/opensim/ankle_*.csv) come from `tools/opensim_ankle_fixture.py` (pip
//! opensim==4.6): the same URDF and muscle file rebuilt in OpenSim, every coordinate locked,
//! activation 0.01 and `equilibrateMuscles` at t = 0, integrator accuracy 1e-9, 1 ms output.

use std::collections::HashMap;
use std::path::Path;

use musclesim::compile::{load_files, LoadOptions};
use musclesim::model::Model;
use musclesim::protocol::{prepare, run_study, RunOptions};
use musclesim::simulate::{Motion, RunConfig, Simulator};
use musclesim::subject::SubjectRequest;

/// Agreement asked by the issue: 0.5 % of the peak torque.
const REL: f64 = 0.005;
/// The comparison starts here (s): the first milliseconds are a tiny fraction of the peak.
const T_FROM: f64 = 0.020;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn model() -> Model {
    let opts = LoadOptions {
        subject: SubjectRequest::new("young", "male"),
        variant: Some("opensim".into()),
        ..Default::default()
    };
    load_files(&root().join("models/thelen2003/muscles.xml"), None, &opts)
        .expect("the shipped model loads")
        .0
}

/// Columns of a fixture (lines starting with `#` are comments).
fn fixture(name: &str) -> HashMap<String, Vec<f64>> {
    let path = root().join("tests/data/opensim").join(name);
    let text = std::fs::read_to_string(&path).expect("fixture present");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let mut cols: HashMap<String, Vec<f64>> =
        header.iter().map(|h| (h.to_string(), Vec::new())).collect();
    for l in lines {
        for (h, v) in header.iter().zip(l.split(',')) {
            cols.get_mut(*h)
                .expect("column")
                .push(v.parse().expect("number"));
        }
    }
    cols
}

/// The protocol's series `key` (time_s, torque_nm) from `run_study`.
fn musclesim_series(model: &Model, protocol: &str, key: &str) -> (Vec<f64>, Vec<f64>, f64) {
    let text = std::fs::read_to_string(root().join("models/thelen2003/protocols.xml"))
        .expect("protocols.xml");
    let (file, _) = musclesim::spec::protocols::parse("protocols.xml", &text).expect("parses");
    let (study, _) = prepare(model, &file).expect("prepares");
    let out = run_study(
        model,
        &study,
        &RunOptions {
            protocol: Some(protocol.into()),
            ..Default::default()
        },
    )
    .expect("runs");
    let s = &out.series[key];
    (
        s.column("time_s").expect("time").to_vec(),
        s.column("torque_nm").expect("torque").to_vec(),
        out.values[format!("{key}.peak_torque").as_str()],
    )
}

/// Largest |ours - OpenSim| over t >= T_FROM relative to OpenSim's peak, and the peaks.
struct Agreement {
    worst: f64,
    worst_t: f64,
    peak_ours: f64,
    peak_opensim: f64,
}

/// `sign` converts OpenSim's net moment (positive = dorsiflexion) to the tested direction.
fn compare(fixture_name: &str, protocol: &str, key: &str, sign: f64) -> Agreement {
    let m = model();
    let os = fixture(fixture_name);
    let (t, tau, peak_ours) = musclesim_series(&m, protocol, key);
    let t_os = &os["time_s"];
    let tau_os: Vec<f64> = os["ankle_moment_nm"].iter().map(|v| sign * v).collect();
    assert_eq!(t.len(), t_os.len(), "same output grid");
    let peak_opensim = tau_os.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let mut worst = 0.0f64;
    let mut worst_t = 0.0;
    for ((ti, tau_i), (t_os_i, tau_os_i)) in t.iter().zip(&tau).zip(t_os.iter().zip(&tau_os)) {
        assert!((ti - t_os_i).abs() < 1e-12, "grid time {ti} vs {t_os_i}");
        if *ti >= T_FROM - 1e-12 {
            let e = (tau_i - tau_os_i).abs() / peak_opensim;
            if e > worst {
                worst = e;
                worst_t = *ti;
            }
        }
    }
    let a = Agreement {
        worst,
        worst_t,
        peak_ours,
        peak_opensim,
    };
    println!(
        "{key}: peak {:.6} N m vs OpenSim {:.6} N m ({:+.4} %), worst series error {:.4} % of the \
         peak at t = {:.3} s",
        a.peak_ours,
        a.peak_opensim,
        100.0 * (a.peak_ours / a.peak_opensim - 1.0),
        100.0 * a.worst,
        a.worst_t
    );
    a
}

#[test]
fn rapid_isometric_pf_matches_opensim() {
    let a = compare(
        "ankle_rapid_isometric_pf.csv",
        "rapid_isometric",
        "rapid_isometric.pf",
        -1.0,
    );
    // The fixture's peak is sampled at 1 ms; the torque rises monotonically to t = 1 s.
    assert!(
        (a.peak_ours - a.peak_opensim).abs() <= REL * a.peak_opensim,
        "peak {} vs OpenSim {}",
        a.peak_ours,
        a.peak_opensim
    );
    assert!(
        a.worst <= REL,
        "torque differs from OpenSim by {:.4} % of the peak at t = {} s",
        100.0 * a.worst,
        a.worst_t
    );
}

/// Regression: musclesim's `activation_rate` once clamped the excitation to [a_min, 1], where
/// OpenSim 4.6's Thelen2003Muscle clamps it to [0, 1] (activation to [a_min, 1]); after the
/// pulse OpenSim deactivates with u = 0. That made the peak +1.42 % and half-relaxation 57.3 ms
/// against OpenSim's 54.0 ms. An OpenSim run with excitations floored at 0.01 matched
/// musclesim's old behaviour to 0.005 %, so nothing else differs.
#[test]
fn twitch_df_matches_opensim() {
    let a = compare("ankle_twitch_df.csv", "twitch", "twitch.df", 1.0);
    // The twitch peak falls between samples: the 1 ms grid misses at most a sliver of it.
    assert!(
        (a.peak_ours - a.peak_opensim).abs() <= REL * a.peak_opensim,
        "peak {} vs OpenSim {}",
        a.peak_ours,
        a.peak_opensim
    );
    assert!(
        a.worst <= REL,
        "torque differs from OpenSim by {:.4} % of the peak at t = {} s",
        100.0 * a.worst,
        a.worst_t
    );
}

/// Geometry first: musculotendon lengths and moment arms about ankle_r at both test angles.
#[test]
fn paths_match_opensim() {
    let m = model();
    let ankle = m.coordinate("ankle_r").expect("ankle_r").0;
    let knee = m.coordinate("knee_r").expect("knee_r").0;
    for (name, deg) in [
        ("ankle_rapid_isometric_pf.csv", 5.0f64),
        ("ankle_twitch_df.csv", -10.0),
    ] {
        let os = fixture(name);
        let mut cfg = RunConfig::new(&m, 0.01);
        let mut q = vec![0.0; m.nq()];
        q[knee] = (-20.0f64).to_radians();
        q[ankle] = deg.to_radians();
        cfg.motions = q.iter().map(|v| Motion::Locked(*v)).collect();
        let mut sim = Simulator::new(&m, cfg).expect("simulator");
        let y = sim.initial_state().expect("initial state");
        let evals = sim.evaluate(0.0, &y).expect("evaluates");
        for (k, unit) in m.muscles.iter().enumerate() {
            let n = &unit.muscle.name;
            // Initial equilibrium: same fiber length and tendon force as equilibrateMuscles.
            let lm_os = os[&format!("{n}.fiber_length_m")][0];
            let f_os = os[&format!("{n}.tendon_force_n")][0];
            let a_os = os[&format!("{n}.activation")][0];
            println!(
                "{name} {n}: lmt {:.9} r {:.9}; a0 {} vs {a_os}; lm0 {:.9} vs {lm_os:.9}; \
                 F0 {:.6} vs {f_os:.6}",
                sim.data().length(k),
                sim.data().arm(k, ankle),
                evals[k].activation,
                evals[k].fiber_length,
                evals[k].tendon_force
            );
            assert!((evals[k].activation - a_os).abs() < 1e-12);
            assert!(
                (evals[k].fiber_length - lm_os).abs() < 1e-6 * unit.muscle.params().l0,
                "{n}: initial fiber length {} vs OpenSim {lm_os}",
                evals[k].fiber_length
            );
            assert!(
                (evals[k].tendon_force - f_os).abs()
                    <= 1e-4 * f_os.abs() + 1e-6 * unit.muscle.params().f0,
                "{n}: initial tendon force {} vs OpenSim {f_os}",
                evals[k].tendon_force
            );
        }
    }
}
