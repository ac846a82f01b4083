//! What the files say, as written, each element with its source span.
//!
//! - [`muscles`]: the muscle file (Table 2 parameters, paths, subject rules, variants).
//! - [`params`]: the names of parameters and settings shared by files, rules and `--set`.
//! - [`reader`]: strict attribute reading with positioned diagnostics.
//! - [`xml`]: the bounded, positioned XML tree every reader walks.
//! - [`urdf`]: the URDF text pass (positions of every element urdf-rs reads).

pub mod muscles;
pub mod params;
pub mod protocols;
pub mod reader;
pub mod urdf;
pub mod xml;
