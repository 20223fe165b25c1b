//! Steering: the stick turns the character's placement, at a rate that
//! follows the heading error smoothly.

use crate::root_frame::{RootFrame, wrap_angle};
use glam::Vec2;

/// Seconds over which the heading error sets the wanted turning rate:
/// `ω* = clamp(error / STEER_TIME, ±turn_rate)`.
pub const STEER_TIME: f32 = 0.25;

/// Seconds over which the turning rate follows the wanted one (a first-order
/// lag), so that the turn starts and stops without a jolt.
pub const STEER_LAG: f32 = 0.15;

/// Turns a placement toward the stick. The wanted rate is proportional to
/// the heading error, `ω* = clamp(wrap(ψ* − ψ) / STEER_TIME, ±max_rate)`
/// with `ψ* = atan2(stick.x, stick.y)` (zero for a centred stick); the rate
/// follows it with a lag, `ω += (ω* − ω)(1 − e^(−dt/STEER_LAG))`, and the
/// heading turns by `ω·dt`. A smooth rate keeps steering from adding jolts
/// that the clips do not have.
pub fn steer(placement: &mut RootFrame, turning: &mut f32, stick: Vec2, max_rate: f32, dt: f32) {
    let wanted = if stick == Vec2::ZERO {
        0.0
    } else {
        let error = wrap_angle(stick_yaw(stick) - placement.yaw);
        (error / STEER_TIME).clamp(-max_rate, max_rate)
    };
    *turning += (wanted - *turning) * (1.0 - (-dt / STEER_LAG).exp());
    placement.yaw = wrap_angle(placement.yaw + *turning * dt);
}

/// The yaw the stick points to: `atan2(x, y)` (x along world +X, y along +Z).
#[must_use]
pub fn stick_yaw(stick: Vec2) -> f32 {
    stick.x.atan2(stick.y)
}
