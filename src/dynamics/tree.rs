//! The kinematic tree: bodies in parent-first order, each with the joint that connects it to its
//! parent, its placement and its inertia.

use super::inertia::{self, Adjustment, InertiaPolicy, InertiaProblem};
use super::spatial::{mat_vec, skew, Force, Motion, SpatialInertia, Transform};
use nalgebra::{Isometry3, Matrix3, Unit, Vector3};
use std::collections::HashMap;
use std::fmt;

/// The motion a joint allows between its parent link and its child link.
///
/// The axis is a unit vector in the joint frame (= the child link frame, URDF convention).
#[derive(Clone, Debug, PartialEq)]
pub enum JointKind {
    /// No motion, no coordinate.
    Fixed,
    /// Rotation by `q` (rad) about `axis`, right-handed. URDF `continuous` joints are revolute
    /// joints without limits.
    Revolute {
        /// Rotation axis in the joint frame (unitless, unit length).
        axis: Unit<Vector3<f64>>,
    },
    /// Translation by `q` (m) along `axis`.
    Prismatic {
        /// Translation axis in the joint frame (unitless, unit length).
        axis: Unit<Vector3<f64>>,
    },
}

/// One link of the tree and the joint connecting it to its parent.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Link name.
    pub name: String,
    /// Parent body index (always smaller than this body's index); `None` only for the root.
    pub parent: Option<usize>,
    /// Name of the joint from the parent (empty for the root).
    pub joint_name: String,
    /// Joint frame in the parent link frame at q = 0 (URDF joint `<origin>`), m and rad.
    pub placement: Isometry3<f64>,
    /// Joint type and axis.
    pub joint: JointKind,
    /// Coordinate index of the joint; `None` for fixed joints and the root.
    pub coordinate: Option<usize>,
    /// Position limits (lower, upper) in rad or m; `None` when unlimited.
    pub limits: Option<(f64, f64)>,
    /// Mass, kg (≥ 0).
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass in link axes, kg·m² (symmetric positive semi-definite,
    /// principal moments obeying the triangle inequality).
    pub inertia_com: Matrix3<f64>,
}

/// Which element of the model an error is about.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TreeElement {
    /// A link, by name.
    Link(String),
    /// A joint, by name.
    Joint(String),
    /// The model as a whole.
    Robot,
}

/// Which field of the element an error is about (URDF element or attribute).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TreeField {
    /// The `name` attribute.
    Name,
    /// `<parent link>` of a joint, or `Body::parent`.
    Parent,
    /// `<child link>` of a joint.
    Child,
    /// The joint `type` attribute.
    Type,
    /// `<axis xyz>`.
    Axis,
    /// `<limit lower upper>`.
    Limit,
    /// `<origin>` of a joint.
    Origin,
    /// `<inertial><mass value>`.
    Mass,
    /// `<inertial><origin>`.
    InertialOrigin,
    /// `<inertial><inertia>`.
    Inertia,
    /// `Body::coordinate` (trees built by hand).
    Coordinate,
}

/// What is wrong.
#[derive(Clone, Debug, PartialEq)]
pub enum TreeErrorKind {
    /// A second link or joint with the same name.
    DuplicateName,
    /// A joint names a link that does not exist.
    MissingLink {
        /// The link name the joint gives.
        link: String,
    },
    /// A link is the child of more than one joint (the second joint is reported).
    SeveralParents {
        /// The link.
        link: String,
    },
    /// Every link is some joint's child.
    NoRoot,
    /// More than one link is no joint's child.
    SeveralRoots {
        /// All root links.
        roots: Vec<String>,
    },
    /// The link is not reachable from the root: it sits on a cycle of joints.
    Cycle,
    /// Joint types this module does not simulate (floating, planar, spherical).
    UnsupportedJointType {
        /// The URDF type name.
        joint_type: String,
    },
    /// Zero-length or non-finite joint axis.
    InvalidAxis {
        /// The axis as given.
        xyz: [f64; 3],
    },
    /// Lower limit above upper limit, or a NaN limit.
    LimitOrder {
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// Negative or non-finite mass.
    InvalidMass {
        /// The mass, kg.
        mass: f64,
    },
    /// A mass above [`MAX_MASS`].
    MassAboveMaximum {
        /// The mass, kg.
        mass: f64,
    },
    /// A non-finite number in a pose or inertia.
    NonFinite,
    /// The inertia is refused by the rule of [`inertia::admit`] (its one owner): non-finite,
    /// not symmetric, a negative principal moment or a triangle violation beyond round-off.
    Inertia(InertiaProblem),
    /// Hand-built tree: the root has a parent or joint, a body's parent index is not smaller than
    /// its own, a coordinate is missing, repeated or out of range.
    Structure {
        /// What rule was broken.
        rule: &'static str,
    },
}

/// A problem found while building a `Tree`, naming the element and field so a caller can point
/// at the line in the source file.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeError {
    /// The offending element.
    pub element: TreeElement,
    /// The offending field of it.
    pub field: TreeField,
    /// What is wrong.
    pub kind: TreeErrorKind,
}

impl fmt::Display for TreeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.element {
            TreeElement::Link(n) => write!(f, "link `{n}`")?,
            TreeElement::Joint(n) => write!(f, "joint `{n}`")?,
            TreeElement::Robot => write!(f, "robot")?,
        }
        write!(f, " ({:?}): ", self.field)?;
        match &self.kind {
            TreeErrorKind::DuplicateName => write!(f, "name used twice"),
            TreeErrorKind::MissingLink { link } => write!(f, "no link named `{link}`"),
            TreeErrorKind::SeveralParents { link } => {
                write!(f, "link `{link}` is already the child of another joint")
            }
            TreeErrorKind::NoRoot => write!(f, "no root link: every link is a joint's child"),
            TreeErrorKind::SeveralRoots { roots } => {
                write!(f, "several root links: {}", roots.join(", "))
            }
            TreeErrorKind::Cycle => write!(f, "link is on a cycle, unreachable from the root"),
            TreeErrorKind::UnsupportedJointType { joint_type } => write!(
                f,
                "joint type `{joint_type}` is not supported (revolute, continuous, prismatic, \
                 fixed are)"
            ),
            TreeErrorKind::InvalidAxis { xyz } => {
                write!(f, "axis {xyz:?} is zero or not finite")
            }
            TreeErrorKind::LimitOrder { lower, upper } => {
                write!(f, "lower limit {lower} is above upper limit {upper}")
            }
            TreeErrorKind::InvalidMass { mass } => {
                write!(f, "mass {mass} kg is negative or not finite")
            }
            TreeErrorKind::MassAboveMaximum { mass } => write!(
                f,
                "mass {mass:e} kg is above the largest mass musclesim simulates ({MAX_MASS:e} kg)"
            ),
            TreeErrorKind::NonFinite => write!(f, "value is not finite"),
            TreeErrorKind::Inertia(problem) => write_inertia_problem(f, problem),
            TreeErrorKind::Structure { rule } => write!(f, "{rule}"),
        }
    }
}

impl std::error::Error for TreeError {}

fn write_inertia_problem(f: &mut fmt::Formatter<'_>, problem: &InertiaProblem) -> fmt::Result {
    match problem {
        InertiaProblem::NonFinite => write!(f, "value is not finite"),
        InertiaProblem::NotSymmetric { .. } => write!(f, "an inertia tensor must be symmetric"),
        InertiaProblem::NotPositiveSemiDefinite {
            principal: [a, b, c],
            tolerance,
        } => write!(
            f,
            "inertia is not positive semi-definite: principal moments {a:.6e}, {b:.6e}, \
             {c:.6e} kg m² (round-off tolerance {tolerance:.1e} kg m²)"
        ),
        InertiaProblem::TriangleInequality {
            principal: [a, b, c],
            tolerance,
        } => write!(
            f,
            "principal moments {a:.6e} + {b:.6e} < {c:.6e} kg m² break the triangle \
             inequality by {:.3e} kg m² (round-off tolerance {tolerance:.1e} kg m²)",
            c - a - b
        ),
    }
}

/// A non-fatal remark from building a tree.
#[derive(Clone, Debug, PartialEq)]
pub enum TreeWarning {
    /// A `<mimic>` joint was made an independent coordinate.
    MimicIgnored {
        /// The mimicking joint.
        joint: String,
        /// The joint it mimics.
        leader: String,
    },
    /// A link's principal moments break the triangle inequality (no rigid body has them);
    /// kept as written because the policy was [`InertiaPolicy::KeepTriangleViolation`].
    InertiaTriangleInequality {
        /// The link.
        link: String,
        /// Principal moments, kg·m².
        principal: [f64; 3],
    },
    /// A link's inertia broke the rule beyond round-off and was projected onto the physical
    /// tensors with the same principal axes ([`InertiaPolicy::Balance`]).
    InertiaBalanced {
        /// The link.
        link: String,
        /// Principal moments as written, ascending, kg·m².
        before: [f64; 3],
        /// Principal moments used, ascending, kg·m².
        after: [f64; 3],
        /// `‖ΔI‖_F / ‖I‖_F`.
        relative_change: f64,
    },
}

/// The largest body mass accepted, kg: far above any body or machine a URDF describes (a
/// large ship is about 1e8 kg), and far below where products of masses, lengths and speeds
/// overflow (a mass of 1e308 kg overflowed the articulated inertias and was reported as an
/// axis that moves none).
pub const MAX_MASS: f64 = 1e9;

/// How far from 1 the length of a moving joint's axis may be (a `Unit` built by normalising
/// is within a few ulps; a zero or tiny axis given as written is not).
const AXIS_LENGTH_TOLERANCE: f64 = 1e-9;

/// Checks a body's mass and applies the inertia rule ([`inertia::admit`], its one owner) to
/// its inertia about the centre of mass: the tensor to use and a warning when it was balanced or
/// kept, or the problems found.
pub(crate) fn check_inertia(
    link: &str,
    mass: f64,
    com: &Vector3<f64>,
    inertia: &Matrix3<f64>,
    policy: InertiaPolicy,
) -> Result<(Matrix3<f64>, Option<TreeWarning>), Vec<TreeError>> {
    let mut errors = Vec::new();
    let err = |field, kind| TreeError {
        element: TreeElement::Link(link.to_string()),
        field,
        kind,
    };
    if !(mass.is_finite() && mass >= 0.0) {
        errors.push(err(TreeField::Mass, TreeErrorKind::InvalidMass { mass }));
    } else if mass > MAX_MASS {
        errors.push(err(
            TreeField::Mass,
            TreeErrorKind::MassAboveMaximum { mass },
        ));
    }
    if !com.iter().all(|c| c.is_finite()) {
        errors.push(err(TreeField::InertialOrigin, TreeErrorKind::NonFinite));
    }
    let admitted = match inertia::admit(mass, inertia, policy) {
        Ok(a) => Some(a),
        Err(problem) => {
            errors.push(err(TreeField::Inertia, TreeErrorKind::Inertia(problem)));
            None
        }
    };
    match admitted {
        Some(a) if errors.is_empty() => {
            let warning = match a.adjustment {
                Adjustment::None | Adjustment::RoundOff => None,
                Adjustment::Balanced {
                    before,
                    after,
                    relative_change,
                } => Some(TreeWarning::InertiaBalanced {
                    link: link.to_string(),
                    before,
                    after,
                    relative_change,
                }),
                Adjustment::KeptTriangleViolation { principal } => {
                    Some(TreeWarning::InertiaTriangleInequality {
                        link: link.to_string(),
                        principal,
                    })
                }
            };
            Ok((a.inertia, warning))
        }
        _ => Err(errors),
    }
}

fn structure(element: TreeElement, field: TreeField, rule: &'static str) -> TreeError {
    TreeError {
        element,
        field,
        kind: TreeErrorKind::Structure { rule },
    }
}

/// The rules `Tree::new` checks body by body, with what they need across bodies.
struct BodyCheck {
    /// The body of each coordinate (`usize::MAX` until one claims it).
    coordinate_body: Vec<usize>,
    link_names: HashMap<String, usize>,
    joint_names: HashMap<String, usize>,
    errors: Vec<TreeError>,
}

impl BodyCheck {
    /// Unique names; the root has no parent, a fixed joint and no coordinate; every other
    /// body's parent comes before it; non-fixed joints, and only they, have coordinates, each
    /// once.
    fn names_and_structure(&mut self, i: usize, b: &Body) {
        let link = || TreeElement::Link(b.name.clone());
        let joint = || TreeElement::Joint(b.joint_name.clone());
        if self.link_names.insert(b.name.clone(), i).is_some() {
            self.errors.push(TreeError {
                element: link(),
                field: TreeField::Name,
                kind: TreeErrorKind::DuplicateName,
            });
        }
        if i == 0 {
            if b.parent.is_some() || !matches!(b.joint, JointKind::Fixed) || b.coordinate.is_some()
            {
                self.errors.push(structure(
                    link(),
                    TreeField::Parent,
                    "the root body must have no parent, a fixed joint and no coordinate",
                ));
            }
            return;
        }
        if self.joint_names.insert(b.joint_name.clone(), i).is_some() {
            self.errors.push(TreeError {
                element: joint(),
                field: TreeField::Name,
                kind: TreeErrorKind::DuplicateName,
            });
        }
        if !matches!(b.parent, Some(p) if p < i) {
            self.errors.push(structure(
                link(),
                TreeField::Parent,
                "a body's parent must come before it",
            ));
        }
        let nq = self.coordinate_body.len();
        match (&b.joint, b.coordinate) {
            (JointKind::Fixed, None) => {}
            (JointKind::Fixed, Some(_)) => self.errors.push(structure(
                joint(),
                TreeField::Coordinate,
                "a fixed joint has no coordinate",
            )),
            (_, Some(c)) if c < nq && self.coordinate_body[c] == usize::MAX => {
                self.coordinate_body[c] = i
            }
            (_, _) => self.errors.push(structure(
                joint(),
                TreeField::Coordinate,
                "a moving joint needs a coordinate in 0..nq not used by another joint",
            )),
        }
    }

    /// A finite unit axis, a finite placement, ordered limits (the inertia rule is
    /// [`check_inertia`]).
    fn physical(&mut self, b: &Body) {
        self.errors.extend(joint_errors(b));
    }
}

/// The physical rules of the joint above body `b`: a moving joint's axis is a finite unit
/// vector (a reader that cannot normalise an axis, zero or below 1e-12 long, hands it over as
/// written for this rule to refuse), the placement is finite, limits are ordered and not NaN.
/// With [`check_inertia`] these are the rules of physical validity, and [`Tree::new`] their one
/// owner; [`physical_errors`] applies them to a body a reader could not place in a tree.
fn joint_errors(b: &Body) -> Vec<TreeError> {
    let mut errors = Vec::new();
    let joint = || TreeElement::Joint(b.joint_name.clone());
    if let JointKind::Revolute { axis } | JointKind::Prismatic { axis } = &b.joint {
        let unit = axis.iter().all(|c| c.is_finite())
            && (axis.norm() - 1.0).abs() <= AXIS_LENGTH_TOLERANCE;
        if !unit {
            errors.push(TreeError {
                element: joint(),
                field: TreeField::Axis,
                kind: TreeErrorKind::InvalidAxis {
                    xyz: [axis.x, axis.y, axis.z],
                },
            });
        }
    }
    let p = &b.placement;
    if !(p.translation.vector.iter().all(|c| c.is_finite())
        && p.rotation.coords.iter().all(|c| c.is_finite()))
    {
        errors.push(TreeError {
            element: joint(),
            field: TreeField::Origin,
            kind: TreeErrorKind::NonFinite,
        });
    }
    if let Some((lower, upper)) = b.limits {
        if lower.is_nan() || upper.is_nan() || lower > upper {
            errors.push(TreeError {
                element: joint(),
                field: TreeField::Limit,
                kind: TreeErrorKind::LimitOrder { lower, upper },
            });
        }
    }
    errors
}

/// The physical errors of one body and the joint above it, by the rules [`Tree::new`] applies
/// (joint axis, placement and limits; mass, centre of mass and inertia under `policy`), for a
/// reader whose bodies cannot form a tree (a cycle, a missing link): it still reports every
/// error, decided by the same code.
pub(crate) fn physical_errors(b: &Body, policy: InertiaPolicy) -> Vec<TreeError> {
    let mut errors = joint_errors(b);
    if let Err(e) = check_inertia(&b.name, b.mass, &b.com, &b.inertia_com, policy) {
        errors.extend(e);
    }
    errors
}

/// The constants of body `i` the algorithms use.
fn body_constants(i: usize, b: &Body) -> BodyConstants {
    BodyConstants::new(
        b.parent.unwrap_or(0),
        Transform {
            rotation: *b.placement.rotation.to_rotation_matrix().matrix(),
            translation: b.placement.translation.vector,
        },
        SpatialInertia::rigid(b.mass, &b.com, &b.inertia_com),
        match &b.joint {
            JointKind::Fixed => JointMotion::Fixed,
            JointKind::Revolute { axis } => JointMotion::Revolute(axis.into_inner()),
            JointKind::Prismatic { axis } => JointMotion::Prismatic(axis.into_inner()),
        },
        b.coordinate.unwrap_or(usize::MAX),
        i,
    )
}

/// The joint's motion, pre-digested for the algorithms.
#[derive(Clone, Copy, Debug)]
pub(crate) enum JointMotion {
    Fixed,
    Revolute(Vector3<f64>),
    Prismatic(Vector3<f64>),
}

/// Per-body constants the algorithms use (computed once in `Tree::new`).
#[derive(Clone, Debug)]
pub(crate) struct BodyConstants {
    pub(crate) parent: usize,
    pub(crate) placement: Transform,
    pub(crate) inertia: SpatialInertia,
    pub(crate) motion: JointMotion,
    pub(crate) coordinate: usize,
    /// The body this joint moves (for segments: the body at the segment's root).
    pub(crate) body: usize,
    /// `Some(k)` when the joint axis is exactly the unit vector `e_k` (fast paths).
    pub(crate) aligned: Option<usize>,
    /// Mass of `inertia`, kg.
    pub(crate) mass: f64,
    /// Centre of mass of `inertia` in this frame, m (zero when massless).
    pub(crate) com: Vector3<f64>,
    /// Inertia of `inertia` about its centre of mass, frame axes, kg·m².
    pub(crate) inertia_com: Matrix3<f64>,
}

impl BodyConstants {
    /// Constants with the derived fields (`aligned`, `mass`, `com`, `inertia_com`) filled from
    /// `motion` and `inertia`.
    fn new(
        parent: usize,
        placement: Transform,
        inertia: SpatialInertia,
        motion: JointMotion,
        coordinate: usize,
        body: usize,
    ) -> BodyConstants {
        let mut b = BodyConstants {
            parent,
            placement,
            inertia,
            motion,
            coordinate,
            body,
            aligned: None,
            mass: 0.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::zeros(),
        };
        b.derive();
        b
    }

    /// Recomputes the derived fields after `inertia` or `motion` changed.
    fn derive(&mut self) {
        let axis = match self.motion {
            JointMotion::Fixed => None,
            JointMotion::Revolute(a) | JointMotion::Prismatic(a) => Some(a),
        };
        self.aligned = axis.and_then(|a| {
            (0..3).find(|&k| a[k] == 1.0 && a[(k + 1) % 3] == 0.0 && a[(k + 2) % 3] == 0.0)
        });
        // A rigid inertia has C = m 1, B = m [c]×, A = I_c − m [c]×².
        let i = &self.inertia;
        let m = i.linear.trace() / 3.0;
        self.mass = m;
        self.com = if m > 0.0 {
            let b = &i.coupling;
            Vector3::new(
                b[(2, 1)] - b[(1, 2)],
                b[(0, 2)] - b[(2, 0)],
                b[(1, 0)] - b[(0, 1)],
            ) / (2.0 * m)
        } else {
            Vector3::zeros()
        };
        let c = skew(&self.com);
        self.inertia_com = i.angular + c * c * m;
    }

    /// Parent-from-child transform at joint position `q` (rad or m; ignored for fixed joints).
    #[inline(always)]
    pub(crate) fn joint_transform(&self, q: f64) -> Transform {
        match self.motion {
            JointMotion::Fixed => self.placement,
            JointMotion::Revolute(a) => {
                let (s, c) = q.sin_cos();
                let p = &self.placement.rotation;
                // Axis along a coordinate axis (most URDFs): rotate two columns of the placement.
                let rotation = if let Some(k) = self.aligned {
                    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                    let (ci, cj) = (p.column(i).into_owned(), p.column(j).into_owned());
                    let mut r = *p;
                    r.set_column(i, &(ci * c + cj * s));
                    r.set_column(j, &(cj * c - ci * s));
                    r
                } else {
                    // Rodrigues: R = c 1 + s [a]× + (1 − c) a aᵀ.
                    let t = 1.0 - c;
                    let r = Matrix3::new(
                        c + t * a.x * a.x,
                        t * a.x * a.y - s * a.z,
                        t * a.x * a.z + s * a.y,
                        t * a.x * a.y + s * a.z,
                        c + t * a.y * a.y,
                        t * a.y * a.z - s * a.x,
                        t * a.x * a.z - s * a.y,
                        t * a.y * a.z + s * a.x,
                        c + t * a.z * a.z,
                    );
                    p * r
                };
                Transform {
                    rotation,
                    translation: self.placement.translation,
                }
            }
            JointMotion::Prismatic(a) => Transform {
                rotation: self.placement.rotation,
                translation: self.placement.translation + self.placement.rotation * (a * q),
            },
        }
    }

    /// The joint's motion subspace `S` in world coordinates about the world origin, for the
    /// segment at world pose `w` (child → world): revolute `(a, o × a)`, prismatic `(0, a)`,
    /// with `a` the world axis and `o` the joint origin; zero for fixed joints.
    #[inline(always)]
    pub(crate) fn world_axis(&self, w: &Transform) -> Motion {
        let axis = |a: &Vector3<f64>| match self.aligned {
            Some(k) => w.rotation.column(k).into_owned(),
            None => mat_vec(&w.rotation, a),
        };
        match self.motion {
            JointMotion::Fixed => Motion::zero(),
            JointMotion::Revolute(a) => {
                let a = axis(&a);
                Motion {
                    angular: a,
                    linear: w.translation.cross(&a),
                }
            }
            JointMotion::Prismatic(a) => Motion {
                angular: Vector3::zeros(),
                linear: axis(&a),
            },
        }
    }

    /// `I v` for this frame's rigid inertia (momentum of motion `v`, or `I a` for an
    /// acceleration): `f = m (v + ω × c)`, `n = I_c ω + c × f`.
    #[inline(always)]
    pub(crate) fn rigid_times(&self, v: &Motion) -> Force {
        let force = (v.linear + v.angular.cross(&self.com)) * self.mass;
        Force {
            moment: mat_vec(&self.inertia_com, &v.angular) + self.com.cross(&force),
            force,
        }
    }

    /// `I S`: the inertia applied to the unit motion of this joint (force-like).
    #[inline(always)]
    pub(crate) fn inertia_times_axis(&self, i: &SpatialInertia) -> Force {
        match self.motion {
            JointMotion::Fixed => Force::zero(),
            JointMotion::Revolute(a) => Force {
                moment: i.angular * a,
                force: i.coupling.tr_mul(&a),
            },
            JointMotion::Prismatic(a) => Force {
                moment: i.coupling * a,
                force: i.linear * a,
            },
        }
    }

    /// `Sᵀ f`: the component of a force along this joint's motion.
    #[inline(always)]
    pub(crate) fn project(&self, f: &Force) -> f64 {
        match self.motion {
            JointMotion::Fixed => 0.0,
            JointMotion::Revolute(a) => a.dot(&f.moment),
            JointMotion::Prismatic(a) => a.dot(&f.force),
        }
    }

    /// The joint motion subspace times a rate, `S · qd`, in the child frame.
    #[inline(always)]
    pub(crate) fn subspace_times(&self, qd: f64) -> Motion {
        match self.motion {
            JointMotion::Fixed => Motion::zero(),
            JointMotion::Revolute(a) => Motion {
                angular: a * qd,
                linear: Vector3::zeros(),
            },
            JointMotion::Prismatic(a) => Motion {
                angular: Vector3::zeros(),
                linear: a * qd,
            },
        }
    }
}

/// A fixed-base kinematic tree, flat and contiguous, parents before children. Immutable once
/// built: change the bodies and build again.
///
/// `bodies[0]` is the root link, fixed to the world (its frame is the world frame); it has no
/// joint and no coordinate.
#[derive(Clone, Debug)]
pub struct Tree {
    bodies: Vec<Body>,
    nq: usize,
    coordinate_names: Vec<String>,
    coordinate_body: Vec<usize>,
    warnings: Vec<TreeWarning>,
    /// Per-body constants (kinematics of every link).
    pub(crate) constants: Vec<BodyConstants>,
    /// Moving segments for the dynamics: each moving joint with the bodies welded to its child
    /// by fixed joints merged in (inertia summed, placements composed). `segments[0]` is the
    /// world with everything fixed to it.
    pub(crate) segments: Vec<BodyConstants>,
}

impl Tree {
    /// Builds a tree from bodies in parent-first order, checking every rule and collecting every
    /// problem: `bodies[0]` is the root (no parent, fixed joint, no coordinate); every other body
    /// has a parent with a smaller index; non-fixed joints, and only they, have coordinates, which
    /// number 0..nq each once; masses and inertias are physical; names are unique.
    /// Inertias within round-off of physical are projected silently; larger violations are
    /// refused (see [`Tree::with_policy`]).
    pub fn new(bodies: Vec<Body>) -> Result<Tree, Vec<TreeError>> {
        Tree::with_warnings(bodies, Vec::new(), InertiaPolicy::Refuse)
    }

    /// As [`Tree::new`], with the given treatment of inertias that are not physical (a balanced
    /// or kept inertia is listed in [`Tree::warnings`]).
    pub fn with_policy(bodies: Vec<Body>, policy: InertiaPolicy) -> Result<Tree, Vec<TreeError>> {
        Tree::with_warnings(bodies, Vec::new(), policy)
    }

    pub(crate) fn with_warnings(
        mut bodies: Vec<Body>,
        mut warnings: Vec<TreeWarning>,
        policy: InertiaPolicy,
    ) -> Result<Tree, Vec<TreeError>> {
        let mut errors = Vec::new();
        if bodies.is_empty() {
            errors.push(structure(
                TreeElement::Robot,
                TreeField::Name,
                "the tree has no bodies",
            ));
            return Err(errors);
        }
        let nq = bodies
            .iter()
            .filter(|b| !matches!(b.joint, JointKind::Fixed))
            .count();
        let mut check = BodyCheck {
            coordinate_body: vec![usize::MAX; nq],
            link_names: HashMap::new(),
            joint_names: HashMap::new(),
            errors,
        };
        for (i, b) in bodies.iter_mut().enumerate() {
            check.names_and_structure(i, b);
            check.physical(b);
            match check_inertia(&b.name, b.mass, &b.com, &b.inertia_com, policy) {
                Ok((inertia, warning)) => {
                    b.inertia_com = inertia;
                    warnings.extend(warning);
                }
                Err(e) => check.errors.extend(e),
            }
        }
        let BodyCheck {
            coordinate_body,
            errors,
            ..
        } = check;
        if !errors.is_empty() {
            return Err(errors);
        }
        let constants: Vec<BodyConstants> = bodies
            .iter()
            .enumerate()
            .map(|(i, b)| body_constants(i, b))
            .collect();
        let segments = merge_fixed(&constants);
        let coordinate_names = coordinate_body
            .iter()
            .map(|&i| bodies[i].joint_name.clone())
            .collect();
        Ok(Tree {
            bodies,
            nq,
            coordinate_names,
            coordinate_body,
            warnings,
            constants,
            segments,
        })
    }

    /// The bodies, parents first; `bodies()[0]` is the root.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Number of coordinates (moving joints).
    pub fn nq(&self) -> usize {
        self.nq
    }

    /// Joint name of each coordinate, by coordinate index (URDF joint order for `spec::urdf_tree::from_urdf`).
    pub fn coordinate_names(&self) -> &[String] {
        &self.coordinate_names
    }

    /// Body index moved by each coordinate.
    pub fn coordinate_body(&self) -> &[usize] {
        &self.coordinate_body
    }

    /// Index of the body (link) with this name.
    pub fn body_index(&self, link: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == link)
    }

    /// Coordinate index of the joint with this name (None for fixed or unknown joints).
    pub fn coordinate_index(&self, joint: &str) -> Option<usize> {
        self.coordinate_names.iter().position(|n| n == joint)
    }

    /// Non-fatal remarks from building (e.g. mimic joints made independent).
    pub fn warnings(&self) -> &[TreeWarning] {
        &self.warnings
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }
}

/// Welds bodies attached by fixed joints to the segment of their parent: the dynamics then loop
/// over moving joints only.
fn merge_fixed(constants: &[BodyConstants]) -> Vec<BodyConstants> {
    let mut segments: Vec<BodyConstants> = Vec::new();
    // For each body: its segment and its frame in that segment's frame.
    let mut segment_of = vec![0usize; constants.len()];
    let mut frame_in_segment = vec![Transform::identity(); constants.len()];
    for (i, b) in constants.iter().enumerate() {
        if i == 0 {
            segments.push(BodyConstants::new(
                0,
                Transform::identity(),
                b.inertia,
                JointMotion::Fixed,
                usize::MAX,
                0,
            ));
            continue;
        }
        let parent_segment = segment_of[b.parent];
        let placement = frame_in_segment[b.parent].compose(&b.placement);
        match b.motion {
            JointMotion::Fixed => {
                segment_of[i] = parent_segment;
                frame_in_segment[i] = placement;
                let moved = b.inertia.to_parent(&placement);
                segments[parent_segment].inertia.add_assign(&moved);
            }
            _ => {
                segment_of[i] = segments.len();
                segments.push(BodyConstants::new(
                    parent_segment,
                    placement,
                    b.inertia,
                    b.motion,
                    b.coordinate,
                    i,
                ));
            }
        }
    }
    // The welded inertias changed the segments' rigid parameters.
    segments.iter_mut().for_each(BodyConstants::derive);
    segments
}

#[cfg(test)]
mod validity_tests {
    use super::*;

    fn root() -> Body {
        Body {
            name: "root".into(),
            parent: None,
            joint_name: String::new(),
            placement: Isometry3::identity(),
            joint: JointKind::Fixed,
            coordinate: None,
            limits: None,
            mass: 0.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::zeros(),
        }
    }

    fn child(axis: Vector3<f64>, mass: f64) -> Body {
        Body {
            name: "b".into(),
            parent: Some(0),
            joint_name: "j".into(),
            joint: JointKind::Revolute {
                axis: Unit::new_unchecked(axis),
            },
            coordinate: Some(0),
            mass,
            inertia_com: Matrix3::identity(),
            ..root()
        }
    }

    fn kinds(bodies: Vec<Body>) -> Vec<(TreeField, TreeErrorKind)> {
        match Tree::new(bodies) {
            Ok(_) => Vec::new(),
            Err(e) => e.into_iter().map(|e| (e.field, e.kind)).collect(),
        }
    }

    /// The URDF reader hands over an axis it cannot normalise as written: `Tree::new`, the
    /// owner of the rule, refuses it (it accepted a zero `Unit` before, being finite).
    #[test]
    fn tree_new_refuses_a_zero_or_non_unit_axis() {
        for xyz in [[0.0; 3], [0.0, 3e-100, 4e-100], [2.0, 0.0, 0.0]] {
            assert_eq!(
                kinds(vec![root(), child(Vector3::from(xyz), 1.0)]),
                [(TreeField::Axis, TreeErrorKind::InvalidAxis { xyz })],
                "{xyz:?}"
            );
        }
        assert_eq!(kinds(vec![root(), child(Vector3::y(), 1.0)]), []);
    }

    /// The mass bound was the URDF text pass's alone; a hand-built tree passed 1e308 kg.
    #[test]
    fn tree_new_refuses_a_mass_above_the_maximum() {
        assert_eq!(
            kinds(vec![root(), child(Vector3::y(), 1e308)]),
            [(
                TreeField::Mass,
                TreeErrorKind::MassAboveMaximum { mass: 1e308 }
            )]
        );
        assert_eq!(kinds(vec![root(), child(Vector3::y(), MAX_MASS)]), []);
    }

    #[test]
    fn physical_errors_are_those_of_tree_new() {
        let mut b = child(Vector3::zeros(), -1.0);
        b.limits = Some((1.0, -1.0));
        let got: Vec<_> = physical_errors(&b, InertiaPolicy::Refuse)
            .into_iter()
            .map(|e| e.field)
            .collect();
        assert_eq!(got, [TreeField::Axis, TreeField::Limit, TreeField::Mass]);
        let mut from_new: Vec<_> = kinds(vec![root(), b]).into_iter().map(|k| k.0).collect();
        from_new.sort_by_key(|f| format!("{f:?}"));
        assert_eq!(
            from_new,
            [TreeField::Axis, TreeField::Limit, TreeField::Mass]
        );
    }
}
