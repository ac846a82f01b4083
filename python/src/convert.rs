//! `musclesim.import_osim`: an OpenSim 4 model to a URDF, a muscle file and IMPORT.md, on the
//! library's `osim` reader and `import` converter (the path of `musclesim import`); and
//! `Model.export_osim`: the model's subject as an OpenSim 4 `.osim`, on the library's `export`
//! writer (the path of `musclesim export`).

use std::path::PathBuf;

use musclesim::export::export_spec;
use musclesim::import::{import, ImportOptions, Provenance, Selection};
use musclesim::report::output::write_file_set;
use musclesim::spec::{ModelSpec, Sources};
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{diagnostics, model_error, read_error};
use crate::kwargs::Kwargs;
use crate::load::{Files, Request};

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

/// `Model.export_osim(path=None)`: the `.osim` text `musclesim export` writes for the files and
/// options the model was loaded with (`osim`), the export's warnings (`warnings`, Diagnostic),
/// the notes on what is not carried (`notes`: subject rules, variants) and, with `path`, the
/// written file (`written`; the file-set rule in its folder, never over the model's inputs or a
/// file musclesim did not write).
pub fn export_osim<'py>(
    py: Python<'py>,
    files: &Files,
    request: &Request,
    path: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = request.options(py)?;
    let exported = py
        .detach(|| {
            let spec = ModelSpec::parse(files.urdf.clone(), files.muscles.clone())?;
            export_spec(&spec, &opts)
        })
        .map_err(|d| model_error(py, &d))?;
    let d = PyDict::new(py);
    d.set_item("osim", &exported.text)?;
    d.set_item("warnings", diagnostics(&exported.warnings))?;
    d.set_item("notes", &exported.notes)?;
    if let Some(path) = path {
        // As `musclesim export --out`: a UTF-8 name ending in `.osim`.
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .filter(|n| n.len() > ".osim".len() && n.ends_with(".osim"))
            .map(str::to_string)
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "path `{}` must name a file ending in `.osim`",
                    path.display()
                ))
            })?;
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let inputs = [
            PathBuf::from(&files.urdf.name),
            PathBuf::from(&files.muscles.name),
        ];
        let written = write_file_set(&dir, &[(name.as_str(), exported.text.as_bytes())], &inputs)
            .map_err(|e| PyOSError::new_err(e.to_string()))?;
        // Paths as str, as import_osim and scale give them.
        let written: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        d.set_item("written", written)?;
    }
    Ok(d)
}
