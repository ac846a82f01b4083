//! `musclesim export URDF MUSCLES --out MODEL.osim [subject flags] [--variant V] [--set ...]
//! [--set-after ...]`: one subject as an OpenSim 4 model file.

use std::path::{Path, PathBuf};

use clap::Args;
use musclesim::export::export_spec;
use musclesim::report::output::write_file_set;
use musclesim::spec::{ModelSpec, Sources};

use super::args::{load_options, CliError};
use super::{ModelArgs, SubjectArgs};

/// The arguments of `musclesim export`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    /// The URDF.
    pub urdf: PathBuf,
    /// The muscle file.
    pub muscles: PathBuf,
    /// The `.osim` to write (the file-set rule in its folder: never over a file musclesim did
    /// not write; recorded in the folder's `.musclesim-files`).
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub subject: SubjectArgs,
    #[command(flatten)]
    pub model: ModelArgs,
}

pub fn run(sources: &Sources, a: ExportArgs) -> Result<i32, CliError> {
    let opts = load_options(&a.subject, &a.model)?;
    // A UTF-8 name ending in `.osim`: the file-set rule then cannot confuse it with the
    // folder's manifest or with what `import` or `scale` wrote there (a URDF, muscles.xml,
    // IMPORT.md), and the name written is the name asked for.
    let name = a
        .out
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|n| n.len() > ".osim".len() && n.ends_with(".osim"))
        .map(str::to_string)
        .ok_or_else(|| {
            CliError::Usage(format!(
                "--out `{}` must name a file ending in `.osim` (UTF-8)",
                a.out.display()
            ))
        })?;
    let dir = match a.out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => Path::new(".").to_path_buf(),
    };
    let spec = ModelSpec::read(sources, &a.muscles, Some(&a.urdf))?;
    let exported = export_spec(&spec, &opts).map_err(CliError::Invalid)?;
    eprint!("{}", exported.warnings);
    let written = write_file_set(
        &dir,
        &[(name.as_str(), exported.text.as_bytes())],
        &[a.urdf.clone(), a.muscles.clone()],
    )
    .map_err(|e| CliError::Io(e.to_string()))?;
    for p in &written {
        println!("wrote {}", p.display());
    }
    for n in &exported.notes {
        eprintln!("note: {n}");
    }
    Ok(0)
}
