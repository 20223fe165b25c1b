//! Procedural locomotion: the project's own idle, walk and run clips.
//!
//! ```text
//!   GaitParams ──► body curves (pelvis, trunk, head, arms) ─┐
//!       │                                                   ├─► Pose per frame ─► Clip
//!       └──────► foot plans (prints, rockers, swing) ─► two-bone IK (legs)
//! ```
//!
//! A [`humanoid()`] skeleton with adult proportions is driven by loopable
//! curves whose timing and ranges follow published gait data (cited in
//! [`gait`]). The feet are planned in world space, planted while they bear
//! weight, and the legs are solved onto them with [`TwoBone`](crate::ik::TwoBone)
//! IK, so the clips have next to no foot skating. Every curve is periodic in
//! the cycle and the clip spans whole cycles, so it loops seamlessly while
//! the root travels at the gait's speed along a [`Path`]: straight along +Z,
//! or round a circle (a full circle loops in place).

mod body;
mod foot;
pub mod gait;
mod generate;
pub mod humanoid;
mod path;

pub use gait::{Gait, GaitParams};
pub use generate::{ClipOptions, MIN_TURN_RADIUS, Timing, synthesize};
pub use humanoid::{Joint, humanoid};
pub use path::Path;

/// Why a clip could not be generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SynthError {
    /// The speed is outside what the gait supports.
    #[error("{gait:?} speed {speed} m/s is outside {lo}..={hi} m/s")]
    Speed {
        /// The gait asked for.
        gait: Gait,
        /// The speed asked for.
        speed: f64,
        /// The slowest supported speed.
        lo: f64,
        /// The fastest supported speed.
        hi: f64,
    },
    /// The cycle count is zero or absurd.
    #[error("cycles must be between 1 and 1000, found {0}")]
    Cycles(usize),
    /// The frame rate is not usable.
    #[error("fps must be between 10 and 1000, found {0}")]
    Fps(f64),
    /// The turn is too tight (or asked of idle).
    #[error(
        "a turn of radius {radius:.2} m is tighter than the generator makes (idle cannot turn)"
    )]
    Turn {
        /// The radius the turn would have.
        radius: f64,
    },
    /// The stride is longer than the legs can span.
    #[error("a stride of {stride:.2} m is longer than the legs can reach")]
    Stride {
        /// The stride asked for.
        stride: f64,
    },
    /// A leg could not reach its foot (a generator bug, reported not hidden).
    #[error("the {leg} leg missed its foot target by {error} m")]
    Unreachable {
        /// Which leg.
        leg: &'static str,
        /// By how much.
        error: f32,
    },
    /// The clip could not be assembled.
    #[error("clip: {0}")]
    Clip(#[from] crate::clip::ClipError),
    /// An inconsistency inside the generator.
    #[error("internal: {0}")]
    Internal(String),
}
