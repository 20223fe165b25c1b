//! The line the character travels along: straight ahead or round a circle.
//!
//! ```text
//!   straight (turn = 0)          turning (turn > 0: to the left, +X)
//!        ^ +Z                          _.-'
//!        |  origin(φ) = (0, 0, Sφ)    /     origin(φ) = r(1 − cos θφ, 0, sin θφ)
//!        |                           |      heading(φ) = θφ,  r = S/θ
//!        o                           o
//! ```
//!
//! Body curves and foot prints are laid out in the path's frame (x left, y
//! up, z ahead) at a phase and carried into the world by it, so a straight
//! walk and a curved one share all of their code.

use glam::{DVec3, Quat};

/// A path parametrised by the cycle phase φ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Path {
    /// Metres travelled per cycle, S.
    pub stride: f64,
    /// Heading change per cycle in radians, θ (positive: to the left).
    pub turn: f64,
}

impl Path {
    /// The heading at phase φ: `θφ` about +Y from +Z.
    #[must_use]
    pub fn heading(&self, phase: f64) -> f64 {
        self.turn * phase
    }

    /// The path's point at phase φ, on the floor.
    #[must_use]
    pub fn origin(&self, phase: f64) -> DVec3 {
        if self.turn.abs() < 1e-12 {
            return DVec3::new(0.0, 0.0, self.stride * phase);
        }
        let r = self.stride / self.turn;
        let (sin, cos) = (self.turn * phase).sin_cos();
        DVec3::new(r * (1.0 - cos), 0.0, r * sin)
    }

    /// The path frame's rotation at phase φ.
    #[must_use]
    pub fn rotation(&self, phase: f64) -> Quat {
        Quat::from_rotation_y(self.heading(phase) as f32)
    }

    /// A point given in the path frame at phase φ, in the world.
    #[must_use]
    pub fn place(&self, phase: f64, local: DVec3) -> DVec3 {
        let (sin, cos) = self.heading(phase).sin_cos();
        let turned = DVec3::new(
            local.x * cos + local.z * sin,
            local.y,
            -local.x * sin + local.z * cos,
        );
        self.origin(phase) + turned
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_turning_path_moves_along_its_heading_at_its_speed() {
        for turn in [0.0, 0.6, -0.9] {
            let path = Path { stride: 1.5, turn };
            for phase in [0.0, 0.3, 2.7] {
                let h = 1e-6;
                let v = (path.origin(phase + h) - path.origin(phase - h)) / (2.0 * h);
                let heading = path.heading(phase);
                let forward = DVec3::new(heading.sin(), 0.0, heading.cos());
                assert!((v - forward * 1.5).length() < 1e-6, "{turn} {phase}: {v}");
                let local = DVec3::new(0.2, 0.9, -0.1);
                let rotated = (path.rotation(phase) * local.as_vec3()).as_dvec3();
                assert!((path.place(phase, local) - path.origin(phase) - rotated).length() < 1e-6);
            }
        }
    }
}
