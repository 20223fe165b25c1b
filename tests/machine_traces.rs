//! The input traces of `tests/traces/` on both controllers:
//! `states/locomotion.ron` (the project's own clips, always available) and
//! `states/games105.ron` (real mocap, `--ignored`).
//!
//! Each trace test asserts which states the timeline visits and at about
//! which tick, the blend kinds used, that every chosen transition's cost is
//! the minimum of its matrix within the allowed window plus the wait
//! penalty, and a golden hash of the pose stream. On games105 every
//! inertialized transition's seam acceleration change must also be within
//! 10% of the floor (what the clips themselves show over the same frames).
//!
//! The golden hashes are the same in debug and release builds: `cargo test`
//! checks the locomotion ones in debug, and `.ci/run` checks them again with
//! `cargo test --release` (the games105 ones run there with `--ignored`).

mod common;

use clipgraph::fk::{ModelPose, local_to_model};
use clipgraph::machine::replay::{ReplayOptions, ReplayOutput, TimelineEntry, replay};
use clipgraph::machine::{Controller, InputFrame, PoseHash};
use clipgraph::root_frame::wrap_angle;
use common::assert_costs_are_window_minima;
use glam::{Quat, Vec3};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn inputs(c: &Controller, trace: &str) -> Vec<InputFrame> {
    common::trace_inputs(c, trace)
}

/// Replays a trace with seam figures on.
fn run(states: &str, trace: &str) -> (Controller, ReplayOutput) {
    let mut c = Controller::load(root().join("states").join(states)).unwrap();
    let frames = inputs(&c, trace);
    let options = ReplayOptions {
        keep_poses: false,
        seams: true,
        timeline: true,
    };
    let out = replay(&mut c, frames, options);
    (c, out)
}

/// The states entered (transitions to another state), with their ticks.
fn visits(out: &ReplayOutput) -> Vec<(&str, u64)> {
    out.timeline
        .iter()
        .filter(|e| e.event == "started" && e.from != e.to)
        .map(|e| (e.to.as_str(), e.tick))
        .collect()
}

/// Asserts the visited states, in order, each within `slack` ticks.
fn assert_visits(out: &ReplayOutput, expected: &[(&str, u64)], slack: u64) {
    let found = visits(out);
    assert_eq!(found.len(), expected.len(), "visits {found:?}");
    for ((state, tick), (want, at)) in found.iter().zip(expected) {
        assert_eq!(state, want, "visits {found:?}");
        assert!(
            tick.abs_diff(*at) <= slack,
            "{state} at tick {tick}, expected about {at}: {found:?}"
        );
    }
}

/// The blend kinds of every started transition.
fn blends(out: &ReplayOutput) -> Vec<&'static str> {
    let mut kinds: Vec<&'static str> = out
        .timeline
        .iter()
        .filter(|e| e.event == "started")
        .map(|e| e.blend)
        .collect();
    kinds.sort_unstable();
    kinds.dedup();
    kinds
}

/// The toggling trace on either controller: it walks first and idles last,
/// runs at least eight times, interrupts a blend, inertializes throughout,
/// and every chosen cost is the window minimum plus the wait penalty.
fn assert_toggling(c: &Controller, out: &ReplayOutput) {
    let found = visits(out);
    assert_eq!(found.first().map(|v| v.0), Some("walk"));
    assert_eq!(found.last().map(|v| v.0), Some("idle"));
    assert!(
        found.iter().filter(|v| v.0 == "run").count() >= 8,
        "{found:?}"
    );
    assert!(out.timeline.iter().any(|e| e.event == "interrupted"));
    assert_eq!(blends(out), ["inertialize"]);
    assert!(assert_costs_are_window_minima(c, out) > 0);
}

/// Every inertialized transition's seam acceleration change is within 10%
/// of the floor; returns the number measured.
fn assert_seams_near_floor(out: &ReplayOutput) -> usize {
    let measured: Vec<&TimelineEntry> = out
        .timeline
        .iter()
        .filter(|e| e.blend == "inertialize" && e.seam.is_some())
        .collect();
    let misses: Vec<String> = measured
        .iter()
        .filter(|e| {
            let (s, f) = (e.seam.unwrap(), e.floor.unwrap());
            s.acceleration_change > 1.1 * f.acceleration_change
        })
        .map(|e| {
            format!(
                "tick {} {} {} -> {} ({} -> {}): seam {:.3}, floor {:.3}",
                e.tick,
                e.event,
                e.from,
                e.to,
                e.source_frame,
                e.target_frame,
                e.seam.unwrap().acceleration_change,
                e.floor.unwrap().acceleration_change
            )
        })
        .collect();
    assert!(
        misses.is_empty(),
        "seams above 1.1 × floor:\n{}",
        misses.join("\n")
    );
    measured.len()
}

/// The character's facing turned through, in total, and the mean heading
/// error to the stick while it is held; also re-checks the hash.
fn steering(states: &str, trace: &str, hash: &PoseHash) -> (f32, f32) {
    let mut c = Controller::load(root().join("states").join(states)).unwrap();
    let frames = inputs(&c, trace);
    let mut again = PoseHash::new();
    let mut turned = 0.0f32;
    let mut last = c.root_frame().yaw;
    let (mut error, mut count) = (0.0f32, 0);
    for (t, input) in frames.iter().enumerate() {
        c.tick(input);
        again.add(c.pose());
        let yaw = c.root_frame().yaw;
        turned += wrap_angle(yaw - last);
        last = yaw;
        if t > 180 && input.stick != glam::Vec2::ZERO && c.state_name() != "idle" {
            error += wrap_angle(input.stick.x.atan2(input.stick.y) - yaw).abs();
            count += 1;
        }
    }
    assert_eq!(
        again.value(),
        hash.value(),
        "a second run gives the same poses"
    );
    (turned, error / count.max(1) as f32)
}

/// The one-hour checks, tick by tick: no NaN, unit rotations, no teleport,
/// and whenever no transition is in flight the joints relative to the root
/// are exactly the clip's (turned by the character's heading). Returns how
/// many quiet ticks were compared.
fn assert_long_run_holds_shape(states: &str, trace: &str, hash: &PoseHash) -> usize {
    let mut c = Controller::load(root().join("states").join(states)).unwrap();
    let def = c.definition().clone();
    let frames = inputs(&c, trace);
    let n = def.skeleton().len();
    let (mut shown, mut clip) = (ModelPose::new(n), ModelPose::new(n));
    let mut again = PoseHash::new();
    let mut last = c.pose().root;
    let mut compared = 0;
    for (t, input) in frames.iter().enumerate() {
        c.tick(input);
        let pose = c.pose();
        again.add(pose);
        assert!(pose.root.is_finite(), "tick {t}");
        for q in &pose.rotations {
            assert!(
                q.is_finite() && (q.length() - 1.0).abs() < 1e-4,
                "tick {t}: {q:?}"
            );
        }
        let step = (pose.root - last).length();
        assert!(step < 0.1, "tick {t}: the root moved {step} m in one tick");
        last = pose.root;
        if t % 97 != 0 || c.transition_in_flight().is_some() || c.pending_transition().is_some() {
            continue;
        }
        let state = &def.states()[c.state()];
        let data = &def.clips()[state.clip];
        let frame = c.clip_time() as usize;
        assert_eq!(c.clip_time(), frame as f64, "speed 1 plays whole frames");
        // The blends' pose: foot locks move the legs on purpose, and what
        // this checks is that nothing drifts off the clip.
        local_to_model(def.skeleton(), c.blended_pose(), &mut shown);
        clipgraph::fk::clip_frame_to_model(&data.clip, frame, &mut clip);
        let turn =
            Quat::from_rotation_y(wrap_angle(c.root_frame().yaw - data.root_frames[frame].yaw));
        for j in 0..n {
            let want: Vec3 = turn * clip.positions[j];
            let d = (shown.positions[j] - want).length();
            assert!(
                d < 2e-4,
                "tick {t}, {} joint {}: {d} m off the clip",
                state.name,
                def.skeleton().names[j]
            );
        }
        compared += 1;
    }
    assert_eq!(
        again.value(),
        hash.value(),
        "a second run gives the same poses"
    );
    compared
}

mod locomotion {
    use super::*;

    const STATES: &str = "locomotion.ron";

    #[test]
    fn idle_walk_run_walk_idle() {
        let (c, out) = run(STATES, "walk_run.ron");
        assert_visits(
            &out,
            &[("walk", 60), ("run", 248), ("walk", 423), ("idle", 610)],
            15,
        );
        assert_eq!(blends(&out), ["inertialize"]);
        assert!(assert_costs_are_window_minima(&c, &out) > 0);
        assert_eq!(out.hash.hex(), "34dc11f841720a7f");
    }

    #[test]
    fn stick_circles_steer_the_character() {
        let (c, out) = run(STATES, "circles.ron");
        assert_visits(&out, &[("walk", 60), ("idle", 1511)], 15);
        assert_eq!(blends(&out), ["inertialize"]);
        assert!(assert_costs_are_window_minima(&c, &out) > 0);
        assert_eq!(out.hash.hex(), "504a0486ac8a8563");
        let (turned, error) = steering(STATES, "circles.ron", &out.hash);
        // The stick goes round six times in 24 s; so does the character.
        assert!(turned > 5.0 * std::f32::consts::TAU, "turned {turned} rad");
        assert!(error < 0.6, "mean heading error {error} rad");
    }

    #[test]
    fn sharp_turns_play_the_curved_walks() {
        let (c, out) = run(STATES, "sharp_turns.ron");
        assert_visits(
            &out,
            &[
                ("walk", 30),
                ("turn_left", 250),
                ("walk", 281),
                ("turn_right", 481),
                ("walk", 508),
                ("turn_right", 722),
                ("walk", 754),
                ("idle", 975),
            ],
            15,
        );
        assert_eq!(blends(&out), ["inertialize"]);
        assert!(assert_costs_are_window_minima(&c, &out) > 0);
        assert_eq!(out.hash.hex(), "fbca70b0d407e80b");
        // Left a quarter turn, right two: the character ends a quarter
        // turn to the right of where it set off, and kept up with the stick.
        let (turned, error) = steering(STATES, "sharp_turns.ron", &out.hash);
        let quarter = std::f32::consts::FRAC_PI_2;
        assert!((turned + quarter).abs() < 0.1, "turned {turned} rad");
        assert!(error < 0.2, "mean heading error {error} rad");
    }

    #[test]
    fn rapid_toggling_interrupts_blends() {
        let (c, out) = run(STATES, "toggling.ron");
        assert_toggling(&c, &out);
        assert_eq!(out.hash.hex(), "3c4d3ae1406f4bed");
    }

    #[test]
    fn one_hour_keeps_its_shape() {
        let (c, out) = run(STATES, "one_hour.ron");
        assert_eq!(out.hash.poses(), 216_000);
        assert!(assert_costs_are_window_minima(&c, &out) > 0);
        assert_eq!(out.hash.hex(), HOUR_LOCOMOTION);
        let compared = assert_long_run_holds_shape(STATES, "one_hour.ron", &out.hash);
        assert!(compared > 200, "only {compared} quiet ticks compared");
    }

    const HOUR_LOCOMOTION: &str = "d777c8c58ac5f1a8";
}

mod games105 {
    use super::*;

    const STATES: &str = "games105.ron";

    fn mocap() -> bool {
        Path::new(&clipgraph::testdata::mocap_dir())
            .join("games105")
            .is_dir()
    }

    #[test]
    #[ignore = "needs ../shared/mocap"]
    fn idle_walk_run_walk_idle() {
        assert!(mocap());
        let (c, out) = run(STATES, "walk_run.ron");
        assert_visits(
            &out,
            // Each within 0.1 s of the input that asks for it.
            &[("walk", 60), ("run", 240), ("walk", 420), ("idle", 600)],
            6,
        );
        assert_eq!(blends(&out), ["inertialize"]);
        assert!(assert_costs_are_window_minima(&c, &out) > 0);
        assert!(assert_seams_near_floor(&out) >= 8);
        assert_eq!(out.hash.hex(), "333264db1c97cada");
    }

    #[test]
    #[ignore = "needs ../shared/mocap"]
    fn stick_circles_steer_the_character() {
        let (c, out) = run(STATES, "circles.ron");
        assert_visits(&out, &[("walk", 66), ("idle", 1506)], 15);
        assert_eq!(blends(&out), ["inertialize"]);
        assert!(assert_costs_are_window_minima(&c, &out) > 0);
        assert!(assert_seams_near_floor(&out) > 0);
        assert_eq!(out.hash.hex(), "45ae8165e54d7644");
        let (turned, error) = steering(STATES, "circles.ron", &out.hash);
        assert!(turned > 5.0 * std::f32::consts::TAU, "turned {turned} rad");
        assert!(error < 0.6, "mean heading error {error} rad");
    }

    #[test]
    #[ignore = "needs ../shared/mocap"]
    fn rapid_toggling_interrupts_blends() {
        let (c, out) = run(STATES, "toggling.ron");
        assert_toggling(&c, &out);
        assert!(assert_seams_near_floor(&out) >= 30);
        assert_eq!(out.hash.hex(), "8ac71196e5be96b7");
    }

    #[test]
    #[ignore = "needs ../shared/mocap"]
    fn one_hour_keeps_its_shape() {
        let (c, out) = run(STATES, "one_hour.ron");
        assert_eq!(out.hash.poses(), 216_000);
        assert!(assert_costs_are_window_minima(&c, &out) > 0);
        assert!(assert_seams_near_floor(&out) > 1000);
        // Both turn clips play.
        let found = visits(&out);
        assert!(
            found.iter().any(|v| v.0 == "turn_left") && found.iter().any(|v| v.0 == "turn_right")
        );
        assert_eq!(out.hash.hex(), "c5313397be331814");
        let compared = assert_long_run_holds_shape(STATES, "one_hour.ron", &out.hash);
        assert!(compared > 200, "only {compared} quiet ticks compared");
    }
}
