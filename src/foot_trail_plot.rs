//! A picture of the feet from above: each toe's path over some ticks of a
//! replay, drawn once as the blends leave it and once with the feet locked,
//! side by side, so that a sliding foot shows as a smeared trail and a
//! planted one as a dot.
//!
//! ```text
//!   z │   ·····●●●●●●·····           z │   ·····●      ·····
//!     │  (toe sliding on the floor)     │  (toe held, then a step)
//!     └──────────────────── x           └──────────────────── x
//!   ● on the floor (within 2.5 cm)   · in the air
//! ```

use crate::heatmap::{FONT, register_font, render_png};
use crate::tradeoff_plot::{PlotError, draw_error, draw_legend, floor_chart};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One toe's path: where it is on the floor plane (x, z) each tick, and
/// whether it is within the skating band of its floor then.
#[derive(Debug, Clone, PartialEq)]
pub struct ToeTrail {
    /// The toe joint's name.
    pub name: String,
    /// `(x, z, on the floor)` per tick, metres.
    pub points: Vec<(f64, f64, bool)>,
}

/// One panel: a title and the toes' trails.
#[derive(Debug, Clone, PartialEq)]
pub struct TrailPanel {
    /// What the panel shows ("without foot locking").
    pub title: String,
    /// The trails, one per toe.
    pub toes: Vec<ToeTrail>,
}

/// The picture's size in pixels.
const SIZE: (u32, u32) = (1400, 700);

/// The colours of the toes, in order.
const COLOURS: [RGBColor; 4] = [BLUE, RED, GREEN, MAGENTA];

/// Draws the panels side by side, on one scale, as a PNG.
pub fn foot_trail_png(panels: &[TrailPanel], title: &str) -> Result<Vec<u8>, PlotError> {
    if !register_font() {
        return Err(PlotError::Draw("the embedded font does not load".into()));
    }
    let bounds = Bounds::of(panels);
    render_png(SIZE, |root| {
        root.fill(&WHITE).map_err(draw_error)?;
        let root = root
            .titled(title, (FONT, 20))
            .map_err(draw_error)?
            .margin(4, 8, 8, 8);
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (panel, area) in panels.iter().zip(&areas) {
            draw_panel(area, panel, &bounds)?;
        }
        root.present().map_err(draw_error)
    })
}

/// One scale for every panel: the points' extent with a margin, square.
struct Bounds {
    x: (f64, f64),
    z: (f64, f64),
}

impl Bounds {
    fn of(panels: &[TrailPanel]) -> Bounds {
        let points = panels.iter().flat_map(|p| &p.toes).flat_map(|t| &t.points);
        let (mut x, mut z) = ((f64::MAX, f64::MIN), (f64::MAX, f64::MIN));
        for &(px, pz, _) in points {
            x = (x.0.min(px), x.1.max(px));
            z = (z.0.min(pz), z.1.max(pz));
        }
        let half = ((x.1 - x.0).max(z.1 - z.0) * 0.55).max(0.1);
        let (cx, cz) = (0.5 * (x.0 + x.1), 0.5 * (z.0 + z.1));
        Bounds {
            x: (cx - half, cx + half),
            z: (cz - half, cz + half),
        }
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &TrailPanel,
    bounds: &Bounds,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let mut chart = floor_chart(area, &panel.title, bounds.x, bounds.z)?;
    for (toe, colour) in panel.toes.iter().zip(COLOURS.iter().cycle()) {
        let path: Vec<(f64, f64)> = toe.points.iter().map(|&(x, z, _)| (x, z)).collect();
        chart
            .draw_series(std::iter::once(PathElement::new(path, colour.mix(0.35))))
            .map_err(draw_error)?
            .label(format!("{} (dots: on the floor)", toe.name))
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
        let planted = toe.points.iter().filter(|p| p.2);
        chart
            .draw_series(planted.map(|&(x, z, _)| Circle::new((x, z), 3, colour.filled())))
            .map_err(draw_error)?;
    }
    draw_legend(&mut chart)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_a_png_of_two_panels() {
        let trail = |dx: f64| ToeTrail {
            name: "LeftToeBase".into(),
            points: (0..30)
                .map(|t| (f64::from(t) * dx, 0.1, t % 10 < 5))
                .collect(),
        };
        let panels = [
            TrailPanel {
                title: "sliding".into(),
                toes: vec![trail(0.02)],
            },
            TrailPanel {
                title: "still".into(),
                toes: vec![trail(0.0)],
            },
        ];
        let png = foot_trail_png(&panels, "test").unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert!(png.len() > 5_000, "a picture with lines and dots");
    }
}
