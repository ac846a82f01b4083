//! `Model.simulate`: the keywords become the library's `RunConfig` (coordinate motions and one
//! `ExcitationFn` per muscle), the library's `Simulator` runs with the GIL released while
//! `report::timeseries::GridSampler` takes the states at the output times from its dense output,
//! and `record_rows` evaluates the outputs there (the table `musclesim simulate` writes). The
//! column names and the model's header lines are made once per `Model` ([`ModelOutputs`]), not
//! per run: naming the ankle's 48 columns cost a tenth of a 1 s ankle simulation. An
//! excitation table has the CLI's limit (`limits::MAX_EXCITATION_SAMPLES`).
//!
//! A Python callable u(t) is a `simulate::ExcitationCallback` that takes the GIL for the call
//! only. The first exception it raises, or the first value outside [0, 1] (NaN included) it
//! returns, is recorded with the muscle and the time; the callback then returns NaN without
//! calling Python again, the run's observer stops the integration at the end of that step, and
//! the failure is raised as `SimulationError` (the exception as its `__cause__`).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use musclesim::integrate::{ObserverAction, Stats, StepView};
use musclesim::limits::{grid_points, round_up_3, MAX_EXCITATION_SAMPLES, MAX_SERIES_ROWS};
use musclesim::model::Model;
use musclesim::report::timeseries::{output_columns, record_rows, GridSampler, Table};
use musclesim::simulate::{
    ExcitationCallback, ExcitationFn, Motion, RunConfig, SimError, Simulator,
};
use numpy::PyArray1;
use pyo3::exceptions::{PyKeyError, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::errors::SimulationError;
use crate::kwargs::Kwargs;
use crate::vectors;

/// The keywords of `Model.simulate`.
pub struct SimulateArgs<'py> {
    t_end: f64,
    q0: Option<Bound<'py, PyAny>>,
    v0: Option<Bound<'py, PyAny>>,
    lock: Option<Bound<'py, PyDict>>,
    prescribe: Option<Bound<'py, PyDict>>,
    excitation: Option<Bound<'py, PyAny>>,
    /// Relative tolerance on the normalised states (default 1e-7, as the CLI).
    rtol: f64,
    /// Absolute tolerance (default 1e-9).
    atol: f64,
    /// Output sampling interval, s (default 1e-3).
    output_interval: f64,
}

impl<'py> SimulateArgs<'py> {
    /// Take and check the keywords (the CLI's checks of `simulate`).
    pub fn take(t_end: f64, kw: &mut Kwargs<'py>) -> PyResult<SimulateArgs<'py>> {
        let a = SimulateArgs {
            t_end,
            q0: kw.any("q0")?,
            v0: kw.any("v0")?,
            lock: kw.dict("lock")?,
            prescribe: kw.dict("prescribe")?,
            excitation: kw.any("excitation")?,
            rtol: kw.get("rtol")?.unwrap_or(1e-7),
            atol: kw.get("atol")?.unwrap_or(1e-9),
            output_interval: kw.get("output_interval")?.unwrap_or(1e-3),
        };
        if !(a.t_end > 0.0 && a.t_end.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "t_end must be positive and finite, found {}",
                a.t_end
            )));
        }
        if !(a.rtol > 0.0 && a.rtol < 1.0 && a.atol > 0.0 && a.atol.is_finite()) {
            return Err(PyValueError::new_err(
                "rtol must be in (0, 1) and atol positive",
            ));
        }
        if grid_points(a.t_end, a.output_interval, MAX_SERIES_ROWS).is_none() {
            return Err(PyValueError::new_err(format!(
                "output_interval {} with t_end {} gives more than the limit of {MAX_SERIES_ROWS} output rows: use an output_interval of at least {:.2e} s",
                a.output_interval,
                a.t_end,
                round_up_3(a.t_end / (MAX_SERIES_ROWS - 1) as f64)
            )));
        }
        Ok(a)
    }
}

/// A callable's failure: the muscle, the time (s), and the value it returned or the exception.
type Recorded = (String, f64, Result<f64, PyErr>);

/// The first failure of an excitation callable.
#[derive(Default)]
pub struct Failure {
    failed: AtomicBool,
    first: Mutex<Option<Recorded>>,
}

impl Failure {
    fn record(&self, muscle: &str, t: f64, what: Result<f64, PyErr>) {
        if let Ok(mut slot) = self.first.lock() {
            if slot.is_none() {
                *slot = Some((muscle.to_string(), t, what));
            }
        }
        self.failed.store(true, Ordering::SeqCst);
    }

    fn failed(&self) -> bool {
        self.failed.load(Ordering::SeqCst)
    }

    /// The recorded failure as a `SimulationError` naming the muscle and the time.
    fn error(&self, py: Python<'_>) -> Option<PyErr> {
        let (muscle, t, what) = self.first.lock().ok()?.take()?;
        Some(match what {
            Ok(u) => SimulationError::new_err(format!(
                "the excitation of muscle `{muscle}` at t = {t} s is {u}, not in [0, 1]"
            )),
            Err(e) => {
                let err = SimulationError::new_err(format!(
                    "the excitation of muscle `{muscle}` raised at t = {t} s: {e}"
                ));
                err.set_cause(py, Some(e));
                err
            }
        })
    }
}

/// A Python callable u(t) as the simulator's callback (GIL taken for the call only).
fn callback(f: Py<PyAny>, muscle: String, failure: Arc<Failure>) -> ExcitationFn {
    ExcitationFn::Callback(ExcitationCallback(Arc::new(move |t| {
        if failure.failed() {
            return f64::NAN;
        }
        Python::attach(
            |py| match f.call1(py, (t,)).and_then(|r| r.extract::<f64>(py)) {
                Ok(u) if (0.0..=1.0).contains(&u) => u,
                Ok(u) => {
                    failure.record(&muscle, t, Ok(u));
                    f64::NAN
                }
                Err(e) => {
                    failure.record(&muscle, t, Err(e));
                    f64::NAN
                }
            },
        )
    })))
}

/// A `(t, u)` pair of arrays: piecewise linear through the samples (the CLI's excitation CSV
/// rules: at least one sample, strictly increasing times, excitations in [0, 1]).
fn table(pair: &Bound<'_, PyTuple>, muscle: &str) -> PyResult<ExcitationFn> {
    let what = format!("excitation[{muscle:?}]");
    let t = vectors::floats(&pair.get_item(0)?, &format!("{what} times"))?;
    let u = vectors::floats(&pair.get_item(1)?, &format!("{what} values"))?;
    if t.len() > MAX_EXCITATION_SAMPLES {
        return Err(PyValueError::new_err(format!(
            "{what}: {} samples, more than the limit of {MAX_EXCITATION_SAMPLES}",
            t.len()
        )));
    }
    if t.is_empty() || t.len() != u.len() {
        return Err(PyValueError::new_err(format!(
            "{what}: (t, u) must be arrays of the same length, at least 1 (found {} and {})",
            t.len(),
            u.len()
        )));
    }
    if let Some(i) = t.windows(2).position(|w| !(w[1] > w[0])) {
        return Err(PyValueError::new_err(format!(
            "{what}: the times must increase strictly (t[{}] = {} after {})",
            i + 1,
            t[i + 1],
            t[i]
        )));
    }
    if let Some(x) = u.iter().find(|x| !(0.0..=1.0).contains(*x)) {
        return Err(PyValueError::new_err(format!(
            "{what}: the excitation {x} is outside [0, 1]"
        )));
    }
    Ok(ExcitationFn::Table { t, u })
}

/// One muscle's excitation: a number in [0, 1], a callable u(t), or a `(t, u)` pair.
fn excitation(
    spec: &Bound<'_, PyAny>,
    muscle: &str,
    failure: &Arc<Failure>,
) -> PyResult<ExcitationFn> {
    if let Ok(pair) = spec.cast::<PyTuple>() {
        if pair.len() == 2 {
            return table(pair, muscle);
        }
    }
    if spec.is_callable() {
        return Ok(callback(
            spec.clone().unbind(),
            muscle.to_string(),
            failure.clone(),
        ));
    }
    let u: f64 = spec.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "excitation[{muscle:?}] must be a number, a callable u(t) or a (t, u) pair of arrays"
        ))
    })?;
    if !(0.0..=1.0).contains(&u) {
        return Err(PyValueError::new_err(format!(
            "excitation[{muscle:?}] = {u} is outside [0, 1]"
        )));
    }
    Ok(ExcitationFn::constant(u))
}

/// Every muscle's excitation (0 for those not given): a dict by muscle name, or one
/// specification for every muscle.
fn excitations(
    model: &Model,
    given: Option<&Bound<'_, PyAny>>,
    failure: &Arc<Failure>,
) -> PyResult<Vec<ExcitationFn>> {
    let names = model.muscle_names();
    let mut out = vec![ExcitationFn::constant(0.0); names.len()];
    let Some(given) = given else {
        return Ok(out);
    };
    if let Ok(d) = given.cast::<PyDict>() {
        for (k, v) in d.iter() {
            let name: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err("excitation: keys must be muscle names"))?;
            let m = vectors::muscle(model, &name, "excitation")?;
            out[m] = excitation(&v, &name, failure)?;
        }
        return Ok(out);
    }
    for (m, name) in names.iter().enumerate() {
        out[m] = excitation(given, name, failure)?;
    }
    Ok(out)
}

/// Locked and prescribed coordinates (the others free), each named at most once.
fn locks_and_ramps(model: &Model, a: &SimulateArgs<'_>) -> PyResult<Vec<Motion>> {
    let mut motions = vec![Motion::Free { q0: 0.0, v0: 0.0 }; model.nq()];
    for (k, v) in a.lock.iter().flat_map(|d| d.iter()) {
        let name: String = k.extract()?;
        let j = vectors::coordinate(model, &name, "lock")?;
        let x: f64 = v.extract()?;
        if !x.is_finite() {
            return Err(PyValueError::new_err(format!(
                "lock[{name:?}] is not finite"
            )));
        }
        motions[j] = Motion::Locked(x);
    }
    for (k, v) in a.prescribe.iter().flat_map(|d| d.iter()) {
        let name: String = k.extract()?;
        let j = vectors::coordinate(model, &name, "prescribe")?;
        if !motions[j].is_free() {
            return Err(PyValueError::new_err(format!(
                "coordinate `{name}` is both locked and prescribed"
            )));
        }
        let (from, to, speed): (f64, f64, f64) = v.extract().map_err(|_| {
            PyTypeError::new_err(format!("prescribe[{name:?}] must be (start, end, speed)"))
        })?;
        if !(from.is_finite() && to.is_finite() && speed > 0.0 && speed.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "prescribe[{name:?}] = ({from}, {to}, {speed}): finite ends and a positive speed"
            )));
        }
        motions[j] = Motion::Ramp { from, to, speed };
    }
    Ok(motions)
}

/// The motions with the initial positions and speeds of the free coordinates (`q0`, `v0`: an
/// array or a dict; a value for a locked or prescribed coordinate must be 0).
fn motions(model: &Model, a: &SimulateArgs<'_>) -> PyResult<Vec<Motion>> {
    let mut motions = locks_and_ramps(model, a)?;
    let q0 = vectors::coordinates(model, a.q0.as_ref(), "q0")?;
    let v0 = vectors::coordinates(model, a.v0.as_ref(), "v0")?;
    let names = model.coordinate_names();
    for (j, m) in motions.iter_mut().enumerate() {
        match m {
            Motion::Free { q0: q, v0: v } => (*q, *v) = (q0[j], v0[j]),
            _ if q0[j] != 0.0 || v0[j] != 0.0 => {
                return Err(PyValueError::new_err(format!(
                    "q0/v0: coordinate `{}` is locked or prescribed",
                    names[j]
                )))
            }
            _ => {}
        }
    }
    Ok(motions)
}

/// Output rows, one per sample time, in `output_columns` order.
type Rows = Vec<Vec<f64>>;

/// Run and sample the outputs (no Python here: called with the GIL released).
fn simulate_rows(
    model: &Model,
    config: RunConfig,
    dt: f64,
    failure: &Failure,
) -> Result<Option<(Rows, Stats)>, SimError> {
    let t_end = config.t_end;
    let mut sim = Simulator::new(model, config)?;
    let mut y = sim.initial_state()?;
    let mut grid = GridSampler::new(dt, t_end, y.len());
    let stats = sim.run(&mut y, |v: &StepView<'_>| {
        grid.observe(v);
        if failure.failed() {
            ObserverAction::Stop
        } else {
            ObserverAction::Continue
        }
    })?;
    if failure.failed() {
        return Ok(None);
    }
    Ok(Some((record_rows(&mut sim, &grid)?, stats)))
}

/// `Model.simulate`.
pub fn run(
    py: Python<'_>,
    model: &Model,
    outputs: &Arc<ModelOutputs>,
    a: &SimulateArgs<'_>,
) -> PyResult<SimulationResult> {
    let failure = Arc::new(Failure::default());
    let mut config = RunConfig::new(model, a.t_end);
    config.motions = motions(model, a)?;
    config.excitations = excitations(model, a.excitation.as_ref(), &failure)?;
    config.integrator.rtol = a.rtol;
    config.integrator.atol = a.atol;
    let dt = a.output_interval;
    let r = py.detach(|| simulate_rows(model, config, dt, &failure));
    if let Some(e) = failure.error(py) {
        return Err(e);
    }
    let (rows, stats) = r
        .map_err(|e| SimulationError::new_err(e.to_string()))?
        .ok_or_else(|| SimulationError::new_err("the excitation callable failed"))?;
    Ok(SimulationResult {
        outputs: Arc::clone(outputs),
        rows,
        stats,
        tolerances: (a.rtol, a.atol),
    })
}

/// What every simulation of one model shares: the output column names
/// (`report::timeseries::output_columns`), the header lines naming the version, the input
/// files with their hashes, the subject and the variant, and the input paths an output may
/// not replace.
pub struct ModelOutputs {
    columns: Vec<String>,
    header: Vec<String>,
    inputs: Vec<std::path::PathBuf>,
}

impl ModelOutputs {
    pub fn new(model: &Model) -> Self {
        let mut header = vec![format!(
            "musclesim {} python simulate",
            musclesim::report::tables::VERSION
        )];
        for s in &model.sources {
            header.push(format!("input {} {} sha256 {}", s.role, s.path, s.sha256));
        }
        header.push(format!("subject {}", model.subject.label()));
        header.push(format!(
            "variant {}",
            model.variant.as_deref().unwrap_or("none")
        ));
        ModelOutputs {
            columns: output_columns(model),
            header,
            inputs: model
                .sources
                .iter()
                .map(|s| s.path.clone().into())
                .collect(),
        }
    }
}

/// The outputs of `Model.simulate`, sampled every `output_interval`: `t`, and by name every
/// coordinate (`ankle_r`, `ankle_r.speed`, `.muscle_moment`, `.reaction`, `.acceleration`) and
/// muscle output (`soleus.excitation`, `.activation`, `.fiber_length`, `.fiber_velocity`,
/// `.pennation`, `.tendon_force`, `.active_fiber_force`, `.passive_fiber_force`,
/// `.moment_arm.<coordinate>`), SI units; the columns of `musclesim simulate`.
#[pyclass(module = "musclesim._musclesim", frozen)]
pub struct SimulationResult {
    outputs: Arc<ModelOutputs>,
    rows: Vec<Vec<f64>>,
    stats: Stats,
    /// (rtol, atol) of the run, for the header.
    tolerances: (f64, f64),
}

impl SimulationResult {
    fn columns(&self) -> &[String] {
        &self.outputs.columns
    }

    fn column_values(&self, i: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[i]).collect()
    }

    /// The header lines of a written file: the model's, then the run's.
    fn header(&self) -> Vec<String> {
        let mut h = self.outputs.header.clone();
        let (rtol, atol) = self.tolerances;
        h.push(format!(
            "integrator dopri5 rtol {rtol:e} atol {atol:e}; {} steps, {} derivative evaluations",
            self.stats.accepted_steps, self.stats.rhs_evaluations
        ));
        h.push("units: s, rad, m, N, N m".into());
        h
    }

    /// The outputs as a table (for writing: a copy).
    fn table(&self) -> Table {
        Table {
            columns: self.outputs.columns.clone(),
            rows: self.rows.clone(),
        }
    }

    fn write(&self, path: std::path::PathBuf, text: String) -> PyResult<()> {
        musclesim::report::output::write_file(&path, text.as_bytes(), &self.outputs.inputs)
            .map_err(|e| PyOSError::new_err(e.to_string()))
    }
}

#[pymethods]
impl SimulationResult {
    /// Sample times, s.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.column_values(0))
    }

    /// Every column name, `time` first.
    #[getter]
    #[pyo3(name = "columns")]
    fn py_columns(&self) -> Vec<String> {
        self.columns().to_vec()
    }

    /// Integrator work: accepted_steps, rejected_steps, rhs_evaluations.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("accepted_steps", self.stats.accepted_steps)?;
        d.set_item("rejected_steps", self.stats.rejected_steps)?;
        d.set_item("rhs_evaluations", self.stats.rhs_evaluations)?;
        Ok(d)
    }

    /// The column `name` as an array (KeyError when there is none).
    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self
            .columns()
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| PyKeyError::new_err(name.to_string()))?;
        Ok(PyArray1::from_vec(py, self.column_values(i)))
    }

    fn __contains__(&self, name: &str) -> bool {
        self.columns().iter().any(|c| c == name)
    }

    /// Number of samples.
    fn __len__(&self) -> usize {
        self.rows.len()
    }

    /// Every column by name, as arrays.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (i, c) in self.columns().iter().enumerate() {
            d.set_item(c, PyArray1::from_vec(py, self.column_values(i)))?;
        }
        Ok(d)
    }

    /// A pandas DataFrame, one column per output, indexed by time (needs pandas).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas")?;
        let df = pd.getattr("DataFrame")?.call1((self.to_dict(py)?,))?;
        df.call_method1("set_index", ("time",))
    }

    /// Write an OpenSim storage file (`.sto`, version 1), as `musclesim simulate` does.
    fn to_sto(&self, path: std::path::PathBuf) -> PyResult<()> {
        self.write(
            path,
            self.table().to_sto("musclesim", &self.header(), false),
        )
    }

    /// Write a CSV file with `#` header comments, as `musclesim simulate` does.
    fn to_csv(&self, path: std::path::PathBuf) -> PyResult<()> {
        self.write(path, self.table().to_csv(&self.header()))
    }

    fn __repr__(&self) -> String {
        format!(
            "<musclesim.SimulationResult: {} samples x {} columns>",
            self.rows.len(),
            self.columns().len()
        )
    }
}
