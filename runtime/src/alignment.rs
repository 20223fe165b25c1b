//! Root alignment: move clip B under the character so that B's root frame at
//! frame `j` coincides with A's root frame at frame `i`.
//!
//! ```text
//!   B's frame at j            A's frame at i
//!      o_b  facing b             o_a  facing a
//!       x ──>          ==>        x ──>
//!   p' = R(yaw_a − yaw_b) · (p − o_b) + o_a      (y kept: B's own height)
//! ```
//!
//! The same [`RootAlignment`] works on a whole clip ([`align_clip`]) and, for a
//! state machine, per tick on each sampled pose ([`RootAlignment::apply_pose`]).
//!
//! Root frames come from the motion root, [`crate::Skeleton::hips`], which is
//! the root joint for most rigs and the joint below a static ROOT for others
//! (the Bandai rigs). An alignment is a rigid motion of the whole figure, so
//! it is applied to the root joint and the hips, and every joint above or
//! below them, move with it.

use crate::clip::Clip;
use crate::fk::{ModelPose, clip_frame_to_model};
use crate::pose::Pose;
use crate::root_frame::RootFrame;
use glam::{DVec3, Quat, Vec3};

/// A rigid motion of the floor: a turn about +Y through a pivot and a shift
/// along the floor. Heights are unchanged.
///
/// `p' = R_y(yaw) · (p − pivot) + pivot + shift` (all on the floor plane; the
/// pivot and shift have y = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootAlignment {
    /// The turn about +Y, in radians.
    pub yaw: f32,
    /// The point the turn is about (y = 0).
    pub pivot: DVec3,
    /// The shift applied after the turn (y = 0).
    pub shift: DVec3,
}

impl RootAlignment {
    /// The alignment that changes nothing.
    pub const IDENTITY: RootAlignment = RootAlignment {
        yaw: 0.0,
        pivot: DVec3::ZERO,
        shift: DVec3::ZERO,
    };

    /// The alignment that carries root frame `from` onto root frame `to`:
    /// the same floor position and the same facing.
    #[must_use]
    pub fn between(from: &RootFrame, to: &RootFrame) -> RootAlignment {
        RootAlignment {
            yaw: to.relative_yaw(from),
            pivot: flat(from.origin),
            shift: flat(to.origin - from.origin),
        }
    }

    /// The turn as a quaternion.
    #[must_use]
    pub fn rotation(&self) -> Quat {
        Quat::from_rotation_y(self.yaw)
    }

    /// Moves a world point.
    #[must_use]
    pub fn apply_point(&self, p: DVec3) -> DVec3 {
        // Turned on the floor plane in f64, so heights stay bit-exact.
        let (s, c) = f64::from(self.yaw).sin_cos();
        let d = p - self.pivot;
        let rotated = DVec3::new(c * d.x + s * d.z, d.y, -s * d.x + c * d.z);
        rotated + self.pivot + self.shift
    }

    /// Turns a world direction (velocity, offset).
    #[must_use]
    pub fn apply_vector(&self, v: Vec3) -> Vec3 {
        self.rotation() * v
    }

    /// Turns a world orientation.
    #[must_use]
    pub fn apply_rotation(&self, q: Quat) -> Quat {
        (self.rotation() * q).normalize()
    }

    /// Moves a sampled pose: the root position and the root's world
    /// orientation, which carries every other joint (the hips included)
    /// rigidly along. Allocation-free, for per-tick use.
    pub fn apply_pose(&self, pose: &mut Pose) {
        pose.root = self.apply_point(pose.root);
        pose.rotations[0] = self.apply_rotation(pose.rotations[0]);
    }

    /// Moves a root frame.
    #[must_use]
    pub fn apply_frame(&self, frame: &RootFrame) -> RootFrame {
        RootFrame {
            origin: flat(self.apply_point(frame.origin)),
            yaw: crate::root_frame::wrap_angle(frame.yaw + self.yaw),
        }
    }

    /// This alignment followed by `next`: `next(self(p))`.
    #[must_use]
    pub fn then(&self, next: &RootAlignment) -> RootAlignment {
        // self(p) = R1 (p − c1) + c1 + s1; next(q) = R2 (q − c2) + c2 + s2.
        // next(self(p)) = R2 R1 (p − c1) + R2 (c1 + s1 − c2) + c2 + s2.
        let pivot = self.pivot;
        let moved = next.apply_point(self.pivot + self.shift);
        RootAlignment {
            yaw: crate::root_frame::wrap_angle(self.yaw + next.yaw),
            pivot,
            shift: flat(moved - pivot),
        }
    }
}

/// A point dropped onto the floor.
fn flat(p: DVec3) -> DVec3 {
    DVec3::new(p.x, 0.0, p.z)
}

/// The root frame of a clip at a frame: under the hips joint
/// ([`crate::Skeleton::hips`]), facing its +Z axis.
#[must_use]
pub fn clip_root_frame(clip: &Clip, frame: usize) -> RootFrame {
    let mut model = ModelPose::new(clip.joint_count());
    clip_frame_to_model(clip, frame, &mut model);
    model_root_frame(clip.skeleton().hips(), &model)
}

/// The root frame of a posed skeleton under joint `hips`, facing its +Z axis.
#[must_use]
pub fn model_root_frame(hips: usize, model: &ModelPose) -> RootFrame {
    RootFrame::from_hips(model.world_position(hips), model.rotations[hips], Vec3::Z)
}

/// The alignment that puts clip B's root frame at `j` onto clip A's at `i`.
#[must_use]
pub fn alignment_between(a: &Clip, i: usize, b: &Clip, j: usize) -> RootAlignment {
    RootAlignment::between(&clip_root_frame(b, j), &clip_root_frame(a, i))
}

/// Clip B moved by an alignment: every frame's root position and root
/// orientation, together.
#[must_use]
pub fn align_clip(clip: &Clip, alignment: &RootAlignment) -> Clip {
    let mut out = clip.clone();
    for p in out.root_positions_mut() {
        *p = alignment.apply_point(*p);
    }
    for f in 0..out.frame_count() {
        let r = &mut out.rotations_mut(f)[0];
        *r = alignment.apply_rotation(*r);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::Skeleton;
    use std::sync::Arc;

    fn walker(start: DVec3, heading: f32, height: f64) -> Clip {
        let skeleton = Arc::new(Skeleton {
            names: vec!["Hips".into(), "Head".into()],
            parents: vec![None, Some(0)],
            offsets: vec![Vec3::ZERO, Vec3::Y * 0.7],
            end_sites: vec![],
            channels: vec![Default::default(); 2],
        });
        let q = Quat::from_rotation_y(heading);
        let frames = 10;
        let roots = (0..frames)
            .map(|f| start + (q * Vec3::Z * 0.02 * f as f32).as_dvec3() + DVec3::Y * height)
            .collect();
        let rotations = (0..frames).flat_map(|_| [q, Quat::IDENTITY]).collect();
        Clip::new(skeleton, 1.0 / 60.0, roots, rotations, None).unwrap()
    }

    #[test]
    fn aligned_frame_coincides_and_height_is_kept() {
        let a = walker(DVec3::new(1.0, 0.0, 2.0), 0.3, 0.9);
        let b = walker(DVec3::new(-5.5, 0.0, -2.4), 2.5, 0.8);
        let (i, j) = (7, 2);
        let al = alignment_between(&a, i, &b, j);
        let moved = align_clip(&b, &al);
        let fa = clip_root_frame(&a, i);
        let fb = clip_root_frame(&moved, j);
        assert!(fa.origin.abs_diff_eq(fb.origin, 1e-9));
        assert!((fa.yaw - fb.yaw).abs() < 1e-5);
        for f in 0..b.frame_count() {
            assert!((moved.root_position(f).y - b.root_position(f).y).abs() < 1e-12);
        }
        // B keeps walking straight on from A's frame: frame j+1 is ahead.
        let ahead = fa.point_to_local(moved.root_position(j + 1));
        assert!(ahead.z > 0.0 && ahead.x.abs() < 1e-5);
    }

    #[test]
    fn hips_below_a_static_root_land_on_the_target_frame() {
        let a = walker(DVec3::new(1.0, 0.0, 2.0), 0.3, 0.9);
        let skeleton = Arc::new(Skeleton {
            names: vec!["joint_Root".into(), "Hips".into(), "Head".into()],
            parents: vec![None, Some(0), Some(1)],
            offsets: vec![Vec3::ZERO, Vec3::Y * 0.9, Vec3::Y * 0.7],
            end_sites: vec![],
            channels: vec![Default::default(); 3],
        });
        let q = Quat::from_rotation_y(-1.2);
        let hips: Vec<Vec3> = (0..10)
            .map(|f| Vec3::new(4.0, 0.9, -3.0) + q * Vec3::Z * 0.02 * f as f32)
            .collect();
        let translations = hips
            .iter()
            .flat_map(|h| [Vec3::ZERO, *h, Vec3::Y * 0.7])
            .collect();
        let rotations = (0..10).flat_map(|_| [Quat::IDENTITY, q, Quat::IDENTITY]);
        let b = Clip::new(
            skeleton,
            1.0 / 60.0,
            vec![DVec3::ZERO; 10],
            rotations.collect(),
            Some(translations),
        )
        .unwrap();
        assert_eq!(b.skeleton().hips(), 1);
        let moved = align_clip(&b, &alignment_between(&a, 7, &b, 2));
        let (fa, fb) = (clip_root_frame(&a, 7), clip_root_frame(&moved, 2));
        assert!(fa.origin.abs_diff_eq(fb.origin, 1e-6), "{fa:?} {fb:?}");
        assert!((fa.yaw - fb.yaw).abs() < 1e-5);
    }

    #[test]
    fn composition_matches_sequential_application() {
        let a = RootAlignment {
            yaw: 0.8,
            pivot: DVec3::new(1.0, 0.0, -2.0),
            shift: DVec3::new(0.5, 0.0, 0.25),
        };
        let b = RootAlignment {
            yaw: -2.1,
            pivot: DVec3::new(-3.0, 0.0, 1.0),
            shift: DVec3::new(0.0, 0.0, 4.0),
        };
        let p = DVec3::new(0.3, 1.2, 0.7);
        let direct = b.apply_point(a.apply_point(p));
        assert!(a.then(&b).apply_point(p).abs_diff_eq(direct, 1e-6));
    }
}
