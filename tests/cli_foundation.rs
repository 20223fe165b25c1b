//! The foundation commands through the real binary: exit codes, output
//! formats and end-to-end conversions.

use std::path::Path;
use std::process::{Command, Output};

const SAMPLE: &str = "HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Chest
\t{
\t\tOFFSET 0 10 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 5 0
\t\t}
\t}
}
MOTION
Frames: 3
Frame Time: 0.0333333
0 90 0 0 0 0 0 0 0
0 90 10 0 0 0 90 0 0
0 90 20 0 0 0 0 0 0
";

fn clipgraph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_clipgraph"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn sample(dir: &Path) -> String {
    let path = dir.join("sample.bvh");
    std::fs::write(&path, SAMPLE).unwrap();
    path.display().to_string()
}

fn stdout(out: &Output) -> String {
    String::from_utf8(out.stdout.clone()).unwrap()
}

#[test]
fn inspect_json_has_the_documented_keys() {
    let dir = tempfile::tempdir().unwrap();
    let out = clipgraph(&["inspect", &sample(dir.path()), "--json"]);
    assert!(out.status.success());
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    for key in [
        "joints",
        "end_sites",
        "frames",
        "frame_time",
        "duration",
        "height",
        "up_guess",
        "unit_guess",
    ] {
        assert!(json.get(key).is_some(), "missing {key}");
    }
    assert_eq!(json["frames"], 3);
    assert_eq!(json["joints"].as_array().unwrap().len(), 2);
    assert_eq!(json["end_sites"][0], "Chest/end");
    assert_eq!(json["height"], 15.0);
}

#[test]
fn inspect_text_shows_the_tree_with_channel_orders() {
    let dir = tempfile::tempdir().unwrap();
    let text = stdout(&clipgraph(&["inspect", &sample(dir.path())]));
    assert!(
        text.contains("Hips [Xposition Yposition Zposition Zrotation Xrotation Yrotation]"),
        "{text}"
    );
    assert!(
        text.contains("    Chest [Zrotation Xrotation Yrotation]"),
        "{text}"
    );
    assert!(text.contains("frames: 3"), "{text}");
}

#[test]
fn fk_prints_world_positions_in_a_half_open_range() {
    let dir = tempfile::tempdir().unwrap();
    let file = sample(dir.path());
    let out = clipgraph(&["fk", &file, "--frames", "1..2", "--end-sites"]);
    assert!(out.status.success());
    let text = stdout(&out);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "frame,joint,x,y,z");
    assert_eq!(lines.len(), 4, "{text}");
    assert_eq!(lines[1], "1,Hips,0,90,10");
    assert_eq!(lines[2], "1,Chest,0,100,10");
    // The chest turned 90° about Z, so its bone tip points along −X.
    let tip: Vec<f64> = lines[3]
        .split(',')
        .skip(2)
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(lines[3].starts_with("1,Chest/end,"));
    assert!(
        (tip[0] + 5.0).abs() < 1e-5 && (tip[1] - 100.0).abs() < 1e-5,
        "{text}"
    );
    let rest = stdout(&clipgraph(&["fk", &file, "--rest"]));
    assert_eq!(rest.lines().nth(2).unwrap(), "0,Chest,0,10,0");
}

#[test]
fn exit_codes_distinguish_bad_input_from_bad_usage() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.bvh");
    std::fs::write(&bad, SAMPLE.replace("Frames: 3", "Frames: 4")).unwrap();
    let out = clipgraph(&["inspect", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("bad.bvh:22:1: expected 4 frames"), "{err}");
    let missing = clipgraph(&["inspect", "no/such/file.bvh"]);
    assert_eq!(missing.status.code(), Some(1));
    assert_eq!(clipgraph(&["inspect"]).status.code(), Some(2));
    assert_eq!(
        clipgraph(&["fk", &sample(dir.path()), "--frames", "2..9"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(clipgraph(&["no-such-command"]).status.code(), Some(2));
}

#[test]
fn convert_scales_turns_and_reorders() {
    let dir = tempfile::tempdir().unwrap();
    let file = sample(dir.path());
    let out_path = dir.path().join("out.bvh");
    let out = out_path.to_str().unwrap();
    let status = clipgraph(&[
        "convert", &file, "-o", out, "--scale", "0.01", "--up", "z", "--order", "XYZ",
    ]);
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let clip = clipgraph::bvh::read_file(&out_path).unwrap();
    assert_eq!(
        clip.skeleton().channels[1].rotation_order(),
        Some(clipgraph::rotation::RotationOrder::XYZ)
    );
    // Z-up (0, 90, 0) becomes Y-up (0, 0, −0.9) after scaling by 0.01.
    assert!(
        clip.root_position(0)
            .abs_diff_eq(glam::DVec3::new(0.0, 0.0, -0.9), 1e-6)
    );
    let resampled = dir.path().join("fast.bvh");
    let status = clipgraph(&[
        "convert",
        &file,
        "-o",
        resampled.to_str().unwrap(),
        "--fps",
        "60",
    ]);
    assert!(status.status.success());
    let fast = clipgraph::bvh::read_file(&resampled).unwrap();
    assert_eq!(
        fast.frame_count(),
        5,
        "two 30 fps intervals become four at 60 fps"
    );
    assert!((fast.frame_time() - 0.0333333 / 2.0).abs() < 1e-12);
    let text = stdout(&clipgraph(&["fk", out, "--rest"]));
    let chest: Vec<f64> = text
        .lines()
        .nth(2)
        .unwrap()
        .split(',')
        .skip(2)
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((chest[2] + 0.1).abs() < 1e-6, "{text}");
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn remap_reorders_games105_clips_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let walk = clipgraph::testdata::mocap_file("games105/motion_walking.bvh");
    let run = clipgraph::testdata::mocap_file("games105/motion_running.bvh");
    let out_path = dir.path().join("run_as_walk.bvh");
    let out = clipgraph(&[
        "remap",
        run.to_str().unwrap(),
        "--to",
        walk.to_str().unwrap(),
        "-o",
        out_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let walk = clipgraph::bvh::read_file(&walk).unwrap();
    let run_clip = clipgraph::bvh::read_file(&run).unwrap();
    let remapped = clipgraph::bvh::read_file(&out_path).unwrap();
    assert_eq!(remapped.skeleton().names, walk.skeleton().names);
    assert_ne!(
        run_clip.skeleton().names,
        walk.skeleton().names,
        "the files list joints in different orders"
    );
    // World positions are unchanged by reordering.
    let before = clipgraph::fk::clip_positions(&run_clip);
    let after = clipgraph::fk::clip_positions(&remapped);
    let n = walk.joint_count();
    for (k, name) in walk.skeleton().names.iter().enumerate() {
        let j = run_clip.skeleton().find(name).unwrap();
        assert!(
            before[10 * n + j].abs_diff_eq(after[10 * n + k], 1e-5),
            "{name}"
        );
    }
    let bad = clipgraph(&[
        "remap",
        run.to_str().unwrap(),
        "--to",
        clipgraph::testdata::mocap_file("cmu/01_01.bvh")
            .to_str()
            .unwrap(),
        "-o",
        out_path.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8(bad.stderr).unwrap();
    assert!(
        err.contains("missing joints: Hips") && err.contains("extra joints: RootJoint"),
        "{err}"
    );
}
