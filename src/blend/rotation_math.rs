//! Small rotation maps used by the blends: the log/exp maps of unit
//! quaternions with the hemisphere fixed, and the inverse left Jacobian of
//! SO(3) that turns an angular velocity into the rate of a rotation vector.

use glam::{Quat, Vec3};

/// The rotation vector `θ·n` of a unit quaternion (the log map, doubled),
/// taking the shorter way round: `q` and `−q` give the same answer, and
/// `|θ| ≤ π`. glam's `to_scaled_axis` does not flip the hemisphere, so a
/// quaternion with `w < 0` would give an angle above π there.
#[must_use]
pub fn rotation_vector(q: Quat) -> Vec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = Vec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-7 {
        // θ ≈ 2s and sin(θ/2) ≈ s, so θ·n ≈ 2v.
        return 2.0 * v;
    }
    let angle = 2.0 * s.atan2(q.w);
    v * (angle / s)
}

/// The unit quaternion of a rotation vector `x = θ·n` (the exp map):
/// `(n sin(θ/2), cos(θ/2))`.
#[must_use]
pub fn from_rotation_vector(x: Vec3) -> Quat {
    let angle = x.length();
    if angle < 1e-7 {
        return Quat::from_xyzw(0.5 * x.x, 0.5 * x.y, 0.5 * x.z, 1.0).normalize();
    }
    let (s, c) = (0.5 * angle).sin_cos();
    let v = x * (s / angle);
    Quat::from_xyzw(v.x, v.y, v.z, c)
}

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

/// The angular velocity that turns `from` into `to` over `dt` seconds:
/// `ω = log(to · from⁻¹) / dt` (in the parent frame).
#[must_use]
pub fn angular_velocity(from: Quat, to: Quat, dt: f32) -> Vec3 {
    rotation_vector(to * from.inverse()) / dt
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
