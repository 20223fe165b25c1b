//! A single frame of local joint transforms: what sampling and blending
//! produce and forward kinematics consumes.

use crate::root_frame::RootFrame;
use glam::{DVec3, Quat, Vec3};

/// One frame's local transforms for every joint of a skeleton.
///
/// The root's world position is kept in f64 so that a character far from the
/// origin (20 km of walking) keeps millimetre precision; everything else is
/// f32 and relative to a parent. `translations[0]` is unused and kept at zero:
/// the root's translation is `root`.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// The root joint's world position.
    pub root: DVec3,
    /// Each joint's local rotation; the root's is its world orientation.
    pub rotations: Vec<Quat>,
    /// Each joint's local translation in its parent's frame: the rest offset,
    /// or the animated value where the clip animates it.
    pub translations: Vec<Vec3>,
}

impl Pose {
    /// Copies `from` into this pose without allocating (a derived
    /// `clone_from` would reallocate).
    ///
    /// # Panics
    /// If the joint counts differ.
    pub fn copy_from(&mut self, from: &Pose) {
        self.root = from.root;
        self.rotations.copy_from_slice(&from.rotations);
        self.translations.copy_from_slice(&from.translations);
    }

    /// Moves the pose rigidly over the floor by `by` (see
    /// [`RootFrame::move_point`]): only the root is in world space.
    pub fn move_rigidly(&mut self, by: &RootFrame) {
        self.root = by.move_point(self.root);
        if let Some(r) = self.rotations.first_mut() {
            *r = by.move_rotation(*r);
        }
    }

    /// A pose of `joints` joints at the origin with identity rotations and
    /// zero translations, to be filled by a sampler.
    #[must_use]
    pub fn identity(joints: usize) -> Pose {
        Pose {
            root: DVec3::ZERO,
            rotations: vec![Quat::IDENTITY; joints],
            translations: vec![Vec3::ZERO; joints],
        }
    }

    /// The number of joints.
    #[must_use]
    pub fn len(&self) -> usize {
        self.rotations.len()
    }

    /// Whether the pose has no joints.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.rotations.is_empty()
    }
}
