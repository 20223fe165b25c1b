//! Reading what the viewer needs from a states file: its input bindings.
//!
//! The file as a whole belongs to the state machine; the viewer looks only
//! for a top-level `bindings` field and falls back to [`Bindings::default`]
//! when there is none. A file that is not valid RON is an error, so that a
//! broken save during hot reload is reported instead of silently ignored.

use super::input::Bindings;
use std::path::Path;

/// Why the states file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum StatesFileError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid RON, or its bindings are malformed.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// What the parser said.
        message: String,
    },
}

/// Reads the bindings of a states file.
pub fn load_bindings(path: &Path) -> Result<Bindings, StatesFileError> {
    let text = std::fs::read_to_string(path).map_err(|source| StatesFileError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse_bindings(&text).map_err(|message| StatesFileError::Parse {
        path: path.display().to_string(),
        message,
    })
}

/// Finds `bindings` in RON text (see the module docs).
fn parse_bindings(text: &str) -> Result<Bindings, String> {
    let value: ron::Value = ron::from_str(text).map_err(|e| e.to_string())?;
    let ron::Value::Map(map) = value else {
        return Ok(Bindings::default());
    };
    match map.get(&ron::Value::String("bindings".into())) {
        Some(bindings) => bindings
            .clone()
            .into_rust::<Bindings>()
            .map_err(|e| format!("bindings: {e}")),
        None => Ok(Bindings::default()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_bindings_and_ignores_the_rest() {
        let text = r#"(
            states: [],
            bindings: (actions: [(name: "run", keys: ["Space"]), (name: "crouch", pad: ["South"])]),
        )"#;
        let bindings = parse_bindings(text).unwrap();
        assert_eq!(bindings.action("crouch"), Some(1));
        assert_eq!(bindings.actions[0].keys, vec!["Space".to_string()]);
        assert_eq!(bindings.dead_zone, 0.15);
    }

    #[test]
    fn missing_bindings_mean_defaults_and_broken_files_are_errors() {
        assert_eq!(parse_bindings("(states: [])").unwrap(), Bindings::default());
        assert!(parse_bindings("(states: [").is_err());
        assert!(parse_bindings("(bindings: (actions: 3))").is_err());
    }
}
