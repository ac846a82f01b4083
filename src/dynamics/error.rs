//! Errors of the dynamics algorithms.

use std::fmt;

/// A failure of a dynamics algorithm: wrong input sizes, non-finite inputs, or a singular
/// articulated inertia.
#[derive(Clone, Debug, PartialEq)]
pub enum DynamicsError {
    /// An input slice or the `Data` does not have the size the `Tree` needs.
    Dimension {
        /// Which input (`"q"`, `"v"`, `"tau"`, `"data"`, ...).
        input: &'static str,
        /// The size the tree needs.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// An input holds NaN or an infinity.
    NonFinite {
        /// Which input (`"q"`, `"v"`, `"a"`, `"tau"`, `"known_accel"`, `"gravity"`, ...).
        input: &'static str,
        /// The coordinate (joint) name, or `"gravity"`/`"point"`/`"force"` for 3-vectors.
        name: String,
    },
    /// A body index past the end of the tree.
    BodyOutOfRange {
        /// The index given.
        body: usize,
        /// The number of bodies in the tree.
        bodies: usize,
    },
    /// The joint-space inertia seen by a free coordinate is zero (or not positive): the
    /// subtree it moves has no inertia along its axis, e.g. massless links at the end of a chain.
    SingularInertia {
        /// Name of the joint whose articulated inertia `D = Sᵀ Iᵃ S` is not positive.
        joint: String,
        /// Its coordinate index.
        coordinate: usize,
        /// The value of `D` (kg·m² for revolute, kg for prismatic joints).
        pivot: f64,
    },
}

impl fmt::Display for DynamicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DynamicsError::Dimension {
                input,
                expected,
                found,
            } => write!(
                f,
                "input `{input}` has size {found}, the tree needs {expected}"
            ),
            DynamicsError::NonFinite { input, name } => {
                write!(f, "input `{input}` is not finite at `{name}`")
            }
            DynamicsError::BodyOutOfRange { body, bodies } => {
                write!(
                    f,
                    "body index {body} is out of range (tree has {bodies} bodies)"
                )
            }
            DynamicsError::SingularInertia {
                joint,
                coordinate,
                pivot,
            } => write!(
                f,
                "singular mass matrix: joint `{joint}` (coordinate {coordinate}) moves no \
                 inertia along its axis (articulated inertia {pivot:e}); give the links it \
                 moves mass, or lock or prescribe the joint"
            ),
        }
    }
}

impl std::error::Error for DynamicsError {}
