//! Vectors from Python: 1-D numpy arrays (or sequences) in `Model.coordinates` order, or dicts
//! by coordinate name (missing names are 0). Every value must be finite.

use musclesim::diagnostics::did_you_mean;
use musclesim::model::Model;
use numpy::PyReadonlyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A 1-D float vector: a numpy array of float64 read in place, else any sequence of numbers.
pub fn floats(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let v = if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
        a.as_array().to_vec()
    } else {
        obj.extract::<Vec<f64>>()
            .map_err(|_| PyTypeError::new_err(format!("{what} must be a 1-D array of numbers")))?
    };
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{what}[{i}] is not a finite number ({})",
            v[i]
        )));
    }
    Ok(v)
}

/// The index of coordinate `name`, or a `ValueError` listing the coordinates.
pub fn coordinate(model: &Model, name: &str, what: &str) -> PyResult<usize> {
    model.coordinate(name).map(|c| c.0).ok_or_else(|| {
        let names = model.coordinate_names();
        let hint = did_you_mean(name, names.iter().copied())
            .map(|h| format!(" ({h})"))
            .unwrap_or_default();
        PyValueError::new_err(format!(
            "{what}: the model has no coordinate `{name}`{hint}; its coordinates are {}",
            names.join(", ")
        ))
    })
}

/// The index of muscle `name`, or a `ValueError` listing the muscles.
pub fn muscle(model: &Model, name: &str, what: &str) -> PyResult<usize> {
    model.muscle(name).map(|m| m.0).ok_or_else(|| {
        let names = model.muscle_names();
        let hint = did_you_mean(name, names.iter().copied())
            .map(|h| format!(" ({h})"))
            .unwrap_or_default();
        PyValueError::new_err(format!(
            "{what}: the model has no muscle `{name}`{hint}; its muscles are {}",
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        ))
    })
}

/// A coordinate vector (`None` = zeros): an array of `Model.coordinates` length, or a dict by
/// coordinate name.
pub fn coordinates(
    model: &Model,
    obj: Option<&Bound<'_, PyAny>>,
    what: &str,
) -> PyResult<Vec<f64>> {
    let nq = model.nq();
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(vec![0.0; nq]);
    };
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut out = vec![0.0; nq];
        for (k, v) in d.iter() {
            let name: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!("{what}: keys must be coordinate names"))
            })?;
            let x: f64 = v
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("{what}[{name:?}] must be a number")))?;
            if !x.is_finite() {
                return Err(PyValueError::new_err(format!(
                    "{what}[{name:?}] is not a finite number ({x})"
                )));
            }
            out[coordinate(model, &name, what)?] = x;
        }
        return Ok(out);
    }
    let v = floats(obj, what)?;
    if v.len() != nq {
        return Err(PyValueError::new_err(format!(
            "{what} has {} values, the model has {nq} coordinates ({})",
            v.len(),
            model.coordinate_names().join(", ")
        )));
    }
    Ok(v)
}
