//! Quality figures for transitions: how visible the seam is, and how much
//! the feet slide while the blend runs.
//!
//! Seam figures use finite differences of world joint positions, per frame:
//!
//! ```text
//!   step                 |p[f+1] − p[f]|
//!   velocity change      |p[f+1] − 2p[f] + p[f−1]|
//!   acceleration change  |p[f+2] − 3p[f+1] + 3p[f] − p[f−1]|
//! ```
//!
//! Each is reported as the largest value over joints and the frames around a
//! transition, divided by the 99th percentile over the source clips' frames
//! of the same quantity (the largest value over joints at a frame), at the
//! same frame rate. A figure of 1 means the seam is as rough as the roughest
//! 1% of the clips' own frames.
//!
//! [`transition_quality`] leaves out joints that stand still in both source
//! clips (a static ROOT above the hips, as the Bandai rigs have): such a
//! joint has no motion of its own to keep smooth, and it takes the
//! destination's place at the switch wherever the blend leaves it.
//!
//! Foot skating is the horizontal speed of each contact joint weighted by how
//! close it is to the floor, `w = clamp(2 − 2^(h/H), 0, 1)` with `H = 2.5 cm`,
//! averaged over frame steps and feet, in cm/s.

use crate::body_parts::contact_joints;
use crate::clip::Clip;
use crate::fk::clip_world_positions as world_positions;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The three seam quantities: absolute (per frame, metres) or relative to
/// the source clips' 99th percentiles.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SeamFigures {
    /// The largest per-joint position step.
    pub position_step: f64,
    /// The largest per-joint change of velocity.
    pub velocity_change: f64,
    /// The largest per-joint change of acceleration.
    pub acceleration_change: f64,
}

impl SeamFigures {
    /// Each figure divided by the matching reference figure.
    #[must_use]
    pub fn relative_to(&self, reference: &SeamFigures) -> SeamFigures {
        let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
        SeamFigures {
            position_step: ratio(self.position_step, reference.position_step),
            velocity_change: ratio(self.velocity_change, reference.velocity_change),
            acceleration_change: ratio(self.acceleration_change, reference.acceleration_change),
        }
    }

    /// The larger of each figure.
    #[must_use]
    pub fn max(&self, other: &SeamFigures) -> SeamFigures {
        SeamFigures {
            position_step: self.position_step.max(other.position_step),
            velocity_change: self.velocity_change.max(other.velocity_change),
            acceleration_change: self.acceleration_change.max(other.acceleration_change),
        }
    }
}

/// The three difference magnitudes of one joint whose stencils start at
/// frame `f` (step over `f, f+1`; velocity change over `f..=f+2`; acceleration
/// change over `f..=f+3`), or `None` where a stencil leaves the frames.
fn differences(p: &[DVec3], n: usize, joint: usize, f: usize, frames: usize) -> [Option<f64>; 3] {
    let at = |k: usize| p[k * n + joint];
    let step = (f + 1 < frames).then(|| (at(f + 1) - at(f)).length());
    let vel = (f + 2 < frames).then(|| (at(f + 2) - 2.0 * at(f + 1) + at(f)).length());
    let acc =
        (f + 3 < frames).then(|| (at(f + 3) - 3.0 * at(f + 2) + 3.0 * at(f + 1) - at(f)).length());
    [step, vel, acc]
}

/// The largest step, velocity change and acceleration change over every
/// joint and every stencil that lies inside frames `first..=last` of a clip
/// (clamped to the clip).
#[must_use]
pub fn seam_raw(clip: &Clip, first: usize, last: usize) -> SeamFigures {
    seam_raw_of(clip, first, last, &vec![true; clip.joint_count()])
}

/// [`seam_raw`] over the joints marked in `joints` only.
fn seam_raw_of(clip: &Clip, first: usize, last: usize, joints: &[bool]) -> SeamFigures {
    let p = world_positions(clip);
    let n = clip.joint_count();
    let frames = (last + 1).min(clip.frame_count());
    let mut out = [0.0f64; 3];
    for f in first..frames {
        for j in (0..n).filter(|&j| joints[j]) {
            for (o, d) in out.iter_mut().zip(differences(&p, n, j, f, frames)) {
                if let Some(d) = d {
                    *o = o.max(d);
                }
            }
        }
    }
    SeamFigures {
        position_step: out[0],
        velocity_change: out[1],
        acceleration_change: out[2],
    }
}

/// The 99th percentile, over every frame of the given clips (pooled), of
/// each difference's largest value over the joints: the same quantity the
/// seam figures take their maximum of.
#[must_use]
pub fn source_percentiles(clips: &[&Clip]) -> SeamFigures {
    let mut values: [Vec<f64>; 3] = Default::default();
    for clip in clips {
        let p = world_positions(clip);
        let n = clip.joint_count();
        let frames = clip.frame_count();
        for f in 0..frames {
            let mut largest = [None::<f64>; 3];
            for j in 0..n {
                for (l, d) in largest.iter_mut().zip(differences(&p, n, j, f, frames)) {
                    if let Some(d) = d {
                        *l = Some(l.map_or(d, |x| x.max(d)));
                    }
                }
            }
            for (v, l) in values.iter_mut().zip(largest) {
                v.extend(l);
            }
        }
    }
    let [a, b, c] = values.map(|v| percentile(v, 0.99));
    SeamFigures {
        position_step: a,
        velocity_change: b,
        acceleration_change: c,
    }
}

/// The `q` quantile of some values (nearest rank), 0 for none.
#[must_use]
pub fn percentile(mut values: Vec<f64>, q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let rank = ((values.len() - 1) as f64 * q).round() as usize;
    values[rank]
}

/// How far a joint may move, in metres, and still count as standing still.
pub const STILL_TOLERANCE: f64 = 1e-5;

/// Which joints move in at least one of some clips (of one skeleton): those
/// whose world position leaves its first frame's by more than
/// [`STILL_TOLERANCE`].
#[must_use]
pub fn moving_joints(clips: &[&Clip]) -> Vec<bool> {
    let n = clips.first().map_or(0, |c| c.joint_count());
    let mut moving = vec![false; n];
    for clip in clips {
        let p = world_positions(clip);
        for frame in p.chunks_exact(n) {
            for (m, (q, first)) in moving.iter_mut().zip(frame.iter().zip(&p[..n])) {
                *m |= (*q - *first).length() > STILL_TOLERANCE;
            }
        }
    }
    moving
}

/// The seam figures of a transition, relative to the source clips: the
/// stencils inside `[first − 2, last + 2]` (so the steps into and out of the
/// transition count) against `reference` (from [`source_percentiles`]).
#[must_use]
pub fn seam_figures(clip: &Clip, transition: [usize; 2], reference: &SeamFigures) -> SeamFigures {
    let [first, last] = transition;
    seam_raw(clip, first.saturating_sub(2), last + 2).relative_to(reference)
}

/// [`seam_figures`] over the joints that move in A or B ([`moving_joints`]).
fn seam_figures_moving(
    clip: &Clip,
    transition: [usize; 2],
    reference: &SeamFigures,
    (a, b): (&Clip, &Clip),
) -> SeamFigures {
    let [first, last] = transition;
    let moving = moving_joints(&[a, b]);
    seam_raw_of(clip, first.saturating_sub(2), last + 2, &moving).relative_to(reference)
}

/// The half-weight height of the foot-skating weight, in metres.
pub const SKATING_HEIGHT: f64 = 0.025;

/// The weight of a foot `h` metres above the floor:
/// `w = clamp(2 − 2^(h/H), 0, 1)`, 1 on the floor, 0 from `H` up.
#[must_use]
pub fn contact_weight(h: f64) -> f64 {
    (2.0 - (h / SKATING_HEIGHT).exp2()).clamp(0.0, 1.0)
}

/// The floor height under some clips: the lowest a contact joint goes.
#[must_use]
pub fn floor_height(clips: &[&Clip]) -> f64 {
    let mut floor = f64::INFINITY;
    for clip in clips {
        let n = clip.joint_count();
        let feet = contact_joints(clip.skeleton());
        let p = world_positions(clip);
        for f in 0..clip.frame_count() {
            for &j in &feet {
                floor = floor.min(p[f * n + j].y);
            }
        }
    }
    floor
}

/// Foot skating over frames `first..=last` of a clip, in cm/s: the mean
/// over frame steps and contact joints of `w(h)·|Δp_xz|/dt` (Holden et al.'s
/// measure), with `h` the foot's mean height over the step above `floor`
/// (from [`floor_height`]). Zero for a range without steps.
#[must_use]
pub fn foot_skating(clip: &Clip, first: usize, last: usize, floor: f64) -> f64 {
    let feet = contact_joints(clip.skeleton());
    let n = clip.joint_count();
    let p = world_positions(clip);
    let last = last.min(clip.frame_count().saturating_sub(1));
    let mut total = 0.0;
    let mut count = 0usize;
    for f in first..last {
        for &j in &feet {
            let (a, b) = (p[f * n + j], p[(f + 1) * n + j]);
            let h = 0.5 * (a.y + b.y) - floor;
            let speed = DVec3::new(b.x - a.x, 0.0, b.z - a.z).length() / clip.frame_time();
            total += contact_weight(h) * speed;
            count += 1;
        }
    }
    if count == 0 {
        0.0
    } else {
        100.0 * total / count as f64
    }
}

/// Foot sliding over frames `first..=last` of a clip, in cm/s: the
/// contact-weighted mean horizontal foot speed `Σ w(h)·|Δp_xz|/dt / Σ w(h)`,
/// how fast a foot that is on the floor slides. Unlike [`foot_skating`] it
/// does not shrink when the feet are mostly in the air, so it suits whole
/// clips; over a few frames with little contact it is noisy. Zero where no
/// foot comes near the floor.
#[must_use]
pub fn foot_sliding(clip: &Clip, first: usize, last: usize, floor: f64) -> f64 {
    let feet = contact_joints(clip.skeleton());
    let n = clip.joint_count();
    let p = world_positions(clip);
    let last = last.min(clip.frame_count().saturating_sub(1));
    let (mut total, mut weight) = (0.0, 0.0);
    for f in first..last {
        for &j in &feet {
            let (a, b) = (p[f * n + j], p[(f + 1) * n + j]);
            let w = contact_weight(0.5 * (a.y + b.y) - floor);
            total += w * DVec3::new(b.x - a.x, 0.0, b.z - a.z).length() / clip.frame_time();
            weight += w;
        }
    }
    if weight > 0.0 {
        100.0 * total / weight
    } else {
        0.0
    }
}

/// The quality of one transition, as reports write it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TransitionQuality {
    /// Seam figures relative to the source clips' 99th percentiles, over the
    /// joints that move in either source.
    pub seam: SeamFigures,
    /// The same figures for the source clips themselves over the frames the
    /// transition spans (A from `i`, B from `j`): the floor that ordinary
    /// motion sets, since it is not perfectly smooth either.
    pub seam_floor: SeamFigures,
    /// Foot skating inside the transition window, cm/s.
    pub skating: f64,
    /// Foot skating of the source clips over the frames the transition
    /// spans (the larger of A's and B's), cm/s.
    pub skating_floor: f64,
    /// Foot skating over the whole output clip, cm/s.
    pub skating_whole: f64,
    /// Foot skating over the whole source clips (their mean, each on its
    /// own floor), cm/s.
    pub skating_sources: f64,
    /// Foot sliding ([`foot_sliding`]) over the whole output clip, cm/s.
    pub sliding_whole: f64,
    /// Foot sliding over the whole source clips (their mean, each on its
    /// own floor), cm/s.
    pub sliding_sources: f64,
}

/// All quality figures of `output`, made by a transition from A at frame `i`
/// to B at frame `j` that spans output frames `transition` (B at A's frame
/// rate).
#[must_use]
pub fn transition_quality(
    output: &Clip,
    transition: [usize; 2],
    (a, i): (&Clip, usize),
    (b, j): (&Clip, usize),
) -> TransitionQuality {
    let reference = source_percentiles(&[a, b]);
    let floor = floor_height(&[a, b]);
    let [first, last] = transition;
    let span = last - first;
    let seam_floor =
        seam_figures(a, [i, i + span], &reference).max(&seam_figures(b, [j, j + span], &reference));
    let skate = |c: &Clip, f: usize| foot_skating(c, f.saturating_sub(1), f + span + 1, floor);
    // A source clip on its own stands on its own floor.
    let whole = |measure: fn(&Clip, usize, usize, f64) -> f64, c: &Clip| {
        measure(c, 0, c.frame_count(), floor_height(&[c]))
    };
    TransitionQuality {
        seam: seam_figures_moving(output, transition, &reference, (a, b)),
        seam_floor,
        skating: foot_skating(output, first.saturating_sub(1), last + 1, floor),
        skating_floor: skate(a, i).max(skate(b, j)),
        skating_whole: foot_skating(output, 0, output.frame_count(), floor),
        skating_sources: 0.5 * (whole(foot_skating, a) + whole(foot_skating, b)),
        sliding_whole: foot_sliding(output, 0, output.frame_count(), floor),
        sliding_sources: 0.5 * (whole(foot_sliding, a) + whole(foot_sliding, b)),
    }
}
