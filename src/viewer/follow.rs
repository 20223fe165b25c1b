//! The camera rig: follows the character with a lag, orbits and zooms on
//! request, and recentres the scene origin on what it looks at.

use super::scene::{Camera, Scene};
use glam::{DVec3, Vec3};

/// Height of the look-at point above the followed root's ground position, m.
const LOOK_HEIGHT: f32 = 0.9;
/// How fast the camera catches up with the character, 1/s.
const FOLLOW_RATE: f64 = 6.0;

/// A camera that follows a point in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowCamera {
    /// The followed ground point, world space (f64).
    pub target: DVec3,
    /// Orbit angles and distance, with `Camera::target` unused.
    pub lens: Camera,
}

impl FollowCamera {
    /// A camera already looking at `focus`.
    #[must_use]
    pub fn new(focus: DVec3) -> FollowCamera {
        FollowCamera {
            target: DVec3::new(focus.x, 0.0, focus.z),
            lens: Camera::default(),
        }
    }

    /// Moves the target towards `focus` over `dt` seconds:
    /// `t ← t + (f − t)(1 − e^(−k·dt))`, on the ground plane.
    pub fn follow(&mut self, focus: DVec3, dt: f64) {
        let goal = DVec3::new(focus.x, 0.0, focus.z);
        self.target += (goal - self.target) * (1.0 - (-FOLLOW_RATE * dt).exp());
    }

    /// Orbits by mouse motion in radians; pitch stays between 3° and 85°.
    pub fn orbit(&mut self, yaw: f32, pitch: f32) {
        self.lens.yaw = crate::root_frame::wrap_angle(self.lens.yaw + yaw);
        self.lens.pitch = (self.lens.pitch + pitch).clamp(3f32.to_radians(), 85f32.to_radians());
    }

    /// Zooms by a factor (below 1 moves closer); distance stays in 1.5..60 m.
    pub fn zoom(&mut self, factor: f32) {
        self.lens.distance = (self.lens.distance * factor).clamp(1.5, 60.0);
    }

    /// Sets the scene's origin to the target and its camera to look at it.
    pub fn apply(&self, scene: &mut Scene) {
        scene.origin = self.target;
        scene.camera = Camera {
            target: Vec3::new(0.0, LOOK_HEIGHT, 0.0),
            ..self.lens
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn follows_with_a_lag_and_converges() {
        let mut cam = FollowCamera::new(DVec3::ZERO);
        let goal = DVec3::new(10.0, 1.0, 0.0);
        cam.follow(goal, 1.0 / 60.0);
        assert!(cam.target.x > 0.0 && cam.target.x < 1.0);
        for _ in 0..600 {
            cam.follow(goal, 1.0 / 60.0);
        }
        assert!((cam.target.x - 10.0).abs() < 1e-3);
        assert_eq!(cam.target.y, 0.0);
    }

    #[test]
    fn orbit_and_zoom_stay_in_range() {
        let mut cam = FollowCamera::new(DVec3::ZERO);
        cam.orbit(0.0, 10.0);
        assert!(cam.lens.pitch <= 85f32.to_radians() + 1e-6);
        cam.zoom(1e-3);
        assert_eq!(cam.lens.distance, 1.5);
    }
}
