//! The package's whole-file functions, each the library's path of one CLI command:
//! `run` (`musclesim run`), `reproduce` (`reproduce --json`), `validate` (`validate`) and
//! `scale` (`scale`). Each runs with the GIL released.

use std::path::{Path, PathBuf};
use std::time::Instant;

use musclesim::check;
use musclesim::compile::{self, LoadOptions};
use musclesim::diagnostics::Diagnostics;
use musclesim::model::Model;
use musclesim::protocol::{self, Outcome, RunOptions};
use musclesim::report::output::write_file_set;
use musclesim::report::tables;
use musclesim::reproduce::{self, ModelFiles, ReproduceError, ReproduceOptions};
use musclesim::scale::{missing_subject, scale_spec};
use musclesim::spec::{protocols, ModelSpec, ParsedMuscles, Sources, UrdfSpec};
use numpy::PyArray1;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{
    diagnostics, load_error, model_error, read_error, Diagnostic, SimulationError,
};
use crate::kwargs::Kwargs;
use crate::model::request;

/// `f` on a rayon pool of `jobs` threads (`None`: the global pool, all cores; 1: serial).
fn with_jobs<T: Send>(jobs: Option<usize>, f: impl FnOnce(bool) -> T + Send) -> PyResult<T> {
    match jobs {
        None => Ok(f(true)),
        Some(0) => Err(PyValueError::new_err("jobs must be at least 1")),
        Some(n) if n > musclesim::limits::MAX_JOBS => Err(PyValueError::new_err(format!(
            "jobs {n} is more than the limit of {} worker threads",
            musclesim::limits::MAX_JOBS
        ))),
        Some(1) => Ok(f(false)),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| PyOSError::new_err(e.to_string()))?;
            Ok(pool.install(|| f(true)))
        }
    }
}

/// The outcome as `(values, series, stats)`: values a list of (key, protocol, direction,
/// sweep, quantity, unit, value) rows; series by key, each a dict of column arrays.
fn outcome_to_python<'py>(py: Python<'py>, o: &Outcome) -> PyResult<Bound<'py, PyDict>> {
    let values = PyList::empty(py);
    for (k, v) in &o.values {
        let s = k.series();
        let sweep = s.sweep().map(|w| w.to_string());
        let q = k.quantity();
        values.append((
            k.as_str(),
            s.protocol(),
            s.direction(),
            sweep,
            q.name(),
            q.unit(),
            *v,
        ))?;
    }
    let series = PyDict::new(py);
    for (k, s) in &o.series {
        let cols = PyDict::new(py);
        for (name, col) in &s.columns {
            cols.set_item(name, PyArray1::from_slice(py, col))?;
        }
        series.set_item(k.as_str(), cols)?;
    }
    let st = &o.stats;
    let stats = PyDict::new(py);
    stats.set_item("simulations", st.simulations)?;
    stats.set_item("steady_state_solves", st.steady_state_solves)?;
    stats.set_item("steps", st.steps)?;
    stats.set_item("rejected_steps", st.rejected_steps)?;
    stats.set_item("evaluations", st.evaluations)?;
    stats.set_item("simulated_seconds", st.simulated_seconds)?;
    let out = PyDict::new(py);
    out.set_item("values", values)?;
    out.set_item("series", series)?;
    out.set_item("stats", stats)?;
    Ok(out)
}

/// The protocol file, the model it names (with the subject and options) and the study.
fn load_study(
    py: Python<'_>,
    path: &Path,
    opts: &LoadOptions,
) -> PyResult<(Model, protocol::Study)> {
    let sources = Sources::new();
    let p = sources.read(path).map_err(|d| read_error(py, d))?;
    let (pf, _) = protocols::parse(&p.name, &p.text).map_err(|d| model_error(py, &d))?;
    let muscles = path
        .parent()
        .unwrap_or(Path::new("."))
        .join(&pf.muscles.value);
    let (model, _) = py
        .detach(|| compile::load_files_from(&sources, &muscles, None, opts))
        .map_err(|e| load_error(py, e))?;
    let (study, _) = protocol::prepare(&model, &pf).map_err(|d| model_error(py, &d))?;
    Ok((model, study))
}

/// `musclesim.run(protocols, **options)`: the outcomes of `musclesim run --json` (the Python
/// wrapper makes them an `Outcomes` dict).
#[pyfunction]
#[pyo3(signature = (protocols, **options))]
pub fn _run<'py>(
    py: Python<'py>,
    protocols: PathBuf,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut kw = Kwargs::new("run", options);
    let req = request(&mut kw)?;
    let only: Option<String> = kw.get("protocol")?;
    let jobs: Option<usize> = kw.get("jobs")?;
    let rtol: Option<f64> = kw.get("rtol")?;
    kw.finish()?;
    if let Some(r) = rtol.filter(|r| !(*r > 0.0 && *r < 1.0)) {
        return Err(PyValueError::new_err(format!(
            "rtol must be in (0, 1), found {r}"
        )));
    }
    let (model, study) = load_study(py, &protocols, &req.options(py)?)?;
    if let Some(p) = &only {
        if !study.file.protocols.iter().any(|x| &x.name().value == p) {
            let names: Vec<&str> = study
                .file
                .protocols
                .iter()
                .map(|x| x.name().value.as_str())
                .collect();
            return Err(PyValueError::new_err(format!(
                "protocol: `{}` has no protocol `{p}`; it has {}",
                protocols.display(),
                names.join(", ")
            )));
        }
    }
    let outcome = py.detach(|| {
        with_jobs(jobs, |parallel| {
            let ropts = RunOptions {
                protocol: only,
                rtol,
                parallel,
                ..Default::default()
            };
            protocol::run_study(&model, &study, &ropts)
        })
    })?;
    let outcome = outcome.map_err(|e| SimulationError::new_err(e.to_string()))?;
    let out = outcome_to_python(py, &outcome)?;
    out.set_item("subject", model.subject.label())?;
    out.set_item("variant", model.variant.as_deref())?;
    Ok(out)
}

/// `musclesim.reproduce(model_dir=None, variant=None)`: the JSON text `reproduce --json`
/// prints (the Python wrapper parses it).
#[pyfunction]
#[pyo3(signature = (model_dir=None, variant=None))]
pub fn _reproduce_json(
    py: Python<'_>,
    model_dir: Option<PathBuf>,
    variant: Option<String>,
) -> PyResult<String> {
    let start = Instant::now();
    let files = match &model_dir {
        None => ModelFiles::embedded(),
        Some(dir) => ModelFiles::from_dir(dir).map_err(|d| read_error(py, d))?,
    };
    // As `reproduce --json`: the given variant, else the file's default one.
    let default_variant = || {
        let spec = files.model_spec().ok()?;
        spec.muscles
            .file
            .default_variant
            .as_ref()
            .map(|v| v.value.clone())
    };
    let ropts = ReproduceOptions {
        only_variant: variant.or_else(default_variant),
        skip_choices: true,
        parallel: true,
        skip_series: true,
        ..Default::default()
    };
    let rep = py
        .detach(|| reproduce::reproduce(&files, &ropts))
        .map_err(|e| match e {
            ReproduceError::Load(d) => model_error(py, &d),
            other => SimulationError::new_err(other.to_string()),
        })?;
    let v = tables::reproduction_json(&rep, start.elapsed().as_secs_f64());
    serde_json::to_string(&v).map_err(|e| SimulationError::new_err(e.to_string()))
}

/// Parse and compile the model files and check the protocol file against it, collecting every
/// diagnostic (the checks of `musclesim validate`, in its order).
fn validate_all(
    sources: &Sources,
    texts: (compile::TextSource, compile::TextSource),
    protocols: Option<compile::TextSource>,
    opts: &LoadOptions,
) -> Diagnostics {
    let mut all = Diagnostics::new();
    let (u, m) = texts;
    let (model, spec) = match ModelSpec::join(UrdfSpec::parse(u), ParsedMuscles::parse(m)) {
        Ok(spec) => match compile::compile_spec(&spec, opts) {
            Ok((model, w)) => {
                all.extend(w);
                (Some(model), Some(spec))
            }
            Err(d) => {
                all.extend(d);
                (None, Some(spec))
            }
        },
        Err(d) => {
            all.extend(d);
            (None, None)
        }
    };
    let _ = sources;
    let mut study = None;
    if let Some(p) = protocols {
        match protocols::parse(&p.name, &p.text) {
            Ok((pf, w)) => {
                all.extend(w);
                if let Some(model) = &model {
                    match protocol::prepare(model, &pf) {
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
    if let (Some(model), Some(spec), false) = (&model, &spec, all.has_errors()) {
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
        all.extend(check::semantic_warnings(model, &spec.muscles.file, &ranges));
    }
    all
}

/// `musclesim.validate(urdf, muscles, protocols=None, **options)`: every diagnostic.
#[pyfunction]
#[pyo3(signature = (urdf, muscles, protocols=None, **options))]
pub fn validate(
    py: Python<'_>,
    urdf: PathBuf,
    muscles: PathBuf,
    protocols: Option<PathBuf>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<Diagnostic>> {
    let mut kw = Kwargs::new("validate", options);
    let opts = request(&mut kw)?.options(py)?;
    kw.finish()?;
    let sources = Sources::new();
    let read = |p: &Path| sources.read(p).map_err(|d| read_error(py, d));
    let texts = (read(&urdf)?, read(&muscles)?);
    let p = protocols.as_deref().map(read).transpose()?;
    let all = py.detach(|| validate_all(&sources, texts, p, &opts));
    Ok(diagnostics(&all))
}

/// `musclesim.scale(urdf, muscles, out, **options)`: write the subject's URDF and muscle file
/// into the folder `out`; returns the written paths.
#[pyfunction]
#[pyo3(signature = (urdf, muscles, out, **options))]
pub fn scale(
    py: Python<'_>,
    urdf: PathBuf,
    muscles: PathBuf,
    out: PathBuf,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<PathBuf>> {
    let mut kw = Kwargs::new("scale", options);
    let req = request(&mut kw)?;
    kw.finish()?;
    let opts = req.options(py)?;
    const MUSCLES_FILE: &str = "muscles.xml";
    let urdf_name = urdf
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .filter(|n| !n.is_empty() && n != MUSCLES_FILE)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "`{}` does not name a URDF file other than {MUSCLES_FILE}",
                urdf.display()
            ))
        })?;
    let sources = Sources::new();
    let u = sources.read(&urdf).map_err(|d| read_error(py, d))?;
    let m = sources.read(&muscles).map_err(|d| read_error(py, d))?;
    let spec = ModelSpec::parse(u, m).map_err(|d| model_error(py, &d))?;
    // The library's rule of what a scale must be told (the CLI words it as flags).
    let missing = missing_subject(&spec.muscles.file, &opts.subject);
    if !missing.is_empty() {
        return Err(PyValueError::new_err(format!(
            "scale needs the subject: give {} ({})",
            missing.join(" and "),
            if missing.contains(&"height") {
                "the model has no age or sex rules: height=H, with reference_height=H0 unless \
                 the file gives <subjects reference_height>"
            } else {
                "for example age=\"old\", sex=\"female\": the model's subject rules define them"
            }
        )));
    }
    let files = py
        .detach(|| scale_spec(&spec, &opts, &urdf_name))
        .map_err(|d| model_error(py, &d))?;
    let set = [
        (urdf_name.as_str(), files.urdf_text.as_bytes()),
        (MUSCLES_FILE, files.muscles_text.as_bytes()),
    ];
    write_file_set(&out, &set, &[urdf, muscles]).map_err(|e| PyOSError::new_err(e.to_string()))
}
