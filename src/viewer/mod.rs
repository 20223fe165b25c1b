//! The viewer: a wgpu renderer shared by the `play` window and headless
//! `render`, plus device-independent input mapping.
//!
//! ```text
//!  keyboard / gamepad ─▶ input ─▶ InputFrame ─┐
//!  trace (TracePlayer) ───────────────────────┴▶ Simulation: N × Controller (fixed step)
//!        ─▶ Scene (interpolated) ─▶ Renderer ─┬─▶ window (winit + egui overlay)
//!                                             └─▶ Offscreen ─▶ PNG
//! ```
//!
//! Nothing in the core library depends on this module; it sits behind the
//! `viewer` cargo feature (on by default), and gamepads behind `gamepad`.

pub mod demo;
pub mod follow;
pub mod gamepad;
pub mod gpu;
pub mod headless;
pub mod input;
pub mod mesh;
pub mod offscreen;
pub mod overlay;
pub mod renderer;
pub mod scene;
pub mod simulation;
pub mod window;

pub use follow::FollowCamera;
pub use gpu::{Gpu, GpuError};
pub use headless::HeadlessRun;
pub use offscreen::{Image, Offscreen};
pub use renderer::Renderer;
pub use scene::{Camera, CharacterPose, Scene};
pub use simulation::Simulation;
