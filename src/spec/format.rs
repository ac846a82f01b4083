//! Versioned file formats: each file's root element carries `format="N"`; every change to a
//! format bumps N, a reader reads every version from its oldest to its current one, and a file
//! of another version is the positioned error `unsupported-format` naming the versions this
//! musclesim reads. One [`FormatVersions`] per file kind (the muscle file's is
//! [`crate::spec::muscles::FORMATS`]); the protocol file and `paper.toml` can use the same.

use super::reader::{AttrReader, Spanned};
use crate::diagnostics::{Diagnostic, Diagnostics};

/// The versions of one file format this musclesim reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FormatVersions {
    /// The file kind, for messages (`muscle file`).
    pub what: &'static str,
    /// The oldest version still read.
    pub oldest: u32,
    /// The version this musclesim writes (the newest it reads).
    pub current: u32,
}

impl FormatVersions {
    /// `1`, or `1 to 3`.
    pub fn supported(&self) -> String {
        if self.oldest == self.current {
            self.current.to_string()
        } else {
            format!("{} to {}", self.oldest, self.current)
        }
    }

    /// The version `v` (as written, a number) if it is one this musclesim reads; else the
    /// error `unsupported-format` at its span.
    pub fn check(&self, v: &Spanned<f64>, d: &mut Diagnostics) -> Option<u32> {
        let n = v.value;
        let known = n.fract() == 0.0 && n >= f64::from(self.oldest) && n <= f64::from(self.current);
        if known {
            // In range of two u32 and integral: the conversion is exact.
            return Some(n as u32);
        }
        let newer = n > f64::from(self.current);
        d.push(
            Diagnostic::error(
                "unsupported-format",
                Some(v.span.clone()),
                format!(
                    "format version {n} is not supported: this musclesim reads {} format {}",
                    self.what,
                    self.supported()
                ),
            )
            .with_expected(format!("format=\"{}\"", self.current))
            .with_hint(if newer {
                "the file is newer than this musclesim: update musclesim"
            } else {
                "format versions are whole numbers"
            }),
        );
        None
    }

    /// Read and check the required `format` attribute of a root element.
    pub fn read(&self, r: &mut AttrReader, d: &mut Diagnostics) -> Option<u32> {
        let v = r.required_number("format", d)?;
        self.check(&v, d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::Span;

    fn at(value: f64) -> Spanned<f64> {
        Spanned {
            value,
            span: Span {
                file: "f.xml".into(),
                line: 3,
                column: 26,
                offset: 0,
                len: 1,
            },
        }
    }

    #[test]
    fn reads_every_version_from_the_oldest() {
        let f = FormatVersions {
            what: "test file",
            oldest: 1,
            current: 3,
        };
        let mut d = Diagnostics::new();
        assert_eq!(f.check(&at(1.0), &mut d), Some(1));
        assert_eq!(f.check(&at(3.0), &mut d), Some(3));
        assert!(d.is_empty());
        for bad in [0.0, 4.0, 2.5, -1.0] {
            assert_eq!(f.check(&at(bad), &mut d), None);
        }
        assert_eq!(
            d.iter().filter(|x| x.code == "unsupported-format").count(),
            4
        );
        let text = d.iter().next().unwrap().to_string();
        assert!(text.contains("reads test file format 1 to 3"), "{text}");
        assert_eq!(FormatVersions { oldest: 3, ..f }.supported(), "3");
    }
}
