//! The URDF of an import: one link per kept body (mass, mass centre, inertia about the mass
//! centre; the ground and massless bodies without `<inertial>`), a massless link per helper
//! frame of a joint chain, and the joints of [`super::chain`].
//!
//! Inertia: OpenSim writes `Ixx Iyy Izz Ixy Ixz Iyz` (about the mass centre, body axes); URDF
//! names each entry, so the order cannot slip (`ixx iyy izz` first, then `ixy ixz iyz` from
//! OpenSim's 4th, 5th and 6th numbers).

use std::collections::BTreeSet;
use std::fmt::Write as _;

use super::chain::{Kind, UrdfJoint};
use super::Provenance;
use crate::osim::Osim;

/// A number in Rust's shortest round-trip form.
pub fn num(v: f64) -> String {
    let v = if v == 0.0 { 0.0 } else { v };
    format!("{v:?}")
}

/// Three numbers separated by spaces.
pub fn vec3(v: &[f64; 3]) -> String {
    format!("{} {} {}", num(v[0]), num(v[1]), num(v[2]))
}

/// XML-escaped attribute text.
pub fn attr(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The URDF text.
pub fn write(o: &Osim, bodies: &BTreeSet<&str>, joints: &[UrdfJoint], p: &Provenance) -> String {
    let mut out = String::from("<?xml version=\"1.0\"?>\n");
    let _ = writeln!(
        out,
        "<!-- Imported by musclesim {} from {} (sha256 {}, OpenSim Version {}): see IMPORT.md. -->",
        attr(&p.musclesim_version),
        attr(&p.file_name),
        p.sha256,
        o.version
    );
    let _ = writeln!(out, "<robot name=\"{}\">", attr(&o.name));
    out.push_str("  <link name=\"ground\"/>\n");
    for b in o.bodies.iter().filter(|b| bodies.contains(b.name.as_str())) {
        if b.mass == 0.0 && b.inertia.iter().all(|&x| x == 0.0) {
            let _ = writeln!(out, "  <link name=\"{}\"/>", attr(&b.name));
            continue;
        }
        let i = &b.inertia;
        let _ = writeln!(
            out,
            "  <link name=\"{}\">\n    <inertial>\n      <origin xyz=\"{}\" rpy=\"0 0 0\"/>\n      \
             <mass value=\"{}\"/>\n      <inertia ixx=\"{}\" iyy=\"{}\" izz=\"{}\" ixy=\"{}\" \
             ixz=\"{}\" iyz=\"{}\"/>\n    </inertial>\n  </link>",
            attr(&b.name),
            vec3(&b.mass_center),
            num(b.mass),
            num(i[0]),
            num(i[1]),
            num(i[2]),
            num(i[3]),
            num(i[4]),
            num(i[5])
        );
    }
    let links: BTreeSet<&str> = o.bodies.iter().map(|b| b.name.as_str()).collect();
    for j in joints {
        if !links.contains(j.child.as_str()) {
            let _ = writeln!(out, "  <link name=\"{}\"/>", attr(&j.child));
        }
    }
    for j in joints {
        joint(&mut out, j);
    }
    out.push_str("</robot>\n");
    out
}

fn joint(out: &mut String, j: &UrdfJoint) {
    let kind = match j.kind {
        Kind::Fixed => "fixed",
        Kind::Revolute => "revolute",
        Kind::Prismatic => "prismatic",
    };
    let _ = writeln!(
        out,
        "  <joint name=\"{}\" type=\"{kind}\">\n    <parent link=\"{}\"/>\n    <child link=\"{}\"/>\n    \
         <origin xyz=\"{}\" rpy=\"{}\"/>",
        attr(&j.name),
        attr(&j.parent),
        attr(&j.child),
        vec3(&j.xyz),
        vec3(&j.rpy)
    );
    if j.kind != Kind::Fixed {
        let _ = writeln!(
            out,
            "    <axis xyz=\"{}\"/>\n    <limit lower=\"{}\" upper=\"{}\" effort=\"0\" velocity=\"0\"/>",
            vec3(&j.axis),
            num(j.limits[0]),
            num(j.limits[1])
        );
    }
    out.push_str("  </joint>\n");
}
