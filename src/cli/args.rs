//! Shared argument checking: command-line values become checked configuration before anything
//! runs, and every error knows its exit code.

use std::path::Path;

use musclesim::compile::{self, LoadError, LoadOptions};
use musclesim::diagnostics::Diagnostics;
use musclesim::model::Model;
use musclesim::spec::Sources;
use musclesim::subject::SubjectRequest;
use musclesim::{limits, values};

use super::{ModelArgs, SubjectArgs};

/// An error of a subcommand, with its exit code.
#[derive(Debug)]
pub enum CliError {
    /// Bad command-line values (exit 2).
    Usage(String),
    /// Files could not be read or written (exit 2).
    Io(String),
    /// The input has errors (exit 1); the diagnostics are printed.
    Invalid(Diagnostics),
    /// A run failed (numerical failure, no equilibrium; exit 1).
    Failed(String),
}

impl CliError {
    /// A file that could not be read: its content (`not-utf8`, UTF-16) is an input error
    /// (exit 1, positioned); anything else (missing, unreadable, too large) is I/O (exit 2).
    pub fn from_read(d: musclesim::diagnostics::Diagnostic) -> Self {
        if compile::is_content_error(&d) {
            CliError::Invalid(Diagnostics(vec![d]))
        } else {
            CliError::Io(d.to_string())
        }
    }

    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Usage(_) | CliError::Io(_) => 2,
            CliError::Invalid(_) | CliError::Failed(_) => 1,
        }
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CliError::Usage(m) | CliError::Io(m) | CliError::Failed(m) => f.write_str(m),
            CliError::Invalid(d) => {
                let n = d.errors().count();
                write!(f, "{n} error(s) in the input:")?;
                // With their hints ("did you mean"), which the one-line form leaves out.
                for x in d.iter() {
                    write!(f, "\n{}", x.render(None, false))?;
                }
                Ok(())
            }
        }
    }
}

impl From<LoadError> for CliError {
    fn from(e: LoadError) -> Self {
        match e {
            LoadError::Io(d) => CliError::from_read(d),
            LoadError::Invalid(d) => CliError::Invalid(d),
        }
    }
}

impl SubjectArgs {
    pub fn request(&self) -> Result<SubjectRequest, CliError> {
        for (name, v) in [
            ("--height", self.height),
            ("--reference-height", self.reference_height),
            ("--mass", self.mass),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return Err(CliError::Usage(format!(
                        "{name} must be a positive number, found {v}"
                    )));
                }
            }
        }
        for (name, h) in [
            ("--height", self.height),
            ("--reference-height", self.reference_height),
        ] {
            let Some(h) = h else { continue };
            let (lo, hi) = limits::SUBJECT_HEIGHT_M;
            if !(lo..=hi).contains(&h) {
                let hint = [(100.0, "centimetres"), (1000.0, "millimetres")]
                    .into_iter()
                    .find(|(k, _)| (lo..=hi).contains(&(h / k)))
                    .map(|(k, unit)| format!(" (in {unit}? did you mean {} m?)", h / k))
                    .unwrap_or_default();
                return Err(CliError::Usage(format!(
                    "{name} {h} is not a plausible body height: {name} is in metres, from {lo} to {hi}{hint}"
                )));
            }
        }
        if let Some(m) = self.mass {
            let (lo, hi) = limits::SUBJECT_MASS_KG;
            if !(lo..=hi).contains(&m) {
                let hint = [(1000.0, "grams"), (2.20462262185, "pounds")]
                    .into_iter()
                    .find(|(k, _)| (lo..=hi).contains(&(m / k)))
                    .map(|(k, unit)| format!(" (in {unit}? did you mean {:.1} kg?)", m / k))
                    .unwrap_or_default();
                return Err(CliError::Usage(format!(
                    "--mass {m} is not a plausible body mass: --mass is in kilograms, from {lo} to {hi}{hint}"
                )));
            }
        }
        Ok(SubjectRequest {
            age: self.age.clone(),
            sex: self.sex.clone(),
            height: self.height,
            mass: self.mass,
            reference_height: self.reference_height,
        })
    }
}

/// Load options from the subject and model flags.
pub fn load_options(subject: &SubjectArgs, model: &ModelArgs) -> Result<LoadOptions, CliError> {
    // One value per name: a second `--set` of the same name is refused, not last-one-wins.
    for (flag, sets) in [("--set", &model.sets), ("--set-after", &model.sets_after)] {
        for (i, s) in sets.iter().enumerate() {
            let name = |s: &str| s.split_once('=').map(|(n, _)| n.trim().to_string());
            if let Some(n) = name(s) {
                if let Some(first) = sets[..i].iter().find(|t| name(t).as_ref() == Some(&n)) {
                    return Err(CliError::Usage(format!(
                        "{flag} {n} is given twice (`{flag} {first}` and `{flag} {s}`)"
                    )));
                }
            }
        }
    }
    LoadOptions {
        subject: subject.request()?,
        variant: model.variant.clone(),
        balance_inertia: model.urdf.balance_inertia,
        mimic: model.urdf.mimic.into(),
        ..Default::default()
    }
    .with_sets(&model.sets)
    .and_then(|o| o.with_sets_after(&model.sets_after))
    .map_err(CliError::Invalid)
}

/// Load a model from files, printing its warnings to stderr.
pub fn load_model(
    sources: &Sources,
    muscles: &Path,
    urdf: Option<&Path>,
    opts: &LoadOptions,
) -> Result<Model, CliError> {
    let (m, warnings) = compile::load_files_from(sources, muscles, urdf, opts)?;
    eprint!("{warnings}");
    Ok(m)
}

/// A URDF alone (gravity from `--gravity`, else (0, 0, -9.81)) or a URDF with a muscle file
/// (gravity from the muscle file unless `--gravity` says otherwise), printing warnings.
pub fn load_urdf_or_model(
    sources: &Sources,
    urdf: &Path,
    muscles: Option<&Path>,
    opts: &LoadOptions,
    gravity: Option<[f64; 3]>,
) -> Result<Model, CliError> {
    match muscles {
        Some(m) => {
            let mut model = load_model(sources, m, Some(urdf), opts)?;
            if let Some(g) = gravity {
                model.gravity = nalgebra::Vector3::from(g);
            }
            Ok(model)
        }
        None => {
            let src = sources.read(urdf).map_err(CliError::from_read)?;
            let g = nalgebra::Vector3::from(gravity.unwrap_or([0.0, 0.0, -9.81]));
            let spec = musclesim::spec::UrdfSpec::parse(src).map_err(CliError::Invalid)?;
            let (m, w) = compile::compile_urdf_mimic(&spec, g, opts.balance_inertia, opts.mimic)
                .map_err(CliError::Invalid)?;
            eprint!("{w}");
            Ok(m)
        }
    }
}

/// `joint=value,...` against the model's coordinate names (see [`values::parse_joint_list`]).
pub fn parse_joint_list(
    text: Option<&str>,
    names: &[&str],
    what: &str,
) -> Result<Vec<f64>, CliError> {
    values::parse_joint_list(text, names, what).map_err(CliError::Usage)
}

/// The coordinates a `joint=value,...` list (`--q`, `--posture`; already checked by
/// [`parse_joint_list`]) does not name: they sit at their default value.
pub fn not_named(model: &Model, list: Option<&str>) -> Vec<usize> {
    let named: Vec<&str> = list
        .unwrap_or("")
        .split(',')
        .map(|item| item.split_once('=').map_or(item, |(n, _)| n).trim())
        .collect();
    (0..model.nq())
        .filter(|&i| !named.contains(&model.coordinates[i].name.as_str()))
        .collect()
}

pub fn parse_assignment<'a>(item: &'a str, what: &str) -> Result<(&'a str, f64), CliError> {
    values::parse_assignment(item, what).map_err(CliError::Usage)
}

pub fn parse_value(v: &str, what: &str) -> Result<f64, CliError> {
    values::parse_value(v, what).map_err(CliError::Usage)
}

pub fn parse_vector3(text: &str, what: &str) -> Result<[f64; 3], CliError> {
    values::parse_vector3(text, what).map_err(CliError::Usage)
}

/// Configure the rayon pool size once.
pub fn set_jobs(jobs: Option<usize>) -> Result<(), CliError> {
    if let Some(n) = jobs {
        if n == 0 {
            return Err(CliError::Usage("--jobs must be at least 1".into()));
        }
        if n > limits::MAX_JOBS {
            return Err(CliError::Usage(format!(
                "--jobs {n} is more than the limit of {} worker threads",
                limits::MAX_JOBS
            )));
        }
        // Fails only when a pool already exists, which cannot happen here.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
    Ok(())
}
