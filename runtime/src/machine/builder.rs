//! Definitions written in code: [`DefinitionBuilder`] assembles a states
//! file and loads it through the same validation as a file, so a definition
//! built in code obeys every rule a loaded one does.
//!
//! ```
//! use clipgraph_runtime::blend::InertializeConfig;
//! use clipgraph_runtime::machine::{BlendSpec, DefinitionBuilder, When};
//! # let clip = |_: &str| -> Result<clipgraph_runtime::Clip, String> {
//! #     let repo = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
//! #     let idle = clipgraph_runtime::bvh::read_file(format!("{repo}/assets/idle.bvh"));
//! #     idle.map_err(|e| e.to_string())
//! # };
//! let def = DefinitionBuilder::new("stand")
//!     .clip("idle", "idle.bvh", true)
//!     .stick_magnitude("speed")
//!     .state_in_place("stand", "idle")
//!     .state_in_place("fidget", "idle")
//!     .transition(Some("stand"), "fidget", When::StateTime(2.0), BlendSpec::Inertialize(InertializeConfig::spring(0.2)))
//!     .transition(None, "stand", When::Gt("speed".into(), 0.5), BlendSpec::Crossfade { duration: 0.3 })
//!     .build(clip)?;
//! assert_eq!(def.states().len(), 2);
//! # Ok::<(), clipgraph_runtime::machine::LoadErrors>(())
//! ```

use crate::blend::InertialForm;
use crate::machine::clip_source::ClipSource;
use crate::machine::definition::BlendSpec;
use crate::machine::definition::Definition;
use crate::machine::diagnostics::LoadErrors;
use std::fmt::Write as _;
use std::path::Path;

/// When a transition fires (the states file's conditions).
#[derive(Debug, Clone, PartialEq)]
pub enum When {
    /// Every tick.
    Always,
    /// A parameter above a value.
    Gt(String, f32),
    /// A parameter below a value.
    Lt(String, f32),
    /// A button held.
    Held(String),
    /// A bool parameter on (or a button held).
    Is(String),
    /// A trigger fired and not yet consumed.
    Triggered(String),
    /// At least this many seconds in the state.
    StateTime(f32),
    /// The state's clip has played to its end (or wrapped).
    ClipEnded,
    /// All of them.
    And(Vec<When>),
    /// Any of them.
    Or(Vec<When>),
    /// Not this.
    Not(Box<When>),
}

/// A states file assembled in code. Names are the file's names; a clip's
/// `file` is what the [`ClipSource`] given to [`DefinitionBuilder::build`]
/// is asked for.
#[derive(Debug, Clone, Default)]
pub struct DefinitionBuilder {
    initial: String,
    tick_rate: Option<u32>,
    clips: Vec<String>,
    parameters: Vec<String>,
    buttons: Vec<String>,
    states: Vec<String>,
    transitions: Vec<String>,
}

impl DefinitionBuilder {
    /// A definition that starts in state `initial`.
    #[must_use]
    pub fn new(initial: &str) -> DefinitionBuilder {
        DefinitionBuilder {
            initial: initial.to_owned(),
            ..DefinitionBuilder::default()
        }
    }

    /// Ticks per second (60 unless set).
    #[must_use]
    pub fn tick_rate(mut self, hz: u32) -> DefinitionBuilder {
        self.tick_rate = Some(hz);
        self
    }

    /// A clip named `name`, read as `file` from the clip source.
    #[must_use]
    pub fn clip(mut self, name: &str, file: &str, looping: bool) -> DefinitionBuilder {
        self.clips.push(format!(
            "{}: (file: {}, looping: {looping})",
            quote(name),
            quote(file)
        ));
        self
    }

    /// A clip with named markers at `(name, seconds)`, fired as notifies
    /// when playback passes them (the states file's `events`).
    #[must_use]
    pub fn clip_with_events(
        mut self,
        name: &str,
        file: &str,
        looping: bool,
        events: &[(&str, f64)],
    ) -> DefinitionBuilder {
        let events: Vec<String> = events
            .iter()
            .map(|(marker, time)| format!("(name: {}, time: {time:?})", quote(marker)))
            .collect();
        self.clips.push(format!(
            "{}: (file: {}, looping: {looping}, events: [{}])",
            quote(name),
            quote(file),
            events.join(", ")
        ));
        self
    }

    /// A clip named `name` that is the mirror image of the clip `of`
    /// (`mirror_of`), looping as it does; joints pair by name.
    #[must_use]
    pub fn mirrored_clip(mut self, name: &str, of: &str) -> DefinitionBuilder {
        self.clips
            .push(format!("{}: (mirror_of: {})", quote(name), quote(of)));
        self
    }

    /// A parameter holding the stick's deflection, 0 to 1.
    #[must_use]
    pub fn stick_magnitude(mut self, name: &str) -> DefinitionBuilder {
        self.parameters
            .push(format!("{}: StickMagnitude", quote(name)));
        self
    }

    /// A parameter holding the stick's angle from the facing, in degrees.
    #[must_use]
    pub fn stick_angle(mut self, name: &str) -> DefinitionBuilder {
        self.parameters.push(format!("{}: StickAngle", quote(name)));
        self
    }

    /// A button, and a parameter of the same name that is 1 while it is
    /// held. Buttons are bits of [`Buttons`](crate::machine::Buttons) in the
    /// order they are added.
    #[must_use]
    pub fn button(mut self, name: &str) -> DefinitionBuilder {
        self.parameters
            .push(format!("{}: Button({})", quote(name), quote(name)));
        self.buttons.push(format!("{}: []", quote(name)));
        self
    }

    /// A float parameter the game sets, starting at `default`, kept within
    /// `range` when one is given.
    #[must_use]
    pub fn float(
        mut self,
        name: &str,
        default: f32,
        range: Option<(f32, f32)>,
    ) -> DefinitionBuilder {
        let range = range.map_or(String::new(), |(min, max)| {
            format!(", min: {min:?}, max: {max:?}")
        });
        self.parameters.push(format!(
            "{}: Float(default: {default:?}{range})",
            quote(name)
        ));
        self
    }

    /// A bool parameter the game sets, starting at `default`.
    #[must_use]
    pub fn bool(mut self, name: &str, default: bool) -> DefinitionBuilder {
        self.parameters
            .push(format!("{}: Bool(default: {default})", quote(name)));
        self
    }

    /// A trigger the game fires.
    #[must_use]
    pub fn trigger(mut self, name: &str) -> DefinitionBuilder {
        self.parameters.push(format!("{}: Trigger", quote(name)));
        self
    }

    /// A state playing `clip` with root motion and steering.
    #[must_use]
    pub fn state(mut self, name: &str, clip: &str) -> DefinitionBuilder {
        self.states
            .push(format!("{}: (clip: {})", quote(name), quote(clip)));
        self
    }

    /// A state playing `clip` on the spot (no root motion, no steering).
    #[must_use]
    pub fn state_in_place(mut self, name: &str, clip: &str) -> DefinitionBuilder {
        self.states.push(format!(
            "{}: (clip: {}, root_motion: false)",
            quote(name),
            quote(clip)
        ));
        self
    }

    /// A transition from `from` (`None`: from any other state) to `to`,
    /// tried in the order added (the first whose condition holds wins). An
    /// inertialization must be one a states file can write: a spring or a
    /// quintic (without overshoot clamping) for root and joints alike;
    /// another is reported by [`DefinitionBuilder::build`].
    #[must_use]
    pub fn transition(
        mut self,
        from: Option<&str>,
        to: &str,
        when: When,
        blend: BlendSpec,
    ) -> DefinitionBuilder {
        let priority = -(self.transitions.len() as i64);
        self.transitions.push(format!(
            "(from: {}, to: {}, when: {}, blend: {}, priority: {priority})",
            quote(from.unwrap_or("*")),
            quote(to),
            condition(&when),
            blend_text(&blend),
        ));
        self
    }

    /// The states file this builder stands for, as RON: what
    /// [`DefinitionBuilder::build`] loads, and where its errors point.
    #[must_use]
    pub fn to_ron(&self) -> String {
        let mut out = String::from("Controller(\n");
        if let Some(hz) = self.tick_rate {
            let _ = writeln!(out, "    tick_rate: {hz},");
        }
        for (key, items) in [
            ("clips", &self.clips),
            ("parameters", &self.parameters),
            ("states", &self.states),
        ] {
            let _ = writeln!(
                out,
                "    {key}: {{\n        {}\n    }},",
                items.join(",\n        ")
            );
        }
        let _ = writeln!(out, "    initial: {},", quote(&self.initial));
        let _ = writeln!(
            out,
            "    transitions: [\n        {}\n    ],",
            self.transitions.join(",\n        ")
        );
        let _ = writeln!(
            out,
            "    bindings: (stick: [], buttons: {{ {} }}),\n)",
            self.buttons.join(", ")
        );
        out
    }

    /// Loads the definition with its clips from `clips`, validating it as a
    /// states file is validated; errors point into [`DefinitionBuilder::to_ron`],
    /// named `<builder>`.
    pub fn build(&self, clips: impl ClipSource) -> Result<Definition, LoadErrors> {
        Definition::from_str_named(Path::new("<builder>"), &self.to_ron(), clips)
    }
}

/// A RON string literal.
fn quote(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{{{:x}}}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A condition in the states file's syntax.
fn condition(when: &When) -> String {
    let list = |items: &[When]| items.iter().map(condition).collect::<Vec<_>>().join(", ");
    match when {
        When::Always => "Always".to_owned(),
        When::Gt(p, v) => format!("Gt({}, {v:?})", quote(p)),
        When::Lt(p, v) => format!("Lt({}, {v:?})", quote(p)),
        When::Held(b) => format!("Held({})", quote(b)),
        When::Is(b) => format!("Is({})", quote(b)),
        When::Triggered(t) => format!("Triggered({})", quote(t)),
        When::StateTime(t) => format!("StateTime({t:?})"),
        When::ClipEnded => "ClipEnded".to_owned(),
        When::And(items) => format!("And([{}])", list(items)),
        When::Or(items) => format!("Or([{}])", list(items)),
        When::Not(inner) => format!("Not({})", condition(inner)),
    }
}

/// A blend in the states file's syntax. An inertialization the file cannot
/// write becomes a blend name the loader reports, at its place.
fn blend_text(blend: &BlendSpec) -> String {
    match *blend {
        BlendSpec::Cut => "Cut".to_owned(),
        BlendSpec::Crossfade { duration } => format!("Crossfade(duration: {duration:?})"),
        BlendSpec::Inertialize(config) => match (config.root, config.joints) {
            (InertialForm::Spring { halflife: a }, InertialForm::Spring { halflife: b })
                if a == b =>
            {
                format!("Inertialize(halflife: {a:?})")
            }
            (
                InertialForm::Quintic {
                    duration: a,
                    clamp_overshoot: false,
                },
                InertialForm::Quintic {
                    duration: b,
                    clamp_overshoot: false,
                },
            ) if a == b => format!("Quintic(duration: {a:?})"),
            _ => "InertializationAStatesFileCannotWrite".to_owned(),
        },
        BlendSpec::Dead { duration, halflife } => {
            format!("Dead(duration: {duration:?}, halflife: {halflife:?})")
        }
    }
}
