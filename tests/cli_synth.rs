//! `clipgraph synth` from the command line: output, preview and exit codes.

use std::process::{Command, Output};

fn clipgraph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_clipgraph"))
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn synth_writes_a_clip_and_a_preview() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = dir.path().join("walk.bvh");
    let png = dir.path().join("walk.png");
    let out = clipgraph(&[
        "synth",
        "--gait",
        "walk",
        "--speed",
        "1.2",
        "--cycles",
        "3",
        "--fps",
        "30",
        "-o",
        bvh.to_str().unwrap(),
        "--preview",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let clip = clipgraph::bvh::read_file(&bvh).unwrap();
    let params =
        clipgraph::synth::GaitParams::new(clipgraph::synth::Gait::Walk, Some(1.2)).unwrap();
    let cycle = clipgraph::synth::Timing::new(&params, 30.0).cycle_frames;
    assert_eq!(clip.frame_count(), 3 * cycle);
    assert!((clip.fps() - 30.0).abs() < 1e-9);
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn bad_settings_are_usage_errors_and_bad_paths_input_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.bvh");
    let out = out.to_str().unwrap();
    for args in [
        vec!["synth", "--gait", "walk", "--speed", "9", "-o", out],
        vec!["synth", "--gait", "idle", "--speed", "1", "-o", out],
        vec!["synth", "--gait", "run", "--fps", "0", "-o", out],
        vec!["synth", "--gait", "run", "--cycles", "0", "-o", out],
        vec!["synth", "--gait", "hop", "-o", out],
    ] {
        let result = clipgraph(&args);
        assert_eq!(result.status.code(), Some(2), "{args:?}");
    }
    let missing = dir.path().join("no/such/dir/x.bvh");
    let result = clipgraph(&["synth", "--gait", "idle", "-o", missing.to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(1));
}
