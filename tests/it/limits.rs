//! Bounded work from untrusted inputs (issue 11, classes 3-6, 13, 14): reads stop at the size
//! cap on devices and pipes, counts derived from user numbers are refused beyond their
//! documented limits, nothing grows quadratically with the input, degenerate axes and
//! implausible subjects are refused, and conflicting or repeated flags are usage errors.
//!
//! Every child process runs under a 2 GiB address-space limit and a wall-clock guard, so a
//! regression fails the test (SIGABRT, or killed at the deadline) instead of the machine.

use std::io::Write;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_musclesim"))
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("musclesim-limits-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// What a guarded run gave: its output, and how long it took.
struct Guarded {
    out: Output,
    took: Duration,
}

impl Guarded {
    fn code(&self) -> Option<i32> {
        self.out.status.code()
    }
    fn text(&self) -> String {
        format!(
            "{}{}",
            String::from_utf8_lossy(&self.out.stdout),
            String::from_utf8_lossy(&self.out.stderr)
        )
    }
}

/// Run musclesim with `args` (from the repository root), `stdin` fed to it, under a 2 GiB
/// address-space limit, killed after `limit`. Panics when killed, naming the arguments.
fn guarded(args: &[&str], stdin: Option<&[u8]>, limit: Duration) -> Guarded {
    let mut cmd = Command::new(bin());
    cmd.args(args)
        .current_dir(root())
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    // SAFETY: setrlimit is async-signal-safe; nothing else runs between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            let lim = libc::rlimit {
                rlim_cur: 2 << 30,
                rlim_max: 2 << 30,
            };
            libc::setrlimit(libc::RLIMIT_AS, &lim);
            Ok(())
        });
    }
    let start = Instant::now();
    let mut child = cmd.spawn().expect("musclesim starts");
    if let Some(bytes) = stdin {
        let mut w = child.stdin.take().unwrap();
        let bytes = bytes.to_vec();
        std::thread::spawn(move || {
            let _ = w.write_all(&bytes);
        });
    }
    // Drain the pipes while waiting, so a chatty child cannot block on a full pipe.
    let mut so = child.stdout.take().unwrap();
    let mut se = child.stderr.take().unwrap();
    let ho = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = std::io::Read::read_to_end(&mut so, &mut v);
        v
    });
    let he = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = std::io::Read::read_to_end(&mut se, &mut v);
        v
    });
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("musclesim {args:?} still running after {limit:?}: killed");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let took = start.elapsed();
    Guarded {
        out: Output {
            status,
            stdout: ho.join().unwrap(),
            stderr: he.join().unwrap(),
        },
        took,
    }
}

fn quick(args: &[&str]) -> Guarded {
    guarded(args, None, Duration::from_secs(20))
}

const URDF: &str = "models/thelen2003/ankle.urdf";
const MUSCLES: &str = "models/thelen2003/muscles.xml";

/// A copy of the shipped model folder in a temporary folder, with the muscle file's text
/// edited by `edit_muscles` and the protocol file's by `edit_protocols`.
fn model_copy(
    name: &str,
    edit_muscles: impl Fn(&str) -> String,
    edit_protocols: impl Fn(&str) -> String,
) -> PathBuf {
    let d = tmp(name);
    let src = root().join("models/thelen2003");
    std::fs::copy(src.join("ankle.urdf"), d.join("ankle.urdf")).unwrap();
    std::fs::copy(src.join("paper.toml"), d.join("paper.toml")).unwrap();
    let m = std::fs::read_to_string(src.join("muscles.xml")).unwrap();
    std::fs::write(d.join("muscles.xml"), edit_muscles(&m)).unwrap();
    let p = std::fs::read_to_string(src.join("protocols.xml")).unwrap();
    std::fs::write(d.join("protocols.xml"), edit_protocols(&p)).unwrap();
    d
}

fn same(s: &str) -> String {
    s.to_string()
}

// ---- 3. Unbounded reads ----------------------------------------------------------------

#[test]
fn validate_dev_zero_stops_at_the_size_cap() {
    let g = quick(&["validate", "/dev/zero", MUSCLES]);
    assert_eq!(g.code(), Some(2), "{}", g.text());
    assert!(g.text().contains("file-too-large"), "{}", g.text());
    assert!(g.text().contains("/dev/zero"), "{}", g.text());
    assert!(g.text().contains("67108864-byte (64 MiB)"), "{}", g.text());
    // It stops after the cap: reading 64 MiB takes well under a second, not the 8 s and
    // 9.8 GB of the unbounded read.
    assert!(g.took < Duration::from_secs(10), "{:?}", g.took);
    let g = quick(&["validate", URDF, "/dev/zero"]);
    assert_eq!(g.code(), Some(2), "{}", g.text());
    assert!(g.text().contains("file-too-large"), "{}", g.text());
}

#[test]
fn a_muscle_file_naming_dev_zero_as_its_urdf_stops_at_the_size_cap() {
    let d = model_copy(
        "urdf-dev-zero",
        |m| m.replace("urdf=\"ankle.urdf\"", "urdf=\"/dev/zero\""),
        same,
    );
    let protocols = d.join("protocols.xml");
    let g = quick(&["run", protocols.to_str().unwrap(), "--json"]);
    assert_eq!(g.code(), Some(2), "{}", g.text());
    assert!(g.text().contains("file-too-large"), "{}", g.text());
    assert!(g.text().contains("/dev/zero"), "{}", g.text());
    let g = quick(&["reproduce", "--model", d.to_str().unwrap(), "--json"]);
    assert_eq!(g.code(), Some(2), "{}", g.text());
    assert!(g.text().contains("file-too-large"), "{}", g.text());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_protocol_file_or_excitation_csv_on_dev_zero_stops_at_the_size_cap() {
    let g = quick(&["run", "/dev/zero"]);
    assert_eq!(g.code(), Some(2), "{}", g.text());
    assert!(g.text().contains("file-too-large"), "{}", g.text());
    let g = quick(&[
        "simulate",
        URDF,
        MUSCLES,
        "--t-end",
        "0.01",
        "--excitation",
        "soleus=/dev/zero",
        "--out",
        "/tmp/musclesim-limits-never.csv",
    ]);
    assert_eq!(g.code(), Some(2), "{}", g.text());
    assert!(g.text().contains("file-too-large"), "{}", g.text());
}

#[test]
fn pipes_and_dev_stdin_still_load() {
    let urdf = std::fs::read(root().join(URDF)).unwrap();
    let g = guarded(
        &["validate", "/dev/stdin", MUSCLES, "--short"],
        Some(&urdf),
        Duration::from_secs(20),
    );
    assert_eq!(g.code(), Some(0), "{}", g.text());
    assert!(g.text().contains("ok: both files load"), "{}", g.text());
    // A named FIFO, written by another thread.
    let d = tmp("fifo");
    let fifo = d.join("ankle.urdf");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let f2 = fifo.clone();
    let writer = std::thread::spawn(move || {
        let mut f = std::fs::OpenOptions::new().write(true).open(f2).unwrap();
        f.write_all(&urdf).unwrap();
    });
    let g = quick(&["validate", fifo.to_str().unwrap(), MUSCLES, "--short"]);
    writer.join().unwrap();
    assert_eq!(g.code(), Some(0), "{}", g.text());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_pipe_larger_than_the_cap_is_refused_after_the_cap() {
    let big = vec![b' '; 64 * 1024 * 1024 + 10];
    let g = guarded(
        &["validate", "/dev/stdin", MUSCLES],
        Some(&big),
        Duration::from_secs(20),
    );
    assert_eq!(g.code(), Some(2), "{}", g.text());
    assert!(g.text().contains("file-too-large"), "{}", g.text());
    // Exactly at the cap is read (and is then no URDF).
    let at = vec![b' '; 64 * 1024 * 1024];
    let g = guarded(
        &["validate", "/dev/stdin", MUSCLES],
        Some(&at),
        Duration::from_secs(20),
    );
    assert!(!g.text().contains("file-too-large"), "{}", g.text());
}

// ---- 4. Counts derived from user numbers ---------------------------------------------------

const BAD_URDF: &str = "tests/data/protocols_bad/ankle.urdf";
const BAD_MUSCLES: &str = "tests/data/protocols_bad/muscles.xml";

/// `validate` and `run` refuse a protocol file whose counts exceed the limits: exit 1, the
/// code at the attribute's line and column, quickly.
fn refused_protocol(file: &str, at: &str) {
    let path = format!("tests/data/protocols_bad/{file}");
    let g = quick(&["validate", BAD_URDF, BAD_MUSCLES, &path, "--short"]);
    assert_eq!(g.code(), Some(1), "{}", g.text());
    assert!(g.text().contains(&format!("{path}:{at}")), "{}", g.text());
    let g = quick(&["run", &path, "--json"]);
    assert_eq!(g.code(), Some(1), "{}", g.text());
    assert!(g.text().contains(&format!("{path}:{at}")), "{}", g.text());
}

#[test]
fn a_tiny_step_deg_is_refused_at_its_attribute() {
    refused_protocol("step_deg_too_small.xml", "8:100: too-many-samples");
}

#[test]
fn a_tiny_output_interval_is_refused_at_its_attribute() {
    refused_protocol("output_interval_too_small.xml", "4:72: too-many-samples");
}

#[test]
fn a_huge_duration_or_a_crawling_speed_is_refused() {
    refused_protocol("duration_too_long.xml", "7:51: too-many-samples");
    refused_protocol("speed_too_slow.xml", "4:72: too-many-samples");
}

#[test]
fn too_many_simulations_in_one_protocol_are_refused() {
    refused_protocol("too_many_simulations.xml", "9:27: too-many-simulations");
}

#[test]
fn simulate_refuses_an_output_interval_that_gives_too_many_rows() {
    for (t_end, dt) in [("1", "1e-12"), ("1", "1e-7"), ("1e12", "0.001")] {
        let g = quick(&[
            "simulate",
            URDF,
            MUSCLES,
            "--t-end",
            t_end,
            "--output-interval",
            dt,
            "--out",
            "/tmp/musclesim-limits-never.csv",
        ]);
        assert_eq!(g.code(), Some(2), "{}", g.text());
        assert!(g.text().contains("--output-interval"), "{}", g.text());
        assert!(g.text().contains("limit of 1000000"), "{}", g.text());
    }
    // At the limit it runs (a passive pendulum, 1e5 rows).
    let d = tmp("rows");
    let out = d.join("run.csv");
    let g = quick(&[
        "simulate",
        "tests/data/dynamics/double_pendulum.urdf",
        "--t-end",
        "0.1",
        "--output-interval",
        "1e-6",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(g.code(), Some(0), "{}", g.text());
    assert!(g.text().contains("wrote 100001 rows"), "{}", g.text());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn inspect_refuses_a_step_deg_that_gives_too_many_angles() {
    let g = quick(&[
        "inspect",
        URDF,
        MUSCLES,
        "--joint",
        "ankle_r",
        "--step-deg",
        "1e-9",
    ]);
    assert_eq!(g.code(), Some(2), "{}", g.text());
    assert!(g.text().contains("--step-deg 0.000000001"), "{}", g.text());
    assert!(g.text().contains("limit of 100000"), "{}", g.text());
}

#[test]
fn an_excitation_table_beyond_the_sample_limit_is_refused() {
    let d = tmp("exc");
    let csv = d.join("u.csv");
    let mut text = String::with_capacity(20_000_000);
    for i in 0..1_000_001 {
        text.push_str(&format!("{},0.5\n", i as f64 * 1e-6));
    }
    std::fs::write(&csv, text).unwrap();
    let exc = format!("soleus={}", csv.display());
    let g = quick(&[
        "simulate",
        URDF,
        MUSCLES,
        "--t-end",
        "0.01",
        "--excitation",
        &exc,
        "--out",
        d.join("run.csv").to_str().unwrap(),
    ]);
    assert_ne!(g.code(), Some(0), "{}", g.text());
    assert!(
        g.text().contains("more than 1000000 samples"),
        "{}",
        g.text()
    );
    let _ = std::fs::remove_dir_all(&d);
}

// ---- 5. Nothing quadratic in the input ----------------------------------------------------

/// The shipped muscle file with `extra` inserted as attributes of its `<gravity>`.
fn muscles_with_gravity_attrs(name: &str, extra: &str) -> PathBuf {
    let d = tmp(name);
    let m = std::fs::read_to_string(root().join(MUSCLES)).unwrap();
    let m = m.replacen("<gravity ", &format!("<gravity {extra} "), 1);
    let p = d.join("muscles.xml");
    std::fs::write(&p, m).unwrap();
    p
}

#[test]
fn two_hundred_thousand_attributes_on_one_element_are_read_in_linear_time() {
    // Distinct unknown attributes: one diagnostic each, every one positioned on the one long
    // line (the column count was quadratic: 40 000 took 48 s here before the fix).
    let extra: Vec<String> = (0..200_000).map(|i| format!("a{i}=\"1\"")).collect();
    let p = muscles_with_gravity_attrs("attrs", &extra.join(" "));
    let g = guarded(
        &["validate", URDF, p.to_str().unwrap(), "--short"],
        None,
        Duration::from_secs(30),
    );
    assert_eq!(g.code(), Some(1), "{}", &g.text()[..2000]);
    let out = String::from_utf8_lossy(&g.out.stdout);
    assert_eq!(out.matches(": unknown-attribute: ").count(), 200_000);
    // The last one is positioned exactly: its column is its byte offset on the line + 1.
    let line = std::fs::read_to_string(&p).unwrap();
    let (no, text) = line
        .lines()
        .enumerate()
        .find(|(_, l)| l.contains("a199999="))
        .unwrap();
    let col = text.find("a199999=").unwrap() + 1;
    assert!(
        out.contains(&format!(
            "{}:{}:{col}: unknown-attribute",
            p.display(),
            no + 1
        )),
        "{}",
        out.lines().last().unwrap_or("")
    );
    // Repeats of one attribute: the duplicate check was a scan of the earlier attributes.
    let p = muscles_with_gravity_attrs("dups", &vec!["a=\"1\""; 200_000].join(" "));
    let g = guarded(
        &["validate", URDF, p.to_str().unwrap(), "--short"],
        None,
        Duration::from_secs(30),
    );
    assert_eq!(g.code(), Some(1));
    let out = String::from_utf8_lossy(&g.out.stdout);
    assert_eq!(out.matches(": duplicate-attribute: ").count(), 199_999);
    let _ = std::fs::remove_dir_all(p.parent().unwrap());
}

#[test]
fn jobs_beyond_the_limit_are_a_usage_error() {
    let g = quick(&["reproduce", "--json", "--jobs", "10000"]);
    assert_eq!(g.code(), Some(2), "{}", g.text());
    assert!(g.text().contains("--jobs 10000"), "{}", g.text());
    assert!(g.text().contains("limit of 256"), "{}", g.text());
    let g = quick(&[
        "run",
        PROTOCOLS_FILE,
        "--protocol",
        "twitch",
        "--jobs",
        "257",
    ]);
    assert_eq!(g.code(), Some(2), "{}", g.text());
}

const PROTOCOLS_FILE: &str = "models/thelen2003/protocols.xml";

// ---- 6. Axes ---------------------------------------------------------------------------------

#[test]
fn a_huge_axis_gives_the_same_dynamics_as_its_unit_direction() {
    let d = tmp("axis");
    let src =
        std::fs::read_to_string(root().join("tests/data/dynamics/double_pendulum.urdf")).unwrap();
    assert!(src.contains("<axis xyz=\"0 1 1\"/>"));
    let huge = d.join("huge.urdf");
    std::fs::write(
        &huge,
        src.replace("<axis xyz=\"0 1 1\"/>", "<axis xyz=\"0 1e200 1e200\"/>"),
    )
    .unwrap();
    let args = |u: &str| {
        quick(&[
            "dynamics",
            u,
            "--q",
            "shoulder=0.3,elbow=0.7",
            "--v",
            "shoulder=0.1,elbow=-0.4",
            "--json",
        ])
    };
    let a = args("tests/data/dynamics/double_pendulum.urdf");
    let b = args(huge.to_str().unwrap());
    assert_eq!(a.code(), Some(0), "{}", a.text());
    assert_eq!(b.code(), Some(0), "{}", b.text());
    let ja: serde_json::Value = serde_json::from_slice(&a.out.stdout).unwrap();
    let jb: serde_json::Value = serde_json::from_slice(&b.out.stdout).unwrap();
    // Every number agrees to round-off (the axis was (0, 0, 0): zero gravity torque about the
    // elbow, exit 0).
    fn numbers(v: &serde_json::Value, out: &mut Vec<f64>) {
        match v {
            serde_json::Value::Number(n) => out.push(n.as_f64().unwrap()),
            serde_json::Value::Array(a) => a.iter().for_each(|x| numbers(x, out)),
            serde_json::Value::Object(o) => o.values().for_each(|x| numbers(x, out)),
            _ => {}
        }
    }
    let (mut na, mut nb) = (Vec::new(), Vec::new());
    numbers(&ja, &mut na);
    numbers(&jb, &mut nb);
    assert_eq!(na.len(), nb.len());
    assert!(na.iter().any(|x| x.abs() > 0.1));
    for (x, y) in na.iter().zip(&nb) {
        assert!((x - y).abs() <= 1e-12 * (1.0 + x.abs()), "{x} vs {y}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

// ---- 13. Plausible subjects ------------------------------------------------------------------

#[test]
fn a_height_in_centimetres_or_a_mass_in_grams_is_refused_with_a_hint() {
    let d = tmp("scale");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let g = quick(&[
        "scale", URDF, MUSCLES, "--age", "young", "--sex", "male", "--height", "175", "--out", o,
    ]);
    assert_eq!(g.code(), Some(2), "{}", g.text());
    assert!(g.text().contains("did you mean 1.75 m?"), "{}", g.text());
    assert!(!out.exists(), "nothing written");
    let g = quick(&[
        "scale", URDF, MUSCLES, "--age", "young", "--sex", "male", "--height", "1750", "--out", o,
    ]);
    assert!(g.text().contains("did you mean 1.75 m?"), "{}", g.text());
    let g = quick(&[
        "scale", URDF, MUSCLES, "--age", "young", "--sex", "male", "--mass", "75000", "--out", o,
    ]);
    assert_eq!(g.code(), Some(2), "{}", g.text());
    assert!(g.text().contains("did you mean 75.0 kg?"), "{}", g.text());
    let g = quick(&[
        "run",
        PROTOCOLS_FILE,
        "--protocol",
        "twitch",
        "--height",
        "0.1",
    ]);
    assert_eq!(g.code(), Some(2), "{}", g.text());
    assert!(g.text().contains("from 0.4 to 2.8"), "{}", g.text());
    // The ends of the range are accepted.
    let g = quick(&[
        "validate", URDF, MUSCLES, "--height", "2.8", "--mass", "2", "--short",
    ]);
    assert_ne!(g.code(), Some(2), "{}", g.text());
    let _ = std::fs::remove_dir_all(&d);
}

// ---- 14. Conflicting and repeated flags ------------------------------------------------------

fn usage_naming(args: &[&str], both: &[&str]) {
    let g = quick(args);
    assert_eq!(g.code(), Some(2), "{args:?}: {}", g.text());
    for b in both {
        assert!(
            g.text().contains(b),
            "{args:?} should name {b}: {}",
            g.text()
        );
    }
}

#[test]
fn conflicting_flags_are_a_usage_error_naming_both() {
    usage_naming(
        &[
            "reproduce",
            "--json",
            "--tolerance-factor",
            "0.1",
            "--rtol",
            "1e-6",
        ],
        &["--tolerance-factor", "--rtol"],
    );
    usage_naming(
        &[
            "reproduce",
            "--json",
            "--tolerance-factor",
            "0.1",
            "--atol",
            "1e-9",
        ],
        &["--tolerance-factor", "--atol"],
    );
    usage_naming(
        &[
            "reproduce",
            "--json",
            "--out",
            "/tmp/musclesim-limits-never",
        ],
        &["--json", "--out"],
    );
}

#[test]
fn a_joint_or_muscle_given_twice_is_a_usage_error_naming_both() {
    let sim = |extra: &[&str]| {
        let mut v = vec![
            "simulate",
            URDF,
            MUSCLES,
            "--t-end",
            "0.01",
            "--out",
            "/tmp/musclesim-limits-never.csv",
        ];
        v.extend_from_slice(extra);
        v.iter().map(|s| s.to_string()).collect::<Vec<String>>()
    };
    let check = |extra: &[&str], both: &[&str]| {
        let v = sim(extra);
        let args: Vec<&str> = v.iter().map(String::as_str).collect();
        usage_naming(&args, both);
    };
    check(
        &["--lock", "ankle_r=0", "--lock", "ankle_r=0.2"],
        &["--lock ankle_r=0", "--lock ankle_r=0.2"],
    );
    check(
        &["--lock", "ankle_r=0", "--prescribe", "ankle_r=0:1:1"],
        &["--lock ankle_r=0", "--prescribe ankle_r=0:1:1"],
    );
    check(
        &["--excitation", "soleus=0.5", "--excitation", "soleus=1"],
        &["--excitation soleus=0.5", "--excitation soleus=1"],
    );
    check(
        &["--q0", "ankle_r=0.1", "--q0", "ankle_r=0.2"],
        &["--q0 ankle_r=0.1", "--q0 ankle_r=0.2"],
    );
    usage_naming(
        &[
            "inspect",
            URDF,
            MUSCLES,
            "--joint",
            "ankle_r",
            "--posture",
            "knee_r=-20deg,knee_r=-10deg",
        ],
        &["knee_r=-20deg", "knee_r=-10deg"],
    );
    usage_naming(
        &["dynamics", URDF, "--q", "ankle_r=0.1,ankle_r=0.2"],
        &["ankle_r=0.1", "ankle_r=0.2"],
    );
    usage_naming(
        &[
            "validate", URDF, MUSCLES, "--set", "vmax=9", "--set", "vmax=10",
        ],
        &["--set vmax=9", "--set vmax=10"],
    );
}

/// A chain of `n` revolute links (0.1 m each) and one muscle from the base to the last link,
/// crossing every joint.
fn chain_model(name: &str, n: usize) -> (PathBuf, PathBuf) {
    let d = tmp(name);
    let mut u = String::from("<robot name=\"chain\">\n<link name=\"base\"/>\n");
    for i in 0..n {
        let parent = if i == 0 {
            "base".to_string()
        } else {
            format!("l{}", i - 1)
        };
        u.push_str(&format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><origin xyz=\"0 0 -0.05\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n\
             <joint name=\"j{i}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"l{i}\"/><origin xyz=\"0 0 -0.1\"/><axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n"
        ));
    }
    u.push_str("</robot>\n");
    let m = format!(
        r#"<musclesim-model format="1" name="chain" urdf="chain.urdf">
  <muscle name="m" f0="100" l0="0.1" tendon_slack="0.05" pennation_deg="0" tau_act="0.015" tau_deact="0.05" vmax="10" eps0_muscle="0.6" flen="1.4" k_pe="5" gamma="0.45" a_f="0.25" eps0_tendon="0.04" f_toe="0.33" k_toe="3">
    <point link="base" xyz="0.02 0 0"/>
    <point link="l{}" xyz="0.02 0 -0.05"/>
  </muscle>
</musclesim-model>
"#,
        n - 1
    );
    std::fs::write(d.join("chain.urdf"), u).unwrap();
    std::fs::write(d.join("chain.xml"), m).unwrap();
    (d.join("chain.urdf"), d.join("chain.xml"))
}

#[test]
fn a_three_thousand_joint_chain_crossed_by_one_muscle_validates_within_the_check_budget() {
    // Sweeping all 3000 crossed joints re-ran the kinematics of the whole chain at every
    // sample (1000 joints: 45 s; 3000: minutes). Now the checks stop at their budget and say
    // how far they got.
    let (u, m) = chain_model("chain", 3000);
    let g = guarded(
        &[
            "validate",
            u.to_str().unwrap(),
            m.to_str().unwrap(),
            "--short",
        ],
        None,
        Duration::from_secs(60),
    );
    assert_eq!(g.code(), Some(0), "{}", g.text());
    let t = g.text();
    let line = t
        .lines()
        .find(|l| l.starts_with("checks-incomplete: warning: "))
        .unwrap_or_else(|| panic!("no checks-incomplete in {t}"));
    // Each joint is sampled at 116 angles over +-1 rad (1 deg steps), each costing 3001 bodies
    // + 3000 path coordinates + 50: 5e6 / (116 x 6051) = 7.1, so 7 sweeps fit the budget.
    assert!(
        line.contains("swept 7 of the 3000 (muscle, joint) pairs"),
        "{line}"
    );
    let _ = std::fs::remove_dir_all(u.parent().unwrap());
}
