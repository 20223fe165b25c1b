//! `clipgraph replay STATES.ron TRACE.ron [-o OUT.bvh] [--timeline FILE.json] [--hash]
//! [--figures] [--figures-json FILE.json]`: run a controller headless over an input trace.

use super::CliError;
use super::clip_output::{self, Units};
use clipgraph::Clip;
use clipgraph::machine::replay::{ReplayOptions, replay_with};
use clipgraph::machine::{Controller, Trace, TraceError};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Arguments of `replay`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The states file, or a baked one (`clipgraph bake`).
    pub states: PathBuf,
    /// The input trace.
    pub trace: PathBuf,
    /// Write the motion, world root included: .bvh, or .glb/.gltf (glTF,
    /// in metres, Y-up).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Write the event timeline as JSON, with seam figures on finished
    /// transitions.
    #[arg(long)]
    pub timeline: Option<PathBuf>,
    /// Print only the `hash: <hex>` line (it is printed in any case).
    #[arg(long)]
    pub hash: bool,
    /// Write `-o` even when its estimated size is over 1 GiB (the poses are
    /// also held in memory until written).
    #[arg(long)]
    pub allow_large_output: bool,
    /// Print the figures a player sees after the replay: foot skating in and
    /// out of blends against the clips' own, response delay, knee rates.
    #[arg(long)]
    pub figures: bool,
    /// Write the figures as JSON (implies `--figures`).
    #[arg(long)]
    pub figures_json: Option<PathBuf>,
}

/// Traces longer than this many ticks replay without keeping a timeline
/// (unless `--timeline` asks for one), so their memory stays flat.
const SUMMARY_TICKS: u64 = 10_000_000;

/// A progress bar over the ticks on a terminal (hidden when stderr is not
/// one).
fn progress_bar(ticks: u64) -> ProgressBar {
    let bar = ProgressBar::new(ticks);
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} ticks, {eta} left") {
        bar.set_style(style);
    }
    bar
}

/// A flag that Ctrl-C sets, so that a replay stops between ticks and still
/// writes what it has. Installing the handler can fail (one is already set,
/// as in a second replay of one process); the flag then stays unset.
fn interrupt_flag() -> Arc<AtomicBool> {
    static FLAG: std::sync::OnceLock<Arc<AtomicBool>> = std::sync::OnceLock::new();
    Arc::clone(FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let set = Arc::clone(&flag);
        let _ = ctrlc::set_handler(move || set.store(true, Ordering::Relaxed));
        flag
    }))
}

/// The estimated output size above which `-o` is refused without
/// `--allow-large-output`: 1 GiB.
pub const LARGE_OUTPUT_BYTES: f64 = (1u64 << 30) as f64;

/// The estimated bytes `-o` writes to `path`, and the format's name. BVH:
/// a motion row per tick of three values for each joint's rotation and
/// three for the root's position, about 11 characters each. glTF: a key
/// time, a unit quaternion per joint and the root's translation per tick,
/// in f32, a third more in a `.gltf`'s base64. The hierarchy is a rounding.
fn estimated_output(path: &Path, ticks: u64, joints: usize) -> (f64, &'static str) {
    let ticks = ticks as f64;
    let binary = ticks * (4.0 + 16.0 * joints as f64 + 12.0);
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("glb") => (binary, "glTF"),
        Some(e) if e.eq_ignore_ascii_case("gltf") => (binary * 4.0 / 3.0, "glTF"),
        _ => (ticks * (3.0 * joints as f64 + 3.0) * 11.0, "BVH"),
    }
}

/// Replays the trace and writes what was asked for.
pub fn run(args: Args) -> Result<(), CliError> {
    if let Some(path) = &args.output {
        clip_output::check(path)?;
    }
    let mut controller =
        Controller::load(&args.states).map_err(|e| CliError::Input(e.to_string()))?;
    let trace = Trace::load(&args.trace).map_err(|e| CliError::Input(e.to_string()))?;
    let def = controller.definition().clone();
    let trace_name = args.trace.display().to_string();
    let player = trace.player_for(&def, &trace_name).map_err(|e| match e {
        // Its message names the file already.
        TraceError::Parameter { .. } => CliError::Input(e.to_string()),
        e => CliError::Input(format!("{trace_name}: {e}")),
    })?;
    if let Some(path) = args.output.as_ref().filter(|_| !args.allow_large_output) {
        let (bytes, format) = estimated_output(path, trace.ticks, def.skeleton().len());
        if bytes > LARGE_OUTPUT_BYTES {
            return Err(CliError::Input(format!(
                "{}: {} ticks would write about {:.1} GiB of {format} (and hold every pose in memory); pass --allow-large-output to write it anyway",
                path.display(),
                trace.ticks,
                bytes / LARGE_OUTPUT_BYTES
            )));
        }
    }
    let options = ReplayOptions {
        keep_poses: args.output.is_some(),
        seams: args.timeline.is_some(),
        // The summary of the states visited needs it; a very long replay
        // without `--timeline` runs in flat memory instead.
        timeline: trace.ticks <= SUMMARY_TICKS,
    };
    let progress = progress_bar(trace.ticks);
    let stop = interrupt_flag();
    let mut inputs = player.clone();
    let next = |c: &mut Controller| {
        if stop.load(Ordering::Relaxed) {
            return Ok(None);
        }
        let input = inputs.next_tick(c);
        progress.inc(1);
        input
    };
    let out = replay_with(&mut controller, next, options)
        .map_err(|e| CliError::Input(format!("{trace_name}: {e}")))?;
    progress.finish_and_clear();
    let interrupted = stop.load(Ordering::Relaxed);
    if let Some(path) = &args.output {
        let clip = Clip::from_poses(def.skeleton().clone(), def.dt(), &out.poses)
            .map_err(|e| CliError::Input(e.to_string()))?;
        // The controller's clips are in metres.
        clip_output::write(&clip, path, &Default::default(), Units::Known(1.0))?;
    }
    if let Some(path) = &args.timeline {
        let json = serde_json::to_string_pretty(&out.timeline_json())
            .map_err(|e| CliError::Input(e.to_string()))?;
        std::fs::write(path, json + "\n")
            .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
    }
    if interrupted {
        // What was replayed so far is written above; say where it stopped.
        println!("hash: {}", out.hash.hex());
        return Err(CliError::Interrupted(format!(
            "interrupted after {} of {} ticks",
            out.hash.poses(),
            trace.ticks
        )));
    }
    if !args.hash && options.timeline {
        let visited: Vec<String> = out
            .timeline
            .iter()
            .filter(|e| e.event == "started")
            .map(|e| format!("{}@{}", e.to, e.tick))
            .collect();
        let shown = if visited.len() > 24 {
            format!(
                "{} … {}",
                visited[..12].join(" "),
                visited[visited.len() - 12..].join(" ")
            )
        } else {
            visited.join(" ")
        };
        println!(
            "{} ticks, {} transitions: {shown}",
            out.hash.poses(),
            visited.len()
        );
    }
    println!("hash: {}", out.hash.hex());
    if args.figures || args.figures_json.is_some() {
        super::figures::report(&def, player, args.figures_json.as_deref())?;
    }
    Ok(())
}
