//! Checks shared by the fuzz targets: the fixed, valid companion files of each reader and the
//! contract every returned diagnostic must keep (whatever the input).

use std::hint::black_box;

use musclesim::diagnostics::Diagnostics;

/// The shipped URDF (the companion of the muscle-file target).
pub const ANKLE_URDF: &str = include_str!("../../models/thelen2003/ankle.urdf");
/// The shipped muscle file (the companion of the URDF target).
pub const MUSCLES_XML: &str = include_str!("../../models/thelen2003/muscles.xml");

/// File names the inputs are reported under.
pub const URDF_NAME: &str = "ankle.urdf";
pub const MUSCLES_NAME: &str = "muscles.xml";
pub const PROTOCOLS_NAME: &str = "protocols.xml";

/// Check the documented contract of every diagnostic against the texts it may point into
/// (`(file name, text)` pairs), and render each one so that the work cannot be optimised away.
///
/// Panics (a finding for the fuzzer) when a span is not 1-based or points past the end of its
/// file: the command line's renderer subtracts 1 from the column and slices the file at the
/// offset.
pub fn check_diagnostics(d: &Diagnostics, texts: &[(&str, &str)]) {
    for diag in d.iter() {
        let rendered = diag.to_string();
        assert!(!rendered.is_empty(), "empty diagnostic {diag:?}");
        if let Some(s) = &diag.span {
            assert!(s.line >= 1, "line 0 in {diag:?}");
            assert!(s.column >= 1, "column 0 in {diag:?}");
            if let Some((_, text)) = texts.iter().find(|(name, _)| *name == s.file.as_ref()) {
                assert!(
                    s.offset <= text.len(),
                    "offset {} past the end ({} bytes) in {diag:?}",
                    s.offset,
                    text.len()
                );
            }
        }
        black_box(rendered);
    }
}

pub mod output_scenario;
