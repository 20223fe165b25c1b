//! `clipgraph retime`: play a clip's poses faster or slower.

use super::resample::write_clip;
use super::{CliError, ClipIo};
use clipgraph::editing::retime;

/// Keep a clip's poses and play them `--speed` times faster (the frame time
/// is divided by it): 2 halves the duration, 0.5 doubles it.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    io: ClipIo,
    /// The speed factor.
    #[arg(long)]
    speed: f64,
}

/// Runs `retime`.
pub fn run(args: Args) -> Result<(), CliError> {
    if !(args.speed.is_finite() && args.speed > 0.0) {
        return Err(CliError::Usage(format!(
            "--speed must be a positive number, found {}",
            args.speed
        )));
    }
    let clip = super::read_clip(&args.io.input)?;
    let out = retime(&clip, args.speed).map_err(|e| CliError::Input(e.to_string()))?;
    write_clip(&out, &args.io.output)
}
