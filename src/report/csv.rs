//! CSV fields and records by RFC 4180 (issue 11, class 9), for every CSV writer and the
//! reader of [`super::timeseries::Table`]: a field holding a comma, a double quote, a carriage
//! return or a line feed is written in double quotes with inner quotes doubled, so that a
//! muscle named `soleus, "lateral"` (model names may hold anything printable) keeps its
//! column. `#` comment lines, which musclesim writes before the header, are written with any
//! line break replaced by a space, so a file path with a newline cannot end a comment early.

use std::borrow::Cow;

/// `s` as one CSV field: quoted only when it must be.
pub fn field(s: &str) -> Cow<'_, str> {
    if s.contains([',', '"', '\r', '\n']) {
        quoted(s).into()
    } else {
        s.into()
    }
}

/// `s` as one CSV field, always in quotes (inner quotes doubled).
pub fn quoted(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}

/// Fields joined into one record (no line end).
pub fn record<'a>(fields: impl IntoIterator<Item = &'a str>) -> String {
    fields.into_iter().map(field).collect::<Vec<_>>().join(",")
}

/// A `# ...` comment line's text with line breaks replaced by spaces.
pub fn comment(s: &str) -> String {
    s.replace(['\r', '\n'], " ")
}

/// Split `text` into records of fields by RFC 4180 (quoted fields may hold separators, quotes
/// and line breaks). Lines that start with `#` outside a quoted field are comments and blank
/// lines are skipped. Each record comes with its 1-based line number. A quote left open is an
/// error naming the line where the field began.
pub fn records(text: &str, sep: char) -> Result<Vec<(usize, Vec<String>)>, String> {
    let mut out = Vec::new();
    let mut chars = text.chars().peekable();
    let mut line = 1;
    while chars.peek().is_some() {
        let start = line;
        // A comment or blank line at the start of a record.
        if matches!(chars.peek(), Some('#' | '\n' | '\r')) {
            for c in chars.by_ref() {
                if c == '\n' {
                    line += 1;
                    break;
                }
            }
            continue;
        }
        let mut fields = Vec::new();
        let mut f = String::new();
        let mut in_quotes = false;
        let mut was_quoted = false;
        loop {
            let Some(c) = chars.next() else {
                if in_quotes {
                    return Err(format!("line {start}: a quoted field is not closed"));
                }
                break;
            };
            if in_quotes {
                if c == '"' {
                    if chars.peek() == Some(&'"') {
                        chars.next();
                        f.push('"');
                    } else {
                        in_quotes = false;
                    }
                } else {
                    if c == '\n' {
                        line += 1;
                    }
                    f.push(c);
                }
            } else if c == '"' && f.is_empty() && !was_quoted {
                in_quotes = true;
                was_quoted = true;
            } else if c == sep {
                fields.push(std::mem::take(&mut f));
                was_quoted = false;
            } else if c == '\n' {
                line += 1;
                break;
            } else if c == '\r' && chars.peek() == Some(&'\n') {
                continue;
            } else {
                f.push(c);
            }
        }
        fields.push(f);
        if fields.len() == 1 && fields[0].trim().is_empty() {
            continue;
        }
        out.push((start, fields));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_quoted_when_they_must_be() {
        assert_eq!(field("soleus"), "soleus");
        assert_eq!(field("a,b"), "\"a,b\"");
        assert_eq!(field("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(field("two\nlines"), "\"two\nlines\"");
        assert_eq!(record(["a", "b,c", ""]), "a,\"b,c\",");
        assert_eq!(comment("input /tmp/a\nb.urdf"), "input /tmp/a b.urdf");
    }

    #[test]
    fn records_round_trip_awkward_fields() {
        let names = [
            "time",
            "m, \"x\"",
            "two\nlines",
            "#not a comment",
            "",
            "plain",
        ];
        let text = format!("# a comment\n\n{}\r\n1,2,3,4,5,6\n", record(names));
        let r = records(&text, ',').unwrap();
        assert_eq!(r.len(), 2);
        assert_eq!(r[0].0, 3);
        assert_eq!(r[0].1, names);
        assert_eq!(r[1].0, 5);
        assert_eq!(r[1].1, ["1", "2", "3", "4", "5", "6"]);
        assert!(records("\"open\n1", ',').unwrap_err().contains("line 1"));
    }
}
