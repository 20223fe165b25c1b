//! The clipgraph runtime: what a game embeds to play data-driven character
//! animation.
//!
//! Data flows one way: file or memory → [`Skeleton`] and [`Clip`] → features
//! and similarity matrices (at load) → [`machine::Controller`] tick (per step)
//! → [`Pose`] → renderer or writer. The crate has no CLI, terminal, plotting,
//! windowing or GPU dependencies; the `clipgraph` crate builds the tools on
//! top. See `ARCHITECTURE.md` for the module map.

pub mod alignment;
pub mod blend;
pub mod body_parts;
pub mod bvh;
pub mod clip;
pub mod clip_file;
pub mod editing;
pub mod features;
pub mod fk;
pub mod gltf;
pub mod ik;
pub mod interp;
pub mod machine;
pub mod matching;
pub mod mirror;
pub mod motion_db;
pub mod pose;
pub mod quality;
pub mod remap;
pub mod root_frame;
pub mod rotation;
pub mod sampling;
pub mod similarity;
pub mod skeleton;
#[cfg(any(test, feature = "test-fixtures"))]
#[doc(hidden)]
pub mod synthetic;
pub mod transition;
pub mod units;

pub use clip::Clip;
pub use pose::Pose;
pub use skeleton::Skeleton;
