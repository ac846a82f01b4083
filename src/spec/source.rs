//! The one door through which musclesim reads input files: [`Sources`].
//!
//! This module implements no equation of Thelen (2003); it is input plumbing. Every input file
//! (URDF, muscle, protocol, excitation and comparison CSV, `paper.toml`) is read by
//! [`Sources::read`]: bounded by [`MAX_FILE_BYTES`] on the bytes read (not on the size the file
//! reports, which is 0 for pipes and devices), refused as UTF-16 or non-UTF-8 text at the first
//! bad byte, and counted per path, so that a test can check that a command reads each file once
//! (and, through [`super::ModelSpec`], parses it once).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::diagnostics::{Diagnostic, Diagnostics, Span};

/// Largest input file read, bytes.
pub const MAX_FILE_BYTES: u64 = crate::limits::MAX_FILE_BYTES;

/// A source text and the name it is reported under.
#[derive(Clone, Debug)]
pub struct TextSource {
    pub name: String,
    pub text: String,
}

/// Why a load failed: the files could not be read (exit 2) or their content is wrong (exit 1).
#[derive(Debug)]
pub enum LoadError {
    Io(Diagnostic),
    Invalid(Diagnostics),
}

impl std::fmt::Display for LoadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LoadError::Io(d) => write!(f, "{d}"),
            LoadError::Invalid(d) => write!(f, "{d}"),
        }
    }
}

impl std::error::Error for LoadError {}

impl From<Diagnostics> for LoadError {
    fn from(d: Diagnostics) -> Self {
        LoadError::Invalid(d)
    }
}

/// The files one command reads, each read counted. One `Sources` per command; shared by
/// reference (it is `Sync`), so worker threads read through it too.
#[derive(Debug, Default)]
pub struct Sources {
    /// Reads so far, by the path as given.
    reads: Mutex<BTreeMap<PathBuf, usize>>,
}

impl Sources {
    pub fn new() -> Sources {
        Sources::default()
    }

    /// Read the text file at `path` (see the module documentation); the source is named by
    /// the path as given.
    pub fn read(&self, path: &Path) -> Result<TextSource, Diagnostic> {
        if let Ok(mut reads) = self.reads.lock() {
            *reads.entry(path.to_path_buf()).or_insert(0) += 1;
        }
        Ok(TextSource {
            name: path.display().to_string(),
            text: read_text(path)?,
        })
    }

    /// How many times each path was read, in path order.
    pub fn reads(&self) -> BTreeMap<PathBuf, usize> {
        self.reads.lock().map(|r| r.clone()).unwrap_or_default()
    }
}

/// Read a text file with the size cap; errors name the file. Prefer [`Sources::read`], which
/// counts the read.
pub fn read_text(path: &Path) -> Result<String, Diagnostic> {
    use std::io::Read;
    let shown = path.display().to_string();
    let io = |e: std::io::Error| {
        Diagnostic::error("io-error", None, format!("cannot read `{shown}`: {e}"))
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(Diagnostic::error(
            "file-too-large",
            None,
            format!(
                "`{shown}` is larger than the {MAX_FILE_BYTES}-byte (64 MiB) limit on input files"
            ),
        ));
    }
    if let Some(order) = utf16_order(&bytes) {
        return Err(utf16_error(&shown, order));
    }
    String::from_utf8(bytes).map_err(|e| not_utf8_error(&shown, &e))
}

/// `not-utf8` at the start of a UTF-16 file.
fn utf16_error(shown: &str, order: &str) -> Diagnostic {
    Diagnostic::error(
        "not-utf8",
        Some(Span {
            file: shown.into(),
            line: 1,
            column: 1,
            offset: 0,
            len: 0,
        }),
        format!("`{shown}` is UTF-16 ({order}) text, not UTF-8"),
    )
    .with_expected("UTF-8 text")
    .with_hint(format!(
        "convert it, for example `iconv -f UTF-16{} -t UTF-8`",
        if order.starts_with("big") { "BE" } else { "LE" }
    ))
}

/// `not-utf8` at the first byte that starts no UTF-8 character.
fn not_utf8_error(shown: &str, e: &std::string::FromUtf8Error) -> Diagnostic {
    let bad = e.utf8_error().valid_up_to();
    // The prefix before the first bad byte is valid UTF-8: count lines and characters in it.
    let prefix = std::str::from_utf8(&e.as_bytes()[..bad]).unwrap_or("");
    let line_start = prefix.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let line = prefix.matches('\n').count() + 1;
    let column = prefix[line_start..].chars().count() + 1;
    Diagnostic::error(
        "not-utf8",
        Some(Span {
            file: shown.into(),
            line: u32::try_from(line).unwrap_or(u32::MAX),
            column: u32::try_from(column).unwrap_or(u32::MAX),
            offset: bad,
            len: 1,
        }),
        format!(
            "`{shown}` is not UTF-8 text: byte 0x{:02x} at line {line}, column {column} \
             starts no UTF-8 character",
            e.as_bytes().get(bad).copied().unwrap_or(0)
        ),
    )
    .with_expected("UTF-8 text")
}

/// Whether a read failure is about the file's content (an input error, exit 1) rather than
/// about reaching the file (I/O, exit 2).
pub fn is_content_error(d: &Diagnostic) -> bool {
    d.code == "not-utf8"
}

/// `Some("little-endian")` / `Some("big-endian")` when `bytes` look like UTF-16: a UTF-16
/// byte-order mark, or (without one) NUL bytes at every other position of the first
/// characters, as ASCII text in UTF-16 has; `None` otherwise.
fn utf16_order(bytes: &[u8]) -> Option<&'static str> {
    match bytes {
        [0xff, 0xfe, ..] => return Some("little-endian"),
        [0xfe, 0xff, ..] => return Some("big-endian"),
        _ => {}
    }
    let head = &bytes[..bytes.len().min(64) & !1];
    if head.len() < 4 {
        return None;
    }
    let pairs = head.chunks_exact(2);
    let n = pairs.len();
    let (mut even_nul, mut odd_nul) = (0, 0);
    for p in pairs {
        even_nul += usize::from(p[0] == 0 && p[1] != 0);
        odd_nul += usize::from(p[1] == 0 && p[0] != 0);
    }
    if odd_nul * 4 >= n * 3 {
        Some("little-endian")
    } else if even_nul * 4 >= n * 3 {
        Some("big-endian")
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_are_counted_per_path() {
        let dir = std::env::temp_dir().join(format!("musclesim-sources-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.txt");
        std::fs::write(&a, "text").unwrap();
        let s = Sources::new();
        assert_eq!(s.read(&a).unwrap().text, "text");
        assert_eq!(s.read(&a).unwrap().name, a.display().to_string());
        assert!(s.read(&dir.join("missing.txt")).is_err());
        let reads = s.reads();
        assert_eq!(reads.get(&a), Some(&2));
        assert_eq!(reads.get(&dir.join("missing.txt")), Some(&1));
        assert_eq!(reads.len(), 2);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn utf16_and_bad_bytes_are_positioned() {
        assert_eq!(utf16_order(&[0xff, 0xfe, b'a', 0]), Some("little-endian"));
        assert_eq!(utf16_order(b"<\0r\0o\0b\0"), Some("little-endian"));
        assert_eq!(utf16_order(b"\0<\0r\0o\0b"), Some("big-endian"));
        assert_eq!(utf16_order(b"<robot>"), None);
        let e = String::from_utf8(b"ab\ncd\xffe".to_vec()).unwrap_err();
        let d = not_utf8_error("f", &e);
        let s = d.span.unwrap();
        assert_eq!((s.line, s.column, s.offset), (2, 3, 5));
    }
}
