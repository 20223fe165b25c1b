//! Crossfade: both clips keep playing while a smooth weight moves from the
//! source to the destination.
//!
//! ```text
//!  weight 1 |            ______ destination
//!           |         .-'
//!           |      .-'            w(t) = smootherstep(t / T)
//!         0 |_____'________ source
//!           0            T
//! ```
//!
//! Joints are slerped per joint, translations and the root position lerped.
//! The destination must already be aligned under the source (see
//! [`crate::alignment`]), so the root is blended in the aligned frame. With a
//! motion root below the root joint ([`Crossfade::with_motion_root`]) the
//! hips' world transform is what is blended, and the root joint is placed
//! back above the blended hips.

use super::BlendError;
use super::motion_root::{place_root, world_transform};
use super::rotation_math::smootherstep;
use crate::interp::{SlerpWeights, nlerp};
use crate::pose::Pose;
use crate::skeleton::Skeleton;
use glam::Quat;

/// A crossfade of a fixed duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossfade {
    duration: f32,
    elapsed: f32,
    /// The motion root ([`Skeleton::hips`]): 0, or a child of the root.
    hips: usize,
}

impl Crossfade {
    /// An idle crossfade lasting `duration` seconds.
    pub fn new(duration: f32) -> Result<Crossfade, BlendError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(BlendError::Parameter(format!(
                "crossfade duration must be positive, found {duration}"
            )));
        }
        Ok(Crossfade {
            duration,
            elapsed: f32::INFINITY,
            hips: 0,
        })
    }

    /// Blends the skeleton's hips ([`Skeleton::hips`]) as the root channel
    /// instead of the root joint. A rig whose hips are its root is unchanged.
    #[must_use]
    pub fn with_motion_root(mut self, skeleton: &Skeleton) -> Crossfade {
        self.hips = skeleton.hips();
        self
    }

    /// Seconds from all-source to all-destination.
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.duration
    }

    /// Begins the fade: the weight is 0 (all source).
    pub fn start(&mut self) {
        self.elapsed = 0.0;
    }

    /// The destination's weight now, in `[0, 1]`.
    #[must_use]
    pub fn weight(&self) -> f32 {
        smootherstep(self.elapsed / self.duration)
    }

    /// Whether the source still shows.
    #[must_use]
    pub fn is_active(&self) -> bool {
        self.elapsed < self.duration
    }

    /// Advances `dt` seconds and writes the blend of the two current poses.
    /// Returns whether the source still shows; once `false`, `out` equals
    /// `dst`. Allocation-free.
    pub fn update(&mut self, dt: f32, src: &Pose, dst: &Pose, out: &mut Pose) -> bool {
        self.elapsed += dt;
        blend_poses(src, dst, self.weight(), self.hips, out);
        self.is_active()
    }
}

/// `out = (1 − w)·a + w·b`: root and translations lerped, rotations slerped
/// the short way. At `w = 1` the output is exactly `b`. When `hips` (the
/// motion root, 0 or a child of the root) is not the root, its world position
/// and orientation are blended instead of the root joint's, and the root
/// joint is placed back above them.
///
/// # Panics
/// If the joint counts differ.
pub fn blend_poses(a: &Pose, b: &Pose, w: f32, hips: usize, out: &mut Pose) {
    // The slerp weights depend on `w` alone: built once for every joint.
    let weights = SlerpWeights::new(w);
    blend_poses_by(a, b, w, hips, |p, q, _| weights.apply(p, q), out);
}

/// [`blend_poses`] with rotations nlerped (lerped, then normalised): about
/// a third of the cost, and the same to within a few thousandths of a
/// degree between poses of one gait, as blend spaces blend them.
///
/// # Panics
/// If the joint counts differ.
pub fn blend_poses_nlerp(a: &Pose, b: &Pose, w: f32, hips: usize, out: &mut Pose) {
    blend_poses_by(a, b, w, hips, nlerp, out);
}

/// The blend with `rotate` for the rotations, inlined into the loop.
fn blend_poses_by(
    a: &Pose,
    b: &Pose,
    w: f32,
    hips: usize,
    rotate: impl Fn(Quat, Quat, f32) -> Quat,
    out: &mut Pose,
) {
    assert!(
        a.len() == b.len() && a.len() == out.len(),
        "crossfaded poses must have the same joints"
    );
    if w >= 1.0 {
        out.copy_from(b);
        return;
    }
    out.root = a.root.lerp(b.root, f64::from(w));
    for ((o, qa), qb) in out.rotations.iter_mut().zip(&a.rotations).zip(&b.rotations) {
        *o = rotate(*qa, *qb, w);
    }
    for ((o, ta), tb) in out
        .translations
        .iter_mut()
        .zip(&a.translations)
        .zip(&b.translations)
    {
        *o = ta.lerp(*tb, w);
    }
    if hips != 0 {
        let ((pa, qa), (pb, qb)) = (world_transform(a, hips), world_transform(b, hips));
        place_root(out, hips, pa.lerp(pb, f64::from(w)), rotate(qa, qb, w));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::walk;

    #[test]
    fn starts_on_the_source_and_ends_exactly_on_the_destination() {
        let (a, b) = (walk(40, 1.2, 0.0, 0.0, 0.5), walk(40, 2.4, 0.0, 1.0, 0.8));
        let mut fade = Crossfade::new(0.25).unwrap();
        fade.start();
        assert_eq!(fade.weight(), 0.0);
        let mut out = Pose::identity(a.joint_count());
        let dt = a.frame_time() as f32;
        let mut last_weight = 0.0;
        let mut k = 0;
        while fade.update(dt, &a.pose(k), &b.pose(k), &mut out) {
            assert!(fade.weight() > last_weight, "the weight rises");
            last_weight = fade.weight();
            k += 1;
        }
        assert_eq!(out, b.pose(k));
        assert_eq!(k + 1, (0.25f32 / dt).ceil() as usize);
        assert!(Crossfade::new(0.0).is_err());
    }
}
