//! A picture of a blend space at work: the character's speed against the
//! stick, and the weight of each clip along the way.
//!
//! ```text
//!  speed │            ●●●           weight │╲ walk   ╱╲ jog  ╱ run
//!  (m/s) │       ●●●●                      │ ╲     ╱   ╲   ╱
//!        │ ●●●●●                           │  ╲  ╱      ╲ ╱
//!        └────────────── stick             └───────────────── stick
//! ```
//!
//! Drawn with plotters on a bitmap, with the embedded font of
//! [`crate::heatmap`].

use crate::heatmap::{FONT, register_font, render_png};
use crate::tradeoff_plot::{PlotError, draw_error};
use plotters::prelude::*;

/// One stick magnitude's figures.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BlendSample {
    /// The stick's magnitude, 0 to 1.
    pub stick: f64,
    /// The character's mean speed with the stick held there, m/s.
    pub speed: f64,
    /// Each clip's weight there, in the blend space's order.
    pub weights: Vec<f64>,
}

/// The picture's size in pixels.
const SIZE: (u32, u32) = (1400, 560);

const COLOURS: [RGBColor; 6] = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];

/// Draws speed against stick (left) and the clips' weights against stick
/// (right) as a PNG; `clips` names the weights' clips.
pub fn blend_space_png(
    samples: &[BlendSample],
    clips: &[String],
    title: &str,
) -> Result<Vec<u8>, PlotError> {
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
        let top = samples.iter().map(|s| s.speed).fold(0.0, f64::max) * 1.15;
        let mut speed = ChartBuilder::on(&panels[0])
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, 0.0..top.max(0.1))
            .map_err(draw_error)?;
        speed
            .configure_mesh()
            .x_desc("stick magnitude")
            .y_desc("mean speed over 2 s (m/s)")
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 15))
            .draw()
            .map_err(draw_error)?;
        let xy: Vec<(f64, f64)> = samples.iter().map(|s| (s.stick, s.speed)).collect();
        speed
            .draw_series([PathElement::new(xy.clone(), BLUE.stroke_width(2))])
            .map_err(draw_error)?;
        speed
            .draw_series(xy.iter().map(|&c| Circle::new(c, 3, BLUE.filled())))
            .map_err(draw_error)?;
        let mut weights = ChartBuilder::on(&panels[1])
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, 0.0..1.25)
            .map_err(draw_error)?;
        weights
            .configure_mesh()
            .x_desc("stick magnitude")
            .y_desc("clip weight")
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 15))
            .draw()
            .map_err(draw_error)?;
        for (k, name) in clips.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let line: Vec<(f64, f64)> = samples.iter().map(|s| (s.stick, s.weights[k])).collect();
            weights
                .draw_series([PathElement::new(line, colour.stroke_width(2))])
                .map_err(draw_error)?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        weights
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font((FONT, 14))
            .draw()
            .map_err(draw_error)?;
        root.present().map_err(draw_error)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_a_png_of_the_right_size() {
        let samples: Vec<BlendSample> = (0..=10)
            .map(|k| {
                let stick = f64::from(k) / 10.0;
                BlendSample {
                    stick,
                    speed: 3.0 * stick,
                    weights: vec![1.0 - stick, stick],
                }
            })
            .collect();
        let names = ["walk".to_string(), "run".to_string()];
        let bytes = blend_space_png(&samples, &names, "blend").unwrap();
        let reader = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .unwrap();
        assert_eq!((reader.info().width, reader.info().height), SIZE);
    }
}
