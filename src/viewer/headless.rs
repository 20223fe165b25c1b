//! Replaying a trace without a window: step the simulation, follow with the
//! camera, and render chosen ticks to pictures. Used by `clipgraph render`
//! and the rendering tests.

use super::follow::FollowCamera;
use super::gpu::{Gpu, GpuError};
use super::offscreen::{Image, Offscreen, OFFSCREEN_FORMAT};
use super::renderer::Renderer;
use super::scene::Scene;
use super::simulation::Simulation;
use super::trace::InputTrace;
use crate::fk::ModelPose;

/// MSAA samples used offscreen.
const SAMPLES: u32 = 4;

/// A simulation, its camera and an offscreen target, advanced tick by tick.
pub struct HeadlessRun {
    gpu: Gpu,
    renderer: Renderer,
    offscreen: Offscreen,
    simulation: Simulation,
    camera: FollowCamera,
    trace: InputTrace,
    scene: Scene,
    scratch: ModelPose,
    follow: bool,
}

impl HeadlessRun {
    /// Prepares to replay `trace` with `simulation`, rendering `size` pictures.
    #[must_use]
    pub fn new(gpu: Gpu, simulation: Simulation, trace: InputTrace, size: (u32, u32)) -> HeadlessRun {
        let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, SAMPLES);
        let offscreen = Offscreen::new(&gpu.device, size);
        let camera = FollowCamera::new(simulation.focus(1.0));
        let scratch = simulation.model_buffer();
        HeadlessRun {
            gpu,
            renderer,
            offscreen,
            simulation,
            camera,
            trace,
            scene: Scene::default(),
            scratch,
            follow: true,
        }
    }

    /// The tick the simulation has reached.
    #[must_use]
    pub fn tick(&self) -> u64 {
        self.simulation.tick_count()
    }

    /// Steps until `tick` ticks have run (no-op if already there).
    pub fn advance_to(&mut self, tick: u64) {
        let dt = f64::from(self.simulation.dt());
        while self.simulation.tick_count() < tick {
            let input = self.trace.input(self.simulation.tick_count());
            self.simulation.step(&input);
            if self.follow {
                self.camera.follow(self.simulation.focus(1.0), dt);
            }
        }
    }

    /// Renders the current step.
    pub fn render(&mut self) -> Result<Image, GpuError> {
        self.camera.apply(&mut self.scene);
        self.simulation
            .write_scene(1.0, &mut self.scratch, &mut self.scene);
        self.offscreen
            .render(&self.gpu, &mut self.renderer, &self.scene)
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
