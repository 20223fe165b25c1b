//! Where the character stands: rigid floor transforms (a translation on the
//! floor and a turn about +Y) composed in f64 so that an hour of walking
//! keeps millimetre precision.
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

use crate::root_frame::{RootFrame, wrap_angle};
use glam::DVec3;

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

/// `a ∘ b`: frame `b`, given relative to `a`, expressed in world terms.
#[must_use]
pub fn compose(a: &RootFrame, b: &RootFrame) -> RootFrame {
    RootFrame {
        origin: a.origin + rotate_yaw(a.yaw, b.origin),
        yaw: wrap_angle(a.yaw + b.yaw),
    }
}

/// `a⁻¹ ∘ b`: frame `b` expressed relative to frame `a`.
#[must_use]
pub fn relative(a: &RootFrame, b: &RootFrame) -> RootFrame {
    RootFrame {
        origin: rotate_yaw(-a.yaw, b.origin - a.origin),
        yaw: wrap_angle(b.yaw - a.yaw),
    }
}

/// `a⁻¹`: the frame that undoes `a`.
#[must_use]
pub fn inverse(a: &RootFrame) -> RootFrame {
    relative(a, &RootFrame::IDENTITY)
}

/// A fraction `t` of a delta, for playback between frames:
/// `origin · t`, `yaw · t`.
#[must_use]
pub fn scale_delta(delta: &RootFrame, t: f64) -> RootFrame {
    RootFrame {
        origin: delta.origin * t,
        yaw: delta.yaw * t as f32,
    }
}

/// Root frames between two frames' root frames: origins lerped, yaw along
/// the shorter arc.
#[must_use]
pub fn lerp_frames(a: &RootFrame, b: &RootFrame, t: f64) -> RootFrame {
    RootFrame {
        origin: a.origin.lerp(b.origin, t),
        yaw: wrap_angle(a.yaw + wrap_angle(b.yaw - a.yaw) * t as f32),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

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
        let c = relative(&a, &compose(&a, &b));
        assert!(c.origin.abs_diff_eq(b.origin, 1e-7));
        assert!((c.yaw - b.yaw).abs() < 1e-6);
        let id = compose(&a, &inverse(&a));
        assert!(id.origin.length() < 1e-6 && id.yaw.abs() < 1e-6);
    }

    #[test]
    fn fractions_of_a_step_add_up_to_the_step() {
        let d = frame(0.02, 0.01, 0.01);
        let halves = compose(&scale_delta(&d, 0.5), &scale_delta(&d, 0.5));
        // Equal to first order: the second half is turned by the first's yaw.
        let curve = d.origin.length() * f64::from(d.yaw);
        assert!(halves.origin.abs_diff_eq(d.origin, curve));
        assert!((halves.yaw - d.yaw).abs() < 1e-7);
        let mid = lerp_frames(&frame(0.0, 0.0, 3.0), &frame(1.0, 0.0, -3.0), 0.5);
        // The short way round from 3 to −3 rad passes through π.
        assert!((mid.yaw.abs() - std::f32::consts::PI).abs() < 1e-5);
        assert!((mid.origin.x - 0.5).abs() < 1e-12);
    }
}
