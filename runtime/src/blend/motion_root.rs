//! The motion root: the joint whose world transform carries a rig's travel
//! ([`crate::Skeleton::hips`]). For most rigs it is the root joint itself;
//! some (the Bandai rigs) keep a static ROOT at the origin and move the hips
//! below it.
//!
//! ```text
//!   root (r, R₀) ── hips local (t, q) ──▶ hips world  P = r + R₀ t,  Q = R₀ q
//! ```
//!
//! The blends decay or blend `P` and `Q` as the root channel. The joints above
//! the hips ride along: the root joint is placed back from `(P, Q)` through
//! the hips' local channels, `R₀ = Q q⁻¹`, `r = P − R₀ t`.

use super::MotionState;
use crate::clip::Clip;
use crate::pose::Pose;
use crate::root_frame::RootFrame;
use glam::{DVec3, Quat, Vec3};

/// The motion root's world transform in a pose: joint `hips` (the root or a
/// child of the root) under the root's placement.
#[must_use]
pub fn world_transform(pose: &Pose, hips: usize) -> (DVec3, Quat) {
    if hips == 0 {
        return (pose.root, pose.rotations[0]);
    }
    let r0 = pose.rotations[0];
    (
        pose.root + (r0 * pose.translations[hips]).as_dvec3(),
        r0 * pose.rotations[hips],
    )
}

/// The world transform of a clip's hips ([`crate::Skeleton::hips`]) at a
/// frame, without a pose.
#[must_use]
pub fn clip_world_transform(clip: &Clip, frame: usize) -> (DVec3, Quat) {
    let hips = clip.hips();
    let (root, r0) = (clip.root_position(frame), clip.rotations(frame)[0]);
    if hips == 0 {
        return (root, r0);
    }
    (
        root + (r0 * clip.local_translation(frame, hips)).as_dvec3(),
        r0 * clip.rotations(frame)[hips],
    )
}

/// Places the root joint so that joint `hips` (the root or a child of the
/// root), with the local channels it has in `pose`, lands at world position
/// `position` and orientation `rotation`.
pub fn place_root(pose: &mut Pose, hips: usize, position: DVec3, rotation: Quat) {
    if hips == 0 {
        pose.root = position;
        pose.rotations[0] = rotation;
        return;
    }
    let r0 = (rotation * pose.rotations[hips].inverse()).normalize();
    pose.rotations[0] = r0;
    pose.root = position - (r0 * pose.translations[hips]).as_dvec3();
}

/// The motion root's world transform and its rates at a switch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootMotion {
    /// World position.
    pub position: DVec3,
    /// World orientation.
    pub rotation: Quat,
    /// Rate of the world position.
    pub velocity: Vec3,
    /// Rate of that rate.
    pub acceleration: Vec3,
    /// World angular velocity.
    pub angular: Vec3,
    /// Rate of the world angular velocity.
    pub angular_acceleration: Vec3,
}

impl RootMotion {
    /// Moves the motion rigidly over the floor by `by`: position,
    /// orientation and every rate are world-space.
    pub fn move_rigidly(&mut self, by: &RootFrame) {
        self.position = by.move_point(self.position);
        self.rotation = by.move_rotation(self.rotation);
        for v in [
            &mut self.velocity,
            &mut self.acceleration,
            &mut self.angular,
            &mut self.angular_acceleration,
        ] {
            *v = by.move_vector(*v);
        }
    }

    /// The motion root of a state. For the root joint these are its own
    /// channels; for a child of the root (arm `d = R₀ t`, turning at `ω₀`):
    ///
    /// `Ṗ = ṙ + ω₀ × d + R₀ ṫ`,
    /// `P̈ = r̈ + α₀ × d + ω₀ × (ω₀ × d) + 2 ω₀ × R₀ ṫ + R₀ ẗ`,
    /// `ω = ω₀ + R₀ ω_q`, `α = α₀ + ω₀ × R₀ ω_q + R₀ α_q`.
    #[must_use]
    pub fn of(state: &MotionState, hips: usize) -> RootMotion {
        let (pose, v, a) = (&state.pose, &state.velocity, &state.acceleration);
        if hips == 0 {
            return RootMotion {
                position: pose.root,
                rotation: pose.rotations[0],
                velocity: v.root,
                acceleration: a.root,
                angular: v.angular[0],
                angular_acceleration: a.angular[0],
            };
        }
        let (position, rotation) = world_transform(pose, hips);
        let r0 = pose.rotations[0];
        let (w0, a0) = (v.angular[0], a.angular[0]);
        let arm = r0 * pose.translations[hips];
        let arm_rate = r0 * v.translations[hips];
        let spin = r0 * v.angular[hips];
        RootMotion {
            position,
            rotation,
            velocity: v.root + w0.cross(arm) + arm_rate,
            acceleration: a.root
                + a0.cross(arm)
                + w0.cross(w0.cross(arm))
                + 2.0 * w0.cross(arm_rate)
                + r0 * a.translations[hips],
            angular: w0 + spin,
            angular_acceleration: a0 + w0.cross(spin) + r0 * a.angular[hips],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A static root turned by `yaw` at `origin`, with hips moving at
    /// `speed` along the root's +Z and turning about +Y at `spin`.
    fn hips_on_static_root(t: f32, yaw: f32, origin: DVec3) -> Pose {
        let mut pose = Pose::identity(3);
        pose.root = origin;
        pose.rotations[0] = Quat::from_rotation_y(yaw);
        pose.translations[1] = Vec3::new(0.1, 0.9, 1.3 * t + 0.4 * t * t);
        pose.rotations[1] = Quat::from_rotation_y(0.7 * t) * Quat::from_rotation_x(0.2);
        pose.translations[2] = Vec3::Y * 0.5;
        pose
    }

    #[test]
    fn placing_the_root_back_from_the_hips_round_trips() {
        let pose = hips_on_static_root(0.3, 0.8, DVec3::new(2.0, 0.0, -1.0));
        let (p, q) = world_transform(&pose, 1);
        let mut moved = pose.clone();
        moved.root = DVec3::ZERO;
        moved.rotations[0] = Quat::IDENTITY;
        place_root(&mut moved, 1, p, q);
        assert!(moved.root.abs_diff_eq(pose.root, 1e-6));
        assert!(moved.rotations[0].abs_diff_eq(pose.rotations[0], 1e-6));
    }

    #[test]
    fn rates_of_hips_under_a_static_root_are_the_hips_world_rates() {
        let dt = 1e-2;
        let (yaw, origin) = (0.8, DVec3::new(2.0, 0.0, -1.0));
        let poses = [-dt, 0.0, dt].map(|t| hips_on_static_root(0.5 + t, yaw, origin));
        let mut state = MotionState::new(3);
        state.set_from_samples(&poses[0], &poses[1], &poses[2], dt);
        let m = RootMotion::of(&state, 1);
        let turn = Quat::from_rotation_y(yaw);
        let expected_velocity = turn * Vec3::new(0.0, 0.0, 1.3 + 0.8 * 0.5);
        assert!(
            (m.velocity - expected_velocity).length() < 1e-2,
            "{}",
            m.velocity
        );
        assert!((m.acceleration - turn * Vec3::Z * 0.8).length() < 5e-2);
        assert!((m.angular - Vec3::Y * 0.7).length() < 1e-3, "{}", m.angular);
        let root = RootMotion::of(&state, 0);
        assert_eq!(root.position, origin);
        assert_eq!(root.velocity, Vec3::ZERO);
    }
}
