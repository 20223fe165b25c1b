//! Inverse kinematics: joint rotations that put a chain's end on a target.
//!
//! ```text
//!   base ──○──────○──────○──────● effector        ✕ target
//!          j0     j1     j2     j3
//! ```
//!
//! Two solvers work on a [`Pose`](crate::Pose) of any
//! [`Skeleton`](crate::Skeleton), changing only local rotations and using a
//! caller-owned [`ModelPose`](crate::fk::ModelPose) as scratch, so a solve
//! allocates nothing:
//!
//! - [`CcdSolver`]: cyclic coordinate descent on a chain of any length, with
//!   optional [`JointLimit`]s per joint;
//! - [`TwoBone`]: the closed-form hip–knee–ankle (or shoulder–elbow–wrist)
//!   solution, with a pole vector choosing which way the middle joint bends.
//!
//! Targets and poles are world positions (f64, like [`Pose::root`](crate::Pose));
//! the solvers work root-relative in f32 like forward kinematics does.

mod ccd;
mod chain;
mod limits;
mod two_bone;

pub use ccd::{CcdReport, CcdSolver};
pub use chain::IkChain;
pub use limits::{JointLimit, twist_angle};
pub use two_bone::{Limb, LimbSolution, TwoBone, TwoBoneReport};

/// Why a chain could not be set up.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum IkError {
    /// A joint index is not in the skeleton.
    #[error("joint {joint} is out of range for a skeleton of {joints} joints")]
    NoSuchJoint {
        /// The index given.
        joint: usize,
        /// The skeleton's joint count.
        joints: usize,
    },
    /// The base is not an ancestor of the effector.
    #[error("joint {base} is not an ancestor of joint {effector}")]
    NotAnAncestor {
        /// The chain's first joint.
        base: usize,
        /// The chain's last joint.
        effector: usize,
    },
    /// The chain has fewer joints than the solver needs.
    #[error("a chain needs at least {needed} joints, found {found}")]
    TooShort {
        /// The joints the solver needs.
        needed: usize,
        /// The joints the chain has.
        found: usize,
    },
}

/// Below this length (metres) a vector has no usable direction.
const EPSILON: f32 = 1e-7;
