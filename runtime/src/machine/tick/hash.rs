//! A fingerprint of a pose stream, to check that two replays are the same
//! bit for bit.
//!
//! Every number of every pose goes in, in order — the root position
//! (f64 × 3), then each joint's rotation (f32 × 4) and translation
//! (f32 × 3) — as its raw bits, through four interleaved FNV-1a-style lanes
//! over 64-bit words:
//!
//! ```text
//!   lane[k] = (lane[k] ⊕ word) · prime  (mod 2⁶⁴),  k = word index mod 4
//!   hash    = FNV-1a over the bytes of lane[0..4] and the pose count
//! ```
//!
//! Words are the f64 bits, or two f32 bit patterns side by side. Four lanes
//! keep four multiplies in flight, so hashing costs little next to the tick.
//! Any change in any bit of any pose changes the hash (with overwhelming
//! likelihood). A replay of a definition with game parameters
//! ([`crate::machine::params`]) also mixes in their values after each tick
//! ([`PoseHash::add_values`]), in the same lanes; a definition without them
//! hashes its poses alone, as it always has.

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

/// Two 32-bit patterns as one word, the first in the low half.
fn pair(lo: u32, hi: u32) -> u64 {
    u64::from(lo) | (u64::from(hi) << 32)
}

/// A running hash of poses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PoseHash {
    lanes: [u64; 4],
    next: usize,
    poses: u64,
}

impl Default for PoseHash {
    fn default() -> Self {
        PoseHash {
            lanes: [OFFSET_BASIS; 4],
            next: 0,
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
            self.word(v.to_bits());
        }
        for (q, t) in pose.rotations.iter().zip(&pose.translations) {
            let [x, y, z, w] = q.to_array().map(f32::to_bits);
            let [a, b, c] = t.to_array().map(f32::to_bits);
            self.word(pair(x, y));
            self.word(pair(z, w));
            self.word(pair(a, b));
            self.word(u64::from(c));
        }
        self.poses += 1;
    }

    /// Adds numbers other than a pose (the game's parameter values), as
    /// their raw bits, one word each. It does not count as a pose.
    pub fn add_values(&mut self, values: impl IntoIterator<Item = f32>) {
        for v in values {
            self.word(u64::from(v.to_bits()));
        }
    }

    /// Mixes one word into the next lane.
    fn word(&mut self, word: u64) {
        let lane = &mut self.lanes[self.next];
        *lane = (*lane ^ word).wrapping_mul(PRIME);
        self.next = (self.next + 1) % 4;
    }

    /// How many poses went in.
    #[must_use]
    pub fn poses(&self) -> u64 {
        self.poses
    }

    /// The hash so far.
    #[must_use]
    pub fn value(&self) -> u64 {
        let mut h = OFFSET_BASIS;
        for lane in self.lanes {
            h = fnv1a(h, &lane.to_le_bytes());
        }
        fnv1a(h, &self.poses.to_le_bytes())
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
        // Order matters: the same poses the other way round differ.
        let (mut ab, mut ba) = (PoseHash::new(), PoseHash::new());
        let first = Pose::identity(3);
        ab.add(&first);
        ab.add(&pose);
        ba.add(&pose);
        ba.add(&first);
        assert_ne!(ab.value(), ba.value());
    }

    #[test]
    fn values_change_the_hash_but_not_the_pose_count() {
        let pose = Pose::identity(2);
        let (mut a, mut b, mut c) = (PoseHash::new(), PoseHash::new(), PoseHash::new());
        for h in [&mut a, &mut b, &mut c] {
            h.add(&pose);
        }
        b.add_values([0.0]);
        c.add_values([1.0]);
        assert_ne!(a.value(), b.value());
        assert_ne!(b.value(), c.value());
        assert_eq!(b.poses(), 1);
    }
}
