//! `musclesim validate URDF MUSCLES [PROTOCOLS] [--json]`.

use std::collections::BTreeMap;
use std::path::Path;

use musclesim::check;
use musclesim::compile::{self, LoadOptions};
use musclesim::diagnostics::{Diagnostic, Diagnostics, LineIndex};
use musclesim::model::Model;
use musclesim::protocol::Study;
use musclesim::spec::{protocols, ModelSpec, ParsedMuscles, Sources, UrdfSpec};

use super::args::{load_options, CliError};
use super::{ModelArgs, SubjectArgs};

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

/// What `validate` is asked to check.
pub struct Options<'a> {
    pub urdf: &'a Path,
    pub muscles: &'a Path,
    pub protocols: Option<&'a Path>,
    pub json: bool,
    pub short: bool,
    pub subject: &'a SubjectArgs,
    pub model: &'a ModelArgs,
}

/// Everything found so far: the texts by name (for the source excerpts), the diagnostics in
/// the order found, and what loaded.
struct Findings {
    texts: BTreeMap<String, LineIndex>,
    all: Diagnostics,
    spec: Option<ModelSpec>,
    model: Option<Model>,
}

pub fn run(sources: &Sources, o: &Options<'_>) -> Result<i32, CliError> {
    let opts = load_options(o.subject, o.model)?;
    let mut f = load(sources, o, &opts)?;
    let study = match o.protocols {
        Some(pp) => check_protocols(sources, pp, o.muscles, &mut f)?,
        None => None,
    };
    // Semantic checks over the protocols' angles (else the URDF limits), on a model that loads.
    if let (Some(model), Some(spec), false) = (&f.model, &f.spec, f.all.has_errors()) {
        let ranges = match &study {
            Some(s) => check::Ranges::from_protocols(
                model,
                &check::ProtocolAngles {
                    file: &s.file,
                    holds: &s.holds,
                    directions: s
                        .directions
                        .iter()
                        .map(|d| (d.name.as_str(), d.coordinate))
                        .collect(),
                },
            ),
            None => check::Ranges::from_limits(model),
        };
        f.all
            .extend(check::semantic_warnings(model, &spec.muscles.file, &ranges));
    }
    let files = if o.protocols.is_some() {
        "three files"
    } else {
        "both files"
    };
    Ok(report(&f, o, files))
}

/// Read the URDF and the muscle file once each, parse each once, and compile them.
fn load(sources: &Sources, o: &Options<'_>, opts: &LoadOptions) -> Result<Findings, CliError> {
    let u = sources.read(o.urdf).map_err(CliError::from_read)?;
    let m = sources.read(o.muscles).map_err(CliError::from_read)?;
    let mut f = Findings {
        texts: BTreeMap::new(),
        all: Diagnostics::new(),
        spec: None,
        model: None,
    };
    for t in [&u, &m] {
        let index = LineIndex::new(t.name.as_str(), t.text.as_str());
        f.texts.insert(t.name.clone(), index);
    }
    let muscles = ParsedMuscles::parse(m);
    // `run` and `reproduce --model` follow the muscle file's `urdf=`; validate checks the URDF
    // it is given, and says when the two differ.
    if let Ok(p) = &muscles {
        f.all.0.extend(named_file_differs(
            &p.file.urdf,
            o.muscles,
            o.urdf,
            "URDF",
            "urdf-mismatch",
        ));
    }
    match ModelSpec::join(UrdfSpec::parse(u), muscles) {
        Ok(spec) => {
            match compile::compile_spec(&spec, opts) {
                Ok((model, w)) => {
                    f.all.extend(w);
                    f.model = Some(model);
                }
                Err(d) => f.all.extend(d),
            }
            f.spec = Some(spec);
        }
        Err(d) => f.all.extend(d),
    }
    Ok(f)
}

/// Read and check the protocol file `pp` (against the model when it loaded); the study when
/// it prepares.
fn check_protocols(
    sources: &Sources,
    pp: &Path,
    muscles: &Path,
    f: &mut Findings,
) -> Result<Option<Study>, CliError> {
    let p = sources.read(pp).map_err(CliError::from_read)?;
    f.texts.insert(
        p.name.clone(),
        LineIndex::new(p.name.as_str(), p.text.as_str()),
    );
    let pf = match protocols::parse(&p.name, &p.text) {
        Ok((pf, w)) => {
            f.all.extend(w);
            pf
        }
        Err(d) => {
            f.all.extend(d);
            return Ok(None);
        }
    };
    f.all.0.extend(named_file_differs(
        &pf.muscles,
        pp,
        muscles,
        "muscle file",
        "muscles-mismatch",
    ));
    let Some(model) = &f.model else {
        return Ok(None);
    };
    match musclesim::protocol::prepare(model, &pf) {
        Ok((s, w)) => {
            f.all.extend(w);
            Ok(Some(s))
        }
        Err(d) => {
            f.all.extend(d);
            Ok(None)
        }
    }
}

/// Print the diagnostics and the summary (or the JSON report) on stdout; the exit code.
fn report(f: &Findings, o: &Options<'_>, files: &str) -> i32 {
    let all = &f.all;
    let errors = all.errors().count();
    let warnings = all.warnings().count();
    // Which format version of the muscle file was read (when it parsed).
    let format = f.spec.as_ref().map(|s| s.muscles.file.format);
    if o.json {
        let v = serde_json::json!({
            "errors": errors,
            "warnings": warnings,
            "muscle_file_format": format,
            "diagnostics": all,
        });
        println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        for g in all.folded() {
            // The folded count goes at the end of the contract line.
            let shown = render(g.first, &f.texts, o.short);
            let (head, rest) = shown.split_once('\n').unwrap_or((shown.as_str(), ""));
            let sep = if rest.is_empty() { "" } else { "\n" };
            println!("{head}{}{sep}{rest}", g.suffix());
        }
        // Which muscle file format was read, then the summary line (last).
        if let Some(n) = format {
            let formats = musclesim::spec::muscles::FORMATS;
            println!(
                "read muscle file format {n} (this musclesim reads format {})",
                formats.supported()
            );
        }
        // The summary goes with the diagnostics it sums up (issue 15 item 7), on stdout.
        if errors == 0 {
            println!("ok: {files} load ({warnings} warning(s))");
        } else {
            println!("{errors} error(s), {warnings} warning(s)");
        }
    }
    if errors > 0 {
        1
    } else {
        0
    }
}
