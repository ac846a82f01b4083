//! `musclesim reproduce`: the paper's tables and figures on the embedded (or a given) model.

use std::path::PathBuf;
use std::time::Instant;

use musclesim::report::{self, output, tables};
use musclesim::reproduce::{self, ModelFiles, ReproduceError, ReproduceOptions, Reproduction};
use musclesim::spec::Sources;

use super::args::{set_jobs, CliError};

pub struct Options {
    pub model: Option<PathBuf>,
    pub out: PathBuf,
    pub json: bool,
    pub variant: Option<String>,
    pub no_choices: bool,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub jobs: Option<usize>,
    pub sets: Vec<String>,
    pub sets_after: Vec<String>,
    pub quiet: bool,
    pub tolerance_factor: Option<f64>,
    pub balance_inertia: bool,
}

pub fn run(sources: &Sources, o: Options) -> Result<i32, CliError> {
    let start = Instant::now();
    set_jobs(o.jobs)?;
    check_tolerances(&o)?;
    let files = match &o.model {
        None => ModelFiles::embedded(),
        Some(dir) => {
            ModelFiles::from_dir_with(sources, dir).map_err(|d| CliError::Io(d.to_string()))?
        }
    };
    // The output rule is checked before any work: a refused --out costs nothing.
    let inputs: Vec<PathBuf> = files
        .sources()
        .into_iter()
        .map(|s| PathBuf::from(s.path))
        .collect();
    if !o.json {
        output::check_results_target(&o.out, &inputs).map_err(|e| CliError::Io(e.to_string()))?;
    }
    let progress = !o.json && !o.quiet;
    if progress {
        eprintln!(
            "musclesim {}: {} on {} ...",
            tables::VERSION,
            if files.paper.is_some() {
                "reproducing the reference file"
            } else {
                "running every protocol (no reference file)"
            },
            o.model
                .as_ref()
                .map(|d| d.display().to_string())
                .unwrap_or_else(|| "the embedded model".into())
        );
    }
    let rep =
        reproduce::reproduce(&files, &reproduce_options(&o, &files)).map_err(|e| match e {
            ReproduceError::Load(d) => CliError::Invalid(d),
            other => CliError::Failed(other.to_string()),
        })?;
    let wall = start.elapsed().as_secs_f64();
    if o.json {
        let v = tables::reproduction_json(&rep, wall);
        println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        return Ok(0);
    }
    if progress {
        eprintln!(
            "simulated {} runs and {} steady states in {:.3} s; writing {} ...",
            rep.stats.simulations,
            rep.stats.steady_state_solves,
            wall,
            o.out.display()
        );
    }
    print!("{}", tables::terminal_tables(&rep));
    let files_written =
        report::write_results(&rep, &o.out, &inputs).map_err(|e| CliError::Io(e.to_string()))?;
    print_summary(&rep, &o, start, files_written.len());
    Ok(0)
}

/// `--rtol`, `--atol` and `--tolerance-factor` each in (0, 1) when given.
fn check_tolerances(o: &Options) -> Result<(), CliError> {
    for (name, v) in [
        ("--rtol", o.rtol),
        ("--atol", o.atol),
        ("--tolerance-factor", o.tolerance_factor),
    ] {
        if let Some(v) = v {
            if !(v > 0.0 && v < 1.0) {
                return Err(CliError::Usage(format!(
                    "{name} must be in (0, 1), found {v}"
                )));
            }
        }
    }
    Ok(())
}

/// What to reproduce: `--json` is the cells of one variant (the given or the default one),
/// without the modelling choices and the series behind the figures.
fn reproduce_options(o: &Options, files: &ModelFiles) -> ReproduceOptions {
    ReproduceOptions {
        only_variant: if o.json {
            o.variant.clone().or_else(|| default_variant(files))
        } else {
            o.variant.clone()
        },
        skip_choices: o.no_choices || o.json,
        rtol: o.rtol,
        atol: o.atol,
        parallel: o.jobs != Some(1),
        sets: o.sets.clone(),
        sets_after: o.sets_after.clone(),
        skip_series: o.json,
        tolerance_factor: o.tolerance_factor,
        balance_inertia: o.balance_inertia,
    }
}

/// The closing lines on stdout: the cells within tolerance, the report's place, the work done.
fn print_summary(rep: &Reproduction, o: &Options, start: Instant, files: usize) {
    let (w, n) = rep.within_count();
    if rep.reference {
        println!(
            "\n{w} of {n} scored cells within {} % / {} points of {} (variant `{}`); report: {}",
            rep.paper.tolerance_percent,
            rep.paper.tolerance_points,
            rep.paper.source.as_deref().unwrap_or("the paper"),
            rep.default_result().config.name,
            o.out.join("report.md").display()
        );
    } else {
        println!(
            "\nno reference file: every protocol run for {} group(s), nothing compared (variant `{}`); report: {}",
            rep.paper.group.len(),
            rep.default_result().config.name,
            o.out.join("report.md").display()
        );
    }
    let s = &rep.stats;
    println!(
        "wall time {:.3} s; {} simulations ({:.1} simulated s), {} steady-state solves, {} integrator steps, {} derivative evaluations; {} files",
        start.elapsed().as_secs_f64(),
        s.simulations,
        s.simulated_seconds,
        s.steady_state_solves,
        s.steps,
        s.evaluations,
        files
    );
}

fn default_variant(files: &ModelFiles) -> Option<String> {
    files.model_spec().ok().and_then(|s| {
        s.muscles
            .file
            .default_variant
            .as_ref()
            .map(|v| v.value.clone())
    })
}
