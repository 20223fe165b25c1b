//! What a game embedding the runtime relies on: the root-motion delta of
//! every tick, and `teleport`, which lets the game own the character's
//! position (physics, a network peer) while blends and planted feet carry on.

use clipgraph::fk::{ModelPose, local_to_model};
use clipgraph::machine::{Controller, InputFrame, Trace};
use clipgraph::root_frame::RootFrame;
use glam::{DVec3, Vec2};
use std::path::Path;

fn locomotion() -> Controller {
    Controller::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("states/locomotion.ron")).unwrap()
}

fn inputs(trace: &str, c: &Controller) -> Vec<InputFrame> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let trace = Trace::load(&root.join("tests/traces").join(trace)).unwrap();
    let def = c.definition();
    trace
        .player(&def.button_names(), def.tick_rate())
        .unwrap()
        .collect()
}

/// World joint positions of the pose on screen.
fn joints(c: &Controller, model: &mut ModelPose) -> Vec<DVec3> {
    local_to_model(c.skeleton(), c.pose(), model);
    (0..c.skeleton().len())
        .map(|j| model.world_position(j))
        .collect()
}

/// A stick turned by `yaw` the way the world is turned: its angle from the
/// character's facing stays what it was.
fn turned(stick: Vec2, yaw: f32) -> Vec2 {
    let (s, c) = yaw.sin_cos();
    Vec2::new(stick.x * c + stick.y * s, -stick.x * s + stick.y * c)
}

#[test]
fn teleporting_moves_pose_blends_and_planted_feet_rigidly() {
    let mut free = locomotion();
    let mut moved = locomotion();
    let inputs = inputs("sharp_turns.ron", &free);
    let n = free.skeleton().len();
    let (mut model_a, mut model_b) = (ModelPose::new(n), ModelPose::new(n));
    // Where `moved` is, as a transform of where `free` is.
    let mut by = RootFrame::IDENTITY;
    let (mut in_blend, mut while_locked, mut worst) = (0, 0, 0.0f64);
    for (tick, input) in inputs.iter().enumerate() {
        if tick % 97 == 13 {
            let step = RootFrame {
                origin: DVec3::new(3.0, 0.0, -2.0),
                yaw: 0.7,
            };
            by = step.compose(&by);
            moved.teleport(by.compose(&free.root_frame()));
            in_blend += usize::from(free.transition_in_flight().is_some());
            while_locked += usize::from((0..2).any(|k| free.foot_locked(k)));
        }
        free.tick(input);
        let turned_input = InputFrame {
            stick: turned(input.stick, by.yaw),
            ..*input
        };
        moved.tick(&turned_input);
        let a = joints(&free, &mut model_a);
        let b = joints(&moved, &mut model_b);
        for (pa, pb) in a.iter().zip(&b) {
            worst = worst.max((by.move_point(*pa) - *pb).length());
        }
        assert_eq!(free.state_name(), moved.state_name(), "tick {tick}");
    }
    assert!(
        in_blend > 0 && while_locked > 0,
        "{in_blend} {while_locked}"
    );
    eprintln!("a teleported replay differs from the free one moved by {worst:.1e} m at most");
    assert!(
        worst < 1e-3,
        "joints differ by {worst} m from the moved replay"
    );
}

#[test]
fn root_motion_deltas_add_up_to_the_path_walked() {
    let mut c = locomotion();
    let inputs = inputs("walk_run.ron", &c);
    assert_eq!(c.root_motion(), RootFrame::IDENTITY);
    let mut body = c.root_frame();
    let mut travelled = 0.0;
    for input in &inputs {
        c.tick(input);
        body = body.compose(&c.root_motion());
        travelled += c.root_motion().origin.length();
    }
    let end = c.root_frame();
    assert!(travelled > 5.0, "the trace walks: {travelled} m");
    assert!(
        (body.origin - end.origin).length() < 1e-6 && (body.yaw - end.yaw).abs() < 1e-4,
        "{body:?} vs {end:?}"
    );
}

/// A game whose physics owns the body: it moves the body by the root
/// motion, stops it at a wall, and hands its frame back every tick.
#[test]
fn a_body_stopped_by_a_wall_holds_the_character_without_pops() {
    const WALL_Z: f64 = 1.5;
    let mut c = locomotion();
    let inputs = inputs("walk_run.ron", &c);
    let n = c.skeleton().len();
    let mut model = ModelPose::new(n);
    let mut body = c.root_frame();
    let mut last_root: Option<DVec3> = None;
    let (mut held, mut largest_step) = (0, 0.0f64);
    for input in &inputs {
        c.tick(input);
        body = body.compose(&c.root_motion());
        if body.origin.z > WALL_Z {
            body.origin.z = WALL_Z;
            held += 1;
        }
        c.teleport(body);
        assert_eq!(c.root_frame(), body);
        let root = joints(&c, &mut model)[0];
        assert!(root.is_finite());
        assert!(root.z < WALL_Z + 0.5, "the hips stay by the wall: {root}");
        if let Some(last) = last_root {
            largest_step = largest_step.max((root - last).length());
        }
        last_root = Some(root);
    }
    assert!(held > 100, "the wall stopped the body for {held} ticks");
    // Running is 6 m/s, 10 cm a tick at 60 Hz: a pop would be far more.
    assert!(
        largest_step < 0.15,
        "the hips jumped {largest_step} m in a tick"
    );
}

/// Clips read from the project's assets by name, for the builder.
fn asset(file: &str) -> Result<clipgraph::Clip, String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(file);
    clipgraph::bvh::read_file(path).map_err(|e| e.to_string())
}

fn idle_walk() -> clipgraph::machine::DefinitionBuilder {
    use clipgraph::blend::InertializeConfig;
    use clipgraph::machine::{BlendSpec, DefinitionBuilder, When};
    DefinitionBuilder::new("idle")
        .clip("idle", "idle.bvh", true)
        .clip("walk", "walk.bvh", true)
        .stick_magnitude("speed")
        .button("wave")
        .state_in_place("idle", "idle")
        .state("walk", "walk")
        .transition(
            Some("idle"),
            "walk",
            When::Gt("speed".into(), 0.1),
            BlendSpec::Inertialize(InertializeConfig::spring(0.1)),
        )
        .transition(
            Some("walk"),
            "idle",
            When::Lt("speed".into(), 0.1),
            BlendSpec::Crossfade { duration: 0.3 },
        )
}

#[test]
fn a_definition_built_in_code_runs() {
    let def = std::sync::Arc::new(idle_walk().build(asset).unwrap());
    assert_eq!(def.button_names(), ["wave"]);
    let mut c = Controller::new(def);
    let push = InputFrame {
        stick: Vec2::new(0.0, 1.0),
        ..InputFrame::default()
    };
    for _ in 0..60 {
        c.tick(&push);
    }
    assert_eq!(c.state_name(), "walk");
    for _ in 0..60 {
        c.tick(&InputFrame::default());
    }
    assert_eq!(c.state_name(), "idle");
}

#[test]
fn a_definition_built_in_code_is_validated_like_a_file() {
    use clipgraph::machine::{BlendSpec, When};
    let bad = idle_walk().state("run", "sprint").transition(
        Some("walk"),
        "run",
        When::Held("dash".into()),
        BlendSpec::Cut,
    );
    let err = bad.build(asset).unwrap_err().to_string();
    // Both mistakes, each at its place in the generated text.
    assert!(
        err.contains("<builder>:") && err.contains("sprint") && err.contains("dash"),
        "{err}"
    );
    let ron = bad.to_ron();
    let line = ron.lines().position(|l| l.contains("\"sprint\"")).unwrap() + 1;
    assert!(
        err.contains(&format!("<builder>:{line}:")),
        "line {line}: {err}\n{ron}"
    );
}

#[test]
fn a_blend_no_states_file_can_write_is_reported() {
    use clipgraph::blend::InertializeConfig;
    use clipgraph::machine::{BlendSpec, When};
    let clamped = BlendSpec::Inertialize(InertializeConfig::quintic(0.3, true));
    let err = idle_walk()
        .transition(None, "idle", When::Always, clamped)
        .build(asset)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("InertializationAStatesFileCannotWrite"),
        "{err}"
    );
}
