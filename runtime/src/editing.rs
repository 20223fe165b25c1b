//! Temporal editing: resampling, retiming and keyframing whole clips.
//!
//! ```text
//!   resample  same motion, same duration, new frame rate   (60 → 30 fps)
//!   retime    same poses, new frame time: plays faster/slower (×2 speed)
//!   keyframe  keep every K-th frame as a key, rebuild the rest by
//!             interpolation, and measure how far that is from the original
//! ```
//!
//! Every function returns a new [`Clip`] on the same skeleton, ready to be
//! written as BVH.

use crate::clip::{Clip, ClipError};
use crate::fk::{ModelPose, local_to_model};
use crate::pose::Pose;
use crate::sampling::{Interp, Wrap, sample, sample_frame, split_frame};
use glam::{DVec3, Quat, Vec3};

/// Why an edit could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EditError {
    /// The clip has no frames.
    #[error("the clip has no frames")]
    Empty,
    /// A rate, speed or step that must be positive and finite is not.
    #[error("{what} must be positive and finite, found {value}")]
    NotPositive {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A frame range that is empty or outside the clip.
    #[error("frames {start}..{end} are not a non-empty part of the clip's 0..{frames}")]
    Range {
        /// First frame asked for.
        start: usize,
        /// One past the last frame asked for.
        end: usize,
        /// Frames in the clip.
        frames: usize,
    },
    /// The edit would make a clip larger than [`MAX_EDIT_BYTES`].
    #[error(
        "the edit would make {frames:.0} frames ({mib:.1} MiB), over the {limit} MiB an edit may make"
    )]
    TooLarge {
        /// Frames it would make.
        frames: f64,
        /// Their size in MiB.
        mib: f64,
        /// The limit in MiB.
        limit: u64,
    },
    /// The rebuilt clip is inconsistent (a bug, reported rather than panicking).
    #[error(transparent)]
    Clip(#[from] ClipError),
}

/// Checks that a parameter is positive and finite.
fn positive(what: &'static str, value: f64) -> Result<f64, EditError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(EditError::NotPositive { what, value })
    }
}

/// The most bytes of poses one edit may make (4 GiB): checked before
/// anything is allocated, so that a rate of 10¹⁵ fps is an error and not an
/// abort.
pub const MAX_EDIT_BYTES: u64 = 1 << 32;

/// `frames` frames of `clip`'s skeleton as a count, if they fit
/// [`MAX_EDIT_BYTES`].
fn checked_frames(clip: &Clip, frames: f64) -> Result<usize, EditError> {
    let translations = if clip.translations(0).is_some() {
        12
    } else {
        0
    };
    let per_frame = (clip.joint_count() * (16 + translations) + 24) as f64;
    let bytes = frames * per_frame;
    if bytes.is_finite() && bytes <= MAX_EDIT_BYTES as f64 {
        Ok(frames as usize)
    } else {
        Err(EditError::TooLarge {
            frames,
            mib: bytes / f64::from(1u32 << 20),
            limit: MAX_EDIT_BYTES >> 20,
        })
    }
}

/// Collects sampled poses into the arrays of a clip, frame by frame.
struct ClipBuilder {
    roots: Vec<DVec3>,
    rotations: Vec<Quat>,
    translations: Option<Vec<Vec3>>,
}

impl ClipBuilder {
    /// An empty builder for `frames` frames of `clip`'s skeleton.
    fn new(clip: &Clip, frames: usize) -> ClipBuilder {
        let joints = clip.joint_count();
        ClipBuilder {
            roots: Vec::with_capacity(frames),
            rotations: Vec::with_capacity(frames * joints),
            translations: clip
                .translations(0)
                .map(|_| Vec::with_capacity(frames * joints)),
        }
    }

    /// Appends one pose.
    fn push(&mut self, pose: &Pose) {
        self.roots.push(pose.root);
        self.rotations.extend_from_slice(&pose.rotations);
        if let Some(t) = &mut self.translations {
            t.extend_from_slice(&pose.translations);
        }
    }

    /// The finished clip.
    fn finish(self, clip: &Clip, frame_time: f64) -> Result<Clip, EditError> {
        Ok(Clip::new(
            clip.skeleton().clone(),
            frame_time,
            self.roots,
            self.rotations,
            self.translations,
        )?)
    }
}

/// Frames `range` of a clip as a clip of their own (for example one cycle
/// of a walk, to loop it).
///
/// # Errors
/// If the range is empty or reaches past the clip's end.
pub fn trim(clip: &Clip, range: std::ops::Range<usize>) -> Result<Clip, EditError> {
    if range.is_empty() || range.end > clip.frame_count() {
        return Err(EditError::Range {
            start: range.start,
            end: range.end,
            frames: clip.frame_count(),
        });
    }
    let mut builder = ClipBuilder::new(clip, range.len());
    let mut pose = Pose::identity(clip.joint_count());
    for f in range {
        clip.write_pose(f, &mut pose);
        builder.push(&pose);
    }
    builder.finish(clip, clip.frame_time())
}

/// A looping clip whose last frame meets its first: the difference between
/// the two is spread over the clip, a growing fraction `f / (n − 1)` of it
/// added to frame `f`, so that frame 0 is unchanged and the last frame is
/// the first pose again (a loop plays frames `0..n − 1` and wraps; see
/// [`crate::sampling::Wrap`]).
///
/// Every joint's local rotation is turned by that fraction of the rotation
/// from its last value to its first (the short way round), and local
/// translations, where the clip has them, move by that fraction of their
/// difference. The root joint keeps the turn the cycle makes about +Y (its
/// facing at the end less its facing at the start), so that a curving loop
/// still curves. The root's height closes like a translation; its travel
/// over the floor is left alone: that is the loop's root motion.
///
/// The correction is spread evenly, so a clip whose ends are `d` apart
/// changes by `d / (n − 1)` per frame more than before: a small gap closes
/// invisibly, a large one makes the loop drift.
#[must_use]
pub fn close_loop(clip: &Clip) -> Clip {
    let mut out = clip.clone();
    let last = clip.frame_count() - 1;
    if last == 0 {
        return out;
    }
    let (first_rot, last_rot) = (clip.rotations(0).to_vec(), clip.rotations(last).to_vec());
    let turn = Quat::from_rotation_y(facing(last_rot[0]) - facing(first_rot[0]));
    let gaps: Vec<Quat> = first_rot
        .iter()
        .zip(&last_rot)
        .enumerate()
        .map(|(j, (a, b))| {
            let target = if j == 0 { turn * *a } else { *a };
            let gap = (target * b.inverse()).normalize();
            if gap.w < 0.0 { -gap } else { gap }
        })
        .collect();
    let height = clip.root_position(0).y - clip.root_position(last).y;
    let moves: Option<Vec<Vec3>> = clip
        .translations(0)
        .zip(clip.translations(last))
        .map(|(a, b)| a.iter().zip(b).map(|(a, b)| *a - *b).collect());
    for f in 1..=last {
        let t = f as f32 / last as f32;
        for (q, gap) in out.rotations_mut(f).iter_mut().zip(&gaps) {
            *q = (Quat::IDENTITY.slerp(*gap, t) * *q).normalize();
        }
        out.root_positions_mut()[f].y += f64::from(t) * height;
        if let (Some(moves), Some(ts)) = (&moves, out.translations_mut(f)) {
            for (p, m) in ts.iter_mut().zip(moves) {
                *p += *m * t;
            }
        }
    }
    out
}

/// The heading of a rotation about +Y: where it turns +Z, on the floor.
fn facing(rotation: Quat) -> f32 {
    let forward = rotation * Vec3::Z;
    forward.x.atan2(forward.z)
}

/// How far apart, in source frames, the frames of a resampled clip are, and
/// the new frame time.
///
/// The step is `s = source fps / target fps`. When `s` or `1/s` is within
/// 0.1% of a whole number it is snapped to it, and the new frame time is
/// `s · frame_time` exactly: BVH headers round `1/60` to `0.016667`
/// (59.9988 fps), and asking such a clip for 30 fps should keep every second
/// frame, not resample at a rate 0.004% off. Otherwise the new frame time is
/// `1 / fps` as asked.
#[must_use]
pub fn resample_step(clip: &Clip, fps: f64) -> (f64, f64) {
    let s = clip.fps() / fps;
    let near_whole = |x: f64| (x - x.round()).abs() < 1e-3 * x.round().max(1.0) && x.round() >= 1.0;
    if near_whole(s) {
        let s = s.round();
        (s, s * clip.frame_time())
    } else if near_whole(1.0 / s) {
        let s = 1.0 / (1.0 / s).round();
        (s, s * clip.frame_time())
    } else {
        (s, 1.0 / fps)
    }
}

/// The clip at a new frame rate, keeping its duration.
///
/// Output frame `o` is the source sampled at source frame `o · s` (see
/// [`resample_step`] for `s`), for `o = 0 ..= floor((n − 1) / s)`. The last
/// output frame is the source's last frame when `s` divides `n − 1`;
/// otherwise the clip ends less than one output frame early, rather than
/// inventing motion past the end. 60 → 30 fps keeps frames 0, 2, 4, … exactly;
/// 60 → 120 fps keeps every source frame and interpolates one between each
/// pair.
///
/// # Errors
/// If the clip is empty, `fps` is not positive, or the result would be
/// larger than [`MAX_EDIT_BYTES`].
pub fn resample(clip: &Clip, fps: f64, interp: Interp) -> Result<Clip, EditError> {
    positive("fps", fps)?;
    if clip.frame_count() == 0 {
        return Err(EditError::Empty);
    }
    let (step, frame_time) = resample_step(clip, fps);
    let last = (clip.frame_count() - 1) as f64;
    let frames = checked_frames(clip, (last / step + 1e-6).floor() + 1.0)?;
    let mut builder = ClipBuilder::new(clip, frames);
    let mut pose = Pose::identity(clip.joint_count());
    for o in 0..frames {
        let (frame, alpha) = split_frame(o as f64 * step);
        sample_frame(clip, frame, alpha, interp, Wrap::Clamp, &mut pose);
        builder.push(&pose);
    }
    builder.finish(clip, frame_time)
}

/// The same poses played `speed` times faster: the frame time becomes
/// `frame_time / speed`, so the duration becomes `duration / speed`.
///
/// The course's example: take frames 0, 2, 4, … of a 120-frame 60 fps clip
/// ([`resample`] to 30 fps, 60 frames) and retime it by 0.5 to 15 fps; its
/// 60 frames then last 60 / 15 = 4 s.
///
/// # Errors
/// If `speed` is not positive.
pub fn retime(clip: &Clip, speed: f64) -> Result<Clip, EditError> {
    positive("speed", speed)?;
    let frame_time = positive("new frame time", clip.frame_time() / speed)?;
    let (skeleton, _, roots, rotations, translations) = clip.clone().into_parts();
    Ok(Clip::new(
        skeleton,
        frame_time,
        roots,
        rotations,
        translations,
    )?)
}

/// How a clip is keyframed: every `step`-th frame is a key and `between`
/// poses are made between each pair of neighbouring keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeyframeSpec {
    /// K: keys are source frames 0, K, 2K, …
    pub step: usize,
    /// N: in-betweens generated between each pair of keys.
    pub between: usize,
    /// How the in-betweens are made.
    pub interp: Interp,
}

impl KeyframeSpec {
    /// The number of keys for a clip of `frames` frames:
    /// `m = floor((frames − 1) / K) + 1`, the keys being source frames
    /// `0, K, …, (m − 1)·K`. The last source frame is a key only when K
    /// divides `frames − 1`; frames after the last key are dropped.
    #[must_use]
    pub fn key_count(&self, frames: usize) -> usize {
        if frames == 0 {
            0
        } else {
            (frames - 1) / self.step + 1
        }
    }

    /// The output length: `(m − 1)·(N + 1) + 1` frames for `m` keys. Every
    /// key is output, the last included, with N in-betweens before each key
    /// but the first. N = K − 1 keeps the length (up to the dropped tail),
    /// more stretches it, fewer shortens it.
    #[must_use]
    pub fn output_frames(&self, frames: usize) -> usize {
        match self.key_count(frames) {
            0 => 0,
            m => (m - 1) * (self.between + 1) + 1,
        }
    }

    /// The source frame (fractional) that output frame `o` stands for:
    /// `o · K / (N + 1)`. Output frame `o` is a key when `N + 1` divides `o`.
    #[must_use]
    pub fn source_frame(&self, o: usize) -> f64 {
        o as f64 * self.step as f64 / (self.between + 1) as f64
    }
}

/// Rebuilds a clip from its keys (see [`KeyframeSpec`] for exactly which
/// frames come out). The output keeps the source frame time, so N = K − 1
/// plays at the original speed. Keys come out exactly; in-betweens are
/// interpolated between neighbouring keys (cubic uses the keys either side
/// for tangents, clamped at the ends).
///
/// # Errors
/// If the clip is empty, the step is zero, or the result would be larger
/// than [`MAX_EDIT_BYTES`].
pub fn keyframe(clip: &Clip, spec: &KeyframeSpec) -> Result<Clip, EditError> {
    let keys = key_clip(clip, spec.step)?;
    let m = spec.key_count(clip.frame_count()) as f64;
    checked_frames(clip, (m - 1.0).max(0.0) * (spec.between as f64 + 1.0) + 1.0)?;
    let frames = spec.output_frames(clip.frame_count());
    let mut builder = ClipBuilder::new(clip, frames);
    let mut pose = Pose::identity(clip.joint_count());
    let per_key = spec.between + 1;
    for o in 0..frames {
        let alpha = (o % per_key) as f32 / per_key as f32;
        sample_frame(
            &keys,
            (o / per_key) as isize,
            alpha,
            spec.interp,
            Wrap::Clamp,
            &mut pose,
        );
        builder.push(&pose);
    }
    builder.finish(clip, clip.frame_time())
}

/// The clip of keys alone: source frames 0, K, 2K, … at `K · frame_time`.
fn key_clip(clip: &Clip, step: usize) -> Result<Clip, EditError> {
    positive("step", step as f64)?;
    if clip.frame_count() == 0 {
        return Err(EditError::Empty);
    }
    let spec = KeyframeSpec {
        step,
        between: 0,
        interp: Interp::Linear,
    };
    let keys = spec.key_count(clip.frame_count());
    let mut builder = ClipBuilder::new(clip, keys);
    let mut pose = Pose::identity(clip.joint_count());
    for k in 0..keys {
        clip.write_pose(k * step, &mut pose);
        builder.push(&pose);
    }
    builder.finish(clip, clip.frame_time() * step as f64)
}

/// Joint position error of an edited clip against its source.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionError {
    /// Mean over every joint of every compared frame, in the clip's units.
    pub mean: f64,
    /// The largest single joint error.
    pub max: f64,
    /// How many frames were compared.
    pub frames: usize,
}

/// Compares a keyframed clip with its source at the same times: output
/// frame `o` against the source at source frame `o · K / (N + 1)` (exact
/// frames when N = K − 1; otherwise the source slerped there). Errors are
/// world joint position distances, `|p_edit − p_source|`.
///
/// # Panics
/// If `edited` is not on `source`'s skeleton.
#[must_use]
pub fn keyframe_error(source: &Clip, edited: &Clip, spec: &KeyframeSpec) -> PositionError {
    let joints = source.joint_count();
    assert_eq!(joints, edited.joint_count(), "clips differ in joints");
    let skeleton = source.skeleton();
    let (mut want, mut got) = (Pose::identity(joints), Pose::identity(joints));
    let (mut want_m, mut got_m) = (ModelPose::new(joints), ModelPose::new(joints));
    let (mut sum, mut max) = (0.0, 0.0f64);
    for o in 0..edited.frame_count() {
        let time = spec.source_frame(o) * source.frame_time();
        sample(source, time, Interp::Slerp, Wrap::Clamp, &mut want);
        edited.write_pose(o, &mut got);
        local_to_model(skeleton, &want, &mut want_m);
        local_to_model(skeleton, &got, &mut got_m);
        for j in 0..joints {
            let e = (got_m.world_position(j) - want_m.world_position(j)).length();
            sum += e;
            max = max.max(e);
        }
    }
    let frames = edited.frame_count();
    PositionError {
        mean: if frames == 0 {
            0.0
        } else {
            sum / (frames * joints) as f64
        },
        max,
        frames,
    }
}

/// Keyframes with `K = step`, `N = K − 1` and measures the error: one cell
/// of the key-spacing table.
///
/// # Errors
/// As [`keyframe`].
pub fn keyframe_step_error(
    clip: &Clip,
    step: usize,
    interp: Interp,
) -> Result<PositionError, EditError> {
    let spec = KeyframeSpec {
        step,
        between: step.saturating_sub(1),
        interp,
    };
    let edited = keyframe(clip, &spec)?;
    Ok(keyframe_error(clip, &edited, &spec))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::tests::wavy_clip;
    use proptest::prelude::*;

    #[test]
    fn huge_rates_and_in_betweens_are_errors_not_aborts() {
        let clip = wavy_clip(4, 10, 60.0, 20.0, 1.0);
        for fps in [1e15, 1e300] {
            let e = resample(&clip, fps, Interp::Slerp).unwrap_err();
            assert!(matches!(e, EditError::TooLarge { .. }), "{e}");
        }
        let spec = KeyframeSpec {
            step: 1,
            between: usize::MAX / 2,
            interp: Interp::Linear,
        };
        let e = keyframe(&clip, &spec).unwrap_err();
        assert!(e.to_string().contains("over the 4096 MiB"), "{e}");
    }

    fn max_pose_difference(a: &Clip, b: &Clip) -> f64 {
        assert_eq!(a.frame_count(), b.frame_count());
        let mut worst = 0.0f64;
        for f in 0..a.frame_count() {
            worst = worst.max((a.root_position(f) - b.root_position(f)).length());
            for (x, y) in a.rotations(f).iter().zip(b.rotations(f)) {
                worst = worst.max(f64::from(1.0 - x.dot(*y).abs()));
            }
        }
        worst
    }

    /// The angle of the rotation between two rotations, precise near 0.
    fn angle(a: Quat, b: Quat) -> f32 {
        let d = a.inverse() * b;
        2.0 * d.xyz().length().atan2(d.w.abs())
    }

    /// The largest rotation angle between two clips' joints at a frame (the
    /// root's relative to its facing), and the distance between their
    /// roots, in radians and metres.
    fn frame_gap(a: &Clip, fa: usize, b: &Clip, fb: usize) -> (f32, f64) {
        let unturned = |q: Quat| Quat::from_rotation_y(-facing(q)) * q;
        let (ra, rb) = (a.rotations(fa), b.rotations(fb));
        let joints = ra[1..].iter().zip(&rb[1..]).map(|(x, y)| angle(*x, *y));
        let root = angle(unturned(ra[0]), unturned(rb[0]));
        let worst = joints.fold(root, f32::max);
        (worst, (a.root_position(fa) - b.root_position(fb)).length())
    }

    #[test]
    fn closing_a_loop_makes_its_last_frame_its_first() {
        // Five frames short of a whole cycle: the ends are far apart.
        let clip = wavy_clip(4, 41, 60.0, 45.0, 1.0);
        let (open, _) = frame_gap(&clip, 0, &clip, 40);
        assert!(open > 0.1, "the test clip is open by {open} rad only");
        let closed = close_loop(&clip);
        let (angle, _) = frame_gap(&closed, 0, &closed, 40);
        assert!(angle < 1e-5, "the ends still differ by {angle} rad");
        let height = closed.root_position(40).y - closed.root_position(0).y;
        assert!(height.abs() < 1e-9, "heights differ by {height} m");
        // Frame 0 is untouched, and the travel over the floor too.
        assert_eq!(frame_gap(&clip, 0, &closed, 0), (0.0, 0.0));
        for f in 0..41 {
            let (a, b) = (clip.root_position(f), closed.root_position(f));
            assert_eq!((a.x, a.z), (b.x, b.z), "frame {f}");
        }
        // The gap is spread evenly: no frame moves by more than its share
        // beyond what the clip itself moves from frame to frame.
        for f in 1..41 {
            let (before, _) = frame_gap(&clip, f - 1, &clip, f);
            let (after, _) = frame_gap(&closed, f - 1, &closed, f);
            assert!(
                after <= before + 1.01 * open / 40.0,
                "frame {f}: {before} → {after}"
            );
        }
    }

    #[test]
    fn a_closed_loop_stays_as_it_is_and_a_turning_loop_keeps_its_turn() {
        let whole = wavy_clip(3, 46, 60.0, 45.0, 1.0);
        let closed = close_loop(&whole);
        for f in 0..46 {
            let (angle, distance) = frame_gap(&whole, f, &closed, f);
            assert!(
                angle < 1e-5 && distance < 1e-9,
                "frame {f}: {angle}, {distance}"
            );
        }
        // A cycle that turns a quarter about +Y as it goes keeps the turn.
        let mut turning = wavy_clip(3, 41, 60.0, 45.0, 1.0);
        for f in 0..41 {
            let yaw = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2 * f as f32 / 40.0);
            let q = &mut turning.rotations_mut(f)[0];
            *q = yaw * *q;
        }
        let closed = close_loop(&turning);
        let end = closed.rotations(40)[0];
        let want = Quat::from_rotation_y(
            facing(turning.rotations(40)[0]) - facing(turning.rotations(0)[0]),
        ) * closed.rotations(0)[0];
        assert!(end.angle_between(want) < 1e-5, "{end} against {want}");
        let (rest, _) = frame_gap(&closed, 0, &closed, 40);
        assert!(rest < 1e-5, "the ends differ by {rest} rad beside the turn");
        assert!(
            angle(closed.rotations(0)[0], end) > 1.5,
            "the root's quarter turn was closed away"
        );
    }

    #[test]
    fn sixty_to_thirty_keeps_every_second_frame() {
        // 0.016667 as BVH headers write it.
        let mut clip = wavy_clip(5, 120, 60.0, 40.0, 1.2);
        clip = retime(&clip, clip.frame_time() / 0.016667).unwrap();
        let half = resample(&clip, 30.0, Interp::Cubic).unwrap();
        assert_eq!(half.frame_count(), 60);
        assert!((half.frame_time() - 2.0 * 0.016667).abs() < 1e-12);
        for o in 0..60 {
            assert_eq!(half.pose(o), clip.pose(2 * o));
        }
    }

    #[test]
    fn course_retime_example_lasts_four_seconds() {
        let clip = wavy_clip(5, 120, 60.0, 40.0, 1.2);
        let every_second = resample(&clip, 30.0, Interp::Slerp).unwrap();
        let slow = retime(&every_second, 0.5).unwrap();
        assert_eq!(slow.frame_count(), 60);
        assert!((slow.fps() - 15.0).abs() < 1e-9);
        assert!((slow.frame_count() as f64 * slow.frame_time() - 4.0).abs() < 1e-9);
        assert_eq!(slow.pose(7), clip.pose(14));
    }

    #[test]
    fn trim_keeps_the_frames_asked_for() {
        let clip = wavy_clip(3, 20, 60.0, 9.0, 1.0);
        let part = trim(&clip, 5..12).unwrap();
        assert_eq!(part.frame_count(), 7);
        assert_eq!(part.pose(0), clip.pose(5));
        assert_eq!(part.pose(6), clip.pose(11));
        assert!(trim(&clip, 5..5).is_err());
        assert!(trim(&clip, 15..21).is_err());
    }

    #[test]
    fn bad_parameters_are_errors() {
        let clip = wavy_clip(2, 10, 60.0, 9.0, 1.0);
        assert!(resample(&clip, 0.0, Interp::Slerp).is_err());
        assert!(retime(&clip, f64::NAN).is_err());
        let spec = KeyframeSpec {
            step: 0,
            between: 1,
            interp: Interp::Slerp,
        };
        assert!(keyframe(&clip, &spec).is_err());
    }

    #[test]
    fn keyframe_outputs_documented_frames() {
        let clip = wavy_clip(4, 23, 60.0, 11.0, 1.0);
        // 23 frames, K = 5: keys 0, 5, 10, 15, 20 (frames 21, 22 dropped).
        for between in [0, 2, 4, 9] {
            let spec = KeyframeSpec {
                step: 5,
                between,
                interp: Interp::Slerp,
            };
            let out = keyframe(&clip, &spec).unwrap();
            assert_eq!(out.frame_count(), 4 * (between + 1) + 1);
            for k in 0..5 {
                assert_eq!(out.pose(k * (between + 1)), clip.pose(5 * k), "key {k}");
            }
        }
    }

    #[test]
    fn keyframe_error_grows_with_spacing_and_cubic_beats_linear() {
        let clip = wavy_clip(6, 121, 60.0, 60.0, 1.2);
        let e5 = keyframe_step_error(&clip, 5, Interp::Slerp).unwrap();
        let e20 = keyframe_step_error(&clip, 20, Interp::Slerp).unwrap();
        let c20 = keyframe_step_error(&clip, 20, Interp::Cubic).unwrap();
        assert!(e5.mean < e20.mean && e5.max <= e20.max);
        assert!(c20.mean < e20.mean);
        let exact = keyframe_step_error(&clip, 1, Interp::Slerp).unwrap();
        assert!(exact.max < 1e-6);
    }

    proptest! {
        #[test]
        fn resample_60_120_60_round_trips(frames in 3usize..80, period in 5.0f64..60.0, cubic: bool) {
            let interp = if cubic { Interp::Cubic } else { Interp::Slerp };
            let clip = wavy_clip(4, frames, 60.0, period, 1.3);
            let up = resample(&clip, 120.0, interp).unwrap();
            prop_assert_eq!(up.frame_count(), 2 * frames - 1);
            let back = resample(&up, 60.0, interp).unwrap();
            prop_assert!(max_pose_difference(&clip, &back) < 1e-5);
            prop_assert!((back.frame_time() - clip.frame_time()).abs() < 1e-12);
        }

        #[test]
        fn resample_keeps_duration_within_a_frame(frames in 2usize..100, fps in 7.0f64..200.0) {
            let clip = wavy_clip(3, frames, 60.0, 17.0, 1.0);
            let out = resample(&clip, fps, Interp::Slerp).unwrap();
            prop_assert!(out.duration() <= clip.duration() + 1e-9);
            prop_assert!(out.duration() > clip.duration() - out.frame_time() - 1e-9);
        }
    }
}
