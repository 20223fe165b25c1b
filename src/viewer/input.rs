//! Device-independent input: what a keyboard or gamepad means for one tick.
//!
//! Devices report raw state (keys held, stick axes, buttons); this module maps
//! it to an [`InputFrame`] through [`Bindings`]. It knows nothing of winit or
//! gilrs, so the mapping — dead zone, camera-relative stick, unplugging — is
//! tested without any device.
//!
//! ```text
//!  keys held ─┐                       ┌─ stick (world x, z), |stick| ≤ 1
//!             ├─ screen stick ─ camera yaw ─▶ InputFrame
//!  pad axes ──┘   (dead zone)         └─ buttons (bit per bound action)
//! ```

use glam::Vec2;
use serde::{Deserialize, Serialize};

/// One tick of player input, in world terms.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct InputFrame {
    /// Desired direction and speed on the ground: x is world +X, y is world +Z.
    pub stick: Vec2,
    /// Held actions, one bit per entry of [`Bindings::actions`].
    pub buttons: u32,
}

impl InputFrame {
    /// Whether the action at `index` in the bindings is held.
    #[must_use]
    pub fn held(&self, index: usize) -> bool {
        index < 32 && self.buttons & (1 << index) != 0
    }
}

/// A named action and the keys and gamepad buttons that trigger it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionBinding {
    /// The action's name, as the state machine refers to it (e.g. `run`).
    pub name: String,
    /// Keyboard keys, by winit's logical name (`Shift`, `Space`, `e`).
    #[serde(default)]
    pub keys: Vec<String>,
    /// Gamepad buttons, by gilrs name (`South`, `RightTrigger2`).
    #[serde(default)]
    pub pad: Vec<String>,
}

/// How devices map to actions, read from the states file's `bindings`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bindings {
    /// The bound actions; an action's index is its bit in [`InputFrame::buttons`].
    pub actions: Vec<ActionBinding>,
    /// Radial dead zone of the gamepad stick, as a fraction of full tilt.
    #[serde(default = "default_dead_zone")]
    pub dead_zone: f32,
}

fn default_dead_zone() -> f32 {
    0.15
}

impl Default for Bindings {
    fn default() -> Self {
        Bindings {
            actions: vec![ActionBinding {
                name: "run".into(),
                keys: vec!["Shift".into()],
                pad: vec!["RightTrigger2".into(), "East".into()],
            }],
            dead_zone: default_dead_zone(),
        }
    }
}

impl Bindings {
    /// The bit index of an action, if bound.
    #[must_use]
    pub fn action(&self, name: &str) -> Option<usize> {
        self.actions.iter().position(|a| a.name == name)
    }

    /// The buttons mask for the keys held (names compared case-insensitively).
    #[must_use]
    pub fn keys_mask<'a>(&self, held: impl Iterator<Item = &'a str> + Clone) -> u32 {
        self.mask(|binding| {
            held.clone()
                .any(|k| binding.keys.iter().any(|b| b.eq_ignore_ascii_case(k)))
        })
    }

    /// The buttons mask for the gamepad buttons held.
    #[must_use]
    pub fn pad_mask<'a>(&self, held: impl Iterator<Item = &'a str> + Clone) -> u32 {
        self.mask(|binding| held.clone().any(|k| binding.pad.iter().any(|b| b == k)))
    }

    fn mask(&self, is_held: impl Fn(&ActionBinding) -> bool) -> u32 {
        self.actions
            .iter()
            .take(32)
            .enumerate()
            .filter(|(_, b)| is_held(b))
            .fold(0, |mask, (i, _)| mask | (1 << i))
    }
}

/// Which movement keys are held.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MoveKeys {
    /// W or ↑.
    pub forward: bool,
    /// S or ↓.
    pub back: bool,
    /// A or ←.
    pub left: bool,
    /// D or →.
    pub right: bool,
}

impl MoveKeys {
    /// The stick in screen terms (x right, y away from the viewer), unit
    /// length when any direction is held: `normalize(right − left, fwd − back)`.
    #[must_use]
    pub fn screen_stick(&self) -> Vec2 {
        let axis = |pos: bool, neg: bool| f32::from(u8::from(pos)) - f32::from(u8::from(neg));
        Vec2::new(axis(self.right, self.left), axis(self.forward, self.back)).normalize_or_zero()
    }
}

/// A gamepad's raw state, as far as the mapping cares.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PadState {
    /// Left stick x in −1..1, right positive.
    pub left_x: f32,
    /// Left stick y in −1..1, up positive.
    pub left_y: f32,
    /// Names of the buttons held (gilrs names; triggers count when pressed past half).
    pub buttons: Vec<String>,
}

/// Applies a radial dead zone and rescales the rest to full range:
/// `s' = s/|s| · clamp((|s| − d) / (1 − d), 0, 1)`.
#[must_use]
pub fn apply_dead_zone(stick: Vec2, dead_zone: f32) -> Vec2 {
    let length = stick.length();
    if length <= dead_zone || length == 0.0 {
        return Vec2::ZERO;
    }
    let scaled = ((length - dead_zone) / (1.0 - dead_zone).max(1e-6)).clamp(0.0, 1.0);
    stick / length * scaled
}

/// Maps a gamepad to a screen-terms stick and a buttons mask; `None` (no pad,
/// or unplugged) is neutral input.
#[must_use]
pub fn map_pad(pad: Option<&PadState>, bindings: &Bindings) -> (Vec2, u32) {
    let Some(pad) = pad else {
        return (Vec2::ZERO, 0);
    };
    let raw = Vec2::new(pad.left_x, pad.left_y);
    let finite = if raw.is_finite() { raw } else { Vec2::ZERO };
    let stick = apply_dead_zone(finite, bindings.dead_zone);
    let mask = bindings.pad_mask(pad.buttons.iter().map(String::as_str));
    (stick, mask)
}

/// Combines keyboard and gamepad: the larger stick wins, buttons are merged.
/// The stick is turned from screen into world terms by the camera's yaw.
#[must_use]
pub fn combine(
    keys: Vec2,
    key_buttons: u32,
    pad: (Vec2, u32),
    to_world: impl Fn(Vec2) -> Vec2,
) -> InputFrame {
    let screen = if pad.0.length_squared() > keys.length_squared() {
        pad.0
    } else {
        keys
    };
    InputFrame {
        stick: to_world(screen).clamp_length_max(1.0),
        buttons: key_buttons | pad.1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pad(x: f32, y: f32, buttons: &[&str]) -> PadState {
        PadState {
            left_x: x,
            left_y: y,
            buttons: buttons.iter().map(|s| s.to_string()).collect(),
        }
    }

    #[test]
    fn axes_map_to_the_stick_beyond_the_dead_zone() {
        let bindings = Bindings::default();
        let (stick, _) = map_pad(Some(&pad(0.0, 1.0, &[])), &bindings);
        assert!(
            (stick - Vec2::Y).length() < 1e-6,
            "full tilt stays full: {stick}"
        );
        let (half, _) = map_pad(Some(&pad(0.6, 0.0, &[])), &bindings);
        assert!(
            half.x > 0.0 && half.x < 0.6,
            "rescaled past the dead zone: {half}"
        );
        assert_eq!(half.y, 0.0);
    }

    #[test]
    fn small_deflections_inside_the_dead_zone_are_neutral() {
        let bindings = Bindings::default();
        for (x, y) in [(0.1, 0.0), (0.0, -0.12), (0.08, 0.08)] {
            assert_eq!(map_pad(Some(&pad(x, y, &[])), &bindings).0, Vec2::ZERO);
        }
        // Just outside, motion starts from zero, continuously.
        let edge = apply_dead_zone(Vec2::new(0.16, 0.0), 0.15);
        assert!(edge.x > 0.0 && edge.x < 0.05);
    }

    #[test]
    fn unplugged_pad_is_neutral() {
        let bindings = Bindings::default();
        assert_eq!(map_pad(None, &bindings), (Vec2::ZERO, 0));
        let frame = combine(Vec2::ZERO, 0, map_pad(None, &bindings), |v| v);
        assert_eq!(frame, InputFrame::default());
    }

    #[test]
    fn garbage_axes_do_not_propagate() {
        let (stick, _) = map_pad(Some(&pad(f32::NAN, 1.0, &[])), &Bindings::default());
        assert_eq!(stick, Vec2::ZERO);
    }

    #[test]
    fn buttons_follow_the_bindings() {
        let bindings = Bindings::default();
        let run = bindings.action("run").unwrap();
        let (_, mask) = map_pad(Some(&pad(0.0, 0.0, &["RightTrigger2"])), &bindings);
        assert!(
            InputFrame {
                stick: Vec2::ZERO,
                buttons: mask
            }
            .held(run)
        );
        let (_, none) = map_pad(Some(&pad(0.0, 0.0, &["North"])), &bindings);
        assert_eq!(none, 0);
        assert_eq!(bindings.keys_mask(["shift"].into_iter()), 1 << run);
    }

    #[test]
    fn keyboard_diagonals_are_unit_length_and_opposites_cancel() {
        let keys = MoveKeys {
            forward: true,
            right: true,
            ..MoveKeys::default()
        };
        assert!((keys.screen_stick().length() - 1.0).abs() < 1e-6);
        let both = MoveKeys {
            forward: true,
            back: true,
            ..MoveKeys::default()
        };
        assert_eq!(both.screen_stick(), Vec2::ZERO);
    }

    #[test]
    fn the_stronger_device_wins_and_world_mapping_applies() {
        let frame = combine(Vec2::new(0.0, 1.0), 0, (Vec2::new(0.3, 0.0), 2), |v| -v);
        assert_eq!(frame.stick, Vec2::new(0.0, -1.0));
        assert_eq!(frame.buttons, 2);
    }
}
