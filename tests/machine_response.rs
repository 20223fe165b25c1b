//! How the controller responds to input (no mocap needed): a pending
//! transition that later input makes moot is cancelled, a transition whose
//! search finds no pair gives way to the next one, and an inertialized
//! seam stays velocity-continuous at any playback speed.

mod common;

use clipgraph::machine::{Buttons, Controller, EventKind, InputFrame};
use common::{STATES, controller_dir};
use glam::Vec2;

fn walk(run: bool) -> InputFrame {
    InputFrame::new(Vec2::new(0.0, 1.0), Buttons::NONE.with(0, run))
}

/// The test controller with walk → run allowed to wait up to 2 s for its
/// best pair (no wait penalty), so that a request stays pending.
fn patient() -> String {
    STATES.replace(
        "search: (look_ahead: 0.3, entry: (0.0, 0.5), wait_penalty: 1.0)",
        "search: (max_wait: 2.0, entry: (0.0, 0.5), wait_penalty: 0.0)",
    )
}

#[test]
fn letting_go_while_a_transition_waits_cancels_it_and_stops_at_once() {
    let (_dir, path) = controller_dir(&patient());
    let mut c = Controller::load(&path).unwrap();
    // Walk until the walk state is settled.
    for _ in 0..90 {
        c.tick(&walk(false));
    }
    assert_eq!(c.state_name(), "walk");
    c.clear_events();
    // Ask to run until the request is one that waits at least two ticks.
    let mut waited = false;
    for _ in 0..120 {
        c.tick(&walk(true));
        if c.pending_transition().is_some() {
            waited = true;
            break;
        }
        c.clear_events();
        c.tick(&walk(false));
        c.clear_events();
    }
    assert!(waited, "some request must have to wait for its frame");
    let request = *c.pending_transition().unwrap();
    assert_eq!(c.definition().states()[request.to].name, "run");
    c.clear_events();
    // Now let go of everything: the run is moot, and the stop is requested
    // in the same tick.
    c.tick(&InputFrame::default());
    let kinds: Vec<(EventKind, &str)> = c
        .events()
        .iter()
        .map(|e| (e.kind, c.definition().states()[e.to].name.as_str()))
        .collect();
    assert_eq!(kinds[0], (EventKind::Cancelled, "run"), "{kinds:?}");
    assert!(
        kinds[1..]
            .iter()
            .any(|&(k, to)| to == "idle" && matches!(k, EventKind::Requested | EventKind::Started)),
        "{kinds:?}"
    );
    for _ in 0..30 {
        c.tick(&InputFrame::default());
        assert_ne!(c.state_name(), "run", "the cancelled run must never start");
    }
    assert_eq!(c.state_name(), "idle");
}

#[test]
fn a_pending_transition_whose_condition_still_holds_is_kept() {
    let (_dir, path) = controller_dir(&patient());
    let mut c = Controller::load(&path).unwrap();
    for _ in 0..90 {
        c.tick(&walk(false));
    }
    c.clear_events();
    let mut requested = 0;
    let mut cancelled = 0;
    for _ in 0..150 {
        c.tick(&walk(true));
        requested += c
            .events()
            .iter()
            .filter(|e| e.kind == EventKind::Requested)
            .count();
        cancelled += c
            .events()
            .iter()
            .filter(|e| e.kind == EventKind::Cancelled)
            .count();
        c.clear_events();
    }
    assert_eq!(c.state_name(), "run");
    assert_eq!(
        (requested, cancelled),
        (1, 0),
        "one request, kept until it starts"
    );
}

#[test]
fn a_transition_whose_search_finds_no_pair_gives_way_to_the_next() {
    // Idle → idle first in order holds always but never finds a pair far
    // enough to jump (see the runtime tests); idle → walk must still be
    // requested on the first tick the stick is up.
    let states = STATES.replace(
        "    transitions: [",
        "    transitions: [\n        (from: \"idle\", to: \"idle\", when: Always, priority: 5,\n         search: (max_wait: 0.0, entry: (0.0, 0.0))),",
    );
    let (_dir, path) = controller_dir(&states);
    let mut c = Controller::load(&path).unwrap();
    c.tick(&InputFrame::default());
    c.clear_events();
    c.tick(&walk(false));
    let requested: Vec<&str> = c
        .events()
        .iter()
        .filter(|e| e.kind == EventKind::Requested)
        .map(|e| c.definition().states()[e.to].name.as_str())
        .collect();
    assert_eq!(requested, ["walk"]);
}

/// The largest change of the root's velocity across the tick each
/// inertialized walk → run transition starts, relative to the root's speed
/// before it, with the run played at `speed`. The inertializer matches the
/// target's velocity, so the root carries on at the source's velocity
/// unless that velocity was misjudged (as it was when the playback speed
/// was left out of it).
fn worst_root_velocity_jump(speed: f32) -> f64 {
    let states = STATES
        .replace(
            "\"run\": (clip: \"run\"),",
            &format!("\"run\": (clip: \"run\", speed: {speed}),"),
        )
        // A slow spring, so that its own pull in the first tick is small
        // next to a misjudged velocity.
        .replace(
            "blend: Crossfade(duration: 0.3)",
            "blend: Inertialize(halflife: 1.0)",
        );
    let (_dir, path) = controller_dir(&states);
    let mut c = Controller::load(&path).unwrap();
    let mut roots = Vec::new();
    let mut starts = Vec::new();
    for t in 0..600 {
        c.tick(&walk((t / 150) % 2 == 1));
        roots.push(c.pose().root);
        let def = c.definition();
        starts.extend(
            c.events()
                .iter()
                .filter(|e| e.kind == EventKind::Started && def.states()[e.to].name == "run")
                .map(|e| e.tick as usize),
        );
        c.clear_events();
    }
    assert!(starts.len() >= 2, "{starts:?}");
    starts
        .iter()
        .map(|&t| {
            let before = roots[t] - roots[t - 1];
            let after = roots[t + 1] - roots[t];
            (after - before).length() / before.length()
        })
        .fold(0.0, f64::max)
}

#[test]
fn inertialized_seams_stay_velocity_continuous_at_any_playback_speed() {
    for speed in [0.5, 1.0, 1.5] {
        let jump = worst_root_velocity_jump(speed);
        assert!(
            jump < 0.3,
            "speed {speed}: the root's velocity jumped by {jump:.2} of its speed"
        );
    }
}

/// The test controller with walk ↔ run as long crossfades that start at
/// once, so that toggling run nests them.
fn nesting() -> String {
    STATES
        .replace(
            "blend: Crossfade(duration: 0.3),\n         search: (look_ahead: 0.3, entry: (0.0, 0.5), wait_penalty: 1.0)",
            "blend: Crossfade(duration: 2.0),\n         search: (max_wait: 0.0, entry: (0.0, 0.5))",
        )
        .replace(
            "blend: Inertialize(halflife: 0.1),\n         search: (look_ahead: 0.3)),",
            "blend: Crossfade(duration: 2.0),\n         search: (max_wait: 0.0)),",
        )
}

#[test]
fn crossfades_nest_up_to_the_layer_limit_then_inertialize() {
    use clipgraph::machine::MAX_LAYERS;
    let states = nesting();
    assert_ne!(states, STATES);
    let (_dir, path) = controller_dir(&states);
    let mut c = Controller::load(&path).unwrap();
    for _ in 0..90 {
        c.tick(&walk(false));
    }
    let mut deepest = 0;
    let mut fell_back = false;
    let mut last = c.pose().root;
    for t in 0..120 {
        // Toggle run every 10 ticks: each start pushes one more fading layer.
        let before = c.layer_count();
        c.tick(&walk((t / 10) % 2 == 0));
        let started = c.events().iter().any(|e| e.kind == EventKind::Started);
        if started && before == MAX_LAYERS {
            // A full stack: the new transition inertializes from the pose
            // on screen instead, and the old layers are dropped.
            assert_eq!(c.layer_count(), 1, "tick {t}");
            fell_back = true;
        }
        deepest = deepest.max(c.layer_count());
        assert!(c.layer_count() <= MAX_LAYERS);
        c.clear_events();
        let step = (c.pose().root - last).length();
        assert!(step < 0.1, "tick {t}: the root jumped {step} m");
        last = c.pose().root;
    }
    assert_eq!(deepest, MAX_LAYERS, "the fades nest to the limit");
    assert!(fell_back, "a start on a full stack must inertialize");
}
