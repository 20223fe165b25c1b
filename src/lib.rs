//! clipgraph: the tools on top of the runtime — the CLI, pictures (heatmaps,
//! plots, previews), synthetic clip generation and the viewer.
//!
//! Everything in [`clipgraph_runtime`] is re-exported here, so
//! `clipgraph::machine::Controller` and `clipgraph_runtime::machine::Controller`
//! name the same type. An engine that embeds the runtime depends on
//! `clipgraph-runtime` alone. See `ARCHITECTURE.md` for the crate map.

pub use clipgraph_runtime::*;

pub mod blend_space_plot;
pub mod foot_trail_plot;
pub mod heatmap;
pub mod path_plot;
pub mod preview;
pub mod synth;
pub mod testdata;
pub mod tradeoff_plot;

#[cfg(feature = "viewer")]
pub mod viewer;
