//! Writing a clip where `-o` says, in the format its extension names
//! (`.bvh`, `.glb`, `.gltf`); any other extension is a usage error.

use super::CliError;
use clipgraph::Clip;
use clipgraph::clip_file::{ClipFileError, OutputFormat};
use clipgraph::units::{Conversion, convert, guess};
use std::path::Path;

/// What length unit a clip to write is in, for glTF (which is in metres).
#[derive(Debug, Clone, Copy)]
pub enum Units {
    /// Known: this many metres per clip unit. The clip is Y-up.
    Known(f64),
    /// Guessed from the motion, with the up axis, as `inspect` does.
    Guess,
}

/// The format `-o` asks for; an extension no writer handles is a usage
/// error. Call it before long work, so that a bad path fails at once.
pub fn check(path: &Path) -> Result<OutputFormat, CliError> {
    OutputFormat::from_path(path).map_err(|e| CliError::Usage(e.to_string()))
}

/// Writes a clip in the format its path names: BVH as it is, glTF in metres
/// and Y-up.
pub fn write(
    clip: &Clip,
    path: &Path,
    bvh: &clipgraph::bvh::WriteOptions,
    units: Units,
) -> Result<(), CliError> {
    if !check(path)?.is_gltf() {
        return to_cli(clipgraph::clip_file::write_clip(
            clip,
            path,
            bvh,
            &Default::default(),
        ));
    }
    let scale = match units {
        Units::Known(scale) => scale,
        Units::Guess => return write_guessed(clip, path),
    };
    let gltf = clipgraph::gltf::WriteOptions { scale };
    to_cli(clipgraph::clip_file::write_clip(clip, path, bvh, &gltf))
}

/// glTF of a clip whose unit and up axis are guessed from its motion.
fn write_guessed(clip: &Clip, path: &Path) -> Result<(), CliError> {
    let g = guess(clip);
    let unit = g.unit.ok_or_else(|| {
        CliError::Input(format!(
            "{}: cannot tell the clip's length unit (posed height {:.3}) to write glTF in metres; give --scale to metres",
            path.display(),
            g.height
        ))
    })?;
    let conversion = Conversion {
        scale: unit.metres(),
        up: g.up,
    };
    let metres = convert(clip.clone(), conversion);
    let written =
        clipgraph::clip_file::write_clip(&metres, path, &Default::default(), &Default::default());
    to_cli(written)
}

fn to_cli(result: Result<(), ClipFileError>) -> Result<(), CliError> {
    result.map_err(|e| match e {
        ClipFileError::UnsupportedOutput { .. } => CliError::Usage(e.to_string()),
        _ => CliError::Input(e.to_string()),
    })
}
