//! Prescribed motion from data (`simulate --prescribe COORD=FILE[:COLUMN]`): a recorded motion
//! sampled from the constant-speed isokinetic ramp simulates as the ramp does, a recorded
//! sinusoid is followed in q and v to the spline's accuracy, and the reader's limits and the
//! command line's rules hold.

use std::path::PathBuf;

use super::cli::{run, text};

const URDF: &str = "models/thelen2003/ankle.urdf";
const MUSCLES: &str = "models/thelen2003/muscles.xml";

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("musclesim-prescribe-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The header and rows of a CSV written by `simulate`.
fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn simulate(extra: &[&str], out: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut args = vec![
        "simulate",
        URDF,
        MUSCLES,
        "--t-end",
        "0.5",
        "--lock",
        "knee_r=-20deg",
    ];
    args.extend_from_slice(extra);
    let o = out.to_str().unwrap();
    args.extend_from_slice(&[
        "--excitation",
        "soleus=1",
        "--excitation",
        "dorsiflexors=0.05",
        "--out",
        o,
    ]);
    let r = run(&args);
    assert!(r.status.success(), "{}", text(&r));
    read_csv(out)
}

/// An OpenSim storage file of the ankle at `q_deg(t)` sampled every `dt` s from 0 to `t_end`.
fn write_mot(path: &std::path::Path, dt: f64, t_end: f64, q_deg: impl Fn(f64) -> f64) {
    let n = (t_end / dt).round() as usize;
    let mut s = format!(
        "ankle\nversion=1\nnRows={}\nnColumns=2\ninDegrees=yes\nendheader\ntime\tankle_r\n",
        n + 1
    );
    for i in 0..=n {
        let t = i as f64 * dt;
        s.push_str(&format!("{t:.9}\t{:.15e}\n", q_deg(t)));
    }
    std::fs::write(path, s).unwrap();
}

/// The isokinetic ramp of the shipped protocol's 120 deg/s shortening run (15 to -45 deg) and
/// the same motion sampled every 1 ms into a .mot give the same muscle forces and ankle
/// torque: the spline reproduces a straight line, so the runs differ only by the integrator's
/// rounding (measured: 2.6e-9 N on the dorsiflexors' 153 N, 1.1e-10 N m on the ankle's 36.7
/// N m, 4e-16 rad in the angle). Asserted to 1e-7
/// of each column's largest magnitude, the run's rtol. The last row (t = 0.5 s) is left out:
/// there the ramp stops (speed 0), while the recorded motion still moves.
#[test]
fn recorded_isokinetic_ramp_simulates_as_the_ramp() {
    let d = tmp("ramp");
    let mot = d.join("ramp.mot");
    write_mot(&mot, 1e-3, 0.5, |t| 15.0 - 120.0 * t);
    let (h, a) = simulate(
        &["--prescribe", "ankle_r=15deg:-45deg:120deg"],
        &d.join("ramp.csv"),
    );
    let arg = format!("ankle_r={}", mot.display());
    let (h2, b) = simulate(&["--prescribe", &arg], &d.join("file.csv"));
    assert_eq!(h, h2);
    let mut checked = 0;
    for (j, name) in h.iter().enumerate() {
        if !(name.ends_with("tendon_force") || name.ends_with("muscle_moment") || name == "ankle_r")
        {
            continue;
        }
        let scale = a.iter().map(|r| r[j].abs()).fold(0.0, f64::max);
        let worst = a[..a.len() - 1]
            .iter()
            .zip(&b)
            .map(|(x, y)| (x[j] - y[j]).abs())
            .fold(0.0, f64::max);
        eprintln!("{name}: largest difference {worst:.2e} of {scale:.3}");
        assert!(
            worst <= 1e-7 * scale.max(1e-3),
            "{name}: {worst} of {scale}"
        );
        checked += 1;
    }
    assert_eq!(checked, 4 + 2 + 1, "{h:?}");
    let soleus = h.iter().position(|n| n == "soleus.tendon_force").unwrap();
    assert!(
        a[250][soleus] > 100.0,
        "the run is an exertion: {}",
        a[250][soleus]
    );
}

/// A recorded sinusoid, 30 deg at 2 Hz about -10 deg sampled every 2 ms, is followed in
/// position and speed: the output's `ankle_r` within 1e-9 rad and `ankle_r.speed` within
/// 1e-6 rad/s of the analytic motion (the spline's O(h^4) and O(h^3) errors; measured 5.4e-10
/// rad and 6.8e-7 rad/s), and the same samples as a CSV column in degrees give the same run.
#[test]
fn recorded_sinusoid_is_followed_in_position_and_speed() {
    let d = tmp("sin");
    let w = 2.0 * std::f64::consts::PI * 2.0;
    let q = |t: f64| -10.0 + 30.0 * (w * t).sin();
    let mot = d.join("sin.mot");
    write_mot(&mot, 2e-3, 0.5, q);
    let arg = format!("ankle_r={}", mot.display());
    let (h, a) = simulate(&["--prescribe", &arg], &d.join("mot.csv"));
    let (t, qi, vi) = (
        0,
        h.iter().position(|n| n == "ankle_r").unwrap(),
        h.iter().position(|n| n == "ankle_r.speed").unwrap(),
    );
    let (mut eq, mut ev) = (0.0f64, 0.0f64);
    for r in &a {
        eq = eq.max((r[qi] - q(r[t]).to_radians()).abs());
        ev = ev.max((r[vi] - (30.0 * w * (w * r[t]).cos()).to_radians()).abs());
    }
    eprintln!("sinusoid: position error {eq:.2e} rad, speed error {ev:.2e} rad/s");
    assert!(
        eq < 1e-9 && ev < 1e-6,
        "position error {eq} rad, speed error {ev} rad/s"
    );
    // The same samples as CSV with a `_deg` column, read by `FILE:COLUMN`.
    let mut csv = String::from("# the same motion\ntime,other,ankle_deg\n");
    for i in 0..=250 {
        let ti = i as f64 * 2e-3;
        csv.push_str(&format!("{ti:.9},1,{:.15e}\n", q(ti)));
    }
    std::fs::write(d.join("sin.csv"), csv).unwrap();
    let arg = format!("ankle_r={}:ankle_deg", d.join("sin.csv").display());
    let (_, c) = simulate(&["--prescribe", &arg], &d.join("csv.csv"));
    assert_eq!(a, c);
}

/// The command line's rules: a run longer than the data, a missing column and a file named
/// by the output are refused with their codes and exit codes; nothing is written.
#[test]
fn recorded_motion_refusals() {
    let d = tmp("refuse");
    let mot = d.join("short.mot");
    write_mot(&mot, 1e-3, 0.4, |t| 15.0 - 120.0 * t);
    let out = d.join("out.csv");
    let o = out.to_str().unwrap();
    let base = [
        "simulate", URDF, MUSCLES, "--t-end", "0.5", "--lock", "knee_r=0", "--out", o,
    ];
    let with = |p: String| {
        let mut v: Vec<String> = base.iter().map(|s| s.to_string()).collect();
        v.extend(["--prescribe".to_string(), p]);
        let r = run(&v.iter().map(String::as_str).collect::<Vec<_>>());
        (r.status.code(), text(&r))
    };
    let (code, msg) = with(format!("ankle_r={}", mot.display()));
    assert_eq!(code, Some(1), "{msg}");
    assert!(
        msg.contains("motion-too-short") && msg.contains("short.mot:408:1"),
        "{msg}"
    );
    let (code, msg) = with(format!("ankle_r={}:ankle_x", mot.display()));
    assert_eq!(code, Some(1), "{msg}");
    assert!(
        msg.contains("unknown-column") && msg.contains("did you mean `ankle_r`"),
        "{msg}"
    );
    let (code, msg) = with(format!("ankle_r={}", d.join("none.mot").display()));
    assert_eq!(code, Some(2), "{msg}");
    assert!(!out.exists());
    // The output may not replace the motion file.
    let mut v: Vec<String> = base.iter().map(|s| s.to_string()).collect();
    let last = v.len() - 1;
    v[last] = d.join("long.csv").display().to_string();
    let long = d.join("long.csv");
    std::fs::write(&long, "time,ankle_r\n0,0\n0.2,0\n0.4,0\n0.6,0\n").unwrap();
    v.extend([
        "--prescribe".to_string(),
        format!("ankle_r={}", long.display()),
    ]);
    let r = run(&v.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(r.status.code(), Some(2), "{}", text(&r));
    assert_eq!(
        std::fs::read_to_string(&long).unwrap(),
        "time,ankle_r\n0,0\n0.2,0\n0.4,0\n0.6,0\n"
    );
}

/// The reader's limits (src/limits.rs): a line over 1 MiB, more than 10 000 columns and more
/// than 1 000 000 rows are refused at their place.
#[test]
fn recorded_motion_limits() {
    use musclesim::limits::{MAX_LINE_BYTES, MAX_MOTION_COLUMNS, MAX_MOTION_ROWS};
    use musclesim::spec::motion::{parse_motion, MotionFormat};
    let col = ["q".to_string()];
    let code = |text: &str| {
        let d = parse_motion(text, "m.csv", MotionFormat::Csv, &col).unwrap_err();
        let s = d.0[0].span.clone().unwrap();
        (d.0[0].code, s.line, s.column)
    };
    let long = format!("time,q\n0,{}\n", "1".repeat(MAX_LINE_BYTES));
    assert_eq!(code(&long), ("line-too-long", 2, 1));
    let wide = format!("time,q{}\n", ",x".repeat(MAX_MOTION_COLUMNS));
    assert_eq!(
        code(&wide),
        (
            "too-many-columns",
            1,
            6 + 2 * (MAX_MOTION_COLUMNS - 2) as u32 + 2
        )
    );
    let mut tall = String::from("time,q\n");
    for i in 0..=MAX_MOTION_ROWS {
        tall.push_str(&format!("{i},0\n"));
    }
    assert_eq!(
        code(&tall),
        ("too-many-samples", MAX_MOTION_ROWS as u32 + 2, 1)
    );
}
