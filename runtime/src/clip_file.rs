//! Clip files of any format the runtime reads and writes: BVH, and glTF 2.0
//! (`.gltf`, `.glb`, with `#Name` to pick an animation). The format follows
//! the path's extension.

use crate::bvh::BvhError;
use crate::clip::Clip;
use crate::gltf::GltfError;
use std::path::Path;

/// Why a clip file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum ClipFileError {
    /// A BVH file failed.
    #[error(transparent)]
    Bvh(#[from] BvhError),
    /// A glTF file failed.
    #[error(transparent)]
    Gltf(#[from] GltfError),
    /// No writer handles the output path's extension.
    #[error(
        "{path}: cannot write a clip as `{extension}`; the formats written are {}",
        OutputFormat::SUPPORTED
    )]
    UnsupportedOutput {
        /// The output path.
        path: String,
        /// Its extension (`.fbx`), or `no extension`.
        extension: String,
    },
}

/// A format a clip can be written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputFormat {
    /// BVH text.
    Bvh,
    /// Binary glTF.
    Glb,
    /// JSON glTF with an embedded buffer.
    Gltf,
}

impl OutputFormat {
    /// The extensions written, for messages.
    pub const SUPPORTED: &'static str = ".bvh, .glb and .gltf";

    /// The format a path's extension (any case) names.
    pub fn from_path(path: &Path) -> Result<OutputFormat, ClipFileError> {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        match ext.to_ascii_lowercase().as_str() {
            "bvh" => Ok(OutputFormat::Bvh),
            "glb" => Ok(OutputFormat::Glb),
            "gltf" => Ok(OutputFormat::Gltf),
            _ => Err(ClipFileError::UnsupportedOutput {
                path: path.display().to_string(),
                extension: match path.extension() {
                    Some(e) => format!(".{}", e.to_string_lossy()),
                    None => "no extension".into(),
                },
            }),
        }
    }

    /// Whether this is one of the glTF formats.
    #[must_use]
    pub fn is_gltf(self) -> bool {
        self != OutputFormat::Bvh
    }
}

/// Reads a clip: glTF for `.gltf` and `.glb` paths (the animation named
/// after `#`, or the first), BVH otherwise.
pub fn read_clip(path: impl AsRef<Path>) -> Result<Clip, ClipFileError> {
    let path = path.as_ref();
    if crate::gltf::is_gltf_path(path) {
        Ok(crate::gltf::read_animation(path)?.clip)
    } else {
        Ok(crate::bvh::read_file(path)?)
    }
}

/// Whether the file a clip path names exists (for `walk.glb#Run`, whether
/// `walk.glb` does).
#[must_use]
pub fn exists(path: &Path) -> bool {
    match crate::gltf::split_animation(path).0 {
        Some(file) => file.exists(),
        None => path.exists(),
    }
}

/// Writes a clip in the format its path's extension names. glTF output is
/// scaled to metres by `gltf.scale`; the clip must be Y-up.
pub fn write_clip(
    clip: &Clip,
    path: impl AsRef<Path>,
    bvh: &crate::bvh::WriteOptions,
    gltf: &crate::gltf::WriteOptions,
) -> Result<(), ClipFileError> {
    let path = path.as_ref();
    match OutputFormat::from_path(path)? {
        OutputFormat::Bvh => Ok(crate::bvh::write_file(clip, path, bvh)?),
        OutputFormat::Glb | OutputFormat::Gltf => {
            let name = path
                .file_stem()
                .map_or("clip".into(), |s| s.to_string_lossy());
            Ok(crate::gltf::write_file(path, &[(&name, clip)], gltf)?)
        }
    }
}
