//! The generator's humanoid: 22 joints, adult proportions, metres, Y-up,
//! facing +Z (left is +X), in a T-pose at rest.
//!
//! ```text
//!                 Head
//!                  |
//!   LeftHand ─ LeftForeArm ─ LeftArm ─ LeftShoulder ─ Neck ─ RightShoulder ─ ...
//!                                         Spine2
//!                                         Spine1
//!                                         Spine
//!                          LeftUpLeg ─── Hips ─── RightUpLeg
//!                          LeftLeg                RightLeg
//!                          LeftFoot ─ LeftToeBase RightFoot ─ RightToeBase
//! ```
//!
//! Segment lengths are fractions of the body height `H` from Drillis &
//! Contini (1966), as tabulated in Winter, *Biomechanics and Motor Control of
//! Human Movement* (4th ed., 2009), Fig. 4.1: thigh 0.245H, shank 0.246H,
//! ankle height 0.039H, foot length 0.152H, upper arm 0.186H, forearm 0.146H,
//! hand 0.108H, shoulder height 0.818H, shoulder width 0.259H, chin height
//! 0.870H, chest height 0.720H, hip width 0.191H. Where the table gives no
//! joint centre the choice is stated at the constant.

use crate::rotation::RotationOrder;
use crate::skeleton::{ChannelLayout, EndSite, Skeleton};
use glam::Vec3;

/// The body height, in metres (an adult male of average height).
pub const HEIGHT: f32 = 1.75;

/// Thigh length, hip to knee: 0.245H.
pub const THIGH: f32 = 0.245 * HEIGHT;
/// Shank length, knee to ankle: 0.246H.
pub const SHANK: f32 = 0.246 * HEIGHT;
/// Ankle joint height above the floor: 0.039H.
pub const ANKLE_HEIGHT: f32 = 0.039 * HEIGHT;
/// Foot length, heel to toe tip: 0.152H.
pub const FOOT_LENGTH: f32 = 0.152 * HEIGHT;
/// How far the heel's back reaches behind the ankle: a fifth of the foot
/// (an assumption; the table gives only the foot's length).
pub const HEEL_BACK: f32 = 0.2 * FOOT_LENGTH;
/// The ball of the foot (metatarsal heads, the toe joint) sits at 73% of the
/// foot length from the heel (an assumption).
pub const BALL_FORWARD: f32 = 0.73 * FOOT_LENGTH - HEEL_BACK;
/// The toe joint's height above the floor: 2 cm (an assumption).
pub const BALL_HEIGHT: f32 = 0.02;
/// Lateral offset of each hip joint centre from the pelvis centre: a
/// quarter of the 0.191H hip width, about 0.17 m between the two.
pub const HIP_HALF_WIDTH: f32 = 0.25 * 0.191 * HEIGHT;
/// Hip joint centre height when standing: thigh + shank + ankle height = 0.530H.
pub const HIP_HEIGHT: f32 = THIGH + SHANK + ANKLE_HEIGHT;
/// The Hips joint (pelvis centre) sits this far above the hip joint centres.
pub const PELVIS_ABOVE_HIPS: f32 = 0.02 * HEIGHT;

/// Joint indices of the humanoid, in file (depth-first) order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Joint {
    Hips,
    Spine,
    Spine1,
    Spine2,
    Neck,
    Head,
    LeftShoulder,
    LeftArm,
    LeftForeArm,
    LeftHand,
    RightShoulder,
    RightArm,
    RightForeArm,
    RightHand,
    LeftUpLeg,
    LeftLeg,
    LeftFoot,
    LeftToeBase,
    RightUpLeg,
    RightLeg,
    RightFoot,
    RightToeBase,
}

impl Joint {
    /// The joint's index in [`humanoid`].
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }
}

/// The humanoid skeleton: names as common rigs spell them, offsets in
/// metres, `Zrotation Xrotation Yrotation` channels (positions first on the
/// root), and end sites at the head top, finger tips and toe tips.
#[must_use]
pub fn humanoid() -> Skeleton {
    let h = HEIGHT;
    let side = |s: f32, v: Vec3| Vec3::new(s * v.x, v.y, v.z);
    let mut joints: Vec<(String, Option<usize>, Vec3)> = vec![
        (
            "Hips".to_owned(),
            None,
            Vec3::new(0.0, HIP_HEIGHT + PELVIS_ABOVE_HIPS, 0.0),
        ),
        (
            "Spine".to_owned(),
            Some(0),
            Vec3::new(0.0, 0.60 * h - HIP_HEIGHT - PELVIS_ABOVE_HIPS, 0.0),
        ),
        ("Spine1".to_owned(), Some(1), Vec3::new(0.0, 0.07 * h, 0.0)),
        (
            "Spine2".to_owned(),
            Some(2),
            Vec3::new(0.0, 0.72 * h - 0.67 * h, 0.0),
        ),
        (
            "Neck".to_owned(),
            Some(3),
            Vec3::new(0.0, 0.818 * h - 0.72 * h, 0.0),
        ),
        (
            "Head".to_owned(),
            Some(4),
            Vec3::new(0.0, 0.870 * h - 0.818 * h, 0.01),
        ),
    ];
    for (s, name) in [(1.0, "Left"), (-1.0, "Right")] {
        let base = joints.len();
        let arm = [
            ("Shoulder", 3, Vec3::new(0.02, 0.80 * h - 0.72 * h, 0.0)),
            ("Arm", base, Vec3::new(0.1295 * h - 0.02, 0.018 * h, 0.0)),
            ("ForeArm", base + 1, Vec3::new(0.186 * h, 0.0, 0.0)),
            ("Hand", base + 2, Vec3::new(0.146 * h, 0.0, 0.0)),
        ];
        for (part, parent, offset) in arm {
            joints.push((format!("{name}{part}"), Some(parent), side(s, offset)));
        }
    }
    for (s, name) in [(1.0, "Left"), (-1.0, "Right")] {
        let base = joints.len();
        let leg = [
            (
                "UpLeg",
                0,
                Vec3::new(HIP_HALF_WIDTH, -PELVIS_ABOVE_HIPS, 0.0),
            ),
            ("Leg", base, Vec3::new(0.0, -THIGH, 0.0)),
            ("Foot", base + 1, Vec3::new(0.0, -SHANK, 0.0)),
            (
                "ToeBase",
                base + 2,
                Vec3::new(0.0, BALL_HEIGHT - ANKLE_HEIGHT, BALL_FORWARD),
            ),
        ];
        for (part, parent, offset) in leg {
            joints.push((format!("{name}{part}"), Some(parent), side(s, offset)));
        }
    }
    let toe_tip = Vec3::new(0.0, -0.015, FOOT_LENGTH - HEEL_BACK - BALL_FORWARD);
    let end_sites = vec![
        EndSite {
            parent: Joint::Head.index(),
            offset: Vec3::new(0.0, 0.13 * h, 0.0),
        },
        EndSite {
            parent: Joint::LeftHand.index(),
            offset: Vec3::new(0.108 * h, 0.0, 0.0),
        },
        EndSite {
            parent: Joint::RightHand.index(),
            offset: Vec3::new(-0.108 * h, 0.0, 0.0),
        },
        EndSite {
            parent: Joint::LeftToeBase.index(),
            offset: toe_tip,
        },
        EndSite {
            parent: Joint::RightToeBase.index(),
            offset: toe_tip,
        },
    ];
    Skeleton {
        names: joints.iter().map(|j| j.0.clone()).collect(),
        parents: joints.iter().map(|j| j.1).collect(),
        offsets: joints.iter().map(|j| j.2).collect(),
        end_sites,
        channels: (0..joints.len())
            .map(|j| ChannelLayout::standard(j == 0, RotationOrder::ZXY))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::rest_pose;

    #[test]
    fn has_common_rig_names_in_file_order() {
        let s = humanoid();
        assert_eq!(s.len(), 22);
        for (j, name) in ["Hips", "Spine", "Spine1", "Spine2", "Neck", "Head"]
            .iter()
            .enumerate()
        {
            assert_eq!(&s.names[j], name);
        }
        assert_eq!(s.find("LeftToeBase"), Some(Joint::LeftToeBase.index()));
        assert_eq!(s.find("RightForeArm"), Some(Joint::RightForeArm.index()));
        for j in 1..s.len() {
            assert!(s.parents[j].unwrap() < j);
        }
        assert_eq!(s.hips(), 0);
    }

    #[test]
    fn rest_pose_has_adult_proportions() {
        let s = humanoid();
        let rest = rest_pose(&s);
        let at = |j: Joint| rest.world_position(j.index()).as_vec3();
        let length = |a: Joint, b: Joint| at(a).distance(at(b));
        assert!((length(Joint::LeftUpLeg, Joint::LeftLeg) - 0.245 * HEIGHT).abs() < 1e-5);
        assert!((length(Joint::RightLeg, Joint::RightFoot) - 0.246 * HEIGHT).abs() < 1e-5);
        assert!((length(Joint::LeftArm, Joint::LeftForeArm) - 0.186 * HEIGHT).abs() < 1e-5);
        assert!((at(Joint::LeftFoot).y - ANKLE_HEIGHT).abs() < 1e-5);
        assert!((at(Joint::LeftArm).y - 0.818 * HEIGHT).abs() < 1e-5);
        assert!((at(Joint::LeftArm).x - at(Joint::RightArm).x - 0.259 * HEIGHT).abs() < 1e-5);
        let top = rest
            .end_site_positions(&s)
            .map(|p| p.y)
            .fold(f32::MIN, f32::max);
        assert!(
            (top + rest.root.y as f32 - HEIGHT).abs() < 1e-3,
            "height {top}"
        );
        // Facing +Z: the toes point forward, the left side is +X.
        assert!(at(Joint::LeftToeBase).z > at(Joint::LeftFoot).z);
        assert!(at(Joint::LeftUpLeg).x > 0.0 && at(Joint::RightUpLeg).x < 0.0);
    }
}
