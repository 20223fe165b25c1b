//! The frame search of a transition: where to leave the source and where to
//! enter the target.
//!
//! ```text
//!             target frames j ∈ entry range
//!            ┌───────────────────────────┐
//!  source  p │ C(p,j)          + 0·λ     │   leave now
//!  frames  p+1│ C(p+1,j)        + 1·λΔt   │
//!   (wait) ⋮ │                            │
//!  p+w       │ C(p+w,j)        + w·λΔt   │   wait w frames
//!            └───────────────────────────┘
//!  choose (i, j) minimising C(i, j) + λ · (seconds waited)
//! ```
//!
//! A transition from a clip to itself leaves out pairs closer than
//! [`SearchWindow::min_jump`] frames, which would jump nowhere.
//!
//! Source frames wrap at the end of a looping clip and stop at the last
//! frame of one that does not loop. Ties go to the earliest source frame,
//! then the earliest target frame, so the choice is deterministic.

/// The window one search looks at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchWindow {
    /// The first source frame the transition may leave from.
    pub first_source: usize,
    /// How many further source frames it may wait for.
    pub look_ahead: usize,
    /// Source frames the search may leave from: a looping clip's period
    /// (`n − 1`), or for a clip that does not loop every frame but its last
    /// (`n − 1` as well).
    pub source_frames: usize,
    /// Whether the source clip loops (wrapping the look-ahead).
    pub source_looping: bool,
    /// The target frames it may enter, `start..end`.
    pub entry: (usize, usize),
    /// Seconds of play per source frame waited (frame time over speed).
    pub seconds_per_frame: f64,
    /// Cost per second waited.
    pub wait_penalty: f32,
    /// For a state's transition to itself on one clip: pairs closer than
    /// this many frames (around the loop, for a looping clip) are left out,
    /// so that the jump really goes somewhere. 0 for other transitions, also
    /// between two states that play the same clip.
    pub min_jump: usize,
}

/// The shortest jump a clip of `frames` frames may make into itself: 0.2 s
/// or a quarter of the clip, whichever is less (at least one frame).
#[must_use]
pub fn min_self_jump(tick_rate: f64, frames: usize) -> usize {
    ((0.2 * tick_rate).round() as usize).min(frames / 4).max(1)
}

/// The search's answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    /// The source frame to leave from.
    pub source_frame: usize,
    /// Source frames to play before leaving.
    pub wait_frames: usize,
    /// The target frame to enter.
    pub target_frame: usize,
    /// The matrix cost of the pair.
    pub matrix_cost: f32,
    /// The matrix cost plus the wait penalty: what was minimised.
    pub total_cost: f32,
}

impl SearchWindow {
    /// The source frame after waiting `w` frames.
    #[must_use]
    pub fn source_at(&self, w: usize) -> Option<usize> {
        let f = self.first_source + w;
        if self.source_looping {
            Some(f % self.source_frames)
        } else {
            (f < self.source_frames).then_some(f)
        }
    }

    /// The wait penalty of waiting `w` frames: `λ · w · Δt`.
    #[must_use]
    pub fn penalty(&self, w: usize) -> f32 {
        (f64::from(self.wait_penalty) * w as f64 * self.seconds_per_frame) as f32
    }

    /// Whether a pair is a jump shorter than [`SearchWindow::min_jump`].
    #[must_use]
    pub fn too_close(&self, i: usize, j: usize) -> bool {
        let d = i.abs_diff(j);
        let d = if self.source_looping {
            d.min(self.source_frames - d.min(self.source_frames))
        } else {
            d
        };
        d < self.min_jump
    }

    /// The best pair under `cost(i, j)`. Returns `None` if the window holds
    /// no pair, or only pairs too close to be a jump (self-transitions).
    pub fn best(&self, cost: impl Fn(usize, usize) -> f32) -> Option<Choice> {
        let mut best: Option<Choice> = None;
        for w in 0..=self.look_ahead {
            let Some(i) = self.source_at(w) else { break };
            let penalty = self.penalty(w);
            for j in self.entry.0..self.entry.1 {
                if self.too_close(i, j) {
                    continue;
                }
                let c = cost(i, j);
                let total = c + penalty;
                if best.is_none_or(|b| total < b.total_cost) {
                    best = Some(Choice {
                        source_frame: i,
                        wait_frames: w,
                        target_frame: j,
                        matrix_cost: c,
                        total_cost: total,
                    });
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window(first: usize, look: usize, looping: bool, penalty: f32) -> SearchWindow {
        SearchWindow {
            first_source: first,
            look_ahead: look,
            source_frames: 10,
            source_looping: looping,
            entry: (2, 5),
            seconds_per_frame: 0.1,
            wait_penalty: penalty,
            min_jump: 0,
        }
    }

    #[test]
    fn picks_the_minimum_and_the_penalty_trades_waiting() {
        // Cheapest pair at source 7, target 3; staying at 5 costs 1.
        let cost = |i: usize, j: usize| {
            if (i, j) == (7, 3) {
                0.0
            } else {
                1.0 + j as f32 * 0.01
            }
        };
        let c = window(5, 4, false, 0.0).best(cost).unwrap();
        assert_eq!((c.source_frame, c.target_frame, c.wait_frames), (7, 3, 2));
        // Waiting 2 frames costs 20 × 0.2 = 4 > 1: leave at once.
        let c = window(5, 4, false, 20.0).best(cost).unwrap();
        assert_eq!((c.source_frame, c.target_frame, c.wait_frames), (5, 2, 0));
        assert!((c.total_cost - 1.02).abs() < 1e-6);
    }

    #[test]
    fn self_jumps_skip_the_diagonal() {
        let cost = |i: usize, j: usize| i.abs_diff(j) as f32;
        let mut w = window(4, 0, false, 0.0);
        w.min_jump = 2;
        let c = w.best(cost).unwrap();
        assert_eq!(c.target_frame, 2);
        assert!(w.too_close(4, 3) && !w.too_close(4, 2));
    }

    #[test]
    fn look_ahead_wraps_for_loops_and_stops_otherwise() {
        let cost = |i: usize, _j: usize| if i == 1 { 0.0 } else { 1.0 };
        assert_eq!(window(8, 4, true, 0.0).best(cost).unwrap().source_frame, 1);
        assert_eq!(window(8, 4, false, 0.0).best(cost).unwrap().source_frame, 8);
    }
}
