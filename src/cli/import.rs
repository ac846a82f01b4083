//! `musclesim import MODEL.osim --out DIR [--muscles A,B] [--side r|l] [--lock COORD=VALUE]...
//! [--weld-base] [--check] [--json]`: an OpenSim 4 model to a URDF, a muscle file and IMPORT.md.

use std::path::PathBuf;

use clap::Args;
use musclesim::import::{import, ImportOptions, Provenance, Selection};
use musclesim::report::output::write_file_set;
use musclesim::spec::Sources;

use super::args::CliError;

/// The arguments of `musclesim import`.
#[derive(Args, Debug)]
pub struct ImportArgs {
    /// The OpenSim 4 model (`.osim`).
    pub model: PathBuf,
    /// Output folder: <model name>.urdf, muscles.xml and IMPORT.md (the file-set rule: never
    /// deletes, never overwrites a file musclesim did not write). Not needed with --check.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Keep only these muscles (comma-separated), with the bodies they need.
    #[arg(long, value_delimiter = ',', conflicts_with = "side")]
    pub muscles: Vec<String>,
    /// Keep the muscles whose names end in `_r` (r) or `_l` (l).
    #[arg(long, value_parser = ["r", "l"])]
    pub side: Option<String>,
    /// Hold a coordinate at a value, `coord=value` (rad or m; `deg` suffix converts);
    /// repeatable and comma lists, as `simulate --lock`.
    #[arg(long, value_name = "COORD=VALUE", allow_hyphen_values = true)]
    pub lock: Vec<String>,
    /// Fix a floating base (a joint from the ground that translates) at its coordinates'
    /// default values.
    #[arg(long)]
    pub weld_base: bool,
    /// Print the report and write nothing.
    #[arg(long)]
    pub check: bool,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(sources: &Sources, a: ImportArgs) -> Result<i32, CliError> {
    let out = match (&a.out, a.check) {
        (Some(o), _) => Some(o.clone()),
        (None, true) => None,
        (None, false) => {
            return Err(CliError::Usage(
                "import needs --out DIR (or --check)".into(),
            ))
        }
    };
    let mut locks = Vec::new();
    for item in &a.lock {
        for (c, v) in
            musclesim::values::parse_assignments(item, "--lock").map_err(CliError::Usage)?
        {
            if locks.iter().any(|(x, _): &(String, f64)| x == c) {
                return Err(CliError::Usage(format!(
                    "--lock: coordinate `{c}` is given twice"
                )));
            }
            locks.push((c.to_string(), v));
        }
    }
    let selection = match (&a.side, a.muscles.is_empty()) {
        (Some(s), _) => Selection::Side(if s == "l" { 'l' } else { 'r' }),
        (None, false) => Selection::Named(a.muscles.clone()),
        (None, true) => Selection::All,
    };
    let src = sources.read(&a.model).map_err(CliError::from_read)?;
    let osim = musclesim::osim::parse(&src.name, &src.text).map_err(CliError::Invalid)?;
    let file_name = a
        .model
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let options = ImportOptions {
        selection,
        locks,
        weld_base: a.weld_base,
        provenance: Provenance {
            file_name,
            sha256: musclesim::compile::sha256_hex(&src.text),
            musclesim_version: env!("CARGO_PKG_VERSION").to_string(),
        },
    };
    let imported = import(&osim, &options).map_err(CliError::Invalid)?;
    if a.json {
        let text = serde_json::to_string_pretty(&imported.rows)
            .map_err(|e| CliError::Io(e.to_string()))?;
        println!("{text}");
    } else if a.check {
        print!("{}", imported.markdown);
    }
    let Some(dir) = out.filter(|_| !a.check) else {
        return Ok(0);
    };
    let written = write_file_set(
        &dir,
        &[
            (imported.urdf_name.as_str(), imported.urdf.as_bytes()),
            ("muscles.xml", imported.muscles.as_bytes()),
            ("IMPORT.md", imported.markdown.as_bytes()),
        ],
        std::slice::from_ref(&a.model),
    )
    .map_err(|e| CliError::Io(e.to_string()))?;
    if !a.json {
        for p in &written {
            println!("wrote {}", p.display());
        }
    }
    Ok(0)
}
