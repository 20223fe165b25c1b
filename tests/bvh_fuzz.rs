//! Property-based fuzzing of the BVH reader: random mutations and truncations
//! of valid files must give `Ok` or a positioned error, never a panic.
//!
//! The number of cases comes from `PROPTEST_CASES` (proptest's own variable);
//! `.ci/run` sets it for a bounded run.

use clipgraph::bvh::{self, BvhError};
use proptest::prelude::*;

const SAMPLE: &str = "HIERARCHY\r\nROOT Hips \n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n\tJOINT Chest\n\t{\n\t\tOFFSET 0 .5 0\n\t\tCHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 1e-1 0\n\t\t}\n\t}\n}\nMOTION\nFrames:\t3\nFrame Time:\t.0083333\n0 1 0 0 0 0 0 .5 0 10 20 30\n0 1 1 0 0 0 0 .5 0 -370 25 35 \n0 1 2 0 0 0 0 .5 0 15 725 -35\n";

/// One edit to a file's bytes.
#[derive(Debug, Clone)]
enum Mutation {
    Truncate(usize),
    Replace(usize, u8),
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
    RepeatLine(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let interesting = prop::sample::select(vec![
        b"{".to_vec(),
        b"}".to_vec(),
        b" ".to_vec(),
        b"\n".to_vec(),
        b"\r\n".to_vec(),
        b"-".to_vec(),
        b".".to_vec(),
        b"e".to_vec(),
        b"nan".to_vec(),
        b"1e400".to_vec(),
        b"JOINT X\n{\n".to_vec(),
        b"End Site".to_vec(),
        b"CHANNELS 3 Xrotation".to_vec(),
        b"Frames: 99999999999".to_vec(),
        vec![0xff, 0xfe],
        vec![0],
    ]);
    prop_oneof![
        any::<prop::sample::Index>().prop_map(|i| Mutation::Truncate(i.index(usize::MAX))),
        (any::<prop::sample::Index>(), any::<u8>())
            .prop_map(|(i, b)| Mutation::Replace(i.index(usize::MAX), b)),
        (any::<prop::sample::Index>(), interesting)
            .prop_map(|(i, bytes)| Mutation::Insert(i.index(usize::MAX), bytes)),
        (any::<prop::sample::Index>(), 1usize..64)
            .prop_map(|(i, n)| Mutation::Delete(i.index(usize::MAX), n)),
        any::<prop::sample::Index>().prop_map(|i| Mutation::RepeatLine(i.index(usize::MAX))),
    ]
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    if bytes.is_empty() {
        return;
    }
    let at = |i: usize| i % (bytes.len() + 1);
    match m {
        Mutation::Truncate(i) => bytes.truncate(at(*i)),
        Mutation::Replace(i, b) => {
            let k = at(*i).min(bytes.len() - 1);
            bytes[k] = *b;
        }
        Mutation::Insert(i, extra) => {
            let k = at(*i);
            bytes.splice(k..k, extra.iter().copied());
        }
        Mutation::Delete(i, n) => {
            let k = at(*i);
            let end = (k + n).min(bytes.len());
            bytes.drain(k..end);
        }
        Mutation::RepeatLine(i) => {
            let k = at(*i).min(bytes.len() - 1);
            let start = bytes[..k]
                .iter()
                .rposition(|&b| b == b'\n')
                .map_or(0, |p| p + 1);
            let end = bytes[k..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(bytes.len(), |p| k + p + 1);
            let line = bytes[start..end].to_vec();
            bytes.splice(end..end, line);
        }
    }
}

/// The reader's contract on any input: `Ok`, or an error whose position lies
/// inside the file.
fn check(bytes: &[u8]) {
    match bvh::parse_bytes(bytes, "fuzz.bvh") {
        Ok(clip) => {
            assert!(
                clip.all_rotations()
                    .iter()
                    .all(|q| q.is_finite() && q.is_normalized())
            );
            assert!(clip.root_positions().iter().all(|p| p.is_finite()));
            let skeleton = clip.skeleton();
            assert!(skeleton.offsets.iter().all(|o| o.is_finite()));
            assert!(skeleton.end_sites.iter().all(|e| e.offset.is_finite()));
            for f in 0..clip.frame_count() {
                if let Some(t) = clip.translations(f) {
                    assert!(t.iter().all(|v| v.is_finite()));
                }
            }
        }
        Err(BvhError::Syntax { pos, message, .. }) => {
            let lines = bytes.iter().filter(|&&b| b == b'\n').count() + 1;
            assert!(
                pos.line >= 1 && pos.line <= lines,
                "line {} of {lines}: {message}",
                pos.line
            );
            assert!(pos.column >= 1);
            assert!(!message.is_empty());
        }
        Err(BvhError::Io { .. }) => panic!("parsing bytes cannot fail with I/O"),
    }
}

proptest! {
    #[test]
    fn mutated_sample_never_panics(mutations in prop::collection::vec(mutation(), 1..6)) {
        let mut bytes = SAMPLE.as_bytes().to_vec();
        for m in &mutations {
            apply(&mut bytes, m);
        }
        check(&bytes);
    }
}

/// Real files, cut to their first 40 motion rows to keep each case fast.
fn real_files() -> Vec<Vec<u8>> {
    clipgraph::testdata::all_mocap_files()
        .iter()
        .map(|p| {
            let text = std::fs::read_to_string(p).unwrap();
            let motion = text.find("Frame Time").unwrap();
            let rows: Vec<&str> = text[motion..].lines().skip(1).take(40).collect();
            let head = text[..motion].replacen(
                &text[text.find("Frames:").unwrap()..motion],
                &format!("Frames: {}\n", rows.len()),
                1,
            );
            let time_line = text[motion..].lines().next().unwrap();
            format!("{head}{time_line}\n{}\n", rows.join("\n")).into_bytes()
        })
        .collect()
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn mutated_real_files_never_panic() {
    let files = real_files();
    for f in &files {
        assert!(
            bvh::parse_bytes(f, "cut.bvh").is_ok(),
            "the cut files themselves parse"
        );
    }
    let mut runner = proptest::test_runner::TestRunner::default();
    let strategy = (0..files.len(), prop::collection::vec(mutation(), 1..6));
    runner
        .run(&strategy, |(k, mutations)| {
            let mut bytes = files[k].clone();
            for m in &mutations {
                apply(&mut bytes, m);
            }
            check(&bytes);
            Ok(())
        })
        .unwrap();
}
