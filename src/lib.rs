//! musclesim: a Hill-type musculoskeletal simulator that reproduces Thelen (2003),
//! "Adjustment of Muscle Mechanics Model Parameters to Simulate Dynamic Contractions in Older
//! Adults" (J Biomech Eng 125:70-77), on any URDF tree.
//!
//! ```text
//!  ankle.urdf ──┐                                   ┌─> dynamics (FK, RNEA, CRBA, ABA, hybrid)
//!  muscles.xml ─┼─> spec ──> subject ──> compile ──>│   path (lengths, moment arms)
//!  protocols.xml┘   (as written,  (age/sex/  Model  ├─> muscle (Thelen 2003, Eqs. 1-7)
//!                    with spans)  height)           └─> simulate (state, derivative, integrate)
//!                                                         │
//!                                    protocol (twitch, isometric, isokinetic, power)
//!                                                         │
//!                                    report (tables, CSV, JSON, SVG/PNG figures)
//! ```
//!
//! - [`spec`] reads the files as written, keeping every element's source span;
//!   [`subject`] applies the subject rules (Table 1, sex, height) as a pure function;
//!   [`compile`] builds the immutable [`model::Model`] and collects every [`diagnostics`].
//! - [`dynamics`] is rigid-body dynamics on the URDF tree; [`path`] computes musculotendon
//!   lengths, speeds and moment arms; [`muscle`] is the Thelen (2003) musculotendon model.
//! - [`simulate`] integrates muscles and free coordinates together with [`integrate`];
//!   [`integrate::Trajectory`] keeps the dense solution; [`protocol`] runs the dynamometer experiments.
//!
//! The library never prints and does not depend on the command-line parser.

// `!(x > 0.0)` is used on purpose throughout the readers: it rejects NaN as well.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Diagnostics are rich error values (file, span, message, hint); they are returned on the
// cold path only, so their size does not matter.
#![allow(clippy::result_large_err)]

pub mod check;
pub mod compile;
pub mod diagnostics;
pub mod dynamics;
pub mod export;
pub mod geometry;
pub mod import;
pub mod integrate;
pub mod limits;
pub mod model;
pub mod muscle;
pub mod names;
pub mod osim;
pub mod path;
pub mod plot;
pub mod protocol;
pub mod report;
pub mod reproduce;
pub mod scale;
pub mod simulate;
pub mod spec;
pub mod studies;
pub mod study;
pub mod subject;
pub mod values;
