//! Interpolation of positions and rotations, and the quaternion log/exp maps.
//!
//! Three ways to go between two rotations, each for a reason:
//!
//! ```text
//!   lerp   straight line between the two 4-vectors: cheap, but the result
//!          leaves the unit sphere (it is not a rotation any more)
//!   nlerp  lerp, then normalise: back on the sphere, right path, but the
//!          angular speed is not constant (faster in the middle)
//!   slerp  along the great arc at constant angular speed: the exact answer
//!
//!            q0 o------------o q1         lerp: the chord
//!                 `.      .'
//!                    `--'                 slerp: the arc
//! ```
//!
//! A unit quaternion and its negation are the same rotation, so before
//! interpolating, `nlerp` and `slerp` flip `q1` when `q0 · q1 < 0`: otherwise
//! they would take the long way round (more than 180°).
//!
//! The log and exp maps turn a rotation into a 3-vector and back. Vectors
//! can be added, scaled and differentiated, which is what angular velocity,
//! cubic interpolation and inertialization need. The log map is
//! double-valued (q and −q give different vectors for the same rotation), so
//! [`quat_abs`] picks the hemisphere `w ≥ 0` first wherever a *shortest*
//! rotation is wanted; [`scaled_angle_axis`] does that for you.

use glam::{DVec3, Quat, Vec3};

/// Below this `|xyz|` the log and exp maps use their first-order forms, so
/// that nearly identical rotations never divide by almost zero.
const SMALL_ANGLE: f32 = 1e-8;

/// Above this `|q0 · q1|` [`slerp`] switches to [`nlerp`]: the arc is under
/// 3.6° of rotation, `sin θ` is tiny, and the two agree to about 1e-7.
const SLERP_NLERP_DOT: f32 = 0.9995;

/// Linear interpolation of vectors: `a + (b − a)·t`.
///
/// Exact at the endpoints: `t = 0` gives `a` and `t = 1` gives `b`.
#[inline]
#[must_use]
pub fn lerp(a: Vec3, b: Vec3, t: f32) -> Vec3 {
    if t == 1.0 {
        return b;
    }
    a + (b - a) * t
}

/// [`lerp`] in f64, for world root positions (which stay f64 so that a
/// character kilometres from the origin keeps millimetre precision).
#[inline]
#[must_use]
pub fn lerp_f64(a: DVec3, b: DVec3, t: f64) -> DVec3 {
    if t == 1.0 {
        return b;
    }
    a + (b - a) * t
}

/// `b` or `−b`, whichever is on the same hemisphere as `a` (`a · b ≥ 0`), so
/// that going from `a` to the result takes the shorter arc.
#[inline]
#[must_use]
pub fn same_hemisphere(a: Quat, b: Quat) -> Quat {
    if a.dot(b) < 0.0 { -b } else { b }
}

/// Normalised linear interpolation: `normalize(q0·(1−t) + q1'·t)`, with
/// `q1' = ±q1` on `q0`'s hemisphere.
///
/// The cheap form of [`slerp`]: it follows the same arc but not at constant
/// speed. For the small steps between neighbouring mocap frames the two
/// agree to within float precision.
#[inline]
#[must_use]
pub fn nlerp(q0: Quat, q1: Quat, t: f32) -> Quat {
    let q1 = same_hemisphere(q0, q1);
    let v = glam::Vec4::from(q0).lerp(glam::Vec4::from(q1), t);
    Quat::from_vec4(v).normalize()
}

/// Spherical linear interpolation of unit quaternions along the shortest arc:
///
/// `slerp(q0, q1, t) = q0·sin((1−t)θ)/sin θ + q1'·sin(tθ)/sin θ`,
/// with `cos θ = |q0 · q1|` and `q1' = ±q1` on `q0`'s hemisphere.
///
/// Turns at constant angular speed and stays on the unit sphere. `t = 0`
/// returns `q0` and `t = 1` returns `q1'` exactly. When the two are nearly
/// equal (`cos θ > 0.9995`) it falls back to [`nlerp`], which agrees there
/// and avoids dividing by `sin θ ≈ 0`.
#[inline]
#[must_use]
pub fn slerp(q0: Quat, q1: Quat, t: f32) -> Quat {
    let q1 = same_hemisphere(q0, q1);
    if t == 0.0 {
        return q0;
    }
    if t == 1.0 {
        return q1;
    }
    let cos_theta = q0.dot(q1);
    if cos_theta > SLERP_NLERP_DOT {
        return nlerp(q0, q1, t);
    }
    let theta = cos_theta.min(1.0).acos();
    let inv_sin = 1.0 / theta.sin();
    let w0 = ((1.0 - t) * theta).sin() * inv_sin;
    let w1 = (t * theta).sin() * inv_sin;
    Quat::from_vec4(glam::Vec4::from(q0) * w0 + glam::Vec4::from(q1) * w1)
}

/// `q` or `−q`, whichever has `w ≥ 0`: the representative whose rotation
/// angle is at most 180°, so that [`quat_log`] of it is the shortest
/// rotation vector.
#[inline]
#[must_use]
pub fn quat_abs(q: Quat) -> Quat {
    if q.w < 0.0 { -q } else { q }
}

/// The log map of a unit quaternion: for `q = (cos φ, n·sin φ)` it returns
/// `n·φ`, a 3-vector of length `φ`, half the rotation angle.
///
/// Takes `q` as given (no hemisphere fix): `quat_log(−q)` is a different
/// vector of the same rotation. Use [`quat_abs`] first, or
/// [`scaled_angle_axis`], for the shortest one.
#[inline]
#[must_use]
pub fn quat_log(q: Quat) -> Vec3 {
    let v = Vec3::new(q.x, q.y, q.z);
    let len = v.length();
    if len < SMALL_ANGLE {
        return v;
    }
    v * (len.atan2(q.w) / len)
}

/// The exp map, inverse of [`quat_log`]: `exp(n·φ) = (cos φ, n·sin φ)`.
/// Always returns a unit quaternion.
#[inline]
#[must_use]
pub fn quat_exp(v: Vec3) -> Quat {
    let half = v.length();
    if half < SMALL_ANGLE {
        return Quat::from_xyzw(v.x, v.y, v.z, 1.0).normalize();
    }
    let (s, c) = half.sin_cos();
    let axis = v * (s / half);
    Quat::from_xyzw(axis.x, axis.y, axis.z, c)
}

/// The rotation vector of `q`: axis × angle in radians, the shortest of the
/// two (`2·log(quat_abs(q))`), with length in [0, π].
///
/// Differences of orientations divided by a time step in this form are
/// angular velocities; inertialization decays offsets in this form.
#[inline]
#[must_use]
pub fn scaled_angle_axis(q: Quat) -> Vec3 {
    2.0 * quat_log(quat_abs(q))
}

/// The rotation with rotation vector `v` (axis × angle in radians), the
/// inverse of [`scaled_angle_axis`]: `exp(v / 2)`.
#[inline]
#[must_use]
pub fn from_scaled_angle_axis(v: Vec3) -> Quat {
    quat_exp(0.5 * v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn unit_quat() -> impl Strategy<Value = Quat> {
        (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
            .prop_filter("not near zero", |(x, y, z, w)| {
                x * x + y * y + z * z + w * w > 0.01
            })
            .prop_map(|(x, y, z, w)| Quat::from_xyzw(x, y, z, w).normalize())
    }

    /// The angle in radians of the rotation taking `a` to `b`.
    fn angle_between(a: Quat, b: Quat) -> f32 {
        2.0 * a.dot(b).abs().min(1.0).acos()
    }

    #[test]
    fn course_example_lerp_leaves_sphere_slerp_does_not() {
        let a = Quat::from_xyzw(0.5, 0.5, 0.5, 0.5);
        let b = Quat::from_xyzw(0.0, 0.0, 0.0, 1.0);
        let lerped = glam::Vec4::from(a).lerp(glam::Vec4::from(b), 0.5);
        assert!(
            (lerped.length() - 1.0).abs() > 0.05,
            "lerp length {}",
            lerped.length()
        );
        let s = slerp(a, b, 0.5);
        assert!((s.length() - 1.0).abs() < 1e-6);
        // Halfway: equal angles to both ends.
        assert!((angle_between(a, s) - angle_between(s, b)).abs() < 1e-5);
    }

    #[test]
    fn lerp_endpoints_are_exact() {
        let a = Vec3::new(0.1, 0.2, 0.3);
        let b = Vec3::new(-7.0, 1e-3, 5.5);
        assert_eq!(lerp(a, b, 0.0), a);
        assert_eq!(lerp(a, b, 1.0), b);
        assert_eq!(lerp_f64(a.as_dvec3(), b.as_dvec3(), 1.0), b.as_dvec3());
    }

    #[test]
    fn log_exp_small_angles_are_safe() {
        let q = Quat::from_rotation_x(1e-9);
        let v = quat_log(q);
        assert!(v.is_finite());
        assert!(quat_exp(v).abs_diff_eq(q, 1e-7));
        assert_eq!(quat_exp(Vec3::ZERO), Quat::IDENTITY);
        assert_eq!(slerp(q, q, 0.3), q);
    }

    #[test]
    fn scaled_angle_axis_picks_shortest() {
        let q = Quat::from_axis_angle(Vec3::Y, 0.4);
        let a = scaled_angle_axis(q);
        let b = scaled_angle_axis(-q);
        assert!(a.abs_diff_eq(b, 1e-6));
        assert!(a.abs_diff_eq(Vec3::Y * 0.4, 1e-6));
        // −q's raw log is the long way round.
        assert!((quat_log(-q).length() - (std::f32::consts::PI - 0.2)).abs() < 1e-5);
    }

    proptest! {
        #[test]
        fn slerp_hits_endpoints_exactly(a in unit_quat(), b in unit_quat()) {
            prop_assert_eq!(slerp(a, b, 0.0), a);
            prop_assert_eq!(slerp(a, b, 1.0), same_hemisphere(a, b));
        }

        #[test]
        fn slerp_stays_unit(a in unit_quat(), b in unit_quat(), t in 0.0f32..1.0) {
            prop_assert!((slerp(a, b, t).length() - 1.0).abs() < 1e-5);
            prop_assert!((nlerp(a, b, t).length() - 1.0).abs() < 1e-5);
        }

        #[test]
        fn slerp_turns_at_constant_speed(a in unit_quat(), b in unit_quat(), t in 0.0f32..1.0) {
            let total = angle_between(a, b);
            let s = slerp(a, b, t);
            prop_assert!((angle_between(a, s) - t * total).abs() < 2e-3);
            prop_assert!((angle_between(s, b) - (1.0 - t) * total).abs() < 2e-3);
        }

        #[test]
        fn slerp_takes_shorter_arc_for_q_and_minus_q(a in unit_quat(), b in unit_quat(), t in 0.0f32..1.0) {
            let p = slerp(a, b, t);
            let m = slerp(a, -b, t);
            prop_assert!(p.abs_diff_eq(m, 1e-6));
            // The path never exceeds 180° of rotation from the start.
            prop_assert!(angle_between(a, p) <= angle_between(a, b) + 1e-4);
            prop_assert!(p.dot(a) >= -1e-6);
        }

        #[test]
        fn log_exp_round_trip(q in unit_quat()) {
            let back = quat_exp(quat_log(q));
            prop_assert!(back.abs_diff_eq(q, 1e-5));
            let shortest = from_scaled_angle_axis(scaled_angle_axis(q));
            prop_assert!(shortest.abs_diff_eq(quat_abs(q), 1e-5));
            prop_assert!(scaled_angle_axis(q).length() <= std::f32::consts::PI + 1e-5);
        }
    }
}
