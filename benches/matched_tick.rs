//! The tick of a motion-matching state, amortised over its searches: the
//! shipped `states/locomotion_matched.ron` (the `synth` clips, 22 joints,
//! a 1,977-frame database) with the stick held at half length and turning
//! slowly, so that the state searches every 6 ticks, is forced to search
//! when the stick swings, and jumps; beside it, the plain locomotion
//! controller walking under the same stick, for reference.
//!
//! `cargo bench --no-default-features --bench matched_tick -- --warm-up-time 1 --measurement-time 4`

use clipgraph::machine::{Controller, InputFrame};
use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec2;
use std::path::PathBuf;
use std::time::Duration;

/// A stick at half length whose direction sweeps back and forth, a new
/// input each tick, cycled.
fn sweep() -> Vec<InputFrame> {
    (0..1200)
        .map(|t| {
            let a = (t as f32 / 1200.0 * std::f32::consts::TAU).sin() * 2.5;
            InputFrame {
                stick: Vec2::new(a.sin(), a.cos()) * 0.5,
                ..InputFrame::default()
            }
        })
        .collect()
}

fn ticks(c: &mut Criterion, name: &str, states: &str) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("states")
        .join(states);
    let mut controller = Controller::load(path).unwrap();
    let inputs = sweep();
    // Into the moving state before timing.
    for input in &inputs[..120] {
        controller.tick(input);
        controller.clear_events();
    }
    let mut k = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            controller.tick(&inputs[k % inputs.len()]);
            controller.clear_events();
            k += 1;
        });
    });
}

fn benches(c: &mut Criterion) {
    ticks(
        c,
        "tick/matched (synth, 22 joints, 1977 frames)",
        "locomotion_matched.ron",
    );
    ticks(c, "tick/clip states (locomotion.ron)", "locomotion.ron");
}

criterion_group! {
    name = group;
    config = Criterion::default().warm_up_time(Duration::from_secs(1));
    targets = benches
}
criterion_main!(group);
