//! Cyclic coordinate descent.
//!
//! ```text
//!   pass k, joint j:   e = effector, t = target, p = joint position
//!
//!        t ✕                 rotate joint j by the angle between
//!         ╲                  (e − p) and (t − p), about their cross
//!          ╲  ● e            product, so the effector points at t
//!           ╲╱
//!            ○ p
//! ```
//!
//! Each pass visits the joints from the one nearest the effector back to the
//! base. A step whose angle is undefined (a zero-length vector, or parallel
//! or opposite vectors) is skipped. Passes stop once the effector is within
//! the tolerance of the target, after the iteration limit, or when a whole
//! pass changes nothing.

use super::{EPSILON, IkChain};
use crate::fk::{ModelPose, local_to_model};
use crate::pose::Pose;
use crate::skeleton::Skeleton;
use glam::{DVec3, Quat, Vec3};

/// Settings for cyclic coordinate descent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CcdSolver {
    /// The most passes over the chain.
    pub max_iterations: usize,
    /// Stop when the effector is this close to the target, as a fraction of
    /// the chain's straight length.
    pub tolerance: f32,
}

impl Default for CcdSolver {
    /// 1000 passes, a tolerance of 1e-5 of the chain length.
    fn default() -> CcdSolver {
        CcdSolver {
            max_iterations: 1000,
            tolerance: 1e-5,
        }
    }
}

/// What a CCD solve achieved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CcdReport {
    /// Passes run.
    pub iterations: usize,
    /// The final distance from effector to target, in metres.
    pub error: f32,
    /// Whether the error is within the tolerance.
    pub converged: bool,
}

impl CcdSolver {
    /// Rotates the chain's joints in `pose` so that its effector reaches
    /// `target` (a world position), or gets as close as it can. `model` is
    /// scratch for forward kinematics and holds the solved pose on return.
    /// Allocation-free.
    ///
    /// # Panics
    /// If `pose` or `model` do not have one entry per joint of `skeleton`.
    pub fn solve(
        &self,
        skeleton: &Skeleton,
        chain: &IkChain,
        target: DVec3,
        pose: &mut Pose,
        model: &mut ModelPose,
    ) -> CcdReport {
        local_to_model(skeleton, pose, model);
        let target = (target - pose.root).as_vec3();
        let joints = chain.joints();
        let effector = chain.effector();
        let length = chain.length(pose);
        let tolerance = self.tolerance * length.max(EPSILON);
        if model.positions[joints[0]].distance(target) >= length - tolerance {
            // At or beyond full reach CCD only creeps towards the straight
            // chain, so straighten it towards the target directly.
            stretch_towards(skeleton, chain, target, pose, model);
        }
        let mut error = model.positions[effector].distance(target);
        let mut iterations = 0;
        while error > tolerance && iterations < self.max_iterations {
            iterations += 1;
            let mut moved = false;
            for k in (0..joints.len() - 1).rev() {
                let tip = model.positions[effector];
                moved |= aim_joint(skeleton, chain, k, tip, target, pose, model);
            }
            error = model.positions[effector].distance(target);
            if !moved {
                break;
            }
        }
        local_to_model(skeleton, pose, model);
        CcdReport {
            iterations,
            error,
            converged: error <= tolerance,
        }
    }
}

/// Points every bone of the chain, from the base outwards, at `target`:
/// the straight chain that gets closest to a target at or beyond reach.
/// Joint limits still apply.
fn stretch_towards(
    skeleton: &Skeleton,
    chain: &IkChain,
    target: Vec3,
    pose: &mut Pose,
    model: &mut ModelPose,
) {
    let joints = chain.joints();
    for k in 0..joints.len() - 1 {
        let next = model.positions[joints[k + 1]];
        aim_joint(skeleton, chain, k, next, target, pose, model);
    }
}

/// Turns the chain's `k`-th joint so that `tip` (a point it carries) points
/// at `target`, within the joint's limit, and refreshes the chain below it.
/// Returns false, changing nothing, when the turn is undefined.
fn aim_joint(
    skeleton: &Skeleton,
    chain: &IkChain,
    k: usize,
    tip: Vec3,
    target: Vec3,
    pose: &mut Pose,
    model: &mut ModelPose,
) -> bool {
    let joints = chain.joints();
    let joint = joints[k];
    let p = model.positions[joint];
    let Some(delta) = step_rotation(tip - p, target - p) else {
        return false;
    };
    let parent = skeleton.parents[joint].map_or(Quat::IDENTITY, |q| model.rotations[q]);
    let mut local = (parent.inverse() * delta * model.rotations[joint]).normalize();
    if let Some(limit) = chain.limit(k) {
        local = limit.apply(local);
    }
    if !local.is_finite() {
        return false;
    }
    pose.rotations[joint] = local;
    refresh_chain(skeleton, pose, &joints[k..], model);
    true
}

/// The world rotation that turns direction `from` onto direction `to`, or
/// `None` when the angle is undefined: a vector shorter than [`EPSILON`], or
/// the two (anti)parallel so that their cross product has no direction.
///
/// `axis = normalize(from × to)`, `angle = atan2(|from × to|, from · to)`.
fn step_rotation(from: Vec3, to: Vec3) -> Option<Quat> {
    if from.length() < EPSILON || to.length() < EPSILON {
        return None;
    }
    let (from, to) = (from.normalize(), to.normalize());
    let cross = from.cross(to);
    let sin = cross.length();
    if sin.is_nan() || sin <= 1e-7 {
        return None;
    }
    let angle = sin.atan2(from.dot(to));
    Some(Quat::from_axis_angle(cross / sin, angle))
}

/// Recomputes world rotations and positions of `joints` (a parent-to-child
/// run of a chain) after the first one's local rotation changed. Joints off
/// the chain are left stale until the final full pass.
fn refresh_chain(skeleton: &Skeleton, pose: &Pose, joints: &[usize], model: &mut ModelPose) {
    for &j in joints {
        match skeleton.parents[j] {
            Some(p) => {
                let parent = model.rotations[p];
                model.positions[j] = model.positions[p] + parent * pose.translations[j];
                model.rotations[j] = parent * pose.rotations[j];
            }
            None => {
                model.positions[j] = Vec3::ZERO;
                model.rotations[j] = pose.rotations[j];
            }
        }
    }
}
