//! Small maps used by the blends: the inverse left Jacobian of SO(3) that
//! turns an angular velocity into the rate of a rotation vector, the
//! smooth weight curve, and an inertializer's offsets applied four joints
//! at a time. The log/exp maps themselves are
//! [`crate::interp::scaled_angle_axis`] and
//! [`crate::interp::from_scaled_angle_axis`] (hemisphere fixed).

use crate::interp::from_scaled_angle_axis;
use glam::{Mat4, Quat, Vec3, Vec4};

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

/// Half-angles `φ` with `φ²` under this (rotations up to 181°, every
/// offset the log map gives) take the series of [`offset_rotations`].
const WIDE_SERIES_MAX_HALF_ANGLE_SQ: f32 = 2.5;

/// The Taylor coefficients of `cos φ` in `h = φ²`: `(−1)ᵏ / (2k)!`.
const COS_SERIES: [f32; 9] = [
    1.0,
    -1.0 / 2.0,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
];

/// The Taylor coefficients of `sin φ / φ` in `h = φ²`: `(−1)ᵏ / (2k + 1)!`.
const SINC_SERIES: [f32; 8] = [
    1.0,
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5_040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
];

/// `Σₖ c[k] hᵏ` (up to degree 8) in every lane, by Estrin's scheme: pairs
/// of terms, then pairs of pairs, so that the chain of dependent steps is
/// short (four joints' series run at once in the lanes, and their latency,
/// not their count of operations, is what a tick waits for).
#[inline]
fn estrin<const N: usize>(c: &[f32; N], h: Vec4) -> Vec4 {
    let coefficient = |k: usize| Vec4::splat(c.get(k).copied().unwrap_or(0.0));
    let pair = |k: usize| coefficient(k) + coefficient(k + 1) * h;
    let h2 = h * h;
    let h4 = h2 * h2;
    let low = pair(0) + pair(2) * h2;
    let high = pair(4) + pair(6) * h2;
    low + (high + coefficient(8) * h4) * h4
}

/// `exp(xᵢ) · qᵢ` for four rotation vectors `xᵢ` (axis × angle, as an
/// inertializer's offsets are) and four rotations `qᵢ`, in the lanes of
/// one vector: what the inertializer does to every joint of every tick.
///
/// With `φ = |x|/2`, `exp(x) = (n sin φ, cos φ)`, and both `cos φ` and
/// `sin φ / φ` are summed as Taylor series in `φ²` to `φ¹⁶` and `φ¹⁴` (Estrin's scheme),
/// whose next terms are under 1e-11 for `φ ≤ π/2`: f32 precision for
/// every rotation up to a half turn, without a square root, division or
/// trigonometric call. A batch holding a longer vector (a spring that
/// overshoots past a half turn) takes the scalar exp map instead. Only
/// IEEE multiplications and additions, lane by lane, so the result does
/// not depend on the build, the optimiser or the CPU's vector width.
#[inline]
#[must_use]
pub fn offset_rotations(x: &[Vec3; 4], q: &[Quat; 4]) -> [Quat; 4] {
    let lanes = |c: fn(&Vec3) -> f32| Vec4::new(c(&x[0]), c(&x[1]), c(&x[2]), c(&x[3])) * 0.5;
    let (vx, vy, vz) = (lanes(|v| v.x), lanes(|v| v.y), lanes(|v| v.z));
    let h2 = vx * vx + vy * vy + vz * vz;
    if !h2.cmplt(Vec4::splat(WIDE_SERIES_MAX_HALF_ANGLE_SQ)).all() {
        return [0, 1, 2, 3].map(|i| from_scaled_angle_axis(x[i]) * q[i]);
    }
    let sinc = estrin(&SINC_SERIES, h2);
    let aw = estrin(&COS_SERIES, h2);
    let (ax, ay, az) = (vx * sinc, vy * sinc, vz * sinc);
    // The four rotations as lanes of x, y, z and w.
    let b = Mat4::from_cols(q[0].into(), q[1].into(), q[2].into(), q[3].into()).transpose();
    let (bx, by, bz, bw) = (b.x_axis, b.y_axis, b.z_axis, b.w_axis);
    // The Hamilton product a · b, lane by lane.
    let rw = aw * bw - ax * bx - ay * by - az * bz;
    let rx = aw * bx + ax * bw + ay * bz - az * by;
    let ry = aw * by - ax * bz + ay * bw + az * bx;
    let rz = aw * bz + ax * by - ay * bx + az * bw;
    let r = Mat4::from_cols(rx, ry, rz, rw).transpose();
    [r.x_axis, r.y_axis, r.z_axis, r.w_axis].map(Quat::from_vec4)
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
    fn offsets_four_at_a_time_match_the_exp_map() {
        let q = [
            Quat::from_rotation_x(0.3),
            Quat::from_euler(glam::EulerRot::YXZ, 1.0, -0.4, 2.0),
            Quat::IDENTITY,
            Quat::from_rotation_z(-2.5),
        ];
        let axis = Vec3::new(0.3, -0.8, 0.52).normalize();
        // From nothing to a half turn, and past it (the scalar path).
        for angle in [
            0.0,
            1e-4,
            0.2,
            0.7,
            1.5,
            2.4,
            3.0,
            std::f32::consts::PI,
            3.3,
            5.0,
        ] {
            let x = [
                axis * angle,
                Vec3::new(-axis.z, axis.x, -axis.y) * angle,
                Vec3::Y * angle,
                axis * 0.5,
            ];
            let got = offset_rotations(&x, &q);
            for i in 0..4 {
                let want =
                    (from_rotation_vector(x[i]).as_dquat().normalize() * q[i].as_dquat()).as_quat();
                assert!(
                    got[i].abs_diff_eq(want, 4e-7),
                    "{angle}: {} vs {want}",
                    got[i]
                );
                assert!((got[i].length() - 1.0).abs() < 4e-7);
            }
        }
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
