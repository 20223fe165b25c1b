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

use crate::alignment::RootAlignment;
use crate::blend::Crossfade;
use crate::blend::crossfade::blend_poses_nlerp;
use crate::machine::blend_space::{BlendSpace, Member, Weights};
use crate::machine::definition::{ClipData, Definition};
use crate::pose::Pose;
use crate::root_frame::RootFrame;
use crate::sampling::{Interp, Wrap, sample_frame};
use glam::Vec2;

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
    /// In a blend-space state: the shared phase of its clips
    /// ([`crate::machine::blend_space`]); `clip` and `time` then follow the
    /// member that weighs most.
    pub phase: f64,
    /// In a blend-space state: the blend position (the parameters,
    /// smoothed; `y` is 0 on an axis).
    pub position: Vec2,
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
            phase: 0.0,
            position: Vec2::ZERO,
        }
    }

    /// A layer entering `state` at frame `time` of `clip`: in a blend-space
    /// state at that clip's phase, blended at `position` (the parameter's
    /// value), with `clip` and `time` moved to the member that weighs most
    /// there; otherwise [`Layer::new`].
    #[must_use]
    pub fn enter(
        def: &Definition,
        (state, clip, time): (usize, usize, f64),
        placement: RootFrame,
        position: Vec2,
    ) -> Layer {
        let mut layer = Layer::new(state, clip, time, placement);
        if let Some(space) = &def.states[state].blend {
            let member = space.members.iter().find(|m| m.clip == clip);
            layer.position = position;
            layer.phase = member.unwrap_or(&space.members[0]).sync.phase(time);
            layer.follow_lead(space, space.weights(position));
        }
        layer
    }

    /// Puts `clip` and `time` on the member that weighs most at the phase.
    fn follow_lead(&mut self, space: &BlendSpace, weights: Weights) {
        let lead = &space.members[weights.lead()];
        self.clip = lead.clip;
        self.time = lead.sync.frame(self.phase);
    }

    /// Plays a blend-space layer on `frames` blended frames: the phase moves
    /// at the blended segment lengths and, with `root_motion`, the placement
    /// by the two members' root motions over their own steps, blended.
    pub fn advance_blend(
        &mut self,
        def: &Definition,
        space: &BlendSpace,
        frames: f64,
        root_motion: bool,
    ) {
        let weights = space.weights(self.position);
        let (phase, wrapped) = space.advance_phase(weights, self.phase, frames);
        if root_motion {
            // The members' motions blended one by one: each next one takes
            // its share of the weight so far.
            let (mut step, mut so_far) = (RootFrame::IDENTITY, 0.0f32);
            for (m, w) in weights.active() {
                let member = &space.members[m];
                let motion = member_motion(&def.clips[member.clip], member, self.phase, phase);
                so_far += w;
                step = step.lerp(&motion, f64::from(w / so_far));
            }
            self.placement = self.placement.compose(&step);
        }
        self.phase = phase;
        self.ended |= wrapped;
        self.follow_lead(space, weights);
    }

    /// Writes a blend-space layer's pose into `out`: its members at the
    /// shared phase, each under the layer's placement, blended one by one
    /// (each next member by its share of the weight so far; `scratch` and
    /// `second` hold them). Allocation-free.
    pub fn write_blend_pose(
        &self,
        def: &Definition,
        space: &BlendSpace,
        (scratch, second): (&mut Pose, &mut Pose),
        out: &mut Pose,
    ) {
        let weights = space.weights(self.position);
        let write = |m: &Member, to: &mut Pose| {
            write_frame_pose(
                &def.clips[m.clip],
                m.sync.frame(self.phase),
                &self.placement,
                to,
            );
        };
        let mut so_far = 0.0f32;
        for (m, w) in weights.active() {
            let member = &space.members[m];
            if so_far == 0.0 {
                write(member, out);
            } else {
                write(member, scratch);
                blend_poses_nlerp(out, scratch, w / (so_far + w), def.skeleton.hips(), second);
                std::mem::swap(out, second);
            }
            so_far += w;
        }
    }

    /// Plays on `frames` frames; with `root_motion`, the placement moves by
    /// the clip's root motion over them (linearly within each frame step).
    ///
    /// The cost does not grow with the number of loops a step wraps: when a
    /// looping clip plays two periods or more in one call, all whole periods
    /// but one are taken at once (one period's root motion, raised to their
    /// number by squaring), and at most two periods are stepped frame by
    /// frame. Frames that are not finite or not positive play nothing.
    pub fn advance(&mut self, data: &ClipData, frames: f64, root_motion: bool) {
        let last = (data.frames() - 1) as f64;
        let mut remaining = if frames.is_finite() { frames } else { 0.0 };
        if data.looping && last > 0.0 && remaining >= 2.0 * last {
            let rest = remaining % last;
            let skipped = (remaining - rest) / last - 1.0;
            if root_motion {
                let period = self.period_motion(data);
                self.placement = self.placement.compose(&repeat(&period, skipped));
            }
            self.ended = true;
            remaining = rest + last;
        }
        self.step(data, remaining, root_motion);
    }

    /// The root motion of one whole period of a looping clip from the
    /// layer's frame position, as a delta.
    fn period_motion(&self, data: &ClipData) -> RootFrame {
        let mut probe = Layer {
            placement: RootFrame::IDENTITY,
            ..*self
        };
        probe.step(data, (data.frames() - 1) as f64, true);
        probe.placement
    }

    /// Plays on `frames` frames one frame step at a time.
    fn step(&mut self, data: &ClipData, frames: f64, root_motion: bool) {
        let last = (data.frames() - 1) as f64;
        // A loop's last frame is its first frame again: a layer entered
        // there (a transition may pick it) plays on from frame 0.
        if data.looping && last > 0.0 && self.time >= last {
            self.time %= last;
        }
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
                let delta = data.deltas[f as usize].scaled(step);
                self.placement = self.placement.compose(&delta);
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

/// A member's root motion from one phase to the next, as a delta.
fn member_motion(data: &ClipData, member: &Member, from: f64, to: f64) -> RootFrame {
    let start = member.sync.frame(from);
    let period = (data.frames() - 1) as f64;
    let frames = (member.sync.frame(to) - start).rem_euclid(period);
    let mut probe = Layer::new(0, member.clip, start, RootFrame::IDENTITY);
    probe.step(data, frames, true);
    probe.placement
}

/// `delta` composed with itself `times` times (rounded down; a count past
/// `u64::MAX` saturates), by squaring: 64 compositions at most.
fn repeat(delta: &RootFrame, times: f64) -> RootFrame {
    let mut n = times as u64;
    let mut power = *delta;
    let mut out = RootFrame::IDENTITY;
    while n > 0 {
        if n & 1 == 1 {
            out = out.compose(&power);
        }
        power = power.compose(&power);
        n >>= 1;
    }
    out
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
    data.root_frames[i].lerp(&data.root_frames[i + 1], alpha)
}

/// Writes the clip's pose at `time` with its root frame moved onto
/// `placement`, into `out`. Allocation-free.
pub fn write_frame_pose(data: &ClipData, time: f64, placement: &RootFrame, out: &mut Pose) {
    write_frame_pose_with(data, (time, Interp::Slerp), placement, out);
}

/// [`write_frame_pose`] with the interpolation between frames given: blend
/// spaces sample their clips with [`Interp::Linear`] (nlerp), which costs
/// less and differs unseen between neighbouring frames.
pub fn write_frame_pose_with(
    data: &ClipData,
    (time, interp): (f64, Interp),
    placement: &RootFrame,
    out: &mut Pose,
) {
    let f = time.floor();
    let alpha = (time - f) as f32;
    let wrap = if data.looping {
        Wrap::Loop
    } else {
        Wrap::Clamp
    };
    sample_frame(&data.clip, f as isize, alpha, interp, wrap, out);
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
            (k, Some(data.deltas[k].inverse()))
        }
        (false, false) if reference > 0 => {
            (reference - 1, Some(data.deltas[reference - 1].inverse()))
        }
        _ => (reference, None),
    };
    let here = match delta {
        Some(d) if root_motion => placement.compose(&d),
        _ => *placement,
    };
    data.clip.write_pose(index, out);
    RootAlignment::between(&data.root_frames[index], &here).apply_pose(out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machine::clips::clip_data;
    use std::path::Path;

    /// A looping walk whose last frame is its first pose again (moved on by
    /// the cycle's travel), so that the loop neither jumps nor turns.
    fn walk(frames: usize) -> ClipData {
        let mut clip = crate::synthetic::walk(frames, 1.2, 0.3, 0.0, 0.4);
        let first = clip.rotations(0).to_vec();
        clip.rotations_mut(frames - 1).copy_from_slice(&first);
        let height = clip.root_position(0).y;
        clip.root_positions_mut()[frames - 1].y = height;
        clip_data("walk", Path::new("walk.bvh"), clip, true)
    }

    /// Stepping `frames` in calls of at most one frame: the frame-by-frame
    /// reference the whole-loop shortcut must agree with.
    fn stepped(data: &ClipData, frames: f64) -> Layer {
        let mut layer = Layer::new(0, 0, 0.25, RootFrame::IDENTITY);
        let mut left = frames;
        while left > 0.0 {
            layer.advance(data, left.min(0.5), true);
            left -= 0.5;
        }
        layer
    }

    #[test]
    fn many_loops_at_once_match_stepping_them() {
        let data = walk(7);
        for frames in [13.0, 40.5, 121.75] {
            let mut layer = Layer::new(0, 0, 0.25, RootFrame::IDENTITY);
            layer.advance(&data, frames, true);
            let reference = stepped(&data, frames);
            assert!((layer.time - reference.time).abs() < 1e-9, "{frames}");
            let d = layer.placement.origin - reference.placement.origin;
            // Yaw is f32: compositions in another order differ by its rounding.
            assert!(d.length() < 1e-6 * frames, "{frames}: {d}");
            assert!(wrap_yaw_gap(layer.placement.yaw, reference.placement.yaw) < 1e-4);
            assert!(layer.ended);
        }
    }

    fn wrap_yaw_gap(a: f32, b: f32) -> f32 {
        crate::root_frame::wrap_angle(a - b).abs()
    }

    #[test]
    fn huge_and_broken_steps_return_at_once() {
        let data = walk(7);
        let start = std::time::Instant::now();
        for frames in [1e30, f64::MAX, f64::INFINITY, f64::NAN, -5.0] {
            let mut layer = Layer::new(0, 0, 0.0, RootFrame::IDENTITY);
            layer.advance(&data, frames, true);
            assert!(layer.time.is_finite() && (0.0..6.0).contains(&layer.time));
            assert!(layer.placement.origin.is_finite() && layer.placement.yaw.is_finite());
        }
        assert!(start.elapsed().as_secs_f64() < 0.1);
    }
}
