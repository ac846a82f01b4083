//! Building a [`Tree`] from a parsed URDF (`urdf_rs::Robot`), collecting every problem: the
//! one place that turns urdf-rs's types into the dynamics' bodies, so that `dynamics` knows
//! nothing of files or of urdf-rs.
//!
//! This module implements no equation of Thelen (2003); it builds the skeleton the muscles act
//! on. Read: links' `<inertial>` (origin, mass, inertia), joints' type, origin, parent, child,
//! axis, limit (lower, upper), mimic (warned about). Ignored: visual and collision geometry
//! (mesh file names are never opened), materials, `<dynamics>`, calibration, safety
//! controllers, effort and velocity limits, transmissions and gazebo tags.
//!
//! | URDF quantity | Rust name | unit |
//! | --- | --- | --- |
//! | `<inertial><origin>` | `com`, and the rotation of `inertia_com` | m, rad |
//! | `<mass value>` | `mass` | kg |
//! | `<inertia ixx ... izz>` | `inertia_com` (about the COM, link axes) | kg m² |
//! | `<joint><origin>` | `placement` | m, rad |
//! | `<axis xyz>` | `axis` (unit) | - |
//! | `<limit lower upper>` | `limits` | rad or m |

use crate::dynamics::inertia::InertiaPolicy;
use crate::dynamics::{
    physical_errors, Body, JointKind, Tree, TreeElement, TreeError, TreeErrorKind, TreeField,
    TreeWarning,
};
use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use urdf_rs::JointType;

/// Options of `from_urdf`.
#[derive(Clone, Copy, Default)]
pub struct UrdfOptions<'a> {
    /// Whether the joint with this name had a `<limit>` element in the file. urdf-rs reads an
    /// absent `<limit>` (URDF 1.0) as `lower = upper = 0`, indistinguishable from a joint limited
    /// to 0; give this from a pass over the text so an absent limit means unlimited. `None`
    /// takes every revolute and prismatic joint's limits as written (infinite bounds, as urdf-rs
    /// gives for absent limits in URDF ≥ 1.2, still mean unlimited).
    pub has_limit: Option<&'a dyn Fn(&str) -> bool>,
    /// What to do with an inertia that is not physical beyond round-off (see
    /// [`crate::dynamics::inertia`]): refuse (default), balance, or keep a triangle violation as
    /// written (as Pinocchio does; ANYmal C's camera and hatch links have them). Balanced and
    /// kept inertias are listed in `Tree::warnings`.
    pub inertia: InertiaPolicy,
    /// Joints that follow another joint (couplings, `crate::model::coupling`, issue 13 §3):
    /// numbered after every independent moving joint, so that the independent ones keep
    /// coordinate index = tree joint index. A mimic joint listed here is not warned about.
    pub dependent: &'a [String],
}

impl std::fmt::Debug for UrdfOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("UrdfOptions")
            .field("has_limit", &self.has_limit.map(|_| "fn"))
            .field("inertia", &self.inertia)
            .field("dependent", &self.dependent)
            .finish()
    }
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    // URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll), as nalgebra's from_euler_angles.
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    )
}

/// Builds the tree of a URDF robot with a fixed base: the single root link is the world frame.
///
/// Bodies are ordered depth first from the root (children in file order), so parents come
/// first; coordinates are numbered in URDF joint order (coordinate index = position among the
/// non-fixed joints as they appear in the file), the joints of `options.dependent` after all the
/// others (in URDF order among themselves). `continuous` joints are revolute without limits;
/// mimic joints not in `options.dependent` are independent coordinates (listed in
/// `Tree::warnings`).
///
/// Every problem is collected, each naming its link or joint and field. This reader checks
/// what makes a tree of the file: duplicate link or joint names, a joint naming a missing link,
/// a link with two parent joints, no root or several roots, cycles, floating/planar/spherical
/// joints. Whether the bodies are physical (finite unit axes, finite origins, ordered limits,
/// masses in [0, [`crate::dynamics::MAX_MASS`]], inertias by the rule of
/// [`crate::dynamics::inertia::admit`]) is decided by [`Tree::new`] alone: this reader hands the
/// values over as written (an axis it cannot normalise included), and when the structure fails
/// it still asks the tree's rules about each body so that every error is reported.
pub fn from_urdf(
    robot: &urdf_rs::Robot,
    options: &UrdfOptions<'_>,
) -> Result<Tree, Vec<TreeError>> {
    let mut errors = Vec::new();
    let links = Links::read(robot, &mut errors);
    let joints = Joints::read(robot, &links.index, options, &mut errors);
    let order = depth_first(robot, &joints, &mut errors);
    if !errors.is_empty() {
        for l in 0..robot.links.len() {
            errors.extend(physical_errors(
                &body(robot, &links, &joints, l, None),
                options.inertia,
            ));
        }
        return Err(errors);
    }
    let bodies = bodies_in_order(robot, &links, &joints, &order);
    Tree::with_warnings(bodies, joints.warnings, options.inertia)
}

/// The links of a robot: index by name, and each link's mass (kg), centre of mass (m) and
/// inertia about it (kg m²), both in link axes.
struct Links<'r> {
    index: HashMap<&'r str, usize>,
    inertia: Vec<(f64, Vector3<f64>, Matrix3<f64>)>,
}

impl<'r> Links<'r> {
    fn read(robot: &'r urdf_rs::Robot, errors: &mut Vec<TreeError>) -> Self {
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (i, link) in robot.links.iter().enumerate() {
            if index.insert(link.name.as_str(), i).is_some() {
                errors.push(TreeError {
                    element: TreeElement::Link(link.name.clone()),
                    field: TreeField::Name,
                    kind: TreeErrorKind::DuplicateName,
                });
            }
        }
        let inertia = robot.links.iter().map(link_inertia).collect();
        Links { index, inertia }
    }
}

/// A link's mass, centre of mass and inertia about it in link axes (the `<inertial>` origin's
/// rotation applied: `R I Rᵀ`; a non-finite origin leaves the tensor as written, and its
/// non-finite centre of mass is refused by [`Tree::new`]).
fn link_inertia(link: &urdf_rs::Link) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let inertial = &link.inertial;
    let t = &inertial.inertia;
    let inertia_origin = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    let frame = pose(&inertial.origin);
    let r = frame.rotation.to_rotation_matrix();
    let inertia = if r.matrix().iter().all(|c| c.is_finite()) {
        r.matrix() * inertia_origin * r.matrix().transpose()
    } else {
        inertia_origin
    };
    (inertial.mass.value, frame.translation.vector, inertia)
}

/// The joints of a robot, by joint index: the joint above each link (by link index), the
/// child links of each link, and each joint's kind, limits and coordinate.
struct Joints {
    parent_joint: Vec<Option<usize>>,
    children: Vec<Vec<usize>>,
    kinds: Vec<JointKind>,
    limits: Vec<Option<(f64, f64)>>,
    coordinate: Vec<Option<usize>>,
    warnings: Vec<TreeWarning>,
}

fn joint_err(name: &str, field: TreeField, kind: TreeErrorKind) -> TreeError {
    TreeError {
        element: TreeElement::Joint(name.to_string()),
        field,
        kind,
    }
}

impl Joints {
    fn read(
        robot: &urdf_rs::Robot,
        link_index: &HashMap<&str, usize>,
        options: &UrdfOptions<'_>,
        errors: &mut Vec<TreeError>,
    ) -> Joints {
        let n = robot.joints.len();
        let mut j = Joints {
            parent_joint: vec![None; robot.links.len()],
            children: vec![Vec::new(); robot.links.len()],
            kinds: Vec::with_capacity(n),
            limits: Vec::with_capacity(n),
            coordinate: Vec::with_capacity(n),
            warnings: Vec::new(),
        };
        let mut joint_names: HashMap<&str, usize> = HashMap::new();
        let mut nq = 0;
        for (ji, joint) in robot.joints.iter().enumerate() {
            let name = joint.name.as_str();
            if joint_names.insert(name, ji).is_some() {
                errors.push(joint_err(
                    name,
                    TreeField::Name,
                    TreeErrorKind::DuplicateName,
                ));
            }
            j.link(ji, joint, link_index, errors);
            let kind = joint_kind(joint, errors);
            j.limits.push(joint_limit(joint, options));
            let dependent = options.dependent.iter().any(|d| d == name);
            if let Some(mimic) = &joint.mimic {
                if is_moving(&joint.joint_type) && !dependent {
                    j.warnings.push(TreeWarning::MimicIgnored {
                        joint: name.to_string(),
                        leader: mimic.joint.clone(),
                    });
                }
            }
            j.coordinate
                .push(if matches!(kind, JointKind::Fixed) || dependent {
                    None
                } else {
                    nq += 1;
                    Some(nq - 1)
                });
            j.kinds.push(kind);
        }
        // The dependent joints, numbered after the independent ones.
        for (ji, joint) in robot.joints.iter().enumerate() {
            let moving = !matches!(j.kinds[ji], JointKind::Fixed);
            if moving && options.dependent.contains(&joint.name) {
                nq += 1;
                j.coordinate[ji] = Some(nq - 1);
            }
        }
        j
    }

    /// Link joint `ji` between its parent and child links (errors for missing links and for a
    /// child that already has a parent).
    fn link(
        &mut self,
        ji: usize,
        joint: &urdf_rs::Joint,
        link_index: &HashMap<&str, usize>,
        errors: &mut Vec<TreeError>,
    ) {
        let name = joint.name.as_str();
        let parent = link_index.get(joint.parent.link.as_str()).copied();
        if parent.is_none() {
            errors.push(joint_err(
                name,
                TreeField::Parent,
                TreeErrorKind::MissingLink {
                    link: joint.parent.link.clone(),
                },
            ));
        }
        match link_index.get(joint.child.link.as_str()).copied() {
            None => errors.push(joint_err(
                name,
                TreeField::Child,
                TreeErrorKind::MissingLink {
                    link: joint.child.link.clone(),
                },
            )),
            Some(c) if self.parent_joint[c].is_some() => errors.push(joint_err(
                name,
                TreeField::Child,
                TreeErrorKind::SeveralParents {
                    link: joint.child.link.clone(),
                },
            )),
            Some(c) => {
                self.parent_joint[c] = Some(ji);
                if let Some(p) = parent {
                    self.children[p].push(c);
                }
            }
        }
    }
}

fn is_moving(t: &JointType) -> bool {
    matches!(
        t,
        JointType::Revolute | JointType::Continuous | JointType::Prismatic
    )
}

/// The joint's kind with its unit axis (an error for an unsupported type). An axis this
/// cannot normalise (not finite, or zero or below 1e-12 long) is handed over as written, for
/// [`Tree::new`] to refuse.
fn joint_kind(joint: &urdf_rs::Joint, errors: &mut Vec<TreeError>) -> JointKind {
    let name = joint.name.as_str();
    let axis = Vector3::from(joint.axis.xyz.0);
    // Normalised after scaling by the largest component: `1e200 1e200 0` has an infinite
    // Euclidean norm and normalised directly to (0, 0, 0) (issue 11).
    let largest = axis.amax();
    let unit = if axis.iter().all(|c| c.is_finite()) && largest > 0.0 {
        let scaled = axis / largest;
        (largest * scaled.norm() > 1e-12).then(|| Unit::new_normalize(scaled))
    } else {
        None
    };
    let unit = unit.unwrap_or_else(|| Unit::new_unchecked(axis));
    match joint.joint_type {
        JointType::Fixed => JointKind::Fixed,
        JointType::Revolute | JointType::Continuous => JointKind::Revolute { axis: unit },
        JointType::Prismatic => JointKind::Prismatic { axis: unit },
        JointType::Floating | JointType::Planar | JointType::Spherical => {
            let joint_type = format!("{:?}", joint.joint_type).to_lowercase();
            errors.push(joint_err(
                name,
                TreeField::Type,
                TreeErrorKind::UnsupportedJointType { joint_type },
            ));
            JointKind::Fixed
        }
    }
}

/// The joint's limits as written (`None` = unlimited: continuous, no `<limit>`, or infinite
/// bounds); their order is [`Tree::new`]'s rule.
fn joint_limit(joint: &urdf_rs::Joint, options: &UrdfOptions<'_>) -> Option<(f64, f64)> {
    if !matches!(joint.joint_type, JointType::Revolute | JointType::Prismatic) {
        return None;
    }
    let present = options.has_limit.is_none_or(|f| f(joint.name.as_str()));
    let (lower, upper) = (joint.limit.lower, joint.limit.upper);
    if !present || (lower == f64::NEG_INFINITY && upper == f64::INFINITY) {
        return None;
    }
    Some((lower, upper))
}

/// The links in depth-first order from the single root (children in file order); errors for
/// no root, several roots, and links never reached (on cycles).
fn depth_first(robot: &urdf_rs::Robot, joints: &Joints, errors: &mut Vec<TreeError>) -> Vec<usize> {
    let n = robot.links.len();
    let roots: Vec<usize> = (0..n)
        .filter(|&l| joints.parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            errors.push(TreeError {
                element: TreeElement::Robot,
                field: if n > 0 {
                    TreeField::Child
                } else {
                    TreeField::Name
                },
                kind: if n > 0 {
                    TreeErrorKind::NoRoot
                } else {
                    TreeErrorKind::Structure {
                        rule: "the robot has no links",
                    }
                },
            });
            return Vec::new();
        }
        many => {
            let names: Vec<String> = many.iter().map(|&l| robot.links[l].name.clone()).collect();
            for name in &names {
                errors.push(TreeError {
                    element: TreeElement::Link(name.clone()),
                    field: TreeField::Name,
                    kind: TreeErrorKind::SeveralRoots {
                        roots: names.clone(),
                    },
                });
            }
            return Vec::new();
        }
    };
    let mut order = Vec::with_capacity(n);
    let mut reached = vec![false; n];
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        if reached[l] {
            continue;
        }
        reached[l] = true;
        order.push(l);
        stack.extend(joints.children[l].iter().rev());
    }
    for (l, link) in robot.links.iter().enumerate() {
        if !reached[l] {
            errors.push(TreeError {
                element: TreeElement::Link(link.name.clone()),
                field: TreeField::Parent,
                kind: TreeErrorKind::Cycle,
            });
        }
    }
    order
}

/// The bodies in `order` (link indices, parents first), each with the joint above it.
fn bodies_in_order(
    robot: &urdf_rs::Robot,
    links: &Links<'_>,
    joints: &Joints,
    order: &[usize],
) -> Vec<Body> {
    let mut body_of_link = vec![0usize; robot.links.len()];
    for (bi, &l) in order.iter().enumerate() {
        body_of_link[l] = bi;
    }
    order
        .iter()
        .map(|&l| {
            let parent = joints.parent_joint[l].and_then(|ji| {
                links
                    .index
                    .get(robot.joints[ji].parent.link.as_str())
                    .map(|&p| body_of_link[p])
            });
            body(robot, links, joints, l, parent)
        })
        .collect()
}

/// The body of link `l` with the joint above it (none for a root), its parent body `parent`.
fn body(
    robot: &urdf_rs::Robot,
    links: &Links<'_>,
    joints: &Joints,
    l: usize,
    parent: Option<usize>,
) -> Body {
    let (mass, com, inertia_com) = links.inertia[l];
    let name = robot.links[l].name.clone();
    let Some(ji) = joints.parent_joint[l] else {
        return Body {
            name,
            parent: None,
            joint_name: String::new(),
            placement: Isometry3::identity(),
            joint: JointKind::Fixed,
            coordinate: None,
            limits: None,
            mass,
            com,
            inertia_com,
        };
    };
    let joint = &robot.joints[ji];
    Body {
        name,
        parent,
        joint_name: joint.name.clone(),
        placement: pose(&joint.origin),
        joint: joints.kinds[ji].clone(),
        coordinate: joints.coordinate[ji],
        limits: joints.limits[ji],
        mass,
        com,
        inertia_com,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::inertia::InertiaProblem;

    fn read(text: &str) -> urdf_rs::Robot {
        match urdf_rs::read_from_string(text) {
            Ok(r) => r,
            Err(e) => panic!("test URDF does not parse: {e}"),
        }
    }

    fn link(name: &str, mass: f64, inertia: &str) -> String {
        format!(
            r#"<link name="{name}"><inertial><mass value="{mass}"/><inertia {inertia}/></inertial></link>"#
        )
    }

    const UNIT: &str = r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#;

    fn has(errors: &[TreeError], element: TreeElement, field: TreeField) -> bool {
        errors
            .iter()
            .any(|e| e.element == element && e.field == field)
    }

    #[test]
    fn every_error_is_collected_with_element_and_field() {
        let text = format!(
            r#"<robot name="bad">
            {base}{a}{a_again}{b}{c}{d}{e}{f}
            <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
              <axis xyz="0 0 0"/><limit lower="1" upper="-1" effort="1" velocity="1"/></joint>
            <joint name="j1" type="floating"><parent link="base"/><child link="b"/></joint>
            <joint name="j3" type="fixed"><parent link="nowhere"/><child link="c"/></joint>
            <joint name="j4" type="prismatic"><parent link="base"/><child link="d"/>
              <axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
            <joint name="j5" type="continuous"><parent link="base"/><child link="e"/></joint>
            <joint name="j6" type="fixed"><parent link="base"/><child link="f"/></joint>
            <joint name="j7" type="planar"><parent link="base"/><child link="ghost"/></joint>
            </robot>"#,
            base = link("base", 1.0, UNIT),
            a = link("a", 1.0, UNIT),
            a_again = link("a", 1.0, UNIT),
            b = link("b", 1.0, UNIT),
            c = link("c", -2.0, UNIT),
            d = link(
                "d",
                1.0,
                r#"ixx="-0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#
            ),
            e = link(
                "e",
                1.0,
                r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.3""#
            ),
            f = link(
                "f",
                1.0,
                r#"ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.1""#
            ),
        );
        let errors = from_urdf(&read(&text), &UrdfOptions::default()).expect_err("bad file");
        let j = |n: &str| TreeElement::Joint(n.into());
        let l = |n: &str| TreeElement::Link(n.into());
        assert!(has(&errors, l("a"), TreeField::Name), "duplicate link");
        assert!(has(&errors, j("j1"), TreeField::Name), "duplicate joint");
        assert!(has(&errors, j("j1"), TreeField::Axis), "zero axis");
        assert!(has(&errors, j("j1"), TreeField::Limit), "lower > upper");
        assert!(has(&errors, j("j1"), TreeField::Type), "floating");
        assert!(has(&errors, j("j7"), TreeField::Type), "planar");
        assert!(has(&errors, j("j7"), TreeField::Child), "missing child");
        assert!(has(&errors, j("j3"), TreeField::Parent), "missing parent");
        assert!(has(&errors, l("c"), TreeField::Mass), "negative mass");
        assert!(errors.iter().any(|e| e.element == l("d")
            && matches!(
                e.kind,
                TreeErrorKind::Inertia(InertiaProblem::NotPositiveSemiDefinite { .. })
            )));
        assert!(errors.iter().any(|e| e.element == l("e")
            && matches!(
                e.kind,
                TreeErrorKind::Inertia(InertiaProblem::TriangleInequality { .. })
            )));
        // Equality (a flat body, Ixx + Izz = Iyy) is accepted.
        assert!(!errors.iter().any(|e| e.element == l("f")));
        // Messages name the element.
        assert!(errors.iter().all(|e| e.to_string().contains('`')));
    }

    #[test]
    fn several_roots_and_cycles_are_reported() {
        let text = format!(
            r#"<robot name="r">{}{}{}
            <joint name="j1" type="fixed"><parent link="r1"/><child link="a"/></joint>
            </robot>"#,
            link("r1", 1.0, UNIT),
            link("r2", 1.0, UNIT),
            link("a", 1.0, UNIT)
        );
        let errors = from_urdf(&read(&text), &UrdfOptions::default()).expect_err("two roots");
        assert!(errors
            .iter()
            .any(|e| e.element == TreeElement::Link("r2".into())
                && matches!(&e.kind, TreeErrorKind::SeveralRoots { roots } if roots.len() == 2)));

        let text = format!(
            r#"<robot name="r">{}{}{}
            <joint name="j1" type="fixed"><parent link="b"/><child link="c"/></joint>
            <joint name="j2" type="fixed"><parent link="c"/><child link="b"/></joint>
            </robot>"#,
            link("root", 1.0, UNIT),
            link("b", 1.0, UNIT),
            link("c", 1.0, UNIT)
        );
        let errors = from_urdf(&read(&text), &UrdfOptions::default()).expect_err("cycle");
        let cyc: Vec<_> = errors
            .iter()
            .filter(|e| e.kind == TreeErrorKind::Cycle)
            .map(|e| e.element.clone())
            .collect();
        assert_eq!(
            cyc,
            [TreeElement::Link("b".into()), TreeElement::Link("c".into())]
        );
    }

    #[test]
    fn coordinates_follow_file_order_and_bodies_parents_first() {
        // The joint to the leaf is listed first and the leaf link before its parent.
        let text = format!(
            r#"<robot name="r">{}{}{}
            <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/>
              <axis xyz="0 1 0"/><limit lower="-1" upper="2" effort="1" velocity="1"/></joint>
            <joint name="shoulder" type="continuous"><parent link="base"/><child link="upper"/>
              <axis xyz="0 1 0"/></joint>
            </robot>"#,
            link("lower", 1.0, UNIT),
            link("base", 1.0, UNIT),
            link("upper", 1.0, UNIT)
        );
        let robot = read(&text);
        let tree = from_urdf(&robot, &UrdfOptions::default()).expect("valid");
        assert_eq!(tree.coordinate_names(), ["elbow", "shoulder"]);
        let names: Vec<_> = tree.bodies().iter().map(|b| b.name.as_str()).collect();
        assert_eq!(names, ["base", "upper", "lower"]);
        assert_eq!(tree.bodies()[2].coordinate, Some(0));
        assert_eq!(tree.bodies()[2].limits, Some((-1.0, 2.0)));
        assert_eq!(tree.bodies()[1].limits, None, "continuous is unlimited");
        // The text pass says the elbow had no <limit>: unlimited.
        let no_limits = |_: &str| false;
        let options = UrdfOptions {
            has_limit: Some(&no_limits),
            ..UrdfOptions::default()
        };
        let tree = from_urdf(&robot, &options).expect("valid");
        assert_eq!(tree.bodies()[2].limits, None);
    }

    #[test]
    fn inertial_frame_rotation_is_applied() {
        // Principal moments (1, 2, 3) in a frame turned 90° about z: in link axes (2, 1, 3).
        let text = r#"<robot name="r"><link name="base"/>
            <link name="b"><inertial><origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/>
              <mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/>
            </inertial></link>
            <joint name="j" type="prismatic"><parent link="base"/><child link="b"/>
              <axis xyz="2 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
            </robot>"#;
        let tree = from_urdf(&read(text), &UrdfOptions::default()).expect("valid");
        let b = &tree.bodies()[1];
        let expected = Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 3.0));
        assert!((b.inertia_com - expected).abs().max() < 1e-12);
        assert!((b.com - Vector3::new(0.1, 0.2, 0.3)).norm() < 1e-15);
        match &b.joint {
            JointKind::Prismatic { axis } => {
                assert!((axis.into_inner() - Vector3::x()).norm() < 1e-15)
            }
            other => panic!("expected prismatic, got {other:?}"),
        }
    }

    #[test]
    fn a_huge_axis_normalises_to_its_direction_not_to_zero() {
        // |(1e200, 1e200, 0)| overflows to infinity; dividing by it gave (0, 0, 0).
        for (xyz, want) in [
            ("1e200 1e200 0", Vector3::new(1.0, 1.0, 0.0) / 2f64.sqrt()),
            ("-1e300 0 1e300", Vector3::new(-1.0, 0.0, 1.0) / 2f64.sqrt()),
            ("0 3e-100 4e-100", Vector3::new(0.0, 0.6, 0.8)),
        ] {
            let text = format!(
                r#"<robot name="r"><link name="base"/><link name="b"/>
                <joint name="j" type="continuous"><parent link="base"/><child link="b"/>
                <axis xyz="{xyz}"/></joint></robot>"#
            );
            let result = from_urdf(&read(&text), &UrdfOptions::default());
            if xyz.starts_with("0 3e-100") {
                // Below the 1e-12 length the axis is refused, as before.
                assert!(result.is_err(), "{xyz}");
                continue;
            }
            let tree = result.expect("valid");
            match &tree.bodies()[1].joint {
                JointKind::Revolute { axis } => {
                    assert!((axis.into_inner() - want).norm() < 1e-15, "{xyz}: {axis:?}")
                }
                other => panic!("expected revolute, got {other:?}"),
            }
        }
    }

    #[test]
    fn mesh_files_are_never_opened() {
        let text = r#"<robot name="r"><link name="base"/>
            <link name="b"><visual><geometry><mesh filename="package://missing/none.stl"/></geometry></visual>
            <inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
            <joint name="j" type="continuous"><parent link="base"/><child link="b"/><axis xyz="0 0 1"/></joint>
            </robot>"#;
        let tree = from_urdf(&read(text), &UrdfOptions::default()).expect("valid");
        assert_eq!(tree.nq(), 1);
    }
}
