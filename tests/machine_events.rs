//! Events (notifies): clip markers written in the states file and footsteps
//! from foot contacts, fired as playback passes them. On the project's own
//! controller (`states/locomotion.ron`, variants of its text) and on
//! games105 (`--ignored`).

mod common;

use clipgraph::machine::load::load_source;
use clipgraph::machine::{
    Controller, Definition, FOOTSTEP_LEFT, FOOTSTEP_RIGHT, InputFrame, Notify, Trace,
};
use glam::Vec2;
use std::path::PathBuf;
use std::sync::Arc;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn locomotion_path() -> PathBuf {
    root().join("states/locomotion.ron")
}

fn locomotion_text() -> String {
    std::fs::read_to_string(locomotion_path()).unwrap()
}

/// `states/locomotion.ron` with `from` replaced by `to` (which must occur).
fn variant(edits: &[(&str, &str)]) -> Controller {
    let mut text = locomotion_text();
    for (from, to) in edits {
        assert!(text.contains(from), "{from:?} is not in locomotion.ron");
        text = text.replacen(from, to, 1);
    }
    let def = load_source(&locomotion_path(), &text).unwrap_or_else(|e| panic!("{e}"));
    Controller::new(Arc::new(def))
}

const WALK_CLIP: &str =
    r#""walk": (file: "../assets/walk.bvh", looping: true, trim: (0.0, 1.05)),"#;

/// A walk clip line with these extra fields.
fn walk_with(extra: &str) -> String {
    WALK_CLIP.replace("trim: (0.0, 1.05)", &format!("trim: (0.0, 1.05), {extra}"))
}

/// One tick of what the controller did.
struct Tick {
    state: usize,
    clip_time: f64,
    started: bool,
    notifies: Vec<Notify>,
}

/// Ticks `input` `ticks` times, recording each tick.
fn record(c: &mut Controller, input: &InputFrame, ticks: usize) -> Vec<Tick> {
    (0..ticks)
        .map(|_| {
            c.tick(input);
            let tick = Tick {
                state: c.state(),
                clip_time: c.clip_time(),
                started: c
                    .events()
                    .iter()
                    .any(|e| e.kind == clipgraph::machine::EventKind::Started),
                notifies: c.notifies().to_vec(),
            };
            c.clear_events();
            tick
        })
        .collect()
}

fn forward() -> InputFrame {
    InputFrame {
        stick: Vec2::new(0.0, 1.0),
        ..InputFrame::default()
    }
}

/// The names of the notifies fired, with their ticks.
fn fired<'d>(def: &'d Definition, ticks: &[Tick]) -> Vec<(usize, &'d str)> {
    ticks
        .iter()
        .enumerate()
        .flat_map(|(t, tick)| tick.notifies.iter().map(move |n| (t, n.name(def))))
        .collect()
}

/// Asserts that footsteps alternate left and right and returns the ticks
/// between one foot's consecutive steps.
fn assert_alternating(steps: &[(usize, &str)]) -> Vec<usize> {
    for pair in steps.windows(2) {
        assert_ne!(pair[0].1, pair[1].1, "two steps of one foot: {steps:?}");
    }
    steps.windows(3).map(|w| w[2].0 - w[0].0).collect()
}

#[test]
fn footsteps_alternate_at_the_walks_cadence_once_per_contact() {
    let mut c = Controller::load(locomotion_path()).unwrap();
    let def = Arc::clone(c.definition());
    let walk = def.state_index("walk").unwrap();
    let clip = &def.clips()[def.states()[walk].clip];
    // The synthetic walk: one touchdown per foot per cycle, from the
    // contacts foot locking uses.
    let names: Vec<&str> = clip.markers.iter().map(|m| m.name.as_str()).collect();
    let mut sorted = names.clone();
    sorted.sort_unstable();
    assert_eq!(
        sorted,
        [FOOTSTEP_LEFT, FOOTSTEP_RIGHT],
        "{:?}",
        clip.markers
    );
    let locking = def.foot_locking().unwrap();
    for m in &clip.markers {
        let foot = usize::from(m.name == FOOTSTEP_RIGHT);
        let frame = m.frame as f64;
        assert!(locking.contact(def.states()[walk].clip, frame, foot));
        assert!(!locking.contact(def.states()[walk].clip, frame - 1.0, foot));
    }

    let ticks = record(&mut c, &forward(), 600);
    let entered = ticks.iter().position(|t| t.state == walk).unwrap();
    let steps: Vec<(usize, &str)> = fired(&def, &ticks)
        .into_iter()
        .filter(|(t, n)| *t > entered && n.starts_with("footstep"))
        .collect();
    let cycle = clip.frames() - 1;
    let walked = ticks.len() - entered;
    // Once per contact: a step per foot per cycle walked.
    assert!(
        steps.len().abs_diff(2 * walked / cycle) <= 2,
        "{} steps in {walked} ticks",
        steps.len()
    );
    // At the clip's cadence: one foot steps again exactly one cycle later.
    let gaps = assert_alternating(&steps);
    assert!(gaps.iter().all(|&g| g == cycle), "gaps {gaps:?}");
}

#[test]
fn markers_fire_once_per_cycle_where_playback_passes_them() {
    // One at the loop point (frame 0, the same as the last frame), one in
    // the middle, and one at the last frame, which is the loop point again.
    let walk = walk_with(
        r#"footsteps: false, events: [(name: "loop", time: 0.0), (name: "mid", time: 0.5), (name: "end", time: 1.05)]"#,
    );
    let mut c = variant(&[(WALK_CLIP, &walk)]);
    let def = Arc::clone(c.definition());
    let walk = def.state_index("walk").unwrap();
    let clip = &def.clips()[def.states()[walk].clip];
    let frames: Vec<usize> = clip.markers.iter().map(|m| m.frame).collect();
    assert_eq!(frames, [0, 0, 30], "{:?}", clip.markers);
    let ticks = record(&mut c, &forward(), 900);
    let fired = fired(&def, &ticks);
    // Where playback passed each marker, from the clip time alone: the
    // ticks in the walk after the one that entered it.
    let mut wraps = Vec::new();
    let mut middles = Vec::new();
    for (t, pair) in ticks.windows(2).enumerate() {
        let (was, now) = (&pair[0], &pair[1]);
        if was.state != walk || now.state != walk || now.started {
            continue;
        }
        if now.clip_time < was.clip_time {
            wraps.push(t + 1);
        }
        if was.clip_time < 30.0 && now.clip_time >= 30.0 {
            middles.push(t + 1);
        }
    }
    let at = |name: &str| -> Vec<usize> {
        fired
            .iter()
            .filter(|(_, n)| *n == name)
            .map(|(t, _)| *t)
            .collect()
    };
    assert!(wraps.len() >= 10, "{} cycles", wraps.len());
    assert_eq!(at("loop"), wraps);
    assert_eq!(at("end"), wraps);
    assert_eq!(at("mid"), middles);
}

#[test]
fn markers_the_entry_skips_do_not_fire_until_playback_comes_round() {
    // Enter the walk between 0.5 s and 0.6 s: the marker at 0.2 s is
    // skipped, the one at 0.8 s fires, during the inertialization.
    let walk = walk_with(
        r#"footsteps: false, events: [(name: "early", time: 0.2), (name: "late", time: 0.8)]"#,
    );
    let mut c = variant(&[
        (WALK_CLIP, &walk),
        (
            "search: (max_wait: 0.1, entry: (0.0, 1.0), wait_penalty: 40.0)",
            "search: (max_wait: 0.1, entry: (0.5, 0.6), wait_penalty: 40.0)",
        ),
    ]);
    let def = Arc::clone(c.definition());
    let walk = def.state_index("walk").unwrap();
    let mut entered = None;
    let mut names = Vec::new();
    for t in 0..300 {
        c.tick(&forward());
        if let Some(e) = c
            .events()
            .iter()
            .find(|e| e.to == walk && e.kind.name() == "started")
        {
            entered = Some((t, e.target_frame));
        }
        for n in c
            .notifies()
            .iter()
            .filter(|n| !n.name(&def).starts_with("footstep"))
        {
            // The late marker fires while the inertialization still runs.
            if names.is_empty() {
                assert!(c.transition_in_flight().is_some(), "tick {t}");
                let (at, frame) = entered.unwrap();
                assert_eq!(t - at, 48 - frame, "entered at frame {frame}");
            }
            names.push(n.name(&def).to_string());
        }
        c.clear_events();
    }
    let (_, frame) = entered.expect("the walk was entered");
    assert!((30..=36).contains(&frame), "entered at {frame}");
    assert!(names.len() >= 6, "{names:?}");
    for (i, name) in names.iter().enumerate() {
        assert_eq!(name, if i % 2 == 0 { "late" } else { "early" }, "{names:?}");
    }
}

#[test]
fn in_a_crossfade_the_source_fires_until_the_target_shows_more() {
    // A marker on every frame of the walk and of the run; a half-second
    // crossfade from walk to run.
    let every = |name: &str, frames: usize| {
        let list: Vec<String> = (0..frames)
            .map(|f| format!("(name: \"{name}\", time: {})", f as f64 / 60.0))
            .collect();
        format!("footsteps: false, events: [{}]", list.join(", "))
    };
    let walk = walk_with(&every("w", 63));
    let run_clip = r#""run": (file: "../assets/run.bvh", looping: true, trim: (0.0, 0.716667)),"#;
    let run = run_clip.replace(
        "trim: (0.0, 0.716667)",
        &format!("trim: (0.0, 0.716667), {}", every("r", 43)),
    );
    let walk_to_run = "when: And([Held(\"run\"), Gt(\"speed\", 0.1)]),\n            priority: 1,\n            blend: Inertialize(halflife: 0.1),";
    let mut c = variant(&[
        (WALK_CLIP, &walk),
        (run_clip, &run),
        (
            walk_to_run,
            &walk_to_run.replace("Inertialize(halflife: 0.1)", "Crossfade(duration: 0.5)"),
        ),
    ]);
    let def = Arc::clone(c.definition());
    let button = def.button_names().iter().position(|b| b == "run").unwrap();
    let running = InputFrame {
        buttons: forward().buttons.with(button, true),
        ..forward()
    };
    let walking = record(&mut c, &forward(), 120);
    assert!(walking.iter().all(|t| t.notifies.len() <= 1));
    let ticks = record(&mut c, &running, 120);
    let start = ticks
        .iter()
        .position(|t| t.started)
        .expect("the run started");
    // One marker a tick (speed 1, one per frame): one layer fires.
    for t in &ticks {
        assert_eq!(t.notifies.len(), 1);
    }
    let names: Vec<(usize, &str)> = fired(&def, &ticks);
    let first_run = names.iter().position(|(_, n)| *n == "r").unwrap();
    assert!(names[..first_run].iter().all(|(_, n)| *n == "w"));
    assert!(names[first_run..].iter().all(|(_, n)| *n == "r"));
    // The smootherstep weight reaches one half halfway through: 15 ticks.
    let handover = names[first_run].0 - start;
    assert!(
        (14..=16).contains(&handover),
        "handed over after {handover} ticks"
    );
}

#[test]
fn events_outside_their_clip_or_misnamed_are_errors_with_positions() {
    let walk = walk_with(
        r#"events: [(name: "late", time: 5.0), (name: "", time: 0.1), (name: "footstep_left", time: 0.2), (name: "neg", time: -0.5)]"#,
    );
    let text = locomotion_text().replacen(WALK_CLIP, &walk, 1);
    let err = load_source(&locomotion_path(), &text)
        .unwrap_err()
        .to_string();
    let position = |needle: &str| {
        let at = text.find(needle).unwrap();
        let line = text[..at].matches('\n').count() + 1;
        let column = at - text[..at].rfind('\n').map_or(0, |n| n + 1) + 1;
        format!("{}:{line}:{column}", locomotion_path().display())
    };
    for (needle, message) in [
        (
            "5.0)",
            "event \"late\" at 5 s is outside clip \"walk\" (0 to 1.050 s)",
        ),
        ("\"\", time", "an event needs a name"),
        (
            "\"footstep_left\", time",
            "\"footstep_left\" is made from the clip's foot contacts; set `footsteps: false` on clip \"walk\"",
        ),
        ("-0.5)", "event \"neg\" at -0.5 s is outside clip \"walk\""),
    ] {
        let expected = format!("{}: {message}", position(needle));
        assert!(err.contains(&expected), "{expected}\nnot in\n{err}");
    }
}

#[test]
fn a_clip_may_opt_out_of_footsteps_and_write_its_own() {
    let walk = walk_with(r#"footsteps: false, events: [(name: "footstep_left", time: 0.25)]"#);
    let c = variant(&[(WALK_CLIP, &walk)]);
    let def = c.definition();
    let clip = &def.clips()[def.states()[def.state_index("walk").unwrap()].clip];
    assert_eq!(clip.markers.len(), 1);
    assert_eq!(
        (clip.markers[0].name.as_str(), clip.markers[0].frame),
        (FOOTSTEP_LEFT, 15)
    );
    // The other clips keep theirs.
    let run = &def.clips()[def.states()[def.state_index("run").unwrap()].clip];
    assert!(run.markers.iter().any(|m| m.name == FOOTSTEP_RIGHT));
}

#[test]
fn the_same_trace_fires_the_same_notifies_and_the_same_poses() {
    let trace = Trace::load(&root().join("tests/traces/toggling.ron")).unwrap();
    let run = || {
        let mut c = Controller::load(locomotion_path()).unwrap();
        let def = Arc::clone(c.definition());
        let frames: Vec<InputFrame> = trace
            .player(&def.button_names(), def.tick_rate())
            .unwrap()
            .collect();
        let out = clipgraph::machine::replay::replay(&mut c, frames, Default::default());
        (out.hash.hex(), out.notify_timeline)
    };
    let (hash, notifies) = run();
    assert!(notifies.len() > 20, "{} notifies", notifies.len());
    assert_eq!(run(), (hash, notifies));
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn games105_footsteps_alternate_once_per_contact() {
    let mut c = Controller::load(root().join("states/games105.ron")).unwrap();
    let def = Arc::clone(c.definition());
    let walk = def.state_index("walk").unwrap();
    let clip = &def.clips()[def.states()[walk].clip];
    // The capture's own stride: from each touchdown of a foot to its next,
    // round the loop.
    let period = clip.frames() - 1;
    let mut strides = Vec::new();
    for side in [FOOTSTEP_LEFT, FOOTSTEP_RIGHT] {
        let at: Vec<usize> = clip
            .markers
            .iter()
            .filter(|m| m.name == side)
            .map(|m| m.frame)
            .collect();
        assert!(at.len() >= 2, "{:?}", clip.markers);
        for (k, &f) in at.iter().enumerate() {
            strides.push((at[(k + 1) % at.len()] + period - f - 1) % period + 1);
        }
    }
    // Walking straight on: once the walk has played a while, every step.
    let ticks = record(&mut c, &forward(), 1200);
    let entered = ticks.iter().position(|t| t.state == walk).unwrap();
    assert!(ticks[entered..].iter().all(|t| t.state == walk));
    let steps: Vec<(usize, &str)> = fired(&def, &ticks)
        .into_iter()
        .filter(|(t, n)| *t > entered && n.starts_with("footstep"))
        .collect();
    let gaps = assert_alternating(&steps);
    let walked = ticks.len() - entered;
    let per_cycle = clip.markers.len();
    assert!(
        steps.len().abs_diff(per_cycle * walked / period) <= per_cycle,
        "{} steps in {walked} ticks",
        steps.len()
    );
    assert!(
        gaps.iter().all(|g| strides.contains(g)),
        "gaps {gaps:?}, strides {strides:?}"
    );
}

/// Replays `trace` on `states` and returns the footsteps fired in a row by
/// one foot (the other foot's step between them missing), as text.
fn steps_out_of_turn(states: &str, trace: &str) -> (usize, Vec<String>) {
    let mut c = Controller::load(root().join("states").join(states)).unwrap();
    let def = Arc::clone(c.definition());
    let trace = Trace::load(&root().join("tests/traces").join(trace)).unwrap();
    let frames: Vec<InputFrame> = trace
        .player(&def.button_names(), def.tick_rate())
        .unwrap()
        .collect();
    let out = clipgraph::machine::replay::replay(&mut c, frames, Default::default());
    let steps: Vec<_> = out
        .notify_timeline
        .iter()
        .filter(|n| n.name.starts_with("footstep"))
        .collect();
    let repeated = steps
        .windows(2)
        .filter(|w| w[0].name == w[1].name)
        .map(|w| {
            let at = |n: &clipgraph::machine::replay::NotifyEntry| {
                format!("{}@{} ({} frame {})", n.name, n.tick, n.state, n.frame)
            };
            format!("{} then {}", at(w[0]), at(w[1]))
        })
        .collect();
    (steps.len(), repeated)
}

#[test]
fn footsteps_alternate_through_transitions_and_turns() {
    // Walk, run and back, and stick circles through the curved walks: the
    // entries the search picks keep the feet in turn.
    for trace in ["walk_run.ron", "circles.ron"] {
        let (steps, repeated) = steps_out_of_turn("locomotion.ron", trace);
        assert!(steps >= 20, "{trace}: {steps} steps");
        assert!(repeated.is_empty(), "{trace}: {repeated:?}");
    }
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn games105_footsteps_alternate_through_every_trace() {
    for trace in [
        "walk_run.ron",
        "toggling.ron",
        "circles.ron",
        "sharp_turns.ron",
    ] {
        let (steps, repeated) = steps_out_of_turn("games105.ron", trace);
        assert!(steps >= 18, "{trace}: {steps} steps");
        assert!(repeated.is_empty(), "{trace}: {repeated:?}");
    }
}

#[test]
fn footsteps_need_no_foot_locking() {
    // Without foot locking the toes are found by name and their contacts
    // computed the same way: the same footsteps.
    let locking = "    foot_locking: (\n        feet: [\"LeftToeBase\", \"RightToeBase\"],\n        release_distance: 0.25,\n        reach: 0.97,\n        blend_out: 0.2,\n    ),\n";
    let free = variant(&[(locking, "")]);
    assert!(free.definition().foot_locking().is_none());
    let locked = Controller::load(locomotion_path()).unwrap();
    for (a, b) in free
        .definition()
        .clips()
        .iter()
        .zip(locked.definition().clips())
    {
        assert_eq!(a.markers, b.markers, "{}", a.name);
    }
    let walk = &free.definition().clips()[1];
    assert_eq!(walk.markers.len(), 2);
}

#[test]
fn a_new_definition_drops_the_notifies_of_the_old() {
    let mut c = Controller::load(locomotion_path()).unwrap();
    let mut seen = false;
    for _ in 0..200 {
        c.tick(&forward());
        seen |= !c.notifies().is_empty();
    }
    assert!(
        seen && !c.notifies().is_empty(),
        "no footsteps kept to drop"
    );
    let def = Definition::load(locomotion_path()).unwrap();
    c.swap_definition(Arc::new(def));
    assert!(c.notifies().is_empty());
    // And it fires on with the new one.
    for _ in 0..120 {
        c.tick(&forward());
    }
    assert!(
        c.notifies()
            .iter()
            .any(|n| n.name(c.definition()) == FOOTSTEP_LEFT)
    );
}

#[test]
fn a_definition_built_in_code_carries_its_events() {
    let walk = std::fs::read_to_string(root().join("assets/walk.bvh")).unwrap();
    let def = clipgraph::machine::DefinitionBuilder::new("walk")
        .clip_with_events("walk", "walk.bvh", true, &[("swing", 0.5), ("land", 0.25)])
        .state("walk", "walk")
        .build(|_: &str| clipgraph::bvh::parse(&walk, "walk.bvh").map_err(|e| e.to_string()))
        .unwrap();
    let written: Vec<(&str, usize)> = def.clips()[0]
        .markers
        .iter()
        .filter(|m| !m.name.starts_with("footstep"))
        .map(|m| (m.name.as_str(), m.frame))
        .collect();
    assert_eq!(written, [("land", 15), ("swing", 30)]);
}
