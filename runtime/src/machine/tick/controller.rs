//! The controller: one character running one definition, one fixed step at
//! a time.
//!
//! One [`Controller::tick`]:
//!
//! ```text
//!  input ─▶ parameters (derived from input; the game's as it set them)
//!        ─▶ try transitions in priority order; the first that holds and
//!           finds a pair becomes pending ("requested"), replacing one
//!           made moot
//!        ─▶ every layer plays one step; root motion moves its placement;
//!           the top layer turns toward the stick
//!        ─▶ output = inertializer( crossfade stack of layers )
//!        ─▶ the layer that shows most fires the clip markers it passed
//!           (notifies: footsteps and written events, `notify`)
//!        ─▶ pending transition reached its source frame? start it
//!           ("started"): align the target under the displayed root, then
//!           cut, push a crossfade layer, or restart the settling blend
//!           (inertialization or dead blending, see [`crate::machine::settle`])
//!        ─▶ blend done? ("finished")
//!        ─▶ animation layers (`layers:`) play and blend onto a copy of the
//!           base pose, inside their masks (see [`crate::machine::overlay`])
//!        ─▶ triggers no pending transition names are cleared
//!        ─▶ foot locks, on the layered pose
//! ```
//!
//! **A transition requested while another blends.** Transitions are always
//! evaluated from the current state, which is the target of the blend in
//! flight. When the new one starts, the blend in flight ends with an
//! `interrupted` event and:
//! * an inertialized (or dead-blended) transition takes the pose on screen —
//!   with whatever crossfade or offset it carries — and its velocity as its
//!   source, so the output is continuous and the old layers are dropped;
//! * a crossfade pushes one more layer over the ones still fading, so the
//!   screen shows a nested fade (at most [`MAX_LAYERS`] layers; when the
//!   stack is full the transition inertializes instead, with the
//!   definition's reload blend);
//! * a cut drops everything, as cuts do.
//!
//! A transition from a state to itself (a loop through the matrix) never
//! jumps less than 0.2 s or a quarter of the clip, whichever is less.
//!
//! A pending (requested, not yet started) transition is not committed:
//! transitions are evaluated every tick, and a pending one is dropped
//! (`cancelled`) when its condition stops holding or one earlier in the
//! priority order holds and finds a pair (see
//! [`Controller::pending_transition`]). A transition whose condition holds
//! but whose search finds no pair gives way to the next one in order.
//!
//! The tick does not allocate: every buffer is made in [`Controller::new`],
//! and the event log has room reserved (drain it with
//! [`Controller::clear_events`]).

use crate::blend::{Crossfade, InertialForm, InertializeConfig, MotionState};
use crate::machine::OverlayPlayer;
use crate::machine::condition::Context;
use crate::machine::definition::{BlendSpec, Definition, ParameterSource};
use crate::machine::diagnostics::LoadErrors;
use crate::machine::events::{Event, EventKind};
use crate::machine::foot_lock::{FootChange, FootLocker};
use crate::machine::input::{InputFrame, apply_dead_zone};
use crate::machine::layer::{Layer, write_neighbour_pose};
use crate::machine::notify::{Notify, covered, crossings, leading_layer};
use crate::machine::params::{
    BoolParam, FloatParam, ParamError, ParamKey, ParameterKind, TriggerParam,
};
use crate::machine::search::{SearchWindow, min_self_jump};
use crate::machine::settle::Settler;
use crate::machine::stack::{advance_layers, evaluate_stack, write_layer};
use crate::machine::steering::stick_yaw;
use crate::pose::Pose;
use crate::root_frame::{RootFrame, wrap_angle};
use crate::similarity::SimilarityMatrix;
use crate::skeleton::Skeleton;
use glam::Vec2;
use std::path::Path;
use std::sync::Arc;

mod matcher;
pub use matcher::MatchSearch;
use matcher::Matcher;

/// The most layers a controller blends at once.
pub const MAX_LAYERS: usize = 4;

/// The most events each log (transitions, feet, notifies) holds between clears. Later
/// ones are counted, not stored, so that a tick never allocates. One tick
/// makes at most five transition events (cancelled, requested,
/// interrupted, started, finished) and two per locked foot, so a host that
/// clears the logs every tick, as replay and the viewer do, never loses
/// one, and a crowd pays little for them (about 12 KiB of a controller's
/// 29 KiB at 22 joints; it was 0.8 MiB with room for 4096).
pub const EVENT_CAPACITY: usize = 64;

/// The blend used to hide a hot reload and a full layer stack: a spring of
/// 0.1 s halflife.
const RELOAD: BlendSpec = BlendSpec::Inertialize(InertializeConfig {
    root: InertialForm::Spring { halflife: 0.1 },
    joints: InertialForm::Spring { halflife: 0.1 },
});

/// A transition that has been requested and waits for its source frame.
#[derive(Debug, Clone, Copy)]
struct Pending {
    /// The requested event (frames, costs, window).
    event: Event,
    /// Source frames still to play before it starts.
    remaining: f64,
}

/// The transition whose blend is on screen, with its similarity matrix.
#[derive(Debug, Clone, Copy)]
pub struct TransitionInFlight<'a> {
    /// The `started` event: states, clips, frames, costs, blend.
    pub event: Event,
    /// The matrix its frames were chosen from (source clip × target clip).
    pub matrix: &'a SimilarityMatrix,
    /// Seconds since it started.
    pub elapsed: f64,
}

/// One character driven by a [`Definition`].
///
/// Many controllers can share one definition; each tick is a fixed step,
/// allocation-free and deterministic, so the same inputs give the same
/// poses bit for bit.
///
/// ```
/// use clipgraph_runtime::machine::{Controller, InputFrame};
/// use glam::Vec2;
///
/// let states = concat!(env!("CARGO_MANIFEST_DIR"), "/../states/locomotion.ron");
/// let mut character = Controller::load(states)?;
/// assert_eq!(character.state_name(), "idle");
/// // Push the stick forward for a second.
/// let forward = InputFrame { stick: Vec2::new(0.0, 1.0), ..InputFrame::default() };
/// for _ in 0..60 {
///     character.tick(&forward);
/// }
/// assert_eq!(character.state_name(), "walk");
/// // The game moves its body by the root motion, here the root frame's.
/// let moved = character.root_frame().origin.z;
/// assert!(moved > 0.3, "walked {moved} m forward");
/// # Ok::<(), clipgraph_runtime::machine::LoadErrors>(())
/// ```
#[derive(Debug)]
pub struct Controller {
    def: Arc<Definition>,
    tick: u64,
    state: usize,
    state_time: f64,
    layers: [Layer; MAX_LAYERS],
    layer_count: usize,
    /// The inertializer or dead blend settling the output, if one runs.
    settle: Settler,
    pending: Option<Pending>,
    in_flight: Option<Event>,
    parameters: Vec<f32>,
    stick: Vec2,
    /// The steering turn rate, radians per second (see [`steer`]).
    turning: f32,
    pose: Pose,
    previous: Pose,
    scratch: [Pose; 3],
    /// A blend space's two clips, before they are blended.
    members: [Pose; 2],
    source_motion: MotionState,
    target_motion: MotionState,
    events: Vec<Event>,
    /// Events not stored since the last clear because the log was full.
    dropped_events: usize,
    /// The feet's locks (none without foot locking).
    foot_locker: FootLocker,
    /// The pose with the feet's locks applied: what leaves the tick. The
    /// unlocked `pose` stays the controller's own, for its blends.
    output: Pose,
    /// Foot locks and releases since the last clear.
    foot_events: Vec<FootEvent>,
    /// Markers fired since the last clear.
    notifies: Vec<Notify>,
    /// The root frame's motion over the last tick, in the frame it left.
    root_motion: RootFrame,
    /// The animation layers (`layers:`) as they play.
    overlays: Vec<OverlayPlayer>,
    /// The base pose with the animation layers on it: what foot locking
    /// takes (and, without it, what leaves the tick). `pose` stays the
    /// base's, for the blends.
    layered: Pose,
    /// An overlay's clip poses (now, and the state fading out), before
    /// they are blended on.
    overlay_poses: [Pose; 2],
    /// A matching state's simulated root, search countdown and searches.
    matcher: Matcher,
}

/// What a blend-space state is playing now: where in its space, and each
/// of the (up to three) clips blended at the shared phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlendPlayback {
    /// The blend position (the parameters, smoothed; `y` is 0 on an axis).
    pub position: Vec2,
    /// The shared phase: segment index plus the fraction through it.
    pub phase: f64,
    /// The clips blended, each with its frame position and weight (weights
    /// sum to 1; a slot of weight 0 repeats the first clip).
    pub clips: [(usize, f64, f32); 3],
}

impl BlendPlayback {
    /// The clip that weighs most, with its frame position.
    #[must_use]
    pub fn lead(&self) -> (usize, f64) {
        let best = self.clips.iter().fold(
            self.clips[0],
            |best, c| if c.2 > best.2 { *c } else { best },
        );
        (best.0, best.1)
    }
}

/// A foot touching down and being locked, or being let go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FootEvent {
    /// The tick it happened in.
    pub tick: u64,
    /// The foot (index into the definition's locked feet).
    pub foot: usize,
    /// Locked or unlocked.
    pub change: FootChange,
}

impl Controller {
    /// Loads a states file or a baked one ([`Definition::open`]) and starts
    /// a controller in its initial state at the world origin, facing +Z.
    pub fn load(path: impl AsRef<Path>) -> Result<Controller, LoadErrors> {
        let def = Definition::open(path)?;
        Ok(Controller::new(Arc::new(def)))
    }

    /// Starts a controller for a definition, in its initial state at the
    /// world origin facing +Z, at frame 0 of the initial clip.
    #[must_use]
    pub fn new(def: Arc<Definition>) -> Controller {
        let n = def.skeleton.len();
        let state = def.initial;
        let clip = def.states[state].clip;
        let start = def.states[state]
            .blend
            .as_ref()
            .map_or(Vec2::ZERO, |s| s.members[0].position);
        let layer = Layer::enter(&def, (state, clip, 0.0), RootFrame::IDENTITY, start);
        let mut controller = Controller {
            settle: Settler::new(&def.skeleton),
            tick: 0,
            state,
            state_time: 0.0,
            layers: [layer; MAX_LAYERS],
            layer_count: 1,
            pending: None,
            in_flight: None,
            parameters: def
                .parameters
                .iter()
                .map(|p| p.source.initial_value())
                .collect(),
            stick: Vec2::ZERO,
            turning: 0.0,
            pose: Pose::identity(n),
            previous: Pose::identity(n),
            scratch: [Pose::identity(n), Pose::identity(n), Pose::identity(n)],
            members: [Pose::identity(n), Pose::identity(n)],
            source_motion: MotionState::new(n),
            target_motion: MotionState::new(n),
            events: Vec::with_capacity(EVENT_CAPACITY),
            dropped_events: 0,
            foot_locker: FootLocker::new(def.foot_locking.as_ref().map_or(0, |f| f.feet.len())),
            output: Pose::identity(n),
            foot_events: Vec::with_capacity(EVENT_CAPACITY),
            notifies: Vec::with_capacity(EVENT_CAPACITY),
            root_motion: RootFrame::IDENTITY,
            overlays: {
                let parameters = vec![0.0; def.parameters.len()];
                let start = |o| OverlayPlayer::new(o, &parameters);
                def.overlays.iter().map(start).collect()
            },
            layered: Pose::identity(n),
            overlay_poses: [Pose::identity(n), Pose::identity(n)],
            matcher: Matcher::new(n),
            def,
        };
        controller.reset_matcher(&Arc::clone(&controller.def));
        let [m0, m1] = &mut controller.members;
        write_layer(&controller.def, &layer, (m0, m1), &mut controller.pose);
        controller.previous.clone_from(&controller.pose);
        controller.output.clone_from(&controller.pose);
        controller.layered.clone_from(&controller.pose);
        controller
    }

    /// Advances exactly one fixed step of [`Definition::dt`] seconds.
    pub fn tick(&mut self, input: &InputFrame) {
        let def = Arc::clone(&self.def);
        let before = self.root_frame();
        std::mem::swap(&mut self.previous, &mut self.pose);
        self.update_parameters(&def, input);
        self.follow_blend_parameter(&def);
        self.evaluate_transitions(&def);
        let played_from = self.layers;
        advance_layers(
            &def,
            &mut self.layers[..self.layer_count],
            self.stick,
            &mut self.turning,
            self.foot_locker.pivot(),
        );
        self.steer_matched(&def, &played_from[self.layer_count - 1]);
        self.write_output(&def);
        self.fire_notifies(&def, &played_from);
        let starts = self.pending.as_mut().is_some_and(|p| {
            let speed = f64::from(def.states[p.event.from].speed);
            p.remaining -= speed;
            p.remaining <= 1e-9
        });
        if starts {
            let pending = self.pending.take().expect("checked above");
            self.start_transition(&def, pending.event);
        } else {
            self.search_matched(&def);
        }
        self.check_finished();
        self.apply_overlays(&def);
        self.clear_triggers(&def);
        self.lock_feet(&def);
        self.root_motion = before.relative(&self.root_frame());
        self.state_time += def.dt();
        self.tick += 1;
    }

    /// How the character's root frame moved in the last tick, expressed in
    /// the frame it started from: `origin` is the step in metres (x right,
    /// z forward of the facing before the tick) and `yaw` the turn in
    /// radians. A game that moves the character itself (physics, a network
    /// peer) applies this delta to its body each tick, then hands the body's
    /// frame back with [`Controller::teleport`]. Identity before the first
    /// tick.
    #[must_use]
    pub fn root_motion(&self) -> RootFrame {
        self.root_motion
    }

    /// Puts the character's root frame at `to`, moving everything in world
    /// space with it: the clips' placements, the pose, blends in flight and
    /// planted feet, so a blend goes on as if the floor itself had moved and
    /// nothing pops. Call it between ticks, once per tick if the game's
    /// physics owns the position, or once to respawn. Allocation-free.
    pub fn teleport(&mut self, to: RootFrame) {
        let by = to.compose(&self.root_frame().inverse());
        for layer in &mut self.layers[..self.layer_count] {
            layer.placement = by.compose(&layer.placement);
        }
        // Exactly where asked, whatever the rounding of `by`.
        self.layers[self.layer_count - 1].placement = to;
        for pose in [
            &mut self.pose,
            &mut self.previous,
            &mut self.output,
            &mut self.layered,
        ] {
            pose.move_rigidly(&by);
        }
        self.source_motion.move_rigidly(&by);
        self.target_motion.move_rigidly(&by);
        self.settle.move_rigidly(&by);
        self.foot_locker.move_rigidly(&by);
        self.matcher.move_rigidly(&by);
    }

    /// The blend space the current state plays, if it plays one: the
    /// position, phase and the two clips' frames (the top layer's).
    #[must_use]
    pub fn blend_playback(&self) -> Option<BlendPlayback> {
        let top = self.top();
        let space = self.def.states[top.state].blend.as_ref()?;
        let w = space.weights(top.position);
        let at = |k: usize| {
            let m = &space.members[w.members[k]];
            (m.clip, m.sync.frame(top.phase), w.w[k])
        };
        Some(BlendPlayback {
            position: top.position,
            phase: top.phase,
            clips: [at(0), at(1), at(2)],
        })
    }

    /// The pose on screen: local joint transforms, with the root's world
    /// position and orientation, the animation layers and the feet's locks
    /// applied.
    #[must_use]
    pub fn pose(&self) -> &Pose {
        if self.def.foot_locking.is_some() {
            &self.output
        } else {
            self.layered_pose()
        }
    }

    /// The base pose with the animation layers (`layers:`) on it, before
    /// foot locking; the base pose itself when there are none.
    #[must_use]
    pub fn layered_pose(&self) -> &Pose {
        if self.overlays.is_empty() {
            &self.pose
        } else {
            &self.layered
        }
    }

    /// The animation layers (`layers:`) as they play, in the definition's
    /// order: each one's state and shown weight.
    #[must_use]
    pub fn overlays(&self) -> &[OverlayPlayer] {
        &self.overlays
    }

    /// The pose of the base graph's blends alone, before the animation
    /// layers and foot locking: what the seam figures of a transition
    /// measure (a blend's quality), and what transitions and the
    /// inertializer blend from, while [`Controller::pose`] is what is
    /// shown. The same as `pose` without layers or foot locking.
    #[must_use]
    pub fn blended_pose(&self) -> &Pose {
        &self.pose
    }

    /// Whether foot `k` of the definition's locked feet is locked now.
    #[must_use]
    pub fn foot_locked(&self, k: usize) -> bool {
        self.foot_locker.is_locked(k)
    }

    /// The feet's locks and releases since the last
    /// [`Controller::clear_events`] (the first [`EVENT_CAPACITY`]).
    #[must_use]
    pub fn foot_events(&self) -> &[FootEvent] {
        &self.foot_events
    }

    /// The skeleton the pose animates.
    #[must_use]
    pub fn skeleton(&self) -> &Arc<Skeleton> {
        &self.def.skeleton
    }

    /// The character's frame on the floor: where the current state's clip is
    /// placed. The stick turns this frame.
    #[must_use]
    pub fn root_frame(&self) -> RootFrame {
        self.top().placement
    }

    /// The current state (the target of any blend in flight).
    #[must_use]
    pub fn state(&self) -> usize {
        self.state
    }

    /// The current state's name.
    #[must_use]
    pub fn state_name(&self) -> &str {
        &self.def.states[self.state].name
    }

    /// Seconds spent in the current state.
    #[must_use]
    pub fn state_time(&self) -> f64 {
        self.state_time
    }

    /// The current state's frame position in its clip.
    #[must_use]
    pub fn clip_time(&self) -> f64 {
        self.top().time
    }

    /// Ticks run so far.
    #[must_use]
    pub fn ticks(&self) -> u64 {
        self.tick
    }

    /// The parameter values, by index into [`Definition::parameters`]: the
    /// derived ones as the last tick computed them, the game's as set (a
    /// bool or a trigger reads 1 or 0).
    #[must_use]
    pub fn parameters(&self) -> &[f32] {
        &self.parameters
    }

    /// Sets a float parameter, by name or by [`FloatParam`] handle, for the
    /// next tick and until it is set again. A value outside the declared
    /// range is clamped into it; one that is not finite is refused. A name
    /// is looked up among the definition's parameters; a handle is not.
    ///
    /// ```
    /// # let states = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/states/params.ron");
    /// # let mut character = clipgraph_runtime::machine::Controller::load(states)?;
    /// character.set_float("pace", 0.9)?;
    /// let pace = character.definition().float_parameter("pace")?;
    /// character.set_float(pace, 2.0)?; // clamped to the declared max, 1
    /// assert_eq!(character.parameters()[pace.index()], 1.0);
    /// assert!(character.set_float("sprint", 1.0).is_err()); // a bool
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn set_float(
        &mut self,
        param: impl ParamKey<FloatParam>,
        value: f32,
    ) -> Result<(), ParamError> {
        let i = param.resolve(&self.def)?;
        let p = &self.def.parameters[i];
        let ParameterSource::Float { min, max, .. } = p.source else {
            return Err(ParamError::WrongType {
                name: p.name.clone(),
                expected: ParameterKind::Float,
                found: p.source.kind(),
            });
        };
        if !value.is_finite() {
            return Err(ParamError::NotFinite {
                name: self.def.parameters[i].name.clone(),
                value,
            });
        }
        self.parameters[i] = value.clamp(min, max);
        Ok(())
    }

    /// Sets a bool parameter, by name or by [`BoolParam`] handle, until it
    /// is set again.
    pub fn set_bool(
        &mut self,
        param: impl ParamKey<BoolParam>,
        value: bool,
    ) -> Result<(), ParamError> {
        let i = param.resolve(&self.def)?;
        self.parameters[i] = f32::from(u8::from(value));
        Ok(())
    }

    /// Takes the game's parameter values (floats, bools, triggers as they
    /// stand) from another controller of the same definition, as a crowd
    /// driven by one game state does. Returns false, changing nothing, if
    /// `from` runs another definition. Allocation-free.
    pub fn copy_game_parameters(&mut self, from: &Controller) -> bool {
        if !Arc::ptr_eq(&self.def, &from.def) {
            return false;
        }
        for ((value, &theirs), p) in self
            .parameters
            .iter_mut()
            .zip(&from.parameters)
            .zip(&self.def.parameters)
        {
            if p.source.is_game() {
                *value = theirs;
            }
        }
        true
    }

    /// Fires a trigger, by name or by [`TriggerParam`] handle: the next
    /// tick's conditions see it set. The transition it fires consumes it
    /// when it starts; otherwise the tick clears it at its end (see
    /// [`crate::machine::params`]).
    pub fn fire_trigger(&mut self, param: impl ParamKey<TriggerParam>) -> Result<(), ParamError> {
        let i = param.resolve(&self.def)?;
        self.parameters[i] = 1.0;
        Ok(())
    }

    /// The definition being run.
    #[must_use]
    pub fn definition(&self) -> &Arc<Definition> {
        &self.def
    }

    /// The transition whose blend is on screen, if any.
    #[must_use]
    pub fn transition_in_flight(&self) -> Option<TransitionInFlight<'_>> {
        let event = self.in_flight?;
        let matrix = self.def.matrix(event.source_clip, event.target_clip)?;
        Some(TransitionInFlight {
            event,
            matrix,
            elapsed: (self.tick - event.tick) as f64 * self.def.dt(),
        })
    }

    /// How many clips blend on screen: 1, or more while crossfades nest (at
    /// most [`MAX_LAYERS`]).
    #[must_use]
    pub fn layer_count(&self) -> usize {
        self.layer_count
    }

    /// The requested transition waiting for its source frame, if any.
    #[must_use]
    pub fn pending_transition(&self) -> Option<&Event> {
        self.pending.as_ref().map(|p| &p.event)
    }

    /// The events since the last [`Controller::clear_events`]: the first
    /// [`EVENT_CAPACITY`] of them.
    #[must_use]
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// How many events (transition, foot, notify and match) since the last clear
    /// were not stored because their log already held [`EVENT_CAPACITY`] (a
    /// caller that never clears it).
    #[must_use]
    pub fn dropped_events(&self) -> usize {
        self.dropped_events
    }

    /// The clip markers fired since the last [`Controller::clear_events`]
    /// (the first [`EVENT_CAPACITY`]), in the order playback passed them:
    /// footsteps and the events the states file writes on its clips. One
    /// layer fires, the one that shows most; see [`Notify`] for the rules.
    #[must_use]
    pub fn notifies(&self) -> &[Notify] {
        &self.notifies
    }

    /// Empties the event logs, keeping their room.
    pub fn clear_events(&mut self) {
        self.events.clear();
        self.foot_events.clear();
        self.notifies.clear();
        self.matcher.clear();
        self.dropped_events = 0;
    }

    /// Loads a new definition from `path` (a states file or a baked one)
    /// and swaps it in (see [`Controller::swap_definition`]). If loading
    /// fails, the controller keeps running the old one and the errors are
    /// returned.
    pub fn reload(&mut self, path: impl AsRef<Path>) -> Result<(), LoadErrors> {
        let def = Definition::open(path)?;
        self.swap_definition(Arc::new(def));
        Ok(())
    }

    /// Swaps in a new definition between ticks, keeping the character where
    /// it is: it stays in the state of the same name (at the same clip time,
    /// clamped) or goes to the new initial state, placed under the root frame
    /// on screen, and the change is hidden by a short inertialization. A
    /// definition on another skeleton cannot be blended into, so it cuts.
    /// Notifies not yet cleared are dropped: they name the old clips'
    /// markers.
    pub fn swap_definition(&mut self, def: Arc<Definition>) {
        let old = Arc::clone(&self.def);
        let same_skeleton = old.skeleton.names == def.skeleton.names;
        if same_skeleton {
            let next = self.speculate_next(&old);
            self.source_motion.set_from_samples(
                &self.previous,
                &self.pose,
                &self.scratch[next],
                old.dt() as f32,
            );
        }
        let state = def
            .state_index(&old.states[self.state].name)
            .unwrap_or(def.initial);
        let clip = def.states[state].clip;
        let data = &def.clips[clip];
        let last = (data.frames() - 1) as f64;
        let time = if data.looping && last > 0.0 {
            self.top().time.floor() % last
        } else {
            self.top().time.floor().min(last)
        };
        let layer = Layer::enter(
            &def,
            (state, clip, time),
            self.top().placement,
            self.blend_parameter(&def, state),
        );
        let mut keep = Controller {
            tick: self.tick,
            turning: self.turning,
            dropped_events: self.dropped_events,
            ..Controller::new(Arc::clone(&def))
        };
        keep_game_parameters(&old, &self.parameters, &def, &mut keep.parameters);
        let (source_motion, pose, previous) = (
            std::mem::replace(&mut self.source_motion, MotionState::new(0)),
            std::mem::replace(&mut self.pose, Pose::identity(0)),
            std::mem::replace(&mut self.previous, Pose::identity(0)),
        );
        let events = std::mem::take(&mut self.events);
        let foot_events = std::mem::take(&mut self.foot_events);
        // Notifies name markers by their index in the old clips: they go.
        let mut notifies = std::mem::take(&mut self.notifies);
        notifies.clear();
        let same_feet = same_skeleton
            && old.foot_locking.as_ref().map(|f| &f.feet)
                == def.foot_locking.as_ref().map(|f| &f.feet);
        let locks = same_feet.then(|| {
            (
                std::mem::replace(&mut self.foot_locker, FootLocker::new(0)),
                std::mem::replace(&mut self.output, Pose::identity(0)),
            )
        });
        *self = keep;
        self.events = events;
        self.foot_events = foot_events;
        self.notifies = notifies;
        if let Some((locker, output)) = locks {
            // The same feet on the same skeleton: planted feet stay planted
            // through the reload.
            self.foot_locker = locker;
            self.output = output;
        }
        self.state = state;
        self.layers[0] = layer;
        self.reset_matcher(&def);
        self.fill_target_motion(&layer);
        if same_skeleton {
            self.source_motion = source_motion;
            self.previous = previous;
            self.pose = pose;
            self.settle.start(
                RELOAD,
                &self.source_motion,
                &self.target_motion,
                &mut self.pose,
            );
            self.layered.copy_from(&self.pose);
        } else {
            let [m0, m1] = &mut self.members;
            write_layer(&def, &layer, (m0, m1), &mut self.pose);
            self.previous.copy_from(&self.pose);
            self.output.copy_from(&self.pose);
        }
    }

    /// Plays the animation layers one tick and blends them, in order, onto
    /// the base pose, into `layered`.
    fn apply_overlays(&mut self, def: &Definition) {
        if def.overlays.is_empty() {
            return;
        }
        self.layered.copy_from(&self.pose);
        let [now, before] = &mut self.overlay_poses;
        for (player, overlay) in self.overlays.iter_mut().zip(&def.overlays) {
            player.advance(def, overlay, &self.parameters);
            player.apply(def, overlay, &mut self.layered, [now, before]);
        }
    }

    fn top(&self) -> &Layer {
        &self.layers[self.layer_count - 1]
    }

    /// Applies foot locking to this tick's pose, into `output`; contacts
    /// come from the current state's clip (the top layer) at its frame.
    fn lock_feet(&mut self, def: &Definition) {
        let Some(settings) = def.foot_locking.as_ref() else {
            return;
        };
        let top = *self.top();
        let animated = if self.overlays.is_empty() {
            &self.pose
        } else {
            &self.layered
        };
        self.foot_locker.apply(
            settings,
            &def.skeleton,
            animated,
            |k| settings.contact_within(&def.clips[top.clip], top.clip, top.time, k),
            def.dt() as f32,
            &mut self.output,
        );
        for &(foot, change) in self.foot_locker.changes() {
            let event = FootEvent {
                tick: self.tick,
                foot,
                change,
            };
            if self.foot_events.len() < EVENT_CAPACITY {
                self.foot_events.push(event);
            } else {
                self.dropped_events += 1;
            }
        }
    }

    /// Fires the markers that the leading layer (the one that shows most)
    /// passed this tick, from its frame position `before` it played: from
    /// after its entry frame, or on the controller's first tick from its
    /// initial frame on.
    fn fire_notifies(&mut self, def: &Definition, before: &[Layer; MAX_LAYERS]) {
        let k = leading_layer(&self.layers[..self.layer_count]);
        let layer = self.layers[k];
        let data = &def.clips[layer.clip];
        // A blend space fires its lead clip's markers, over the stretch of
        // that clip the shared phase moved through (the lead may have
        // changed this tick: both ends are its frames).
        let (from, frames) = match &def.states[layer.state].blend {
            Some(space) => {
                let lead = space.members.iter().find(|m| m.clip == layer.clip);
                let from = lead.map_or(layer.time, |m| m.sync.frame(before[k].phase));
                let period = (data.frames() - 1) as f64;
                (from, (layer.time - from).rem_euclid(period))
            }
            None => (before[k].time, f64::from(def.states[layer.state].speed)),
        };
        let span = covered(data, (from, layer.time), frames, self.tick == 0);
        let (log, dropped, tick) = (&mut self.notifies, &mut self.dropped_events, self.tick);
        crossings(&data.markers, span, |marker| {
            if log.len() < EVENT_CAPACITY {
                log.push(Notify {
                    tick,
                    state: layer.state,
                    clip: layer.clip,
                    marker,
                    frame: data.markers[marker].frame,
                });
            } else {
                *dropped += 1;
            }
        });
    }

    /// Parameters from input: the stick after the dead zone, its angle from
    /// the facing, the buttons.
    fn update_parameters(&mut self, def: &Definition, input: &InputFrame) {
        self.stick = apply_dead_zone(input.stick, def.bindings.dead_zone);
        let magnitude = self.stick.length();
        let facing = self.top().placement.yaw;
        for (value, p) in self.parameters.iter_mut().zip(&def.parameters) {
            *value = match p.source {
                ParameterSource::StickMagnitude => magnitude,
                ParameterSource::StickAngle if magnitude > 0.0 => {
                    wrap_angle(stick_yaw(self.stick) - facing).to_degrees()
                }
                ParameterSource::StickAngle => 0.0,
                ParameterSource::Button(b) => f32::from(u8::from(input.buttons.is_held(b))),
                // The game's own: set between ticks.
                ParameterSource::Float { .. }
                | ParameterSource::Bool { .. }
                | ParameterSource::Trigger => continue,
            };
        }
    }

    /// Clears, at the end of a tick, every trigger that no pending
    /// transition names: a trigger fires only the tick after it is set,
    /// unless the transition it requested is still waiting to start.
    fn clear_triggers(&mut self, def: &Definition) {
        let pending = self
            .pending
            .map(|p| &def.transitions[p.event.transition].condition);
        for (i, p) in def.parameters.iter().enumerate() {
            if p.source == ParameterSource::Trigger && !pending.is_some_and(|c| c.names_trigger(i))
            {
                self.parameters[i] = 0.0;
            }
        }
    }

    /// Tries the transitions out of the current state in priority order,
    /// every tick, a pending one included:
    /// * the first whose condition holds and whose search finds a pair
    ///   becomes pending ("requested"); one whose search finds no pair is
    ///   passed over for the next;
    /// * a pending transition stays pending while its condition holds and
    ///   nothing before it in the order takes its place;
    /// * a pending transition whose condition no longer holds, or that one
    ///   before it replaces, is dropped ("cancelled"), so that an input made
    ///   moot (letting go of the stick while waiting to run) never holds the
    ///   character.
    fn evaluate_transitions(&mut self, def: &Definition) {
        let top = *self.top();
        let last = (def.clips[top.clip].frames() - 1) as f64;
        let speed = f64::from(def.states[self.state].speed);
        let cx = Context {
            parameters: &self.parameters,
            state_time: self.state_time,
            clip_ended: top.ended,
            clip_remaining: (last - top.time) * def.dt() / speed,
        };
        let pending = self.pending.map(|p| p.event.transition);
        let mut chosen = None;
        for (index, t) in def.transitions.iter().enumerate() {
            let leaves = t.from.map_or(t.to != self.state, |f| f == self.state);
            if !leaves || !t.condition.holds(&cx) {
                continue;
            }
            if pending == Some(index) {
                return;
            }
            if let Some(found) = self.search(def, index, &top) {
                chosen = Some(found);
                break;
            }
        }
        if let Some(old) = self.pending.take() {
            self.push_event(Event {
                tick: self.tick,
                kind: EventKind::Cancelled,
                ..old.event
            });
        }
        if let Some(pending) = chosen {
            self.push_event(pending.event);
            self.pending = Some(pending);
        }
    }

    /// Searches transition `index` from the top layer: the best pair in its
    /// window, as a pending transition, or `None` when the window holds no
    /// pair (a self-transition whose pairs are all too close to be a jump).
    fn search(&self, def: &Definition, index: usize, top: &Layer) -> Option<Pending> {
        let t = &def.transitions[index];
        if def.states[t.to].matching.is_some() {
            return Some(self.matched_request(def, index, top));
        }
        let source = &def.clips[top.clip];
        let speed = def.states[self.state].speed;
        let target_clip = self.target_clip(def, t.to);
        let last = source.frames() - 1;
        let first = first_frame_shown(top.time + f64::from(speed));
        // A clip that does not loop is not left from its last frame, where it
        // stops: its velocity there is not its motion's.
        let first_source = if source.looping && last > 0 {
            (first as usize) % last
        } else {
            (first as usize).min(last.saturating_sub(1))
        };
        let matrix = def
            .matrix_position(top.clip, target_clip)
            .expect("a matrix exists for every pair a transition can use");
        let window = SearchWindow {
            first_source,
            // Waiting longer than one pass of the source revisits the same
            // frames at a higher penalty, so it can never win: capping the
            // wait there keeps any `max_wait` cheap.
            look_ahead: t.max_wait_frames.min(last.max(1)),
            source_frames: last.max(1),
            source_looping: source.looping,
            // A blend space is entered anywhere in its lead clip's cycle.
            entry: match def.states[t.to].blend {
                Some(_) => (0, def.clips[target_clip].frames()),
                None => t.entry,
            },
            seconds_per_frame: def.dt() / f64::from(speed),
            wait_penalty: t.wait_penalty * def.matrix_spreads[matrix],
            // A state's loop through itself must really jump; another state
            // that plays the same clip (a run in and out of a blend space)
            // may go on from where the source is.
            min_jump: if target_clip == top.clip && t.to == self.state {
                min_self_jump(def.tick_rate, source.frames())
            } else {
                0
            },
        };
        let matrix = &def.matrices[matrix];
        let choice = window.best(|i, j| matrix.cost(i, j).unwrap_or(f32::INFINITY))?;
        let event = Event {
            tick: self.tick,
            kind: EventKind::Requested,
            transition: index,
            from: self.state,
            to: t.to,
            source_clip: top.clip,
            target_clip,
            source_frame: choice.source_frame,
            target_frame: choice.target_frame,
            matrix_cost: choice.matrix_cost,
            cost: choice.total_cost,
            blend: t.blend,
            window,
        };
        let remaining = first + choice.wait_frames as f64 - top.time;
        Some(Pending { event, remaining })
    }

    /// Writes the output of this tick: the layer stack, crossfaded, under
    /// the running inertializer.
    fn write_output(&mut self, def: &Definition) {
        let mut stack = std::mem::replace(&mut self.scratch[0], Pose::identity(0));
        let [_, a, b] = &mut self.scratch;
        let layers = &mut self.layers[..self.layer_count];
        evaluate_stack(def, layers, (&mut stack, a, b), &mut self.members);
        self.settle.update(def.dt() as f32, &stack, &mut self.pose);
        self.scratch[0] = stack;
    }

    /// What the output would be one tick on, with no new transition: into
    /// `scratch[returned]`. Advances a copy of the layers and the running
    /// inertializer, which the caller is about to restart anyway.
    fn speculate_next(&mut self, def: &Definition) -> usize {
        let mut layers = self.layers;
        let count = self.layer_count;
        let mut turning = self.turning;
        advance_layers(
            def,
            &mut layers[..count],
            self.stick,
            &mut turning,
            self.foot_locker.pivot(),
        );
        let [stack, a, b] = &mut self.scratch;
        evaluate_stack(def, &mut layers[..count], (stack, a, b), &mut self.members);
        if !self.settle.is_active() {
            return 0;
        }
        let mut out = std::mem::replace(&mut self.scratch[1], Pose::identity(0));
        let stack = std::mem::replace(&mut self.scratch[0], Pose::identity(0));
        self.settle.update(def.dt() as f32, &stack, &mut out);
        self.scratch[0] = stack;
        self.scratch[1] = out;
        1
    }

    /// Fills `target_motion` with a layer's pose and its rates from the
    /// neighbouring frames, as placed. At frame 0 the rates come from frames
    /// 0, 1 and 2 (one frame late) rather than across the loop seam, which
    /// many loops do not close smoothly.
    fn fill_target_motion(&mut self, layer: &Layer) {
        let def = Arc::clone(&self.def);
        if def.states[layer.state].blend.is_some() {
            return self.fill_blend_target_motion(&def, layer);
        }
        let data = &def.clips[layer.clip];
        let root_motion = def.states[layer.state].root_motion;
        let frame = layer.time as usize;
        let [before, current, after] = &mut self.scratch;
        // Neighbouring frames are one frame of the clip apart, which plays
        // in dt / speed seconds.
        let dt = (def.dt() / f64::from(def.states[layer.state].speed)) as f32;
        if frame == 0 && data.frames() > 2 {
            layer.write_pose(data, before);
            write_neighbour_pose(data, 0, 1, root_motion, &layer.placement, current);
            let mut next = *layer;
            next.advance(data, 1.0, root_motion);
            write_neighbour_pose(data, 1, 1, root_motion, &next.placement, after);
            self.target_motion
                .set_from_samples(before, current, after, dt);
            self.target_motion.pose.copy_from(before);
        } else {
            layer.write_pose(data, current);
            write_neighbour_pose(data, frame, -1, root_motion, &layer.placement, before);
            write_neighbour_pose(data, frame, 1, root_motion, &layer.placement, after);
            self.target_motion
                .set_from_samples(before, current, after, dt);
        }
    }

    /// [`Controller::fill_target_motion`] for a blend-space layer: the
    /// blended pose one blended frame before, at, and one after the layer's
    /// phase (its members' loops have no seam to avoid).
    fn fill_blend_target_motion(&mut self, def: &Definition, layer: &Layer) {
        let state = &def.states[layer.state];
        let space = state.blend.as_ref().expect("a blend-space state");
        let weights = space.weights(layer.position);
        let mut after = *layer;
        after.advance_blend(def, space, 1.0, state.root_motion);
        // One frame back: the phase a frame earlier, placed so that playing
        // that frame forward lands on the layer.
        let mut before = *layer;
        let segments = space.members[0].sync.segments();
        let seg = (layer.phase.floor() as usize).min(segments - 1);
        let len = space.segment_len(weights, seg);
        let segments = segments as f64;
        before.phase = (layer.phase - 1.0 / len).rem_euclid(segments);
        let mut probe = Layer {
            placement: RootFrame::IDENTITY,
            ..before
        };
        probe.advance_blend(def, space, 1.0, state.root_motion);
        before.placement = layer.placement.compose(&probe.placement.inverse());
        let dt = (def.dt() / f64::from(state.speed)) as f32;
        let [b, c, a] = &mut self.scratch;
        let [m0, m1] = &mut self.members;
        write_layer(def, &before, (m0, m1), b);
        write_layer(def, layer, (m0, m1), c);
        write_layer(def, &after, (m0, m1), a);
        self.target_motion.set_from_samples(b, c, a, dt);
    }

    /// The blend position a layer entering `state` starts at: its blend
    /// parameters' values now (0 for a state without a blend space).
    fn blend_parameter(&self, def: &Definition, state: usize) -> Vec2 {
        let value = |p: usize| self.parameters.get(p).copied().unwrap_or(0.0);
        def.states[state].blend.as_ref().map_or(Vec2::ZERO, |s| {
            Vec2::new(value(s.parameter), s.parameter_y.map_or(0.0, value))
        })
    }

    /// Moves the top layer's blend position towards its parameter, with the
    /// blend space's smoothing.
    fn follow_blend_parameter(&mut self, def: &Definition) {
        let top = self.layer_count - 1;
        let state = self.layers[top].state;
        if let Some(space) = &def.states[state].blend {
            let target = self.blend_parameter(def, state);
            let layer = &mut self.layers[top];
            layer.position = space.follow(layer.position, target, def.dt() as f32);
        }
    }

    /// The clip a search into `state` targets: its clip, or in a blend space
    /// the member that would weigh most at the parameter's value now.
    fn target_clip(&self, def: &Definition, state: usize) -> usize {
        match &def.states[state].blend {
            Some(space) => {
                let w = space.weights(self.blend_parameter(def, state));
                space.members[w.lead()].clip
            }
            None => def.states[state].clip,
        }
    }

    /// Starts a requested transition this tick: the output so far is the
    /// source's pose on screen.
    fn start_transition(&mut self, def: &Definition, requested: Event) {
        let requested = self.enter_matched(def, requested);
        // The target's root frame lands on the current state's: the heading
        // the character walks along, not the sway of one step.
        let placement = self.top().placement;
        let target = Layer::enter(
            def,
            (
                requested.to,
                requested.target_clip,
                requested.target_frame as f64,
            ),
            placement,
            self.blend_parameter(def, requested.to),
        );
        let full = self.layer_count == MAX_LAYERS;
        let blend = match requested.blend {
            BlendSpec::Crossfade { .. } if full => None,
            other => Some(other),
        };
        match blend {
            Some(BlendSpec::Cut) => self.cut_to(def, target),
            Some(BlendSpec::Crossfade { duration }) => {
                let mut layer = target;
                let mut fade = Crossfade::new(duration)
                    .expect("validated at load")
                    .with_motion_root(&def.skeleton);
                fade.start();
                layer.fade = Some(fade);
                self.layers[self.layer_count] = layer;
                self.layer_count += 1;
            }
            Some(b @ (BlendSpec::Inertialize(_) | BlendSpec::Dead { .. })) => {
                self.settle_into(def, target, b);
            }
            // A crossfade with the layer stack full.
            None => self.settle_into(def, target, RELOAD),
        }
        if let Some(old) = self.in_flight.take() {
            self.push_event(Event {
                tick: self.tick,
                kind: EventKind::Interrupted,
                ..old
            });
        }
        let started = Event {
            tick: self.tick,
            kind: EventKind::Started,
            ..requested
        };
        self.push_event(started);
        self.in_flight = Some(started);
        self.state = requested.to;
        self.state_time = 0.0;
        // The triggers that fired it are used up.
        let condition = &def.transitions[requested.transition].condition;
        for (i, value) in self.parameters.iter_mut().enumerate() {
            if condition.names_trigger(i) {
                *value = 0.0;
            }
        }
    }

    /// Drops every layer for `target` at once: a cut.
    fn cut_to(&mut self, def: &Definition, target: Layer) {
        self.layers[0] = target;
        self.layer_count = 1;
        self.settle.stop();
        let [m0, m1] = &mut self.members;
        write_layer(def, &target, (m0, m1), &mut self.pose);
    }

    /// Drops every layer for `target` and restarts the settling blend
    /// (inertialization or dead blending, `settle`) from the pose on screen
    /// and its velocity to the target's.
    fn settle_into(&mut self, def: &Definition, target: Layer, settle: BlendSpec) {
        let next = self.speculate_next(def);
        self.source_motion.set_from_samples(
            &self.previous,
            &self.pose,
            &self.scratch[next],
            def.dt() as f32,
        );
        self.layers[0] = target;
        self.layer_count = 1;
        self.fill_target_motion(&target);
        let (src, dst) = (&self.source_motion, &self.target_motion);
        self.settle.start(settle, src, dst, &mut self.pose);
    }

    /// Ends finished crossfades (dropping the layers under them) and reports
    /// the transition in flight once its blend is over.
    fn check_finished(&mut self) {
        if let Some(done) = (1..self.layer_count)
            .rev()
            .find(|&k| self.layers[k].fade.is_some_and(|f| !f.is_active()))
        {
            self.layers.copy_within(done..self.layer_count, 0);
            self.layer_count -= done;
            self.layers[0].fade = None;
        }
        let Some(event) = self.in_flight else { return };
        let over = match event.blend {
            BlendSpec::Cut => true,
            BlendSpec::Crossfade { .. } => self.layer_count == 1 && !self.settle.is_active(),
            BlendSpec::Inertialize(_) | BlendSpec::Dead { .. } => !self.settle.is_active(),
        };
        if over {
            self.in_flight = None;
            self.push_event(Event {
                tick: self.tick,
                kind: EventKind::Finished,
                ..event
            });
        }
    }

    fn push_event(&mut self, event: Event) {
        if self.events.len() < EVENT_CAPACITY {
            self.events.push(event);
        } else {
            self.dropped_events += 1;
        }
    }
}

/// Carries the game's parameters through a definition swap: each of `new`'s
/// that `old` has, by name and of the same type, keeps its value (clamped
/// to its new range); triggers start cleared.
fn keep_game_parameters(old: &Definition, values: &[f32], new: &Definition, into: &mut [f32]) {
    for (p, value) in new.parameters.iter().zip(into.iter_mut()) {
        let kept = old
            .parameters
            .iter()
            .position(|q| {
                q.name == p.name && q.source.kind() == p.source.kind() && q.source.is_game()
            })
            .map(|q| values[q]);
        match (p.source, kept) {
            (ParameterSource::Float { min, max, .. }, Some(v)) => *value = v.clamp(min, max),
            (ParameterSource::Bool { .. }, Some(v)) => *value = v,
            _ => {}
        }
    }
}

/// The first whole frame at or after a frame position, allowing for
/// rounding: `⌈u − 10⁻⁹⌉`.
fn first_frame_shown(u: f64) -> f64 {
    (u - 1e-9).ceil()
}
