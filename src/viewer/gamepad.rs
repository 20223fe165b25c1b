//! Gamepads through gilrs (cargo feature `gamepad`). The first connected pad
//! drives the stick; plugging one in mid-play picks it up, unplugging it gives
//! neutral input. The mapping itself lives in [`super::input`].
//!
//! Without the feature, [`Pads`] never reports a pad.

use super::input::PadState;

/// Trigger travel past which a trigger counts as a held button.
#[cfg(feature = "gamepad")]
const TRIGGER_PRESS: f32 = 0.5;

/// The connected gamepads, as far as input cares.
pub struct Pads {
    #[cfg(feature = "gamepad")]
    gilrs: Option<gilrs::Gilrs>,
    #[cfg(feature = "gamepad")]
    active: Option<gilrs::GamepadId>,
    state: PadState,
}

impl Pads {
    /// Starts listening for gamepads (a failure to start means no gamepads).
    #[must_use]
    pub fn new() -> Pads {
        Pads {
            #[cfg(feature = "gamepad")]
            gilrs: gilrs::Gilrs::new().ok(),
            #[cfg(feature = "gamepad")]
            active: None,
            state: PadState::default(),
        }
    }

    /// Whether a pad is driving input.
    #[must_use]
    pub fn connected(&self) -> bool {
        self.state().is_some()
    }

    /// The active pad's state, or `None` when none is connected.
    #[must_use]
    pub fn state(&self) -> Option<&PadState> {
        #[cfg(feature = "gamepad")]
        if self.active.is_some() {
            return Some(&self.state);
        }
        let _ = &self.state;
        None
    }

    /// Drains device events and refreshes the active pad's state.
    pub fn poll(&mut self) {
        #[cfg(feature = "gamepad")]
        self.poll_gilrs();
    }

    #[cfg(feature = "gamepad")]
    fn poll_gilrs(&mut self) {
        let Some(gilrs) = &mut self.gilrs else { return };
        while let Some(event) = gilrs.next_event() {
            match event.event {
                gilrs::EventType::Connected if self.active.is_none() => {
                    self.active = Some(event.id)
                }
                gilrs::EventType::Disconnected if self.active == Some(event.id) => {
                    self.active = gilrs
                        .gamepads()
                        .map(|(id, _)| id)
                        .find(|id| *id != event.id);
                }
                _ => {}
            }
        }
        if self.active.is_none() {
            self.active = gilrs.gamepads().map(|(id, _)| id).next();
        }
        let Some(pad) = self.active.map(|id| gilrs.gamepad(id)) else {
            return;
        };
        if !pad.is_connected() {
            self.active = None;
            return;
        }
        self.state.left_x = pad.value(gilrs::Axis::LeftStickX);
        self.state.left_y = pad.value(gilrs::Axis::LeftStickY);
        self.state.buttons.clear();
        for button in ALL_BUTTONS {
            let pressed = pad
                .button_data(button)
                .is_some_and(|d| d.value() > TRIGGER_PRESS || d.is_pressed());
            if pressed {
                self.state.buttons.push(format!("{button:?}"));
            }
        }
    }
}

impl Default for Pads {
    fn default() -> Self {
        Pads::new()
    }
}

/// The buttons bindings can name, by their gilrs names.
#[cfg(feature = "gamepad")]
const ALL_BUTTONS: [gilrs::Button; 14] = [
    gilrs::Button::South,
    gilrs::Button::East,
    gilrs::Button::North,
    gilrs::Button::West,
    gilrs::Button::LeftTrigger,
    gilrs::Button::LeftTrigger2,
    gilrs::Button::RightTrigger,
    gilrs::Button::RightTrigger2,
    gilrs::Button::Select,
    gilrs::Button::Start,
    gilrs::Button::DPadUp,
    gilrs::Button::DPadDown,
    gilrs::Button::DPadLeft,
    gilrs::Button::DPadRight,
];
