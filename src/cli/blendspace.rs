//! `clipgraph blendspace STATES.ron -o PLOT.png [--state NAME]`: hold the
//! stick straight ahead at magnitudes from 0 to 1, measure the character's
//! speed at each, and plot it with the blend space's weights.
//!
//! The picture in `docs/blend_space.png` is made with:
//!
//! ```text
//! cargo run --release -- blendspace states/locomotion_blend.ron -o docs/blend_space.png
//! ```

use super::CliError;
use clipgraph::blend_space_plot::{BlendSample, blend_space_png};
use clipgraph::machine::blend_space::BlendSpace;
use clipgraph::machine::input::apply_dead_zone;
use clipgraph::machine::{Controller, Definition, InputFrame};
use glam::Vec2;
use std::path::PathBuf;
use std::sync::Arc;

/// Arguments of `blendspace`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The states file.
    pub states: PathBuf,
    /// Where to write the PNG.
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
    /// The blend-space state to measure (default: the first).
    #[arg(long)]
    pub state: Option<String>,
    /// How many stick magnitudes to try, evenly from 0 to 1.
    #[arg(long, default_value_t = 41)]
    pub steps: usize,
}

/// Seconds the stick is held before measuring, and measured over.
const SETTLE: usize = 2;
const MEASURE: usize = 2;

/// Measures, prints the table and writes the plot.
pub fn run(args: Args) -> Result<(), CliError> {
    let def = Arc::new(Definition::open(&args.states).map_err(|e| CliError::Input(e.to_string()))?);
    let (state, space) = def
        .states()
        .iter()
        .filter(|s| args.state.as_ref().is_none_or(|n| *n == s.name))
        .find_map(|s| s.blend.as_ref().map(|b| (s.name.clone(), b)))
        .ok_or_else(|| CliError::Usage("no blend-space state by that name".into()))?;
    let names: Vec<String> = space
        .members
        .iter()
        .map(|m| def.clips()[m.clip].name.clone())
        .collect();
    println!("{:>6} {:>8}  {}", "stick", "m/s", names.join(" "));
    let samples: Vec<BlendSample> = (0..args.steps.max(2))
        .map(|k| {
            let stick = k as f64 / (args.steps.max(2) - 1) as f64;
            let sample = measure(&def, space, stick);
            let w: Vec<String> = sample.weights.iter().map(|w| format!("{w:.2}")).collect();
            println!("{stick:>6.3} {:>8.3}  {}", sample.speed, w.join(" "));
            sample
        })
        .collect();
    let name = args
        .states
        .file_name()
        .unwrap_or_default()
        .to_string_lossy();
    let title = format!("{name}, state \"{state}\": speed and clip weights against the stick");
    let png =
        blend_space_png(&samples, &names, &title).map_err(|e| CliError::Input(e.to_string()))?;
    std::fs::write(&args.output, png)
        .map_err(|e| CliError::Input(format!("{}: {e}", args.output.display())))?;
    println!("wrote {}", args.output.display());
    Ok(())
}

/// The mean speed with the stick held at `stick`, and the weights the blend
/// space gives there.
fn measure(def: &Arc<Definition>, space: &BlendSpace, stick: f64) -> BlendSample {
    let input = InputFrame {
        stick: Vec2::new(0.0, stick as f32),
        ..InputFrame::default()
    };
    let mut c = Controller::new(Arc::clone(def));
    let rate = def.tick_rate() as usize;
    for _ in 0..SETTLE * rate {
        c.tick(&input);
    }
    let start = c.root_frame().origin;
    for _ in 0..MEASURE * rate {
        c.tick(&input);
    }
    let speed = (c.root_frame().origin - start).length() / MEASURE as f64;
    let position = apply_dead_zone(input.stick, def.bindings().dead_zone).length();
    let w = space.weights(Vec2::new(position, 0.0));
    let mut weights = vec![0.0; space.members.len()];
    for (m, weight) in w.active() {
        weights[m] += f64::from(weight);
    }
    BlendSample {
        stick,
        speed,
        weights,
    }
}
