//! Hostile inputs through the built binary: every one must be refused with
//! exit code 1 and a `FILE:LINE:COLUMN` message (or a size message) within
//! 2 s, never a signal, an abort or a hang. Big inputs are made in a
//! temporary folder at test time.

mod common;

use common::{STATES, controller_dir, locomotion, position};
use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// The most seconds one refusal may take.
const LIMIT: f64 = 2.0;

/// Runs the binary and checks that it exits with code 1 (not a signal)
/// within [`LIMIT`]; returns its standard error.
fn refused(args: &[&std::ffi::OsStr]) -> String {
    let start = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_clipgraph"))
        .args(args)
        .output()
        .unwrap();
    let seconds = start.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    eprintln!("{args:?}: {seconds:.3} s");
    assert_eq!(out.status.code(), Some(1), "{:?}: {err}", out.status);
    assert!(seconds < LIMIT, "took {seconds:.2} s: {err}");
    err
}

/// `check` on states-file text (with the test clips beside it) is refused
/// with `message` at the `n`-th occurrence of `needle`.
fn refused_at(text: &str, needle: &str, n: usize, message: &str) {
    let (_dir, path) = controller_dir(text);
    let err = refused(&["check".as_ref(), path.as_os_str()]);
    let (line, column) = position(text, needle, n);
    let place = format!("{}:{line}:{column}: ", path.display());
    assert!(
        err.lines()
            .any(|l| l.contains(&place) && l.contains(message)),
        "expected {place}{message} in:\n{}",
        &err[..err.len().min(2000)]
    );
}

fn with_walk_speed(speed: &str) -> String {
    STATES.replace(
        "\"walk\": (clip: \"walk\"),",
        &format!("\"walk\": (clip: \"walk\", speed: {speed}),"),
    )
}

fn with_top_level(field: &str) -> String {
    STATES.replacen("Controller(\n", &format!("Controller(\n    {field},\n"), 1)
}

#[test]
fn a_huge_speed_is_refused_where_it_is_written() {
    let text = with_walk_speed("1e30");
    refused_at(&text, "1e30", 0, "speed must be between 0.01 and 100");
}

#[test]
fn a_tiny_speed_is_refused_where_it_is_written() {
    let text = with_walk_speed("1e-13");
    refused_at(&text, "1e-13", 0, "speed must be between 0.01 and 100");
}

/// Found with the `states` fuzz target's finite-output check: clips at
/// `scale: 1e30` loaded, then foot locking's IK squared the leg lengths to
/// infinity and panicked on a NaN clamp.
#[test]
fn a_scale_outside_1e_6_to_1e6_is_refused_where_it_is_written() {
    for scale in ["1e30", "1e-30"] {
        let text = STATES.replace(
            "(file: \"walk.bvh\", looping: true)",
            &format!("(file: \"walk.bvh\", looping: true, scale: {scale})"),
        );
        refused_at(&text, scale, 0, "scale must be between 1e-6 and 1e6");
    }
}

#[test]
fn a_tick_rate_past_1000_is_refused() {
    let text = with_top_level("tick_rate: 10000");
    refused_at(&text, "10000", 0, "tick_rate must be between 1 and 1000");
}

#[test]
fn nan_and_negative_weights_are_refused() {
    let text = with_top_level("matching: (weights: (position: NaN, turning: -1.0))");
    refused_at(
        &text,
        "NaN",
        0,
        "weight position must be finite and 0 or more",
    );
    refused_at(
        &text,
        "-1.0",
        0,
        "weight turning must be finite and 0 or more",
    );
}

#[test]
fn matrices_over_the_states_files_budget_name_their_pair_and_size() {
    // At 1000 ticks a second the 2 s clips have 2001 frames and the 1 s run
    // 1001: 15.3 MiB for idle → walk, 7.6 MiB for walk → run.
    let text = with_top_level("tick_rate: 1000, memory_budget_mb: 40");
    refused_at(
        &text,
        "\"run\", when: Held",
        0,
        "similarity matrix of clips \"walk\" → \"run\" (2001 × 1001 frames) needs 7.6 MiB",
    );
}

#[test]
fn matrices_over_the_default_budget_are_refused_before_they_are_built() {
    // 275 s at 60 ticks a second: 16500-frame clips, 1038.6 MiB for
    // idle → walk alone.
    let (dir, path) = controller_dir(STATES);
    for (name, speed) in [("idle", 0.0), ("walk", 1.2)] {
        let long = locomotion(16_500, 60.0, speed, 1.0, 0.4);
        let file = dir.path().join(format!("{name}.bvh"));
        clipgraph::bvh::write_file(&long, file, &Default::default()).unwrap();
    }
    let err = refused(&["check".as_ref(), path.as_os_str()]);
    let pair = "\"idle\" → \"walk\" (16500 × 16500 frames) needs 1038.6 MiB";
    assert!(err.contains(pair), "{err}");
    assert!(
        err.contains("over the memory budget of 1024.0 MiB"),
        "{err}"
    );
}

/// The test clip `walk.bvh` of `dir` with its `Frame Time` line replaced.
fn set_frame_time(dir: &Path, frame_time: &str) {
    let file = dir.join("walk.bvh");
    let text = std::fs::read_to_string(&file).unwrap();
    let at = text.find("Frame Time:").unwrap();
    let end = at + text[at..].find('\n').unwrap();
    let edited = format!("{}Frame Time: {frame_time}{}", &text[..at], &text[end..]);
    std::fs::write(&file, edited).unwrap();
}

#[test]
fn huge_and_tiny_frame_times_are_refused_by_the_loader_and_resample() {
    for frame_time in ["1e30", "1e-30"] {
        let (dir, path) = controller_dir(STATES);
        set_frame_time(dir.path(), frame_time);
        let err = refused(&["check".as_ref(), path.as_os_str()]);
        let (line, column) = position(STATES, "\"walk.bvh\"", 0);
        assert!(
            err.contains(&format!(":{line}:{column}: cannot read clip")),
            "{err}"
        );
        assert!(err.contains("expected a Frame Time between"), "{err}");
        let bvh = dir.path().join("walk.bvh");
        let out = dir.path().join("out.bvh");
        let err = refused(&[
            "resample".as_ref(),
            bvh.as_os_str(),
            "--output".as_ref(),
            out.as_os_str(),
            "--fps".as_ref(),
            "30".as_ref(),
        ]);
        assert!(
            err.contains("walk.bvh:") && err.contains("Frame Time between"),
            "{err}"
        );
    }
}

#[test]
fn resampling_to_1e15_fps_is_a_size_error() {
    let (dir, _) = controller_dir(STATES);
    let bvh = dir.path().join("walk.bvh");
    let out = dir.path().join("out.bvh");
    let err = refused(&[
        "resample".as_ref(),
        bvh.as_os_str(),
        "--output".as_ref(),
        out.as_os_str(),
        "--fps".as_ref(),
        "1e15".as_ref(),
    ]);
    assert!(err.contains("over the 4096 MiB an edit may make"), "{err}");
    assert!(!out.exists());
}

#[test]
fn ten_thousand_states_are_checked_in_linear_time() {
    let states: String = (0..10_000)
        .map(|k| format!("        \"s{k}\": (clip: \"walk\"),\n"))
        .collect();
    let text = STATES.replace(
        "        \"idle\": (clip: \"idle\", root_motion: false),\n",
        &format!("        \"idle\": (clip: \"idle\", root_motion: false),\n{states}"),
    );
    refused_at(&text, "\"s0\"", 0, "state \"s0\" is unreachable");
    refused_at(&text, "\"s99\"", 0, "state \"s99\" is unreachable");
    refused_at(&text, "\"s100\"", 0, "and 9900 more unreachable states");
}

#[test]
fn deeply_nested_conditions_are_refused_at_the_nesting_limit() {
    let depth = 10_000;
    let nested = format!("{}Always{}", "Not(".repeat(depth), ")".repeat(depth));
    let text = STATES.replacen("when: Gt(\"speed\", 0.1)", &format!("when: {nested}"), 1);
    let (_dir, path) = controller_dir(&text);
    let err = refused(&["check".as_ref(), path.as_os_str()]);
    let prefix = format!("{}:", path.display());
    let rest = &err[err.find(&prefix).unwrap_or_else(|| panic!("{err}")) + prefix.len()..];
    let mut parts = rest.splitn(3, ':');
    let (line, column) = (parts.next().unwrap(), parts.next().unwrap());
    assert!(line.parse::<usize>().is_ok_and(|l| l > 0), "{err}");
    assert!(column.parse::<usize>().is_ok_and(|c| c > 0), "{err}");
    assert!(err.contains("recursion limit"), "{err}");
}

#[test]
fn a_100_mb_string_is_a_size_error() {
    let name = "a".repeat(100 << 20);
    let text = STATES.replace("initial: \"idle\"", &format!("initial: \"{name}\""));
    let (_dir, path) = controller_dir(&text);
    let err = refused(&["check".as_ref(), path.as_os_str()]);
    assert!(
        err.contains("the states file is 100.0 MiB, larger than the 4.0 MiB"),
        "{}",
        &err[..err.len().min(500)]
    );
}

#[test]
fn cycles_of_any_state_transitions_that_always_hold_are_refused() {
    let cycle = "(from: \"*\", to: \"walk\", when: Always),\n        (from: \"*\", to: \"run\", when: Always),\n    ],";
    let text = STATES.replacen("\n    ],", &format!("\n        {cycle}"), 1);
    refused_at(&text, "\"walk\", when: Always", 0, "form a cycle");
    let explicit = "(from: \"walk\", to: \"run\", when: Always),\n        (from: \"run\", to: \"walk\", when: Always),\n    ],";
    let text = STATES.replacen("\n    ],", &format!("\n        {explicit}"), 1);
    let (_dir, path) = controller_dir(&text);
    let err = refused(&["check".as_ref(), path.as_os_str()]);
    assert!(err.contains("form a cycle"), "{err}");
}

#[test]
fn a_clip_of_one_frame_is_refused() {
    let (dir, path) = controller_dir(STATES);
    let file = dir.path().join("walk.bvh");
    let text = std::fs::read_to_string(&file).unwrap();
    let motion = text.find("Frame Time:").unwrap();
    let first_row = motion + text[motion..].find('\n').unwrap() + 1;
    let row_end = first_row + text[first_row..].find('\n').unwrap() + 1;
    let header = text[..motion].replace("Frames: 121", "Frames: 1");
    let one = format!("{header}{}", &text[motion..row_end]);
    std::fs::write(&file, one).unwrap();
    let err = refused(&["check".as_ref(), path.as_os_str()]);
    let (line, column) = position(STATES, "\"walk.bvh\"", 0);
    assert!(err.contains(&format!(":{line}:{column}: ")), "{err}");
    assert!(err.contains("fewer than 2 frames"), "{err}");
}

#[test]
fn replaying_a_billion_ticks_to_a_file_is_refused_up_front() {
    let (dir, path) = controller_dir(STATES);
    let trace = dir.path().join("long.ron");
    let text = "Trace(tick_rate: 60, ticks: 1000000000, events: [(tick: 0, stick: (0.0, 1.0))])";
    std::fs::write(&trace, text).unwrap();
    let out = dir.path().join("out.bvh");
    let err = refused(&[
        "replay".as_ref(),
        path.as_os_str(),
        trace.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    assert!(
        err.contains("1000000000 ticks would write about 245.9 GiB"),
        "{err}"
    );
    assert!(err.contains("--allow-large-output"), "{err}");
    assert!(!out.exists());
    // A glTF is estimated from its binary channels: 16 bytes a joint a tick.
    let glb = dir.path().join("out.glb");
    let err = refused(&[
        "replay".as_ref(),
        path.as_os_str(),
        trace.as_os_str(),
        "-o".as_ref(),
        glb.as_os_str(),
    ]);
    assert!(err.contains("GiB of glTF"), "{err}");
    assert!(!glb.exists());
}

#[test]
fn a_billion_ticks_without_output_run_until_ctrl_c_then_stop_cleanly() {
    let (dir, path) = controller_dir(STATES);
    let trace = dir.path().join("long.ron");
    let text = "Trace(tick_rate: 60, ticks: 1000000000, events: [(tick: 0, stick: (0.0, 1.0))])";
    std::fs::write(&trace, text).unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_clipgraph"))
        .args(["replay".as_ref(), path.as_os_str(), trace.as_os_str()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Let it load and run for a while, then interrupt it as Ctrl-C does.
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let start = Instant::now();
    let out = child.wait_with_output().unwrap();
    let seconds = start.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{:?}: {stderr}", out.status);
    assert!(seconds < LIMIT, "took {seconds:.2} s to stop");
    assert!(stdout.contains("hash: "), "{stdout}");
    assert!(
        stderr.contains("interrupted after") && stderr.contains("of 1000000000 ticks"),
        "{stderr}"
    );
}
