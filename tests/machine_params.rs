//! The game's parameters (floats, bools, triggers) end to end, on
//! `tests/states/params.ron` (the project's own clips): a trace that sets
//! them replays to the same hash twice, baked or not (and, in `.ci/run`, in
//! release as in debug); triggers are consumed by the transition they fire
//! or cleared at the end of the tick; handles and names refuse what does
//! not fit; validation reports every misuse with `FILE:LINE:COLUMN`.

mod common;

use clipgraph::machine::replay::{ReplayOptions, ReplayOutput, replay, replay_trace};
use clipgraph::machine::{
    Controller, Definition, InputFrame, ParamError, ParameterKind, Trace, TraceRecorder,
};
use glam::Vec2;
use std::path::PathBuf;
use std::sync::Arc;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn states() -> PathBuf {
    root().join("tests/states/params.ron")
}

/// The golden hash of `tests/traces/params.ron` on the test controller.
const PARAMS_HASH: &str = "6d704b2fb5dbdc68";

/// Replays a trace under `tests/traces/` with its parameters.
fn replay_file(def: &Arc<Definition>, trace: &str) -> ReplayOutput {
    let path = root().join("tests/traces").join(trace);
    let player = Trace::load(&path)
        .unwrap()
        .player_for(def, &path.display().to_string())
        .unwrap();
    let mut c = Controller::new(Arc::clone(def));
    replay_trace(&mut c, player, ReplayOptions::default()).unwrap()
}

/// The states entered, with their ticks.
fn visits(out: &ReplayOutput) -> Vec<(&str, u64)> {
    out.timeline
        .iter()
        .filter(|e| e.event == "started" && e.from != e.to)
        .map(|e| (e.to.as_str(), e.tick))
        .collect()
}

#[test]
fn a_trace_with_params_and_triggers_replays_to_the_same_hash_twice() {
    let def = Arc::new(Definition::load(states()).unwrap());
    let out = replay_file(&def, "params.ron");
    // The bool sprints (150) and stops (270), the trigger turns (fired at
    // 390, it waits for its best frame; back after its 0.8 s), the float runs (540) and walks (660); the trigger
    // fired while idle (820) changes nothing.
    let found = visits(&out);
    let expected = [
        ("walk", 30),
        ("run", 150),
        ("walk", 270),
        ("turn_left", 411),
        ("walk", 460),
        ("run", 540),
        ("walk", 660),
        ("idle", 760),
    ];
    assert_eq!(found.len(), expected.len(), "{found:?}");
    for ((state, tick), (want, at)) in found.iter().zip(expected) {
        assert_eq!(*state, want, "{found:?}");
        assert!(tick.abs_diff(at) <= 8, "{found:?}");
    }
    assert_eq!(out.hash.hex(), replay_file(&def, "params.ron").hash.hex());
    assert_eq!(out.hash.hex(), PARAMS_HASH);
    // A baked copy replays to the same hash.
    let baked = Arc::new(Definition::from_baked_bytes(&def.to_baked_bytes()).unwrap());
    assert_eq!(replay_file(&baked, "params.ron").hash.hex(), PARAMS_HASH);
}

#[test]
fn parameter_values_reach_the_hash_only_when_the_definition_has_them() {
    let def = Arc::new(Definition::load(states()).unwrap());
    // The same stick and buttons without the trace's parameters: another
    // motion, so another hash.
    let trace = Trace::load(&root().join("tests/traces/params.ron")).unwrap();
    let mut plain = trace.clone();
    for e in &mut plain.events {
        e.params.clear();
        e.triggers.clear();
    }
    let inputs = plain.player(&def.button_names(), 60.0).unwrap();
    let mut c = Controller::new(Arc::clone(&def));
    let out = replay(&mut c, inputs, ReplayOptions::default());
    assert_ne!(out.hash.hex(), PARAMS_HASH);
    // A trace that sets parameters needs the definition to play.
    let err = trace.player(&def.button_names(), 60.0).unwrap_err();
    assert!(err.to_string().contains("Trace::player_for"), "{err}");
}

/// Fires `turn` after `ticks` ticks of walking and ticks until the turn
/// starts; returns the ticks it waited as a pending transition. While it
/// waits the trigger stays set; starting consumes it.
fn turn_after(def: &Arc<Definition>, ticks: usize) -> usize {
    let mut c = Controller::new(Arc::clone(def));
    let forward = InputFrame::new(Vec2::Y, Default::default());
    for _ in 0..ticks {
        c.tick(&forward);
    }
    assert_eq!(c.state_name(), "walk");
    let turn = def.trigger("turn").unwrap().index();
    c.fire_trigger("turn").unwrap();
    assert_eq!(c.parameters()[turn], 1.0);
    let mut waited = 0;
    for _ in 0..30 {
        c.tick(&forward);
        if c.state_name() == "turn_left" {
            break;
        }
        // Not started yet: it waits for its source frame, and the trigger
        // stays set so that its condition keeps holding.
        let pending = c
            .pending_transition()
            .expect("the trigger requested the turn");
        assert_eq!(def.states()[pending.to].name, "turn_left");
        assert_eq!(c.parameters()[turn], 1.0);
        waited += 1;
    }
    assert_eq!(c.state_name(), "turn_left");
    assert_eq!(c.parameters()[turn], 0.0, "starting the turn consumes it");
    // Consumed: back in the walk, it does not turn again.
    for _ in 0..120 {
        c.tick(&forward);
    }
    assert_eq!(c.state_name(), "walk");
    waited
}

#[test]
fn a_trigger_waits_with_its_pending_transition_and_is_consumed_when_it_starts() {
    let def = Arc::new(Definition::load(states()).unwrap());
    // Fired at each phase of the walk cycle, the turn sometimes starts at
    // once and sometimes waits for a better source frame.
    let waits: Vec<usize> = (90..154).step_by(3).map(|t| turn_after(&def, t)).collect();
    assert!(waits.iter().any(|&w| w > 0), "never waited: {waits:?}");
    assert!(waits.contains(&0), "always waited: {waits:?}");
}

#[test]
fn a_trigger_that_fires_nothing_is_cleared_at_the_end_of_its_tick() {
    let mut c = Controller::load(states()).unwrap();
    let turn = c.definition().trigger("turn").unwrap();
    // Idle reads no trigger: the one fired now is gone after one tick...
    c.fire_trigger(turn).unwrap();
    c.tick(&InputFrame::NEUTRAL);
    assert_eq!(c.parameters()[turn.index()], 0.0);
    // ...so walking afterwards never turns.
    let forward = InputFrame::new(Vec2::Y, Default::default());
    for _ in 0..200 {
        c.tick(&forward);
        assert_ne!(c.state_name(), "turn_left");
    }
}

#[test]
fn bools_and_floats_hold_until_set_again() {
    let mut c = Controller::load(states()).unwrap();
    let forward = InputFrame::new(Vec2::Y, Default::default());
    for _ in 0..90 {
        c.tick(&forward);
    }
    assert_eq!(c.state_name(), "walk");
    let pace = c.definition().float_parameter("pace").unwrap();
    c.set_float(pace, 0.9).unwrap();
    for _ in 0..30 {
        c.tick(&forward);
    }
    assert_eq!(c.state_name(), "run");
    assert_eq!(c.parameters()[pace.index()], 0.9);
    c.set_float("pace", 0.1).unwrap();
    c.set_bool("sprint", true).unwrap();
    for _ in 0..60 {
        c.tick(&forward);
    }
    assert_eq!(c.state_name(), "run", "sprint keeps it running");
    c.set_bool("sprint", false).unwrap();
    for _ in 0..30 {
        c.tick(&forward);
    }
    assert_eq!(c.state_name(), "walk");
}

#[test]
fn names_and_handles_refuse_what_does_not_fit() {
    let def = Arc::new(Definition::load(states()).unwrap());
    let mut c = Controller::new(Arc::clone(&def));
    let unknown = c.set_float("aim", 0.5).unwrap_err();
    assert!(
        matches!(&unknown, ParamError::Unknown { name, known } if name == "aim" && known.contains("pace")),
        "{unknown}"
    );
    let err = c.set_float("sprint", 1.0).unwrap_err();
    assert_eq!(
        err,
        ParamError::WrongType {
            name: "sprint".into(),
            expected: ParameterKind::Float,
            found: ParameterKind::Bool
        }
    );
    assert_eq!(
        err.to_string(),
        "parameter \"sprint\" is a bool, not a float"
    );
    assert!(matches!(
        c.fire_trigger("pace"),
        Err(ParamError::WrongType { .. })
    ));
    assert!(matches!(
        c.set_bool("turn", true),
        Err(ParamError::WrongType { .. })
    ));
    // Derived parameters belong to the input.
    assert!(matches!(
        c.set_bool("run", true),
        Err(ParamError::Derived { .. })
    ));
    assert!(matches!(
        c.set_float("speed", 1.0),
        Err(ParamError::Derived { .. })
    ));
    assert!(matches!(
        c.set_float("pace", f32::NAN),
        Err(ParamError::NotFinite { .. })
    ));
    // Out of range: clamped into 0..1.
    c.set_float("pace", -3.0).unwrap();
    let pace = def.float_parameter("pace").unwrap();
    assert_eq!(c.parameters()[pace.index()], 0.0);
    c.set_float(pace, 7.0).unwrap();
    assert_eq!(c.parameters()[pace.index()], 1.0);
    assert!(def.bool_parameter("pace").is_err() && def.trigger("sprint").is_err());
    // A handle from another definition (one loaded again) is refused.
    let other = Definition::load(states()).unwrap();
    let stale = other.float_parameter("pace").unwrap();
    assert_eq!(
        c.set_float(stale, 0.5),
        Err(ParamError::StaleHandle {
            index: stale.index()
        })
    );
    // Defaults at the start; a swap keeps the values of the same names.
    let fresh = Controller::new(Arc::clone(&def));
    let sprint = def.bool_parameter("sprint").unwrap();
    assert_eq!(fresh.parameters()[sprint.index()], 0.0);
    c.set_bool(sprint, true).unwrap();
    c.swap_definition(Arc::new(other));
    assert_eq!(c.parameters()[sprint.index()], 1.0);
    assert_eq!(c.parameters()[pace.index()], 1.0);
}

/// Line and column (from 1) of the `nth` occurrence of `needle`.
fn position_of(text: &str, needle: &str, nth: usize) -> (usize, usize) {
    let at = text
        .match_indices(needle)
        .nth(nth)
        .unwrap_or_else(|| panic!("{needle} not in the text"))
        .0;
    let line = text[..at].matches('\n').count() + 1;
    let column = at - text[..at].rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

#[test]
fn a_trace_naming_an_unknown_or_mistyped_parameter_is_an_error_at_its_place() {
    let def = Definition::load(states()).unwrap();
    let text = "Trace(\n    tick_rate: 60,\n    ticks: 10,\n    events: [\n        (tick: 0, stick: (0.0, 0.0), params: {\"pace\": 0.5, \"aim\": 0.5}),\n    ],\n)\n";
    let trace = Trace::parse(text, "t.ron").unwrap();
    let err = trace.player_for(&def, "t.ron").unwrap_err().to_string();
    let (line, column) = position_of(text, "\"aim\"", 0);
    assert!(
        err.starts_with(&format!("t.ron:{line}:{column}: unknown parameter \"aim\"")),
        "{err}"
    );
    for (bad, message) in [
        ("params: {\"sprint\": 0.5}", "is a bool: set it to 0 or 1"),
        ("params: {\"pace\": 1.5}", "outside its range 0 to 1"),
        (
            "params: {\"turn\": 1.0}",
            "is a trigger: fire it with triggers",
        ),
        ("params: {\"speed\": 1.0}", "derived from input"),
        ("triggers: [\"sprint\"]", "is a bool, not a trigger"),
        ("triggers: [\"jump\"]", "unknown parameter \"jump\""),
    ] {
        let text = format!(
            "Trace(tick_rate: 60, ticks: 10, events: [\n (tick: 0, stick: (0.0, 0.0), buttons: [\"run\"]),\n (tick: 5, stick: (0.0, 0.0), {bad}),\n])"
        );
        let trace = Trace::parse(&text, "t.ron").unwrap();
        let err = trace.player_for(&def, "t.ron").unwrap_err().to_string();
        let name = bad.split('"').nth(1).unwrap();
        let (line, column) = position_of(&text, &format!("\"{name}\""), 0);
        assert!(
            err.starts_with(&format!("t.ron:{line}:{column}: ")) && err.contains(message),
            "{bad}: {err}"
        );
    }
}

#[test]
fn traces_with_params_write_back_and_record_as_they_read() {
    let text = "Trace(\n    tick_rate: 60,\n    ticks: 4,\n    events: [\n        (tick: 0, stick: (0.0, 1.0), params: {\"pace\": 0.25, \"sprint\": 1.0}),\n        (tick: 2, stick: (0.0, 1.0), triggers: [\"turn\"]),\n    ],\n)\n";
    let trace = Trace::parse(text, "t.ron").unwrap();
    assert_eq!(trace.to_ron(), text);
    let def = Arc::new(Definition::load(states()).unwrap());
    // Recording the same input and parameters gives the same trace.
    let mut rec = TraceRecorder::new(&def.button_names(), 60);
    let forward = InputFrame::new(Vec2::Y, Default::default());
    rec.set_param("pace", 0.25);
    rec.set_param("sprint", 1.0);
    rec.record(&forward);
    rec.record(&forward);
    rec.fire("turn");
    rec.record(&forward);
    rec.record(&forward);
    assert_eq!(rec.trace().to_ron(), text);
    // Played: the values set at tick 0 persist, the trigger fires once.
    let mut player = trace.player_for(&def, "t.ron").unwrap();
    let mut c = Controller::new(Arc::clone(&def));
    let (pace, turn) = (
        def.float_parameter("pace").unwrap().index(),
        def.trigger("turn").unwrap().index(),
    );
    let mut fired = Vec::new();
    while let Some(input) = player.next_tick(&mut c).unwrap() {
        fired.push(c.parameters()[turn]);
        assert_eq!(c.parameters()[pace], 0.25);
        c.tick(&input);
    }
    assert_eq!(fired, [0.0, 0.0, 1.0, 0.0]);
}

/// The states file with `from` replaced by `to`, loaded from memory as
/// `params.ron`; the clips come from the assets folder.
fn load_edited(edits: &[(&str, &str)]) -> (String, String) {
    let mut text = std::fs::read_to_string(states()).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
    }
    let err = clipgraph::machine::load::load_source(&states(), &text).unwrap_err();
    (text, err.to_string())
}

#[test]
fn misused_parameters_are_all_reported_with_their_places() {
    let (text, err) = load_edited(&[
        // A bool compared with a number.
        (
            "Gt(\"speed\", 0.1), Or([Held",
            "Gt(\"sprint\", 0.1), Or([Held",
        ),
        // A trigger tested as a bool, a float as a trigger.
        ("Not(Is(\"sprint\"))", "Not(Is(\"turn\"))"),
        ("when: Triggered(\"turn\")", "when: Triggered(\"pace\")"),
        // A parameter nobody declared.
        ("Lt(\"pace\", 0.8)", "Lt(\"paec\", 0.8)"),
        // A default outside the range, a duplicate name, a name of a button.
        ("Float(default: 0.0,", "Float(default: 2.0,"),
        (
            "\"turn\": Trigger,",
            "\"turn\": Trigger,\n        \"sprint\": Trigger,\n        \"other\": Bool(),\n        \"lean\": Float(min: 1.0, max: -1.0),",
        ),
        // A float bound to a key.
        ("\"turn\": [Key(\"Space\")", "\"pace\": [Key(\"Space\")"),
    ]);
    let file = states().display().to_string();
    let at = |needle: &str, nth: usize, message: &str| {
        let (line, column) = position_of(&text, needle, nth);
        let prefix = format!("{file}:{line}:{column}: ");
        assert!(
            err.lines()
                .any(|l| l.starts_with(&prefix) && l.contains(message)),
            "no {prefix}…{message} in\n{err}"
        );
    };
    at(
        "\"sprint\", 0.1",
        0,
        "is a bool but is compared with a number here; test it with Is(\"sprint\")",
    );
    at(
        "\"turn\"))",
        0,
        "is a trigger but is tested as a bool here; test it with Triggered(\"turn\")",
    );
    at("\"pace\")", 0, "is a float but is tested as a trigger here");
    at(
        "\"paec\"",
        0,
        "is used but never bound (declare it under parameters); did you mean \"pace\"?",
    );
    at(
        "2.0",
        0,
        "the default 2 of parameter \"pace\" is outside its range 0 to 1",
    );
    at(
        "\"sprint\": Trigger",
        0,
        "parameter \"sprint\" is defined twice",
    );
    at("-1.0", 0, "parameter \"lean\" has max -1 below its min 1");
    at(
        "\"pace\": [Key",
        0,
        "parameter \"pace\" is a float; keys bind only",
    );
    assert_eq!(err.lines().count(), 8, "{err}");
    // A game parameter named like a button.
    let (text, err) = load_edited(&[
        (
            "\"turn\": Trigger,",
            "\"turn\": Trigger,\n        \"hop\": Bool(),",
        ),
        ("\"run\": [Key", "\"hop\": [],\n            \"run\": [Key"),
    ]);
    let (line, column) = position_of(&text, "\"hop\": Bool", 0);
    assert_eq!(
        err,
        format!(
            "{file}:{line}:{column}: parameter \"hop\" has the name of a button, which is input the tick derives; give the game's parameter a name of its own"
        )
    );
}

#[test]
fn check_prints_the_parameters() {
    let states = states();
    let (code, out, err) = common::run_cli(&["check".as_ref(), states.as_os_str()]);
    assert_eq!(code, 0, "{err}");
    for line in [
        "parameters:",
        "  speed        float   stick magnitude",
        "  run          bool    button \"run\"",
        "  pace         float   set by the game, default 0, range 0 to 1",
        "  sprint       bool    set by the game, default off; pressed by KeyC, North",
        "  turn         trigger fired by the game; pressed by Space, South",
    ] {
        assert!(out.contains(line), "{line}\n{out}");
    }
    let trace = root().join("tests/traces/params.ron");
    let (code, out, err) = common::run_cli(&[
        "replay".as_ref(),
        states.as_os_str(),
        trace.as_os_str(),
        "--hash".as_ref(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.trim(), format!("hash: {PARAMS_HASH}"));
}

#[test]
fn a_definition_built_in_code_declares_and_tests_parameters() {
    use clipgraph::blend::InertializeConfig;
    use clipgraph::machine::{BlendSpec, DefinitionBuilder, When};
    let asset = |file: &str| {
        clipgraph::bvh::read_file(root().join("assets").join(file)).map_err(|e| e.to_string())
    };
    let spring = BlendSpec::Inertialize(InertializeConfig::spring(0.1));
    let builder = DefinitionBuilder::new("idle")
        .clip("idle", "idle.bvh", true)
        .clip("walk", "walk.bvh", true)
        .float("pace", 0.0, Some((0.0, 2.0)))
        .bool("go", false)
        .trigger("stop")
        .state_in_place("idle", "idle")
        .state("walk", "walk")
        .transition(
            Some("idle"),
            "walk",
            When::And(vec![When::Is("go".into()), When::Gt("pace".into(), 0.5)]),
            spring,
        )
        .transition(Some("walk"), "idle", When::Triggered("stop".into()), spring);
    let def = Arc::new(builder.build(asset).unwrap());
    let mut c = Controller::new(Arc::clone(&def));
    c.set_float("pace", 1.0).unwrap();
    c.set_bool("go", true).unwrap();
    for _ in 0..30 {
        c.tick(&InputFrame::NEUTRAL);
    }
    assert_eq!(c.state_name(), "walk");
    c.set_bool("go", false).unwrap();
    c.fire_trigger("stop").unwrap();
    for _ in 0..30 {
        c.tick(&InputFrame::NEUTRAL);
    }
    assert_eq!(c.state_name(), "idle");
    // Misuse is reported as in a file, in the builder's text.
    let err = DefinitionBuilder::new("idle")
        .clip("idle", "idle.bvh", true)
        .trigger("stop")
        .state_in_place("idle", "idle")
        .state_in_place("other", "idle")
        .transition(Some("idle"), "other", When::Gt("stop".into(), 0.5), spring)
        .build(asset)
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("<builder>:")
            && err.contains("parameter \"stop\" is a trigger but is compared with a number"),
        "{err}"
    );
}
