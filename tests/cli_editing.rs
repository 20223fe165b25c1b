//! The editing commands through the real binary: outputs are valid BVH with
//! the documented frame counts, reports print, bad input exits 1.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn clipgraph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_clipgraph"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// A two-joint walk of `frames` frames at 60 fps, written to `dir`.
fn sample(dir: &Path, frames: usize) -> PathBuf {
    let mut text = String::from(
        "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n\
         \tJOINT LeftFoot\n\t{\n\t\tOFFSET 0 -0.9 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n\
         \t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 0 0.1\n\t\t}\n\t}\n}\nMOTION\n",
    );
    let _ = write!(text, "Frames: {frames}\nFrame Time: 0.016667\n");
    for f in 0..frames {
        let phase = f as f64 * 0.1;
        let _ = writeln!(
            text,
            "0 0.95 {:.6} {:.4} {:.4} 0 {:.4} 0 0",
            f as f64 * 0.02,
            5.0 * phase.sin(),
            3.0 * phase.cos(),
            30.0 * phase.sin()
        );
    }
    let path = dir.join("walk.bvh");
    std::fs::write(&path, text).unwrap();
    path
}

fn run_ok(args: &[&str]) -> String {
    let out = clipgraph(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn read(path: &Path) -> clipgraph::Clip {
    clipgraph::bvh::read_file(path).expect("output is valid BVH")
}

#[test]
fn resample_halves_and_doubles_the_frame_rate() {
    let dir = tempfile::tempdir().unwrap();
    let input = sample(dir.path(), 121);
    let half = dir.path().join("half.bvh");
    let double = dir.path().join("double.bvh");
    run_ok(&[
        "resample",
        input.to_str().unwrap(),
        "-o",
        half.to_str().unwrap(),
        "--fps",
        "30",
    ]);
    run_ok(&[
        "resample",
        input.to_str().unwrap(),
        "-o",
        double.to_str().unwrap(),
        "--fps",
        "120",
        "--interp",
        "cubic",
    ]);
    let source = read(&input);
    let (half, double) = (read(&half), read(&double));
    assert_eq!(half.frame_count(), 61);
    assert_eq!(double.frame_count(), 241);
    assert!((half.duration() - source.duration()).abs() < 1e-6);
    assert!((double.duration() - source.duration()).abs() < 1e-6);
    assert!((half.root_position(10) - source.root_position(20)).length() < 1e-5);
}

#[test]
fn retime_course_example_lasts_four_seconds() {
    let dir = tempfile::tempdir().unwrap();
    let input = sample(dir.path(), 120);
    let every_second = dir.path().join("30.bvh");
    let slow = dir.path().join("15.bvh");
    run_ok(&[
        "resample",
        input.to_str().unwrap(),
        "-o",
        every_second.to_str().unwrap(),
        "--fps",
        "30",
    ]);
    run_ok(&[
        "retime",
        every_second.to_str().unwrap(),
        "-o",
        slow.to_str().unwrap(),
        "--speed",
        "0.5",
    ]);
    let slow = read(&slow);
    assert_eq!(slow.frame_count(), 60);
    assert!((slow.frame_count() as f64 * slow.frame_time() - 4.0).abs() < 1e-3);
}

#[test]
fn keyframe_writes_documented_length_and_reports() {
    let dir = tempfile::tempdir().unwrap();
    let input = sample(dir.path(), 101);
    let output = dir.path().join("keys.bvh");
    let report = run_ok(&[
        "keyframe",
        input.to_str().unwrap(),
        "-o",
        output.to_str().unwrap(),
        "--step",
        "10",
        "--between",
        "4",
        "--report",
    ]);
    // 11 keys (0, 10, …, 100), 4 in-betweens each: 10·5 + 1 frames.
    assert_eq!(read(&output).frame_count(), 51);
    assert!(
        report.contains("mean") && report.contains("max"),
        "{report}"
    );
    for k in ["   5 ", "  10 ", "  20 ", "  30 "] {
        assert!(report.contains(k), "table row {k:?} missing:\n{report}");
    }
}

#[test]
fn features_csv_has_a_row_per_frame() {
    let dir = tempfile::tempdir().unwrap();
    let input = sample(dir.path(), 30);
    let csv = run_ok(&["features", input.to_str().unwrap(), "--csv"]);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 31);
    let columns = lines[0].split(',').count();
    assert!(lines[0].contains("contact_LeftFoot") && lines[0].contains("Hips_vx"));
    assert!(lines.iter().all(|l| l.split(',').count() == columns));
    // Root walking at 0.02 per frame at 60 fps: 1.2 units/s.
    let speed: f64 = lines[10].split(',').nth(5).unwrap().parse().unwrap();
    assert!((speed - 1.2).abs() < 0.01, "speed {speed}");
}

#[test]
fn bad_input_exits_1_and_bad_usage_2() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.bvh");
    let out = dir.path().join("o.bvh");
    let status = clipgraph(&[
        "retime",
        missing.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--speed",
        "2",
    ])
    .status;
    assert_eq!(status.code(), Some(1));
    let input = sample(dir.path(), 5);
    let status = clipgraph(&[
        "retime",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--speed",
        "0",
    ])
    .status;
    assert_eq!(status.code(), Some(2));
    let status = clipgraph(&[
        "keyframe",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--step",
        "0",
        "--between",
        "1",
    ])
    .status;
    assert_eq!(status.code(), Some(2));
    let status = clipgraph(&["features", input.to_str().unwrap(), "--feet", "Nose"]).status;
    assert_eq!(status.code(), Some(1));
}
