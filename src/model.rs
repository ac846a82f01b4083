//! The immutable compiled model: the body tree (from the URDF), the muscles with every
//! parameter resolved for one subject, their paths, gravity, and where it all came from.
//!
//! Nothing edits a `Model`: change the files (or the overrides) and compile again. Everything
//! that changes with the state lives in a [`Data`] sized once from the model, filled by the
//! stage functions [`fwd_position`], [`fwd_velocity`] and [`fwd_actuation`] (see `data.rs`).

pub mod coupling;
mod data;
pub mod dynamics;
pub use coupling::Coupling;
pub use data::{fwd_actuation, fwd_position, fwd_velocity, Data, MuscleState, StageError};

use nalgebra::Vector3;

use crate::dynamics::Tree;
use crate::muscle::Muscle;
use crate::path::Path;

/// Index of a muscle in [`Model::muscles`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MuscleId(pub usize);

/// Index of a coordinate (an independent moving joint, in URDF order).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct CoordinateId(pub usize);

/// A musculotendon unit: the Thelen (2003) muscle and its path.
#[derive(Clone, Debug)]
pub struct MuscleUnit {
    pub muscle: Muscle,
    pub path: Path,
    /// The coordinates this muscle's length depends on (sorted; `path.coordinates` are tree
    /// joints, which differ from coordinates where a joint is coupled: a dependent joint
    /// counts as the coordinate it follows).
    pub coordinates: Vec<usize>,
    /// Warning codes the file acknowledges for this muscle.
    pub acknowledged: Vec<String>,
}

/// One input file and its SHA-256.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SourceFile {
    pub role: &'static str,
    pub path: String,
    pub sha256: String,
}

/// A coordinate: a revolute, continuous or prismatic joint that no coupling makes dependent.
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinate {
    /// The joint's name.
    pub name: String,
    /// Body whose joint this is.
    pub body: usize,
    pub revolute: bool,
    /// (lower, upper) in rad or m; `None` when unlimited.
    pub limits: Option<(f64, f64)>,
}

/// The subject the model was compiled for, as the subject rules resolved it (a model-level
/// description: the model layer knows nothing of the rules or the files). Serialises as the
/// subject rules' `Subject` does (the label is not a field of the outputs).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Subject {
    pub age: Option<String>,
    pub sex: Option<String>,
    /// Body height, m; `None` when not given (JSON `null`; printed "height: not given").
    pub height: Option<f64>,
    /// Body mass, kg, when known.
    pub mass: Option<f64>,
    /// k = height / reference height: every length was multiplied by it.
    pub length_scale: f64,
    /// Every segment mass was multiplied by it.
    pub mass_scale: f64,
    /// The subject rules' label of the subject ("young male, 1.75 m").
    #[serde(skip)]
    pub label: String,
}

impl Subject {
    /// The subject rules' label, e.g. "young male 1.75 m".
    pub fn label(&self) -> String {
        self.label.clone()
    }
}

/// A named set of muscles (`<group name muscles>` of the muscle file).
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleGroup {
    pub name: String,
    /// Indices into [`Model::muscles`], in the file's order.
    pub muscles: Vec<usize>,
}

#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub tree: Tree,
    /// The independent coordinates (tree joints 0..nq; the dependent joints follow them).
    pub coordinates: Vec<Coordinate>,
    /// The dependent joints, in joint order (empty: every moving joint is a coordinate).
    pub couplings: Vec<Coupling>,
    /// Where the couplings came from, for reports' headers: "no couplings: URDF only", or the
    /// files and mimic joints that gave them.
    pub coupling_note: String,
    /// m/s^2, in the root (world) frame.
    pub gravity: Vector3<f64>,
    pub muscles: Vec<MuscleUnit>,
    /// The muscle file's `<group>`s: named sets of muscles a protocol's direction may list.
    pub muscle_groups: Vec<MuscleGroup>,
    pub subject: Subject,
    pub variant: Option<String>,
    pub sources: Vec<SourceFile>,
}

impl Model {
    pub fn nq(&self) -> usize {
        self.coordinates.len()
    }

    /// Where every coordinate sits when nothing holds, tests, prescribes or sets it, rad or m:
    /// 0 (neither the URDF nor the muscle file holds a default coordinate value yet). The one
    /// place of that rule: protocols, `inspect`, `simulate` and `dynamics` start from it.
    pub fn default_q(&self) -> Vec<f64> {
        vec![0.0; self.nq()]
    }

    /// "gravity (0, -9.81, 0) m/s^2 (world frame)": the gravity in force, for headers.
    pub fn gravity_text(&self) -> String {
        let g = self.gravity;
        format!("gravity ({}, {}, {}) m/s^2 (world frame)", g.x, g.y, g.z)
    }

    /// "shoulder = 0 deg, slide = 0 m" for coordinates `which` at `q` (degrees for revolute
    /// ones, shortest round-trip digits); "none" when `which` is empty.
    pub fn coordinates_text(&self, q: &[f64], which: &[usize]) -> String {
        let parts: Vec<String> = which
            .iter()
            .filter_map(|&i| Some((self.coordinates.get(i)?, *q.get(i)?)))
            .map(|(c, v)| {
                if c.revolute {
                    format!("{} = {} deg", c.name, v.to_degrees())
                } else {
                    format!("{} = {v} m", c.name)
                }
            })
            .collect();
        if parts.is_empty() {
            "none".into()
        } else {
            parts.join(", ")
        }
    }

    /// The header line of coordinates that sit at their default value ([`Model::default_q`]):
    /// "coordinates at their default value (DOING): shoulder = 0 deg".
    pub fn defaults_text(&self, which: &[usize], doing: &str) -> String {
        format!(
            "coordinates at their default value ({doing}): {}",
            self.coordinates_text(&self.default_q(), which)
        )
    }

    pub fn coordinate(&self, name: &str) -> Option<CoordinateId> {
        self.coordinates
            .iter()
            .position(|c| c.name == name)
            .map(CoordinateId)
    }

    pub fn muscle(&self, name: &str) -> Option<MuscleId> {
        self.muscles
            .iter()
            .position(|m| m.muscle.name == name)
            .map(MuscleId)
    }

    /// The muscle group called `name`, if any.
    pub fn muscle_group(&self, name: &str) -> Option<&MuscleGroup> {
        self.muscle_groups.iter().find(|g| g.name == name)
    }

    pub fn coordinate_names(&self) -> Vec<&str> {
        self.coordinates.iter().map(|c| c.name.as_str()).collect()
    }

    pub fn muscle_names(&self) -> Vec<&str> {
        self.muscles
            .iter()
            .map(|m| m.muscle.name.as_str())
            .collect()
    }

    /// The coupling that makes joint `name` dependent, if any.
    pub fn coupling(&self, name: &str) -> Option<&Coupling> {
        self.couplings.iter().find(|c| c.name == name)
    }

    pub fn body(&self, name: &str) -> Option<usize> {
        self.tree.bodies().iter().position(|b| b.name == name)
    }
}
