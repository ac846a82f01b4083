//! What the files say, as written, each element with its source span.
//!
//! - [`source`]: the one door every input file is read through ([`Sources`], bounded and
//!   counted).
//! - [`coupling`]: the `<coupling>` element (a dependent joint as a function of a coordinate).
//! - [`format`]: the format versions of each file kind.
//! - [`function`]: the function elements (constant, splines, ...) into
//!   [`crate::geometry::function::Function`], the one reader of them.
//! - [`muscles`]: the muscle file (Table 2 parameters, paths, subject rules, variants).
//! - [`params`]: the names of parameters and settings shared by files, rules and `--set`.
//! - [`protocols`]: the protocol file.
//! - [`reader`]: strict attribute reading with positioned diagnostics.
//! - [`study`]: the study file of `cohort` and `sensitivity`.
//! - [`xml`]: the bounded, positioned XML tree every reader walks.
//! - [`urdf`]: the URDF text pass (positions of every element urdf-rs reads) and
//!   [`urdf::UrdfSpec`], the URDF parsed once.
//! - [`urdf_tree`]: urdf-rs's robot -> the dynamics' [`crate::dynamics::Tree`] (the one place
//!   that knows both).
//!
//! A command reads and parses each file once: [`ModelSpec::read`] (or [`ModelSpec::parse`] on
//! texts in memory) yields the URDF and the muscle file parsed, and everything downstream
//! (`compile`, `check`, `validate`) takes the parsed spec.

pub mod coupling;
pub mod format;
pub mod function;
pub mod motion;
pub mod muscles;
pub mod params;
pub mod protocols;
pub mod reader;
pub mod source;
pub mod study;
pub mod urdf;
pub mod urdf_tree;
pub mod xml;

use std::path::{Path, PathBuf};

use crate::diagnostics::Diagnostics;

pub use source::{LoadError, Sources, TextSource};
pub use urdf::UrdfSpec;

/// The muscle file parsed once, with its text and the warnings of the read.
#[derive(Clone, Debug)]
pub struct ParsedMuscles {
    pub source: TextSource,
    pub file: muscles::MuscleFile,
    pub warnings: Diagnostics,
}

impl ParsedMuscles {
    /// Parse the muscle file `source`; every diagnostic (errors and warnings) on failure.
    pub fn parse(source: TextSource) -> Result<ParsedMuscles, Diagnostics> {
        let (file, warnings) = muscles::parse(&source.name, &source.text)?;
        Ok(ParsedMuscles {
            source,
            file,
            warnings,
        })
    }

    /// The URDF the muscle file names, relative to the folder of `path` (where the muscle file
    /// was read from).
    pub fn urdf_path(&self, path: &Path) -> PathBuf {
        path.parent()
            .unwrap_or(Path::new("."))
            .join(&self.file.urdf.value)
    }
}

/// A URDF and a muscle file, each parsed once.
#[derive(Clone, Debug)]
pub struct ModelSpec {
    pub urdf: UrdfSpec,
    pub muscles: ParsedMuscles,
}

impl ModelSpec {
    /// Parse both texts; on failure every diagnostic of both files (the muscle file's first),
    /// so one run reports the problems of both.
    pub fn parse(urdf: TextSource, muscles: TextSource) -> Result<ModelSpec, Diagnostics> {
        ModelSpec::join(UrdfSpec::parse(urdf), ParsedMuscles::parse(muscles))
    }

    /// Read and parse the muscle file at `muscles` and the URDF at `urdf`, or (`None`) the
    /// URDF the muscle file names, each once through `sources`.
    pub fn read(
        sources: &Sources,
        muscles: &Path,
        urdf: Option<&Path>,
    ) -> Result<ModelSpec, LoadError> {
        let mtext = sources.read(muscles).map_err(LoadError::Io)?;
        if let Some(u) = urdf {
            let utext = sources.read(u).map_err(LoadError::Io)?;
            return Ok(ModelSpec::parse(utext, mtext)?);
        }
        let m = ParsedMuscles::parse(mtext)?;
        let utext = sources.read(&m.urdf_path(muscles)).map_err(LoadError::Io)?;
        Ok(ModelSpec::join(UrdfSpec::parse(utext), Ok(m))?)
    }

    /// The two parses joined: both, or every diagnostic of both (the muscle file's first).
    pub fn join(
        urdf: Result<UrdfSpec, Diagnostics>,
        muscles: Result<ParsedMuscles, Diagnostics>,
    ) -> Result<ModelSpec, Diagnostics> {
        match (urdf, muscles) {
            (Ok(urdf), Ok(muscles)) => Ok(ModelSpec { urdf, muscles }),
            (u, m) => {
                let mut d = match m {
                    Ok(m) => m.warnings,
                    Err(e) => e,
                };
                d.extend(match u {
                    Ok(u) => u.warnings,
                    Err(e) => e,
                });
                Err(d)
            }
        }
    }

    /// The warnings of both reads, the muscle file's first.
    pub fn warnings(&self) -> Diagnostics {
        let mut d = self.muscles.warnings.clone();
        d.extend(self.urdf.warnings.clone());
        d
    }
}
