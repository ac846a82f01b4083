//! Names to paths and the output rules (issue 11), as one scenario that the `output_paths`
//! fuzz target runs on random bytes and `tests/it/fuzz_regressions.rs` replays on fixed ones
//! (the test includes this file with `#[path]`, so both run the same checks).
//!
//! A scenario builds a sandbox folder with a pre-existing tree (a victim file outside the
//! output, and at the output path one of: nothing, an empty folder, a folder of user files, a
//! musclesim results folder, a regular file, a symbolic link leading outside, a FIFO), then
//! writes through one of the three writers (results folder, file set, single file) with names
//! taken from the input, and checks:
//! - nothing outside the output path changed, and no staging entry is left beside it;
//! - a folder of user files, a regular file, a link or a FIFO at a results-folder or file-set
//!   output is unchanged (a file set may add its own files beside the user's);
//! - a results folder that was written holds the marker;
//! - every name the path-name rule accepts is proven inside its folder by `inside`, and every
//!   name with a `..` or root component is refused by it.

use std::collections::BTreeMap;
use std::ffi::CString;
use std::fs;
use std::os::unix::ffi::OsStrExt;
use std::os::unix::fs::symlink;
use std::path::{Path, PathBuf};

use musclesim::names::is_path_name;
use musclesim::report::output::{inside, write_file, write_file_set, FolderWriter, MARKER};

/// What stands at the output path before the write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Before {
    Nothing,
    EmptyFolder,
    UserFolder,
    ResultsFolder,
    RegularFile,
    LinkOutside,
    Fifo,
}

/// Which writer the scenario uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Writer {
    ResultsFolder,
    FileSet,
    SingleFile,
}

/// One scenario: the state before, the writer, and the names it writes.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub before: Before,
    pub writer: Writer,
    pub names: Vec<String>,
}

impl Scenario {
    /// Decode fuzz bytes: the first byte picks the state and the writer, the rest is split at
    /// 0xFF into at most eight names (lossy UTF-8, at most 200 bytes each).
    pub fn from_bytes(data: &[u8]) -> Scenario {
        let (head, rest) = data.split_first().map_or((0, &[][..]), |(h, r)| (*h, r));
        let before = match head % 7 {
            0 => Before::Nothing,
            1 => Before::EmptyFolder,
            2 => Before::UserFolder,
            3 => Before::ResultsFolder,
            4 => Before::RegularFile,
            5 => Before::LinkOutside,
            _ => Before::Fifo,
        };
        let writer = match (head / 7) % 3 {
            0 => Writer::ResultsFolder,
            1 => Writer::FileSet,
            _ => Writer::SingleFile,
        };
        let names = rest
            .split(|b| *b == 0xFF)
            .filter(|p| !p.is_empty())
            .take(8)
            .map(|p| String::from_utf8_lossy(&p[..p.len().min(200)]).into_owned())
            .collect();
        Scenario {
            before,
            writer,
            names,
        }
    }
}

/// A file system entry as the checks compare it.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Entry {
    Folder,
    File(Vec<u8>),
    Link(PathBuf),
    Other,
}

/// Every entry below `root` (links not followed), by path.
fn snapshot(root: &Path) -> BTreeMap<PathBuf, Entry> {
    let mut out = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(rd) = fs::read_dir(&dir) else { continue };
        for e in rd.flatten() {
            let p = e.path();
            let Ok(m) = fs::symlink_metadata(&p) else {
                continue;
            };
            let t = m.file_type();
            let entry = if t.is_symlink() {
                Entry::Link(fs::read_link(&p).unwrap_or_default())
            } else if t.is_dir() {
                stack.push(p.clone());
                Entry::Folder
            } else if t.is_file() {
                Entry::File(fs::read(&p).unwrap_or_default())
            } else {
                Entry::Other
            };
            out.insert(p, entry);
        }
    }
    out
}

fn mkfifo(p: &Path) {
    let c = CString::new(p.as_os_str().as_bytes()).expect("no NUL in a sandbox path");
    // SAFETY: `c` is a valid NUL-terminated path; mkfifo only reads it.
    let r = unsafe { libc::mkfifo(c.as_ptr(), 0o600) };
    assert_eq!(r, 0, "mkfifo {}", p.display());
}

/// Lay out the sandbox: `outside/victim.csv`, and at `work/out` the state `before`.
fn lay_out(sandbox: &Path, before: Before) -> PathBuf {
    let _ = fs::remove_dir_all(sandbox);
    fs::create_dir_all(sandbox.join("outside")).expect("sandbox");
    fs::create_dir_all(sandbox.join("work")).expect("sandbox");
    fs::write(sandbox.join("outside/victim.csv"), b"victim data\n").expect("sandbox");
    fs::write(sandbox.join("work/input.xml"), b"<input/>\n").expect("sandbox");
    let out = sandbox.join("work/out");
    match before {
        Before::Nothing => {}
        Before::EmptyFolder => fs::create_dir(&out).expect("sandbox"),
        Before::UserFolder => {
            fs::create_dir(&out).expect("sandbox");
            fs::write(out.join("thesis.tex"), b"\\documentclass{article}\n").expect("sandbox");
        }
        Before::ResultsFolder => {
            fs::create_dir(&out).expect("sandbox");
            fs::write(out.join(MARKER), b"musclesim results\n").expect("sandbox");
            fs::write(out.join("old.csv"), b"old\n").expect("sandbox");
        }
        Before::RegularFile => fs::write(&out, b"user file\n").expect("sandbox"),
        Before::LinkOutside => symlink(sandbox.join("outside"), &out).expect("sandbox"),
        Before::Fifo => mkfifo(&out),
    }
    out
}

/// Run `s` in `sandbox` (created and removed here) and panic on any broken rule.
pub fn check(s: &Scenario, sandbox: &Path) {
    // The path-name rule never lets a name out of its folder.
    // And every name that could lead out (a `..` or root component, an absolute path) is
    // refused by `inside`, which every writer calls: so a way out that would land beyond the
    // sandbox, where the snapshots below cannot see it, is caught too.
    let probe = sandbox.join("probe");
    for n in &s.names {
        if is_path_name(n) {
            let p = inside(&probe, n).unwrap_or_else(|e| panic!("{n:?} is a path name: {e}"));
            assert_eq!(p.parent(), Some(probe.as_path()), "{n:?}");
        }
        let leads_out = n.starts_with('/') || n.split('/').any(|c| c == "..");
        if leads_out {
            assert!(
                inside(&probe, n).is_err(),
                "{n:?} leads out but `inside` took it"
            );
        }
    }
    let out = lay_out(sandbox, s.before);
    let inputs = vec![sandbox.join("work/input.xml")];
    let before = snapshot(sandbox);
    let written = write(s, &out, &inputs);
    let after = snapshot(sandbox);

    // Nothing outside the output path changed or was left behind.
    let outside = |m: &BTreeMap<PathBuf, Entry>| -> BTreeMap<PathBuf, Entry> {
        m.iter()
            .filter(|(p, _)| !p.starts_with(&out))
            .map(|(p, e)| (p.clone(), e.clone()))
            .collect()
    };
    assert_eq!(
        outside(&before),
        outside(&after),
        "{s:?}: something outside {} changed",
        out.display()
    );

    // What the writer must leave alone.
    let protected = matches!(
        s.before,
        Before::UserFolder | Before::RegularFile | Before::LinkOutside | Before::Fifo
    );
    let at_out = |m: &BTreeMap<PathBuf, Entry>| -> BTreeMap<PathBuf, Entry> {
        m.iter()
            .filter(|(p, _)| p.starts_with(&out))
            .map(|(p, e)| (p.clone(), e.clone()))
            .collect()
    };
    match s.writer {
        Writer::ResultsFolder if protected => {
            assert!(!written, "{s:?}: a results folder replaced a user's entry");
            assert_eq!(at_out(&before), at_out(&after), "{s:?}: the output changed");
        }
        Writer::ResultsFolder if written => {
            assert!(
                matches!(after.get(&out.join(MARKER)), Some(Entry::File(_))),
                "{s:?}: a written results folder has no marker"
            );
        }
        Writer::FileSet if protected => {
            for (p, e) in at_out(&before) {
                assert_eq!(after.get(&p), Some(&e), "{s:?}: {} changed", p.display());
            }
        }
        _ => {}
    }
    let _ = fs::remove_dir_all(sandbox);
}

/// Write through the scenario's writer; whether it succeeded.
fn write(s: &Scenario, out: &Path, inputs: &[PathBuf]) -> bool {
    let bytes = b"a,b\n1,2\n";
    match s.writer {
        Writer::ResultsFolder => {
            let Ok(mut w) = FolderWriter::with_inputs(out, inputs) else {
                return false;
            };
            for n in &s.names {
                if w.write(n, bytes).is_err() {
                    return false;
                }
            }
            w.commit().is_ok()
        }
        Writer::FileSet => {
            let files: Vec<(&str, &[u8])> =
                s.names.iter().map(|n| (n.as_str(), &bytes[..])).collect();
            write_file_set(out, &files, inputs).is_ok()
        }
        Writer::SingleFile => {
            // A FIFO at the path would block a writer with no reader: single files into FIFOs
            // are covered by the CLI tests instead.
            s.before != Before::Fifo && write_file(out, bytes, inputs).is_ok()
        }
    }
}
