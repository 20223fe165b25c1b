//! Motion-matching states: a state that plays a [`Database`] of clips
//! instead of one clip, and every few ticks searches it for the frame that
//! best continues the pose along the trajectory the stick asks for.
//!
//! ```text
//!  every tick   stick ─▶ desired velocity (stick · max_speed) and facing
//!                     ─springs (halflives)─▶ simulated root (TrajectoryState)
//!               layer plays its clip; its root motion moves the placement,
//!               then the placement is pulled toward the simulated root
//!               (bounded, see MatchSteering); the simulated root is kept
//!               within `radius` of the placement
//!  every        query = database frame being played (pose features)
//!  `interval`         + simulated root predicted 20, 40, 60 ticks on, seen
//!  ticks, or          from the character's floor frame
//!  force_search ─▶ Database::decide(query, current frame, margin)
//!                  Jump ─▶ the layer moves to (clip, frame) under the same
//!                          placement, and the settler inertializes the seam
//!                          (the state's `blend`), as a transition does
//! ```
//!
//! A clip that does not loop is left before it stops: within `interval`
//! frames of its last frame the state searches at once and jumps to the
//! best frame whatever the margin.
//!
//! Entering the state from another one searches the database with the
//! pose on screen (forward kinematics of the output and the tick before it,
//! [`crate::motion_db::PoseFeatures::from_model_poses`]) and the predicted
//! trajectory, and enters the best frame. Leaving it uses the transitions'
//! usual similarity search from whatever database clip plays: the loader
//! builds matrices from every database clip to every state a transition
//! out of it can reach.

use crate::machine::condition::Condition;
use crate::machine::definition::BlendSpec;
use crate::motion_db::{Database, Halflives};

/// A motion-matching state's database and settings, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct MatchingState {
    /// The clips' features, searchable frames and search structures.
    pub database: Database,
    /// For each database clip, the definition clip it is (an index into
    /// [`crate::machine::Definition::clips`]).
    pub clips: Vec<usize>,
    /// Ticks between searches (at least 1).
    pub interval: u32,
    /// A jump needs the best frame to cost less than playing on by more
    /// than this.
    pub margin: f32,
    /// Searches at once while this holds, whatever the interval.
    pub force_search: Option<Condition>,
    /// The simulated root's spring halflives.
    pub halflives: Halflives,
    /// Metres per second a full stick asks for.
    pub max_speed: f32,
    /// How a jump is hidden: an inertialization, a dead blend or a cut.
    pub blend: BlendSpec,
    /// How the played root follows the simulated one.
    pub steering: MatchSteering,
}

/// How the played root is pulled toward the simulated one, each tick after
/// the animation's own root motion moved it. Both pulls are exponential
/// (the gap shrinks by `1 − 2^(−dt/halflife)` per tick) and bounded:
///
/// * the position moves at most `speed_ratio` × the animation's own step
///   this tick, so a standing clip is never slid and a walk is never
///   pushed faster than 1 + `speed_ratio` times its speed (Holden's
///   adjustment by velocity);
/// * the facing turns at most `turn_rate` radians per second on top of the
///   animation's own turn (the synthetic and captured clips turn slowly, so
///   the bound is absolute, like a clip state's stick steering); like
///   stick steering, the turn pivots on a planted foot when one is locked.
///
/// The simulated root is then clamped to within `radius` of the played
/// root, so the two never drift apart (a standing character's simulation
/// cannot run off).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchSteering {
    /// Seconds for the position gap to halve.
    pub position_halflife: f32,
    /// The position pull's bound, as a fraction of the animation's step.
    pub speed_ratio: f32,
    /// Seconds for the facing gap to halve.
    pub facing_halflife: f32,
    /// The facing pull's bound, radians per second.
    pub turn_rate: f32,
    /// Metres the simulated root may lie from the played one.
    pub radius: f32,
}

impl MatchingState {
    /// The database clip that definition clip `clip` is, if it is one (the
    /// first, if it is listed twice).
    #[must_use]
    pub fn database_clip(&self, clip: usize) -> Option<usize> {
        self.clips.iter().position(|&c| c == clip)
    }

    /// The database frame shown at frame position `time` of definition clip
    /// `clip` (the whole frame at or before it), if the clip is in the
    /// database.
    #[must_use]
    pub fn database_frame(&self, clip: usize, time: f64) -> Option<usize> {
        let range = self.database.clip_range(self.database_clip(clip)?);
        let frame = (time.max(0.0).floor() as usize).min(range.len() - 1);
        Some(range.start + frame)
    }

    /// The definition clip and its frame of database frame `frame`.
    #[must_use]
    pub fn clip_frame(&self, frame: usize) -> (usize, usize) {
        let (clip, at) = self.database.locate(frame);
        (self.clips[clip], at)
    }
}
