//! The replay figures of `clipgraph::machine::replay_figures`: foot skating
//! on hand-made feet, response delays on a hand-made timeline, knee angles,
//! and a replay of `states/locomotion.ron`. The figures of every trace on
//! both controllers print with
//! `cargo test --release --test replay_figures -- --ignored --nocapture`.

use clipgraph::Clip;
use clipgraph::machine::BlendSpec;
use clipgraph::machine::SearchWindow;
use clipgraph::machine::replay_figures::{
    DelayStats, Leg, ReplayFigures, clip_knee_extremes, clip_skating, clip_sliding, joint_floors,
    knee_angle, legs, measure_replay, response_delays, skating_step,
};
use clipgraph::machine::{Controller, Event, EventKind, InputFrame, Trace};
use clipgraph::rotation::{Axis, RotationOrder};
use clipgraph::skeleton::{ChannelLayout, Skeleton};
use glam::{DVec3, Quat, Vec3};
use std::f64::consts::PI;
use std::path::PathBuf;
use std::sync::Arc;

const DT: f64 = 1.0 / 60.0;

/// Root, hip, knee, ankle and toe of one straight leg, named as games105.
fn leg_skeleton() -> Arc<Skeleton> {
    let order = RotationOrder([Axis::X, Axis::Y, Axis::Z]);
    Arc::new(Skeleton {
        names: ["RootJoint", "lHip", "lKnee", "lAnkle", "lToeJoint"]
            .map(String::from)
            .to_vec(),
        parents: vec![None, Some(0), Some(1), Some(2), Some(3)],
        offsets: vec![
            Vec3::ZERO,
            Vec3::new(0.1, -0.05, 0.0),
            Vec3::new(0.0, -0.4, 0.0),
            Vec3::new(0.0, -0.4, 0.0),
            Vec3::new(0.0, -0.05, 0.1),
        ],
        end_sites: vec![],
        channels: (0..5)
            .map(|j| ChannelLayout::standard(j == 0, order))
            .collect(),
    })
}

/// A clip of the leg: the root at `root(f)`, the knee bent by `knee(f)`
/// radians, at 60 fps.
fn leg_clip(frames: usize, root: impl Fn(usize) -> DVec3, knee: impl Fn(usize) -> f32) -> Clip {
    let roots = (0..frames).map(&root).collect();
    let rotations = (0..frames)
        .flat_map(|f| {
            [
                Quat::IDENTITY,
                Quat::IDENTITY,
                Quat::from_rotation_x(knee(f)),
                Quat::IDENTITY,
                Quat::IDENTITY,
            ]
        })
        .collect();
    Clip::new(leg_skeleton(), DT, roots, rotations, None).unwrap()
}

fn toes(clip: &Clip) -> Vec<usize> {
    clipgraph::body_parts::contact_joints(clip.skeleton())
}

#[test]
fn skating_step_of_still_sliding_and_lifted_feet() {
    let on_floor = DVec3::new(0.3, 0.02, -1.0);
    assert_eq!(skating_step(on_floor, on_floor, 0.02, DT), 0.0);
    let slid = on_floor + DVec3::new(0.0, 0.0, DT);
    assert!((skating_step(on_floor, slid, 0.02, DT) - 100.0).abs() < 1e-9);
    let diagonal = on_floor + DVec3::new(0.6, 0.0, 0.8) * DT;
    assert!((skating_step(on_floor, diagonal, 0.02, DT) - 100.0).abs() < 1e-9);
    let up = DVec3::new(0.0, 0.05, 0.0);
    assert_eq!(skating_step(on_floor + up, slid + up, 0.02, DT), 0.0);
}

#[test]
fn a_clip_skates_against_each_joints_own_floor() {
    let standing = leg_clip(30, |_| DVec3::new(0.0, 0.9, 0.0), |_| 0.0);
    let sliding = leg_clip(30, |f| DVec3::new(0.0, 0.9, f as f64 * DT), |_| 0.0);
    let feet = toes(&sliding);
    assert_eq!(feet, [4]);
    let floors = joint_floors(&[&sliding], &feet);
    assert!((floors[0] - (0.9 - 0.05 - 0.8 - 0.05)).abs() < 1e-6);
    assert!(clip_skating(&standing, &feet, &floors).abs() < 1e-9);
    assert!((clip_skating(&sliding, &feet, &floors) - 100.0).abs() < 1e-6);
    assert!((clip_sliding(&sliding, &feet, &floors) - 100.0).abs() < 1e-6);
    // Another clip 5 cm lower sets the floor: the slide is now in the air.
    let lower = leg_clip(30, |_| DVec3::new(0.0, 0.85, 0.0), |_| 0.0);
    let floors = joint_floors(&[&sliding, &lower], &feet);
    assert!(clip_skating(&sliding, &feet, &floors).abs() < 1e-9);
    assert!(clip_sliding(&sliding, &feet, &floors).abs() < 1e-9);
}

#[test]
fn sliding_is_not_diluted_by_steps_in_the_air() {
    // Half the steps slide on the floor at 1 m/s, half fly 10 cm up.
    let root = |f: usize| DVec3::new(0.0, 0.9 + if f >= 15 { 0.1 } else { 0.0 }, f as f64 * DT);
    let hop = leg_clip(30, root, |_| 0.0);
    let feet = toes(&hop);
    let floors = joint_floors(&[&hop], &feet);
    let (skating, sliding) = (
        clip_skating(&hop, &feet, &floors),
        clip_sliding(&hop, &feet, &floors),
    );
    assert!((sliding - 100.0).abs() < 1e-6, "{sliding}");
    assert!((skating - 100.0 * 14.0 / 29.0).abs() < 1e-6, "{skating}");
}

#[test]
fn knee_angles_of_straight_and_bent_legs() {
    let (hip, knee) = (DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.0, 0.5, 0.0));
    assert!((knee_angle(hip, knee, DVec3::ZERO) - PI).abs() < 1e-12);
    let bent = knee_angle(hip, knee, DVec3::new(0.0, 0.5, 0.5));
    assert!((bent - PI / 2.0).abs() < 1e-12);
    let skeleton = leg_skeleton();
    let found = legs(&skeleton);
    let expected = Leg {
        hip: 1,
        knee: 2,
        ankle: 3,
        toe: 4,
    };
    assert_eq!(found, [expected]);
}

#[test]
fn clip_knee_rate_and_extension() {
    let step = 2f32.to_radians();
    let clip = leg_clip(20, |_| DVec3::new(0.0, 0.9, 0.0), |f| 0.2 + step * f as f32);
    let (rate, straight) = clip_knee_extremes(&clip, &legs(clip.skeleton()));
    assert!((rate - f64::from(step)).abs() < 1e-5, "{rate}");
    assert!((straight - 0.2).abs() < 1e-5, "{straight}");
}

fn event(tick: u64, kind: EventKind, transition: usize, from: usize, to: usize) -> Event {
    Event {
        tick,
        kind,
        transition,
        from,
        to,
        source_clip: from,
        target_clip: to,
        source_frame: 0,
        target_frame: 0,
        matrix_cost: 0.0,
        cost: 0.0,
        blend: BlendSpec::Cut,
        window: SearchWindow {
            first_source: 0,
            look_ahead: 10,
            source_frames: 60,
            source_looping: true,
            entry: (0, 60),
            seconds_per_frame: DT,
            wait_penalty: 1.0,
            min_jump: 0,
        },
    }
}

#[test]
fn delays_pair_requests_with_starts_between_different_states() {
    use EventKind::{Cancelled, Finished, Interrupted, Requested, Started};
    let timeline = [
        event(10, Requested, 0, 0, 1),
        event(15, Started, 0, 0, 1),
        // A loop through the matrix: not a response to the player.
        event(20, Requested, 1, 1, 1),
        event(25, Finished, 0, 0, 1),
        event(30, Started, 1, 1, 1),
        event(40, Requested, 2, 1, 2),
        event(40, Interrupted, 1, 1, 1),
        event(40, Started, 2, 1, 2),
        // Asked, dropped and asked again: the last request counts.
        event(50, Requested, 3, 2, 0),
        event(52, Cancelled, 3, 2, 0),
        event(55, Requested, 3, 2, 0),
        event(60, Started, 3, 2, 0),
        // Cancelled and never asked again, then started with no request of
        // its own (not a real log): nothing to pair with.
        event(62, Requested, 4, 0, 2),
        event(63, Cancelled, 4, 0, 2),
        event(64, Started, 4, 0, 2),
        // Never started.
        event(70, Requested, 0, 0, 1),
    ];
    assert_eq!(response_delays(&timeline), [5, 0, 5]);
    let delays: Vec<u64> = (1..=20).rev().collect();
    let stats = DelayStats::of(&delays);
    assert_eq!(stats.count, 20);
    assert_eq!((stats.median, stats.p95, stats.max), (11.0, 19.0, 20.0));
    assert_eq!(DelayStats::of(&[]), DelayStats::default());
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The figures of a trace replayed by a fresh controller.
fn figures(states: &str, trace: &str) -> ReplayFigures {
    let mut c = Controller::load(root().join("states").join(states)).unwrap();
    let def = Arc::clone(c.definition());
    let inputs: Vec<InputFrame> = Trace::load(&root().join("tests/traces").join(trace))
        .unwrap()
        .player(&def.button_names(), def.tick_rate())
        .unwrap()
        .collect();
    measure_replay(&mut c, inputs)
}

#[test]
fn locomotion_toggling_figures_are_finite_and_split_the_whole() {
    let f = figures("locomotion.ron", "toggling.ron");
    assert_eq!(f.ticks, 1080);
    assert!(0 < f.blend_ticks && f.blend_ticks < f.ticks, "{f:?}");
    let all = [
        f.skating,
        f.skating_in_blends,
        f.skating_outside,
        f.skating_clips,
        f.delay.median,
        f.delay.p95,
        f.delay.max,
        f.knee.max_rate,
        f.knee.clips_max_rate,
        f.knee.min_from_straight,
        f.knee.clips_min_from_straight,
    ];
    assert!(all.iter().all(|x| x.is_finite() && *x >= 0.0), "{f:?}");
    let blend = f.blend_ticks as f64 / f.ticks as f64;
    let split = blend * f.skating_in_blends + (1.0 - blend) * f.skating_outside;
    assert!(
        (split - f.skating).abs() < 1e-9 * f.skating.max(1.0),
        "{f:?}"
    );
    assert!(f.skating_clips > 0.0 && f.skating > 0.0);
    assert!(f.delay.count > 10 && f.delay.median <= f.delay.p95 && f.delay.p95 <= f.delay.max);
    assert!(f.knee.clips_max_rate > 0.0 && f.knee.max_rate >= f.knee.clips_max_rate * 0.5);
    assert!(f.sliding >= f.skating && f.sliding_clips >= f.skating_clips);
    assert_eq!(f.delays.len(), f.delay.count);
    let twice = ReplayFigures::pooled(&[f.clone(), f.clone()]).unwrap();
    assert_eq!(
        (twice.ticks, twice.blend_ticks),
        (2 * f.ticks, 2 * f.blend_ticks)
    );
    assert!((twice.skating_in_blends - f.skating_in_blends).abs() < 1e-9);
    assert_eq!(
        (twice.delay.count, twice.delay.median),
        (2 * f.delay.count, f.delay.median)
    );
    assert!(ReplayFigures::pooled(&[]).is_none());
}

/// Runs the binary, asserts that it succeeds and returns its stdout.
fn clipgraph(args: &[&std::ffi::OsStr]) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_clipgraph"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn replay_prints_and_writes_the_figures() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("figures.json");
    let states = root().join("states/locomotion.ron");
    let trace = root().join("tests/traces/walk_run.ron");
    let args = ["replay".as_ref(), states.as_os_str(), trace.as_os_str()];
    let out = clipgraph(&[&args[..], &["--figures-json".as_ref(), json.as_os_str()]].concat());
    for line in [
        "foot skating",
        "foot sliding",
        "response delay",
        "knee angle",
    ] {
        assert!(out.contains(line), "{out}");
    }
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let f = figures("locomotion.ron", "walk_run.ron");
    assert_eq!(written["ticks"], f.ticks);
    assert_eq!(written["delay"]["count"], f.delay.count);
    assert_eq!(written["skating_in_blends"], f.skating_in_blends);
}

#[test]
fn tradeoff_prints_a_row_per_penalty_and_writes_a_png() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("tradeoff.png");
    let states = root().join("states/locomotion.ron");
    let trace = root().join("tests/traces/walk_run.ron");
    let out = clipgraph(&[
        "tradeoff".as_ref(),
        states.as_os_str(),
        trace.as_os_str(),
        "-o".as_ref(),
        png.as_os_str(),
        "--penalties".as_ref(),
        "0,20".as_ref(),
    ]);
    let rows: Vec<&str> = out.lines().skip(1).take(2).collect();
    assert!(
        rows[0].trim_start().starts_with("0 ") && rows[1].trim_start().starts_with("20 "),
        "{out}"
    );
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn print_figures_of_every_trace() {
    for states in ["locomotion.ron", "games105.ron"] {
        let traces = ["walk_run", "circles", "sharp_turns", "toggling", "one_hour"];
        for trace in traces.map(|t| format!("{t}.ron")) {
            let f = figures(states, &trace);
            println!(
                "{states:15} {trace:16} skating whole {:6.2} in blends {:6.2} outside {:6.2} \
                 clips {:6.2} | sliding {:6.2} / {:6.2} / {:6.2} clips {:6.2} cm/s | delay median {:4.1} p95 {:4.1} max {:4.1} (n {:3}) | \
                 knee {:5.2} vs clips {:5.2} °/tick, from straight {:5.2}° (clips {:5.2}°)",
                f.skating,
                f.skating_in_blends,
                f.skating_outside,
                f.skating_clips,
                f.sliding,
                f.sliding_in_blends,
                f.sliding_outside,
                f.sliding_clips,
                f.delay.median,
                f.delay.p95,
                f.delay.max,
                f.delay.count,
                f.knee.max_rate,
                f.knee.clips_max_rate,
                f.knee.min_from_straight,
                f.knee.clips_min_from_straight,
            );
        }
    }
}
