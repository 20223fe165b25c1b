//! `clipgraph resample`: change a clip's frame rate, keeping its duration.

use super::{CliError, ClipIo};
use clipgraph::editing::resample;
use clipgraph::sampling::Interp;

/// Resample a BVH clip to a new frame rate, keeping its duration: 60 → 30 fps
/// keeps every second frame, 60 → 120 fps interpolates new ones.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    io: ClipIo,
    /// The new frame rate, in frames per second.
    #[arg(long)]
    fps: f64,
    /// How new frames are made.
    #[arg(long, value_enum, default_value_t = InterpArg::Slerp)]
    interp: InterpArg,
}

/// The interpolation choices on the command line.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum InterpArg {
    /// Lerp translations and quaternion components (normalised).
    Linear,
    /// Lerp translations, slerp rotations.
    Slerp,
    /// Catmull-Rom translations, Hermite cubic on rotation vectors.
    Cubic,
}

impl From<InterpArg> for Interp {
    fn from(arg: InterpArg) -> Interp {
        match arg {
            InterpArg::Linear => Interp::Linear,
            InterpArg::Slerp => Interp::Slerp,
            InterpArg::Cubic => Interp::Cubic,
        }
    }
}

/// Writes a clip in the format its path names (glTF in metres, the unit
/// guessed), reporting failure as bad input.
pub fn write_clip(clip: &clipgraph::Clip, path: &std::path::Path) -> Result<(), CliError> {
    super::clip_output::write(
        clip,
        path,
        &Default::default(),
        super::clip_output::Units::Guess,
    )
}

/// Runs `resample`.
pub fn run(args: Args) -> Result<(), CliError> {
    if !(args.fps.is_finite() && args.fps > 0.0) {
        return Err(CliError::Usage(format!(
            "--fps must be a positive number, found {}",
            args.fps
        )));
    }
    let clip = super::read_clip(&args.io.input)?;
    let out = resample(&clip, args.fps, args.interp.into())
        .map_err(|e| CliError::Input(e.to_string()))?;
    write_clip(&out, &args.io.output)
}
