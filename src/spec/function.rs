//! The function elements of the muscle file (format 2): the one reader of
//! `<constant>`, `<linear>`, `<piecewise_linear>`, `<natural_cubic_spline>`, `<simm_spline>`,
//! `<polynomial>` and `<multiplier>` into [`geometry::function::Function`], used wherever a
//! function of one coordinate is allowed (a moving point's axes, a coupling).
//!
//! This module implements no equation of Thelen (2003); it is input plumbing. The element names
//! and attributes are those of `/work/wt/FORMATS.md` (the format contract), documented in
//! `schemas/muscles.xsd`:
//!
//! | element | attributes | [`Function`] | OpenSim class |
//! |---|---|---|---|
//! | `<constant>` | `value` | [`Function::Constant`] | `Constant` |
//! | `<linear>` | `slope`, `intercept` | [`Function::Linear`] | `LinearFunction` |
//! | `<piecewise_linear>` | `x`, `y` (lists) | [`Function::PiecewiseLinear`] | `PiecewiseLinearFunction` |
//! | `<natural_cubic_spline>` | `x`, `y` | [`Function::NaturalCubicSpline`] | none (see [`crate::geometry::function`]) |
//! | `<simm_spline>` | `x`, `y` | [`Function::SimmSpline`] | `SimmSpline` (and OpenSim's `NaturalCubicSpline`) |
//! | `<polynomial>` | `coefficients` (highest power first) | [`Function::Polynomial`] | `PolynomialFunction` |
//! | `<multiplier>` | `scale`, one function child | [`Function::Multiplier`] | `MultiplierFunction` |
//!
//! Every problem is a positioned diagnostic, all of them collected: `bad-number` / `non-finite`
//! at the offending list entry, `length-mismatch` (x and y differ in length, at `y`),
//! `too-few-knots` (a spline needs 2 knots, a piecewise linear function 2, a polynomial 1
//! coefficient), `not-increasing` (at the first x that is not greater than the one before),
//! `unknown-element` (with a did-you-mean hint), `missing-function` / `extra-function` (a
//! container holds exactly one function element). The numbers are then handed to the
//! constructors of [`Function`], which validate again (their error would be a defect of this
//! reader, reported as `bad-function` rather than a panic).

use super::reader::{check_children, one_of, token_spans, AttrReader, Spanned};
use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, Span};
use crate::geometry::function::Function;
use crate::spec::xml::Element;

/// The names of the function elements, in the order the docs list them.
pub const FUNCTION_ELEMENTS: &[&str] = &[
    "constant",
    "linear",
    "piecewise_linear",
    "natural_cubic_spline",
    "simm_spline",
    "polynomial",
    "multiplier",
];

/// Whether `name` is one of the function elements.
pub fn is_function_element(name: &str) -> bool {
    FUNCTION_ELEMENTS.contains(&name)
}

/// The one function element inside `parent` (which may hold nothing else), read. Errors:
/// `missing-function` (none, at the parent), `extra-function` (a second one, at it),
/// `unknown-element` for any other child, and every error of [`read_function`].
pub fn read_function_child(parent: &Element, d: &mut Diagnostics) -> Option<Spanned<Function>> {
    check_children(parent, FUNCTION_ELEMENTS, d);
    let mut funcs = parent
        .children
        .iter()
        .filter(|c| is_function_element(&c.name));
    let Some(first) = funcs.next() else {
        // A child that is not a function is reported already (`unknown-element`).
        if !parent.children.is_empty() {
            return None;
        }
        d.push(
            Diagnostic::error(
                "missing-function",
                Some(parent.span.clone()),
                format!("`<{}>` holds no function element", parent.name),
            )
            .with_expected(one_of(FUNCTION_ELEMENTS))
            .with_hint("for a fixed value write `<constant value=\"...\"/>`"),
        );
        return None;
    };
    for extra in funcs {
        d.push(
            Diagnostic::error(
                "extra-function",
                Some(extra.name_span.clone()),
                format!(
                    "`<{}>` holds a second function element `<{}>`",
                    parent.name, extra.name
                ),
            )
            .with_expected("exactly one function element"),
        );
    }
    read_function(first, d).map(|f| Spanned {
        value: f,
        span: first.span.clone(),
    })
}

/// One function element, read (see the module docs for the elements and errors). `None` when
/// any error was pushed.
pub fn read_function(el: &Element, d: &mut Diagnostics) -> Option<Function> {
    let mut r = AttrReader::new(el);
    let before = d.errors().count();
    let f = match el.name.as_str() {
        "constant" => {
            let v = r.required_number("value", d);
            r.finish(&["value"], d);
            check_children(el, &[], d);
            v.map(|v| Function::constant(v.value))
        }
        "linear" => {
            let slope = r.required_number("slope", d);
            let intercept = r.required_number("intercept", d);
            r.finish(&["slope", "intercept"], d);
            check_children(el, &[], d);
            match (slope, intercept) {
                (Some(s), Some(i)) => Some(Function::linear(s.value, i.value)),
                _ => None,
            }
        }
        "piecewise_linear" | "natural_cubic_spline" | "simm_spline" => {
            let knots = read_knots(el, &mut r, d);
            r.finish(&["x", "y"], d);
            check_children(el, &[], d);
            knots.map(|(x, y)| match el.name.as_str() {
                "piecewise_linear" => Function::piecewise_linear(&x, &y),
                "natural_cubic_spline" => Function::natural_cubic_spline(&x, &y),
                _ => Function::simm_spline(&x, &y),
            })
        }
        "polynomial" => {
            let c = read_list(el, &mut r, "coefficients", d);
            r.finish(&["coefficients"], d);
            check_children(el, &[], d);
            c.and_then(|(c, span)| {
                at_least(el, "coefficients", c.len(), 1, &span, d).then(|| Function::polynomial(&c))
            })
        }
        "multiplier" => {
            let scale = r.required_number("scale", d);
            r.finish(&["scale"], d);
            let inner = read_function_child(el, d);
            match (scale, inner) {
                (Some(s), Some(f)) => Some(Function::multiplier(s.value, f.value)),
                _ => None,
            }
        }
        other => {
            unknown_function(el, other, d);
            None
        }
    };
    let f = match f? {
        Ok(f) => f,
        Err(e) => {
            d.push(Diagnostic::error(
                "bad-function",
                Some(el.span.clone()),
                e.to_string(),
            ));
            return None;
        }
    };
    (d.errors().count() == before).then_some(f)
}

/// `unknown-element` for an element that is not a function.
fn unknown_function(el: &Element, name: &str, d: &mut Diagnostics) {
    let mut diag = Diagnostic::error(
        "unknown-element",
        Some(el.name_span.clone()),
        format!("`<{name}>` is not a function element"),
    )
    .with_expected(one_of(FUNCTION_ELEMENTS));
    if let Some(h) = did_you_mean(name, FUNCTION_ELEMENTS.iter().copied()) {
        diag = diag.with_hint(h);
    }
    d.push(diag);
}

/// `too-few-knots` at `span` unless `found >= needed`.
fn at_least(
    el: &Element,
    what: &str,
    found: usize,
    needed: usize,
    span: &Span,
    d: &mut Diagnostics,
) -> bool {
    if found >= needed {
        return true;
    }
    d.push(
        Diagnostic::error(
            "too-few-knots",
            Some(span.clone()),
            format!(
                "`<{}>` has {found} {what}, at least {needed} needed",
                el.name
            ),
        )
        .with_expected(format!("at least {needed} numbers")),
    );
    false
}

/// The `x` and `y` lists of a spline-like element, checked: same length, at least 2 knots, x
/// strictly increasing.
fn read_knots(
    el: &Element,
    r: &mut AttrReader,
    d: &mut Diagnostics,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let x = read_list(el, r, "x", d);
    let y = read_list(el, r, "y", d);
    let ((x, xs), (y, ys)) = (x?, y?);
    if x.len() != y.len() {
        d.push(
            Diagnostic::error(
                "length-mismatch",
                Some(ys.clone()),
                format!(
                    "`<{}>` has {} x values but {} y values",
                    el.name,
                    x.len(),
                    y.len()
                ),
            )
            .with_expected(format!("{} y values, one per x", x.len())),
        );
        return None;
    }
    if !at_least(el, "knots", x.len(), 2, &xs, d) {
        return None;
    }
    if let Some(i) = (1..x.len()).find(|&i| !(x[i] > x[i - 1])) {
        let spans = token_spans(&Spanned {
            value: el.attr("x").map(|a| a.value.clone()).unwrap_or_default(),
            span: xs.clone(),
        });
        let at = spans.get(i).map(|s| s.0.clone()).unwrap_or(xs);
        d.push(
            Diagnostic::error(
                "not-increasing",
                Some(at),
                format!(
                    "`<{}>`: x value {} ({}) is not greater than the one before ({})",
                    el.name,
                    i + 1,
                    x[i],
                    x[i - 1]
                ),
            )
            .with_expected("strictly increasing x values")
            .with_hint("sort the knots by x and remove repeated ones"),
        );
        return None;
    }
    Some((x, y))
}

/// A required list of finite numbers, each bad entry positioned; with the span of the value.
fn read_list(
    el: &Element,
    r: &mut AttrReader,
    name: &str,
    d: &mut Diagnostics,
) -> Option<(Vec<f64>, Span)> {
    let s = r.required_string(name, d)?;
    let mut out = Vec::new();
    let mut ok = true;
    for (span, tok) in token_spans(&s) {
        match tok.parse::<f64>() {
            Ok(v) if v.is_finite() => out.push(v),
            Ok(_) => {
                ok = false;
                d.push(
                    Diagnostic::error(
                        "non-finite",
                        Some(span),
                        format!("`<{}>` `{name}` has a non-finite entry `{tok}`", el.name),
                    )
                    .with_expected("finite numbers"),
                );
            }
            Err(_) => {
                ok = false;
                d.push(
                    Diagnostic::error(
                        "bad-number",
                        Some(span),
                        format!(
                            "`<{}>` `{name}` has an entry that is not a number: `{tok}`",
                            el.name
                        ),
                    )
                    .with_expected("numbers separated by spaces"),
                );
            }
        }
    }
    ok.then_some((out, s.span))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::LineIndex;
    use crate::spec::xml;

    /// Parse `text` (a `<f>` container) and read its one function.
    fn read(text: &str) -> (Option<Function>, Diagnostics) {
        let index = LineIndex::new("f.xml", text);
        let root = xml::parse_strict(&index, &xml::Limits::default()).unwrap();
        let mut d = Diagnostics::new();
        let f = read_function_child(&root, &mut d).map(|s| s.value);
        (f, d)
    }

    fn codes(d: &Diagnostics) -> Vec<(&'static str, u32, u32)> {
        d.iter()
            .map(|x| {
                let s = x.span.as_ref().unwrap();
                (x.code, s.line, s.column)
            })
            .collect()
    }

    #[test]
    fn every_kind_reads_into_its_function() {
        let cases = [
            ("<constant value=\"0.5\"/>", Function::constant(0.5)),
            (
                "<linear slope=\"2\" intercept=\"-1\"/>",
                Function::linear(2.0, -1.0),
            ),
            (
                "<piecewise_linear x=\"0 1 3\" y=\"0 2 2\"/>",
                Function::piecewise_linear(&[0.0, 1.0, 3.0], &[0.0, 2.0, 2.0]),
            ),
            (
                "<simm_spline x=\"0 1 2 4\" y=\"0 1 0 3\"/>",
                Function::simm_spline(&[0.0, 1.0, 2.0, 4.0], &[0.0, 1.0, 0.0, 3.0]),
            ),
            (
                "<natural_cubic_spline x=\"0 1 2\" y=\"1 0 1\"/>",
                Function::natural_cubic_spline(&[0.0, 1.0, 2.0], &[1.0, 0.0, 1.0]),
            ),
            (
                "<polynomial coefficients=\"1 0 -2\"/>",
                Function::polynomial(&[1.0, 0.0, -2.0]),
            ),
        ];
        for (text, want) in cases {
            let (f, d) = read(&format!("<f>{text}</f>"));
            assert!(d.is_empty(), "{text}: {d:?}");
            assert_eq!(f, Some(want.unwrap()), "{text}");
        }
        let (f, d) = read(
            "<f><multiplier scale=\"2\"><linear slope=\"3\" intercept=\"1\"/></multiplier></f>",
        );
        assert!(d.is_empty(), "{d:?}");
        let f = f.unwrap();
        // 2 (3 x + 1) at x = 0.5: 5, slope 6.
        assert_eq!(f.eval(0.5).value, 5.0);
        assert_eq!(f.eval(0.5).d1, 6.0);
    }

    #[test]
    fn errors_are_positioned_at_the_fault() {
        let (f, d) = read("<f>\n  <simm_spline x=\"0 1 1\" y=\"0 1 2\"/>\n</f>");
        assert!(f.is_none());
        // The third x (1) repeats the second: column of that token.
        assert_eq!(codes(&d), vec![("not-increasing", 2, 23)]);

        let (_, d) = read("<f><piecewise_linear x=\"0 1\" y=\"0 1 2\"/></f>");
        assert_eq!(codes(&d), vec![("length-mismatch", 1, 33)]);

        let (_, d) = read("<f><simm_spline x=\"0\" y=\"0\"/></f>");
        assert_eq!(codes(&d), vec![("too-few-knots", 1, 20)]);

        let (_, d) = read("<f><simm_spline x=\"0 a 2\" y=\"0 1 nan\"/></f>");
        assert_eq!(
            codes(&d),
            vec![("bad-number", 1, 22), ("non-finite", 1, 34)]
        );

        let (_, d) = read("<f><simm_splin x=\"0 1\" y=\"0 1\"/></f>");
        assert_eq!(codes(&d)[0], ("unknown-element", 1, 5));
        assert!(d.iter().any(|x| x.to_string().contains("simm_spline")
            || x.hint.as_deref().is_some_and(|h| h.contains("simm_spline"))));

        let (_, d) = read("<f/>");
        assert_eq!(codes(&d), vec![("missing-function", 1, 1)]);

        let (_, d) = read("<f><constant value=\"1\"/><constant value=\"2\"/></f>");
        assert_eq!(codes(&d), vec![("extra-function", 1, 26)]);

        let (_, d) = read("<f><polynomial coefficients=\"\"/></f>");
        assert_eq!(codes(&d), vec![("too-few-knots", 1, 30)]);

        let (_, d) = read("<f><multiplier scale=\"2\"/></f>");
        assert_eq!(codes(&d), vec![("missing-function", 1, 4)]);

        let (_, d) = read("<f><linear slope=\"1\" offset=\"0\"/></f>");
        assert_eq!(
            codes(&d),
            vec![("missing-attribute", 1, 4), ("unknown-attribute", 1, 22)]
        );
    }
}
