//! A chain of joints from a base down to an end effector.

use super::{IkError, JointLimit};
use crate::pose::Pose;
use crate::skeleton::Skeleton;

/// Joints from a base to an end effector, each the parent of the next, with
/// an optional rotation limit per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct IkChain {
    joints: Vec<usize>,
    limits: Vec<Option<JointLimit>>,
}

impl IkChain {
    /// The chain from `base` down to `effector`. Fails unless `base` is an
    /// ancestor of `effector` and the chain holds at least two joints.
    pub fn new(skeleton: &Skeleton, base: usize, effector: usize) -> Result<IkChain, IkError> {
        for joint in [base, effector] {
            if joint >= skeleton.len() {
                return Err(IkError::NoSuchJoint {
                    joint,
                    joints: skeleton.len(),
                });
            }
        }
        let mut joints = vec![effector];
        let mut j = effector;
        while j != base {
            match skeleton.parents[j] {
                Some(p) => {
                    joints.push(p);
                    j = p;
                }
                None => return Err(IkError::NotAnAncestor { base, effector }),
            }
        }
        if joints.len() < 2 {
            return Err(IkError::TooShort {
                needed: 2,
                found: joints.len(),
            });
        }
        joints.reverse();
        let limits = vec![None; joints.len()];
        Ok(IkChain { joints, limits })
    }

    /// Limits the rotation of one joint of the chain (a knee that bends one
    /// way). Joints outside the chain are ignored; the effector's limit has no
    /// effect because the effector is never rotated.
    #[must_use]
    pub fn with_limit(mut self, joint: usize, limit: JointLimit) -> IkChain {
        if let Some(k) = self.joints.iter().position(|&j| j == joint) {
            self.limits[k] = Some(limit);
        }
        self
    }

    /// The joints, base first, effector last.
    #[must_use]
    pub fn joints(&self) -> &[usize] {
        &self.joints
    }

    /// The limit on the `k`-th joint of the chain, if any.
    #[must_use]
    pub fn limit(&self, k: usize) -> Option<&JointLimit> {
        self.limits.get(k).and_then(Option::as_ref)
    }

    /// The effector joint.
    #[must_use]
    pub fn effector(&self) -> usize {
        self.joints[self.joints.len() - 1]
    }

    /// The chain's length when straight: the sum of its bones' lengths, from
    /// the pose's local translations. `L = Σ |t_k|` for the joints after the base.
    #[must_use]
    pub fn length(&self, pose: &Pose) -> f32 {
        self.joints[1..]
            .iter()
            .map(|&j| pose.translations[j].length())
            .sum()
    }
}
