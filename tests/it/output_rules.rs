//! Issue 11, classes 1 and 2, as an attacker or a careless user meets them on the command
//! line: names that would lead out of `--out`, and `--out` over things that are not musclesim's
//! to replace. Each test reproduces an attack of the issue; each failed at c2efe07 (files
//! written outside `--out`, user files hidden, deleted or overwritten, devices replaced).

use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::Output;

use musclesim::report::output::MARKER;

use crate::cli::{root, run, text};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("musclesim-out-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every file under `dir` (relative name -> contents), the marker excluded.
fn tree(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    fn walk(base: &Path, dir: &Path, out: &mut Vec<(String, String)>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().flatten().collect();
        entries.sort_by_key(|e| e.file_name());
        for e in entries {
            let p = e.path();
            let rel = p.strip_prefix(base).unwrap().display().to_string();
            let t = e.file_type().unwrap();
            if t.is_dir() {
                out.push((format!("{rel}/"), String::new()));
                walk(base, &p, out);
            } else if rel != MARKER {
                let bytes = if t.is_file() {
                    String::from_utf8_lossy(&std::fs::read(&p).unwrap()).to_string()
                } else {
                    format!("{t:?}")
                };
                out.push((rel, bytes));
            }
        }
    }
    walk(dir, dir, &mut out);
    out
}

/// The shipped protocol file with `from` replaced by `to` everywhere, its muscle file named
/// by absolute path, written to `dir/protocols.xml`.
fn protocols_with(dir: &Path, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(root().join("models/thelen2003/protocols.xml")).unwrap();
    let muscles = root().join("models/thelen2003/muscles.xml");
    let text = text
        .replace(
            "muscles=\"muscles.xml\"",
            &format!("muscles=\"{}\"", muscles.display()),
        )
        .replace(from, to);
    let p = dir.join("protocols.xml");
    std::fs::write(&p, text).unwrap();
    p
}

/// A copy of `models/thelen2003` in `dir/model`.
fn model_copy(dir: &Path) -> PathBuf {
    let m = dir.join("model");
    std::fs::create_dir_all(&m).unwrap();
    for f in ["ankle.urdf", "muscles.xml", "protocols.xml", "paper.toml"] {
        std::fs::copy(root().join("models/thelen2003").join(f), m.join(f)).unwrap();
    }
    m
}

#[test]
fn a_direction_name_cannot_lead_out_of_run_out() {
    // The attack: `run --out out/t4` overwrote a CSV four levels above --out.
    let d = tmp("direction");
    let deep = d.join("a/b/c");
    std::fs::create_dir_all(&deep).unwrap();
    let victim = d.join("a/victim_data.csv");
    std::fs::write(&victim, "precious\n").unwrap();
    let p = protocols_with(&d, "\"df\"", "\"x/../../../../victim_data\"");
    let out = deep.join("t4");
    let o = run(&["run", s(&p), "--protocol", "twitch", "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    // Positioned at the direction's name attribute value: line 20, column 20.
    let want = format!("{}:20:20: bad-name:", p.display());
    assert!(text(&o).contains(&want), "{}", text(&o));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious\n");
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_protocol_name_cannot_lead_out_of_reproduce_out() {
    // The attack through `reproduce --model`, which bypassed the staging folder.
    let d = tmp("protocol");
    let m = model_copy(&d);
    let p = m.join("protocols.xml");
    let t = std::fs::read_to_string(&p)
        .unwrap()
        .replace("name=\"twitch\"", "name=\"../../../../escaped_twitch\"");
    std::fs::write(&p, t).unwrap();
    let out = d.join("x/y/results");
    let o = run(&[
        "reproduce",
        "--quiet",
        "--no-choices",
        "--model",
        s(&m),
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let want = format!("{}:25:19: bad-name:", p.display());
    assert!(text(&o).contains(&want), "{}", text(&o));
    let names: Vec<String> = walk_names(&d);
    assert!(
        !names.iter().any(|n| n.contains("escaped")),
        "written outside: {names:?}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

fn walk_names(dir: &Path) -> Vec<String> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        v.push(e.path().display().to_string());
        if e.file_type().unwrap().is_dir() {
            v.extend(walk_names(&e.path()));
        }
    }
    v
}

/// `reproduce --out TARGET` (quick: no choices, one variant).
fn reproduce_to(out: &Path) -> Output {
    run(&[
        "reproduce",
        "--quiet",
        "--no-choices",
        "--variant",
        "literal",
        "--out",
        s(out),
    ])
}

#[test]
fn reproduce_out_onto_a_file_leaves_it_and_hides_nothing() {
    let d = tmp("file");
    let f = d.join("notes.txt");
    std::fs::write(&f, "my notes\n").unwrap();
    let o = reproduce_to(&f);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("not a folder"), "{}", text(&o));
    assert_eq!(
        tree(&d),
        vec![("notes.txt".to_string(), "my notes\n".to_string())]
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn reproduce_out_onto_a_fifo_or_device_leaves_the_node() {
    let d = tmp("fifo");
    let fifo = d.join("pipe");
    let c = std::ffi::CString::new(s(&fifo)).unwrap();
    // SAFETY: a valid path; mkfifo only creates a node in our temporary folder.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let o = reproduce_to(&fifo);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    // A character device node (made like /dev/null, in the temporary folder; needs root).
    let dev = d.join("null");
    let c = std::ffi::CString::new(s(&dev)).unwrap();
    // SAFETY: a valid path; mknod creates a node in our temporary folder only.
    let made = unsafe { libc::mknod(c.as_ptr(), libc::S_IFCHR | 0o600, libc::makedev(1, 3)) } == 0;
    if made {
        let o = reproduce_to(&dev);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(std::fs::symlink_metadata(&dev)
            .unwrap()
            .file_type()
            .is_char_device());
    }
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1 + made as usize);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn reproduce_out_onto_a_folder_of_user_files_touches_nothing() {
    let d = tmp("thesis");
    let out = d.join("thesis");
    std::fs::create_dir_all(out.join("figures")).unwrap();
    std::fs::write(out.join("thesis.tex"), "\\chapter{One}\n").unwrap();
    std::fs::write(out.join("figures/a.pdf"), "pdf").unwrap();
    let before = tree(&d);
    let o = reproduce_to(&out);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("not a musclesim results folder"),
        "{}",
        text(&o)
    );
    assert_eq!(tree(&d), before);
    // A results folder (it has the marker), an empty folder and a 0.1.0 folder (it has a
    // results.json) are replaced.
    let res = d.join("res");
    let o = reproduce_to(&res);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(res.join(MARKER).is_file() && res.join("report.md").is_file());
    let o = reproduce_to(&res);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let empty = d.join("empty");
    std::fs::create_dir(&empty).unwrap();
    assert_eq!(reproduce_to(&empty).status.code(), Some(0));
    let old = d.join("old");
    std::fs::create_dir(&old).unwrap();
    std::fs::write(old.join("results.json"), "{}").unwrap();
    std::fs::write(old.join("report.md"), "old").unwrap();
    assert_eq!(reproduce_to(&old).status.code(), Some(0));
    assert_ne!(std::fs::read(old.join("report.md")).unwrap(), b"old");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn reproduce_out_onto_its_model_folder_is_refused() {
    let d = tmp("model-out");
    let m = model_copy(&d);
    let before = tree(&d);
    for out in [m.clone(), d.clone()] {
        let o = run(&[
            "reproduce",
            "--quiet",
            "--no-choices",
            "--model",
            s(&m),
            "--out",
            s(&out),
        ]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(text(&o).contains("input file"), "{}", text(&o));
        assert_eq!(tree(&d), before);
    }
    // Even a model folder that holds a marker (made to look like results) is not replaced.
    std::fs::write(m.join(MARKER), "").unwrap();
    let before = tree(&d);
    let o = run(&[
        "reproduce",
        "--quiet",
        "--no-choices",
        "--model",
        s(&m),
        "--out",
        s(&m),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert_eq!(tree(&d), before);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn run_out_onto_a_folder_of_user_files_touches_nothing() {
    let d = tmp("run-user");
    let out = d.join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("data.csv"), "1,2\n").unwrap();
    let before = tree(&d);
    let o = run(&[
        "run",
        "models/thelen2003/protocols.xml",
        "--protocol",
        "twitch",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert_eq!(tree(&d), before);
    let _ = std::fs::remove_dir_all(&d);
}

fn scale_to(urdf: &Path, muscles: &Path, out: &Path) -> Output {
    run(&[
        "scale",
        s(urdf),
        s(muscles),
        "--age",
        "old",
        "--sex",
        "female",
        "--out",
        s(out),
    ])
}

#[test]
fn scale_out_onto_the_source_folder_is_refused() {
    let d = tmp("scale-src");
    let m = model_copy(&d);
    let before = tree(&d);
    let o = scale_to(&m.join("ankle.urdf"), &m.join("muscles.xml"), &m);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("input file"), "{}", text(&o));
    assert_eq!(tree(&d), before);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn scale_writes_only_its_files_and_never_over_foreign_or_changed_ones() {
    let d = tmp("scale-set");
    let m = model_copy(&d);
    let (u, x) = (m.join("ankle.urdf"), m.join("muscles.xml"));
    let out = d.join("of");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let o = scale_to(&u, &x, &out);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let first = std::fs::read(out.join("muscles.xml")).unwrap();
    // Again: its own unchanged files are replaced, the user's file stays.
    let o = scale_to(&u, &x, &out);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(std::fs::read(out.join("muscles.xml")).unwrap(), first);
    assert_eq!(std::fs::read(out.join("notes.txt")).unwrap(), b"mine");
    // A written file edited since: refused, nothing written.
    std::fs::write(out.join("muscles.xml"), "edited by hand").unwrap();
    let before = tree(&d);
    let o = scale_to(&u, &x, &out);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("changed since"), "{}", text(&o));
    assert_eq!(tree(&d), before);
    // A file of the same name that musclesim never wrote: refused, nothing written.
    let other = d.join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("ankle.urdf"), "someone's robot").unwrap();
    let before = tree(&d);
    let o = scale_to(&u, &x, &other);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("did not write it"), "{}", text(&o));
    assert_eq!(tree(&d), before);
    let _ = std::fs::remove_dir_all(&d);
}

fn inspect_csv(out: &Path) -> Output {
    run(&[
        "inspect",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
        "--joint",
        "ankle_r",
        "--step-deg",
        "30",
        "--csv",
        s(out),
    ])
}

#[test]
fn a_symlink_at_a_single_file_output_is_replaced_not_written_through() {
    let d = tmp("symlink");
    let victim = d.join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    let link = d.join("arms.csv");
    std::os::unix::fs::symlink(&victim, &link).unwrap();
    let o = inspect_csv(&link);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
    let m = std::fs::symlink_metadata(&link).unwrap();
    assert!(m.is_file(), "the link is now the written file");
    assert!(std::fs::read_to_string(&link).unwrap().contains("ankle_r"));
    // The same for simulate --out.
    let link = d.join("run.csv");
    std::os::unix::fs::symlink(&victim, &link).unwrap();
    let o = run(&[
        "simulate",
        "tests/data/dynamics/double_pendulum.urdf",
        "--t-end",
        "0.01",
        "--out",
        s(&link),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
    assert!(std::fs::symlink_metadata(&link).unwrap().is_file());
    // No temporary file is left.
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 3);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_fifo_at_a_single_file_output_is_written_into_and_kept() {
    let d = tmp("csv-fifo");
    let fifo = d.join("arms.csv");
    let c = std::ffi::CString::new(s(&fifo)).unwrap();
    // SAFETY: a valid path; mkfifo only creates a node in our temporary folder.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    // Opened for reading first, without blocking, so that the writer finds a reader and the
    // (small) CSV waits in the pipe; a FIFO replaced by a file would leave it empty.
    use std::io::Read;
    use std::os::unix::fs::OpenOptionsExt;
    let mut reader = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(&fifo)
        .unwrap();
    let o = inspect_csv(&fifo);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let mut got = String::new();
    let _ = reader.read_to_string(&mut got);
    assert!(got.contains("ankle_r"), "{got}");
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
    // `--csv /dev/stdout` writes to standard output.
    let o = inspect_csv(Path::new("/dev/stdout"));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("angle_deg,muscle,mt_length_m"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_single_file_output_is_never_an_input_or_a_folder() {
    let d = tmp("single-input");
    let m = model_copy(&d);
    let before = tree(&d);
    let o = run(&[
        "inspect",
        s(&m.join("ankle.urdf")),
        s(&m.join("muscles.xml")),
        "--joint",
        "ankle_r",
        "--svg",
        s(&m.join("muscles.xml")),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("input file"), "{}", text(&o));
    let o = inspect_csv(&m);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert_eq!(tree(&d), before);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn csv_outputs_quote_awkward_muscle_names_and_read_back() {
    // Class 9: a muscle named with a comma and quotes corrupted the CSV header (one name
    // became two columns). Model names may hold anything printable; the CSV writers quote.
    let d = tmp("csv-names");
    let m = model_copy(&d);
    let x = m.join("muscles.xml");
    let name = "dorsi, \"flexors\"";
    let t = std::fs::read_to_string(&x).unwrap().replace(
        "name=\"dorsiflexors\"",
        "name=\"dorsi, &quot;flexors&quot;\"",
    );
    std::fs::write(&x, t).unwrap();
    let out = d.join("run.csv");
    let o = run(&[
        "simulate",
        s(&m.join("ankle.urdf")),
        s(&x),
        "--t-end",
        "0.05",
        "--lock",
        "knee_r=-20deg",
        "--lock",
        "ankle_r=0",
        "--excitation",
        &format!("{name}=1"),
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let csv = std::fs::read_to_string(&out).unwrap();
    let t = musclesim::report::timeseries::Table::from_csv(&csv).unwrap();
    let exc = format!("{name}.excitation");
    let i = t
        .columns
        .iter()
        .position(|c| *c == exc)
        .unwrap_or_else(|| panic!("no column {exc:?} in {:?}", t.columns));
    assert!(t.rows.iter().all(|r| r[i] == 1.0));
    assert!(t.rows.iter().all(|r| r.len() == t.columns.len()));
    // inspect --csv: the muscle field of every row reads back whole.
    let arms = d.join("arms.csv");
    let o = run(&[
        "inspect",
        s(&m.join("ankle.urdf")),
        s(&x),
        "--joint",
        "ankle_r",
        "--step-deg",
        "30",
        "--csv",
        s(&arms),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let recs =
        musclesim::report::csv::records(&std::fs::read_to_string(&arms).unwrap(), ',').unwrap();
    assert!(recs.iter().all(|(_, r)| r.len() == 7), "{recs:?}");
    assert!(recs.iter().any(|(_, r)| r[1] == name));
    let _ = std::fs::remove_dir_all(&d);
}
