//! `clipgraph retime`: play a clip's poses faster or slower.

use super::CliError;
use super::resample::write_clip;
use clipgraph::editing::retime;
use std::path::PathBuf;

/// Keep a clip's poses and play them `--speed` times faster (the frame time
/// is divided by it): 2 halves the duration, 0.5 doubles it.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The input BVH file.
    input: PathBuf,
    /// The output BVH file.
    #[arg(short, long)]
    output: PathBuf,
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
    let clip = super::read_clip(&args.input)?;
    let out = retime(&clip, args.speed).map_err(|e| CliError::Input(e.to_string()))?;
    write_clip(&out, &args.output)
}
