//! The egui overlay: what the simulation is doing and how fast.

use super::input::InputFrame;
use super::simulation::Status;

/// Everything the overlay shows for one frame.
pub struct OverlayInfo<'a> {
    /// The first character's status.
    pub status: Status,
    /// The input of the last tick, world terms.
    pub input: InputFrame,
    /// Ticks run so far.
    pub tick: u64,
    /// Smoothed frame time, ms.
    pub frame_ms: f32,
    /// Smoothed simulation CPU time per tick, ms.
    pub tick_ms: f32,
    /// Number of characters.
    pub characters: usize,
    /// Paused, slow motion, replaying, recording.
    pub mode: &'a str,
    /// The adapter in use.
    pub adapter: &'a str,
    /// The last hot-reload error, if the states file is broken.
    pub error: Option<&'a str>,
}

/// Draws the overlay panel.
pub fn show(ctx: &egui::Context, info: &OverlayInfo<'_>) {
    egui::Window::new("clipgraph")
        .default_pos([12.0, 12.0])
        .resizable(false)
        .show(ctx, |ui| {
            ui.label(format!(
                "state: {}   speed {:.2} m/s",
                info.status.state, info.status.speed
            ));
            ui.label("transition: none in flight");
            ui.horizontal(|ui| {
                ui.label(format!(
                    "stick ({:+.2}, {:+.2})  buttons {:#06b}",
                    info.input.stick.x, info.input.stick.y, info.input.buttons
                ));
                stick_widget(ui, info.input.stick);
            });
            ui.label(format!(
                "frame {:.1} ms   tick {:.3} ms   tick #{}",
                info.frame_ms, info.tick_ms, info.tick
            ));
            ui.label(format!("{} character(s)   {}", info.characters, info.mode));
            ui.small(info.adapter);
            ui.small(
                "WASD/arrows move, Shift run, P pause, N step, M slow, drag orbit, wheel zoom",
            );
            if let Some(error) = info.error {
                ui.colored_label(
                    egui::Color32::from_rgb(220, 60, 50),
                    format!("states file: {error}"),
                );
            }
        });
}

/// A small circle with a dot where the stick points (world x right, z up).
fn stick_widget(ui: &mut egui::Ui, stick: glam::Vec2) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(36.0, 36.0), egui::Sense::hover());
    let painter = ui.painter();
    let centre = rect.center();
    painter.circle_stroke(centre, 16.0, egui::Stroke::new(1.0, egui::Color32::GRAY));
    let dot = centre + egui::vec2(stick.x, -stick.y) * 16.0;
    painter.circle_filled(dot, 3.5, egui::Color32::from_rgb(240, 150, 60));
}

/// Runs the overlay's egui pass and paints it over a rendered frame; shared
/// by the window and headless rendering.
pub struct OverlayPainter {
    ctx: egui::Context,
    renderer: egui_wgpu::Renderer,
}

impl OverlayPainter {
    /// A painter for targets of `format`.
    #[must_use]
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> OverlayPainter {
        OverlayPainter {
            ctx: egui::Context::default(),
            renderer: egui_wgpu::Renderer::new(
                device,
                format,
                egui_wgpu::RendererOptions::default(),
            ),
        }
    }

    /// The egui context, for the window's input handling.
    #[must_use]
    pub fn context(&self) -> &egui::Context {
        &self.ctx
    }

    /// Input for a target of `size` pixels with no devices (headless), at
    /// `time` seconds (advance it so that egui's fade-ins complete).
    #[must_use]
    pub fn headless_input(size: (u32, u32), time: f64) -> egui::RawInput {
        egui::RawInput {
            time: Some(time),
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(size.0 as f32, size.1 as f32),
            )),
            ..Default::default()
        }
    }

    /// Lays the overlay out and records its drawing into `view` (loading, not
    /// clearing, what is there). Returns what egui asks of the platform.
    pub fn paint(
        &mut self,
        gpu: &super::gpu::Gpu,
        encoder: &mut wgpu::CommandEncoder,
        target: (&wgpu::TextureView, (u32, u32)),
        raw: egui::RawInput,
        info: &OverlayInfo<'_>,
    ) -> egui::PlatformOutput {
        let (view, size) = target;
        let (device, queue) = (&gpu.device, &gpu.queue);
        let output = self.ctx.run_pass(raw, |ctx| show(ctx, info));
        let primitives = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [size.0, size.1],
            pixels_per_point: output.pixels_per_point,
        };
        let mut textures = output.textures_delta;
        // Texture uploads are independent of each other, so map order does not matter.
        for (id, deltas) in &textures.set {
            for delta in deltas {
                self.renderer.update_texture(device, queue, *id, delta);
            }
        }
        let extra = self
            .renderer
            .update_buffers(device, queue, encoder, &primitives, &screen);
        queue.submit(extra);
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("overlay"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.renderer
                .render(&mut pass.forget_lifetime(), &primitives, &screen);
        }
        for id in &textures.free {
            self.renderer.free_texture(id);
        }
        textures.clear();
        output.platform_output
    }
}
