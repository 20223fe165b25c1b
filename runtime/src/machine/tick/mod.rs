//! The per-tick half of the state machine: the [`Controller`](controller::Controller)
//! and what it runs every step, allocation-free: transition `condition`s,
//! the frame `search`, the `layer`s and their stack, steering, the
//! `settle`ing blends, `foot_lock`s, the animation layers (`overlay_player`), the `events` log, clip markers fired
//! as `notify`s, and the pose `hash`.
//! The load-time half is in [`machine::load`](super::load).

pub(super) mod condition;
pub(super) mod controller;
pub(super) mod events;
pub(super) mod foot_lock;
pub(super) mod hash;
pub(super) mod layer;
pub(super) mod notify;
pub(super) mod overlay_player;
pub(super) mod search;
pub(super) mod settle;
pub(super) mod stack;
pub(super) mod steering;
