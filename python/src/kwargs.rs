//! Keyword arguments taken by name from a `**kwargs` dict, so a binding with many optional
//! keywords stays one function of a few arguments: each is taken once, and a keyword left over
//! (a typo) is a `TypeError` naming it and the accepted ones, as Python itself reports.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

pub struct Kwargs<'py> {
    function: &'static str,
    dict: Option<Bound<'py, PyDict>>,
    accepted: Vec<&'static str>,
}

impl<'py> Kwargs<'py> {
    pub fn new(function: &'static str, dict: Option<&Bound<'py, PyDict>>) -> Kwargs<'py> {
        Kwargs {
            function,
            dict: dict.cloned(),
            accepted: Vec::new(),
        }
    }

    /// The keyword `name` (None when absent or None).
    pub fn any(&mut self, name: &'static str) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.accepted.push(name);
        let Some(d) = &self.dict else {
            return Ok(None);
        };
        let v = d.get_item(name)?;
        if v.is_some() {
            d.del_item(name)?;
        }
        Ok(v.filter(|v| !v.is_none()))
    }

    /// The keyword `name` converted to `T`.
    pub fn get<T>(&mut self, name: &'static str) -> PyResult<Option<T>>
    where
        T: for<'a> FromPyObject<'a, 'py, Error = PyErr>,
    {
        match self.any(name)? {
            None => Ok(None),
            Some(v) => v.extract::<T>().map(Some).map_err(|e| {
                PyTypeError::new_err(format!(
                    "{}(): `{name}` has the wrong type: {}",
                    self.function, e
                ))
            }),
        }
    }

    /// The keyword `name` as a dict.
    pub fn dict(&mut self, name: &'static str) -> PyResult<Option<Bound<'py, PyDict>>> {
        match self.any(name)? {
            None => Ok(None),
            Some(v) => v.cast_into::<PyDict>().map(Some).map_err(|_| {
                PyTypeError::new_err(format!("{}(): `{name}` must be a dict", self.function))
            }),
        }
    }

    /// Every keyword was taken; else a `TypeError` naming the first one left.
    pub fn finish(self) -> PyResult<()> {
        let Some(d) = &self.dict else {
            return Ok(());
        };
        if let Some((k, _)) = d.iter().next() {
            return Err(PyTypeError::new_err(format!(
                "{}() got an unexpected keyword argument {k}; it takes {}",
                self.function,
                self.accepted.join(", ")
            )));
        }
        Ok(())
    }
}
