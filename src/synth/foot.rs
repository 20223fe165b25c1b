//! Foot trajectories: planted in stance, a smooth arc in swing.
//!
//! ```text
//!   heel rocker          foot flat           forefoot rocker        swing
//!   (pivot: heel)        (nothing moves)     (pivot: toe joint)
//!        ╱ankle              ankle                 ankle             ankle ⌒ ankle
//!   ____╱______         ______●______       ______╲●_____
//!      ▲ heel fixed      heel+ball fixed          ▲ toe joint fixed
//! ```
//!
//! Stance is three rockers (Perry & Burnfield's heel, ankle and forefoot
//! rockers, with the ankle rocker carried by the shank over a flat foot):
//! the pivot of each does not move, so the foot's world position is fixed
//! while it bears weight. The foot's pitch is a C¹ curve over the whole
//! cycle, and the swing's ankle path is a quintic Hermite curve that starts
//! and ends with the stance rockers' velocities, lifts the toes straight up
//! before they travel, and adds a quick pick-up that vanishes with its slope
//! at both ends: the foot leaves and meets the ground without a jump in
//! velocity.

use super::gait::GaitParams;
use super::humanoid::{ANKLE_HEIGHT, BALL_FORWARD, BALL_HEIGHT, HEEL_BACK};
use super::path::Path;
use glam::{DVec3, Vec2};

/// The foot's pose at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootState {
    /// Ankle (Foot joint) world position.
    pub ankle: DVec3,
    /// Pitch of the foot, toes up positive, radians.
    pub pitch: f32,
    /// Toe joint dorsiflexion relative to the foot, radians.
    pub toe_bend: f32,
    /// The foot's yaw about +Y (toe-out), radians.
    pub yaw: f32,
}

/// One foot's plan: where its prints are and how it rolls over them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootPlan {
    /// Lateral offset of the foot's prints from the path (x, left positive).
    pub lateral: f64,
    /// How far ahead of the path's point at heel strike the heel lands.
    pub print_ahead: f64,
    /// The path the prints follow, one stride per cycle.
    pub path: Path,
    /// The foot's toe-out from the path's heading, radians about +Y.
    pub toe_out: f32,
    /// The foot's phase offset in the cycle: 0 left, 0.5 right.
    pub offset: f64,
    /// Phases (since heel strike) of foot flat, heel off and toe off.
    pub foot_flat: f64,
    /// See `foot_flat`.
    pub heel_off: f64,
    /// See `foot_flat`.
    pub toe_off: f64,
    /// Pitch at heel strike and toe-off.
    pub strike_pitch: f32,
    /// See `strike_pitch`.
    pub toe_off_pitch: f32,
    /// Extra ankle lift in swing, above the path between the rockers.
    pub lift: f32,
    /// The quick early lift of the foot off the floor.
    pub pickup: f32,
}

/// The heel's contact point in the foot's sagittal frame (forward, up),
/// relative to the ankle.
const HEEL: Vec2 = Vec2::new(-HEEL_BACK, -ANKLE_HEIGHT);
/// The toe joint relative to the ankle, (forward, up).
const BALL: Vec2 = Vec2::new(BALL_FORWARD, BALL_HEIGHT - ANKLE_HEIGHT);

impl FootPlan {
    /// The plan of a foot for a gait along a path, each heel landing
    /// `print_ahead` in front of the path's point at its strike.
    #[must_use]
    pub fn new(params: &GaitParams, left: bool, print_ahead: f64, path: Path) -> FootPlan {
        let s = if left { 1.0 } else { -1.0 };
        FootPlan {
            lateral: s * f64::from(params.step_width) / 2.0,
            print_ahead,
            path,
            toe_out: s as f32 * params.toe_out,
            offset: if left { 0.0 } else { 0.5 },
            foot_flat: params.foot_flat,
            heel_off: params.heel_off,
            toe_off: params.stance,
            strike_pitch: params.strike_pitch,
            toe_off_pitch: params.toe_off_pitch,
            lift: params.swing_lift,
            pickup: params.pickup,
        }
    }

    /// The foot at cycle phase `phase` (any real number; each cycle moves
    /// the print one stride along the path).
    #[must_use]
    pub fn state(&self, phase: f64) -> FootState {
        let c = phase - self.offset;
        let k = c.floor();
        let s = c - k;
        let (print, yaw) = self.print(k);
        if s <= self.toe_off {
            let (ankle, _) = self.stance_ankle(s);
            return FootState {
                ankle: print + direction(yaw, ankle),
                pitch: self.pitch(s),
                toe_bend: self.toe_bend(s),
                yaw,
            };
        }
        self.swing_state(k, s, print, yaw)
    }

    /// The foot in swing (`s` past toe-off) between print `k` and `k + 1`.
    fn swing_state(&self, k: f64, s: f64, print: DVec3, yaw: f32) -> FootState {
        let span = 1.0 - self.toe_off;
        let u = (s - self.toe_off) / span;
        let (a0, v0) = self.stance_ankle(self.toe_off);
        let (a1, v1) = self.stance_ankle(0.0);
        let (next, next_yaw) = self.print(k + 1.0);
        let p0 = print + direction(yaw, a0);
        let p1 = next + direction(next_yaw, a1);
        let m0 = direction(yaw, v0) * span;
        let m1 = direction(next_yaw, v1) * span;
        let spin = self.toe_spin(yaw, span);
        let lift = DVec3::new(-spin.x, f64::from(self.lift) / LIFT_PEAK, -spin.z);
        let mut ankle = quintic(p0, m0, lift, p1, m1, DVec3::ZERO, u);
        ankle.y += f64::from(self.pickup) * pickup_profile(u);
        FootState {
            ankle,
            pitch: self.pitch(s),
            toe_bend: self.toe_bend(s),
            yaw: yaw + (next_yaw - yaw) * (u * u * (3.0 - 2.0 * u)) as f32,
        }
    }

    /// The toe joint's acceleration about the ankle (per unit swing phase,
    /// squared) just after toe-off, from the foot still turning: the ankle
    /// starts with the opposite horizontal acceleration so that the toe
    /// joint, which leaves the floor at rest, starts with only an upward one
    /// and does not slide forward while it is still low.
    /// `a = d²/du² R(θ(s₀ + u·span))·ball` by a one-sided second difference.
    fn toe_spin(&self, yaw: f32, span: f64) -> DVec3 {
        let h = 1e-3;
        let ball = |u: f64| direction(yaw, rotate(BALL, self.pitch(self.toe_off + u * span)));
        (ball(2.0 * h) - 2.0 * ball(h) + ball(0.0)) / (h * h)
    }

    /// The heel print of cycle `k` (world, on the floor) and the foot's
    /// yaw on it: laid out in the path frame at the foot's strike.
    fn print(&self, k: f64) -> (DVec3, f32) {
        let phase = k + self.offset;
        let local = DVec3::new(self.lateral, 0.0, self.print_ahead);
        (
            self.path.place(phase, local),
            self.path.heading(phase) as f32 + self.toe_out,
        )
    }

    /// The ankle relative to the heel print during stance, and its velocity
    /// per unit phase. Heel rocker: `A = −R(θ)·heel`; flat: `A = −heel`;
    /// forefoot rocker: `A = ball_print − R(θ)·ball`, where `R(θ)` turns the
    /// sagittal plane by the pitch and `ball_print = ball − heel`.
    fn stance_ankle(&self, s: f64) -> (Vec2, Vec2) {
        let theta = self.pitch(s);
        let rate = self.pitch_rate(s);
        if s < self.foot_flat {
            (-rotate(HEEL, theta), -rotate_rate(HEEL, theta) * rate)
        } else if s < self.heel_off {
            (-HEEL, Vec2::ZERO)
        } else {
            let ball_print = BALL - HEEL;
            (
                ball_print - rotate(BALL, theta),
                -rotate_rate(BALL, theta) * rate,
            )
        }
    }

    /// Pitch over the cycle (C¹): heel rocker from the strike pitch down to
    /// flat, flat, forefoot rocker up to the toe-off pitch, then swing back
    /// to the strike pitch.
    fn pitch(&self, s: f64) -> f32 {
        let (a, b, y0, y1, m0, m1) = self.pitch_segment(s);
        hermite1(
            y0,
            m0 * (b - a) as f32,
            y1,
            m1 * (b - a) as f32,
            ((s - a) / (b - a)) as f32,
        )
    }

    /// The pitch's rate per unit phase.
    fn pitch_rate(&self, s: f64) -> f32 {
        let (a, b, y0, y1, m0, m1) = self.pitch_segment(s);
        let span = (b - a) as f32;
        hermite1_rate(y0, m0 * span, y1, m1 * span, ((s - a) / (b - a)) as f32) / span
    }

    /// The pitch curve's segment holding `s`: start, end, values and slopes.
    fn pitch_segment(&self, s: f64) -> (f64, f64, f32, f32, f32, f32) {
        let strike_rate = -1.5 * self.strike_pitch / self.foot_flat.max(1e-3) as f32;
        let push_rate = 1.5 * self.toe_off_pitch / (self.toe_off - self.heel_off).max(1e-3) as f32;
        if s < self.foot_flat {
            (
                0.0,
                self.foot_flat,
                self.strike_pitch,
                0.0,
                strike_rate,
                0.0,
            )
        } else if s < self.heel_off {
            (self.foot_flat, self.heel_off, 0.0, 0.0, 0.0, 0.0)
        } else if s <= self.toe_off {
            (
                self.heel_off,
                self.toe_off,
                0.0,
                self.toe_off_pitch,
                0.0,
                push_rate,
            )
        } else {
            (
                self.toe_off,
                1.0,
                self.toe_off_pitch,
                self.strike_pitch,
                push_rate,
                strike_rate,
            )
        }
    }

    /// Toe dorsiflexion: the toes stay flat on the floor while the heel is
    /// up, then ease back to neutral over the first half of swing.
    fn toe_bend(&self, s: f64) -> f32 {
        if s < self.heel_off {
            return 0.0;
        }
        if s <= self.toe_off {
            return -self.pitch(s);
        }
        let half = 0.5 * (1.0 - self.toe_off);
        let u = ((s - self.toe_off) / half).min(1.0) as f32;
        let rate = -self.pitch_rate(self.toe_off) * half as f32;
        hermite1(-self.toe_off_pitch, rate, 0.0, 0.0, u)
    }
}

/// A sagittal (forward, up) vector of a foot with yaw `yaw` as a world vector.
fn direction(yaw: f32, v: Vec2) -> DVec3 {
    let (sin, cos) = f64::from(yaw).sin_cos();
    DVec3::new(sin, 0.0, cos) * f64::from(v.x) + DVec3::Y * f64::from(v.y)
}

/// `v` turned by `theta` in the (forward, up) plane, toes-up positive:
/// `R(θ)(x, y) = (x cos θ − y sin θ, x sin θ + y cos θ)`.
fn rotate(v: Vec2, theta: f32) -> Vec2 {
    let (s, c) = theta.sin_cos();
    Vec2::new(v.x * c - v.y * s, v.x * s + v.y * c)
}

/// `dR(θ)/dθ · v = (−x sin θ − y cos θ, x cos θ − y sin θ)`.
fn rotate_rate(v: Vec2, theta: f32) -> Vec2 {
    let (s, c) = theta.sin_cos();
    Vec2::new(-v.x * s - v.y * c, v.x * c - v.y * s)
}

/// Cubic Hermite interpolation on `u ∈ [0, 1]`:
/// `p(u) = (2u³−3u²+1)p₀ + (u³−2u²+u)m₀ + (−2u³+3u²)p₁ + (u³−u²)m₁`.
fn hermite1(p0: f32, m0: f32, p1: f32, m1: f32, u: f32) -> f32 {
    let (u2, u3) = (u * u, u * u * u);
    (2.0 * u3 - 3.0 * u2 + 1.0) * p0
        + (u3 - 2.0 * u2 + u) * m0
        + (-2.0 * u3 + 3.0 * u2) * p1
        + (u3 - u2) * m1
}

/// `dp/du` of [`hermite1`].
fn hermite1_rate(p0: f32, m0: f32, p1: f32, m1: f32, u: f32) -> f32 {
    let u2 = u * u;
    (6.0 * u2 - 6.0 * u) * p0
        + (3.0 * u2 - 4.0 * u + 1.0) * m0
        + (-6.0 * u2 + 6.0 * u) * p1
        + (3.0 * u2 - 2.0 * u) * m1
}

/// Quintic Hermite interpolation of points on `u ∈ [0, 1]` with end
/// positions `p`, velocities `m` and accelerations `a` (per unit `u`):
///
/// ```text
/// p(u) = (1 − 10u³ + 15u⁴ − 6u⁵) p₀ + (u − 6u³ + 8u⁴ − 3u⁵) m₀ + ½(u² − 3u³ + 3u⁴ − u⁵) a₀
///      + (10u³ − 15u⁴ + 6u⁵) p₁ + (−4u³ + 7u⁴ − 3u⁵) m₁ + ½(u³ − 2u⁴ + u⁵) a₁
/// ```
///
/// The swing starts with zero horizontal acceleration and an upward one, so
/// the foot lifts off before it moves forward.
fn quintic(p0: DVec3, m0: DVec3, a0: DVec3, p1: DVec3, m1: DVec3, a1: DVec3, u: f64) -> DVec3 {
    let (u2, u3, u4, u5) = (u * u, u * u * u, u * u * u * u, u * u * u * u * u);
    p0 * (1.0 - 10.0 * u3 + 15.0 * u4 - 6.0 * u5)
        + m0 * (u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5)
        + a0 * (0.5 * (u2 - 3.0 * u3 + 3.0 * u4 - u5))
        + p1 * (10.0 * u3 - 15.0 * u4 + 6.0 * u5)
        + m1 * (-4.0 * u3 + 7.0 * u4 - 3.0 * u5)
        + a1 * (0.5 * (u3 - 2.0 * u4 + u5))
}

/// The pick-up's shape: `u²(1 − u)⁸` scaled to peak at 1 (at u = 0.2):
/// the foot is snatched up right after toe-off, before it travels forward,
/// and the bump is gone by mid-swing; value and slope vanish at both ends.
fn pickup_profile(u: f64) -> f64 {
    u * u * (1.0 - u).powi(8) / (0.04 * 0.8f64.powi(8))
}

/// The largest value of the initial-acceleration basis `½(u² − 3u³ + 3u⁴ − u⁵)`
/// = `½u²(1 − u)³`, reached at u = 0.4: an initial upward acceleration of
/// `lift / LIFT_PEAK` raises the path by `lift` at that point.
const LIFT_PEAK: f64 = 0.5 * 0.16 * 0.216;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::gait::{Gait, GaitParams};

    fn plans() -> Vec<FootPlan> {
        [Gait::Walk, Gait::Run]
            .into_iter()
            .flat_map(|g| {
                let p = GaitParams::new(g, None).unwrap();
                [0.0, 0.5].into_iter().flat_map(move |turn| {
                    let path = Path { stride: 1.5, turn };
                    [true, false].map(|left| FootPlan::new(&p, left, 0.3, path))
                })
            })
            .collect()
    }

    /// The world position of a point of the foot (sagittal offset from the
    /// ankle) at a phase.
    fn point(plan: &FootPlan, phase: f64, offset: Vec2) -> DVec3 {
        let state = plan.state(phase);
        state.ankle + direction(state.yaw, rotate(offset, state.pitch))
    }

    #[test]
    fn each_rocker_keeps_its_pivot_still() {
        for plan in plans() {
            let at = |s: f64| plan.offset + s;
            let heel = point(&plan, at(0.0), HEEL);
            for k in 0..=20 {
                let s = plan.foot_flat * f64::from(k) / 20.0;
                assert!(
                    point(&plan, at(s), HEEL).distance(heel) < 1e-6,
                    "heel moved at {s}"
                );
            }
            let ball = point(&plan, at(plan.foot_flat), BALL);
            for k in 0..=40 {
                let s = plan.foot_flat + (plan.toe_off - plan.foot_flat) * f64::from(k) / 40.0;
                assert!(
                    point(&plan, at(s), BALL).distance(ball) < 1e-6,
                    "ball moved at {s}"
                );
            }
            assert!((heel.y).abs() < 1e-6, "heel print off the floor");
        }
    }

    #[test]
    fn ankle_path_is_smooth_across_contact_events() {
        for plan in plans() {
            for event in [0.0, plan.foot_flat, plan.heel_off, plan.toe_off, 1.0] {
                let s = plan.offset + event;
                let h = 1e-5;
                let before = (plan.state(s - h).ankle - plan.state(s - 2.0 * h).ankle) / h;
                let after = (plan.state(s + 2.0 * h).ankle - plan.state(s + h).ankle) / h;
                let jump = plan.state(s + h).ankle.distance(plan.state(s - h).ankle);
                assert!(jump < 1e-4, "position jumps at {event}");
                assert!(
                    before.distance(after) < 1e-2 * (1.0 + before.length()),
                    "velocity jumps at {event}: {before} {after}"
                );
            }
        }
    }

    #[test]
    fn prints_advance_one_stride_per_cycle() {
        for plan in plans().into_iter().filter(|p| p.path.turn == 0.0) {
            let a = plan.state(plan.offset + 0.2).ankle;
            let b = plan.state(plan.offset + 1.2).ankle;
            assert!((b - a - DVec3::Z * plan.path.stride).length() < 1e-9);
        }
    }
}
