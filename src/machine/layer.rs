//! A playing clip: where in the clip it is and where on the floor it plays.
//!
//! A [`Layer`] is the unit the controller blends. The current state is the
//! top layer; a crossfade keeps the source as a layer below it until the
//! fade ends.
//!
//! ```text
//!   time ──▶ 0 ……… p ……… n−1        (frames at the tick rate; a loop has
//!                  │                  period n−1: frame n−1 is frame 0)
//!   pose(p) = C ∘ F(p)⁻¹ · clip(p)   (C: the layer's placement on the floor)
//!   root motion: C ← C ∘ D(f)·step    (D(f) = F(f)⁻¹ ∘ F(f+1))
//! ```

use super::definition::ClipData;
use super::placement::{compose, inverse, lerp_frames, scale_delta};
use crate::alignment::RootAlignment;
use crate::blend::Crossfade;
use crate::pose::Pose;
use crate::root_frame::RootFrame;
use crate::sampling::{Interp, Wrap, sample_frame};

/// One clip playing under a placement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layer {
    /// The state this layer plays.
    pub state: usize,
    /// The clip (index into the definition's clips).
    pub clip: usize,
    /// The frame position, in frames (fractional when speed ≠ 1).
    pub time: f64,
    /// Where the clip's root frame is put on the floor.
    pub placement: RootFrame,
    /// How this layer fades in over the ones below it, if it does.
    pub fade: Option<Crossfade>,
    /// Whether the clip has reached its end (or wrapped) since it started.
    pub ended: bool,
}

impl Layer {
    /// A layer at frame `time` of `clip`, placed at `placement`.
    #[must_use]
    pub fn new(state: usize, clip: usize, time: f64, placement: RootFrame) -> Layer {
        Layer {
            state,
            clip,
            time,
            placement,
            fade: None,
            ended: false,
        }
    }

    /// Plays on `frames` frames; with `root_motion`, the placement moves by
    /// the clip's root motion over them (linearly within each frame step).
    pub fn advance(&mut self, data: &ClipData, frames: f64, root_motion: bool) {
        let last = (data.frames() - 1) as f64;
        let mut remaining = frames;
        while remaining > 1e-12 {
            if last <= 0.0 || (!data.looping && self.time >= last) {
                self.time = last.max(0.0);
                self.ended = true;
                return;
            }
            let f = self.time.floor();
            let step = remaining.min(f + 1.0 - self.time);
            if root_motion {
                let delta = scale_delta(&data.deltas[f as usize], step);
                self.placement = compose(&self.placement, &delta);
            }
            self.time += step;
            remaining -= step;
            if data.looping && self.time >= last {
                self.time -= last;
                self.ended = true;
            } else if !data.looping && self.time >= last {
                self.ended = true;
            }
        }
    }

    /// Writes the layer's pose in world terms into `out`. Allocation-free.
    pub fn write_pose(&self, data: &ClipData, out: &mut Pose) {
        write_frame_pose(data, self.time, &self.placement, out);
    }
}

/// `F(p)`: root frames between frames, lerped.
#[must_use]
pub fn root_frame_at(data: &ClipData, time: f64) -> RootFrame {
    let f = time.floor();
    let i = (f as usize).min(data.frames() - 1);
    let alpha = time - f;
    if alpha <= 0.0 || i + 1 >= data.frames() {
        return data.root_frames[i];
    }
    lerp_frames(&data.root_frames[i], &data.root_frames[i + 1], alpha)
}

/// Writes the clip's pose at `time` with its root frame moved onto
/// `placement`, into `out`. Allocation-free.
pub fn write_frame_pose(data: &ClipData, time: f64, placement: &RootFrame, out: &mut Pose) {
    let f = time.floor();
    let alpha = (time - f) as f32;
    let wrap = if data.looping {
        Wrap::Loop
    } else {
        Wrap::Clamp
    };
    sample_frame(&data.clip, f as isize, alpha, Interp::Slerp, wrap, out);
    let anchor = root_frame_at(data, time);
    RootAlignment::between(&anchor, placement).apply_pose(out);
}

/// Writes the frame one step before (`step = -1`) or after (`step = 1`)
/// frame `reference` of a clip, as it shows when `reference` is placed at
/// `placement` and the clip plays on (or back) from there: the neighbours
/// of a transition's target frame, for its velocity. With `root_motion` the
/// placement follows the clip's root motion, across a loop seam too; without
/// it the neighbour stays under the same placement. Ends of clips that do
/// not loop repeat their frame. Allocation-free.
pub fn write_neighbour_pose(
    data: &ClipData,
    reference: usize,
    step: isize,
    root_motion: bool,
    placement: &RootFrame,
    out: &mut Pose,
) {
    let last = data.frames() - 1;
    let (index, delta) = match (step > 0, data.looping && last > 0) {
        (true, true) => ((reference + 1) % last, Some(data.deltas[reference % last])),
        (true, false) if reference < last => (reference + 1, Some(data.deltas[reference])),
        (false, true) => {
            let k = (reference + last - 1) % last;
            (k, Some(inverse(&data.deltas[k])))
        }
        (false, false) if reference > 0 => {
            (reference - 1, Some(inverse(&data.deltas[reference - 1])))
        }
        _ => (reference, None),
    };
    let here = match delta {
        Some(d) if root_motion => compose(placement, &d),
        _ => *placement,
    };
    data.clip.write_pose(index, out);
    RootAlignment::between(&data.root_frames[index], &here).apply_pose(out);
}
