//! OpenSim joints to URDF joints. Each OpenSim joint (its six transform axes, see
//! [`crate::osim::joints`]) becomes a chain: the parent offset frame, the translations (along
//! their axes in the parent offset frame), the rotations (body-fixed, in order), the inverse of
//! the child offset frame. An axis that is its coordinate's identity is a URDF joint named
//! after the coordinate; one that is another function of a coordinate is a coupled joint
//! `<joint>_<axis>` (a `<coupling>` in the muscle file, FORMATS.md); a constant axis, or one
//! whose coordinate is locked, folds into the next joint's origin. Consecutive fixed
//! transforms are composed into one origin, so a PinJoint between identity frames is one
//! revolute joint.
//!
//! Frames: OpenSim's `orientation` and `xyz_body_rotation` are body-fixed X-Y-Z angles
//! (R = Rx(a) Ry(b) Rz(c)); URDF's `rpy` is fixed-axis roll-pitch-yaw (R = Rz(y) Ry(p) Rx(r));
//! [`rpy`] converts through the rotation matrix.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::diagnostics::{Diagnostic, Diagnostics};
use crate::osim::function::FunctionSpec;
use crate::osim::{Frame, Joint, Motion, Osim, TransformAxis};

/// A URDF joint kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Fixed,
    Revolute,
    Prismatic,
}

/// One URDF joint of the output.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfJoint {
    pub name: String,
    pub kind: Kind,
    pub parent: String,
    pub child: String,
    /// Origin in the parent link: translation (m) and URDF rpy (rad).
    pub xyz: [f64; 3],
    pub rpy: [f64; 3],
    /// Unit axis in the joint frame.
    pub axis: [f64; 3],
    /// Lower and upper limit (rad or m).
    pub limits: [f64; 2],
    /// For a coupled joint: the independent coordinate and the function.
    pub coupling: Option<(String, FunctionSpec)>,
    /// The OpenSim joint it comes from.
    pub source: String,
}

/// What the importer decided for each coordinate.
#[derive(Clone, Debug, PartialEq)]
pub enum CoordinateFate {
    /// A URDF joint of that name.
    Joint,
    /// Dependent on another coordinate (a CoordinateCouplerConstraint).
    Coupled { independent: String },
    /// Held at a value (`--lock`, or the welded base).
    Fixed { value: f64, why: String },
}

/// The inputs of [`build`] besides the model.
pub struct ChainInput<'a> {
    pub osim: &'a Osim,
    /// The joints kept (indices into `osim.joints`).
    pub joints: &'a [usize],
    /// Coordinates held at a value, with the reason.
    pub fixed: &'a BTreeMap<String, (f64, String)>,
}

/// Dependent coordinate -> (independent, function), from the coupler constraints.
fn couplers(o: &Osim) -> BTreeMap<&str, (&str, &FunctionSpec)> {
    o.couplers
        .iter()
        .map(|c| {
            (
                c.dependent.as_str(),
                (c.independent.as_str(), &c.function.spec),
            )
        })
        .collect()
}

/// The URDF joints of the kept OpenSim joints, and each coordinate's fate.
pub fn build(
    input: &ChainInput,
    d: &mut Diagnostics,
) -> (Vec<UrdfJoint>, BTreeMap<String, CoordinateFate>) {
    let mut out = Vec::new();
    let mut fates = BTreeMap::new();
    let coupled = couplers(input.osim);
    for &j in input.joints {
        let joint = &input.osim.joints[j];
        let mut chain = Chain {
            joint,
            input,
            coupled: &coupled,
            pending: frame_iso(&joint.parent),
            link: link_name(&joint.parent.body),
            out: Vec::new(),
        };
        let mut order: Vec<&TransformAxis> = joint
            .axes
            .iter()
            .filter(|a| a.motion == Motion::Translational)
            .collect();
        order.extend(joint.axes.iter().filter(|a| a.motion == Motion::Rotational));
        for axis in order {
            chain.axis(axis, &mut fates, d);
        }
        chain.finish();
        out.extend(chain.out);
    }
    (out, fates)
}

/// The URDF link of an OpenSim body (the ground is `ground`).
pub fn link_name(body: &str) -> String {
    body.to_string()
}

struct Chain<'a> {
    joint: &'a Joint,
    input: &'a ChainInput<'a>,
    coupled: &'a BTreeMap<&'a str, (&'a str, &'a FunctionSpec)>,
    /// The fixed transform not yet placed in a joint origin.
    pending: Isometry3<f64>,
    /// The link the next joint hangs from.
    link: String,
    out: Vec<UrdfJoint>,
}

impl Chain<'_> {
    /// Place one transform axis: a moving joint, or a fixed transform folded into `pending`.
    fn axis(
        &mut self,
        a: &TransformAxis,
        fates: &mut BTreeMap<String, CoordinateFate>,
        d: &mut Diagnostics,
    ) {
        let Some(c) = a.coordinate.as_deref() else {
            match a.function.spec.constant() {
                Some(v) => self.fold(a, v),
                None => d.push(
                    Diagnostic::error(
                        "unsupported-function",
                        Some(a.function.span.clone()),
                        format!(
                            "`{}` of joint `{}` varies but names no coordinate",
                            a.name, self.joint.name
                        ),
                    )
                    .with_expected("a constant, or a function of a coordinate"),
                ),
            }
            return;
        };
        if let Some((value, why)) = self.input.fixed.get(c) {
            fates.insert(
                c.to_string(),
                CoordinateFate::Fixed {
                    value: *value,
                    why: why.clone(),
                },
            );
            self.fold(a, a.function.function.eval(*value).value);
            return;
        }
        if let Some(&(indep, g)) = self.coupled.get(c) {
            self.coupled_axis(a, c, indep, g, fates, d);
            return;
        }
        if a.function.spec.is_identity() && !fates.contains_key(c) {
            fates.insert(c.to_string(), CoordinateFate::Joint);
            self.moving(a, c.to_string(), None);
        } else {
            let name = format!("{}_{}", self.joint.name, a.name);
            self.moving(a, name, Some((c.to_string(), a.function.spec.clone())));
        }
    }

    /// An axis of a coupler's dependent coordinate `c = g(indep)`.
    fn coupled_axis(
        &mut self,
        a: &TransformAxis,
        c: &str,
        indep: &str,
        g: &FunctionSpec,
        fates: &mut BTreeMap<String, CoordinateFate>,
        d: &mut Diagnostics,
    ) {
        if let Some((value, _)) = self.input.fixed.get(indep) {
            let gv = crate::osim::function::build(g)
                .map(|f| f.eval(*value).value)
                .unwrap_or(f64::NAN);
            self.fold(a, a.function.function.eval(gv).value);
            return;
        }
        // `c = indep` exactly (leg6dof9musc's patella): an axis f(c) is f(indep).
        if g.is_identity() {
            let first = !fates.contains_key(c);
            fates.insert(
                c.to_string(),
                CoordinateFate::Coupled {
                    independent: indep.to_string(),
                },
            );
            let name = if first && a.function.spec.is_identity() {
                c.to_string()
            } else {
                format!("{}_{}", self.joint.name, a.name)
            };
            self.moving(a, name, Some((indep.to_string(), a.function.spec.clone())));
            return;
        }
        if !a.function.spec.is_identity() || fates.contains_key(c) {
            d.push(
                Diagnostic::error(
                    "coupling-chain",
                    Some(a.function.span.clone()),
                    format!(
                        "`{}` of joint `{}` is a function of `{c}`, itself coupled to `{indep}`",
                        a.name, self.joint.name
                    ),
                )
                .with_expected("axes of a coupled coordinate that are its identity")
                .with_hint("compose the two functions in OpenSim, then import"),
            );
            return;
        }
        fates.insert(
            c.to_string(),
            CoordinateFate::Coupled {
                independent: indep.to_string(),
            },
        );
        self.moving(a, c.to_string(), Some((indep.to_string(), g.clone())));
    }

    /// Fold a fixed displacement `v` (rad or m) along axis `a` into `pending`.
    fn fold(&mut self, a: &TransformAxis, v: f64) {
        if v == 0.0 {
            return;
        }
        self.pending *= axis_iso(a, v);
    }

    fn moving(
        &mut self,
        a: &TransformAxis,
        name: String,
        coupling: Option<(String, FunctionSpec)>,
    ) {
        let child = format!("{}_{}", self.joint.name, a.name);
        let limits = self.limits(&name, &coupling);
        let (xyz, rpy) = xyz_rpy(&self.pending);
        self.out.push(UrdfJoint {
            name,
            kind: match a.motion {
                Motion::Rotational => Kind::Revolute,
                Motion::Translational => Kind::Prismatic,
            },
            parent: std::mem::replace(&mut self.link, child.clone()),
            child,
            xyz,
            rpy,
            axis: a.axis,
            limits,
            coupling,
            source: self.joint.name.clone(),
        });
        self.pending = Isometry3::identity();
    }

    /// The joint's range: its coordinate's, or the coupling function's over the independent
    /// coordinate's range (sampled at 257 points).
    fn limits(&self, name: &str, coupling: &Option<(String, FunctionSpec)>) -> [f64; 2] {
        let range_of = |c: &str| {
            self.input
                .osim
                .coordinates()
                .find(|x| x.name == c)
                .map(|x| x.range)
                .unwrap_or([-std::f64::consts::PI, std::f64::consts::PI])
        };
        let Some((indep, f)) = coupling else {
            return range_of(name);
        };
        let [lo, hi] = range_of(indep);
        let Ok(f) = crate::osim::function::build(f) else {
            return [lo, hi];
        };
        let mut r = [f64::INFINITY, f64::NEG_INFINITY];
        for i in 0..=256 {
            let v = f.eval(lo + (hi - lo) * f64::from(i) / 256.0).value;
            r = [r[0].min(v), r[1].max(v)];
        }
        r
    }

    /// Close the chain at the child body (a fixed joint when a transform remains, or when the
    /// OpenSim joint moves nothing).
    fn finish(&mut self) {
        self.pending *= frame_iso(&self.joint.child).inverse();
        let body = link_name(&self.joint.child.body);
        let identity = is_identity(&self.pending);
        if let (true, Some(last)) = (identity, self.out.last_mut()) {
            last.child = body;
            return;
        }
        let name = if self.out.is_empty() {
            self.joint.name.clone()
        } else {
            format!("{}_offset", self.joint.name)
        };
        let (xyz, rpy) = xyz_rpy(&self.pending);
        self.out.push(UrdfJoint {
            name,
            kind: Kind::Fixed,
            parent: self.link.clone(),
            child: body,
            xyz,
            rpy,
            axis: [1.0, 0.0, 0.0],
            limits: [0.0, 0.0],
            coupling: None,
            source: self.joint.name.clone(),
        });
    }
}

fn is_identity(t: &Isometry3<f64>) -> bool {
    t.translation.vector == Vector3::zeros() && t.rotation == UnitQuaternion::identity()
}

/// The displacement `v` along (translation) or about (rotation) an axis.
fn axis_iso(a: &TransformAxis, v: f64) -> Isometry3<f64> {
    let axis = Vector3::new(a.axis[0], a.axis[1], a.axis[2]);
    match a.motion {
        Motion::Translational => {
            Isometry3::from_parts(Translation3::from(axis * v), UnitQuaternion::identity())
        }
        Motion::Rotational => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Unit::new_unchecked(axis), v),
        ),
    }
}

/// OpenSim's body-fixed X-Y-Z rotation R = Rx(a) Ry(b) Rz(c).
pub fn body_xyz(o: [f64; 3]) -> UnitQuaternion<f64> {
    let r =
        |axis: Vector3<f64>, v: f64| UnitQuaternion::from_axis_angle(&Unit::new_unchecked(axis), v);
    r(Vector3::x(), o[0]) * r(Vector3::y(), o[1]) * r(Vector3::z(), o[2])
}

/// A frame's pose in its body.
pub fn frame_iso(f: &Frame) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(Vector3::from(f.translation)),
        body_xyz(f.orientation),
    )
}

/// URDF's rpy of a rotation (R = Rz(y) Ry(p) Rx(r)).
pub fn rpy(q: &UnitQuaternion<f64>) -> [f64; 3] {
    let (r, p, y) = q.euler_angles();
    [r, p, y].map(|v| if v == 0.0 { 0.0 } else { v })
}

/// A pose as URDF's origin.
pub fn xyz_rpy(t: &Isometry3<f64>) -> ([f64; 3], [f64; 3]) {
    let v = t.translation.vector;
    (
        [v.x, v.y, v.z].map(|x| if x == 0.0 { 0.0 } else { x }),
        rpy(&t.rotation),
    )
}
