//! A picture of matched locomotion from above: for each replay, the path
//! the stick asked for (its velocity integrated), the simulated root that
//! springs toward it, and the character's root, so that how closely the
//! matched motion follows the stick shows at a glance.
//!
//! ```text
//!   z │  ─ ─ ─ desired (stick · max speed, integrated)
//!     │  ─────  simulated root (the springs)
//!     │  ━━━━━  character root (matched clips, pulled toward it)
//!     └──────────────────── x
//! ```

use crate::heatmap::{FONT, register_font, render_png};
use crate::tradeoff_plot::{PlotError, draw_error, draw_legend, floor_chart};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One replay's paths on the floor, `(x, z)` metres per tick.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PathPanel {
    /// What the panel shows (the trace's name).
    pub title: String,
    /// The stick's desired velocity, integrated from where the matching
    /// state was entered.
    pub desired: Vec<(f64, f64)>,
    /// The simulated root (ticks in a matching state only).
    pub simulated: Vec<(f64, f64)>,
    /// The character's root frame.
    pub root: Vec<(f64, f64)>,
}

/// The picture's size in pixels for `n` panels.
fn size(n: usize) -> (u32, u32) {
    (560 * n.max(1) as u32, 620)
}

/// Draws the panels side by side, each on its own square scale, as a PNG.
pub fn path_png(panels: &[PathPanel], title: &str) -> Result<Vec<u8>, PlotError> {
    if !register_font() {
        return Err(PlotError::Draw("the embedded font does not load".into()));
    }
    render_png(size(panels.len()), |root| {
        root.fill(&WHITE).map_err(draw_error)?;
        let root = root
            .titled(title, (FONT, 20))
            .map_err(draw_error)?
            .margin(4, 8, 8, 8);
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (panel, area) in panels.iter().zip(&areas) {
            draw_panel(area, panel)?;
        }
        root.present().map_err(draw_error)
    })
}

/// A square extent around every point, with a margin.
fn bounds(panel: &PathPanel) -> ((f64, f64), (f64, f64)) {
    let all = panel
        .desired
        .iter()
        .chain(&panel.simulated)
        .chain(&panel.root);
    let (mut x, mut z) = ((f64::MAX, f64::MIN), (f64::MAX, f64::MIN));
    for &(px, pz) in all {
        x = (x.0.min(px), x.1.max(px));
        z = (z.0.min(pz), z.1.max(pz));
    }
    if x.0 > x.1 {
        return ((-1.0, 1.0), (-1.0, 1.0));
    }
    let half = ((x.1 - x.0).max(z.1 - z.0) * 0.55).max(0.5);
    let (cx, cz) = (0.5 * (x.0 + x.1), 0.5 * (z.0 + z.1));
    ((cx - half, cx + half), (cz - half, cz + half))
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &PathPanel,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let (x, z) = bounds(panel);
    let mut chart = floor_chart(area, &panel.title, x, z)?;
    let grey = RGBColor(120, 120, 120);
    let lines = [
        (
            &panel.desired,
            grey.mix(0.8).stroke_width(1),
            "desired (stick × max speed)",
        ),
        (
            &panel.simulated,
            BLUE.mix(0.7).stroke_width(2),
            "simulated root",
        ),
        (&panel.root, RED.mix(0.9).stroke_width(2), "character root"),
    ];
    for (points, style, label) in lines {
        chart
            .draw_series(std::iter::once(PathElement::new(points.clone(), style)))
            .map_err(draw_error)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    }
    draw_legend(&mut chart)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_a_png_of_three_paths() {
        let line = |dz: f64| (0..60).map(|t| (0.0, f64::from(t) * dz)).collect();
        let panel = PathPanel {
            title: "straight".into(),
            desired: line(0.03),
            simulated: line(0.028),
            root: line(0.027),
        };
        let png = path_png(&[panel.clone(), panel], "paths").unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
}
