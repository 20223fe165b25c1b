//! Forward kinematics: local joint transforms to model and world space.
//!
//! Model space here is *root-relative*: positions are measured from the root
//! joint's world position, in f32, and orientations are world orientations.
//! Adding the f64 root position gives world space. Splitting it this way keeps
//! joint positions exact relative to the body however far the character has
//! walked, and keeps the per-joint loop in f32.

use crate::clip::Clip;
use crate::pose::Pose;
use crate::skeleton::Skeleton;
use glam::{DVec3, Quat, Vec3};

/// A posed skeleton: every joint's world orientation and root-relative
/// position, plus the root's world position.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelPose {
    /// The root joint's world position.
    pub root: DVec3,
    /// World orientation of each joint.
    pub rotations: Vec<Quat>,
    /// Position of each joint relative to `root`.
    pub positions: Vec<Vec3>,
}

impl ModelPose {
    /// An empty model pose for `joints` joints, to be filled by [`local_to_model`].
    #[must_use]
    pub fn new(joints: usize) -> ModelPose {
        ModelPose {
            root: DVec3::ZERO,
            rotations: vec![Quat::IDENTITY; joints],
            positions: vec![Vec3::ZERO; joints],
        }
    }

    /// A joint's world position, in f64.
    #[must_use]
    pub fn world_position(&self, joint: usize) -> DVec3 {
        self.root + self.positions[joint].as_dvec3()
    }

    /// The root-relative positions of the end sites of a skeleton.
    pub fn end_site_positions<'a>(
        &'a self,
        skeleton: &'a Skeleton,
    ) -> impl Iterator<Item = Vec3> + 'a {
        skeleton
            .end_sites
            .iter()
            .map(|e| self.positions[e.parent] + self.rotations[e.parent] * e.offset)
    }
}

/// Computes every joint's world orientation and root-relative position from a
/// local pose, writing into caller-owned buffers. Allocation-free.
///
/// # Panics
/// If the buffers' lengths differ from the skeleton's joint count.
pub fn local_to_model(skeleton: &Skeleton, pose: &Pose, out: &mut ModelPose) {
    out.root = pose.root;
    model_from_slices(
        &skeleton.parents,
        &pose.rotations,
        &pose.translations,
        &mut out.rotations,
        &mut out.positions,
    );
}

/// The core loop: parents come before children, so one pass in index order
/// suffices. `translations[0]` is ignored (the root sits at the origin of
/// model space).
fn model_from_slices(
    parents: &[Option<usize>],
    local_rotations: &[Quat],
    local_translations: &[Vec3],
    rotations: &mut [Quat],
    positions: &mut [Vec3],
) {
    let n = parents.len();
    assert!(
        local_rotations.len() == n
            && local_translations.len() == n
            && rotations.len() == n
            && positions.len() == n,
        "FK buffers must hold one entry per joint"
    );
    rotations[0] = local_rotations[0];
    positions[0] = Vec3::ZERO;
    for j in 1..n {
        let p = parents[j].unwrap_or(0);
        let parent_rotation = rotations[p];
        positions[j] = positions[p] + parent_rotation * local_translations[j];
        rotations[j] = parent_rotation * local_rotations[j];
    }
}

/// Forward kinematics for one frame of a clip, into a caller's buffer.
pub fn clip_frame_to_model(clip: &Clip, frame: usize, out: &mut ModelPose) {
    let skeleton = clip.skeleton();
    out.root = clip.root_position(frame);
    let translations = clip.translations(frame).unwrap_or(&skeleton.offsets);
    model_from_slices(
        &skeleton.parents,
        clip.rotations(frame),
        translations,
        &mut out.rotations,
        &mut out.positions,
    );
}

/// Root-relative joint positions for every frame of a clip, frame-major
/// (`frames × joints`). The world position of joint `j` at frame `f` is
/// `clip.root_position(f) + positions[f * joints + j]`.
#[must_use]
pub fn clip_positions(clip: &Clip) -> Vec<Vec3> {
    let n = clip.joint_count();
    let mut positions = vec![Vec3::ZERO; clip.frame_count() * n];
    let mut rotations = vec![Quat::IDENTITY; n];
    let skeleton = clip.skeleton();
    for (frame, out) in positions.chunks_exact_mut(n).enumerate() {
        let translations = clip.translations(frame).unwrap_or(&skeleton.offsets);
        model_from_slices(
            &skeleton.parents,
            clip.rotations(frame),
            translations,
            &mut rotations,
            out,
        );
    }
    positions
}

/// The rest pose (T-pose) from the offsets alone: identity rotations, the
/// root at its own offset.
#[must_use]
pub fn rest_pose(skeleton: &Skeleton) -> ModelPose {
    let mut pose = Pose::identity(skeleton.len());
    pose.translations.copy_from_slice(&skeleton.offsets);
    pose.root = skeleton.offsets[0].as_dvec3();
    let mut out = ModelPose::new(skeleton.len());
    local_to_model(skeleton, &pose, &mut out);
    out
}
