//! Clips from memory: an engine's asset system hands the runtime a states
//! file's text and the clips it names, and no file is read. Here the clips
//! are made procedurally (the gaits `clipgraph synth` writes to assets/),
//! and the states file is a string.
//!
//! ```text
//! cargo run --example custom_clip_source
//! ```

use clipgraph::synth::{ClipOptions, Gait, GaitParams, synthesize};
use clipgraph_runtime::Clip;
use clipgraph_runtime::machine::{Buttons, Controller, Definition, InputFrame};
use glam::Vec2;
use std::collections::BTreeMap;
use std::sync::Arc;

/// A two-state controller: stand, and walk while the stick is pushed. The
/// `file:` names are keys into the caller's assets, not paths.
const STATES: &str = r#"Controller(
    clips: {
        "idle": (file: "gait:idle", looping: true),
        "walk": (file: "gait:walk", looping: true),
    },
    parameters: { "speed": StickMagnitude },
    states: { "idle": (clip: "idle", root_motion: false), "walk": (clip: "walk") },
    initial: "idle",
    transitions: [
        (from: "idle", to: "walk", when: Gt("speed", 0.1), blend: Inertialize(halflife: 0.1)),
        (from: "walk", to: "idle", when: Lt("speed", 0.1), blend: Inertialize(halflife: 0.15)),
    ],
    bindings: (stick: [Keys(up: "KeyW", down: "KeyS", left: "KeyA", right: "KeyD")]),
)"#;

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    // The asset system: clips in memory, by name.
    let mut assets: BTreeMap<String, Clip> = BTreeMap::new();
    for (key, gait) in [("gait:idle", Gait::Idle), ("gait:walk", Gait::Walk)] {
        let params = GaitParams::new(gait, None)?;
        assets.insert(
            key.to_owned(),
            synthesize(&params, &ClipOptions::straight(gait))?,
        );
    }
    // The source is asked for each clip by its `file:` as written; an error
    // is reported at that `file:` in the states text, like a missing file.
    let definition = Definition::from_str(STATES, |written: &str| {
        assets
            .get(written)
            .cloned()
            .ok_or_else(|| format!("no asset named {written}"))
    })?;
    println!(
        "loaded {} states and {} clips from memory",
        definition.states().len(),
        definition.clips().len()
    );
    let mut character = Controller::new(Arc::new(definition));
    let push = InputFrame {
        stick: Vec2::new(0.0, 0.8),
        buttons: Buttons::NONE,
    };
    for tick in 0..120 {
        character.tick(if tick < 90 {
            &push
        } else {
            &InputFrame::NEUTRAL
        });
        if tick % 30 == 29 {
            println!(
                "tick {:>3}: {:<4} at z = {:.2} m",
                tick + 1,
                character.state_name(),
                character.root_frame().origin.z
            );
        }
    }
    Ok(())
}
