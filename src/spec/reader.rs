//! Strict reading of a positioned XML element: every attribute must be known, numbers must
//! parse, required attributes must be present. Each problem becomes a positioned diagnostic;
//! reading goes on so that one run reports all of them.

use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, Span};
use crate::spec::xml::{Attr, Element};

/// A value with the place it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Spanned<T> {
    pub value: T,
    pub span: Span,
}

/// Reads the attributes of one element, remembering which were used.
pub struct AttrReader<'a> {
    el: &'a Element,
    used: Vec<bool>,
}

impl<'a> AttrReader<'a> {
    pub fn new(el: &'a Element) -> Self {
        AttrReader {
            el,
            used: vec![false; el.attrs.len()],
        }
    }

    fn find(&mut self, name: &str) -> Option<&'a Attr> {
        let i = self.el.attrs.iter().position(|a| a.name == name)?;
        self.used[i] = true;
        Some(&self.el.attrs[i])
    }

    /// An optional string attribute.
    pub fn string(&mut self, name: &str) -> Option<Spanned<String>> {
        self.find(name).map(|a| Spanned {
            value: a.value.clone(),
            span: a.value_span.clone(),
        })
    }

    /// A required string attribute (an error at the element when missing).
    pub fn required_string(
        &mut self,
        name: &str,
        diags: &mut Diagnostics,
    ) -> Option<Spanned<String>> {
        let v = self.string(name);
        if v.is_none() {
            diags.push(
                Diagnostic::error(
                    "missing-attribute",
                    Some(self.el.span.clone()),
                    format!("`<{}>` has no `{name}` attribute", self.el.name),
                )
                .with_expected(format!("`{name}=\"...\"`")),
            );
        }
        v
    }

    /// An optional number; a value that does not parse or is not finite is an error.
    pub fn number(&mut self, name: &str, diags: &mut Diagnostics) -> Option<Spanned<f64>> {
        let a = self.find(name)?;
        parse_number(a, diags).map(|v| Spanned {
            value: v,
            span: a.value_span.clone(),
        })
    }

    pub fn required_number(&mut self, name: &str, diags: &mut Diagnostics) -> Option<Spanned<f64>> {
        if self.el.attr(name).is_none() {
            diags.push(
                Diagnostic::error(
                    "missing-attribute",
                    Some(self.el.span.clone()),
                    format!("`<{}>` has no `{name}` attribute", self.el.name),
                )
                .with_expected(format!("`{name}=\"<number>\"`")),
            );
            return None;
        }
        self.number(name, diags)
    }

    /// An optional boolean (`true`, `false`, `1`, `0`: XML Schema's `xs:boolean`); anything else
    /// is a `bad-value` error at the value.
    pub fn boolean(&mut self, name: &str, diags: &mut Diagnostics) -> Option<Spanned<bool>> {
        let a = self.find(name)?;
        let value = match a.value.as_str() {
            "true" | "1" => true,
            "false" | "0" => false,
            other => {
                diags.push(
                    Diagnostic::error(
                        "bad-value",
                        Some(a.value_span.clone()),
                        format!("`{name}` is `{other}`, not a boolean"),
                    )
                    .with_expected("`true` or `false`"),
                );
                return None;
            }
        };
        Some(Spanned {
            value,
            span: a.value_span.clone(),
        })
    }

    /// Three numbers separated by white space.
    pub fn vector3(&mut self, name: &str, diags: &mut Diagnostics) -> Option<Spanned<[f64; 3]>> {
        let a = self.find(name)?;
        parse_vector3(a, diags).map(|v| Spanned {
            value: v,
            span: a.value_span.clone(),
        })
    }

    /// Report every attribute not read, except XML namespace and schema-instance attributes.
    pub fn finish(self, known: &[&str], diags: &mut Diagnostics) {
        for (a, used) in self.el.attrs.iter().zip(&self.used) {
            if *used || a.name.starts_with("xmlns") || a.name.starts_with("xsi:") {
                continue;
            }
            let mut d = Diagnostic::error(
                "unknown-attribute",
                Some(a.name_span.clone()),
                format!("`<{}>` has no attribute `{}`", self.el.name, a.name),
            )
            .with_expected(one_of(known));
            if let Some(h) = did_you_mean(&a.name, known.iter().copied()) {
                d = d.with_hint(h);
            }
            diags.push(d);
        }
    }
}

/// "one of `a`, `b`, `c`".
pub fn one_of(names: &[&str]) -> String {
    let list: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    if list.len() == 1 {
        list[0].clone()
    } else {
        format!("one of {}", list.join(", "))
    }
}

/// Parse a finite f64, or push `bad-number` / `non-finite` at the value.
pub fn parse_number(a: &Attr, diags: &mut Diagnostics) -> Option<f64> {
    let t = a.value.trim();
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Some(v),
        Ok(_) => {
            diags.push(
                Diagnostic::error(
                    "non-finite",
                    Some(a.value_span.clone()),
                    format!("`{}` must be finite, found `{t}`", a.name),
                )
                .with_expected("a finite number"),
            );
            None
        }
        Err(_) => {
            diags.push(
                Diagnostic::error(
                    "bad-number",
                    Some(a.value_span.clone()),
                    format!("`{}` is not a number: `{t}`", a.name),
                )
                .with_expected("a number such as 0.05 or 1e-3"),
            );
            None
        }
    }
}

/// Parse exactly three finite numbers, positioning errors at the offending token.
pub fn parse_vector3(a: &Attr, diags: &mut Diagnostics) -> Option<[f64; 3]> {
    let mut out = [0.0; 3];
    let mut n = 0;
    let mut ok = true;
    let base = &a.value_span;
    for (off, tok) in tokens(&a.value) {
        let span = Span {
            offset: base.offset + off,
            column: base.column + a.value[..off].chars().count() as u32,
            len: tok.len(),
            ..base.clone()
        };
        match tok.parse::<f64>() {
            Ok(v) if v.is_finite() => {
                if n < 3 {
                    out[n] = v;
                }
            }
            Ok(_) => {
                ok = false;
                diags.push(
                    Diagnostic::error(
                        "non-finite",
                        Some(span),
                        format!("`{}` has a non-finite component `{tok}`", a.name),
                    )
                    .with_expected("finite numbers"),
                );
            }
            Err(_) => {
                ok = false;
                diags.push(
                    Diagnostic::error(
                        "bad-number",
                        Some(span),
                        format!("`{}` has a component that is not a number: `{tok}`", a.name),
                    )
                    .with_expected("three numbers separated by spaces"),
                );
            }
        }
        n += 1;
    }
    if n != 3 {
        diags.push(
            Diagnostic::error(
                "wrong-count",
                Some(base.clone()),
                format!("`{}` has {n} numbers", a.name),
            )
            .with_expected("3 numbers"),
        );
        return None;
    }
    ok.then_some(out)
}

/// The white-space separated tokens of an attribute value, each with its own span (exact when
/// the raw value has no entity references, else at the value's start).
pub fn token_spans(v: &Spanned<String>) -> Vec<(Span, String)> {
    tokens(&v.value)
        .map(|(off, tok)| {
            let span = if v.span.len == v.value.len() {
                Span {
                    offset: v.span.offset + off,
                    column: v.span.column + v.value[..off].chars().count() as u32,
                    len: tok.len(),
                    ..v.span.clone()
                }
            } else {
                v.span.clone()
            };
            (span, tok.to_string())
        })
        .collect()
}

/// White-space separated tokens with their byte offsets.
fn tokens(s: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut rest = 0;
    std::iter::from_fn(move || {
        let tail = &s[rest..];
        let start = tail.find(|c: char| !c.is_whitespace())?;
        let after = &tail[start..];
        let len = after.find(char::is_whitespace).unwrap_or(after.len());
        let off = rest + start;
        rest = off + len;
        Some((off, &s[off..off + len]))
    })
}

/// Whether `root` is the expected root element of one of musclesim's own files; if not, a
/// `wrong-root` error at its name (the one check every reader starts with).
pub fn check_root(root: &Element, expected: &str, diags: &mut Diagnostics) -> bool {
    if root.name == expected {
        return true;
    }
    diags.push(
        Diagnostic::error(
            "wrong-root",
            Some(root.name_span.clone()),
            format!("the root element is `<{}>`", root.name),
        )
        .with_expected(format!("`<{expected}>`")),
    );
    false
}

/// Report every child element not in `known`, and any text or CDATA directly inside `el`
/// (no element of musclesim's own files takes text: stray text is a fault, not a comment).
pub fn check_children(el: &Element, known: &[&str], diags: &mut Diagnostics) {
    if let Some(span) = &el.text_span {
        let shown: String = el.text.chars().take(40).collect();
        let more = if el.text.chars().count() > 40 {
            "..."
        } else {
            ""
        };
        diags.push(
            Diagnostic::error(
                "unexpected-text",
                Some(span.clone()),
                format!(
                    "`<{}>` takes no text, found `{}{more}`",
                    el.name,
                    shown.escape_debug()
                ),
            )
            .with_expected("only child elements, comments and white space")
            .with_hint("use an XML comment `<!-- ... -->` for notes"),
        );
    }
    for c in &el.children {
        if !known.contains(&c.name.as_str()) {
            let mut d = Diagnostic::error(
                "unknown-element",
                Some(c.name_span.clone()),
                format!("`<{}>` cannot contain `<{}>`", el.name, c.name),
            )
            .with_expected(one_of(known));
            if let Some(h) = did_you_mean(&c.name, known.iter().copied()) {
                d = d.with_hint(h);
            }
            diags.push(d);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_keep_offsets() {
        let t: Vec<_> = tokens("  0 0.1  O.2 ").collect();
        assert_eq!(t, vec![(2, "0"), (4, "0.1"), (9, "O.2")]);
    }
}
