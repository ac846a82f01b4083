//! `musclesim validate URDF MUSCLES [PROTOCOLS] [--json]`.

use std::collections::BTreeMap;
use std::path::Path;

use musclesim::check;
use musclesim::compile::{self, TextSource};
use musclesim::diagnostics::{Diagnostic, Diagnostics, LineIndex};
use musclesim::spec::protocols;

use super::args::{load_options, CliError};
use super::{ModelArgs, SubjectArgs};

fn read(path: &Path) -> Result<TextSource, CliError> {
    Ok(TextSource {
        name: path.display().to_string(),
        text: compile::read_text(path).map_err(CliError::from_read)?,
    })
}

/// Render one diagnostic: the contract line, then the source line with a marker (clipped
/// around the column, see [`Diagnostic::render`]), then the hint.
pub fn render(d: &Diagnostic, sources: &BTreeMap<String, LineIndex>, short: bool) -> String {
    let index = d.span.as_ref().and_then(|s| sources.get(s.file.as_ref()));
    d.render(index, short)
}

/// A warning when the file `named` in `referrer` (relative to its folder) is not the file
/// `given` on the command line (compared after resolving links), or does not exist: `run`
/// follows the name, so what validate checks would not be what runs.
fn named_file_differs(
    named: &musclesim::spec::reader::Spanned<String>,
    referrer: &Path,
    given: &Path,
    what: &str,
    code: &'static str,
) -> Option<Diagnostic> {
    let target = referrer
        .parent()
        .unwrap_or(Path::new("."))
        .join(&named.value);
    let same = match (target.canonicalize(), given.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        (Err(_), _) => {
            return Some(
                Diagnostic::warning(
                    code,
                    Some(named.span.clone()),
                    format!(
                    "{} names the {what} `{}`, which does not exist (`{}`); validate checks `{}`, \
                         but `run` would fail",
                    referrer.display(),
                    named.value,
                    target.display(),
                    given.display()
                ),
                )
                .with_hint(format!(
                    "name `{}` here, or pass the {what} it names",
                    given.display()
                )),
            )
        }
        (Ok(_), Err(_)) => true,
    };
    (!same).then(|| {
        Diagnostic::warning(
            code,
            Some(named.span.clone()),
            format!(
                "{} names the {what} `{}` (`{}`), but validate was given `{}`: this checks the \
                 given one, while `run` uses the one named here",
                referrer.display(),
                named.value,
                target.display(),
                given.display()
            ),
        )
        .with_hint(format!(
            "pass `{}`, or name the other file here",
            target.display()
        ))
    })
}

pub fn run(
    urdf: &Path,
    muscles: &Path,
    protocol_path: Option<&Path>,
    json: bool,
    short: bool,
    subject: &SubjectArgs,
    model: &ModelArgs,
) -> Result<i32, CliError> {
    let opts = load_options(subject, model)?;
    let u = read(urdf)?;
    let m = read(muscles)?;
    let mut sources = BTreeMap::new();
    sources.insert(
        u.name.clone(),
        LineIndex::new(u.name.as_str(), u.text.as_str()),
    );
    sources.insert(
        m.name.clone(),
        LineIndex::new(m.name.as_str(), m.text.as_str()),
    );
    let mut all = Diagnostics::new();
    // `run` and `reproduce --model` follow the muscle file's `urdf=`; validate checks the URDF
    // it is given, and says when the two differ.
    if let Ok((spec, _)) = musclesim::spec::muscles::parse(&m.name, &m.text) {
        all.0.extend(named_file_differs(
            &spec.urdf,
            muscles,
            urdf,
            "URDF",
            "urdf-mismatch",
        ));
    }
    let loaded = match compile::compile(&u, &m, &opts) {
        Ok((model, w)) => {
            all.extend(w);
            Some(model)
        }
        Err(d) => {
            all.extend(d);
            None
        }
    };
    let mut study = None;
    if let Some(pp) = protocol_path {
        let p = read(pp)?;
        sources.insert(
            p.name.clone(),
            LineIndex::new(p.name.as_str(), p.text.as_str()),
        );
        match protocols::parse(&p.name, &p.text) {
            Ok((pf, w)) => {
                all.extend(w);
                all.0.extend(named_file_differs(
                    &pf.muscles,
                    pp,
                    muscles,
                    "muscle file",
                    "muscles-mismatch",
                ));
                if let Some(model) = &loaded {
                    match musclesim::protocol::prepare(model, &pf) {
                        Ok((s, w)) => {
                            all.extend(w);
                            study = Some(s);
                        }
                        Err(d) => all.extend(d),
                    }
                }
            }
            Err(d) => all.extend(d),
        }
    }
    // Semantic checks over the protocols' angles (else the URDF limits), on a model that loads.
    if let (Some(model), false) = (&loaded, all.has_errors()) {
        if let Ok((file, _)) = musclesim::spec::muscles::parse(&m.name, &m.text) {
            let ranges = match &study {
                Some(s) => check::Ranges::from_study(model, s),
                None => check::Ranges::from_limits(model),
            };
            all.extend(check::semantic_warnings(model, &file, &ranges));
        }
    }
    let errors = all.errors().count();
    let warnings = all.warnings().count();
    if json {
        let v = serde_json::json!({
            "errors": errors,
            "warnings": warnings,
            "diagnostics": all,
        });
        println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        for g in all.folded() {
            // The folded count goes at the end of the contract line.
            let shown = render(g.first, &sources, short);
            let (head, rest) = shown.split_once('\n').unwrap_or((shown.as_str(), ""));
            let sep = if rest.is_empty() { "" } else { "\n" };
            println!("{head}{}{sep}{rest}", g.suffix());
        }
        let files = if protocol_path.is_some() {
            "three files"
        } else {
            "both files"
        };
        // The summary goes with the diagnostics it sums up (issue 15 item 7), on stdout.
        if errors == 0 {
            println!("ok: {files} load ({warnings} warning(s))");
        } else {
            println!("{errors} error(s), {warnings} warning(s)");
        }
    }
    Ok(if errors > 0 { 1 } else { 0 })
}
