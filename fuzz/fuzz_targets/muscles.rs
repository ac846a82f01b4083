//! The muscle file: the reader, the subject rules and the model build, against the shipped
//! URDF.
#![no_main]

use std::hint::black_box;

use libfuzzer_sys::fuzz_target;
use musclesim::compile::{compile, LoadOptions, TextSource};
use musclesim_fuzz::{check_diagnostics, ANKLE_URDF, MUSCLES_NAME, URDF_NAME};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let urdf = TextSource {
        name: URDF_NAME.to_string(),
        text: ANKLE_URDF.to_string(),
    };
    let muscles = TextSource {
        name: MUSCLES_NAME.to_string(),
        text: text.to_string(),
    };
    let texts = [(URDF_NAME, ANKLE_URDF), (MUSCLES_NAME, text)];
    match compile(&urdf, &muscles, &LoadOptions::default()) {
        Ok((model, warnings)) => {
            check_diagnostics(&warnings, &texts);
            black_box(model.muscles.len());
        }
        Err(d) => {
            assert!(d.has_errors(), "compile failed without an error: {d:?}");
            check_diagnostics(&d, &texts);
        }
    }
});
