//! The joint hierarchy that clips animate.

use crate::rotation::{Axis, RotationOrder};
use glam::Vec3;

/// One BVH channel: a translation or a rotation about one axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// `Xposition`, `Yposition` or `Zposition`.
    Position(Axis),
    /// `Xrotation`, `Yrotation` or `Zrotation`.
    Rotation(Axis),
}

impl Channel {
    /// The channel's BVH name, such as `Zrotation`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Channel::Position(Axis::X) => "Xposition",
            Channel::Position(Axis::Y) => "Yposition",
            Channel::Position(Axis::Z) => "Zposition",
            Channel::Rotation(Axis::X) => "Xrotation",
            Channel::Rotation(Axis::Y) => "Yrotation",
            Channel::Rotation(Axis::Z) => "Zrotation",
        }
    }

    /// Parses a BVH channel name (case-insensitive).
    #[must_use]
    pub fn parse(name: &str) -> Option<Channel> {
        [Axis::X, Axis::Y, Axis::Z]
            .into_iter()
            .flat_map(|a| [Channel::Position(a), Channel::Rotation(a)])
            .find(|c| c.name().eq_ignore_ascii_case(name))
    }
}

/// The channels a joint carries in a file, in file order. Kept so that a
/// clip can be written back with the layout it was read with.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ChannelLayout(pub Vec<Channel>);

impl ChannelLayout {
    /// Whether the joint animates its translation.
    #[must_use]
    pub fn has_position(&self) -> bool {
        self.0.iter().any(|c| matches!(c, Channel::Position(_)))
    }

    /// The rotation order, if the joint has all three rotation channels.
    /// A joint with fewer rotation channels gets the order of the ones it has,
    /// completed with the missing axes.
    #[must_use]
    pub fn rotation_order(&self) -> Option<RotationOrder> {
        let mut axes: Vec<Axis> = self
            .0
            .iter()
            .filter_map(|c| match c {
                Channel::Rotation(a) => Some(*a),
                Channel::Position(_) => None,
            })
            .collect();
        if axes.is_empty() {
            return None;
        }
        for a in [Axis::X, Axis::Y, Axis::Z] {
            if !axes.contains(&a) {
                axes.push(a);
            }
        }
        Some(RotationOrder([axes[0], axes[1], axes[2]]))
    }

    /// The standard layout: positions then rotations for the root, rotations
    /// only for the other joints.
    #[must_use]
    pub fn standard(with_position: bool, order: RotationOrder) -> ChannelLayout {
        let mut channels = Vec::with_capacity(6);
        if with_position {
            channels.extend([Axis::X, Axis::Y, Axis::Z].map(Channel::Position));
        }
        channels.extend(order.0.map(Channel::Rotation));
        ChannelLayout(channels)
    }
}

/// An `End Site`: a bone tip with no joint of its own, kept so that the last
/// bone of each chain can be drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct EndSite {
    /// The joint this end site hangs from.
    pub parent: usize,
    /// Its offset in the parent's frame.
    pub offset: Vec3,
}

/// A joint hierarchy: names, parents, rest offsets and end sites.
///
/// Joints are stored parents first: `parents[j] < j` for every joint but the
/// root, which is joint 0 and has no parent. That lets forward kinematics run
/// as one pass in index order.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    /// Joint names, trimmed, unique.
    pub names: Vec<String>,
    /// Each joint's parent index; `None` only for the root (joint 0).
    pub parents: Vec<Option<usize>>,
    /// Each joint's rest translation in its parent's frame (the BVH `OFFSET`).
    pub offsets: Vec<Vec3>,
    /// Bone tips without joints.
    pub end_sites: Vec<EndSite>,
    /// Each joint's channels as the source file listed them.
    pub channels: Vec<ChannelLayout>,
}

impl Skeleton {
    /// The number of joints.
    #[must_use]
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether the skeleton has no joints (never true for a loaded one).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The index of the joint with this name, compared after trimming.
    #[must_use]
    pub fn find(&self, name: &str) -> Option<usize> {
        let name = name.trim();
        self.names.iter().position(|n| n == name)
    }

    /// The children of a joint, in index order.
    pub fn children(&self, joint: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.len()).filter(move |&j| self.parents[j] == Some(joint))
    }

    /// The depth of a joint in the tree: 0 for the root.
    #[must_use]
    pub fn depth(&self, joint: usize) -> usize {
        let mut depth = 0;
        let mut j = joint;
        while let Some(p) = self.parents[j] {
            depth += 1;
            j = p;
        }
        depth
    }

    /// Whether any joint other than the root animates its translation.
    #[must_use]
    pub fn has_joint_translations(&self) -> bool {
        self.channels
            .iter()
            .skip(1)
            .any(ChannelLayout::has_position)
    }
}
