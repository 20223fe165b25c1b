//! The controller's event log: what happened to each transition, and when.
//!
//! ```text
//!   tick 100  requested  walk → run   (search picked source 37, target 12)
//!   tick 108  started    walk → run   (source reached frame 37)
//!   tick 132  finished   walk → run   (blend done; output is pure run)
//! ```
//!
//! A transition that starts while another still blends ends that one with
//! `interrupted` instead of `finished`; a pending one that input makes moot
//! before it starts ends with `cancelled`.

use crate::machine::definition::BlendSpec;
use crate::machine::search::SearchWindow;

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// A condition held and the search chose the frames.
    Requested,
    /// The source reached its frame and the blend began.
    Started,
    /// The blend ended; the output is the target alone.
    Finished,
    /// Another transition started before this one's blend ended.
    Interrupted,
    /// A pending transition was dropped before it started: its condition
    /// stopped holding, or a transition earlier in the order replaced it.
    Cancelled,
}

impl EventKind {
    /// The name the timeline writes.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Requested => "requested",
            EventKind::Started => "started",
            EventKind::Finished => "finished",
            EventKind::Interrupted => "interrupted",
            EventKind::Cancelled => "cancelled",
        }
    }
}

/// One entry of the log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// The tick it happened in (0-based: the first `tick` call is tick 0).
    pub tick: u64,
    /// What happened.
    pub kind: EventKind,
    /// The transition (index into `Definition::transitions`).
    pub transition: usize,
    /// The source state.
    pub from: usize,
    /// The target state.
    pub to: usize,
    /// The clip the source played.
    pub source_clip: usize,
    /// The clip the target plays.
    pub target_clip: usize,
    /// The source frame the transition leaves from.
    pub source_frame: usize,
    /// The target frame it enters.
    pub target_frame: usize,
    /// The matrix cost of the pair.
    pub matrix_cost: f32,
    /// Matrix cost plus wait penalty: what the search minimised.
    pub cost: f32,
    /// The blend.
    pub blend: BlendSpec,
    /// The window the search looked at.
    pub window: SearchWindow,
}
