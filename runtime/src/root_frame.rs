//! The character's frame on the ground: where it stands and which way it faces.
//!
//! ```text
//!              up (+Y)
//!               |      hips (world position p, orientation R)
//!               o ---> R · forward      (forward: +Z in the hips' frame
//!              /|\                       unless the clip configures another)
//!             / | \
//!   ---------/--+--\----------------- floor (y = 0)
//!               x ===> facing = normalize(R · forward with y zeroed)
//!          origin = (p.x, 0, p.z)
//! ```
//!
//! The canonical frame of the runtime is metres, Y-up, with the character
//! facing +Z at yaw 0. A root frame's yaw is measured about +Y from +Z
//! towards +X, so `yaw = atan2(facing.x, facing.z)`.
//!
//! Features, similarity, alignment and the controller all express motion in
//! this frame, so "the left foot is 20 cm to my left, moving forward at
//! 1 m/s" means the same thing wherever the character is on the floor.

use crate::skeleton::Skeleton;
use glam::{DVec3, Quat, Vec3};

/// A position on the floor and a facing direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootFrame {
    /// The origin on the floor (y = 0), in world space.
    pub origin: DVec3,
    /// The facing angle about +Y, in radians, measured from +Z towards +X.
    pub yaw: f32,
}

impl RootFrame {
    /// The identity frame: at the world origin, facing +Z.
    pub const IDENTITY: RootFrame = RootFrame {
        origin: DVec3::ZERO,
        yaw: 0.0,
    };

    /// The root frame under a hips joint with world position `position` and
    /// world orientation `rotation`. `forward` is the hips' forward axis in
    /// its own frame (+Z for most rigs). If that axis points straight up or
    /// down, the hips' +Y axis projected on the floor is used instead.
    #[must_use]
    pub fn from_hips(position: DVec3, rotation: Quat, forward: Vec3) -> RootFrame {
        let mut facing = rotation * forward;
        facing.y = 0.0;
        if facing.length_squared() < 1e-8 {
            facing = rotation * Vec3::Y;
            facing.y = 0.0;
        }
        let yaw = if facing.length_squared() < 1e-12 {
            0.0
        } else {
            facing.x.atan2(facing.z)
        };
        RootFrame {
            origin: DVec3::new(position.x, 0.0, position.z),
            yaw,
        }
    }

    /// The rotation about +Y that turns +Z into the facing direction.
    #[must_use]
    pub fn rotation(&self) -> Quat {
        Quat::from_rotation_y(self.yaw)
    }

    /// The unit facing direction on the floor.
    #[must_use]
    pub fn facing(&self) -> Vec3 {
        Vec3::new(self.yaw.sin(), 0.0, self.yaw.cos())
    }

    /// A world point expressed in this frame.
    #[must_use]
    pub fn point_to_local(&self, world: DVec3) -> Vec3 {
        self.rotation().inverse() * (world - self.origin).as_vec3()
    }

    /// A point of this frame expressed in world space.
    #[must_use]
    pub fn point_to_world(&self, local: Vec3) -> DVec3 {
        self.origin + (self.rotation() * local).as_dvec3()
    }

    /// A world direction (velocity, offset) expressed in this frame.
    #[must_use]
    pub fn vector_to_local(&self, world: Vec3) -> Vec3 {
        self.rotation().inverse() * world
    }

    /// A direction of this frame expressed in world space.
    #[must_use]
    pub fn vector_to_world(&self, local: Vec3) -> Vec3 {
        self.rotation() * local
    }

    /// The yaw that turns frame `from`'s facing into this frame's, wrapped
    /// into (−π, π].
    #[must_use]
    pub fn relative_yaw(&self, from: &RootFrame) -> f32 {
        wrap_angle(self.yaw - from.yaw)
    }
}

/// Wraps an angle in radians into (−π, π].
#[must_use]
pub fn wrap_angle(angle: f32) -> f32 {
    let two_pi = std::f32::consts::TAU;
    let mut a = angle % two_pi;
    if a <= -std::f32::consts::PI {
        a += two_pi;
    } else if a > std::f32::consts::PI {
        a -= two_pi;
    }
    a
}

impl Skeleton {
    /// The joint whose motion defines the character's root frame: a joint
    /// named `Hips` or `pelvis` at depth 0 or 1 (the Bandai rigs keep a static
    /// ROOT above `Hips`), or else the root.
    #[must_use]
    pub fn hips(&self) -> usize {
        (0..self.len())
            .filter(|&j| self.depth(j) <= 1)
            .find(|&j| {
                let n = &self.names[j];
                n.eq_ignore_ascii_case("hips") || n.eq_ignore_ascii_case("pelvis")
            })
            .unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_zero_faces_plus_z() {
        let f = RootFrame::from_hips(DVec3::new(1.0, 0.9, 2.0), Quat::IDENTITY, Vec3::Z);
        assert_eq!(f.yaw, 0.0);
        assert_eq!(f.origin, DVec3::new(1.0, 0.0, 2.0));
        assert!(f.facing().abs_diff_eq(Vec3::Z, 1e-6));
    }

    #[test]
    fn facing_follows_hips_yaw_and_ignores_tilt() {
        let r = Quat::from_rotation_y(0.7) * Quat::from_rotation_x(0.3);
        let f = RootFrame::from_hips(DVec3::ZERO, r, Vec3::Z);
        assert!((f.yaw - 0.7).abs() < 1e-5);
        let p = DVec3::new(0.3, 1.0, -2.0);
        assert!(f.point_to_world(f.point_to_local(p)).abs_diff_eq(p, 1e-6));
    }

    #[test]
    fn wrap_angle_stays_in_range() {
        for a in [-10.0f32, -3.2, 0.0, 3.2, 10.0] {
            let w = wrap_angle(a);
            assert!(w > -std::f32::consts::PI - 1e-6 && w <= std::f32::consts::PI + 1e-6);
            assert!(
                ((w - a) / std::f32::consts::TAU).round() * std::f32::consts::TAU - (w - a) < 1e-4
            );
        }
    }
}
