//! Figures of a replay as a player sees it: how much the feet skate inside
//! and outside blends (against the clips' own skating), how long a
//! transition takes to answer its request, and how fast the knees bend.
//!
//! ```text
//!   Controller::tick ─▶ pose ─▶ FK ─▶ toe positions ─▶ skating per tick step
//!                               │                      (in a blend window or not)
//!                               └──▶ hip, knee, ankle ─▶ knee angle, its rate
//!                    ─▶ events ─▶ requested … started ─▶ response delay
//! ```
//!
//! Foot skating is [`crate::quality`]'s measure, `w(h)·|Δp_xz|/dt` averaged
//! over steps and feet in cm/s, on the contact joints (the toes), with `h`
//! the height over *that joint's own floor*: the lowest it goes in any of the
//! definition's clips. Beside it, *sliding* divides by the contact weight
//! instead of the steps (`Σ w·v / Σ w`, [`crate::quality::foot_sliding`]):
//! how fast a foot that is down slides, however rarely it is down. A clip
//! that stands higher than the others (games105's run is 5 cm above its
//! turning walks) is mostly in the air on the shared floors and adds little
//! to either. A tick is in a *blend window* when a transition is in
//! flight after it, or one started in it (a cut blends for no tick at all,
//! but its seam step is still a transition's step).
//!
//! The reference is the clips' own skating over their whole length, weighted
//! by the ticks the replay spent in states playing each clip. The observer
//! never changes the controller: the tick is the controller's own.

use super::controller::Controller;
use super::definition::Definition;
use super::events::{Event, EventKind};
use super::following::{FollowingFigures, FollowingRecorder};
use super::input::InputFrame;
use crate::body_parts::{BodyPart, contact_joints};
use crate::clip::Clip;
use crate::fk::clip_world_positions as world_positions;
use crate::fk::{ModelPose, local_to_model};
use crate::quality::{contact_weight, percentile};
use crate::skeleton::Skeleton;
use glam::{DVec2, DVec3};
use serde::Serialize;
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// What one replay measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayFigures {
    /// Ticks replayed: each is one step of the feet and knees.
    pub ticks: u64,
    /// Ticks inside blend windows (a transition in flight after the tick,
    /// or started in it).
    pub blend_ticks: u64,
    /// Foot skating over the whole replay, cm/s.
    pub skating: f64,
    /// Foot skating over the ticks inside blend windows, cm/s (0 if none).
    pub skating_in_blends: f64,
    /// Foot skating over the ticks outside blend windows, cm/s (0 if none).
    pub skating_outside: f64,
    /// The clips' own foot skating over their whole length, each weighted by
    /// the ticks the replay spent in states playing it, cm/s: the reference
    /// the replay's figures compare with.
    pub skating_clips: f64,
    /// Foot sliding over the whole replay, cm/s: the contact-weighted mean
    /// speed `Σ w·v / Σ w` ([`crate::quality::foot_sliding`]), which steps in
    /// the air do not dilute (0 where no foot comes near its floor).
    pub sliding: f64,
    /// Foot sliding over the ticks inside blend windows, cm/s.
    pub sliding_in_blends: f64,
    /// Foot sliding over the ticks outside blend windows, cm/s.
    pub sliding_outside: f64,
    /// The clips' own foot sliding ([`clip_sliding`]), weighted by the ticks
    /// spent in states playing each, cm/s.
    pub sliding_clips: f64,
    /// Ticks from `requested` to `started` of the transitions between
    /// different states that started.
    pub delay: DelayStats,
    /// Every response delay, ticks, in the order the transitions started.
    pub delays: Vec<u64>,
    /// Knee angles: the replay's fastest change and the clips' own.
    pub knee: KneeFigures,
    /// How the matching states followed the stick
    /// ([`crate::machine::following`]); `None` for a definition without
    /// one, and for pooled figures (medians do not pool).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub following: Option<FollowingFigures>,
}

impl ReplayFigures {
    /// The figures of several replays of one definition taken together:
    /// ticks and delays pooled, each mean weighted by the ticks it covers
    /// (exact for skating; for sliding, whose weights are not kept, an
    /// approximation), the knee extremes over all. `None` for no replays.
    #[must_use]
    pub fn pooled(all: &[ReplayFigures]) -> Option<ReplayFigures> {
        let first = all.first()?;
        let sum = |f: fn(&ReplayFigures) -> u64| all.iter().map(f).sum::<u64>();
        let mean = |value: fn(&ReplayFigures) -> f64, weight: fn(&ReplayFigures) -> u64| {
            let total = all.iter().map(|r| value(r) * weight(r) as f64).sum::<f64>();
            let weight = sum(weight);
            if weight == 0 {
                0.0
            } else {
                total / weight as f64
            }
        };
        let delays: Vec<u64> = all.iter().flat_map(|r| r.delays.iter().copied()).collect();
        let extreme = |value: fn(&ReplayFigures) -> f64, pick: fn(f64, f64) -> f64| {
            all.iter().map(value).fold(value(first), pick)
        };
        Some(ReplayFigures {
            ticks: sum(|r| r.ticks),
            blend_ticks: sum(|r| r.blend_ticks),
            skating: mean(|r| r.skating, |r| r.ticks),
            skating_in_blends: mean(|r| r.skating_in_blends, |r| r.blend_ticks),
            skating_outside: mean(|r| r.skating_outside, |r| r.ticks - r.blend_ticks),
            skating_clips: mean(|r| r.skating_clips, |r| r.ticks),
            sliding: mean(|r| r.sliding, |r| r.ticks),
            sliding_in_blends: mean(|r| r.sliding_in_blends, |r| r.blend_ticks),
            sliding_outside: mean(|r| r.sliding_outside, |r| r.ticks - r.blend_ticks),
            sliding_clips: mean(|r| r.sliding_clips, |r| r.ticks),
            delay: DelayStats::of(&delays),
            delays,
            knee: KneeFigures {
                max_rate: extreme(|r| r.knee.max_rate, f64::max),
                clips_max_rate: extreme(|r| r.knee.clips_max_rate, f64::max),
                min_from_straight: extreme(|r| r.knee.min_from_straight, f64::min),
                clips_min_from_straight: extreme(|r| r.knee.clips_min_from_straight, f64::min),
            },
            following: None,
        })
    }
}

/// Statistics of response delays, in ticks.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct DelayStats {
    /// How many delays.
    pub count: usize,
    /// The median (nearest rank), ticks.
    pub median: f64,
    /// The 95th percentile (nearest rank), ticks.
    pub p95: f64,
    /// The largest, ticks.
    pub max: f64,
}

impl DelayStats {
    /// The statistics of some delays (all zero for none).
    #[must_use]
    pub fn of(delays: &[u64]) -> DelayStats {
        let values: Vec<f64> = delays.iter().map(|&d| d as f64).collect();
        DelayStats {
            count: values.len(),
            median: percentile(values.clone(), 0.5),
            p95: percentile(values.clone(), 0.95),
            max: values.iter().copied().fold(0.0, f64::max),
        }
    }
}

/// Knee figures, in degrees. The knee angle is the inner angle between
/// thigh and shank: 180° for a straight leg.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KneeFigures {
    /// The largest change of a knee angle from one tick to the next in the
    /// replay, degrees per tick.
    pub max_rate: f64,
    /// The largest change of a knee angle from one frame to the next in any
    /// of the definition's clips (one frame per tick), degrees per tick.
    pub clips_max_rate: f64,
    /// The smallest distance from full extension (180° − angle) in the
    /// replay, degrees.
    pub min_from_straight: f64,
    /// The same in the clips' own frames, degrees.
    pub clips_min_from_straight: f64,
}

/// One leg's joints: the toe (a contact joint) and its ancestors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Leg {
    /// The hip (the knee's parent).
    pub hip: usize,
    /// The knee (the ankle's parent).
    pub knee: usize,
    /// The ankle (the toe's parent).
    pub ankle: usize,
    /// The toe.
    pub toe: usize,
}

/// The legs of a skeleton: toe → ankle → knee → hip up from each toe joint
/// ([`BodyPart::LeftToe`], [`BodyPart::RightToe`]) that has three
/// ancestors. A rig without toe joints has none.
#[must_use]
pub fn legs(skeleton: &Skeleton) -> Vec<Leg> {
    [BodyPart::LeftToe, BodyPart::RightToe]
        .into_iter()
        .filter_map(|part| {
            let toe = part.find(skeleton)?;
            let ankle = skeleton.parents[toe]?;
            let knee = skeleton.parents[ankle]?;
            let hip = skeleton.parents[knee]?;
            Some(Leg {
                hip,
                knee,
                ankle,
                toe,
            })
        })
        .collect()
}

/// The inner angle at the knee between the thigh (to the hip) and the shank
/// (to the ankle), radians: π for a straight leg.
#[must_use]
pub fn knee_angle(hip: DVec3, knee: DVec3, ankle: DVec3) -> f64 {
    let (thigh, shank) = (hip - knee, ankle - knee);
    thigh.cross(shank).length().atan2(thigh.dot(shank))
}

/// The skating of one contact joint over one step from `from` to `to`
/// taking `dt` seconds, cm/s: `w(h)·|Δp_xz|/dt` with `h` the step's mean
/// height over `floor` ([`contact_weight`]).
#[must_use]
pub fn skating_step(from: DVec3, to: DVec3, floor: f64, dt: f64) -> f64 {
    let (weight, speed) = contact_step(from, to, floor, dt);
    weight * speed
}

/// One step's contact weight `w(h)` and horizontal speed in cm/s.
fn contact_step(from: DVec3, to: DVec3, floor: f64, dt: f64) -> (f64, f64) {
    let h = 0.5 * (from.y + to.y) - floor;
    let speed = DVec2::new(to.x - from.x, to.z - from.z).length() / dt;
    (contact_weight(h), 100.0 * speed)
}

/// Every clip's world joint positions, frame-major, with its joint count.
fn clip_positions(clips: &[&Clip]) -> Vec<(usize, Vec<DVec3>)> {
    clips
        .iter()
        .map(|c| (c.joint_count(), world_positions(c)))
        .collect()
}

/// The lowest each of `joints` goes over every frame of some clips (world
/// y): each joint's own floor.
#[must_use]
pub fn joint_floors(clips: &[&Clip], joints: &[usize]) -> Vec<f64> {
    floors_of(&clip_positions(clips), joints)
}

fn floors_of(positions: &[(usize, Vec<DVec3>)], joints: &[usize]) -> Vec<f64> {
    joints
        .iter()
        .map(|&j| {
            positions
                .iter()
                .flat_map(|(n, p)| p.iter().skip(j).step_by(*n))
                .fold(f64::INFINITY, |low, p| low.min(p.y))
        })
        .collect()
}

/// A clip's own foot skating over its whole length, cm/s: the mean over its
/// frame steps and `joints` of [`skating_step`], each joint on its floor
/// (from [`joint_floors`]). A looping clip plays as a cycle of `n − 1` steps
/// whose last frame is the next cycle's first, so its `n − 1` steps are all
/// real and the wrap from the last frame back to frame 0 is none.
#[must_use]
pub fn clip_skating(clip: &Clip, joints: &[usize], floors: &[f64]) -> f64 {
    clip_steps(clip, joints, floors).skating()
}

/// A clip's own foot sliding over its whole length, cm/s: like
/// [`clip_skating`] but divided by the contact weight rather than the steps
/// (`Σ w·v / Σ w`, as [`crate::quality::foot_sliding`]), so that steps in
/// the air do not dilute it.
#[must_use]
pub fn clip_sliding(clip: &Clip, joints: &[usize], floors: &[f64]) -> f64 {
    clip_steps(clip, joints, floors).sliding()
}

fn clip_steps(clip: &Clip, joints: &[usize], floors: &[f64]) -> Steps {
    let p = world_positions(clip);
    steps_of(clip.joint_count(), &p, clip.frame_time(), joints, floors)
}

fn steps_of(n: usize, p: &[DVec3], dt: f64, joints: &[usize], floors: &[f64]) -> Steps {
    let frames = p.len() / n.max(1);
    let mut steps = Steps::default();
    for f in 1..frames {
        for (&j, &floor) in joints.iter().zip(floors) {
            steps.add(contact_step(p[(f - 1) * n + j], p[f * n + j], floor, dt));
        }
    }
    steps
}

/// The largest change of a knee angle from one frame to the next, and the
/// smallest distance from full extension, over a clip's frames, radians.
#[must_use]
pub fn clip_knee_extremes(clip: &Clip, legs: &[Leg]) -> (f64, f64) {
    knee_extremes_of(clip.joint_count(), &world_positions(clip), legs)
}

fn knee_extremes_of(n: usize, p: &[DVec3], legs: &[Leg]) -> (f64, f64) {
    let angle = |f: usize, leg: &Leg| {
        let at = |j: usize| p[f * n + j];
        knee_angle(at(leg.hip), at(leg.knee), at(leg.ankle))
    };
    let (mut rate, mut straight) = (0.0f64, f64::INFINITY);
    for f in 0..p.len() / n.max(1) {
        for leg in legs {
            let a = angle(f, leg);
            straight = straight.min(PI - a);
            if f > 0 {
                rate = rate.max((a - angle(f - 1, leg)).abs());
            }
        }
    }
    (rate, straight)
}

/// Foot steps summed: `Σ w·v`, `Σ w` and the number of steps.
#[derive(Debug, Clone, Copy, Default)]
struct Steps {
    weighted: f64,
    weight: f64,
    count: usize,
}

impl Steps {
    fn add(&mut self, (weight, speed): (f64, f64)) {
        self.weighted += weight * speed;
        self.weight += weight;
        self.count += 1;
    }

    fn join(self, other: Steps) -> Steps {
        Steps {
            weighted: self.weighted + other.weighted,
            weight: self.weight + other.weight,
            count: self.count + other.count,
        }
    }

    /// Skating: `Σ w·v / steps`, cm/s.
    fn skating(self) -> f64 {
        ratio(self.weighted, self.count as f64)
    }

    /// Sliding: `Σ w·v / Σ w`, cm/s.
    fn sliding(self) -> f64 {
        ratio(self.weighted, self.weight)
    }
}

/// `a / b`, or 0 where `b` is 0.
fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 { a / b } else { 0.0 }
}

/// What the definition's clips themselves show: the reference side of the
/// figures.
#[derive(Debug, Clone, PartialEq)]
pub struct ClipReference {
    /// Each contact joint's floor (in [`contact_joints`] order), world y.
    pub floors: Vec<f64>,
    /// Each clip's own foot skating, cm/s ([`clip_skating`]).
    pub skating: Vec<f64>,
    /// Each clip's own foot sliding, cm/s ([`clip_sliding`]).
    pub sliding: Vec<f64>,
    /// The largest knee angle change per frame over every clip, radians.
    pub knee_rate: f64,
    /// The smallest distance from full extension over every clip, radians.
    pub knee_from_straight: f64,
}

impl ClipReference {
    /// Measures every clip of a definition.
    #[must_use]
    pub fn new(def: &Definition) -> ClipReference {
        let clips: Vec<&Clip> = def.clips.iter().map(|c| &c.clip).collect();
        let positions = clip_positions(&clips);
        let feet = contact_joints(&def.skeleton);
        let legs = legs(&def.skeleton);
        let floors = floors_of(&positions, &feet);
        let steps: Vec<Steps> = positions
            .iter()
            .zip(&clips)
            .map(|((n, p), c)| steps_of(*n, p, c.frame_time(), &feet, &floors))
            .collect();
        let (knee_rate, knee_from_straight) = positions
            .iter()
            .map(|(n, p)| knee_extremes_of(*n, p, &legs))
            .fold((0.0f64, f64::INFINITY), |(r, s), (a, b)| {
                (r.max(a), s.min(b))
            });
        ClipReference {
            floors,
            skating: steps.iter().map(|s| s.skating()).collect(),
            sliding: steps.iter().map(|s| s.sliding()).collect(),
            knee_rate,
            knee_from_straight,
        }
    }
}

/// Pairs `requested` with `started` events and keeps the delays of the
/// transitions between different states. A request is keyed by transition
/// and source state; `cancelled` drops it, and a later request of the same
/// key replaces it. Events of other kinds are ignored.
#[derive(Debug, Clone, Default)]
pub struct DelayTracker {
    requested: BTreeMap<(usize, usize), u64>,
    delays: Vec<u64>,
}

impl DelayTracker {
    /// Takes one event, in order.
    pub fn observe(&mut self, event: &Event) {
        let key = (event.transition, event.from);
        match event.kind {
            EventKind::Requested => {
                self.requested.insert(key, event.tick);
            }
            EventKind::Started => {
                let asked = self.requested.remove(&key);
                if let Some(tick) = asked.filter(|_| event.from != event.to) {
                    self.delays.push(event.tick.saturating_sub(tick));
                }
            }
            EventKind::Cancelled => {
                self.requested.remove(&key);
            }
            _ => {}
        }
    }

    /// The delays so far, ticks, in the order the transitions started.
    #[must_use]
    pub fn delays(&self) -> &[u64] {
        &self.delays
    }
}

/// The response delays of a whole event log, ticks ([`DelayTracker`]).
#[must_use]
pub fn response_delays(events: &[Event]) -> Vec<u64> {
    let mut tracker = DelayTracker::default();
    events.iter().for_each(|e| tracker.observe(e));
    tracker.delays
}

/// Watches a controller tick by tick and gathers [`ReplayFigures`]. Call
/// [`FigureRecorder::observe`] after every tick, before the event log is
/// cleared.
#[derive(Debug, Clone)]
pub struct FigureRecorder {
    reference: ClipReference,
    dt: f64,
    feet: Vec<usize>,
    legs: Vec<Leg>,
    model: ModelPose,
    /// The contact joints' world positions at the last pose.
    last_feet: Vec<DVec3>,
    /// The knee angles at the last pose, radians.
    last_knees: Vec<f64>,
    /// Skating per foot step: inside blend windows, outside.
    inside: Steps,
    outside: Steps,
    blend_ticks: u64,
    /// Ticks spent in states playing each clip.
    clip_ticks: Vec<u64>,
    delays: DelayTracker,
    knee_rate: f64,
    knee_from_straight: f64,
    /// Trajectory following, for a definition with a matching state.
    following: Option<FollowingRecorder>,
}

impl FigureRecorder {
    /// Starts recording from the controller's current pose.
    #[must_use]
    pub fn new(controller: &Controller) -> FigureRecorder {
        let def = controller.definition();
        let skeleton = controller.skeleton();
        let mut recorder = FigureRecorder {
            reference: ClipReference::new(def),
            dt: def.dt(),
            feet: contact_joints(skeleton),
            legs: legs(skeleton),
            model: ModelPose::new(skeleton.len()),
            last_feet: Vec::new(),
            last_knees: Vec::new(),
            inside: Steps::default(),
            outside: Steps::default(),
            blend_ticks: 0,
            clip_ticks: vec![0; def.clips.len()],
            delays: DelayTracker::default(),
            knee_rate: 0.0,
            knee_from_straight: f64::INFINITY,
            following: def
                .states
                .iter()
                .any(|s| s.matching.is_some())
                .then(|| FollowingRecorder::new(controller)),
        };
        recorder.read_pose(controller);
        recorder
    }

    /// The contact joints and knee angles of the controller's pose, into
    /// `last_feet` and `last_knees`; returns the previous ones.
    fn read_pose(&mut self, controller: &Controller) -> (Vec<DVec3>, Vec<f64>) {
        local_to_model(controller.skeleton(), controller.pose(), &mut self.model);
        let model = &self.model;
        let feet = self.feet.iter().map(|&j| model.world_position(j)).collect();
        let knees = self
            .legs
            .iter()
            .map(|l| {
                let at = |j: usize| model.world_position(j);
                knee_angle(at(l.hip), at(l.knee), at(l.ankle))
            })
            .collect();
        (
            std::mem::replace(&mut self.last_feet, feet),
            std::mem::replace(&mut self.last_knees, knees),
        )
    }

    /// Takes the tick the controller has just run: its pose, its state, its
    /// events of that tick and whether a blend is on screen.
    pub fn observe(&mut self, controller: &Controller) {
        let tick = controller.ticks().saturating_sub(1);
        let mut started = false;
        for event in controller.events().iter().filter(|e| e.tick == tick) {
            started |= event.kind == EventKind::Started;
            self.delays.observe(event);
        }
        let blending = started || controller.transition_in_flight().is_some();
        if let Some(following) = &mut self.following {
            following.observe(controller);
        }
        let def = controller.definition();
        // A matching state counts the database clip it shows.
        let state = &def.states[controller.state()];
        let clip = match state.matching {
            Some(_) => controller.playing_clip(),
            None => state.clip,
        };
        self.clip_ticks[clip] += 1;
        let (feet_before, knees_before) = self.read_pose(controller);
        let sum = if blending {
            self.blend_ticks += 1;
            &mut self.inside
        } else {
            &mut self.outside
        };
        let steps = feet_before.iter().zip(&self.last_feet);
        for ((a, b), floor) in steps.zip(&self.reference.floors) {
            sum.add(contact_step(*a, *b, *floor, self.dt));
        }
        for (a, b) in knees_before.iter().zip(&self.last_knees) {
            self.knee_rate = self.knee_rate.max((b - a).abs());
            self.knee_from_straight = self.knee_from_straight.min(PI - b);
        }
    }

    /// The figures of the ticks observed so far.
    #[must_use]
    pub fn figures(&self) -> ReplayFigures {
        let ticks: u64 = self.clip_ticks.iter().sum();
        let by_ticks = |per_clip: &[f64]| {
            let weighted = self.clip_ticks.iter().zip(per_clip);
            ratio(weighted.map(|(&t, s)| t as f64 * s).sum(), ticks as f64)
        };
        let whole = self.inside.join(self.outside);
        ReplayFigures {
            ticks,
            blend_ticks: self.blend_ticks,
            skating: whole.skating(),
            skating_in_blends: self.inside.skating(),
            skating_outside: self.outside.skating(),
            skating_clips: by_ticks(&self.reference.skating),
            sliding: whole.sliding(),
            sliding_in_blends: self.inside.sliding(),
            sliding_outside: self.outside.sliding(),
            sliding_clips: by_ticks(&self.reference.sliding),
            delay: DelayStats::of(self.delays.delays()),
            delays: self.delays.delays().to_vec(),
            knee: KneeFigures {
                max_rate: self.knee_rate.to_degrees(),
                clips_max_rate: self.reference.knee_rate.to_degrees(),
                min_from_straight: finite_or_zero(self.knee_from_straight).to_degrees(),
                clips_min_from_straight: finite_or_zero(self.reference.knee_from_straight)
                    .to_degrees(),
            },
            following: self.following.as_ref().map(FollowingRecorder::figures),
        }
    }
}

/// A minimum over nothing (∞) as 0.
fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() { x } else { 0.0 }
}

/// Runs `controller` over `inputs`, one tick per input, clearing its event
/// log after each, and returns the figures of the replay.
pub fn measure_replay(
    controller: &mut Controller,
    inputs: impl IntoIterator<Item = InputFrame>,
) -> ReplayFigures {
    let mut recorder = FigureRecorder::new(controller);
    for input in inputs {
        controller.tick(&input);
        recorder.observe(controller);
        controller.clear_events();
    }
    recorder.figures()
}
