//! Recorded motion: one coordinate's position against time, read from an OpenSim storage file
//! (`.mot`, `.sto`) or a CSV table, for `simulate --prescribe COORD=FILE[:COLUMN]`.
//!
//! **OpenSim storage** (`.mot`, `.sto`; the format of OpenSim's `Storage` and
//! `STOFileAdapter`): header lines up to a line `endheader`, among them `inDegrees=yes` or
//! `inDegrees=no` (required here: a file that does not say its unit is refused rather than
//! guessed), then a line of column labels, the first `time`, then rows of numbers. Fields are
//! separated by tabs when the label line has a tab, else by white space. `inDegrees=yes` means
//! the rotational columns are degrees (translations stay metres, as in OpenSim).
//!
//! **CSV**: blank lines and `#` comments skipped; the first other row names the columns, the
//! first `time`; every later row is numbers. A column whose name ends in `_deg` is in degrees,
//! any other in rad or m.
//!
//! Only the time column and the column used are read into memory (two numbers a row, whatever
//! the width of the file); every row must have as many fields as there are labels. Times are s,
//! finite, strictly increasing by at least [`MIN_TIME_STEP`]; values finite; both within
//! +-[`MAX_MAGNITUDE`]; at least [`MIN_ROWS`] rows (the cubic spline's end conditions use four
//! knots); at most [`crate::limits::MAX_MOTION_ROWS`] rows,
//! [`crate::limits::MAX_MOTION_COLUMNS`] columns and [`crate::limits::MAX_LINE_BYTES`] bytes a
//! line. Every fault is a diagnostic at its line and column; at most [`MAX_ERRORS`] are
//! collected.

use std::path::Path;

use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, LineIndex, Span};
use crate::limits::{MAX_LINE_BYTES, MAX_MOTION_COLUMNS, MAX_MOTION_ROWS};

/// Fewest rows of a motion: the spline's end conditions fit a cubic through four knots.
pub const MIN_ROWS: usize = 4;
/// Smallest time step between rows, s (the spline raises smaller knot spacings to this,
/// `geometry::function`'s `TINY_SPACING`, so a smaller one would be silently changed).
pub const MIN_TIME_STEP: f64 = 1e-7;
/// Largest magnitude of a time (s) or a value (rad, m or degrees).
pub const MAX_MAGNITUDE: f64 = 1e6;
/// Errors collected before reading stops.
pub const MAX_ERRORS: usize = 100;

/// The two file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MotionFormat {
    /// OpenSim storage, `.mot` or `.sto`.
    Storage,
    /// `.csv`.
    Csv,
}

impl MotionFormat {
    /// The format of a file by its extension, or `None` for another extension.
    pub fn of_path(path: &Path) -> Option<MotionFormat> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("mot" | "sto") => Some(MotionFormat::Storage),
            Some("csv") => Some(MotionFormat::Csv),
            _ => None,
        }
    }
}

/// One column of a motion file against time.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionSeries {
    /// The label of the column read.
    pub column: String,
    /// Times, s, strictly increasing.
    pub t: Vec<f64>,
    /// The column's values as written (degrees when `in_degrees`, else rad or m).
    pub values: Vec<f64>,
    /// The file says the column is in degrees (`inDegrees=yes`, or a CSV `_deg` column).
    pub in_degrees: bool,
    /// The first and last time fields, for diagnostics about the covered range.
    pub first_time: Span,
    pub last_time: Span,
}

impl MotionSeries {
    /// The series covers the run from 0 to `t_end` s; else `motion-too-short` at the first or
    /// last time (the spline is never extrapolated).
    pub fn check_covers(&self, t_end: f64, what: &str) -> Result<(), Diagnostic> {
        let (t0, t1) = (self.t[0], self.t[self.t.len() - 1]);
        let (span, found) = if t0 > 0.0 {
            (&self.first_time, format!("the data start at {t0} s"))
        } else if t1 < t_end {
            (&self.last_time, format!("the data end at {t1} s"))
        } else {
            return Ok(());
        };
        Err(Diagnostic::error(
            "motion-too-short",
            Some(span.clone()),
            format!("{found}, but {what} runs from 0 to {t_end} s"),
        )
        .with_expected(format!("times from 0 (or before) to {t_end} s (or after)"))
        .with_hint("the motion is never extrapolated: shorten the run or give more data"))
    }
}

/// The byte range of `sub` (a subslice of `line`) as an offset in the file.
fn offset_in(line: &str, line_start: usize, sub: &str) -> usize {
    line_start + (sub.as_ptr() as usize - line.as_ptr() as usize)
}

/// The fields of `line` with their file offsets: split at commas (CSV), at tabs (a storage
/// file whose label line has a tab) or at white space; trimmed.
fn fields<'a>(line: &'a str, start: usize, sep: Separator) -> Vec<(usize, &'a str)> {
    let split: Box<dyn Iterator<Item = &'a str>> = match sep {
        Separator::Comma => Box::new(line.split(',')),
        Separator::Tab => Box::new(line.split('\t')),
        Separator::Space => Box::new(line.split_whitespace()),
    };
    split
        .take(MAX_MOTION_COLUMNS + 1)
        .map(|f| {
            let t = f.trim();
            (offset_in(line, start, t), t)
        })
        .collect()
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Separator {
    Comma,
    Tab,
    Space,
}

/// The lines of `text` with the byte offset of each (a `\r` before the `\n` dropped).
fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut offset = 0;
    text.split('\n').map(move |raw| {
        let start = offset;
        offset += raw.len() + 1;
        (start, raw.strip_suffix('\r').unwrap_or(raw))
    })
}

/// At most 40 characters of a field, for a message.
fn clip(s: &str) -> String {
    crate::diagnostics::clip_chars(s, 40).into_owned()
}

/// Header state of a storage file.
#[derive(Default)]
struct StorageHeader {
    ended: bool,
    /// The value of `inDegrees`, once read.
    in_degrees: Option<bool>,
    /// An `inDegrees=` line was seen (a bad value is reported there, not again as missing).
    said: bool,
}

/// The reader's state: the file's index, the diagnostics so far and the samples.
struct Reader<'a> {
    index: LineIndex,
    d: Diagnostics,
    format: MotionFormat,
    storage: StorageHeader,
    /// Column labels and their offsets, once read.
    labels: Vec<(usize, &'a str)>,
    sep: Separator,
    /// The index of the column used.
    column: usize,
    series: MotionSeries,
}

/// Read `column` (the first of `candidates` the file has) of the motion file `text` named
/// `name`. `candidates` is the explicit column when one was given, else the coordinate's name
/// (and, for CSV, the name with `_deg`).
pub fn parse_motion(
    text: &str,
    name: &str,
    format: MotionFormat,
    candidates: &[String],
) -> Result<MotionSeries, Diagnostics> {
    let index = LineIndex::new(name, text);
    let nowhere = index.span(0, 0);
    let mut r = Reader {
        index,
        d: Diagnostics::new(),
        format,
        storage: StorageHeader::default(),
        labels: Vec::new(),
        sep: Separator::Comma,
        column: 0,
        series: MotionSeries {
            column: String::new(),
            t: Vec::new(),
            values: Vec::new(),
            in_degrees: false,
            first_time: nowhere.clone(),
            last_time: nowhere,
        },
    };
    for (start, line) in lines(text) {
        if line.len() > MAX_LINE_BYTES {
            r.error(
                "line-too-long",
                (start, 0),
                format!("a line of {} bytes", line.len()),
                format!("lines of at most {MAX_LINE_BYTES} bytes"),
            );
            return Err(r.d);
        }
        let t = line.trim();
        let comment = format == MotionFormat::Csv && t.starts_with('#');
        if !r.labels.is_empty() {
            if !(t.is_empty() || comment) {
                r.row(start, line);
                if r.series.t.len() > MAX_MOTION_ROWS {
                    return Err(r.d);
                }
            }
        } else if format == MotionFormat::Storage && !r.storage.ended {
            r.header_line(start, line);
        } else if !(t.is_empty() || comment) {
            // Without the labels no row can be read: stop at a bad label line.
            if !r.label_line(start, line, candidates) {
                return Err(r.d);
            }
        }
        // After every line, header lines included: a file of bad lines gives at most
        // MAX_ERRORS diagnostics, never one per line of a 64 MiB file.
        if r.d.len() >= MAX_ERRORS {
            return Err(r.d);
        }
    }
    r.finish(text.len())
}

impl<'a> Reader<'a> {
    fn error(&mut self, code: &'static str, at: (usize, usize), message: String, exp: String) {
        let span = Some(self.index.span(at.0, at.1));
        self.d
            .push(Diagnostic::error(code, span, message).with_expected(exp));
    }

    /// One storage header line (before `endheader`).
    fn header_line(&mut self, start: usize, line: &str) {
        let t = line.trim();
        if t == "endheader" {
            self.storage.ended = true;
            if !self.storage.said {
                self.error(
                    "missing-in-degrees",
                    (offset_in(line, start, t), t.len()),
                    "the header does not say `inDegrees=yes` or `inDegrees=no`".into(),
                    "an `inDegrees=yes` or `inDegrees=no` line before `endheader`".into(),
                );
            }
            self.series.in_degrees = self.storage.in_degrees == Some(true);
            return;
        }
        let Some(v) = t.strip_prefix("inDegrees=") else {
            return;
        };
        if self.storage.said {
            // A second unit line is never resolved by taking the last one.
            self.error(
                "duplicate-in-degrees",
                (offset_in(line, start, t), t.len()),
                "a second `inDegrees=` line".into(),
                "one `inDegrees=yes` or `inDegrees=no` line".into(),
            );
            return;
        }
        self.storage.said = true;
        match v.trim() {
            "yes" => self.storage.in_degrees = Some(true),
            "no" => self.storage.in_degrees = Some(false),
            other => self.error(
                "bad-value",
                (offset_in(line, start, v), v.len()),
                format!("inDegrees `{}` is neither yes nor no", clip(other)),
                "yes or no".into(),
            ),
        }
    }

    /// The column labels: `time` first, no label twice, the column used among them. `false`
    /// when reading must stop (no rows can be read without the labels).
    fn label_line(&mut self, start: usize, line: &'a str, candidates: &[String]) -> bool {
        if self.format == MotionFormat::Storage {
            self.sep = if line.contains('\t') {
                Separator::Tab
            } else {
                Separator::Space
            };
        }
        let labels = fields(line, start, self.sep);
        if labels.len() > MAX_MOTION_COLUMNS {
            let (off, f) = labels[MAX_MOTION_COLUMNS];
            self.error(
                "too-many-columns",
                (off, f.len()),
                format!("more than {MAX_MOTION_COLUMNS} columns"),
                format!("at most {MAX_MOTION_COLUMNS} columns"),
            );
            return false;
        }
        let (off0, first) = labels[0];
        if !first.eq_ignore_ascii_case("time") {
            self.error(
                "no-time-column",
                (off0, first.len()),
                format!("the first column is `{}`, not `time`", clip(first)),
                "a first column `time` (s)".into(),
            );
            return false;
        }
        let mut seen = std::collections::HashMap::new();
        for (off, l) in &labels {
            if let Some(first_at) = seen.insert(*l, *off) {
                let (line_no, col) = self.index.line_col(first_at);
                self.error(
                    "duplicate-column",
                    (*off, l.len()),
                    format!(
                        "column `{}` is named twice (first at {line_no}:{col})",
                        clip(l)
                    ),
                    "each column named once".into(),
                );
                return false;
            }
        }
        let Some(c) = candidates
            .iter()
            .find_map(|c| labels.iter().position(|(_, l)| l == c))
        else {
            self.no_column(&labels, candidates);
            return false;
        };
        self.column = c;
        self.series.column = labels[c].1.to_string();
        if self.format == MotionFormat::Csv {
            self.series.in_degrees = self.series.column.ends_with("_deg");
        }
        self.labels = labels;
        true
    }

    /// `unknown-column` at the label line, naming the columns and the nearest one.
    fn no_column(&mut self, labels: &[(usize, &str)], candidates: &[String]) {
        let names: Vec<&str> = labels.iter().skip(1).map(|(_, l)| *l).collect();
        let wanted = candidates.join("` or `");
        let hint = candidates
            .first()
            .and_then(|c| did_you_mean(c, names.iter().copied()));
        let (off, l) = labels[0];
        let shown = crate::diagnostics::clip_chars(&names.join(", "), 300).into_owned();
        let mut d = Diagnostic::error(
            "unknown-column",
            Some(self.index.span(off, l.len())),
            format!("no column `{wanted}`; the columns are {shown}"),
        )
        .with_expected("a column named as the coordinate, or `FILE:COLUMN`");
        if let Some(h) = hint {
            d = d.with_hint(h);
        }
        self.d.push(d);
    }

    /// One data row: as many fields as labels, a finite increasing time and a finite value.
    fn row(&mut self, start: usize, line: &str) {
        let f = fields(line, start, self.sep);
        if f.len() != self.labels.len() {
            let t = line.trim();
            self.error(
                "wrong-count",
                (offset_in(line, start, t), t.len()),
                format!(
                    "a row of {} field(s) under {} column labels",
                    f.len(),
                    self.labels.len()
                ),
                format!("{} fields", self.labels.len()),
            );
            return;
        }
        let t = self.number(f[0], "time");
        let v = self.number(f[self.column], "value");
        let (Some(t), Some(v)) = (t, v) else {
            return;
        };
        let span = self.index.span(f[0].0, f[0].1.len());
        if let Some(&last) = self.series.t.last() {
            if !(t > last) {
                let m = format!("time {t} does not increase (previous {last})");
                self.error(
                    "time-not-increasing",
                    (f[0].0, f[0].1.len()),
                    m,
                    format!("a time above {last}"),
                );
                return;
            }
            if t - last < MIN_TIME_STEP {
                let m =
                    format!("time {t} is less than {MIN_TIME_STEP:e} s after the previous {last}");
                let e = format!("a time step of at least {MIN_TIME_STEP:e} s");
                self.error("time-step-too-small", (f[0].0, f[0].1.len()), m, e);
                return;
            }
        } else {
            self.series.first_time = span.clone();
        }
        if self.series.t.len() == MAX_MOTION_ROWS {
            let m = format!("more than {MAX_MOTION_ROWS} rows");
            self.error(
                "too-many-samples",
                (f[0].0, f[0].1.len()),
                m,
                format!("at most {MAX_MOTION_ROWS} rows"),
            );
            return;
        }
        self.series.last_time = span;
        self.series.t.push(t);
        self.series.values.push(v);
    }

    /// A field as a finite number within +-MAX_MAGNITUDE, else a diagnostic at it.
    fn number(&mut self, (off, f): (usize, &str), what: &str) -> Option<f64> {
        let at = (off, f.len());
        match f.parse::<f64>() {
            Err(_) => self.error(
                "bad-number",
                at,
                format!("{what} `{}` is not a number", clip(f)),
                "a number such as 0.05 or 1e-3".into(),
            ),
            Ok(x) if !x.is_finite() => self.error(
                "non-finite",
                at,
                format!("{what} `{}` is not finite", clip(f)),
                "a finite number".into(),
            ),
            Ok(x) if x.abs() > MAX_MAGNITUDE => self.error(
                "out-of-range",
                at,
                format!("{what} {x} is beyond +-{MAX_MAGNITUDE:e}"),
                format!("a magnitude of at most {MAX_MAGNITUDE:e}"),
            ),
            Ok(x) => return Some(x),
        }
        None
    }

    /// The end of the file: a header that ended, labels, enough rows.
    fn finish(mut self, end: usize) -> Result<MotionSeries, Diagnostics> {
        if self.format == MotionFormat::Storage && !self.storage.ended {
            self.error(
                "no-endheader",
                (end, 0),
                "the file ends before its `endheader` line".into(),
                "an OpenSim storage header ending in a line `endheader`".into(),
            );
        } else if self.labels.is_empty() && !self.d.has_errors() {
            self.error(
                "no-samples",
                (end, 0),
                "no column labels and no rows".into(),
                "a line of column labels, `time` first, then rows of numbers".into(),
            );
        } else if !self.d.has_errors() && self.series.t.len() < MIN_ROWS {
            self.error(
                "too-few-rows",
                (end, 0),
                format!("{} row(s)", self.series.t.len()),
                format!("at least {MIN_ROWS} rows (the cubic spline's end conditions use four)"),
            );
        }
        if self.d.has_errors() {
            return Err(self.d);
        }
        Ok(self.series)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    const MOT: &str = "walk\nversion=1\nnRows=4\nnColumns=3\ninDegrees=yes\nendheader\n\
                       time\tknee\tankle\n0\t10\t1\n0.1\t20\t2\n0.2\t30\t3\n0.3\t40\t4\n";

    /// A header of bad lines stops at MAX_ERRORS diagnostics (the cap once held for data rows
    /// only: a 64 MiB file of `inDegrees=x` lines made one diagnostic per line).
    #[test]
    fn header_errors_are_capped() {
        let text = "walk\n".to_string() + &"inDegrees=x\n".repeat(10_000) + "endheader\n";
        let d =
            parse_motion(&text, "walk.mot", MotionFormat::Storage, &names(&["knee"])).unwrap_err();
        assert!(d.0.len() <= MAX_ERRORS, "{} diagnostics", d.0.len());
        assert!(d.0.len() >= 2, "{} diagnostics", d.0.len());
    }

    #[test]
    fn storage_file_reads_the_named_column_in_degrees() {
        let s = parse_motion(MOT, "walk.mot", MotionFormat::Storage, &names(&["ankle"])).unwrap();
        assert_eq!(s.column, "ankle");
        assert_eq!(s.t, vec![0.0, 0.1, 0.2, 0.3]);
        assert_eq!(s.values, vec![1.0, 2.0, 3.0, 4.0]);
        assert!(s.in_degrees);
        assert_eq!((s.last_time.line, s.last_time.column), (11, 1));
        let no = MOT.replace("inDegrees=yes", "inDegrees=no");
        let s = parse_motion(&no, "walk.mot", MotionFormat::Storage, &names(&["knee"])).unwrap();
        assert!(!s.in_degrees);
        assert_eq!(s.values, vec![10.0, 20.0, 30.0, 40.0]);
    }

    #[test]
    fn space_separated_storage_and_crlf_lines_read() {
        let text = MOT.replace('\t', "   ").replace('\n', "\r\n");
        let s = parse_motion(&text, "w.sto", MotionFormat::Storage, &names(&["knee"])).unwrap();
        assert_eq!(s.values, vec![10.0, 20.0, 30.0, 40.0]);
    }

    #[test]
    fn csv_takes_the_first_candidate_and_the_deg_suffix() {
        let text = "# recorded\ntime, knee_deg ,hip\n0,1,5\n\n1,2,5\n# mid\n2,3,5\n3,4,5\n";
        let c = names(&["knee", "knee_deg"]);
        let s = parse_motion(text, "k.csv", MotionFormat::Csv, &c).unwrap();
        assert_eq!(s.column, "knee_deg");
        assert!(s.in_degrees);
        assert_eq!(s.values, vec![1.0, 2.0, 3.0, 4.0]);
        let s = parse_motion(text, "k.csv", MotionFormat::Csv, &names(&["hip"])).unwrap();
        assert!(!s.in_degrees);
    }

    #[test]
    fn faults_are_positioned() {
        let codes = |text: &str, f| {
            let d = parse_motion(text, "x", f, &names(&["knee"])).unwrap_err();
            d.iter()
                .map(|d| {
                    let s = d.span.as_ref().unwrap();
                    format!("{} {}:{}", d.code, s.line, s.column)
                })
                .collect::<Vec<_>>()
        };
        let csv = MotionFormat::Csv;
        assert_eq!(
            codes("time,knee\n0,1\n0,2\n", csv),
            ["time-not-increasing 3:1"]
        );
        assert_eq!(codes("time,knee\n0,1\n1,x\n", csv), ["bad-number 3:3"]);
        assert_eq!(codes("time,knee\n0,1\n1,2,3\n", csv), ["wrong-count 3:1"]);
        assert_eq!(codes("t,knee\n", csv), ["no-time-column 1:1"]);
        assert_eq!(codes("time,knee\n0,1\n1,2\n", csv), ["too-few-rows 4:1"]);
        assert_eq!(codes("time,kne\n0,1\n", csv), ["unknown-column 1:1"]);
        assert_eq!(
            codes("time\tknee\n", MotionFormat::Storage),
            ["no-endheader 2:1"]
        );
        let no_unit = "endheader\ntime knee\n0 1\n1 1\n2 1\n3 1\n";
        assert_eq!(
            codes(no_unit, MotionFormat::Storage),
            ["missing-in-degrees 1:1"]
        );
    }

    #[test]
    fn covered_range_is_checked_at_the_end_rows() {
        let s = parse_motion(MOT, "walk.mot", MotionFormat::Storage, &names(&["knee"])).unwrap();
        assert!(s.check_covers(0.3, "the run").is_ok());
        let e = s.check_covers(0.31, "the run").unwrap_err();
        assert_eq!(e.code, "motion-too-short");
        assert_eq!(e.span.unwrap().line, 11);
        let late = MOT.replace("\n0\t10", "\n0.01\t10");
        let s = parse_motion(&late, "w.mot", MotionFormat::Storage, &names(&["knee"])).unwrap();
        assert_eq!(
            s.check_covers(0.3, "the run")
                .unwrap_err()
                .span
                .unwrap()
                .line,
            8
        );
    }
}
