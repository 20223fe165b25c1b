//! `clipgraph concat`: the course's concatenation. Search the best pair of
//! frames, align B under A, blend, and write `A[..i] + transition + B[j..]`.

use super::clip_output::{self, Units};
use super::{CliError, SearchArgs, read_clip_metres};
use clipgraph::blend::{BlendKind, InertializeConfig};
use clipgraph::matching::MatchConfig;
use clipgraph::transition::{concatenate, conform};
use clipgraph::units::{Conversion, convert};
use std::path::PathBuf;

/// Concatenate two clips through a blend at their best-matching frames.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Clip A (played first).
    a: PathBuf,
    /// Clip B (played after); remapped to A's joints by name and resampled
    /// to A's frame rate.
    b: PathBuf,
    /// The output file: .bvh, or .glb/.gltf (glTF in metres, Y-up).
    #[arg(short, long)]
    output: PathBuf,
    /// How to hide the seam.
    #[arg(long, value_enum, default_value_t = Blend::Inertialize)]
    blend: Blend,
    /// In-between frames (interpolate only; default 8).
    #[arg(long)]
    between: Option<usize>,
    /// Seconds of crossfade or dead blend (default 0.3), or of a quintic
    /// inertialization.
    #[arg(long)]
    duration: Option<f32>,
    /// Spring halflife in seconds (inertialize), or the halflife of A's
    /// extrapolated velocity (dead; default 0.1).
    #[arg(long)]
    halflife: Option<f32>,
    #[command(flatten)]
    search: SearchArgs,
    /// Write a JSON report (i, j, cost, transition, quality) here.
    #[arg(long)]
    report: Option<PathBuf>,
}

/// The blends the command offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Blend {
    /// Switch at once.
    Cut,
    /// The course's in-between frames.
    Interpolate,
    /// Both clips play under a smooth weight.
    Crossfade,
    /// Switch at once and decay the offset.
    Inertialize,
    /// Extrapolate A with decaying velocity and fade into B.
    Dead,
}

/// The blend the arguments ask for; a parameter that does not belong to
/// the blend is a usage error.
fn blend_kind(args: &Args) -> Result<BlendKind, CliError> {
    let stray = |what: &str| {
        Err(CliError::Usage(format!(
            "{what} does not apply to --blend {:?}",
            args.blend
        )))
    };
    match args.blend {
        Blend::Cut if args.between.is_some() => stray("--between"),
        Blend::Cut if args.duration.is_some() => stray("--duration"),
        Blend::Cut if args.halflife.is_some() => stray("--halflife"),
        Blend::Cut => Ok(BlendKind::Cut),
        Blend::Interpolate if args.duration.is_some() => stray("--duration"),
        Blend::Interpolate if args.halflife.is_some() => stray("--halflife"),
        Blend::Interpolate => Ok(BlendKind::Interpolate {
            frames: args.between.unwrap_or(8),
        }),
        Blend::Crossfade if args.between.is_some() => stray("--between"),
        Blend::Crossfade if args.halflife.is_some() => stray("--halflife"),
        Blend::Crossfade => Ok(BlendKind::Crossfade {
            duration: args.duration.unwrap_or(0.3),
        }),
        Blend::Inertialize if args.between.is_some() => stray("--between"),
        Blend::Inertialize => match (args.halflife, args.duration) {
            (Some(_), Some(_)) => Err(CliError::Usage(
                "--blend inertialize takes --halflife (spring) or --duration (quintic), not both"
                    .into(),
            )),
            (Some(h), None) => Ok(BlendKind::Inertialize(InertializeConfig::spring(h))),
            (None, Some(d)) => Ok(BlendKind::Inertialize(InertializeConfig::quintic(d, false))),
            (None, None) => Ok(BlendKind::default()),
        },
        Blend::Dead if args.between.is_some() => stray("--between"),
        Blend::Dead => Ok(BlendKind::DeadBlend {
            duration: args.duration.unwrap_or(0.3),
            halflife: args.halflife.unwrap_or(0.1),
        }),
    }
}

/// Runs `concat`.
pub fn run(args: Args) -> Result<(), CliError> {
    clip_output::check(&args.output)?;
    let kind = blend_kind(&args)?;
    let metric =
        MatchConfig::named(&args.search.metric).map_err(|e| CliError::Usage(e.to_string()))?;
    let (a, scale) = read_clip_metres(&args.a)?;
    let (b, _) = read_clip_metres(&args.b)?;
    let b = conform(&a, &b).map_err(|e| CliError::Input(e.to_string()))?;
    let window_a = args.search.window_a.resolve(a.frame_count())?;
    let window_b = args.search.window_b.resolve(b.frame_count())?;
    let (cat, report) = concatenate(&a, window_a, &b, window_b, &metric, &kind)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    // Back to A's file unit (the output stays Y-up).
    let out = convert(
        cat.clip,
        Conversion {
            scale: 1.0 / scale,
            ..Conversion::default()
        },
    );
    clip_output::write(&out, &args.output, &Default::default(), Units::Known(scale))?;
    println!(
        "i {} j {} cost {} transition {}..={} seam acceleration ×{:.2} of the clips' 99th percentile",
        report.i,
        report.j,
        report.cost,
        report.transition[0],
        report.transition[1],
        report.quality.seam.acceleration_change
    );
    if let Some(path) = &args.report {
        let json =
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Input(e.to_string()))?;
        std::fs::write(path, json)
            .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
    }
    Ok(())
}
