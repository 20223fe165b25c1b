//! How closely a replay follows the stick in matching states: how soon the
//! character faces a new stick direction, and how far its root lies from
//! where the simulated trajectory said it would be.
//!
//! * **Turn time.** The stick *changes direction* on a tick where its
//!   direction (both ticks off centre) differs from the last tick's by more
//!   than [`CHANGE_DEGREES`]. From there, the time until the character's
//!   facing (its root frame's yaw) is within [`FACING_DEGREES`] of the
//!   stick's direction at that tick. A change the character has not
//!   reached when the stick changes again, or leaves the matching state,
//!   counts as never reached (infinite) in the median; one cut short by
//!   letting go of the stick is not counted.
//! * **Trajectory distance.** On every tick in a matching state that it
//!   was also in [`LOOK_AHEAD`] seconds earlier, the floor distance from
//!   the root to the simulated root predicted then, that far ahead (the
//!   spring's closed form from the simulation and goal of that tick).

use super::controller::Controller;
use crate::machine::steering::stick_yaw;
use crate::motion_db::{Halflives, TrajectoryGoal, TrajectoryState};
use crate::quality::percentile;
use crate::root_frame::wrap_angle;
use glam::Vec2;
use serde::Serialize;

/// The stick turns by more than this in one tick: a change of direction.
pub const CHANGE_DEGREES: f32 = 20.0;

/// Facing within this of the stick: the turn is done.
pub const FACING_DEGREES: f32 = 15.0;

/// Seconds ahead the trajectory distance looks.
pub const LOOK_AHEAD: f64 = 0.5;

/// What a replay measured of trajectory following.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FollowingFigures {
    /// Changes of stick direction in matching states.
    pub turns: usize,
    /// Of them, those the facing never reached.
    pub turns_unreached: usize,
    /// The median turn time, seconds (infinite if most were unreached, 0
    /// with no turns).
    pub turn_median: f64,
    /// Ticks whose trajectory distance was measured.
    pub distance_ticks: usize,
    /// The median trajectory distance, metres (0 with none).
    pub distance_median: f64,
    /// The 90th percentile of the trajectory distance, metres.
    pub distance_p90: f64,
}

impl std::fmt::Display for FollowingFigures {
    /// One line, as `clipgraph replay --figures` prints it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "facing within 15° of a new stick direction: median {:.3} s over {} changes ({} never); root from the trajectory predicted 0.5 s before: median {:.3} m, p90 {:.3} m over {} ticks",
            self.turn_median,
            self.turns,
            self.turns_unreached,
            self.distance_median,
            self.distance_p90,
            self.distance_ticks,
        )
    }
}

/// One tick's simulation, kept to predict from later.
type Prediction = (TrajectoryState, TrajectoryGoal, Halflives);

/// Watches a controller tick by tick and gathers [`FollowingFigures`].
#[derive(Debug, Clone)]
pub struct FollowingRecorder {
    dt: f64,
    /// The last [`LOOK_AHEAD`] seconds of simulations, by tick modulo.
    ring: Vec<Option<Prediction>>,
    last_stick: Vec2,
    /// A turn under way: its start tick and the stick's direction.
    pending: Option<(u64, f32)>,
    turn_times: Vec<f64>,
    unreached: usize,
    distances: Vec<f64>,
}

impl FollowingRecorder {
    /// Starts recording a controller.
    #[must_use]
    pub fn new(controller: &Controller) -> FollowingRecorder {
        let dt = controller.definition().dt();
        let ahead = (LOOK_AHEAD / dt).round().max(1.0) as usize;
        FollowingRecorder {
            dt,
            ring: vec![None; ahead],
            last_stick: Vec2::ZERO,
            pending: None,
            turn_times: Vec::new(),
            unreached: 0,
            distances: Vec::new(),
        }
    }

    /// Takes the tick the controller has just run.
    pub fn observe(&mut self, controller: &Controller) {
        let tick = controller.ticks().saturating_sub(1);
        let slot = (tick as usize) % self.ring.len();
        let now = controller.matched_trajectory();
        let root = controller.root_frame().origin;
        if let (Some((sim, goal, halflives)), Some(_)) = (self.ring[slot], now) {
            let ahead = self.ring.len() as f64 * self.dt;
            let predicted = sim.after(&goal, &halflives, ahead as f32).position;
            let gap = root - predicted;
            self.distances.push(gap.x.hypot(gap.z));
        }
        self.ring[slot] = now;
        self.observe_turn(controller, tick, now.is_some());
    }

    fn observe_turn(&mut self, controller: &Controller, tick: u64, matching: bool) {
        let stick = controller.stick();
        let before = std::mem::replace(&mut self.last_stick, stick);
        if !matching {
            self.unreached += usize::from(self.pending.take().is_some());
            return;
        }
        if stick == Vec2::ZERO {
            // Cut short by letting go: not a turn the stick asked for.
            self.pending = None;
            return;
        }
        let direction = stick_yaw(stick);
        let changed = before != Vec2::ZERO
            && wrap_angle(direction - stick_yaw(before)).abs() > CHANGE_DEGREES.to_radians();
        if changed {
            self.unreached += usize::from(self.pending.is_some());
            self.pending = Some((tick, direction));
        }
        if let Some((start, _)) = self.pending {
            let facing = controller.root_frame().yaw;
            if wrap_angle(facing - direction).abs() < FACING_DEGREES.to_radians() {
                self.turn_times.push((tick - start) as f64 * self.dt);
                self.pending = None;
            }
        }
    }

    /// The figures of the ticks observed so far.
    #[must_use]
    pub fn figures(&self) -> FollowingFigures {
        let unreached = self.unreached + usize::from(self.pending.is_some());
        let mut times = self.turn_times.clone();
        times.extend(std::iter::repeat_n(f64::INFINITY, unreached));
        let distances = || self.distances.clone();
        FollowingFigures {
            turns: times.len(),
            turns_unreached: unreached,
            turn_median: percentile(times, 0.5),
            distance_ticks: self.distances.len(),
            distance_median: percentile(distances(), 0.5),
            distance_p90: percentile(distances(), 0.9),
        }
    }
}
