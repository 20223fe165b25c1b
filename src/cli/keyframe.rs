//! `clipgraph keyframe`: rebuild a clip from every K-th frame.

use super::resample::{InterpArg, write_clip};
use super::{CliError, ClipIo};
use clipgraph::Clip;
use clipgraph::editing::{
    EditError, KeyframeSpec, PositionError, keyframe, keyframe_error, keyframe_step_error,
};
use clipgraph::sampling::Interp;
use std::fmt::Write as _;
use std::io::Write as _;

/// Keep every K-th frame as a key (frames 0, K, 2K, …; frames after the last
/// key are dropped) and generate N poses between each pair of keys. The
/// output has (keys − 1)·(N + 1) + 1 frames at the source frame time: N = K − 1
/// keeps the length, more stretches it, fewer shortens it.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    io: ClipIo,
    /// K: the spacing of the keys, in frames.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    step: u32,
    /// N: poses generated between each pair of keys.
    #[arg(long)]
    between: u32,
    /// How the in-betweens are made.
    #[arg(long, value_enum, default_value_t = InterpArg::Slerp)]
    interp: InterpArg,
    /// Print the error against the original at the same times, and a table
    /// over K = 5, 10, 20, 30.
    #[arg(long)]
    report: bool,
}

/// The key spacings of the report's table.
const TABLE_STEPS: [usize; 4] = [5, 10, 20, 30];

/// Runs `keyframe`.
pub fn run(args: Args) -> Result<(), CliError> {
    let clip = super::read_clip(&args.io.input)?;
    let spec = KeyframeSpec {
        step: args.step as usize,
        between: args.between as usize,
        interp: args.interp.into(),
    };
    let out = keyframe(&clip, &spec).map_err(|e| CliError::Input(e.to_string()))?;
    write_clip(&out, &args.io.output)?;
    if args.report {
        print_report(&clip, &out, &spec)?;
    }
    Ok(())
}

/// `mean/max` with five decimals.
fn cell(e: &PositionError) -> String {
    format!("{:.5}/{:.5}", e.mean, e.max)
}

/// Prints the error of this run and the table over key spacings.
fn print_report(clip: &Clip, out: &Clip, spec: &KeyframeSpec) -> Result<(), CliError> {
    let text = report(clip, out, spec).map_err(|e| CliError::Input(e.to_string()))?;
    super::features::stdout_result(std::io::stdout().lock().write_all(text.as_bytes()))
}

/// The report's text.
fn report(clip: &Clip, out: &Clip, spec: &KeyframeSpec) -> Result<String, EditError> {
    let error = keyframe_error(clip, out, spec);
    let mut text = String::new();
    let _ = writeln!(
        text,
        "keyframe K={} N={} {:?}: {} keys, {} frames out of {} in",
        spec.step,
        spec.between,
        spec.interp,
        spec.key_count(clip.frame_count()),
        out.frame_count(),
        clip.frame_count()
    );
    let _ = writeln!(
        text,
        "joint position error vs the original at the same times (clip units): mean {:.5}, max {:.5}\n",
        error.mean, error.max
    );
    let _ = writeln!(
        text,
        "error over key spacing, N = K-1 (mean/max, clip units):"
    );
    let _ = writeln!(
        text,
        "{:>4}  {:>19}  {:>19}  {:>19}",
        "K", "linear", "slerp", "cubic"
    );
    for step in TABLE_STEPS {
        let _ = write!(text, "{step:>4}");
        for interp in [Interp::Linear, Interp::Slerp, Interp::Cubic] {
            let _ = write!(
                text,
                "  {:>19}",
                cell(&keyframe_step_error(clip, step, interp)?)
            );
        }
        let _ = writeln!(text);
    }
    Ok(text)
}
