//! `clipgraph mirror` through the real binary, and `check` naming mirrors.

mod common;

use clipgraph::mirror::{MirrorMap, mirror_clip};
use common::run_cli;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn mirror_writes_the_mirror_and_names_its_pairs() {
    let dir = tempfile::tempdir().unwrap();
    let input = root().join("assets/walk_turn_left.bvh");
    let right = dir.path().join("right.bvh");
    let (code, out, err) = run_cli(&[
        "mirror".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        right.as_os_str(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.starts_with("8 pairs: LeftShoulder/RightShoulder, LeftArm/RightArm,"),
        "{out}"
    );
    assert!(
        out.contains("joint frames matched in the rest pose"),
        "{out}"
    );
    // What the library makes, to BVH's precision.
    let source = clipgraph::bvh::read_file(&input).unwrap();
    let expected = mirror_clip(&source, &MirrorMap::for_clip(&source, &[]).unwrap());
    let written = clipgraph::bvh::read_file(&right).unwrap();
    for (a, b) in expected.all_rotations().iter().zip(written.all_rotations()) {
        assert!(
            a.abs_diff_eq(*b, 1e-4) || a.abs_diff_eq(-*b, 1e-4),
            "{a} {b}"
        );
    }
    // And to glTF.
    let glb = dir.path().join("right.glb");
    let (code, _, err) = run_cli(&[
        "mirror".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        glb.as_os_str(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(clipgraph::clip_file::read_clip(&glb).is_ok());
}

#[test]
fn bad_pairs_are_usage_or_input_errors() {
    let dir = tempfile::tempdir().unwrap();
    let input = root().join("assets/walk.bvh");
    let out = dir.path().join("out.bvh");
    let args = |pairs: &str| {
        vec![
            "mirror".into(),
            input.clone().into_os_string(),
            "-o".into(),
            out.clone().into_os_string(),
            "--pairs".into(),
            pairs.into(),
        ]
    };
    let (code, _, err) = run_cli(&args("LeftArm"));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--pairs takes LEFT=RIGHT joint names, found \"LeftArm\""),
        "{err}"
    );
    let (code, _, err) = run_cli(&args("LeftArm=RightArn"));
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("no joint named \"RightArn\" to pair (did you mean \"RightArm\"?)"),
        "{err}"
    );
    // An arm with a leg: their parents are not a pair.
    let (code, _, err) = run_cli(&args("LeftArm=RightUpLeg"));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("does not match"), "{err}");
}

#[test]
fn check_lists_the_mirrored_clips() {
    let states = root().join("states/locomotion.ron");
    let (code, out, err) = run_cli(&["check".as_ref(), states.as_os_str()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("mirrored clips: walk_turn_right (of walk_turn_left)"),
        "{out}"
    );
}
