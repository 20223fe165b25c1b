//! The analytic two-bone solver (hip–knee–ankle, shoulder–elbow–wrist).
//!
//! ```text
//!              pole ◇
//!                  ╱
//!         b' ○ · ·          a: upper joint   l₁ = |b − a|
//!           ╱ ╲             b: middle joint  l₂ = |c − b|
//!      l₁  ╱   ╲ l₂         c: end joint     d  = clamp(|t − a|, |l₁ − l₂|, l₁ + l₂)
//!         ╱  α  ╲
//!      a ○───────● c' ✕ t   cos α = (l₁² + d² − l₂²) / (2 l₁ d)
//! ```
//!
//! The new middle joint is `b' = a + l₁(cos α·u + sin α·w)`, with `u` the unit
//! direction to the target and `w` the unit direction to the pole with its
//! `u` component removed, so the limb bends towards the pole. The upper joint
//! turns its bone onto `b' − a` and rolls so that the limb's plane normal
//! `(c − a) × (b − a)` becomes `u × w`; the middle joint then turns its bone
//! onto `c' − b'`. A middle joint that was a pure hinge about the plane normal
//! stays one. Out of reach, `d = l₁ + l₂`: the limb points straight at the
//! target.

use super::{EPSILON, IkError};
use crate::fk::{ModelPose, local_to_model};
use crate::pose::Pose;
use crate::skeleton::Skeleton;
use glam::{DVec3, Quat, Vec3};

/// Three joints, each the parent of the next: upper, middle and end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TwoBone {
    /// The limb's root joint (hip, shoulder).
    pub upper: usize,
    /// The joint that bends (knee, elbow).
    pub middle: usize,
    /// The joint placed on the target (ankle, wrist).
    pub end: usize,
}

/// What a two-bone solve achieved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoBoneReport {
    /// The final distance from the end joint to the target, in metres.
    pub error: f32,
    /// Whether the target was within reach.
    pub reachable: bool,
}

impl TwoBone {
    /// The limb ending at `end`: its parent is the middle joint and its
    /// grandparent the upper joint.
    pub fn new(skeleton: &Skeleton, end: usize) -> Result<TwoBone, IkError> {
        if end >= skeleton.len() {
            return Err(IkError::NoSuchJoint {
                joint: end,
                joints: skeleton.len(),
            });
        }
        let too_short = |found| IkError::TooShort { needed: 3, found };
        let middle = skeleton.parents[end].ok_or(too_short(1))?;
        let upper = skeleton.parents[middle].ok_or(too_short(2))?;
        Ok(TwoBone { upper, middle, end })
    }

    /// Rotates the upper and middle joints of `pose` so that the end joint
    /// reaches `target`, bending towards `pole` (both world positions).
    /// `model` is scratch for forward kinematics and holds the solved pose on
    /// return. Allocation-free.
    ///
    /// # Panics
    /// If `pose` or `model` do not have one entry per joint of `skeleton`.
    pub fn solve(
        &self,
        skeleton: &Skeleton,
        target: DVec3,
        pole: DVec3,
        pose: &mut Pose,
        model: &mut ModelPose,
    ) -> TwoBoneReport {
        local_to_model(skeleton, pose, model);
        let target = (target - pose.root).as_vec3();
        let pole = (pole - pose.root).as_vec3();
        let limb = Limb {
            upper: model.positions[self.upper],
            middle: model.positions[self.middle],
            end: model.positions[self.end],
            upper_world: model.rotations[self.upper],
            parent_world: skeleton.parents[self.upper]
                .map_or(Quat::IDENTITY, |p| model.rotations[p]),
            middle_local: pose.rotations[self.middle],
        };
        let solved = limb.solve(target, pole);
        pose.rotations[self.upper] = solved.upper_local;
        pose.rotations[self.middle] = solved.middle_local;
        local_to_model(skeleton, pose, model);
        TwoBoneReport {
            error: model.positions[self.end].distance(target),
            reachable: solved.reachable,
        }
    }
}

/// A posed three-joint limb, as forward kinematics placed it: what the
/// closed-form solve needs, so that a caller that has already placed the
/// limb (foot locking places only the legs) need not run FK on the whole
/// skeleton. Positions share one frame (root-relative, like
/// [`ModelPose::positions`]); rotations are world orientations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limb {
    /// The upper joint's position (hip, shoulder).
    pub upper: Vec3,
    /// The middle joint's position (knee, elbow).
    pub middle: Vec3,
    /// The end joint's position (ankle, wrist).
    pub end: Vec3,
    /// The upper joint's world orientation.
    pub upper_world: Quat,
    /// The world orientation of the upper joint's parent.
    pub parent_world: Quat,
    /// The middle joint's local rotation.
    pub middle_local: Quat,
}

/// The rotations a limb solve produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbSolution {
    /// The upper joint's new local rotation.
    pub upper_local: Quat,
    /// The middle joint's new local rotation.
    pub middle_local: Quat,
    /// The middle joint's new world orientation (to place the end joint's
    /// own rotation under it).
    pub middle_world: Quat,
    /// Whether the target was within reach.
    pub reachable: bool,
}

impl Limb {
    /// The closed-form solve (see the module docs): the end joint reaches
    /// `target`, the limb bending towards `pole`. Allocation-free.
    #[must_use]
    pub fn solve(&self, target: Vec3, pole: Vec3) -> LimbSolution {
        let (a, b, c) = (self.upper, self.middle, self.end);
        let (l1, l2) = ((b - a).length(), (c - b).length());
        let to_target = target - a;
        let u = to_target
            .try_normalize()
            .or((c - a).try_normalize())
            .or((b - a).try_normalize())
            .unwrap_or(Vec3::NEG_Y);
        let reach = to_target.length();
        let d = reach.clamp((l1 - l2).abs(), l1 + l2);
        let w = perpendicular(pole - a, u)
            .or(perpendicular(b - a, u))
            .unwrap_or_else(|| u.any_orthonormal_vector());
        let cos_a = if l1 * d > EPSILON {
            ((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d)).clamp(-1.0, 1.0)
        } else {
            1.0
        };
        let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
        let b_new = a + l1 * (cos_a * u + sin_a * w);
        let c_new = a + d * u;

        let upper_turn = upper_rotation(a, b, c, b_new, u.cross(w), u);
        let upper_local = (self.parent_world.inverse() * upper_turn * self.upper_world).normalize();
        let frame = upper_turn * self.upper_world;
        let mut middle_local = self.middle_local;
        let shank = upper_turn * (c - b);
        if let (Some(from), Some(to)) = (shank.try_normalize(), (c_new - b_new).try_normalize()) {
            let turn = Quat::from_rotation_arc(from, to);
            let local = (frame.inverse() * turn * frame * self.middle_local).normalize();
            if local.is_finite() {
                middle_local = local;
            }
        }
        LimbSolution {
            upper_local,
            middle_local,
            middle_world: self.parent_world * upper_local * middle_local,
            reachable: reach <= l1 + l2 && reach >= (l1 - l2).abs(),
        }
    }
}

/// The unit component of `v` perpendicular to unit `axis`, if it has one.
fn perpendicular(v: Vec3, axis: Vec3) -> Option<Vec3> {
    let p = v - axis * v.dot(axis);
    (p.length() > EPSILON * 10.0).then(|| p.normalize())
}

/// The world rotation of the upper joint: the bone `b − a` turns onto
/// `b' − a`, then rolls about it so that the limb's plane normal
/// `(c − a) × (b − a)` becomes `normal`. With a zero-length upper bone the
/// whole limb `c − a` turns onto `u` instead; a straight limb (no plane) only
/// turns.
fn upper_rotation(a: Vec3, b: Vec3, c: Vec3, b_new: Vec3, normal: Vec3, u: Vec3) -> Quat {
    let (from, to) = match ((b - a).try_normalize(), (b_new - a).try_normalize()) {
        (Some(from), Some(to)) => (from, to),
        _ => match (c - a).try_normalize() {
            Some(from) => (from, u),
            None => return Quat::IDENTITY,
        },
    };
    let turn = Quat::from_rotation_arc(from, to);
    let old_normal = (c - a).cross(b - a);
    let (Some(old_normal), Some(normal)) = (
        (old_normal.length() > EPSILON * 10.0).then(|| old_normal.normalize()),
        normal.try_normalize(),
    ) else {
        return turn;
    };
    let turned = turn * old_normal;
    let roll = to.dot(turned.cross(normal)).atan2(turned.dot(normal));
    (Quat::from_axis_angle(to, roll) * turn).normalize()
}
