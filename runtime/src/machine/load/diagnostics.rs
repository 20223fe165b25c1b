//! Load errors with their place in the source: `FILE:LINE:COLUMN: message`.

use crate::machine::source::line_column;
use std::fmt;
use std::path::{Path, PathBuf};

/// One problem found in a states file, with where it is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// The file the problem is in.
    pub file: PathBuf,
    /// The line, from 1; 0 when the problem has no place in the file.
    pub line: usize,
    /// The column in characters, from 1; 0 when there is no place.
    pub column: usize,
    /// What is wrong, in words.
    pub message: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "{}: {}", self.file.display(), self.message)
        } else {
            write!(
                f,
                "{}:{}:{}: {}",
                self.file.display(),
                self.line,
                self.column,
                self.message
            )
        }
    }
}

/// Every problem found while loading a states file. Loading does not stop at
/// the first: it reports them all so that one edit can fix them all.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct LoadErrors(pub Vec<Diagnostic>);

impl fmt::Display for LoadErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

impl LoadErrors {
    /// The diagnostics, in the order they were found.
    #[must_use]
    pub fn diagnostics(&self) -> &[Diagnostic] {
        &self.0
    }
}

/// Collects diagnostics for one source file.
#[derive(Debug)]
pub struct Reporter<'a> {
    file: &'a Path,
    source: &'a str,
    found: Vec<Diagnostic>,
}

impl<'a> Reporter<'a> {
    /// A reporter for `source`, read from `file`.
    pub fn new(file: &'a Path, source: &'a str) -> Reporter<'a> {
        Reporter {
            file,
            source,
            found: Vec::new(),
        }
    }

    /// Records a problem at a byte offset (or at no place).
    pub fn error(&mut self, offset: Option<usize>, message: impl Into<String>) {
        let (line, column) = offset.map_or((0, 0), |o| line_column(self.source, o));
        self.found.push(Diagnostic {
            file: self.file.to_path_buf(),
            line,
            column,
            message: message.into(),
        });
    }

    /// Records a problem at a known line and column.
    pub fn error_at(&mut self, line: usize, column: usize, message: impl Into<String>) {
        self.found.push(Diagnostic {
            file: self.file.to_path_buf(),
            line,
            column,
            message: message.into(),
        });
    }

    /// Whether anything has been reported.
    #[must_use]
    pub fn has_errors(&self) -> bool {
        !self.found.is_empty()
    }

    /// The collected problems, or `Ok` when there are none.
    pub fn finish(self) -> Result<(), LoadErrors> {
        if self.found.is_empty() {
            Ok(())
        } else {
            Err(LoadErrors(self.found))
        }
    }
}

/// The closest of `candidates` to `name`, if close enough to be a likely
/// typo: normalised Damerau-Levenshtein similarity (transpositions count
/// as one edit) of 0.5 or more.
#[must_use]
pub fn did_you_mean<'c>(
    name: &str,
    candidates: impl IntoIterator<Item = &'c str>,
) -> Option<&'c str> {
    candidates
        .into_iter()
        .map(|c| (strsim::normalized_damerau_levenshtein(name, c), c))
        .filter(|(score, _)| *score >= 0.5)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

/// `unknown {what} "name"` plus a did-you-mean or the list of known names.
#[must_use]
pub fn unknown_name<'c>(
    what: &str,
    name: &str,
    candidates: impl IntoIterator<Item = &'c str> + Clone,
) -> String {
    match did_you_mean(name, candidates.clone()) {
        Some(best) => format!("unknown {what} \"{name}\"; did you mean \"{best}\"?"),
        None => {
            let known: Vec<String> = candidates.into_iter().map(|c| format!("\"{c}\"")).collect();
            format!("unknown {what} \"{name}\"; known: {}", known.join(", "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_close_names_only() {
        assert_eq!(did_you_mean("wlak", ["walk", "run", "idle"]), Some("walk"));
        assert_eq!(did_you_mean("jump", ["walk", "run", "idle"]), None);
        assert!(
            unknown_name("state", "jump", ["walk", "run"]).contains("known: \"walk\", \"run\"")
        );
    }

    #[test]
    fn positions_are_line_and_column() {
        let src = "a\nbc \"x\"";
        let mut r = Reporter::new(Path::new("s.ron"), src);
        r.error(Some(5), "bad");
        let e = r.finish().unwrap_err();
        assert_eq!(e.to_string(), "s.ron:2:4: bad");
    }
}
