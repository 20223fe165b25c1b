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
            ui.label(format!("state: {}   speed {:.2} m/s", info.status.state, info.status.speed));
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
            ui.small("WASD/arrows move, Shift run, P pause, N step, M slow, drag orbit, wheel zoom");
            if let Some(error) = info.error {
                ui.colored_label(egui::Color32::from_rgb(220, 60, 50), format!("states file: {error}"));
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
