//! The one diagnostic type every reader and check of musclesim uses.
//!
//! A [`Diagnostic`] carries a stable kebab-case `code` (tests and editors match on it), a
//! severity, the place in a source file (file, 1-based line and column, byte offset), a
//! one-line message, what was expected, and an optional hint. Readers collect every problem
//! of a file into a [`Diagnostics`] list instead of stopping at the first one.
//!
//! Positions come from byte offsets; [`LineIndex`] turns an offset into line and column
//! (columns count characters, not bytes, so a marker lines up under non-ASCII text).

use std::fmt;
use std::sync::Arc;

/// How serious a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// The model cannot be built.
    Error,
    /// The model builds but something looks wrong.
    Warning,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Severity::Error => f.write_str("error"),
            Severity::Warning => f.write_str("warning"),
        }
    }
}

/// A place in a source file.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Span {
    /// The file as the user named it.
    pub file: Arc<str>,
    /// 1-based line.
    pub line: u32,
    /// 1-based column, in characters.
    pub column: u32,
    /// Byte offset of the start in the file.
    pub offset: usize,
    /// Length in bytes of the marked text (0 when unknown).
    pub len: usize,
}

/// One problem found in the input.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Diagnostic {
    /// Stable kebab-case code, for example `unknown-attribute`.
    pub code: &'static str,
    pub severity: Severity,
    /// Where it is; `None` for problems with no place (an unreadable file).
    pub span: Option<Span>,
    /// One line saying what is wrong.
    pub message: String,
    /// What was expected instead, when that can be said.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expected: Option<String>,
    /// A suggestion, for example "did you mean `soleus`?".
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hint: Option<String>,
    /// A warning that the file acknowledges (reported, not repeated as a problem).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub acknowledged: bool,
}

impl Diagnostic {
    pub fn error(code: &'static str, span: Option<Span>, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            severity: Severity::Error,
            span,
            message: message.into(),
            expected: None,
            hint: None,
            acknowledged: false,
        }
    }

    pub fn warning(code: &'static str, span: Option<Span>, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, span, message)
        }
    }

    pub fn with_expected(mut self, expected: impl Into<String>) -> Self {
        self.expected = Some(expected.into());
        self
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

impl fmt::Display for Diagnostic {
    /// `file:line:column: code: message (expected ...)` for errors and
    /// `file:line:column: code: warning: message` for warnings; without the place when
    /// there is none.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(s) = &self.span {
            write!(f, "{}:{}:{}: ", s.file, s.line, s.column)?;
        }
        write!(f, "{}: ", self.code)?;
        if self.severity == Severity::Warning {
            f.write_str("warning: ")?;
        }
        f.write_str(&clip_chars(&self.message, MESSAGE_CHARS))?;
        if let Some(e) = &self.expected {
            write!(f, " (expected {})", clip_chars(e, MESSAGE_CHARS))?;
        }
        if self.acknowledged {
            f.write_str(" [acknowledged]")?;
        }
        Ok(())
    }
}

/// Most characters of a source line shown in an excerpt (a window around the column).
pub const EXCERPT_CHARS: usize = 120;
/// Most characters of a message shown in a diagnostic's line.
pub const MESSAGE_CHARS: usize = 500;

impl Diagnostic {
    /// The diagnostic for a person: the contract line, then (unless `short`, and when its file
    /// is `index`) the source line with a marker under the fault, then the hint. A line longer
    /// than [`EXCERPT_CHARS`] is cut to a window around the column, with `...` where it is
    /// cut; control characters show as `\u{fffd}` (tab as a space), so a binary or UTF-16 file
    /// prints no raw NULs.
    pub fn render(&self, index: Option<&LineIndex>, short: bool) -> String {
        let mut out = self.to_string();
        if short {
            return out;
        }
        if let (Some(s), Some(idx)) = (&self.span, index) {
            if *idx.file() == s.file {
                out.push_str(&excerpt(s, idx));
            }
        }
        if let Some(h) = &self.hint {
            out.push_str(&format!("\n  = hint: {}", clip_chars(h, MESSAGE_CHARS)));
        }
        out
    }
}

/// `\n  |\nN | line\n  | ^^^` for `span` in `idx`, the line clipped to [`EXCERPT_CHARS`].
fn excerpt(s: &Span, idx: &LineIndex) -> String {
    let line = idx.line_text(s.line);
    let col0 = (s.column as usize).saturating_sub(1);
    // The window: up to a third of it before the column.
    let start = col0.saturating_sub(EXCERPT_CHARS / 3);
    let mut shown: String = String::new();
    let mut n = 0;
    let mut more = false;
    for c in line.chars().skip(start) {
        if n == EXCERPT_CHARS {
            more = true;
            break;
        }
        shown.push(match c {
            '\t' => ' ',
            c if c.is_control() => '\u{fffd}',
            c => c,
        });
        n += 1;
    }
    let lead = if start > 0 { "..." } else { "" };
    let tail = if more { "..." } else { "" };
    let at = col0 - start;
    let room = n.saturating_sub(at).max(1);
    let marker_len = if s.len == 0 {
        1
    } else {
        idx.text()
            .get(s.offset..s.offset.saturating_add(s.len))
            .map(|t| t.chars().take_while(|c| *c != '\n').take(room).count())
            .unwrap_or(1)
            .clamp(1, room)
    };
    let gutter = s.line.to_string().len();
    format!(
        "\n{:gutter$} |\n{} | {lead}{shown}{tail}\n{:gutter$} | {}{}",
        "",
        s.line,
        "",
        " ".repeat(lead.len() + at),
        "^".repeat(marker_len),
    )
}

/// `s` cut to `max` characters, saying how many more there were.
pub fn clip_chars(s: &str, max: usize) -> std::borrow::Cow<'_, str> {
    match s.char_indices().nth(max) {
        Some((i, _)) => {
            let rest = s[i..].chars().count();
            format!("{}... ({rest} more characters)", &s[..i]).into()
        }
        None => s.into(),
    }
}

/// Every diagnostic of one run, in the order found.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
#[serde(transparent)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl Diagnostics {
    pub fn new() -> Self {
        Diagnostics(Vec::new())
    }
    pub fn push(&mut self, d: Diagnostic) {
        self.0.push(d);
    }
    pub fn extend(&mut self, other: Diagnostics) {
        self.0.extend(other.0);
    }
    pub fn has_errors(&self) -> bool {
        self.0.iter().any(Diagnostic::is_error)
    }
    pub fn errors(&self) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter().filter(|d| d.is_error())
    }
    pub fn warnings(&self) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter().filter(|d| !d.is_error())
    }
    pub fn iter(&self) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter()
    }
    pub fn len(&self) -> usize {
        self.0.len()
    }
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    /// Sort by file, then position, keeping the order of equal places.
    pub fn sort(&mut self) {
        self.0.sort_by(|a, b| {
            let ka = a.span.as_ref().map(|s| (s.file.clone(), s.offset));
            let kb = b.span.as_ref().map(|s| (s.file.clone(), s.offset));
            ka.cmp(&kb)
        });
    }
}

/// A diagnostic as shown to a person: the first of a run of identical warnings, and where the
/// others are.
#[derive(Clone, Debug, PartialEq)]
pub struct Folded<'a> {
    /// The first occurrence (every diagnostic that is not a repeated warning stands alone).
    pub first: &'a Diagnostic,
    /// The places (line, column) of the repeats after the first, in order.
    pub repeats: Vec<(u32, u32)>,
}

impl Folded<'_> {
    /// `""`, or ` (N times; also at lines 74, 100, ...)` after the first line: the count and, up
    /// to ten, the other lines.
    pub fn suffix(&self) -> String {
        if self.repeats.is_empty() {
            return String::new();
        }
        const SHOWN: usize = 10;
        let mut lines: Vec<String> = self
            .repeats
            .iter()
            .take(SHOWN)
            .map(|(l, _)| l.to_string())
            .collect();
        if self.repeats.len() > SHOWN {
            lines.push("...".into());
        }
        format!(
            " ({} times; also at line{} {})",
            self.repeats.len() + 1,
            if self.repeats.len() == 1 { "" } else { "s" },
            lines.join(", ")
        )
    }
}

impl Diagnostics {
    /// The diagnostics as they are shown: warnings that repeat one another (same file, code,
    /// message, expectation and hint; only the place differs) fold into their first occurrence,
    /// which keeps its position in the list. Errors never fold. This is the one place the
    /// folding rule lives: `Display` and `validate`'s renderer both use it; JSON output lists
    /// every diagnostic.
    pub fn folded(&self) -> Vec<Folded<'_>> {
        type Key<'k> = (
            Option<&'k str>,
            &'k str,
            &'k str,
            Option<&'k str>,
            Option<&'k str>,
        );
        let mut out: Vec<Folded<'_>> = Vec::new();
        let mut seen: std::collections::HashMap<Key<'_>, usize> = std::collections::HashMap::new();
        for d in &self.0 {
            if !d.is_error() {
                let key: Key<'_> = (
                    d.span.as_ref().map(|s| s.file.as_ref()),
                    d.code,
                    d.message.as_str(),
                    d.expected.as_deref(),
                    d.hint.as_deref(),
                );
                if let Some(&i) = seen.get(&key) {
                    let place = d
                        .span
                        .as_ref()
                        .map(|s| (s.line, s.column))
                        .unwrap_or((0, 0));
                    out[i].repeats.push(place);
                    continue;
                }
                seen.insert(key, out.len());
            }
            out.push(Folded {
                first: d,
                repeats: Vec::new(),
            });
        }
        out
    }
}

impl fmt::Display for Diagnostics {
    /// One line per diagnostic (repeated warnings folded, see [`Diagnostics::folded`]), each
    /// followed by its hint as `  = hint: ...`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for g in self.folded() {
            writeln!(f, "{}{}", g.first, g.suffix())?;
            if let Some(h) = &g.first.hint {
                writeln!(f, "  = hint: {h}")?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostics {}

/// Maps byte offsets of one source text to 1-based line and column.
#[derive(Clone, Debug)]
pub struct LineIndex {
    file: Arc<str>,
    text: Arc<str>,
    line_starts: Vec<usize>,
    /// `block_chars[b]` = the number of characters starting before byte `b * COUNT_BLOCK`, so
    /// that a column costs at most one block of counting however long its line is (counting
    /// from the line start made 40 000 attributes on one line quadratic, issue 11).
    block_chars: Vec<usize>,
}

/// Bytes per entry of [`LineIndex`]'s character-count table.
const COUNT_BLOCK: usize = 1024;

/// Characters starting in `bytes` (every byte that is not a UTF-8 continuation byte).
fn char_starts(bytes: &[u8]) -> usize {
    bytes.iter().filter(|b| (**b & 0xC0) != 0x80).count()
}

impl LineIndex {
    pub fn new(file: impl Into<Arc<str>>, text: impl Into<Arc<str>>) -> Self {
        let text: Arc<str> = text.into();
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        let mut block_chars = Vec::with_capacity(text.len() / COUNT_BLOCK + 1);
        let mut total = 0;
        for block in text.as_bytes().chunks(COUNT_BLOCK) {
            block_chars.push(total);
            total += char_starts(block);
        }
        block_chars.push(total);
        LineIndex {
            file: file.into(),
            text,
            line_starts,
            block_chars,
        }
    }

    /// The number of characters starting before byte `offset` (<= the text's length).
    fn chars_before(&self, offset: usize) -> usize {
        let b = offset / COUNT_BLOCK;
        self.block_chars[b] + char_starts(&self.text.as_bytes()[b * COUNT_BLOCK..offset])
    }

    pub fn file(&self) -> &Arc<str> {
        &self.file
    }

    pub fn text(&self) -> &str {
        &self.text
    }

    /// 1-based (line, column) of a byte offset; offsets past the end point at the end.
    pub fn line_col(&self, offset: usize) -> (u32, u32) {
        let offset = offset.min(self.text.len());
        let line = match self.line_starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let start = self.line_starts[line];
        let mut end = offset;
        while !self.text.is_char_boundary(end) {
            end -= 1;
        }
        // A short line prefix is counted directly (as cheap as before the table: the perf
        // gate's parse calls this thousands of times); a long one through the table.
        let column = if end - start <= COUNT_BLOCK {
            char_starts(&self.text.as_bytes()[start..end]) + 1
        } else {
            self.chars_before(end) - self.chars_before(start) + 1
        };
        (line as u32 + 1, column as u32)
    }

    /// A span for `len` bytes at `offset`.
    pub fn span(&self, offset: usize, len: usize) -> Span {
        let (line, column) = self.line_col(offset);
        Span {
            file: self.file.clone(),
            line,
            column,
            offset,
            len,
        }
    }

    /// The text of 1-based line `line`, without its line break.
    pub fn line_text(&self, line: u32) -> &str {
        let i = (line as usize).saturating_sub(1);
        if i >= self.line_starts.len() {
            return "";
        }
        let start = self.line_starts[i];
        let end = self
            .line_starts
            .get(i + 1)
            .map(|e| e - 1)
            .unwrap_or(self.text.len());
        self.text[start..end].trim_end_matches('\r')
    }
}

/// Levenshtein distance, for "did you mean" hints.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The closest candidate to `name` within a distance of a third of its length (at least 1),
/// as a hint "did you mean `x`?".
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (edit_distance(name, c), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| format!("did you mean `{c}`?"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_from_one_and_in_chars() {
        let idx = LineIndex::new("f.xml", "ab\nçd e\n");
        assert_eq!(idx.line_col(0), (1, 1));
        assert_eq!(idx.line_col(3), (2, 1));
        // 'ç' is two bytes: 'd' is at byte 5, column 2.
        assert_eq!(idx.line_col(5), (2, 2));
        assert_eq!(idx.line_text(2), "çd e");
        assert_eq!(idx.line_col(1000), (3, 1));
    }

    #[test]
    fn line_col_agrees_with_counting_across_count_blocks() {
        // Multi-byte characters straddling block boundaries, long lines and short ones.
        let mut text = String::new();
        for i in 0..3000 {
            text.push(if i % 7 == 0 { 'é' } else { 'a' });
            if i % 13 == 0 {
                text.push('€');
            }
            if i % 1100 == 0 {
                text.push('\n');
            }
        }
        let idx = LineIndex::new("f.xml", text.as_str());
        for offset in (0..=text.len()).filter(|o| text.is_char_boundary(*o)) {
            let start = text[..offset].rfind('\n').map(|i| i + 1).unwrap_or(0);
            let line = text[..offset].matches('\n').count() as u32 + 1;
            let column = text[start..offset].chars().count() as u32 + 1;
            assert_eq!(idx.line_col(offset), (line, column), "offset {offset}");
        }
    }

    #[test]
    fn hints_pick_the_nearest_name() {
        assert_eq!(edit_distance("soleus", "solues"), 2);
        assert_eq!(
            did_you_mean("soleos", ["soleus", "gastrocnemius"]).as_deref(),
            Some("did you mean `soleus`?")
        );
        assert_eq!(did_you_mean("xyz", ["soleus"]), None);
    }

    #[test]
    fn excerpts_of_long_lines_are_clipped_around_the_column() {
        // A 60 MB line was echoed whole under each diagnostic.
        let long = format!("<a x=\"{}\" y=\"O\"/>", "1".repeat(1_000_000));
        let idx = LineIndex::new("m.xml", long.as_str());
        let at = long.find("O").unwrap();
        let d = Diagnostic::error("bad-number", Some(idx.span(at, 1)), "`y` is not a number");
        let r = d.render(Some(&idx), false);
        let lines: Vec<&str> = r.lines().collect();
        assert_eq!(lines.len(), 4, "{r}");
        assert!(
            lines[2].chars().count() < EXCERPT_CHARS + 20,
            "{}",
            lines[2]
        );
        assert!(lines[2].starts_with("1 | ...111"), "{}", lines[2]);
        assert!(!lines[2].ends_with("..."), "{}", lines[2]);
        // The marker stays under the `O`.
        let caret = lines[3].find('^').unwrap();
        assert_eq!(lines[2].as_bytes()[caret], b'O', "{r}");
        // A short line is shown whole, and control characters are not printed raw.
        let idx = LineIndex::new("n.xml", "<a>\0x</a>");
        let d = Diagnostic::error("malformed-xml", Some(idx.span(3, 1)), "bad");
        let r = d.render(Some(&idx), false);
        assert!(
            r.contains("1 | <a>\u{fffd}x</a>") && !r.contains('\0'),
            "{r}"
        );
        // Messages are bounded too.
        let d = Diagnostic::error("bad-number", None, "x".repeat(10_000));
        assert!(d.to_string().len() < MESSAGE_CHARS + 100);
        assert!(d.to_string().ends_with("(9500 more characters)"));
    }

    #[test]
    fn display_has_file_line_column_code() {
        let idx = LineIndex::new("m.xml", "<a>\n  <b/>\n");
        let d = Diagnostic::error(
            "unknown-element",
            Some(idx.span(6, 4)),
            "unknown element `b`",
        )
        .with_expected("`muscle`");
        assert_eq!(
            d.to_string(),
            "m.xml:2:3: unknown-element: unknown element `b` (expected `muscle`)"
        );
    }
}
