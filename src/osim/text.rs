//! Reading OpenSim's element-text values (`<mass>1.86</mass>`, `<location>x y z</location>`)
//! with their spans: every number list, name and flag of an `.osim` is element text, not an
//! attribute. A value that is missing, not a number or of the wrong count is a positioned
//! error at the element (its text when it has some).

use crate::diagnostics::{Diagnostic, Diagnostics, Span};
use crate::spec::xml::Element;

/// Where `el`'s value is: its text, else its start tag.
pub fn value_span(el: &Element) -> Span {
    el.text_span.clone().unwrap_or_else(|| el.span.clone())
}

/// The numbers of `el`'s text, exactly `n` of them (`None` when `n` is 0: any count).
pub fn numbers(el: &Element, n: usize, d: &mut Diagnostics) -> Option<Vec<f64>> {
    let mut out = Vec::new();
    for tok in el.text.split_whitespace() {
        match tok.parse::<f64>() {
            Ok(v) if v.is_finite() => out.push(v),
            _ => {
                d.push(
                    Diagnostic::error(
                        "bad-number",
                        Some(value_span(el)),
                        format!(
                            "`<{}>` holds `{tok}`, which is not a finite number",
                            el.name
                        ),
                    )
                    .with_expected("finite numbers separated by white space"),
                );
                return None;
            }
        }
    }
    if n > 0 && out.len() != n {
        d.push(
            Diagnostic::error(
                "bad-number",
                Some(value_span(el)),
                format!("`<{}>` holds {} number(s)", el.name, out.len()),
            )
            .with_expected(format!("{n} numbers")),
        );
        return None;
    }
    Some(out)
}

/// The required child `name` of `el` (`missing-element` at `el` otherwise).
pub fn required<'a>(el: &'a Element, name: &str, d: &mut Diagnostics) -> Option<&'a Element> {
    let c = el.child(name);
    if c.is_none() {
        d.push(
            Diagnostic::error(
                "missing-element",
                Some(el.span.clone()),
                format!("`<{}>` has no `<{name}>`", el.name),
            )
            .with_expected(format!("a `<{name}>` child")),
        );
    }
    c
}

/// The numbers of the child `name`: `default` when the child is absent.
pub fn child_numbers<const N: usize>(
    el: &Element,
    name: &str,
    default: [f64; N],
    d: &mut Diagnostics,
) -> Option<[f64; N]> {
    let Some(c) = el.child(name) else {
        return Some(default);
    };
    let v = numbers(c, N, d)?;
    let mut out = default;
    out.copy_from_slice(&v);
    Some(out)
}

/// The one number of the child `name`, `default` when absent.
pub fn child_number(el: &Element, name: &str, default: f64, d: &mut Diagnostics) -> Option<f64> {
    child_numbers::<1>(el, name, [default], d).map(|[v]| v)
}

/// The flag of the child `name` (`true`/`false`), `default` when absent.
pub fn child_flag(el: &Element, name: &str, default: bool, d: &mut Diagnostics) -> Option<bool> {
    let Some(c) = el.child(name) else {
        return Some(default);
    };
    match c.text.as_str() {
        "true" => Some(true),
        "false" => Some(false),
        other => {
            d.push(
                Diagnostic::error(
                    "bad-flag",
                    Some(value_span(c)),
                    format!("`<{name}>` holds `{other}`"),
                )
                .with_expected("`true` or `false`"),
            );
            None
        }
    }
}

/// The trimmed text of the child `name` (empty when absent).
pub fn child_text<'a>(el: &'a Element, name: &str) -> &'a str {
    el.child(name).map(|c| c.text.as_str()).unwrap_or("")
}

/// The `name` attribute of an OpenSim object (`missing-attribute` when absent or empty).
pub fn object_name(el: &Element, d: &mut Diagnostics) -> Option<String> {
    match el.attr("name") {
        Some(a) if !a.value.trim().is_empty() => Some(a.value.trim().to_string()),
        _ => {
            d.push(
                Diagnostic::error(
                    "missing-attribute",
                    Some(el.span.clone()),
                    format!("`<{}>` has no name", el.name),
                )
                .with_expected("a `name=\"...\"` attribute"),
            );
            None
        }
    }
}

/// The objects of a set: the children of `<objects>` of the child `set` (none when absent).
pub fn objects<'a>(el: &'a Element, set: &str) -> impl Iterator<Item = &'a Element> + 'a {
    el.child(set)
        .and_then(|s| s.child("objects"))
        .into_iter()
        .flat_map(|o| o.children.iter())
}

/// The last segment of a component path (`/jointset/knee_r/knee_angle_r` -> `knee_angle_r`).
pub fn last_segment(path: &str) -> &str {
    path.trim().rsplit('/').next().unwrap_or("")
}
