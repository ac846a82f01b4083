//! `musclesim merge SHARD_DIR... --out DIR`: the complete outputs of a study from its shards.

use std::path::PathBuf;

use musclesim::studies::cohort_report;
use musclesim::studies::shards::{self, MergeError};

use super::args::CliError;

pub fn run(dirs: &[PathBuf], out: &std::path::Path) -> Result<i32, CliError> {
    // The merged folder is none of the shard folders (nor holds one).
    musclesim::report::output::check_not_input(out, dirs)
        .map_err(|e| CliError::Io(e.to_string()))?;
    let (meta, header, rows) = shards::read_shards(dirs).map_err(|e| match e {
        MergeError::Refused(m) => CliError::Failed(format!("merge refused:\n{m}")),
        MergeError::Io(m) => CliError::Io(m),
    })?;
    let files = match meta.kind.as_str() {
        "cohort" => cohort_report::complete(&meta, &header, &rows),
        other => Err(format!("shards of kind `{other}` cannot be merged")),
    }
    .map_err(CliError::Failed)?;
    shards::write(out, &files, dirs).map_err(CliError::Io)?;
    eprintln!(
        "merged {} shards ({} rows) into {}",
        dirs.len(),
        rows.len(),
        out.display()
    );
    Ok(0)
}
