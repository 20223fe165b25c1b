//! A picture of the wait-penalty trade-off: for each penalty λ, how long
//! transitions take to answer (median and 95th percentile, ticks) against
//! how rough their seams are and how much the feet skate inside blends.
//!
//! ```text
//!   delay │ ▲ p95                       delay │ ▲
//!  (ticks)│  ╲  λ=0                    (ticks)│  ╲        │ 1.5 × clips' own
//!         │ ● ╲▲__                            │ ●  ╲▲__   │
//!         │  ●____●  median                   │  ●___●    │
//!         └──────────────── worst seam        └────────────── in-blend skating
//! ```
//!
//! Drawn with plotters on a bitmap, with the embedded font of
//! [`crate::heatmap`].

use crate::heatmap::{FONT, register_font, render_png};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One penalty's figures, pooled over the replays.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TradeoffPoint {
    /// The wait penalty every transition was given.
    pub penalty: f64,
    /// The median response delay, ticks.
    pub delay_median: f64,
    /// The 95th percentile response delay, ticks.
    pub delay_p95: f64,
    /// The worst seam: the largest acceleration change of a transition
    /// relative to its floor (the clips' own over the same frames).
    pub worst_seam: f64,
    /// Foot skating inside blend windows, cm/s.
    pub skating_in_blends: f64,
    /// The clips' own foot skating, cm/s.
    pub skating_clips: f64,
}

/// Why a trade-off picture could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Plotters failed to draw.
    #[error("drawing the plot failed: {0}")]
    Draw(String),
    /// The PNG could not be encoded.
    #[error("encoding the plot failed: {0}")]
    Encode(#[from] png::EncodingError),
}

/// A plotters failure as a [`PlotError`] (every plot of the crate's own
/// uses it).
pub(crate) fn draw_error(e: impl std::fmt::Display) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// A chart over the floor in metres.
pub(crate) type FloorChart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A panel of the floor seen from above, world x across and z up, with its
/// title and labelled mesh: what the foot-trail and path plots draw on.
pub(crate) fn floor_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    x: (f64, f64),
    z: (f64, f64),
) -> Result<FloorChart<'a, DB>, PlotError>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 18))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(x.0..x.1, z.0..z.1)
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .x_desc("world x (m)")
        .y_desc("world z (m)")
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .draw()
        .map_err(draw_error)?;
    Ok(chart)
}

/// Draws a chart's series labels in the upper left, boxed on white, as
/// every plot of the crate does.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> Result<(), PlotError> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(draw_error)
}

/// The picture's size in pixels.
const SIZE: (u32, u32) = (1400, 620);

/// Draws the trade-off as a PNG: two panels, response delay against the
/// worst seam and against in-blend skating, one point per penalty (labelled
/// λ), median and p95 each joined in penalty order.
pub fn tradeoff_png(points: &[TradeoffPoint], title: &str) -> Result<Vec<u8>, PlotError> {
    if !register_font() {
        return Err(PlotError::Draw("the embedded font does not load".into()));
    }
    render_png(SIZE, |root| {
        root.fill(&WHITE).map_err(draw_error)?;
        let root = root
            .titled(title, (FONT, 20))
            .map_err(draw_error)?
            .margin(4, 8, 8, 8);
        let panels = root.split_evenly((1, 2));
        let seam = Panel {
            x: |p| p.worst_seam,
            x_desc: "worst seam: acceleration change / the clips' own (floor)",
            limit: Some((1.0, "= floor")),
        };
        let clips = points.iter().map(|p| p.skating_clips).sum::<f64>() / points.len() as f64;
        let skating = Panel {
            x: |p| p.skating_in_blends,
            x_desc: "foot skating inside blend windows (cm/s, mean over steps and toes)",
            limit: Some((1.5 * clips, "1.5 × clips' own")),
        };
        seam.draw(&panels[0], points)?;
        skating.draw(&panels[1], points)?;
        root.present().map_err(draw_error)
    })
}

/// One delay series of a panel.
struct Series {
    name: &'static str,
    y: fn(&TradeoffPoint) -> f64,
    colour: RGBColor,
    /// Labels go left of the points (where they fit).
    left: bool,
}

/// The median with labels right of its points, the p95 with labels left.
const SERIES: [Series; 2] = [
    Series {
        name: "median",
        y: |p| p.delay_median,
        colour: BLUE,
        left: false,
    },
    Series {
        name: "p95",
        y: |p| p.delay_p95,
        colour: RED,
        left: true,
    },
];

/// One panel: delay up, some figure across.
struct Panel {
    x: fn(&TradeoffPoint) -> f64,
    x_desc: &'static str,
    /// A vertical reference line and its label.
    limit: Option<(f64, &'static str)>,
}

impl Panel {
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        points: &[TradeoffPoint],
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let fold = |f: &dyn Fn(&TradeoffPoint) -> f64| points.iter().map(f).fold(0.0, f64::max);
        let x_top = fold(&self.x).max(self.limit.map_or(0.0, |l| l.0)) * 1.15;
        // Headroom above the points for the legend.
        let y_top = fold(&|p| p.delay_p95).max(1.0) * 1.4;
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..x_top.max(1e-6), 0.0..y_top)
            .map_err(draw_error)?;
        chart
            .configure_mesh()
            .x_desc(self.x_desc)
            .y_desc("response delay, requested → started (ticks at 60 Hz)")
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 15))
            .draw()
            .map_err(draw_error)?;
        if let Some((x, label)) = self.limit {
            let style = ShapeStyle::from(&BLACK.mix(0.4)).stroke_width(2);
            chart
                .draw_series([PathElement::new([(x, 0.0), (x, y_top)], style)])
                .map_err(draw_error)?;
            chart
                // Below the legend, which sits in the top left corner.
                .draw_series([Text::new(label, (x, y_top * 0.8), (FONT, 13))])
                .map_err(draw_error)?;
        }
        // Points this close share a label: about the size of one.
        let near = (x_top * 0.06, y_top * 0.03);
        for Series {
            name,
            y,
            colour,
            left,
        } in SERIES
        {
            let xy: Vec<(f64, f64)> = points.iter().map(|p| ((self.x)(p), y(p))).collect();
            chart
                .draw_series([PathElement::new(xy.clone(), colour.stroke_width(2))])
                .map_err(draw_error)?
                .label(format!("delay {name}"))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(xy.iter().map(|&c| Circle::new(c, 5, colour.filled())))
                .map_err(draw_error)?;
            let (pixels, _) = chart.plotting_area().get_pixel_range();
            let placed: Vec<_> = labels(points, &xy, near)
                .into_iter()
                .map(|(c, label)| {
                    // Hack at 12 px is 7 px a character; keep the label inside.
                    let width = 7 * label.chars().count() as i32;
                    let at = chart.backend_coord(&c).0;
                    let fits_left = at - 8 - width >= pixels.start;
                    let fits_right = at + 8 + width <= pixels.end;
                    let x = if (left && fits_left) || !fits_right {
                        -8 - width
                    } else {
                        8
                    };
                    // p95 labels sit higher, clear of median ones on the same spot.
                    let y = if left { -20 } else { -6 };
                    EmptyElement::at(c) + Text::new(label, (x, y), (FONT, 12).into_font())
                })
                .collect();
            chart.draw_series(placed).map_err(draw_error)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font((FONT, 14))
            .draw()
            .map_err(draw_error)
    }
}

/// The points of one series with their penalty labels; points closer than
/// `near` (in x and in y) to an earlier one share its label (`λ=10, 20`).
fn labels(
    points: &[TradeoffPoint],
    xy: &[(f64, f64)],
    near: (f64, f64),
) -> Vec<((f64, f64), String)> {
    let mut out: Vec<((f64, f64), String)> = Vec::new();
    let close =
        |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < near.0 && (a.1 - b.1).abs() < near.1;
    for (p, &c) in points.iter().zip(xy) {
        match out.iter_mut().find(|(at, _)| close(*at, c)) {
            Some((_, label)) => *label += &format!(", {}", p.penalty),
            None => out.push((c, format!("λ={}", p.penalty))),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_a_png_of_the_right_size() {
        let points: Vec<TradeoffPoint> = [0.0, 1.0, 5.0]
            .iter()
            .map(|&penalty| TradeoffPoint {
                penalty,
                delay_median: 10.0 - penalty,
                delay_p95: 20.0 - penalty,
                worst_seam: 1.0 + penalty,
                skating_in_blends: 30.0 + penalty,
                skating_clips: 12.0,
            })
            .collect();
        let bytes = tradeoff_png(&points, "trade-off").unwrap();
        let reader = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .unwrap();
        assert_eq!((reader.info().width, reader.info().height), SIZE);
    }

    #[test]
    fn points_close_together_share_a_label() {
        let point = |penalty| TradeoffPoint {
            penalty,
            delay_median: 0.0,
            delay_p95: 0.0,
            worst_seam: 0.0,
            skating_in_blends: 0.0,
            skating_clips: 0.0,
        };
        let points = [point(0.5), point(10.0), point(20.0)];
        let xy = [(1.0, 2.0), (3.0, 4.0), (3.05, 4.0)];
        let labels = labels(&points, &xy, (0.1, 0.1));
        assert_eq!(labels[0], ((1.0, 2.0), "λ=0.5".to_string()));
        assert_eq!(labels[1], ((3.0, 4.0), "λ=10, 20".to_string()));
        assert_eq!(labels.len(), 2);
    }
}
