//! The egui overlay: what the state machine is doing and how fast, and a
//! heatmap of the similarity matrix behind the transition in flight.

use super::simulation::{Status, Trajectories};
use crate::machine::bindings::ButtonInput;
use crate::machine::{Definition, InputFrame, ParameterKind, TransitionInFlight};
use crate::similarity::SimilarityMatrix;

/// Everything the overlay shows for one frame.
pub struct OverlayInfo<'a> {
    /// The first character's status.
    pub status: Status<'a>,
    /// The input of the last tick, world terms.
    pub input: InputFrame,
    /// Ticks run so far.
    pub tick: u64,
    /// Smoothed frame time, ms.
    pub frame_ms: f32,
    /// Smoothed simulation CPU time per tick (all characters), ms.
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

/// Draws the overlay: the status panel and, during a transition, the
/// similarity panel.
pub fn show(ctx: &egui::Context, info: &OverlayInfo<'_>, panel: &mut SimilarityPanel) {
    egui::Window::new("clipgraph")
        .default_pos([12.0, 12.0])
        .resizable(false)
        .show(ctx, |ui| status_panel(ui, info));
    if let Some(transition) = &info.status.transition {
        // At the top right: the status panel grows with the parameters.
        let right = ctx.content_rect().right() - 12.0;
        egui::Window::new("similarity")
            .pivot(egui::Align2::RIGHT_TOP)
            .default_pos([right, 12.0])
            .resizable(false)
            .show(ctx, |ui| panel.show(ui, transition, info.status.definition));
    }
}

fn status_panel(ui: &mut egui::Ui, info: &OverlayInfo<'_>) {
    let status = &info.status;
    ui.label(format!(
        "state: {}   speed {:.2} m/s",
        status.state, status.speed
    ));
    match &status.transition {
        Some(t) => {
            let states = status.definition.states();
            ui.label(format!(
                "transition: {} -> {}  cost {:.3}  {} ({:.2} s in)",
                states[t.event.from].name,
                states[t.event.to].name,
                t.event.cost,
                t.event.blend.name(),
                t.elapsed
            ));
        }
        None => {
            ui.label("transition: none in flight");
        }
    }
    ui.horizontal(|ui| {
        ui.label(format!(
            "stick ({:+.2}, {:+.2})  buttons {:#06b}",
            info.input.stick.x, info.input.stick.y, info.input.buttons.0
        ));
        stick_widget(ui, info.input.stick);
    });
    parameters(ui, status);
    blend_space(ui, status);
    layers(ui, status);
    notifies(ui, status);
    if let Some(t) = &status.trajectories {
        trajectories(ui, status.definition, t);
    }
    ui.label(format!(
        "frame {:.1} ms   simulation {:.3} ms/tick   tick #{}",
        info.frame_ms, info.tick_ms, info.tick
    ));
    ui.label(format!("{} character(s)   {}", info.characters, info.mode));
    ui.small(info.adapter);
    ui.small("WASD/arrows move, Shift run, P pause, N step, M slow, drag orbit, wheel zoom");
    ui.small("the keys after a game parameter fire its trigger or flip its bool");
    if let Some(error) = info.error {
        ui.colored_label(
            egui::Color32::from_rgb(220, 60, 50),
            format!("states file not reloaded:\n{error}"),
        );
    }
}

/// Every parameter with its value: the derived ones as the last tick saw
/// them, the game's as set, with the keys that press them.
fn parameters(ui: &mut egui::Ui, status: &Status<'_>) {
    let def = status.definition;
    for (i, (p, value)) in def.parameters().iter().zip(status.parameters).enumerate() {
        let shown = match p.source.kind() {
            ParameterKind::Float => format!("{value:+.2}"),
            ParameterKind::Bool => if *value >= 0.5 { "on" } else { "off" }.to_owned(),
            ParameterKind::Trigger => if *value >= 0.5 { "set" } else { "-" }.to_owned(),
        };
        let keys: Vec<String> = def
            .bindings()
            .parameters
            .iter()
            .filter(|b| b.parameter == i)
            .flat_map(|b| &b.sources)
            .map(|s| match s {
                ButtonInput::Key(k) => k.clone(),
                ButtonInput::Gamepad(g) => format!("{g:?}"),
            })
            .collect();
        let from = if p.source.is_game() { "game" } else { "input" };
        let keys = if keys.is_empty() {
            String::new()
        } else {
            format!(": {}", keys.join("/"))
        };
        ui.monospace(format!(
            "{:<10} {shown:>6}  {}, {from}{keys}",
            p.name,
            p.source.kind()
        ));
    }
}

/// In a blend-space state, where the blend is and how much each clip weighs.
fn blend_space(ui: &mut egui::Ui, status: &Status<'_>) {
    let Some(b) = &status.blend else { return };
    let def = status.definition;
    let clips = def.clips();
    let two_d = def
        .state_index(status.state)
        .and_then(|i| def.states()[i].blend.as_ref())
        .is_some_and(|s| s.parameter_y.is_some());
    let at = if two_d {
        format!("({:.2}, {:.2})", b.position.x, b.position.y)
    } else {
        format!("{:.2}", b.position.x)
    };
    ui.label(format!("blend space at {at}, phase {:.2}", b.phase));
    for (clip, frame, weight) in b.clips.iter().filter(|c| c.2 > 0.0) {
        ui.monospace(format!(
            "  {:<14} {weight:>4.2}  frame {frame:>6.1}",
            clips[*clip].name
        ));
    }
}

/// The animation layers, bottom first, with their state and the weight shown.
fn layers(ui: &mut egui::Ui, status: &Status<'_>) {
    let defs = status.definition.overlays();
    if defs.is_empty() {
        return;
    }
    ui.label("layers (bottom first):");
    for (def, player) in defs.iter().zip(status.layers) {
        ui.monospace(format!(
            "  {:<10} {:>4.2}  {}",
            def.name,
            player.weight,
            def.states[player.state()].name
        ));
    }
}

/// The last few notifies: footsteps and the clips' own markers.
fn notifies(ui: &mut egui::Ui, status: &Status<'_>) {
    if status.notifies.is_empty() {
        return;
    }
    ui.label("notifies (tick, name, clip frame):");
    for n in status.notifies {
        ui.monospace(format!("  {n}"));
    }
}

/// A matching state's trajectories from above, the character at the
/// centre facing up: the stick's simulated path (orange) and the playing
/// clip's own (blue) a second ahead, with the last search.
fn trajectories(ui: &mut egui::Ui, def: &Definition, t: &Trajectories) {
    if let Some(s) = t.last_search {
        ui.label(format!(
            "match: tick {} {} frame {} cost {:.3}{}",
            s.tick,
            def.clips()[s.clip].name,
            s.frame,
            s.cost,
            if s.jumped { " (jumped)" } else { "" }
        ));
    }
    let (rect, _) = ui.allocate_exact_size(egui::vec2(120.0, 120.0), egui::Sense::hover());
    let painter = ui.painter();
    let centre = rect.center();
    // Two metres ahead fills the radius; the character's left is screen left.
    let scale = 25.0;
    let to_screen = |p: glam::Vec2| centre + egui::vec2(-p.x, -p.y) * scale;
    painter.rect_stroke(
        rect,
        2.0,
        egui::Stroke::new(1.0, egui::Color32::GRAY),
        egui::StrokeKind::Inside,
    );
    painter.arrow(
        centre,
        egui::vec2(0.0, -10.0),
        egui::Stroke::new(2.0, egui::Color32::WHITE),
    );
    for (path, colour) in [
        (&t.desired, egui::Color32::from_rgb(240, 150, 60)),
        (&t.matched, egui::Color32::from_rgb(90, 170, 240)),
    ] {
        let points: Vec<egui::Pos2> = std::iter::once(centre)
            .chain(path.iter().map(|&p| to_screen(p)))
            .collect();
        painter.add(egui::Shape::line(
            points.clone(),
            egui::Stroke::new(1.5, colour),
        ));
        for p in &points[1..] {
            painter.circle_filled(*p, 2.5, colour);
        }
    }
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

/// Largest side of the heatmap texture; bigger matrices are subsampled.
const HEATMAP_MAX: usize = 256;
/// Side of the (square, stretched) heatmap on screen, points.
const HEATMAP_SIZE: f32 = 220.0;

/// The heatmap of a similarity matrix, kept as a texture until the matrix changes.
#[derive(Default)]
pub struct SimilarityPanel {
    texture: Option<(MatrixKey, egui::TextureHandle)>,
}

/// Which matrix a texture shows: its address, shape and clips.
type MatrixKey = (usize, usize, usize, usize, usize);

impl SimilarityPanel {
    /// Shows the heatmap of the transition's matrix with the chosen pair
    /// marked and the searched window outlined.
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        transition: &TransitionInFlight<'_>,
        definition: &Definition,
    ) {
        let matrix = transition.matrix;
        let event = &transition.event;
        let key = (
            std::ptr::from_ref(matrix) as usize,
            matrix.rows().len(),
            matrix.cols().len(),
            event.source_clip,
            event.target_clip,
        );
        if self.texture.as_ref().is_none_or(|(k, _)| *k != key) {
            let image = heatmap(matrix);
            let handle = ui
                .ctx()
                .load_texture("similarity", image, egui::TextureOptions::NEAREST);
            self.texture = Some((key, handle));
        }
        let Some((_, texture)) = &self.texture else {
            return;
        };
        ui.label(format!(
            "clip {} (down) -> {} (across), bright = similar\nchosen frames {} -> {}",
            definition.clips()[event.source_clip].name,
            definition.clips()[event.target_clip].name,
            event.source_frame,
            event.target_frame
        ));
        let (rows, cols) = (matrix.rows(), matrix.cols());
        ui.small(format!(
            "{} source frames x {} target frames",
            rows.len(),
            cols.len()
        ));
        let size = egui::vec2(HEATMAP_SIZE, HEATMAP_SIZE);
        let response = ui.add(egui::Image::new((texture.id(), size)));
        let rect = response.rect;
        let at = |row: usize, col: usize| {
            let u = (col.saturating_sub(cols.start) as f32 + 0.5) / cols.len().max(1) as f32;
            let v = (row.saturating_sub(rows.start) as f32 + 0.5) / rows.len().max(1) as f32;
            rect.min + egui::vec2(u * rect.width(), v * rect.height())
        };
        let painter = ui.painter();
        let w = &event.window;
        let last_source = (w.first_source + w.look_ahead).min(rows.end.saturating_sub(1));
        let window = egui::Rect::from_two_pos(
            at(w.first_source, w.entry.0),
            at(last_source, w.entry.1.saturating_sub(1)),
        );
        painter.rect_stroke(
            window.expand(1.0),
            0.0,
            egui::Stroke::new(1.0, egui::Color32::from_rgb(120, 200, 255)),
            egui::StrokeKind::Outside,
        );
        let chosen = at(event.source_frame, event.target_frame);
        let red = egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 60, 60));
        painter.circle_stroke(chosen, 5.0, red);
        painter.line_segment(
            [
                egui::pos2(rect.left(), chosen.y),
                egui::pos2(chosen.x - 6.0, chosen.y),
            ],
            red,
        );
        painter.line_segment(
            [
                egui::pos2(chosen.x, rect.top()),
                egui::pos2(chosen.x, chosen.y - 6.0),
            ],
            red,
        );
    }
}

/// Colours a matrix: low cost bright (yellow), high cost dark (blue), with
/// costs normalised between the minimum and the 95th percentile.
fn heatmap(matrix: &SimilarityMatrix) -> egui::ColorImage {
    let (rows, cols) = (matrix.rows().len(), matrix.cols().len());
    let step = rows.max(cols).div_ceil(HEATMAP_MAX).max(1);
    let (h, w) = (rows.div_ceil(step).max(1), cols.div_ceil(step).max(1));
    let costs = matrix.costs();
    let mut finite: Vec<f32> = costs.iter().copied().filter(|c| c.is_finite()).collect();
    finite.sort_by(f32::total_cmp);
    let lo = finite.first().copied().unwrap_or(0.0);
    let hi = finite.get(finite.len() * 95 / 100).copied().unwrap_or(1.0);
    let span = (hi - lo).max(1e-6);
    let mut pixels = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let c = costs
                .get(y * step * cols + x * step)
                .copied()
                .unwrap_or(f32::INFINITY);
            pixels.push(ramp(1.0 - ((c - lo) / span).clamp(0.0, 1.0)));
        }
    }
    egui::ColorImage::new([w, h], pixels)
}

/// A dark-blue → teal → yellow colour ramp for `t` in 0..1.
fn ramp(t: f32) -> egui::Color32 {
    let t = if t.is_finite() { t } else { 0.0 };
    let r = (255.0 * (1.6 * t - 0.6).clamp(0.0, 1.0)) as u8;
    let g = (255.0 * (0.15 + 0.85 * t)) as u8;
    let b = (255.0 * (0.45 + 0.3 * (1.0 - t) - 0.45 * t * t).clamp(0.0, 1.0)) as u8;
    egui::Color32::from_rgb(r, g, b)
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
        panel: &mut SimilarityPanel,
    ) -> egui::PlatformOutput {
        let (view, size) = target;
        let (device, queue) = (&gpu.device, &gpu.queue);
        let output = self.ctx.run_pass(raw, |ctx| show(ctx, info, panel));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machine::Buttons;
    use crate::viewer::simulation::Simulation;

    #[test]
    fn heatmap_has_a_pixel_per_frame_pair_and_the_cheapest_is_brightest() {
        let dir = tempfile::tempdir().unwrap();
        let states = crate::viewer::demo::write_demo(dir.path()).unwrap();
        let mut sim = Simulation::load(&states, 1).unwrap();
        let forward = InputFrame::new(glam::Vec2::Y, Buttons::NONE);
        let mut ticks = 0;
        while sim.status().transition.is_none() {
            sim.step(&forward);
            ticks += 1;
            assert!(ticks < 300, "the demo starts walking");
        }
        let matrix = sim.status().transition.unwrap().matrix;
        let image = heatmap(matrix);
        assert_eq!(image.size, [matrix.cols().len(), matrix.rows().len()]);
        let best = matrix.argmin();
        let at = |i: usize, j: usize| {
            let (r, c) = (i - matrix.rows().start, j - matrix.cols().start);
            image.pixels[r * image.size[0] + c]
        };
        let lightness = |c: egui::Color32| u32::from(c.r()) + u32::from(c.g()) + u32::from(c.b());
        let brightest = image.pixels.iter().map(|c| lightness(*c)).max().unwrap();
        assert_eq!(lightness(at(best.i, best.j)), brightest);
    }

    #[test]
    fn ramp_runs_from_dark_to_bright() {
        let lightness = |c: egui::Color32| u32::from(c.r()) + u32::from(c.g()) + u32::from(c.b());
        assert!(lightness(ramp(0.0)) < lightness(ramp(0.5)));
        assert!(lightness(ramp(0.5)) < lightness(ramp(1.0)));
        assert_eq!(ramp(f32::NAN), ramp(0.0));
    }
}
