//! `musclesim run PROTOCOLS`: one or all protocols on one subject.

use std::path::{Path, PathBuf};

use musclesim::compile;
use musclesim::protocol::{self, RunOptions};
use musclesim::report::output::{self, FolderWriter};
use musclesim::report::{csv as rcsv, tables, timeseries};
use musclesim::spec::{protocols, Sources};

use super::args::{load_model, load_options, set_jobs, CliError};
use super::{ModelArgs, SubjectArgs};

#[allow(clippy::too_many_arguments)]
pub fn run(
    sources: &Sources,
    protocols_path: &Path,
    only: Option<String>,
    subject: &SubjectArgs,
    margs: &ModelArgs,
    out: Option<&Path>,
    rtol: Option<f64>,
    jobs: Option<usize>,
    json: bool,
) -> Result<i32, CliError> {
    set_jobs(jobs)?;
    let text = sources
        .read(protocols_path)
        .map_err(CliError::from_read)?
        .text;
    let name = protocols_path.display().to_string();
    let (pf, warnings) = protocols::parse(&name, &text).map_err(CliError::Invalid)?;
    for w in warnings.iter() {
        eprintln!("{w}");
    }
    let muscles = protocols_path
        .parent()
        .unwrap_or(Path::new("."))
        .join(&pf.muscles.value);
    let opts = load_options(subject, margs)?;
    let model = load_model(sources, &muscles, None, &opts)?;
    let mut inputs = vec![protocols_path.to_path_buf()];
    inputs.extend(model.sources.iter().map(|s| PathBuf::from(&s.path)));
    if let Some(dir) = out {
        // The output rule is checked before any work: a refused --out costs nothing.
        output::check_results_target(dir, &inputs).map_err(|e| CliError::Io(e.to_string()))?;
    }
    let (study, w) = protocol::prepare(&model, &pf).map_err(CliError::Invalid)?;
    for x in w.iter() {
        eprintln!("{x}");
    }
    if let Some(p) = &only {
        if !pf.protocols.iter().any(|x| &x.name.value == p) {
            let names: Vec<&str> = pf.protocols.iter().map(|x| x.name.value.as_str()).collect();
            return Err(CliError::Usage(format!(
                "--protocol: `{name}` has no protocol `{p}`; it has {}",
                names.join(", ")
            )));
        }
    }
    if let Some(r) = rtol {
        if !(r > 0.0 && r < 1.0) {
            return Err(CliError::Usage(format!(
                "--rtol must be in (0, 1), found {r}"
            )));
        }
    }
    let ropts = RunOptions {
        protocol: only,
        rtol,
        parallel: jobs != Some(1),
        ..Default::default()
    };
    let outcome =
        protocol::run_study(&model, &study, &ropts).map_err(|e| CliError::Failed(e.to_string()))?;
    let mut header = vec![format!("musclesim {}", tables::VERSION)];
    for s in &model.sources {
        header.push(format!("input {} {} sha256 {}", s.role, s.path, s.sha256));
    }
    header.push(format!(
        "input protocols {name} sha256 {}",
        compile::sha256_hex(&text)
    ));
    header.push(format!("subject {}", model.subject.label()));
    header.push(format!(
        "variant {}",
        model.variant.as_deref().unwrap_or("none")
    ));
    let integ = &study.integrator;
    header.push(format!(
        "integrator {:?} rtol {:e} atol {:e}",
        integ.method,
        rtol.unwrap_or(integ.rtol),
        integ.atol
    ));
    // Protocols with their own settings (only the ones this run includes).
    for p in pf
        .protocols
        .iter()
        .filter(|p| ropts.protocol.as_ref().is_none_or(|n| n == &p.name.value))
    {
        if let Some(i) = &p.integrator {
            header.push(format!(
                "integrator of protocol {}: {:?} rtol {:e} atol {:e}",
                p.name.value,
                i.method,
                rtol.unwrap_or(i.rtol),
                i.atol
            ));
        }
    }
    let mut csv = String::new();
    for h in &header {
        csv.push_str(&format!("# {}\n", rcsv::comment(h)));
    }
    csv.push_str(
        "# values in SI units: s, N m, W, rad (keys ending _deg: degrees)\nmeasure,value\n",
    );
    for (k, v) in &outcome.values {
        csv.push_str(&format!("{},{v:?}\n", rcsv::field(k.as_str())));
    }
    if json {
        let v = serde_json::json!({
            "subject": model.subject,
            "variant": model.variant,
            "values": outcome.values,
            "run": outcome.stats,
        });
        println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        println!("{} ({}):", name, model.subject.label());
        for (k, v) in &outcome.values {
            println!("  {k:<55} {v:.6}");
        }
        let s = outcome.stats;
        println!(
            "{} simulations, {} steady-state solves, {} steps, {} derivative evaluations",
            s.simulations, s.steady_state_solves, s.steps, s.evaluations
        );
    }
    if let Some(dir) = out {
        let mut w =
            FolderWriter::with_inputs(dir, &inputs).map_err(|e| CliError::Io(e.to_string()))?;
        let io = |e: musclesim::report::output::OutputError| CliError::Io(e.to_string());
        w.write("outcomes.csv", csv.as_bytes()).map_err(io)?;
        for (key, s) in &outcome.series {
            let text = timeseries::series_csv(&header, key.as_str(), s);
            w.write(&format!("series/{key}.csv"), text.as_bytes())
                .map_err(io)?;
        }
        let n = w.files_written();
        w.commit().map_err(io)?;
        eprintln!("wrote {n} files to {}", dir.display());
    }
    Ok(0)
}
