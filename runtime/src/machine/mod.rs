//! The state machine runtime: a character controller defined in RON, driven
//! one fixed step at a time by input, jumping between clips at the frames
//! the similarity matrices say match best.
//!
//! ```text
//!   states/games105.ron:
//!
//!            ClipRemaining ⟲               ⟲ ClipRemaining
//!               ┌──────┐  speed > 0.1  ┌──────┐  run held   ┌─────┐
//!   initial ──▶ │ idle │ ────────────▶ │ walk │ ──────────▶ │ run │
//!               └──────┘               └──────┘ ◀────────── └─────┘
//!                  ▲                angle > 120° │ ▲   run released
//!                  │                 (or < −120°)▼ │ ClipRemaining
//!                  │                    ┌──────────────────┐
//!                  │                    │ turn_left/right  │
//!                  │                    └──────────────────┘
//!                  └──────── "*" (any state): speed < 0.1 ──┘
//!
//!   ⟲ a transition from a state to itself: a loop through the matrix
//! ```
//!
//! Glossary:
//! * **Definition** — a states file, validated and prepared: clips on one
//!   skeleton at one frame per tick, compiled states and transitions, and
//!   the precomputed similarity matrices ([`Definition`]).
//! * **Controller** — one character running a definition ([`Controller`]).
//! * **Tick** — one fixed simulation step (1/60 s unless the file says
//!   otherwise); [`Controller::tick`] advances exactly one.
//! * **Parameter** — a value conditions read: derived from input each tick
//!   (stick magnitude, stick angle from the facing, a button), or set by
//!   the game between ticks (a float, a bool, a trigger; [`params`]).
//! * **Condition** — when a transition fires: comparisons, `Held`,
//!   `StateTime`, `ClipEnded`, combined with `And`, `Or`, `Not`.
//! * **Search** — picking the source frame (within the look-ahead) and the
//!   target frame (within the entry range) that minimise matrix cost plus
//!   wait penalty (`search`).
//! * **Layer** — a clip playing under a placement on the floor; crossfades
//!   stack layers (`layer`).
//! * **Overlay** — an animation layer (`layers:` in a states file): a clip
//!   or small state machine blended over the base graph inside a bone
//!   mask, by override or additively ([`overlay`]). Not a `layer`.
//! * **Placement** — where a clip's root frame is put on the floor; root
//!   motion and steering move it ([`RootFrame`](crate::root_frame::RootFrame)).
//! * **Event** — requested, started, finished or interrupted, with frames
//!   and costs (`events`).
//! * **Marker** — a named frame of a clip, written in the states file or
//!   made from its foot contacts (`footstep_left`, `footstep_right`);
//!   playback passing it fires a **notify** (`markers`, `notify`).
//! * **Foot lock** — a planted foot held where it landed by leg IK while
//!   the animation under it moves on (`foot_lock`, contacts from
//!   `foot_contacts`).
//! * **Trace** — recorded input, replayed headless ([`trace`]).
//!
//! Two halves, one concept per file:
//! * [`load`] (once per states file): `schema` (the file), `source`
//!   (positions), `diagnostics` (errors), [`paths`] (`${VAR}` and relative
//!   paths), validation, `clips` (preparation, from a `clip_source`: files
//!   or memory), `matrices`, `foot_contacts`, `bake` (baked definitions);
//!   the result is a `definition`.
//! * `tick` (every step, allocation-free): `controller`, `condition`,
//!   `search`, `layer` (clips, their stack and steering), `settle`,
//!   `foot_lock`, `events`, `hash`.
//!
//! Around them: [`input`] and [`bindings`] (what a player presses),
//! [`params`] (what the game sets: floats, bools, triggers),
//! [`trace`] (recorded input), [`replay`] and [`replay_figures`] (foot
//! skating in and out of blends, response delay and knee rates of a
//! replay).

pub mod bindings;
pub mod blend_space;
mod builder;
mod definition;
pub mod following;
pub mod input;
pub mod load;
pub mod motion_matching;
pub mod overlay;
pub mod params;
pub mod replay;
pub mod replay_figures;
mod tick;
pub mod trace;

pub use load::paths;
use load::{
    bake, clip_source, clips, diagnostics, foot_contacts, markers, matrices, schema, source,
};
pub use tick::overlay_player::OverlayPlayer;
use tick::{
    condition, controller, events, foot_lock, hash, layer, notify, search, settle, stack, steering,
};

pub use bake::{BakeError, BakeErrorKind, EXTENSION as BAKED_EXTENSION, FORMAT_VERSION, is_baked};
pub use bindings::Bindings;
pub use builder::{DefinitionBuilder, When};
pub use clip_source::{ClipSource, FileClips};
pub use controller::{
    BlendPlayback, Controller, EVENT_CAPACITY, FootEvent, MAX_LAYERS, MatchSearch,
    TransitionInFlight,
};
pub use definition::{
    BlendSpec, ClipData, Definition, FootLocking, LockedFoot, Marker, Parameter, ParameterSource,
    State, Transition,
};
pub use diagnostics::{Diagnostic, LoadErrors};
pub use events::{Event, EventKind};
pub use foot_lock::FootChange;
pub use hash::PoseHash;
pub use input::{Buttons, InputFrame};
pub use markers::{FOOTSTEP_LEFT, FOOTSTEP_RIGHT};
pub use notify::Notify;
pub use params::{BoolParam, FloatParam, ParamError, ParamKey, ParameterKind, TriggerParam};
pub use search::{Choice, SearchWindow, min_self_jump};
pub use trace::{Trace, TraceError, TracePlayer, TraceRecorder};
