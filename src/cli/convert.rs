//! `clipgraph convert`: rewrite a clip with another scale, up axis, rotation
//! order or frame rate.

use super::clip_output::{self, Units};
use super::{CliError, ClipIo};
use clipgraph::bvh::WriteOptions;
use clipgraph::editing::resample;
use clipgraph::rotation::{Axis, RotationOrder};
use clipgraph::sampling::Interp;
use clipgraph::units::{Conversion, convert};

/// Rewrite a BVH clip: scale it, turn a Z-up clip Y-up, change the rotation
/// order, or resample it.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    io: ClipIo,
    /// Multiply every length by this (for example 0.01 for centimetres to metres).
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
    /// The input's up axis; the output is always Y-up.
    #[arg(long, value_enum, default_value_t = UpAxis::Y)]
    up: UpAxis,
    /// Write every joint's rotations in this order, such as ZXY.
    #[arg(long, value_parser = parse_order)]
    order: Option<RotationOrder>,
    /// Resample to this frame rate, keeping the duration (slerp between frames).
    #[arg(long)]
    fps: Option<f64>,
}

/// An up axis a file can have.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum UpAxis {
    /// Y up.
    Y,
    /// Z up.
    Z,
}

fn parse_order(text: &str) -> Result<RotationOrder, String> {
    RotationOrder::parse(text)
        .ok_or_else(|| format!("`{text}` is not a rotation order such as XYZ or ZXY"))
}

/// Runs `convert`.
pub fn run(args: Args) -> Result<(), CliError> {
    if !(args.scale.is_finite() && args.scale > 0.0) {
        return Err(CliError::Usage(format!(
            "--scale must be a positive number, found {}",
            args.scale
        )));
    }
    clip_output::check(&args.io.output)?;
    let clip = super::read_clip(&args.io.input)?;
    let up = match args.up {
        UpAxis::Y => Axis::Y,
        UpAxis::Z => Axis::Z,
    };
    let clip = convert(
        clip,
        Conversion {
            scale: args.scale,
            up,
        },
    );
    let clip = match args.fps {
        Some(fps) => {
            resample(&clip, fps, Interp::Slerp).map_err(|e| CliError::Usage(e.to_string()))?
        }
        None => clip,
    };
    let options = WriteOptions {
        order: args.order,
        ..WriteOptions::default()
    };
    clip_output::write(&clip, &args.io.output, &options, Units::Guess)
}
