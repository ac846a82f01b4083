#[path = "it/bad_inputs.rs"]
mod bad_inputs;
