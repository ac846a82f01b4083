//! The small value syntaxes of the command line, as pure functions (fuzzed): `joint=value`
//! lists with an optional `deg` suffix, `x,y,z` vectors and excitation CSV tables.

use crate::diagnostics::{Diagnostic, Diagnostics, LineIndex};

/// Parse `joint=value,joint=value` (a `deg` suffix converts degrees to radians) against the
/// model's coordinate names; unnamed coordinates are 0.
pub fn parse_joint_list(
    text: Option<&str>,
    names: &[&str],
    what: &str,
) -> Result<Vec<f64>, String> {
    let mut out = vec![0.0; names.len()];
    let mut given: Vec<Option<&str>> = vec![None; names.len()];
    let Some(text) = text else {
        return Ok(out);
    };
    for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = parse_assignment(item, what)?;
        let i = names.iter().position(|n| *n == name).ok_or_else(|| {
            let hint = crate::diagnostics::did_you_mean(name, names.iter().copied())
                .map(|h| format!(" ({h})"))
                .unwrap_or_default();
            format!(
                "{what}: no moving joint `{name}`{hint}; the joints are {}",
                names.join(", ")
            )
        })?;
        // A joint named twice has two values: refused, never the last one silently.
        if let Some(first) = given[i] {
            return Err(format!(
                "{what}: joint `{name}` is given twice (`{first}` and `{item}`)"
            ));
        }
        given[i] = Some(item);
        out[i] = value;
    }
    Ok(out)
}

/// `name=value`, where the value may end in `deg`.
pub fn parse_assignment<'a>(item: &'a str, what: &str) -> Result<(&'a str, f64), String> {
    let (name, value) = item
        .split_once('=')
        .ok_or_else(|| format!("{what}: `{item}` is not `joint=value`"))?;
    Ok((name.trim(), parse_value(value.trim(), what)?))
}

/// `name=value[,name=value...]`: the one parser of `--lock` (simulate and import).
pub fn parse_assignments<'a>(item: &'a str, what: &str) -> Result<Vec<(&'a str, f64)>, String> {
    item.split(',')
        .map(|part| parse_assignment(part, what))
        .collect()
}

/// A finite number, optionally with a `deg` suffix (converted to radians).
pub fn parse_value(v: &str, what: &str) -> Result<f64, String> {
    let (num, scale) = match v.strip_suffix("deg") {
        Some(n) => (n.trim(), std::f64::consts::PI / 180.0),
        None => (v, 1.0),
    };
    let x: f64 = num
        .parse()
        .map_err(|_| format!("{what}: `{v}` is not a number"))?;
    if !x.is_finite() {
        return Err(format!("{what}: `{v}` is not finite"));
    }
    Ok(x * scale)
}

/// `x,y,z`.
pub fn parse_vector3(text: &str, what: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("{what}: `{text}` is not three numbers `x,y,z`"));
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = p
            .parse()
            .ok()
            .filter(|x: &f64| x.is_finite())
            .ok_or_else(|| format!("{what}: `{p}` is not a finite number"))?;
    }
    Ok(out)
}

/// A parsed excitation table: strictly increasing finite times (s) and excitations in [0, 1],
/// as many of one as of the other, at least one sample. The simulator's piecewise-linear
/// excitation is built from it by the caller (`simulate::ExcitationFn::Table`).
#[derive(Clone, Debug, PartialEq)]
pub struct ExcitationTable {
    pub t: Vec<f64>,
    pub u: Vec<f64>,
}

/// The lines of `text` with the byte offset of each (a `\r` before the `\n` dropped).
fn lines_with_offsets(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut offset = 0;
    text.split('\n').map(move |raw| {
        let start = offset;
        offset += raw.len() + 1;
        (start, raw.strip_suffix('\r').unwrap_or(raw))
    })
}

/// The comma-separated fields of `line` (starting at byte `line_start`), trimmed, each with its
/// byte offset in the file.
fn fields_of(line: &str, line_start: usize) -> Vec<(usize, &str)> {
    let mut fields = Vec::new();
    let mut at = line_start;
    for f in line.split(',') {
        let lead = f.len() - f.trim_start().len();
        fields.push((at + lead, f.trim()));
        at += f.len() + 1;
    }
    fields
}

/// Where a row is in the table being read.
struct RowPlace {
    /// The first non-comment row (which may be a header).
    header: bool,
    /// No sample read yet.
    first_sample: bool,
}

/// The two numbers of a two-field row, or `None` for the header row or a row with a field that
/// is not a finite number (each such field gets a diagnostic in `d`).
fn row_values(
    index: &LineIndex,
    fields: &[(usize, &str)],
    place: RowPlace,
    d: &mut Diagnostics,
) -> Option<[f64; 2]> {
    let parsed: Vec<Result<f64, _>> = fields.iter().map(|(_, f)| f.parse::<f64>()).collect();
    if place.header && parsed.iter().all(|p| p.is_err()) {
        return None; // the one header row
    }
    let mut values = [0.0; 2];
    let mut ok = true;
    for (i, ((off, f), p)) in fields.iter().zip(&parsed).enumerate() {
        let what = if i == 0 { "time" } else { "excitation" };
        let span = Some(index.span(*off, f.len()));
        match p {
            Ok(v) if v.is_finite() => values[i] = *v,
            Ok(_) => {
                ok = false;
                d.push(
                    Diagnostic::error(
                        "non-finite",
                        span,
                        format!("{what} `{}` is not finite", clip(f)),
                    )
                    .with_expected("a finite number"),
                );
            }
            Err(_) => {
                ok = false;
                let mut diag = Diagnostic::error(
                    "bad-number",
                    span,
                    format!("{what} `{}` is not a number", clip(f)),
                )
                .with_expected("a number such as 0.05 or 1e-3");
                if place.header {
                    diag = diag.with_hint(
                        "a header row has no number in it; this row mixes a number and text",
                    );
                } else if place.first_sample {
                    diag = diag.with_hint("only the first row may be a header");
                }
                d.push(diag);
            }
        }
    }
    ok.then_some(values)
}

/// The sample (ti, ui) of a row whose fields are `fields` may follow the samples of `table`:
/// an excitation in [0, 1] and an increasing time; else the diagnostic at the field.
fn check_sample(
    index: &LineIndex,
    fields: &[(usize, &str)],
    [ti, ui]: [f64; 2],
    table: &ExcitationTable,
) -> Result<(), Diagnostic> {
    if !(0.0..=1.0).contains(&ui) {
        let (off, f) = fields[1];
        return Err(Diagnostic::error(
            "out-of-range",
            Some(index.span(off, f.len())),
            format!("excitation {ui} is outside [0, 1]"),
        )
        .with_expected("an excitation in [0, 1]"));
    }
    if let Some(last) = table.t.last() {
        if ti <= *last {
            let (off, f) = fields[0];
            return Err(Diagnostic::error(
                "time-not-increasing",
                Some(index.span(off, f.len())),
                format!("time {ti} does not increase (previous {last})"),
            )
            .with_expected(format!("a time above {last}")));
        }
    }
    Ok(())
}

/// `too-many-samples` at the time field of the row past the limit.
fn too_many_samples(index: &LineIndex, fields: &[(usize, &str)]) -> Diagnostic {
    let max = crate::limits::MAX_EXCITATION_SAMPLES;
    let (off, f) = fields[0];
    Diagnostic::error(
        "too-many-samples",
        Some(index.span(off, f.len())),
        format!("more than {max} samples (the limit of an excitation table)"),
    )
    .with_expected(format!("at most {max} rows"))
}

/// An excitation table: `time,excitation` rows, increasing finite times, excitations in
/// [0, 1]. Blank lines and `#` comments are skipped; the first other row may be a header (two
/// fields, neither a number), and every row after it must be two numbers: a first data row
/// with a typo is an error, never a second header. Every fault is a diagnostic at the field's
/// line and column (`bad-number`, `wrong-count`, `non-finite`, `out-of-range`,
/// `time-not-increasing`, `no-samples`), all of them collected.
pub fn parse_excitation_csv(text: &str, name: &str) -> Result<ExcitationTable, Diagnostics> {
    let index = LineIndex::new(name, text);
    let mut d = Diagnostics::new();
    let mut table = ExcitationTable {
        t: Vec::new(),
        u: Vec::new(),
    };
    let mut first_row = true;
    for (line_start, line) in lines_with_offsets(text) {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let fields = fields_of(line, line_start);
        let header = std::mem::replace(&mut first_row, false);
        if fields.len() != 2 {
            d.push(
                Diagnostic::error(
                    "wrong-count",
                    Some(index.span(line_start + (line.len() - line.trim_start().len()), l.len())),
                    format!("a row of {} field(s): `{}`", fields.len(), clip(l)),
                )
                .with_expected("two fields `time,excitation`"),
            );
            continue;
        }
        let place = RowPlace {
            header,
            first_sample: table.t.is_empty(),
        };
        let Some(sample) = row_values(&index, &fields, place, &mut d) else {
            continue;
        };
        if let Err(e) = check_sample(&index, &fields, sample, &table) {
            d.push(e);
            continue;
        }
        if table.t.len() == crate::limits::MAX_EXCITATION_SAMPLES {
            d.push(too_many_samples(&index, &fields));
            return Err(d);
        }
        table.t.push(sample[0]);
        table.u.push(sample[1]);
    }
    if table.t.is_empty() && !d.has_errors() {
        d.push(
            Diagnostic::error("no-samples", Some(index.span(text.len(), 0)), "no samples")
                .with_expected("`time,excitation` rows of numbers"),
        );
    }
    if d.has_errors() {
        return Err(d);
    }
    Ok(table)
}

/// At most 40 characters of a field, for a message.
fn clip(s: &str) -> String {
    match s.char_indices().nth(40) {
        Some((i, _)) => format!("{}...", &s[..i]),
        None => s.to_string(),
    }
}
