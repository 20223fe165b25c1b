//! Viewer costs: one offscreen frame at 1280×720 (draw + read back) for 1 and
//! 100 characters, and the simulation's CPU time per tick.
//!
//! Run with `cargo bench --bench viewer -- --warm-up-time 1 --measurement-time 3`.
//! Without a graphics adapter the frame benchmarks print a note and measure nothing.

use clipgraph::viewer::{Bindings, Gpu, HeadlessRun, InputFrame, InputTrace, Simulation};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::Vec2;
use std::hint::black_box;

const COUNTS: [usize; 2] = [1, 100];

fn walking(ticks: usize) -> InputTrace {
    let mut trace = InputTrace::new(60.0);
    trace.inputs = (0..ticks)
        .map(|k| InputFrame {
            stick: Vec2::from_angle(k as f32 * 0.01),
            buttons: 0,
        })
        .collect();
    trace
}

fn frame(c: &mut Criterion) {
    let mut group = c.benchmark_group("frame_1280x720");
    group.sample_size(10);
    for count in COUNTS {
        let gpu = match Gpu::headless() {
            Ok(gpu) => gpu,
            Err(err) => {
                eprintln!("skipping frame benchmarks: {err}");
                return;
            }
        };
        eprintln!("adapter: {}", gpu.describe());
        let simulation = Simulation::new(count, 60.0, Bindings::default());
        let mut run = HeadlessRun::new(gpu, simulation, walking(120), (1280, 720));
        run.camera_mut().zoom(if count > 1 { 4.0 } else { 1.0 });
        run.advance_to(120);
        group.bench_function(BenchmarkId::from_parameter(count), |b| {
            b.iter(|| black_box(run.render().unwrap()));
        });
    }
}

fn tick(c: &mut Criterion) {
    let mut group = c.benchmark_group("simulation_tick");
    let input = InputFrame {
        stick: Vec2::new(0.6, 0.8),
        buttons: 0,
    };
    for count in COUNTS {
        let mut simulation = Simulation::new(count, 60.0, Bindings::default());
        group.bench_function(BenchmarkId::from_parameter(count), |b| {
            b.iter(|| simulation.step(black_box(&input)));
        });
    }
}

criterion_group!(benches, frame, tick);
criterion_main!(benches);
