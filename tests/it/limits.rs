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
const PROTOCOLS: &str = "models/thelen2003/protocols.xml";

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

