//! Every kind of bad BVH input gets an error naming the line and column, and
//! none panics.

use clipgraph::bvh::{self, BvhError};

const GOOD: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 1 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 1 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 1 0 0 0 0 10 20 30
0 1 1 0 0 0 15 25 35
";

/// Parses `text` and returns the error's line, column and message.
fn error(text: &str) -> (usize, usize, String) {
    match bvh::parse(text, "test.bvh") {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e @ BvhError::Syntax { .. }) => {
            let pos = e.position().unwrap();
            let message = e.to_string();
            assert!(
                message.starts_with(&format!("test.bvh:{}:{}: ", pos.line, pos.column)),
                "{message}"
            );
            (pos.line, pos.column, message)
        }
        Err(e) => panic!("unexpected error kind: {e}"),
    }
}

#[test]
fn the_good_file_parses() {
    let clip = bvh::parse(GOOD, "good.bvh").unwrap();
    assert_eq!(clip.frame_count(), 2);
    assert_eq!(clip.skeleton().end_sites.len(), 1);
}

#[test]
fn empty_file() {
    let (line, column, message) = error("");
    assert_eq!((line, column), (1, 1));
    assert!(message.contains("empty file"), "{message}");
    let (line, _, _) = error("\n\n   \n");
    assert_eq!(line, 4);
}

#[test]
fn bytes_that_are_not_text() {
    let mut bytes = GOOD.as_bytes().to_vec();
    bytes[GOOD.find("Chest").unwrap()] = 0xff;
    let err = bvh::parse_bytes(&bytes, "test.bvh").unwrap_err();
    let pos = err.position().unwrap();
    assert_eq!((pos.line, pos.column), (6, 9));
    assert!(err.to_string().contains("not text"));
}

#[test]
fn truncated_file() {
    let cut = &GOOD[..GOOD.find("Frame Time").unwrap()];
    let (line, _, message) = error(cut);
    assert!(message.contains("expected `Frame`"), "{message}");
    assert_eq!(line, 18);
    let (line, _, message) = error(&GOOD[..GOOD.find("      OFFSET 0 1 0\n    }").unwrap()]);
    assert!(message.contains("found end of file"), "{message}");
    assert_eq!(line, 12);
}

#[test]
fn frame_count_that_disagrees_with_the_rows() {
    let (line, _, message) = error(&GOOD.replace("Frames: 2", "Frames: 3"));
    assert!(message.contains("expected 3 frames"), "{message}");
    assert_eq!(line, 21, "end of file, after the last newline");
    let (line, column, message) = error(&GOOD.replace("Frames: 2", "Frames: 1"));
    assert!(message.contains("another motion row"), "{message}");
    assert_eq!((line, column), (20, 1));
}

#[test]
fn motion_row_with_too_few_or_too_many_values() {
    let (line, column, message) = error(&GOOD.replace("0 1 1 0 0 0 15 25 35", "0 1 1 0 0 0 15 25"));
    assert!(
        message.contains("expected 9 values") && message.contains("found 8"),
        "{message}"
    );
    assert_eq!((line, column), (20, 18));
    let (line, column, message) = error(&GOOD.replace("10 20 30", "10 20 30 40"));
    assert!(message.contains("found more"), "{message}");
    assert_eq!((line, column), (19, 22));
}

#[test]
fn values_that_are_not_numbers_nan_or_infinite() {
    for (bad, what) in [
        ("abc", "expected a number"),
        ("nan", "expected a number"),
        ("inf", "expected a number"),
        ("1e999", "finite"),
    ] {
        let (line, column, message) = error(&GOOD.replace("10 20 30", &format!("10 {bad} 30")));
        assert!(message.contains(what), "{message}");
        assert_eq!((line, column), (19, 16), "{bad}");
    }
    let (line, column, message) =
        error(&GOOD.replace("OFFSET 0 1 0\n    CHANNELS", "OFFSET 0 x 0\n    CHANNELS"));
    assert!(
        message.contains("expected a number for OFFSET"),
        "{message}"
    );
    assert_eq!((line, column), (8, 14));
    let (line, _, message) = error(&GOOD.replace("Frame Time: 0.5", "Frame Time: NaN"));
    assert!(message.contains("Frame Time"), "{message}");
    assert_eq!(line, 18);
}

/// Found by the `bvh` fuzz target: offsets of 3e38 fit f32, but two of
/// them down a chain made forward kinematics infinite. Numbers past 1e9 are
/// refused where they are written; 1e9 itself reads and stays finite.
#[test]
fn values_past_1e9_are_refused_where_they_are_written() {
    let (line, column, message) = error(&GOOD.replace(
        "OFFSET 0 1 0\n    CHANNELS",
        "OFFSET 0 3e38 0\n    CHANNELS",
    ));
    assert!(message.contains("within ±1e9 for OFFSET"), "{message}");
    assert_eq!((line, column), (8, 14));
    let (line, column, message) = error(&GOOD.replace("0 1 1 0", "0 -1.5e9 1 0"));
    assert!(message.contains("within ±1e9"), "{message}");
    assert_eq!((line, column), (20, 3));
    let text = GOOD
        .replace("OFFSET 0 1 0\n    CHANNELS", "OFFSET 0 1e9 0\n    CHANNELS")
        .replace("OFFSET 0 1 0\n    }", "OFFSET 0 -1e9 0\n    }")
        .replace("0 1 1 0", "0 1e9 1 0");
    let clip = bvh::parse(&text, "test.bvh").unwrap();
    let mut model = clipgraph::fk::ModelPose::new(clip.joint_count());
    for frame in 0..clip.frame_count() {
        clipgraph::fk::clip_frame_to_model(&clip, frame, &mut model);
        assert!(model.root.is_finite());
        assert!(model.positions.iter().all(|p| p.is_finite()));
    }
}
#[test]
fn unknown_channel_or_wrong_channel_count() {
    let (line, column, message) =
        error(&GOOD.replace("3 Zrotation Xrotation", "3 Zrotation Wrotation"));
    assert!(message.contains("`Wrotation`"), "{message}");
    assert_eq!((line, column), (9, 26));
    let (line, column, message) = error(&GOOD.replace("CHANNELS 3", "CHANNELS 2"));
    assert!(message.contains("says 2 channels, but 3"), "{message}");
    assert_eq!((line, column), (9, 14));
}

#[test]
fn unbalanced_braces_empty_hierarchy_duplicate_names() {
    let (line, _, message) = error(&GOOD.replacen("  }\n}\nMOTION", "  }\nMOTION", 1));
    assert!(message.contains("unbalanced braces"), "{message}");
    assert_eq!(line, 15);
    let (line, column, message) = error("HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 0.1\n");
    assert!(message.contains("hierarchy is empty"), "{message}");
    assert_eq!((line, column), (2, 1));
    let (line, column, message) = error(&GOOD.replace("JOINT Chest", "JOINT Hips"));
    assert!(message.contains("duplicate joint name `Hips`"), "{message}");
    assert_eq!((line, column), (6, 9));
    let (line, column, message) = error(&GOOD.replace("}\nMOTION", "}\n}\nMOTION"));
    assert!(message.contains("expected `MOTION`"), "{message}");
    assert_eq!((line, column), (16, 1));
}

#[test]
fn crlf_tabs_trailing_spaces_and_odd_numbers_are_fine() {
    let odd = GOOD
        .replace('\n', "\r\n")
        .replace("  ", "\t")
        .replace("ROOT Hips", "ROOT Hips  ")
        .replace("Frame Time: 0.5", "Frame Time:\t.5")
        .replace("10 20 30", "1e1 2.0E+1 390");
    let clip = bvh::parse(&odd, "odd.bvh").unwrap();
    let plain = bvh::parse(GOOD, "plain.bvh").unwrap();
    assert_eq!(clip.skeleton().names, plain.skeleton().names);
    assert_eq!(clip.frame_time(), 0.5);
    // 390° is the same rotation as 30°.
    assert!(clip.rotations(0)[1].dot(plain.rotations(0)[1]).abs() > 1.0 - 1e-6);
}
