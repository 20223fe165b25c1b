//! Where a states file's clips come from: the file system (paths resolved
//! against the states file, `${VAR}` expanded) or an engine's own asset
//! system, which hands clips over from memory.
//!
//! A source returns a clip as stored, before the states file's `scale` and
//! `up` are applied: loading converts, remaps, trims and resamples it the
//! same way whatever the source.

use crate::clip::Clip;
use crate::machine::paths::resolve;
use std::path::{Path, PathBuf};

/// Hands over the clips a states file names, by the `file:` path as the
/// file writes it.
///
/// Any `FnMut(&str) -> Result<Clip, String>` is a source (see the example on
/// [`Definition`](crate::machine::Definition)); [`FileClips`] reads files.
pub trait ClipSource {
    /// The clip that `written` names. An error is reported at the clip's
    /// `file:` in the states file, like a missing file.
    fn clip(&mut self, written: &str) -> Result<Clip, String>;

    /// The file a clip is recorded as coming from ([`ClipData::file`](crate::machine::ClipData::file)):
    /// by default the path as written.
    fn file(&self, written: &str) -> PathBuf {
        PathBuf::from(written)
    }
}

impl<F: FnMut(&str) -> Result<Clip, String>> ClipSource for F {
    fn clip(&mut self, written: &str) -> Result<Clip, String> {
        self(written)
    }
}

/// Clips read from BVH files, with paths relative to a states file's folder
/// and `${VAR}` expanded: what [`crate::machine::load::load`] uses.
#[derive(Debug, Clone)]
pub struct FileClips {
    states_file: PathBuf,
}

impl FileClips {
    /// Clips for the states file at `states_file` (its folder anchors
    /// relative paths).
    #[must_use]
    pub fn new(states_file: &Path) -> FileClips {
        FileClips {
            states_file: states_file.to_path_buf(),
        }
    }
}

impl ClipSource for FileClips {
    fn clip(&mut self, written: &str) -> Result<Clip, String> {
        let file = resolve(&self.states_file, written)?;
        crate::machine::clips::read_clip_file(written, &file)
    }

    fn file(&self, written: &str) -> PathBuf {
        resolve(&self.states_file, written).unwrap_or_else(|_| PathBuf::from(written))
    }
}
