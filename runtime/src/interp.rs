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

use glam::{DVec3, Quat, Vec3, Vec4};

/// Below this `|xyz|` the log and exp maps use their first-order forms, so
/// that nearly identical rotations never divide by almost zero.
const SMALL_ANGLE: f32 = 1e-8;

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
/// returns `q0` and `t = 1` returns `q1'` exactly. See [`SlerpWeights`] for
/// how the weights are evaluated without dividing by `sin θ ≈ 0` when the
/// two are nearly equal.
#[inline]
#[must_use]
pub fn slerp(q0: Quat, q1: Quat, t: f32) -> Quat {
    SlerpWeights::new(t).apply(q0, q1)
}

/// The degree of the series [`SlerpWeights`] sums for arcs of up to 91°.
const SLERP_DEGREE: usize = 6;

/// The degree used for arcs of up to 28° (`cos θ − 1 ≥ −0.03`), where the
/// next term is under 2e-8: every pair of neighbouring frames in practice.
const SLERP_SHORT_DEGREE: usize = 3;

/// `1 / (i(2i + 1))` for `i = 1..=6`, so that building the weights divides
/// nothing.
const SERIES_DIVISORS: [f32; SLERP_DEGREE] = [
    1.0 / 3.0,
    1.0 / 10.0,
    1.0 / 21.0,
    1.0 / 36.0,
    1.0 / 55.0,
    1.0 / 78.0,
];

/// The `cos θ − 1` above which the short series is used.
const SLERP_SHORT_MIN_D: f32 = -0.03;

/// Below this `cos θ` (arcs over 91° of rotation) [`SlerpWeights`] uses the
/// trigonometric form; above it the series is accurate to 3e-7.
const SLERP_SERIES_MIN_COS: f32 = 0.7;

/// The part of [`slerp`] that depends only on `t`, computed once and shared
/// by every joint of a pose sampled at the same `t`.
///
/// The weight `sin(tθ)/sin θ` is a power series in `d = cos θ − 1` whose
/// coefficients are polynomials in `t`:
///
/// `sin(tθ)/sin θ = Σᵢ cᵢ(t)·dⁱ,  c₀ = t,  cᵢ = cᵢ₋₁·(t² − i²) / (i(2i + 1))`
///
/// For `cos θ ≥ 0.7` (the two rotations less than 91° apart) six terms give
/// the weights to within 3e-7, and for arcs under 28° three terms give them
/// to 2e-8, with no `acos`, `sin` or division per joint. Nearly equal
/// quaternions (`d → 0`) are exact: the weights become `1 − t` and `t`.
/// Wider arcs use the trigonometric form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlerpWeights {
    t: f32,
    /// Series coefficients of both weights side by side: lane 0 holds
    /// `q0`'s, `sin((1−t)θ)/sin θ`, lane 1 `q1`'s, `sin(tθ)/sin θ` (lanes 2
    /// and 3 repeat them), so that one sum gives both.
    c: [Vec4; SLERP_DEGREE + 1],
}

impl SlerpWeights {
    /// The series coefficients for `q0`'s weight (at `1 − t`) and `q1`'s
    /// (at `t`).
    #[must_use]
    pub fn new(t: f32) -> SlerpWeights {
        // Both weights' coefficients at once, each in its lanes.
        let at = Vec4::new(1.0 - t, t, 1.0 - t, t);
        let mut c = [at; SLERP_DEGREE + 1];
        for i in 1..=SLERP_DEGREE {
            let n = i as f32;
            c[i] = c[i - 1] * (at * at - Vec4::splat(n * n)) * SERIES_DIVISORS[i - 1];
        }
        SlerpWeights { t, c }
    }

    /// `slerp(q0, q1, t)` for this `t`.
    ///
    /// The hemisphere pick is folded into `q1`'s weight (its sign follows
    /// `q0 · q1`). At `t = 0` and `t = 1` every coefficient past the first
    /// vanishes (they all carry `t² − 1` or `(1 − t)² − 1`), so the weights
    /// are exactly `(1, 0)` and `(0, 1)` and the endpoints come out exactly.
    #[inline]
    #[must_use]
    pub fn apply(&self, q0: Quat, q1: Quat) -> Quat {
        let dot = q0.dot(q1);
        let cos_theta = dot.abs();
        let d = cos_theta - 1.0;
        let (w0, w1) = if d >= SLERP_SHORT_MIN_D {
            splat_pair(horner::<SLERP_SHORT_DEGREE>(&self.c, d))
        } else if cos_theta >= SLERP_SERIES_MIN_COS {
            splat_pair(horner::<SLERP_DEGREE>(&self.c, d))
        } else {
            let (w0, w1) = trig_weights(cos_theta, self.t);
            (Vec4::splat(w0), Vec4::splat(w1))
        };
        let w1 = if dot < 0.0 { -w1 } else { w1 };
        Quat::from_vec4(Vec4::from(q0) * w0 + Vec4::from(q1) * w1)
    }
}

/// Lanes 0 and 1 of `w`, each splatted over four lanes.
#[inline]
fn splat_pair(w: Vec4) -> (Vec4, Vec4) {
    (Vec4::splat(w.x), Vec4::splat(w.y))
}

/// `Σᵢ₌₀..=DEGREE cᵢ·dⁱ` by Horner's rule, in every lane.
#[inline]
fn horner<const DEGREE: usize>(c: &[Vec4; SLERP_DEGREE + 1], d: f32) -> Vec4 {
    let d = Vec4::splat(d);
    let mut w = c[DEGREE];
    for i in (0..DEGREE).rev() {
        w = w * d + c[i];
    }
    w
}

/// The textbook slerp weights `sin((1−t)θ)/sin θ` and `sin(tθ)/sin θ`, for
/// arcs too wide for the series (`cos θ < 0.7`, so `sin θ > 0.7`).
fn trig_weights(cos_theta: f32, t: f32) -> (f32, f32) {
    if t == 0.0 {
        return (1.0, 0.0);
    }
    if t == 1.0 {
        return (0.0, 1.0);
    }
    let theta = cos_theta.acos();
    let inv_sin = 1.0 / theta.sin();
    (
        ((1.0 - t) * theta).sin() * inv_sin,
        (t * theta).sin() * inv_sin,
    )
}

/// `q` or `−q`, whichever has `w ≥ 0`: the representative whose rotation
/// angle is at most 180°, so that [`quat_log`] of it is the shortest
/// rotation vector.
#[inline]
#[must_use]
pub fn quat_abs(q: Quat) -> Quat {
    if q.w < 0.0 { -q } else { q }
}

/// Half-angles up to 0.3 rad (rotations up to 34°) take the polynomial
/// forms of the log and exp maps; beyond, the trigonometric ones.
const SERIES_MAX_HALF_ANGLE_SQ: f32 = 0.09;

/// The log map of a unit quaternion: for `q = (cos φ, n·sin φ)` it returns
/// `n·φ`, a 3-vector of length `φ`, half the rotation angle:
/// `log(q) = v · atan2(|v|, w) / |v|` with `v = (x, y, z)`.
///
/// Takes `q` as given (no hemisphere fix): `quat_log(−q)` is a different
/// vector of the same rotation. Use [`quat_abs`] first, or
/// [`scaled_angle_axis`], for the shortest one.
///
/// Small rotations (`|v| < 0.3·w`, the differences between neighbouring
/// frames) use `atan(r)/r = 1 − r²/3 + r⁴/5 − …` with `r² = |v|²/w²`, which
/// needs no square root or `atan2` and is exact to f32 precision there.
#[inline]
#[must_use]
pub fn quat_log(q: Quat) -> Vec3 {
    let v = Vec3::new(q.x, q.y, q.z);
    let s2 = v.length_squared();
    if q.w > 0.0 && s2 < SERIES_MAX_HALF_ANGLE_SQ * q.w * q.w {
        let inv_w = 1.0 / q.w;
        let r2 = s2 * inv_w * inv_w;
        // atan(r)/r to r¹², the next term under 4e-9 at r = 0.3.
        let mut f = 1.0 / 13.0;
        for k in [11.0, 9.0, 7.0, 5.0, 3.0, 1.0f32] {
            f = 1.0 / k - r2 * f;
        }
        return v * (f * inv_w);
    }
    let len = s2.sqrt();
    if len < SMALL_ANGLE {
        return v;
    }
    v * (len.atan2(q.w) / len)
}

/// The exp map, inverse of [`quat_log`]: `exp(n·φ) = (cos φ, n·sin φ)`.
/// Always returns a unit quaternion (to f32 precision).
///
/// Small vectors (`φ < 0.3`) use the Taylor series of `cos φ` and
/// `sin φ / φ`, with no square root or trigonometric call.
#[inline]
#[must_use]
pub fn quat_exp(v: Vec3) -> Quat {
    let h2 = v.length_squared();
    if h2 < SERIES_MAX_HALF_ANGLE_SQ {
        // sin(φ)/φ to φ⁸ and cos φ to φ¹⁰: next terms under 1e-10. Each
        // `h2 · (1/k)` multiplies by a constant, where `h2 / k` would divide.
        let over = |k: f32| h2 * (1.0 / k);
        let sinc = 1.0 - over(6.0) * (1.0 - over(20.0) * (1.0 - over(42.0) * (1.0 - over(72.0))));
        let cos = 1.0
            - over(2.0)
                * (1.0 - over(12.0) * (1.0 - over(30.0) * (1.0 - over(56.0) * (1.0 - over(90.0)))));
        let axis = v * sinc;
        return Quat::from_xyzw(axis.x, axis.y, axis.z, cos);
    }
    let half = h2.sqrt();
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

    /// The textbook form, in f64, to check the series against.
    fn reference_slerp(a: Quat, b: Quat, t: f32) -> Quat {
        let b = same_hemisphere(a, b);
        let (a, b) = (a.as_dquat().normalize(), b.as_dquat().normalize());
        // Robust for nearly equal inputs, unlike acos of the dot product.
        let theta = 2.0 * (a - b).length().atan2((a + b).length());
        if theta < 1e-12 {
            return a.as_quat();
        }
        let t = f64::from(t);
        let w0 = ((1.0 - t) * theta).sin() / theta.sin();
        let w1 = (t * theta).sin() / theta.sin();
        glam::DQuat::from_vec4(glam::DVec4::from(a) * w0 + glam::DVec4::from(b) * w1).as_quat()
    }

    proptest! {
        #[test]
        fn slerp_matches_the_textbook_form(a in unit_quat(), b in unit_quat(), t in 0.0f32..1.0, near in 0.0f32..1.0) {
            // Mix wide arcs with the narrow ones neighbouring frames have.
            let b = if near > 0.5 { a * Quat::from_axis_angle(b.xyz().normalize_or(Vec3::X), near - 0.5) } else { b };
            let got = slerp(a, b, t);
            let want = reference_slerp(a, b, t);
            prop_assert!(got.abs_diff_eq(want, 1e-6), "{got} vs {want}");
        }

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
        fn log_exp_series_match_the_trigonometric_forms(axis in unit_quat(), half in 0.0f32..0.6) {
            let axis = axis.xyz().normalize_or(Vec3::X);
            let v = axis * half;
            let (s, c) = f64::from(half).sin_cos();
            let want = glam::DQuat::from_xyzw(
                f64::from(axis.x) * s, f64::from(axis.y) * s, f64::from(axis.z) * s, c,
            );
            let got = quat_exp(v);
            prop_assert!(got.as_dquat().abs_diff_eq(want, 2e-7), "exp {got} vs {want}");
            let back = quat_log(want.as_quat());
            prop_assert!(back.abs_diff_eq(v, 2e-7), "log {back} vs {v}");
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
