//! What a `Model` is built from: the two files' texts as read and the load options. A `Model`
//! keeps them, so it pickles by its resolved files (no path needs to exist where it is
//! unpickled) and compiles again to the same model.

use std::path::Path;

use musclesim::compile::{self, LoadOptions, TextSource};
use musclesim::model::Model;
use musclesim::spec::{ModelSpec, Sources};
use musclesim::subject::SubjectRequest;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

use crate::errors::{model_error, read_error};

/// The subject, variant and overrides of a load, as given to `musclesim.load`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Request {
    pub age: Option<String>,
    pub sex: Option<String>,
    /// m.
    pub height: Option<f64>,
    /// kg.
    pub mass: Option<f64>,
    /// m: the height the file's values describe (`--reference-height`), for a model without
    /// `<subjects reference_height>`.
    pub reference_height: Option<f64>,
    pub variant: Option<String>,
    /// `name=value` before the subject rules (`--set`).
    pub overrides: Vec<String>,
    /// `name=value` after the subject rules (`--set-after`).
    pub overrides_after: Vec<String>,
}

impl Request {
    /// The library's load options (every override parsed; a bad one is a `ModelError`).
    pub fn options(&self, py: Python<'_>) -> PyResult<LoadOptions> {
        for (name, v) in [
            ("height", self.height),
            ("mass", self.mass),
            ("reference_height", self.reference_height),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return Err(PyValueError::new_err(format!(
                        "{name} must be a positive number, found {v}"
                    )));
                }
            }
        }
        LoadOptions {
            subject: SubjectRequest {
                age: self.age.clone(),
                sex: self.sex.clone(),
                height: self.height,
                mass: self.mass,
                reference_height: self.reference_height,
            },
            variant: self.variant.clone(),
            ..Default::default()
        }
        .with_sets(&self.overrides)
        .and_then(|o| o.with_sets_after(&self.overrides_after))
        .map_err(|d| model_error(py, &d))
    }
}

/// One override value as the files write it: a number (shortest text that reads back to the
/// same float), a bool (`true`/`false`) or a string as given.
fn value_text(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if v.is_instance_of::<PyBool>() {
        return Ok(if v.extract::<bool>()? {
            "true"
        } else {
            "false"
        }
        .into());
    }
    if v.is_instance_of::<PyInt>() || v.is_instance_of::<PyFloat>() {
        let x: f64 = v.extract()?;
        return Ok(format!("{x:?}"));
    }
    if v.is_instance_of::<PyString>() {
        return v.extract();
    }
    // numpy scalars and other numbers.
    v.extract::<f64>()
        .map(|x| format!("{x:?}"))
        .map_err(|_| PyTypeError::new_err("an override value must be a number, a bool or a string"))
}

/// `{"soleus.f0": 3000, "minimum_activation": 0.01}` as `name=value` texts (in the mapping's
/// order).
pub fn overrides(map: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let Some(map) = map else {
        return Ok(Vec::new());
    };
    map.iter()
        .map(|(k, v)| {
            let name: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err("override names must be strings"))?;
            Ok(format!("{name}={}", value_text(&v)?))
        })
        .collect()
}

/// The files of a model as read: the URDF and the muscle file, each with the name it was
/// given by.
#[derive(Clone, Debug)]
pub struct Files {
    pub urdf: TextSource,
    pub muscles: TextSource,
}

impl Files {
    /// Read both files once (bounded, as the CLI reads them).
    pub fn read(py: Python<'_>, urdf: &Path, muscles: &Path) -> PyResult<Files> {
        let sources = Sources::new();
        let muscles = sources.read(muscles).map_err(|d| read_error(py, d))?;
        let urdf = sources.read(urdf).map_err(|d| read_error(py, d))?;
        Ok(Files { urdf, muscles })
    }

    /// Parse and compile (with the GIL released): the model and its warnings.
    pub fn compile(
        &self,
        py: Python<'_>,
        request: &Request,
    ) -> PyResult<(Model, musclesim::diagnostics::Diagnostics)> {
        let opts = request.options(py)?;
        let r = py.detach(|| {
            let spec = ModelSpec::parse(self.urdf.clone(), self.muscles.clone())?;
            compile::compile_spec(&spec, &opts)
        });
        r.map_err(|d| model_error(py, &d))
    }
}
