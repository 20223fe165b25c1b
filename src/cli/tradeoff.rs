//! `clipgraph tradeoff STATES.ron TRACE.ron… -o PLOT.png [--penalties 0,0.5,1]`:
//! sweep the wait penalty of every transition, replay every trace at each,
//! and plot response delay against the worst seam and in-blend skating.
//!
//! The picture in `docs/response_tradeoff.png` is made with:
//!
//! ```text
//! cargo run --release -- tradeoff states/games105.ron tests/traces/toggling.ron \
//!     tests/traces/walk_run.ron tests/traces/circles.ron tests/traces/sharp_turns.ron \
//!     -o docs/response_tradeoff.png
//! ```

use super::CliError;
use clipgraph::machine::replay::{ReplayOptions, TimelineEntry, replay};
use clipgraph::machine::replay_figures::{ReplayFigures, measure_replay};
use clipgraph::machine::{Controller, Definition, InputFrame, Trace};
use clipgraph::tradeoff_plot::{TradeoffPoint, tradeoff_png};
use std::path::PathBuf;
use std::sync::Arc;

/// Arguments of `tradeoff`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The states file.
    pub states: PathBuf,
    /// The input traces, replayed at every penalty.
    #[arg(required = true)]
    pub traces: Vec<PathBuf>,
    /// Where to write the PNG.
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
    /// The wait penalties to try, comma separated: cost per second waited,
    /// in units of each matrix's spread, as a states file gives them.
    #[arg(long, value_delimiter = ',', default_value = "0,0.5,1,2,5,10,20")]
    pub penalties: Vec<f32>,
}

/// Sweeps the penalties, prints the table and writes the plot.
pub fn run(args: Args) -> Result<(), CliError> {
    let mut def = Arc::new(
        clipgraph::machine::Definition::open(&args.states)
            .map_err(|e| CliError::Input(e.to_string()))?,
    );
    let traces = args
        .traces
        .iter()
        .map(|path| {
            let trace = Trace::load(path).map_err(|e| CliError::Input(e.to_string()))?;
            let inputs = trace
                .player(&def.button_names(), def.tick_rate())
                .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
            Ok(inputs.collect())
        })
        .collect::<Result<Vec<Vec<InputFrame>>, CliError>>()?;
    println!(
        "{:>7} {:>7} {:>6} {:>6} {:>6} {:>10} {:>10} {:>10} {:>8} {:>8}",
        "penalty",
        "delay n",
        "median",
        "p95",
        "max",
        "worst seam",
        "in blends",
        "outside",
        "whole",
        "clips"
    );
    let mut points = Vec::with_capacity(args.penalties.len());
    for &penalty in &args.penalties {
        let every = Arc::get_mut(&mut def).expect("no controller outlives its penalty");
        every
            .set_wait_penalty(penalty)
            .map_err(|e| CliError::Usage(format!("--penalties: {e}")))?;
        let point = sweep_point(&def, &traces, penalty);
        points.push(point);
    }
    let name = args
        .states
        .file_name()
        .unwrap_or_default()
        .to_string_lossy();
    let title = format!(
        "{name}: response delay vs seams and skating, wait penalty λ swept over {} traces",
        traces.len()
    );
    let png = tradeoff_png(&points, &title).map_err(|e| CliError::Input(e.to_string()))?;
    std::fs::write(&args.output, png)
        .map_err(|e| CliError::Input(format!("{}: {e}", args.output.display())))?;
    println!("wrote {}", args.output.display());
    Ok(())
}

/// Replays every trace with the definition as it is, prints one table row
/// and returns the pooled point.
fn sweep_point(def: &Arc<Definition>, traces: &[Vec<InputFrame>], penalty: f32) -> TradeoffPoint {
    let mut figures = Vec::with_capacity(traces.len());
    let mut worst_seam = 0.0f64;
    for inputs in traces {
        figures.push(measure_replay(
            &mut Controller::new(Arc::clone(def)),
            inputs.iter().copied(),
        ));
        let options = ReplayOptions {
            keep_poses: false,
            seams: true,
            timeline: true,
        };
        let out = replay(
            &mut Controller::new(Arc::clone(def)),
            inputs.iter().copied(),
            options,
        );
        worst_seam = out
            .timeline
            .iter()
            .filter_map(seam_over_floor)
            .fold(worst_seam, f64::max);
    }
    let f = ReplayFigures::pooled(&figures).expect("at least one trace");
    println!(
        "{penalty:>7} {:>7} {:>6.0} {:>6.0} {:>6.0} {worst_seam:>10.2} {:>10.2} {:>10.2} {:>8.2} {:>8.2}",
        f.delay.count,
        f.delay.median,
        f.delay.p95,
        f.delay.max,
        f.skating_in_blends,
        f.skating_outside,
        f.skating,
        f.skating_clips
    );
    TradeoffPoint {
        penalty: f64::from(penalty),
        delay_median: f.delay.median,
        delay_p95: f.delay.p95,
        worst_seam,
        skating_in_blends: f.skating_in_blends,
        skating_clips: f.skating_clips,
    }
}

/// A measured transition's seam acceleration change relative to its floor.
fn seam_over_floor(e: &TimelineEntry) -> Option<f64> {
    let (seam, floor) = (e.seam?, e.floor?);
    (floor.acceleration_change > 0.0).then(|| seam.acceleration_change / floor.acceleration_change)
}
