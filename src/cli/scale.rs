//! `musclesim scale URDF MUSCLES [--age A] [--sex S] [--height H [--reference-height H0]]
//! [--mass M] --out DIR`: write the URDF and the muscle file of one subject with every parameter
//! resolved.

use std::path::PathBuf;

use musclesim::report::output::write_file_set;
use musclesim::scale::{missing_subject, scale_spec};
use musclesim::spec::{ModelSpec, Sources};
use musclesim::subject::SubjectRequest;

use super::args::{load_options, CliError};
use super::{ModelArgs, SubjectArgs, UrdfArgs};

/// The name of the written muscle file inside the output folder.
pub const MUSCLES_FILE: &str = "muscles.xml";

pub struct Options {
    pub urdf: PathBuf,
    pub muscles: PathBuf,
    pub subject: SubjectArgs,
    pub variant: Option<String>,
    pub sets: Vec<String>,
    pub sets_after: Vec<String>,
    pub out: PathBuf,
    pub balance_inertia: bool,
}

pub fn run(sources: &Sources, o: Options) -> Result<i32, CliError> {
    let opts = load_options(
        &o.subject,
        &ModelArgs {
            variant: o.variant.clone(),
            sets: o.sets.clone(),
            sets_after: o.sets_after.clone(),
            urdf: UrdfArgs {
                balance_inertia: o.balance_inertia,
                ..Default::default()
            },
        },
    )?;
    let urdf_name = o
        .urdf
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .filter(|n| !n.is_empty())
        .ok_or_else(|| CliError::Usage(format!("`{}` does not name a file", o.urdf.display())))?;
    if urdf_name == MUSCLES_FILE {
        return Err(CliError::Usage(format!(
            "the URDF is called `{MUSCLES_FILE}`, the name of the written muscle file: rename it"
        )));
    }
    // Each file read and parsed once; every compilation of the sources takes this parse.
    let spec = ModelSpec::read(sources, &o.muscles, Some(&o.urdf))?;
    needs_subject(&spec, &o.subject)?;
    let files = scale_spec(&spec, &opts, &urdf_name).map_err(CliError::Invalid)?;

    let inputs = [o.urdf.clone(), o.muscles.clone()];
    let io = |e: musclesim::report::output::OutputError| CliError::Io(e.to_string());
    let written = write_file_set(
        &o.out,
        &[
            (urdf_name.as_str(), files.urdf_text.as_bytes()),
            (MUSCLES_FILE, files.muscles_text.as_bytes()),
        ],
        &inputs,
    )
    .map_err(io)?;
    let (urdf_out, muscles_out) = (&written[0], &written[1]);
    println!(
        "wrote {} and {} ({})",
        urdf_out.display(),
        muscles_out.display(),
        files.subject.label()
    );
    if files.variants.is_empty() {
        println!(
            "variants: {}",
            match &o.variant {
                Some(v) => format!("`{v}` applied, none kept"),
                None => "none in the source".into(),
            }
        );
    } else {
        println!(
            "variants kept (re-expressed for this subject): {}",
            files.variants.join(", ")
        );
    }
    Ok(0)
}

/// The subject must be said, not left to the file's defaults ([`missing_subject`]).
fn needs_subject(spec: &ModelSpec, s: &SubjectArgs) -> Result<(), CliError> {
    let missing = missing_subject(
        &spec.muscles.file,
        &SubjectRequest {
            age: s.age.clone(),
            sex: s.sex.clone(),
            height: s.height,
            ..Default::default()
        },
    );
    if missing.is_empty() {
        return Ok(());
    }
    let flags: Vec<String> = missing.iter().map(|m| format!("--{m}")).collect();
    Err(CliError::Usage(format!(
        "scale needs the subject: give {} ({})",
        flags.join(" and "),
        if !missing.contains(&"height") {
            "for example --age old --sex female: the model's subject rules define them"
        } else {
            "the model has no age or sex rules: --height H, with --reference-height H0 unless \
             the file gives <subjects reference_height>"
        }
    )))
}
