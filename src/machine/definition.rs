//! A validated controller definition: everything the tick needs, with names
//! resolved to indices and clips prepared (remapped, trimmed, resampled to
//! the tick rate) and the similarity matrices computed. Immutable and
//! shared, so many characters can run one definition.

use super::bindings::Bindings;
use super::condition::Condition;
use crate::blend::InertializeConfig;
use crate::clip::Clip;
use crate::root_frame::RootFrame;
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
}

impl BlendSpec {
    /// The blend's name as the timeline writes it.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            BlendSpec::Cut => "cut",
            BlendSpec::Crossfade { .. } => "crossfade",
            BlendSpec::Inertialize(_) => "inertialize",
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
    /// Source frames it may wait.
    pub look_ahead_frames: usize,
    /// Target frames it may enter, `start..end`.
    pub entry: (usize, usize),
    /// Cost per second waited.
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
    pub matrices: Vec<crate::similarity::SimilarityMatrix>,
    /// For clip pair `(a, b)`, entry `a * clips + b` indexes `matrices`.
    pub matrix_index: Vec<Option<usize>>,
}

impl Definition {
    /// Seconds per tick.
    #[must_use]
    pub fn dt(&self) -> f64 {
        1.0 / self.tick_rate
    }

    /// The matrix from clip `a` to clip `b`, if a transition needs it.
    #[must_use]
    pub fn matrix(&self, a: usize, b: usize) -> Option<&crate::similarity::SimilarityMatrix> {
        self.matrix_index[a * self.clips.len() + b].map(|i| &self.matrices[i])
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
