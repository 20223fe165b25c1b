//! The states file as written: serde types for the RON schema.
//!
//! These types mirror the file one to one and check only its shape (unknown
//! fields are errors). Meaning — names that exist, numbers that make sense —
//! is checked by [`crate::machine::load`], which turns them into a
//! [`super::Definition`]. Every name and checked number is [`Spanned`] so that
//! those later errors can point into the file.
//!
//! Durations and times are seconds, angles degrees, rates per second.

use crate::machine::source::Spanned;
use crate::matching::{FeatureWeights, JointSelection, MatchConfig, Metric};
use crate::rotation::Axis;
use serde::de::{MapAccess, Visitor};
use serde::{Deserialize, Deserializer};
use std::fmt;

/// A map written `{ "name": value, … }` that keeps the file's order and
/// every entry, duplicates included, so that they can be reported.
#[derive(Debug, Clone, PartialEq)]
pub struct Named<T>(pub Vec<(Spanned<String>, T)>);

impl<T> Default for Named<T> {
    fn default() -> Self {
        Named(Vec::new())
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Named<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct NamedVisitor<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for NamedVisitor<T> {
            type Value = Named<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a map from names to values")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Named<T>, A::Error> {
                let mut entries = Vec::new();
                while let Some(entry) = map.next_entry()? {
                    entries.push(entry);
                }
                Ok(Named(entries))
            }
        }
        deserializer.deserialize_map(NamedVisitor(std::marker::PhantomData))
    }
}

/// A whole states file: one character controller.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, rename = "Controller")]
pub struct ControllerFile {
    /// Simulation steps per second (default 60).
    #[serde(default = "default_tick_rate")]
    pub tick_rate: Spanned<f64>,
    /// The motion clips, by name.
    pub clips: Named<ClipDef>,
    /// Values that conditions read: derived from input (stick, buttons) or
    /// set by the game (floats, bools, triggers).
    #[serde(default)]
    pub parameters: Named<ParameterDef>,
    /// The states, by name.
    pub states: Named<StateDef>,
    /// Animation layers played over the base graph's pose, bottom first
    /// (see [`crate::machine::overlay`]).
    #[serde(default)]
    pub layers: Vec<LayerDef>,
    /// The transitions between states.
    #[serde(default)]
    pub transitions: Vec<TransitionDef>,
    /// The state the character starts in.
    pub initial: Spanned<String>,
    /// How frames are compared when searching for a transition: the metric,
    /// the joints and the feature weights (see [`crate::matching`]).
    #[serde(default)]
    pub matching: MatchingDef,
    /// Keyboard and gamepad bindings for the stick and the buttons.
    pub bindings: BindingsDef,
    /// How the character turns and moves.
    #[serde(default)]
    pub locomotion: LocomotionDef,
    /// Keeping planted feet where they landed (two-bone IK per leg); left
    /// out, off.
    #[serde(default)]
    pub foot_locking: Option<FootLockingDef>,
    /// The most memory the loaded clips, their matching features and the
    /// similarity matrices may take, in MiB (2²⁰ bytes); left out,
    /// [`crate::machine::load::DEFAULT_MEMORY_BUDGET`]. Loading checks the estimate
    /// before it allocates.
    #[serde(default)]
    pub memory_budget_mb: Option<Spanned<f64>>,
}

fn default_tick_rate() -> Spanned<f64> {
    Spanned::bare(60.0)
}

/// One clip: a BVH file and how to read it, or the mirror of another clip.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClipDef {
    /// The BVH file, relative to the states file; `${VAR}` expands from the
    /// environment. Every clip but a mirror has one.
    #[serde(default)]
    pub file: Option<Spanned<String>>,
    /// Whether the clip loops (wraps to its start) or holds its last frame;
    /// left out, no (a mirror: as its source).
    #[serde(default)]
    pub looping: Option<bool>,
    /// Factor from the file's units to metres (default 1).
    #[serde(default = "one")]
    pub scale: Spanned<f64>,
    /// The file's up axis, `Y` (default) or `Z`; converted to Y-up at load.
    #[serde(default = "y_up")]
    pub up: Axis,
    /// Keep only this time range of the file, in seconds: `(start, end)`.
    #[serde(default)]
    pub trim: Option<(Spanned<f64>, Spanned<f64>)>,
    /// Closes a looping clip's cycle at load (after `trim` and resampling):
    /// the difference between its last frame and its first is spread over
    /// the cycle so that the two meet, the root's travel and turn excepted
    /// (see [`crate::editing::close_loop`]). For a capture that almost
    /// repeats; default false.
    #[serde(default)]
    pub close_loop: bool,
    /// Renames joints of the file (`"file name": "controller name"`) before
    /// matching them by name to the controller's skeleton.
    #[serde(default)]
    pub joint_map: Named<Spanned<String>>,
    /// This clip is the mirror image of the named clip (a clip with a
    /// `file`): left and right swapped, reflected across the character's
    /// sagittal plane (see [`crate::mirror`]). It takes its frames, file and
    /// looping from that clip.
    #[serde(default)]
    pub mirror_of: Option<Spanned<String>>,
    /// Left/right joint pairs for `mirror_of` that the names do not say
    /// (`"left joint": "right joint"`), on top of those paired by name.
    #[serde(default)]
    pub mirror_pairs: Named<Spanned<String>>,
    /// Named markers the controller fires as notifies when playback passes
    /// them: `[(name: "swing", time: 0.4)]`.
    #[serde(default)]
    pub events: Vec<MarkerDef>,
    /// Whether `footstep_left` and `footstep_right` markers are made from the
    /// clip's foot contacts (default true), wherever its feet are found: the
    /// `foot_locking` feet, or else the toes found by name.
    #[serde(default = "yes")]
    pub footsteps: bool,
}

/// One marker on a clip, as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerDef {
    /// Its name, as notifies and the timeline report it.
    pub name: Spanned<String>,
    /// Seconds from the clip's start as it plays (after `trim`), rounded to
    /// the nearest tick's frame; from 0 to the clip's duration.
    pub time: Spanned<f64>,
}

impl ClipDef {
    /// Where problems with the clip as a whole are reported: its `file`, or
    /// its `mirror_of`.
    #[must_use]
    pub fn at(&self) -> Option<usize> {
        self.file
            .as_ref()
            .or(self.mirror_of.as_ref())
            .and_then(|s| s.offset)
    }
}

fn y_up() -> Axis {
    Axis::Y
}

fn one() -> Spanned<f64> {
    Spanned::bare(1.0)
}

/// Where a parameter's value comes from.
#[derive(Debug, Clone, Deserialize)]
pub enum ParameterDef {
    /// The stick's length after the dead zone, in [0, 1].
    StickMagnitude,
    /// The signed angle from the character's facing to the stick, in
    /// degrees, positive to the left (counter-clockwise seen from above);
    /// 0 when the stick is inside the dead zone.
    StickAngle,
    /// 1 while the named button is held, else 0.
    Button(Spanned<String>),
    /// A number the game sets (`Controller::set_float`, a trace's
    /// `params`), kept within `min..=max` when they are given.
    Float {
        /// The value a controller starts with (default 0).
        #[serde(default)]
        default: Spanned<f32>,
        /// The least value; left out, none.
        #[serde(default)]
        min: Option<Spanned<f32>>,
        /// The greatest value; left out, none.
        #[serde(default)]
        max: Option<Spanned<f32>>,
    },
    /// On or off, set by the game (`Controller::set_bool`, a trace's
    /// `params` as 0 or 1, a key in `bindings.parameters`).
    Bool {
        /// The value a controller starts with (default false).
        #[serde(default)]
        default: bool,
    },
    /// A one-shot the game fires (`Controller::fire_trigger`, a trace's
    /// `triggers`, a key in `bindings.parameters`).
    Trigger,
}

/// One state: a clip (or a blend space of clips) and how it plays.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateDef {
    /// The clip this state plays; a state names a clip or a blend space.
    #[serde(default)]
    pub clip: Option<Spanned<String>>,
    /// The blend space this state plays instead of one clip.
    #[serde(default)]
    pub blend: Option<BlendSpaceDef>,
    /// A motion-matching database this state searches instead of playing
    /// one clip (see [`crate::machine::motion_matching`]).
    #[serde(default)]
    pub matching: Option<MotionMatchingDef>,
    /// Playback speed (1 = as recorded).
    #[serde(default = "one_f32")]
    pub speed: Spanned<f32>,
    /// Whether the clip's root motion moves the character (default true).
    /// Without it the character stays where it is.
    #[serde(default = "yes")]
    pub root_motion: bool,
    /// Whether the stick turns the character in this state (default: the
    /// same as `root_motion`). Turn clips turn by themselves and say `false`.
    #[serde(default)]
    pub steer: Option<bool>,
}

/// A one-dimensional blend space: looping clips placed along a parameter,
/// played in step (see [`crate::machine::blend_space`]).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlendSpaceDef {
    /// The parameter that places the blend on the axis (`x` in 2D).
    pub parameter: Spanned<String>,
    /// A 2D space's second parameter (`y`); every clip then gives a `y`.
    #[serde(default)]
    pub parameter_y: Option<Spanned<String>>,
    /// The clips and where each sits on the axis, in ascending order.
    pub clips: Vec<BlendMemberDef>,
    /// The halflife, seconds, with which the blend follows the parameter.
    #[serde(default = "default_smoothing")]
    pub smoothing: Spanned<f32>,
    /// How the clips keep in step.
    #[serde(default)]
    pub sync: SyncDef,
}

/// How a blend space's clips keep in step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
pub enum SyncDef {
    /// At their footfalls (left down, right down), found from the feet's
    /// contacts; clips whose feet are not found sync by normalised time.
    #[default]
    Footfalls,
    /// By normalised time: every clip's cycle from its frame 0.
    Time,
}

/// One clip on a blend space's axis.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlendMemberDef {
    /// The clip.
    pub clip: Spanned<String>,
    /// Its position on the axis (`x` in 2D).
    pub at: Spanned<f32>,
    /// Its `y` in a 2D space.
    #[serde(default)]
    pub y: Option<Spanned<f32>>,
}

fn default_smoothing() -> Spanned<f32> {
    Spanned::bare(0.1)
}

fn one_f32() -> Spanned<f32> {
    Spanned::bare(1.0)
}

fn yes() -> bool {
    true
}

/// A motion-matching state as written: the database's clips, the
/// features' weights, how often it searches, and the stick's trajectory.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionMatchingDef {
    /// The database's clips, names from the file's `clips:`.
    pub clips: Vec<DatabaseClipDef>,
    /// Feature group weights; each left out keeps Holden's default.
    #[serde(default)]
    pub weights: GroupWeightsDef,
    /// Ticks between searches (default 6).
    #[serde(default = "default_interval")]
    pub interval: Spanned<u32>,
    /// How much less than playing on the best frame must cost for a jump
    /// (default 0.1, in the normalised cost's units).
    #[serde(default = "default_margin")]
    pub margin: Spanned<f32>,
    /// Searches at once, whatever the interval, while this holds.
    #[serde(default)]
    pub force_search: Option<ConditionDef>,
    /// The stick trajectory's spring halflives, seconds.
    #[serde(default)]
    pub halflives: HalflivesDef,
    /// The speed a full stick asks for, metres per second: the desired
    /// velocity is the stick (after the dead zone, length 0..1) times it.
    pub max_speed: Spanned<f32>,
    /// How a jump inside the database is hidden; left out, an
    /// inertialization of 0.1 s halflife.
    #[serde(default)]
    pub blend: Option<BlendDef>,
    /// Frames this close to the end of a clip that does not loop are not
    /// jumped to, seconds (default 0.333: Holden's 20 frames at 60 Hz).
    #[serde(default = "default_end_margin")]
    pub end_margin: Spanned<f64>,
    /// How the played root is pulled toward the simulated trajectory.
    #[serde(default)]
    pub steering: MatchSteeringDef,
}

fn default_interval() -> Spanned<u32> {
    Spanned::bare(6)
}

fn default_margin() -> Spanned<f32> {
    Spanned::bare(0.1)
}

fn default_end_margin() -> Spanned<f64> {
    Spanned::bare(1.0 / 3.0)
}

/// One database clip: a clip of the file and the times never jumped to.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatabaseClipDef {
    /// The clip's name in `clips:`.
    pub clip: Spanned<String>,
    /// Time ranges `(start, end)` in seconds (of the clip as it plays,
    /// after `trim`) that the search never lands in.
    #[serde(default)]
    pub exclude: Vec<(Spanned<f64>, Spanned<f64>)>,
}

/// Motion-matching feature weights as written (see
/// [`crate::motion_db::GroupWeights`]).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct GroupWeightsDef {
    pub foot_position: Option<Spanned<f32>>,
    pub foot_velocity: Option<Spanned<f32>>,
    pub hips_velocity: Option<Spanned<f32>>,
    pub trajectory_position: Option<Spanned<f32>>,
    pub trajectory_facing: Option<Spanned<f32>>,
}

impl GroupWeightsDef {
    /// The weights written, with their names.
    #[must_use]
    pub fn written(&self) -> [(&'static str, Option<&Spanned<f32>>); 5] {
        [
            ("foot_position", self.foot_position.as_ref()),
            ("foot_velocity", self.foot_velocity.as_ref()),
            ("hips_velocity", self.hips_velocity.as_ref()),
            ("trajectory_position", self.trajectory_position.as_ref()),
            ("trajectory_facing", self.trajectory_facing.as_ref()),
        ]
    }
}

/// The stick trajectory's halflives as written, seconds.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HalflivesDef {
    /// How fast the simulated velocity follows the stick (default 0.2).
    #[serde(default = "default_velocity_halflife")]
    pub velocity: Spanned<f32>,
    /// How fast the simulated facing follows the stick (default 0.06).
    #[serde(default = "default_facing_halflife")]
    pub facing: Spanned<f32>,
}

impl Default for HalflivesDef {
    fn default() -> Self {
        HalflivesDef {
            velocity: default_velocity_halflife(),
            facing: default_facing_halflife(),
        }
    }
}

fn default_velocity_halflife() -> Spanned<f32> {
    Spanned::bare(0.2)
}

fn default_facing_halflife() -> Spanned<f32> {
    Spanned::bare(0.06)
}

/// How a matching state's root is pulled toward the simulated trajectory
/// (see [`crate::machine::motion_matching::MatchSteering`]).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatchSteeringDef {
    /// Halflife, seconds, of the pull toward the simulated position
    /// (default 0.1).
    #[serde(default = "default_pull_halflife")]
    pub position_halflife: Spanned<f32>,
    /// The most the position pull may move the root per tick, as a fraction
    /// of the animation's own step (default 0.5).
    #[serde(default = "default_speed_ratio")]
    pub speed_ratio: Spanned<f32>,
    /// Halflife, seconds, of the pull toward the simulated facing (default
    /// 0.03).
    #[serde(default = "default_turn_halflife")]
    pub facing_halflife: Spanned<f32>,
    /// The fastest the facing pull may turn the root beyond the
    /// animation's own turn, degrees per second (default 720).
    #[serde(default = "default_turn_rate_matched")]
    pub turn_rate: Spanned<f32>,
    /// The most metres the simulated root may lie from the character's
    /// (default 0.3); it is clamped back inside.
    #[serde(default = "default_radius")]
    pub radius: Spanned<f32>,
}

impl Default for MatchSteeringDef {
    fn default() -> Self {
        MatchSteeringDef {
            position_halflife: default_pull_halflife(),
            speed_ratio: default_speed_ratio(),
            facing_halflife: default_turn_halflife(),
            turn_rate: default_turn_rate_matched(),
            radius: default_radius(),
        }
    }
}

fn default_pull_halflife() -> Spanned<f32> {
    Spanned::bare(0.1)
}

fn default_speed_ratio() -> Spanned<f32> {
    Spanned::bare(0.5)
}

fn default_turn_halflife() -> Spanned<f32> {
    Spanned::bare(0.03)
}

fn default_turn_rate_matched() -> Spanned<f32> {
    Spanned::bare(720.0)
}

fn default_radius() -> Spanned<f32> {
    Spanned::bare(0.3)
}

/// One animation layer over the base graph: a clip, or a small state
/// machine of clips, blended onto the base pose inside a bone mask.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerDef {
    /// Its name, as `check` and the docs show it.
    pub name: Spanned<String>,
    /// The one clip it plays; a layer names a `clip` or has `states`.
    #[serde(default)]
    pub clip: Option<Spanned<String>>,
    /// Its own states, by name, instead of one clip.
    #[serde(default)]
    pub states: Named<LayerStateDef>,
    /// Transitions between its states.
    #[serde(default)]
    pub transitions: Vec<LayerTransitionDef>,
    /// The state it starts in; left out, its first.
    #[serde(default)]
    pub initial: Option<Spanned<String>>,
    /// How much it shows, from 0 to 1.
    pub weight: LayerWeightDef,
    /// The halflife, seconds, with which the shown weight follows `weight`
    /// (default 0.1), so a button toggling it fades in and out.
    #[serde(default = "default_smoothing")]
    pub smoothing: Spanned<f32>,
    /// The joints it moves.
    pub mask: MaskDef,
    /// How it blends onto the pose under it.
    pub mode: LayerMode,
    /// An additive layer's reference: the named clip's first frame; left
    /// out, each of the layer's clips' own first frame.
    #[serde(default)]
    pub reference: Option<Spanned<String>>,
}

/// A layer's weight: a parameter's value (clamped to 0..1) or a constant.
#[derive(Debug, Clone, Deserialize)]
pub enum LayerWeightDef {
    /// The named parameter's value.
    Parameter(Spanned<String>),
    /// A constant in 0..1.
    Constant(Spanned<f32>),
}

/// How a layer blends onto the pose under it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum LayerMode {
    /// Replaces the masked joints' rotations (and translations), by weight.
    Override,
    /// Adds the clip's difference from its reference pose, by weight.
    Additive,
}

/// A bone mask: subtrees in, subtrees out, then single joints' weights.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaskDef {
    /// Joints whose whole subtree the layer moves at weight 1.
    #[serde(default)]
    pub include: Vec<Spanned<String>>,
    /// Joints whose whole subtree it leaves alone (after `include`).
    #[serde(default)]
    pub exclude: Vec<Spanned<String>>,
    /// Single joints' weights in 0..1, last: `{"Spine": 0.5}`.
    #[serde(default)]
    pub weights: Named<Spanned<f32>>,
}

/// One state of a layer.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerStateDef {
    /// The clip it plays.
    pub clip: Spanned<String>,
    /// Playback speed (1 = as recorded).
    #[serde(default = "one_f32")]
    pub speed: Spanned<f32>,
}

/// A transition between two states of a layer. Taken as soon as its
/// condition holds: layers do not search.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerTransitionDef {
    /// The source state, or `"*"` for any state but the target.
    pub from: Spanned<String>,
    /// The target state.
    pub to: Spanned<String>,
    /// When it fires.
    pub when: ConditionDef,
    /// `Cut` or `Crossfade(duration: s)`; left out, a crossfade of 0.2 s.
    #[serde(default)]
    pub blend: Option<LayerBlendDef>,
}

/// How a layer moves between its states.
#[derive(Debug, Clone, Deserialize)]
pub enum LayerBlendDef {
    /// Switch at once.
    Cut,
    /// Both play while the weight moves from source to target.
    Crossfade {
        /// Seconds the fade lasts.
        duration: Spanned<f32>,
    },
}

/// One transition.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransitionDef {
    /// The source state, or `"*"` for any state but the target.
    pub from: Spanned<String>,
    /// The target state.
    pub to: Spanned<String>,
    /// When it fires.
    pub when: ConditionDef,
    /// Higher priorities are tried first; equal ones in file order.
    #[serde(default)]
    pub priority: i32,
    /// How the seam is hidden; left out, the measured best inertialization.
    #[serde(default)]
    pub blend: Option<BlendDef>,
    /// Where the source may leave and the target may be entered.
    #[serde(default)]
    pub search: SearchDef,
}

/// A condition on parameters and the current state.
#[derive(Debug, Clone, Deserialize)]
pub enum ConditionDef {
    /// Always true.
    Always,
    /// `parameter > value` (a float parameter: stick magnitude or angle, or
    /// a game float).
    Gt(Spanned<String>, f32),
    /// `parameter >= value`.
    Ge(Spanned<String>, f32),
    /// `parameter < value`.
    Lt(Spanned<String>, f32),
    /// `parameter <= value`.
    Le(Spanned<String>, f32),
    /// A button is held, or a bool parameter is on.
    Held(Spanned<String>),
    /// A bool parameter is on, or a button is held (the same test as
    /// `Held`, named for bools).
    Is(Spanned<String>),
    /// A trigger parameter has been fired and not yet consumed.
    Triggered(Spanned<String>),
    /// The time spent in the current state is at least this many seconds.
    StateTime(Spanned<f32>),
    /// The current state's clip has played to its end at least once since
    /// the state was entered (for a looping clip: wrapped once).
    ClipEnded,
    /// At most this many seconds of the current clip are left to play (to
    /// its end, or to the loop point of a looping clip): where a loop
    /// through the matrix looks for its exit.
    ClipRemaining(Spanned<f32>),
    /// Every one holds (true when empty).
    And(Vec<ConditionDef>),
    /// At least one holds (false when empty).
    Or(Vec<ConditionDef>),
    /// The inner condition does not hold.
    Not(Box<ConditionDef>),
}

/// How a transition hides the seam.
#[derive(Debug, Clone, Deserialize)]
pub enum BlendDef {
    /// Switch at once, nothing hidden.
    Cut,
    /// Both clips play while a smooth weight moves from source to target.
    Crossfade {
        /// Seconds the fade lasts.
        duration: Spanned<f32>,
    },
    /// Switch at once, then decay the pose offset with a critically damped
    /// spring.
    Inertialize {
        /// The spring's halflife in seconds, in Holden's convention (an
        /// offset at rest keeps about 0.6 of itself after one halflife and
        /// is zero after four).
        halflife: Spanned<f32>,
    },
    /// Switch at once, then decay the offset with Bollo's quintic, which
    /// also matches acceleration.
    Quintic {
        /// Seconds until the offset is zero.
        duration: Spanned<f32>,
    },
    /// Dead blending: extrapolate the source from its pose and velocity at
    /// the switch (the velocity decaying) and crossfade into the target.
    Dead {
        /// Seconds the fade lasts.
        duration: Spanned<f32>,
        /// Seconds for the source's extrapolated velocity to halve.
        halflife: Spanned<f32>,
    },
}

/// The frame search of one transition.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchDef {
    /// The most seconds the source may play on to reach a better frame
    /// (default 0.1 s, the response a player expects); `look_ahead` is the
    /// older name.
    #[serde(default = "default_max_wait", alias = "look_ahead")]
    pub max_wait: Spanned<f32>,
    /// The time range of the target clip it may enter, `(start, end)` in
    /// seconds; the whole clip when left out.
    #[serde(default)]
    pub entry: Option<(Spanned<f32>, Spanned<f32>)>,
    /// Cost added per second waited, in units of the transition's matrix
    /// spread (its median cost minus its least): at 10, waiting 0.1 s costs
    /// as much as the gap between a typical pair and the best. High values
    /// favour leaving at once, low ones waiting for a better match.
    #[serde(default)]
    pub wait_penalty: Spanned<f32>,
}

fn default_max_wait() -> Spanned<f32> {
    Spanned::bare(0.1)
}

impl Default for SearchDef {
    fn default() -> Self {
        SearchDef {
            max_wait: default_max_wait(),
            entry: None,
            wait_penalty: Spanned::bare(0.0),
        }
    }
}

/// Foot locking as written. A foot is locked where it touches down (its
/// world position and yaw) and held there by two-bone IK on its leg while
/// the clip says it is in contact; it is released when contact ends, or
/// when holding it would stretch the leg or drag it too far from the
/// animated foot, and then fades back to the animated foot.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootLockingDef {
    /// Whether locking runs (default true), so it can be switched off
    /// without deleting the block.
    #[serde(default = "yes")]
    pub enabled: bool,
    /// The contact joints (toes) to lock, each the end of a toe → ankle →
    /// knee → hip chain; left out, the toes found by name
    /// ([`crate::body_parts::contact_joints`]).
    #[serde(default)]
    pub feet: Vec<Spanned<String>>,
    /// Metres the locked foot may lie from the animated one before it is
    /// released (default 0.25).
    #[serde(default = "default_release_distance")]
    pub release_distance: Spanned<f32>,
    /// The fraction of a leg's length (hip to ankle, straight) that a lock
    /// may stretch it to before it is released (default 0.97); the IK never
    /// reaches past it, so the knee never locks straight.
    #[serde(default = "default_reach")]
    pub reach: Spanned<f32>,
    /// Seconds over which a released foot returns to the animated one
    /// (default 0.2).
    #[serde(default = "default_blend_out")]
    pub blend_out: Spanned<f32>,
}

fn default_release_distance() -> Spanned<f32> {
    Spanned::bare(0.25)
}

fn default_reach() -> Spanned<f32> {
    Spanned::bare(0.97)
}

fn default_blend_out() -> Spanned<f32> {
    Spanned::bare(0.2)
}

/// The matching configuration as written: [`MatchConfig`]'s fields, with
/// unknown fields an error (a misspelt weight must not be ignored).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatchingDef {
    /// The metric; default `Features`.
    #[serde(default)]
    pub metric: Option<Metric>,
    /// The joints tracked; default `Default` (feet, hands, hips, head).
    #[serde(default)]
    pub joints: Option<JointSelection>,
    /// Feature group weights; each left out keeps its default.
    #[serde(default)]
    pub weights: WeightsDef,
}

/// Feature group weights as written (see [`FeatureWeights`]).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct WeightsDef {
    pub position: Option<Spanned<f32>>,
    pub velocity: Option<Spanned<f32>>,
    pub root_velocity: Option<Spanned<f32>>,
    pub turning: Option<Spanned<f32>>,
    pub rotation: Option<Spanned<f32>>,
}

impl WeightsDef {
    /// The weights written, with their names.
    #[must_use]
    pub fn written(&self) -> [(&'static str, Option<&Spanned<f32>>); 5] {
        [
            ("position", self.position.as_ref()),
            ("velocity", self.velocity.as_ref()),
            ("root_velocity", self.root_velocity.as_ref()),
            ("turning", self.turning.as_ref()),
            ("rotation", self.rotation.as_ref()),
        ]
    }
}

impl MatchingDef {
    /// The configuration, defaults filled in.
    #[must_use]
    pub fn config(&self) -> MatchConfig {
        let d = MatchConfig::default();
        let w = &self.weights;
        let value =
            |w: &Option<Spanned<f32>>, default: f32| w.as_ref().map_or(default, |s| s.value);
        MatchConfig {
            metric: self.metric.unwrap_or(d.metric),
            joints: self.joints.clone().unwrap_or(d.joints),
            weights: FeatureWeights {
                position: value(&w.position, d.weights.position),
                velocity: value(&w.velocity, d.weights.velocity),
                root_velocity: value(&w.root_velocity, d.weights.root_velocity),
                turning: value(&w.turning, d.weights.turning),
                rotation: value(&w.rotation, d.weights.rotation),
            },
        }
    }
}

/// A gamepad axis, named as gilrs names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[allow(missing_docs)]
pub enum GamepadAxis {
    LeftStickX,
    LeftStickY,
    RightStickX,
    RightStickY,
    LeftZ,
    RightZ,
    DPadX,
    DPadY,
}

/// A gamepad button, named as gilrs names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[allow(missing_docs)]
pub enum GamepadButton {
    South,
    East,
    North,
    West,
    LeftTrigger,
    LeftTrigger2,
    RightTrigger,
    RightTrigger2,
    Select,
    Start,
    Mode,
    LeftThumb,
    RightThumb,
    DPadUp,
    DPadDown,
    DPadLeft,
    DPadRight,
}

/// A source of the stick.
#[derive(Debug, Clone, Deserialize)]
pub enum StickBinding {
    /// Four keys, named as winit's `KeyCode` variants (`"KeyW"`, `"ArrowUp"`).
    Keys {
        /// Pushes the stick to +y (forward).
        up: Spanned<String>,
        /// Pushes the stick to −y.
        down: Spanned<String>,
        /// Pushes the stick to −x.
        left: Spanned<String>,
        /// Pushes the stick to +x.
        right: Spanned<String>,
    },
    /// Two gamepad axes.
    Gamepad {
        /// The axis for x.
        x: GamepadAxis,
        /// The axis for y.
        y: GamepadAxis,
    },
}

/// A source of a button.
#[derive(Debug, Clone, Deserialize)]
pub enum ButtonSource {
    /// A key, named as winit's `KeyCode` variants (`"ShiftLeft"`).
    Key(Spanned<String>),
    /// A gamepad button.
    Gamepad(GamepadButton),
}

/// Input bindings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BindingsDef {
    /// Stick lengths below this read as zero; above, the length is rescaled
    /// so that it still reaches 1 (default 0.15).
    #[serde(default = "default_dead_zone")]
    pub dead_zone: Spanned<f32>,
    /// Where the stick comes from (several sources add up, then clamp).
    #[serde(default)]
    pub stick: Vec<StickBinding>,
    /// Named buttons and what presses them.
    #[serde(default)]
    pub buttons: Named<Vec<ButtonSource>>,
    /// Keys and gamepad buttons for the game's bool and trigger parameters,
    /// for a viewer: a press fires a trigger, or turns a bool on or off.
    #[serde(default)]
    pub parameters: Named<Vec<ButtonSource>>,
}

fn default_dead_zone() -> Spanned<f32> {
    Spanned::bare(0.15)
}

/// Locomotion settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocomotionDef {
    /// How fast the stick turns the character, in degrees per second
    /// (default 180).
    #[serde(default = "default_turn_rate")]
    pub turn_rate: Spanned<f32>,
}

fn default_turn_rate() -> Spanned<f32> {
    Spanned::bare(180.0)
}

impl Default for LocomotionDef {
    fn default() -> Self {
        LocomotionDef {
            turn_rate: default_turn_rate(),
        }
    }
}
