//! Where the shared real motion capture lives, for tests and benchmarks.
//!
//! Tests that need it are marked `#[ignore = "needs ../shared/mocap"]` so that
//! a plain `cargo test` passes on a fresh clone; CI runs them with
//! `--ignored`, and they fail loudly if the data is missing.

use std::path::PathBuf;

/// The motion-capture folder: `$CLIPGRAPH_MOCAP_DIR`, or `../shared/mocap`
/// beside the crate root.
#[must_use]
pub fn mocap_dir() -> PathBuf {
    match std::env::var_os("CLIPGRAPH_MOCAP_DIR") {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/mocap"),
    }
}

/// A file inside the motion-capture folder, such as `games105/idle.bvh`.
///
/// # Panics
/// If the file does not exist, with a message saying where it was looked for
/// and how to point `CLIPGRAPH_MOCAP_DIR` elsewhere.
#[must_use]
pub fn mocap_file(relative: &str) -> PathBuf {
    let path = mocap_dir().join(relative);
    assert!(
        path.exists(),
        "missing motion capture {}: set CLIPGRAPH_MOCAP_DIR to the shared mocap folder",
        path.display()
    );
    path
}

/// Every BVH file in the motion-capture folder, sorted by path.
///
/// # Panics
/// If the folder is missing or holds no BVH file.
#[must_use]
pub fn all_mocap_files() -> Vec<PathBuf> {
    let dir = mocap_dir();
    let mut files = Vec::new();
    let groups = std::fs::read_dir(&dir).unwrap_or_else(|e| {
        panic!(
            "cannot read {}: {e} (set CLIPGRAPH_MOCAP_DIR)",
            dir.display()
        )
    });
    for group in groups.flatten() {
        if let Ok(entries) = std::fs::read_dir(group.path()) {
            files.extend(
                entries
                    .flatten()
                    .map(|e| e.path())
                    .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("bvh"))),
            );
        }
    }
    files.sort();
    assert!(!files.is_empty(), "no BVH files under {}", dir.display());
    files
}

/// The games105 locomotion files: idle, the two walks, the run and the two
/// walking turns.
pub const GAMES105_LOCOMOTION: [&str; 6] = [
    "games105/idle.bvh",
    "games105/motion_walking.bvh",
    "games105/walk_forward.bvh",
    "games105/motion_running.bvh",
    "games105/walk_and_turn_left.bvh",
    "games105/walk_and_turn_right.bvh",
];

/// The [`GAMES105_LOCOMOTION`] clips on one skeleton (the first file's
/// joint order; the files list their joints in different orders) and
/// resampled to `fps`, as a state machine loads them.
///
/// # Panics
/// If a file is missing or does not read, with its path.
#[must_use]
pub fn games105_locomotion(fps: f64) -> Vec<crate::Clip> {
    let mut clips: Vec<crate::Clip> = Vec::new();
    for file in GAMES105_LOCOMOTION {
        let path = mocap_file(file);
        let clip =
            crate::bvh::read_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let clip = match clips.first() {
            Some(first) => crate::remap::remap(&clip, first.skeleton(), &Default::default())
                .unwrap_or_else(|e| panic!("{}: {e}", path.display())),
            None => clip,
        };
        let clip = crate::editing::resample(&clip, fps, crate::sampling::Interp::Slerp)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        clips.push(clip);
    }
    clips
}
