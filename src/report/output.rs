//! The output rules (issue 11, classes 1, 2 and 8): one rule per kind of output, all here.
//!
//! - **Every path** a writer writes is first proven to lie inside its output folder by
//!   [`inside`]: a relative path of plain components (no `..`, `.`, root or empty
//!   component) whose existing folders below the output folder are real folders, not
//!   symbolic links. Names are checked when read ([`crate::names`]); this holds regardless.
//! - **No output is, or contains, an input file** ([`check_not_input`]): `reproduce --model X
//!   --out X` or `scale --out` onto the source folder exit 2 with nothing written.
//! - **Results folders** ([`FolderWriter`]: `reproduce --out`, `run --out`) are built in a
//!   hidden staging folder beside the target and swapped in whole (Linux
//!   `renameat2(RENAME_EXCHANGE)`, else a rename). The target is replaced only when it is
//!   absent, an empty folder, or a folder holding musclesim's marker file [`MARKER`] (written
//!   into every results folder; a folder written by 0.1.0 is recognised by its
//!   `results.json`). Anything else (a regular file, a device, a FIFO, a symbolic link, a
//!   folder of other files) is refused before anything is written.
//! - **File sets** ([`write_file_set`]: `scale --out`) create the folder when needed, write
//!   only their own file names and never delete. The manifest [`MANIFEST`] records the
//!   sha256 of every file written; a file that is not in it, or that changed since, is never
//!   overwritten (refused before anything is written).
//! - **Single files** ([`write_file`]: `inspect --csv/--svg`, `simulate --out`) replace only a
//!   regular file, through a temporary sibling and a rename: a symbolic link at the path is
//!   itself replaced, never written through. A path that is (or whose link leads to) a
//!   character device or a FIFO is written into without renaming, so `--csv /dev/stdout` and
//!   `--out >(gzip > run.csv.gz)` work; folders, block devices and sockets are refused.
//! - **Signals.** While a staging folder or a temporary file exists, SIGINT, SIGTERM and SIGHUP
//!   are caught: the writer removes what it staged at its next step (at most one file later)
//!   and the process then dies of the same signal. Staging names carry the host, the PID and
//!   the process start time (`.<name>.new.<host>.<pid>.<start>`), so a staging folder left by
//!   a SIGKILL is removed by a later run only when it is provably from this host and its
//!   process is gone; results folders may sit on a cluster's shared file system, where
//!   another host's staging folder is left alone.
//!
//! Fault injection for tests: with `MUSCLESIM_FAIL_AFTER_FILES=N` in the environment the
//! writer fails after writing N files, as a crash would; `MUSCLESIM_SLOW_WRITE_MS=M` sleeps M
//! milliseconds before each file, so that a test can kill the process mid-write.

use std::collections::BTreeMap;
use std::fs;
use std::io::Write;
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicI32, AtomicUsize, Ordering};

use sha2::{Digest, Sha256};

/// The marker file of a results folder.
pub const MARKER: &str = ".musclesim-results";

/// The provenance manifest of a file set: `sha256  name` lines.
pub const MANIFEST: &str = ".musclesim-files";

/// An error writing outputs, naming the path.
#[derive(Debug, thiserror::Error)]
#[error("cannot write `{path}`: {message}")]
pub struct OutputError {
    pub path: String,
    pub message: String,
}

fn err(path: &Path, e: impl std::fmt::Display) -> OutputError {
    OutputError {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

// ---------------------------------------------------------------------------------------------
// Paths

/// `root/rel`, proven to lie inside `root`: `rel` is relative and made of plain components
/// only, and every folder between `root` and the file that exists already is a real folder
/// (not a symbolic link, which could lead out). Every writer calls this before it writes.
pub fn inside(root: &Path, rel: &str) -> Result<PathBuf, OutputError> {
    let refuse = |why: &str| {
        err(
            &root.join(rel),
            format!("{why}: not inside `{}`", root.display()),
        )
    };
    if rel.is_empty() || rel.contains('\0') {
        return Err(refuse("an empty or invalid file name"));
    }
    let p = Path::new(rel);
    let parts: Vec<Component> = p.components().collect();
    // `components` drops `.` in the middle and a trailing `/`: compare with the raw text.
    if parts.len() != rel.split('/').count() {
        return Err(refuse("a file name with an empty or `.` component"));
    }
    let mut at = root.to_path_buf();
    for (i, c) in parts.iter().enumerate() {
        let Component::Normal(name) = c else {
            return Err(refuse("a file name with a `..`, `.` or root component"));
        };
        at.push(name);
        if i + 1 < parts.len() {
            match fs::symlink_metadata(&at) {
                Ok(m) if m.is_dir() => {}
                Ok(_) => return Err(refuse("a folder on the way is a link or a file")),
                Err(_) => {}
            }
        }
    }
    Ok(at)
}

/// `path` made absolute without resolving its last component (which may not exist yet or be a
/// link): the canonical parent joined with the file name.
fn absolute(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = fs::canonicalize(path) {
        // An existing path: compare as resolved, unless it is a link (the link is the output).
        if !fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
            return Some(p);
        }
    }
    let name = path.file_name()?;
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    Some(absolute(parent)?.join(name))
}

/// Refuse an output path that is, or contains, one of the `inputs` (files the command read).
pub fn check_not_input(out: &Path, inputs: &[PathBuf]) -> Result<(), OutputError> {
    let Some(o) = absolute(out) else {
        return Ok(());
    };
    for i in inputs {
        let Ok(i) = fs::canonicalize(i) else { continue };
        if i == o {
            return Err(err(out, "it is an input file of this command"));
        }
        if i.starts_with(&o) {
            return Err(err(
                out,
                format!("it contains the input file `{}`", i.display()),
            ));
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Staging names and stale staging folders

/// This host's name (`unknown` when it cannot be read).
fn host() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: the buffer is valid for its length; gethostname writes at most that much.
    let r = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
    let n = buf.iter().position(|b| *b == 0).unwrap_or(buf.len());
    let h = String::from_utf8_lossy(&buf[..n]).to_string();
    let h: String = h
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if r != 0 || h.is_empty() {
        "unknown".into()
    } else {
        h
    }
}

/// The start time of process `pid` (clock ticks since boot, field 22 of `/proc/PID/stat`),
/// `None` when there is no such process (or no `/proc`).
fn start_time(pid: u32) -> Option<u64> {
    let stat = fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may hold spaces: skip past it.
    let rest = &stat[stat.rfind(')')? + 1..];
    rest.split_whitespace().nth(19)?.parse().ok()
}

/// `.<name>.<tag>.<host>.<pid>.<start>` beside `target`.
fn staging_sibling(target: &Path, tag: &str) -> PathBuf {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "out".into());
    let pid = std::process::id();
    let start = start_time(pid).unwrap_or(0);
    parent_of(target).join(format!(".{name}.{tag}.{}.{pid}.{start}", host()))
}

fn parent_of(p: &Path) -> &Path {
    p.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Whether the staging entry `entry` (a file name beside `target`, made by
/// [`staging_sibling`] with `tag`) is provably stale: from this host, and its process is gone
/// (no such PID, or a process of that PID that started at another time).
fn is_stale(target_name: &str, tag: &str, entry: &str) -> bool {
    let Some(rest) = entry.strip_prefix(&format!(".{target_name}.{tag}.")) else {
        return false;
    };
    let mut it = rest.rsplitn(3, '.');
    let (Some(start), Some(pid), Some(h)) = (it.next(), it.next(), it.next()) else {
        return false;
    };
    let (Ok(start), Ok(pid)) = (start.parse::<u64>(), pid.parse::<u32>()) else {
        return false;
    };
    if h != host() || pid == std::process::id() {
        return false;
    }
    match start_time(pid) {
        None => {
            // No /proc entry: gone, if /proc works at all on this system.
            Path::new("/proc/self/stat").exists()
        }
        Some(s) => s != start,
    }
}

/// Remove the stale staging folders and temporary files of `target` (see [`is_stale`]).
fn remove_stale(target: &Path, tag: &str) {
    let Some(name) = target.file_name().map(|n| n.to_string_lossy().to_string()) else {
        return;
    };
    let Ok(entries) = fs::read_dir(parent_of(target)) else {
        return;
    };
    for e in entries.flatten() {
        let entry = e.file_name().to_string_lossy().to_string();
        if is_stale(&name, tag, &entry) {
            let p = e.path();
            let _ = if p.is_dir() && !p.is_symlink() {
                fs::remove_dir_all(&p)
            } else {
                fs::remove_file(&p)
            };
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Signals

/// The signal caught while something was staged (0: none).
static PENDING: AtomicI32 = AtomicI32::new(0);
/// How many writers have something staged right now.
static STAGED: AtomicUsize = AtomicUsize::new(0);

const SIGNALS: [libc::c_int; 3] = [libc::SIGINT, libc::SIGTERM, libc::SIGHUP];

extern "C" fn on_signal(sig: libc::c_int) {
    if STAGED.load(Ordering::SeqCst) == 0 {
        // Nothing staged: die of the signal as without a handler.
        die_of(sig);
    }
    PENDING.store(sig, Ordering::SeqCst);
}

/// Restore the default action of `sig` and raise it (async-signal-safe calls only).
fn die_of(sig: libc::c_int) {
    // SAFETY: signal and raise are async-signal-safe; the default action terminates.
    unsafe {
        libc::signal(sig, libc::SIG_DFL);
        libc::raise(sig);
    }
}

fn install_handlers() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        for sig in SIGNALS {
            // SAFETY: the handler only reads and writes atomics and calls async-signal-safe
            // functions; sigaction is given a zeroed, then filled, struct.
            unsafe {
                let mut sa: libc::sigaction = std::mem::zeroed();
                sa.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as usize;
                sa.sa_flags = libc::SA_RESTART;
                libc::sigemptyset(&mut sa.sa_mask);
                // A signal the parent set to be ignored (nohup) stays ignored.
                let mut old: libc::sigaction = std::mem::zeroed();
                libc::sigaction(sig, std::ptr::null(), &mut old);
                if old.sa_sigaction != libc::SIG_IGN {
                    libc::sigaction(sig, &sa, std::ptr::null_mut());
                }
            }
        }
    });
}

/// Something staged on disk (a folder or a temporary file), removed when dropped uncommitted
/// and when a caught signal is acted on.
struct Staged {
    path: PathBuf,
    active: bool,
}

impl Staged {
    fn new(path: PathBuf) -> Self {
        install_handlers();
        STAGED.fetch_add(1, Ordering::SeqCst);
        Staged { path, active: true }
    }

    fn remove(&self) {
        let _ = match fs::symlink_metadata(&self.path) {
            Ok(m) if m.is_dir() => fs::remove_dir_all(&self.path),
            Ok(_) => fs::remove_file(&self.path),
            Err(_) => Ok(()),
        };
    }

    /// When a signal was caught: remove what is staged and die of that signal.
    fn check_signal(&mut self) {
        let sig = PENDING.load(Ordering::SeqCst);
        if sig != 0 {
            self.remove();
            self.release();
            die_of(sig);
        }
    }

    /// Nothing is staged any more (committed or removed).
    fn release(&mut self) {
        if self.active {
            self.active = false;
            STAGED.fetch_sub(1, Ordering::SeqCst);
        }
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if self.active {
            self.remove();
            self.release();
        }
        let sig = PENDING.load(Ordering::SeqCst);
        if sig != 0 && STAGED.load(Ordering::SeqCst) == 0 {
            die_of(sig);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Single files

/// Write one file whole: through a temporary sibling, fsync and a rename over a regular file,
/// a symbolic link (replaced, never written through) or nothing; into a character device or
/// FIFO (directly, without renaming). Refuses folders, block devices and sockets, and any
/// path in `inputs`.
pub fn write_file(path: &Path, bytes: &[u8], inputs: &[PathBuf]) -> Result<(), OutputError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .ok_or_else(|| err(path, "it does not name a file"))?;
    let path = &inside(parent_of(path), &name)?;
    check_not_input(path, inputs)?;
    use std::os::unix::fs::FileTypeExt;
    if let Ok(m) = fs::symlink_metadata(path) {
        let t = m.file_type();
        // Where a link leads decides only for devices and FIFOs (`/dev/stdout`).
        let target = if t.is_symlink() {
            fs::metadata(path).ok().map(|m| m.file_type())
        } else {
            Some(t)
        };
        if let Some(tt) = target {
            if tt.is_char_device() || tt.is_fifo() {
                let r = fs::OpenOptions::new()
                    .write(true)
                    .open(path)
                    .and_then(|mut f| f.write_all(bytes));
                return r.map_err(|e| err(path, e));
            }
        }
        if !t.is_symlink() {
            if t.is_dir() {
                return Err(err(path, "it is a folder"));
            }
            if !t.is_file() {
                return Err(err(
                    path,
                    "it is a block device or socket, not a regular file",
                ));
            }
        }
    }
    remove_stale(path, "tmp");
    let tmp = staging_sibling(path, "tmp");
    let mut staged = Staged::new(tmp.clone());
    let r = (|| -> std::io::Result<()> {
        let mut f = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    r.map_err(|e| err(path, e))?;
    staged.check_signal();
    fs::rename(&tmp, path).map_err(|e| err(path, e))?;
    staged.release();
    Ok(())
}

/// [`write_file`] with no inputs to protect (kept for callers that read none).
pub fn write_file_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_file(path, bytes, &[])
}

// ---------------------------------------------------------------------------------------------
// File sets

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The manifest of `dir`: file name -> sha256 (empty when there is none).
fn read_manifest(dir: &Path) -> Result<BTreeMap<String, String>, OutputError> {
    let p = dir.join(MANIFEST);
    let text = match fs::symlink_metadata(&p) {
        Err(_) => return Ok(BTreeMap::new()),
        Ok(m) if !m.is_file() => return Err(err(&p, "the manifest is not a regular file")),
        Ok(_) => fs::read_to_string(&p).map_err(|e| err(&p, e))?,
    };
    let mut map = BTreeMap::new();
    for line in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let (hash, name) = line.split_once("  ").ok_or_else(|| {
            err(
                &p,
                format!("a manifest line is not `sha256  name`: `{line}`"),
            )
        })?;
        map.insert(name.to_string(), hash.to_string());
    }
    Ok(map)
}

/// Write `files` (name, contents) into `dir`, creating it when needed, by the file-set rule:
/// only these names, never a delete, and never over a file that the manifest does not list
/// with its current contents. Everything is checked before the first write.
pub fn write_file_set(
    dir: &Path,
    files: &[(&str, &[u8])],
    inputs: &[PathBuf],
) -> Result<Vec<PathBuf>, OutputError> {
    match fs::symlink_metadata(dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => return Err(err(dir, "it exists and is not a folder")),
        Err(_) => fs::create_dir_all(dir).map_err(|e| err(dir, e))?,
    }
    let mut manifest = read_manifest(dir)?;
    let mut paths = Vec::new();
    for (k, (name, _)) in files.iter().enumerate() {
        // The manifest is the set's own record, and two files of one set cannot share a name:
        // either would make the set's last write replace an earlier one.
        if *name == MANIFEST {
            return Err(err(
                &dir.join(name),
                format!("`{MANIFEST}` is musclesim's record of the folder: choose another name"),
            ));
        }
        if files[..k].iter().any(|(n, _)| n == name) {
            return Err(err(
                &dir.join(name),
                "two outputs of one command have this name",
            ));
        }
        let p = inside(dir, name)?;
        check_not_input(&p, inputs)?;
        match fs::symlink_metadata(&p) {
            Err(_) => {}
            Ok(m) if !m.is_file() => {
                return Err(err(&p, "it exists and is not a regular file"));
            }
            Ok(_) => {
                let now = fs::read(&p).map_err(|e| err(&p, e))?;
                match manifest.get(*name) {
                    None => {
                        return Err(err(
                            &p,
                            format!("it exists and musclesim did not write it (it is not in `{MANIFEST}`): move it away or choose another folder"),
                        ))
                    }
                    Some(h) if *h != sha256_hex(&now) => {
                        return Err(err(
                            &p,
                            "it changed since musclesim wrote it: move it away or choose another folder",
                        ))
                    }
                    Some(_) => {}
                }
            }
        }
        paths.push(p);
    }
    for ((name, bytes), p) in files.iter().zip(&paths) {
        write_file(p, bytes, inputs)?;
        manifest.insert(name.to_string(), sha256_hex(bytes));
        let mut text = String::from("# files written by musclesim, with their sha256\n");
        for (n, h) in &manifest {
            text.push_str(&format!("{h}  {n}\n"));
        }
        write_file(&inside(dir, MANIFEST)?, text.as_bytes(), &[])?;
    }
    Ok(paths)
}

// ---------------------------------------------------------------------------------------------
// Results folders

/// Whether `dir` (an existing folder) may be replaced whole: empty, or holding the marker, or
/// a results folder of musclesim 0.1.0 (recognised by its `results.json`).
fn is_replaceable(dir: &Path) -> Result<bool, OutputError> {
    let mut entries = fs::read_dir(dir).map_err(|e| err(dir, e))?.peekable();
    if entries.peek().is_none() {
        return Ok(true);
    }
    Ok([MARKER, "results.json"]
        .iter()
        .any(|f| fs::symlink_metadata(dir.join(f)).is_ok_and(|m| m.is_file())))
}

/// Whether `target` may become a results folder (checked before any work, and again when the
/// folder is written): absent, or a replaceable folder ([`is_replaceable`]), and neither an
/// input file nor holding one.
pub fn check_results_target(target: &Path, inputs: &[PathBuf]) -> Result<(), OutputError> {
    check_not_input(target, inputs)?;
    match fs::symlink_metadata(target) {
        Err(_) => Ok(()),
        Ok(m) if m.file_type().is_symlink() => Err(err(
            target,
            "it is a symbolic link: give the folder it leads to, or a new folder",
        )),
        Ok(m) if !m.is_dir() => Err(err(
            target,
            "it exists and is not a folder: a results folder replaces only a results folder",
        )),
        Ok(_) if !is_replaceable(target)? => Err(err(
            target,
            format!("the folder holds files and is not a musclesim results folder (it has no `{MARKER}`): nothing was touched; give an empty or new folder"),
        )),
        Ok(_) => Ok(()),
    }
}

/// A results folder being built; `commit` swaps it in place of the target.
pub struct FolderWriter {
    target: PathBuf,
    staging: Staged,
    written: usize,
    fail_after: Option<usize>,
    slow_ms: u64,
}

impl FolderWriter {
    /// Start building `target` (its parent must exist or be creatable) by the results-folder
    /// rule, refusing a target that is not replaceable or that is or holds one of `inputs`.
    pub fn new(target: &Path) -> Result<Self, OutputError> {
        Self::with_inputs(target, &[])
    }

    /// [`FolderWriter::new`], refusing a target that is or contains one of `inputs`.
    pub fn with_inputs(target: &Path, inputs: &[PathBuf]) -> Result<Self, OutputError> {
        check_results_target(target, inputs)?;
        let parent = parent_of(target);
        fs::create_dir_all(parent).map_err(|e| err(parent, e))?;
        remove_stale(target, "new");
        remove_stale(target, "old");
        let path = staging_sibling(target, "new");
        fs::create_dir(&path).map_err(|e| err(&path, e))?;
        let staging = Staged::new(path);
        let fail_after = std::env::var("MUSCLESIM_FAIL_AFTER_FILES")
            .ok()
            .and_then(|s| s.parse().ok());
        let slow_ms = std::env::var("MUSCLESIM_SLOW_WRITE_MS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(0);
        let mut w = FolderWriter {
            target: target.to_path_buf(),
            staging,
            written: 0,
            fail_after,
            slow_ms,
        };
        w.put(MARKER, format!("musclesim {} results folder: `--out` replaces a folder only when it holds this file\n", env!("CARGO_PKG_VERSION")).as_bytes())?;
        Ok(w)
    }

    /// Write a file at `rel` inside the folder.
    pub fn write(&mut self, rel: &str, bytes: &[u8]) -> Result<(), OutputError> {
        if let Some(n) = self.fail_after {
            if self.written >= n {
                return Err(err(
                    &self.target.join(rel),
                    format!("fault injected after {n} files (MUSCLESIM_FAIL_AFTER_FILES)"),
                ));
            }
        }
        if self.slow_ms > 0 {
            std::thread::sleep(std::time::Duration::from_millis(self.slow_ms));
        }
        self.put(rel, bytes)?;
        self.written += 1;
        Ok(())
    }

    fn put(&mut self, rel: &str, bytes: &[u8]) -> Result<(), OutputError> {
        self.staging.check_signal();
        let p = inside(&self.staging.path, rel)?;
        if let Some(parent) = p.parent() {
            fs::create_dir_all(parent).map_err(|e| err(parent, e))?;
        }
        let r = (|| -> std::io::Result<()> {
            let mut f = fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&p)?;
            f.write_all(bytes)?;
            f.sync_all()
        })();
        r.map_err(|e| err(&self.target.join(rel), e))?;
        self.staging.check_signal();
        Ok(())
    }

    /// The files written so far (the marker not counted).
    pub fn files_written(&self) -> usize {
        self.written
    }

    /// Swap the finished folder into place.
    pub fn commit(mut self) -> Result<(), OutputError> {
        self.staging.check_signal();
        let staging = self.staging.path.clone();
        match fs::symlink_metadata(&self.target) {
            Ok(m) => {
                // Checked again: the target may have changed while the results were computed.
                if m.file_type().is_symlink() || !m.is_dir() || !is_replaceable(&self.target)? {
                    return Err(err(
                        &self.target,
                        "it changed into something that is not a results folder while musclesim ran: nothing was touched",
                    ));
                }
                exchange(&staging, &self.target).map_err(|e| err(&self.target, e))?;
                // The old results are now at the staging name; removing them is what is left
                // (a signal now only removes them sooner).
                fs::remove_dir_all(&staging).map_err(|e| err(&staging, e))?;
            }
            Err(_) => fs::rename(&staging, &self.target).map_err(|e| err(&self.target, e))?,
        }
        self.staging.release();
        Ok(())
    }
}

#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let ca = CString::new(a.as_os_str().as_bytes())?;
    let cb = CString::new(b.as_os_str().as_bytes())?;
    // SAFETY: both paths are valid NUL-terminated strings; renameat2 only reads them.
    let r = unsafe {
        libc::syscall(
            libc::SYS_renameat2,
            libc::AT_FDCWD,
            ca.as_ptr(),
            libc::AT_FDCWD,
            cb.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    // Not atomic: move the old folder aside, move the new one in, and put the old one at `a`.
    let aside = staging_sibling(b, "old");
    fs::rename(b, &aside)?;
    if let Err(e) = fs::rename(a, b) {
        let _ = fs::rename(&aside, b);
        return Err(e);
    }
    fs::rename(&aside, a)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base(name: &str) -> PathBuf {
        let base =
            std::env::temp_dir().join(format!("musclesim-out-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&base);
        fs::create_dir_all(&base).unwrap();
        base
    }

    #[test]
    fn folder_is_replaced_whole() {
        let base = base("whole");
        let target = base.join("results");
        let mut w = FolderWriter::new(&target).unwrap();
        w.write("a.txt", b"one").unwrap();
        w.commit().unwrap();
        assert_eq!(fs::read(target.join("a.txt")).unwrap(), b"one");
        assert!(target.join(MARKER).is_file());
        // A second run replaces it; an unfinished run leaves it.
        let mut w = FolderWriter::new(&target).unwrap();
        w.write("b.txt", b"two").unwrap();
        drop(w);
        assert!(target.join("a.txt").exists());
        assert!(!target.join("b.txt").exists());
        let mut w = FolderWriter::new(&target).unwrap();
        w.write("b.txt", b"two").unwrap();
        w.commit().unwrap();
        assert!(!target.join("a.txt").exists());
        assert_eq!(fs::read(target.join("b.txt")).unwrap(), b"two");
        // No staging folders are left behind.
        let left: Vec<_> = fs::read_dir(&base).unwrap().collect();
        assert_eq!(left.len(), 1);
        fs::remove_dir_all(&base).unwrap();
    }

    /// A set never writes over its own manifest, nor one name twice (the second write would
    /// replace the first and the command still report both).
    #[test]
    fn file_set_refuses_the_manifest_name_and_a_name_twice() {
        let base = base("set-names");
        let e = write_file_set(&base, &[(MANIFEST, b"x".as_slice())], &[]).unwrap_err();
        assert!(e.to_string().contains("record of the folder"), "{e}");
        let e =
            write_file_set(&base, &[("a.txt", b"1".as_slice()), ("a.txt", b"2")], &[]).unwrap_err();
        assert!(e.to_string().contains("two outputs"), "{e}");
        assert!(!base.join("a.txt").exists() && !base.join(MANIFEST).exists());
        fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn inside_refuses_every_way_out() {
        let base = base("inside");
        for rel in [
            "",
            "..",
            "../x",
            "a/../../x",
            "/etc/passwd",
            "a//b",
            "./a",
            "a/./b",
            "a/",
            "series/x/../../../../victim_data.csv",
        ] {
            assert!(inside(&base, rel).is_err(), "{rel:?}");
        }
        assert_eq!(inside(&base, "a/b.csv").unwrap(), base.join("a/b.csv"));
        // A link on the way could lead anywhere.
        std::os::unix::fs::symlink("/", base.join("up")).unwrap();
        assert!(inside(&base, "up/x").is_err());
        fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn staging_names_carry_host_pid_and_start() {
        let s = staging_sibling(Path::new("/x/results"), "new");
        let name = s.file_name().unwrap().to_string_lossy().to_string();
        let pid = std::process::id();
        let start = start_time(pid).unwrap();
        assert_eq!(name, format!(".results.new.{}.{pid}.{start}", host()));
        // Ours (alive) is not stale; another host's never is; a dead PID of this host is.
        assert!(!is_stale("results", "new", &name));
        assert!(!is_stale("results", "new", ".results.new.elsewhere.1.1"));
        assert!(is_stale(
            "results",
            "new",
            &format!(".results.new.{}.4194304999.7", host())
        ));
        // PID 1 is alive but started at another time than 1 tick: stale only if so.
        let init = start_time(1).unwrap();
        assert!(!is_stale(
            "results",
            "new",
            &format!(".results.new.{}.1.{init}", host())
        ));
        assert!(is_stale(
            "results",
            "new",
            &format!(".results.new.{}.1.{}", host(), init + 1)
        ));
        assert!(!is_stale("other", "new", &name));
    }
}
