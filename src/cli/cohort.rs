//! `musclesim cohort STUDY.xml --out DIR [--shard I/N | --shard slurm] [--jobs N] [--quiet]`.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use musclesim::spec::Sources;
use musclesim::studies::shards::{self, ShardInfo};
use musclesim::studies::{cohort, cohort_report, StudyError, StudyModel};
use musclesim::study::shard::Shard;

use super::args::{set_jobs, CliError};

/// The arguments every study command takes.
#[derive(Args, Debug, Clone)]
pub struct StudyArgs {
    /// The study file (`schemas/study.xsd`).
    pub study: PathBuf,
    /// Output folder (created when needed; only musclesim's own files in it are replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// Run only part I of N (`0/4` .. `3/4`), or `slurm` for the part of this Slurm array task;
    /// the output is then a shard folder for `musclesim merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Worker threads (default: all cores; results are identical).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// No progress on stderr.
    #[arg(long, short)]
    pub quiet: bool,
}

impl StudyArgs {
    /// The shard, from `--shard` (the environment is read only for `--shard slurm`).
    pub fn shard(&self) -> Result<Option<Shard>, CliError> {
        let usage = |e: musclesim::study::ShardError| CliError::Usage(format!("--shard: {e}"));
        match self.shard.as_deref() {
            None => Ok(None),
            Some("slurm") => {
                let vars: BTreeMap<String, String> = std::env::vars()
                    .filter(|(k, _)| k.starts_with("SLURM_ARRAY_TASK_"))
                    .collect();
                Shard::from_slurm(&vars).map(Some).map_err(usage)
            }
            Some(t) => Shard::parse(t).map(Some).map_err(usage),
        }
    }

    /// Load the study, printing its warnings.
    pub fn load(&self, sources: &Sources) -> Result<StudyModel, CliError> {
        set_jobs(self.jobs)?;
        let (m, w) = StudyModel::load(sources, &self.study).map_err(from_study)?;
        eprint!("{w}");
        Ok(m)
    }
}

/// A study error with its exit code.
pub fn from_study(e: StudyError) -> CliError {
    match e {
        StudyError::Io(d) => CliError::Io(d.to_string()),
        StudyError::Invalid(d) => CliError::Invalid(d),
        StudyError::Failed(m) => CliError::Failed(m),
    }
}

/// Progress on stderr unless quiet: a bar with the elapsed time and an ETA when stderr is a
/// terminal (indicatif), else a line every tenth of the work; and a line when the run or the
/// shard is written, so a Slurm log has one line per completed shard.
pub struct Progress {
    total: u64,
    done: AtomicU64,
    start: Instant,
    quiet: bool,
    what: String,
    bar: Option<ProgressBar>,
}

impl Progress {
    pub fn new(total: u64, what: &str, quiet: bool) -> Progress {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            if let Ok(style) = ProgressStyle::with_template(
                "{bar:24} {pos}/{len} {msg} [{elapsed_precise}, about {eta} left]",
            ) {
                bar.set_style(style);
            }
            bar.set_message(what.to_string());
            bar
        });
        Progress {
            total,
            done: AtomicU64::new(0),
            start: Instant::now(),
            quiet,
            what: what.to_string(),
            bar,
        }
    }

    pub fn tick(&self) {
        if let Some(bar) = &self.bar {
            bar.inc(1);
            return;
        }
        let n = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let step = (self.total / 10).max(1);
        if self.quiet || (n % step != 0 && n != self.total) {
            return;
        }
        let t = self.start.elapsed().as_secs_f64();
        let eta = t / n as f64 * (self.total - n) as f64;
        eprintln!(
            "{n}/{} {} ({t:.1} s, about {eta:.0} s left)",
            self.total, self.what
        );
    }

    pub fn finish(&self, what: &str) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        if !self.quiet {
            eprintln!("{what} in {:.1} s", self.start.elapsed().as_secs_f64());
        }
    }
}

pub fn run(sources: &Sources, a: StudyArgs) -> Result<i32, CliError> {
    let shard = a.shard()?;
    let m = a.load(sources)?;
    let spec = cohort::spec(&m).map_err(from_study)?;
    let meta = cohort::meta(&m, spec);
    let part = shard.unwrap_or(Shard::WHOLE);
    let range = part.range(spec.subjects);
    cohort::check_draws(spec, range.clone()).map_err(from_study)?;
    let progress = Progress::new(range.end - range.start, "subjects", a.quiet);
    let rows = cohort::run_range(&m, spec, range, &|| progress.tick()).map_err(from_study)?;
    let header = cohort_report::header(&meta);
    let files = match shard {
        Some(s) => shards::shard_files(
            &ShardInfo {
                meta,
                shard: s.index(),
                count: s.count(),
            },
            &header,
            &rows,
        ),
        None => cohort_report::complete(&meta, &header, &rows).map_err(CliError::Failed)?,
    };
    shards::write(&a.out, &files, &m.inputs).map_err(CliError::Io)?;
    progress.finish(&match shard {
        Some(s) => format!(
            "shard {s} of the cohort: {} subjects written to {}",
            rows.len(),
            a.out.display()
        ),
        None => format!(
            "cohort of {} subjects written to {}",
            rows.len(),
            a.out.display()
        ),
    });
    Ok(0)
}
