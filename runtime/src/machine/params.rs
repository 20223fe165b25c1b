//! Game parameters: floats, bools and triggers that a game sets between
//! ticks, next to the parameters derived from input (stick magnitude and
//! angle, buttons).
//!
//! ```text
//!   states file             game, between ticks               tick
//!   "aim":    Float(…)  ─▶  set_float("aim", 0.4)   ─┐
//!   "crouch": Bool(…)   ─▶  set_bool(crouch, true)  ─┼─▶ conditions read the values
//!   "jump":   Trigger   ─▶  fire_trigger("jump")    ─┘    (no string look-up)
//! ```
//!
//! A game sets them by name, which searches the definition's parameters,
//! or through a typed handle ([`FloatParam`], [`BoolParam`],
//! [`TriggerParam`]) resolved once from the [`Definition`], which only
//! checks that it belongs to the controller's definition. Values live in
//! the controller's parameter array, sized when it is made, so neither way
//! allocates.
//!
//! * A **float** holds its value until it is set again; a value outside
//!   its declared range is clamped into it; one that is not finite is
//!   refused.
//! * A **bool** holds its value until it is set again; conditions test it
//!   with `Is` (or `Held`) as they test a button.
//! * A **trigger** is a one-shot: `Triggered` holds in the tick after it
//!   is fired. It is consumed when a transition whose condition names it
//!   starts; while such a transition waits for its source frame (pending)
//!   it stays set, and otherwise it is cleared at the end of the tick.

use super::definition::{Definition, ParameterSource};
use std::fmt;

/// The three types of parameter a condition can read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParameterKind {
    /// A number: compared with `Gt`, `Ge`, `Lt`, `Le`.
    Float,
    /// On or off: tested with `Is` or `Held`.
    Bool,
    /// A one-shot event: tested with `Triggered`.
    Trigger,
}

impl fmt::Display for ParameterKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ParameterKind::Float => "float",
            ParameterKind::Bool => "bool",
            ParameterKind::Trigger => "trigger",
        })
    }
}

impl ParameterSource {
    /// The parameter's type: stick magnitude and angle are floats, a button
    /// is a bool.
    #[must_use]
    pub fn kind(&self) -> ParameterKind {
        match self {
            ParameterSource::StickMagnitude
            | ParameterSource::StickAngle
            | ParameterSource::Float { .. } => ParameterKind::Float,
            ParameterSource::Button(_) | ParameterSource::Bool { .. } => ParameterKind::Bool,
            ParameterSource::Trigger => ParameterKind::Trigger,
        }
    }

    /// Whether the game sets it (a float, bool or trigger), rather than the
    /// tick deriving it from input.
    #[must_use]
    pub fn is_game(&self) -> bool {
        matches!(
            self,
            ParameterSource::Float { .. } | ParameterSource::Bool { .. } | ParameterSource::Trigger
        )
    }

    /// The value a controller starts with: a game parameter's default, 0
    /// for the rest (until the first tick derives them).
    #[must_use]
    pub fn initial_value(&self) -> f32 {
        match *self {
            ParameterSource::Float { default, .. } => default,
            ParameterSource::Bool { default } => f32::from(u8::from(default)),
            _ => 0.0,
        }
    }
}

/// Why a parameter could not be set.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// No parameter has the name.
    #[error("unknown parameter \"{name}\"; the states file declares: {known}")]
    Unknown {
        /// The name asked for.
        name: String,
        /// The parameters the definition declares.
        known: String,
    },
    /// The parameter is of another type.
    #[error("parameter \"{name}\" is a {found}, not a {expected}")]
    WrongType {
        /// The parameter.
        name: String,
        /// The type the call sets.
        expected: ParameterKind,
        /// The parameter's type.
        found: ParameterKind,
    },
    /// The parameter is derived from input every tick.
    #[error(
        "parameter \"{name}\" is derived from input every tick; only Float, Bool and Trigger parameters are set by the game"
    )]
    Derived {
        /// The parameter.
        name: String,
    },
    /// A float value that is not a finite number.
    #[error("parameter \"{name}\" cannot be set to {value}: it is not a finite number")]
    NotFinite {
        /// The parameter.
        name: String,
        /// The value refused.
        value: f32,
    },
    /// A handle resolved from another definition (one swapped out since).
    #[error(
        "a handle to parameter {index} was resolved from another definition; resolve it again from this one"
    )]
    StaleHandle {
        /// The handle's parameter index.
        index: usize,
    },
}

macro_rules! handle {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub struct $name {
            index: usize,
            definition: u64,
        }

        impl $name {
            /// The parameter's index in [`Definition::parameters`] (and in
            /// [`crate::machine::Controller::parameters`]).
            #[must_use]
            pub fn index(self) -> usize {
                self.index
            }
        }
    };
}

handle!(
    /// A float parameter of one definition, resolved once by
    /// [`Definition::float_parameter`].
    FloatParam
);
handle!(
    /// A bool parameter of one definition, resolved once by
    /// [`Definition::bool_parameter`].
    BoolParam
);
handle!(
    /// A trigger of one definition, resolved once by [`Definition::trigger`].
    TriggerParam
);

/// A parameter given by name or by a handle of type `H`: what
/// [`crate::machine::Controller::set_float`] and its siblings take.
pub trait ParamKey<H> {
    /// The parameter's index in `def`, checked to be a game parameter of
    /// the handle's type.
    fn resolve(self, def: &Definition) -> Result<usize, ParamError>;
}

/// Resolves a name to a game parameter of type `kind`.
fn by_name(def: &Definition, name: &str, kind: ParameterKind) -> Result<usize, ParamError> {
    let Some(index) = def.parameters.iter().position(|p| p.name == name) else {
        let known: Vec<&str> = def.parameters.iter().map(|p| p.name.as_str()).collect();
        return Err(ParamError::Unknown {
            name: name.to_owned(),
            known: if known.is_empty() {
                "no parameters".to_owned()
            } else {
                known.join(", ")
            },
        });
    };
    let source = &def.parameters[index].source;
    if source.kind() != kind {
        return Err(ParamError::WrongType {
            name: name.to_owned(),
            expected: kind,
            found: source.kind(),
        });
    }
    if !source.is_game() {
        return Err(ParamError::Derived {
            name: name.to_owned(),
        });
    }
    Ok(index)
}

macro_rules! keys {
    ($handle:ident, $kind:expr) => {
        impl ParamKey<$handle> for &str {
            fn resolve(self, def: &Definition) -> Result<usize, ParamError> {
                by_name(def, self, $kind)
            }
        }

        impl ParamKey<$handle> for $handle {
            fn resolve(self, def: &Definition) -> Result<usize, ParamError> {
                if self.definition == def.id {
                    Ok(self.index)
                } else {
                    Err(ParamError::StaleHandle { index: self.index })
                }
            }
        }
    };
}

keys!(FloatParam, ParameterKind::Float);
keys!(BoolParam, ParameterKind::Bool);
keys!(TriggerParam, ParameterKind::Trigger);

impl Definition {
    /// The handle of the float parameter `name`, for
    /// [`crate::machine::Controller::set_float`] without a look-up.
    pub fn float_parameter(&self, name: &str) -> Result<FloatParam, ParamError> {
        let index = by_name(self, name, ParameterKind::Float)?;
        Ok(FloatParam {
            index,
            definition: self.id,
        })
    }

    /// The handle of the bool parameter `name`.
    pub fn bool_parameter(&self, name: &str) -> Result<BoolParam, ParamError> {
        let index = by_name(self, name, ParameterKind::Bool)?;
        Ok(BoolParam {
            index,
            definition: self.id,
        })
    }

    /// The handle of the trigger `name`.
    pub fn trigger(&self, name: &str) -> Result<TriggerParam, ParamError> {
        let index = by_name(self, name, ParameterKind::Trigger)?;
        Ok(TriggerParam {
            index,
            definition: self.id,
        })
    }

    /// The index of a parameter by name.
    #[must_use]
    pub fn parameter_index(&self, name: &str) -> Option<usize> {
        self.parameters.iter().position(|p| p.name == name)
    }

    /// Whether any parameter is set by the game (float, bool or trigger).
    #[must_use]
    pub fn has_game_parameters(&self) -> bool {
        self.parameters.iter().any(|p| p.source.is_game())
    }
}

/// A process-wide number for each definition made, which handles carry so
/// that one resolved from another definition is refused. It never reaches
/// the simulation.
pub(super) fn next_definition_id() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}
