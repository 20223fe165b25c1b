//! Baked definitions (`clipgraph bake`, `Definition::load_baked`) and
//! definitions from memory (`Definition::from_str` with a clip source):
//! each replays to the hash of the states file it came from; a baked file
//! of another version, truncated or corrupt gives a clear error and never a
//! panic, in load or in the tick.

mod common;

use clipgraph::Clip;
use clipgraph::machine::replay::{ReplayOptions, replay};
use clipgraph::machine::{
    BakeErrorKind, Buttons, Controller, Definition, InputFrame, LoadErrors, Trace,
};
use glam::Vec2;
use proptest::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The hash of a replay of `trace` (a file under `tests/traces/`).
fn hash(def: &Arc<Definition>, trace: &str) -> String {
    let trace = Trace::load(&root().join("tests/traces").join(trace)).unwrap();
    let inputs = trace.player(&def.button_names(), def.tick_rate()).unwrap();
    let mut c = Controller::new(Arc::clone(def));
    replay(&mut c, inputs, ReplayOptions::default()).hash.hex()
}

/// Bakes `states` and checks, trace by trace, that the baked definition
/// replays to the RON one's hash (and to `golden` on the first trace), and
/// that baking it again gives the same bytes.
fn assert_bake_matches(states: &Path, traces: &[&str], golden: &str) {
    let ron = Definition::load(states).unwrap();
    let bytes = ron.to_baked_bytes();
    let baked = Definition::from_baked_bytes(&bytes).unwrap();
    assert_eq!(baked.to_baked_bytes(), bytes, "a bake round trip is exact");
    let (ron, baked) = (Arc::new(ron), Arc::new(baked));
    for (i, trace) in traces.iter().enumerate() {
        let h = hash(&ron, trace);
        assert_eq!(hash(&baked, trace), h, "{trace}");
        if i == 0 {
            assert_eq!(h, golden, "{trace}");
        }
    }
}

#[test]
fn a_baked_locomotion_replays_to_the_ron_hash() {
    assert_bake_matches(
        &root().join("states/locomotion.ron"),
        &["walk_run.ron", "circles.ron", "toggling.ron"],
        "34dc11f841720a7f",
    );
}

#[test]
fn a_baked_matched_controller_rebuilds_its_database_and_replays_to_the_ron_hash() {
    let states = root().join("states/locomotion_matched.ron");
    assert_bake_matches(
        &states,
        &["reversals.ron", "square.ron", "figure_eight.ron"],
        "4a65b195f967fc3e",
    );
    // The database is built again from the baked clips, to the same rows,
    // searchable frames and search structures.
    let ron = Definition::load(&states).unwrap();
    let baked = Definition::from_baked_bytes(&ron.to_baked_bytes()).unwrap();
    let matching = |d: &Definition| d.states().iter().find_map(|s| s.matching.clone()).unwrap();
    assert_eq!(matching(&baked), matching(&ron));
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn a_baked_games105_replays_to_the_ron_hash() {
    let games105 = Path::new(&clipgraph::testdata::mocap_dir()).join("games105");
    assert!(games105.is_dir(), "{} is missing", games105.display());
    assert_bake_matches(
        &root().join("states/games105.ron"),
        &["walk_run.ron", "circles.ron", "toggling.ron"],
        "333264db1c97cada",
    );
}

/// The project's clips, read into memory by the path `locomotion.ron`
/// writes for each.
fn asset_clips() -> HashMap<String, Clip> {
    ["idle", "walk", "run", "walk_turn_left", "walk_turn_right"]
        .into_iter()
        .map(|name| {
            let bytes = std::fs::read(root().join(format!("assets/{name}.bvh"))).unwrap();
            let clip = clipgraph::bvh::parse_bytes(&bytes, name).unwrap();
            (format!("../assets/{name}.bvh"), clip)
        })
        .collect()
}

#[test]
fn clips_from_memory_replay_to_the_hash_of_clips_from_files() {
    let path = root().join("states/locomotion.ron");
    let ron = std::fs::read_to_string(&path).unwrap();
    let clips = asset_clips();
    let from_memory = Definition::from_str(&ron, |written: &str| {
        clips
            .get(written)
            .cloned()
            .ok_or_else(|| format!("no clip {written} in memory"))
    })
    .unwrap();
    assert_eq!(from_memory.path(), Path::new("<memory>"));
    let from_files = Arc::new(Definition::load(&path).unwrap());
    let from_memory = Arc::new(from_memory);
    for trace in ["walk_run.ron", "circles.ron"] {
        assert_eq!(
            hash(&from_memory, trace),
            hash(&from_files, trace),
            "{trace}"
        );
    }
}

#[test]
fn a_clip_the_source_lacks_is_reported_at_its_file() {
    let ron = std::fs::read_to_string(root().join("states/locomotion.ron")).unwrap();
    let mut clips = asset_clips();
    clips.remove("../assets/run.bvh");
    let err = Definition::from_str_named(Path::new("loco.ron"), &ron, |written: &str| {
        clips
            .get(written)
            .cloned()
            .ok_or_else(|| format!("no asset {written}"))
    })
    .unwrap_err();
    let (line, column) = position_of(&ron, "\"../assets/run.bvh\"");
    assert_eq!(
        err.to_string(),
        format!("loco.ron:{line}:{column}: no asset ../assets/run.bvh")
    );
}

/// The 1-based line and column of the first `needle` in `text`.
fn position_of(text: &str, needle: &str) -> (usize, usize) {
    let at = text.find(needle).unwrap();
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |n| n + 1) + 1;
    (line, column)
}

/// The small test controller (three procedural clips), baked once.
fn small_bake() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let (_dir, states) = common::controller_dir(common::STATES);
        Definition::load(&states).unwrap().to_baked_bytes()
    })
}

/// Bytes 20..24 of the header hold the payload's CRC-32: recomputed so that
/// a change to the payload reaches the decoder and the checks behind it.
fn fix_checksum(bytes: &mut [u8]) {
    let crc = crc32fast::hash(&bytes[24..]);
    bytes[20..24].copy_from_slice(&crc.to_le_bytes());
}

fn kind(bytes: &[u8]) -> BakeErrorKind {
    Definition::from_baked_bytes(bytes).unwrap_err().kind
}

#[test]
fn another_version_a_truncated_file_a_bad_magic_and_a_bad_checksum_are_named() {
    let good = small_bake();
    let mut newer = good.to_vec();
    newer[8..12].copy_from_slice(&7u32.to_le_bytes());
    assert!(matches!(kind(&newer), BakeErrorKind::Version { found: 7 }));
    let message = Definition::from_baked_bytes(&newer)
        .unwrap_err()
        .to_string();
    let expected = format!(
        "<memory>: baked with format version 7, but this build reads version {}",
        clipgraph::machine::FORMAT_VERSION
    );
    assert!(message.starts_with(&expected), "{message}");
    assert!(matches!(
        kind(&good[..good.len() - 1]),
        BakeErrorKind::Truncated(_)
    ));
    assert!(matches!(kind(&good[..10]), BakeErrorKind::Truncated(_)));
    assert!(matches!(
        kind(b"Controller(clips: {})"),
        BakeErrorKind::Magic
    ));
    assert!(matches!(kind(&[]), BakeErrorKind::Magic));
    let mut flipped = good.to_vec();
    let middle = flipped.len() / 2;
    flipped[middle] ^= 0x40;
    assert!(matches!(kind(&flipped), BakeErrorKind::Checksum { .. }));
    let mut longer = good.to_vec();
    longer.push(0);
    assert!(matches!(kind(&longer), BakeErrorKind::Invalid(_)));
}

#[test]
fn a_corrupt_payload_with_a_good_checksum_is_invalid() {
    let mut bytes = small_bake().to_vec();
    // The last byte is the foot-locking option's tag (none here): "some"
    // promises a record the payload does not hold.
    *bytes.last_mut().unwrap() = 1;
    fix_checksum(&mut bytes);
    let err = Definition::from_baked_bytes(&bytes).unwrap_err();
    assert!(matches!(err.kind, BakeErrorKind::Invalid(_)), "{err}");
    assert!(
        err.to_string()
            .starts_with("<memory>: the baked file is invalid"),
        "{err}"
    );
}

#[test]
fn load_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.cgb");
    std::fs::write(&path, &small_bake()[..100]).unwrap();
    let err = Definition::load_baked(&path).unwrap_err();
    assert_eq!(err.file, path);
    assert!(
        err.to_string()
            .starts_with(&format!("{}: the baked file is truncated", path.display()))
    );
    // Through `open`, as every command loads, it is one diagnostic.
    let err: LoadErrors = Definition::open(&path).unwrap_err();
    assert_eq!(err.diagnostics().len(), 1);
    assert!(err.to_string().contains("truncated"), "{err}");
    let missing = dir.path().join("missing.cgb");
    let err = Definition::open(&missing).unwrap_err().to_string();
    assert!(err.starts_with(&missing.display().to_string()), "{err}");
}

/// A controller on a definition that loaded runs a few seconds of varied
/// input without a panic.
fn tick_a_while(def: Definition) {
    let mut c = Controller::new(Arc::new(def));
    for tick in 0..240u32 {
        let angle = tick as f32 * 0.05;
        let stick = Vec2::new(angle.sin(), angle.cos()) * (tick % 90) as f32 / 90.0;
        let buttons = Buttons::NONE.with(0, tick % 100 > 50);
        c.tick(&InputFrame::new(stick, buttons));
        c.clear_events();
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn truncations_never_panic(keep in 0usize..100_000) {
        let bytes = small_bake();
        let keep = keep % bytes.len();
        prop_assert!(Definition::from_baked_bytes(&bytes[..keep]).is_err());
    }

    #[test]
    fn byte_flips_never_panic(
        flips in prop::collection::vec((any::<prop::sample::Index>(), 1u8..=255), 1..4),
        near_end in any::<bool>(),
        fix in any::<bool>(),
    ) {
        let mut bytes = small_bake().to_vec();
        let len = bytes.len();
        // The graph, the bindings and the matrix index sit after the clips:
        // half the flips land in the last few kilobytes.
        let (start, span) = if near_end { (len - 4096, 4096) } else { (0, len) };
        for (at, mask) in flips {
            bytes[start + at.index(span)] ^= mask;
        }
        if fix {
            fix_checksum(&mut bytes);
        }
        if let Ok(def) = Definition::from_baked_bytes(&bytes) {
            tick_a_while(def);
        }
    }
}

#[test]
fn cli_bake_then_replay_prints_the_ron_hash() {
    let dir = tempfile::tempdir().unwrap();
    let states = root().join("states/locomotion.ron");
    let baked = dir.path().join("locomotion.cgb");
    let trace = root().join("tests/traces/walk_run.ron");
    let (code, out, err) = common::run_cli(&[
        "bake".as_ref(),
        states.as_os_str(),
        "-o".as_ref(),
        baked.as_os_str(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("5 clips, 5 states, 8 transitions, 11 matrices"),
        "{out}"
    );
    let replay_hash = |states: &Path| {
        let args = [
            "replay".as_ref(),
            states.as_os_str(),
            trace.as_os_str(),
            "--hash".as_ref(),
        ];
        let (code, out, err) = common::run_cli(&args);
        assert_eq!(code, 0, "{err}");
        out
    };
    assert_eq!(replay_hash(&baked), replay_hash(&states));
    assert_eq!(replay_hash(&baked).trim(), "hash: 34dc11f841720a7f");
    let (code, out, err) = common::run_cli(&["check".as_ref(), baked.as_os_str()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("ok, 22 joints, 60 Hz, initial state \"idle\""),
        "{out}"
    );
    // A corrupt bake: exit code 1 and the file named.
    let mut bytes = std::fs::read(&baked).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 1;
    std::fs::write(&baked, bytes).unwrap();
    let args = ["replay".as_ref(), baked.as_os_str(), trace.as_os_str()];
    let (code, _, err) = common::run_cli(&args);
    assert_eq!(code, 1);
    assert!(
        err.contains(&format!("{}: the baked file is corrupt", baked.display())),
        "{err}"
    );
}
