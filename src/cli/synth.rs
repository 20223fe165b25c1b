//! `clipgraph synth`: generate a procedural idle, walk or run clip as BVH.

use super::CliError;
use super::clip_output::{self, Units};
use clipgraph::preview::{StripOptions, write_stick_strip};
use clipgraph::synth::gait::DEFAULT_FPS;
use clipgraph::synth::{ClipOptions, Gait, GaitParams, SynthError, Timing, synthesize};
use std::path::PathBuf;

/// Generate a looping locomotion clip with planted feet.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Which gait.
    #[arg(long, value_enum)]
    gait: Gait,
    /// Speed in m/s (walk 0.6–2.0, default 1.4; run 2.5–5.0, default 3.5).
    #[arg(long)]
    speed: Option<f64>,
    /// Gait cycles in the clip (walk and run: 2; idle: 1 loop of 8 s).
    #[arg(long)]
    cycles: Option<usize>,
    /// Heading change over the whole clip in degrees, positive to the left
    /// (360: a full circle, which loops in place).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    turn: f64,
    /// Frames per second.
    #[arg(long, default_value_t = DEFAULT_FPS)]
    fps: f64,
    /// The BVH file to write.
    #[arg(short, long)]
    output: PathBuf,
    /// Also write a PNG strip of stick figures over one cycle.
    #[arg(long)]
    preview: Option<PathBuf>,
}

/// Generates the clip and writes it (and the preview, if asked).
pub fn run(args: Args) -> Result<(), CliError> {
    if matches!(args.gait, Gait::Idle | Gait::Wave) && args.speed.is_some_and(|s| s != 0.0) {
        return Err(CliError::Usage(
            format!("{:?} has no speed", args.gait).to_lowercase(),
        ));
    }
    clip_output::check(&args.output)?;
    let params =
        GaitParams::new(args.gait, args.speed).map_err(|e| CliError::Usage(e.to_string()))?;
    let cycles = args.cycles.unwrap_or(args.gait.default_cycles());
    let options = ClipOptions {
        cycles,
        fps: args.fps,
        turn: args.turn.to_radians(),
    };
    let clip = synthesize(&params, &options).map_err(synth_error)?;
    // Synthesized clips are in metres.
    clip_output::write(&clip, &args.output, &Default::default(), Units::Known(1.0))?;
    if let Some(path) = &args.preview {
        let options = StripOptions {
            panels: 8,
            span: Timing::new(&params, args.fps).cycle_frames,
            scale: 150.0,
        };
        write_stick_strip(&clip, &options, path).map_err(|e| CliError::Input(e.to_string()))?;
    }
    Ok(())
}

/// Bad numbers are usage errors; a failure inside the generator is not.
fn synth_error(err: SynthError) -> CliError {
    match err {
        SynthError::Speed { .. }
        | SynthError::Cycles(_)
        | SynthError::Fps(_)
        | SynthError::Turn { .. }
        | SynthError::Stride { .. } => CliError::Usage(err.to_string()),
        _ => CliError::Input(err.to_string()),
    }
}
