//! Dead blending (Holden, 2023): at the switch the source stops being
//! sampled and is instead *extrapolated* from its last pose and velocity,
//! with the velocity decaying; the output crossfades from that extrapolation
//! to the destination.
//!
//! ```text
//!   source ──●  (extrapolated: x(t) = x₀ + v₀ (1 − e^{−kt}) / k)
//!             ╲·······→ fades out
//!   dest   ────●──────────→ fades in,   w(t) = smootherstep(t / T)
//! ```
//!
//! Unlike a crossfade it needs only the source's state at the switch (no
//! second clip playing), and unlike inertialization it never adds an offset
//! to the destination, so the destination's feet are only blended with a
//! pose that slows to a stop rather than one that keeps sliding.
//!
//! With a motion root below the root joint ([`DeadBlend::with_motion_root`])
//! the hips' world transform is extrapolated and blended as the root channel,
//! and the root joint is placed back above the hips.

use super::crossfade::blend_poses;
use super::motion_root::{RootMotion, place_root};
use super::rotation_math::smootherstep;
use super::{BlendError, MotionState};
use crate::interp::from_scaled_angle_axis;
use crate::pose::Pose;
use crate::root_frame::RootFrame;
use crate::skeleton::Skeleton;
use glam::Vec3;

/// A dead blend: extrapolate the source, crossfade to the destination.
#[derive(Debug, Clone, PartialEq)]
pub struct DeadBlend {
    duration: f32,
    decay: f32,
    elapsed: f32,
    src: Pose,
    /// The motion root ([`Skeleton::hips`]): 0, or a child of the root.
    hips: usize,
    /// The motion root at the switch, when it is not the root joint.
    hips_motion: Option<RootMotion>,
    root_velocity: Vec3,
    angular: Vec<Vec3>,
    translation_velocity: Vec<Vec3>,
    extrapolated: Pose,
}

impl DeadBlend {
    /// An idle dead blend for poses of `joints` joints, fading over
    /// `duration` seconds while the source's velocity halves every
    /// `halflife` seconds. Allocates its buffers once.
    pub fn new(joints: usize, duration: f32, halflife: f32) -> Result<DeadBlend, BlendError> {
        check_times(duration, halflife)?;
        Ok(DeadBlend {
            duration,
            decay: std::f32::consts::LN_2 / halflife,
            elapsed: f32::INFINITY,
            src: Pose::identity(joints),
            hips: 0,
            hips_motion: None,
            root_velocity: Vec3::ZERO,
            angular: vec![Vec3::ZERO; joints],
            translation_velocity: vec![Vec3::ZERO; joints],
            extrapolated: Pose::identity(joints),
        })
    }

    /// Sets the crossfade's duration and the velocity's halflife for the
    /// next [`DeadBlend::start`], keeping the buffers (allocation-free).
    pub fn set_times(&mut self, duration: f32, halflife: f32) -> Result<(), BlendError> {
        check_times(duration, halflife)?;
        self.duration = duration;
        self.decay = std::f32::consts::LN_2 / halflife;
        Ok(())
    }

    /// Extrapolates and blends the skeleton's hips ([`Skeleton::hips`]) as
    /// the root channel instead of the root joint. A rig whose hips are its
    /// root is unchanged.
    #[must_use]
    pub fn with_motion_root(mut self, skeleton: &Skeleton) -> DeadBlend {
        self.hips = skeleton.hips();
        self
    }

    /// Seconds until the output is the destination.
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.duration
    }

    /// Whether the extrapolated source still shows.
    #[must_use]
    pub fn is_active(&self) -> bool {
        self.elapsed < self.duration
    }

    /// Begins the blend from the source's state at the switch.
    /// Allocation-free.
    pub fn start(&mut self, src: &MotionState) {
        self.src.copy_from(&src.pose);
        self.root_velocity = src.velocity.root;
        self.hips_motion = (self.hips != 0).then(|| RootMotion::of(src, self.hips));
        self.angular.copy_from_slice(&src.velocity.angular);
        self.translation_velocity
            .copy_from_slice(&src.velocity.translations);
        self.elapsed = 0.0;
    }

    /// Moves the extrapolated source rigidly over the floor by `by`, so that
    /// a blend in flight goes on around a character moved by the game.
    pub fn move_rigidly(&mut self, by: &RootFrame) {
        self.src.move_rigidly(by);
        self.extrapolated.move_rigidly(by);
        self.root_velocity = by.move_vector(self.root_velocity);
        if let Some(w) = self.angular.first_mut() {
            *w = by.move_vector(*w);
        }
        if let Some(m) = &mut self.hips_motion {
            m.move_rigidly(by);
        }
    }

    /// Advances `dt` seconds and writes the blend of the extrapolated source
    /// and `dst`. Returns whether the source still shows; once `false`,
    /// `out` equals `dst`. Allocation-free.
    pub fn update(&mut self, dt: f32, dst: &Pose, out: &mut Pose) -> bool {
        self.elapsed += dt;
        if !self.is_active() {
            out.copy_from(dst);
            return false;
        }
        self.extrapolate();
        blend_poses(
            &self.extrapolated,
            dst,
            smootherstep(self.elapsed / self.duration),
            self.hips,
            out,
        );
        true
    }

    /// The source `t` seconds on with its velocity decaying at rate `k`:
    /// it travels `(1 − e^{−kt}) / k` times its velocity.
    fn extrapolate(&mut self) {
        let travel = (1.0 - (-self.decay * self.elapsed).exp()) / self.decay;
        let p = &mut self.extrapolated;
        p.root = self.src.root + (self.root_velocity * travel).as_dvec3();
        for j in 0..self.src.len() {
            p.rotations[j] = (from_scaled_angle_axis(self.angular[j] * travel)
                * self.src.rotations[j])
                .normalize();
            p.translations[j] = self.src.translations[j] + self.translation_velocity[j] * travel;
        }
        if let Some(m) = &self.hips_motion {
            let position = m.position + (m.velocity * travel).as_dvec3();
            let rotation = (from_scaled_angle_axis(m.angular * travel) * m.rotation).normalize();
            place_root(p, self.hips, position, rotation);
        }
    }
}

/// Both times positive and finite.
fn check_times(duration: f32, halflife: f32) -> Result<(), BlendError> {
    for (what, v) in [("duration", duration), ("halflife", halflife)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(BlendError::Parameter(format!(
                "dead-blend {what} must be positive, found {v}"
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::walk;

    #[test]
    fn follows_the_source_at_first_and_ends_exactly_on_the_destination() {
        let (a, b) = (walk(60, 1.2, 0.0, 0.0, 0.5), walk(60, 2.4, 0.0, 1.0, 0.8));
        let dt = a.frame_time() as f32;
        let mut dead = DeadBlend::new(a.joint_count(), 0.3, 0.1).unwrap();
        dead.start(&MotionState::from_clip(&a, 30));
        let mut out = Pose::identity(a.joint_count());
        dead.update(dt, &b.pose(1), &mut out);
        // One step in, the output is almost where A went (weight ≈ 0).
        let gap = (out.root - a.root_position(31)).length();
        assert!(gap < 5e-3, "{gap}: {} vs {}", out.root, a.root_position(31));
        let mut k = 1;
        while dead.update(dt, &b.pose(k + 1), &mut out) {
            k += 1;
        }
        assert_eq!(out, b.pose(k + 1));
        assert!(DeadBlend::new(3, 0.3, 0.0).is_err());
    }
}
