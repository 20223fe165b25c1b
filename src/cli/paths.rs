//! `clipgraph paths STATES.ron TRACE.ron… -o PATHS.png`: matched locomotion
//! from above, one panel per trace: the path the stick asked for, the
//! simulated root and the character's root ([`clipgraph::path_plot`]).
//!
//! The picture in `docs/matched_paths.png` is made with:
//!
//! ```text
//! cargo run --release -- paths states/locomotion_matched.ron tests/traces/square.ron \
//!     tests/traces/figure_eight.ron tests/traces/reversals.ron -o docs/matched_paths.png
//! ```

use super::CliError;
use clipgraph::machine::{Controller, Definition, Trace};
use clipgraph::path_plot::{PathPanel, path_png};
use std::path::PathBuf;
use std::sync::Arc;

/// Arguments of `paths`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The states file (with a matching state).
    pub states: PathBuf,
    /// The input traces, one panel each.
    #[arg(required = true)]
    pub traces: Vec<PathBuf>,
    /// Where to write the PNG.
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
}

/// Replays each trace and draws its paths.
pub fn run(args: Args) -> Result<(), CliError> {
    let def = Arc::new(Definition::open(&args.states).map_err(|e| CliError::Input(e.to_string()))?);
    let Some(max_speed) = def
        .states()
        .iter()
        .find_map(|s| s.matching.as_ref().map(|m| m.max_speed))
    else {
        return Err(CliError::Input(format!(
            "{}: no state has a `matching:` database",
            args.states.display()
        )));
    };
    let mut panels = Vec::with_capacity(args.traces.len());
    for path in &args.traces {
        let trace = Trace::load(path).map_err(|e| CliError::Input(e.to_string()))?;
        let player = trace
            .player(&def.button_names(), def.tick_rate())
            .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
        let title = path
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        let mut panel = PathPanel {
            title,
            ..PathPanel::default()
        };
        let mut c = Controller::new(Arc::clone(&def));
        let mut desired: Option<(f64, f64)> = None;
        let dt = def.dt();
        for input in player {
            c.tick(&input);
            c.clear_events();
            let root = c.root_frame().origin;
            panel.root.push((root.x, root.z));
            let Some((sim, _, _)) = c.matched_trajectory() else {
                continue;
            };
            panel.simulated.push((sim.position.x, sim.position.z));
            let stick = c.stick();
            let at = desired.get_or_insert((root.x, root.z));
            at.0 += f64::from(stick.x * max_speed) * dt;
            at.1 += f64::from(stick.y * max_speed) * dt;
            panel.desired.push(*at);
        }
        panels.push(panel);
    }
    let title = format!(
        "{}: the stick's path, the simulated root and the character's",
        args.states.display()
    );
    let png = path_png(&panels, &title).map_err(|e| CliError::Input(e.to_string()))?;
    std::fs::write(&args.output, png)
        .map_err(|e| CliError::Input(format!("{}: {e}", args.output.display())))?;
    println!("wrote {}", args.output.display());
    Ok(())
}
