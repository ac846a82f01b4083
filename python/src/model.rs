//! `musclesim.Model`: the library's immutable compiled `Model` and the files and options it was
//! built from. Each method sizes its own `Data` from the model (the library's stages write only
//! into it), so one `Model` serves many threads at once; the work runs with the GIL released.

use std::path::PathBuf;
use std::sync::Arc;

use musclesim::diagnostics::Diagnostics;
use musclesim::dynamics;
use musclesim::model::dynamics as model_dynamics;
use musclesim::model::{fwd_position, Data, Model};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::errors::{diagnostics, Diagnostic, SimulationError};
use crate::kwargs::Kwargs;
use crate::load::{overrides, Files, Request};
use crate::simulate::{self, SimulateArgs};
use crate::vectors;

/// A compiled musculoskeletal model for one subject (immutable: load again to change it).
///
/// Built by `musclesim.load`. Vectors are in `Model.coordinates` order (rad or m), muscle
/// arrays in `Model.muscles` order. A `Model` pickles by its files' texts and options, so it
/// can be sent to `multiprocessing`, Dask or Ray workers.
#[pyclass(module = "musclesim._musclesim", frozen, name = "Model")]
pub struct PyModel {
    pub model: Model,
    files: Files,
    request: Request,
    warnings: Diagnostics,
    /// What every `simulate` result of this model shares (its column names, header lines and
    /// input paths), made once at load.
    outputs: Arc<simulate::ModelOutputs>,
}

impl PyModel {
    pub fn build(py: Python<'_>, files: Files, request: Request) -> PyResult<PyModel> {
        let (model, warnings) = files.compile(py, &request)?;
        let outputs = Arc::new(simulate::ModelOutputs::new(&model));
        Ok(PyModel {
            model,
            files,
            request,
            warnings,
            outputs,
        })
    }
}

/// The subject, variant and overrides of a load from its keywords.
pub fn request(kw: &mut Kwargs<'_>) -> PyResult<Request> {
    Ok(Request {
        age: kw.get("age")?,
        sex: kw.get("sex")?,
        height: kw.get("height")?,
        mass: kw.get("mass")?,
        reference_height: kw.get("reference_height")?,
        variant: kw.get("variant")?,
        overrides: overrides(kw.dict("overrides")?.as_ref())?,
        overrides_after: overrides(kw.dict("overrides_after")?.as_ref())?,
    })
}

/// `musclesim.load(urdf, muscles, **options)` (the documented signature is the Python
/// wrapper's in `musclesim/__init__.py`).
#[pyfunction]
#[pyo3(signature = (urdf, muscles, **options))]
pub fn load(
    py: Python<'_>,
    urdf: PathBuf,
    muscles: PathBuf,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyModel> {
    let mut kw = Kwargs::new("load", options);
    let request = request(&mut kw)?;
    kw.finish()?;
    let files = Files::read(py, &urdf, &muscles)?;
    PyModel::build(py, files, request)
}

/// Rebuild a pickled `Model` from its state (the files' names and texts and the options).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn _model_from_state(
    py: Python<'_>,
    state: (
        (String, String, String, String),
        (
            Option<String>,
            Option<String>,
            Option<f64>,
            Option<f64>,
            Option<f64>,
            Option<String>,
        ),
        (Vec<String>, Vec<String>),
    ),
) -> PyResult<PyModel> {
    let ((un, ut, mn, mt), (age, sex, height, mass, reference_height, variant), (before, after)) =
        state;
    let files = Files {
        urdf: musclesim::compile::TextSource { name: un, text: ut },
        muscles: musclesim::compile::TextSource { name: mn, text: mt },
    };
    let request = Request {
        age,
        sex,
        height,
        mass,
        reference_height,
        variant,
        overrides: before,
        overrides_after: after,
    };
    PyModel::build(py, files, request)
}

fn array2<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    v: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = Array2::from_shape_vec((rows, cols), v)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py))
}

/// Musculotendon lengths and moment arms about `joint` of every muscle at each angle:
/// `(lengths, arms)`, each muscle-major (`[m * n + i]`), m. The position stage of the library
/// (the one `inspect` samples).
fn sweep(
    model: &Model,
    joint: usize,
    angles: &[f64],
    posture: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), String> {
    let (nm, n) = (model.muscles.len(), angles.len());
    let mut data = Data::new(model);
    let mut q = posture.to_vec();
    let (mut lengths, mut arms) = (vec![0.0; nm * n], vec![0.0; nm * n]);
    for (i, &x) in angles.iter().enumerate() {
        q[joint] = x;
        fwd_position(model, &q, &mut data).map_err(|e| e.to_string())?;
        for m in 0..nm {
            lengths[m * n + i] = data.length(m);
            arms[m * n + i] = data.arm(m, joint);
        }
    }
    Ok((lengths, arms))
}

#[pymethods]
impl PyModel {
    /// The model's name (the muscle file's).
    #[getter]
    fn name(&self) -> &str {
        &self.model.name
    }

    /// Coordinate (moving joint) names, in the order of every vector.
    #[getter]
    fn coordinates(&self) -> Vec<&str> {
        self.model.coordinate_names()
    }

    /// Muscle names, in the order of every muscle array.
    #[getter]
    fn muscles(&self) -> Vec<&str> {
        self.model.muscle_names()
    }

    /// The subject the model was built for: age, sex, height (m), mass (kg or None),
    /// length_scale, mass_scale and label.
    #[getter]
    fn subject<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.model.subject;
        let d = PyDict::new(py);
        d.set_item("age", &s.age)?;
        d.set_item("sex", &s.sex)?;
        d.set_item("height", s.height)?;
        d.set_item("mass", s.mass)?;
        d.set_item("length_scale", s.length_scale)?;
        d.set_item("mass_scale", s.mass_scale)?;
        d.set_item("label", s.label())?;
        Ok(d)
    }

    /// The variant applied (None: the file as written).
    #[getter]
    fn variant(&self) -> Option<&str> {
        self.model.variant.as_deref()
    }

    /// This subject as an OpenSim 4 model, as `musclesim export` writes it: a dict with `osim`
    /// (the text), `warnings` (Diagnostic: what is exported approximately), `notes` (what is
    /// not carried: subject rules, variants) and, with `path`, `written`. Raises `ModelError`
    /// for what Thelen2003Muscle cannot hold (`not-representable`), `OSError` for a path the
    /// output rule refuses.
    #[pyo3(signature = (path=None))]
    fn export_osim<'py>(
        &self,
        py: Python<'py>,
        path: Option<PathBuf>,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::convert::export_osim(py, &self.files, &self.request, path)
    }

    /// Gravity, m/s^2, in the world frame.
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.model.gravity.as_slice())
    }

    /// The warnings of the load (list of Diagnostic).
    #[getter]
    fn warnings(&self) -> Vec<Diagnostic> {
        diagnostics(&self.warnings)
    }

    /// The resolved parameters of `muscle` for this subject, SI (N, m, rad, s; vmax in L0/s):
    /// f0, l0, tendon_slack, pennation, vmax, tau_act, tau_deact, eps0_muscle, flen, k_pe,
    /// gamma, a_f, eps0_tendon, f_toe, k_toe.
    fn parameters<'py>(&self, py: Python<'py>, muscle: &str) -> PyResult<Bound<'py, PyDict>> {
        let m = vectors::muscle(&self.model, muscle, "parameters")?;
        let p = self.model.muscles[m].muscle.params();
        let d = PyDict::new(py);
        for (k, v) in [
            ("f0", p.f0),
            ("l0", p.l0),
            ("tendon_slack", p.tendon_slack),
            ("pennation", p.pennation),
            ("vmax", p.vmax),
            ("tau_act", p.tau_act),
            ("tau_deact", p.tau_deact),
            ("eps0_muscle", p.eps0_muscle),
            ("flen", p.flen),
            ("k_pe", p.k_pe),
            ("gamma", p.gamma),
            ("a_f", p.a_f),
            ("eps0_tendon", p.eps0_tendon),
            ("f_toe", p.f_toe),
            ("k_toe", p.k_toe),
        ] {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// Musculotendon lengths (m) and moment arms about `joint` (m; > 0 moves it positive)
    /// of every muscle at each of `angles` (rad, or m for a prismatic joint), the other
    /// coordinates at `posture` (default 0): `(lengths, moment_arms)`, each of shape
    /// (muscles, angles).
    #[pyo3(signature = (joint, angles, posture=None))]
    fn lengths_and_moment_arms<'py>(
        &self,
        py: Python<'py>,
        joint: &str,
        angles: &Bound<'py, PyAny>,
        posture: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Array<'py>, Array<'py>)> {
        let model = &self.model;
        let j = vectors::coordinate(model, joint, "joint")?;
        let angles = vectors::floats(angles, "angles")?;
        let posture = vectors::coordinates(model, posture, "posture")?;
        let (lengths, arms) = py
            .detach(|| sweep(model, j, &angles, &posture))
            .map_err(SimulationError::new_err)?;
        let (nm, n) = (model.muscles.len(), angles.len());
        Ok((array2(py, nm, n, lengths)?, array2(py, nm, n, arms)?))
    }

    /// Rigid-body dynamics at one state: a dict with `mass_matrix` (nq x nq), `bias_forces`
    /// h(q, v) (Coriolis, centrifugal and gravity, N m or N), `accelerations` and `tau`.
    /// Without `a`: `accelerations` are the forward dynamics under `tau` (default 0); with
    /// `a`: `tau` is the inverse dynamics M a + h. Muscles play no part.
    #[pyo3(signature = (q, v, a=None, tau=None))]
    fn dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: Option<&Bound<'py, PyAny>>,
        tau: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let model = &self.model;
        let q = vectors::coordinates(model, Some(q), "q")?;
        let v = vectors::coordinates(model, Some(v), "v")?;
        let given_a = a.filter(|x| !x.is_none()).is_some();
        if given_a && tau.filter(|x| !x.is_none()).is_some() {
            return Err(PyValueError::new_err(
                "give `a` (inverse dynamics) or `tau` (forward dynamics), not both",
            ));
        }
        let a = vectors::coordinates(model, a, "a")?;
        let tau = vectors::coordinates(model, tau, "tau")?;
        let r = py.detach(|| tree_dynamics(model, &q, &v, given_a.then_some(a.as_slice()), &tau));
        let (mass, bias, acc, tau) = r.map_err(SimulationError::new_err)?;
        let nq = model.nq();
        let d = PyDict::new(py);
        d.set_item("mass_matrix", array2(py, nq, nq, mass)?)?;
        d.set_item("bias_forces", bias.into_pyarray(py))?;
        d.set_item("accelerations", acc.into_pyarray(py))?;
        d.set_item("tau", tau.into_pyarray(py))?;
        Ok(d)
    }

    /// Simulate the model for `t_end` s; see `musclesim.Model.simulate` in the stubs for the
    /// keywords (q0, v0, lock, prescribe, excitation, rtol, atol, output_interval).
    #[pyo3(signature = (t_end, **options), text_signature = "(self, t_end, *, q0=None, v0=None, lock=None, prescribe=None, excitation=None, rtol=None, atol=None, output_interval=None)")]
    fn simulate(
        &self,
        py: Python<'_>,
        t_end: f64,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<simulate::SimulationResult> {
        let mut kw = Kwargs::new("simulate", options);
        let args = SimulateArgs::take(t_end, &mut kw)?;
        kw.finish()?;
        simulate::run(py, &self.model, &self.outputs, &args)
    }

    /// A trivial call (the coordinate count), for measuring the calling overhead.
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq()
    }

    fn __repr__(&self) -> String {
        format!(
            "<musclesim.Model {:?}: {} coordinates, {} muscles, subject {}>",
            self.model.name,
            self.model.nq(),
            self.model.muscles.len(),
            self.model.subject.label()
        )
    }

    /// Pickle by the files' texts and the options: unpickling compiles them again.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let f = py
            .import("musclesim._musclesim")?
            .getattr("_model_from_state")?;
        let r = &self.request;
        let state = (
            (
                self.files.urdf.name.clone(),
                self.files.urdf.text.clone(),
                self.files.muscles.name.clone(),
                self.files.muscles.text.clone(),
            ),
            (
                r.age.clone(),
                r.sex.clone(),
                r.height,
                r.mass,
                r.reference_height,
                r.variant.clone(),
            ),
            (r.overrides.clone(), r.overrides_after.clone()),
        );
        Ok((f, PyTuple::new(py, [state.into_pyobject(py)?])?))
    }
}

/// A 2-D float array.
type Array<'py> = Bound<'py, PyArray2<f64>>;

type TreeDynamics = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

/// Mass matrix (row-major), bias forces, accelerations and generalised forces at (q, v) in the
/// model's coordinates: the library's `model::dynamics` (the tree algorithms, projected through
/// the couplings when the model has any); forward dynamics when `a` is not given. The bias is
/// the inverse dynamics at zero acceleration (Coriolis, centrifugal and gravity forces).
fn tree_dynamics(
    model: &Model,
    q: &[f64],
    v: &[f64],
    a: Option<&[f64]>,
    tau: &[f64],
) -> Result<TreeDynamics, String> {
    let mut d = Data::new(model);
    let e = |e: dynamics::DynamicsError| e.to_string();
    let m = model_dynamics::mass_matrix(model, &mut d, q).map_err(e)?;
    let nq = q.len();
    let mass: Vec<f64> = (0..nq * nq).map(|k| m[(k / nq, k % nq)]).collect();
    let zeros = vec![0.0; nq];
    let bias = model_dynamics::inverse_dynamics(model, &mut d, q, v, &zeros)
        .map_err(e)?
        .to_vec();
    match a {
        Some(a) => {
            let tau = model_dynamics::inverse_dynamics(model, &mut d, q, v, a)
                .map_err(e)?
                .to_vec();
            Ok((mass, bias, a.to_vec(), tau))
        }
        None => {
            let acc = model_dynamics::forward_dynamics(model, &mut d, q, v, tau)
                .map_err(e)?
                .to_vec();
            Ok((mass, bias, acc, tau.to_vec()))
        }
    }
}
