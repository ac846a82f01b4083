//! The protocol file: the reader, then `prepare` against the shipped model (compiled once).
#![no_main]

use std::hint::black_box;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use musclesim::compile::{compile, LoadOptions, TextSource};
use musclesim::model::Model;
use musclesim::protocol::prepare;
use musclesim::spec::protocols;
use musclesim_fuzz::{
    check_diagnostics, ANKLE_URDF, MUSCLES_NAME, MUSCLES_XML, PROTOCOLS_NAME, URDF_NAME,
};

fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        let urdf = TextSource {
            name: URDF_NAME.to_string(),
            text: ANKLE_URDF.to_string(),
        };
        let muscles = TextSource {
            name: MUSCLES_NAME.to_string(),
            text: MUSCLES_XML.to_string(),
        };
        match compile(&urdf, &muscles, &LoadOptions::default()) {
            Ok((m, _)) => m,
            Err(d) => panic!("the shipped model does not compile:\n{d}"),
        }
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let texts = [(PROTOCOLS_NAME, text)];
    let file = match protocols::parse(PROTOCOLS_NAME, text) {
        Ok((file, warnings)) => {
            check_diagnostics(&warnings, &texts);
            file
        }
        Err(d) => {
            assert!(d.has_errors(), "parse failed without an error: {d:?}");
            check_diagnostics(&d, &texts);
            return;
        }
    };
    match prepare(model(), &file) {
        Ok((study, warnings)) => {
            check_diagnostics(&warnings, &texts);
            black_box(study.directions.len());
        }
        Err(d) => {
            assert!(d.has_errors(), "prepare failed without an error: {d:?}");
            check_diagnostics(&d, &texts);
        }
    }
});
