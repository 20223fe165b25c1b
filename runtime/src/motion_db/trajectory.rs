//! The trajectory the stick asks for: a simulated root whose velocity and
//! facing follow the desired ones through critically damped springs
//! (Holden's spring-based character controller), and its prediction at the
//! database's feature times.
//!
//! With damping `y = 2 ln2 / h` for a halflife `h` ([`spring_damping`]),
//! the velocity's offset from the goal `v_g` is a critically damped spring,
//! `j₀ = v − v_g`, `j₁ = a + y j₀`:
//!
//! ```text
//!   v(t) = v_g + e^{−yt} (j₀ + j₁ t)
//!   a(t) = e^{−yt} (a − y j₁ t)
//!   x(t) = x + v_g t + (j₀ + j₁/y)/y − e^{−yt} (j₀ + j₁/y + j₁ t)/y
//! ```
//!
//! (`x` is the exact integral of `v`), and the facing is a spring on the
//! yaw's offset from the goal, taken the short way round:
//! `ψ(t) = ψ_g + e^{−yt} (δ + (ω + y δ) t)`, `δ = wrap(ψ − ψ_g)`.
//!
//! Every function is closed form and exact for any step, so predicting 20,
//! 40 and 60 ticks ahead from the current state equals stepping there.
//! Nothing here allocates.

use crate::blend::decay::{critical_spring, spring_damping};
use crate::root_frame::wrap_angle;
use glam::{DVec3, Vec3};
use serde::{Deserialize, Serialize};

/// The springs' halflives, in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Halflives {
    /// How fast the velocity follows the stick.
    pub velocity: f32,
    /// How fast the facing follows the desired facing.
    pub facing: f32,
}

impl Default for Halflives {
    /// Holden's controller: 0.27 s for both.
    fn default() -> Halflives {
        Halflives {
            velocity: 0.27,
            facing: 0.27,
        }
    }
}

/// What the stick asks for: a velocity on the floor and a facing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrajectoryGoal {
    /// Desired world velocity, per second (y is ignored).
    pub velocity: Vec3,
    /// Desired facing yaw, radians from +Z towards +X.
    pub yaw: f32,
}

/// A point of a trajectory: where the root is and which way it faces.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrajectoryPoint {
    /// World position on the floor (y is 0).
    pub position: DVec3,
    /// Facing yaw, radians from +Z towards +X.
    pub yaw: f32,
}

/// The simulated root: position, velocity and acceleration on the floor,
/// and facing with its turning rate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrajectoryState {
    /// World position (y is 0); f64, as roots are.
    pub position: DVec3,
    /// Velocity, per second (y is 0).
    pub velocity: Vec3,
    /// Acceleration, per second squared (y is 0).
    pub acceleration: Vec3,
    /// Facing yaw, radians, kept in (−π, π].
    pub yaw: f32,
    /// Turning rate, radians per second.
    pub angular_velocity: f32,
}

impl TrajectoryState {
    /// A state standing still at `position`, facing `yaw`.
    #[must_use]
    pub fn at_rest(position: DVec3, yaw: f32) -> TrajectoryState {
        TrajectoryState {
            position: DVec3::new(position.x, 0.0, position.z),
            yaw: wrap_angle(yaw),
            ..TrajectoryState::default()
        }
    }

    /// The state `t` seconds on, following `goal` throughout (closed form,
    /// exact for any `t ≥ 0`).
    #[must_use]
    pub fn after(&self, goal: &TrajectoryGoal, halflives: &Halflives, t: f32) -> TrajectoryState {
        let goal_velocity = Vec3::new(goal.velocity.x, 0.0, goal.velocity.z);
        let y = spring_damping(halflives.velocity);
        let j0 = self.velocity - goal_velocity;
        let (offset, acceleration, _) = critical_spring(j0, self.acceleration, y, t);
        let travel = goal_velocity * t + spring_travel(j0, self.acceleration, y, t);
        let (yaw, angular_velocity) = facing_spring(
            self.yaw,
            self.angular_velocity,
            goal.yaw,
            spring_damping(halflives.facing),
            t,
        );
        TrajectoryState {
            position: self.position + travel.as_dvec3(),
            velocity: goal_velocity + offset,
            acceleration,
            yaw,
            angular_velocity,
        }
    }

    /// Where the root will be `ticks[k] · tick` seconds on, following
    /// `goal`: the trajectory the query compares with the database's.
    #[must_use]
    pub fn predict<const N: usize>(
        &self,
        goal: &TrajectoryGoal,
        halflives: &Halflives,
        ticks: &[u32; N],
        tick: f32,
    ) -> [TrajectoryPoint; N] {
        ticks.map(|k| {
            let s = self.after(goal, halflives, k as f32 * tick);
            TrajectoryPoint {
                position: s.position,
                yaw: s.yaw,
            }
        })
    }
}

/// The distance a critically damped spring's value covers in `t` seconds,
/// `∫₀ᵗ e^{−ys}(x₀ + j s) ds` with `j = v₀ + y x₀`:
/// `(x₀ + j/y)/y − e^{−yt}(x₀ + j/y + j t)/y`.
#[must_use]
pub fn spring_travel(x0: Vec3, v0: Vec3, y: f32, t: f32) -> Vec3 {
    let j = v0 + y * x0;
    let e = (-y * t).exp();
    let settled = x0 + j / y;
    (settled - e * (settled + j * t)) / y
}

/// A yaw `ψ` turning at `ω` towards `goal` on a critically damped spring
/// of damping `y`, `t` seconds on: the new yaw (wrapped) and turning rate.
/// The offset is taken the short way round.
#[must_use]
pub fn facing_spring(yaw: f32, angular_velocity: f32, goal: f32, y: f32, t: f32) -> (f32, f32) {
    let delta = wrap_angle(yaw - goal);
    let (x, v, _) = critical_spring(Vec3::X * delta, Vec3::X * angular_velocity, y, t);
    (wrap_angle(goal + x.x), v.x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn moving() -> TrajectoryState {
        TrajectoryState {
            position: DVec3::new(1.0, 0.0, -2.0),
            velocity: Vec3::new(0.5, 0.0, 1.0),
            acceleration: Vec3::new(-0.3, 0.0, 0.2),
            yaw: 3.0,
            angular_velocity: 0.4,
        }
    }

    const GOAL: TrajectoryGoal = TrajectoryGoal {
        velocity: Vec3::new(-2.0, 0.0, 0.5),
        yaw: -2.9,
    };

    #[test]
    fn two_steps_make_one() {
        let h = Halflives::default();
        let a = moving().after(&GOAL, &h, 0.2).after(&GOAL, &h, 0.3);
        let b = moving().after(&GOAL, &h, 0.5);
        assert!(a.position.abs_diff_eq(b.position, 1e-5));
        assert!(a.velocity.abs_diff_eq(b.velocity, 1e-5));
        assert!(a.acceleration.abs_diff_eq(b.acceleration, 1e-4));
        assert!(
            (a.yaw - b.yaw).abs() < 1e-5 && (a.angular_velocity - b.angular_velocity).abs() < 1e-4
        );
        assert_eq!(moving().after(&GOAL, &h, 0.0).position, moving().position);
    }

    #[test]
    fn position_integrates_velocity_and_velocity_reaches_the_goal() {
        let h = Halflives::default();
        let s = moving();
        let dt = 1e-3;
        for t in [0.05f32, 0.3, 1.0] {
            let (a, b) = (s.after(&GOAL, &h, t - dt), s.after(&GOAL, &h, t + dt));
            let rate = ((b.position - a.position) / (2.0 * f64::from(dt))).as_vec3();
            let mid = s.after(&GOAL, &h, t).velocity;
            assert!(rate.abs_diff_eq(mid, 2e-3), "{t}: {rate} {mid}");
            let accel = (b.velocity - a.velocity) / (2.0 * dt);
            assert!(accel.abs_diff_eq(s.after(&GOAL, &h, t).acceleration, 2e-2));
        }
        let late = s.after(&GOAL, &h, 5.0);
        assert!(
            late.velocity.abs_diff_eq(GOAL.velocity, 1e-4),
            "{}",
            late.velocity
        );
        assert!((late.yaw - GOAL.yaw).abs() < 1e-4);
    }

    #[test]
    fn from_rest_the_velocity_approaches_without_overshoot() {
        let h = Halflives::default();
        let s = TrajectoryState::at_rest(DVec3::ZERO, 0.0);
        let goal = TrajectoryGoal {
            velocity: Vec3::new(0.0, 0.0, 3.0),
            yaw: 1.0,
        };
        let mut last = 0.0;
        let mut last_yaw = 0.0;
        for k in 1..200 {
            let t = k as f32 / 60.0;
            let now = s.after(&goal, &h, t);
            assert!(
                now.velocity.z >= last && now.velocity.z <= 3.0,
                "{t}: {}",
                now.velocity.z
            );
            assert!(now.yaw >= last_yaw && now.yaw <= 1.0, "{t}: {}", now.yaw);
            last = now.velocity.z;
            last_yaw = now.yaw;
        }
    }

    #[test]
    fn the_facing_turns_the_short_way_across_pi() {
        // From 3.0 rad to −2.9 rad is 0.38 rad the positive way round.
        let h = Halflives::default();
        let s = TrajectoryState {
            angular_velocity: 0.0,
            ..moving()
        };
        let soon = s.after(&GOAL, &h, 0.05);
        assert!(soon.angular_velocity > 0.0, "{}", soon.angular_velocity);
        let points = s.predict(&GOAL, &h, &[20, 40, 60], 1.0 / 60.0);
        assert_eq!(
            points[2].position,
            s.after(&GOAL, &h, 60.0 * (1.0 / 60.0)).position
        );
        assert!(points.iter().all(|p| p.yaw.abs() > 2.85), "{points:?}");
    }
}
