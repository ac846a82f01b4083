//! The package's exceptions and the one conversion of the library's diagnostics to Python.
//!
//! | library                                  | Python                                  |
//! |------------------------------------------|-----------------------------------------|
//! | `Diagnostics` of a load (input errors)   | `ModelError` with `.diagnostics`        |
//! | unreadable file (missing, too large)     | `OSError`                               |
//! | `SimError`, `ProtocolError` (a run)      | `SimulationError`                       |
//! | a bad argument of a binding              | `ValueError` / `TypeError`              |

use musclesim::compile::{is_content_error, LoadError};
use musclesim::diagnostics::{Diagnostic as LibDiagnostic, Diagnostics};
use pyo3::exceptions::{PyException, PyOSError};
use pyo3::prelude::*;
use pyo3::types::PyList;

pyo3::create_exception!(
    _musclesim,
    ModelError,
    PyException,
    "The input files have errors. `.diagnostics` lists every problem found (code, file, line,\ncolumn, message, hint, severity), as `musclesim validate` prints them."
);

pyo3::create_exception!(
    _musclesim,
    SimulationError,
    PyException,
    "A simulation or protocol run failed (no equilibrium, a non-finite state, an excitation\ncallable that raised or returned a value outside [0, 1]); the message names the muscle and\nthe time."
);

/// One problem found in the input: a stable kebab-case `code`, the place (`file`, 1-based
/// `line` and `column`, `None` when it has no place), the `message`, what was `expected`, a
/// `hint` and the `severity` (`"error"` or `"warning"`).
#[pyclass(module = "musclesim._musclesim", frozen, get_all)]
#[derive(Clone, Debug)]
pub struct Diagnostic {
    /// Stable kebab-case code, e.g. `unknown-attribute`.
    pub code: String,
    /// `"error"` or `"warning"`.
    pub severity: String,
    /// The file as it was named, or `None`.
    pub file: Option<String>,
    /// 1-based line, or `None`.
    pub line: Option<u32>,
    /// 1-based column in characters, or `None`.
    pub column: Option<u32>,
    /// One line saying what is wrong.
    pub message: String,
    /// What was expected instead, or `None`.
    pub expected: Option<String>,
    /// A suggestion ("did you mean ..."), or `None`.
    pub hint: Option<String>,
    /// The one-line form `file:line:column: severity[code]: message`.
    text: String,
}

#[pymethods]
impl Diagnostic {
    fn __repr__(&self) -> String {
        format!("<Diagnostic {}>", self.text)
    }

    fn __str__(&self) -> String {
        self.text.clone()
    }

    /// The diagnostic as a plain dict (the keys of `musclesim validate --json`, flattened).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let d = pyo3::types::PyDict::new(py);
        d.set_item("code", &self.code)?;
        d.set_item("severity", &self.severity)?;
        d.set_item("file", &self.file)?;
        d.set_item("line", self.line)?;
        d.set_item("column", self.column)?;
        d.set_item("message", &self.message)?;
        d.set_item("expected", &self.expected)?;
        d.set_item("hint", &self.hint)?;
        Ok(d)
    }
}

impl From<&LibDiagnostic> for Diagnostic {
    fn from(d: &LibDiagnostic) -> Self {
        Diagnostic {
            code: d.code.to_string(),
            severity: d.severity.to_string(),
            file: d.span.as_ref().map(|s| s.file.to_string()),
            line: d.span.as_ref().map(|s| s.line),
            column: d.span.as_ref().map(|s| s.column),
            message: d.message.clone(),
            expected: d.expected.clone(),
            hint: d.hint.clone(),
            text: d.to_string(),
        }
    }
}

/// Every diagnostic of `d`, in order.
pub fn diagnostics(d: &Diagnostics) -> Vec<Diagnostic> {
    d.iter().map(Diagnostic::from).collect()
}

/// `ModelError` carrying `d` in `.diagnostics`; the message lists the errors with their hints.
pub fn model_error(py: Python<'_>, d: &Diagnostics) -> PyErr {
    let n = d.errors().count();
    let mut msg = format!("{n} error(s) in the input:");
    for x in d.iter() {
        msg.push('\n');
        msg.push_str(&x.render(None, false));
    }
    let err = ModelError::new_err(msg);
    let list = PyList::new(py, diagnostics(d));
    if let Ok(list) = list {
        // Setting an attribute on a fresh exception object cannot fail in practice; if it
        // did, the error would still carry its message.
        let _ = err.value(py).setattr("diagnostics", list);
    }
    err
}

/// A load failure: content errors (including an undecodable file) are `ModelError`s, a file
/// that cannot be read at all is an `OSError`.
pub fn load_error(py: Python<'_>, e: LoadError) -> PyErr {
    match e {
        LoadError::Invalid(d) => model_error(py, &d),
        LoadError::Io(d) => read_error(py, d),
    }
}

/// A file that could not be read: `ModelError` when its content is at fault (not UTF-8),
/// `OSError` otherwise (missing, unreadable, too large).
pub fn read_error(py: Python<'_>, d: LibDiagnostic) -> PyErr {
    if is_content_error(&d) {
        model_error(py, &Diagnostics(vec![d]))
    } else {
        PyOSError::new_err(d.to_string())
    }
}
