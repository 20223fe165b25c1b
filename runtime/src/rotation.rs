//! Euler-angle conventions, used only at the file boundary.
//!
//! BVH stores rotations as three Euler angles in the order the `CHANNELS`
//! line lists them. For `Zrotation Xrotation Yrotation` the joint's local
//! rotation is `Rz · Rx · Ry` (intrinsic, applied to column vectors), which is
//! what every mainstream importer does. Everything past the reader works with
//! unit quaternions; nothing downstream sees Euler angles.

use glam::{DQuat, DVec3, EulerRot, Quat};
use serde::{Deserialize, Serialize};

/// A coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

impl Axis {
    /// The unit vector along this axis.
    #[must_use]
    pub fn unit(self) -> DVec3 {
        match self {
            Axis::X => DVec3::X,
            Axis::Y => DVec3::Y,
            Axis::Z => DVec3::Z,
        }
    }

    /// The index of this axis in a vector: 0, 1 or 2.
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }

    /// The letter that names this axis in BVH channel names.
    #[must_use]
    pub fn letter(self) -> char {
        match self {
            Axis::X => 'X',
            Axis::Y => 'Y',
            Axis::Z => 'Z',
        }
    }
}

/// The order in which three Euler rotations are listed and composed.
///
/// `RotationOrder([Z, X, Y])` means the matrix `Rz · Rx · Ry`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct RotationOrder(pub [Axis; 3]);

impl RotationOrder {
    /// `Xrotation Yrotation Zrotation`.
    pub const XYZ: RotationOrder = RotationOrder([Axis::X, Axis::Y, Axis::Z]);
    /// `Zrotation Yrotation Xrotation`, the CMU convention.
    pub const ZYX: RotationOrder = RotationOrder([Axis::Z, Axis::Y, Axis::X]);
    /// `Zrotation Xrotation Yrotation`.
    pub const ZXY: RotationOrder = RotationOrder([Axis::Z, Axis::X, Axis::Y]);

    /// Parses an order such as `"ZXY"` (case-insensitive). Returns `None`
    /// unless it names three distinct axes.
    #[must_use]
    pub fn parse(text: &str) -> Option<RotationOrder> {
        let axes: Vec<Axis> = text
            .chars()
            .map(|c| match c.to_ascii_uppercase() {
                'X' => Some(Axis::X),
                'Y' => Some(Axis::Y),
                'Z' => Some(Axis::Z),
                _ => None,
            })
            .collect::<Option<_>>()?;
        let [a, b, c] = <[Axis; 3]>::try_from(axes).ok()?;
        (a != b && b != c && a != c).then_some(RotationOrder([a, b, c]))
    }

    /// The glam convention that composes the same way as this order.
    fn euler_rot(self) -> EulerRot {
        use Axis::{X, Y, Z};
        match self.0 {
            [X, Y, Z] => EulerRot::XYZ,
            [X, Z, Y] => EulerRot::XZY,
            [Y, X, Z] => EulerRot::YXZ,
            [Y, Z, X] => EulerRot::YZX,
            [Z, X, Y] => EulerRot::ZXY,
            [Z, Y, X] => EulerRot::ZYX,
            _ => unreachable!("RotationOrder always holds three distinct axes"),
        }
    }

    /// The rotation for angles in degrees, given in this order. Computed in
    /// f64 so that angles beyond ±360° lose no precision.
    #[must_use]
    pub fn to_quat(self, degrees: [f64; 3]) -> Quat {
        let [a, b, c] = degrees.map(f64::to_radians);
        let q = DQuat::from_euler(self.euler_rot(), a, b, c);
        q.normalize().as_quat()
    }

    /// The Euler angles, in degrees and in this order, of a rotation.
    #[must_use]
    pub fn from_quat(self, q: Quat) -> [f64; 3] {
        let (a, b, c) = q.as_dquat().normalize().to_euler(self.euler_rot());
        [a, b, c].map(f64::to_degrees)
    }

    /// The order as three letters, such as `"ZXY"`.
    #[must_use]
    pub fn name(self) -> String {
        self.0.iter().map(|a| a.letter()).collect()
    }
}

impl std::fmt::Display for RotationOrder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn matrix(axis: Axis, deg: f64) -> glam::DMat3 {
        glam::DMat3::from_axis_angle(axis.unit(), deg.to_radians())
    }

    #[test]
    fn every_order_composes_left_to_right() {
        use Axis::{X, Y, Z};
        let angles = [31.0, -47.0, 123.0];
        for axes in [
            [X, Y, Z],
            [X, Z, Y],
            [Y, X, Z],
            [Y, Z, X],
            [Z, X, Y],
            [Z, Y, X],
        ] {
            let order = RotationOrder(axes);
            let expected = matrix(axes[0], angles[0])
                * matrix(axes[1], angles[1])
                * matrix(axes[2], angles[2]);
            let got = glam::DMat3::from_quat(order.to_quat(angles).as_dquat());
            assert!(got.abs_diff_eq(expected, 1e-6), "{order}");
            let back = order.to_quat(order.from_quat(order.to_quat(angles)));
            assert!(back.dot(order.to_quat(angles)).abs() > 1.0 - 1e-6);
        }
    }

    #[test]
    fn parse_rejects_repeated_axes() {
        assert_eq!(RotationOrder::parse("zxy"), Some(RotationOrder::ZXY));
        assert_eq!(RotationOrder::parse("XXY"), None);
        assert_eq!(RotationOrder::parse("XY"), None);
    }
}
