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
