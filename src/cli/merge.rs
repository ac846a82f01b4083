//! `musclesim merge SHARD_DIR... --out DIR`: the complete outputs of a study from its shards.

use std::path::{Path, PathBuf};

use musclesim::studies::shards::{self, MergeError};
use musclesim::studies::{cohort_report, sensitivity_report};

use super::args::CliError;

pub fn run(dirs: &[PathBuf], out: &Path) -> Result<i32, CliError> {
    // The merged folder is none of the shard folders (nor holds one).
    musclesim::report::output::check_not_input(out, dirs)
        .map_err(|e| CliError::Io(e.to_string()))?;
    let m = shards::read_shards(dirs).map_err(|e| match e {
        MergeError::Refused(m) => CliError::Failed(format!("merge refused:\n{m}")),
        MergeError::Io(m) => CliError::Io(m),
    })?;
    let files = match m.meta.kind.as_str() {
        "cohort" => cohort_report::complete(&m.meta, &m.header, &m.rows),
        _ => {
            // Shard 0 holds the attribution and the elasticities.
            let read = |name: &str| std::fs::read_to_string(m.first.join(name)).ok();
            let (a, e) = (read("attribution.csv"), read("elasticity.csv"));
            let tables = sensitivity_report::Tables {
                attribution: a.as_deref(),
                elasticity: e.as_deref(),
                sobol_header: &m.header,
                sobol_rows: &m.rows,
            };
            sensitivity_report::complete(&m.meta, &tables)
        }
    }
    .map_err(CliError::Failed)?;
    shards::write(out, &files, dirs).map_err(CliError::Io)?;
    eprintln!(
        "merged {} shards ({} rows) into {}",
        dirs.len(),
        m.rows.len(),
        out.display()
    );
    Ok(0)
}
