//! `musclesim run PROTOCOLS`: one or all protocols on one subject.

use std::path::{Path, PathBuf};

use musclesim::compile;
use musclesim::model::Model;
use musclesim::protocol::{self, Outcome, RunOptions, Study};
use musclesim::report::output::{self, FolderWriter, OutputError};
use musclesim::report::{csv as rcsv, tables, timeseries};
use musclesim::spec::protocols::ProtocolFile;
use musclesim::spec::{protocols, Sources};

use super::args::{load_model, load_options, set_jobs, CliError};
use super::{ModelArgs, RunArgs, SubjectArgs};

/// What `musclesim run` was asked.
pub struct Options {
    /// The protocol file.
    pub protocols: PathBuf,
    /// Only the protocol of this name.
    pub only: Option<String>,
    pub subject: SubjectArgs,
    pub model: ModelArgs,
    /// Output folder (replaced whole), when given; without it the outcomes are printed only.
    pub out: Option<PathBuf>,
    /// Overrides the protocol file's relative tolerance.
    pub rtol: Option<f64>,
    /// Worker threads (default: all cores).
    pub jobs: Option<usize>,
    /// Print the outcomes as JSON.
    pub json: bool,
}

impl From<RunArgs> for Options {
    fn from(a: RunArgs) -> Self {
        Options {
            protocols: a.protocols,
            only: a.protocol,
            subject: a.subject,
            model: a.model,
            out: a.out,
            rtol: a.rtol,
            jobs: a.jobs,
            json: a.json,
        }
    }
}

/// The protocol file as read: its name as given, its text (hashed into the provenance) and
/// its parse.
struct ProtocolInput {
    name: String,
    text: String,
    file: ProtocolFile,
}

pub fn run(sources: &Sources, o: Options) -> Result<i32, CliError> {
    set_jobs(o.jobs)?;
    let input = read_protocols(sources, &o.protocols)?;
    let muscles = o
        .protocols
        .parent()
        .unwrap_or(Path::new("."))
        .join(&input.file.muscles.value);
    let model = load_model(
        sources,
        &muscles,
        None,
        &load_options(&o.subject, &o.model)?,
    )?;
    let mut inputs = vec![o.protocols.clone()];
    inputs.extend(model.sources.iter().map(|s| PathBuf::from(&s.path)));
    if let Some(dir) = &o.out {
        // The output rule is checked before any work: a refused --out costs nothing.
        output::check_results_target(dir, &inputs).map_err(|e| CliError::Io(e.to_string()))?;
    }
    let (study, w) = protocol::prepare(&model, &input.file).map_err(CliError::Invalid)?;
    for x in w.iter() {
        eprintln!("{x}");
    }
    let ropts = run_options(&o, &input)?;
    let outcome =
        protocol::run_study(&model, &study, &ropts).map_err(|e| CliError::Failed(e.to_string()))?;
    let header = provenance(&model, &input, &study, &ropts);
    print_outcome(&input.name, &model, &study, &outcome, o.json);
    if let Some(dir) = &o.out {
        write_outcome(dir, &inputs, &header, &outcome)?;
    }
    Ok(0)
}

/// Read and parse the protocol file; its warnings go to stderr.
fn read_protocols(sources: &Sources, path: &Path) -> Result<ProtocolInput, CliError> {
    let text = sources.read(path).map_err(CliError::from_read)?.text;
    let name = path.display().to_string();
    let (file, warnings) = protocols::parse(&name, &text).map_err(CliError::Invalid)?;
    for w in warnings.iter() {
        eprintln!("{w}");
    }
    Ok(ProtocolInput { name, text, file })
}

/// The run's options from the command line: `--protocol` must name a protocol of the file
/// and `--rtol` lie in (0, 1).
fn run_options(o: &Options, input: &ProtocolInput) -> Result<RunOptions, CliError> {
    let pf = &input.file;
    if let Some(p) = &o.only {
        if !pf.protocols.iter().any(|x| &x.name().value == p) {
            let names: Vec<&str> = pf
                .protocols
                .iter()
                .map(|x| x.name().value.as_str())
                .collect();
            return Err(CliError::Usage(format!(
                "--protocol: `{}` has no protocol `{p}`; it has {}",
                input.name,
                names.join(", ")
            )));
        }
    }
    if let Some(r) = o.rtol {
        if !(r > 0.0 && r < 1.0) {
            return Err(CliError::Usage(format!(
                "--rtol must be in (0, 1), found {r}"
            )));
        }
    }
    Ok(RunOptions {
        protocol: o.only.clone(),
        rtol: o.rtol,
        parallel: o.jobs != Some(1),
        ..Default::default()
    })
}

/// The provenance lines of every output: version, inputs with their hashes, subject, variant
/// and the integrator settings in force (the file's, then those of each protocol of the run
/// that gives its own).
fn provenance(
    model: &Model,
    input: &ProtocolInput,
    study: &Study,
    ropts: &RunOptions,
) -> Vec<String> {
    let rtol = ropts.rtol;
    let mut header = vec![format!("musclesim {}", tables::VERSION)];
    for s in &model.sources {
        header.push(format!("input {} {} sha256 {}", s.role, s.path, s.sha256));
    }
    header.push(format!(
        "input protocols {} sha256 {}",
        input.name,
        compile::sha256_hex(&input.text)
    ));
    header.push(format!("subject {}", model.subject.label()));
    header.push(format!(
        "variant {}",
        model.variant.as_deref().unwrap_or("none")
    ));
    header.push(model.gravity_text());
    header.push(model.defaults_text(&study.at_default(model), "neither held nor tested"));
    let integ = &study.integrator;
    header.push(format!(
        "integrator {:?} rtol {:e} atol {:e}",
        integ.method,
        rtol.unwrap_or(integ.rtol),
        integ.atol
    ));
    let included =
        |p: &&protocols::ProtocolSpec| ropts.protocol.as_ref().is_none_or(|n| n == &p.name().value);
    for p in input.file.protocols.iter().filter(included) {
        if let Some(i) = p.common().integrator.as_ref() {
            header.push(format!(
                "integrator of protocol {}: {:?} rtol {:e} atol {:e}",
                p.name().value,
                i.method,
                rtol.unwrap_or(i.rtol),
                i.atol
            ));
        }
    }
    header
}

/// `outcomes.csv`: the provenance as comments, then one `measure,value` row per outcome.
fn outcomes_csv(header: &[String], outcome: &Outcome) -> String {
    let mut csv = String::new();
    for h in header {
        csv.push_str(&format!("# {}\n", rcsv::comment(h)));
    }
    csv.push_str(
        "# values in SI units: s, N m, W, rad (keys ending _deg: degrees)\nmeasure,value\n",
    );
    for (k, v) in &outcome.values {
        csv.push_str(&format!("{},{v:?}\n", rcsv::field(k.as_str())));
    }
    csv
}

/// The outcomes on stdout, as JSON or as a table.
fn print_outcome(name: &str, model: &Model, study: &Study, outcome: &Outcome, json: bool) {
    let at_default = study.at_default(model);
    if json {
        let q = model.default_q();
        let defaults: serde_json::Map<String, serde_json::Value> = at_default
            .iter()
            .map(|&c| (model.coordinates[c].name.clone(), q[c].into()))
            .collect();
        let g = model.gravity;
        let v = serde_json::json!({
            "subject": model.subject,
            "variant": model.variant,
            "gravity": [g.x, g.y, g.z],
            "coordinates_at_default": defaults,
            "values": outcome.values,
            "run": outcome.stats,
        });
        println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        return;
    }
    println!("{} ({}):", name, model.subject.label());
    println!("  {}", model.gravity_text());
    println!(
        "  {}",
        model.defaults_text(&at_default, "neither held nor tested")
    );
    for (k, v) in &outcome.values {
        println!("  {k:<55} {v:.6}");
    }
    let s = outcome.stats;
    println!(
        "{} simulations, {} steady-state solves, {} steps, {} derivative evaluations",
        s.simulations, s.steady_state_solves, s.steps, s.evaluations
    );
}

/// `outcomes.csv` and every series into the folder `dir`, replaced whole.
fn write_outcome(
    dir: &Path,
    inputs: &[PathBuf],
    header: &[String],
    outcome: &Outcome,
) -> Result<(), CliError> {
    let io = |e: OutputError| CliError::Io(e.to_string());
    let mut w = FolderWriter::with_inputs(dir, inputs).map_err(io)?;
    w.write("outcomes.csv", outcomes_csv(header, outcome).as_bytes())
        .map_err(io)?;
    for (key, s) in &outcome.series {
        let text = timeseries::series_csv(header, key.as_str(), s);
        w.write(&format!("series/{key}.csv"), text.as_bytes())
            .map_err(io)?;
    }
    let n = w.files_written();
    w.commit().map_err(io)?;
    eprintln!("wrote {n} files to {}", dir.display());
    Ok(())
}
