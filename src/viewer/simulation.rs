//! The fixed-step simulation the viewer shows: N controllers on the same
//! input, drawn side by side, with the last two steps kept so that drawing
//! can interpolate between them.
//!
//! ```text
//!  tick k−1 ──── tick k        draw at  k−1 + α,  α ∈ [0, 1)
//!    previous     current      pose = lerp(previous, current, α)
//! ```
//!
//! Every controller runs the same definition from the same start, so they
//! move alike; each is drawn shifted by its own offset on a square grid.

use super::scene::{CharacterPose, Scene};
use crate::fk::{ModelPose, local_to_model};
use crate::machine::{
    Bindings, BlendPlayback, Controller, Definition, InputFrame, LoadErrors, MatchSearch,
    OverlayPlayer, TransitionInFlight,
};
use crate::root_frame::RootFrame;
use glam::{DVec3, Vec2, Vec3};
use std::collections::VecDeque;
use std::path::Path;
use std::sync::Arc;

/// Ticks between two trail points.
const TRAIL_EVERY: u64 = 4;
/// Trail points kept per character.
const TRAIL_LENGTH: usize = 150;
/// Spacing of the characters on the grid, metres.
const SPACING: f64 = 1.5;
/// Bone radius as a fraction of the skeleton's standing height.
const BONE_RADIUS: f32 = 0.026;
/// Linear RGB of the bones.
const BONE_COLOR: [f32; 3] = [0.86, 0.55, 0.30];
/// Notifies the overlay keeps, newest last.
pub const RECENT_NOTIFIES: usize = 6;

/// One simulated character.
#[derive(Debug)]
struct Character {
    controller: Controller,
    offset: DVec3,
    previous: ModelPose,
    current: ModelPose,
    trail: VecDeque<DVec3>,
}

/// What the overlay reports about the first character.
#[derive(Debug, Clone, Copy)]
pub struct Status<'a> {
    /// The current state's name.
    pub state: &'a str,
    /// Ground speed over the last tick, m/s.
    pub speed: f32,
    /// The transition whose blend is on screen.
    pub transition: Option<TransitionInFlight<'a>>,
    /// The definition, for state and parameter names.
    pub definition: &'a Definition,
    /// Every parameter's value, by index into the definition's.
    pub parameters: &'a [f32],
    /// In a blend-space state: its position and the clips' weights.
    pub blend: Option<BlendPlayback>,
    /// The animation layers, bottom first, with the weights shown.
    pub layers: &'a [OverlayPlayer],
    /// The last few notifies, oldest first: `tick name (clip frame)`.
    pub notifies: &'a VecDeque<String>,
    /// In a matching state: the trajectories it steers by.
    pub trajectories: Option<Trajectories>,
}

/// Ticks ahead at which the overlay draws a matching state's trajectories.
pub const TRAJECTORY_TICKS: [u32; 6] = [10, 20, 30, 40, 50, 60];

/// A matching state's two trajectories, [`TRAJECTORY_TICKS`] ahead, on the
/// floor in the character's frame (metres; `x` to its left, `y` ahead):
/// where the stick's simulation goes (the desired path the search asks
/// for) and where the clip playing would take the root (the matched path),
/// with the last search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trajectories {
    /// The simulated root's future positions.
    pub desired: [Vec2; 6],
    /// The playing clip's own future root positions.
    pub matched: [Vec2; 6],
    /// The last search of the matching state, if it has run one.
    pub last_search: Option<MatchSearch>,
}

impl Trajectories {
    /// The trajectories of a controller in a matching state, or `None`.
    #[must_use]
    pub fn of(controller: &Controller, last_search: Option<MatchSearch>) -> Option<Trajectories> {
        let (sim, goal, halflives) = controller.matched_trajectory()?;
        let frame = controller.root_frame();
        let dt = controller.definition().dt() as f32;
        let points = sim.predict(&goal, &halflives, &TRAJECTORY_TICKS, dt);
        let on_floor = |p: DVec3| {
            let local = frame.inverse().move_point(p);
            Vec2::new(local.x as f32, local.z as f32)
        };
        Some(Trajectories {
            desired: points.map(|p| on_floor(p.position)),
            matched: clip_path(controller),
            last_search,
        })
    }
}

/// Where the clip playing takes the root, [`TRAJECTORY_TICKS`] on from its
/// frame, by its own root motion (across its loop), in its root frame.
fn clip_path(controller: &Controller) -> [Vec2; 6] {
    let data = &controller.definition().clips()[controller.playing_clip()];
    let steps = data.deltas.len();
    let mut at = RootFrame::IDENTITY;
    let mut frame = controller.clip_time().floor() as usize;
    let mut ticks = 0;
    TRAJECTORY_TICKS.map(|until| {
        while ticks < until && steps > 0 {
            if frame >= steps {
                if !data.looping {
                    break;
                }
                frame = 0;
            }
            at = at.compose(&data.deltas[frame]);
            frame += 1;
            ticks += 1;
        }
        Vec2::new(at.origin.x as f32, at.origin.z as f32)
    })
}

/// N controllers stepped together at the definition's tick rate.
#[derive(Debug)]
pub struct Simulation {
    characters: Vec<Character>,
    bone_radius: f32,
    tick: u64,
    /// The first character's last notifies, kept across the ticks that
    /// clear its event log.
    recent: VecDeque<String>,
    /// The first character's last motion-matching search.
    last_search: Option<MatchSearch>,
}

impl Simulation {
    /// Loads a states file or a baked one and starts `count` controllers on
    /// it.
    pub fn load(path: &Path, count: usize) -> Result<Simulation, LoadErrors> {
        Ok(Simulation::new(Arc::new(Definition::open(path)?), count))
    }

    /// `count` controllers (at least one) on a definition, laid out on a square grid.
    #[must_use]
    pub fn new(definition: Arc<Definition>, count: usize) -> Simulation {
        let count = count.max(1);
        let side = (count as f64).sqrt().ceil() as usize;
        let centre = (side as f64 - 1.0) * 0.5;
        let joints = definition.skeleton().len();
        let characters = (0..count)
            .map(|i| {
                let (col, row) = ((i % side) as f64, (i / side) as f64);
                let controller = Controller::new(Arc::clone(&definition));
                let offset = DVec3::new((col - centre) * SPACING, 0.0, (row - centre) * SPACING);
                let mut current = ModelPose::new(joints);
                pose_of(&controller, offset, &mut current);
                Character {
                    controller,
                    offset,
                    previous: current.clone(),
                    current,
                    trail: VecDeque::with_capacity(TRAIL_LENGTH),
                }
            })
            .collect();
        Simulation {
            bone_radius: BONE_RADIUS * standing_height(&definition),
            characters,
            tick: 0,
            recent: VecDeque::with_capacity(RECENT_NOTIFIES),
            last_search: None,
        }
    }

    /// Loads the states file (or baked file) again and swaps it into every
    /// controller. On error the controllers keep running the old definition.
    pub fn reload(&mut self, path: &Path) -> Result<(), LoadErrors> {
        let definition = Arc::new(Definition::open(path)?);
        for c in &mut self.characters {
            c.controller.swap_definition(Arc::clone(&definition));
        }
        Ok(())
    }

    /// The definition being run.
    #[must_use]
    pub fn definition(&self) -> &Arc<Definition> {
        self.characters[0].controller.definition()
    }

    /// The input bindings of the states file.
    #[must_use]
    pub fn bindings(&self) -> &Bindings {
        self.definition().bindings()
    }

    /// The number of characters.
    #[must_use]
    pub fn character_count(&self) -> usize {
        self.characters.len()
    }

    /// The number of ticks run so far.
    #[must_use]
    pub fn tick_count(&self) -> u64 {
        self.tick
    }

    /// The fixed step, seconds.
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.definition().dt()
    }

    /// The first character's controller. The game's parameters set on it
    /// (a key press, a trace) reach every character at the next step.
    pub fn lead_mut(&mut self) -> &mut Controller {
        &mut self.characters[0].controller
    }

    /// Advances every controller by one step with the same input and the
    /// first one's game parameters.
    pub fn step(&mut self, input: &InputFrame) {
        if let [lead, others @ ..] = &mut self.characters[..] {
            for other in others {
                other.controller.copy_game_parameters(&lead.controller);
            }
        }
        for (k, c) in self.characters.iter_mut().enumerate() {
            c.controller.tick(input);
            if k == 0 {
                remember_notifies(&c.controller, &mut self.recent);
                if let Some(&search) = c.controller.match_searches().last() {
                    self.last_search = Some(search);
                }
            }
            c.controller.clear_events();
            std::mem::swap(&mut c.previous, &mut c.current);
            pose_of(&c.controller, c.offset, &mut c.current);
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

    /// The centre of the group, interpolated, for the camera to follow: the
    /// first character's root less its offset (all move alike, and the
    /// offsets are centred on the origin).
    #[must_use]
    pub fn focus(&self, alpha: f32) -> DVec3 {
        let c = &self.characters[0];
        c.previous.root.lerp(c.current.root, f64::from(alpha)) - c.offset
    }

    /// The overlay's view of the first character.
    #[must_use]
    pub fn status(&self) -> Status<'_> {
        let c = &self.characters[0];
        let step = c.current.root - c.previous.root;
        Status {
            state: c.controller.state_name(),
            speed: (step.x.hypot(step.z) / self.dt()) as f32,
            transition: c.controller.transition_in_flight(),
            definition: c.controller.definition(),
            parameters: c.controller.parameters(),
            blend: c.controller.blend_playback(),
            layers: c.controller.overlays(),
            notifies: &self.recent,
            trajectories: Trajectories::of(&c.controller, self.last_search),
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
            let skeleton = c.controller.skeleton();
            scratch.positions.resize(skeleton.len(), Vec3::ZERO);
            scratch
                .rotations
                .resize(skeleton.len(), glam::Quat::IDENTITY);
            lerp_model(&c.previous, &c.current, alpha, scratch);
            out.set_pose(skeleton, scratch, scene.origin);
            out.trail.clear();
            out.trail
                .extend(c.trail.iter().map(|p| (*p - scene.origin).as_vec3()));
            let root = scratch.root - scene.origin;
            out.trail.push(Vec3::new(root.x as f32, 0.0, root.z as f32));
            out.bone_radius = self.bone_radius;
            out.color = BONE_COLOR;
        }
    }

    /// A model pose buffer sized for this simulation's skeleton.
    #[must_use]
    pub fn model_buffer(&self) -> ModelPose {
        ModelPose::new(self.definition().skeleton().len())
    }
}

/// Adds a controller's notifies of this tick to `recent`, dropping the
/// oldest beyond [`RECENT_NOTIFIES`].
fn remember_notifies(controller: &Controller, recent: &mut VecDeque<String>) {
    let def = controller.definition();
    for n in controller.notifies() {
        if recent.len() == RECENT_NOTIFIES {
            recent.pop_front();
        }
        let clip = &def.clips()[n.clip].name;
        recent.push_back(format!(
            "{:>6} {} ({clip} {})",
            n.tick,
            n.name(def),
            n.frame
        ));
    }
}

/// A controller's pose as a model pose, shifted by `offset`.
fn pose_of(controller: &Controller, offset: DVec3, out: &mut ModelPose) {
    let skeleton = controller.skeleton();
    if out.positions.len() != skeleton.len() {
        *out = ModelPose::new(skeleton.len());
    }
    local_to_model(skeleton, controller.pose(), out);
    out.root += offset;
}

/// The skeleton's rest height (highest minus lowest joint), at least 0.5 m.
fn standing_height(definition: &Definition) -> f32 {
    let rest = crate::fk::rest_pose(definition.skeleton());
    let ys = rest.positions.iter().map(|p| p.y);
    let (lo, hi) = ys.fold((f32::MAX, f32::MIN), |(lo, hi), y| (lo.min(y), hi.max(y)));
    (hi - lo).max(0.5)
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

    fn demo(count: usize) -> (tempfile::TempDir, Simulation) {
        let dir = tempfile::tempdir().unwrap();
        let states = crate::viewer::demo::write_demo(dir.path()).unwrap();
        let sim = Simulation::load(&states, count).unwrap();
        (dir, sim)
    }

    fn forward() -> InputFrame {
        InputFrame::new(Vec2::Y, crate::machine::Buttons::NONE)
    }

    #[test]
    fn a_matching_state_shows_its_desired_and_matched_paths_ahead() {
        let states = concat!(env!("CARGO_MANIFEST_DIR"), "/states/locomotion_matched.ron");
        let mut sim = Simulation::load(Path::new(states), 1).unwrap();
        for _ in 0..120 {
            sim.step(&forward());
        }
        let t = sim
            .status()
            .trajectories
            .expect("walking in the matching state");
        // Walking straight on: both paths lead ahead, further at each tick.
        for path in [t.desired, t.matched] {
            assert!(path.windows(2).all(|p| p[1].y > p[0].y), "{path:?}");
            assert!(
                path[5].y > 0.5 && path[5].x.abs() < 0.3 * path[5].y,
                "{path:?}"
            );
        }
        assert!(t.last_search.is_some());
    }

    #[test]
    fn a_clip_state_shows_no_trajectories() {
        let (_dir, mut sim) = demo(1);
        sim.step(&forward());
        assert!(sim.status().trajectories.is_none());
    }

    #[test]
    fn characters_start_apart_and_walk_together() {
        let (_dir, mut sim) = demo(4);
        let mut scene = Scene::default();
        let mut scratch = sim.model_buffer();
        sim.write_scene(1.0, &mut scratch, &mut scene);
        let start: Vec<Vec3> = scene.characters.iter().map(|c| c.points[0]).collect();
        assert_eq!(start.len(), 4);
        for i in 0..4 {
            for j in i + 1..4 {
                assert!(start[i].distance(start[j]) > 1.0, "{i} and {j} overlap");
            }
        }
        for _ in 0..120 {
            sim.step(&forward());
        }
        assert_eq!(sim.status().state, "walk");
        sim.write_scene(1.0, &mut scratch, &mut scene);
        let moved: Vec<f32> = scene
            .characters
            .iter()
            .zip(&start)
            .map(|(c, s)| c.points[0].z - s.z)
            .collect();
        assert!(moved[0] > 0.5, "walked along +Z: {moved:?}");
        assert!(
            moved.iter().all(|m| (m - moved[0]).abs() < 1e-4),
            "all alike: {moved:?}"
        );
        assert!(scene.characters[0].trail.len() > 10);
    }

    #[test]
    fn the_overlay_keeps_the_last_notifies_across_ticks() {
        // Each step clears the controllers' event logs; the status still
        // shows the last few footsteps, newest last, and no more.
        let (_dir, mut sim) = demo(2);
        for _ in 0..600 {
            sim.step(&forward());
        }
        let recent = sim.status().notifies;
        assert_eq!(recent.len(), RECENT_NOTIFIES, "{recent:?}");
        assert!(recent.iter().all(|n| n.contains("footstep_")), "{recent:?}");
        let ticks: Vec<u64> = recent
            .iter()
            .map(|n| n.split_whitespace().next().unwrap().parse().unwrap())
            .collect();
        assert!(ticks.windows(2).all(|w| w[0] < w[1]), "{recent:?}");
        assert!(*ticks.last().unwrap() > 500, "{recent:?}");
        assert!(sim.status().blend.is_none() && sim.status().layers.is_empty());
    }

    #[test]
    fn interpolation_lies_between_the_last_two_steps() {
        let (_dir, mut sim) = demo(1);
        for _ in 0..90 {
            sim.step(&forward());
        }
        let (a, b, mid) = (sim.focus(0.0), sim.focus(1.0), sim.focus(0.5));
        assert!(b.z > a.z);
        assert!((mid - (a + b) * 0.5).length() < 1e-9);
    }

    #[test]
    fn the_same_inputs_give_the_same_scene() {
        let run = || {
            let (_dir, mut sim) = demo(2);
            for k in 0..200 {
                let stick = Vec2::from_angle(k as f32 * 0.02).perp();
                sim.step(&InputFrame::new(stick, crate::machine::Buttons::NONE));
            }
            let mut scene = Scene::default();
            let mut scratch = sim.model_buffer();
            sim.write_scene(0.3, &mut scratch, &mut scene);
            scene
        };
        assert_eq!(run(), run());
    }

    #[test]
    fn a_broken_reload_keeps_the_old_definition() {
        let (dir, mut sim) = demo(1);
        let states = dir.path().join("demo.ron");
        std::fs::write(&states, "Controller(tick_rate: ").unwrap();
        assert!(sim.reload(&states).is_err());
        sim.step(&forward());
        assert_eq!(sim.tick_count(), 1);
        std::fs::write(&states, crate::viewer::demo::STATES).unwrap();
        sim.reload(&states).unwrap();
    }
}
