//! glTF round trips: BVH → glTF → clip gives the same FK joint positions
//! (within 1e-4 of body height), on the project's clips and on the shared
//! mocap files; several named animations in one file; errors on broken
//! files; states files on glTF clips; the CLI's refusal of output formats
//! it has no writer for.

mod common;
use clipgraph::Clip;
use clipgraph::fk::{ModelPose, clip_frame_to_model};
use clipgraph::gltf::{self, WriteOptions};
use clipgraph::units::guess;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn mocap_dir() -> PathBuf {
    match std::env::var_os("CLIPGRAPH_MOCAP_DIR") {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => root().join("../shared/mocap"),
    }
}

fn bvh_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut folders = vec![dir.to_path_buf()];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).unwrap().flatten() {
            let path = entry.path();
            if path.is_dir() {
                folders.push(path);
            } else if path.extension().is_some_and(|e| e == "bvh") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

fn assets() -> Vec<PathBuf> {
    bvh_files(&root().join("assets"))
}

/// Metres per file unit and the body height in metres, as guessed.
fn unit_and_height(clip: &Clip) -> (f64, f64) {
    let g = guess(clip);
    let scale = g.unit.expect("a human height").metres();
    (scale, g.height * scale)
}

/// The largest distance between the FK world positions of `a` (scaled by
/// `scale`) and `b`, joints matched by name, over every frame.
fn max_fk_error(a: &Clip, scale: f64, b: &Clip) -> f64 {
    assert_eq!(a.frame_count(), b.frame_count(), "frame counts differ");
    let sa = a.skeleton();
    let sb = b.skeleton();
    let map: Vec<usize> = sa
        .names
        .iter()
        .map(|n| sb.find(n).unwrap_or_else(|| panic!("joint {n} is missing")))
        .collect();
    let (mut pa, mut pb) = (
        ModelPose::new(a.joint_count()),
        ModelPose::new(b.joint_count()),
    );
    let mut worst = 0.0f64;
    for f in 0..a.frame_count() {
        clip_frame_to_model(a, f, &mut pa);
        clip_frame_to_model(b, f, &mut pb);
        for (j, &k) in map.iter().enumerate() {
            let d = (pa.world_position(j) * scale).distance(pb.world_position(k));
            worst = worst.max(d);
        }
    }
    worst
}

/// Writes a BVH file as glTF (binary or not), reads it back and returns
/// the error relative to body height.
fn round_trip(file: &Path, binary: bool) -> f64 {
    let bvh = clipgraph::bvh::read_file(file).unwrap();
    let (scale, height) = unit_and_height(&bvh);
    let options = WriteOptions { scale };
    let clips = [("clip", &bvh)];
    let bytes = if binary {
        gltf::to_glb(&clips, &options).unwrap()
    } else {
        gltf::to_gltf(&clips, &options).unwrap().into_bytes()
    };
    let read = gltf::parse(&bytes, "mem", None).unwrap();
    assert_eq!(read.len(), 1);
    assert_eq!(read[0].name, "clip");
    let back = &read[0].clip;
    assert!((back.frame_time() - bvh.frame_time()).abs() < 1e-6 * bvh.frame_time().max(1.0));
    assert_eq!(
        back.skeleton().end_sites.len(),
        bvh.skeleton().end_sites.len()
    );
    let relative = max_fk_error(&bvh, scale, back) / height;
    eprintln!(
        "{} {}: max FK error {:.2e} of body height ({:.3} m), {} frames",
        if binary { "glb " } else { "gltf" },
        file.display(),
        relative,
        height,
        bvh.frame_count()
    );
    relative
}

#[test]
fn project_clips_round_trip_through_glb() {
    let files = assets();
    assert!(!files.is_empty());
    for file in files {
        assert!(round_trip(&file, true) < 1e-4, "{}", file.display());
    }
}

#[test]
fn project_clips_round_trip_through_gltf_json() {
    for file in assets() {
        assert!(round_trip(&file, false) < 1e-4, "{}", file.display());
    }
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn mocap_files_round_trip_through_glb_and_gltf() {
    let files = bvh_files(&mocap_dir());
    assert!(
        !files.is_empty(),
        "no BVH files under {}",
        mocap_dir().display()
    );
    for file in files {
        assert!(round_trip(&file, true) < 1e-4, "{}", file.display());
        assert!(round_trip(&file, false) < 1e-4, "{}", file.display());
    }
}

#[test]
fn a_file_holds_several_named_animations() {
    let walk = clipgraph::bvh::read_file(root().join("assets/walk.bvh")).unwrap();
    let run = clipgraph::bvh::read_file(root().join("assets/run.bvh")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("both.glb");
    gltf::write_file(
        &path,
        &[("Walk", &walk), ("Run Fast", &run)],
        &WriteOptions::default(),
    )
    .unwrap();
    let all = gltf::read_file(&path).unwrap();
    let names: Vec<&str> = all.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["Walk", "Run Fast"]);
    assert!(max_fk_error(&run, 1.0, &all[1].clip) < 1e-5);
    let picked = gltf::read_animation(dir.path().join("both.glb#Run Fast")).unwrap();
    assert_eq!(picked.clip.frame_count(), run.frame_count());
    let first = clipgraph::clip_file::read_clip(&path).unwrap();
    assert_eq!(first.frame_count(), walk.frame_count());
    let err = gltf::read_animation(dir.path().join("both.glb#Jog")).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("both.glb") && text.contains("`Jog`") && text.contains("Walk, Run Fast"),
        "{text}"
    );
}

#[test]
fn clips_of_another_skeleton_are_refused_by_the_writer() {
    let walk = clipgraph::bvh::read_file(root().join("assets/walk.bvh")).unwrap();
    let mut other = clipgraph::skeleton::Skeleton::clone(walk.skeleton());
    other.names[1] = "Elsewhere".into();
    let (_, dt, roots, rotations, translations) = walk.clone().into_parts();
    let other = Clip::new(
        std::sync::Arc::new(other),
        dt,
        roots,
        rotations,
        translations,
    )
    .unwrap();
    let err = gltf::to_glb(&[("a", &walk), ("b", &other)], &WriteOptions::default()).unwrap_err();
    assert!(err.to_string().contains("another skeleton"), "{err}");
}

/// Every prefix of a valid file, and a few corruptions, read to an error
/// that names the file; none panics.
/// Unknown enum values and indices past their arrays are errors, not
/// panics: the `gltf` crate's own validation refuses most, and the reader
/// those it lets through and then panics on, a channel's target path and
/// target node (found by the `gltf` fuzz target).
#[test]
fn unknown_values_and_stray_indices_are_errors_not_panics() {
    let idle = clipgraph::bvh::read_file(root().join("assets/idle.bvh")).unwrap();
    let text = gltf::to_gltf(&[("idle", &idle)], &WriteOptions::default()).unwrap();
    for (from, to, words) in [
        (
            "\"path\":\"rotation\"",
            "\"path\":\"spin\"",
            "unknown target path",
        ),
        (
            "\"interpolation\":\"LINEAR\"",
            "\"interpolation\":\"WOBBLY\"",
            "Invalid value",
        ),
        ("\"type\":\"VEC4\"", "\"type\":\"VEC5\"", "Invalid value"),
        ("\"node\":1,", "\"node\":9999,", "node 9999 is past"),
    ] {
        assert!(text.contains(from), "the writer wrote no {from}");
        let broken = text.replacen(from, to, 1);
        let err = match gltf::parse(broken.as_bytes(), "broken.gltf", None) {
            Ok(_) => panic!("{to} was read"),
            Err(e) => e.to_string(),
        };
        assert!(
            err.contains("broken.gltf") && err.contains(words),
            "{to}: {err}"
        );
    }
}

#[test]
fn broken_files_give_errors_naming_the_file() {
    let walk = clipgraph::bvh::read_file(root().join("assets/idle.bvh")).unwrap();
    let glb = gltf::to_glb(&[("idle", &walk)], &WriteOptions::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cut.glb");
    for len in (0..glb.len())
        .step_by(97)
        .chain([glb.len() - 1, 11, 12, 19, 20])
    {
        std::fs::write(&path, &glb[..len]).unwrap();
        let err = gltf::read_file(&path).unwrap_err().to_string();
        assert!(err.contains("cut.glb"), "{len}: {err}");
    }
    std::fs::write(&path, &glb[..glb.len() / 2]).unwrap();
    let err = clipgraph::clip_file::read_clip(&path)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("cut.glb") && err.contains("truncated"),
        "{err}"
    );

    let bad = dir.path().join("bad.gltf");
    std::fs::write(
        &bad,
        "{ \"asset\": { \"version\": \"2.0\" }, \"nodes\": [ {",
    )
    .unwrap();
    let err = clipgraph::clip_file::read_clip(&bad)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("bad.gltf") && err.contains("not a valid glTF"),
        "{err}"
    );

    let empty = dir.path().join("empty.gltf");
    std::fs::write(&empty, r#"{"asset":{"version":"2.0"}}"#).unwrap();
    let err = gltf::read_file(&empty).unwrap_err().to_string();
    assert!(
        err.contains("empty.gltf") && err.contains("no nodes"),
        "{err}"
    );

    // Byte flips in the JSON chunk (accessor counts, offsets, indices).
    let mut flipped = glb.clone();
    for k in (20..400).step_by(7) {
        flipped[k] ^= 0x11;
        std::fs::write(&path, &flipped).unwrap();
        if let Err(e) = gltf::read_file(&path) {
            assert!(e.to_string().contains("cut.glb"), "{e}");
        }
        flipped[k] ^= 0x11;
    }
    let missing = gltf::read_file(dir.path().join("none.glb"))
        .unwrap_err()
        .to_string();
    assert!(missing.contains("none.glb"), "{missing}");
}

#[test]
fn outputs_without_a_writer_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let walk = root().join("assets/walk.bvh");
    let walk = walk.to_str().unwrap();
    let states = root().join("states/locomotion.ron");
    let trace = root().join("tests/traces/walk_run.ron");
    for ext in ["fbx", "txt", "GLTFX"] {
        let out = dir.path().join(format!("out.{ext}"));
        let out = out.to_str().unwrap();
        let runs: [Vec<&str>; 4] = [
            vec!["convert", walk, "-o", out],
            vec!["resample", walk, "-o", out, "--fps", "30"],
            vec!["synth", "--gait", "walk", "-o", out],
            vec![
                "replay",
                states.to_str().unwrap(),
                trace.to_str().unwrap(),
                "-o",
                out,
            ],
        ];
        for args in runs {
            let (code, _, err) = common::run_cli(&args);
            assert_eq!(code, 2, "{args:?}: {err}");
            assert!(
                err.contains(&format!(".{ext}")) && err.contains(".glb"),
                "{err}"
            );
            assert!(!Path::new(out).exists(), "{args:?} wrote {out}");
        }
    }
    let bare = dir.path().join("noext");
    let (code, _, err) = common::run_cli(&["convert", walk, "-o", bare.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no extension"), "{err}");
}

#[test]
fn convert_writes_glb_that_fk_and_inspect_read() {
    let dir = tempfile::tempdir().unwrap();
    let source = root().join("assets/run.bvh");
    let glb = dir.path().join("run.glb");
    let (code, _, err) = common::run_cli(&[
        "convert",
        source.to_str().unwrap(),
        "-o",
        glb.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read(&glb).unwrap().starts_with(b"glTF"));
    let (code, json, err) = common::run_cli(&["inspect", glb.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(json.contains("\"unit_guess\": \"metres\""), "{json}");
    let (_, a, _) = common::run_cli(&["fk", source.to_str().unwrap(), "--frames", "3..4"]);
    let (code, b, err) =
        common::run_cli(&["fk", &format!("{}#run", glb.display()), "--frames", "3..4"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(a.lines().count(), b.lines().count());
    for (la, lb) in a.lines().zip(b.lines()).skip(1) {
        let fa: Vec<&str> = la.split(',').collect();
        let fb: Vec<&str> = lb.split(',').collect();
        assert_eq!(fa[..2], fb[..2]);
        for c in 2..5 {
            let (x, y): (f64, f64) = (fa[c].parse().unwrap(), fb[c].parse().unwrap());
            assert!((x - y).abs() < 1e-4, "{la} / {lb}");
        }
    }
}

/// Reads a replay's `-o` output.
fn replay_clip(states: &Path, out: &Path) -> Clip {
    let trace = root().join("tests/traces/walk_run.ron");
    let (code, _, err) = common::run_cli(&[
        "replay",
        states.to_str().unwrap(),
        trace.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    clipgraph::clip_file::read_clip(out).unwrap()
}

/// A states file whose clips are animations of one .glb replays to the
/// motion of the same states file on the BVH clips, and `replay -o` writes
/// glTF that reads back to its BVH output.
#[test]
fn states_files_read_glb_clips_and_replay_writes_glb() {
    let dir = tempfile::tempdir().unwrap();
    let names = ["idle", "walk", "run", "walk_turn_left", "walk_turn_right"];
    let clips: Vec<Clip> = names
        .iter()
        .map(|n| clipgraph::bvh::read_file(root().join(format!("assets/{n}.bvh"))).unwrap())
        .collect();
    let named: Vec<(&str, &Clip)> = names.iter().copied().zip(&clips).collect();
    gltf::write_file(
        dir.path().join("clips.glb"),
        &named,
        &WriteOptions::default(),
    )
    .unwrap();
    let text = std::fs::read_to_string(root().join("states/locomotion.ron")).unwrap();
    // Every clip file (the right curve is a mirror, with none).
    let files = text.matches("file: \"../assets/").count();
    let mut text = text;
    for n in names {
        text = text.replace(&format!("../assets/{n}.bvh\""), &format!("clips.glb#{n}\""));
    }
    assert_eq!(text.matches("clips.glb#").count(), files);
    assert!(files >= 4);
    let states = dir.path().join("states.ron");
    std::fs::write(&states, text).unwrap();

    let from_bvh = replay_clip(
        &root().join("states/locomotion.ron"),
        &dir.path().join("a.bvh"),
    );
    let from_glb = replay_clip(&states, &dir.path().join("b.bvh"));
    let (_, height) = unit_and_height(&from_bvh);
    let relative = max_fk_error(&from_bvh, 1.0, &from_glb) / height;
    eprintln!("replay on glb clips against BVH clips: {relative:.2e} of body height");
    assert!(relative < 1e-3, "{relative}");

    let glb = replay_clip(
        &root().join("states/locomotion.ron"),
        &dir.path().join("replay.glb"),
    );
    let relative = max_fk_error(&from_bvh, 1.0, &glb) / height;
    eprintln!("replay -o .glb against -o .bvh: {relative:.2e} of body height");
    assert!(relative < 1e-4, "{relative}");
}
