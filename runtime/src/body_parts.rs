//! Named body parts found in a skeleton by joint name, for the rigs in the
//! test data: games105 (`lAnkle`, `lToeJoint`, `lWrist`, `torso_head`), CMU
//! (`LeftAnkle`/`LeftFoot`, `LeftToe`/`LeftToeBase`, `LeftWrist`/`LeftHand`,
//! `Head`), Edinburgh (CMU-MB names) and Bandai (`Foot_L`, `Toes_L`,
//! `Hand_L`, `Head`).

use crate::skeleton::Skeleton;
use serde::{Deserialize, Serialize};

/// A body part that features and quality figures look up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BodyPart {
    /// The hips (the joint that defines the root frame).
    Hips,
    /// The head.
    Head,
    /// The left ankle.
    LeftFoot,
    /// The right ankle.
    RightFoot,
    /// The left toe.
    LeftToe,
    /// The right toe.
    RightToe,
    /// The left wrist.
    LeftHand,
    /// The right wrist.
    RightHand,
}

impl BodyPart {
    /// The parts that matching features use by default: feet, hands, hips
    /// and head.
    pub const MATCHING: [BodyPart; 6] = [
        BodyPart::LeftFoot,
        BodyPart::RightFoot,
        BodyPart::LeftHand,
        BodyPart::RightHand,
        BodyPart::Hips,
        BodyPart::Head,
    ];

    /// Joint names this part goes by, in order of preference (compared
    /// without case).
    #[must_use]
    pub fn names(self) -> &'static [&'static str] {
        match self {
            BodyPart::Hips => &[],
            BodyPart::Head => &["Head", "torso_head"],
            BodyPart::LeftFoot => &["lAnkle", "LeftAnkle", "LeftFoot", "Foot_L"],
            BodyPart::RightFoot => &["rAnkle", "RightAnkle", "RightFoot", "Foot_R"],
            BodyPart::LeftToe => &["lToeJoint", "LeftToe", "LeftToeBase", "Toes_L"],
            BodyPart::RightToe => &["rToeJoint", "RightToe", "RightToeBase", "Toes_R"],
            BodyPart::LeftHand => &["lWrist", "LeftWrist", "LeftHand", "Hand_L"],
            BodyPart::RightHand => &["rWrist", "RightWrist", "RightHand", "Hand_R"],
        }
    }

    /// This part's joint in a skeleton, if it has one by a known name. The
    /// hips are always found ([`Skeleton::hips`]).
    #[must_use]
    pub fn find(self, skeleton: &Skeleton) -> Option<usize> {
        if self == BodyPart::Hips {
            return Some(skeleton.hips());
        }
        self.names().iter().find_map(|want| {
            skeleton
                .names
                .iter()
                .position(|n| n.trim().eq_ignore_ascii_case(want))
        })
    }
}

/// The joints that touch the floor: the toes, or the ankles where a rig has
/// no toe joints.
#[must_use]
pub fn contact_joints(skeleton: &Skeleton) -> Vec<usize> {
    [
        (BodyPart::LeftToe, BodyPart::LeftFoot),
        (BodyPart::RightToe, BodyPart::RightFoot),
    ]
    .into_iter()
    .filter_map(|(toe, ankle)| toe.find(skeleton).or_else(|| ankle.find(skeleton)))
    .collect()
}
