//! Small maps used by the blends: the inverse left Jacobian of SO(3) that
//! turns an angular velocity into the rate of a rotation vector, and the
//! smooth weight curve. The log/exp maps themselves are
//! [`crate::interp::scaled_angle_axis`] and
//! [`crate::interp::from_scaled_angle_axis`] (hemisphere fixed).

use glam::Vec3;

/// The rate of the rotation vector `x` of a rotation `R(t) = exp(x(t))` that
/// turns with world angular velocity `ω` (`Ṙ = [ω]× R`):
///
/// `ẋ = J⁻¹(x) ω = ω − ½ x × ω + c · x × (x × ω)`,
/// `c = 1/θ² − (1 + cos θ) / (2 θ sin θ)`.
///
/// For small `θ`, `c → 1/12` and `ẋ → ω`; the blends need the exact form so
/// that angular velocity stays continuous when the offset is large.
#[must_use]
pub fn rotation_vector_rate(x: Vec3, omega: Vec3) -> Vec3 {
    let theta = x.length();
    let c = if theta < 1e-3 {
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        let (s, co) = theta.sin_cos();
        1.0 / (theta * theta) - (1.0 + co) / (2.0 * theta * s)
    };
    let xw = x.cross(omega);
    omega - 0.5 * xw + c * x.cross(xw)
}

/// Quintic smoothstep `6t⁵ − 15t⁴ + 10t³` on `[0, 1]`, clamped outside. Its
/// first and second derivatives vanish at both ends, so a weight that follows
/// it adds no acceleration jump.
#[must_use]
pub fn smootherstep(t: f32) -> f32 {
    let t = t.clamp(0.0, 1.0);
    t * t * t * (t * (6.0 * t - 15.0) + 10.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interp::{
        from_scaled_angle_axis as from_rotation_vector, scaled_angle_axis as rotation_vector,
    };
    use glam::Quat;

    #[test]
    fn log_exp_round_trip_and_hemisphere() {
        let x = Vec3::new(0.3, -1.2, 2.0);
        let q = from_rotation_vector(x);
        assert!(rotation_vector(q).abs_diff_eq(x, 1e-5));
        assert!(rotation_vector(-q).abs_diff_eq(x, 1e-5));
        // 270° about Y is −90° the short way.
        let q = Quat::from_rotation_y(1.5 * std::f32::consts::PI);
        assert!(
            rotation_vector(q).abs_diff_eq(Vec3::new(0.0, -0.5 * std::f32::consts::PI, 0.0), 1e-5)
        );
    }

    #[test]
    fn rate_matches_finite_difference_for_large_offset() {
        let x = Vec3::new(1.1, -0.7, 1.6);
        let omega = Vec3::new(0.4, 2.0, -1.3);
        let h = 1e-3;
        let q = from_rotation_vector(x);
        let ahead = rotation_vector(from_rotation_vector(omega * h) * q);
        let behind = rotation_vector(from_rotation_vector(-omega * h) * q);
        let numeric = (ahead - behind) / (2.0 * h);
        let exact = rotation_vector_rate(x, omega);
        assert!(numeric.abs_diff_eq(exact, 2e-2), "{numeric} vs {exact}");
        // The small-offset approximation ẋ ≈ ω is visibly wrong here.
        assert!(!numeric.abs_diff_eq(omega, 0.2));
    }
}
