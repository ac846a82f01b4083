//! The small value syntaxes of the command line, as pure functions (fuzzed): `joint=value`
//! lists with an optional `deg` suffix, `x,y,z` vectors and excitation CSV tables.

use crate::simulate::ExcitationFn;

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

/// An excitation table: `time,excitation` rows (a header line and `#` comments allowed),
/// increasing times, excitations in [0, 1].
pub fn parse_excitation_csv(text: &str, name: &str) -> Result<ExcitationFn, String> {
    let mut t = Vec::new();
    let mut u = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let parts: Vec<&str> = l.split(',').map(str::trim).collect();
        let parsed: Option<(f64, f64)> = match parts.as_slice() {
            [a, b] => a.parse().ok().zip(b.parse().ok()),
            _ => None,
        };
        let Some((ti, ui)) = parsed else {
            if t.is_empty() && u.is_empty() && parts.len() == 2 {
                continue; // a header line
            }
            return Err(format!(
                "{name}:{}: expected `time,excitation`, found `{l}`",
                i + 1
            ));
        };
        if !ti.is_finite() || !ui.is_finite() {
            return Err(format!("{name}:{}: values must be finite", i + 1));
        }
        if !(0.0..=1.0).contains(&ui) {
            return Err(format!(
                "{name}:{}: excitation {ui} is outside [0, 1]",
                i + 1
            ));
        }
        if let Some(last) = t.last() {
            if ti <= *last {
                return Err(format!(
                    "{name}:{}: time {ti} does not increase (previous {last})",
                    i + 1
                ));
            }
        }
        if t.len() == crate::limits::MAX_EXCITATION_SAMPLES {
            return Err(format!(
                "{name}:{}: more than {} samples (the limit of an excitation table)",
                i + 1,
                crate::limits::MAX_EXCITATION_SAMPLES
            ));
        }
        t.push(ti);
        u.push(ui);
    }
    if t.is_empty() {
        return Err(format!(
            "{name}: no samples (expected `time,excitation` rows)"
        ));
    }
    Ok(ExcitationFn::Table { t, u })
}
