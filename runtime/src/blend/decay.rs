//! The decay curves that inertialization and foot locking bring an offset
//! to zero with, as small pure functions (after Holden's `spring.h`).
//!
//! * A critically damped spring, damping `y = 2 ln2 / h` for a halflife `h`,
//!   `j = v₀ + y x₀`:
//!   `x(t) = e^{−yt} (x₀ + j t)`, `v(t) = e^{−yt} (v₀ − y j t)`,
//!   `a(t) = −y e^{−yt} (v₀ + j − y j t)` ([`critical_spring`]). At rest
//!   (`v₀ = 0`) the offset is `e^{−2 ln2} (1 + 2 ln2) ≈ 0.6` of itself after
//!   one halflife, not half: the halflife is the damping's, as in Holden.
//! * Bollo's quintic (GDC 2018): value, rate and acceleration `x₀, v₀, a₀` at
//!   0 and all three zero at `T` ([`quintic`], [`polynomial`]).
//!
//! An inertializer's spring never reaches zero by itself, so after
//! `SPRING_HANDOFF` halflives its state is handed to a quintic that ends
//! exactly at `SPRING_SPAN` halflives.

use super::inertialize::InertialForm;
use glam::Vec3;

/// The damping `y = 2 ln2 / h` of a critically damped spring of halflife `h`.
#[must_use]
pub fn spring_damping(halflife: f32) -> f32 {
    2.0 * std::f32::consts::LN_2 / halflife
}

/// A spring hands its offset over to a quintic tail after this many
/// halflives (about a quarter of the offset is left)...
pub(crate) const SPRING_HANDOFF: f32 = 2.0;

/// ...which brings it to exactly zero, value, velocity and acceleration
/// continuous, at this many halflives.
pub(crate) const SPRING_SPAN: f32 = 4.0;

/// The decay of one 3-vector offset, set up at the switch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Decay {
    /// A spring until `handoff`, then a quintic `tail` (in time since the
    /// handoff) that ends at `handoff + tail_duration`.
    Spring {
        x0: Vec3,
        v0: Vec3,
        damping: f32,
        handoff: f32,
        tail: [Vec3; 6],
        tail_duration: f32,
    },
    /// `o(t) = Σ c[k] tᵏ` per component, zero from `duration` on.
    Quintic { c: [Vec3; 6], duration: Vec3 },
    /// No offset at all (a joint whose translation is not animated).
    None,
}

impl Decay {
    pub(crate) fn new(form: InertialForm, x0: Vec3, v0: Vec3, a0: Vec3) -> Decay {
        if x0 == Vec3::ZERO && v0 == Vec3::ZERO && a0 == Vec3::ZERO {
            return Decay::None;
        }
        match form {
            InertialForm::Spring { halflife } => {
                let damping = spring_damping(halflife);
                let handoff = SPRING_HANDOFF * halflife;
                let tail_duration = (SPRING_SPAN - SPRING_HANDOFF) * halflife;
                let (x, v, a) = critical_spring(x0, v0, damping, handoff);
                Decay::Spring {
                    x0,
                    v0,
                    damping,
                    handoff,
                    tail: quintic_vec(x, v, a, Vec3::splat(tail_duration), false).0,
                    tail_duration,
                }
            }
            InertialForm::Quintic {
                duration,
                clamp_overshoot,
            } => {
                let (c, duration) = quintic_vec(x0, v0, a0, Vec3::splat(duration), clamp_overshoot);
                Decay::Quintic { c, duration }
            }
        }
    }

    /// [`Decay::at`] reusing `e^{−yt}` across decays of one damping `y`:
    /// `cache` holds the last `(y, e^{−yt})` at this `t` (start it at
    /// `(f32::NAN, 0.0)`). The same bits as [`Decay::at`], one `exp` per
    /// damping instead of one per joint.
    #[inline]
    pub(crate) fn at_cached(&self, t: f32, cache: &mut (f32, f32)) -> Vec3 {
        match *self {
            Decay::Spring {
                x0,
                v0,
                damping,
                handoff,
                ..
            } if t < handoff => {
                if cache.0 != damping {
                    *cache = (damping, (-damping * t).exp());
                }
                let j = v0 + damping * x0;
                cache.1 * (x0 + j * t)
            }
            _ => self.at(t),
        }
    }

    /// The offset `t` seconds after the switch.
    #[inline]
    pub(crate) fn at(&self, t: f32) -> Vec3 {
        match *self {
            Decay::None => Vec3::ZERO,
            Decay::Spring {
                x0,
                v0,
                damping,
                handoff,
                tail,
                tail_duration,
            } => {
                if t < handoff {
                    critical_spring(x0, v0, damping, t).0
                } else {
                    polynomial(&tail, t - handoff, Vec3::splat(tail_duration))
                }
            }
            Decay::Quintic { c, duration } => polynomial(&c, t, duration),
        }
    }
}

/// `Σ c[k] tᵏ` per component, and zero where `t` has reached the
/// component's duration.
pub fn polynomial(c: &[Vec3; 6], t: f32, duration: Vec3) -> Vec3 {
    let poly = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
    Vec3::select(Vec3::splat(t).cmplt(duration), poly, Vec3::ZERO)
}

/// A critically damped spring's offset, velocity and acceleration `t`
/// seconds after starting at `x₀`, `v₀` with damping `y`, and `j = v₀ + y x₀`:
///
/// `x = e^{−yt} (x₀ + j t)`, `v = e^{−yt} (v₀ − y j t)`,
/// `a = −y e^{−yt} (v₀ + j − y j t)`.
pub fn critical_spring(x0: Vec3, v0: Vec3, y: f32, t: f32) -> (Vec3, Vec3, Vec3) {
    let j = v0 + y * x0;
    let e = (-y * t).exp();
    (
        e * (x0 + j * t),
        e * (v0 - y * t * j),
        -y * e * (v0 + j - y * t * j),
    )
}

/// Per-component quintics (see [`quintic`]) and the durations they end at.
pub fn quintic_vec(x0: Vec3, v0: Vec3, a0: Vec3, duration: Vec3, clamp: bool) -> ([Vec3; 6], Vec3) {
    let mut c = [Vec3::ZERO; 6];
    let mut durations = Vec3::ZERO;
    for k in 0..3 {
        let (coeffs, t1) = quintic(x0[k], v0[k], a0[k], duration[k], clamp);
        for (ck, value) in c.iter_mut().zip(coeffs) {
            ck[k] = value;
        }
        durations[k] = t1;
    }
    (c, durations)
}

/// The coefficients `c₀..c₅` of Bollo's quintic for one component and the
/// duration it ends at:
///
/// `c₅ = −(a₀T² + 6v₀T + 12x₀) / 2T⁵`, `c₄ = (3a₀T² + 16v₀T + 30x₀) / 2T⁴`,
/// `c₃ = −(3a₀T² + 12v₀T + 20x₀) / 2T³`, `c₂ = a₀/2`, `c₁ = v₀`, `c₀ = x₀`.
///
/// With `clamp`, in the frame where `x₀ ≥ 0`: `v₀ ← min(v₀, 0)`, the
/// duration shortens to `−5x₀/v₀` when that is sooner, and
/// `a₀ ← max(a₀, (−8v₀T − 20x₀)/T²)`, so the curve never crosses zero.
pub fn quintic(x0: f32, v0: f32, a0: f32, duration: f32, clamp: bool) -> ([f32; 6], f32) {
    let (mut x0, mut v0, mut a0, mut t1) = (x0, v0, a0, duration);
    let sign = if x0 < 0.0 { -1.0 } else { 1.0 };
    if clamp {
        x0 *= sign;
        v0 *= sign;
        a0 *= sign;
        v0 = v0.min(0.0);
        if v0 < 0.0 {
            t1 = t1.min(-5.0 * x0 / v0);
        }
        if t1 <= 1e-6 {
            return ([0.0; 6], 0.0);
        }
        a0 = a0.max((-8.0 * v0 * t1 - 20.0 * x0) / (t1 * t1));
    }
    let s = if clamp { sign } else { 1.0 };
    let t2 = t1 * t1;
    let t3 = t2 * t1;
    let c5 = -(a0 * t2 + 6.0 * v0 * t1 + 12.0 * x0) / (2.0 * t3 * t2);
    let c4 = (3.0 * a0 * t2 + 16.0 * v0 * t1 + 30.0 * x0) / (2.0 * t2 * t2);
    let c3 = -(3.0 * a0 * t2 + 12.0 * v0 * t1 + 20.0 * x0) / (2.0 * t3);
    ([x0, v0, 0.5 * a0, c3, c4, c5].map(|c| c * s), t1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quintic_clamp_never_crosses_zero() {
        for (x0, v0, a0) in [
            (0.1f32, -3.0f32, 0.0f32),
            (-0.2, 1.5, 4.0),
            (0.3, 2.0, -10.0),
        ] {
            let (c, t1) = quintic(x0, v0, a0, 0.5, true);
            for k in 0..=100 {
                let t = t1 * k as f32 / 100.0;
                let x = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
                assert!(x * x0.signum() >= -1e-6, "{x0} {v0} {a0}: {x} at {t}");
            }
        }
    }

    #[test]
    fn spring_hands_over_to_its_tail_smoothly_and_ends_at_zero() {
        let (x0, v0) = (Vec3::new(0.1, -0.05, 0.2), Vec3::new(-1.0, 0.3, 0.5));
        let h = 0.1;
        let decay = Decay::new(InertialForm::Spring { halflife: h }, x0, v0, Vec3::ZERO);
        let handoff = SPRING_HANDOFF * h;
        let e = 1e-3;
        let at = |t: f32| decay.at(t);
        // Value and velocity agree on both sides of the handoff.
        let (before, after) = (at(handoff - 1e-5), at(handoff));
        assert!((before - after).length() < 1e-5, "{before} {after}");
        let v_before = (at(handoff - e) - at(handoff - 2.0 * e)) / e;
        let v_after = (at(handoff + 2.0 * e) - at(handoff + e)) / e;
        assert!((v_before - v_after).length() < 2e-2, "{v_before} {v_after}");
        assert_eq!(at(SPRING_SPAN * h), Vec3::ZERO);
        assert_eq!(at(10.0), Vec3::ZERO);
        // The spring part is the closed form.
        let t = 0.05;
        let y = 2.0 * std::f32::consts::LN_2 / h;
        let closed = (x0 + (v0 + y * x0) * t) * (-y * t).exp();
        assert!((at(t) - closed).length() < 1e-6);
    }

    #[test]
    fn a_spring_at_rest_keeps_six_tenths_after_one_halflife() {
        let h = 0.2;
        let (x, _, _) = critical_spring(Vec3::X, Vec3::ZERO, spring_damping(h), h);
        let expected = (-2.0 * std::f32::consts::LN_2).exp() * (1.0 + 2.0 * std::f32::consts::LN_2);
        assert!(
            (x.x - expected).abs() < 1e-6 && (x.x - 0.597).abs() < 1e-3,
            "{x}"
        );
    }
}
