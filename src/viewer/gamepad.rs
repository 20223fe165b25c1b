//! Gamepads through gilrs (cargo feature `gamepad`). The first connected pad
//! drives the stick; plugging one in mid-play picks it up, unplugging it gives
//! neutral input. The mapping itself lives in [`super::input`].
//!
//! Without the feature, [`Pads`] never reports a pad.

use super::input::PadState;
#[cfg(feature = "gamepad")]
use crate::machine::bindings::{GamepadAxis, GamepadButton};

/// Trigger travel past which a trigger counts as a held button.
#[cfg(feature = "gamepad")]
const TRIGGER_PRESS: f32 = 0.5;

/// The connected gamepads, as far as input cares.
pub struct Pads {
    #[cfg(feature = "gamepad")]
    gilrs: Option<gilrs::Gilrs>,
    #[cfg(feature = "gamepad")]
    active: Option<gilrs::GamepadId>,
    #[cfg(feature = "gamepad")]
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
            #[cfg(feature = "gamepad")]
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
        return self.active.map(|_| &self.state);
        #[cfg(not(feature = "gamepad"))]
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
        self.state.axes.clear();
        self.state.axes.extend(
            AXES.iter()
                .map(|(ours, theirs)| (*ours, pad.value(*theirs))),
        );
        self.state.buttons.clear();
        for (ours, theirs) in BUTTONS {
            let pressed = pad
                .button_data(theirs)
                .is_some_and(|d| d.value() > TRIGGER_PRESS || d.is_pressed());
            if pressed {
                self.state.buttons.push(ours);
            }
        }
    }
}

impl Default for Pads {
    fn default() -> Self {
        Pads::new()
    }
}

/// Bindings' axes and the gilrs axes they read.
#[cfg(feature = "gamepad")]
const AXES: [(GamepadAxis, gilrs::Axis); 8] = [
    (GamepadAxis::LeftStickX, gilrs::Axis::LeftStickX),
    (GamepadAxis::LeftStickY, gilrs::Axis::LeftStickY),
    (GamepadAxis::RightStickX, gilrs::Axis::RightStickX),
    (GamepadAxis::RightStickY, gilrs::Axis::RightStickY),
    (GamepadAxis::LeftZ, gilrs::Axis::LeftZ),
    (GamepadAxis::RightZ, gilrs::Axis::RightZ),
    (GamepadAxis::DPadX, gilrs::Axis::DPadX),
    (GamepadAxis::DPadY, gilrs::Axis::DPadY),
];

/// Bindings' buttons and the gilrs buttons they read.
#[cfg(feature = "gamepad")]
const BUTTONS: [(GamepadButton, gilrs::Button); 17] = [
    (GamepadButton::South, gilrs::Button::South),
    (GamepadButton::East, gilrs::Button::East),
    (GamepadButton::North, gilrs::Button::North),
    (GamepadButton::West, gilrs::Button::West),
    (GamepadButton::LeftTrigger, gilrs::Button::LeftTrigger),
    (GamepadButton::LeftTrigger2, gilrs::Button::LeftTrigger2),
    (GamepadButton::RightTrigger, gilrs::Button::RightTrigger),
    (GamepadButton::RightTrigger2, gilrs::Button::RightTrigger2),
    (GamepadButton::Select, gilrs::Button::Select),
    (GamepadButton::Start, gilrs::Button::Start),
    (GamepadButton::Mode, gilrs::Button::Mode),
    (GamepadButton::LeftThumb, gilrs::Button::LeftThumb),
    (GamepadButton::RightThumb, gilrs::Button::RightThumb),
    (GamepadButton::DPadUp, gilrs::Button::DPadUp),
    (GamepadButton::DPadDown, gilrs::Button::DPadDown),
    (GamepadButton::DPadLeft, gilrs::Button::DPadLeft),
    (GamepadButton::DPadRight, gilrs::Button::DPadRight),
];
