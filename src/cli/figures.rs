//! `clipgraph replay … --figures`: the replay's figures as a player sees
//! them (foot skating in and out of blends against the clips' own, response
//! delay, knee rates), printed as text or written as JSON.

use super::CliError;
use clipgraph::machine::replay_figures::{FigureRecorder, ReplayFigures};
use clipgraph::machine::{Controller, Definition, TracePlayer};
use std::path::Path;
use std::sync::Arc;

/// Replays a trace (its parameters too) on a fresh controller of `def`,
/// prints the figures and, if `json` names a file, writes them there as
/// JSON.
pub fn report(
    def: &Arc<Definition>,
    mut player: TracePlayer,
    json: Option<&Path>,
) -> Result<(), CliError> {
    let mut controller = Controller::new(Arc::clone(def));
    let mut recorder = FigureRecorder::new(&controller);
    while let Some(input) = player
        .next_tick(&mut controller)
        .map_err(|e| CliError::Input(e.to_string()))?
    {
        controller.tick(&input);
        recorder.observe(&controller);
        controller.clear_events();
    }
    let figures = recorder.figures();
    print!("{}", text(&figures));
    if let Some(path) = json {
        let json =
            serde_json::to_string_pretty(&figures).map_err(|e| CliError::Input(e.to_string()))?;
        std::fs::write(path, json + "\n")
            .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
    }
    Ok(())
}

/// The figures as a few lines of text.
pub fn text(f: &ReplayFigures) -> String {
    let ratio = |a: f64| {
        if f.skating_clips > 0.0 {
            format!("{:.2}×", a / f.skating_clips)
        } else {
            "-".into()
        }
    };
    let d = &f.delay;
    let k = &f.knee;
    format!(
        "figures over {} ticks ({} in blend windows):\n\
         \x20 foot skating    whole {:.2} ({}), in blends {:.2} ({}), outside {:.2} cm/s; clips' own {:.2} cm/s\n\
         \x20 foot sliding    whole {:.2}, in blends {:.2}, outside {:.2} cm/s; clips' own {:.2} cm/s\n\
         \x20 response delay  median {:.0}, p95 {:.0}, max {:.0} ticks over {} transitions\n\
         \x20 knee angle      fastest {:.2}°/tick (clips {:.2}°/tick), nearest straight {:.2}° (clips {:.2}°)\n",
        f.ticks,
        f.blend_ticks,
        f.skating,
        ratio(f.skating),
        f.skating_in_blends,
        ratio(f.skating_in_blends),
        f.skating_outside,
        f.skating_clips,
        f.sliding,
        f.sliding_in_blends,
        f.sliding_outside,
        f.sliding_clips,
        d.median,
        d.p95,
        d.max,
        d.count,
        k.max_rate,
        k.clips_max_rate,
        k.min_from_straight,
        k.clips_min_from_straight,
    ) + &following(f)
}

/// The matching states' trajectory following, as a line (empty without).
fn following(f: &ReplayFigures) -> String {
    let Some(g) = &f.following else {
        return String::new();
    };
    format!("  trajectory      {g}\n")
}
