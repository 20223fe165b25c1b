//! `similarity` and `concat` through the real binary, on clips generated
//! here (a small walking figure) and, where marked, on the shared mocap.

use clipgraph::bvh::{WriteOptions, write_file};
use clipgraph::rotation::{Axis, RotationOrder};
use clipgraph::skeleton::ChannelLayout;
use clipgraph::{Clip, Skeleton};
use glam::{DVec3, Quat, Vec3};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Arc;

fn clipgraph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_clipgraph"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// A 1.7 m figure (hips, two legs with toes, a head) walking at `speed`.
fn figure(frames: usize, speed: f64, phase: f32) -> Clip {
    let names = [
        "Hips",
        "LeftUpLeg",
        "LeftFoot",
        "LeftToeBase",
        "RightUpLeg",
        "RightFoot",
        "RightToeBase",
        "Head",
    ];
    let parents = [
        None,
        Some(0),
        Some(1),
        Some(2),
        Some(0),
        Some(4),
        Some(5),
        Some(0),
    ];
    let offsets = [
        Vec3::ZERO,
        Vec3::new(0.1, -0.05, 0.0),
        Vec3::new(0.0, -0.8, 0.0),
        Vec3::new(0.0, -0.05, 0.12),
        Vec3::new(-0.1, -0.05, 0.0),
        Vec3::new(0.0, -0.8, 0.0),
        Vec3::new(0.0, -0.05, 0.12),
        Vec3::new(0.0, 0.75, 0.0),
    ];
    let order = RotationOrder([Axis::Z, Axis::Y, Axis::X]);
    let skeleton = Arc::new(Skeleton {
        names: names.map(String::from).to_vec(),
        parents: parents.to_vec(),
        offsets: offsets.to_vec(),
        end_sites: vec![],
        channels: (0..8)
            .map(|j| ChannelLayout::standard(j == 0, order))
            .collect(),
    });
    let dt = 1.0 / 60.0;
    let mut roots = Vec::new();
    let mut rotations = Vec::new();
    for f in 0..frames {
        let t = f as f32 * dt as f32;
        let w = 2.0 * std::f32::consts::PI * 1.6 * t + phase;
        roots.push(DVec3::new(
            0.0,
            0.92 + 0.02 * f64::from(w.sin()),
            speed * f64::from(t),
        ));
        rotations.extend([
            Quat::from_rotation_y(0.05 * w.sin()),
            Quat::from_rotation_x(0.4 * w.sin()),
            Quat::from_rotation_x(0.2 * w.cos()),
            Quat::IDENTITY,
            Quat::from_rotation_x(-0.4 * w.sin()),
            Quat::from_rotation_x(-0.2 * w.cos()),
            Quat::IDENTITY,
            Quat::IDENTITY,
        ]);
    }
    Clip::new(skeleton, dt, roots, rotations, None).unwrap()
}

fn write_clip(dir: &Path, name: &str, clip: &Clip) -> String {
    let path = dir.join(name);
    write_file(clip, &path, &WriteOptions::default()).unwrap();
    path.display().to_string()
}

fn pair(dir: &Path) -> (String, String) {
    (
        write_clip(dir, "walk.bvh", &figure(90, 1.2, 0.0)),
        write_clip(dir, "run.bvh", &figure(60, 2.5, 1.0)),
    )
}

fn lines(out: &Output) -> Vec<String> {
    String::from_utf8(out.stdout.clone())
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

#[test]
fn similarity_prints_best_then_next_minima_and_draws_files() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = pair(dir.path());
    let png = dir.path().join("m.png");
    let csv = dir.path().join("m.csv");
    let out = clipgraph(&[
        "similarity",
        &a,
        &b,
        "--window-a",
        "10..80",
        "-o",
        png.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = lines(&out);
    assert!(rows.len() >= 2 && rows.len() <= 6, "{rows:?}");
    let parsed: Vec<(usize, usize, f32)> = rows
        .iter()
        .map(|l| {
            let v: Vec<&str> = l.split(' ').collect();
            (
                v[0].parse().unwrap(),
                v[1].parse().unwrap(),
                v[2].parse().unwrap(),
            )
        })
        .collect();
    assert!(
        parsed
            .iter()
            .all(|&(i, j, _)| (10..80).contains(&i) && j < 60)
    );
    assert!(
        parsed.windows(2).all(|p| p[0].2 <= p[1].2),
        "best first, then ascending"
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    assert!(decoder.read_info().unwrap().info().width > 100);
    let text = std::fs::read_to_string(&csv).unwrap();
    let table: Vec<&str> = text.lines().collect();
    assert_eq!(table.len(), 71);
    assert_eq!(table[1].split(',').count(), 61);
    assert!(table[1].starts_with("10,"));
}

/// Runs `clipgraph concat A B --blend BLEND` over the given windows into
/// `dir`, asserts success, and returns the output clip's path and the report.
fn concat(
    dir: &Path,
    a: &str,
    b: &str,
    blend: &str,
    (window_a, window_b): (&str, &str),
) -> (PathBuf, serde_json::Value) {
    let out_path = dir.join(format!("{blend}.bvh"));
    let report = dir.join(format!("{blend}.json"));
    let out = clipgraph(&[
        "concat",
        a,
        b,
        "-o",
        out_path.to_str().unwrap(),
        "--blend",
        blend,
        "--window-a",
        window_a,
        "--window-b",
        window_b,
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{blend}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    (out_path, json)
}

#[test]
fn concat_writes_a_clip_and_a_report_for_every_blend() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = pair(dir.path());
    for blend in ["cut", "interpolate", "crossfade", "inertialize"] {
        let (out_path, json) = concat(dir.path(), &a, &b, blend, ("20..70", "0..30"));
        for key in ["i", "j", "cost", "transition", "quality"] {
            assert!(json.get(key).is_some(), "{blend}: no {key}");
        }
        let (i, j) = (
            json["i"].as_u64().unwrap() as usize,
            json["j"].as_u64().unwrap() as usize,
        );
        assert!((20..70).contains(&i) && j < 30);
        let clip = clipgraph::bvh::read_file(&out_path).unwrap();
        let extra = if blend == "interpolate" { 8 + 1 } else { 0 };
        assert_eq!(clip.frame_count(), i + (60 - j) + extra, "{blend}");
        let seam = json["quality"]["seam"]["acceleration_change"]
            .as_f64()
            .unwrap();
        assert!(seam.is_finite());
    }
}

#[test]
fn concat_rejects_parameters_of_another_blend_and_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = pair(dir.path());
    let out_path = dir.path().join("o.bvh");
    let o = out_path.to_str().unwrap();
    let usage = clipgraph(&[
        "concat",
        &a,
        &b,
        "-o",
        o,
        "--blend",
        "crossfade",
        "--between",
        "4",
    ]);
    assert_eq!(usage.status.code(), Some(2));
    let usage = clipgraph(&["concat", &a, &b, "-o", o, "--metric", "nope"]);
    assert_eq!(usage.status.code(), Some(2));
    let missing = dir.path().join("missing.bvh");
    let input = clipgraph(&["concat", &a, missing.to_str().unwrap(), "-o", o]);
    assert_eq!(input.status.code(), Some(1));
}

fn mocap(relative: &str) -> PathBuf {
    clipgraph::testdata::mocap_file(relative)
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn concat_games105_walk_to_run_has_a_smooth_seam() {
    let dir = tempfile::tempdir().unwrap();
    let walk = mocap("games105/motion_walking.bvh");
    let run = mocap("games105/motion_running.bvh");
    let mut seams = Vec::new();
    for blend in ["cut", "interpolate", "crossfade", "inertialize"] {
        let (walk, run) = (walk.to_str().unwrap(), run.to_str().unwrap());
        let (out_path, json) = concat(dir.path(), walk, run, blend, ("20..60", "0..20"));
        seams.push(
            json["quality"]["seam"]["acceleration_change"]
                .as_f64()
                .unwrap(),
        );
        // The output keeps A's joints and units.
        let clip = clipgraph::bvh::read_file(&out_path).unwrap();
        let a = clipgraph::bvh::read_file(walk).unwrap();
        assert_eq!(clip.skeleton().names, a.skeleton().names);
        assert!((clip.root_position(0) - a.root_position(0)).length() < 1e-4);
    }
    assert!(seams[0] > 10.0);
    assert!(seams[1..].iter().all(|s| *s < 0.1 * seams[0]), "{seams:?}");
}
