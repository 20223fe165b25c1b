//! Reading and writing glTF 2.0 animation (`.gltf` and `.glb`).
//!
//! **Writing** ([`write_file`], [`to_glb`], [`to_gltf`]) puts a skeleton in
//! the file as a node tree (one node per joint, rest translations = offsets,
//! identity rest rotations, plus one leaf node per end site named
//! `PARENT_end`), a skin over the joints with inverse bind matrices, and one
//! animation per clip: a rotation channel per joint and a translation channel
//! for the root and for every joint with position channels, all LINEAR, at
//! the clip's frame times. Lengths are multiplied by
//! [`WriteOptions::scale`] (metres per clip unit), since glTF is in metres;
//! the clip must already be Y-up. A `.gltf` file embeds its buffer as a
//! base64 `data:` URI, so that it is one self-contained file. There is no
//! mesh: a skin that no mesh uses is valid glTF, and readers load the joints
//! as bones and play the animation on them.
//!
//! **Reading** ([`read_file`], [`read_animation`]) parses the file with the
//! `gltf` crate and takes the skeleton from the first skin's joints (from the
//! scene's node tree when there is no skin), in parent-first order; joint
//! names are node names (unnamed nodes are called `nodeN`), so clips remap by
//! name. Leaf nodes under joints that are not joints become end sites. Every
//! animation becomes a [`Clip`](crate::Clip) sampled at a fixed frame time: the mean key
//! interval of the channel with the most keys (a whole number of frames per
//! second where the keys sit on one). LINEAR channels are interpolated (slerp for
//! rotations), STEP channels hold, CUBICSPLINE channels are evaluated as
//! Hermite curves. Static transforms above the root joint are folded into
//! the root; scale is not supported (a joint with a scale other than 1 is an
//! error; scale channels are ignored).
//!
//! A path may name an animation after a `#`: `walk.glb#Run` picks the
//! animation named `Run`; without one, the first animation is read.

mod accessor;
mod reader;
mod sample;
mod writer;

pub use reader::{NamedClip, parse, read_animation, read_file};
pub use writer::{WriteOptions, to_glb, to_gltf, write_file};

use std::path::{Path, PathBuf};

/// Why a glTF file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum GltfError {
    /// The file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file is not valid glTF (JSON, binary container or buffers).
    #[error("{path}: not a valid glTF file: {message}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The file is valid glTF but holds nothing this reader can turn into a
    /// clip (no nodes, several skeletons, scaled joints, no animation).
    #[error("{path}: {message}")]
    Unsupported {
        /// The file.
        path: String,
        /// What is missing or not supported.
        message: String,
    },
    /// No animation of the file has the name asked for.
    #[error("{path}: no animation named `{name}`; the file has: {available}")]
    UnknownAnimation {
        /// The file.
        path: String,
        /// The name asked for.
        name: String,
        /// The names the file has, comma-separated.
        available: String,
    },
    /// The clips given to the writer cannot go in one file.
    #[error("{0}")]
    Write(String),
}

/// Whether a path names a glTF file (`.gltf` or `.glb`, any case), ignoring
/// an animation name after `#`.
#[must_use]
pub fn is_gltf_path(path: &Path) -> bool {
    split_animation(path).0.is_some()
}

/// Splits `file.glb#Name` into the file and the animation name. Returns
/// `(None, _)` when the path (before any `#`) is not a glTF file. A path
/// that exists as written is never split, so a file whose name holds a `#`
/// still reads.
#[must_use]
pub fn split_animation(path: &Path) -> (Option<PathBuf>, Option<String>) {
    if has_gltf_extension(path) {
        return (Some(path.to_path_buf()), None);
    }
    let text = path.to_string_lossy();
    if let Some((file, name)) = text.rsplit_once('#') {
        let file = PathBuf::from(file);
        if has_gltf_extension(&file) && !path.exists() {
            return (Some(file), Some(name.to_string()));
        }
    }
    (None, None)
}

/// Whether the extension is `gltf` or `glb`, in any case.
fn has_gltf_extension(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fragments_name_animations() {
        let (file, name) = split_animation(Path::new("a/b.GLB#Run Fast"));
        assert_eq!(file, Some(PathBuf::from("a/b.GLB")));
        assert_eq!(name.as_deref(), Some("Run Fast"));
        assert_eq!(split_animation(Path::new("x.gltf")).1, None);
        assert_eq!(split_animation(Path::new("x.bvh#a")).0, None);
        assert!(!is_gltf_path(Path::new("walk.bvh")));
    }
}
