//! The blends that switch to the target at once and then settle the output
//! onto it over time: inertialization (the target plus a decaying offset)
//! and dead blending (an extrapolated source crossfaded into the target).
//! Both need only the source's motion at the switch, so a transition that
//! interrupts another can start from whatever is on screen.
//!
//! A controller holds one [`Settler`]: one inertializer and one dead blend,
//! allocated once for its skeleton and set to each transition's times when
//! it starts, so that a crowd's memory does not grow with the number of
//! transitions in its graph.

use crate::blend::{DeadBlend, InertializeConfig, Inertializer, MotionState};
use crate::machine::definition::BlendSpec;
use crate::pose::Pose;
use crate::root_frame::RootFrame;
use crate::skeleton::Skeleton;

/// Which of the two blends is running.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Running {
    Nothing,
    Inertial,
    Dead,
}

/// A controller's settling blend, advanced one tick at a time without
/// allocating.
#[derive(Debug, Clone)]
pub struct Settler {
    inertializer: Inertializer,
    dead: DeadBlend,
    running: Running,
}

impl Settler {
    /// An idle settler for a skeleton's poses; its motion root is the
    /// skeleton's hips. Allocates its per-joint state once.
    #[must_use]
    pub fn new(skeleton: &Skeleton) -> Settler {
        let n = skeleton.len();
        Settler {
            inertializer: Inertializer::new(n, InertializeConfig::default())
                .expect("the default times are positive")
                .with_motion_root(skeleton),
            dead: DeadBlend::new(n, 0.2, 0.1)
                .expect("the placeholder times are positive")
                .with_motion_root(skeleton),
            running: Running::Nothing,
        }
    }

    /// Whether a blend is running.
    #[must_use]
    pub fn is_active(&self) -> bool {
        self.running != Running::Nothing
    }

    /// Stops the blend in flight (a cut).
    pub fn stop(&mut self) {
        self.running = Running::Nothing;
    }

    /// Begins `blend` from the source's motion at the switch (and the
    /// target's, which inertialization needs), and writes the output at the
    /// switch: the source's pose exactly. Whatever ran before is replaced.
    /// A cut or a crossfade does not settle: it stops the settler and writes
    /// the destination.
    ///
    /// # Panics
    /// If the blend's times are not positive (the loader rejects those).
    pub fn start(
        &mut self,
        blend: BlendSpec,
        src: &MotionState,
        dst: &MotionState,
        out: &mut Pose,
    ) {
        match blend {
            BlendSpec::Inertialize(config) => {
                self.inertializer
                    .set_config(config)
                    .expect("validated at load");
                self.inertializer.start(src, dst);
                self.inertializer.write(&dst.pose, out);
                self.running = Running::Inertial;
            }
            BlendSpec::Dead { duration, halflife } => {
                self.dead
                    .set_times(duration, halflife)
                    .expect("validated at load");
                self.dead.start(src);
                out.copy_from(&src.pose);
                self.running = Running::Dead;
            }
            BlendSpec::Cut | BlendSpec::Crossfade { .. } => {
                self.running = Running::Nothing;
                out.copy_from(&dst.pose);
            }
        }
    }

    /// Advances one step of `dt` seconds with the target's pose `dst` and
    /// writes the output: `dst` itself when nothing runs. Returns whether
    /// the blend still runs; once `false`, `out` equals `dst`.
    pub fn update(&mut self, dt: f32, dst: &Pose, out: &mut Pose) -> bool {
        let running = match self.running {
            Running::Nothing => {
                out.copy_from(dst);
                false
            }
            Running::Inertial => self.inertializer.update(dt, dst, out),
            Running::Dead => self.dead.update(dt, dst, out),
        };
        if !running {
            self.running = Running::Nothing;
        }
        running
    }

    /// Moves the blend rigidly over the floor by `by`. An inertializer's
    /// offsets live in the destination's own yaw frame, so it needs nothing;
    /// a dead blend's extrapolated source is in world space and moves.
    pub fn move_rigidly(&mut self, by: &RootFrame) {
        if self.running == Running::Dead {
            self.dead.move_rigidly(by);
        }
    }
}
