//! State machine benchmarks: one controller tick during a blend (31 joints,
//! Edinburgh; 20 joints, games105), replaying a one-hour trace with the BVH
//! output off, and loading a states file with its matrices, and games105
//! from its states file against from its bake.
//!
//! `cargo bench --bench machine -- --warm-up-time 1 --measurement-time 3`
//!
//! Characters per core at 60 Hz follow from the tick: `(1/60 s) / tick`.

use clipgraph::machine::replay::{ReplayOptions, replay};
use clipgraph::machine::{Buttons, Controller, Definition, InputFrame, Trace};
use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec2;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A walk ↔ run controller on the Edinburgh clips (31 joints, 120 fps
/// resampled to 60), whose transitions start at once and blend for 8 s, so
/// that nearly every tick runs inside a blend.
const EDINBURGH: &str = r#"Controller(
    clips: {
        "walk": (file: "${CLIPGRAPH_MOCAP_DIR}/edinburgh/locomotion_walk_001_000.bvh", scale: 0.056444),
        "run": (file: "${CLIPGRAPH_MOCAP_DIR}/edinburgh/locomotion_run_000_000.bvh", scale: 0.056444),
    },
    parameters: { "run": Button("run") },
    states: { "walk": (clip: "walk"), "run": (clip: "run") },
    transitions: [
        (from: "walk", to: "run", when: Held("run"), blend: Inertialize(halflife: 1.0),
         search: (look_ahead: 0.0, entry: (0.0, 2.0))),
        (from: "run", to: "walk", when: Not(Held("run")), blend: Inertialize(halflife: 1.0),
         search: (look_ahead: 0.0, entry: (0.0, 2.0))),
    ],
    initial: "walk",
    bindings: (buttons: { "run": [Key("ShiftLeft")] }),
)
"#;

/// A 1D blend space of the Edinburgh walk and run (31 joints) on stick
/// magnitude. The clips are made to loop over a stretch of each (their
/// seams do not matter for timing).
const EDINBURGH_BLEND: &str = r#"Controller(
    clips: {
        "walk": (file: "${CLIPGRAPH_MOCAP_DIR}/edinburgh/locomotion_walk_001_000.bvh", scale: 0.056444,
                 looping: true, trim: (1.0, 3.0)),
        "run": (file: "${CLIPGRAPH_MOCAP_DIR}/edinburgh/locomotion_run_000_000.bvh", scale: 0.056444,
                looping: true, trim: (1.0, 2.5)),
    },
    parameters: { "speed": StickMagnitude },
    states: {
        "move": (blend: (parameter: "speed", clips: [(clip: "walk", at: 0.0), (clip: "run", at: 1.0)],
                         sync: Time)),
    },
    transitions: [],
    initial: "move",
    bindings: (stick: [Gamepad(x: LeftStickX, y: LeftStickY)]),
)
"#;

/// A 2D blend space of five clips on the stick's angle and magnitude over
/// the Edinburgh walk and run (31 joints): each straight and at a second
/// stretch, and the walk's mirror image.
const EDINBURGH_2D: &str = r#"Controller(
    clips: {
        "walk": (file: "${CLIPGRAPH_MOCAP_DIR}/edinburgh/locomotion_walk_001_000.bvh", scale: 0.056444,
                 looping: true, trim: (1.0, 3.0)),
        "walk_b": (file: "${CLIPGRAPH_MOCAP_DIR}/edinburgh/locomotion_walk_001_000.bvh", scale: 0.056444,
                   looping: true, trim: (3.0, 5.0)),
        "walk_m": (mirror_of: "walk_b"),
        "run": (file: "${CLIPGRAPH_MOCAP_DIR}/edinburgh/locomotion_run_000_000.bvh", scale: 0.056444,
                looping: true, trim: (1.0, 2.5)),
        "run_b": (file: "${CLIPGRAPH_MOCAP_DIR}/edinburgh/locomotion_run_000_000.bvh", scale: 0.056444,
                  looping: true, trim: (2.5, 4.0)),
    },
    parameters: { "speed": StickMagnitude, "angle": StickAngle },
    states: {
        "move": (blend: (parameter: "angle", parameter_y: "speed", clips: [
            (clip: "walk", at: 0.0, y: 0.3), (clip: "walk_b", at: 90.0, y: 0.3),
            (clip: "walk_m", at: -90.0, y: 0.3), (clip: "run", at: 0.0, y: 1.0),
            (clip: "run_b", at: 90.0, y: 1.0),
        ], sync: Time), steer: false),
    },
    transitions: [],
    initial: "move",
    bindings: (stick: [Gamepad(x: LeftStickX, y: LeftStickY)]),
)
"#;

/// Two animation layers for [`EDINBURGH_BLEND`] and [`EDINBURGH_2D`], in
/// place of their empty transitions: a masked override (22 joints) and an
/// additive layer (26).
const EDINBURGH_LAYERS: &str = r#"    transitions: [],
    layers: [
        (name: "upper", clip: "run", weight: Constant(0.7),
         mask: (include: ["Spine1"], weights: {"Spine": 0.5}), mode: Override),
        (name: "lean", clip: "run", weight: Constant(0.5), reference: "walk",
         mask: (include: ["LowerBack"]), mode: Additive),
    ],"#;

/// Ticks `iters` times with the stick's magnitude sweeping 0 to 1 and back
/// every 4 s; returns the time spent in `tick`.
fn tick_sweeping(c: &mut Controller, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    for k in 0..iters {
        let m = ((k % 480) as f32 / 240.0 - 1.0).abs();
        let input = InputFrame::new(Vec2::new(0.0, m), Buttons::NONE);
        let start = Instant::now();
        c.tick(black_box(&input));
        total += start.elapsed();
        c.clear_events();
    }
    total
}

/// Ticks `iters` times with the stick circling once every 4 s at a
/// magnitude swinging between 0.3 and 1: the blend crosses the plane's
/// triangles; returns the time spent in `tick`.
fn tick_circling(c: &mut Controller, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    for k in 0..iters {
        let a = (k % 240) as f32 / 240.0 * std::f32::consts::TAU;
        let m = 0.65 + 0.35 * (a * 3.0).sin();
        let input = InputFrame::new(Vec2::new(a.sin(), a.cos()) * m, Buttons::NONE);
        let start = Instant::now();
        c.tick(black_box(&input));
        total += start.elapsed();
        c.clear_events();
    }
    total
}

/// Ticks `iters` times, flipping the run button whenever no blend is on
/// screen; returns the time spent in `tick`.
fn tick_during_blends(c: &mut Controller, iters: u64) -> Duration {
    let mut run = false;
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        if c.transition_in_flight().is_none() {
            run = !run;
        }
        let input = InputFrame::new(Vec2::new(0.0, 1.0), Buttons::NONE.with(0, run));
        let start = Instant::now();
        c.tick(black_box(&input));
        total += start.elapsed();
        c.clear_events();
    }
    total
}

fn bench_tick(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("edinburgh.ron");
    std::fs::write(&path, EDINBURGH).unwrap();
    let mut group = c.benchmark_group("tick_during_blend");
    let mut edinburgh = Controller::load(&path).unwrap();
    assert_eq!(edinburgh.skeleton().len(), 31);
    group.bench_function("31_joints_edinburgh", |b| {
        b.iter_custom(|iters| tick_during_blends(&mut edinburgh, iters));
    });
    // The same with both feet locked: the legs placed by FK down their
    // chains and solved by two-bone IK whenever a lock holds.
    let locked = dir.path().join("edinburgh_locked.ron");
    std::fs::write(&locked, EDINBURGH.replace(
        "    bindings: (buttons: { \"run\": [Key(\"ShiftLeft\")] }),\n)",
        "    bindings: (buttons: { \"run\": [Key(\"ShiftLeft\")] }),\n    foot_locking: (feet: [\"LeftToeBase\", \"RightToeBase\"]),\n)",
    ))
    .unwrap();
    let mut edinburgh_locked = Controller::load(&locked).unwrap();
    assert!(edinburgh_locked.definition().foot_locking().is_some());
    group.bench_function("31_joints_edinburgh_foot_locking", |b| {
        b.iter_custom(|iters| tick_during_blends(&mut edinburgh_locked, iters));
    });
    let blend = dir.path().join("edinburgh_blend.ron");
    std::fs::write(&blend, EDINBURGH_BLEND).unwrap();
    let mut edinburgh_blend = Controller::load(&blend).unwrap();
    assert!(edinburgh_blend.blend_playback().is_some());
    group.bench_function("31_joints_edinburgh_blend_space_2_clips", |b| {
        b.iter_custom(|iters| tick_sweeping(&mut edinburgh_blend, iters));
    });
    let plane = dir.path().join("edinburgh_2d.ron");
    std::fs::write(&plane, EDINBURGH_2D).unwrap();
    let mut edinburgh_2d = Controller::load(&plane).unwrap();
    assert!(edinburgh_2d.blend_playback().is_some());
    group.bench_function("31_joints_edinburgh_2d_blend_space_5_clips", |b| {
        b.iter_custom(|iters| tick_circling(&mut edinburgh_2d, iters));
    });
    // The same blend space under two animation layers: a masked override
    // of the upper body (Spine1 down, the Spine at half weight) and an
    // additive layer of the run's difference from the walk on the spine.
    let layered = dir.path().join("edinburgh_layers.ron");
    std::fs::write(
        &layered,
        EDINBURGH_BLEND.replace("    transitions: [],", EDINBURGH_LAYERS),
    )
    .unwrap();
    let mut edinburgh_layers = Controller::load(&layered).unwrap();
    assert_eq!(edinburgh_layers.definition().overlays().len(), 2);
    group.bench_function("31_joints_edinburgh_blend_space_2_clips_2_layers", |b| {
        b.iter_custom(|iters| tick_sweeping(&mut edinburgh_layers, iters));
    });
    // The 2D space of five clips under the same two layers: the aim of
    // issue 13 (1.5 µs at 31 joints).
    let plane_layered = dir.path().join("edinburgh_2d_layers.ron");
    std::fs::write(
        &plane_layered,
        EDINBURGH_2D.replace("    transitions: [],", EDINBURGH_LAYERS),
    )
    .unwrap();
    let mut edinburgh_2d_layers = Controller::load(&plane_layered).unwrap();
    assert_eq!(edinburgh_2d_layers.definition().overlays().len(), 2);
    assert!(edinburgh_2d_layers.blend_playback().is_some());
    group.bench_function("31_joints_edinburgh_2d_blend_space_5_clips_2_layers", |b| {
        b.iter_custom(|iters| tick_circling(&mut edinburgh_2d_layers, iters));
    });
    let mut games105 = Controller::load(root().join("states/games105.ron")).unwrap();
    group.bench_function("20_joints_games105_walk_run", |b| {
        let walk = InputFrame::new(Vec2::new(0.0, 1.0), Buttons::NONE);
        for _ in 0..120 {
            games105.tick(&walk);
        }
        b.iter_custom(|iters| tick_during_blends(&mut games105, iters));
    });
    group.finish();
}

fn bench_replay(c: &mut Criterion) {
    let mut group = c.benchmark_group("replay_one_hour");
    group.sample_size(10);
    for states in ["games105.ron", "locomotion.ron"] {
        let controller = Controller::load(root().join("states").join(states)).unwrap();
        let def = Arc::clone(controller.definition());
        let trace = Trace::load(Path::new(&root().join("tests/traces/one_hour.ron"))).unwrap();
        let frames: Vec<InputFrame> = trace
            .player(&def.button_names(), def.tick_rate())
            .unwrap()
            .collect();
        assert_eq!(frames.len(), 216_000);
        group.bench_function(states, |b| {
            b.iter(|| {
                let mut c = Controller::new(Arc::clone(&def));
                replay(&mut c, frames.iter().copied(), ReplayOptions::default())
                    .hash
                    .value()
            });
        });
    }
    group.finish();
}

fn bench_load(c: &mut Criterion) {
    let mut group = c.benchmark_group("load_with_matrices");
    group.sample_size(10);
    for states in ["games105.ron", "locomotion.ron"] {
        let path = root().join("states").join(states);
        group.bench_function(states, |b| {
            b.iter(|| Controller::load(black_box(&path)).unwrap())
        });
    }
    group.finish();
}

/// Loading games105 from its states file (read, resample, contacts,
/// matrices) against loading its bake (read, checksum, decode, check).
fn bench_load_baked(c: &mut Criterion) {
    let mut group = c.benchmark_group("load_games105");
    group.sample_size(10);
    let states = root().join("states/games105.ron");
    let dir = tempfile::tempdir().unwrap();
    let baked = dir.path().join("games105.cgb");
    Definition::load(&states)
        .unwrap()
        .write_baked(&baked)
        .unwrap();
    group.bench_function("ron", |b| {
        b.iter(|| Definition::load(black_box(&states)).unwrap())
    });
    group.bench_function("baked", |b| {
        b.iter(|| Definition::load_baked(black_box(&baked)).unwrap())
    });
    group.finish();
}

criterion_group!(
    benches,
    bench_tick,
    bench_replay,
    bench_load,
    bench_load_baked
);
criterion_main!(benches);
