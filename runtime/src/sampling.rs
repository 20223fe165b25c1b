//! Sampling a clip at any time, into a caller's [`Pose`], without allocating.
//!
//! A time `t` (seconds) falls between two frames; the fraction between them
//! is `α`. Frame `i` sits at `t = i · frame_time`.
//!
//! ```text
//!   frames:   0       1       2   ...   i   t   i+1        n-1
//!             |-------|-------|---------|---*---|-----------|
//!                                        <α>
//!   slerp:   lerp(root_i, root_i+1, α), slerp(q_i, q_i+1, α) per joint
//!            (the slerp weights depend on α alone: computed once)
//!   cubic:   Catmull-Rom over frames i-1, i, i+1, i+2 (translations) and
//!            the same Hermite cubic on rotation vectors (rotations)
//! ```
//!
//! **Wrapping.** [`Wrap::Clamp`] holds the first frame before the start and
//! the last after the end. [`Wrap::Loop`] treats the clip as one cycle whose
//! last frame is the same pose as its first (the usual way a loopable clip is
//! cut), so the period is [`Clip::duration`] = `(n − 1) · frame_time` and
//! time `t` plays the pose at `t mod period`.
//!
//! **Root motion across a loop.** A walk cycle ends somewhere else than it
//! started. Snapping the root back at the seam would teleport the character,
//! so each completed cycle adds the clip's per-cycle root displacement
//!
//! ```text
//!   D = root(n−1) − root(0), with y = 0      (horizontal travel per cycle)
//!   root(t) = root(t mod period) + floor(t / period) · D
//! ```
//!
//! Only the horizontal translation accumulates: the height is periodic, and
//! a cycle that also turns (the root's yaw differs between the first and
//! last frames) is not re-oriented here. The state machine re-bases root
//! motion at each loop itself, so the main need is sampling within one
//! cycle; across the seam, neighbours for interpolation and cubic tangents
//! come from the other end of the clip, shifted by `±D`.

use crate::clip::Clip;
use crate::interp::{
    SlerpWeights, from_scaled_angle_axis, lerp, lerp_f64, nlerp, same_hemisphere, scaled_angle_axis,
};
use crate::pose::Pose;
use glam::{DVec3, Quat, Vec3};

/// How times outside the clip, and frames past its ends, are treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Wrap {
    /// Hold the first frame before the start and the last after the end.
    #[default]
    Clamp,
    /// Repeat: the last frame is the first frame of the next cycle, and the
    /// root advances by the per-cycle displacement each cycle.
    Loop,
}

/// How the poses between frames are made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interp {
    /// Linear on every channel: lerp translations, and lerp the quaternion
    /// components then normalise ([`nlerp`]). The cheapest.
    Linear,
    /// Lerp translations, [`slerp`](crate::interp::slerp) rotations: constant angular speed
    /// between frames, with a velocity kink at every frame.
    #[default]
    Slerp,
    /// Catmull-Rom translations and a Hermite cubic on rotation vectors
    /// (tangents from the neighbouring frames): velocity is continuous
    /// across frames.
    Cubic,
}

/// A frame of the clip as seen through a [`Wrap`]: which stored frame holds
/// its pose, and what to add to that frame's root position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameRef {
    /// Index of the stored frame.
    pub index: usize,
    /// Added to the stored root position (whole cycles of root travel).
    pub root_offset: DVec3,
}

/// The horizontal root travel over one cycle of a looping clip:
/// `D = hips(n−1) − hips(0)` with `y = 0`, the hips being the joint that
/// carries the travel ([`crate::Skeleton::hips`]).
#[must_use]
pub fn cycle_displacement(clip: &Clip) -> DVec3 {
    let n = clip.frame_count();
    if n < 2 {
        return DVec3::ZERO;
    }
    // The hips carry the travel: a static root above them (Bandai) does not.
    let at = |f: usize| crate::blend::motion_root::clip_world_transform(clip, f).0;
    let d = at(n - 1) - at(0);
    DVec3::new(d.x, 0.0, d.z)
}

/// Resolves a possibly out-of-range frame number. `Clamp` clamps it to
/// `0..n`; `Loop` wraps it into one cycle of `n − 1` frames and counts the
/// cycles crossed, so frame `n − 1` is frame 0 of the next cycle. `cycle` is
/// [`cycle_displacement`], passed in so that hot loops compute it once.
///
/// # Panics
/// If the clip has no frames.
#[must_use]
pub fn frame_ref(clip: &Clip, frame: isize, wrap: Wrap, cycle: DVec3) -> FrameRef {
    let n = clip.frame_count();
    assert!(n > 0, "clip has no frames");
    let last = n as isize - 1;
    if (0..last).contains(&frame) || (frame == last && wrap == Wrap::Clamp) {
        // The common case, without the integer divisions of wrapping.
        return FrameRef {
            index: frame as usize,
            root_offset: DVec3::ZERO,
        };
    }
    match wrap {
        Wrap::Loop if last > 0 => FrameRef {
            index: frame.rem_euclid(last) as usize,
            root_offset: cycle * frame.div_euclid(last) as f64,
        },
        _ => FrameRef {
            index: frame.clamp(0, last) as usize,
            root_offset: DVec3::ZERO,
        },
    }
}

/// Splits a time into a frame number and the fraction `α ∈ [0, 1)` towards
/// the next frame (see [`split_frame`]). Clamped clips stop at the ends
/// (`α = 0` there); looping clips keep counting frames past them.
#[must_use]
pub fn frame_position(clip: &Clip, time: f64, wrap: Wrap) -> (isize, f32) {
    let last = clip.frame_count().saturating_sub(1) as f64;
    let mut u = time / clip.frame_time();
    if !u.is_finite() {
        u = 0.0;
    }
    if wrap == Wrap::Clamp || last == 0.0 {
        u = u.clamp(0.0, last);
    }
    split_frame(u)
}

/// Splits a fractional frame number `u` into `(floor(u), u − floor(u))`.
/// A `u` within a millionth of a whole number snaps to it, so that
/// `t = i · frame_time` gives frame `i` exactly even though `i · dt / dt` is
/// not always `i` in floating point.
#[must_use]
pub fn split_frame(u: f64) -> (isize, f32) {
    let nearest = u.round();
    if (u - nearest).abs() < 1e-6 {
        return (nearest as isize, 0.0);
    }
    let base = u.floor();
    (base as isize, (u - base) as f32)
}

/// Samples `clip` at `time` seconds into `out`, without allocating.
///
/// At a frame's own time the result is that frame exactly, whatever the
/// interpolation. See the module docs for wrapping and root motion.
///
/// # Panics
/// If `out` has a different joint count from the clip, or the clip has no
/// frames.
pub fn sample(clip: &Clip, time: f64, interp: Interp, wrap: Wrap, out: &mut Pose) {
    let (frame, alpha) = frame_position(clip, time, wrap);
    sample_frame(clip, frame, alpha, interp, wrap, out);
}

/// Samples between frame `frame` and the next at fraction `alpha` (usually
/// in [0, 1)), without allocating. The building block of [`sample`], for
/// callers that step through frames themselves.
///
/// # Panics
/// As [`sample`].
pub fn sample_frame(
    clip: &Clip,
    frame: isize,
    alpha: f32,
    interp: Interp,
    wrap: Wrap,
    out: &mut Pose,
) {
    assert_eq!(
        out.len(),
        clip.joint_count(),
        "pose and clip differ in joints"
    );
    let cycle = if wrap == Wrap::Loop {
        cycle_displacement(clip)
    } else {
        DVec3::ZERO
    };
    let a = frame_ref(clip, frame, wrap, cycle);
    if alpha == 0.0 {
        clip.write_pose(a.index, out);
        out.root += a.root_offset;
        return;
    }
    let b = frame_ref(clip, frame + 1, wrap, cycle);
    match interp {
        Interp::Linear | Interp::Slerp => sample_linear(clip, a, b, alpha, interp, out),
        Interp::Cubic => {
            let p = frame_ref(clip, frame - 1, wrap, cycle);
            let q = frame_ref(clip, frame + 2, wrap, cycle);
            sample_cubic(clip, [p, a, b, q], alpha, out);
        }
    }
}

/// The root position of a resolved frame.
fn root_at(clip: &Clip, f: FrameRef) -> DVec3 {
    clip.root_position(f.index) + f.root_offset
}

/// Linear sampling between two resolved frames.
fn sample_linear(
    clip: &Clip,
    a: FrameRef,
    b: FrameRef,
    alpha: f32,
    interp: Interp,
    out: &mut Pose,
) {
    out.root = lerp_f64(root_at(clip, a), root_at(clip, b), f64::from(alpha));
    let (ra, rb) = (clip.rotations(a.index), clip.rotations(b.index));
    let pairs = out.rotations.iter_mut().zip(ra).zip(rb);
    if interp == Interp::Slerp {
        let weights = SlerpWeights::new(alpha);
        for ((o, &qa), &qb) in pairs {
            *o = weights.apply(qa, qb);
        }
    } else {
        for ((o, &qa), &qb) in pairs {
            *o = nlerp(qa, qb, alpha);
        }
    }
    match (clip.translations(a.index), clip.translations(b.index)) {
        (Some(ta), Some(tb)) => {
            for ((o, &pa), &pb) in out.translations.iter_mut().zip(ta).zip(tb) {
                *o = lerp(pa, pb, alpha);
            }
            out.translations[0] = Vec3::ZERO;
        }
        _ => copy_offsets(clip, out),
    }
}

/// Rest offsets into a pose's translations (for clips that animate none).
fn copy_offsets(clip: &Clip, out: &mut Pose) {
    out.translations.copy_from_slice(&clip.skeleton().offsets);
    out.translations[0] = Vec3::ZERO;
}

/// The cubic Hermite basis at `t`: weights of `(p1, m1, p2, m2)` in
/// `p(t) = h00·p1 + h10·m1 + h01·p2 + h11·m2`, where `p1, p2` are the
/// segment's ends and `m1, m2` their tangents (per segment).
#[must_use]
pub fn hermite_basis(t: f32) -> [f32; 4] {
    let t2 = t * t;
    let t3 = t2 * t;
    [
        2.0 * t3 - 3.0 * t2 + 1.0,
        t3 - 2.0 * t2 + t,
        -2.0 * t3 + 3.0 * t2,
        t3 - t2,
    ]
}

/// Catmull-Rom between `p1` and `p2`: the Hermite cubic with tangents
/// `m1 = (p2 − p0)/2` and `m2 = (p3 − p1)/2`.
#[must_use]
pub fn catmull_rom(p: [Vec3; 4], t: f32) -> Vec3 {
    let [h00, h10, h01, h11] = hermite_basis(t);
    let m1 = 0.5 * (p[2] - p[0]);
    let m2 = 0.5 * (p[3] - p[1]);
    h00 * p[1] + h10 * m1 + h01 * p[2] + h11 * m2
}

/// [`catmull_rom`] in f64, for world root positions.
#[must_use]
pub fn catmull_rom_f64(p: [DVec3; 4], t: f64) -> DVec3 {
    let t2 = t * t;
    let t3 = t2 * t;
    let m1 = 0.5 * (p[2] - p[0]);
    let m2 = 0.5 * (p[3] - p[1]);
    (2.0 * t3 - 3.0 * t2 + 1.0) * p[1]
        + (t3 - 2.0 * t2 + t) * m1
        + (-2.0 * t3 + 3.0 * t2) * p[2]
        + (t3 - t2) * m2
}

/// The rotation analogue of [`catmull_rom`], between `q1` and `q2`.
///
/// Works on rotation vectors relative to `q1` (left-multiplied, so in the
/// parent's frame): `d = log(q2·q1⁻¹)`, tangents `m1 = log(q2·q0⁻¹)/2` and
/// `m2 = log(q3·q1⁻¹)/2`, then
///
/// `q(t) = exp(h10·m1 + h01·d + h11·m2) · q1`.
///
/// The angular velocity at each end is that end's tangent, so it matches
/// the neighbouring segment's (to second order in the per-frame rotation,
/// exactly for rotations about a fixed axis) and the kink that piecewise
/// slerp leaves at every frame goes away.
#[must_use]
pub fn cubic_rotation(q: [Quat; 4], t: f32) -> Quat {
    let [_, h10, h01, h11] = hermite_basis(t);
    let inv1 = q[1].inverse();
    let d = scaled_angle_axis(q[2] * inv1);
    let m1 = 0.5 * scaled_angle_axis(q[2] * q[0].inverse());
    let m2 = 0.5 * scaled_angle_axis(q[3] * inv1);
    let r = from_scaled_angle_axis(h10 * m1 + h01 * d + h11 * m2) * q[1];
    same_hemisphere(q[1], r)
}

/// Cubic sampling over four resolved frames `[i−1, i, i+1, i+2]`.
fn sample_cubic(clip: &Clip, f: [FrameRef; 4], alpha: f32, out: &mut Pose) {
    out.root = catmull_rom_f64(f.map(|r| root_at(clip, r)), f64::from(alpha));
    let rot = f.map(|r| clip.rotations(r.index));
    for (j, o) in out.rotations.iter_mut().enumerate() {
        *o = cubic_rotation([rot[0][j], rot[1][j], rot[2][j], rot[3][j]], alpha);
    }
    let tr = f.map(|r| clip.translations(r.index));
    if let [Some(t0), Some(t1), Some(t2), Some(t3)] = tr {
        for (j, o) in out.translations.iter_mut().enumerate() {
            *o = catmull_rom([t0[j], t1[j], t2[j], t3[j]], alpha);
        }
        out.translations[0] = Vec3::ZERO;
    } else {
        copy_offsets(clip, out);
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::rotation::RotationOrder;
    use crate::skeleton::{ChannelLayout, Skeleton};
    use proptest::prelude::*;
    use std::sync::Arc;

    /// A chain skeleton of `joints` joints, 0.1 apart along +Y.
    pub(crate) fn chain(joints: usize) -> Arc<Skeleton> {
        Arc::new(Skeleton {
            names: (0..joints).map(|j| format!("j{j}")).collect(),
            parents: (0..joints).map(|j| j.checked_sub(1)).collect(),
            offsets: (0..joints)
                .map(|j| if j == 0 { Vec3::ZERO } else { Vec3::Y * 0.1 })
                .collect(),
            end_sites: Vec::new(),
            channels: (0..joints)
                .map(|j| ChannelLayout::standard(j == 0, RotationOrder::XYZ))
                .collect(),
        })
    }

    /// A smooth synthetic clip: root walking along +Z at `speed`, joints
    /// swinging about tilted axes with different phases. Frame `n − 1` is the
    /// same pose as frame 0 when `frames − 1` covers whole periods.
    pub(crate) fn wavy_clip(
        joints: usize,
        frames: usize,
        fps: f64,
        period_frames: f64,
        speed: f64,
    ) -> Clip {
        let dt = 1.0 / fps;
        let mut roots = Vec::new();
        let mut rots = Vec::new();
        for f in 0..frames {
            let phase = std::f64::consts::TAU * f as f64 / period_frames;
            roots.push(DVec3::new(
                0.05 * phase.sin(),
                0.9 + 0.02 * (2.0 * phase).cos(),
                speed * f as f64 * dt,
            ));
            for j in 0..joints {
                let axis = Vec3::new(1.0, 0.3 * j as f32, -0.2).normalize();
                let angle = 0.6 * (phase + j as f64 * 0.7).sin() as f32;
                rots.push(Quat::from_axis_angle(axis, angle));
            }
        }
        Clip::new(chain(joints), dt, roots, rots, None).unwrap()
    }

    #[test]
    fn frame_time_returns_frame_exactly_for_every_interp() {
        let clip = wavy_clip(6, 50, 60.0, 49.0, 1.2);
        let mut out = Pose::identity(6);
        for wrap in [Wrap::Clamp, Wrap::Loop] {
            for interp in [Interp::Linear, Interp::Slerp, Interp::Cubic] {
                for f in 0..49 {
                    sample(&clip, f as f64 * clip.frame_time(), interp, wrap, &mut out);
                    assert_eq!(out, clip.pose(f), "{wrap:?} {interp:?} frame {f}");
                }
            }
        }
    }

    #[test]
    fn clamp_holds_the_ends() {
        let clip = wavy_clip(3, 10, 30.0, 9.0, 1.0);
        let mut out = Pose::identity(3);
        sample(&clip, -5.0, Interp::Slerp, Wrap::Clamp, &mut out);
        assert_eq!(out, clip.pose(0));
        sample(&clip, 99.0, Interp::Cubic, Wrap::Clamp, &mut out);
        assert_eq!(out, clip.pose(9));
    }

    #[test]
    fn loop_adds_one_cycle_of_root_travel() {
        let clip = wavy_clip(3, 61, 60.0, 60.0, 1.2);
        let mut out = Pose::identity(3);
        let d = cycle_displacement(&clip);
        assert!((d.z - 1.2).abs() < 1e-9 && d.y == 0.0);
        let t = 0.3;
        sample(&clip, t, Interp::Slerp, Wrap::Loop, &mut out);
        let first = out.clone();
        sample(
            &clip,
            t + 2.0 * clip.duration(),
            Interp::Slerp,
            Wrap::Loop,
            &mut out,
        );
        assert!((out.root - (first.root + 2.0 * d)).length() < 1e-9);
        assert_eq!(out.rotations, first.rotations);
    }

    /// Largest change in any joint's rotation or the root between samples
    /// `eps` apart, straddling time `t`.
    fn step_size(clip: &Clip, t: f64, eps: f64, interp: Interp, wrap: Wrap) -> f64 {
        let mut a = Pose::identity(clip.joint_count());
        let mut b = a.clone();
        sample(clip, t - eps, interp, wrap, &mut a);
        sample(clip, t + eps, interp, wrap, &mut b);
        let rot = a
            .rotations
            .iter()
            .zip(&b.rotations)
            .map(|(x, y)| f64::from(scaled_angle_axis(*y * x.inverse()).length()))
            .fold(0.0, f64::max);
        rot.max((b.root - a.root).length())
    }

    #[test]
    fn loop_seam_has_no_jump() {
        let clip = wavy_clip(5, 91, 60.0, 90.0, 1.2);
        let seam = clip.duration();
        let eps = 1e-4;
        for interp in [Interp::Slerp, Interp::Cubic] {
            let at_seam = step_size(&clip, seam, eps, interp, Wrap::Loop);
            let elsewhere = step_size(
                &clip,
                seam * 0.5 + 0.3 * clip.frame_time(),
                eps,
                interp,
                Wrap::Loop,
            );
            assert!(
                at_seam < 3.0 * elsewhere + 1e-6,
                "{interp:?}: seam {at_seam} vs {elsewhere}"
            );
        }
    }

    /// Angular velocity of joint `j` just before and after frame time `t`.
    fn angular_velocity_jump(clip: &Clip, t: f64, interp: Interp, j: usize) -> f32 {
        let h = 1e-2 * clip.frame_time();
        let mut p = [-h, 0.0, h].map(|_| Pose::identity(clip.joint_count()));
        for (out, dt) in p.iter_mut().zip([-h, 0.0, h]) {
            sample(clip, t + dt, interp, Wrap::Clamp, out);
        }
        let before = scaled_angle_axis(p[1].rotations[j] * p[0].rotations[j].inverse()) / h as f32;
        let after = scaled_angle_axis(p[2].rotations[j] * p[1].rotations[j].inverse()) / h as f32;
        (after - before).length()
    }

    #[test]
    fn cubic_velocity_is_continuous_where_slerp_kinks() {
        // Coarse frames make slerp's kink big.
        let clip = wavy_clip(4, 13, 10.0, 12.0, 1.0);
        let (mut kinks, mut smooth) = (0.0, 0.0);
        for f in 2..10 {
            let t = f as f64 * clip.frame_time();
            for j in 0..4 {
                kinks += angular_velocity_jump(&clip, t, Interp::Slerp, j);
                smooth += angular_velocity_jump(&clip, t, Interp::Cubic, j);
            }
        }
        assert!(smooth < 0.1 * kinks, "cubic {smooth} vs slerp {kinks}");
    }

    proptest! {
        #[test]
        fn sampling_at_frame_time_is_exact(f in 0usize..40, fps in 20.0f64..130.0, interp_i in 0usize..3) {
            let interp = [Interp::Linear, Interp::Slerp, Interp::Cubic][interp_i];
            let clip = wavy_clip(4, 40, fps, 17.0, 1.0);
            let mut out = Pose::identity(4);
            sample(&clip, f as f64 * clip.frame_time(), interp, Wrap::Clamp, &mut out);
            prop_assert_eq!(out, clip.pose(f));
        }

        #[test]
        fn samples_stay_between_neighbours(t in 0.0f64..1.0) {
            let clip = wavy_clip(3, 31, 30.0, 30.0, 1.0);
            let mut out = Pose::identity(3);
            sample(&clip, t, Interp::Slerp, Wrap::Clamp, &mut out);
            let (f, _) = frame_position(&clip, t, Wrap::Clamp);
            let f = f as usize;
            let next = (f + 1).min(30);
            let lo = clip.root_position(f).z.min(clip.root_position(next).z);
            let hi = clip.root_position(f).z.max(clip.root_position(next).z);
            prop_assert!(out.root.z >= lo - 1e-12 && out.root.z <= hi + 1e-12);
        }
    }
}
