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
//! Root frames are also rigid floor transforms (a shift on the floor and a
//! turn about +Y), composed in f64 so that an hour of walking keeps
//! millimetre precision:
//!
//! ```text
//!   world ──C──▶ character frame        C: the character's placement
//!   world ──F(p)─▶ clip root frame at p  F: from the clip's own root
//!   displayed joint = C ∘ F(p)⁻¹ (clip joint)
//! ```
//!
//! The displayed root frame is therefore always exactly `C`: the clip plays
//! "under" the character, and root motion moves `C` by the clip's own
//! frame-to-frame deltas `D = F(f)⁻¹ ∘ F(f+1)`.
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

    /// A world point moved rigidly by this frame taken as a transform of
    /// the floor: turned by `yaw` about +Y through the world origin, then
    /// shifted by `origin`.
    #[must_use]
    pub fn move_point(&self, p: DVec3) -> DVec3 {
        self.origin + rotate_yaw(self.yaw, p)
    }

    /// `self ∘ b`: frame `b`, given relative to this one, in world terms.
    #[must_use]
    pub fn compose(&self, b: &RootFrame) -> RootFrame {
        RootFrame {
            origin: self.origin + rotate_yaw(self.yaw, b.origin),
            yaw: wrap_angle(self.yaw + b.yaw),
        }
    }

    /// `self⁻¹ ∘ b`: frame `b` expressed relative to this one.
    #[must_use]
    pub fn relative(&self, b: &RootFrame) -> RootFrame {
        RootFrame {
            origin: rotate_yaw(-self.yaw, b.origin - self.origin),
            yaw: wrap_angle(b.yaw - self.yaw),
        }
    }

    /// `self⁻¹`: the frame that undoes this one.
    #[must_use]
    pub fn inverse(&self) -> RootFrame {
        self.relative(&RootFrame::IDENTITY)
    }

    /// A fraction `t` of this frame taken as a delta, for playback between
    /// frames: `origin · t`, `yaw · t`.
    #[must_use]
    pub fn scaled(&self, t: f64) -> RootFrame {
        RootFrame {
            origin: self.origin * t,
            yaw: self.yaw * t as f32,
        }
    }

    /// The frame a fraction `t` of the way to `b`: origins lerped, yaw
    /// along the shorter arc.
    #[must_use]
    pub fn lerp(&self, b: &RootFrame, t: f64) -> RootFrame {
        RootFrame {
            origin: self.origin.lerp(b.origin, t),
            yaw: wrap_angle(self.yaw + wrap_angle(b.yaw - self.yaw) * t as f32),
        }
    }

    /// A world direction (velocity, offset) turned as [`RootFrame::move_point`]
    /// turns points.
    #[must_use]
    pub fn move_vector(&self, v: Vec3) -> Vec3 {
        self.rotation() * v
    }

    /// A world orientation turned as [`RootFrame::move_point`] turns points.
    #[must_use]
    pub fn move_rotation(&self, q: Quat) -> Quat {
        (self.rotation() * q).normalize()
    }

    /// The yaw that turns frame `from`'s facing into this frame's, wrapped
    /// into (−π, π].
    #[must_use]
    pub fn relative_yaw(&self, from: &RootFrame) -> f32 {
        wrap_angle(self.yaw - from.yaw)
    }
}

/// Rotates `v` by `yaw` about +Y (turning +Z towards +X):
/// `R(ψ)(x, y, z) = (x cos ψ + z sin ψ, y, −x sin ψ + z cos ψ)`.
/// The angle is an f32 (as yaws are), so its sine and cosine are taken in
/// f32; the rotation itself is applied in f64.
#[must_use]
pub fn rotate_yaw(yaw: f32, v: DVec3) -> DVec3 {
    let (s, c) = yaw.sin_cos();
    let (s, c) = (f64::from(s), f64::from(c));
    DVec3::new(v.x * c + v.z * s, v.y, -v.x * s + v.z * c)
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

    fn frame(x: f64, z: f64, yaw: f32) -> RootFrame {
        RootFrame {
            origin: DVec3::new(x, 0.0, z),
            yaw,
        }
    }

    #[test]
    fn rotate_yaw_agrees_with_root_frame_rotation() {
        let v = DVec3::new(0.3, 0.5, -1.2);
        let q = Quat::from_rotation_y(0.8);
        assert!(rotate_yaw(0.8, v).abs_diff_eq((q * v.as_vec3()).as_dvec3(), 1e-6));
    }

    #[test]
    fn relative_undoes_compose() {
        let a = frame(3.0, -2.0, 1.1);
        let b = frame(0.5, 0.25, -0.4);
        let c = a.relative(&a.compose(&b));
        assert!(c.origin.abs_diff_eq(b.origin, 1e-7));
        assert!((c.yaw - b.yaw).abs() < 1e-6);
        let id = a.compose(&a.inverse());
        assert!(id.origin.length() < 1e-6 && id.yaw.abs() < 1e-6);
    }

    #[test]
    fn fractions_of_a_step_add_up_to_the_step() {
        let d = frame(0.02, 0.01, 0.01);
        let halves = d.scaled(0.5).compose(&d.scaled(0.5));
        // Equal to first order: the second half is turned by the first's yaw.
        let curve = d.origin.length() * f64::from(d.yaw);
        assert!(halves.origin.abs_diff_eq(d.origin, curve));
        assert!((halves.yaw - d.yaw).abs() < 1e-7);
        let mid = frame(0.0, 0.0, 3.0).lerp(&frame(1.0, 0.0, -3.0), 0.5);
        // The short way round from 3 to −3 rad passes through π.
        assert!((mid.yaw.abs() - std::f32::consts::PI).abs() < 1e-5);
        assert!((mid.origin.x - 0.5).abs() < 1e-12);
    }
}
