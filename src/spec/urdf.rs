//! The positional pass over URDF text, run before urdf-rs deserialises the same text.
//!
//! This module implements no equation of Thelen (2003); it guards the skeleton the muscles
//! act on. urdf-rs keeps no positions, silently drops vector components that do not parse
//! (`xyz="0 0.1 O.2 0.3"` loads as (0, 0.1, 0.3)), reads a missing `<limit>` as [0, 0] and
//! ignores misspelt elements. So the text is verified here, on the positioned tree of
//! [`super::xml`], and every problem is reported at the line and column at fault. The result
//! is a [`UrdfIndex`] of the spans of links and joints, for semantic errors found later.
//!
//! | URDF quantity | Rust name | unit |
//! | --- | --- | --- |
//! | `origin xyz`, `axis xyz`, `box size` | `xyz`, `size` (3 numbers) | m, - , m |
//! | `origin rpy` | `rpy` (3 numbers) | rad |
//! | `mass value` | `value` | kg |
//! | `inertia ixx ... izz` | `ixx` ... `izz` | kg m² |
//! | `limit lower upper` | `lower`, `upper` | rad or m |
//! | `limit effort velocity` | `effort`, `velocity` | N m or N, rad/s or m/s |
//!
//! Checks and their codes: `wrong-root`, `missing-attribute`, `missing-element`,
//! `duplicate-element`, `bad-number`, `wrong-count`, `non-finite`, `unknown-joint-type`,
//! `unsupported-joint-type`, `bad-geometry`, `duplicate-link`, `duplicate-joint`,
//! `unknown-link`, `unknown-joint`, `multiple-parents`, `cycle`, `multiple-roots`, `no-links`
//! (errors); `no-limit`, `mimic-joint`, `missing-limit-bound`, `unknown-element`,
//! `unknown-attribute` (warnings).
//!
//! Physical validity is not decided here: it has one owner, [`crate::dynamics::Tree::new`]
//! (inertias by [`crate::dynamics::inertia::admit`]), and `compile` reports its refusals at the
//! spans this pass records: `negative-mass` and `mass-out-of-range` at the `<mass value>`,
//! `zero-axis` at `<axis xyz>`, `limit-order` at `<limit upper>`, `bad-inertia` at
//! `<inertia>`. They are reported when the text pass found no error.
//!
//! Departures from urdfdom/urdf-rs, each with its reason:
//! - A revolute or prismatic joint without `<limit>` is a warning (`no-limit`, treated as
//!   unlimited), not an error: musculoskeletal models often leave ranges to the muscles.
//! - A `<mimic>` joint follows the joint it names as a linear coupling (`compile`, issue 13
//!   §3); with `--mimic independent` it loads as an independent coordinate with a warning
//!   (`mimic-joint`, from `compile`). A mimic naming a joint that does not exist is a warning
//!   (`unknown-joint`): that joint stays independent.
//! - A `<texture>` without `filename` is accepted (urdfdom does; urdf-rs does not, so
//!   [`text_for_urdf_rs`] adds an empty one before urdf-rs reads the text).
//! - `floating`, `planar` and `spherical` joints are errors (`unsupported-joint-type`): the
//!   dynamics handle one-degree-of-freedom and fixed joints only.
//! - Elements and attributes with a namespace prefix (`xacro:...`) are ignored silently;
//!   unknown elements at robot level (`gazebo`, `transmission`, ...) are ignored; unknown
//!   children of `<link>` and `<joint>` and unknown attributes of the checked elements are
//!   warnings with a "did you mean" hint, because urdf-rs drops them without a word.

use super::source::TextSource;
use super::xml::{self, Attr, Element};
use crate::diagnostics::{did_you_mean, Diagnostic, Diagnostics, LineIndex, Span};
use std::collections::HashMap;

/// The largest link mass accepted, kg: the tree's rule ([`crate::dynamics::MAX_MASS`]).
pub use crate::dynamics::MAX_MASS;

/// Spans of the links and joints of one URDF file, for semantic errors found later.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfIndex {
    /// The `<robot>` start tag.
    pub robot: Span,
    /// The links in document order (duplicates included).
    pub links: Vec<LinkSpans>,
    /// The joints in document order (duplicates included).
    pub joints: Vec<JointSpans>,
    /// Byte offsets just after the name of each `<texture>` tag without a `filename`
    /// (URDF makes it optional; urdf-rs refuses the file): see [`text_for_urdf_rs`].
    pub textures_without_filename: Vec<usize>,
}

/// Where the parts of one `<link>` are.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkSpans {
    /// The link name ("" when missing).
    pub name: String,
    /// The `<link>` start tag.
    pub element: Span,
    /// The value of the `name` attribute.
    pub name_attr: Option<Span>,
    /// The `<inertial>` start tag.
    pub inertial: Option<Span>,
    /// The value of `<mass value>` (the `<mass>` tag when the attribute is missing).
    pub mass: Option<Span>,
    /// The `<inertia>` start tag.
    pub inertia: Option<Span>,
    /// The `<origin>` start tag inside `<inertial>`.
    pub inertial_origin: Option<Span>,
}

/// Where the parts of one `<joint>` are.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpans {
    /// The joint name ("" when missing).
    pub name: String,
    /// The `<joint>` start tag.
    pub element: Span,
    /// The value of the `name` attribute.
    pub name_attr: Option<Span>,
    /// The value of the `type` attribute.
    pub joint_type: Option<Span>,
    /// The value of `<parent link>`.
    pub parent: Option<Span>,
    /// The value of `<child link>`.
    pub child: Option<Span>,
    /// The `<origin>` start tag.
    pub origin: Option<Span>,
    /// The `<axis>` start tag.
    pub axis: Option<Span>,
    /// The value of `<axis xyz>`.
    pub axis_xyz: Option<Span>,
    /// The `<limit>` start tag.
    pub limit: Option<Span>,
    /// The value of `<limit upper>`.
    pub limit_upper: Option<Span>,
    /// Whether the joint has a `<limit>` element.
    pub has_limit: bool,
    /// The `<mimic>` start tag.
    pub mimic: Option<Span>,
}

/// The text to give urdf-rs: `text` with ` filename=""` added to each `<texture>` tag that has
/// none (iCub's and Romeo's `<texture />`, which urdfdom and Pinocchio accept; materials are
/// never used here). Offsets of the text pass stay those of the original text.
pub fn text_for_urdf_rs<'a>(text: &'a str, idx: &UrdfIndex) -> std::borrow::Cow<'a, str> {
    if idx.textures_without_filename.is_empty() {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 12 * idx.textures_without_filename.len());
    let mut at = 0;
    for &offset in &idx.textures_without_filename {
        let Some(head) = text.get(at..offset) else {
            continue;
        };
        out.push_str(head);
        out.push_str(" filename=\"\"");
        at = offset;
    }
    out.push_str(text.get(at..).unwrap_or(""));
    std::borrow::Cow::Owned(out)
}

/// A URDF parsed once: its text, the spans of its links and joints, the robot urdf-rs reads
/// from it, and the warnings of the text pass.
#[derive(Clone, Debug)]
pub struct UrdfSpec {
    pub source: TextSource,
    pub index: UrdfIndex,
    /// The robot as urdf-rs reads it (after [`text_for_urdf_rs`]), or urdf-rs's message when
    /// it refuses a text the pass accepted (reported by `compile` as `urdf-error`).
    pub robot: Result<urdf_rs::Robot, String>,
    pub warnings: Diagnostics,
}

impl UrdfSpec {
    /// Parse `source`: the text pass ([`scan`]), then urdf-rs on the same text. On failure
    /// every diagnostic of the text pass (errors and warnings).
    pub fn parse(source: TextSource) -> Result<UrdfSpec, Diagnostics> {
        let line_index = LineIndex::new(source.name.as_str(), source.text.as_str());
        let (index, warnings) = scan(&line_index, &xml::Limits::default());
        let Some(index) = index else {
            return Err(warnings);
        };
        if warnings.has_errors() {
            return Err(warnings);
        }
        let robot = urdf_rs::read_from_string(&text_for_urdf_rs(&source.text, &index))
            .map_err(|e| e.to_string());
        Ok(UrdfSpec {
            source,
            index,
            robot,
            warnings,
        })
    }
}

impl UrdfIndex {
    /// The first link called `name`.
    pub fn link(&self, name: &str) -> Option<&LinkSpans> {
        self.links.iter().find(|l| l.name == name)
    }

    /// The first joint called `name`.
    pub fn joint(&self, name: &str) -> Option<&JointSpans> {
        self.joints.iter().find(|j| j.name == name)
    }
}

/// Verify the URDF text held by `index`: everything urdf-rs would lose or mis-read, plus the
/// tree structure (duplicates, unknown links, several parents, cycles, several roots).
///
/// Returns the index of spans (`None` when the XML is malformed or the root is not
/// `<robot>`) and every diagnostic found, errors and warnings, sorted by position.
pub fn scan(index: &LineIndex, limits: &xml::Limits) -> (Option<UrdfIndex>, Diagnostics) {
    let root = match xml::parse(index, limits) {
        Ok(r) => r,
        Err(d) => return (None, d),
    };
    let mut s = Scanner {
        index,
        diags: Diagnostics::new(),
        v1_2: false,
        textures: Vec::new(),
    };
    if root.name != "robot" {
        s.diags.push(
            Diagnostic::error(
                "wrong-root",
                Some(root.name_span.clone()),
                format!("root element is `<{}>`", root.name),
            )
            .with_expected("`<robot name=\"...\">`"),
        );
        return (None, s.diags);
    }
    s.require_name(&root);
    s.v1_2 = root
        .attr("version")
        .and_then(|v| {
            let mut it = v.value.trim().split('.');
            let major = it.next()?.parse::<u32>().ok()?;
            let minor = it.next().unwrap_or("0").parse::<u32>().ok()?;
            Some((major, minor) >= (1, 2))
        })
        .unwrap_or(false);
    let mut out = UrdfIndex {
        robot: root.span.clone(),
        links: Vec::new(),
        joints: Vec::new(),
        textures_without_filename: Vec::new(),
    };
    // (joint index, child link name, parent link name) for the tree checks.
    let mut joint_links: Vec<(NameRef, NameRef)> = Vec::new();
    let mut mimics: Vec<(String, Span)> = Vec::new();
    for c in &root.children {
        match c.name.as_str() {
            "link" => out.links.push(s.link(c)),
            "joint" => {
                let (spans, parent, child, mimic) = s.joint(c);
                out.joints.push(spans);
                joint_links.push((parent, child));
                if let Some(m) = mimic {
                    mimics.push(m);
                }
            }
            "material" => s.material(c),
            _ => {}
        }
    }
    s.tree(&out, &joint_links, &mimics);
    s.textures.sort_unstable();
    out.textures_without_filename = std::mem::take(&mut s.textures);
    s.diags.sort();
    (Some(out), s.diags)
}

/// A name referenced from the text (a link of `<parent>`/`<child>`, a mimicked joint) and
/// where its value is; `None` when missing.
type NameRef = Option<(String, Span)>;

const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

const LINK_CHILDREN: [&str; 3] = ["inertial", "visual", "collision"];
const JOINT_CHILDREN: [&str; 9] = [
    "origin",
    "parent",
    "child",
    "axis",
    "limit",
    "dynamics",
    "mimic",
    "safety_controller",
    "calibration",
];

struct Scanner<'a> {
    index: &'a LineIndex,
    diags: Diagnostics,
    /// The robot declares URDF version 1.2 or later (limits default to infinity there).
    v1_2: bool,
    /// See [`UrdfIndex::textures_without_filename`].
    textures: Vec<usize>,
}

/// XML white space, which separates the numbers of one attribute.
fn is_xml_space(c: char) -> bool {
    matches!(c, ' ' | '\t' | '\n' | '\r')
}

/// The tokens of the raw text `raw` with their byte offsets in it.
fn tokens(raw: &str) -> impl Iterator<Item = (usize, &str)> {
    let base = raw.as_ptr() as usize;
    raw.split(is_xml_space)
        .filter(|t| !t.is_empty())
        .map(move |t| (t.as_ptr() as usize - base, t))
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

impl Scanner<'_> {
    fn err(&mut self, code: &'static str, span: &Span, msg: String) -> &mut Diagnostic {
        self.diags
            .push(Diagnostic::error(code, Some(span.clone()), msg));
        let n = self.diags.0.len() - 1;
        &mut self.diags.0[n]
    }

    fn warn(&mut self, code: &'static str, span: &Span, msg: String) -> &mut Diagnostic {
        self.diags
            .push(Diagnostic::warning(code, Some(span.clone()), msg));
        let n = self.diags.0.len() - 1;
        &mut self.diags.0[n]
    }

    /// The `name` attribute of `el` (`missing-attribute` when absent), checked by the model
    /// name rule ([`crate::names`]): an empty name is `bad-name` and gives `None`; a name with
    /// control characters or surrounding white space is `bad-name` but still names its element.
    fn require_name<'e>(&mut self, el: &'e Element) -> Option<&'e Attr> {
        let Some(a) = el.attr("name") else {
            return self.require_attr(el, "name");
        };
        let what = format!("{} name", el.name);
        self.diags.0.extend(crate::names::model_name_error(
            &what,
            &a.value,
            &a.value_span,
        ));
        (!a.value.is_empty()).then_some(a)
    }

    /// The attribute `attr` of `el` with a non-blank value, else `missing-attribute`.
    fn require_attr<'e>(&mut self, el: &'e Element, attr: &str) -> Option<&'e Attr> {
        match el.attr(attr) {
            Some(a) if !a.value.trim().is_empty() => Some(a),
            Some(a) => {
                let msg = format!("attribute `{attr}` of `<{}>` is empty", el.name);
                self.err("missing-attribute", &a.value_span, msg).expected =
                    Some(format!("a {attr}"));
                None
            }
            None => {
                let msg = format!("`<{}>` has no `{attr}` attribute", el.name);
                self.err("missing-attribute", &el.span, msg).expected =
                    Some(format!("`{attr}=\"...\"`"));
                None
            }
        }
    }

    /// The numbers of attribute `attr` of `el` if it is present and holds exactly `count`
    /// finite numbers; reports `bad-number`, `non-finite` and `wrong-count` at the token.
    /// A missing attribute is `missing-attribute` when `required`, else `None` silently.
    fn numbers(
        &mut self,
        el: &Element,
        attr: &str,
        count: usize,
        required: bool,
    ) -> Option<[f64; 4]> {
        let Some(a) = el.attr(attr) else {
            if required {
                let msg = format!("`<{}>` has no `{attr}` attribute", el.name);
                let exp = format!("`{attr}=\"...\"` with {count} number{}", plural(count));
                self.err("missing-attribute", &el.span, msg).expected = Some(exp);
            }
            return None;
        };
        let vs = &a.value_span;
        // Token offsets are exact in the raw text; when it holds references, the unescaped
        // value is split instead and every token is placed at the value start.
        let raw = self
            .index
            .text()
            .get(vs.offset..vs.offset + vs.len)
            .unwrap_or("");
        let exact = !raw.contains('&');
        let text = if exact { raw } else { a.value.as_str() };
        let mut out = [0.0; 4];
        let mut n = 0;
        let mut ok = true;
        for (off, tok) in tokens(text) {
            let span = if exact {
                self.index.span(vs.offset + off, tok.len())
            } else {
                vs.clone()
            };
            match tok.parse::<f64>() {
                Ok(v) if v.is_finite() => {
                    if n < out.len() {
                        out[n] = v;
                    }
                }
                Ok(_) => {
                    ok = false;
                    let msg = format!("`{tok}` in `{attr}` of `<{}>` is not finite", el.name);
                    self.err("non-finite", &span, msg).expected = Some("a finite number".into());
                }
                Err(_) => {
                    ok = false;
                    let msg = format!("`{tok}` in `{attr}` of `<{}>` is not a number", el.name);
                    let d = self.err("bad-number", &span, msg);
                    d.expected = Some("a decimal number such as `0.25` or `-1e-3`".into());
                    if tok.contains("${") || tok.contains('$') {
                        d.hint = Some("unexpanded xacro expression: run xacro first".into());
                    } else if tok.contains(',') {
                        d.hint = Some("separate numbers with spaces, not commas".into());
                    }
                }
            }
            n += 1;
        }
        if n != count {
            let msg = format!("`{attr}` of `<{}>` has {n} number{}", el.name, plural(n));
            let exp = format!("{count} number{}", plural(count));
            self.err("wrong-count", vs, msg).expected = Some(exp);
            return None;
        }
        ok.then_some(out)
    }

    fn number(&mut self, el: &Element, attr: &str, required: bool) -> Option<f64> {
        self.numbers(el, attr, 1, required).map(|v| v[0])
    }

    /// Warn about attributes of `el` outside `known` (prefixed names are skipped).
    fn known_attrs(&mut self, el: &Element, known: &[&str]) {
        for a in &el.attrs {
            if a.name.contains(':') || a.name == "xmlns" || known.contains(&a.name.as_str()) {
                continue;
            }
            let msg = format!(
                "unknown attribute `{}` on `<{}>` is ignored",
                a.name, el.name
            );
            let hint = did_you_mean(&a.name, known.iter().copied());
            let d = self.warn("unknown-attribute", &a.name_span, msg);
            d.hint = hint;
        }
    }

    /// Warn about children of `el` outside `known`; error on repeats of `single`.
    fn known_children(&mut self, el: &Element, known: &[&str], single: &[&str]) {
        let mut seen: Vec<(&str, &Span)> = Vec::new();
        for c in &el.children {
            let name = c.name.as_str();
            if name.contains(':') {
                continue;
            }
            if !known.contains(&name) {
                let msg = format!("unknown element `<{name}>` in `<{}>` is ignored", el.name);
                let hint = did_you_mean(name, known.iter().copied());
                let d = self.warn("unknown-element", &c.name_span, msg);
                d.hint = hint;
                continue;
            }
            if single.contains(&name) {
                if let Some((_, first)) = seen.iter().find(|(n, _)| *n == name) {
                    let msg = format!(
                        "second `<{name}>` in `<{}>` (first at line {})",
                        el.name, first.line
                    );
                    self.err("duplicate-element", &c.span, msg).expected =
                        Some(format!("one `<{name}>`"));
                } else {
                    seen.push((name, &c.span));
                }
            }
        }
    }

    fn origin(&mut self, el: &Element) {
        self.known_attrs(el, &["xyz", "rpy", "quat_xyzw"]);
        self.numbers(el, "xyz", 3, false);
        self.numbers(el, "rpy", 3, false);
        self.numbers(el, "quat_xyzw", 4, false);
    }

    fn link(&mut self, el: &Element) -> LinkSpans {
        self.known_attrs(el, &["name", "type"]);
        let name = self.require_name(el);
        let mut spans = LinkSpans {
            name: name.map(|a| a.value.clone()).unwrap_or_default(),
            element: el.span.clone(),
            name_attr: el.attr("name").map(|a| a.value_span.clone()),
            inertial: None,
            mass: None,
            inertia: None,
            inertial_origin: None,
        };
        self.known_children(el, &LINK_CHILDREN, &["inertial"]);
        if let Some(inertial) = el.child("inertial") {
            spans.inertial = Some(inertial.span.clone());
            self.inertial(inertial, &mut spans);
        }
        for v in el.children_named("visual") {
            self.visual(v, true);
        }
        for v in el.children_named("collision") {
            self.visual(v, false);
        }
        spans
    }

    fn inertial(&mut self, el: &Element, spans: &mut LinkSpans) {
        self.known_children(
            el,
            &["origin", "mass", "inertia"],
            &["origin", "mass", "inertia"],
        );
        if let Some(o) = el.child("origin") {
            spans.inertial_origin = Some(o.span.clone());
            self.origin(o);
        }
        match el.child("mass") {
            Some(m) => {
                self.known_attrs(m, &["value"]);
                spans.mass = Some(
                    m.attr("value")
                        .map(|a| a.value_span.clone())
                        .unwrap_or_else(|| m.span.clone()),
                );
                // Its range is the tree's rule (`Tree::new`, reported as `negative-mass` or
                // `mass-out-of-range` at this value by `compile`).
                self.number(m, "value", true);
            }
            None => {
                self.err(
                    "missing-element",
                    &el.span,
                    "`<inertial>` has no `<mass>`".into(),
                )
                .expected = Some("`<mass value=\"...\"/>`".into());
            }
        }
        match el.child("inertia") {
            Some(i) => {
                spans.inertia = Some(i.span.clone());
                self.inertia(i);
            }
            None => {
                self.err(
                    "missing-element",
                    &el.span,
                    "`<inertial>` has no `<inertia>`".into(),
                )
                .expected =
                    Some("`<inertia ixx=... ixy=... ixz=... iyy=... iyz=... izz=.../>`".into());
            }
        }
    }

    fn inertia(&mut self, el: &Element) {
        const NAMES: [&str; 6] = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"];
        self.known_attrs(el, &NAMES);
        for name in NAMES {
            self.number(el, name, true);
        }
    }

    fn visual(&mut self, el: &Element, visual: bool) {
        if let Some(o) = el.child("origin") {
            self.origin(o);
        }
        if visual {
            for m in el.children_named("material") {
                self.material(m);
            }
        }
        let Some(g) = el.child("geometry") else {
            self.err(
                "missing-element",
                &el.span,
                format!("`<{}>` has no `<geometry>`", el.name),
            )
            .expected = Some("`<geometry>` with a box, cylinder, capsule, sphere or mesh".into());
            return;
        };
        let shapes: Vec<&Element> = g
            .children
            .iter()
            .filter(|c| {
                matches!(
                    c.name.as_str(),
                    "box" | "cylinder" | "capsule" | "sphere" | "mesh"
                )
            })
            .collect();
        if shapes.len() != 1 {
            let msg = if shapes.is_empty() {
                "`<geometry>` has no shape".to_string()
            } else {
                format!("`<geometry>` has {} shapes", shapes.len())
            };
            self.err("bad-geometry", &g.span, msg).expected = Some(
                "exactly one of `<box>`, `<cylinder>`, `<capsule>`, `<sphere>`, `<mesh>`".into(),
            );
        }
        for s in shapes {
            match s.name.as_str() {
                "box" => {
                    self.numbers(s, "size", 3, true);
                }
                "cylinder" | "capsule" => {
                    self.number(s, "radius", true);
                    self.number(s, "length", true);
                }
                "sphere" => {
                    self.number(s, "radius", true);
                }
                _ => {
                    self.require_attr(s, "filename");
                    self.numbers(s, "scale", 3, false);
                }
            }
        }
    }

    fn material(&mut self, el: &Element) {
        if let Some(c) = el.child("color") {
            self.numbers(c, "rgba", 4, true);
        }
        for t in el.children_named("texture") {
            if t.attr("filename").is_none() {
                self.textures.push(t.name_span.offset + t.name_span.len);
            }
        }
    }

    fn joint(&mut self, el: &Element) -> (JointSpans, NameRef, NameRef, NameRef) {
        self.known_attrs(el, &["name", "type"]);
        let name = self.require_name(el);
        let jtype = self.require_attr(el, "type");
        let mut spans = JointSpans {
            name: name.map(|a| a.value.clone()).unwrap_or_default(),
            element: el.span.clone(),
            name_attr: el.attr("name").map(|a| a.value_span.clone()),
            joint_type: el.attr("type").map(|a| a.value_span.clone()),
            parent: None,
            child: None,
            origin: None,
            axis: None,
            axis_xyz: None,
            limit: None,
            limit_upper: None,
            has_limit: false,
            mimic: None,
        };
        self.known_children(el, &JOINT_CHILDREN, &JOINT_CHILDREN);
        let jt = jtype.map(|a| (a.value.trim(), &a.value_span));
        if let Some((t, span)) = jt {
            self.joint_type(t, span);
        }
        let jt = jt.map(|(t, _)| t).unwrap_or("");
        let [parent, child] = ["parent", "child"].map(|tag| self.joint_link(el, tag, &spans.name));
        spans.parent = parent.as_ref().map(|p| p.1.clone());
        spans.child = child.as_ref().map(|p| p.1.clone());
        if let Some(o) = el.child("origin") {
            spans.origin = Some(o.span.clone());
            self.origin(o);
        }
        if let Some(a) = el.child("axis") {
            spans.axis = Some(a.span.clone());
            spans.axis_xyz = a.attr("xyz").map(|x| x.value_span.clone());
            self.axis(a);
        }
        match el.child("limit") {
            Some(l) => {
                spans.limit = Some(l.span.clone());
                spans.limit_upper = l.attr("upper").map(|x| x.value_span.clone());
                spans.has_limit = true;
                self.limit(l, jt, &spans.name);
            }
            None if matches!(jt, "revolute" | "prismatic") => {
                self.warn(
                    "no-limit",
                    &el.span,
                    format!(
                        "{jt} joint `{}` has no `<limit>`: treated as unlimited",
                        spans.name
                    ),
                )
                .expected = Some("`<limit lower=... upper=... effort=... velocity=.../>`".into());
            }
            None => {}
        }
        self.joint_extras(el);
        let mimic = el.child("mimic").and_then(|m| {
            spans.mimic = Some(m.span.clone());
            self.mimic(m, &spans.name)
        });
        (spans, parent, child, mimic)
    }

    /// `unknown-joint-type` (with a "did you mean") or `unsupported-joint-type`.
    fn joint_type(&mut self, t: &str, span: &Span) {
        match t {
            _ if !JOINT_TYPES.contains(&t) => {
                let hint = did_you_mean(t, JOINT_TYPES.iter().copied());
                let d = self.err(
                    "unknown-joint-type",
                    span,
                    format!("unknown joint type `{t}`"),
                );
                d.expected =
                    Some("revolute, continuous, prismatic, fixed, floating or planar".into());
                d.hint = hint;
            }
            "floating" | "planar" | "spherical" => {
                self.err(
                    "unsupported-joint-type",
                    span,
                    format!("joint type `{t}` is not supported"),
                )
                .expected = Some("revolute, continuous, prismatic or fixed".into());
            }
            _ => {}
        }
    }

    /// The link named by the joint's `<parent>` or `<child>` (`tag`) and where its name is.
    fn joint_link(&mut self, el: &Element, tag: &str, joint: &str) -> NameRef {
        match el.child(tag) {
            Some(p) => {
                self.known_attrs(p, &["link"]);
                self.require_attr(p, "link")
                    .map(|a| (a.value.trim().to_string(), a.value_span.clone()))
            }
            None => {
                self.err(
                    "missing-element",
                    &el.span,
                    format!("joint `{joint}` has no `<{tag}>`"),
                )
                .expected = Some(format!("`<{tag} link=\"...\"/>`"));
                None
            }
        }
    }

    /// `<axis xyz>`: three numbers (a zero axis is the tree's rule: `Tree::new`, reported as
    /// `zero-axis` at the value by `compile`).
    fn axis(&mut self, a: &Element) {
        self.known_attrs(a, &["xyz"]);
        self.numbers(a, "xyz", 3, true);
    }

    /// The numbers of `<dynamics>`, `<safety_controller>` and `<calibration>` (read by nothing
    /// here, but urdf-rs would drop a typo in them silently).
    fn joint_extras(&mut self, el: &Element) {
        if let Some(d) = el.child("dynamics") {
            self.known_attrs(d, &["damping", "friction"]);
            self.number(d, "damping", false);
            self.number(d, "friction", false);
        }
        if let Some(s) = el.child("safety_controller") {
            for a in [
                "soft_lower_limit",
                "soft_upper_limit",
                "k_position",
                "k_velocity",
            ] {
                self.number(s, a, false);
            }
        }
        if let Some(c) = el.child("calibration") {
            self.number(c, "rising", false);
            self.number(c, "falling", false);
        }
    }

    /// `<mimic>`: its numbers and the joint it names (the coupling is `compile`'s).
    fn mimic(&mut self, m: &Element, _joint: &str) -> NameRef {
        self.known_attrs(m, &["joint", "multiplier", "offset"]);
        self.number(m, "multiplier", false);
        self.number(m, "offset", false);
        self.require_attr(m, "joint")
            .map(|j| (j.value.trim().to_string(), j.value_span.clone()))
    }

    fn limit(&mut self, el: &Element, jt: &str, joint: &str) {
        self.known_attrs(
            el,
            &[
                "lower",
                "upper",
                "effort",
                "velocity",
                "acceleration",
                "deceleration",
                "jerk",
            ],
        );
        let lower = self.number(el, "lower", false);
        let upper = self.number(el, "upper", false);
        self.number(el, "effort", false);
        for a in ["acceleration", "deceleration", "jerk"] {
            self.number(el, a, false);
        }
        // urdf-rs requires velocity before URDF 1.2 (and fails without a position).
        self.number(el, "velocity", !self.v1_2);
        // Their order is the tree's rule (`Tree::new`, reported as `limit-order` at `upper`).
        if matches!(jt, "revolute" | "prismatic") && !self.v1_2 {
            for (a, v) in [("lower", &lower), ("upper", &upper)] {
                if v.is_none() && el.attr(a).is_none() {
                    self.warn(
                        "missing-limit-bound",
                        &el.span,
                        format!("joint `{joint}`: `<limit>` has no `{a}`: urdf-rs reads it as 0"),
                    )
                    .expected = Some(format!("`{a}=\"...\"`"));
                }
            }
        }
    }

    /// Names, references and tree shape.
    fn tree(
        &mut self,
        idx: &UrdfIndex,
        joint_links: &[(NameRef, NameRef)],
        mimics: &[(String, Span)],
    ) {
        let links = self.unique_names(
            idx.links
                .iter()
                .map(|l| (&l.name, l.name_attr.as_ref(), &l.element)),
            "link",
        );
        let joints = self.unique_names(
            idx.joints
                .iter()
                .map(|j| (&j.name, j.name_attr.as_ref(), &j.element)),
            "joint",
        );
        if idx.links.is_empty() {
            self.err("no-links", &idx.robot, "robot has no `<link>`".into())
                .expected = Some("at least one `<link name=\"...\">`".into());
            return;
        }
        let (parent_of, dangling) = self.resolve_joints(idx, joint_links, &links);
        self.unknown_mimics(mimics, &joints);
        self.cycles(idx, &parent_of);
        if !dangling {
            self.several_roots(idx, &parent_of, &links);
        }
    }

    /// The first element of each name (`duplicate-link` / `duplicate-joint` at the repeats);
    /// `items` are (name, its `name` value, the element) in document order.
    fn unique_names<'i>(
        &mut self,
        items: impl Iterator<Item = (&'i String, Option<&'i Span>, &'i Span)>,
        what: &str,
    ) -> HashMap<&'i str, usize> {
        let mut first: HashMap<&str, (usize, u32)> = HashMap::new();
        for (k, (name, name_attr, element)) in items.enumerate() {
            if name.is_empty() {
                continue;
            }
            if let Some(&(_, line)) = first.get(name.as_str()) {
                let span = name_attr.unwrap_or(element);
                let code = if what == "link" {
                    "duplicate-link"
                } else {
                    "duplicate-joint"
                };
                self.err(
                    code,
                    span,
                    format!("{what} `{name}` is defined twice (first at line {line})"),
                )
                .expected = Some(format!("unique {what} names"));
            } else {
                first.insert(name.as_str(), (k, element.line));
            }
        }
        first.into_iter().map(|(n, (k, _))| (n, k)).collect()
    }

    /// `parent_of[child link] = (joint, parent link)`, with `unknown-link` and
    /// `multiple-parents` errors; `true` when a joint's links are missing or unknown (the tree
    /// shape is then open, and several roots are not reported: they would only repeat that).
    fn resolve_joints(
        &mut self,
        idx: &UrdfIndex,
        joint_links: &[(NameRef, NameRef)],
        links: &HashMap<&str, usize>,
    ) -> (Vec<Option<(usize, usize)>>, bool) {
        let mut parent_of: Vec<Option<(usize, usize)>> = vec![None; idx.links.len()];
        let mut dangling = false;
        for (k, (parent, child)) in joint_links.iter().enumerate() {
            dangling |= parent.is_none() || child.is_none();
            let joint = idx.joints[k].name.as_str();
            let p = self.resolve_link(parent, links, joint);
            let c = self.resolve_link(child, links, joint);
            let (Some(p), Some(c)) = (p, c) else {
                dangling = true;
                continue;
            };
            let Some((_, cspan)) = child.as_ref() else {
                continue;
            };
            if let Some((other, _)) = parent_of[c] {
                let o = &idx.joints[other];
                self.err(
                    "multiple-parents",
                    cspan,
                    format!(
                        "link `{}` is the child of joint `{}` (line {}) and of joint `{joint}`",
                        idx.links[c].name, o.name, o.element.line
                    ),
                )
                .expected = Some("each link the child of at most one joint (a tree)".into());
                continue;
            }
            parent_of[c] = Some((k, p));
        }
        (parent_of, dangling)
    }

    /// The index of the link `r` names (`unknown-link` with a "did you mean" when none).
    fn resolve_link(
        &mut self,
        r: &NameRef,
        links: &HashMap<&str, usize>,
        joint: &str,
    ) -> Option<usize> {
        let (name, span) = r.as_ref()?;
        if let Some(&i) = links.get(name.as_str()) {
            return Some(i);
        }
        let hint = did_you_mean(name, links.keys().copied());
        let d = self.err(
            "unknown-link",
            span,
            format!("joint `{joint}` names link `{name}`, which is not defined"),
        );
        d.expected = Some("the name of a `<link>` in this file".into());
        d.hint = hint;
        None
    }

    /// `unknown-joint` warnings for mimics of joints not in the file.
    fn unknown_mimics(&mut self, mimics: &[(String, Span)], joints: &HashMap<&str, usize>) {
        for (name, span) in mimics {
            if !joints.contains_key(name.as_str()) {
                // A warning, not an error: the mimic is ignored anyway (the joint loads as an
                // independent coordinate), and published robots have such tags (Alex's Psyonic
                // hands mimic `index_q1`, a joint of another file); Pinocchio loads them.
                let hint = did_you_mean(name, joints.keys().copied());
                let d = self.warn(
                    "unknown-joint",
                    span,
                    format!(
                        "mimic names joint `{name}`, which is not defined (the mimic is ignored)"
                    ),
                );
                d.hint = hint;
            }
        }
    }

    /// `cycle` errors: walk up from every link; colour 0 unvisited, 1 on the current path,
    /// 2 done.
    fn cycles(&mut self, idx: &UrdfIndex, parent_of: &[Option<(usize, usize)>]) {
        let mut colour = vec![0u8; idx.links.len()];
        for start in 0..idx.links.len() {
            let mut path = Vec::new();
            let mut at = start;
            while colour[at] == 0 {
                colour[at] = 1;
                path.push(at);
                match parent_of[at] {
                    Some((_, p)) => at = p,
                    None => break,
                }
            }
            if colour[at] == 1 && parent_of[at].is_some() && path.contains(&at) {
                // The cycle is the path from `at` on; report at its last joint in the file.
                let pos = path.iter().position(|&x| x == at).unwrap_or(0);
                self.cycle(idx, parent_of, &path[pos..]);
            }
            for l in path {
                colour[l] = 2;
            }
        }
    }

    /// One `cycle` error for the links `cyc`, at the child of its last joint in the file.
    fn cycle(&mut self, idx: &UrdfIndex, parent_of: &[Option<(usize, usize)>], cyc: &[usize]) {
        let joint = cyc
            .iter()
            .filter_map(|&l| parent_of[l].map(|(j, _)| j))
            .max_by_key(|&j| idx.joints[j].element.offset);
        let Some(j) = joint else {
            return;
        };
        let names: Vec<&str> = cyc
            .iter()
            .rev()
            .map(|&l| idx.links[l].name.as_str())
            .collect();
        let js = &idx.joints[j];
        let span = js.child.as_ref().unwrap_or(&js.element);
        self.err(
            "cycle",
            span,
            format!("joints form a cycle through links {}", names.join(" -> ")),
        )
        .expected = Some("a tree of links".into());
    }

    /// `multiple-roots` at every root link after the first.
    fn several_roots(
        &mut self,
        idx: &UrdfIndex,
        parent_of: &[Option<(usize, usize)>],
        links: &HashMap<&str, usize>,
    ) {
        let mut roots = idx
            .links
            .iter()
            .enumerate()
            .filter(|(k, l)| parent_of[*k].is_none() && links.get(l.name.as_str()) == Some(k));
        let Some((_, first)) = roots.next() else {
            return;
        };
        let first_name = first.name.clone();
        let first_line = first.element.line;
        let rest: Vec<&LinkSpans> = roots.map(|(_, l)| l).collect();
        for l in rest {
            let span = l.name_attr.as_ref().unwrap_or(&l.element);
            self.err(
                "multiple-roots",
                span,
                format!(
                    "link `{}` has no parent joint, nor has `{first_name}` (line {first_line}): the robot has several roots",
                    l.name
                ),
            )
            .expected = Some("one root link; connect this link with a joint".into());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(text: &str) -> (Option<UrdfIndex>, Vec<(&'static str, u32, u32)>) {
        let idx = LineIndex::new("t.urdf", text);
        let (u, d) = scan(&idx, &xml::Limits::default());
        let v = d
            .iter()
            .map(|d| {
                let s = d
                    .span
                    .as_ref()
                    .map(|s| (s.line, s.column))
                    .unwrap_or((0, 0));
                (d.code, s.0, s.1)
            })
            .collect();
        (u, v)
    }

    const ARM: &str = r#"<?xml version="1.0"?>
<!-- generated -->
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="len" value="0.3"/>
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.15"/>
      <mass value="2"/>
      <inertia ixx="0.015" ixy="0" ixz="0" iyy="0.015" iyz="0" izz="0.001"/>
    </inertial>
    <visual><geometry><mesh filename="m.stl"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="50" velocity="3"/>
  </joint>
  <gazebo reference="upper"><mu1>0.2</mu1></gazebo>
  <transmission name="t"><type>x</type></transmission>
</robot>
"#;

    #[test]
    fn real_world_file_is_clean_and_indexed() {
        let (u, d) = run(ARM);
        assert_eq!(d, []);
        let u = u.unwrap();
        assert_eq!((u.robot.line, u.robot.column), (3, 1));
        let l = u.link("upper").unwrap();
        assert_eq!((l.element.line, l.element.column), (7, 3));
        assert_eq!(
            l.name_attr.as_ref().map(|s| (s.line, s.column)),
            Some((7, 15))
        );
        assert_eq!(l.mass.as_ref().map(|s| (s.line, s.column)), Some((10, 20)));
        assert_eq!(l.inertia.as_ref().map(|s| s.line), Some(11));
        assert_eq!(l.inertial_origin.as_ref().map(|s| s.line), Some(9));
        assert_eq!(l.inertial.as_ref().map(|s| s.line), Some(8));
        let b = u.link("base").unwrap();
        assert_eq!((b.inertial.clone(), b.mass.clone()), (None, None));
        let j = u.joint("shoulder").unwrap();
        assert_eq!(
            j.joint_type.as_ref().map(|s| (s.line, s.column)),
            Some((15, 32))
        );
        assert_eq!(
            j.parent.as_ref().map(|s| (s.line, s.column)),
            Some((16, 19))
        );
        assert_eq!(j.child.as_ref().map(|s| (s.line, s.column)), Some((17, 18)));
        assert_eq!(j.origin.as_ref().map(|s| s.line), Some(18));
        assert_eq!(j.axis.as_ref().map(|s| s.line), Some(19));
        assert_eq!(j.limit.as_ref().map(|s| s.line), Some(20));
        assert!(j.has_limit);
        assert_eq!(j.mimic, None);
        assert!(u.joint("elbow").is_none());
        assert_eq!(u.links.len(), 2);
        assert_eq!(u.joints.len(), 1);
    }

    #[test]
    fn token_columns_are_exact_across_lines_and_entities() {
        let text = "<robot name='r'><link name='a'/><link name='b'/>\n<joint name='j' type='fixed'><parent link='a'/><child link='b'/>\n<origin xyz='0\n   1 x'/></joint></robot>";
        let (_, d) = run(text);
        assert_eq!(d, [("bad-number", 4, 6)]);
        // With a reference in the raw text the token is placed at the value start.
        let text = "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='fixed'><parent link='a'/><child link='b'/><origin xyz='0 &#49; q'/></joint></robot>";
        let (_, d) = run(text);
        assert_eq!(d, [("bad-number", 1, 126)]);
    }

    #[test]
    fn xml_errors_and_wrong_root_give_no_index() {
        let (u, d) = run("<robot name='r'><link name='a'></robot>");
        assert!(u.is_none());
        assert_eq!(d, [("malformed-xml", 1, 32)]);
        let (u, d) = run("<sdf/>");
        assert!(u.is_none());
        assert_eq!(d, [("wrong-root", 1, 2)]);
        let (u, d) = run("<robot/>");
        assert!(u.is_some());
        assert_eq!(d, [("missing-attribute", 1, 1), ("no-links", 1, 1)]);
    }

    #[test]
    fn urdf_1_2_limits_need_no_velocity_or_bounds() {
        let body = "<link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/><child link='b'/><limit effort='1'/></joint></robot>";
        let (_, d) = run(&format!("<robot name='r' version='1.2'>{body}"));
        assert_eq!(d, []);
        let (_, d) = run(&format!("<robot name='r'>{body}"));
        let codes: Vec<&str> = d.iter().map(|x| x.0).collect();
        assert_eq!(
            codes,
            [
                "missing-attribute",
                "missing-limit-bound",
                "missing-limit-bound"
            ]
        );
    }

    #[test]
    fn tokens_carry_offsets() {
        let t: Vec<(usize, &str)> = tokens(" 1\t 2.5\r\n-3 ").collect();
        assert_eq!(t, [(1, "1"), (4, "2.5"), (9, "-3")]);
    }

    mod fuzz {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            #![proptest_config(ProptestConfig::with_cases(1000))]
            #[test]
            fn mutated_urdf_does_not_panic(
                edits in proptest::collection::vec((0usize..1200, 0usize..3, "[<>/=&;'\" a-z0-9.\\-\u{e9}]{0,3}"), 1..6)
            ) {
                let mut s = ARM.to_string();
                for (pos, kind, ins) in edits {
                    let mut p = pos % (s.len() + 1);
                    while !s.is_char_boundary(p) { p -= 1; }
                    let mut q = (p + kind).min(s.len());
                    while !s.is_char_boundary(q) { q -= 1; }
                    s.replace_range(p..q, &ins);
                }
                let _ = run(&s);
            }
        }
    }
}
