//! Device state to [`InputFrame`]: what the keyboard and a gamepad mean for
//! one tick, through the states file's [`Bindings`].
//!
//! Devices report raw state (key codes held, gamepad axes and buttons); this
//! module knows nothing of winit or gilrs, so the mapping — axes, buttons,
//! unplugging, the camera-relative stick — is tested without any device.
//! The controller applies the bindings' radial dead zone to the stick it
//! receives.
//!
//! ```text
//!  key codes held ─┐                          ┌─ stick in world terms (x → +X, y → +Z)
//!                  ├─ Bindings::input_frame ──┤   (rotated by the camera's yaw)
//!  gamepad or none ┘   (screen terms)         └─ buttons (bit per bound name)
//! ```

use crate::machine::bindings::{GamepadAxis, GamepadButton};
use crate::machine::{Bindings, InputFrame};
use glam::Vec2;

/// A gamepad's state as far as bindings care.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PadState {
    /// Axis values in −1..1 (stick y up positive); axes not listed read 0.
    pub axes: Vec<(GamepadAxis, f32)>,
    /// The buttons held (triggers count once pressed past half).
    pub buttons: Vec<GamepadButton>,
}

impl PadState {
    /// An axis value; missing or non-finite values read 0.
    #[must_use]
    pub fn axis(&self, axis: GamepadAxis) -> f32 {
        self.axes
            .iter()
            .find(|(a, _)| *a == axis)
            .map(|(_, v)| *v)
            .filter(|v| v.is_finite())
            .unwrap_or(0.0)
    }

    /// Whether a button is held.
    #[must_use]
    pub fn held(&self, button: GamepadButton) -> bool {
        self.buttons.contains(&button)
    }
}

/// Builds one tick's input from the keys held (winit `KeyCode` names such as
/// `KeyW`, `ShiftLeft`) and the gamepad, if one is plugged in: `None` reads
/// as a pad at rest. `to_world` turns the screen-terms stick into world terms.
#[must_use]
pub fn input_frame(
    bindings: &Bindings,
    keys_held: &[String],
    pad: Option<&PadState>,
    to_world: impl Fn(Vec2) -> Vec2,
) -> InputFrame {
    let rest = PadState::default();
    let pad = pad.unwrap_or(&rest);
    let frame = bindings.input_frame(
        |key| keys_held.iter().any(|k| k == key),
        |axis| pad.axis(axis),
        |button| pad.held(button),
    );
    InputFrame {
        stick: to_world(frame.stick),
        ..frame
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machine::bindings::{ButtonBinding, ButtonInput, StickSource};
    use crate::machine::input::apply_dead_zone;

    fn bindings() -> Bindings {
        Bindings {
            dead_zone: 0.15,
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
                    ButtonInput::Gamepad(GamepadButton::RightTrigger2),
                ],
            }],
            parameters: vec![],
        }
    }

    fn pad(x: f32, y: f32, buttons: &[GamepadButton]) -> PadState {
        PadState {
            axes: vec![(GamepadAxis::LeftStickX, x), (GamepadAxis::LeftStickY, y)],
            buttons: buttons.to_vec(),
        }
    }

    /// What the controller steers by: the frame's stick after the dead zone.
    fn steered(frame: &InputFrame, b: &Bindings) -> Vec2 {
        apply_dead_zone(frame.stick, b.dead_zone)
    }

    #[test]
    fn gamepad_axes_become_the_stick() {
        let b = bindings();
        let frame = input_frame(&b, &[], Some(&pad(0.0, 1.0, &[])), |v| v);
        assert_eq!(frame.stick, Vec2::Y);
        let half = input_frame(&b, &[], Some(&pad(-0.5, 0.0, &[])), |v| v);
        assert_eq!(half.stick, Vec2::new(-0.5, 0.0));
        assert!(
            steered(&half, &b).x < -0.3,
            "outside the dead zone it steers"
        );
    }

    #[test]
    fn small_deflections_fall_in_the_dead_zone() {
        let b = bindings();
        for (x, y) in [(0.1, 0.0), (0.0, -0.12), (0.08, 0.08)] {
            let frame = input_frame(&b, &[], Some(&pad(x, y, &[])), |v| v);
            assert_eq!(steered(&frame, &b), Vec2::ZERO, "({x}, {y})");
        }
    }

    #[test]
    fn an_unplugged_pad_is_neutral_input() {
        let b = bindings();
        let held = input_frame(
            &b,
            &[],
            Some(&pad(0.9, 0.4, &[GamepadButton::RightTrigger2])),
            |v| v,
        );
        assert!(held.buttons.is_held(0) && held.stick != Vec2::ZERO);
        let unplugged = input_frame(&b, &[], None, |v| v);
        assert_eq!(unplugged, InputFrame::NEUTRAL);
    }

    #[test]
    fn garbage_axes_read_as_rest() {
        let frame = input_frame(
            &bindings(),
            &[],
            Some(&pad(f32::NAN, f32::INFINITY, &[])),
            |v| v,
        );
        assert_eq!(frame.stick, Vec2::ZERO);
    }

    #[test]
    fn keys_and_buttons_follow_the_bindings() {
        let b = bindings();
        let keys = ["KeyW".to_string(), "ShiftLeft".to_string()];
        let frame = input_frame(&b, &keys, None, |v| v);
        assert_eq!(frame.stick, Vec2::Y);
        assert!(frame.buttons.is_held(0));
        let other = input_frame(&b, &["KeyQ".to_string()], None, |v| v);
        assert_eq!(other, InputFrame::NEUTRAL);
    }

    #[test]
    fn keyboard_diagonals_are_clamped_to_the_unit_disc_before_turning() {
        // W+D in a camera turned 30°: the recorded stick has length 1, not
        // 1.41 (it was (-0.26, 1.39) before the clamp).
        let b = bindings();
        let keys = ["KeyW".to_string(), "KeyD".to_string()];
        let (s, c) = 30f32.to_radians().sin_cos();
        let frame = input_frame(&b, &keys, None, |v| {
            Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
        });
        assert!((frame.stick.length() - 1.0).abs() < 1e-6, "{}", frame.stick);
    }

    #[test]
    fn the_stick_is_turned_into_world_terms() {
        let b = bindings();
        let keys = ["KeyD".to_string()];
        let frame = input_frame(&b, &keys, None, |v| Vec2::new(-v.y, v.x));
        assert_eq!(frame.stick, Vec2::Y);
    }
}
