//! `clipgraph render`: replay a trace offscreen and write PNG frames.

use super::CliError;
use clap::Args as ClapArgs;
use clipgraph::machine::Trace;
use clipgraph::viewer::{Gpu, HeadlessRun, Simulation};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;

/// Render a replayed trace to PNG frames, without a window.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The states file of the controller to run, or a baked one.
    pub states: PathBuf,
    /// The input trace to replay (RON, as written by `play --record`).
    pub trace: PathBuf,
    /// Directory to write `frame_NNNNNN.png` files into.
    #[arg(long, required_unless_present = "at", conflicts_with = "at")]
    pub out: Option<PathBuf>,
    /// Render every Nth tick.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub every: u64,
    /// Picture size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Render only this tick (with `-o`).
    #[arg(long, requires = "output")]
    pub at: Option<u64>,
    /// The PNG file for `--at`.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Number of characters driven by the same trace.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub characters: u64,
    /// Draw the window's overlay (state, input, timings) over the frames.
    #[arg(long)]
    pub overlay: bool,
    /// The camera's orbit: YAW,PITCH in degrees and DISTANCE in metres
    /// (default 34,15,3.8; yaw 0 looks along +Z).
    #[arg(long, value_parser = parse_camera)]
    pub camera: Option<(f32, f32, f32)>,
    /// MSAA samples per pixel, 1 or 4 (default: 1 on a CPU rasteriser, else 4).
    #[arg(long, value_parser = parse_msaa)]
    pub msaa: Option<u32>,
}

/// Parses an MSAA sample count: 1 or 4, the counts every adapter supports.
pub fn parse_msaa(text: &str) -> Result<u32, String> {
    match text.trim() {
        "1" => Ok(1),
        "4" => Ok(4),
        _ => Err(format!("MSAA samples must be 1 or 4, got {text:?}")),
    }
}

/// Parses `YAW,PITCH,DISTANCE`.
fn parse_camera(text: &str) -> Result<(f32, f32, f32), String> {
    let parts: Vec<f32> = text
        .split(',')
        .map(|p| p.trim().parse::<f32>().map_err(|e| format!("{p:?}: {e}")))
        .collect::<Result<_, _>>()?;
    match parts[..] {
        [yaw, pitch, distance] if distance > 0.0 && pitch.abs() < 90.0 => {
            Ok((yaw, pitch, distance))
        }
        _ => Err(format!(
            "expected YAW,PITCH,DISTANCE (pitch within ±90°, distance > 0), got {text:?}"
        )),
    }
}

/// Parses `WIDTHxHEIGHT`, each 16..=8192.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, got {text:?}"))?;
    let parse = |s: &str| {
        s.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (16..=8192).contains(v))
            .ok_or_else(|| format!("size must be 16..8192 pixels, got {s:?}"))
    };
    Ok((parse(w)?, parse(h)?))
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    let simulation = Simulation::load(&args.states, args.characters as usize).map_err(input)?;
    let trace = Trace::load(&args.trace).map_err(input)?;
    let player = trace
        .player_for(simulation.definition(), &args.trace.display().to_string())
        .map_err(input)?;
    let gpu = Gpu::headless().map_err(|e| {
        CliError::Input(format!(
            "{e}; `clipgraph replay` runs the trace without rendering"
        ))
    })?;
    let ticks = trace.ticks;
    let mut run = HeadlessRun::new(gpu, simulation, player, args.size);
    run.set_overlay(args.overlay);
    if let Some(samples) = args.msaa {
        run.set_samples(samples);
    }
    if let Some((yaw, pitch, distance)) = args.camera {
        let lens = &mut run.camera_mut().lens;
        lens.yaw = yaw.to_radians();
        lens.pitch = pitch.to_radians();
        lens.distance = distance;
    }
    if let (Some(tick), Some(output)) = (args.at, &args.output) {
        run.advance_to(tick);
        let image = run.render().map_err(input)?;
        return image
            .write_png(output)
            .map_err(|e| CliError::Input(format!("{}: {e}", output.display())));
    }
    let Some(dir) = &args.out else {
        return Err(CliError::Usage(
            "give --out DIR or --at TICK -o FILE".into(),
        ));
    };
    std::fs::create_dir_all(dir).map_err(|e| CliError::Input(format!("{}: {e}", dir.display())))?;
    let frames: Vec<u64> = (0..=ticks).step_by(args.every as usize).collect();
    let progress = progress_bar(frames.len() as u64);
    for tick in frames {
        run.advance_to(tick);
        let image = run.render().map_err(input)?;
        let path = dir.join(format!("frame_{tick:06}.png"));
        image
            .write_png(&path)
            .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
        progress.inc(1);
    }
    progress.finish_and_clear();
    Ok(())
}

/// A progress bar on a terminal, hidden when stderr is piped.
fn progress_bar(len: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} frames {eta}") {
        bar.set_style(style);
    }
    bar
}

fn input(err: impl std::fmt::Display) -> CliError {
    CliError::Input(err.to_string())
}
