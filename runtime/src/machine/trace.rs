//! Input traces: a recorded or hand-written sequence of input changes that a
//! replay turns back into one [`InputFrame`] per tick.
//!
//! The file form, which other tools write too:
//!
//! ```ron
//! Trace(
//!     tick_rate: 60,
//!     ticks: 600,
//!     events: [
//!         (tick: 0, stick: (0.0, 0.0)),
//!         (tick: 60, stick: (0.0, 1.0)),
//!         (tick: 240, stick: (0.7, 0.7), buttons: ["run"]),
//!     ],
//! )
//! ```
//!
//! `ticks` is how many steps a replay runs. Each event holds until the next;
//! before the first, the input is neutral. `buttons` may be left out (none
//! held). Button names are those the states file binds.

use super::input::{Buttons, InputFrame};
use glam::Vec2;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// Why a trace could not be read or used.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not a trace.
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
        /// What RON said.
        message: String,
    },
    /// An event names a button the controller does not bind.
    #[error(
        "trace event {event} (tick {tick}): unknown button \"{name}\"; the states file binds: {known}"
    )]
    UnknownButton {
        /// Index of the event.
        event: usize,
        /// Its tick.
        tick: u64,
        /// The name.
        name: String,
        /// The names that are bound.
        known: String,
    },
    /// Events are not in tick order, or the rate is not the controller's.
    #[error("{0}")]
    Invalid(String),
}

/// One change of input, holding from `tick` until the next event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TraceEvent {
    /// The tick at which this input starts.
    pub tick: u64,
    /// The stick in world terms, `(x, z)`.
    pub stick: (f32, f32),
    /// The buttons held; none when left out.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub buttons: Vec<String>,
}

/// A whole trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Trace")]
pub struct Trace {
    /// Ticks per second the trace was recorded at.
    pub tick_rate: u32,
    /// How many ticks a replay runs.
    pub ticks: u64,
    /// The input changes, in tick order.
    pub events: Vec<TraceEvent>,
}

impl Trace {
    /// Parses a trace from RON text; `name` labels errors.
    pub fn parse(text: &str, name: &str) -> Result<Trace, TraceError> {
        ron::from_str(text).map_err(|e| TraceError::Parse {
            path: name.to_string(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })
    }

    /// Reads a trace file.
    pub fn load(path: &Path) -> Result<Trace, TraceError> {
        let text = std::fs::read_to_string(path).map_err(|source| TraceError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Trace::parse(&text, &path.display().to_string())
    }

    /// The trace as RON text, in the documented form.
    #[must_use]
    pub fn to_ron(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "Trace(");
        let _ = writeln!(out, "    tick_rate: {},", self.tick_rate);
        let _ = writeln!(out, "    ticks: {},", self.ticks);
        let _ = writeln!(out, "    events: [");
        for e in &self.events {
            let _ = write!(
                out,
                "        (tick: {}, stick: ({:?}, {:?})",
                e.tick, e.stick.0, e.stick.1
            );
            if !e.buttons.is_empty() {
                let names: Vec<String> = e.buttons.iter().map(|b| format!("{b:?}")).collect();
                let _ = write!(out, ", buttons: [{}]", names.join(", "));
            }
            let _ = writeln!(out, "),");
        }
        let _ = writeln!(out, "    ],");
        let _ = writeln!(out, ")");
        out
    }

    /// Writes the trace to a file.
    pub fn save(&self, path: &Path) -> Result<(), TraceError> {
        std::fs::write(path, self.to_ron()).map_err(|source| TraceError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// Checks the trace against a controller's button names and tick rate
    /// and turns it into a player that yields one input per tick.
    pub fn player(
        &self,
        button_names: &[String],
        tick_rate: f64,
    ) -> Result<TracePlayer, TraceError> {
        if (f64::from(self.tick_rate) - tick_rate).abs() > 1e-9 {
            return Err(TraceError::Invalid(format!(
                "trace tick_rate {} differs from the controller's {tick_rate}",
                self.tick_rate
            )));
        }
        let mut changes = Vec::with_capacity(self.events.len());
        for (index, e) in self.events.iter().enumerate() {
            if let Some(&(last, _)) = changes.last()
                && e.tick < last
            {
                return Err(TraceError::Invalid(format!(
                    "trace event {index} (tick {}) comes before the previous event's tick {last}",
                    e.tick
                )));
            }
            let mut buttons = Buttons::NONE;
            for name in &e.buttons {
                let Some(i) = button_names.iter().position(|b| b == name) else {
                    return Err(TraceError::UnknownButton {
                        event: index,
                        tick: e.tick,
                        name: name.clone(),
                        known: button_names.join(", "),
                    });
                };
                buttons = buttons.with(i, true);
            }
            let stick = Vec2::new(e.stick.0, e.stick.1);
            changes.push((e.tick, InputFrame::new(stick, buttons)));
        }
        Ok(TracePlayer {
            changes,
            next: 0,
            current: InputFrame::NEUTRAL,
            tick: 0,
            ticks: self.ticks,
        })
    }
}

/// Yields a trace's input one tick at a time, without allocating.
#[derive(Debug, Clone)]
pub struct TracePlayer {
    changes: Vec<(u64, InputFrame)>,
    next: usize,
    current: InputFrame,
    tick: u64,
    ticks: u64,
}

impl Iterator for TracePlayer {
    type Item = InputFrame;

    fn next(&mut self) -> Option<InputFrame> {
        if self.tick >= self.ticks {
            return None;
        }
        while self.next < self.changes.len() && self.changes[self.next].0 <= self.tick {
            self.current = self.changes[self.next].1;
            self.next += 1;
        }
        self.tick += 1;
        Some(self.current)
    }
}

/// Records live input as a trace: one event whenever the input changes.
#[derive(Debug, Clone)]
pub struct TraceRecorder {
    trace: Trace,
    last: Option<InputFrame>,
    button_names: Vec<String>,
}

impl TraceRecorder {
    /// A recorder for a controller with these button names and tick rate.
    #[must_use]
    pub fn new(button_names: &[String], tick_rate: u32) -> TraceRecorder {
        TraceRecorder {
            trace: Trace {
                tick_rate,
                ticks: 0,
                events: Vec::new(),
            },
            last: None,
            button_names: button_names.to_vec(),
        }
    }

    /// Records the input of the next tick.
    pub fn record(&mut self, input: &InputFrame) {
        if self.last != Some(*input) {
            let buttons = (0..self.button_names.len())
                .filter(|&i| input.buttons.is_held(i))
                .map(|i| self.button_names[i].clone())
                .collect();
            self.trace.events.push(TraceEvent {
                tick: self.trace.ticks,
                stick: (input.stick.x, input.stick.y),
                buttons,
            });
            self.last = Some(*input);
        }
        self.trace.ticks += 1;
    }

    /// The trace recorded so far.
    #[must_use]
    pub fn trace(&self) -> &Trace {
        &self.trace
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = r#"Trace(
    tick_rate: 60,
    ticks: 600,
    events: [
        (tick: 0, stick: (0.0, 0.0)),
        (tick: 60, stick: (0.0, 1.0)),
        (tick: 240, stick: (0.7, 0.7), buttons: ["run"]),
    ],
)
"#;

    #[test]
    fn the_documented_form_round_trips_exactly() {
        let trace = Trace::parse(EXAMPLE, "t.ron").unwrap();
        assert_eq!(trace.events[2].buttons, vec!["run".to_string()]);
        assert_eq!(trace.to_ron(), EXAMPLE);
    }

    #[test]
    fn events_hold_until_the_next() {
        let trace = Trace::parse(EXAMPLE, "t.ron").unwrap();
        let frames: Vec<InputFrame> = trace.player(&["run".into()], 60.0).unwrap().collect();
        assert_eq!(frames.len(), 600);
        assert_eq!(frames[59].stick, Vec2::ZERO);
        assert_eq!(frames[60].stick, Vec2::new(0.0, 1.0));
        assert!(!frames[239].buttons.is_held(0));
        assert!(frames[240].buttons.is_held(0) && frames[599].buttons.is_held(0));
    }

    #[test]
    fn unknown_buttons_and_fields_are_errors() {
        let trace = Trace::parse(EXAMPLE, "t.ron").unwrap();
        let err = trace.player(&["jump".into()], 60.0).unwrap_err();
        assert!(err.to_string().contains("unknown button \"run\""), "{err}");
        let err = Trace::parse(
            "Trace(tick_rate: 60, ticks: 1, events: [], extra: 1)",
            "t.ron",
        )
        .unwrap_err();
        assert!(err.to_string().starts_with("t.ron:1:"), "{err}");
    }

    #[test]
    fn recording_then_replaying_gives_the_same_input() {
        let names = vec!["run".to_string()];
        let inputs: Vec<InputFrame> = (0..100)
            .map(|t| {
                InputFrame::new(
                    Vec2::new(0.0, if t > 30 { 1.0 } else { 0.0 }),
                    Buttons(u64::from(t > 70)),
                )
            })
            .collect();
        let mut rec = TraceRecorder::new(&names, 60);
        inputs.iter().for_each(|i| rec.record(i));
        let text = rec.trace().to_ron();
        let back: Vec<InputFrame> = Trace::parse(&text, "r")
            .unwrap()
            .player(&names, 60.0)
            .unwrap()
            .collect();
        assert_eq!(back, inputs);
    }
}
