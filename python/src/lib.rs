//! The Python package `musclesim` (its compiled part, `musclesim._musclesim`): bindings of the
//! library's public API, no second implementation. Files are read and compiled by
//! `musclesim::compile`, simulated by `musclesim::simulate`, run by `musclesim::protocol`,
//! reproduced by `musclesim::reproduce` and checked by `musclesim::check`; this crate converts
//! arguments and results and releases the GIL around the work.
//!
//! | module        | what                                                        |
//! |---------------|-------------------------------------------------------------|
//! | `errors`      | `ModelError` (with `.diagnostics`), `SimulationError`, `Diagnostic` |
//! | `kwargs`      | keyword arguments taken by name, leftovers refused          |
//! | `load`        | the files' texts and the load options a `Model` keeps       |
//! | `vectors`     | arrays or dicts by coordinate name                          |
//! | `model`       | `Model`: names, parameters, sweeps, dynamics, pickling      |
//! | `simulate`    | `Model.simulate` and `SimulationResult`                     |
//! | `runs`        | `run`, `reproduce`, `validate`, `scale`                     |
//! | `convert`     | `import_osim` (the `.osim` reader and importer)             |

// As in the library: `!(x > 0.0)` rejects NaN as well, and its diagnostics-carrying errors are
// returned on the cold path only.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![allow(clippy::result_large_err)]

mod convert;
mod errors;
mod kwargs;
mod load;
mod model;
mod runs;
mod simulate;
mod vectors;

use pyo3::prelude::*;

/// The compiled part of the `musclesim` package (import `musclesim`, not this).
#[pymodule]
fn _musclesim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ModelError", py.get_type::<errors::ModelError>())?;
    m.add("SimulationError", py.get_type::<errors::SimulationError>())?;
    m.add("__version__", musclesim::report::tables::VERSION)?;
    m.add_class::<errors::Diagnostic>()?;
    m.add_class::<model::PyModel>()?;
    m.add_class::<simulate::SimulationResult>()?;
    m.add_function(wrap_pyfunction!(model::load, m)?)?;
    m.add_function(wrap_pyfunction!(model::_model_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(runs::_run, m)?)?;
    m.add_function(wrap_pyfunction!(runs::_reproduce_json, m)?)?;
    m.add_function(wrap_pyfunction!(runs::validate, m)?)?;
    m.add_function(wrap_pyfunction!(runs::scale, m)?)?;
    m.add_function(wrap_pyfunction!(convert::_import_osim, m)?)?;
    Ok(())
}
