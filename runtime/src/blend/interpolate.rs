//! The course's method: insert N frames between pose `A[i]` and pose `B[j]`.
//!
//! ```text
//!  A[i]  x₁   x₂ ... x_N  B[j]      joints: slerp(A[i], B[j], s), s = k/(N+1),
//!   o----o----o-- ... -o----o               with a Hermite velocity correction
//!   v_A                     v_B     root:   follows v(s) = lerp(v_A, v_B, S(s)),
//!                                           integrated step by step
//! ```
//!
//! The course lerps the root in a straight line and slerps the joints at a
//! constant rate, so speeds jump at both ends. Here the floor position
//! follows the two clips' velocities blended over the in-betweens (the
//! course's "velocity buffer" bonus), the height follows a cubic Hermite from
//! A's height and vertical speed to B's, and B is shifted along the floor to
//! continue from where the root arrived
//! ([`Interpolation::destination_shift`]). The joints keep the slerp but
//! start at A's angular velocity and end at B's: over the span `T = (N+1)·dt`,
//! with the slerp's own rate `ω̄ = log(q_B q_A⁻¹) / T`,
//!
//! `q(s) = exp(h₁₀(s)·T·(ω_A − ω̄) + h₁₁(s)·T·(ω_B − ω̄)) · slerp(q_A, q_B, s)`,
//!
//! `h₁₀ = s³ − 2s² + s`, `h₁₁ = s³ − s²` (the Hermite tangent bases, zero at
//! both ends). Animated translations get the same Hermite form.
//!
//! With a motion root below the root joint
//! ([`Interpolation::with_motion_root`]) the hips' world transform takes the
//! root's place in all of this, and the root joint is placed back above the
//! hips in each in-between.

use super::motion_root::{RootMotion, place_root};
use super::rotation_math::smootherstep;
use super::{BlendError, MotionState};
use crate::interp::{from_scaled_angle_axis, scaled_angle_axis, slerp};
use crate::pose::Pose;
use crate::skeleton::Skeleton;
use glam::{DVec3, Vec3};

/// N in-between frames from a source pose to a destination pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Interpolation {
    src: Pose,
    dst: Pose,
    src_velocity: Vec3,
    dst_velocity: Vec3,
    /// Per joint: `T·(ω_A − ω̄)` and `T·(ω_B − ω̄)` (rotation vectors), then
    /// the same for translations.
    rotation_tangents: Vec<[Vec3; 2]>,
    translation_tangents: Vec<[Vec3; 2]>,
    frames: usize,
    done: usize,
    dt: f32,
    root: DVec3,
    /// The motion root ([`Skeleton::hips`]): 0, or a child of the root.
    /// `src` and `dst` hold its world transform in their root channel.
    hips: usize,
}

impl Interpolation {
    /// An idle interpolation for poses of `joints` joints; allocates its two
    /// pose buffers once.
    #[must_use]
    pub fn new(joints: usize) -> Interpolation {
        Interpolation {
            src: Pose::identity(joints),
            dst: Pose::identity(joints),
            src_velocity: Vec3::ZERO,
            dst_velocity: Vec3::ZERO,
            rotation_tangents: vec![[Vec3::ZERO; 2]; joints],
            translation_tangents: vec![[Vec3::ZERO; 2]; joints],
            frames: 0,
            done: 0,
            dt: 0.0,
            root: DVec3::ZERO,
            hips: 0,
        }
    }

    /// Interpolates the skeleton's hips ([`Skeleton::hips`]) as the root
    /// channel instead of the root joint. A rig whose hips are its root is
    /// unchanged.
    #[must_use]
    pub fn with_motion_root(mut self, skeleton: &Skeleton) -> Interpolation {
        self.hips = skeleton.hips();
        self
    }

    /// Begins `frames` in-betweens, one per step of `dt` seconds, from `src`
    /// (where the character is) to `dst` (the destination, aligned). The
    /// destination does not play meanwhile. Allocation-free.
    pub fn start(
        &mut self,
        src: &MotionState,
        dst: &MotionState,
        frames: usize,
        dt: f32,
    ) -> Result<(), BlendError> {
        if frames == 0 || !(dt.is_finite() && dt > 0.0) {
            return Err(BlendError::Parameter(format!(
                "interpolation needs frames > 0 and dt > 0, found {frames} and {dt}"
            )));
        }
        let (src_root, dst_root) = (
            RootMotion::of(src, self.hips),
            RootMotion::of(dst, self.hips),
        );
        self.src.copy_from(&src.pose);
        self.dst.copy_from(&dst.pose);
        (self.src.root, self.src.rotations[0]) = (src_root.position, src_root.rotation);
        (self.dst.root, self.dst.rotations[0]) = (dst_root.position, dst_root.rotation);
        self.src_velocity = src_root.velocity;
        self.dst_velocity = dst_root.velocity;
        self.frames = frames;
        self.done = 0;
        self.dt = dt;
        self.root = self.src.root;
        let span = dt * (frames + 1) as f32;
        for j in 0..self.src.len() {
            let mean = scaled_angle_axis(self.dst.rotations[j] * self.src.rotations[j].inverse());
            let (wa, wb) = match j {
                0 => (src_root.angular, dst_root.angular),
                _ => (src.velocity.angular[j], dst.velocity.angular[j]),
            };
            self.rotation_tangents[j] = [span * wa - mean, span * wb - mean];
            let mean = dst.pose.translations[j] - src.pose.translations[j];
            self.translation_tangents[j] = [
                span * src.velocity.translations[j] - mean,
                span * dst.velocity.translations[j] - mean,
            ];
        }
        Ok(())
    }

    /// Whether in-betweens remain.
    #[must_use]
    pub fn is_active(&self) -> bool {
        self.done < self.frames
    }

    /// The blend parameter of in-between `k` (1-based): `k / (N + 1)`.
    fn param(&self, k: usize) -> f32 {
        k as f32 / (self.frames + 1) as f32
    }

    /// The floor velocity at blend parameter `s`.
    fn floor_velocity(&self, s: f32) -> DVec3 {
        let v = self.src_velocity.lerp(self.dst_velocity, smootherstep(s));
        DVec3::new(f64::from(v.x), 0.0, f64::from(v.z))
    }

    /// Writes the next in-between. Returns whether one was written; after
    /// the last, the caller resumes the destination shifted by
    /// [`Interpolation::destination_shift`]. Allocation-free.
    pub fn update(&mut self, out: &mut Pose) -> bool {
        if !self.is_active() {
            return false;
        }
        self.done += 1;
        let k = self.done;
        let s = self.param(k);
        let mid = 0.5 * (self.param(k - 1) + s);
        self.root += self.floor_velocity(mid) * f64::from(self.dt);
        out.root = self.root;
        out.root.y = self.height(s);
        let (h10, h11) = (s * (s - 1.0) * (s - 1.0), s * s * (s - 1.0));
        for j in 0..out.len() {
            let [ta, tb] = self.rotation_tangents[j];
            let correction = from_scaled_angle_axis(h10 * ta + h11 * tb);
            let along = slerp(self.src.rotations[j], self.dst.rotations[j], s);
            out.rotations[j] = (correction * along).normalize();
            let [ta, tb] = self.translation_tangents[j];
            out.translations[j] =
                self.src.translations[j].lerp(self.dst.translations[j], s) + h10 * ta + h11 * tb;
        }
        if self.hips != 0 {
            let (position, rotation) = (out.root, out.rotations[0]);
            place_root(out, self.hips, position, rotation);
        }
        true
    }

    /// The root height at parameter `s`: the cubic Hermite from A's height
    /// and vertical speed to B's over `(N + 1)·dt` seconds.
    fn height(&self, s: f32) -> f64 {
        let span = f64::from(self.dt) * (self.frames + 1) as f64;
        let s = f64::from(s);
        let (h00, h10) = (
            2.0 * s.powi(3) - 3.0 * s * s + 1.0,
            s.powi(3) - 2.0 * s * s + s,
        );
        let (h01, h11) = (-2.0 * s.powi(3) + 3.0 * s * s, s.powi(3) - s * s);
        h00 * self.src.root.y
            + h10 * span * f64::from(self.src_velocity.y)
            + h01 * self.dst.root.y
            + h11 * span * f64::from(self.dst_velocity.y)
    }

    /// The floor shift to add to the destination (after its alignment) so
    /// that it continues from where the in-betweens left the root: the root
    /// travels one more step after the last in-between to land on `B[j]`.
    #[must_use]
    pub fn destination_shift(&self) -> DVec3 {
        let mut root = self.src.root;
        for k in 1..=self.frames + 1 {
            let mid = 0.5 * (self.param(k - 1) + self.param(k));
            root += self.floor_velocity(mid) * f64::from(self.dt);
        }
        let shift = root - self.dst.root;
        DVec3::new(shift.x, 0.0, shift.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blend::MotionState;
    use crate::interp::scaled_angle_axis;
    use crate::synthetic::walk;

    #[test]
    fn in_betweens_leave_at_the_source_rates_and_arrive_at_the_destination_rates() {
        let a = walk(60, 1.2, 0.0, 0.0, 0.5);
        let b = walk(60, 2.4, 0.0, 1.3, 0.8);
        let (src, dst) = (
            MotionState::from_clip(&a, 30),
            MotionState::from_clip(&b, 20),
        );
        let dt = a.frame_time() as f32;
        let frames = 8;
        let mut interp = Interpolation::new(a.joint_count());
        interp.start(&src, &dst, frames, dt).unwrap();
        let mut poses = vec![src.pose.clone()];
        let mut out = Pose::identity(a.joint_count());
        while interp.update(&mut out) {
            poses.push(out.clone());
        }
        assert_eq!(poses.len(), frames + 1);
        let mut arrival = dst.pose.clone();
        arrival.root += interp.destination_shift();
        poses.push(arrival);
        // Leaving and arriving, the joints turn closer to the clips' own
        // angular velocities than a plain slerp (constant rate) does.
        let n = poses.len();
        let plain = |k: usize| {
            let s = k as f32 / (frames + 1) as f32;
            crate::interp::slerp(src.pose.rotations[1], dst.pose.rotations[1], s)
        };
        let rate = |q1: glam::Quat, q0: glam::Quat| scaled_angle_axis(q1 * q0.inverse()) / dt;
        let ours_leave =
            (rate(poses[1].rotations[1], poses[0].rotations[1]) - src.velocity.angular[1]).length();
        let plain_leave = (rate(plain(1), plain(0)) - src.velocity.angular[1]).length();
        assert!(
            ours_leave < 0.6 * plain_leave,
            "{ours_leave} vs {plain_leave}"
        );
        let ours_arrive = (rate(poses[n - 1].rotations[1], poses[n - 2].rotations[1])
            - dst.velocity.angular[1])
            .length();
        let plain_arrive =
            (rate(plain(frames + 1), plain(frames)) - dst.velocity.angular[1]).length();
        assert!(
            ours_arrive < 0.6 * plain_arrive,
            "{ours_arrive} vs {plain_arrive}"
        );
        // The root leaves at the source's speed and arrives at the destination's.
        let v = (poses[1].root - poses[0].root).as_vec3() / dt;
        assert!((v.z - src.velocity.root.z).abs() < 0.05, "{v}");
        let v = (poses[n - 1].root - poses[n - 2].root).as_vec3() / dt;
        assert!((v.z - dst.velocity.root.z).abs() < 0.05, "{v}");
        assert!(interp.start(&src, &dst, 0, dt).is_err());
    }
}
