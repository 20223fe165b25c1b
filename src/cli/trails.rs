//! `clipgraph trails STATES.ron TRACE.ron --from A --to B -o TRAILS.png`:
//! the toes' paths seen from above over ticks `A..B` of a replay, without
//! and with foot locking, side by side.
//!
//! The picture in `docs/foot_trails.png` is made with:
//!
//! ```text
//! cargo run --release -- trails states/locomotion.ron tests/traces/walk_run.ron \
//!     --from 590 --to 660 -o docs/foot_trails.png
//! ```

use super::CliError;
use clipgraph::body_parts::contact_joints;
use clipgraph::fk::{ModelPose, local_to_model};
use clipgraph::foot_trail_plot::{ToeTrail, TrailPanel, foot_trail_png};
use clipgraph::machine::replay_figures::joint_floors;
use clipgraph::machine::{Controller, Definition, InputFrame, Trace};
use clipgraph::quality::SKATING_HEIGHT;
use std::path::PathBuf;
use std::sync::Arc;

/// Arguments of `trails`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The states file.
    pub states: PathBuf,
    /// The input trace.
    pub trace: PathBuf,
    /// The first tick drawn.
    #[arg(long, default_value_t = 0)]
    pub from: usize,
    /// The tick after the last drawn.
    #[arg(long)]
    pub to: usize,
    /// Where to write the PNG.
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
}

/// Replays the trace without and with foot locking and draws the trails.
pub fn run(args: Args) -> Result<(), CliError> {
    if args.to <= args.from {
        return Err(CliError::Usage(format!(
            "--to {} must be after --from {}",
            args.to, args.from
        )));
    }
    let locked = clipgraph::machine::Definition::open(&args.states)
        .map_err(|e| CliError::Input(e.to_string()))?;
    let trace = Trace::load(&args.trace).map_err(|e| CliError::Input(e.to_string()))?;
    let inputs: Vec<InputFrame> = trace
        .player(&locked.button_names(), locked.tick_rate())
        .map_err(|e| CliError::Input(format!("{}: {e}", args.trace.display())))?
        .take(args.to)
        .collect();
    let mut free = clipgraph::machine::Definition::open(&args.states)
        .map_err(|e| CliError::Input(e.to_string()))?;
    let had_locks = free.foot_locking().is_some();
    free.disable_foot_locking();
    let panels = [
        panel(Arc::new(free), &inputs, args.from, "without foot locking"),
        panel(
            Arc::new(locked),
            &inputs,
            args.from,
            if had_locks {
                "with foot locking"
            } else {
                "as the file says (no foot locking)"
            },
        ),
    ];
    let title = format!(
        "{}: toes from above, ticks {}..{} of {}",
        args.states.display(),
        args.from,
        args.to,
        args.trace.display()
    );
    let png = foot_trail_png(&panels, &title).map_err(|e| CliError::Input(e.to_string()))?;
    std::fs::write(&args.output, png)
        .map_err(|e| CliError::Input(format!("{}: {e}", args.output.display())))?;
    println!("wrote {}", args.output.display());
    Ok(())
}

/// One replay's toe trails from tick `from` on.
fn panel(def: Arc<Definition>, inputs: &[InputFrame], from: usize, title: &str) -> TrailPanel {
    let toes = contact_joints(def.skeleton());
    let clips: Vec<&clipgraph::Clip> = def.clips().iter().map(|c| &c.clip).collect();
    let floors = joint_floors(&clips, &toes);
    let mut trails: Vec<ToeTrail> = toes
        .iter()
        .map(|&j| ToeTrail {
            name: def.skeleton().names[j].clone(),
            points: Vec::new(),
        })
        .collect();
    let mut controller = Controller::new(Arc::clone(&def));
    let mut model = ModelPose::new(def.skeleton().len());
    for (tick, input) in inputs.iter().enumerate() {
        controller.tick(input);
        controller.clear_events();
        if tick < from {
            continue;
        }
        local_to_model(def.skeleton(), controller.pose(), &mut model);
        for ((trail, &j), floor) in trails.iter_mut().zip(&toes).zip(&floors) {
            let p = model.world_position(j);
            trail.points.push((p.x, p.z, p.y - floor < SKATING_HEIGHT));
        }
    }
    TrailPanel {
        title: title.to_string(),
        toes: trails,
    }
}
