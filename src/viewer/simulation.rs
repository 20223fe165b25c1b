//! The fixed-step simulation the viewer shows: N characters driven by the
//! same input, with the last two steps kept so drawing can interpolate.
//!
//! ```text
//!  tick k−1 ──── tick k        draw at  k−1 + α,  α ∈ [0, 1)
//!    previous     current      pose = lerp(previous, current, α)
//! ```

use super::input::{Bindings, InputFrame};
use super::scene::{CharacterPose, Scene};
use super::walker::{Walker, walker_skeleton};
use crate::fk::{ModelPose, local_to_model};
use crate::pose::Pose;
use crate::skeleton::Skeleton;
use glam::{DVec3, Vec3};
use std::collections::VecDeque;

/// Ticks between two trail points.
const TRAIL_EVERY: u64 = 4;
/// Trail points kept per character.
const TRAIL_LENGTH: usize = 150;
/// Spacing of the characters' starting positions, metres.
const SPACING: f64 = 1.5;

/// One simulated character.
#[derive(Debug, Clone)]
struct Character {
    walker: Walker,
    previous: ModelPose,
    current: ModelPose,
    trail: VecDeque<DVec3>,
}

/// What the overlay reports about the first character.
#[derive(Debug, Clone, PartialEq)]
pub struct Status {
    /// The current state's name.
    pub state: String,
    /// Ground speed, m/s.
    pub speed: f32,
}

/// N characters stepped together at a fixed rate.
#[derive(Debug, Clone)]
pub struct Simulation {
    skeleton: Skeleton,
    bindings: Bindings,
    characters: Vec<Character>,
    pose: Pose,
    tick: u64,
    dt: f32,
}

impl Simulation {
    /// `count` characters on a square grid around the origin, stepping at
    /// `tick_rate` Hz.
    #[must_use]
    pub fn new(count: usize, tick_rate: f64, bindings: Bindings) -> Simulation {
        let skeleton = walker_skeleton();
        let run = bindings.action("run").unwrap_or(usize::MAX);
        let side = (count as f64).sqrt().ceil().max(1.0) as usize;
        let mut pose = Pose::identity(skeleton.len());
        let characters = (0..count.max(1))
            .map(|i| {
                let (col, row) = ((i % side) as f64, (i / side) as f64);
                let centre = (side as f64 - 1.0) * 0.5;
                let walker = Walker::new((col - centre) * SPACING, (row - centre) * SPACING, run);
                walker.write_pose(&skeleton, &mut pose);
                let mut current = ModelPose::new(skeleton.len());
                local_to_model(&skeleton, &pose, &mut current);
                Character {
                    walker,
                    previous: current.clone(),
                    current,
                    trail: VecDeque::with_capacity(TRAIL_LENGTH),
                }
            })
            .collect();
        Simulation {
            skeleton,
            bindings,
            characters,
            pose,
            tick: 0,
            dt: (1.0 / tick_rate) as f32,
        }
    }

    /// The number of ticks run so far.
    #[must_use]
    pub fn tick_count(&self) -> u64 {
        self.tick
    }

    /// The number of characters.
    #[must_use]
    pub fn character_count(&self) -> usize {
        self.characters.len()
    }

    /// The fixed step, seconds.
    #[must_use]
    pub fn dt(&self) -> f32 {
        self.dt
    }

    /// The bindings in use.
    #[must_use]
    pub fn bindings(&self) -> &Bindings {
        &self.bindings
    }

    /// Replaces the bindings (after a hot reload).
    pub fn set_bindings(&mut self, bindings: Bindings) {
        let run = bindings.action("run").unwrap_or(usize::MAX);
        for c in &mut self.characters {
            c.walker.set_run_action(run);
        }
        self.bindings = bindings;
    }

    /// Advances every character by one step with the same input.
    pub fn step(&mut self, input: &InputFrame) {
        for c in &mut self.characters {
            c.walker.tick(input, self.dt);
            c.walker.write_pose(&self.skeleton, &mut self.pose);
            std::mem::swap(&mut c.previous, &mut c.current);
            local_to_model(&self.skeleton, &self.pose, &mut c.current);
            if self.tick.is_multiple_of(TRAIL_EVERY) {
                if c.trail.len() == TRAIL_LENGTH {
                    c.trail.pop_front();
                }
                c.trail
                    .push_back(DVec3::new(c.current.root.x, 0.0, c.current.root.z));
            }
        }
        self.tick += 1;
    }

    /// The first character's root, interpolated, for the camera to follow.
    #[must_use]
    pub fn focus(&self, alpha: f32) -> DVec3 {
        let c = &self.characters[0];
        c.previous.root.lerp(c.current.root, f64::from(alpha))
    }

    /// The overlay's view of the first character.
    #[must_use]
    pub fn status(&self) -> Status {
        let w = &self.characters[0].walker;
        Status {
            state: w.activity().to_string(),
            speed: w.speed(),
        }
    }

    /// Writes every character into `scene.characters`, interpolated `alpha`
    /// of the way from the previous step to the current one, relative to
    /// `scene.origin`. Reuses the scene's buffers.
    pub fn write_scene(&self, alpha: f32, scratch: &mut ModelPose, scene: &mut Scene) {
        scene
            .characters
            .resize_with(self.characters.len(), CharacterPose::default);
        for (c, out) in self.characters.iter().zip(&mut scene.characters) {
            lerp_model(&c.previous, &c.current, alpha, scratch);
            out.set_pose(&self.skeleton, scratch, scene.origin);
            out.trail.clear();
            out.trail
                .extend(c.trail.iter().map(|p| (*p - scene.origin).as_vec3()));
            out.trail.push(Vec3::new(
                (scratch.root.x - scene.origin.x) as f32,
                0.0,
                (scratch.root.z - scene.origin.z) as f32,
            ));
            out.bone_radius = 0.045;
            out.color = [0.86, 0.55, 0.30];
        }
    }

    /// A model pose buffer sized for this simulation's skeleton.
    #[must_use]
    pub fn model_buffer(&self) -> ModelPose {
        ModelPose::new(self.skeleton.len())
    }
}

/// Interpolates two model poses: roots and positions linearly, rotations by
/// normalised lerp (`nlerp`, enough between adjacent steps).
pub fn lerp_model(a: &ModelPose, b: &ModelPose, t: f32, out: &mut ModelPose) {
    out.root = a.root.lerp(b.root, f64::from(t));
    for ((o, p), q) in out.positions.iter_mut().zip(&a.positions).zip(&b.positions) {
        *o = p.lerp(*q, t);
    }
    for ((o, p), q) in out.rotations.iter_mut().zip(&a.rotations).zip(&b.rotations) {
        *o = p.lerp(*q, t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    #[test]
    fn characters_start_apart_and_move_together() {
        let mut sim = Simulation::new(4, 60.0, Bindings::default());
        let mut scene = Scene::default();
        let mut scratch = sim.model_buffer();
        sim.write_scene(1.0, &mut scratch, &mut scene);
        let start: Vec<Vec3> = scene.characters.iter().map(|c| c.points[0]).collect();
        assert_eq!(start.len(), 4);
        for i in 0..4 {
            for j in i + 1..4 {
                assert!(start[i].distance(start[j]) > 1.0);
            }
        }
        let input = InputFrame {
            stick: Vec2::Y,
            buttons: 0,
        };
        for _ in 0..60 {
            sim.step(&input);
        }
        sim.write_scene(1.0, &mut scratch, &mut scene);
        for (c, s) in scene.characters.iter().zip(&start) {
            assert!(c.points[0].z - s.z > 0.5, "each walked along +Z");
        }
    }

    #[test]
    fn interpolation_lies_between_the_last_two_steps() {
        let mut sim = Simulation::new(1, 60.0, Bindings::default());
        let input = InputFrame {
            stick: Vec2::X,
            buttons: 0,
        };
        for _ in 0..30 {
            sim.step(&input);
        }
        let (a, b, mid) = (sim.focus(0.0), sim.focus(1.0), sim.focus(0.5));
        assert!(b.x > a.x);
        assert!((mid.x - (a.x + b.x) * 0.5).abs() < 1e-9);
    }

    #[test]
    fn same_inputs_give_the_same_scene() {
        let run = |n| {
            let mut sim = Simulation::new(2, 60.0, Bindings::default());
            for k in 0..n {
                let stick = Vec2::from_angle(k as f32 * 0.05);
                sim.step(&InputFrame {
                    stick,
                    buttons: (k / 50) as u32 & 1,
                });
            }
            let mut scene = Scene::default();
            let mut scratch = sim.model_buffer();
            sim.write_scene(0.3, &mut scratch, &mut scene);
            scene
        };
        assert_eq!(run(200), run(200));
    }
}
