//! clipgraph: a runtime for data-driven character animation.
//!
//! Data flows one way: file → [`Skeleton`] and [`Clip`] → features and
//! similarity matrices (at load) → controller tick (per step) → [`Pose`] →
//! renderer or writer. See `ARCHITECTURE.md` for the module map.

pub mod alignment;
pub mod blend;
pub mod body_parts;
pub mod bvh;
pub mod clip;
pub mod clip_file;
pub mod editing;
pub mod features;
pub mod fk;
pub mod foot_trail_plot;
pub mod gltf;
pub mod heatmap;
pub mod ik;
pub mod interp;
pub mod machine;
pub mod matching;
pub mod pose;
pub mod preview;
pub mod quality;
pub mod remap;
pub mod root_frame;
pub mod rotation;
pub mod sampling;
pub mod similarity;
pub mod skeleton;
pub mod synth;
#[cfg(test)]
pub(crate) mod synthetic;
pub mod testdata;
pub mod tradeoff_plot;
pub mod transition;
pub mod units;

pub use clip::Clip;
pub use pose::Pose;
pub use skeleton::Skeleton;

#[cfg(feature = "viewer")]
pub mod viewer;
