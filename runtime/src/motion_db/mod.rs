//! Motion matching's database and search: every frame of a set of clips as
//! one feature vector, searched for the frame that best continues the
//! current pose along a trajectory predicted from the stick (Clavet's
//! motion matching, laid out after Holden's `database.h`).
//!
//! ```text
//!  load    clips (one skeleton, one frame per tick)
//!            ─▶ raw features per frame, in the character's floor frame
//!            ─▶ per-group mean and spread ─▶ normalised rows (flat f32)
//!            ─▶ a tree of bounding boxes over the searchable frames,
//!               and Holden's boxes over runs of 16 and 64 frames
//!  tick    stick ─springs─▶ predicted trajectory ┐
//!          current pose (or its database frame)  ┴─▶ Query ─search─▶ Match
//! ```
//!
//! A row holds [`DIMS`] values in the groups of [`FeatureGroup`], padded
//! with one zero to [`STRIDE`]:
//!
//! ```text
//!   0..6    left and right foot positions      (x, y, z each)
//!   6..12   left and right foot velocities     (x, y, z each)
//!  12..15   hips velocity                      (x, y, z)
//!  15..21   root positions 20, 40, 60 ticks on (x, z each)
//!  21..27   root facings   20, 40, 60 ticks on (x, z of the unit facing)
//!  27       padding (always 0)
//! ```
//!
//! All of it is in the character's floor frame ([`crate::root_frame`]):
//! origin under the hips, +Z ahead, +X to its left. Each group is
//! normalised as Holden does: `row = (raw − mean) · w_g / σ̄_g`, where
//! `σ̄_g` is the mean over the group's dimensions of their standard
//! deviations over the whole database. The cost of a frame is then the
//! plain squared distance to the query.
//!
//! [`Database::search`] (the tree, [`tree`]), [`Database::search_runs_below`]
//! (Holden's runs, [`search`]) and [`Database::search_brute`] return the
//! same frame and the same cost bits for every query; [`search`] says why.

mod database;
pub mod search;
pub mod trajectory;
pub mod tree;

pub use database::{
    Database, DatabaseClip, DatabaseConfig, FeatureJoints, GroupWeights, PoseFeatures, Query,
    TrajectoryFeatures,
};
pub use search::{Decision, Match, SearchIndex, Visits};
pub use trajectory::{Halflives, TrajectoryGoal, TrajectoryPoint, TrajectoryState};
pub use tree::SearchTree;

use std::ops::Range;

/// Values in a feature row that carry features.
pub const DIMS: usize = 27;

/// Floats per stored row: [`DIMS`] padded to a multiple of the search
/// kernel's four lanes (the pad is zero in every row and query).
pub const STRIDE: usize = 28;

/// One frame's normalised features, padding included.
pub type FeatureRow = [f32; STRIDE];

/// How many future trajectory samples a row holds.
pub const TRAJECTORY_SAMPLES: usize = 3;

/// A group of feature dimensions that shares one weight and one
/// normalisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeatureGroup {
    /// Both feet's positions (left then right).
    FootPositions,
    /// Both feet's velocities.
    FootVelocities,
    /// The hips' velocity.
    HipsVelocity,
    /// Future root positions on the floor.
    TrajectoryPositions,
    /// Future root facings on the floor.
    TrajectoryFacings,
}

impl FeatureGroup {
    /// Every group, in row order.
    pub const ALL: [FeatureGroup; 5] = [
        FeatureGroup::FootPositions,
        FeatureGroup::FootVelocities,
        FeatureGroup::HipsVelocity,
        FeatureGroup::TrajectoryPositions,
        FeatureGroup::TrajectoryFacings,
    ];

    /// The group's dimensions in a row.
    #[must_use]
    pub fn range(self) -> Range<usize> {
        match self {
            FeatureGroup::FootPositions => 0..6,
            FeatureGroup::FootVelocities => 6..12,
            FeatureGroup::HipsVelocity => 12..15,
            FeatureGroup::TrajectoryPositions => 15..21,
            FeatureGroup::TrajectoryFacings => 21..27,
        }
    }

    /// The group's name, as configuration and reports spell it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            FeatureGroup::FootPositions => "foot_position",
            FeatureGroup::FootVelocities => "foot_velocity",
            FeatureGroup::HipsVelocity => "hips_velocity",
            FeatureGroup::TrajectoryPositions => "trajectory_position",
            FeatureGroup::TrajectoryFacings => "trajectory_facing",
        }
    }
}

/// Why a database could not be built, or a search not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionDbError {
    /// No clips were given.
    #[error("a motion database needs at least one clip")]
    NoClips,
    /// A clip has no frames.
    #[error("clip {clip} has no frames")]
    EmptyClip {
        /// The clip's index in the list given.
        clip: usize,
    },
    /// A clip animates another skeleton than the first clip's.
    #[error(
        "clip {clip} animates another skeleton than clip 0 (joints are matched by name and parent)"
    )]
    Skeleton {
        /// The clip's index.
        clip: usize,
    },
    /// A clip is not at the first clip's frame rate.
    #[error(
        "clip {clip} has frame time {found} s, clip 0 has {expected} s: resample to the tick rate first"
    )]
    FrameTime {
        /// The clip's index.
        clip: usize,
        /// The first clip's frame time.
        expected: f64,
        /// This clip's frame time.
        found: f64,
    },
    /// A joint the features need is not in the skeleton.
    #[error("the skeleton has no {0} joint (looked up by the names of body_parts)")]
    MissingJoint(&'static str),
    /// An excluded range is empty or leaves its clip.
    #[error("clip {clip}: excluded frames {start}..{end} are empty or outside its {frames} frames")]
    Excluded {
        /// The clip's index.
        clip: usize,
        /// First excluded frame.
        start: usize,
        /// One past the last.
        end: usize,
        /// The clip's frame count.
        frames: usize,
    },
    /// A frame's features are not finite (a NaN or infinite pose).
    #[error("clip {clip} frame {frame}: features are not finite")]
    NonFinite {
        /// The clip's index.
        clip: usize,
        /// The frame within the clip.
        frame: usize,
    },
    /// A configuration value is out of range.
    #[error("bad motion database setting: {0}")]
    Parameter(String),
    /// Every frame is excluded from the search.
    #[error("every frame of the database is excluded from the search")]
    NothingSearchable,
}
