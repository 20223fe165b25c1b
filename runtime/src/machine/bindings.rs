//! Input bindings: which keys and gamepad controls make the stick, the
//! buttons, and presses of the game's bool and trigger parameters. The core
//! only names them; a viewer reads its devices and calls
//! [`Bindings::input_frame`] and [`ParameterBinding::pressed`].

use super::input::{Buttons, InputFrame};
pub use super::schema::{GamepadAxis, GamepadButton};
use glam::Vec2;

/// A compiled stick source.
#[derive(Debug, Clone, PartialEq)]
pub enum StickSource {
    /// Four keys: up (+y), down (−y), left (−x), right (+x).
    Keys {
        /// +y.
        up: String,
        /// −y.
        down: String,
        /// −x.
        left: String,
        /// +x.
        right: String,
    },
    /// Two gamepad axes.
    Gamepad {
        /// The x axis.
        x: GamepadAxis,
        /// The y axis.
        y: GamepadAxis,
    },
}

/// A compiled button source.
#[derive(Debug, Clone, PartialEq)]
pub enum ButtonInput {
    /// A key, by winit `KeyCode` name.
    Key(String),
    /// A gamepad button.
    Gamepad(GamepadButton),
}

/// One named button and what presses it.
#[derive(Debug, Clone, PartialEq)]
pub struct ButtonBinding {
    /// The name the states file and traces use.
    pub name: String,
    /// Any of these presses it.
    pub sources: Vec<ButtonInput>,
}

/// Keys and gamepad buttons bound to a game parameter (a bool or a
/// trigger): a viewer fires the trigger, or flips the bool, on each press.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterBinding {
    /// The parameter's name.
    pub name: String,
    /// Its index in the definition's parameters.
    pub parameter: usize,
    /// Any of these presses it.
    pub sources: Vec<ButtonInput>,
}

impl ParameterBinding {
    /// Whether any of its sources is down now.
    pub fn pressed(
        &self,
        key: impl Fn(&str) -> bool,
        button: impl Fn(GamepadButton) -> bool,
    ) -> bool {
        self.sources.iter().any(|s| match s {
            ButtonInput::Key(k) => key(k),
            ButtonInput::Gamepad(g) => button(*g),
        })
    }
}

/// All bindings of a controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Bindings {
    /// The stick's radial dead zone.
    pub dead_zone: f32,
    /// Stick sources; each set of keys gives a stick inside the unit disc
    /// (a diagonal reads length 1, not √2), their values add up and the sum
    /// is clamped to the unit disc.
    pub stick: Vec<StickSource>,
    /// Named buttons, in bit order of [`Buttons`].
    pub buttons: Vec<ButtonBinding>,
    /// The game's bool and trigger parameters that keys or gamepad buttons
    /// press, in the file's order.
    pub parameters: Vec<ParameterBinding>,
}

impl Bindings {
    /// The button names, in bit order.
    #[must_use]
    pub fn button_names(&self) -> Vec<String> {
        self.buttons.iter().map(|b| b.name.clone()).collect()
    }

    /// The index of a button name.
    #[must_use]
    pub fn button_index(&self, name: &str) -> Option<usize> {
        self.buttons.iter().position(|b| b.name == name)
    }

    /// Builds an input frame from device state. `key(name)` says whether a
    /// key is down, `axis` and `button` read the gamepad. The stick comes out
    /// in the device's own terms; a viewer turns it into world terms.
    pub fn input_frame(
        &self,
        key: impl Fn(&str) -> bool,
        axis: impl Fn(GamepadAxis) -> f32,
        button: impl Fn(GamepadButton) -> bool,
    ) -> InputFrame {
        let mut stick = Vec2::ZERO;
        for source in &self.stick {
            stick += match source {
                StickSource::Keys {
                    up,
                    down,
                    left,
                    right,
                } => {
                    let v = |k: &String| if key(k) { 1.0 } else { 0.0 };
                    Vec2::new(v(right) - v(left), v(up) - v(down)).clamp_length_max(1.0)
                }
                StickSource::Gamepad { x, y } => Vec2::new(axis(*x), axis(*y)),
            };
        }
        let mut buttons = Buttons::NONE;
        for (i, b) in self.buttons.iter().enumerate() {
            let held = b.sources.iter().any(|s| match s {
                ButtonInput::Key(k) => key(k),
                ButtonInput::Gamepad(g) => button(*g),
            });
            buttons = buttons.with(i, held);
        }
        InputFrame::new(stick.clamp_length_max(1.0), buttons)
    }
}

/// The key names a states file may bind: winit's `KeyCode` variant names.
#[must_use]
pub fn known_keys() -> Vec<String> {
    let mut keys: Vec<String> = ('A'..='Z').map(|c| format!("Key{c}")).collect();
    keys.extend((0..=9).map(|d| format!("Digit{d}")));
    keys.extend((0..=9).map(|d| format!("Numpad{d}")));
    keys.extend((1..=12).map(|d| format!("F{d}")));
    keys.extend(
        [
            "ArrowUp",
            "ArrowDown",
            "ArrowLeft",
            "ArrowRight",
            "Space",
            "Enter",
            "Tab",
            "Escape",
            "Backspace",
            "ShiftLeft",
            "ShiftRight",
            "ControlLeft",
            "ControlRight",
            "AltLeft",
            "AltRight",
            "SuperLeft",
            "SuperRight",
            "CapsLock",
            "Comma",
            "Period",
            "Slash",
            "Semicolon",
            "Quote",
            "BracketLeft",
            "BracketRight",
            "Minus",
            "Equal",
            "Backquote",
            "Backslash",
            "Home",
            "End",
            "PageUp",
            "PageDown",
            "Insert",
            "Delete",
        ]
        .map(String::from),
    );
    keys
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_and_axes_add_and_buttons_map_to_bits() {
        let b = Bindings {
            dead_zone: 0.1,
            stick: vec![
                StickSource::Keys {
                    up: "KeyW".into(),
                    down: "KeyS".into(),
                    left: "KeyA".into(),
                    right: "KeyD".into(),
                },
                StickSource::Gamepad {
                    x: GamepadAxis::LeftStickX,
                    y: GamepadAxis::LeftStickY,
                },
            ],
            buttons: vec![ButtonBinding {
                name: "run".into(),
                sources: vec![
                    ButtonInput::Key("ShiftLeft".into()),
                    ButtonInput::Gamepad(GamepadButton::South),
                ],
            }],
            parameters: vec![ParameterBinding {
                name: "jump".into(),
                parameter: 3,
                sources: vec![ButtonInput::Key("Space".into())],
            }],
        };
        assert!(b.parameters[0].pressed(|k| k == "Space", |_| false));
        assert!(!b.parameters[0].pressed(|k| k == "KeyW", |_| true));
        let f = b.input_frame(
            |k| k == "KeyW" || k == "ShiftLeft",
            |a| match a {
                GamepadAxis::LeftStickX => 0.25,
                GamepadAxis::LeftStickY => -0.5,
                _ => 9.0,
            },
            |_| false,
        );
        assert_eq!(f.stick, Vec2::new(0.25, 0.5));
        assert!(f.buttons.is_held(0));
        let f = b.input_frame(|_| false, |_| 0.0, |g| g == GamepadButton::South);
        assert!(f.buttons.is_held(0));
        assert!(known_keys().contains(&"ShiftLeft".to_string()));
    }

    #[test]
    fn keyboard_diagonals_stay_on_the_unit_disc() {
        let b = Bindings {
            dead_zone: 0.1,
            stick: vec![
                StickSource::Keys {
                    up: "KeyW".into(),
                    down: "KeyS".into(),
                    left: "KeyA".into(),
                    right: "KeyD".into(),
                },
                StickSource::Gamepad {
                    x: GamepadAxis::LeftStickX,
                    y: GamepadAxis::LeftStickY,
                },
            ],
            buttons: vec![],
            parameters: vec![],
        };
        let f = b.input_frame(|k| k == "KeyW" || k == "KeyD", |_| 0.0, |_| false);
        assert!((f.stick.length() - 1.0).abs() < 1e-6, "{}", f.stick);
        assert!((f.stick.x - f.stick.y).abs() < 1e-6);
        // Keys and a pad pushed the same way still add up to length 1.
        let f = b.input_frame(|k| k == "KeyW", |_| 0.7, |_| false);
        assert!(f.stick.length() <= 1.0 + 1e-6, "{}", f.stick);
        let f = b.input_frame(|k| k == "KeyW", |_| 0.0, |_| false);
        assert_eq!(f.stick, Vec2::Y);
    }
}
