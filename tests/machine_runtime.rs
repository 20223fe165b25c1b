//! The controller on small procedural clips (no mocap needed): determinism,
//! blends and interruption, the frame search, locomotion and hot reload.

mod common;

use clipgraph::machine::replay::{ReplayOptions, replay};
use clipgraph::machine::{Controller, EventKind, InputFrame, Trace};
use common::{STATES, TOGGLE_TRACE, assert_costs_are_window_minima, controller_dir};
use glam::Vec2;

/// The pose-stream hash of the toggle trace on the test controller. The
/// same constant is checked by `cargo test` and `cargo test --release`, so a
/// difference between build profiles fails one of them.
const GOLDEN: &str = "1b02b0d5d5011e7a";

fn inputs(c: &Controller, text: &str) -> Vec<InputFrame> {
    let def = c.definition();
    Trace::parse(text, "trace")
        .unwrap()
        .player(&def.button_names(), def.tick_rate())
        .unwrap()
        .collect()
}

fn load_with_threads(path: &std::path::Path, threads: usize) -> Controller {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| Controller::load(path)).unwrap()
}

#[test]
fn replays_agree_bit_for_bit_across_runs_and_thread_counts() {
    let (_dir, path) = controller_dir(STATES);
    let mut hashes = Vec::new();
    let mut matrices = Vec::new();
    for threads in [1, 3, 1] {
        let mut c = load_with_threads(&path, threads);
        matrices.push(
            c.definition()
                .matrices()
                .iter()
                .map(|m| m.costs().to_vec())
                .collect::<Vec<_>>(),
        );
        let frames = inputs(&c, TOGGLE_TRACE);
        hashes.push(replay(&mut c, frames, ReplayOptions::default()).hash.hex());
    }
    assert!(hashes.windows(2).all(|w| w[0] == w[1]), "{hashes:?}");
    assert!(matrices.windows(2).all(|w| w[0] == w[1]));
    assert_eq!(hashes[0], GOLDEN, "golden hash of the toggle trace");
}

#[test]
fn rapid_toggling_interrupts_blends_with_the_documented_kinds() {
    // Run → walk leaves at once, so that letting go of run starts it while
    // the crossfade into run still blends (a request that waits would be
    // cancelled by the next press instead).
    let states = STATES.replace(
        "blend: Inertialize(halflife: 0.1),\n         search: (look_ahead: 0.3)),",
        "blend: Inertialize(halflife: 0.1),\n         search: (max_wait: 0.0)),",
    );
    assert_ne!(states, STATES);
    let (_dir, path) = controller_dir(&states);
    let mut c = Controller::load(&path).unwrap();
    let frames = inputs(&c, TOGGLE_TRACE);
    let mut saw_nested_fade = false;
    let mut events = Vec::new();
    for input in &frames {
        c.tick(input);
        if let Some(t) = c.transition_in_flight() {
            // The matrix it offers is the one its frames came from.
            let def = c.definition();
            assert_eq!(
                t.matrix.rows(),
                0..def.clips()[t.event.source_clip].frames()
            );
            assert_eq!(
                t.matrix.cols(),
                0..def.clips()[t.event.target_clip].frames()
            );
            saw_nested_fade |= t.event.blend.name() == "crossfade" && t.elapsed > 0.0;
        }
        events.extend_from_slice(c.events());
        c.clear_events();
        assert!(c.pose().root.is_finite());
    }
    let def = c.definition();
    let started: Vec<(&str, u64, &str)> = events
        .iter()
        .filter(|e| e.kind == EventKind::Started)
        .map(|e| (def.states()[e.to].name.as_str(), e.tick, e.blend.name()))
        .collect();
    // idle → walk after the stick moves (tick 20, within its look-ahead).
    assert_eq!(started[0].0, "walk");
    assert!((20..=40).contains(&started[0].1), "{started:?}");
    // run is entered by crossfade, walk by inertialization, idle by cut.
    for (state, _, blend) in &started {
        let expected = match *state {
            "run" => "crossfade",
            "walk" => "inertialize",
            _ => "cut",
        };
        assert_eq!(*blend, expected, "{started:?}");
    }
    assert!(started.iter().any(|s| s.0 == "run"));
    assert_eq!(started.last().unwrap().0, "idle");
    assert!(
        events.iter().any(|e| e.kind == EventKind::Interrupted),
        "no blend was interrupted"
    );
    assert!(saw_nested_fade);
    // Every request starts or is cancelled, and every start ends (finished
    // or interrupted).
    let count = |k: EventKind| events.iter().filter(|e| e.kind == k).count();
    assert_eq!(
        count(EventKind::Requested),
        count(EventKind::Started) + count(EventKind::Cancelled)
    );
    assert_eq!(
        count(EventKind::Started),
        count(EventKind::Finished) + count(EventKind::Interrupted)
    );
}

#[test]
fn each_chosen_transition_is_the_window_minimum_plus_wait_penalty() {
    let (_dir, path) = controller_dir(STATES);
    let mut c = Controller::load(&path).unwrap();
    let frames = inputs(&c, TOGGLE_TRACE);
    let out = replay(&mut c, frames, ReplayOptions::default());
    let checked = assert_costs_are_window_minima(&c, &out);
    assert!(checked >= 5, "only {checked} transitions");
}

#[test]
fn idle_stays_in_place_and_walking_never_snaps_back() {
    let (_dir, path) = controller_dir(STATES);
    let mut c = Controller::load(&path).unwrap();
    let start = c.pose().root;
    for _ in 0..300 {
        c.tick(&InputFrame::NEUTRAL);
        let d = c.pose().root - start;
        assert!(d.x.hypot(d.z) < 1e-9, "idle moved {d:?}");
    }
    let walk = InputFrame::new(Vec2::new(0.0, 1.0), Default::default());
    for _ in 0..120 {
        c.tick(&walk);
    }
    assert_eq!(c.state_name(), "walk");
    // Two seconds of walking cross the 2 s loop seam at least once.
    let mut last = c.root_frame().origin;
    let from = last;
    for _ in 0..240 {
        c.tick(&walk);
        let now = c.root_frame().origin;
        let step = now - last;
        assert!(step.z > 0.0 && step.z < 0.05, "root stepped {step:?}");
        last = now;
    }
    let speed = (last - from).length() / 4.0;
    assert!((speed - 1.2).abs() < 0.02, "walked at {speed} m/s");
}

#[test]
fn the_stick_steers_the_character() {
    let (_dir, path) = controller_dir(STATES);
    let mut c = Controller::load(&path).unwrap();
    let walk = InputFrame::new(Vec2::new(0.0, 1.0), Default::default());
    for _ in 0..120 {
        c.tick(&walk);
    }
    assert!(c.root_frame().yaw.abs() < 0.05);
    let right = InputFrame::new(Vec2::new(1.0, 0.0), Default::default());
    for _ in 0..120 {
        c.tick(&right);
    }
    let yaw = c.root_frame().yaw;
    assert!(
        (yaw - std::f32::consts::FRAC_PI_2).abs() < 0.05,
        "facing {yaw}"
    );
    let before = c.root_frame().origin;
    for _ in 0..60 {
        c.tick(&right);
    }
    let moved = c.root_frame().origin - before;
    assert!(moved.x > 1.0 && moved.z.abs() < 0.1, "walked {moved:?}");
}

#[test]
fn hot_reload_keeps_the_character_where_it_is() {
    let (dir, path) = controller_dir(STATES);
    let mut c = Controller::load(&path).unwrap();
    let mut twin = Controller::load(&path).unwrap();
    let walk = InputFrame::new(Vec2::new(0.3, 1.0), Default::default());
    for _ in 0..200 {
        c.tick(&walk);
        twin.tick(&walk);
    }
    // A broken file: the error names the place, and nothing changes.
    let broken = dir.path().join("broken.ron");
    std::fs::write(
        &broken,
        STATES.replace("\"walk\": (clip: \"walk\")", "\"walk\": (clip: \"wlak\")"),
    )
    .unwrap();
    let err = c.reload(&broken).unwrap_err().to_string();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("broken.ron:13:24: unknown clip \"wlak\"; did you mean \"walk\"?"),
        "{err}"
    );
    for _ in 0..50 {
        c.tick(&walk);
        twin.tick(&walk);
        assert_eq!(c.pose(), twin.pose());
    }
    // A good file with a faster turn: same state, same place, no jump.
    let faster = dir.path().join("faster.ron");
    std::fs::write(
        &faster,
        STATES.replace(
            "initial: \"idle\",",
            "initial: \"idle\",\n    locomotion: (turn_rate: 360.0),",
        ),
    )
    .unwrap();
    let before = c.pose().clone();
    let state = c.state_name().to_string();
    c.reload(&faster).unwrap();
    assert_eq!(c.state_name(), state);
    assert_eq!(c.pose(), &before, "the pose on screen is kept at the swap");
    let mut last = c.pose().root;
    for _ in 0..60 {
        c.tick(&walk);
        let step = (c.pose().root - last).length();
        assert!(step < 0.05, "jumped {step} m");
        last = c.pose().root;
    }
    assert!((c.definition().turn_rate() - 360f32.to_radians()).abs() < 1e-6);

    // Another skeleton: the character stays where it is, in a new body.
    let other = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("states/locomotion.ron");
    let at = c.root_frame();
    c.reload(&other).unwrap();
    assert_eq!(c.skeleton().len(), 22);
    assert_eq!(c.state_name(), "walk");
    assert!((c.root_frame().origin - at.origin).length() < 1e-9);
    for _ in 0..60 {
        c.tick(&walk);
        assert!(c.pose().root.is_finite());
    }
}

#[test]
fn dead_blending_starts_from_the_pose_on_screen() {
    let text = STATES.replace(
        "(from: \"run\", to: \"walk\", when: Not(Held(\"run\")), blend: Inertialize(halflife: 0.1),",
        "(from: \"run\", to: \"walk\", when: Not(Held(\"run\")), blend: Dead(duration: 0.3, halflife: 0.05),",
    );
    assert_ne!(text, STATES);
    let (_dir, path) = controller_dir(&text);
    let mut c = Controller::load(&path).unwrap();
    let frames = inputs(&c, TOGGLE_TRACE);
    let mut kinds = Vec::new();
    let mut last = c.pose().root;
    for input in &frames {
        let before = c.pose().clone();
        c.tick(input);
        for e in c.events() {
            if e.kind == EventKind::Started {
                kinds.push(e.blend.name());
                if e.blend.name() == "dead" {
                    // At the switch the output is where the source was going:
                    // one ordinary step from the pose before.
                    let step = (c.pose().root - before.root).length();
                    assert!(step < 0.08, "jumped {step} m at the switch");
                }
            }
        }
        c.clear_events();
        // A crossfade between layers that part ways (walk straight on, run
        // steered) moves the blended root faster than either, but smoothly.
        let step = (c.pose().root - last).length();
        assert!(step < 0.15, "jumped {step} m");
        last = c.pose().root;
    }
    assert!(kinds.contains(&"dead"), "{kinds:?}");
    let def = c.definition();
    assert!(
        def.transitions()
            .iter()
            .any(|t| t.blend.name() == "dead" && (t.blend.duration() - 0.3).abs() < 1e-6)
    );
}

#[test]
fn a_self_transition_with_no_far_enough_pair_waits_instead_of_panicking() {
    // From the first ticks of idle, a jump back to idle's first frames is
    // never far enough to count, so the search finds no pair: the
    // transition must wait (and the controller keep running), not panic.
    let states = STATES.replace(
        "    transitions: [",
        "    transitions: [\n        (from: \"idle\", to: \"idle\", when: Always, priority: 5,\n         search: (look_ahead: 0.0, entry: (0.0, 0.0))),",
    );
    let (_dir, path) = controller_dir(&states);
    let mut c = Controller::load(&path).unwrap();
    for _ in 0..5 {
        c.tick(&InputFrame::default());
    }
    assert_eq!(c.state_name(), "idle");
    assert!(
        c.events().iter().all(|e| e.kind != EventKind::Requested),
        "no pair is far enough apart, so nothing is requested"
    );
}
