//! Joint rotation limits, applied to a joint's local rotation.
//!
//! ```text
//!   Hinge: rotation about one local axis only,   Cone: the bone may swing up
//!   with the angle clamped into [min, max]       to max_swing from its rest
//!                                                direction; twist is kept
//!        min ╲   ╱ max                               ╲    ╱
//!             ╲ ╱                                     ╲  ╱
//!              ○── axis out of the page                ○
//! ```

use glam::{Quat, Vec3};

/// A limit on a joint's local rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointLimit {
    /// A hinge (a knee, an elbow): only rotation about `axis` (a unit vector
    /// in the joint's parent frame) survives, with its angle clamped into
    /// `[min, max]` radians.
    Hinge {
        /// The hinge axis, unit length.
        axis: Vec3,
        /// The smallest angle, in radians.
        min: f32,
        /// The largest angle, in radians.
        max: f32,
    },
    /// A ball joint whose bone, pointing along `bone` (unit, in the joint's
    /// own frame) at rest, may swing at most `max_swing` radians away from
    /// its rest direction. Twist about the bone is left alone.
    Cone {
        /// The bone's rest direction, unit length.
        bone: Vec3,
        /// The largest swing, in radians.
        max_swing: f32,
    },
}

impl JointLimit {
    /// The rotation closest in angle to `q` that the limit allows.
    #[must_use]
    pub fn apply(&self, q: Quat) -> Quat {
        match *self {
            JointLimit::Hinge { axis, min, max } => {
                let angle = twist_angle(q, axis).clamp(min, max);
                Quat::from_axis_angle(axis, angle)
            }
            JointLimit::Cone { bone, max_swing } => clamp_swing(q, bone, max_swing),
        }
    }
}

/// The signed angle of the twist part of `q` about unit `axis`, in (−π, π].
///
/// Swing–twist split: with `q = (v, w)`, the twist is `normalize(((v·a)a, w))`
/// and its angle is `2·atan2(v·a, w)`.
#[must_use]
pub fn twist_angle(q: Quat, axis: Vec3) -> f32 {
    let q = if q.w < 0.0 { -q } else { q };
    let along = Vec3::new(q.x, q.y, q.z).dot(axis);
    2.0 * along.atan2(q.w)
}

/// `q` with its swing of `bone` limited to `max_swing`: `q = s·t` with `t`
/// the twist about `bone` and `s` the shortest arc from `bone` to `q·bone`;
/// `s` is shortened to `max_swing` about the same axis when it is larger.
fn clamp_swing(q: Quat, bone: Vec3, max_swing: f32) -> Quat {
    let moved = q * bone;
    let swing_axis = bone.cross(moved);
    let swing_angle = swing_axis.length().atan2(bone.dot(moved));
    if swing_angle <= max_swing || swing_axis.length_squared() < 1e-14 {
        return q;
    }
    let swing = Quat::from_rotation_arc(bone, moved);
    let twist = swing.inverse() * q;
    Quat::from_axis_angle(swing_axis.normalize(), max_swing) * twist
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hinge_keeps_only_its_axis_and_clamps() {
        let limit = JointLimit::Hinge {
            axis: Vec3::X,
            min: 0.0,
            max: 2.5,
        };
        let bent = limit.apply(Quat::from_rotation_x(1.0) * Quat::from_rotation_y(0.3));
        assert!((twist_angle(bent, Vec3::X) - 1.0).abs() < 1e-5);
        assert!(bent.abs_diff_eq(Quat::from_rotation_x(1.0), 1e-5));
        let backwards = limit.apply(Quat::from_rotation_x(-0.4));
        assert!(backwards.abs_diff_eq(Quat::IDENTITY, 1e-6));
        let too_far = limit.apply(Quat::from_rotation_x(3.0));
        assert!(too_far.abs_diff_eq(Quat::from_rotation_x(2.5), 1e-5));
    }

    #[test]
    fn cone_limits_swing_and_keeps_twist() {
        let limit = JointLimit::Cone {
            bone: Vec3::Y,
            max_swing: 0.5,
        };
        let inside = Quat::from_rotation_z(0.3) * Quat::from_rotation_y(0.7);
        assert!(limit.apply(inside).abs_diff_eq(inside, 1e-6));
        let outside = Quat::from_rotation_z(1.2) * Quat::from_rotation_y(0.7);
        let limited = limit.apply(outside);
        let swung = limited * Vec3::Y;
        assert!((swung.angle_between(Vec3::Y) - 0.5).abs() < 1e-4);
        assert!((twist_angle(limited, Vec3::Y) - 0.7).abs() < 1e-4);
    }
}
