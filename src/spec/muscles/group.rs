//! `<group name="..." muscles="..."/>` (format 2, a child of the root): a named set of the file's
//! muscles, which a protocol's direction may name in its `agonists="..."` and
//! `antagonists="..."` lists in place of the muscles themselves.
//!
//! This module implements no equation; it is input plumbing. What is checked here (every fault
//! positioned): the name is a path name (`bad-name`: it is written in lists separated by white
//! space), unique among the groups (`duplicate-group`) and not a muscle's name
//! (`group-name-clash`: a list naming it would be ambiguous); `muscles` lists at least one muscle
//! (`empty-group`), each one of the file's (`unknown-muscle`, with a did-you-mean) and each once
//! (`duplicate-member`); a format-1 file with a group is `format-too-old`.

use super::super::reader::{one_of, token_spans, AttrReader, Spanned};
use super::{too_old, MuscleSpec};
use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, Span};
use crate::names::check_path_name;
use crate::spec::reader::check_children;
use crate::spec::xml::Element;

/// A named set of muscles, as written.
#[derive(Clone, Debug)]
pub struct MuscleGroupSpec {
    pub name: Spanned<String>,
    /// The element's start tag.
    pub span: Span,
    /// The members in file order, each with its span in `muscles`.
    pub muscles: Vec<Spanned<String>>,
}

/// Read one `<group>`; `None` when its required attributes are missing (reported).
pub fn read_group(c: &Element, d: &mut Diagnostics) -> Option<MuscleGroupSpec> {
    let mut r = AttrReader::new(c);
    let name = r.required_string("name", d);
    let muscles = r.required_string("muscles", d);
    r.finish(&["name", "muscles"], d);
    check_children(c, &[], d);
    let (name, list) = (name?, muscles?);
    check_path_name("group name", &name.value, &name.span, d);
    let muscles: Vec<Spanned<String>> = token_spans(&list)
        .into_iter()
        .map(|(span, value)| Spanned { value, span })
        .collect();
    if muscles.is_empty() {
        d.push(
            Diagnostic::error(
                "empty-group",
                Some(list.span.clone()),
                format!("group `{}` lists no muscle", name.value),
            )
            .with_expected("one or more muscle names separated by white space"),
        );
    }
    Some(MuscleGroupSpec {
        name,
        span: c.span.clone(),
        muscles,
    })
}

/// The checks that need the whole file: names unique and apart from the muscles', members
/// known and listed once, format 2.
pub fn check_groups(
    groups: &[MuscleGroupSpec],
    muscles: &[MuscleSpec],
    format: u32,
    d: &mut Diagnostics,
) {
    let names: Vec<&str> = muscles.iter().map(|m| m.name.value.as_str()).collect();
    for (i, g) in groups.iter().enumerate() {
        if format < 2 {
            d.push(too_old(g.span.clone(), "`<group>`"));
        }
        if let Some(prev) = groups[..i].iter().find(|p| p.name.value == g.name.value) {
            d.push(Diagnostic::error(
                "duplicate-group",
                Some(g.name.span.clone()),
                format!(
                    "group `{}` is defined twice (first at line {})",
                    g.name.value, prev.name.span.line
                ),
            ));
        }
        if names.contains(&g.name.value.as_str()) {
            d.push(
                Diagnostic::error(
                    "group-name-clash",
                    Some(g.name.span.clone()),
                    format!(
                        "group `{}` has the name of a muscle: a direction naming it would be ambiguous",
                        g.name.value
                    ),
                )
                .with_hint("give the group a name no muscle has"),
            );
        }
        for (k, m) in g.muscles.iter().enumerate() {
            if g.muscles[..k].iter().any(|p| p.value == m.value) {
                d.push(Diagnostic::error(
                    "duplicate-member",
                    Some(m.span.clone()),
                    format!("group `{}` lists muscle `{}` twice", g.name.value, m.value),
                ));
            } else if !names.contains(&m.value.as_str()) {
                let mut diag = Diagnostic::error(
                    "unknown-muscle",
                    Some(m.span.clone()),
                    format!(
                        "group `{}` names unknown muscle `{}`",
                        g.name.value, m.value
                    ),
                )
                .with_expected(one_of(&names));
                if let Some(h) = did_you_mean(&m.value, names.iter().copied()) {
                    diag = diag.with_hint(h);
                }
                d.push(diag);
            }
        }
    }
}
