//! A fingerprint of a pose stream, to check that two replays are the same
//! bit for bit.
//!
//! FNV-1a over the little-endian bytes of every number of every pose, in
//! order: the root position (f64 × 3), then each joint's rotation (f32 × 4)
//! and translation (f32 × 3). Any change in any bit of any pose changes the
//! hash (with overwhelming likelihood); nothing else goes in.

use crate::pose::Pose;

/// The FNV-1a 64-bit offset basis.
const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
/// The FNV-1a 64-bit prime.
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// One FNV-1a round per byte: `h = (h ⊕ byte) · prime` (mod 2⁶⁴).
#[must_use]
pub fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(PRIME);
    }
    h
}

/// A running hash of poses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PoseHash {
    hash: u64,
    poses: u64,
}

impl Default for PoseHash {
    fn default() -> Self {
        PoseHash {
            hash: OFFSET_BASIS,
            poses: 0,
        }
    }
}

impl PoseHash {
    /// An empty hash.
    #[must_use]
    pub fn new() -> PoseHash {
        PoseHash::default()
    }

    /// Adds one pose.
    pub fn add(&mut self, pose: &Pose) {
        for v in pose.root.to_array() {
            self.hash = fnv1a(self.hash, &v.to_bits().to_le_bytes());
        }
        for (q, t) in pose.rotations.iter().zip(&pose.translations) {
            for v in q.to_array().into_iter().chain(t.to_array()) {
                self.hash = fnv1a(self.hash, &v.to_bits().to_le_bytes());
            }
        }
        self.poses += 1;
    }

    /// How many poses went in.
    #[must_use]
    pub fn poses(&self) -> u64 {
        self.poses
    }

    /// The hash so far.
    #[must_use]
    pub fn value(&self) -> u64 {
        self.hash
    }

    /// The hash as 16 hex digits, as `replay` prints it.
    #[must_use]
    pub fn hex(&self) -> String {
        format!("{:016x}", self.value())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    #[test]
    fn fnv1a_matches_the_published_vectors() {
        assert_eq!(fnv1a(OFFSET_BASIS, b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(OFFSET_BASIS, b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(OFFSET_BASIS, b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn one_bit_changes_the_hash() {
        let mut pose = Pose::identity(3);
        let mut a = PoseHash::new();
        a.add(&pose);
        pose.rotations[2] = Quat::from_xyzw(0.0, 0.0, f32::from_bits(1), 1.0);
        let mut b = PoseHash::new();
        b.add(&pose);
        assert_ne!(a.value(), b.value());
        assert_eq!(a.hex().len(), 16);
    }
}
