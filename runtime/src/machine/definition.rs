//! A validated controller definition: everything the tick needs, with names
//! resolved to indices and clips prepared (remapped, trimmed, resampled to
//! the tick rate) and the similarity matrices computed. Immutable and
//! shared, so many characters can run one definition.

use super::bindings::Bindings;
use super::blend_space::BlendSpace;
use super::clip_source::ClipSource;
use super::condition::Condition;
use super::diagnostics::LoadErrors;
use super::load::LoadOptions;
use super::motion_matching::MatchingState;
use super::overlay::Overlay;
use crate::blend::InertializeConfig;
use crate::clip::Clip;
use crate::root_frame::RootFrame;
use crate::similarity::SimilarityMatrix;
use crate::skeleton::Skeleton;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The name [`Definition::from_str`] gives text loaded from memory.
pub const MEMORY: &str = "<memory>";

/// A clip as the controller plays it.
#[derive(Debug, Clone)]
pub struct ClipData {
    /// Its name in the states file.
    pub name: String,
    /// The file it came from.
    pub file: PathBuf,
    /// The motion, on the controller's skeleton, one frame per tick.
    pub clip: Clip,
    /// Whether it loops.
    pub looping: bool,
    /// The root frame under its root joint at every frame, `F(f)`.
    pub root_frames: Vec<RootFrame>,
    /// The root motion of every frame step, `D(f) = F(f)⁻¹ ∘ F(f+1)`, for
    /// `f` in `0..n−1`. A looping clip's last frame is its first frame of the
    /// next cycle (period `n − 1`, as [`crate::sampling`] plays loops), so
    /// these steps carry root motion through the seam without a snap.
    pub deltas: Vec<RootFrame>,
    /// The clip this one is the mirror image of (`mirror_of`), by name.
    pub mirror_of: Option<String>,
    /// Its markers, by frame (ties in the file's order, footsteps after the
    /// written ones): what the controller fires as notifies when playback
    /// passes them ([`crate::machine::Notify`]).
    pub markers: Vec<Marker>,
}

/// A named point in a clip's time: written in the states file (a clip's
/// `events`) or made from its foot contacts (`footstep_left`,
/// `footstep_right`). It fires once each time playback passes it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Marker {
    /// Its name, as the timeline writes it.
    pub name: String,
    /// The frame it sits on, at the tick rate. A looping clip's markers lie
    /// in `0..n−1`: its last frame is its first of the next cycle.
    pub frame: usize,
}

impl ClipData {
    /// The number of frames.
    #[must_use]
    pub fn frames(&self) -> usize {
        self.clip.frame_count()
    }
}

/// How a transition hides its seam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BlendSpec {
    /// Switch at once.
    Cut,
    /// Both play while the weight moves from source to target over
    /// `duration` seconds.
    Crossfade {
        /// Seconds.
        duration: f32,
    },
    /// Switch at once, then decay the offset to zero.
    Inertialize(InertializeConfig),
    /// Extrapolate the source (its velocity halving every `halflife`) and
    /// crossfade into the target over `duration` seconds.
    Dead {
        /// Seconds.
        duration: f32,
        /// Seconds.
        halflife: f32,
    },
}

impl BlendSpec {
    /// The blend's name as the timeline writes it.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            BlendSpec::Cut => "cut",
            BlendSpec::Crossfade { .. } => "crossfade",
            BlendSpec::Inertialize(_) => "inertialize",
            BlendSpec::Dead { .. } => "dead",
        }
    }

    /// Seconds from the start of the blend until the output is the target
    /// alone.
    #[must_use]
    pub fn duration(&self) -> f32 {
        match self {
            BlendSpec::Cut => 0.0,
            BlendSpec::Crossfade { duration } => *duration,
            BlendSpec::Inertialize(config) => config.duration(),
            BlendSpec::Dead { duration, .. } => *duration,
        }
    }
}

/// One state.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Its name.
    pub name: String,
    /// The clip it plays (index into [`Definition::clips`]); in a
    /// blend-space state, its first member.
    pub clip: usize,
    /// The blend space it plays instead of one clip, if it does.
    pub blend: Option<BlendSpace>,
    /// The motion-matching database it searches instead, if it does; then
    /// `clip` is the database's first clip.
    pub matching: Option<Box<MatchingState>>,
    /// Playback speed.
    pub speed: f32,
    /// Whether root motion moves the character.
    pub root_motion: bool,
    /// Whether the stick turns the character.
    pub steer: bool,
}

impl State {
    /// Every clip the state can show: its blend space's members, its
    /// database's clips, or its clip.
    pub fn clips(&self) -> impl Iterator<Item = usize> + '_ {
        let members = self
            .blend
            .iter()
            .flat_map(|s| s.members.iter().map(|m| m.clip));
        let matched = self.matching.iter().flat_map(|m| m.clips.iter().copied());
        let single = (self.blend.is_none() && self.matching.is_none()).then_some(self.clip);
        members.chain(matched).chain(single)
    }

    /// The clips a transition's similarity search may enter the state on:
    /// none for a matching state, which searches its own database.
    pub fn entry_clips(&self) -> impl Iterator<Item = usize> + '_ {
        self.clips().filter(|_| self.matching.is_none())
    }
}

/// One transition, compiled.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition {
    /// Its position in the file (0-based), used in messages and as the tie
    /// breaker between equal priorities.
    pub index: usize,
    /// The source state, or `None` for any state.
    pub from: Option<usize>,
    /// The target state.
    pub to: usize,
    /// When it fires.
    pub condition: Condition,
    /// Higher first.
    pub priority: i32,
    /// The blend.
    pub blend: BlendSpec,
    /// Source frames it may wait at most.
    pub max_wait_frames: usize,
    /// Target frames it may enter, `start..end`.
    pub entry: (usize, usize),
    /// Cost per second waited, in units of the matrix's spread
    /// ([`SimilarityMatrix::spread`]); the search multiplies the two.
    pub wait_penalty: f32,
}

/// Where a parameter's value comes from: derived from input every tick
/// (stick, buttons), or set by the game (see [`crate::machine::params`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParameterSource {
    /// The stick's length after the dead zone.
    StickMagnitude,
    /// Degrees from facing to stick, positive to the left.
    StickAngle,
    /// A button, by bit index.
    Button(usize),
    /// A number the game sets, kept within `min..=max` (infinite bounds
    /// when the file gives none).
    Float {
        /// The value a controller starts with.
        default: f32,
        /// The least value.
        min: f32,
        /// The greatest value.
        max: f32,
    },
    /// On or off, set by the game (1 or 0 in the parameter array).
    Bool {
        /// The value a controller starts with.
        default: bool,
    },
    /// A one-shot the game fires; consumed by the transition it fires, or
    /// cleared at the end of the tick.
    Trigger,
}

/// One parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Its name.
    pub name: String,
    /// Its source.
    pub source: ParameterSource,
}

/// A validated, prepared controller definition.
///
/// Built only by loading, which validates everything the tick relies on:
/// [`Definition::load`] (a states file), [`Definition::from_str`] (text
/// and clips from memory) or [`Definition::load_baked`] (a file written by
/// `clipgraph bake`). Its parts are read through accessors.
///
/// An engine's asset system can hand over the states file's text and its
/// clips itself; here the clips come from BVH text the caller holds:
///
/// ```
/// use clipgraph_runtime::bvh;
/// use clipgraph_runtime::machine::{Controller, Definition};
/// use std::sync::Arc;
///
/// let repo = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
/// let ron = std::fs::read_to_string(format!("{repo}/states/locomotion.ron")).unwrap();
/// let assets: Vec<(String, String)> = ["idle", "walk", "run", "walk_turn_left", "walk_turn_right"]
///     .iter()
///     .map(|n| {
///         let text = std::fs::read_to_string(format!("{repo}/assets/{n}.bvh")).unwrap();
///         (format!("../assets/{n}.bvh"), text)
///     })
///     .collect();
/// // The source is asked for each clip by its `file:` as written.
/// let def = Definition::from_str(&ron, |written: &str| {
///     let (_, text) = assets.iter().find(|(path, _)| path == written).ok_or("no such asset")?;
///     bvh::parse(text, written).map_err(|e| e.to_string())
/// })?;
/// assert_eq!(def.states().len(), 5);
/// let character = Controller::new(Arc::new(def));
/// assert_eq!(character.state_name(), "idle");
/// # Ok::<(), clipgraph_runtime::machine::LoadErrors>(())
/// ```
#[derive(Debug)]
pub struct Definition {
    /// A number of its own, which parameter handles carry
    /// ([`crate::machine::params`]).
    pub(super) id: u64,
    /// The states file.
    pub(super) path: PathBuf,
    /// Ticks per second.
    pub(super) tick_rate: f64,
    /// The skeleton every clip is mapped onto.
    pub(super) skeleton: Arc<Skeleton>,
    /// The clips.
    pub(super) clips: Vec<ClipData>,
    /// The states.
    pub(super) states: Vec<State>,
    /// The transitions in evaluation order: priority, then file order.
    pub(super) transitions: Vec<Transition>,
    /// The parameters.
    pub(super) parameters: Vec<Parameter>,
    /// The input bindings.
    pub(super) bindings: Bindings,
    /// The initial state.
    pub(super) initial: usize,
    /// Stick turning rate, radians per second.
    pub(super) turn_rate: f32,
    /// The matching configuration the matrices were built with.
    pub(super) matching: crate::matching::MatchConfig,
    /// One matrix per clip pair that some transition can use.
    pub(super) matrices: Vec<SimilarityMatrix>,
    /// For clip pair `(a, b)`, entry `a * clips + b` indexes `matrices`.
    pub(super) matrix_index: Vec<Option<usize>>,
    /// Each matrix's [`SimilarityMatrix::spread`], the unit of wait
    /// penalties.
    pub(super) matrix_spreads: Vec<f32>,
    /// Foot locking, if the file turns it on.
    pub(super) foot_locking: Option<FootLocking>,
    /// The animation layers over the base graph, bottom first.
    pub(super) overlays: Vec<Overlay>,
}

/// One locked foot: its leg's joints, toe up to hip.
#[derive(Debug, Clone, PartialEq)]
pub struct LockedFoot {
    /// The contact joint's name, as events report it.
    pub name: String,
    /// The contact joint (toe) that is held in place.
    pub toe: usize,
    /// The toe's parent, placed by the leg's IK.
    pub ankle: usize,
    /// The ankle's parent, the joint that bends.
    pub knee: usize,
    /// The knee's parent, the leg's root.
    pub hip: usize,
    /// Every joint from the skeleton's root down to the toe, parents first:
    /// what forward kinematics needs to place this leg alone.
    pub chain: Vec<usize>,
}

/// Foot locking, validated: which feet, when to let go, and every clip's
/// contacts (computed at load).
#[derive(Debug, Clone, PartialEq)]
pub struct FootLocking {
    /// The feet, in the file's order.
    pub feet: Vec<LockedFoot>,
    /// Metres a locked foot may lie from the animated one.
    pub release_distance: f32,
    /// The fraction of a leg's straight length a lock may stretch it to.
    pub reach: f32,
    /// Seconds a released foot takes to return to the animated one.
    pub blend_out: f32,
    /// Per clip, whether each foot is in contact at each frame: frame-major,
    /// `frames × feet`.
    pub contacts: Vec<Vec<bool>>,
    /// Per foot, its floor: the lowest its toe goes in any clip (world y).
    pub floors: Vec<f32>,
    /// The fastest the clips themselves bend or straighten a locked leg's
    /// knee, radians per tick: the most a lock's IK may change a knee in one
    /// tick.
    pub knee_rate: f32,
}

impl FootLocking {
    /// Whether `foot` is in contact at frame position `time` of `clip` (the
    /// nearest frame).
    #[must_use]
    pub fn contact(&self, clip: usize, time: f64, foot: usize) -> bool {
        let feet = self.feet.len();
        let frames = self.contacts[clip].len() / feet;
        let frame = (time.round().max(0.0) as usize).min(frames - 1);
        self.contacts[clip][frame * feet + foot]
    }

    /// Whether `foot` is in contact at frame position `time` of `clip` or
    /// comes into contact within `CONTACT_LEAD` (3) frames after it (across
    /// the seam of a loop): a landing foot is locked as it comes down, not
    /// after it has slid its last millimetres with the turning body.
    #[must_use]
    pub fn contact_within(&self, data: &ClipData, clip: usize, time: f64, foot: usize) -> bool {
        let period = (data.frames() - 1).max(1) as f64;
        (0..=CONTACT_LEAD).any(|d| {
            let t = time + d as f64;
            let t = if data.looping { t % period } else { t };
            self.contact(clip, t, foot)
        })
    }
}

/// Frames ahead of a clip's contact at which foot locking already takes a
/// foot as landing (3 frames, 50 ms at 60 Hz; on the locomotion traces this
/// cut the skating of whole replays by a third to a half).
pub const CONTACT_LEAD: usize = 3;

impl Definition {
    /// Loads and validates a states file, reading its clips from disk
    /// (paths relative to the file's folder, `${VAR}` expanded).
    pub fn load(path: impl AsRef<Path>) -> Result<Definition, LoadErrors> {
        super::load::load(path.as_ref())
    }

    /// Loads and validates states-file text whose clips come from `clips`
    /// (a [`ClipSource`], or a closure from the path as written to the
    /// clip). Errors name the file `<memory>`; see
    /// [`Definition::from_str_named`] to name it.
    pub fn from_str(ron: &str, clips: impl ClipSource) -> Result<Definition, LoadErrors> {
        Definition::from_str_named(Path::new(MEMORY), ron, clips)
    }

    /// [`Definition::from_str`] with `path` naming the text in errors and in
    /// [`Definition::path`].
    pub fn from_str_named(
        path: &Path,
        ron: &str,
        mut clips: impl ClipSource,
    ) -> Result<Definition, LoadErrors> {
        super::load::load_source_from(path, ron, &LoadOptions::default(), &mut clips)
    }

    /// Loads a states file or a baked one (see [`Definition::load_baked`]),
    /// told apart by the baked file's magic bytes or its `.cgb` extension.
    /// A baked file's error is reported as one diagnostic naming the file.
    pub fn open(path: impl AsRef<Path>) -> Result<Definition, LoadErrors> {
        let path = path.as_ref();
        if !super::bake::is_baked(path) {
            return Definition::load(path);
        }
        Definition::load_baked(path).map_err(|e| {
            LoadErrors(vec![super::diagnostics::Diagnostic {
                file: path.to_path_buf(),
                line: 0,
                column: 0,
                message: e.to_string(),
            }])
        })
    }

    /// The file it was loaded from: the states file, or the baked file.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Ticks per second.
    #[must_use]
    pub fn tick_rate(&self) -> f64 {
        self.tick_rate
    }

    /// The skeleton every clip is mapped onto.
    #[must_use]
    pub fn skeleton(&self) -> &Arc<Skeleton> {
        &self.skeleton
    }

    /// The clips, in the file's order.
    #[must_use]
    pub fn clips(&self) -> &[ClipData] {
        &self.clips
    }

    /// The states, in the file's order.
    #[must_use]
    pub fn states(&self) -> &[State] {
        &self.states
    }

    /// The transitions in evaluation order: priority, then file order.
    #[must_use]
    pub fn transitions(&self) -> &[Transition] {
        &self.transitions
    }

    /// The parameters, in the file's order: the derived ones and the
    /// game's (float, bool, trigger) together.
    #[must_use]
    pub fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }

    /// The input bindings.
    #[must_use]
    pub fn bindings(&self) -> &Bindings {
        &self.bindings
    }

    /// The initial state (an index into [`Definition::states`]).
    #[must_use]
    pub fn initial(&self) -> usize {
        self.initial
    }

    /// Stick turning rate, radians per second.
    #[must_use]
    pub fn turn_rate(&self) -> f32 {
        self.turn_rate
    }

    /// The matching configuration the matrices were built with.
    #[must_use]
    pub fn matching(&self) -> &crate::matching::MatchConfig {
        &self.matching
    }

    /// One matrix per clip pair that some transition can use.
    #[must_use]
    pub fn matrices(&self) -> &[SimilarityMatrix] {
        &self.matrices
    }

    /// For clip pair `(a, b)`, entry `a * clips + b` indexes
    /// [`Definition::matrices`].
    #[must_use]
    pub fn matrix_index(&self) -> &[Option<usize>] {
        &self.matrix_index
    }

    /// Each matrix's [`SimilarityMatrix::spread`], the unit of wait
    /// penalties.
    #[must_use]
    pub fn matrix_spreads(&self) -> &[f32] {
        &self.matrix_spreads
    }

    /// Foot locking, if the file turns it on.
    #[must_use]
    pub fn foot_locking(&self) -> Option<&FootLocking> {
        self.foot_locking.as_ref()
    }

    /// The animation layers (`layers:`) over the base graph, in the order
    /// they blend (see [`crate::machine::overlay`]).
    #[must_use]
    pub fn overlays(&self) -> &[Overlay] {
        &self.overlays
    }

    /// Sets every transition's wait penalty (cost per second waited, in
    /// units of each matrix's spread); a value that is not finite and 0 or
    /// more is refused and changes nothing.
    pub fn set_wait_penalty(&mut self, penalty: f32) -> Result<(), String> {
        if !(penalty.is_finite() && penalty >= 0.0) {
            return Err(format!("wait_penalty must be 0 or more, found {penalty}"));
        }
        for t in &mut self.transitions {
            t.wait_penalty = penalty;
        }
        Ok(())
    }

    /// Turns foot locking off.
    pub fn disable_foot_locking(&mut self) {
        self.foot_locking = None;
    }

    /// Seconds per tick.
    #[must_use]
    pub fn dt(&self) -> f64 {
        1.0 / self.tick_rate
    }

    /// The matrix from clip `a` to clip `b`, if a transition needs it.
    #[must_use]
    pub fn matrix(&self, a: usize, b: usize) -> Option<&SimilarityMatrix> {
        self.matrix_position(a, b).map(|i| &self.matrices[i])
    }

    /// Where the matrix from clip `a` to clip `b` is in
    /// [`Definition::matrices`], if a transition needs it.
    #[must_use]
    pub fn matrix_position(&self, a: usize, b: usize) -> Option<usize> {
        self.matrix_index[a * self.clips.len() + b]
    }

    /// The index of a state by name.
    #[must_use]
    pub fn state_index(&self, name: &str) -> Option<usize> {
        self.states.iter().position(|s| s.name == name)
    }

    /// The button names, in bit order.
    #[must_use]
    pub fn button_names(&self) -> Vec<String> {
        self.bindings.button_names()
    }
}
