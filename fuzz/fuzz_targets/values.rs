//! The command-line value syntaxes: `joint=value` lists (with `deg`), single assignments and
//! values, and `x,y,z` vectors. Every value accepted must be finite.
#![no_main]

use std::hint::black_box;

use libfuzzer_sys::fuzz_target;
use musclesim::values::{parse_assignment, parse_joint_list, parse_value, parse_vector3};

/// The coordinates of the shipped model, plus one with a multi-byte name.
const NAMES: &[&str] = &["knee_r", "ankle_r", "subtalar_r", "hüfte"];

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match parse_joint_list(Some(text), NAMES, "--q") {
        Ok(q) => {
            assert_eq!(q.len(), NAMES.len());
            assert!(q.iter().all(|x| x.is_finite()), "{text:?} -> {q:?}");
            black_box(q);
        }
        Err(e) => {
            black_box(e);
        }
    }
    if let Ok(q) = parse_joint_list(Some(text), &[], "--q") {
        assert!(q.is_empty());
    }
    match parse_assignment(text, "--set") {
        Ok((name, v)) => {
            assert!(v.is_finite(), "{text:?} -> {v}");
            black_box(name);
        }
        Err(e) => {
            black_box(e);
        }
    }
    match parse_value(text, "--angle") {
        Ok(v) => assert!(v.is_finite(), "{text:?} -> {v}"),
        Err(e) => {
            black_box(e);
        }
    }
    match parse_vector3(text, "--gravity") {
        Ok(g) => assert!(g.iter().all(|x| x.is_finite()), "{text:?} -> {g:?}"),
        Err(e) => {
            black_box(e);
        }
    }
});
