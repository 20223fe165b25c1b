//! A picture of a [`SimilarityMatrix`]: a heatmap PNG with frame ticks on
//! both axes, the best pair and the local minima marked.
//!
//! ```text
//!        B frame →
//!      ┌──────────────────┐
//!  A   │▓▓▒▒░░  ○   ░░▒▒▓│   colour: viridis of √cost (dark = cheap)
//!  ↓   │▒▒░░ ✚ ░▒▒▓▓▒▒░░ │   ✚ best pair, ○ other local minima
//!      └──────────────────┘
//! ```
//!
//! Rendering uses plotters' bitmap backend with the Hack font from
//! `epaint_default_fonts` (no system fonts needed) and the `png` crate to
//! encode.

use crate::similarity::{Match, SimilarityMatrix};
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

/// Why a heatmap could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum HeatmapError {
    /// Plotters failed to draw.
    #[error("drawing the heatmap failed: {0}")]
    Draw(String),
    /// The PNG could not be encoded.
    #[error("encoding the heatmap failed: {0}")]
    Encode(#[from] png::EncodingError),
}

/// The picture's size in pixels.
const SIZE: (u32, u32) = (900, 800);

/// The font family name the heatmap registers its embedded font under.
pub(crate) const FONT: &str = "clipgraph-hack";

fn draw_error(e: impl std::fmt::Display) -> HeatmapError {
    HeatmapError::Draw(e.to_string())
}

/// Draws the matrix as a PNG: A's frames down, B's across, `best` marked
/// with a cross and `minima` with rings. `title` goes above the plot.
pub fn heatmap_png(
    matrix: &SimilarityMatrix,
    best: Match,
    minima: &[Match],
    title: &str,
) -> Result<Vec<u8>, HeatmapError> {
    if !register_font() {
        return Err(HeatmapError::Draw("the embedded font does not load".into()));
    }
    render_png(SIZE, |root| {
        root.fill(&WHITE).map_err(draw_error)?;
        draw(root, matrix, best, minima, title)?;
        root.present().map_err(draw_error)
    })
}

/// Registers the embedded Hack font as [`FONT`]; false if it does not load.
pub(crate) fn register_font() -> bool {
    plotters::style::register_font(FONT, FontStyle::Normal, epaint_default_fonts::HACK_REGULAR)
        .is_ok()
}

/// Paints a picture of `size` pixels on an RGB bitmap with `paint` and
/// encodes it as PNG.
pub(crate) fn render_png<E: From<png::EncodingError>>(
    size: (u32, u32),
    paint: impl FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<(), E>,
) -> Result<Vec<u8>, E> {
    let (w, h) = size;
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    paint(&BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area())?;
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.write_header()?.write_image_data(&rgb)?;
    }
    Ok(bytes)
}

/// The colour of a cost: viridis of `√((cost − min) / (top − min))`, with
/// `top` the 98th percentile so that a few outliers do not wash the picture
/// out: the cheapest cell is darkest.
fn colour_scale(matrix: &SimilarityMatrix) -> impl Fn(f32) -> RGBColor {
    let mut sorted: Vec<f32> = matrix.costs().to_vec();
    sorted.sort_by(f32::total_cmp);
    let low = sorted[0];
    let span = (sorted[((sorted.len() - 1) as f64 * 0.98) as usize] - low).max(1e-12);
    move |c: f32| ViridisRGB.get_color(((c - low) / span).clamp(0.0, 1.0).sqrt())
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    matrix: &SimilarityMatrix,
    best: Match,
    minima: &[Match],
    title: &str,
) -> Result<(), HeatmapError>
where
    DB::ErrorType: 'static,
{
    let (rows, cols) = (matrix.rows(), matrix.cols());
    let x = cols.start as f64..cols.end as f64;
    let y = rows.end as f64..rows.start as f64;
    let caption = format!("{title}: best {} {} cost {:.3}", best.i, best.j, best.cost);
    let mut chart = ChartBuilder::on(root)
        .caption(caption, (FONT, 15))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(x, y)
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("B frame (dark = cheap; red x best, rings next minima)")
        .y_desc("A frame")
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .draw()
        .map_err(draw_error)?;
    let colour = colour_scale(matrix);
    let area = chart.plotting_area();
    let ((px0, px1), (py0, py1)) = {
        let (xr, yr) = area.get_pixel_range();
        ((xr.start, xr.end), (yr.start, yr.end))
    };
    let pixels = area.strip_coord_spec();
    let (width, height) = ((px1 - px0).max(1), (py1 - py0).max(1));
    for py in 0..height {
        let r = rows.start + (py as usize * rows.len()) / height as usize;
        let row = matrix.row(r).expect("row inside the matrix");
        for px in 0..width {
            let c = (px as usize * cols.len()) / width as usize;
            pixels
                .draw_pixel((px, py), &colour(row[c]))
                .map_err(draw_error)?;
        }
    }
    let centre = |m: &Match| (m.j as f64 + 0.5, m.i as f64 + 0.5);
    chart
        .draw_series(
            minima
                .iter()
                .filter(|m| (m.i, m.j) != (best.i, best.j))
                .map(|m| Circle::new(centre(m), 6, ShapeStyle::from(&WHITE).stroke_width(2))),
        )
        .map_err(draw_error)?;
    chart
        .draw_series(std::iter::once(Cross::new(
            centre(&best),
            9,
            ShapeStyle::from(&RED).stroke_width(3),
        )))
        .map_err(draw_error)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matching::MatchConfig;
    use crate::synthetic::walk;

    #[test]
    fn draws_a_png_of_the_right_size() {
        let a = walk(90, 1.2, 0.0, 0.0, 0.6);
        let m = SimilarityMatrix::between(&a, 10..90, &a, 0..60, &MatchConfig::default()).unwrap();
        let best = m.argmin();
        let bytes =
            heatmap_png(&m, best, &m.local_minima(f32::INFINITY)[..3], "walk × walk").unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let reader = decoder.read_info().unwrap();
        assert_eq!((reader.info().width, reader.info().height), SIZE);
    }
}
