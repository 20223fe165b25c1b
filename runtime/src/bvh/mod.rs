//! Reading and writing BVH motion capture files.
//!
//! The reader accepts files as they are found in the wild: any rotation
//! channel order per joint (mixed orders in one file), position channels on
//! any joint, `End Site`s, LF/CRLF/mixed line endings, tabs, trailing spaces
//! after names, numbers like `.0083333` or `1e-05`, and Euler values beyond
//! ±360°. Euler angles become unit quaternions at load.
//!
//! **Position channels on a non-root joint replace its `OFFSET`** for that
//! frame (as in the Bandai files, where they equal it). Note that three.js'
//! `BVHLoader` *adds* them to the offset instead; for files whose position
//! channels equal the offset the two readings differ by one offset.
//!
//! Every problem is reported as `FILE:LINE:COLUMN: message`, saying what was
//! expected and what was found. No input makes the reader panic.

mod motion;
mod reader;
mod writer;

pub use motion::MAX_MAGNITUDE;
pub use reader::{parse, parse_bytes, read_file};
pub use writer::{LineEnding, WriteOptions, write, write_file};

use std::fmt;

/// A position in a text file, both counted from 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TextPos {
    /// The line, from 1.
    pub line: usize,
    /// The column in characters, from 1.
    pub column: usize,
}

/// Why a BVH file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum BvhError {
    /// The file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file's content is not valid BVH.
    #[error("{}", format_syntax(.path, .pos, .message))]
    Syntax {
        /// The file, as given by the caller.
        path: String,
        /// Where the problem is.
        pos: TextPos,
        /// What was expected and what was found.
        message: String,
    },
}

fn format_syntax(path: &str, pos: &TextPos, message: &str) -> String {
    format!("{path}:{}:{}: {message}", pos.line, pos.column)
}

impl BvhError {
    /// The line and column of a syntax error.
    #[must_use]
    pub fn position(&self) -> Option<TextPos> {
        match self {
            BvhError::Syntax { pos, .. } => Some(*pos),
            BvhError::Io { .. } => None,
        }
    }
}

impl fmt::Display for TextPos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}
