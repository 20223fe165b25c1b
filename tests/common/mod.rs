//! Shared helpers for the state machine tests: small procedural BVH clips
//! written to a temporary folder, and states files that use them.
#![allow(dead_code)]

use clipgraph::Clip;
use clipgraph::machine::Controller;
use clipgraph::machine::min_self_jump;
use clipgraph::machine::replay::ReplayOutput;
use clipgraph::rotation::{Axis, RotationOrder};
use clipgraph::skeleton::{ChannelLayout, Skeleton};
use glam::{DVec3, Quat, Vec3};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A seven-joint rig named like games105 (hips, two legs, a spine and head).
pub fn skeleton(names: [&str; 7]) -> Arc<Skeleton> {
    let order = RotationOrder([Axis::X, Axis::Y, Axis::Z]);
    Arc::new(Skeleton {
        names: names.map(String::from).to_vec(),
        parents: vec![None, Some(0), Some(1), Some(0), Some(3), Some(0), Some(5)],
        offsets: vec![
            Vec3::ZERO,
            Vec3::new(0.1, -0.45, 0.0),
            Vec3::new(0.0, -0.4, 0.0),
            Vec3::new(-0.1, -0.45, 0.0),
            Vec3::new(0.0, -0.4, 0.0),
            Vec3::new(0.0, 0.3, 0.0),
            Vec3::new(0.0, 0.35, 0.0),
        ],
        end_sites: vec![],
        channels: (0..7)
            .map(|j| ChannelLayout::standard(j == 0, order))
            .collect(),
    })
}

/// The joint names of the test rig.
pub const NAMES: [&str; 7] = [
    "RootJoint",
    "lHip",
    "lKnee",
    "rHip",
    "rKnee",
    "lowerback_torso",
    "torso_head",
];

/// A periodic locomotion clip: `speed` m/s along +Z, legs swinging at
/// `cadence` Hz with amplitude `swing`; exactly `frames` frames at `fps`,
/// whose last frame repeats the first pose (so it loops cleanly).
pub fn locomotion(frames: usize, fps: f64, speed: f64, cadence: f64, swing: f32) -> Clip {
    let skeleton = skeleton(NAMES);
    let period = (frames - 1) as f64 / fps;
    let cadence = (cadence * period).round().max(1.0) / period;
    let mut roots = Vec::with_capacity(frames);
    let mut rotations = Vec::with_capacity(frames * 7);
    for f in 0..frames {
        let t = f as f64 / fps;
        let w = (std::f64::consts::TAU * cadence * t) as f32;
        roots.push(DVec3::new(
            0.02 * f64::from(w.sin()),
            0.9 + 0.02 * f64::from((2.0 * w).cos()),
            speed * t,
        ));
        rotations.extend([
            Quat::from_rotation_y(0.05 * w.sin()),
            Quat::from_rotation_x(swing * w.sin()),
            Quat::from_rotation_x(0.6 * swing * (1.0 + (w + 0.5).cos())),
            Quat::from_rotation_x(-swing * w.sin()),
            Quat::from_rotation_x(0.6 * swing * (1.0 - (w + 0.5).cos())),
            Quat::from_rotation_x(0.1 * swing + 0.02 * w.cos()),
            Quat::from_rotation_z(0.03 * w.sin()),
        ]);
    }
    Clip::new(skeleton, 1.0 / fps, roots, rotations, None).unwrap()
}

/// Writes `idle.bvh`, `walk.bvh` (60 fps) and `run.bvh` (100 fps, to be
/// resampled) into `dir`.
pub fn write_clips(dir: &Path) {
    let clips = [
        ("idle", locomotion(121, 60.0, 0.0, 0.5, 0.02)),
        ("walk", locomotion(121, 60.0, 1.2, 1.0, 0.4)),
        ("run", locomotion(101, 100.0, 3.0, 1.5, 0.7)),
    ];
    for (name, clip) in clips {
        clipgraph::bvh::write_file(&clip, dir.join(format!("{name}.bvh")), &Default::default())
            .unwrap();
    }
}

/// A states file on the test clips: idle, walk, run, with a crossfade into
/// run and inertialization elsewhere.
pub const STATES: &str = r#"Controller(
    clips: {
        "idle": (file: "idle.bvh", looping: true),
        "walk": (file: "walk.bvh", looping: true),
        "run": (file: "run.bvh", looping: true),
    },
    parameters: {
        "speed": StickMagnitude,
        "run": Button("run"),
    },
    states: {
        "idle": (clip: "idle", root_motion: false),
        "walk": (clip: "walk"),
        "run": (clip: "run"),
    },
    transitions: [
        (from: "idle", to: "walk", when: Gt("speed", 0.1), blend: Inertialize(halflife: 0.1),
         search: (look_ahead: 0.3, wait_penalty: 1.0)),
        (from: "walk", to: "run", when: Held("run"), blend: Crossfade(duration: 0.3),
         search: (look_ahead: 0.3, entry: (0.0, 0.5), wait_penalty: 1.0)),
        (from: "run", to: "walk", when: Not(Held("run")), blend: Inertialize(halflife: 0.1),
         search: (look_ahead: 0.3)),
        (from: "*", to: "idle", when: Lt("speed", 0.1), priority: -1, blend: Cut),
    ],
    initial: "idle",
    bindings: (
        stick: [Keys(up: "KeyW", down: "KeyS", left: "KeyA", right: "KeyD")],
        buttons: { "run": [Key("ShiftLeft")] },
    ),
)
"#;

/// A temporary folder holding the test clips and `states.ron` with `text`.
pub fn controller_dir(text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    write_clips(dir.path());
    let states = dir.path().join("states.ron");
    std::fs::write(&states, text).unwrap();
    (dir, states)
}

/// A trace that walks, toggles run quickly (so that transitions start while
/// others blend) and stops.
pub const TOGGLE_TRACE: &str = r#"Trace(
    tick_rate: 60,
    ticks: 600,
    events: [
        (tick: 0, stick: (0.0, 0.0)),
        (tick: 20, stick: (0.0, 1.0)),
        (tick: 120, stick: (0.0, 1.0), buttons: ["run"]),
        (tick: 132, stick: (0.0, 1.0)),
        (tick: 141, stick: (0.5, 0.8), buttons: ["run"]),
        (tick: 160, stick: (0.6, -0.6)),
        (tick: 175, stick: (0.6, -0.6), buttons: ["run"]),
        (tick: 300, stick: (-1.0, 0.0)),
        (tick: 450, stick: (0.0, 0.0)),
    ],
)
"#;

/// Recomputes, from the matrix alone, the cheapest pair in each requested
/// transition's window (wait penalty included, self-jumps shorter than the
/// minimum left out) and checks that it is what the controller chose.
/// Returns how many transitions it checked.
pub fn assert_costs_are_window_minima(c: &Controller, out: &ReplayOutput) -> usize {
    let def = c.definition();
    let mut checked = 0;
    for e in out
        .timeline
        .iter()
        .filter(|e| e.event == "requested")
        .map(|e| e.raw)
    {
        let m = def.matrix(e.source_clip, e.target_clip).unwrap();
        let w = e.window;
        let source = &def.clips()[e.source_clip];
        let period = source.frames() - 1;
        let min_jump = if e.source_clip == e.target_clip {
            min_self_jump(def.tick_rate(), source.frames())
        } else {
            0
        };
        let mut best = (f32::INFINITY, 0, 0);
        for wait in 0..=w.look_ahead {
            let i = w.first_source + wait;
            let i = match source.looping {
                true => i % period,
                false if i < period => i,
                false => break,
            };
            let penalty = (f64::from(w.wait_penalty) * wait as f64 * w.seconds_per_frame) as f32;
            for j in w.entry.0..w.entry.1 {
                let gap = i.abs_diff(j);
                let gap = if source.looping {
                    gap.min(period - gap.min(period))
                } else {
                    gap
                };
                if gap < min_jump {
                    continue;
                }
                let cost = m.cost(i, j).unwrap() + penalty;
                if cost < best.0 {
                    best = (cost, i, j);
                }
            }
        }
        assert_eq!(
            e.cost, best.0,
            "tick {}: chose ({}, {}), the minimum is at {:?}",
            e.tick, e.source_frame, e.target_frame, best
        );
        assert_eq!(m.cost(e.source_frame, e.target_frame), Some(e.matrix_cost));
        checked += 1;
    }
    checked
}

/// Runs the `clipgraph` binary with `args`: its exit code, stdout and
/// stderr.
pub fn run_cli<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_clipgraph"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The 1-based line and column of the `n`-th occurrence of `needle`.
pub fn position(text: &str, needle: &str, n: usize) -> (usize, usize) {
    let offset = text.match_indices(needle).nth(n).expect("needle in text").0;
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

/// Asserts that some diagnostic `(line, column, message)` sits at `at` and
/// says `message`.
pub fn assert_reported(found: &[(usize, usize, String)], at: (usize, usize), message: &str) {
    assert!(
        found
            .iter()
            .any(|(l, c, m)| (*l, *c) == at && m.contains(message)),
        "expected {at:?} {message:?} among {found:#?}"
    );
}

/// The inputs of `tests/traces/TRACE` for a controller: its buttons bound by
/// name, one frame per tick at its rate.
pub fn trace_inputs(c: &Controller, trace: &str) -> Vec<clipgraph::machine::InputFrame> {
    let def = c.definition();
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/traces")
        .join(trace);
    clipgraph::machine::Trace::load(&path)
        .unwrap()
        .player(&def.button_names(), def.tick_rate())
        .unwrap()
        .collect()
}
