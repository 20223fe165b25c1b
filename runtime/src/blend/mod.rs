//! Blends that hide the seam when a character switches from clip A at frame
//! `i` to clip B at frame `j` (B already aligned under A, see
//! [`crate::alignment`]).
//!
//! ```text
//!  cut          A A A A|B B B B          switch at once
//!  interpolate  A A A A|x x x|B B B      N extra frames, joints slerped,
//!                                        root follows blended velocities
//!  crossfade    A A A A|a→b a→b|B B      both play, weight 0 → 1
//!  inertialize  A A A A|B+o B+o|B B      switch at once, offset o = A − B
//!                                        decays to zero (spring or quintic)
//!  dead blend   A A A A|a'→b a'→b|B B    A extrapolated (velocity decaying)
//!                                        fades into B
//! ```
//!
//! Every blend is a type that a controller advances one fixed step at a time
//! with caller-owned buffers and no allocation per step, and every blend has
//! an offline form over clips ([`concat::blend_clips`]) that drives the same
//! type.

pub mod concat;
pub mod crossfade;
pub mod dead_blend;
pub mod decay;
pub mod inertialize;
pub mod interpolate;
pub mod motion_root;
pub mod rotation_math;

pub use concat::{Concatenation, blend_clips};
pub use crossfade::Crossfade;
pub use dead_blend::DeadBlend;
pub use inertialize::{InertialForm, InertializeConfig, Inertializer};
pub use interpolate::Interpolation;

use crate::clip::Clip;
use crate::interp::scaled_angle_axis as rotation_vector;
use crate::pose::Pose;
use crate::root_frame::RootFrame;
use glam::Vec3;
use serde::{Deserialize, Serialize};

/// Why a blend could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BlendError {
    /// The two clips do not animate the same skeleton layout.
    #[error("clips differ in joints: {0} against {1}")]
    Joints(usize, usize),
    /// A transition frame lies outside its clip.
    #[error("frame {frame} is outside a clip of {frames} frames")]
    Frame {
        /// The requested frame.
        frame: usize,
        /// The clip's frame count.
        frames: usize,
    },
    /// A parameter is out of range (negative duration, zero frames...).
    #[error("bad blend parameter: {0}")]
    Parameter(String),
    /// The clips have different frame rates; resample B first.
    #[error("clips differ in frame time: {0} s against {1} s")]
    FrameTime(f64, f64),
    /// The output clip could not be assembled.
    #[error(transparent)]
    Clip(#[from] crate::clip::ClipError),
}

/// Which blend to use and its parameter. Serde-deserialisable, so a state
/// machine's RON file names it directly, e.g. `Inertialize(( root: Spring((
/// halflife: 0.1)), joints: Quintic(( duration: 0.3, clamp_overshoot: false))))`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum BlendKind {
    /// Switch at once: the baseline.
    Cut,
    /// The course's method: `frames` in-between frames.
    Interpolate {
        /// The number of in-between frames.
        frames: usize,
    },
    /// Both clips play for `duration` seconds under a smooth weight.
    Crossfade {
        /// Seconds from all-A to all-B.
        duration: f32,
    },
    /// Switch at once and decay the offset.
    Inertialize(InertializeConfig),
    /// Extrapolate the source with decaying velocity and crossfade to the
    /// destination (Holden's dead blending).
    DeadBlend {
        /// Seconds from all-source to all-destination.
        duration: f32,
        /// Seconds for the source's extrapolated velocity to halve.
        halflife: f32,
    },
}

impl Default for BlendKind {
    /// The measured best: inertialization with its default forms.
    fn default() -> Self {
        BlendKind::Inertialize(InertializeConfig::default())
    }
}

/// The time derivative of a [`Pose`] (a velocity, or an acceleration when
/// taken twice), with the same joint layout.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseDerivative {
    /// Rate of the root's world position.
    pub root: Vec3,
    /// Angular rate of each local rotation, in the parent's frame (the
    /// root's in world): `q̇ = ½ ω q`.
    pub angular: Vec<Vec3>,
    /// Rate of each local translation.
    pub translations: Vec<Vec3>,
}

impl PoseDerivative {
    /// All zero, for `joints` joints.
    #[must_use]
    pub fn zero(joints: usize) -> PoseDerivative {
        PoseDerivative {
            root: Vec3::ZERO,
            angular: vec![Vec3::ZERO; joints],
            translations: vec![Vec3::ZERO; joints],
        }
    }

    /// The number of joints.
    #[must_use]
    pub fn len(&self) -> usize {
        self.angular.len()
    }

    /// Whether it has no joints.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.angular.is_empty()
    }
}

/// A pose with its velocity and acceleration: what a blend needs to know
/// about each side at the switch.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionState {
    /// The pose at the switch.
    pub pose: Pose,
    /// Its velocity.
    pub velocity: PoseDerivative,
    /// Its acceleration.
    pub acceleration: PoseDerivative,
}

impl MotionState {
    /// Moves the state rigidly over the floor by `by`: the root's pose and
    /// its world-space rates turn and shift with it; local joints are as
    /// they were.
    pub fn move_rigidly(&mut self, by: &RootFrame) {
        self.pose.move_rigidly(by);
        for d in [&mut self.velocity, &mut self.acceleration] {
            d.root = by.move_vector(d.root);
            if let Some(w) = d.angular.first_mut() {
                *w = by.move_vector(*w);
            }
        }
    }

    /// A resting state (identity pose, zero rates) for `joints` joints, to be
    /// filled by [`MotionState::set_from_samples`] or
    /// [`MotionState::set_from_clip`].
    #[must_use]
    pub fn new(joints: usize) -> MotionState {
        MotionState {
            pose: Pose::identity(joints),
            velocity: PoseDerivative::zero(joints),
            acceleration: PoseDerivative::zero(joints),
        }
    }

    /// Fills the state at `current` from its neighbours one step `dt` before
    /// and after, with central differences. Allocation-free.
    ///
    /// Linear: `v = (x₊ − x₋) / 2dt`, `a = (x₊ − 2x + x₋) / dt²`.
    /// Angular: with `d₋ = log(q q₋⁻¹)` and `d₊ = log(q₊ q⁻¹)`,
    /// `ω = (d₋ + d₊) / 2dt` and `α = (d₊ − d₋) / dt²`.
    ///
    /// These are the rates for which `x + v dt + a dt²/2` is exactly the next
    /// sample, so a blend that matches them leaves the first output step where
    /// the source would have gone.
    ///
    /// # Panics
    /// If the poses and the state differ in joint count.
    pub fn set_from_samples(&mut self, before: &Pose, current: &Pose, after: &Pose, dt: f32) {
        let n = self.pose.len();
        assert!(
            before.len() == n && current.len() == n && after.len() == n,
            "motion state and poses differ in joints"
        );
        self.pose.copy_from(current);
        fill_rates(
            before,
            current,
            after,
            dt,
            &mut self.velocity,
            &mut self.acceleration,
        );
    }

    /// Fills the state at a frame of a clip. At the clip's first (last)
    /// frame the missing neighbour is the other one mirrored through the
    /// frame, so the velocity is the one-sided difference and the
    /// acceleration zero. Allocation-free.
    ///
    /// # Panics
    /// If the frame is outside the clip or the joint counts differ.
    pub fn set_from_clip(&mut self, clip: &Clip, frame: usize, scratch: &mut [Pose; 2]) {
        let last = clip.frame_count() - 1;
        let [before, after] = scratch;
        clip.write_pose(frame, &mut self.pose);
        match (frame > 0, frame < last) {
            (true, true) => {
                clip.write_pose(frame - 1, before);
                clip.write_pose(frame + 1, after);
            }
            (false, true) => {
                clip.write_pose(frame + 1, after);
                mirror_pose(&self.pose, after, before);
            }
            (true, false) => {
                clip.write_pose(frame - 1, before);
                mirror_pose(&self.pose, before, after);
            }
            (false, false) => {
                before.copy_from(&self.pose);
                after.copy_from(&self.pose);
            }
        }
        fill_rates(
            before,
            &self.pose,
            after,
            clip.frame_time() as f32,
            &mut self.velocity,
            &mut self.acceleration,
        );
    }

    /// The state at a frame of a clip, allocating (offline use).
    #[must_use]
    pub fn from_clip(clip: &Clip, frame: usize) -> MotionState {
        let n = clip.joint_count();
        let mut state = MotionState::new(n);
        let mut scratch = [Pose::identity(n), Pose::identity(n)];
        state.set_from_clip(clip, frame, &mut scratch);
        state
    }
}

/// `out = 2·centre − other` on every channel; for rotations
/// `out = centre · other⁻¹ · centre`, the step from `other` to `centre`
/// taken once more.
fn mirror_pose(centre: &Pose, other: &Pose, out: &mut Pose) {
    out.root = 2.0 * centre.root - other.root;
    for j in 0..centre.len() {
        let (c, o) = (centre.rotations[j], other.rotations[j]);
        out.rotations[j] = (c * o.inverse() * c).normalize();
        out.translations[j] = 2.0 * centre.translations[j] - other.translations[j];
    }
}

/// Central-difference rates of every channel of a pose (see
/// [`MotionState::set_from_samples`]).
fn fill_rates(
    before: &Pose,
    current: &Pose,
    after: &Pose,
    dt: f32,
    velocity: &mut PoseDerivative,
    acceleration: &mut PoseDerivative,
) {
    let (vr, ar) = linear_rates(
        (before.root - current.root).as_vec3(),
        (after.root - current.root).as_vec3(),
        dt,
    );
    velocity.root = vr;
    acceleration.root = ar;
    for j in 0..current.len() {
        let back = rotation_vector(current.rotations[j] * before.rotations[j].inverse());
        let ahead = rotation_vector(after.rotations[j] * current.rotations[j].inverse());
        velocity.angular[j] = (back + ahead) / (2.0 * dt);
        acceleration.angular[j] = (ahead - back) / (dt * dt);
        let (vt, at) = linear_rates(
            before.translations[j] - current.translations[j],
            after.translations[j] - current.translations[j],
            dt,
        );
        velocity.translations[j] = vt;
        acceleration.translations[j] = at;
    }
}

/// Central-difference velocity and acceleration from the offsets to the
/// previous and next samples.
fn linear_rates(back: Vec3, ahead: Vec3, dt: f32) -> (Vec3, Vec3) {
    ((ahead - back) / (2.0 * dt), (ahead + back) / (dt * dt))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::walk;

    #[test]
    fn edge_frames_get_one_sided_velocities() {
        let clip = walk(30, 1.5, 0.4, 0.0, 0.5);
        let dt = clip.frame_time();
        let first = MotionState::from_clip(&clip, 0);
        let forward = ((clip.root_position(1) - clip.root_position(0)) / dt).as_vec3();
        assert!((first.velocity.root - forward).length() < 1e-4);
        assert!(first.acceleration.root.length() < 1e-3);
        let last = MotionState::from_clip(&clip, 29);
        let backward = ((clip.root_position(29) - clip.root_position(28)) / dt).as_vec3();
        assert!((last.velocity.root - backward).length() < 1e-4);
        let mid = MotionState::from_clip(&clip, 10);
        let central = ((clip.root_position(11) - clip.root_position(9)) / (2.0 * dt)).as_vec3();
        assert!((mid.velocity.root - central).length() < 1e-4);
    }
}
