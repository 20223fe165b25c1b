//! A recorded input trace: the tick rate and one [`InputFrame`] per tick,
//! saved as RON. `play --record` writes one; `render` and `play --replay`
//! read it back and get the same motion, tick for tick.

use super::input::InputFrame;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Why a trace could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not a valid trace.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// What the parser said.
        message: String,
    },
}

/// Inputs recorded at a fixed tick rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputTrace {
    /// Simulation steps per second.
    pub tick_rate: f64,
    /// The input of each tick, in order.
    pub inputs: Vec<InputFrame>,
}

impl InputTrace {
    /// An empty trace at `tick_rate` Hz.
    #[must_use]
    pub fn new(tick_rate: f64) -> InputTrace {
        InputTrace {
            tick_rate,
            inputs: Vec::new(),
        }
    }

    /// Reads a trace from a RON file.
    pub fn load(path: &Path) -> Result<InputTrace, TraceError> {
        let text = std::fs::read_to_string(path).map_err(|source| TraceError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let trace: InputTrace = ron::from_str(&text).map_err(|e| TraceError::Parse {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        if !(trace.tick_rate.is_finite() && trace.tick_rate > 0.0) {
            return Err(TraceError::Parse {
                path: path.display().to_string(),
                message: format!("tick_rate must be positive, got {}", trace.tick_rate),
            });
        }
        Ok(trace)
    }

    /// Writes the trace as RON.
    pub fn save(&self, path: &Path) -> Result<(), TraceError> {
        let io = |source| TraceError::Io {
            path: path.display().to_string(),
            source,
        };
        let text = ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::new().depth_limit(2))
            .map_err(|e| io(std::io::Error::other(e)))?;
        std::fs::write(path, text).map_err(io)
    }

    /// The input at `tick`; past the end the trace holds neutral input.
    #[must_use]
    pub fn input(&self, tick: u64) -> InputFrame {
        usize::try_from(tick)
            .ok()
            .and_then(|t| self.inputs.get(t))
            .copied()
            .unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    #[test]
    fn round_trips_through_ron() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.ron");
        let mut trace = InputTrace::new(60.0);
        trace.inputs.push(InputFrame {
            stick: Vec2::new(0.5, -0.25),
            buttons: 1,
        });
        trace.save(&path).unwrap();
        let back = InputTrace::load(&path).unwrap();
        assert_eq!(back, trace);
        assert_eq!(back.input(5), InputFrame::default());
    }

    #[test]
    fn rejects_bad_files() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.ron");
        std::fs::write(&path, "(tick_rate: 0.0, inputs: [])").unwrap();
        assert!(matches!(
            InputTrace::load(&path),
            Err(TraceError::Parse { .. })
        ));
        std::fs::write(&path, "(tick_rate: ").unwrap();
        assert!(matches!(
            InputTrace::load(&path),
            Err(TraceError::Parse { .. })
        ));
    }
}
