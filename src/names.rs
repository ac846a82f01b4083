//! The two name rules (issue 11, class 1), owned here and used by every reader.
//!
//! - **Path names** become part of an output file name (protocol, direction, subject group,
//!   variant names; `paper.toml` group keys and figure files): they match
//!   `[A-Za-z0-9_][A-Za-z0-9_.+-]*`, are not `.` or `..` and have at most
//!   [`PATH_NAME_MAX`] characters, so that a name can never leave its folder, hide a file or
//!   need quoting on any file system. The schemas state the same pattern.
//! - **Model names** (URDF links and joints, muscles) are accepted as URDF tools accept them
//!   (`LFoot/FSR/CenterFront_sensor`, `joint_0.0`, `${prefix}joint_eef`): any non-empty
//!   string without control characters and without leading or trailing white space. A model
//!   name never becomes a path component; where it reaches a CSV, the CSV writer quotes it.
//!
//! Both failures are the positioned error `bad-name`.

use crate::diagnostics::{Diagnostic, Diagnostics, Span};

/// The longest path name, in characters.
pub const PATH_NAME_MAX: usize = 64;

/// The pattern of a path name, as the schemas state it (`xs:pattern`).
pub const PATH_NAME_PATTERN: &str = "[A-Za-z0-9_][A-Za-z0-9_.+-]*";

/// Why `name` is not a path name, or `None` when it is one.
pub fn path_name_problem(name: &str) -> Option<String> {
    let first_ok = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let rest_ok = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '+' | '-');
    let n = name.chars().count();
    if name.is_empty() {
        Some("is empty".into())
    } else if name == "." || name == ".." {
        Some(format!("`{}` names a folder", name.escape_debug()))
    } else if n > PATH_NAME_MAX {
        Some(format!("has {n} characters, more than {PATH_NAME_MAX}"))
    } else if let Some(c) = name.chars().next().filter(|c| !first_ok(*c)) {
        Some(format!("starts with `{}`", c.escape_debug()))
    } else {
        name.chars()
            .find(|c| !rest_ok(*c))
            .map(|c| format!("contains `{}`", c.escape_debug()))
    }
}

/// Whether `name` is a path name.
pub fn is_path_name(name: &str) -> bool {
    path_name_problem(name).is_none()
}

/// Why `name` is not a model name, or `None` when it is one.
pub fn model_name_problem(name: &str) -> Option<String> {
    if name.is_empty() {
        Some("is empty".into())
    } else if let Some(c) = name.chars().find(|c| c.is_control()) {
        Some(format!("contains the control character {:?}", c))
    } else if name.starts_with(char::is_whitespace) || name.ends_with(char::is_whitespace) {
        Some("starts or ends with white space".into())
    } else {
        None
    }
}

/// `bad-name` at `span` when `name` (the `what` of the file, for example "protocol name")
/// is not a path name.
pub fn check_path_name(what: &str, name: &str, span: &Span, diags: &mut Diagnostics) {
    diags.0.extend(path_name_error(what, name, span));
}

/// `bad-name` at `span` when `name` is not a model name.
pub fn check_model_name(what: &str, name: &str, span: &Span, diags: &mut Diagnostics) {
    diags.0.extend(model_name_error(what, name, span));
}

/// The `bad-name` error of a name that is not a path name.
pub fn path_name_error(what: &str, name: &str, span: &Span) -> Option<Diagnostic> {
    path_name_problem(name).map(|why| {
        Diagnostic::error(
            "bad-name",
            Some(span.clone()),
            format!(
                "{what} `{}` {why}: it becomes part of output file names",
                name.escape_debug()
            ),
        )
        .with_expected(format!(
            "a name matching {PATH_NAME_PATTERN}, not `.` or `..`, at most {PATH_NAME_MAX} characters"
        ))
        .with_hint("use letters, digits and `_`, optionally `.`, `+` and `-` after the first")
    })
}

/// The `bad-name` error of a name that is not a model name.
pub fn model_name_error(what: &str, name: &str, span: &Span) -> Option<Diagnostic> {
    model_name_problem(name).map(|why| {
        Diagnostic::error(
            "bad-name",
            Some(span.clone()),
            format!("{what} `{}` {why}", name.escape_debug()),
        )
        .with_expected(
            "a non-empty name without control characters or leading or trailing white space",
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_names() {
        for ok in [
            "twitch",
            "pf",
            "best-fit",
            "a.b",
            "x+y",
            "_",
            "0",
            "young_male",
        ] {
            assert!(is_path_name(ok), "{ok}");
        }
        let long = "a".repeat(PATH_NAME_MAX + 1);
        for bad in [
            "",
            ".",
            "..",
            ".hidden",
            "-flag",
            "x/../../../../victim_data",
            "../../../../escaped_twitch",
            "a b",
            "a\\b",
            "a\nb",
            "é",
            "a:b",
            long.as_str(),
        ] {
            assert!(!is_path_name(bad), "{bad:?}");
        }
        assert!(is_path_name(&"a".repeat(PATH_NAME_MAX)));
        assert_eq!(path_name_problem("a/b").unwrap(), "contains `/`");
        assert_eq!(path_name_problem("..").unwrap(), "`..` names a folder");
    }

    #[test]
    fn model_names() {
        for ok in [
            "LFoot/FSR/CenterFront_sensor",
            "joint_0.0",
            "${prefix}joint_eef",
            "a b",
            "soleus, lateral \"head\"",
        ] {
            assert!(model_name_problem(ok).is_none(), "{ok}");
        }
        for bad in ["", " x", "x ", "a\nb", "a\tb", "a\u{0}b", "a\u{7f}"] {
            assert!(model_name_problem(bad).is_some(), "{bad:?}");
        }
    }
}
