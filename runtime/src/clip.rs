//! Clips: a skeleton animated over evenly spaced frames.

use crate::pose::Pose;
use crate::skeleton::Skeleton;
use glam::{DVec3, Quat, Vec3};
use std::sync::Arc;

/// Why a clip could not be built from its parts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClipError {
    /// The arrays do not have one entry per frame (and joint).
    #[error("clip arrays disagree: {0}")]
    Shape(String),
    /// The frame time is not a positive finite number.
    #[error("frame time must be positive and finite, found {0}")]
    FrameTime(f64),
}

/// A clip taken apart: skeleton, frame time, root positions, rotations and
/// optional translations, in the order [`Clip::new`] takes them.
pub type ClipParts = (Arc<Skeleton>, f64, Vec<DVec3>, Vec<Quat>, Option<Vec<Vec3>>);

/// A motion clip: per frame, the root's world position and every joint's
/// local rotation, plus local translations where the source animates them.
///
/// Storage is frame-major and contiguous: the rotations of frame `f` are
/// `rotations[f * joints .. (f + 1) * joints]`, which is the order every hot
/// loop (sampling, features, FK over a clip) walks.
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    skeleton: Arc<Skeleton>,
    /// [`Skeleton::hips`], found once: sampling a loop asks for it.
    hips: usize,
    frame_time: f64,
    root_positions: Vec<DVec3>,
    rotations: Vec<Quat>,
    translations: Option<Vec<Vec3>>,
}

impl Clip {
    /// Builds a clip, checking that every array has one entry per frame (and
    /// per joint). `translations`, when given, holds every joint's local
    /// translation per frame; joints that are not animated hold their offset.
    pub fn new(
        skeleton: Arc<Skeleton>,
        frame_time: f64,
        root_positions: Vec<DVec3>,
        rotations: Vec<Quat>,
        translations: Option<Vec<Vec3>>,
    ) -> Result<Clip, ClipError> {
        if !(frame_time.is_finite() && frame_time > 0.0) {
            return Err(ClipError::FrameTime(frame_time));
        }
        let frames = root_positions.len();
        let joints = skeleton.len();
        if rotations.len() != frames * joints {
            return Err(ClipError::Shape(format!(
                "{} rotations for {frames} frames of {joints} joints",
                rotations.len()
            )));
        }
        if let Some(t) = &translations
            && t.len() != frames * joints
        {
            return Err(ClipError::Shape(format!(
                "{} translations for {frames} frames of {joints} joints",
                t.len()
            )));
        }
        Ok(Clip {
            hips: skeleton.hips(),
            skeleton,
            frame_time,
            root_positions,
            rotations,
            translations,
        })
    }

    /// Builds a clip from a list of poses of the same skeleton.
    pub fn from_poses(
        skeleton: Arc<Skeleton>,
        frame_time: f64,
        poses: &[Pose],
    ) -> Result<Clip, ClipError> {
        let animated = skeleton.has_joint_translations();
        let root_positions = poses.iter().map(|p| p.root).collect();
        let rotations = poses
            .iter()
            .flat_map(|p| p.rotations.iter().copied())
            .collect();
        let translations = animated.then(|| {
            poses
                .iter()
                .flat_map(|p| p.translations.iter().copied())
                .collect()
        });
        Clip::new(
            skeleton,
            frame_time,
            root_positions,
            rotations,
            translations,
        )
    }

    /// The skeleton this clip animates.
    #[must_use]
    pub fn skeleton(&self) -> &Arc<Skeleton> {
        &self.skeleton
    }

    /// The joint that carries the travel ([`Skeleton::hips`]).
    #[must_use]
    pub fn hips(&self) -> usize {
        self.hips
    }

    /// Seconds between frames.
    #[must_use]
    pub fn frame_time(&self) -> f64 {
        self.frame_time
    }

    /// Frames per second.
    #[must_use]
    pub fn fps(&self) -> f64 {
        1.0 / self.frame_time
    }

    /// The number of frames.
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.root_positions.len()
    }

    /// The number of joints.
    #[must_use]
    pub fn joint_count(&self) -> usize {
        self.skeleton.len()
    }

    /// The time from the first frame to the last, in seconds.
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.frame_count().saturating_sub(1) as f64 * self.frame_time
    }

    /// The root's world position at a frame.
    #[must_use]
    pub fn root_position(&self, frame: usize) -> DVec3 {
        self.root_positions[frame]
    }

    /// Every frame's root position.
    #[must_use]
    pub fn root_positions(&self) -> &[DVec3] {
        &self.root_positions
    }

    /// Every frame's root position, for editing.
    pub fn root_positions_mut(&mut self) -> &mut [DVec3] {
        &mut self.root_positions
    }

    /// The local rotations of one frame.
    #[must_use]
    pub fn rotations(&self, frame: usize) -> &[Quat] {
        let n = self.joint_count();
        &self.rotations[frame * n..(frame + 1) * n]
    }

    /// The local rotations of one frame, for editing.
    pub fn rotations_mut(&mut self, frame: usize) -> &mut [Quat] {
        let n = self.joint_count();
        &mut self.rotations[frame * n..(frame + 1) * n]
    }

    /// All rotations, frame-major.
    #[must_use]
    pub fn all_rotations(&self) -> &[Quat] {
        &self.rotations
    }

    /// The animated local translations of one frame, if the clip has any.
    #[must_use]
    pub fn translations(&self, frame: usize) -> Option<&[Vec3]> {
        let n = self.joint_count();
        self.translations
            .as_ref()
            .map(|t| &t[frame * n..(frame + 1) * n])
    }

    /// The animated local translations of one frame, for editing.
    pub fn translations_mut(&mut self, frame: usize) -> Option<&mut [Vec3]> {
        let n = self.joint_count();
        self.translations
            .as_mut()
            .map(|t| &mut t[frame * n..(frame + 1) * n])
    }

    /// A joint's local translation at a frame: the animated value, or the
    /// rest offset. The root's is zero, since its translation is the root
    /// position.
    #[must_use]
    pub fn local_translation(&self, frame: usize, joint: usize) -> Vec3 {
        if joint == 0 {
            return Vec3::ZERO;
        }
        match self.translations(frame) {
            Some(t) => t[joint],
            None => self.skeleton.offsets[joint],
        }
    }

    /// Copies a frame into a caller's pose without allocating.
    ///
    /// # Panics
    /// If the pose has a different number of joints.
    pub fn write_pose(&self, frame: usize, pose: &mut Pose) {
        assert_eq!(
            pose.len(),
            self.joint_count(),
            "pose and clip differ in joints"
        );
        pose.root = self.root_positions[frame];
        pose.rotations.copy_from_slice(self.rotations(frame));
        match self.translations(frame) {
            Some(t) => pose.translations.copy_from_slice(t),
            None => pose.translations.copy_from_slice(&self.skeleton.offsets),
        }
        pose.translations[0] = Vec3::ZERO;
    }

    /// One frame as a new pose.
    #[must_use]
    pub fn pose(&self, frame: usize) -> Pose {
        let mut pose = Pose::identity(self.joint_count());
        self.write_pose(frame, &mut pose);
        pose
    }

    /// Takes the animation apart, for operations that rebuild it.
    #[must_use]
    pub fn into_parts(self) -> ClipParts {
        (
            self.skeleton,
            self.frame_time,
            self.root_positions,
            self.rotations,
            self.translations,
        )
    }
}
