//! The blends that switch to the target at once and then settle the output
//! onto it over time: inertialization (the target plus a decaying offset)
//! and dead blending (an extrapolated source crossfaded into the target).
//! Both need only the source's motion at the switch, so a transition that
//! interrupts another can start from whatever is on screen.

use crate::blend::{DeadBlend, Inertializer, MotionState, copy_pose};
use crate::pose::Pose;
use crate::root_frame::RootFrame;

/// A settling blend, advanced one tick at a time without allocating.
#[derive(Debug, Clone)]
pub enum Settle {
    /// Target plus a decaying offset.
    Inertial(Inertializer),
    /// Extrapolated source crossfaded into the target.
    Dead(DeadBlend),
}

impl Settle {
    /// Begins from the source's motion at the switch (and the target's, which
    /// inertialization needs), and writes the output at the switch: the
    /// source's pose exactly.
    pub fn start(&mut self, src: &MotionState, dst: &MotionState, out: &mut Pose) {
        match self {
            Settle::Inertial(inert) => {
                inert.start(src, dst);
                inert.write(&dst.pose, out);
            }
            Settle::Dead(dead) => {
                dead.start(src);
                copy_pose(&src.pose, out);
            }
        }
    }

    /// Moves the blend rigidly over the floor by `by`. An inertializer's
    /// offsets live in the destination's own yaw frame, so it needs nothing;
    /// a dead blend's extrapolated source is in world space and moves.
    pub fn move_rigidly(&mut self, by: &RootFrame) {
        if let Settle::Dead(dead) = self {
            dead.move_rigidly(by);
        }
    }

    /// Advances one step of `dt` seconds with the target's pose `dst` and
    /// writes the output. Returns whether the blend still runs; once `false`,
    /// `out` equals `dst`.
    pub fn update(&mut self, dt: f32, dst: &Pose, out: &mut Pose) -> bool {
        match self {
            Settle::Inertial(inert) => inert.update(dt, dst, out),
            Settle::Dead(dead) => dead.update(dt, dst, out),
        }
    }
}
