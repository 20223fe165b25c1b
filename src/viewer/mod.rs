//! The viewer: a wgpu renderer shared by the `play` window and headless
//! `render`, plus device-independent input mapping.
//!
//! ```text
//!  InputFrame ─▶ Simulation (fixed step) ─▶ Scene ─▶ Renderer ─┬─▶ window (winit + egui)
//!   ▲  keyboard / gamepad / trace                              └─▶ Offscreen ─▶ PNG
//! ```
//!
//! Nothing in the core library depends on this module; it sits behind the
//! `viewer` cargo feature.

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
pub mod states_file;
pub mod trace;
pub mod walker;
pub mod window;

pub use follow::FollowCamera;
pub use gpu::{Gpu, GpuError};
pub use headless::HeadlessRun;
pub use input::{Bindings, InputFrame};
pub use offscreen::{Image, Offscreen};
pub use renderer::Renderer;
pub use scene::{Camera, CharacterPose, Scene};
pub use simulation::Simulation;
pub use trace::InputTrace;
