//! `musclesim.import_osim`: an OpenSim 4 model to a URDF, a muscle file and IMPORT.md, on the
//! library's `osim` reader and `import` converter (the path of `musclesim import`).

use std::path::PathBuf;

use musclesim::import::{import, ImportOptions, Provenance, Selection};
use musclesim::report::output::write_file_set;
use musclesim::spec::Sources;
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{model_error, read_error};
use crate::kwargs::Kwargs;

/// Which muscles to keep: `muscles` (names) or `side` (`"r"` or `"l"`), not both; default all.
fn selection(muscles: Option<Vec<String>>, side: Option<String>) -> PyResult<Selection> {
    match (side.as_deref(), muscles) {
        (Some(_), Some(_)) => Err(PyValueError::new_err("give muscles or side, not both")),
        (Some("r"), None) => Ok(Selection::Side('r')),
        (Some("l"), None) => Ok(Selection::Side('l')),
        (Some(s), None) => Err(PyValueError::new_err(format!(
            "side must be \"r\" or \"l\", found {s:?}"
        ))),
        (None, Some(names)) => Ok(Selection::Named(names)),
        (None, None) => Ok(Selection::All),
    }
}

/// `{"coordinate": value}` (rad or m) as the importer's locks, each finite.
fn locks(lock: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, f64)>> {
    let mut out = Vec::new();
    for (k, v) in lock.iter().flat_map(|d| d.iter()) {
        let name: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err("lock: keys must be coordinate names"))?;
        let x: f64 = v
            .extract()
            .map_err(|_| PyTypeError::new_err(format!("lock[{name:?}] must be a number")))?;
        if !x.is_finite() {
            return Err(PyValueError::new_err(format!(
                "lock[{name:?}] is not finite"
            )));
        }
        out.push((name, x));
    }
    Ok(out)
}

/// `musclesim.import_osim(model, out=None, **options)`: the imported texts (`urdf_name`,
/// `urdf`, `muscles`, `report` = IMPORT.md, `rows_json` = the report rows as `import --json`
/// prints them) and, with `out`, the written paths (`written`).
#[pyfunction]
#[pyo3(signature = (model, out=None, **options))]
pub fn _import_osim<'py>(
    py: Python<'py>,
    model: PathBuf,
    out: Option<PathBuf>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut kw = Kwargs::new("import_osim", options);
    let selection = selection(kw.get("muscles")?, kw.get("side")?)?;
    let locks = locks(kw.dict("lock")?.as_ref())?;
    let weld_base: bool = kw.get("weld_base")?.unwrap_or(false);
    kw.finish()?;
    let src = Sources::new().read(&model).map_err(|d| read_error(py, d))?;
    let options = ImportOptions {
        selection,
        locks,
        weld_base,
        provenance: Provenance {
            file_name: model
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default(),
            sha256: musclesim::compile::sha256_hex(&src.text),
            musclesim_version: musclesim::report::tables::VERSION.to_string(),
        },
    };
    let imported = py
        .detach(|| {
            let osim = musclesim::osim::parse(&src.name, &src.text)?;
            import(&osim, &options)
        })
        .map_err(|d| model_error(py, &d))?;
    let d = PyDict::new(py);
    d.set_item("urdf_name", &imported.urdf_name)?;
    d.set_item("urdf", &imported.urdf)?;
    d.set_item("muscles", &imported.muscles)?;
    d.set_item("report", &imported.markdown)?;
    let rows =
        serde_json::to_string(&imported.rows).map_err(|e| PyValueError::new_err(e.to_string()))?;
    d.set_item("rows_json", rows)?;
    if let Some(dir) = out {
        let set = [
            (imported.urdf_name.as_str(), imported.urdf.as_bytes()),
            ("muscles.xml", imported.muscles.as_bytes()),
            ("IMPORT.md", imported.markdown.as_bytes()),
        ];
        let written = write_file_set(&dir, &set, std::slice::from_ref(&model))
            .map_err(|e| PyOSError::new_err(e.to_string()))?;
        d.set_item("written", written)?;
    }
    Ok(d)
}
