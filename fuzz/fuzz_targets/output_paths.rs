//! Names to paths and the output rules: random names written through each output writer
//! over random pre-existing trees must never write outside the output folder, leave staging
//! entries behind, or change a file that is not musclesim's (see `output_scenario`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use musclesim_fuzz::output_scenario::{check, Scenario};

fuzz_target!(|data: &[u8]| {
    let sandbox = std::env::temp_dir().join(format!("musclesim-fuzz-out-{}", std::process::id()));
    check(&Scenario::from_bytes(data), &sandbox);
});
