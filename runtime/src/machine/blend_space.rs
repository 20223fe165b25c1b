//! One-dimensional blend spaces: looping clips placed along one parameter
//! (a walk at 0.3, a run at 1.0 on stick magnitude) and played at one shared
//! phase, so that their feet strike together while the blend moves.
//!
//! ```text
//!   axis    walk ●──────────x────────● run        x: the parameter, smoothed
//!                  (1 − w)        w               two neighbours blend
//!   markers  L    R    L             each clip's footfalls (left down, right
//!   walk    |----|----|              down) split its cycle into segments;
//!   run     |--|--|                  phase k + s is fraction s of segment k
//!   phase   0    1    2=0            in every clip at once
//!   rate    dphase/dframe = 1 / ((1 − w)·len_walk(k) + w·len_run(k))
//! ```
//!
//! The clips' durations are blended segment by segment, as Unreal's sync
//! markers and ozz's normalised-time blend do: the blended cycle lasts
//! `(1 − w)·T_walk + w·T_run`, and both clips reach each footfall on the same
//! tick. Markers come from the feet's contacts at load; a clip whose feet
//! cannot be found falls back to one marker at frame 0 (normalised time).

use crate::root_frame::RootFrame;

/// A clip's cycle cut at its sync markers.
#[derive(Debug, Clone, PartialEq)]
pub struct SyncMap {
    /// Marker frames, ascending, from the first (in `0..period`) to less
    /// than a period after it: phase 0 is the first, so markers after the
    /// loop point are written past `period`.
    markers: Vec<f64>,
    /// The cycle's length in frames (a loop of `n` frames has period
    /// `n − 1`).
    period: f64,
}

impl SyncMap {
    /// A map from marker frames over a cycle of `period` frames, or `None`
    /// unless they ascend at least a frame apart from a first one in
    /// `0..period` to a last one at least a frame short of a period after
    /// it.
    #[must_use]
    pub fn new(markers: Vec<f64>, period: f64) -> Option<SyncMap> {
        let ordered = markers.windows(2).all(|w| w[1] - w[0] >= 1.0);
        let fits = match (markers.first(), markers.last()) {
            (Some(&first), Some(&last)) => {
                (0.0..period).contains(&first) && first + period - last >= 1.0
            }
            _ => false,
        };
        (period.is_finite() && ordered && fits).then_some(SyncMap { markers, period })
    }

    /// The marker frames.
    #[must_use]
    pub fn markers(&self) -> &[f64] {
        &self.markers
    }

    /// The number of segments (markers) in one cycle.
    #[must_use]
    pub fn segments(&self) -> usize {
        self.markers.len()
    }

    /// Segment `k`'s length in frames.
    #[must_use]
    pub fn segment_len(&self, k: usize) -> f64 {
        let next = self.markers.get(k + 1).copied();
        next.unwrap_or(self.markers[0] + self.period) - self.markers[k]
    }

    /// The phase of a frame position, in `0..segments`.
    #[must_use]
    pub fn phase(&self, frame: f64) -> f64 {
        let k = self.segments();
        let first = self.markers[0];
        // Frames before the first marker belong to the last segment.
        let f = (frame - first).rem_euclid(self.period) + first;
        let seg = self.markers.partition_point(|&m| m <= f).saturating_sub(1);
        let phase = seg as f64 + (f - self.markers[seg]) / self.segment_len(seg);
        phase.clamp(0.0, k as f64).rem_euclid(k as f64)
    }

    /// The frame position at a phase (taken modulo the segment count), in
    /// `0..period`.
    #[must_use]
    pub fn frame(&self, phase: f64) -> f64 {
        let k = self.segments() as f64;
        let phase = phase.rem_euclid(k);
        let seg = (phase.floor() as usize).min(self.segments() - 1);
        let frame = self.markers[seg] + (phase - seg as f64) * self.segment_len(seg);
        frame.rem_euclid(self.period)
    }
}

/// One clip on a blend space's axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// The clip (index into the definition's clips).
    pub clip: usize,
    /// Where it sits on the axis.
    pub position: f32,
    /// Its cycle's sync markers.
    pub sync: SyncMap,
}

/// A one-dimensional blend space, validated: members in axis order, every
/// one looping with the same number of sync markers.
#[derive(Debug, Clone, PartialEq)]
pub struct BlendSpace {
    /// The parameter it is placed on (index into the definition's
    /// parameters).
    pub parameter: usize,
    /// Its clips, by ascending position.
    pub members: Vec<Member>,
    /// The halflife, seconds, with which the blend position follows the
    /// parameter (0: at once).
    pub smoothing: f32,
}

/// Which two members blend at a position, and the weight of the second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// The member at or below the position.
    pub low: usize,
    /// The member above it (the same as `low` at the ends of the axis).
    pub high: usize,
    /// The weight of `high`, in `0..=1`.
    pub w: f32,
}

impl Weights {
    /// The member that weighs most (`low` on a tie): the clip the
    /// controller searches, locks feet and fires events from.
    #[must_use]
    pub fn lead(&self) -> usize {
        if self.w > 0.5 { self.high } else { self.low }
    }
}

impl BlendSpace {
    /// The members around `x` and their weights; past either end the end
    /// clip plays alone.
    #[must_use]
    pub fn weights(&self, x: f32) -> Weights {
        let m = &self.members;
        let last = m.len() - 1;
        if !(x > m[0].position) {
            return Weights {
                low: 0,
                high: 0,
                w: 0.0,
            };
        }
        if x >= m[last].position {
            return Weights {
                low: last,
                high: last,
                w: 0.0,
            };
        }
        let high = m.partition_point(|p| p.position <= x);
        let (a, b) = (m[high - 1].position, m[high].position);
        Weights {
            low: high - 1,
            high,
            w: (x - a) / (b - a),
        }
    }

    /// The position `dt` seconds on, following `target` with the space's
    /// smoothing halflife.
    #[must_use]
    pub fn follow(&self, position: f32, target: f32, dt: f32) -> f32 {
        if !(self.smoothing > 0.0) || !position.is_finite() {
            return target;
        }
        let keep = (-dt / self.smoothing).exp2();
        target + (position - target) * keep
    }

    /// The blended length of segment `seg` in frames.
    fn segment_len(&self, weights: Weights, seg: usize) -> f64 {
        let a = self.members[weights.low].sync.segment_len(seg);
        let b = self.members[weights.high].sync.segment_len(seg);
        a + (b - a) * f64::from(weights.w)
    }

    /// The phase after playing `frames` blended frames from `phase`, and
    /// whether a cycle ended on the way.
    #[must_use]
    pub fn advance_phase(&self, weights: Weights, phase: f64, frames: f64) -> (f64, bool) {
        let k = self.members[0].sync.segments();
        let mut phase = phase;
        let mut remaining = if frames.is_finite() && frames > 0.0 {
            frames
        } else {
            0.0
        };
        // Whole cycles at once, so that a huge step costs nothing more.
        let cycle: f64 = (0..k).map(|s| self.segment_len(weights, s)).sum();
        let mut wrapped = false;
        if remaining > 2.0 * cycle {
            remaining %= cycle;
            wrapped = true;
        }
        while remaining > 1e-12 {
            let seg = (phase.floor() as usize).min(k - 1);
            let len = self.segment_len(weights, seg);
            let to_end = (seg as f64 + 1.0 - phase) * len;
            if remaining < to_end {
                phase += remaining / len;
                break;
            }
            remaining -= to_end;
            phase = seg as f64 + 1.0;
            if seg + 1 == k {
                phase = 0.0;
                wrapped = true;
            }
        }
        (phase, wrapped)
    }
}

/// The root motion of a weighted blend of two members' motions.
#[must_use]
pub fn blend_motion(a: &RootFrame, b: &RootFrame, w: f32) -> RootFrame {
    a.lerp(b, f64::from(w))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(markers: &[f64], period: f64) -> SyncMap {
        SyncMap::new(markers.to_vec(), period).expect("valid markers")
    }

    fn space() -> BlendSpace {
        BlendSpace {
            parameter: 0,
            members: vec![
                Member {
                    clip: 0,
                    position: 0.3,
                    sync: map(&[10.0, 40.0], 60.0),
                },
                Member {
                    clip: 1,
                    position: 1.0,
                    sync: map(&[5.0, 25.0], 40.0),
                },
            ],
            smoothing: 0.1,
        }
    }

    #[test]
    fn phase_and_frame_are_inverse() {
        let m = map(&[10.0, 40.0], 60.0);
        for f in [0.0, 5.0, 10.0, 25.0, 39.9, 40.0, 59.5] {
            let back = m.frame(m.phase(f));
            assert!((back - f).abs() < 1e-9, "{f} -> {back}");
        }
        assert_eq!(m.phase(10.0), 0.0);
        assert_eq!(m.phase(40.0), 1.0);
        assert!((m.phase(5.0) - 1.8333333).abs() < 1e-6);
        // Phase 0 on a marker after another: the later wraps past the period.
        let r = map(&[40.0, 70.0], 60.0);
        assert_eq!(r.phase(40.0), 0.0);
        assert_eq!(r.phase(10.0), 1.0);
        assert_eq!(r.frame(1.5), 25.0);
    }

    #[test]
    fn markers_out_of_order_or_outside_are_refused() {
        assert!(SyncMap::new(vec![40.0, 10.0], 60.0).is_none());
        assert!(SyncMap::new(vec![10.0, 70.0], 60.0).is_none());
        assert!(SyncMap::new(vec![70.0], 60.0).is_none());
        assert!(SyncMap::new(vec![], 60.0).is_none());
        assert!(SyncMap::new(vec![0.0, 59.5], 60.0).is_none());
    }

    #[test]
    fn weights_interpolate_and_clamp() {
        let s = space();
        assert_eq!(s.weights(0.0).lead(), 0);
        assert_eq!(s.weights(2.0).low, 1);
        let w = s.weights(0.65);
        assert_eq!((w.low, w.high), (0, 1));
        assert!((w.w - 0.5).abs() < 1e-6);
        assert_eq!(s.weights(f32::NAN).w, 0.0);
    }

    #[test]
    fn a_blended_cycle_lasts_the_blended_durations() {
        let s = space();
        let w = s.weights(0.65);
        // Walk 60 frames, run 40: half and half last 50.
        let (phase, _) = s.advance_phase(w, 0.0, 50.0);
        // The weight is f32: 0.5 within its rounding.
        let off = phase.min(2.0 - phase);
        assert!(off < 1e-6, "{phase}");
        let (_, wrapped) = s.advance_phase(w, 0.0, 50.1);
        assert!(wrapped);
        let (half, _) = s.advance_phase(w, 0.0, 25.0);
        assert!((half - 1.0).abs() < 1e-6, "{half}");
        // Both clips reach their second marker at that phase.
        assert!((s.members[0].sync.frame(half) - 40.0).abs() < 1e-4);
        assert!((s.members[1].sync.frame(half) - 25.0).abs() < 1e-4);
    }

    #[test]
    fn huge_steps_return_at_once() {
        let s = space();
        let w = s.weights(0.5);
        for frames in [1e30, f64::INFINITY, f64::NAN, -3.0] {
            let (phase, _) = s.advance_phase(w, 0.5, frames);
            assert!((0.0..2.0).contains(&phase), "{frames}: {phase}");
        }
    }

    #[test]
    fn smoothing_follows_with_its_halflife() {
        let s = space();
        let after = s.follow(0.0, 1.0, 0.1);
        assert!((after - 0.5).abs() < 1e-6, "{after}");
        assert_eq!(s.follow(f32::NAN, 1.0, 0.1), 1.0);
    }
}
