//! Format versions: `validate` says which muscle file format it read; an unknown version is
//! refused at the attribute with the versions this musclesim reads.

use super::cli::{run, text};

#[test]
fn validate_says_which_format_it_read() {
    let o = run(&[
        "validate",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("read muscle file format 1 (this musclesim reads format 1 to 2)"),
        "{out}"
    );
    let json = run(&[
        "validate",
        "models/thelen2003/ankle.urdf",
        "models/thelen2003/muscles.xml",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(v["muscle_file_format"], 1);
}

#[test]
fn a_newer_format_is_refused_naming_the_supported_ones() {
    let o = run(&[
        "validate",
        "tests/data/muscles_bad/ankle.urdf",
        "tests/data/muscles_bad/wrong_format_version.xml",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let out = text(&o);
    assert!(
        out.contains("wrong_format_version.xml:3:26: unsupported-format"),
        "{out}"
    );
    assert!(
        out.contains("this musclesim reads muscle file format 1"),
        "{out}"
    );
    assert!(out.contains("update musclesim"), "{out}");
    assert!(!out.contains("read muscle file format"), "{out}");
}
