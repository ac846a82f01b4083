//! The study commands (issue 17): `sensitivity`, `cohort` and `merge`, on the study file
//! ([`crate::spec::study`]) and the study numerics ([`crate::study`]).
//!
//! - [`model`]: the files of a study read once, and one point (subject + edits) evaluated into
//!   the outcomes of interest.
//! - [`cohort`]: a virtual cohort, one shard of it or all, its tidy table and summaries.
//! - [`sensitivity`]: attribution, elasticities and Sobol indices.
//! - [`shards`]: what a shard folder holds, and the merge of shard folders.

pub mod model;

pub use model::{Edit, Point, StudyError, StudyModel};
pub mod cohort;
pub mod cohort_report;
pub mod sensitivity;
pub mod sensitivity_report;
pub mod shards;
