//! The URDF loader: the text pass, urdf-rs and the tree builder, alone (`compile_urdf`) and
//! together with the shipped muscle file (`compile`).
#![no_main]

use std::hint::black_box;

use libfuzzer_sys::fuzz_target;
use musclesim::compile::{compile, compile_urdf, LoadOptions, TextSource};
use musclesim_fuzz::{check_diagnostics, MUSCLES_NAME, MUSCLES_XML, URDF_NAME};
use nalgebra::Vector3;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let urdf = TextSource {
        name: URDF_NAME.to_string(),
        text: text.to_string(),
    };
    let texts = [(URDF_NAME, text), (MUSCLES_NAME, MUSCLES_XML)];
    match compile_urdf(&urdf, Vector3::new(0.0, 0.0, -9.81)) {
        Ok((model, warnings)) => {
            check_diagnostics(&warnings, &texts);
            black_box(model.nq());
        }
        Err(d) => {
            assert!(
                d.has_errors(),
                "compile_urdf failed without an error: {d:?}"
            );
            check_diagnostics(&d, &texts);
        }
    }
    let muscles = TextSource {
        name: MUSCLES_NAME.to_string(),
        text: MUSCLES_XML.to_string(),
    };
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
