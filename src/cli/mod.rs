//! Subcommands of the `clipgraph` binary, one module each.
//!
//! Exit codes: 0 for success, 1 for bad input (a file that does not parse, a
//! clip that cannot be processed), 2 for a usage error (clap reports most).

mod bake;
mod blendspace;
mod check;
mod check_matching;
mod clip_output;
mod concat;
mod convert;
mod features;
mod figures;
mod fk;
mod inspect;
mod keyframe;
mod mirror;
mod paths;
mod remap;
mod replay;
mod resample;
mod retime;
mod similarity;
mod synth;
mod tradeoff;
mod trails;

#[cfg(feature = "viewer")]
mod demo;
#[cfg(feature = "viewer")]
mod play;
#[cfg(feature = "viewer")]
mod render;

use clap::{Parser, Subcommand};
use clipgraph::Clip;
use std::ops::Range;
use std::path::Path;
use std::str::FromStr;

/// Data-driven character animation: inspect, edit and play motion clips.
///
/// With no subcommand, runs `play` with its defaults.
#[derive(Debug, Parser)]
#[command(name = "clipgraph", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Compare two clips frame by frame: best pair, local minima, heatmap.
    Similarity(similarity::Args),
    /// Join two clips at their best-matching frames through a blend.
    Concat(concat::Args),
    /// Print a BVH file's joint tree, timing, size and unit/axis guesses.
    Inspect(inspect::Args),
    /// Print world joint positions as CSV.
    Fk(fk::Args),
    /// Rewrite a clip with another scale, up axis, rotation order or frame rate.
    Convert(convert::Args),
    /// Reorder a clip's joints to another skeleton's order, by name.
    Remap(remap::Args),
    /// Validate a states file and print its states, transitions and costs.
    Check(check::Args),
    /// Write a states file as a baked definition (clips, contacts, matrices).
    Bake(bake::Args),
    /// Run a controller headless over an input trace; print the pose hash.
    Replay(replay::Args),
    /// Change a clip's frame rate, keeping its duration.
    Resample(resample::Args),
    /// Play a clip's poses faster or slower.
    Retime(retime::Args),
    /// Mirror a clip: left and right swapped, reflected across the body.
    Mirror(mirror::Args),
    /// Rebuild a clip from every K-th frame, optionally reporting the error.
    Keyframe(keyframe::Args),
    /// Print a clip's motion features (velocities, root motion, contacts).
    Features(features::Args),
    /// Sweep the wait penalty; plot response delay against seams and skating.
    Tradeoff(tradeoff::Args),
    /// Plot a blend space: the character's speed and the clips' weights against the stick.
    Blendspace(blendspace::Args),
    /// Draw the toes' paths from above over some ticks, without and with foot locking.
    Trails(trails::Args),
    /// Draw matched locomotion from above: the stick's path, the simulated root, the character's.
    Paths(paths::Args),
    /// Generate a procedural idle, walk or run clip as BVH.
    Synth(synth::Args),
    /// Write a demo controller (procedural clips, states file, trace) to try without mocap.
    #[cfg(feature = "viewer")]
    Demo(demo::Args),
    /// Open a window and steer the character (the default command).
    #[cfg(feature = "viewer")]
    Play(play::Args),
    /// Render a replayed trace to PNG frames, without a window.
    #[cfg(feature = "viewer")]
    Render(render::Args),
}

/// An error a subcommand reports to the user.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The input could not be read or processed; exit code 1.
    #[error("{0}")]
    Input(String),
    /// The arguments make no sense together; exit code 2.
    #[error("{0}")]
    Usage(String),
    /// Stopped by Ctrl-C after writing what it had; exit code 130, as a
    /// shell reports an interrupt.
    #[error("{0}")]
    Interrupted(String),
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input(_) => 1,
            CliError::Usage(_) => 2,
            CliError::Interrupted(_) => 130,
        }
    }
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Some(Command::Similarity(args)) => similarity::run(args),
        Some(Command::Concat(args)) => concat::run(args),
        Some(Command::Inspect(args)) => inspect::run(args),
        Some(Command::Fk(args)) => fk::run(args),
        Some(Command::Convert(args)) => convert::run(args),
        Some(Command::Remap(args)) => remap::run(args),
        Some(Command::Check(args)) => check::run(args),
        Some(Command::Bake(args)) => bake::run(args),
        Some(Command::Replay(args)) => replay::run(args),
        Some(Command::Resample(args)) => resample::run(args),
        Some(Command::Retime(args)) => retime::run(args),
        Some(Command::Mirror(args)) => mirror::run(args),
        Some(Command::Keyframe(args)) => keyframe::run(args),
        Some(Command::Features(args)) => features::run(args),
        Some(Command::Synth(args)) => synth::run(args),
        Some(Command::Tradeoff(args)) => tradeoff::run(args),
        Some(Command::Blendspace(args)) => blendspace::run(args),
        Some(Command::Trails(args)) => trails::run(args),
        Some(Command::Paths(args)) => paths::run(args),
        #[cfg(feature = "viewer")]
        Some(Command::Demo(args)) => demo::run(args),
        #[cfg(feature = "viewer")]
        Some(Command::Play(args)) => play::run(args),
        #[cfg(feature = "viewer")]
        Some(Command::Render(args)) => render::run(args),
        #[cfg(feature = "viewer")]
        None => play::run(play::Args::default()),
        #[cfg(not(feature = "viewer"))]
        None => Err(CliError::Usage(
            "no subcommand given (build with the `viewer` feature for `play`)".into(),
        )),
    }
}

/// Reads a clip (BVH, or glTF for `.gltf`/`.glb`, `FILE.glb#Name` picking
/// an animation), reporting a parse error as bad input.
pub fn read_clip(path: &Path) -> Result<Clip, CliError> {
    clipgraph::clip_file::read_clip(path).map_err(|e| CliError::Input(e.to_string()))
}

/// Reads a BVH clip and converts it to metres, Y-up (by the unit and up
/// axis [`clipgraph::units::guess`] finds); returns the clip and the metres
/// per file unit.
pub fn read_clip_metres(path: &Path) -> Result<(Clip, f64), CliError> {
    let clip = read_clip(path)?;
    let guess = clipgraph::units::guess(&clip);
    let unit = guess.unit.ok_or_else(|| {
        CliError::Input(format!(
            "{}: cannot tell the length unit (posed height {:.3} file units)",
            path.display(),
            guess.height
        ))
    })?;
    let scale = unit.metres();
    let conversion = clipgraph::units::Conversion {
        scale,
        up: guess.up,
    };
    Ok((clipgraph::units::convert(clip, conversion), scale))
}

/// The input and output files of the commands that rewrite a clip.
#[derive(Debug, clap::Args)]
pub struct ClipIo {
    /// The input clip (BVH, or glTF: `FILE.glb#Animation`).
    pub input: std::path::PathBuf,
    /// The output file: .bvh, or .glb/.gltf (glTF in metres, Y-up).
    #[arg(short, long)]
    pub output: std::path::PathBuf,
}

/// The search settings that `similarity` and `concat` share.
#[derive(Debug, clap::Args)]
pub struct SearchArgs {
    /// Frames of A to search, such as 20..60.
    #[arg(long, default_value = "..")]
    pub window_a: FrameRange,
    /// Frames of B to search, counted at A's frame rate (B is resampled to it).
    #[arg(long, default_value = "..")]
    pub window_b: FrameRange,
    /// The metric: features, positions, rotations, point-cloud or point-cloud:K.
    #[arg(long, default_value = "features")]
    pub metric: String,
}

/// A half-open frame range `A..B` from the command line; either end may be
/// left out (`..B`, `A..`).
#[derive(Debug, Clone, Copy, Default)]
pub struct FrameRange {
    start: Option<usize>,
    end: Option<usize>,
}

impl FromStr for FrameRange {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let (a, b) = text
            .split_once("..")
            .ok_or_else(|| format!("`{text}` is not a frame range such as 10..20"))?;
        let bound = |s: &str| -> Result<Option<usize>, String> {
            let s = s.trim();
            if s.is_empty() {
                Ok(None)
            } else {
                s.parse()
                    .map(Some)
                    .map_err(|_| format!("`{s}` in `{text}` is not a frame number"))
            }
        };
        Ok(FrameRange {
            start: bound(a)?,
            end: bound(b)?,
        })
    }
}

impl FrameRange {
    /// The range within a clip of `frames` frames; a range outside the clip
    /// or backwards is a usage error.
    pub fn resolve(self, frames: usize) -> Result<Range<usize>, CliError> {
        let start = self.start.unwrap_or(0);
        let end = self.end.unwrap_or(frames);
        if start > end || end > frames {
            return Err(CliError::Usage(format!(
                "frame range {start}..{end} is outside the clip's 0..{frames}"
            )));
        }
        Ok(start..end)
    }
}
