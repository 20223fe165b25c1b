//! What the player does in one tick: a stick and some buttons.

use glam::Vec2;

/// The buttons held in one tick, as a bit set over the controller's button
/// names (bit `i` is the `i`-th button its states file binds). A bit set
/// keeps [`InputFrame`] `Copy` and the tick allocation-free.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Buttons(pub u64);

impl Buttons {
    /// No button held.
    pub const NONE: Buttons = Buttons(0);

    /// The most buttons one controller can bind.
    pub const CAPACITY: usize = 64;

    /// Whether button `index` is held.
    #[must_use]
    pub fn is_held(self, index: usize) -> bool {
        index < Self::CAPACITY && self.0 & (1 << index) != 0
    }

    /// This set with button `index` held or released.
    #[must_use]
    pub fn with(self, index: usize, held: bool) -> Buttons {
        let bit = 1u64 << index;
        Buttons(if held { self.0 | bit } else { self.0 & !bit })
    }
}

/// One tick of input, in world terms: `stick.x` points along world +X and
/// `stick.y` along world +Z (the floor's forward). A viewer turns its
/// camera-relative stick into world terms before building one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InputFrame {
    /// The stick, each component in [−1, 1].
    pub stick: Vec2,
    /// The buttons held.
    pub buttons: Buttons,
}

impl InputFrame {
    /// No input: stick centred, no button.
    pub const NEUTRAL: InputFrame = InputFrame {
        stick: Vec2::ZERO,
        buttons: Buttons::NONE,
    };

    /// An input frame from a stick and buttons.
    #[must_use]
    pub fn new(stick: Vec2, buttons: Buttons) -> InputFrame {
        InputFrame { stick, buttons }
    }
}

/// The stick after a radial dead zone: lengths below `dead_zone` become
/// zero, and the rest is rescaled so that full deflection still reads 1:
///
/// `s' = s/|s| · clamp((|s| − d) / (1 − d), 0, 1)`
///
/// A radial zone (not per axis) keeps diagonal directions true.
#[must_use]
pub fn apply_dead_zone(stick: Vec2, dead_zone: f32) -> Vec2 {
    let length = stick.length();
    if !length.is_finite() || length <= dead_zone || length == 0.0 {
        return Vec2::ZERO;
    }
    let scaled = ((length - dead_zone) / (1.0 - dead_zone)).clamp(0.0, 1.0);
    stick * (scaled / length)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_zone_zeroes_small_sticks_and_keeps_full_deflection() {
        assert_eq!(apply_dead_zone(Vec2::new(0.1, 0.05), 0.15), Vec2::ZERO);
        let full = apply_dead_zone(Vec2::new(0.0, 1.0), 0.15);
        assert!((full.length() - 1.0).abs() < 1e-6);
        let diagonal = apply_dead_zone(Vec2::new(1.0, 1.0), 0.15);
        assert!((diagonal.length() - 1.0).abs() < 1e-6);
        assert!((diagonal.x - diagonal.y).abs() < 1e-6);
        let half = apply_dead_zone(Vec2::new(0.575, 0.0), 0.15);
        assert!((half.x - 0.5).abs() < 1e-6);
    }

    #[test]
    fn buttons_set_and_clear() {
        let b = Buttons::NONE.with(3, true).with(5, true).with(3, false);
        assert!(b.is_held(5) && !b.is_held(3) && !b.is_held(64));
    }
}
