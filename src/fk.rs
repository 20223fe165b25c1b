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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::{ChannelLayout, EndSite};
    use std::sync::Arc;

    fn chain() -> Skeleton {
        Skeleton {
            names: vec!["Hips".into(), "Spine".into(), "Head".into()],
            parents: vec![None, Some(0), Some(1)],
            offsets: vec![
                Vec3::ZERO,
                Vec3::new(0.0, 0.5, 0.0),
                Vec3::new(0.0, 0.4, 0.1),
            ],
            end_sites: vec![EndSite {
                parent: 2,
                offset: Vec3::new(0.0, 0.2, 0.0),
            }],
            channels: vec![ChannelLayout::default(); 3],
        }
    }

    #[test]
    fn twenty_km_from_the_origin_keeps_joint_positions_exact() {
        let skeleton = Arc::new(chain());
        let rotation = Quat::from_rotation_z(0.3) * Quat::from_rotation_x(-0.2);
        let roots = vec![
            DVec3::new(0.0, 0.9, 0.0),
            DVec3::new(20_000.0, 0.9, -13_000.0),
        ];
        let clip = Clip::new(skeleton, 1.0 / 60.0, roots, vec![rotation; 6], None).unwrap();
        let mut near = ModelPose::new(3);
        let mut far = ModelPose::new(3);
        clip_frame_to_model(&clip, 0, &mut near);
        clip_frame_to_model(&clip, 1, &mut far);
        assert_eq!(
            near.positions, far.positions,
            "root-relative positions are identical"
        );
        let head_far = far.world_position(2) - clip.root_position(1);
        assert!((head_far - near.positions[2].as_dvec3()).length() < 1e-9);
    }

    #[test]
    fn rest_pose_stacks_offsets_and_places_end_sites() {
        let skeleton = chain();
        let rest = rest_pose(&skeleton);
        assert!(rest.positions[2].abs_diff_eq(Vec3::new(0.0, 0.9, 0.1), 1e-6));
        let tip: Vec<Vec3> = rest.end_site_positions(&skeleton).collect();
        assert!(tip[0].abs_diff_eq(Vec3::new(0.0, 1.1, 0.1), 1e-6));
    }

    #[test]
    fn child_positions_follow_parent_rotations() {
        let skeleton = chain();
        let mut pose = Pose::identity(3);
        pose.translations.copy_from_slice(&skeleton.offsets);
        pose.translations[0] = Vec3::ZERO;
        pose.rotations[1] = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
        let mut out = ModelPose::new(3);
        local_to_model(&skeleton, &pose, &mut out);
        // The spine turned 90° about Z, so the head's (0, 0.4, 0.1) offset points along −X.
        assert!(out.positions[2].abs_diff_eq(Vec3::new(-0.4, 0.5, 0.1), 1e-6));
        assert!(out.rotations[2].abs_diff_eq(pose.rotations[1], 1e-6));
    }
}
