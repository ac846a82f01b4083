//! Outputs written whole or not at all.
//!
//! A single file is written to a temporary sibling and renamed over the target. A results
//! folder is built as a temporary sibling folder and swapped in atomically: on Linux with
//! `renameat2(RENAME_EXCHANGE)` (then the old folder, now at the temporary name, is removed);
//! where the target does not exist yet, with a plain rename. An interrupted run leaves the
//! previous results intact.
//!
//! Fault injection for tests: with `MUSCLESIM_FAIL_AFTER_FILES=N` in the environment the
//! writer fails after writing N files, as a crash would; `MUSCLESIM_SLOW_WRITE_MS=M` sleeps M
//! milliseconds before each file, so that a test can kill the process mid-write.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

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

fn tmp_sibling(target: &Path, tag: &str) -> PathBuf {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "out".into());
    let parent = target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    parent.join(format!(".{name}.{tag}.{}", std::process::id()))
}

/// Write one file atomically (temporary sibling, fsync, rename).
pub fn write_file_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let tmp = tmp_sibling(path, "tmp");
    let r = (|| -> std::io::Result<()> {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(e) = r {
        let _ = fs::remove_file(&tmp);
        return Err(err(path, e));
    }
    Ok(())
}

/// A folder being built; `commit` swaps it in place of the target.
pub struct FolderWriter {
    target: PathBuf,
    staging: PathBuf,
    written: usize,
    fail_after: Option<usize>,
    slow_ms: u64,
    committed: bool,
}

impl FolderWriter {
    /// Start building `target` (its parent must exist or be creatable).
    pub fn new(target: &Path) -> Result<Self, OutputError> {
        if let Some(parent) = target.parent().filter(|p| !p.as_os_str().is_empty()) {
            fs::create_dir_all(parent).map_err(|e| err(parent, e))?;
        }
        let staging = tmp_sibling(target, "new");
        if staging.exists() {
            fs::remove_dir_all(&staging).map_err(|e| err(&staging, e))?;
        }
        fs::create_dir(&staging).map_err(|e| err(&staging, e))?;
        let fail_after = std::env::var("MUSCLESIM_FAIL_AFTER_FILES")
            .ok()
            .and_then(|s| s.parse().ok());
        let slow_ms = std::env::var("MUSCLESIM_SLOW_WRITE_MS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(0);
        Ok(FolderWriter {
            target: target.to_path_buf(),
            staging,
            written: 0,
            fail_after,
            slow_ms,
            committed: false,
        })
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
        let p = self.staging.join(rel);
        if let Some(parent) = p.parent() {
            fs::create_dir_all(parent).map_err(|e| err(parent, e))?;
        }
        let r = (|| -> std::io::Result<()> {
            let mut f = fs::File::create(&p)?;
            f.write_all(bytes)?;
            f.sync_all()
        })();
        r.map_err(|e| err(&self.target.join(rel), e))?;
        self.written += 1;
        Ok(())
    }

    pub fn files_written(&self) -> usize {
        self.written
    }

    /// Swap the finished folder into place.
    pub fn commit(mut self) -> Result<(), OutputError> {
        if self.target.exists() {
            exchange(&self.staging, &self.target).map_err(|e| err(&self.target, e))?;
            // The old results are now at the staging name.
            fs::remove_dir_all(&self.staging).map_err(|e| err(&self.staging, e))?;
        } else {
            fs::rename(&self.staging, &self.target).map_err(|e| err(&self.target, e))?;
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for FolderWriter {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.staging);
        }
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
    let aside = tmp_sibling(b, "old");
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

    #[test]
    fn folder_is_replaced_whole() {
        let base = std::env::temp_dir().join(format!("musclesim-out-{}", std::process::id()));
        let _ = fs::remove_dir_all(&base);
        fs::create_dir_all(&base).unwrap();
        let target = base.join("results");
        let mut w = FolderWriter::new(&target).unwrap();
        w.write("a.txt", b"one").unwrap();
        w.commit().unwrap();
        assert_eq!(fs::read(target.join("a.txt")).unwrap(), b"one");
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
}
