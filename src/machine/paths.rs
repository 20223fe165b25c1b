//! Clip paths in a states file: `${VAR}` expansion and resolution against
//! the states file's folder.
//!
//! `CLIPGRAPH_MOCAP_DIR` has a default when unset: `../shared/mocap` from
//! the repository root (the crate root, `CARGO_MANIFEST_DIR`), which is where
//! the shared motion-capture set lives next to the checkouts.

use std::path::{Path, PathBuf};

/// The variable that names the shared mocap folder.
pub const MOCAP_DIR_VAR: &str = "CLIPGRAPH_MOCAP_DIR";

/// The value of a variable: the environment's, or for
/// [`MOCAP_DIR_VAR`] its default.
#[must_use]
pub fn variable(name: &str) -> Option<String> {
    match std::env::var(name) {
        Ok(v) => Some(v),
        Err(_) if name == MOCAP_DIR_VAR => Some(default_mocap_dir().display().to_string()),
        Err(_) => None,
    }
}

/// `../shared/mocap` from the repository root.
#[must_use]
pub fn default_mocap_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/mocap")
}

/// Expands every `${NAME}` in `text`; the error names the first variable
/// that is unset.
pub fn expand(text: &str) -> Result<String, String> {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find("${") {
        out.push_str(&rest[..start]);
        let after = &rest[start + 2..];
        let Some(end) = after.find('}') else {
            return Err(format!("unclosed \"${{\" in \"{text}\""));
        };
        let name = &after[..end];
        match variable(name) {
            Some(value) => out.push_str(&value),
            None => return Err(format!("environment variable {name} is not set")),
        }
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// A clip path as the states file wrote it, expanded and made relative to
/// the states file's folder when it is not absolute.
pub fn resolve(states_file: &Path, written: &str) -> Result<PathBuf, String> {
    let expanded = PathBuf::from(expand(written)?);
    if expanded.is_absolute() {
        return Ok(expanded);
    }
    let base = states_file.parent().unwrap_or(Path::new("."));
    Ok(base.join(expanded))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expands_variables_and_resolves_relative_paths() {
        // PATH is set in any test environment.
        let path = std::env::var("PATH").unwrap();
        assert_eq!(expand("a${PATH}b").unwrap(), format!("a{path}b"));
        assert!(
            expand("${CLIPGRAPH_NO_SUCH_VARIABLE_X}")
                .unwrap_err()
                .contains("CLIPGRAPH_NO_SUCH_VARIABLE_X")
        );
        assert!(expand("${oops").is_err());
        let p = resolve(Path::new("/a/states/x.ron"), "clips/w.bvh").unwrap();
        assert_eq!(p, PathBuf::from("/a/states/clips/w.bvh"));
        assert_eq!(
            resolve(Path::new("x.ron"), "/abs/w.bvh").unwrap(),
            PathBuf::from("/abs/w.bvh")
        );
    }

    #[test]
    fn the_mocap_dir_has_a_default() {
        assert!(variable(MOCAP_DIR_VAR).is_some());
    }
}
