//! Viewer costs: one offscreen frame at 1280×720 (draw + read back) for 1 and
//! 100 characters, and the simulation's CPU time per tick (all characters).
//!
//! Run with `cargo bench --bench viewer -- --warm-up-time 1 --measurement-time 3`.
//! Controllers: the built-in demo (17 joints) and `states/locomotion.ron`
//! (the project's own clips, 22 joints). Without a graphics adapter the
//! frame benchmarks print a note and measure nothing.

use clipgraph::machine::trace::TraceEvent;
use clipgraph::machine::{Buttons, InputFrame, Trace};
use clipgraph::viewer::{Gpu, HeadlessRun, Simulation, demo};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::Vec2;
use std::hint::black_box;
use std::path::PathBuf;

const COUNTS: [usize; 2] = [1, 100];

/// The controllers to measure: (name, states file), keeping the demo's directory alive.
fn controllers(demo_dir: &tempfile::TempDir) -> Vec<(&'static str, PathBuf)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    vec![
        ("demo", demo::write_demo(demo_dir.path()).unwrap()),
        ("locomotion", root.join("states/locomotion.ron")),
    ]
}

/// Walks forward, then turns, for two seconds.
fn walking() -> Trace {
    Trace {
        tick_rate: 60,
        ticks: 120,
        events: vec![
            TraceEvent {
                tick: 0,
                stick: (0.0, 1.0),
                buttons: vec![],
                ..TraceEvent::default()
            },
            TraceEvent {
                tick: 80,
                stick: (1.0, 0.0),
                buttons: vec![],
                ..TraceEvent::default()
            },
        ],
    }
}

fn frame(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let mut group = c.benchmark_group("frame_1280x720");
    group.sample_size(10);
    for (name, states) in controllers(&dir) {
        for count in COUNTS {
            let gpu = match Gpu::headless() {
                Ok(gpu) => gpu,
                Err(err) => {
                    eprintln!("skipping frame benchmarks: {err}");
                    return;
                }
            };
            eprintln!("adapter: {}", gpu.describe());
            let simulation = Simulation::load(&states, count).unwrap();
            let names = simulation.bindings().button_names();
            let player = walking()
                .player(&names, simulation.definition().tick_rate())
                .unwrap();
            let mut run = HeadlessRun::new(gpu, simulation, player, (1280, 720));
            run.camera_mut().zoom(if count > 1 { 4.0 } else { 1.0 });
            run.advance_to(120);
            group.bench_function(BenchmarkId::new(name, count), |b| {
                b.iter(|| black_box(run.render().unwrap()));
            });
        }
    }
}

fn tick(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let mut group = c.benchmark_group("simulation_tick");
    let input = InputFrame::new(Vec2::new(0.6, 0.8), Buttons::NONE);
    for (name, states) in controllers(&dir) {
        for count in COUNTS {
            let mut simulation = Simulation::load(&states, count).unwrap();
            group.bench_function(BenchmarkId::new(name, count), |b| {
                b.iter(|| simulation.step(black_box(&input)));
            });
        }
    }
}

criterion_group!(benches, frame, tick);
criterion_main!(benches);
