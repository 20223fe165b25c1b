//! The baseline blend: switch to the destination at once.

use super::copy_pose;
use crate::pose::Pose;

/// A cut: the output is the destination from the switch on. It exists so
/// that a controller can treat every blend the same way, and so that reports
/// have a baseline to measure the others against.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Cut;

impl Cut {
    /// Writes the destination pose. Returns `false`: nothing is left to
    /// blend after a cut. Allocation-free.
    pub fn update(&mut self, dst: &Pose, out: &mut Pose) -> bool {
        copy_pose(dst, out);
        false
    }
}
