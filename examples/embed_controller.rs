//! A game loop embedding the runtime: one definition shared by three
//! characters, each with its own input; the game owns each body, moving it
//! by the controller's root motion and keeping it inside an arena, and reads
//! the skeleton's world joint positions into buffers it allocated once.
//!
//! ```text
//! cargo run --example embed_controller
//! ```

use clipgraph_runtime::fk::{ModelPose, local_to_model};
use clipgraph_runtime::machine::{Buttons, Controller, InputFrame, load};
use clipgraph_runtime::root_frame::RootFrame;
use glam::{DVec3, Vec2};
use std::path::Path;
use std::sync::Arc;

/// Half the arena's side, metres.
const ARENA: f64 = 4.0;

/// One character: its controller, the body the game moves, and the world
/// joint positions the renderer reads.
struct Character {
    controller: Controller,
    body: RootFrame,
    joints: ModelPose,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let states = Path::new(env!("CARGO_MANIFEST_DIR")).join("states/locomotion.ron");
    // Loading checks the file and precomputes the similarity matrices once;
    // every controller shares the result.
    let definition = Arc::new(load::load(&states)?);
    let mut characters: Vec<Character> = (0..3)
        .map(|k| {
            let mut controller = Controller::new(Arc::clone(&definition));
            let body = RootFrame {
                origin: DVec3::new(2.0 * k as f64 - 2.0, 0.0, 0.0),
                yaw: 0.0,
            };
            controller.teleport(body);
            let joints = ModelPose::new(controller.skeleton().len());
            Character {
                controller,
                body,
                joints,
            }
        })
        .collect();
    // Buttons are bits in the order the states file binds them.
    let run = definition
        .button_names()
        .iter()
        .position(|b| b == "run")
        .ok_or("the states file binds no `run` button")?;
    // Ten seconds at the definition's fixed step.
    let ticks = (10.0 / definition.dt()) as u64;
    for tick in 0..ticks {
        for (k, c) in characters.iter_mut().enumerate() {
            c.controller.tick(&scripted_input(k, tick, run));
            // The game's physics: apply the root motion, then stop at the
            // arena's walls and hand the body back to the controller.
            c.body = c.body.compose(&c.controller.root_motion());
            c.body.origin.x = c.body.origin.x.clamp(-ARENA, ARENA);
            c.body.origin.z = c.body.origin.z.clamp(-ARENA, ARENA);
            c.controller.teleport(c.body);
            // Forward kinematics into the buffer allocated once above.
            local_to_model(c.controller.skeleton(), c.controller.pose(), &mut c.joints);
        }
        if tick % 120 == 0 {
            report(tick, &characters);
        }
    }
    Ok(())
}

/// Each character's own input: one walks in circles, one toggles between
/// standing and running forward (holding `run`), one zigzags.
fn scripted_input(character: usize, tick: u64, run: usize) -> InputFrame {
    let t = tick as f32 / 60.0;
    let running = character == 1 && (tick / 180) % 2 == 1;
    let stick = match character {
        0 => Vec2::new((0.5 * t).sin(), (0.5 * t).cos()) * 0.6,
        1 if running => Vec2::new(0.0, 1.0),
        1 => Vec2::ZERO,
        _ => Vec2::new((1.5 * t).sin().signum() * 0.7, 0.7),
    };
    InputFrame {
        stick,
        buttons: Buttons::NONE.with(run, running),
    }
}

/// Where each character stands, its state and its highest joint.
fn report(tick: u64, characters: &[Character]) {
    let line: Vec<String> = characters
        .iter()
        .map(|c| {
            let top = (0..c.controller.skeleton().len())
                .map(|j| c.joints.world_position(j).y)
                .fold(f64::MIN, f64::max);
            format!(
                "{:>5} at ({:+.2}, {:+.2}), {top:.2} m tall",
                c.controller.state_name(),
                c.body.origin.x,
                c.body.origin.z,
            )
        })
        .collect();
    println!("tick {tick:>4}: {}", line.join(" | "));
}
