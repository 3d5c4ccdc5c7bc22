//! The one error type of the `dynamics` crate. Every message names the offending joint, link or
//! vector so that a user can find it in their URDF or call.

use thiserror::Error;

/// Errors from model construction and from the algorithms' input checks.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// The URDF text is not well-formed XML or not a URDF.
    #[error("cannot parse URDF: {0}")]
    Parse(String),
    /// The URDF file could not be read.
    #[error("cannot read URDF file {path}: {reason}")]
    Io {
        /// The path that failed.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The URDF has no link.
    #[error("URDF has no link")]
    NoLinks,
    /// Two links or two joints share a name.
    #[error("duplicate {kind} name '{name}'")]
    DuplicateName {
        /// "link" or "joint".
        kind: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A joint refers to a link that does not exist.
    #[error("joint '{joint}' refers to missing {role} link '{link}'")]
    MissingLink {
        /// The joint.
        joint: String,
        /// "parent" or "child".
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// A link is the child of more than one joint.
    #[error("link '{link}' is the child of several joints ('{first}' and '{second}')")]
    SeveralParents {
        /// The link.
        link: String,
        /// One joint.
        first: String,
        /// Another joint.
        second: String,
    },
    /// More than one link is no joint's child.
    #[error("URDF has several root links: {0:?}")]
    SeveralRoots(Vec<String>),
    /// The joints form a cycle (no root, or links not reachable from the root).
    #[error("kinematic cycle through link '{0}'")]
    Cycle(String),
    /// A joint type the model does not support.
    #[error("joint '{joint}' has unsupported type '{kind}' (supported: revolute, continuous, prismatic, fixed)")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A joint axis that is zero or not finite.
    #[error("joint '{joint}' has an invalid axis {axis:?}")]
    InvalidAxis {
        /// The joint.
        joint: String,
        /// The axis as written.
        axis: [f64; 3],
    },
    /// A non-finite number in a joint's origin or limits.
    #[error("joint '{joint}' has a non-finite {field}")]
    NonFiniteJoint {
        /// The joint.
        joint: String,
        /// Which field.
        field: &'static str,
    },
    /// Joint limits with lower above upper.
    #[error("joint '{joint}' has lower limit {lower} above upper limit {upper}")]
    InvalidLimits {
        /// The joint.
        joint: String,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A negative or non-finite mass.
    #[error("link '{link}' has invalid mass {mass}")]
    InvalidMass {
        /// The link.
        link: String,
        /// The mass.
        mass: f64,
    },
    /// A rotational inertia that is not finite or not positive semi-definite.
    #[error("link '{link}' has an invalid inertia tensor ({reason})")]
    InvalidInertia {
        /// The link.
        link: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// A vector of the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A vector with NaN or infinite entries.
    #[error("{what} contains a non-finite value at index {index}")]
    NonFinite {
        /// Which argument.
        what: &'static str,
        /// The first bad index.
        index: usize,
    },
    /// A frame name that the model does not have.
    #[error("unknown frame '{0}'")]
    UnknownFrame(String),
    /// A joint name that the model does not have.
    #[error("unknown joint '{0}'")]
    UnknownJoint(String),
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks length and finiteness of an input vector.
pub fn check_vector(what: &'static str, x: &[f64], expected: usize) -> Result<()> {
    if x.len() != expected {
        return Err(Error::Dimension {
            what,
            expected,
            got: x.len(),
        });
    }
    if let Some(index) = x.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFinite { what, index });
    }
    Ok(())
}
