//! The `<coupling>` element of the muscle file (format 2, issue 13 §3; the format contract
//! `/work/wt/FORMATS.md`, documented in `schemas/muscles.xsd`):
//!
//! ```xml
//! <coupling joint="knee_r_translation1" coordinate="knee_angle_r">
//!   <simm_spline x="..." y="..."/>
//! </coupling>
//! ```
//!
//! `joint` is the dependent URDF joint (revolute or prismatic; it stops being a coordinate),
//! `coordinate` the independent joint it follows, and the one child is any function element
//! ([`super::function`]): q_joint = f(q_coordinate), in the joints' units (rad or m).
//!
//! This module implements no equation of Thelen (2003); it is input plumbing. What needs the
//! URDF (unknown joints, a fixed joint, a coordinate that is itself dependent, a joint coupled
//! twice, also by a URDF `<mimic>`) is checked when the model is compiled, at the spans kept
//! here. Read here: `missing-attribute`, `unknown-attribute`, and every function error.

use super::function::read_function_child;
use super::reader::{AttrReader, Spanned};
use crate::diagnostics::{Diagnostics, Span};
use crate::geometry::function::Function;
use crate::spec::xml::Element;

/// One `<coupling>`, as written.
#[derive(Clone, Debug, PartialEq)]
pub struct CouplingSpec {
    /// The dependent joint (`joint=`).
    pub joint: Spanned<String>,
    /// The independent joint it follows (`coordinate=`).
    pub coordinate: Spanned<String>,
    /// q_joint as a function of q_coordinate (rad or m of each).
    pub function: Spanned<Function>,
    /// The `<coupling>` start tag.
    pub span: Span,
}

/// Reads one `<coupling>` element; `None` when any error was pushed.
pub fn read_coupling(el: &Element, d: &mut Diagnostics) -> Option<CouplingSpec> {
    let mut r = AttrReader::new(el);
    let joint = r.required_string("joint", d);
    let coordinate = r.required_string("coordinate", d);
    r.finish(&["joint", "coordinate"], d);
    let function = read_function_child(el, d);
    Some(CouplingSpec {
        joint: joint?,
        coordinate: coordinate?,
        function: function?,
        span: el.span.clone(),
    })
}
