//! Baked definitions: a [`Definition`] written to one binary file by
//! `clipgraph bake`, with its prepared clips, foot contacts, similarity
//! matrices and compiled graph, so that loading it reads and checks but
//! computes nothing.
//!
//! ```text
//!   offset  size  field
//!   0       8     magic: 89 'C' 'G' 'B' 0D 0A 1A 0A
//!   8       4     format version, u32 little-endian (FORMAT_VERSION)
//!   12      8     payload length in bytes, u64 little-endian
//!   20      4     CRC-32 (IEEE) of the payload, u32 little-endian
//!   24      ...   payload: postcard (serde) encoding of the definition
//! ```
//!
//! The magic's first byte is not ASCII and its line endings catch a file
//! that went through a text-mode transfer, as PNG's do. A file of another
//! version is refused: the version goes up whenever the payload's layout
//! changes, and a baked file is rebuilt from its states file.

mod decode;
mod encode;
mod format;
#[cfg(test)]
mod tests;

use crate::machine::definition::{Definition, MEMORY};
use std::path::{Path, PathBuf};

/// The first bytes of every baked file.
pub const MAGIC: [u8; 8] = [0x89, b'C', b'G', b'B', b'\r', b'\n', 0x1a, b'\n'];

/// The payload layout this build writes and reads: 2 since states may play
/// blend spaces, clips carry markers and may mirror another, foot locking
/// records its knee rate, and the game's parameters (floats, bools,
/// triggers), the `Triggered` condition and parameter key bindings are kept;
/// 3 since states may be motion-matching states (their clips and settings:
/// the database is built again from the baked clips at load).
pub const FORMAT_VERSION: u32 = 3;

/// The file extension of baked definitions.
pub const EXTENSION: &str = "cgb";

/// Bytes before the payload: magic, version, length and checksum.
pub const HEADER_BYTES: usize = 24;

/// What is wrong with a baked file.
#[derive(Debug, thiserror::Error)]
pub enum BakeErrorKind {
    /// The file cannot be read or written.
    #[error("{0}")]
    Io(std::io::Error),
    /// It is shorter than its header, or than the payload its header promises.
    #[error("the baked file is truncated: {0}")]
    Truncated(String),
    /// It does not start with `MAGIC` (`89 CGB 0D 0A 1A 0A`).
    #[error("not a baked clipgraph definition (its first bytes are not the baked file's magic)")]
    Magic,
    /// It was written with another [`FORMAT_VERSION`].
    #[error(
        "baked with format version {found}, but this build reads version {FORMAT_VERSION}; bake it again from its states file"
    )]
    Version {
        /// The file's version.
        found: u32,
    },
    /// The payload's checksum does not match the header's.
    #[error(
        "the baked file is corrupt: its checksum is {found:08x}, the header says {expected:08x}"
    )]
    Checksum {
        /// The header's.
        expected: u32,
        /// The payload's.
        found: u32,
    },
    /// The payload does not decode, or decodes to a definition that breaks
    /// the rules a loaded one keeps (an index out of range, a matrix that
    /// does not fit its clips, a number that is not finite).
    #[error("the baked file is invalid: {0}")]
    Invalid(String),
}

/// An error loading or writing a baked definition, naming the file.
#[derive(Debug, thiserror::Error)]
#[error("{}: {kind}", file.display())]
pub struct BakeError {
    /// The file.
    pub file: PathBuf,
    /// What is wrong.
    pub kind: BakeErrorKind,
}

/// The payload's checksum: CRC-32 (IEEE), as `crc32fast` computes it.
fn checksum(payload: &[u8]) -> u32 {
    crc32fast::hash(payload)
}

/// Whether `path` holds a baked definition: it starts with `MAGIC` (`89 CGB 0D 0A 1A 0A`), or
/// (when it cannot be read) its extension is [`EXTENSION`].
#[must_use]
pub fn is_baked(path: &Path) -> bool {
    let mut start = [0u8; MAGIC.len()];
    let read = std::fs::File::open(path).and_then(|mut f| {
        use std::io::Read as _;
        f.read_exact(&mut start)
    });
    match read {
        Ok(()) => start == MAGIC,
        Err(_) => path.extension().is_some_and(|e| e == EXTENSION),
    }
}

impl Definition {
    /// Loads a baked definition written by [`Definition::to_baked_bytes`]
    /// (`clipgraph bake`). It is read and checked, not prepared again: no
    /// clip is read, resampled or matched.
    pub fn load_baked(path: impl AsRef<Path>) -> Result<Definition, BakeError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| BakeError {
            file: path.to_path_buf(),
            kind: BakeErrorKind::Io(e),
        })?;
        Definition::from_baked_bytes_named(path, &bytes)
    }

    /// Loads a baked definition from memory; errors name it `<memory>`.
    pub fn from_baked_bytes(bytes: &[u8]) -> Result<Definition, BakeError> {
        Definition::from_baked_bytes_named(Path::new(MEMORY), bytes)
    }

    /// [`Definition::from_baked_bytes`] with `path` naming the bytes in
    /// errors and in [`Definition::path`].
    pub fn from_baked_bytes_named(path: &Path, bytes: &[u8]) -> Result<Definition, BakeError> {
        let error = |kind| BakeError {
            file: path.to_path_buf(),
            kind,
        };
        let payload = payload(bytes).map_err(error)?;
        let baked: format::Baked = postcard::from_bytes(payload).map_err(|e| {
            error(BakeErrorKind::Invalid(format!(
                "the payload does not decode: {e}"
            )))
        })?;
        decode::definition(baked, path).map_err(|e| error(BakeErrorKind::Invalid(e)))
    }

    /// The definition as a baked file's bytes: header and payload.
    #[must_use]
    pub fn to_baked_bytes(&self) -> Vec<u8> {
        let payload = postcard::to_allocvec(&encode::baked(self))
            .expect("plain data with no maps always encodes");
        let mut out = Vec::with_capacity(HEADER_BYTES + payload.len());
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&checksum(&payload).to_le_bytes());
        out.extend_from_slice(&payload);
        out
    }

    /// Writes the definition as a baked file. The bytes go to a temporary
    /// file beside it, renamed over `path` once complete, so that a viewer
    /// watching `path` never reads half a file.
    pub fn write_baked(&self, path: impl AsRef<Path>) -> Result<(), BakeError> {
        let path = path.as_ref();
        let error = |e| BakeError {
            file: path.to_path_buf(),
            kind: BakeErrorKind::Io(e),
        };
        let mut partial = path.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        std::fs::write(&partial, self.to_baked_bytes()).map_err(error)?;
        std::fs::rename(&partial, path).map_err(|e| {
            let _ = std::fs::remove_file(&partial);
            error(e)
        })
    }
}

/// The `N` bytes at `at`, which the caller has checked are there.
fn field<const N: usize>(bytes: &[u8], at: usize) -> [u8; N] {
    let mut out = [0; N];
    out.copy_from_slice(&bytes[at..at + N]);
    out
}

/// The payload of a baked file, after its header is checked: magic,
/// version, length (against the bytes there are, so that no length in the
/// file is trusted) and checksum.
fn payload(bytes: &[u8]) -> Result<&[u8], BakeErrorKind> {
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(BakeErrorKind::Magic);
    }
    if bytes.len() < HEADER_BYTES {
        return Err(BakeErrorKind::Truncated(format!(
            "{} bytes, shorter than the {HEADER_BYTES}-byte header",
            bytes.len()
        )));
    }
    let found = u32::from_le_bytes(field(bytes, 8));
    if found != FORMAT_VERSION {
        return Err(BakeErrorKind::Version { found });
    }
    let length = u64::from_le_bytes(field(bytes, 12));
    let there = (bytes.len() - HEADER_BYTES) as u64;
    if length > there {
        return Err(BakeErrorKind::Truncated(format!(
            "the header promises {length} bytes of payload, the file holds {there}"
        )));
    }
    if length < there {
        return Err(BakeErrorKind::Invalid(format!(
            "{} bytes follow the {length}-byte payload",
            there - length
        )));
    }
    let payload = &bytes[HEADER_BYTES..];
    let expected = u32::from_le_bytes(field(bytes, 20));
    let found = checksum(payload);
    if found != expected {
        return Err(BakeErrorKind::Checksum { expected, found });
    }
    Ok(payload)
}
