//! The course's method: insert N frames between pose A[i] and pose B[j].
//!
//! ```text
//!  A[i]  x₁   x₂ ... x_N  B[j]      joints: slerp(A[i], B[j], k/(N+1))
//!   o----o----o-- ... -o----o       root:   follows v(s) = lerp(v_A, v_B, S(s)),
//!   v_A                     v_B             integrated step by step
//! ```
//!
//! The course lerps the root in a straight line, so its speed jumps at both
//! ends. Here the floor position follows the two clips' velocities blended
//! over the in-betweens (the course's "velocity buffer" bonus), the height
//! follows a cubic Hermite from A's height and vertical speed to B's, and B
//! is shifted along the floor to continue from where the root arrived
//! ([`Interpolation::destination_shift`]).

use super::rotation_math::smootherstep;
use super::{BlendError, MotionState, copy_pose};
use crate::interp::slerp;
use crate::pose::Pose;
use glam::{DVec3, Vec3};

/// N in-between frames from a source pose to a destination pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Interpolation {
    src: Pose,
    dst: Pose,
    src_velocity: Vec3,
    dst_velocity: Vec3,
    frames: usize,
    done: usize,
    dt: f32,
    root: DVec3,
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
            frames: 0,
            done: 0,
            dt: 0.0,
            root: DVec3::ZERO,
        }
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
        copy_pose(&src.pose, &mut self.src);
        copy_pose(&dst.pose, &mut self.dst);
        self.src_velocity = src.velocity.root;
        self.dst_velocity = dst.velocity.root;
        self.frames = frames;
        self.done = 0;
        self.dt = dt;
        self.root = src.pose.root;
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
        for ((o, qa), qb) in out
            .rotations
            .iter_mut()
            .zip(&self.src.rotations)
            .zip(&self.dst.rotations)
        {
            *o = slerp(*qa, *qb, s);
        }
        for ((o, ta), tb) in out
            .translations
            .iter_mut()
            .zip(&self.src.translations)
            .zip(&self.dst.translations)
        {
            *o = ta.lerp(*tb, s);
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
    /// travels one more step after the last in-between to land on B[j].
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
