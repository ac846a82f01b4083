//! Command-line arguments (clap derive) and the dispatch to one file per subcommand.

mod args;
mod cohort;
mod dynamics;
mod export;
mod import;
mod inspect;
mod merge;
mod reproduce;
mod run;
mod scale;
mod sensitivity;
mod simulate;
mod validate;

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use musclesim::spec::Sources;

pub use args::CliError;

/// musclesim: Hill-type musculotendon simulation of Thelen (2003) on any URDF tree.
#[derive(Parser, Debug)]
#[command(name = "musclesim", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Which subject to build from the muscle file's subject rules.
#[derive(Args, Debug, Clone, Default)]
pub struct SubjectArgs {
    /// Age group, as the muscle file defines them (e.g. young, old).
    #[arg(long)]
    pub age: Option<String>,
    /// Sex, as the muscle file defines them (e.g. male, female).
    #[arg(long)]
    pub sex: Option<String>,
    /// Body height in m (default: the sex's height in the file).
    #[arg(long)]
    pub height: Option<f64>,
    /// Body mass in kg (default: scaled from the reference mass by height^3).
    #[arg(long)]
    pub mass: Option<f64>,
    /// Body height in m the model is written for (default: the muscle file's `<subjects
    /// reference_height>`): with --height, scales any model, also one without `<subjects>`.
    #[arg(long, value_name = "H0")]
    pub reference_height: Option<f64>,
}

/// Model variant and overrides.
#[derive(Args, Debug, Clone, Default)]
pub struct ModelArgs {
    /// A named variant of the muscle file (`none` = the file as written; default: the file's
    /// default variant).
    #[arg(long)]
    pub variant: Option<String>,
    /// Override a setting or parameter: `minimum_activation=0.01`, `vmax=9`,
    /// `soleus.f0=3000` (repeatable; applied to the file's values before the subject rules).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub sets: Vec<String>,
    /// Override a setting or parameter after the subject rules and height scaling (repeatable):
    /// `--age old --set-after tau_deact=0.05` is old with the young deactivation.
    #[arg(long = "set-after", value_name = "NAME=VALUE")]
    pub sets_after: Vec<String>,
    #[command(flatten)]
    pub urdf: UrdfArgs,
}

/// How the URDF is read.
#[derive(Args, Debug, Clone, Default)]
pub struct UrdfArgs {
    /// Project link inertias that are not physical beyond round-off (a negative principal
    /// moment, or one above the sum of the others) onto the nearest physical ones with the same
    /// principal axes, warning with the relative change, instead of refusing them.
    #[arg(long)]
    pub balance_inertia: bool,
    /// URDF `<mimic>` joints: `coupled` (default) follow the joint they name,
    /// q = multiplier q_leader + offset, and are not coordinates; `independent` makes each a
    /// coordinate of its own (the behaviour before couplings, with a warning).
    #[arg(long, value_enum, default_value_t = MimicArg::Coupled)]
    pub mimic: MimicArg,
}

/// `--mimic`.
#[derive(ValueEnum, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum MimicArg {
    #[default]
    Coupled,
    Independent,
}

impl From<MimicArg> for musclesim::compile::MimicPolicy {
    fn from(m: MimicArg) -> Self {
        match m {
            MimicArg::Coupled => musclesim::compile::MimicPolicy::Coupled,
            MimicArg::Independent => musclesim::compile::MimicPolicy::Independent,
        }
    }
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Check a URDF, a muscle file and optionally a protocol file; print every diagnostic
    /// as `file:line:column: code: message`.
    Validate(ValidateArgs),
    /// Regenerate the paper's tables and figures on the embedded model, side by side with the
    /// paper's values; with --model DIR, run every protocol of any model folder (compared with
    /// its reference file when it has one).
    Reproduce(ReproduceArgs),
    /// Run one or all protocols of a protocol file on one subject; write the time series and
    /// the outcome table.
    Run(RunArgs),
    /// Evaluate a URDF's dynamics at one state: link poses, inverse dynamics, gravity forces,
    /// forward dynamics and the mass matrix, by joint and link name.
    Dynamics(DynamicsArgs),
    /// A general forward simulation of a URDF (passive under gravity) or a URDF with muscles.
    Simulate(simulate::SimulateArgs),
    /// Print the model as a person wants to see it: the body tree (joints, axes, limits), each
    /// muscle's resolved parameters for the subject, and over a joint's range each muscle's
    /// musculotendon length, moment arm, fiber length at rest and at full activation and
    /// maximum isometric moment (table, `--csv`, `--svg`); `--compare` reports the largest
    /// difference from a reference moment-arm CSV per muscle.
    Inspect(inspect::InspectArgs),
    /// Sensitivity of the study's outcomes: attribution of a group difference to the other
    /// group's subject rules, local elasticities, Sobol indices (report.md, CSV, figures); with
    /// `--shard` run one part of the Sobol design, for `merge`.
    Sensitivity(cohort::StudyArgs),
    /// Draw a virtual cohort from a study file's distributions and run every subject; with
    /// `--shard` run one part of it, for `merge`.
    Cohort(cohort::StudyArgs),
    /// Merge the shard folders of one study into its complete outputs (byte-identical to a run
    /// without `--shard`); refuses missing, duplicate or foreign shards.
    Merge {
        /// The shard folders (`--shard I/N` outputs), in any order.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Write the URDF and the muscle file of one subject, every parameter resolved.
    ///
    /// Writes OUT/<URDF file name> and OUT/muscles.xml: segment lengths, joint origins,
    /// inertias, path points, fiber and tendon slack lengths, F0 and the age parameters of the
    /// subject. The written muscle file has no subject rules (loading it with subject options
    /// is an error) and simulates exactly like the subject built in memory. Protocols are not
    /// copied: a protocols.xml naming `muscles.xml` can be copied next to the written files.
    Scale(ScaleArgs),
    /// Convert an OpenSim 4 model (.osim) into a URDF, a muscle file and IMPORT.md (every
    /// source element: exact, approximated or dropped).
    Import(import::ImportArgs),
    /// Write one subject as an OpenSim 4 model (.osim): bodies, joints, couplings, gravity,
    /// Thelen2003Muscles with the resolved parameters, paths and wrap surfaces. Subject rules
    /// and variants are not carried; a setting Thelen2003Muscle cannot hold is refused
    /// (`not-representable`) or warned (`not-exported`).
    Export(export::ExportArgs),
}

/// The arguments of `musclesim validate`.
#[derive(Args, Debug)]
pub struct ValidateArgs {
    urdf: PathBuf,
    muscles: PathBuf,
    protocols: Option<PathBuf>,
    /// Print the diagnostics as JSON.
    #[arg(long)]
    json: bool,
    /// One line per diagnostic, without the source excerpt.
    #[arg(long)]
    short: bool,
    #[command(flatten)]
    subject: SubjectArgs,
    #[command(flatten)]
    model: ModelArgs,
}

/// The arguments of `musclesim reproduce`.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// Use the model folder on disk (muscles.xml and protocols.xml; paper.toml, the reference
    /// values, optional) instead of the embedded one.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Results folder (replaced whole).
    #[arg(long, default_value = "results", conflicts_with = "json")]
    out: PathBuf,
    /// Print the results as one JSON object and write no files (default variant only).
    #[arg(long)]
    json: bool,
    /// Reproduce only this variant (no comparison of variants or choices).
    #[arg(long)]
    variant: Option<String>,
    /// Skip the modelling-choices table.
    #[arg(long)]
    no_choices: bool,
    /// Override the protocol file's relative tolerance.
    #[arg(long)]
    rtol: Option<f64>,
    /// Override the protocol file's absolute tolerance.
    #[arg(long)]
    atol: Option<f64>,
    /// Worker threads (default: all cores; 1 = serial; results are identical).
    #[arg(long)]
    jobs: Option<usize>,
    /// Override a setting or parameter for every configuration (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    sets: Vec<String>,
    /// Override a setting or parameter after the subject rules (repeatable).
    #[arg(long = "set-after", value_name = "NAME=VALUE")]
    sets_after: Vec<String>,
    /// No progress messages.
    #[arg(long, short)]
    quiet: bool,
    /// Multiply every protocol's tolerances by this factor (0.1 = ten times tighter).
    #[arg(long, conflicts_with_all = ["rtol", "atol"])]
    tolerance_factor: Option<f64>,
    #[command(flatten)]
    urdf: UrdfArgs,
}

/// The arguments of `musclesim run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    protocols: PathBuf,
    /// Only this protocol.
    #[arg(long)]
    protocol: Option<String>,
    #[command(flatten)]
    subject: SubjectArgs,
    #[command(flatten)]
    model: ModelArgs,
    /// Output folder (replaced whole); without it the outcomes are printed only.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override the protocol file's relative tolerance.
    #[arg(long)]
    rtol: Option<f64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Print the outcomes as JSON.
    #[arg(long)]
    json: bool,
}

/// The arguments of `musclesim dynamics`.
#[derive(Args, Debug)]
pub struct DynamicsArgs {
    urdf: PathBuf,
    muscles: Option<PathBuf>,
    /// Joint positions, `joint=value,...` (rad or m; a `deg` suffix converts).
    #[arg(long, value_name = "LIST")]
    q: Option<String>,
    /// Joint velocities, `joint=value,...` (rad/s or m/s).
    #[arg(long, value_name = "LIST")]
    v: Option<String>,
    /// Joint accelerations for inverse dynamics, `joint=value,...`.
    #[arg(long, value_name = "LIST")]
    a: Option<String>,
    /// Joint forces for forward dynamics, `joint=value,...` (N m or N).
    #[arg(long, value_name = "LIST")]
    tau: Option<String>,
    /// Gravity `x,y,z` in m/s^2 (default: the muscle file's, else 0,0,-9.81).
    #[arg(long, allow_hyphen_values = true)]
    gravity: Option<String>,
    /// Print JSON (default: readable text).
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    subject: SubjectArgs,
    #[command(flatten)]
    urdf_args: UrdfArgs,
}

/// The arguments of `musclesim scale`.
#[derive(Args, Debug)]
pub struct ScaleArgs {
    /// The source URDF.
    urdf: PathBuf,
    /// The source muscle file (its subject rules, if any, pick the age group and sex).
    muscles: PathBuf,
    #[command(flatten)]
    subject: SubjectArgs,
    /// Apply this variant (`none` = the file as written) to the written values and keep no
    /// variants (default: keep every variant, re-expressed for this subject).
    #[arg(long)]
    variant: Option<String>,
    /// Override a setting or parameter in the written values: `minimum_activation=0.01`,
    /// `soleus.f0=3000` (repeatable; applied before the subject rules).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    sets: Vec<String>,
    /// Override a setting or parameter after the subject rules (repeatable).
    #[arg(long = "set-after", value_name = "NAME=VALUE")]
    sets_after: Vec<String>,
    /// Output folder (created if needed; other files in it are left alone).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    urdf_args: UrdfArgs,
}

/// Run a parsed command line.
pub fn run(cli: Cli) -> Result<i32, CliError> {
    run_with(cli, &Sources::new())
}

/// Run a parsed command line, reading every input file through `sources`.
pub fn run_with(cli: Cli, sources: &Sources) -> Result<i32, CliError> {
    match cli.command {
        Command::Validate(a) => validate::run(
            sources,
            &validate::Options {
                urdf: &a.urdf,
                muscles: &a.muscles,
                protocols: a.protocols.as_deref(),
                json: a.json,
                short: a.short,
                subject: &a.subject,
                model: &a.model,
            },
        ),
        Command::Reproduce(a) => reproduce::run(sources, a.into()),
        Command::Run(a) => run::run(sources, a.into()),
        Command::Dynamics(a) => dynamics::run(sources, a.into()),
        Command::Simulate(a) => simulate::run(sources, a),
        Command::Inspect(a) => inspect::run(sources, a),
        Command::Cohort(a) => cohort::run(sources, a),
        Command::Sensitivity(a) => sensitivity::run(sources, a),
        Command::Merge { shards, out } => merge::run(&shards, &out),
        Command::Scale(a) => scale::run(sources, a.into()),
        Command::Import(a) => import::run(sources, a),
        Command::Export(a) => export::run(sources, a),
    }
}

impl From<ReproduceArgs> for reproduce::Options {
    fn from(a: ReproduceArgs) -> Self {
        reproduce::Options {
            model: a.model,
            out: a.out,
            json: a.json,
            variant: a.variant,
            no_choices: a.no_choices,
            rtol: a.rtol,
            atol: a.atol,
            jobs: a.jobs,
            sets: a.sets,
            sets_after: a.sets_after,
            quiet: a.quiet,
            tolerance_factor: a.tolerance_factor,
            balance_inertia: a.urdf.balance_inertia,
        }
    }
}

impl From<DynamicsArgs> for dynamics::Options {
    fn from(a: DynamicsArgs) -> Self {
        dynamics::Options {
            urdf: a.urdf,
            muscles: a.muscles,
            q: a.q,
            v: a.v,
            a: a.a,
            tau: a.tau,
            gravity: a.gravity,
            json: a.json,
            subject: a.subject,
            balance_inertia: a.urdf_args.balance_inertia,
            mimic: a.urdf_args.mimic.into(),
        }
    }
}

impl From<ScaleArgs> for scale::Options {
    fn from(a: ScaleArgs) -> Self {
        scale::Options {
            urdf: a.urdf,
            muscles: a.muscles,
            subject: a.subject,
            variant: a.variant,
            sets: a.sets,
            sets_after: a.sets_after,
            out: a.out,
            balance_inertia: a.urdf_args.balance_inertia,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    const URDF: &str = "models/thelen2003/ankle.urdf";
    const MUSCLES: &str = "models/thelen2003/muscles.xml";
    const PROTOCOLS: &str = "models/thelen2003/protocols.xml";

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("musclesim-reads-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Run one command line through a fresh `Sources`; its exit code and the reads it made.
    fn reads_of(args: &[&str]) -> (i32, BTreeMap<PathBuf, usize>) {
        let cli =
            Cli::try_parse_from(std::iter::once("musclesim").chain(args.iter().copied())).unwrap();
        let sources = Sources::new();
        let code = run_with(cli, &sources).unwrap();
        (code, sources.reads())
    }

    /// Every file read once, and exactly the files `expected`.
    fn assert_once(args: &[&str], expected: &[&str]) {
        let (code, reads) = reads_of(args);
        assert_eq!(code, 0, "{args:?}");
        let want: BTreeMap<PathBuf, usize> =
            expected.iter().map(|p| (PathBuf::from(p), 1)).collect();
        assert_eq!(reads, want, "{args:?}");
    }

    /// Issue 12 item 3: the muscle file was read and parsed 2-4 times per command (to find the
    /// URDF, to compile, again for `validate`'s spans, per job in `reproduce`). Every command
    /// now reads each of its files once, through one `Sources`.
    #[test]
    fn every_command_reads_each_file_once() {
        assert_once(&["validate", URDF, MUSCLES], &[URDF, MUSCLES]);
        assert_once(
            &["validate", URDF, MUSCLES, PROTOCOLS, "--short"],
            &[URDF, MUSCLES, PROTOCOLS],
        );
        assert_once(&["inspect", URDF, MUSCLES], &[URDF, MUSCLES]);
        let reference = "tests/data/delp1990/delp1990_ankle_moment_arms.csv";
        assert_once(
            &[
                "inspect",
                URDF,
                MUSCLES,
                "--compare",
                reference,
                "--map",
                "dorsiflexors=tib_ant_r,soleus=soleus_r,gastrocnemius=med_gas_r,other_plantarflexors=tib_post_r",
            ],
            &[URDF, MUSCLES, reference],
        );
        // `run` finds the muscle file next to the protocol file, and the URDF the muscle file
        // names next to it.
        assert_once(
            &[
                "run",
                PROTOCOLS,
                "--protocol",
                "twitch",
                "--jobs",
                "1",
                "--json",
            ],
            &[PROTOCOLS, MUSCLES, URDF],
        );
        let out = tmp("simulate").join("run.csv");
        assert_once(
            &[
                "simulate",
                URDF,
                MUSCLES,
                "--t-end",
                "0.05",
                "--out",
                out.to_str().unwrap(),
            ],
            &[URDF, MUSCLES],
        );
        assert_once(&["dynamics", URDF, "--json"], &[URDF]);
        assert_once(&["dynamics", URDF, MUSCLES, "--json"], &[URDF, MUSCLES]);
        let out = tmp("scale").join("old");
        assert_once(
            &[
                "scale",
                URDF,
                MUSCLES,
                "--age",
                "old",
                "--sex",
                "male",
                "--out",
                out.to_str().unwrap(),
            ],
            &[URDF, MUSCLES],
        );
    }

    /// `reproduce --model DIR` reads the model folder's four files once; its jobs (one per
    /// variant and group) compile the one parse.
    #[test]
    fn reproduce_reads_each_file_once() {
        assert_once(
            &[
                "reproduce",
                "--model",
                "models/thelen2003",
                "--json",
                "--variant",
                "literal",
                "--no-choices",
                "--jobs",
                "1",
            ],
            &[
                "models/thelen2003/ankle.urdf",
                "models/thelen2003/muscles.xml",
                "models/thelen2003/paper.toml",
                "models/thelen2003/protocols.xml",
            ],
        );
    }
}
