//! Headless replay: run a controller over a trace, hash the pose stream,
//! collect the timeline, and measure each finished transition's seam.
//!
//! ```text
//!   trace ─▶ InputFrame per tick ─▶ Controller::tick ─▶ pose ─┬─▶ hash
//!                                                           ├─▶ recent poses (ring)
//!                                   events ─▶ timeline ◀──── seam figures
//! ```
//!
//! Seam figures follow [`crate::quality`]: the blended output (before foot
//! locking, [`Controller::blended_pose`]: the seam is the blend's quality;
//! what the locks do to the legs is measured by
//! [`super::replay_figures`]) over the transition
//! (from 3 ticks before it starts to 3 after it finishes) is compared with
//! the 99th percentiles of the source and target clips. Alongside, the
//! *floor* is the same figure measured on the clips themselves over the same
//! frames (the source from its leaving frame on, the target from its entry
//! frame on): ordinary motion is not perfectly smooth either.

use super::controller::{Controller, FootEvent, MatchSearch};
use super::definition::ClipData;
use super::events::{Event, EventKind};
use super::foot_lock::FootChange;
use super::hash::PoseHash;
use super::input::InputFrame;
use super::notify::Notify;
use super::trace::{TraceError, TracePlayer};
use crate::clip::Clip;
use crate::pose::Pose;
use crate::quality::{SeamFigures, seam_figures, seam_raw, source_percentiles};
use crate::sampling::{Interp, Wrap, sample_frame};
use serde::Serialize;
use std::collections::BTreeMap;
use std::convert::Infallible;

/// Ticks of output kept for seam figures (8.5 s at 60 Hz).
const RING: usize = 512;

/// Ticks recorded on either side of a transition for its seam figures.
const MARGIN: u64 = 3;

/// What a replay records besides the hash.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReplayOptions {
    /// Keep every pose (for BVH output).
    pub keep_poses: bool,
    /// Measure seam figures of finished transitions (which keeps the
    /// timeline too).
    pub seams: bool,
    /// Keep the timeline of transition, foot and notify events. Off (and without
    /// seams), a replay of any length runs in flat memory.
    pub timeline: bool,
}

impl Default for ReplayOptions {
    /// The timeline only: no poses kept, no seams measured.
    fn default() -> ReplayOptions {
        ReplayOptions {
            keep_poses: false,
            seams: false,
            timeline: true,
        }
    }
}

/// One line of the JSON timeline.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimelineEntry {
    /// The tick it happened in.
    pub tick: u64,
    /// `requested`, `started`, `finished` or `interrupted`.
    pub event: &'static str,
    /// The source state.
    pub from: String,
    /// The target state.
    pub to: String,
    /// The source frame.
    pub source_frame: usize,
    /// The target frame.
    pub target_frame: usize,
    /// Matrix cost plus wait penalty.
    pub cost: f32,
    /// The matrix cost alone.
    pub matrix_cost: f32,
    /// `cut`, `crossfade` or `inertialize`.
    pub blend: &'static str,
    /// On finished (and interrupted) transitions: the output's seam figures, relative to the
    /// clips' 99th percentiles.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seam: Option<SeamFigures>,
    /// On finished transitions: the same figures of the clips themselves over
    /// the same frames.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor: Option<SeamFigures>,
    /// The raw event.
    #[serde(skip)]
    pub raw: Event,
}

/// One foot lock or release in the JSON timeline:
/// `{"tick", "event": "foot_lock" | "foot_unlock", "foot"}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FootEntry {
    /// The tick it happened in.
    pub tick: u64,
    /// `foot_lock` or `foot_unlock`.
    pub event: &'static str,
    /// The foot's contact joint.
    pub foot: String,
}

/// One marker fired, in the JSON timeline:
/// `{"tick", "event": "notify", "name", "state", "clip", "frame"}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NotifyEntry {
    /// The tick it fired in.
    pub tick: u64,
    /// Always `notify`.
    pub event: &'static str,
    /// The marker's name (`footstep_left`, or one the states file wrote).
    pub name: String,
    /// The state whose clip passed it.
    pub state: String,
    /// The clip.
    pub clip: String,
    /// The marker's frame in the clip.
    pub frame: usize,
}

/// One search of a matching state, in the JSON timeline:
/// `{"tick", "event": "match", "state", "clip", "frame", "cost", "jumped"}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MatchEntry {
    /// The tick it ran in.
    pub tick: u64,
    /// Always `match`.
    pub event: &'static str,
    /// The matching state.
    pub state: String,
    /// The clip chosen (the one playing on, when it stayed).
    pub clip: String,
    /// The frame of that clip.
    pub frame: usize,
    /// The chosen frame's cost.
    pub cost: f32,
    /// Whether the layer jumped there (or entered the state there).
    pub jumped: bool,
}

/// What a replay produced.
#[derive(Debug, Clone)]
pub struct ReplayOutput {
    /// The hash of every pose, in order.
    pub hash: PoseHash,
    /// Every transition event, in order.
    pub timeline: Vec<TimelineEntry>,
    /// Every foot lock and release, in order.
    pub foot_timeline: Vec<FootEntry>,
    /// Every marker fired (footsteps and written events), in order.
    pub notify_timeline: Vec<NotifyEntry>,
    /// Every search of a matching state, in order.
    pub match_timeline: Vec<MatchEntry>,
    /// Every pose, if asked for.
    pub poses: Vec<Pose>,
}

impl ReplayOutput {
    /// The timeline as JSON: transition, foot and notify events in one
    /// list, in tick order (within a tick, transitions, then feet, then
    /// notifies, then matching searches).
    #[must_use]
    pub fn timeline_json(&self) -> serde_json::Value {
        let mut entries: Vec<(u64, serde_json::Value)> = self
            .timeline
            .iter()
            .map(|e| (e.tick, serde_json::to_value(e).expect("plain data")))
            .chain(
                self.foot_timeline
                    .iter()
                    .map(|e| (e.tick, serde_json::to_value(e).expect("plain data"))),
            )
            .chain(
                self.notify_timeline
                    .iter()
                    .map(|e| (e.tick, serde_json::to_value(e).expect("plain data"))),
            )
            .chain(
                self.match_timeline
                    .iter()
                    .map(|e| (e.tick, serde_json::to_value(e).expect("plain data"))),
            )
            .collect();
        entries.sort_by_key(|(tick, _)| *tick);
        serde_json::Value::Array(entries.into_iter().map(|(_, v)| v).collect())
    }
}

/// A finished transition waiting for its trailing ticks.
#[derive(Debug, Clone, Copy)]
struct SeamJob {
    entry: usize,
    started: u64,
    finished: u64,
    /// Ticks measured after `finished`.
    trailing: u64,
}

/// Runs `controller` over `inputs`, one tick per input. The game's
/// parameters keep the values they have; to replay a trace that sets them,
/// use [`replay_trace`].
pub fn replay(
    controller: &mut Controller,
    inputs: impl IntoIterator<Item = InputFrame>,
    options: ReplayOptions,
) -> ReplayOutput {
    let mut inputs = inputs.into_iter();
    match replay_with(controller, |_| Ok::<_, Infallible>(inputs.next()), options) {
        Ok(out) => out,
        Err(never) => match never {},
    }
}

/// Runs `controller` over a trace's player ([`crate::machine::Trace::player_for`]),
/// one tick per input, setting the trace's parameters and firing its
/// triggers before the ticks they belong to. Fails only if the player was
/// made for another definition.
pub fn replay_trace(
    controller: &mut Controller,
    mut player: TracePlayer,
    options: ReplayOptions,
) -> Result<ReplayOutput, TraceError> {
    replay_with(controller, |c| player.next_tick(c), options)
}

/// The replay loop under [`replay`] and [`replay_trace`]: `next` gives each
/// tick's input (having set whatever parameters it sets on the controller)
/// until it gives `None`, and its first error ends the replay. With game
/// parameters in the definition, their values after each tick go into the
/// hash too.
pub fn replay_with<E>(
    controller: &mut Controller,
    mut next: impl FnMut(&mut Controller) -> Result<Option<InputFrame>, E>,
    options: ReplayOptions,
) -> Result<ReplayOutput, E> {
    let joints = controller.skeleton().len();
    let game: Vec<usize> = (controller.definition().parameters.iter().enumerate())
        .filter(|(_, p)| p.source.is_game())
        .map(|(i, _)| i)
        .collect();
    let mut hash = PoseHash::new();
    let keep_timeline = options.timeline || options.seams;
    let mut timeline = Vec::new();
    let mut foot_timeline = Vec::new();
    let mut notify_timeline = Vec::new();
    let mut match_timeline = Vec::new();
    let mut poses = Vec::new();
    let mut ring: Vec<Pose> = if options.seams {
        vec![Pose::identity(joints); RING]
    } else {
        Vec::new()
    };
    // Only one transition blends at a time: a finished one started last.
    let mut last_started = 0;
    let mut jobs: Vec<SeamJob> = Vec::new();
    let mut references: BTreeMap<(usize, usize), SeamFigures> = BTreeMap::new();
    while let Some(input) = next(controller)? {
        let tick = controller.ticks();
        controller.tick(&input);
        let pose = controller.pose();
        hash.add(pose);
        let values = controller.parameters();
        hash.add_values(game.iter().map(|&i| values[i]));
        if options.keep_poses {
            poses.push(pose.clone());
        }
        if options.seams {
            let blended = controller.blended_pose();
            ring[(tick as usize) % RING].copy_from(blended);
        }
        for event in controller.events().iter().filter(|_| keep_timeline) {
            let entry = entry(controller, event);
            match event.kind {
                EventKind::Started => last_started = event.tick,
                EventKind::Finished if options.seams => jobs.push(SeamJob {
                    entry: timeline.len(),
                    started: last_started,
                    finished: event.tick,
                    trailing: MARGIN,
                }),
                // An interrupted blend is measured up to the tick before the
                // next one starts, so that none of the next one counts.
                EventKind::Interrupted if options.seams && event.tick > last_started => {
                    jobs.push(SeamJob {
                        entry: timeline.len(),
                        started: last_started,
                        finished: event.tick - 1,
                        trailing: 0,
                    });
                }
                _ => {}
            }
            timeline.push(entry);
        }
        if keep_timeline {
            foot_timeline.extend(
                controller
                    .foot_events()
                    .iter()
                    .map(|e| foot_entry(controller, e)),
            );
            notify_timeline.extend(
                controller
                    .notifies()
                    .iter()
                    .map(|n| notify_entry(controller, n)),
            );
            match_timeline.extend(
                controller
                    .match_searches()
                    .iter()
                    .map(|m| match_entry(controller, m)),
            );
        }
        controller.clear_events();
        let done = tick;
        jobs.retain(|job| {
            if job.finished + job.trailing > done {
                return true;
            }
            measure(
                controller,
                &ring,
                done,
                *job,
                &mut timeline,
                &mut references,
            );
            false
        });
    }
    let done = controller.ticks().saturating_sub(1);
    for job in jobs {
        measure(controller, &ring, done, job, &mut timeline, &mut references);
    }
    Ok(ReplayOutput {
        hash,
        timeline,
        foot_timeline,
        notify_timeline,
        match_timeline,
        poses,
    })
}

/// A timeline entry for a matching state's search.
fn match_entry(controller: &Controller, m: &MatchSearch) -> MatchEntry {
    let def = controller.definition();
    MatchEntry {
        tick: m.tick,
        event: "match",
        state: def.states[m.state].name.clone(),
        clip: def.clips[m.clip].name.clone(),
        frame: m.frame,
        cost: m.cost,
        jumped: m.jumped,
    }
}

/// A timeline entry for a marker fired.
fn notify_entry(controller: &Controller, n: &Notify) -> NotifyEntry {
    let def = controller.definition();
    NotifyEntry {
        tick: n.tick,
        event: "notify",
        name: n.name(def).to_string(),
        state: def.states[n.state].name.clone(),
        clip: def.clips[n.clip].name.clone(),
        frame: n.frame,
    }
}

/// A timeline entry for a foot lock or release.
fn foot_entry(controller: &Controller, e: &FootEvent) -> FootEntry {
    let feet = &controller
        .definition()
        .foot_locking
        .as_ref()
        .expect("foot events come only with foot locking")
        .feet;
    FootEntry {
        tick: e.tick,
        event: match e.change {
            FootChange::Locked => "foot_lock",
            FootChange::Unlocked => "foot_unlock",
        },
        foot: feet[e.foot].name.clone(),
    }
}

/// A timeline entry for an event.
fn entry(controller: &Controller, e: &Event) -> TimelineEntry {
    let def = controller.definition();
    TimelineEntry {
        tick: e.tick,
        event: e.kind.name(),
        from: def.states[e.from].name.clone(),
        to: def.states[e.to].name.clone(),
        source_frame: e.source_frame,
        target_frame: e.target_frame,
        cost: e.cost,
        matrix_cost: e.matrix_cost,
        blend: e.blend.name(),
        seam: None,
        floor: None,
        raw: *e,
    }
}

/// Frames `from..=to` of a clip as it plays: a looping clip wraps (its root
/// carried on by whole cycles), one that does not loop holds its ends.
fn clip_window(data: &ClipData, from: isize, to: isize) -> Clip {
    let wrap = if data.looping {
        Wrap::Loop
    } else {
        Wrap::Clamp
    };
    let mut pose = Pose::identity(data.clip.joint_count());
    let poses: Vec<Pose> = (from..=to)
        .map(|f| {
            sample_frame(&data.clip, f, 0.0, Interp::Slerp, wrap, &mut pose);
            pose.clone()
        })
        .collect();
    Clip::from_poses(data.clip.skeleton().clone(), data.clip.frame_time(), &poses)
        .expect("poses of the clip's own skeleton")
}

/// Fills in the seam figures of a finished transition from the recent
/// output, if it is all still in the ring.
fn measure(
    controller: &Controller,
    ring: &[Pose],
    last_tick: u64,
    job: SeamJob,
    timeline: &mut [TimelineEntry],
    references: &mut BTreeMap<(usize, usize), SeamFigures>,
) {
    let first = job.started.saturating_sub(MARGIN);
    let last = (job.finished + job.trailing).min(last_tick);
    if last_tick - first >= RING as u64 || last <= first {
        return;
    }
    let def = controller.definition();
    let raw = timeline[job.entry].raw;
    let (source, target) = (
        &def.clips[raw.source_clip].clip,
        &def.clips[raw.target_clip].clip,
    );
    let reference = *references
        .entry((raw.source_clip, raw.target_clip))
        .or_insert_with(|| source_percentiles(&[source, target]));
    let window: Vec<Pose> = (first..=last)
        .map(|t| ring[(t as usize) % RING].clone())
        .collect();
    let Ok(output) = Clip::from_poses(controller.skeleton().clone(), def.dt(), &window) else {
        return;
    };
    let span = [
        (job.started - first) as usize,
        (job.finished - first) as usize,
    ];
    let seam = if job.trailing == 0 {
        // No ticks after: measure only the stencils inside the window.
        seam_raw(&output, span[0].saturating_sub(2), span[1]).relative_to(&reference)
    } else {
        seam_figures(&output, span, &reference)
    };
    let length = job.finished - job.started;
    let before = job.started - first;
    let on = |data: &ClipData, frame: usize| {
        let from = frame as isize - before as isize - 2;
        let to = (frame + (length + job.trailing) as usize + 2) as isize;
        let window = clip_window(data, from, to);
        seam_raw(&window, 0, window.frame_count() - 1)
    };
    let floor = on(&def.clips[raw.source_clip], raw.source_frame)
        .max(&on(&def.clips[raw.target_clip], raw.target_frame))
        .relative_to(&reference);
    timeline[job.entry].seam = Some(seam);
    timeline[job.entry].floor = Some(floor);
}
