//! `clipgraph play`: the interactive window.
//!
//! The simulation runs at a fixed rate whatever the display does: each frame
//! adds the elapsed (scaled) time to an accumulator and runs whole ticks out
//! of it; drawing interpolates the leftover fraction between the last two
//! ticks.
//!
//! ```text
//!  frame ─▶ accumulator += Δt·speed ─▶ while acc ≥ dt { tick } ─▶ draw at α = acc/dt
//! ```

use super::follow::FollowCamera;
use super::gpu::{Gpu, GpuError};
use super::input;
use super::offscreen::Offscreen;
use super::overlay::{OverlayInfo, OverlayPainter, SimilarityPanel};
use super::renderer::Renderer;
use super::scene::Scene;
use super::simulation::Simulation;
use crate::fk::ModelPose;
use crate::machine::{
    Controller, InputFrame, LoadErrors, ParameterKind, Trace, TraceError, TracePlayer,
    TraceRecorder,
};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey, PhysicalKey};
use winit::window::{Window, WindowId};

/// Most ticks run in one frame, so a slow frame cannot snowball.
const MAX_TICKS_PER_FRAME: u32 = 8;
/// Time scale in slow motion.
const SLOW_MOTION: f64 = 0.25;

/// What `play` was asked to do.
#[derive(Debug, Clone)]
pub struct PlayOptions {
    /// The states file (watched for changes).
    pub states: PathBuf,
    /// Save the live input here on exit.
    pub record: Option<PathBuf>,
    /// Drive the simulation from this trace instead of the devices.
    pub replay: Option<PathBuf>,
    /// Exit once this many ticks have run.
    pub exit_after_ticks: Option<u64>,
    /// Save the window's picture here when exiting after `exit_after_ticks`.
    pub screenshot: Option<PathBuf>,
    /// Number of characters.
    pub characters: usize,
    /// Initial window size.
    pub size: (u32, u32),
    /// MSAA samples (1 or 4); `None` for the adapter's default.
    pub msaa: Option<u32>,
}

/// Why `play` could not run.
#[derive(Debug, thiserror::Error)]
pub enum PlayError {
    /// No display to open a window on.
    #[error(
        "cannot open a window ({0}); without a display, use `clipgraph render` to draw frames offscreen, or `clipgraph replay` to run a trace"
    )]
    NoDisplay(String),
    /// No adapter or device.
    #[error("{0}; use `clipgraph render` (headless) or `clipgraph replay` instead")]
    Gpu(#[from] GpuError),
    /// A trace could not be read or written.
    #[error(transparent)]
    Trace(#[from] TraceError),
    /// The states file could not be loaded at start.
    #[error("{0}")]
    States(#[from] LoadErrors),
    /// The screenshot could not be written.
    #[error("{path}: {message}")]
    Screenshot {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

/// Opens the window and runs until it is closed (or the tick limit is hit).
pub fn run(options: PlayOptions) -> Result<(), PlayError> {
    let simulation = Simulation::load(&options.states, options.characters)?;
    let names = simulation.bindings().button_names();
    let tick_rate = simulation.definition().tick_rate();
    let replay = match &options.replay {
        Some(path) => Some(
            Trace::load(path)?.player_for(simulation.definition(), &path.display().to_string())?,
        ),
        None => None,
    };
    let recorder = TraceRecorder::new(&names, tick_rate.round() as u32);
    let event_loop = EventLoop::new().map_err(|e| PlayError::NoDisplay(e.to_string()))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App::new(options, simulation, replay, recorder);
    event_loop
        .run_app(&mut app)
        .map_err(|e| PlayError::NoDisplay(e.to_string()))?;
    app.finish()
}

/// Records the game's parameters that changed from `before` (a value set,
/// a trigger fired) for the next recorded tick.
fn record_changes(recorder: &mut TraceRecorder, lead: &Controller, before: &[f32]) {
    let def = lead.definition();
    for ((p, &now), &was) in def.parameters().iter().zip(lead.parameters()).zip(before) {
        if !p.source.is_game() || now.to_bits() == was.to_bits() {
            continue;
        }
        match p.source.kind() {
            ParameterKind::Trigger => recorder.fire(&p.name),
            _ => recorder.set_param(&p.name, now),
        }
    }
}

/// The window's GPU side, created once the event loop is running.
struct Graphics {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Gpu,
    renderer: Renderer,
    overlay: OverlayPainter,
    panel: SimilarityPanel,
    egui_state: egui_winit::State,
}

/// Mouse drag state for orbiting.
#[derive(Default)]
struct Mouse {
    dragging: bool,
    last: Option<(f64, f64)>,
}

/// The running application.
struct App {
    options: PlayOptions,
    graphics: Option<Graphics>,
    simulation: Simulation,
    replay: Option<TracePlayer>,
    recorder: TraceRecorder,
    camera: FollowCamera,
    scene: Scene,
    scratch: ModelPose,
    held: Vec<String>,
    /// Whether each parameter binding was down at the last tick, so that a
    /// press acts once.
    pressed: Vec<bool>,
    /// The parameter values before a replayed tick set its own, so that
    /// `--record` keeps what the trace changed.
    before: Vec<f32>,
    mouse: Mouse,
    last_frame: Option<Instant>,
    accumulator: f64,
    paused: bool,
    slow: bool,
    step_once: bool,
    last_input: InputFrame,
    frame_ms: f32,
    tick_ms: f32,
    reload: Option<(notify::RecommendedWatcher, Receiver<()>)>,
    reload_error: Option<String>,
    pads: super::gamepad::Pads,
    error: Option<PlayError>,
    totals: Totals,
}

/// Running totals for the summary printed after `--exit-after-ticks`.
#[derive(Default)]
struct Totals {
    frames: u64,
    frame_time: Duration,
    tick_time: Duration,
}

impl App {
    fn new(
        options: PlayOptions,
        simulation: Simulation,
        replay: Option<TracePlayer>,
        recorder: TraceRecorder,
    ) -> App {
        let camera = FollowCamera::new(simulation.focus(1.0));
        let scratch = simulation.model_buffer();
        let reload = watch(&options.states);
        App {
            options,
            graphics: None,
            camera,
            scratch,
            simulation,
            replay,
            recorder,
            scene: Scene::default(),
            held: Vec::new(),
            pressed: Vec::new(),
            before: Vec::new(),
            mouse: Mouse::default(),
            last_frame: None,
            accumulator: 0.0,
            paused: false,
            slow: false,
            step_once: false,
            last_input: InputFrame::NEUTRAL,
            frame_ms: 0.0,
            tick_ms: 0.0,
            reload,
            reload_error: None,
            pads: super::gamepad::Pads::new(),
            error: None,
            totals: Totals::default(),
        }
    }

    /// Saves the recording and reports the first error, after the loop ends.
    fn finish(self) -> Result<(), PlayError> {
        if let Some(err) = self.error {
            return Err(err);
        }
        if let Some(path) = &self.options.record {
            self.recorder.trace().save(path)?;
        }
        if self.options.exit_after_ticks.is_some() {
            let t = &self.totals;
            let ticks = self.simulation.tick_count().max(1);
            eprintln!(
                "play: {} ticks in {} frames; mean frame {:.2} ms, mean simulation {:.4} ms per tick",
                self.simulation.tick_count(),
                t.frames,
                t.frame_time.as_secs_f64() * 1e3 / t.frames.max(1) as f64,
                t.tick_time.as_secs_f64() * 1e3 / ticks as f64,
            );
        }
        Ok(())
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, err: PlayError) {
        self.error.get_or_insert(err);
        event_loop.exit();
    }

    /// The input for the next tick, from the trace or the devices.
    fn next_input(&mut self) -> InputFrame {
        if let Some(trace) = &mut self.replay {
            let lead = self.simulation.lead_mut();
            self.before.clear();
            self.before.extend_from_slice(lead.parameters());
            // Made for this definition, so its parameters always apply.
            let next = trace.next_tick(lead);
            record_changes(&mut self.recorder, lead, &self.before);
            return next.ok().flatten().unwrap_or(InputFrame::NEUTRAL);
        }
        self.press_parameters();
        let lens = self.camera.lens;
        input::input_frame(
            self.simulation.bindings(),
            &self.held,
            self.pads.state(),
            |s| lens.screen_to_world_stick(s),
        )
    }

    /// Fires the triggers and flips the bools whose keys or gamepad buttons
    /// went down since the last tick, on the simulation and in the
    /// recording.
    fn press_parameters(&mut self) {
        let count = self.simulation.bindings().parameters.len();
        self.pressed.resize(count, false);
        for k in 0..count {
            let binding = &self.simulation.bindings().parameters[k];
            let pad = self.pads.state();
            let down = binding.pressed(
                |key| self.held.iter().any(|h| h == key),
                |button| pad.is_some_and(|p| p.held(button)),
            );
            if down && !self.pressed[k] {
                let (name, index) = (binding.name.clone(), binding.parameter);
                let lead = self.simulation.lead_mut();
                if lead.fire_trigger(name.as_str()).is_ok() {
                    self.recorder.fire(&name);
                } else {
                    let on = lead.parameters()[index] < 0.5;
                    if lead.set_bool(name.as_str(), on).is_ok() {
                        self.recorder.set_param(&name, f32::from(u8::from(on)));
                    }
                }
            }
            self.pressed[k] = down;
        }
    }

    /// Runs the ticks this frame owes; returns the interpolation fraction.
    fn advance(&mut self, elapsed: Duration) -> f32 {
        let dt = self.simulation.dt();
        let scale = if self.slow { SLOW_MOTION } else { 1.0 };
        if !self.paused {
            self.accumulator += elapsed.as_secs_f64() * scale;
        } else if std::mem::take(&mut self.step_once) {
            self.accumulator += dt;
        }
        let mut ran = 0;
        while self.accumulator >= dt && ran < MAX_TICKS_PER_FRAME {
            let input = self.next_input();
            let start = Instant::now();
            self.simulation.step(&input);
            self.totals.tick_time += start.elapsed();
            let ms = start.elapsed().as_secs_f32() * 1e3;
            self.tick_ms = smooth(self.tick_ms, ms);
            self.camera.follow(self.simulation.focus(1.0), dt);
            self.recorder.record(&input);
            self.last_input = input;
            self.accumulator -= dt;
            ran += 1;
        }
        if ran == MAX_TICKS_PER_FRAME {
            self.accumulator = self.accumulator.min(dt);
        }
        (self.accumulator / dt).clamp(0.0, 1.0) as f32
    }

    /// Picks up a saved states file: new bindings, or the error in the overlay.
    fn poll_reload(&mut self) {
        let Some((_, changes)) = &self.reload else {
            return;
        };
        if changes.try_iter().count() == 0 {
            return;
        }
        match self.simulation.reload(&self.options.states) {
            Ok(()) => self.reload_error = None,
            Err(err) => self.reload_error = Some(err.to_string()),
        }
    }

    fn mode(&self) -> String {
        let mut parts = Vec::new();
        if self.paused {
            parts.push("paused");
        }
        if self.slow {
            parts.push("slow motion");
        }
        if self.replay.is_some() {
            parts.push("replaying");
        }
        if self.options.record.is_some() {
            parts.push("recording");
        }
        if self.pads.connected() {
            parts.push("gamepad");
        }
        parts.join(", ")
    }

    /// Draws one frame (and the screenshot, when due).
    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        let now = Instant::now();
        let elapsed = self.last_frame.map_or(Duration::ZERO, |t| now - t);
        self.last_frame = Some(now);
        self.frame_ms = smooth(self.frame_ms, elapsed.as_secs_f32() * 1e3);
        if elapsed > Duration::ZERO {
            self.totals.frames += 1;
            self.totals.frame_time += elapsed;
        }
        self.pads.poll();
        self.poll_reload();
        let alpha = self.advance(elapsed);
        self.camera.apply(&mut self.scene);
        self.scene.origin = self.camera.target;
        self.simulation
            .write_scene(alpha, &mut self.scratch, &mut self.scene);
        let done = self
            .options
            .exit_after_ticks
            .is_some_and(|n| self.simulation.tick_count() >= n);
        let mode = self.mode();
        let info = OverlayInfo {
            status: self.simulation.status(),
            input: self.last_input,
            tick: self.simulation.tick_count(),
            frame_ms: self.frame_ms,
            tick_ms: self.tick_ms,
            characters: self.options.characters,
            mode: &mode,
            adapter: "",
            error: self.reload_error.as_deref(),
        };
        let Some(graphics) = &mut self.graphics else {
            return;
        };
        let adapter = graphics.gpu.describe();
        let info = OverlayInfo {
            adapter: &adapter,
            ..info
        };
        if done {
            if let Some(path) = self.options.screenshot.clone()
                && let Err(err) = graphics.screenshot(&self.scene, &info, &path)
            {
                self.fail(event_loop, err);
                return;
            }
            event_loop.exit();
            return;
        }
        graphics.present(&self.scene, &info);
    }

    /// Tracks held key codes (for the bindings) and handles the viewer's own keys.
    fn on_key(&mut self, event_loop: &ActiveEventLoop, event: &winit::event::KeyEvent) {
        let pressed = event.state == ElementState::Pressed;
        if let PhysicalKey::Code(code) = event.physical_key {
            let name = format!("{code:?}");
            self.held.retain(|k| *k != name);
            if pressed {
                self.held.push(name);
            }
        }
        if !pressed {
            return;
        }
        match &event.logical_key {
            Key::Named(NamedKey::Escape) => event_loop.exit(),
            Key::Character(c) => match c.to_lowercase().as_str() {
                "p" => self.paused = !self.paused,
                "n" => {
                    self.paused = true;
                    self.step_once = true;
                }
                "m" => self.slow = !self.slow,
                _ => {}
            },
            _ => {}
        }
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.graphics.is_some() {
            return;
        }
        match Graphics::new(event_loop, self.options.size, self.options.msaa) {
            Ok(graphics) => self.graphics = Some(graphics),
            Err(err) => self.fail(event_loop, err),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let consumed = self
            .graphics
            .as_mut()
            .is_some_and(|g| g.egui_state.on_window_event(&g.window, &event).consumed);
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(g) = &mut self.graphics {
                    g.resize(size.width, size.height);
                }
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            WindowEvent::KeyboardInput { event, .. } if !consumed => {
                self.on_key(event_loop, &event)
            }
            WindowEvent::Focused(false) => self.held.clear(),
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left | MouseButton::Right,
                ..
            } => {
                self.mouse.dragging = state == ElementState::Pressed && !consumed;
                self.mouse.last = None;
            }
            WindowEvent::CursorMoved { position, .. } if self.mouse.dragging => {
                if let Some((x, y)) = self.mouse.last {
                    let (dx, dy) = ((position.x - x) as f32, (position.y - y) as f32);
                    self.camera.orbit(-dx * 0.008, dy * 0.006);
                }
                self.mouse.last = Some((position.x, position.y));
            }
            WindowEvent::MouseWheel { delta, .. } if !consumed => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.camera.zoom(0.9f32.powf(lines));
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(g) = &self.graphics {
            g.window.request_redraw();
        }
    }
}

impl Graphics {
    fn new(
        event_loop: &ActiveEventLoop,
        (width, height): (u32, u32),
        msaa: Option<u32>,
    ) -> Result<Graphics, PlayError> {
        let attributes = Window::default_attributes()
            .with_title("clipgraph")
            .with_inner_size(winit::dpi::PhysicalSize::new(width, height));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| PlayError::NoDisplay(e.to_string()))?,
        );
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                Box::new(event_loop.owned_display_handle()),
            ));
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| GpuError::Surface(e.to_string()))?;
        let gpu = Gpu::open(&instance, Some(&surface))?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| GpuError::Surface("the adapter cannot present to this window".into()))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        if let Some(srgb) = caps.formats.iter().find(|f| f.is_srgb()) {
            config.format = *srgb;
        }
        config.present_mode = wgpu::PresentMode::AutoVsync;
        surface.configure(&gpu.device, &config);
        let samples = msaa.unwrap_or_else(|| gpu.default_samples());
        let renderer = Renderer::new(&gpu.device, config.format, samples);
        let overlay = OverlayPainter::new(&gpu.device, config.format);
        let egui_state = egui_winit::State::new(
            overlay.context().clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        Ok(Graphics {
            window,
            surface,
            config,
            gpu,
            renderer,
            overlay,
            panel: SimilarityPanel::default(),
            egui_state,
        })
    }

    fn resize(&mut self, width: u32, height: u32) {
        if width > 0 && height > 0 {
            self.config.width = width;
            self.config.height = height;
            self.surface.configure(&self.gpu.device, &self.config);
        }
    }

    /// Draws the scene and overlay into `view` of `size` pixels.
    fn draw(
        &mut self,
        scene: &Scene,
        info: &OverlayInfo<'_>,
        view: &wgpu::TextureView,
        size: (u32, u32),
    ) -> wgpu::CommandBuffer {
        self.renderer
            .prepare(&self.gpu.device, &self.gpu.queue, scene, size);
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        self.renderer.encode(&mut encoder, view);
        let raw = self.egui_state.take_egui_input(&self.window);
        let platform = self.overlay.paint(
            &self.gpu,
            &mut encoder,
            (view, size),
            raw,
            info,
            &mut self.panel,
        );
        self.egui_state
            .handle_platform_output(&self.window, platform);
        encoder.finish()
    }

    fn present(&mut self, scene: &Scene, info: &OverlayInfo<'_>) {
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(frame)
            | wgpu::CurrentSurfaceTexture::Suboptimal(frame) => frame,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.gpu.device, &self.config);
                return;
            }
            _ => return,
        };
        let view = frame
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let commands = self.draw(scene, info, &view, (self.config.width, self.config.height));
        self.gpu.queue.submit([commands]);
        self.window.pre_present_notify();
        self.gpu.queue.present(frame);
    }

    /// Draws the frame offscreen at the window's size and saves it as PNG.
    fn screenshot(
        &mut self,
        scene: &Scene,
        info: &OverlayInfo<'_>,
        path: &std::path::Path,
    ) -> Result<(), PlayError> {
        let size = (self.config.width, self.config.height);
        let offscreen = Offscreen::with_format(&self.gpu.device, size, self.config.format);
        let commands = self.draw(scene, info, offscreen.view(), size);
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("screenshot"),
            });
        offscreen.encode_copy(&mut encoder);
        self.gpu.queue.submit([commands, encoder.finish()]);
        let image = offscreen.read(&self.gpu)?;
        image.write_png(path).map_err(|e| PlayError::Screenshot {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }
}

/// Exponential smoothing for the overlay's timings: `s ← 0.9·s + 0.1·x`.
fn smooth(previous: f32, sample: f32) -> f32 {
    if previous == 0.0 {
        sample
    } else {
        previous * 0.9 + sample * 0.1
    }
}

/// Watches the states file's directory (editors often replace files on
/// save) and signals when the file itself changes.
fn watch(path: &std::path::Path) -> Option<(notify::RecommendedWatcher, Receiver<()>)> {
    use notify::Watcher;
    let (sender, receiver) = channel();
    let name = path.file_name()?.to_owned();
    let mut watcher = notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
        if let Ok(event) = event
            && (event.kind.is_modify() || event.kind.is_create())
            && event.paths.iter().any(|p| p.file_name() == Some(&name))
        {
            // The receiver lives as long as the app; a failed send means it is gone.
            let _ = sender.send(());
        }
    })
    .ok()?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    watcher
        .watch(dir, notify::RecursiveMode::NonRecursive)
        .ok()?;
    Some((watcher, receiver))
}
