//! Replaying a trace without a window: step the simulation, follow with the
//! camera, and render chosen ticks to pictures. Used by `clipgraph render`,
//! the rendering tests and the benchmarks.

use super::follow::FollowCamera;
use super::gpu::{Gpu, GpuError};
use super::offscreen::{Image, OFFSCREEN_FORMAT, Offscreen};
use super::overlay::{OverlayInfo, OverlayPainter, SimilarityPanel};
use super::renderer::Renderer;
use super::scene::Scene;
use super::simulation::Simulation;
use crate::fk::ModelPose;
use crate::machine::{InputFrame, TracePlayer};
use std::time::Instant;

/// A simulation, its camera and an offscreen target, advanced tick by tick.
pub struct HeadlessRun {
    gpu: Gpu,
    renderer: Renderer,
    offscreen: Offscreen,
    simulation: Simulation,
    camera: FollowCamera,
    inputs: TracePlayer,
    scene: Scene,
    scratch: ModelPose,
    follow: bool,
    overlay: Option<(OverlayPainter, SimilarityPanel)>,
    last_input: InputFrame,
    tick_ms: f32,
    frame_ms: f32,
    overlay_time: f64,
}

impl HeadlessRun {
    /// Prepares to replay `inputs` with `simulation`, rendering `size` pictures.
    /// Past the end of the trace the input is neutral.
    #[must_use]
    pub fn new(
        gpu: Gpu,
        simulation: Simulation,
        inputs: TracePlayer,
        size: (u32, u32),
    ) -> HeadlessRun {
        let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, gpu.default_samples());
        let offscreen = Offscreen::new(&gpu.device, size);
        let camera = FollowCamera::new(simulation.focus(1.0));
        let scratch = simulation.model_buffer();
        HeadlessRun {
            gpu,
            renderer,
            offscreen,
            simulation,
            camera,
            inputs,
            scene: Scene::default(),
            scratch,
            follow: true,
            overlay: None,
            last_input: InputFrame::NEUTRAL,
            tick_ms: 0.0,
            frame_ms: 0.0,
            overlay_time: 0.0,
        }
    }

    /// Steps until `tick` ticks have run (no-op if already there).
    pub fn advance_to(&mut self, tick: u64) {
        let dt = self.simulation.dt();
        while self.simulation.tick_count() < tick {
            // A player made for this definition sets its parameters
            // without fail.
            let input = self
                .inputs
                .next_tick(self.simulation.lead_mut())
                .ok()
                .flatten()
                .unwrap_or(InputFrame::NEUTRAL);
            let start = Instant::now();
            self.simulation.step(&input);
            self.tick_ms = start.elapsed().as_secs_f32() * 1e3;
            self.last_input = input;
            if self.follow {
                self.camera.follow(self.simulation.focus(1.0), dt);
            }
        }
    }

    /// Renders the current step.
    pub fn render(&mut self) -> Result<Image, GpuError> {
        let start = Instant::now();
        self.camera.apply(&mut self.scene);
        self.simulation
            .write_scene(1.0, &mut self.scratch, &mut self.scene);
        let size = self.offscreen.size();
        let (device, queue) = (&self.gpu.device, &self.gpu.queue);
        self.renderer.prepare(device, queue, &self.scene, size);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("offscreen"),
        });
        self.renderer.encode(&mut encoder, self.offscreen.view());
        if let Some((overlay, panel)) = &mut self.overlay {
            let adapter = self.gpu.describe();
            let info = OverlayInfo {
                status: self.simulation.status(),
                input: self.last_input,
                tick: self.simulation.tick_count(),
                frame_ms: self.frame_ms,
                tick_ms: self.tick_ms,
                characters: self.simulation.character_count(),
                mode: "rendering offscreen",
                adapter: &adapter,
                error: None,
            };
            let target = (self.offscreen.view(), size);
            // egui sizes new windows in an invisible first pass; run it once more to show them.
            for _ in 0..2 {
                self.overlay_time += 1.0;
                let raw = OverlayPainter::headless_input(size, self.overlay_time);
                overlay.paint(&self.gpu, &mut encoder, target, raw, &info, panel);
            }
        }
        self.offscreen.encode_copy(&mut encoder);
        self.gpu.queue.submit([encoder.finish()]);
        let image = self.offscreen.read(&self.gpu);
        self.frame_ms = start.elapsed().as_secs_f32() * 1e3;
        image
    }

    /// Draws the egui overlay (state, transition, timings) over the
    /// pictures, as the window does.
    pub fn set_overlay(&mut self, overlay: bool) {
        self.overlay = overlay.then(|| {
            (
                OverlayPainter::new(&self.gpu.device, OFFSCREEN_FORMAT),
                SimilarityPanel::default(),
            )
        });
    }

    /// Draws with `samples` MSAA samples per pixel (1 or 4) instead of the
    /// adapter's default.
    pub fn set_samples(&mut self, samples: u32) {
        self.renderer = Renderer::new(&self.gpu.device, OFFSCREEN_FORMAT, samples);
    }

    /// Whether the camera follows the first character (the default) or stays put.
    pub fn set_follow(&mut self, follow: bool) {
        self.follow = follow;
    }

    /// The camera, to adjust the view before rendering.
    pub fn camera_mut(&mut self) -> &mut FollowCamera {
        &mut self.camera
    }
}
