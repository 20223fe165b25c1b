//! Bad states files: every problem reported at once, each with its message
//! and its FILE:LINE:COLUMN.

mod common;

use clipgraph::machine::Controller;
use clipgraph::machine::load::load_source;
use common::{STATES, assert_reported, controller_dir, position};
use std::path::Path;
use std::process::Command;

/// Loads `text` (with the test clips beside it) and returns its diagnostics
/// as `(line, column, message)`.
fn problems(text: &str) -> Vec<(usize, usize, String)> {
    let (dir, path) = controller_dir(text);
    let err = load_source(&path, text).expect_err("the file is bad");
    drop(dir);
    err.0
        .into_iter()
        .map(|d| (d.line, d.column, d.message))
        .collect()
}

#[test]
fn the_test_file_itself_loads() {
    let (_dir, path) = controller_dir(STATES);
    let c = Controller::load(&path).unwrap();
    assert_eq!(c.state_name(), "idle");
}

#[test]
fn unknown_names_are_reported_with_a_suggestion_and_their_place() {
    let text = STATES
        .replace("(clip: \"run\")", "(clip: \"rnu\")")
        .replace("to: \"walk\", when: Gt", "to: \"wakl\", when: Gt")
        .replace("initial: \"idle\"", "initial: \"jump\"");
    let found = problems(&text);
    assert_reported(
        &found,
        position(&text, "\"rnu\"", 0),
        "unknown clip \"rnu\"; did you mean \"run\"?",
    );
    assert_reported(
        &found,
        position(&text, "\"wakl\"", 0),
        "unknown state \"wakl\"; did you mean \"walk\"?",
    );
    assert_reported(
        &found,
        position(&text, "\"jump\"", 0),
        "unknown state \"jump\"; known: \"idle\", \"walk\", \"run\"",
    );
}

#[test]
fn every_problem_is_reported_at_once() {
    let text = STATES
        .replace(
            "halflife: 0.1),\n         search: (look_ahead: 0.3, wait",
            "halflife: 0.0),\n         search: (look_ahead: -0.5, wait",
        )
        .replace("Crossfade(duration: 0.3)", "Crossfade(duration: -0.3)")
        .replace("entry: (0.0, 0.5)", "entry: (0.0, 5.0)")
        .replace("when: Not(Held(\"run\"))", "when: Not(Held(\"sprint\"))")
        .replace("\"run\": Button(\"run\")", "\"run\": Button(\"runn\")")
        .replace(
            "(file: \"idle.bvh\", looping: true)",
            "(file: \"idle.bvh\", looping: true, trim: (0.5, 9.0))",
        );
    let found = problems(&text);
    assert_reported(
        &found,
        position(&text, "0.0),\n         search", 0),
        "halflife must be positive, found 0",
    );
    assert_reported(
        &found,
        position(&text, "-0.5", 0),
        "max_wait must be 0 or more seconds, found -0.5",
    );
    assert_reported(
        &found,
        position(&text, "-0.3", 0),
        "crossfade duration must be positive, found -0.3",
    );
    assert_reported(
        &found,
        position(&text, "5.0)", 0),
        "entry end 5 s is outside the target clip \"run\" (0 to 1.000 s)",
    );
    assert_reported(
        &found,
        position(&text, "\"sprint\"", 0),
        "parameter \"sprint\" is used but never bound",
    );
    assert_reported(
        &found,
        position(&text, "\"runn\"", 0),
        "button \"runn\" is never bound (add it under bindings.buttons); did you mean \"run\"?",
    );
    assert_reported(
        &found,
        position(&text, "9.0", 0),
        "trim end 9 s is past the clip's end (2.000 s)",
    );
    assert_eq!(found.len(), 7, "{found:#?}");
}

#[test]
fn dead_blends_need_positive_times() {
    let text = STATES.replace("blend: Cut", "blend: Dead(duration: 0.2, halflife: 0.0)");
    let found = problems(&text);
    assert_eq!(found.len(), 1, "{found:#?}");
    assert_reported(
        &found,
        position(&text, "0.0)", 0),
        "halflife must be positive, found 0",
    );
}

#[test]
fn unreachable_states_are_reported() {
    let text = STATES.replace(
        "(from: \"walk\", to: \"run\", when: Held(\"run\")",
        "(from: \"run\", to: \"run\", when: Held(\"run\")",
    );
    let found = problems(&text);
    assert_eq!(found.len(), 1, "{found:#?}");
    assert_reported(
        &found,
        position(&text, "\"run\": (clip", 0),
        "state \"run\" is unreachable: no chain of transitions leads to it from the initial state \"idle\"",
    );
}

#[test]
fn missing_clips_and_mismatched_skeletons_are_reported() {
    let (dir, _) = controller_dir(STATES);
    let other = common::locomotion(91, 60.0, 1.0, 1.0, 0.3);
    let renamed = clipgraph::Skeleton {
        names: common::NAMES
            .iter()
            .map(|n| n.replace("lKnee", "leftKnee"))
            .collect(),
        ..(**other.skeleton()).clone()
    };
    let (_, ft, roots, rotations, translations) = other.into_parts();
    let clip = clipgraph::Clip::new(
        std::sync::Arc::new(renamed),
        ft,
        roots,
        rotations,
        translations,
    )
    .unwrap();
    clipgraph::bvh::write_file(&clip, dir.path().join("other.bvh"), &Default::default()).unwrap();
    let text = STATES
        .replace("(file: \"walk.bvh\"", "(file: \"gone.bvh\"")
        .replace("(file: \"run.bvh\"", "(file: \"other.bvh\"");
    let path = dir.path().join("bad.ron");
    let err = load_source(&path, &text).unwrap_err();
    let found: Vec<_> = err
        .0
        .iter()
        .map(|d| (d.line, d.column, d.message.clone()))
        .collect();
    assert_reported(
        &found,
        position(&text, "\"gone.bvh\"", 0),
        "clip file not found: ",
    );
    assert_reported(
        &found,
        position(&text, "\"other.bvh\"", 0),
        "clip skeleton does not match the controller's (the first clip's) after the joint map: skeletons do not match: missing joints: lKnee; extra joints: leftKnee",
    );
    // A joint map fixes it.
    let fixed = text.replace(
        "(file: \"other.bvh\", looping: true)",
        "(file: \"other.bvh\", looping: true, joint_map: {\"leftKnee\": \"lKnee\"})",
    );
    let err = load_source(&path, &fixed).unwrap_err();
    assert_eq!(err.0.len(), 1, "{err}");
    assert!(err.to_string().contains("gone.bvh"));
}

#[test]
fn syntax_and_unknown_fields_come_with_ron_positions() {
    let text = STATES.replace("root_motion: false", "root_motion: false, colour: 3");
    let found = problems(&text);
    assert_eq!(found.len(), 1);
    let (line, column) = position(&text, "colour", 0);
    assert_eq!(found[0].0, line);
    assert!(found[0].1 >= column.saturating_sub(1), "{found:?}");
    assert!(found[0].2.contains("colour"), "{found:?}");
}

#[test]
fn misspelt_matching_weights_are_errors() {
    let text = STATES.replace(
        "initial: \"idle\",",
        "initial: \"idle\",\n    matching: (weights: (positoin: 2.0)),",
    );
    let found = problems(&text);
    assert_eq!(found.len(), 1, "{found:#?}");
    assert!(found[0].2.contains("positoin"), "{found:?}");
    assert_eq!(found[0].0, position(&text, "positoin", 0).0);
    let good = STATES.replace("initial: \"idle\",", "initial: \"idle\",\n    matching: (metric: PointCloud(window: 5), weights: (position: 2.0)),");
    let (_dir, path) = controller_dir(&good);
    let c = Controller::load(&path).unwrap();
    assert_eq!(c.definition().matching().weights.position, 2.0);
    assert_eq!(c.definition().matching().weights.velocity, 1.0);
}

#[test]
fn an_absent_mocap_folder_is_named_in_the_error() {
    let dir = tempfile::tempdir().unwrap();
    let states = dir.path().join("m.ron");
    let text = STATES.replace(
        "(file: \"idle.bvh\"",
        "(file: \"${CLIPGRAPH_MOCAP_DIR}/games105/idle.bvh\"",
    );
    std::fs::write(&states, &text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_clipgraph"))
        .arg("check")
        .arg(&states)
        .env("CLIPGRAPH_MOCAP_DIR", dir.path().join("nowhere"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let (line, column) = position(&text, "\"${CLIPGRAPH", 0);
    assert!(
        stderr.contains(&format!("m.ron:{line}:{column}: clip file not found")),
        "{stderr}"
    );
    assert!(
        stderr.contains("the shared mocap clips are absent")
            && stderr.contains("set CLIPGRAPH_MOCAP_DIR"),
        "{stderr}"
    );
    assert!(Path::new(&states).exists());
}

#[test]
fn foot_locking_problems_are_reported_at_their_place() {
    // The test rig's legs are hip → knee, with nothing below the knee: no
    // joint of it has an ankle, a knee and a hip above it.
    let text = STATES.replace(
        "    initial: \"idle\",",
        "    initial: \"idle\",\n    foot_locking: (feet: [\"lKnee\", \"lHeel\"], reach: 1.5, blend_out: -0.2),",
    );
    let found = problems(&text);
    assert_reported(
        &found,
        position(&text, "\"lKnee\"", 0),
        "foot \"lKnee\" needs an ankle, a knee and a hip above it",
    );
    assert_reported(
        &found,
        position(&text, "\"lHeel\"", 0),
        "unknown joint \"lHeel\"",
    );
    assert_reported(
        &found,
        position(&text, "1.5", 0),
        "reach (a fraction of the leg) must be above 0.5 and at most 1, found 1.5",
    );
    assert_reported(
        &found,
        position(&text, "-0.2", 0),
        "blend_out (seconds) must be above 0 and at most 10, found -0.2",
    );
}
