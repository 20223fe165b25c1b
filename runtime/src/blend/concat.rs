//! Offline blends over clips: the course's concatenation
//! `A[..i] + transition + B[j..]`, with B aligned under A first.
//!
//! Every blend here drives the same per-step type a controller uses, one
//! frame at a time, so the offline output is what a controller would show.

use super::crossfade::Crossfade;
use super::dead_blend::DeadBlend;
use super::inertialize::Inertializer;
use super::interpolate::Interpolation;
use super::motion_root::clip_world_transform;
use super::{BlendError, BlendKind, MotionState};
use crate::alignment::{RootAlignment, align_clip, alignment_between};
use crate::clip::Clip;
use crate::pose::Pose;

/// The result of concatenating two clips through a blend.
#[derive(Debug, Clone, PartialEq)]
pub struct Concatenation {
    /// `A[..i] + transition + B[j..]`, at A's frame rate.
    pub clip: Clip,
    /// The first and last output frames that differ from both plain clips.
    pub transition: [usize; 2],
    /// The alignment applied to B (before any interpolation shift).
    pub alignment: RootAlignment,
}

/// Concatenates A up to frame `i` with B from frame `j` through a blend.
///
/// B must animate the same joints in the same order (remap it by name first)
/// at the same frame rate (resample it first). B is aligned so that its root
/// frame at `j` coincides with A's at `i`; output frame `i` stands where A's
/// frame `i` stood. Every blend takes the skeleton's hips
/// ([`crate::Skeleton::hips`]) as its root channel, so a rig that moves its
/// hips under a static ROOT blends the hips' travel as one motion.
///
/// * `Cut`: `A[..i] + B[j..]`, transition `[i, i]`.
/// * `Interpolate { frames: N }`: `A[..=i] + N in-betweens + B[j..]` (B shifted
///   to follow the root), transition `[i + 1, i + N]`.
/// * `Crossfade`: frames `i + k` blend `A[i + k]` and `B[j + k]` (a clip that
///   runs out continues at its last velocity), transition `[i, i + K]`.
/// * `Inertialize`: frames `i + k` are `B[j + k]` plus the decaying offset;
///   transition `[i, i + K]`, K the last frame with a nonzero offset.
/// * `DeadBlend`: frames `i + k` blend A extrapolated from frame `i` with
///   `B[j + k]`; transition `[i, i + K]`.
pub fn blend_clips(
    a: &Clip,
    i: usize,
    b: &Clip,
    j: usize,
    kind: &BlendKind,
) -> Result<Concatenation, BlendError> {
    check_inputs(a, i, b, j)?;
    let alignment = alignment_between(a, i, b, j);
    let b = align_clip(b, &alignment);
    let n = a.joint_count();
    let skeleton = a.skeleton();
    let dt = a.frame_time() as f32;
    let mut poses: Vec<Pose> = (0..i).map(|f| a.pose(f)).collect();
    let transition = match *kind {
        BlendKind::Cut => {
            poses.extend((j..b.frame_count()).map(|f| b.pose(f)));
            [i, i]
        }
        BlendKind::Interpolate { frames } => {
            let mut interp = Interpolation::new(n).with_motion_root(skeleton);
            interp.start(
                &MotionState::from_clip(a, i),
                &MotionState::from_clip(&b, j),
                frames,
                dt,
            )?;
            poses.push(a.pose(i));
            let mut out = Pose::identity(n);
            while interp.update(&mut out) {
                poses.push(out.clone());
            }
            let shift = interp.destination_shift();
            poses.extend((j..b.frame_count()).map(|f| {
                let mut p = b.pose(f);
                p.root += shift;
                p
            }));
            [i + 1, i + frames]
        }
        BlendKind::Crossfade { duration } => {
            let mut fade = Crossfade::new(duration)?.with_motion_root(skeleton);
            fade.start();
            poses.push(a.pose(i));
            let (mut pa, mut pb, mut out) =
                (Pose::identity(n), Pose::identity(n), Pose::identity(n));
            let mut k = 0;
            loop {
                k += 1;
                extended_pose(a, i + k, &mut pa);
                extended_pose(&b, j + k, &mut pb);
                let active = fade.update(dt, &pa, &pb, &mut out);
                poses.push(out.clone());
                if !active {
                    break;
                }
            }
            poses.extend((j + k + 1..b.frame_count()).map(|f| b.pose(f)));
            [i, i + k]
        }
        BlendKind::Inertialize(config) => {
            let mut inert = Inertializer::new(n, config)?.with_motion_root(skeleton);
            inert.start(
                &MotionState::from_clip(a, i),
                &MotionState::from_clip(&b, j),
            );
            poses.push(a.pose(i));
            let (mut pb, mut out) = (Pose::identity(n), Pose::identity(n));
            let mut last = i;
            for f in j + 1..b.frame_count() {
                b.write_pose(f, &mut pb);
                if inert.update(dt, &pb, &mut out) {
                    last = i + (f - j);
                }
                poses.push(out.clone());
            }
            [i, last]
        }
        BlendKind::DeadBlend { duration, halflife } => {
            let mut dead = DeadBlend::new(n, duration, halflife)?.with_motion_root(skeleton);
            dead.start(&MotionState::from_clip(a, i));
            poses.push(a.pose(i));
            let (mut pb, mut out) = (Pose::identity(n), Pose::identity(n));
            let mut last = i;
            for f in j + 1..b.frame_count() {
                b.write_pose(f, &mut pb);
                if dead.update(dt, &pb, &mut out) {
                    last = i + (f - j);
                }
                poses.push(out.clone());
            }
            [i, last]
        }
    };
    let clip = Clip::from_poses(a.skeleton().clone(), a.frame_time(), &poses)?;
    Ok(Concatenation {
        clip,
        transition,
        alignment,
    })
}

/// Rejects clips that cannot be joined as they are.
fn check_inputs(a: &Clip, i: usize, b: &Clip, j: usize) -> Result<(), BlendError> {
    if a.joint_count() != b.joint_count() {
        return Err(BlendError::Joints(a.joint_count(), b.joint_count()));
    }
    if (a.frame_time() - b.frame_time()).abs() > 1e-6 * a.frame_time() {
        return Err(BlendError::FrameTime(a.frame_time(), b.frame_time()));
    }
    for (frame, clip) in [(i, a), (j, b)] {
        if frame >= clip.frame_count() {
            return Err(BlendError::Frame {
                frame,
                frames: clip.frame_count(),
            });
        }
    }
    Ok(())
}

/// A clip's pose at a frame, continuing past the last frame by holding the
/// last pose and moving it on at the last frame's velocity of the hips
/// ([`crate::Skeleton::hips`]).
pub fn extended_pose(clip: &Clip, frame: usize, out: &mut Pose) {
    let last = clip.frame_count() - 1;
    clip.write_pose(frame.min(last), out);
    if frame > last && last > 0 {
        let v = clip_world_transform(clip, last).0 - clip_world_transform(clip, last - 1).0;
        out.root += v * (frame - last) as f64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blend::InertializeConfig;
    use crate::fk::clip_world_positions as world_positions;
    use crate::rotation::{Axis, RotationOrder};
    use crate::skeleton::{ChannelLayout, Skeleton};
    use crate::synthetic::walk;
    use glam::{DVec3, Quat, Vec3};
    use std::sync::Arc;

    /// The same motion on a rig with a static ROOT at the origin and the
    /// walk's root joint, renamed `Hips`, moving below it.
    fn on_static_root(clip: &Clip) -> Clip {
        let inner = clip.skeleton();
        let order = RotationOrder([Axis::Z, Axis::X, Axis::Y]);
        let mut names = vec!["joint_Root".to_string(), "Hips".to_string()];
        names.extend(inner.names[1..].iter().cloned());
        let mut parents = vec![None, Some(0)];
        parents.extend(inner.parents[1..].iter().map(|p| p.map(|p| p + 1)));
        let mut offsets = vec![Vec3::ZERO];
        offsets.extend(inner.offsets.iter().copied());
        let skeleton = Arc::new(Skeleton {
            names,
            parents,
            offsets,
            end_sites: vec![],
            channels: (0..=inner.len())
                .map(|j| ChannelLayout::standard(j <= 1, order))
                .collect(),
        });
        let (mut rotations, mut translations) = (Vec::new(), Vec::new());
        for f in 0..clip.frame_count() {
            rotations.push(Quat::IDENTITY);
            rotations.extend_from_slice(clip.rotations(f));
            translations.extend([Vec3::ZERO, clip.root_position(f).as_vec3()]);
            translations.extend_from_slice(&inner.offsets[1..]);
        }
        let roots = vec![DVec3::ZERO; clip.frame_count()];
        Clip::new(
            skeleton,
            clip.frame_time(),
            roots,
            rotations,
            Some(translations),
        )
        .unwrap()
    }

    #[test]
    fn a_static_root_above_the_hips_changes_nothing_the_hips_do() {
        let (a, b) = (walk(90, 1.3, 0.2, 0.0, 0.5), walk(90, 1.1, -2.0, 1.4, 0.6));
        let (sa, sb) = (on_static_root(&a), on_static_root(&b));
        assert_eq!(sa.skeleton().hips(), 1);
        let n = a.joint_count();
        for kind in [
            BlendKind::Cut,
            BlendKind::Interpolate { frames: 6 },
            BlendKind::Crossfade { duration: 0.3 },
            BlendKind::Inertialize(InertializeConfig::default()),
            BlendKind::DeadBlend {
                duration: 0.3,
                halflife: 0.1,
            },
        ] {
            let plain = blend_clips(&a, 60, &b, 20, &kind).unwrap();
            let rooted = blend_clips(&sa, 60, &sb, 20, &kind).unwrap();
            assert_eq!(plain.transition, rooted.transition);
            let (p, q) = (world_positions(&plain.clip), world_positions(&rooted.clip));
            for f in 0..plain.clip.frame_count() {
                for j in 0..n {
                    let d = (p[f * n + j] - q[f * (n + 1) + j + 1]).length();
                    assert!(d < 1e-4, "{kind:?} frame {f} joint {j}: {d} m apart");
                }
            }
        }
    }
}
