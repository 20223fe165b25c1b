//! Clip paths in a states file: `${VAR}` expansion and resolution against
//! the states file's folder.
//!
//! Variables come from the environment only: the runtime bakes no path of
//! the machine that built it. The `clipgraph` CLI (and `cargo` itself, through
//! `.cargo/config.toml`) gives `CLIPGRAPH_MOCAP_DIR` a default in the
//! repository.

use std::path::{Path, PathBuf};

/// The variable that names the shared mocap folder.
pub const MOCAP_DIR_VAR: &str = "CLIPGRAPH_MOCAP_DIR";

/// The value of an environment variable, if it is set and valid Unicode.
#[must_use]
pub fn variable(name: &str) -> Option<String> {
    std::env::var(name).ok()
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
