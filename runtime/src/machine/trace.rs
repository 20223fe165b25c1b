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
//!         (tick: 300, stick: (0.7, 0.7), buttons: ["run"], params: {"pace": 0.5, "sprint": 1.0}),
//!         (tick: 420, stick: (0.0, 1.0), triggers: ["turn"]),
//!     ],
//! )
//! ```
//!
//! `ticks` is how many steps a replay runs. Each event's stick and buttons
//! hold until the next event; before the first, the input is neutral.
//! `buttons` may be left out (none held). Button names are those the states
//! file binds.
//!
//! `params` and `triggers` reach the game's parameters
//! ([`crate::machine::params`]) and may be left out. A value in `params` is
//! set before the event's tick and **persists until an event sets it
//! again** (events without `params` leave every parameter as it is): a
//! float within its range, a bool as 0 or 1. A trigger in `triggers` fires
//! before that tick only. A name the states file does not declare, or one
//! used as another type, is an error at its `FILE:LINE:COLUMN`; such a trace
//! is played with [`Trace::player_for`] and [`TracePlayer::next_tick`]
//! (as [`crate::machine::replay::replay_trace`] does).

use super::controller::Controller;
use super::definition::{Definition, ParameterSource};
use super::input::{Buttons, InputFrame};
use super::params::{BoolParam, FloatParam, ParamError, TriggerParam};
use super::schema::Named;
use super::source::{Spanned, line_column, with_scanner};
use glam::Vec2;
use serde::Deserialize;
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
    /// A parameter or trigger the states file does not declare, or one
    /// given as another type or out of its range.
    #[error("{}", at_place(path, *line, *column, *event, *tick, message))]
    Parameter {
        /// The trace's name (its path, or the name given to
        /// [`Trace::parse`]).
        path: String,
        /// Line of the name, from 1; 0 when the trace was built in code.
        line: usize,
        /// Column of the name, from 1.
        column: usize,
        /// Index of the event.
        event: usize,
        /// Its tick.
        tick: u64,
        /// What is wrong.
        message: String,
    },
    /// A parameter could not be set while playing (a player made for
    /// another definition).
    #[error("{0}")]
    Param(#[from] ParamError),
    /// Events are not in tick order, or the rate is not the controller's.
    #[error("{0}")]
    Invalid(String),
}

/// `PATH:LINE:COLUMN: message`, or the event and tick without a place.
fn at_place(
    path: &str,
    line: usize,
    column: usize,
    event: usize,
    tick: u64,
    message: &str,
) -> String {
    if line == 0 {
        format!("{path}: trace event {event} (tick {tick}): {message}")
    } else {
        format!("{path}:{line}:{column}: {message}")
    }
}

/// A name written in a trace (a parameter, a trigger), with its place.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TraceName {
    /// The name.
    pub name: String,
    /// Its line in the trace file, from 1; 0 when built in code.
    pub line: usize,
    /// Its column, from 1; 0 when built in code.
    pub column: usize,
}

impl From<&str> for TraceName {
    fn from(name: &str) -> TraceName {
        TraceName {
            name: name.to_owned(),
            line: 0,
            column: 0,
        }
    }
}

/// One change of input, holding from `tick` until the next event.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TraceEvent {
    /// The tick at which this input starts.
    pub tick: u64,
    /// The stick in world terms, `(x, z)`.
    pub stick: (f32, f32),
    /// The buttons held; none when left out.
    pub buttons: Vec<String>,
    /// The game's parameters set before this tick, which keep their values
    /// after it: floats, and bools as 0 or 1.
    pub params: Vec<(TraceName, f32)>,
    /// The triggers fired before this tick.
    pub triggers: Vec<TraceName>,
}

/// A whole trace.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Ticks per second the trace was recorded at.
    pub tick_rate: u32,
    /// How many ticks a replay runs.
    pub ticks: u64,
    /// The input changes, in tick order.
    pub events: Vec<TraceEvent>,
}

/// The file form of [`Trace`], with the places of parameter names.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename = "Trace")]
struct TraceFile {
    tick_rate: u32,
    ticks: u64,
    events: Vec<EventFile>,
}

/// The file form of [`TraceEvent`]. Buttons are spanned too, so that the
/// names after them find their own tokens.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EventFile {
    tick: u64,
    stick: (f32, f32),
    #[serde(default)]
    buttons: Vec<Spanned<String>>,
    #[serde(default)]
    params: Named<f32>,
    #[serde(default)]
    triggers: Vec<Spanned<String>>,
}

/// A game parameter's change, resolved against a definition.
#[derive(Debug, Clone, Copy)]
enum Edit {
    Float(FloatParam, f32),
    Bool(BoolParam, bool),
    Fire(TriggerParam),
}

impl Trace {
    /// Parses a trace from RON text; `name` labels errors.
    pub fn parse(text: &str, name: &str) -> Result<Trace, TraceError> {
        let file: TraceFile =
            with_scanner(text, || ron::from_str(text)).map_err(|e| TraceError::Parse {
                path: name.to_string(),
                line: e.span.start.line,
                column: e.span.start.col,
                message: e.code.to_string(),
            })?;
        let placed = |s: Spanned<String>| {
            let (line, column) = s.offset.map_or((0, 0), |at| line_column(text, at));
            TraceName {
                name: s.value,
                line,
                column,
            }
        };
        let events = file
            .events
            .into_iter()
            .map(|e| TraceEvent {
                tick: e.tick,
                stick: e.stick,
                buttons: e.buttons.into_iter().map(|b| b.value).collect(),
                params: e
                    .params
                    .0
                    .into_iter()
                    .map(|(n, v)| (placed(n), v))
                    .collect(),
                triggers: e.triggers.into_iter().map(placed).collect(),
            })
            .collect();
        Ok(Trace {
            tick_rate: file.tick_rate,
            ticks: file.ticks,
            events,
        })
    }

    /// Whether any event sets a parameter or fires a trigger.
    #[must_use]
    pub fn has_parameters(&self) -> bool {
        self.events
            .iter()
            .any(|e| !e.params.is_empty() || !e.triggers.is_empty())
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
            if !e.params.is_empty() {
                let values: Vec<String> = e
                    .params
                    .iter()
                    .map(|(n, v)| format!("{:?}: {v:?}", n.name))
                    .collect();
                let _ = write!(out, ", params: {{{}}}", values.join(", "));
            }
            if !e.triggers.is_empty() {
                let names: Vec<String> =
                    e.triggers.iter().map(|t| format!("{:?}", t.name)).collect();
                let _ = write!(out, ", triggers: [{}]", names.join(", "));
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
    /// and turns it into a player that yields one input per tick. A trace
    /// that sets parameters or fires triggers needs the definition: see
    /// [`Trace::player_for`].
    pub fn player(
        &self,
        button_names: &[String],
        tick_rate: f64,
    ) -> Result<TracePlayer, TraceError> {
        if let Some((index, e)) = self
            .events
            .iter()
            .enumerate()
            .find(|(_, e)| !e.params.is_empty() || !e.triggers.is_empty())
        {
            return Err(TraceError::Invalid(format!(
                "trace event {index} (tick {}) sets parameters or fires triggers; play it with the definition (Trace::player_for)",
                e.tick
            )));
        }
        self.checked_player(button_names, tick_rate, |_, _| Ok(()))
    }

    /// Checks the trace against a definition — button names, tick rate,
    /// and every parameter and trigger it names, reported at its place in
    /// `path` (the trace's name in errors) — and turns it into a player.
    /// Play it with [`TracePlayer::next_tick`] so that the parameters reach
    /// the controller.
    pub fn player_for(&self, def: &Definition, path: &str) -> Result<TracePlayer, TraceError> {
        let mut edits = Vec::new();
        let mut ranges = Vec::with_capacity(self.events.len());
        let buttons = def.button_names();
        let mut player = self.checked_player(&buttons, def.tick_rate(), |index, e| {
            let start = edits.len();
            let at = |n: &TraceName, message: String| TraceError::Parameter {
                path: path.to_owned(),
                line: n.line,
                column: n.column,
                event: index,
                tick: e.tick,
                message,
            };
            for (n, value) in &e.params {
                edits.push(param_edit(def, n, *value).map_err(|m| at(n, m))?);
            }
            for n in &e.triggers {
                let handle = def.trigger(&n.name).map_err(|err| at(n, err.to_string()))?;
                edits.push(Edit::Fire(handle));
            }
            ranges.push(start..edits.len());
            Ok(())
        })?;
        player.edits = edits;
        player.edit_ranges = ranges;
        Ok(player)
    }

    /// The checks both players share; `each` checks an event's parameters.
    fn checked_player(
        &self,
        button_names: &[String],
        tick_rate: f64,
        mut each: impl FnMut(usize, &TraceEvent) -> Result<(), TraceError>,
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
            each(index, e)?;
            let stick = Vec2::new(e.stick.0, e.stick.1);
            changes.push((e.tick, InputFrame::new(stick, buttons)));
        }
        Ok(TracePlayer {
            changes,
            edits: Vec::new(),
            edit_ranges: Vec::new(),
            next: 0,
            current: InputFrame::NEUTRAL,
            tick: 0,
            ticks: self.ticks,
        })
    }
}

/// A parameter's value from a trace, checked against the definition: a
/// float finite and within its range, a bool 0 or 1.
fn param_edit(def: &Definition, n: &TraceName, value: f32) -> Result<Edit, String> {
    let Some(p) = def.parameter_index(&n.name).map(|i| &def.parameters()[i]) else {
        let known: Vec<&str> = def
            .parameters()
            .iter()
            .filter(|p| p.source.is_game())
            .map(|p| p.name.as_str())
            .collect();
        return Err(format!(
            "unknown parameter \"{}\"; the states file declares: {}",
            n.name,
            if known.is_empty() {
                "none".to_owned()
            } else {
                known.join(", ")
            }
        ));
    };
    match p.source {
        ParameterSource::Float { min, max, .. } => {
            if !(value.is_finite() && (min..=max).contains(&value)) {
                return Err(format!(
                    "parameter \"{}\" is set to {value}, outside its range {min} to {max}",
                    n.name
                ));
            }
            let handle = def.float_parameter(&n.name).map_err(|e| e.to_string())?;
            Ok(Edit::Float(handle, value))
        }
        ParameterSource::Bool { .. } => {
            if value != 0.0 && value != 1.0 {
                return Err(format!(
                    "parameter \"{}\" is a bool: set it to 0 or 1, not {value}",
                    n.name
                ));
            }
            let handle = def.bool_parameter(&n.name).map_err(|e| e.to_string())?;
            Ok(Edit::Bool(handle, value == 1.0))
        }
        ParameterSource::Trigger => Err(format!(
            "parameter \"{}\" is a trigger: fire it with triggers: [\"{}\"]",
            n.name, n.name
        )),
        _ => Err(format!(
            "parameter \"{}\" is derived from input every tick; a trace sets only the game's floats and bools",
            n.name
        )),
    }
}

/// Yields a trace's input one tick at a time, without allocating.
#[derive(Debug, Clone)]
pub struct TracePlayer {
    changes: Vec<(u64, InputFrame)>,
    /// Parameter changes, resolved; change `k`'s are `edit_ranges[k]`
    /// (empty without a definition).
    edits: Vec<Edit>,
    edit_ranges: Vec<std::ops::Range<usize>>,
    next: usize,
    current: InputFrame,
    tick: u64,
    ticks: u64,
}

impl TracePlayer {
    /// The next tick's input, with its parameter changes and triggers
    /// applied to `controller` first; `Ok(None)` once the trace is over.
    /// Allocation-free. An error means the player was made for another
    /// definition than the controller runs.
    pub fn next_tick(
        &mut self,
        controller: &mut Controller,
    ) -> Result<Option<InputFrame>, TraceError> {
        let first = self.next;
        let Some(input) = self.next() else {
            return Ok(None);
        };
        for k in first..self.next {
            let Some(range) = self.edit_ranges.get(k) else {
                continue;
            };
            for edit in &self.edits[range.clone()] {
                match *edit {
                    Edit::Float(p, v) => controller.set_float(p, v)?,
                    Edit::Bool(p, v) => controller.set_bool(p, v)?,
                    Edit::Fire(p) => controller.fire_trigger(p)?,
                }
            }
        }
        Ok(Some(input))
    }
}

/// Iterating yields the stick and buttons alone; a trace's parameters and
/// triggers reach a controller through [`TracePlayer::next_tick`].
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
    /// Parameter changes and triggers for the next recorded tick.
    params: Vec<(TraceName, f32)>,
    triggers: Vec<TraceName>,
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
            params: Vec::new(),
            triggers: Vec::new(),
        }
    }

    /// Records a parameter set (a float, or a bool as 0 or 1) before the
    /// next tick [`TraceRecorder::record`]s.
    pub fn set_param(&mut self, name: &str, value: f32) {
        self.params.retain(|(n, _)| n.name != name);
        self.params.push((name.into(), value));
    }

    /// Records a trigger fired before the next tick.
    pub fn fire(&mut self, name: &str) {
        if !self.triggers.iter().any(|t| t.name == name) {
            self.triggers.push(name.into());
        }
    }

    /// Records the input of the next tick, with the parameters set and the
    /// triggers fired since the last.
    pub fn record(&mut self, input: &InputFrame) {
        let edits = !self.params.is_empty() || !self.triggers.is_empty();
        if self.last != Some(*input) || edits {
            let buttons = (0..self.button_names.len())
                .filter(|&i| input.buttons.is_held(i))
                .map(|i| self.button_names[i].clone())
                .collect();
            self.trace.events.push(TraceEvent {
                tick: self.trace.ticks,
                stick: (input.stick.x, input.stick.y),
                buttons,
                params: std::mem::take(&mut self.params),
                triggers: std::mem::take(&mut self.triggers),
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
