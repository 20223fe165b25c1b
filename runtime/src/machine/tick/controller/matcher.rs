//! The controller's half of a motion-matching state
//! ([`crate::machine::motion_matching`]): the simulated root, the search
//! countdown, the entry search's model poses, and the searches' log; and
//! the hooks the tick calls.
//!
//! ```text
//!  tick: … advance_layers ─▶ steer_matched (simulate, pull the root, clamp)
//!        … write_output, notifies, transition start
//!        ─▶ search_matched (every `interval` ticks, or while force_search
//!           holds): decide, and on a jump switch the layer and
//!           inertialize as a transition does
//!  start_transition into a matching state ─▶ enter_matched: reset the
//!        simulation from the character's motion, search with the pose on
//!        screen, and enter the best frame
//! ```
//!
//! All of it is allocation-free: the model poses are made with the
//! controller, and the log has [`EVENT_CAPACITY`] of room.

use super::{Controller, EVENT_CAPACITY, Pending};
use crate::fk::{ModelPose, local_to_model};
use crate::machine::condition::Context;
use crate::machine::definition::{BlendSpec, Definition};
use crate::machine::events::{Event, EventKind};
use crate::machine::layer::Layer;
use crate::machine::motion_matching::{MatchSteering, MatchingState};
use crate::machine::search::SearchWindow;
use crate::machine::stack::turn_about;
use crate::machine::steering::stick_yaw;
use crate::motion_db::{
    Decision, PoseFeatures, TRAJECTORY_SAMPLES, TrajectoryFeatures, TrajectoryGoal,
    TrajectoryPoint, TrajectoryState,
};
use crate::root_frame::{RootFrame, wrap_angle};
use glam::{DVec3, Vec2, Vec3};

/// One search of a matching state, as the timeline records it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchSearch {
    /// The tick it ran in.
    pub tick: u64,
    /// The matching state.
    pub state: usize,
    /// The clip it chose (an index into the definition's clips): the one
    /// playing when it stayed.
    pub clip: usize,
    /// The frame of that clip.
    pub frame: usize,
    /// The chosen frame's cost.
    pub cost: f32,
    /// Whether it jumped (or, on entering the state, entered there).
    pub jumped: bool,
}

/// A matching state's per-controller state.
#[derive(Debug, Clone)]
pub(crate) struct Matcher {
    /// The simulated root the stick drives.
    sim: TrajectoryState,
    /// What the stick asked for at the last tick.
    goal: TrajectoryGoal,
    /// Ticks until the next search.
    countdown: u32,
    /// The output's model pose a tick ago and now, for an entry search.
    model: [ModelPose; 2],
    /// Searches since the last clear.
    log: Vec<MatchSearch>,
}

impl Matcher {
    /// A matcher at rest at the origin, for a skeleton of `joints` joints.
    pub(crate) fn new(joints: usize) -> Matcher {
        Matcher {
            sim: TrajectoryState::at_rest(DVec3::ZERO, 0.0),
            goal: TrajectoryGoal::default(),
            countdown: 1,
            model: [ModelPose::new(joints), ModelPose::new(joints)],
            log: Vec::with_capacity(EVENT_CAPACITY),
        }
    }

    /// Restarts the simulation at `at`, moving at `velocity` and turning
    /// at `turning`, with the next search `interval` ticks on.
    fn reset(&mut self, at: &RootFrame, velocity: Vec3, turning: f32, interval: u32) {
        self.sim = TrajectoryState {
            velocity: Vec3::new(velocity.x, 0.0, velocity.z),
            angular_velocity: turning,
            ..TrajectoryState::at_rest(at.origin, at.yaw)
        };
        self.goal = TrajectoryGoal {
            velocity: self.sim.velocity,
            yaw: self.sim.yaw,
        };
        self.countdown = interval;
    }

    /// Moves the simulation rigidly with the world (a teleport).
    pub(crate) fn move_rigidly(&mut self, by: &RootFrame) {
        let moved = by.compose(&RootFrame {
            origin: self.sim.position,
            yaw: self.sim.yaw,
        });
        self.sim.position = DVec3::new(moved.origin.x, 0.0, moved.origin.z);
        self.sim.yaw = moved.yaw;
        self.sim.velocity = by.move_vector(self.sim.velocity);
        self.sim.acceleration = by.move_vector(self.sim.acceleration);
        self.goal.velocity = by.move_vector(self.goal.velocity);
        self.goal.yaw = wrap_angle(self.goal.yaw + by.yaw);
    }

    /// The simulated root now.
    pub(crate) fn simulation(&self) -> &TrajectoryState {
        &self.sim
    }

    /// What the stick asked for at the last tick.
    pub(crate) fn goal(&self) -> &TrajectoryGoal {
        &self.goal
    }

    /// The searches since the last clear.
    pub(crate) fn log(&self) -> &[MatchSearch] {
        &self.log
    }

    /// Empties the log, keeping its room.
    pub(crate) fn clear(&mut self) {
        self.log.clear();
    }

    /// Logs a search; returns false when the log is full.
    fn record(&mut self, search: MatchSearch) -> bool {
        if self.log.len() < EVENT_CAPACITY {
            self.log.push(search);
            true
        } else {
            false
        }
    }

    /// The trajectory the query compares: the simulation predicted at the
    /// database's feature ticks, seen from `frame`.
    fn trajectory(&self, m: &MatchingState, dt: f32, frame: &RootFrame) -> TrajectoryFeatures {
        let ticks = &m.database.config().trajectory_ticks;
        let points: [TrajectoryPoint; TRAJECTORY_SAMPLES] =
            self.sim.predict(&self.goal, &m.halflives, ticks, dt);
        TrajectoryFeatures::relative_to(frame, &points)
    }
}

/// What the stick asks for: its direction in the world (x along +X, y
/// along +Z) times the state's top speed, facing the stick (the facing
/// held while it is centred).
fn stick_goal(m: &MatchingState, stick: Vec2, facing: f32) -> TrajectoryGoal {
    TrajectoryGoal {
        velocity: Vec3::new(stick.x, 0.0, stick.y) * m.max_speed,
        yaw: if stick == Vec2::ZERO {
            facing
        } else {
            stick_yaw(stick)
        },
    }
}

/// The fraction of a gap that a pull of halflife `h` closes in `dt`.
fn pull(h: f32, dt: f32) -> f32 {
    1.0 - (-std::f32::consts::LN_2 * dt / h).exp()
}

/// Pulls `placement` (moved this tick from `before` by the animation)
/// toward the simulated root within [`MatchSteering`]'s bounds (turning it
/// about `pivot`, the planted foot, as the stick's steering does), then
/// clamps the simulation to within its radius of the result.
fn follow(
    s: &MatchSteering,
    sim: &mut TrajectoryState,
    before: &RootFrame,
    placement: &mut RootFrame,
    (pivot, dt): (Option<DVec3>, f32),
) {
    let step = placement.origin - before.origin;
    let own_step = DVec3::new(step.x, 0.0, step.z).length() as f32;
    let gap = sim.position - placement.origin;
    let gap = Vec3::new(gap.x as f32, 0.0, gap.z as f32);
    let moved = (gap * pull(s.position_halflife, dt)).clamp_length_max(s.speed_ratio * own_step);
    placement.origin += moved.as_dvec3();
    let turn = wrap_angle(sim.yaw - placement.yaw) * pull(s.facing_halflife, dt);
    let bound = s.turn_rate * dt;
    *placement = turn_about(placement, turn.clamp(-bound, bound), pivot).compose(placement);
    let away = sim.position - placement.origin;
    let away = DVec3::new(away.x, 0.0, away.z);
    let radius = f64::from(s.radius);
    if away.length() > radius {
        let at = placement.origin + away * (radius / away.length());
        sim.position = DVec3::new(at.x, 0.0, at.z);
    }
}

impl Controller {
    /// The matching state the controller is in, if it is in one.
    fn matching<'d>(&self, def: &'d Definition) -> Option<&'d MatchingState> {
        def.states[self.state].matching.as_deref()
    }

    /// Starts a fresh simulation for the matching state the controller
    /// starts or reloads in: at rest under the top layer.
    pub(super) fn reset_matcher(&mut self, def: &Definition) {
        if let Some(m) = self.matching(def) {
            let at = self.top().placement;
            self.matcher.reset(&at, Vec3::ZERO, 0.0, m.interval);
        }
    }

    /// In a matching state, after the layers played: the simulation follows
    /// the stick one tick, the top layer's root is pulled toward it (from
    /// where the animation moved it, `before` being where it was), and the
    /// simulation is kept near the root.
    pub(super) fn steer_matched(&mut self, def: &Definition, before: &Layer) {
        let Some(m) = self.matching(def) else { return };
        let dt = def.dt() as f32;
        let top = self.layer_count - 1;
        self.matcher.goal = stick_goal(m, self.stick, self.matcher.goal.yaw);
        let sim = self.matcher.sim.after(&self.matcher.goal, &m.halflives, dt);
        self.matcher.sim = sim;
        let placement = &mut self.layers[top].placement;
        let before = if before.clip == self.layers[top].clip {
            before.placement
        } else {
            *placement
        };
        let pivot = self.foot_locker.pivot();
        follow(
            &m.steering,
            &mut self.matcher.sim,
            &before,
            placement,
            (pivot, dt),
        );
    }

    /// In a matching state, once the tick's output is written: searches
    /// when the countdown runs out or `force_search` holds, and jumps when
    /// the best frame beats playing on by the margin.
    pub(super) fn search_matched(&mut self, def: &Definition) {
        let Some(m) = self.matching(def) else { return };
        let top = *self.top();
        let data = &def.clips[top.clip];
        // A clip that does not loop must be left before it stops: within an
        // interval of its last frame, search now and jump whatever it costs.
        let must_leave =
            !data.looping && top.time + f64::from(m.interval) >= (data.frames() - 1) as f64;
        self.matcher.countdown = self.matcher.countdown.saturating_sub(1);
        if self.matcher.countdown > 0 && !must_leave && !self.force_search(def, m) {
            return;
        }
        self.matcher.countdown = m.interval;
        let Some(current) = m.database_frame(top.clip, top.time) else {
            return;
        };
        let trajectory = self.matcher.trajectory(m, def.dt() as f32, &top.placement);
        let query = m.database.query_from_frame(current, &trajectory);
        let margin = if must_leave {
            f32::NEG_INFINITY
        } else {
            m.margin
        };
        let (frame, cost, jumped) = match m.database.decide(&query, current, margin) {
            Decision::Jump(best) => (best.frame, best.cost, true),
            Decision::Stay { cost } => (current, cost, false),
        };
        let (clip, at) = m.clip_frame(frame);
        if jumped {
            let target = Layer::new(self.state, clip, at as f64, top.placement);
            self.switch_layer(def, target, m.blend);
            // The jump's blend takes over from the transition that entered
            // the state, if it still blends: that one ends here.
            if let Some(entry) = self.in_flight.take() {
                self.push_event(Event {
                    tick: self.tick,
                    kind: EventKind::Interrupted,
                    ..entry
                });
            }
        }
        let at = if jumped {
            at
        } else {
            top.time.floor() as usize
        };
        self.log_search(MatchSearch {
            tick: self.tick,
            state: self.state,
            clip,
            frame: at,
            cost,
            jumped,
        });
    }

    /// Whether the state's `force_search` holds now.
    fn force_search(&self, def: &Definition, m: &MatchingState) -> bool {
        let Some(condition) = &m.force_search else {
            return false;
        };
        let top = self.top();
        let last = (def.clips[top.clip].frames() - 1) as f64;
        condition.holds(&Context {
            parameters: &self.parameters,
            state_time: self.state_time,
            clip_ended: top.ended,
            clip_remaining: (last - top.time) * def.dt(),
        })
    }

    fn log_search(&mut self, search: MatchSearch) {
        if !self.matcher.record(search) {
            self.dropped_events += 1;
        }
    }

    /// A transition into a matching state, requested: it leaves at the
    /// next whole frame of the source and enters wherever the database
    /// search says when it starts ([`Controller::enter_matched`]).
    pub(super) fn matched_request(&self, def: &Definition, index: usize, top: &Layer) -> Pending {
        let t = &def.transitions[index];
        let source = &def.clips[top.clip];
        let speed = f64::from(def.states[self.state].speed);
        let first = super::first_frame_shown(top.time + speed);
        let last = source.frames().saturating_sub(1).max(1);
        let frame = if source.looping {
            first as usize % last
        } else {
            (first as usize).min(last)
        };
        let event = Event {
            tick: self.tick,
            kind: EventKind::Requested,
            transition: index,
            from: self.state,
            to: t.to,
            source_clip: top.clip,
            target_clip: def.states[t.to].clip,
            source_frame: frame,
            target_frame: 0,
            matrix_cost: 0.0,
            cost: 0.0,
            blend: t.blend,
            window: SearchWindow {
                first_source: frame,
                look_ahead: 0,
                source_frames: last,
                source_looping: source.looping,
                entry: (0, 0),
                seconds_per_frame: def.dt() / speed,
                wait_penalty: 0.0,
                min_jump: 0,
            },
        };
        Pending {
            event,
            remaining: first - top.time,
        }
    }

    /// A transition into a matching state starts: the simulation starts
    /// from the character's motion over the last tick, and the database is
    /// searched with the pose on screen (its model pose now and a tick
    /// ago) and the predicted trajectory. Returns the event with the
    /// chosen clip and frame; other transitions pass through unchanged.
    pub(super) fn enter_matched(&mut self, def: &Definition, requested: Event) -> Event {
        let Some(m) = def.states[requested.to].matching.as_deref() else {
            return requested;
        };
        let dt = def.dt() as f32;
        let frame = self.top().placement;
        let moved = self.root_motion;
        let velocity = frame.vector_to_world(moved.origin.as_vec3() / dt);
        self.matcher
            .reset(&frame, velocity, moved.yaw / dt, m.interval);
        self.matcher.goal = stick_goal(m, self.stick, frame.yaw);
        let [before, now] = &mut self.matcher.model;
        local_to_model(&def.skeleton, &self.previous, before);
        local_to_model(&def.skeleton, &self.pose, now);
        let joints = m.database.joints();
        let pose = PoseFeatures::from_model_poses(joints, &frame, before, now, dt);
        let trajectory = self.matcher.trajectory(m, dt, &frame);
        let query = m.database.query(&pose, &trajectory);
        let Some(best) = m.database.search(&query) else {
            return requested;
        };
        let (clip, at) = m.clip_frame(best.frame);
        self.log_search(MatchSearch {
            tick: self.tick,
            state: requested.to,
            clip,
            frame: at,
            cost: best.cost,
            jumped: true,
        });
        Event {
            target_clip: clip,
            target_frame: at,
            cost: best.cost,
            ..requested
        }
    }

    /// The simulated root of the matching state the controller is in, the
    /// goal it follows and its halflives; `None` outside matching states.
    #[must_use]
    pub fn matched_trajectory(
        &self,
    ) -> Option<(TrajectoryState, TrajectoryGoal, crate::motion_db::Halflives)> {
        let m = self.matching(&self.def)?;
        Some((
            *self.matcher.simulation(),
            *self.matcher.goal(),
            m.halflives,
        ))
    }

    /// The stick as the last tick read it, after the dead zone.
    #[must_use]
    pub fn stick(&self) -> Vec2 {
        self.stick
    }

    /// The clip the current state shows now (the top layer's): in a
    /// matching state, the database clip playing.
    #[must_use]
    pub fn playing_clip(&self) -> usize {
        self.top().clip
    }

    /// The searches of matching states since the last
    /// [`Controller::clear_events`] (the first [`EVENT_CAPACITY`]).
    #[must_use]
    pub fn match_searches(&self) -> &[MatchSearch] {
        self.matcher.log()
    }

    /// Switches the one layer to `target` under the blend `blend` (a cut,
    /// or restarting the settler from the pose on screen), as a transition
    /// that is not a crossfade does.
    fn switch_layer(&mut self, def: &Definition, target: Layer, blend: BlendSpec) {
        match blend {
            BlendSpec::Cut => self.cut_to(def, target),
            _ => self.settle_into(def, target, blend),
        }
    }
}
