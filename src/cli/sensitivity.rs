//! `musclesim sensitivity STUDY.xml --out DIR [--shard I/N | --shard slurm] [--jobs N] [--quiet]`.

use musclesim::spec::Sources;
use musclesim::studies::shards::{self, Column, ShardInfo};
use musclesim::studies::{sensitivity, sensitivity_report};
use musclesim::study::shard::Shard;

use super::args::CliError;
use super::cohort::{from_study, Progress, StudyArgs};

pub fn run(sources: &Sources, a: StudyArgs) -> Result<i32, CliError> {
    let shard = a.shard()?;
    let m = a.load(sources)?;
    let meta = sensitivity::meta(&m);
    let part = shard.unwrap_or(Shard::WHOLE);
    // The attribution and the elasticities are shard 0's work; the Sobol rows are split.
    let first = part.index() == 0;
    let attribution = if first {
        sensitivity::attribution_csv(&m).map_err(from_study)?
    } else {
        None
    };
    let elasticity = if first {
        sensitivity::elasticity_csv(&m).map_err(from_study)?
    } else {
        None
    };
    let range = part.range(meta.tasks);
    let progress = Progress::new(range.end - range.start, "Sobol design rows", a.quiet);
    let rows = match &m.study.sobol {
        Some(s) => {
            sensitivity::sobol_rows(&m, s, range, &|| progress.tick()).map_err(from_study)?
        }
        None => Vec::new(),
    };
    let mut header = vec!["row".to_string()];
    header.extend(meta.outcomes.iter().map(Column::header));
    let header = musclesim::report::csv::record(header.iter().map(String::as_str));
    let files = match shard {
        Some(s) => {
            let mut f = shards::shard_files(
                &ShardInfo {
                    meta,
                    shard: s.index(),
                    count: s.count(),
                },
                &header,
                &rows,
            );
            for (name, t) in [
                ("attribution.csv", &attribution),
                ("elasticity.csv", &elasticity),
            ] {
                if let Some(t) = t {
                    f.push((name.to_string(), t.clone().into_bytes()));
                }
            }
            f
        }
        None => sensitivity_report::complete(
            &meta,
            &sensitivity_report::Tables {
                attribution: attribution.as_deref(),
                elasticity: elasticity.as_deref(),
                sobol_header: &header,
                sobol_rows: &rows,
            },
        )
        .map_err(CliError::Failed)?,
    };
    shards::write(&a.out, &files, &m.inputs).map_err(CliError::Io)?;
    progress.finish(&format!("sensitivity study written to {}", a.out.display()));
    Ok(0)
}
