//! Inertialization: switch to the destination at once, then decay the offset
//! between where the source was and where the destination is.
//!
//! ```text
//!   offset o(t)                 output = destination ⊕ o(t)
//!   o₀ ──╮
//!        ╰──╮                   o(0)  = source − destination  (no jump)
//!           ╰───╮               o'(0) = their velocity difference
//!               ╰──────── 0     o(T)  = 0: the output is the destination
//!   0           t           T
//! ```
//!
//! Two decay forms, chosen separately for the root and the joints:
//!
//! * [`InertialForm::Spring`]: a critically damped spring (Holden,
//!   "Spring-It-On"), `o(t) = e^{−yt} (o₀ + (v₀ + y o₀) t)`, `y = 2 ln2 / h`
//!   for a halflife `h`. It matches position and velocity; its acceleration at
//!   the switch is `−2y v₀ − y² o₀`, not the source's. It never reaches
//!   zero by itself, so after 2 halflives its offset, velocity and
//!   acceleration are handed to a quintic that ends exactly at 4 halflives
//!   (short clips such as the games105 run end before 8).
//! * [`InertialForm::Quintic`]: Bollo's quintic (GDC 2018), the polynomial
//!   with `o(0) = o₀`, `o'(0) = v₀`, `o''(0) = a₀` and zero value, velocity and
//!   acceleration at `T`. Matching `a₀` makes the acceleration continuous. It
//!   runs per component; with `clamp_overshoot` each component's velocity is
//!   clamped so that it never crosses zero (Bollo's rule), which drops the
//!   part of the velocity change that moves away from zero.
//!
//! Rotation offsets are `o = q_src q_dst⁻¹`, decayed as rotation vectors
//! (log map, hemisphere fixed). Their rate is the exact one,
//! `ẋ = J⁻¹(x) (ω_src − R(o) ω_dst)`, so angular velocity stays continuous
//! for large offsets too. Each tick the joints' offsets are turned back into
//! rotations four joints at a time, by series with no trigonometric call
//! ([`super::rotation_math::offset_rotations`]). The root's position and
//! orientation offsets live in
//! the destination character's own frame (its yaw), so they turn with it.
//!
//! The root channel is the motion root's world transform
//! ([`Inertializer::with_motion_root`], see [`super::motion_root`]): on a rig
//! that moves its hips under a static ROOT, the hips' travel is decayed as
//! one offset, and the joints above the hips ride along rigidly, in the
//! destination's relation to the hips.

use super::decay::{Decay, SPRING_SPAN};
use super::motion_root::{RootMotion, place_root, world_transform};
use super::rotation_math::{offset_rotations, rotation_vector_rate};
use super::{BlendError, MotionState};
use crate::interp::{
    from_scaled_angle_axis as from_rotation_vector, scaled_angle_axis as rotation_vector,
};
use crate::pose::Pose;
use crate::root_frame::RootFrame;
use crate::skeleton::Skeleton;
use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

/// How an offset decays to zero.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum InertialForm {
    /// A critically damped spring with this halflife in seconds.
    Spring {
        /// The spring's halflife `h` in seconds, in Holden's convention
        /// (damping `y = 2 ln2 / h`): an offset released at rest is about
        /// 0.6 of itself after one halflife (`e^{−2 ln2} (1 + 2 ln2)`), a
        /// quarter after two, and exactly zero after four.
        halflife: f32,
    },
    /// Bollo's quintic over this duration in seconds.
    Quintic {
        /// Seconds until the offset is exactly zero.
        duration: f32,
        /// Whether to clamp the initial velocity so that no component
        /// overshoots zero (Bollo's rule).
        clamp_overshoot: bool,
    },
}

impl InertialForm {
    /// Seconds until this form's offset is exactly zero.
    #[must_use]
    pub fn duration(&self) -> f32 {
        match *self {
            InertialForm::Spring { halflife } => SPRING_SPAN * halflife,
            InertialForm::Quintic { duration, .. } => duration,
        }
    }

    fn validate(&self) -> Result<(), BlendError> {
        let value = match *self {
            InertialForm::Spring { halflife } => halflife,
            InertialForm::Quintic { duration, .. } => duration,
        };
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(BlendError::Parameter(format!(
                "inertialization time must be positive, found {value}"
            )))
        }
    }
}

/// The decay forms for the root (position and orientation) and for the other
/// joints (rotations and animated translations).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InertializeConfig {
    /// The form for the root.
    pub root: InertialForm,
    /// The form for every other joint.
    pub joints: InertialForm,
}

impl Default for InertializeConfig {
    /// The best forms measured: a spring with a 0.15 s halflife for the root
    /// and a 0.2 s unclamped quintic for the joints. Over games105 walk → run
    /// and idle → walk and Edinburgh walk → run (two windows), each searched
    /// with the feature and the rotation metric, it is the one pair of forms
    /// out of 36 tried (springs 0.08–0.15 s, quintics 0.2–0.3 s, clamped or
    /// not, for root and joints) whose seam stays within 10% of the source
    /// clips' own roughness in all eight (worst 1.04×), with the second
    /// lowest foot skating in the window (5.3 cm/s mean). The clamped quintic
    /// was the worst form for the root (2.35× the sources' roughness at
    /// worst) since the clamp drops the velocity change that points away
    /// from zero; as the joint form it was worse still (2.8×).
    fn default() -> Self {
        InertializeConfig {
            root: InertialForm::Spring { halflife: 0.15 },
            joints: InertialForm::Quintic {
                duration: 0.2,
                clamp_overshoot: false,
            },
        }
    }
}

impl InertializeConfig {
    /// Both forms set to one spring halflife.
    #[must_use]
    pub fn spring(halflife: f32) -> InertializeConfig {
        let form = InertialForm::Spring { halflife };
        InertializeConfig {
            root: form,
            joints: form,
        }
    }

    /// Both forms set to one quintic duration.
    #[must_use]
    pub fn quintic(duration: f32, clamp_overshoot: bool) -> InertializeConfig {
        let form = InertialForm::Quintic {
            duration,
            clamp_overshoot,
        };
        InertializeConfig {
            root: form,
            joints: form,
        }
    }

    /// Seconds until every offset is zero.
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.root.duration().max(self.joints.duration())
    }
}

/// The yaw of a root orientation, as the character's frame sees it.
fn yaw_rotation(root: Quat) -> Quat {
    Quat::from_rotation_y(RootFrame::from_hips(glam::DVec3::ZERO, root, Vec3::Z).yaw)
}

/// Decays the offset between a source and a destination pose to zero.
///
/// ```
/// # use clipgraph_runtime::blend::{Inertializer, InertializeConfig, MotionState};
/// # use clipgraph_runtime::Pose;
/// let joints = 3;
/// let mut inert = Inertializer::new(joints, InertializeConfig::default()).unwrap();
/// let (src, dst) = (MotionState::new(joints), MotionState::new(joints));
/// inert.start(&src, &dst);
/// let mut out = Pose::identity(joints);
/// while inert.update(1.0 / 60.0, &dst.pose, &mut out) {}
/// assert_eq!(out, dst.pose); // ends exactly on the destination
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Inertializer {
    config: InertializeConfig,
    /// The motion root ([`Skeleton::hips`]): 0, or a child of the root.
    hips: usize,
    elapsed: f32,
    root_position: Decay,
    root_rotation: Decay,
    rotations: Vec<Decay>,
    translations: Vec<Decay>,
}

impl Inertializer {
    /// An idle inertializer for poses of `joints` joints. Allocates its
    /// per-joint state once; `start` and `update` never allocate.
    pub fn new(joints: usize, config: InertializeConfig) -> Result<Inertializer, BlendError> {
        config.root.validate()?;
        config.joints.validate()?;
        Ok(Inertializer {
            config,
            hips: 0,
            elapsed: f32::INFINITY,
            root_position: Decay::None,
            root_rotation: Decay::None,
            rotations: vec![Decay::None; joints],
            translations: vec![Decay::None; joints],
        })
    }

    /// Takes the skeleton's hips ([`Skeleton::hips`]) as the root channel
    /// instead of the root joint. A rig whose hips are its root is unchanged.
    #[must_use]
    pub fn with_motion_root(mut self, skeleton: &Skeleton) -> Inertializer {
        self.hips = skeleton.hips();
        self
    }

    /// Sets the decay forms for the next [`Inertializer::start`], keeping
    /// the buffers (allocation-free).
    pub fn set_config(&mut self, config: InertializeConfig) -> Result<(), BlendError> {
        config.root.validate()?;
        config.joints.validate()?;
        self.config = config;
        Ok(())
    }

    /// The decay forms.
    #[must_use]
    pub fn config(&self) -> &InertializeConfig {
        &self.config
    }

    /// Seconds from the switch until the output is exactly the destination.
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.config.duration()
    }

    /// Whether an offset is still being decayed.
    #[must_use]
    pub fn is_active(&self) -> bool {
        self.elapsed < self.duration()
    }

    /// Begins a transition: records the offsets from `dst` (the destination
    /// at the switch, already aligned) to `src` (where the character is) and
    /// their rates. The output at the switch is `src.pose` exactly, except
    /// for the joints above a motion root that is not the root joint, which
    /// take the destination's place relative to the hips.
    ///
    /// # Panics
    /// If the states' joint counts differ from the inertializer's.
    pub fn start(&mut self, src: &MotionState, dst: &MotionState) {
        let n = self.rotations.len();
        assert!(
            src.pose.len() == n && dst.pose.len() == n,
            "inertializer and motion states differ in joints"
        );
        self.elapsed = 0.0;
        self.start_root(
            &RootMotion::of(src, self.hips),
            &RootMotion::of(dst, self.hips),
        );
        self.rotations[self.hips] = Decay::None;
        self.translations[self.hips] = Decay::None;
        for j in (1..n).filter(|&j| j != self.hips) {
            let (x0, v0, a0) = rotation_offset(
                src.pose.rotations[j],
                src.velocity.angular[j],
                src.acceleration.angular[j],
                dst.pose.rotations[j],
                dst.velocity.angular[j],
                dst.acceleration.angular[j],
            );
            self.rotations[j] = Decay::new(self.config.joints, x0, v0, a0);
            self.translations[j] = Decay::new(
                self.config.joints,
                src.pose.translations[j] - dst.pose.translations[j],
                src.velocity.translations[j] - dst.velocity.translations[j],
                src.acceleration.translations[j] - dst.acceleration.translations[j],
            );
        }
    }

    /// The root's offsets, moved into the destination's yaw frame `Y`:
    /// `x = Y⁻¹ r`, `ẋ = Y⁻¹ ṙ − ω × x`,
    /// `ẍ = Y⁻¹ r̈ − ω × Y⁻¹ ṙ − α × x − ω × ẋ`, with `ω`, `α` the
    /// destination's turning rate and its rate about up.
    fn start_root(&mut self, src: &RootMotion, dst: &RootMotion) {
        let yaw_inv = yaw_rotation(dst.rotation).inverse();
        let omega = Vec3::Y * dst.angular.y;
        let alpha = Vec3::Y * dst.angular_acceleration.y;
        let to_frame = |r: Vec3, rd: Vec3, rdd: Vec3| {
            let x = yaw_inv * r;
            let rd_local = yaw_inv * rd;
            let v = rd_local - omega.cross(x);
            let a = yaw_inv * rdd - omega.cross(rd_local) - alpha.cross(x) - omega.cross(v);
            (x, v, a)
        };
        let (x, v, a) = to_frame(
            (src.position - dst.position).as_vec3(),
            src.velocity - dst.velocity,
            src.acceleration - dst.acceleration,
        );
        self.root_position = Decay::new(self.config.root, x, v, a);
        let (r, rd, rdd) = rotation_offset(
            src.rotation,
            src.angular,
            src.angular_acceleration,
            dst.rotation,
            dst.angular,
            dst.angular_acceleration,
        );
        let (x, v, a) = to_frame(r, rd, rdd);
        self.root_rotation = Decay::new(self.config.root, x, v, a);
    }

    /// Advances one step of `dt` seconds and writes the destination pose
    /// plus the remaining offset into `out`. Returns whether the transition
    /// is still running; once it returns `false`, `out` equals `dst`.
    /// Allocation-free.
    ///
    /// # Panics
    /// If the poses' joint counts differ from the inertializer's.
    pub fn update(&mut self, dt: f32, dst: &Pose, out: &mut Pose) -> bool {
        self.elapsed += dt;
        self.write(dst, out)
    }

    /// Writes the destination plus the offset at the current time, without
    /// advancing. Returns whether the transition is still running.
    pub fn write(&self, dst: &Pose, out: &mut Pose) -> bool {
        let n = self.rotations.len();
        assert!(
            dst.len() == n && out.len() == n,
            "inertializer and poses differ in joints"
        );
        if !self.is_active() {
            out.copy_from(dst);
            return false;
        }
        // Every rotation but the root's and the hips' is written below.
        out.root = dst.root;
        out.translations.copy_from_slice(&dst.translations);
        out.rotations[0] = dst.rotations[0];
        out.rotations[self.hips] = dst.rotations[self.hips];
        let t = self.elapsed;
        let (position, rotation) = world_transform(dst, self.hips);
        let yaw = yaw_rotation(rotation);
        // Products of unit quaternions: no renormalising (each tick starts
        // afresh from `dst`, so rounding cannot build up).
        place_root(
            out,
            self.hips,
            position + (yaw * self.root_position.at(t)).as_dvec3(),
            from_rotation_vector(yaw * self.root_rotation.at(t)) * rotation,
        );
        // The joints share one damping: one `exp` for all of them. Their
        // offsets are turned into rotations four at a time.
        let mut cache = (f32::NAN, 0.0);
        let mut batch = OffsetBatch::default();
        for j in (1..n).filter(|&j| j != self.hips) {
            batch.push(j, self.rotations[j].at_cached(t, &mut cache), dst, out);
            if !matches!(self.translations[j], Decay::None) {
                out.translations[j] =
                    dst.translations[j] + self.translations[j].at_cached(t, &mut cache);
            }
        }
        batch.apply(dst, out);
        out.translations[0] = dst.translations[0];
        true
    }
}

/// Joints' rotation offsets gathered four at a time, so that they are
/// applied together ([`offset_rotations`]): `out = exp(offset) · dst`.
#[derive(Default)]
struct OffsetBatch {
    joints: [usize; 4],
    offsets: [Vec3; 4],
    len: usize,
}

impl OffsetBatch {
    /// Adds joint `j`'s offset; a full batch is applied at once.
    #[inline]
    fn push(&mut self, j: usize, offset: Vec3, dst: &Pose, out: &mut Pose) {
        self.joints[self.len] = j;
        self.offsets[self.len] = offset;
        self.len += 1;
        if self.len == 4 {
            self.apply(dst, out);
        }
    }

    /// Applies the joints gathered and empties the batch. A batch that is
    /// not full is padded with its last joint under no offset, whose
    /// result is not kept, so that every joint takes the same arithmetic.
    fn apply(&mut self, dst: &Pose, out: &mut Pose) {
        let Some(&last) = self.joints[..self.len].last() else {
            return;
        };
        self.joints[self.len..].fill(last);
        self.offsets[self.len..].fill(Vec3::ZERO);
        let targets = self.joints.map(|j| dst.rotations[j]);
        let rotations = offset_rotations(&self.offsets, &targets);
        for (&j, r) in self.joints.iter().zip(rotations).take(self.len) {
            out.rotations[j] = r;
        }
        self.len = 0;
    }
}

/// The rotation offset `o = q_s q_d⁻¹` as a rotation vector `x`, with its
/// exact rate `ẋ = J⁻¹(x) ω_o`, `ω_o = ω_s − R(o) ω_d`, and its acceleration
/// `ẍ ≈ J⁻¹(x) α_o`, `α_o = α_s − R(o) α_d − ω_o × R(o) ω_d` (the Jacobian's
/// own rate is left out).
fn rotation_offset(
    qs: Quat,
    ws: Vec3,
    as_: Vec3,
    qd: Quat,
    wd: Vec3,
    ad: Vec3,
) -> (Vec3, Vec3, Vec3) {
    let o = qs * qd.inverse();
    let x = rotation_vector(o);
    let wd_rot = o * wd;
    let wo = ws - wd_rot;
    let ao = as_ - o * ad - wo.cross(wd_rot);
    (x, rotation_vector_rate(x, wo), rotation_vector_rate(x, ao))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blend::{BlendKind, blend_clips};
    use crate::fk::{ModelPose, local_to_model};
    use crate::synthetic::walk;

    fn forms() -> Vec<InertializeConfig> {
        vec![
            InertializeConfig::spring(0.1),
            InertializeConfig::quintic(0.3, false),
            InertializeConfig::quintic(0.3, true),
            InertializeConfig::default(),
        ]
    }

    #[test]
    fn no_jump_at_switch_and_ends_on_destination() {
        let a = walk(120, 1.2, 0.2, 0.0, 0.5);
        let b = walk(150, 2.6, -1.9, 1.7, 0.9);
        let (i, j) = (60, 30);
        for config in forms() {
            let cat = blend_clips(&a, i, &b, j, &BlendKind::Inertialize(config)).unwrap();
            let out = &cat.clip;
            // The switch frame is A's frame exactly.
            assert_eq!(out.pose(i), a.pose(i));
            let skel = a.skeleton();
            let (mut m0, mut m1) = (ModelPose::new(5), ModelPose::new(5));
            local_to_model(skel, &out.pose(i), &mut m0);
            local_to_model(skel, &a.pose(i), &mut m1);
            for k in 0..5 {
                assert!((m0.world_position(k) - m1.world_position(k)).length() < 1e-6);
            }
            // After the transition the output is aligned B, exactly.
            let aligned = crate::alignment::align_clip(&b, &cat.alignment);
            let end = cat.transition[1] + 1;
            assert!(end < out.frame_count());
            for f in end..out.frame_count() {
                assert_eq!(out.pose(f), aligned.pose(j + f - i), "{config:?} frame {f}");
            }
            // While it runs, the output differs from B.
            assert_ne!(out.pose(i + 1), aligned.pose(j + 1));
        }
    }

    #[test]
    fn angular_velocity_is_continuous_for_large_offsets() {
        // Source spins fast about X with a large offset from the destination.
        // A tiny step, so that the offset's own acceleration does not show.
        let joints = 5;
        let dt = 1e-4;
        let mut src = MotionState::new(joints);
        let mut dst = MotionState::new(joints);
        src.pose.rotations[1] = Quat::from_rotation_x(1.5) * Quat::from_rotation_z(1.0);
        src.velocity.angular[1] = Vec3::new(3.0, -1.0, 2.0);
        dst.velocity.angular[1] = Vec3::new(-1.0, 2.5, 0.5);
        for config in forms().into_iter().filter(|c| {
            !matches!(
                c.joints,
                InertialForm::Quintic {
                    clamp_overshoot: true,
                    ..
                }
            )
        }) {
            let mut inert = Inertializer::new(joints, config).unwrap();
            inert.start(&src, &dst);
            // Step the destination along its own angular velocity.
            let mut dst_pose = dst.pose.clone();
            dst_pose.rotations[1] =
                from_rotation_vector(dst.velocity.angular[1] * dt) * dst.pose.rotations[1];
            let mut out = Pose::identity(joints);
            inert.update(dt, &dst_pose, &mut out);
            let omega = rotation_vector(out.rotations[1] * src.pose.rotations[1].inverse()) / dt;
            let err = (omega - src.velocity.angular[1]).length();
            assert!(
                err < 0.05,
                "{config:?}: {omega} vs {}",
                src.velocity.angular[1]
            );
        }
    }

    #[test]
    fn rejects_bad_times() {
        assert!(Inertializer::new(3, InertializeConfig::spring(0.0)).is_err());
        assert!(Inertializer::new(3, InertializeConfig::quintic(f32::NAN, false)).is_err());
    }
}
