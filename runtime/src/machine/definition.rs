//! A validated controller definition: everything the tick needs, with names
//! resolved to indices and clips prepared (remapped, trimmed, resampled to
//! the tick rate) and the similarity matrices computed. Immutable and
//! shared, so many characters can run one definition.

use super::bindings::Bindings;
use super::condition::Condition;
use crate::blend::InertializeConfig;
use crate::clip::Clip;
use crate::root_frame::RootFrame;
use crate::similarity::SimilarityMatrix;
use crate::skeleton::Skeleton;
use std::path::PathBuf;
use std::sync::Arc;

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
    /// The clip it plays (index into [`Definition::clips`]).
    pub clip: usize,
    /// Playback speed.
    pub speed: f32,
    /// Whether root motion moves the character.
    pub root_motion: bool,
    /// Whether the stick turns the character.
    pub steer: bool,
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

/// Where a parameter's value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParameterSource {
    /// The stick's length after the dead zone.
    StickMagnitude,
    /// Degrees from facing to stick, positive to the left.
    StickAngle,
    /// A button, by bit index.
    Button(usize),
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
#[derive(Debug)]
pub struct Definition {
    /// The states file.
    pub path: PathBuf,
    /// Ticks per second.
    pub tick_rate: f64,
    /// The skeleton every clip is mapped onto.
    pub skeleton: Arc<Skeleton>,
    /// The clips.
    pub clips: Vec<ClipData>,
    /// The states.
    pub states: Vec<State>,
    /// The transitions in evaluation order: priority, then file order.
    pub transitions: Vec<Transition>,
    /// The parameters.
    pub parameters: Vec<Parameter>,
    /// The input bindings.
    pub bindings: Bindings,
    /// The initial state.
    pub initial: usize,
    /// Stick turning rate, radians per second.
    pub turn_rate: f32,
    /// The matching configuration the matrices were built with.
    pub matching: crate::matching::MatchConfig,
    /// One matrix per clip pair that some transition can use.
    pub matrices: Vec<SimilarityMatrix>,
    /// For clip pair `(a, b)`, entry `a * clips + b` indexes `matrices`.
    pub matrix_index: Vec<Option<usize>>,
    /// Each matrix's [`SimilarityMatrix::spread`], the unit of wait
    /// penalties.
    pub matrix_spreads: Vec<f32>,
    /// Foot locking, if the file turns it on.
    pub foot_locking: Option<FootLocking>,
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
}

impl Definition {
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
