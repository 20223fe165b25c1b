//! Notifies: a clip's markers fired as playback passes them.
//!
//! ```text
//!   clip frames  0 ···· m ········ n−1≡0 ···· m ········ n−1≡0
//!   tick k         (t₀ ···· t₁]                    m fires
//!   tick k+1                (t₁ ········ t₂]       the loop point passes
//!   tick k+2                             (t₂ ···· t₃]   m fires again
//! ```
//!
//! Each tick covers `(t₀, t₁]` of the clip time, unwrapped across the loop
//! point, and a marker fires once for each time it lies in one. Each tick's
//! interval starts where the last one ended, so a marker fires exactly once
//! per pass, whatever the speed and however the frame positions round.
//! Which layer fires, on entry and during blends, is [`Notify`]'s to say.

use crate::machine::definition::{ClipData, Definition, Marker};
use crate::machine::layer::Layer;

/// A marker fired: which clip's, in which state, on which tick.
///
/// * **Once per pass.** Each tick the firing layer covers the clip time
///   `(t₀, t₁]` from where it was to where it is, unwrapped across the loop
///   point (a loop's last frame is its first), and every marker in it fires
///   once, in playback order; the next tick starts at `t₁`.
/// * **One layer fires**: the one that shows most (Unreal's "highest
///   weighted animation" trigger mode), so two walks crossfading do not
///   step twice. An inertialized, dead-blended or cut transition leaves the
///   target alone in the stack, and it fires at once, during the
///   inertialization too; in a crossfade the source fires until the
///   target's weight reaches one half, then the target does.
/// * **Entry**: a layer entered at frame `e` fires from after `e` on. The
///   entry frame stands for the source's leaving frame, whose markers have
///   fired (the search matched the two poses); markers before it are
///   skipped until playback comes round. The controller's very first tick
///   also fires a marker at its initial frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Notify {
    /// The tick it fired in.
    pub tick: u64,
    /// The state whose layer played the clip.
    pub state: usize,
    /// The clip (index into the definition's clips).
    pub clip: usize,
    /// The marker (index into the clip's [`ClipData::markers`]).
    pub marker: usize,
    /// The marker's frame in the clip.
    pub frame: usize,
}

impl Notify {
    /// The marker's name (`footstep_left`, or a name the states file wrote).
    ///
    /// # Panics
    /// If `def` is not the definition of the controller that fired it.
    #[must_use]
    pub fn name<'d>(&self, def: &'d Definition) -> &'d str {
        &def.clips[self.clip].markers[self.marker].name
    }
}

/// The clip time one layer covered in one tick, unwrapped across a loop's
/// seam: `(from, to]`, or `[from, to]` when `from_inclusive`, with `from`
/// inside the clip's first cycle. `period` is a loop's `n − 1` frames, 0
/// for a clip that does not loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Span {
    from: f64,
    to: f64,
    from_inclusive: bool,
    period: f64,
}

/// What a layer covered when it advanced `frames` frames from frame
/// position `before` to `after` ([`Layer::advance`]): the number of loops
/// it wrapped is the one that agrees with the frames played, so a tick of
/// several periods covers each of them.
pub(crate) fn covered(
    data: &ClipData,
    (before, after): (f64, f64),
    frames: f64,
    from_inclusive: bool,
) -> Span {
    let last = (data.frames() - 1) as f64;
    let played = frames.is_finite() && frames > 0.0 && last > 0.0;
    if !played {
        return Span {
            from: after,
            to: after,
            from_inclusive: false,
            period: 0.0,
        };
    }
    if !data.looping {
        return Span {
            from: before,
            to: after,
            from_inclusive,
            period: 0.0,
        };
    }
    // A loop's last frame is its first: the layer plays on from frame 0.
    let from = if before >= last {
        before % last
    } else {
        before
    };
    let wraps = ((from + frames - after) / last).round().max(0.0);
    Span {
        from,
        to: after + wraps * last,
        from_inclusive,
        period: last,
    }
}

/// Calls `each` with the index of every marker the span passes, once per
/// pass, in the order playback meets them. `markers` are in frame order.
pub(crate) fn crossings(markers: &[Marker], span: Span, mut each: impl FnMut(usize)) {
    let empty = span.to < span.from || (span.to == span.from && !span.from_inclusive);
    if markers.is_empty() || empty {
        return;
    }
    let cycles = if span.period > 0.0 {
        (span.to / span.period).floor() as usize
    } else {
        0
    };
    for k in 0..=cycles {
        let offset = k as f64 * span.period;
        let (lo, hi) = (span.from - offset, span.to - offset);
        let start = if k == 0 && span.from_inclusive {
            markers.partition_point(|m| (m.frame as f64) < lo)
        } else {
            markers.partition_point(|m| (m.frame as f64) <= lo)
        };
        // A tick passes few markers: walk on from the first.
        let passed = markers[start..]
            .iter()
            .take_while(|m| (m.frame as f64) <= hi)
            .count();
        (start..start + passed).for_each(&mut each);
    }
}

/// The layer that shows most in a stack blended bottom to top, each layer
/// above the first over the ones below by its crossfade weight; on a tie,
/// the upper one.
pub(crate) fn leading_layer(layers: &[Layer]) -> usize {
    let mut below = 1.0f32;
    let mut best = (layers.len() - 1, f32::NEG_INFINITY);
    for (k, layer) in layers.iter().enumerate().rev() {
        let weight = match layer.fade {
            Some(fade) if k > 0 => fade.weight(),
            _ => 1.0,
        };
        let shown = below * weight;
        if shown > best.1 {
            best = (k, shown);
        }
        below *= 1.0 - weight;
    }
    best.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machine::clips::clip_data;
    use crate::root_frame::RootFrame;
    use std::path::Path;

    /// A clip of `frames` frames with markers at `at`.
    fn clip(frames: usize, looping: bool, at: &[usize]) -> ClipData {
        let clip = crate::synthetic::walk(frames, 1.2, 0.3, 0.0, 0.4);
        let mut data = clip_data("walk", Path::new("walk.bvh"), clip, looping);
        data.markers = at
            .iter()
            .map(|&frame| Marker {
                name: format!("m{frame}"),
                frame,
            })
            .collect();
        data
    }

    /// Plays `ticks` ticks of `speed` frames from `start`, returning the
    /// frames of every marker fired, in order.
    fn play(data: &ClipData, start: f64, speed: f64, ticks: usize, first: bool) -> Vec<usize> {
        let mut layer = Layer::new(0, 0, start, RootFrame::IDENTITY);
        let mut fired = Vec::new();
        for tick in 0..ticks {
            let before = layer.time;
            layer.advance(data, speed, false);
            let span = covered(data, (before, layer.time), speed, first && tick == 0);
            crossings(&data.markers, span, |i| fired.push(data.markers[i].frame));
        }
        fired
    }

    #[test]
    fn a_loop_fires_each_marker_once_per_cycle() {
        // Period 10: frames 0..10, the loop point is frame 0.
        let data = clip(11, true, &[0, 3, 7]);
        // 35 frames from frame 1: markers at 3, 7, 0 (frame 10), 3, 7, 0, 3, 7, 0, 3.
        let fired = play(&data, 1.0, 1.0, 35, false);
        assert_eq!(fired, [3, 7, 0, 3, 7, 0, 3, 7, 0, 3]);
        // Any speed, several loops in one tick included, passes the same
        // markers over the same 35 frames.
        for speed in [0.5, 2.5, 5.0, 7.0, 35.0] {
            let ticks = (35.0 / speed) as usize;
            assert_eq!(
                play(&data, 1.0, speed, ticks, false),
                fired,
                "speed {speed}"
            );
        }
    }

    #[test]
    fn the_entry_frame_fires_only_on_a_first_tick() {
        let data = clip(11, true, &[4, 6]);
        assert_eq!(play(&data, 4.0, 1.0, 3, false), [6]);
        assert_eq!(play(&data, 4.0, 1.0, 3, true), [4, 6]);
        // Markers before the entry are skipped until the loop comes round.
        assert_eq!(play(&data, 5.0, 1.0, 10, false), [6, 4]);
    }

    #[test]
    fn a_clip_that_ends_fires_its_last_marker_once() {
        let data = clip(8, false, &[2, 7]);
        assert_eq!(play(&data, 0.0, 1.0, 30, false), [2, 7]);
        assert_eq!(play(&data, 0.0, 3.5, 10, false), [2, 7]);
    }

    #[test]
    fn the_heaviest_layer_leads() {
        let mut layers = [Layer::new(0, 0, 0.0, RootFrame::IDENTITY); 3];
        assert_eq!(leading_layer(&layers[..1]), 0);
        let mut fade = crate::blend::Crossfade::new(1.0).unwrap();
        fade.start();
        layers[1].fade = Some(fade);
        // At weight 0 the layer below shows alone.
        assert_eq!(leading_layer(&layers[..2]), 0);
        let mut pose = crate::pose::Pose::identity(1);
        let (a, b) = (pose.clone(), pose.clone());
        fade.update(0.6, &a, &b, &mut pose);
        layers[1].fade = Some(fade);
        assert_eq!(leading_layer(&layers[..2]), 1);
        // A third layer leads once it shows more than it leaves of the
        // second.
        let mut third = crate::blend::Crossfade::new(1.0).unwrap();
        third.start();
        third.update(0.45, &a, &b, &mut pose);
        layers[2].fade = Some(third);
        let (w, second) = (third.weight(), fade.weight());
        let leader = if w >= (1.0 - w) * second { 2 } else { 1 };
        assert_eq!(leading_layer(&layers), leader);
    }
}
