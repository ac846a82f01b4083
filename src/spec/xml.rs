//! A positioned XML element tree: the reader under every XML input of musclesim (URDF and
//! the model files).
//!
//! This module implements no equation of Thelen (2003); it is input plumbing. It turns the
//! text of one file into a tree of [`Element`]s in which every element, attribute name,
//! attribute value and text run carries its [`Span`] (file, line, column, byte offset), so that
//! later checks can point at the exact character at fault.
//!
//! The token stream comes from quick-xml's event [`Reader`], and each start tag's attributes
//! from quick-xml's checked attribute iterator (`attributes().with_checks(true)`: `=`, quotes,
//! duplicates) and `normalized_value`. Spans come from the offsets of the key and value slices
//! in the text. What quick-xml leaves to its caller is checked here, in text order: white space
//! before each attribute, attribute names (quick-xml ends a name only at `=` or white space),
//! `<` in a value, and every bad reference in a value positioned (quick-xml stops at the
//! first).
//!
//! | XML notion | Rust name | unit |
//! | --- | --- | --- |
//! | element | [`Element`] | - |
//! | attribute | [`Attr`] | - |
//! | place in the file | [`Span`] | bytes (offset, len), characters (column) |
//! | size limit | [`Limits::max_bytes`] | bytes |
//! | nesting limit | [`Limits::max_depth`] | elements |
//!
//! Departures from XML 1.0, each with its reason:
//! - A `<!DOCTYPE>` is refused (`doctype-refused`) instead of being processed: a DTD is the
//!   only way to declare entities, and refusing it rules out entity expansion attacks
//!   ("billion laughs") and external entities (XXE). Hence only the five predefined entities
//!   and numeric character references exist; any other reference is `bad-entity`.
//! - In a URDF ([`parse`]) the XML declaration may follow white space or comments at the start
//!   of the file (XML requires it at offset 0): ROS tools accept such files and so does
//!   urdf-rs. musclesim's own files ([`parse_strict`]) follow XML: the declaration, when
//!   present, comes first (after a byte-order mark only).
//! - Namespaces are not resolved; a prefixed name such as `xacro:property` is kept whole.
//!
//! Text and attribute values are unescaped; line ends are normalised (`\r\n` and `\r` to
//! `\n`), and in attribute values tab and line ends become spaces, as XML 1.0 §3.3.3 says.

use crate::diagnostics::{Diagnostic, Diagnostics, LineIndex, Span};
use quick_xml::errors::{Error as QxError, IllFormedError, SyntaxError};
use quick_xml::events::attributes::AttrError;
use quick_xml::events::{BytesStart, Event};
use quick_xml::reader::Reader;
use quick_xml::XmlVersion;
use std::collections::HashMap;

/// One attribute of a start tag.
#[derive(Clone, Debug, PartialEq)]
pub struct Attr {
    /// The attribute name as written (with any prefix).
    pub name: String,
    /// The unescaped, normalised value.
    pub value: String,
    /// Where the name is.
    pub name_span: Span,
    /// Where the raw text between the quotes is (len 0 for `a=""`).
    pub value_span: Span,
}

/// One element with its attributes, children and text.
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    /// The element name as written (with any prefix).
    pub name: String,
    /// The start tag: offset of its `<`, len of the whole tag up to and including `>`.
    pub span: Span,
    /// Where the name in the start tag is.
    pub name_span: Span,
    /// The attributes in document order (a duplicate is reported and dropped).
    pub attrs: Vec<Attr>,
    /// The child elements in document order.
    pub children: Vec<Element>,
    /// All text content directly inside this element (text and CDATA, not that of children),
    /// unescaped, concatenated and trimmed of XML white space.
    pub text: String,
    /// From the first to the last non-white-space raw text byte; `None` when there is none.
    pub text_span: Option<Span>,
}

impl Element {
    /// The attribute called `name`, if present.
    pub fn attr(&self, name: &str) -> Option<&Attr> {
        self.attrs.iter().find(|a| a.name == name)
    }

    /// The children called `name`, in document order.
    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// The first child called `name`.
    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }
}

/// Resource limits of one parse.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest accepted file in bytes (default 64 MiB); larger is `file-too-large`.
    pub max_bytes: usize,
    /// Deepest accepted nesting, the root counting 1 (default 256); deeper is
    /// `nesting-too-deep`.
    pub max_depth: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_bytes: 64 * 1024 * 1024,
            max_depth: 256,
        }
    }
}

/// Parse the whole document held by `index` into its root element.
///
/// Errors (all collected where parsing can go on, else the first one), each positioned at the
/// fault: `file-too-large`, `doctype-refused`, `nesting-too-deep`, `bad-entity`,
/// `duplicate-attribute`, and `malformed-xml` for every other breach of XML syntax (mismatched
/// or unmatched end tag, element not closed at the end of the file, several roots, text
/// outside the root, empty document, broken tag or attribute syntax). Never panics.
pub fn parse(index: &LineIndex, limits: &Limits) -> Result<Element, Diagnostics> {
    parse_with(index, limits, false)
}

/// [`parse`] for musclesim's own files (muscle and protocol files): as XML 1.0 requires, an
/// XML declaration anywhere but at the start of the file (after a byte-order mark) is
/// `malformed-xml`, even after only white space or comments.
pub fn parse_strict(index: &LineIndex, limits: &Limits) -> Result<Element, Diagnostics> {
    parse_with(index, limits, true)
}

fn parse_with(index: &LineIndex, limits: &Limits, strict: bool) -> Result<Element, Diagnostics> {
    let src = index.text();
    if src.len() > limits.max_bytes {
        let mut d = Diagnostics::new();
        d.push(
            Diagnostic::error(
                "file-too-large",
                Some(index.span(0, 0)),
                format!(
                    "file is {} bytes, over the limit of {} bytes",
                    src.len(),
                    limits.max_bytes
                ),
            )
            .with_expected(format!("at most {} bytes", limits.max_bytes)),
        );
        return Err(d);
    }
    let mut b = TreeBuilder {
        index,
        src,
        limits,
        diags: Diagnostics::new(),
        stack: Vec::new(),
        root: None,
        strict,
    };
    let fatal = b.run().is_err();
    if fatal || b.diags.has_errors() {
        return Err(b.diags);
    }
    match b.root {
        Some(root) => Ok(root),
        None => {
            let mut d = b.diags;
            d.push(
                Diagnostic::error(
                    "malformed-xml",
                    Some(index.span(src.len(), 0)),
                    "document has no root element",
                )
                .with_expected("one root element such as `<robot>`"),
            );
            Err(d)
        }
    }
}

/// An element whose end tag has not been seen yet.
struct Open {
    el: Element,
    /// Offset of the first non-white-space text byte.
    text_first: Option<usize>,
    /// End offset of the last non-white-space text byte.
    text_end: usize,
}

/// Marker: parsing cannot go on (the diagnostic is already recorded).
struct Stop;

struct TreeBuilder<'a> {
    index: &'a LineIndex,
    src: &'a str,
    limits: &'a Limits,
    diags: Diagnostics,
    stack: Vec<Open>,
    root: Option<Element>,
    /// The XML declaration must be first ([`parse_strict`]).
    strict: bool,
}

fn is_xml_space(c: char) -> bool {
    matches!(c, ' ' | '\t' | '\n' | '\r')
}

fn is_name_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_' || c == ':' || !c.is_ascii()
}

fn is_name_char(c: char) -> bool {
    is_name_start(c) || c.is_ascii_digit() || c == '-' || c == '.'
}

/// A valid XML 1.0 `Char`.
fn is_xml_char(c: char) -> bool {
    matches!(c as u32, 0x9 | 0xA | 0xD | 0x20..=0xD7FF | 0xE000..=0xFFFD | 0x10000..=0x10FFFF)
}

/// Resolve the reference `&name;` (`name` without `&` and `;`): the five predefined entities
/// and numeric character references. `Err` says what is wrong.
pub(crate) fn resolve_reference(name: &str) -> Result<char, String> {
    match name {
        "lt" => return Ok('<'),
        "gt" => return Ok('>'),
        "amp" => return Ok('&'),
        "apos" => return Ok('\''),
        "quot" => return Ok('"'),
        _ => {}
    }
    if let Some(num) = name.strip_prefix('#') {
        let (digits, radix) = match num.strip_prefix('x') {
            Some(h) => (h, 16),
            None => (num, 10),
        };
        let ok_digits = !digits.is_empty() && digits.chars().all(|c| c.is_digit(radix));
        let code = if ok_digits {
            u32::from_str_radix(digits, radix).ok()
        } else {
            None
        };
        return match code.and_then(char::from_u32) {
            Some(c) if is_xml_char(c) => Ok(c),
            _ => Err(format!(
                "character reference `&{name};` does not name a valid XML character"
            )),
        };
    }
    if name.is_empty() {
        Err("`&` is not followed by an entity name".to_string())
    } else {
        Err(format!(
            "undefined entity `&{name};` (DTDs are refused, so only predefined entities exist)"
        ))
    }
}

const ENTITY_EXPECTED: &str =
    "`&lt;`, `&gt;`, `&amp;`, `&apos;`, `&quot;`, `&#N;` or `&#xH;` (write `&amp;` for a literal `&`)";

/// Append `raw` to `out` with line ends normalised; with `attr` set, tab and line ends become
/// spaces (XML 1.0 §2.11 and §3.3.3).
fn push_normalised(out: &mut String, raw: &str, attr: bool) {
    let nl = if attr { ' ' } else { '\n' };
    let mut prev_cr = false;
    for c in raw.chars() {
        match c {
            '\r' => {
                out.push(nl);
                prev_cr = true;
                continue;
            }
            '\n' if prev_cr => {}
            '\n' => out.push(nl),
            '\t' if attr => out.push(' '),
            _ => out.push(c),
        }
        prev_cr = false;
    }
}

impl<'a> TreeBuilder<'a> {
    /// `src[start..end]`, or "" if that is no slice (quick-xml's offsets are trusted
    /// nowhere they could panic).
    fn slice(&self, start: usize, end: usize) -> &'a str {
        self.src.get(start..end).unwrap_or("")
    }

    fn span(&self, offset: usize, len: usize) -> Span {
        self.index.span(offset, len)
    }

    fn error(&mut self, code: &'static str, offset: usize, len: usize, msg: String, exp: &str) {
        let mut d = Diagnostic::error(code, Some(self.span(offset, len)), msg);
        if !exp.is_empty() {
            d = d.with_expected(exp);
        }
        self.diags.push(d);
    }

    fn run(&mut self) -> Result<(), Stop> {
        // quick-xml skips a byte-order mark and counts positions after it: do the same.
        let base = if self.src.starts_with('\u{feff}') {
            3
        } else {
            0
        };
        if self.src[base..].starts_with('\u{feff}') {
            return Err(self.outside_root(base, "a second byte-order mark"));
        }
        let mut reader = Reader::from_str(&self.src[base..]);
        {
            let cfg = reader.config_mut();
            cfg.trim_text(false);
            cfg.check_end_names = false;
            cfg.allow_unmatched_ends = true;
            cfg.expand_empty_elements = false;
            cfg.check_comments = true;
            cfg.allow_dangling_amp = false;
        }
        loop {
            let start = base.saturating_add(to_usize(reader.buffer_position()));
            let ev = reader.read_event();
            let end = base
                .saturating_add(to_usize(reader.buffer_position()))
                .min(self.src.len());
            let start = start.min(end);
            match ev {
                Ok(Event::Start(_)) => self.start_tag(start, end, false)?,
                Ok(Event::Empty(_)) => self.start_tag(start, end, true)?,
                Ok(Event::End(_)) => self.end_tag(start, end)?,
                Ok(Event::Text(_)) => self.text(start, end)?,
                Ok(Event::GeneralRef(_)) => self.reference(start, end)?,
                Ok(Event::CData(_)) => self.cdata(start, end)?,
                Ok(Event::Comment(_)) | Ok(Event::PI(_)) => {}
                Ok(Event::Decl(_)) => {
                    if self.root.is_some() || !self.stack.is_empty() {
                        self.error(
                            "malformed-xml",
                            start,
                            end - start,
                            "XML declaration `<?xml ...?>` after the first element".into(),
                            "the declaration only at the start of the file",
                        );
                        return Err(Stop);
                    }
                    if self.strict && start != base {
                        self.error(
                            "malformed-xml",
                            start,
                            end - start,
                            "XML declaration `<?xml ...?>` is not at the start of the file".into(),
                            "the declaration first, before any white space or comment",
                        );
                        return Err(Stop);
                    }
                }
                Ok(Event::DocType(_)) => {
                    self.doctype(start, end - start);
                    return Err(Stop);
                }
                Ok(Event::Eof) => return self.eof(),
                Err(e) => {
                    let at = base
                        .saturating_add(to_usize(reader.error_position()))
                        .min(self.src.len());
                    self.reader_error(&e, at);
                    return Err(Stop);
                }
            }
        }
    }

    fn doctype(&mut self, offset: usize, len: usize) {
        self.error(
            "doctype-refused",
            offset,
            len,
            "`<!DOCTYPE>` is refused: document type definitions can declare entities that \
             expand without bound or read other files"
                .into(),
            "no DOCTYPE (remove it; only the predefined entities are supported)",
        );
    }

    fn reader_error(&mut self, e: &QxError, at: usize) {
        let rest = &self.src.as_bytes()[at..];
        if rest.len() >= 9 && rest[..9].eq_ignore_ascii_case(b"<!DOCTYPE") {
            self.doctype(at, 9);
            return;
        }
        let (code, msg, exp): (&'static str, String, &str) = match e {
            QxError::Syntax(s) => {
                let exp = match s {
                    SyntaxError::InvalidBangMarkup => {
                        "`<!--` comment or `<![CDATA[` section after `<!`"
                    }
                    SyntaxError::UnclosedPI | SyntaxError::UnclosedXmlDecl => "`?>`",
                    SyntaxError::UnclosedComment => "`-->`",
                    SyntaxError::UnclosedDoctype => "`>`",
                    SyntaxError::UnclosedCData => "`]]>`",
                    SyntaxError::UnclosedTag => "`>` closing the tag",
                    SyntaxError::UnclosedSingleQuotedAttributeValue => "closing `'`",
                    SyntaxError::UnclosedDoubleQuotedAttributeValue => "closing `\"`",
                };
                ("malformed-xml", s.to_string(), exp)
            }
            QxError::IllFormed(IllFormedError::UnclosedReference) => (
                "bad-entity",
                "`&` is not followed by an entity name and `;`".into(),
                ENTITY_EXPECTED,
            ),
            other => ("malformed-xml", other.to_string(), ""),
        };
        self.error(code, at, 0, msg, exp);
    }

    fn start_tag(&mut self, start: usize, end: usize, empty: bool) -> Result<(), Stop> {
        let depth = self.stack.len() + 1;
        if self.stack.is_empty() {
            if let Some(root) = &self.root {
                let msg = format!(
                    "second root element; the root `<{}>` ended before (line {})",
                    root.name, root.span.line
                );
                self.error(
                    "malformed-xml",
                    start,
                    end - start,
                    msg,
                    "one root element holding all others",
                );
                return Err(Stop);
            }
        }
        if depth > self.limits.max_depth {
            let msg = format!(
                "elements nest {depth} deep, over the limit of {}",
                self.limits.max_depth
            );
            let exp = format!("at most {} nested elements", self.limits.max_depth);
            self.error("nesting-too-deep", start, end - start, msg, &exp);
            return Err(Stop);
        }
        let el = self.scan_start_tag(start, end, empty)?;
        if empty {
            self.attach(el);
        } else {
            self.stack.push(Open {
                el,
                text_first: None,
                text_end: 0,
            });
        }
        Ok(())
    }

    /// Put a finished element under its parent, or make it the root.
    fn attach(&mut self, el: Element) {
        match self.stack.last_mut() {
            Some(parent) => parent.el.children.push(el),
            None => self.root = Some(el),
        }
    }

    fn end_tag(&mut self, start: usize, end: usize) -> Result<(), Stop> {
        let raw = self.slice(start, end);
        let name = raw
            .strip_prefix("</")
            .unwrap_or(raw)
            .trim_end_matches('>')
            .trim_end_matches(is_xml_space);
        let Some(open) = self.stack.pop() else {
            let msg = match &self.root {
                Some(r) => format!(
                    "end tag `</{name}>` after the root element `<{}>` was closed",
                    r.name
                ),
                None => format!("end tag `</{name}>` with no open element"),
            };
            self.error("malformed-xml", start, end - start, msg, "");
            return Err(Stop);
        };
        if open.el.name != name {
            let msg = format!(
                "end tag `</{name}>` does not match the open element `<{}>` (line {}, column {})",
                open.el.name, open.el.span.line, open.el.span.column
            );
            let exp = format!("`</{}>`", open.el.name);
            self.error("malformed-xml", start, end - start, msg, &exp);
            return Err(Stop);
        }
        let mut el = open.el;
        let trimmed = el.text.trim_matches(is_xml_space);
        if trimmed.len() != el.text.len() {
            el.text = trimmed.to_string();
        }
        el.text_span = open
            .text_first
            .map(|f| self.span(f, open.text_end.saturating_sub(f)));
        self.attach(el);
        Ok(())
    }

    fn eof(&mut self) -> Result<(), Stop> {
        if let Some(open) = self.stack.last() {
            let (name, off, len) = (open.el.name.clone(), open.el.span.offset, open.el.span.len);
            let msg = format!("element `<{name}>` is not closed before the end of the file");
            let exp = format!("`</{name}>`");
            self.error("malformed-xml", off, len, msg, &exp);
            return Err(Stop);
        }
        Ok(())
    }

    /// Record non-white-space content at `[first, last_end)` in the open element.
    fn mark_text(&mut self, first: usize, last_end: usize) {
        if let Some(open) = self.stack.last_mut() {
            if open.text_first.is_none() {
                open.text_first = Some(first);
            }
            open.text_end = last_end;
        }
    }

    fn outside_root(&mut self, offset: usize, what: &str) -> Stop {
        let msg = match &self.root {
            Some(r) => format!("{what} after the root element `<{}>` was closed", r.name),
            None => format!("{what} before the root element"),
        };
        self.error(
            "malformed-xml",
            offset,
            0,
            msg,
            "only comments, processing instructions and white space outside the root",
        );
        Stop
    }

    fn text(&mut self, start: usize, end: usize) -> Result<(), Stop> {
        let raw = self.slice(start, end);
        let lead = raw.len() - raw.trim_start_matches(is_xml_space).len();
        let body = raw[lead..].trim_end_matches(is_xml_space);
        if self.stack.is_empty() {
            if body.is_empty() {
                return Ok(());
            }
            return Err(self.outside_root(start + lead, "text"));
        }
        if !body.is_empty() {
            self.mark_text(start + lead, start + lead + body.len());
        }
        if let Some(open) = self.stack.last_mut() {
            // White space before any content would be trimmed: skip it (no allocation).
            if !(body.is_empty() && open.el.text.is_empty()) {
                push_normalised(&mut open.el.text, raw, false);
            }
        }
        Ok(())
    }

    fn reference(&mut self, start: usize, end: usize) -> Result<(), Stop> {
        if self.stack.is_empty() {
            return Err(self.outside_root(start, "entity reference"));
        }
        let raw = self.slice(start, end);
        let name = raw
            .strip_prefix('&')
            .unwrap_or(raw)
            .strip_suffix(';')
            .unwrap_or(raw);
        match resolve_reference(name) {
            Ok(c) => {
                self.mark_text(start, end);
                if let Some(open) = self.stack.last_mut() {
                    open.el.text.push(c);
                }
            }
            Err(msg) => self.error("bad-entity", start, end - start, msg, ENTITY_EXPECTED),
        }
        Ok(())
    }

    fn cdata(&mut self, start: usize, end: usize) -> Result<(), Stop> {
        if self.stack.is_empty() {
            return Err(self.outside_root(start, "CDATA section"));
        }
        let raw = self.slice(start, end);
        let inner = raw
            .strip_prefix("<![CDATA[")
            .and_then(|r| r.strip_suffix("]]>"))
            .unwrap_or("");
        let body_off = start + 9;
        let lead = inner.len() - inner.trim_start_matches(is_xml_space).len();
        let body = inner[lead..].trim_end_matches(is_xml_space);
        if !body.is_empty() {
            self.mark_text(body_off + lead, body_off + lead + body.len());
        }
        if let Some(open) = self.stack.last_mut() {
            push_normalised(&mut open.el.text, inner, false);
        }
        Ok(())
    }

    /// Scan the raw start tag `src[start..end]` (`<name a="v" ...>` or `.../>`).
    fn scan_start_tag(&mut self, start: usize, end: usize, empty: bool) -> Result<Element, Stop> {
        let src = self.src;
        let tag = self.slice(start, end);
        let close = if empty { "/>" } else { ">" };
        if !tag.starts_with('<') || !tag.ends_with(close) || tag.len() < 1 + close.len() {
            let msg = format!("cannot read the start tag `{tag}`");
            self.error("malformed-xml", start, tag.len(), msg, "`<name ...>`");
            return Err(Stop);
        }
        let close_len = close.len();
        // Interior: between '<' and '>' (or '/>').
        let inner_end = end.saturating_sub(close_len).max(start + 1);
        let p = start + 1;
        let name_end = scan_name(src, p, inner_end);
        let name = &src[p..name_end];
        if name.is_empty() || !name.starts_with(is_name_start) {
            let shown: String = src[p..inner_end].chars().take(1).collect();
            let msg = if shown.is_empty() || shown.starts_with(is_xml_space) {
                "`<` is not followed by an element name".to_string()
            } else {
                format!("`{shown}` cannot start an element name")
            };
            self.error(
                "malformed-xml",
                p,
                0,
                msg,
                "a name starting with a letter or `_`",
            );
            return Err(Stop);
        }
        let mut el = Element {
            name: name.to_string(),
            span: self.span(start, tag.len()),
            name_span: self.span(p, name.len()),
            attrs: Vec::new(),
            children: Vec::new(),
            text: String::new(),
            text_span: None,
        };
        self.scan_attributes(&mut el, start, name_end, inner_end);
        Ok(el)
    }

    /// The attributes of the start tag `src[start..inner_end]` (its name ends at `name_end`)
    /// into `el`, through quick-xml's checked attribute iterator; stops at a syntax error.
    fn scan_attributes(
        &mut self,
        el: &mut Element,
        start: usize,
        name_end: usize,
        inner_end: usize,
    ) {
        let src = self.src;
        let content = &src[start + 1..inner_end];
        // Where the previous item (the name, then each attribute) ended, absolute.
        let mut prev_end = name_end;
        // Where each attribute name first appears, built at the first repeat; from then on the
        // repeats are found here (quick-xml's recovery after a repeat skips only to the next
        // white space, so its iterator is restarted after the repeat's value).
        let mut first_of: Option<HashMap<String, (u32, u32)>> = None;
        'restart: loop {
            // `name_len` is where quick-xml starts reading attributes: the name, or the end of
            // the last repeat.
            let tag = BytesStart::from_content(content, prev_end - (start + 1));
            let mut attrs = tag.attributes();
            attrs.with_checks(first_of.is_none());
            for a in attrs {
                match self.scan_attribute(el, a, &mut first_of, &mut prev_end, inner_end) {
                    Next::Attribute => {}
                    Next::Restart => continue 'restart,
                    Next::Stop => return,
                }
            }
            return;
        }
    }

    /// One item of quick-xml's attribute iterator into `el`; what to do next.
    fn scan_attribute(
        &mut self,
        el: &mut Element,
        a: Result<quick_xml::events::attributes::Attribute<'_>, AttrError>,
        first_of: &mut Option<HashMap<String, (u32, u32)>>,
        prev_end: &mut usize,
        inner_end: usize,
    ) -> Next {
        let src = self.src;
        let Some((p, aname)) = self.attribute_name(*prev_end, inner_end) else {
            return Next::Stop;
        };
        let n_end = p + aname.len();
        let attr = match a {
            Ok(attr) if attr.key.as_ref().len() == aname.len() => attr,
            // quick-xml ends a name only at `=` or white space: a name that runs into a quote,
            // `/` or `<` lacks its `=` where the name ends.
            Ok(_) => {
                self.no_value(aname, skip_space(src, n_end, inner_end));
                return Next::Stop;
            }
            Err(AttrError::Duplicated(..)) => {
                // The repeat's value is read (and its errors reported) as any other's.
                let Some(after) = self.duplicate_value(aname, n_end, inner_end) else {
                    return Next::Stop;
                };
                *prev_end = after;
                let first = first_of.get_or_insert_with(|| {
                    el.attrs
                        .iter()
                        .map(|x| (x.name.clone(), (x.name_span.line, x.name_span.column)))
                        .collect()
                });
                let at = first.get(aname).copied().unwrap_or((0, 0));
                self.duplicate(&el.name, aname, p, at);
                return Next::Restart;
            }
            Err(e) => {
                self.attr_error(&e, aname, n_end, inner_end);
                return Next::Stop;
            }
        };
        let raw: &str = &attr.value;
        let v_start = offset_in(src, raw);
        let v_end = v_start + raw.len();
        *prev_end = v_end + 1;
        let value = if raw.contains(['&', '<']) {
            // Every bad reference positioned, and `<` refused (quick-xml stops at the first
            // bad reference and takes `<` as it is).
            self.unescape_attr(v_start, v_end)
        } else {
            match attr.normalized_value(XmlVersion::Implicit1_0) {
                Ok(v) => v.into_owned(),
                Err(_) => self.unescape_attr(v_start, v_end),
            }
        };
        if let Some(first) = first_of {
            // After a restart the repeats are ours to find.
            if let Some(&at) = first.get(aname) {
                self.duplicate(&el.name, aname, p, at);
                return Next::Attribute;
            }
            let s = self.span(p, aname.len());
            first.insert(aname.to_string(), (s.line, s.column));
        }
        el.attrs.push(Attr {
            name: aname.to_string(),
            value,
            name_span: self.span(p, aname.len()),
            value_span: self.span(v_start, v_end - v_start),
        });
        Next::Attribute
    }

    /// The checks quick-xml leaves to its caller before an attribute, in the order the text
    /// has them: white space after the previous item (which ended at `prev_end`), and a name
    /// that starts as XML names do. The name's start and the name as our rule reads it.
    fn attribute_name(&mut self, prev_end: usize, inner_end: usize) -> Option<(usize, &'a str)> {
        let src = self.src;
        let p = skip_space(src, prev_end, inner_end);
        if p >= inner_end {
            return None;
        }
        if p == prev_end {
            let c = next_char(src, p);
            let msg = format!("`{c}` where white space, an attribute or the tag end must be");
            self.error(
                "malformed-xml",
                p,
                c.len_utf8(),
                msg,
                "white space before an attribute",
            );
            return None;
        }
        let aname = &src[p..scan_name(src, p, inner_end)];
        if aname.is_empty() || !aname.starts_with(is_name_start) {
            let c = next_char(src, p);
            let msg = format!("`{c}` cannot start an attribute name");
            self.error(
                "malformed-xml",
                p,
                c.len_utf8(),
                msg,
                "an attribute name, `>` or `/>`",
            );
            return None;
        }
        Some((p, aname))
    }

    /// `duplicate-attribute` at the repeat of `aname` (at `at`, first at `(line, column)`).
    fn duplicate(&mut self, element: &str, aname: &str, at: usize, (line, column): (u32, u32)) {
        let msg = format!(
            "attribute `{aname}` appears twice on `<{element}>` (first at line {line}, column {column})"
        );
        self.error(
            "duplicate-attribute",
            at,
            aname.len(),
            msg,
            "each attribute once",
        );
    }

    /// The value of a repeated attribute `aname` (whose name ends at `n_end`), read for its
    /// errors only; where it ends, or `None` after a syntax error.
    fn duplicate_value(&mut self, aname: &str, n_end: usize, inner_end: usize) -> Option<usize> {
        let src = self.src;
        let eq = skip_space(src, n_end, inner_end);
        if src.as_bytes().get(eq) != Some(&b'=') || eq >= inner_end {
            self.no_value(aname, eq);
            return None;
        }
        let p = skip_space(src, eq + 1, inner_end);
        let q = src.as_bytes().get(p).copied();
        let quote = match q {
            Some(q @ (b'"' | b'\'')) if p < inner_end => q as char,
            _ => {
                let e = AttrError::UnquotedValue(0);
                self.attr_error(&e, aname, n_end, inner_end);
                return None;
            }
        };
        let Some(rel) = src[p + 1..inner_end].find(quote) else {
            let e = AttrError::ExpectedQuote(0, quote as u8);
            self.attr_error(&e, aname, n_end, inner_end);
            return None;
        };
        let v_end = p + 1 + rel;
        self.unescape_attr(p + 1, v_end);
        Some(v_end + 1)
    }

    /// `attribute ... has no = and value` at `at`.
    fn no_value(&mut self, aname: &str, at: usize) {
        let msg = format!("attribute `{aname}` has no `=` and value");
        self.error(
            "malformed-xml",
            at,
            0,
            msg,
            "`=\"value\"` after the attribute name",
        );
    }

    /// A syntax error quick-xml found in the attribute `aname` (whose name ends at `n_end`),
    /// positioned and worded as the attribute's own text says.
    fn attr_error(&mut self, e: &AttrError, aname: &str, n_end: usize, inner_end: usize) {
        let src = self.src;
        let eq = skip_space(src, n_end, inner_end);
        if src.as_bytes().get(eq) != Some(&b'=') || eq >= inner_end {
            // quick-xml read past the end of the name (into a quote, `/` or `<`).
            self.no_value(aname, eq);
            return;
        }
        let p = skip_space(src, eq + 1, inner_end);
        match e {
            AttrError::ExpectedEq(_) => self.no_value(aname, eq),
            AttrError::ExpectedValue(_) | AttrError::UnquotedValue(_) => {
                let msg = format!("value of attribute `{aname}` is not quoted");
                self.error("malformed-xml", p, 0, msg, "a value in `\"` or `'` quotes");
            }
            AttrError::ExpectedQuote(_, q) => {
                let quote = *q as char;
                let msg = format!("value of attribute `{aname}` has no closing `{quote}`");
                self.error("malformed-xml", p, 1, msg, &format!("closing `{quote}`"));
            }
            AttrError::Duplicated(..) => {}
        }
    }

    /// The unescaped, normalised value of the raw attribute text `src[from..to]`; reports
    /// `bad-entity` and `<` in values.
    fn unescape_attr(&mut self, from: usize, to: usize) -> String {
        let raw = &self.src[from..to];
        let mut out = String::with_capacity(raw.len());
        let mut rest = raw;
        let mut off = from;
        while let Some(i) = rest.find(['&', '<']) {
            push_normalised(&mut out, &rest[..i], true);
            let at = off + i;
            if rest.as_bytes()[i] == b'<' {
                self.error(
                    "malformed-xml",
                    at,
                    1,
                    "`<` inside an attribute value".into(),
                    "`&lt;` for a literal `<`",
                );
                rest = &rest[i + 1..];
                off = at + 1;
                continue;
            }
            let after = &rest[i + 1..];
            // A reference is a name or `#...` up to `;`; stop at anything else.
            let stop = after
                .find(|c: char| !(is_name_char(c) || c == '#'))
                .unwrap_or(after.len());
            if after[stop..].starts_with(';') {
                let name = &after[..stop];
                match resolve_reference(name) {
                    Ok(c) => out.push(c),
                    Err(msg) => self.error("bad-entity", at, stop + 2, msg, ENTITY_EXPECTED),
                }
                rest = &after[stop + 1..];
                off = at + stop + 2;
            } else {
                self.error(
                    "bad-entity",
                    at,
                    1,
                    "`&` is not followed by an entity name and `;`".into(),
                    ENTITY_EXPECTED,
                );
                rest = after;
                off = at + 1;
            }
        }
        push_normalised(&mut out, rest, true);
        out
    }
}

/// What [`TreeBuilder::scan_attributes`] does after one attribute.
enum Next {
    Attribute,
    /// After a repeat: a new quick-xml iterator from the end of its value.
    Restart,
    /// After a syntax error (reported): the rest of the tag is not read.
    Stop,
}

/// The byte offset of `part`, a slice of `src`, in `src`.
fn offset_in(src: &str, part: &str) -> usize {
    (part.as_ptr() as usize).saturating_sub(src.as_ptr() as usize)
}

fn to_usize(v: u64) -> usize {
    usize::try_from(v).unwrap_or(usize::MAX)
}

/// End of the name starting at `p` (stops at white space, `=`, `/`, `>`, quotes, `<` or `to`).
fn scan_name(src: &str, p: usize, to: usize) -> usize {
    let s = &src[p..to];
    p + s
        .find(|c: char| is_xml_space(c) || matches!(c, '=' | '/' | '>' | '"' | '\'' | '<'))
        .unwrap_or(s.len())
}

fn skip_space(src: &str, p: usize, to: usize) -> usize {
    let s = &src[p..to];
    p + (s.len() - s.trim_start_matches(is_xml_space).len())
}

fn next_char(src: &str, p: usize) -> char {
    src[p..].chars().next().unwrap_or(' ')
}

/// Text escaped for XML element content and a double-quoted attribute value (`&`, `<`, `>`,
/// both quotes, and line breaks and tabs as character references, which attribute-value
/// normalisation would otherwise turn into spaces): the one escape of the files musclesim
/// writes (`scale`, `export`).
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn idx(text: &str) -> LineIndex {
        LineIndex::new("t.xml", text)
    }

    fn ok(text: &str) -> Element {
        match parse(&idx(text), &Limits::default()) {
            Ok(e) => e,
            Err(d) => panic!("unexpected errors:\n{d}"),
        }
    }

    /// The diagnostics as (code, line, column).
    fn errs(text: &str) -> Vec<(&'static str, u32, u32)> {
        errs_with(text, &Limits::default())
    }

    fn errs_with(text: &str, limits: &Limits) -> Vec<(&'static str, u32, u32)> {
        match parse(&idx(text), limits) {
            Ok(_) => panic!("expected errors for {text:?}"),
            Err(d) => d
                .iter()
                .map(|d| {
                    let s = d
                        .span
                        .as_ref()
                        .map(|s| (s.line, s.column))
                        .unwrap_or((0, 0));
                    (d.code, s.0, s.1)
                })
                .collect(),
        }
    }

    fn lc(s: &Span) -> (u32, u32) {
        (s.line, s.column)
    }

    #[test]
    fn spans_with_tabs_crlf_and_multibyte() {
        let text = "<?xml version=\"1.0\"?>\r\n<robot name=\"brás\">\r\n\t<link\tname=\"çé\" x='1'/>\r\n  <!-- ü -->\r\n\t<joint name=\"j\">ab</joint>\r\n</robot>\r\n";
        let r = ok(text);
        assert_eq!(r.name, "robot");
        assert_eq!(lc(&r.span), (2, 1));
        assert_eq!(r.span.offset, 23);
        assert_eq!(r.span.len, "<robot name=\"brás\">".len());
        assert_eq!(lc(&r.name_span), (2, 2));
        let a = r.attr("name").unwrap();
        assert_eq!(a.value, "brás");
        assert_eq!(lc(&a.name_span), (2, 8));
        assert_eq!(lc(&a.value_span), (2, 14));
        assert_eq!(a.value_span.len, 5); // "brás" is 5 bytes
        let link = r.child("link").unwrap();
        assert_eq!(lc(&link.span), (3, 2)); // after one tab
        assert_eq!(link.span.len, "<link\tname=\"çé\" x='1'/>".len());
        let n = link.attr("name").unwrap();
        assert_eq!(lc(&n.name_span), (3, 8));
        assert_eq!(lc(&n.value_span), (3, 14));
        assert_eq!(n.value, "çé");
        // 'x' follows `"çé" `: column counts characters, not bytes.
        let x = link.attr("x").unwrap();
        assert_eq!(lc(&x.name_span), (3, 18));
        assert_eq!(lc(&x.value_span), (3, 21));
        let j = r.child("joint").unwrap();
        assert_eq!(lc(&j.span), (5, 2));
        assert_eq!(j.text, "ab");
        assert_eq!(j.text_span.as_ref().map(lc), Some((5, 18)));
        assert_eq!(j.text_span.as_ref().map(|s| s.len), Some(2));
        assert_eq!(r.children.len(), 2);
        assert!(r.text.is_empty());
        assert_eq!(r.text_span, None);
    }

    #[test]
    fn accessors_find_children_and_attributes() {
        let r = ok("<r><a i='1'/><b/><a i='2'/></r>");
        let ids: Vec<&str> = r
            .children_named("a")
            .filter_map(|a| a.attr("i"))
            .map(|a| a.value.as_str())
            .collect();
        assert_eq!(ids, ["1", "2"]);
        assert_eq!(
            r.child("a")
                .and_then(|a| a.attr("i"))
                .map(|a| a.value.as_str()),
            Some("1")
        );
        assert!(r.child("c").is_none());
        assert!(r.attr("i").is_none());
    }

    #[test]
    fn mismatched_end_tag_is_reported_at_the_end_tag() {
        let text = "<robot>\n  <link name='a'>\n  </joint>\n</robot>\n";
        assert_eq!(errs(text), [("malformed-xml", 3, 3)]);
        let d = parse(&idx(text), &Limits::default()).unwrap_err();
        let msg = d.to_string();
        assert!(
            msg.contains("`</joint>`") && msg.contains("`<link>`"),
            "{msg}"
        );
        assert!(msg.contains("expected `</link>`"), "{msg}");
    }

    #[test]
    fn unclosed_element_at_eof_points_at_its_start_tag() {
        let text = "<robot>\n  <link name='a'>\n  <inertial/>\n";
        assert_eq!(errs(text), [("malformed-xml", 2, 3)]);
        let d = parse(&idx(text), &Limits::default()).unwrap_err();
        assert!(d.to_string().contains("expected `</link>`"), "{d}");
    }

    #[test]
    fn unmatched_end_tag_and_unclosed_tag() {
        assert_eq!(errs("<a></a>\n</b>"), [("malformed-xml", 2, 1)]);
        assert_eq!(errs("<a>\n <b x='1'\n"), [("malformed-xml", 2, 2)]);
        assert_eq!(errs("<a>\n<!-- open\n</a>"), [("malformed-xml", 2, 1)]);
        // `--` is not allowed in comments (XML 1.0 §2.5; urdf-rs refuses it too).
        assert_eq!(
            errs("<a>\n <!-- a -- b -->\n</a>"),
            [("malformed-xml", 2, 9)]
        );
    }

    #[test]
    fn doctype_is_refused() {
        let laughs = "<?xml version=\"1.0\"?>\n<!DOCTYPE lolz [\n <!ENTITY lol \"lol\">\n <!ENTITY lol2 \"&lol;&lol;\">\n]>\n<lolz>&lol2;</lolz>";
        assert_eq!(errs(laughs), [("doctype-refused", 2, 1)]);
        let xxe = "<!DOCTYPE r [<!ENTITY x SYSTEM \"file:///etc/passwd\">]><r>&x;</r>";
        assert_eq!(errs(xxe), [("doctype-refused", 1, 1)]);
        assert_eq!(errs("\n<!doctype r"), [("doctype-refused", 2, 1)]);
    }

    #[test]
    fn depth_limit() {
        let lim = Limits {
            max_depth: 3,
            ..Limits::default()
        };
        assert!(parse(&idx("<a><b><c/></b></a>"), &lim).is_ok());
        assert_eq!(
            errs_with("<a><b><c><d/></c></b></a>", &lim),
            [("nesting-too-deep", 1, 10)]
        );
        let deep = "<x>".repeat(300) + &"</x>".repeat(300);
        assert_eq!(errs(&deep), [("nesting-too-deep", 1, 3 * 256 + 1)]);
    }

    #[test]
    fn size_limit_is_checked_first() {
        let lim = Limits {
            max_bytes: 10,
            ..Limits::default()
        };
        assert_eq!(
            errs_with("<robot name='abc'/>", &lim),
            [("file-too-large", 1, 1)]
        );
        assert!(parse(&idx("<r/>"), &lim).is_ok());
    }

    #[test]
    fn entities_are_unescaped() {
        let r = ok("<r v='a&lt;b&gt;c&amp;d&apos;e&quot;f&#65;&#x42;&#x1F600;'>x &amp; y&#10;<![CDATA[ <z>&amp; ]]></r>");
        assert_eq!(r.attr("v").unwrap().value, "a<b>c&d'e\"fAB\u{1F600}");
        assert_eq!(r.text, "x & y\n <z>&amp;");
        // Normalisation: tabs and line ends in attribute values become spaces.
        let r = ok("<r v=\"1\t2\r\n3\n4\"/>");
        assert_eq!(r.attr("v").unwrap().value, "1 2 3 4");
        let r = ok("<r>a\r\nb\rc</r>");
        assert_eq!(r.text, "a\nb\nc");
    }

    #[test]
    fn bad_entities_are_positioned() {
        assert_eq!(errs("<r v='1 &foo; 2'/>"), [("bad-entity", 1, 9)]);
        assert_eq!(errs("<r>\n  a &nbsp; b</r>"), [("bad-entity", 2, 5)]);
        assert_eq!(errs("<r v='a & b'/>"), [("bad-entity", 1, 9)]);
        assert_eq!(errs("<r>&;</r>"), [("bad-entity", 1, 4)]);
        assert_eq!(errs("\u{feff}<r>\n&q;</r>"), [("bad-entity", 2, 1)]);
        assert_eq!(errs("<r v='&#0;'/>"), [("bad-entity", 1, 7)]);
        assert_eq!(errs("<r v='&#xD800;'/>"), [("bad-entity", 1, 7)]);
        assert_eq!(errs("<r v='&#99999999999;'/>"), [("bad-entity", 1, 7)]);
        // All problems in attribute values are collected.
        assert_eq!(
            errs("<r a='&x;'>\n<s b='&y;'/></r>"),
            [("bad-entity", 1, 7), ("bad-entity", 2, 7)]
        );
        let e = errs("<r>a & b</r>");
        assert_eq!(e.len(), 1);
        assert_eq!(e[0].0, "bad-entity");
    }

    #[test]
    fn duplicate_attribute() {
        let text = "<r>\n <link name='a' name='b'/>\n</r>";
        assert_eq!(errs(text), [("duplicate-attribute", 2, 17)]);
    }

    /// quick-xml's recovery after a repeat skips only to the next white space: a repeat whose
    /// value holds spaces gave a spurious `malformed-xml` after it (urdf_bad/
    /// duplicate_attribute.urdf); the iterator is restarted after the repeat's value.
    #[test]
    fn a_repeat_with_spaces_in_its_value_is_one_error() {
        assert_eq!(
            errs(r#"<axis xyz="0 0 1" xyz="1 0 0"/>"#),
            [("duplicate-attribute", 1, 19)]
        );
        let text = r#"<a x="1 2" x="3 4" y="5 6" x="7" y="8"/>"#;
        assert_eq!(
            errs(text),
            [
                ("duplicate-attribute", 1, 12),
                ("duplicate-attribute", 1, 28),
                ("duplicate-attribute", 1, 34)
            ]
        );
    }

    #[test]
    fn duplicates_among_many_attributes_are_found_by_the_map() {
        // More than SCAN_ATTRS attributes: a repeat of an early one and of a late one, each
        // reported once at its second occurrence, and every distinct attribute kept.
        let mut tag = String::from("<r");
        for i in 0..40 {
            tag.push_str(&format!(" a{i}='1'"));
        }
        tag.push_str(" a3='x' a39='y' b='2'/>");
        let col = |needle: &str| tag.find(needle).unwrap() as u32 + 2;
        assert_eq!(
            errs(&tag),
            [
                ("duplicate-attribute", 1, col(" a3='x'")),
                ("duplicate-attribute", 1, col(" a39='y'"))
            ]
        );
    }

    #[test]
    fn document_level_errors() {
        assert_eq!(errs(""), [("malformed-xml", 1, 1)]);
        assert_eq!(errs("  <!-- only -->\n"), [("malformed-xml", 2, 1)]);
        assert_eq!(errs("<a/>\n<b/>"), [("malformed-xml", 2, 1)]);
        assert_eq!(errs("hello <a/>"), [("malformed-xml", 1, 1)]);
        assert_eq!(errs("<a/>\n  junk"), [("malformed-xml", 2, 3)]);
        assert_eq!(errs("<a/><![CDATA[x]]>"), [("malformed-xml", 1, 5)]);
        assert_eq!(errs("<a/>&amp;"), [("malformed-xml", 1, 5)]);
        assert_eq!(errs("<a/><?xml version='1.0'?>"), [("malformed-xml", 1, 5)]);
    }

    #[test]
    fn strict_parse_wants_the_declaration_first() {
        let errs_strict = |t: &str| -> Vec<(&'static str, u32, u32)> {
            match parse_strict(&idx(t), &Limits::default()) {
                Ok(_) => vec![],
                Err(d) => d
                    .iter()
                    .map(|x| {
                        let s = x
                            .span
                            .as_ref()
                            .map(|s| (s.line, s.column))
                            .unwrap_or((0, 0));
                        (x.code, s.0, s.1)
                    })
                    .collect(),
            }
        };
        let decl = "<?xml version=\"1.0\"?>";
        assert_eq!(errs_strict(&format!("{decl}\n<a/>")), []);
        assert_eq!(errs_strict(&format!("\u{feff}{decl}\n<a/>")), []);
        assert_eq!(errs_strict("<a/>"), []);
        assert_eq!(
            errs_strict(&format!("\n  {decl}\n<a/>")),
            [("malformed-xml", 2, 3)]
        );
        assert_eq!(
            errs_strict(&format!("<!-- c -->{decl}<a/>")),
            [("malformed-xml", 1, 11)]
        );
        // A URDF keeps the ROS tolerance.
        assert!(parse(&idx(&format!("<!-- c -->{decl}<a/>")), &Limits::default()).is_ok());
    }

    #[test]
    fn broken_attribute_syntax() {
        assert_eq!(errs("<a x=1/>"), [("malformed-xml", 1, 6)]);
        assert_eq!(errs("<a x/>"), [("malformed-xml", 1, 5)]);
        assert_eq!(errs("<a x='1'y='2'/>"), [("malformed-xml", 1, 9)]);
        assert_eq!(errs("<a x='<'/>"), [("malformed-xml", 1, 7)]);
        assert_eq!(errs("< a/>"), [("malformed-xml", 1, 2)]);
        assert_eq!(errs("<1a/>"), [("malformed-xml", 1, 2)]);
    }

    #[test]
    fn prolog_comments_pis_bom_and_prefixes_are_fine() {
        let r = ok("\u{feff}<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<!-- c - c -->\n<?pi x?>\n<robot xmlns:xacro=\"http://ros.org/wiki/xacro\" name='r'>\n<xacro:property name=\"p\" value=\"1\"/><a x = \"1\" ></a >\n</robot>\n<!-- after -->\n");
        assert_eq!(r.name, "robot");
        assert_eq!(lc(&r.span), (4, 1));
        assert_eq!(r.children[0].name, "xacro:property");
        assert_eq!(r.children[1].attr("x").map(|a| a.value.as_str()), Some("1"));
        // Leading white space before the declaration is tolerated.
        assert_eq!(ok("\n  <?xml version='1.0'?>\n<r/>").name, "r");
        let r = ok("<r a=''/>");
        assert_eq!(
            r.attr("a").map(|a| (a.value.as_str(), a.value_span.len)),
            Some(("", 0))
        );
        assert_eq!(r.attr("a").map(|a| a.value_span.offset), Some(6));
    }

    #[test]
    fn text_between_children_is_concatenated() {
        let r = ok("<r>\n  one <c/> two\n</r>");
        assert_eq!(r.text, "one  two");
        let s = r.text_span.unwrap();
        assert_eq!((s.line, s.column, s.len), (2, 3, "one <c/> two".len()));
    }

    mod fuzz {
        use super::*;
        use proptest::prelude::*;

        const SAMPLE: &str = "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <!-- c -->\n  <link name=\"a&amp;b\">\n    <inertial><mass value=\"1\"/></inertial>\n  </link>\n  <joint name=\"j\" type=\"revolute\"><![CDATA[x]]>&#65;</joint>\n</robot>\n";

        fn no_panic(text: &str) {
            let lim = Limits {
                max_bytes: 1 << 20,
                max_depth: 16,
            };
            let _ = parse(&LineIndex::new("f", text), &lim);
        }

        proptest! {
            #![proptest_config(ProptestConfig::with_cases(2000))]
            #[test]
            fn random_strings_do_not_panic(s in "\\PC*") {
                no_panic(&s);
            }

            #[test]
            fn markup_soup_does_not_panic(s in "[<>/=&;#x'\" a-c!\\[\\]?\\-\r\n\t\u{e9}\u{feff}]{0,60}") {
                no_panic(&s);
            }

            #[test]
            fn random_bytes_do_not_panic(b in proptest::collection::vec(any::<u8>(), 0..200)) {
                no_panic(&String::from_utf8_lossy(&b));
            }

            #[test]
            fn mutated_documents_do_not_panic(
                edits in proptest::collection::vec((0usize..400, 0usize..4, "[<>/=&;'\"a \u{e9}]"), 1..6)
            ) {
                let mut s = SAMPLE.to_string();
                for (pos, kind, ins) in edits {
                    let mut p = pos % (s.len() + 1);
                    while !s.is_char_boundary(p) { p -= 1; }
                    match kind {
                        0 => s.insert_str(p, &ins),
                        1 => { s.truncate(p); }
                        _ => {
                            let mut q = (p + 1 + kind).min(s.len());
                            while !s.is_char_boundary(q) { q -= 1; }
                            s.replace_range(p..q, &ins);
                        }
                    }
                }
                no_panic(&s);
            }
        }

        #[test]
        fn sample_parses() {
            let r = ok(SAMPLE);
            assert_eq!(r.child("link").unwrap().attr("name").unwrap().value, "a&b");
            assert_eq!(r.child("joint").unwrap().text, "xA");
        }
    }
}
