//! What the fuzz targets share: the checks on every output (finite numbers,
//! unit quaternions), a small clip fixture for states files, and the shipped
//! locomotion definition, each made once per process.

use clipgraph::Clip;
use clipgraph::Pose;
use clipgraph::fk::{ModelPose, local_to_model};
use clipgraph::machine::load::LoadOptions;
use clipgraph::machine::{Buttons, Controller, Definition, InputFrame};
use glam::{Quat, Vec2};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// How far a quaternion's length may be from 1.
pub const UNIT_TOLERANCE: f32 = 1e-3;

/// The memory budget a fuzzed states file loads under: small, so that one
/// execution stays cheap (it overrides the file's `memory_budget_mb`).
pub const FUZZ_MEMORY_BUDGET: u64 = 4 << 20;

/// Load options for fuzzed states files.
pub const LOAD_OPTIONS: LoadOptions = LoadOptions {
    memory_budget: Some(FUZZ_MEMORY_BUDGET),
};

/// The repository root (the fuzz crate sits in `fuzz/`).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fuzz/ has a parent")
        .to_path_buf()
}

/// Panics unless `q` is finite and of unit length; `what` and `joint` name
/// it in the message (formatted only on failure: this runs every tick).
pub fn check_quat(q: Quat, what: &str, joint: usize) {
    let length = q.length();
    assert!(
        q.is_finite() && (length - 1.0).abs() < UNIT_TOLERANCE,
        "{what} of joint {joint}: {q:?} has length {length}"
    );
}

/// Panics unless every number of a local pose is finite and every rotation
/// a unit quaternion; then checks its forward kinematics the same way.
pub fn check_pose(skeleton: &clipgraph::Skeleton, pose: &Pose, model: &mut ModelPose) {
    assert!(pose.root.is_finite(), "non-finite root {:?}", pose.root);
    for (j, &q) in pose.rotations.iter().enumerate() {
        check_quat(q, "local rotation", j);
    }
    for (j, t) in pose.translations.iter().enumerate() {
        assert!(t.is_finite(), "joint {j}: non-finite translation {t:?}");
    }
    local_to_model(skeleton, pose, model);
    check_model(model);
}

/// Panics unless a model pose is finite with unit rotations.
pub fn check_model(model: &ModelPose) {
    assert!(model.root.is_finite(), "non-finite root {:?}", model.root);
    for (j, &q) in model.rotations.iter().enumerate() {
        check_quat(q, "world rotation", j);
    }
    for (j, p) in model.positions.iter().enumerate() {
        assert!(p.is_finite(), "joint {j}: non-finite position {p:?}");
    }
}

/// Checks what a controller shows after a tick: its pose (local and after
/// forward kinematics), its root frame and its parameters.
pub fn check_controller(c: &Controller, model: &mut ModelPose) {
    check_pose(c.skeleton(), c.pose(), model);
    let frame = c.root_frame();
    assert!(
        frame.origin.is_finite() && frame.yaw.is_finite(),
        "non-finite root frame {frame:?}"
    );
    assert!(c.clip_time().is_finite(), "clip time {}", c.clip_time());
    for (k, p) in c.parameters().iter().enumerate() {
        assert!(!p.is_nan(), "parameter {k} is NaN");
    }
}

/// Runs a controller of `def` for `ticks` ticks of [`scripted_input`],
/// checking what it shows before the first tick and after every one.
pub fn run_scripted(def: Definition, ticks: usize) {
    let mut c = Controller::new(Arc::new(def));
    let mut model = ModelPose::new(c.skeleton().len());
    check_controller(&c, &mut model);
    for t in 0..ticks {
        c.tick(&scripted_input(t));
        check_controller(&c, &mut model);
        c.clear_events();
    }
}

/// The input of tick `t` of a fixed, varied script: the stick goes round
/// at changing strength, and the buttons toggle in turn.
pub fn scripted_input(t: usize) -> InputFrame {
    let angle = t as f32 * 0.07;
    let strength = [0.0, 0.3, 1.0, 0.6][(t / 37) % 4];
    let stick = Vec2::new(angle.sin(), angle.cos()) * strength;
    let buttons = Buttons(if (t / 23) % 2 == 1 { u64::MAX } else { 0 });
    InputFrame::new(stick, buttons)
}

/// The folder of fixture clips: `idle`, `walk`, `run`, `walk_turn_left`
/// and `walk_turn_right` (`.bvh`), short cuts of the project's own assets
/// at 30 frames per second, so that loading a states file that uses them
/// stays cheap. Written once per process into one folder of the temp folder
/// that every run shares (see [`write_shared`]).
pub fn fixture_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join("clipgraph-fuzz-fixture");
        std::fs::create_dir_all(&dir).expect("temp folder");
        let assets = repo_root().join("assets");
        for (name, seconds) in [
            ("idle", 1.0),
            ("walk", 1.1),
            ("run", 0.75),
            ("walk_turn_left", 1.0),
            ("walk_turn_right", 1.0),
        ] {
            let clip = clipgraph::bvh::read_file(assets.join(format!("{name}.bvh")))
                .expect("the assets read");
            let short = shorten(&clip, seconds, 2);
            let text = clipgraph::bvh::write(&short, &Default::default());
            write_shared(&dir.join(format!("{name}.bvh")), &text);
        }
        dir
    })
}

/// Writes a fixture file that other fuzzing processes may be reading: to a
/// file of this process, then renamed over the shared one (the contents are
/// the same in every process, and a rename replaces a file at once).
pub fn write_shared(path: &Path, text: &str) {
    let mut own = path.as_os_str().to_owned();
    own.push(format!(".{}", std::process::id()));
    std::fs::write(&own, text).expect("the fixture writes");
    std::fs::rename(&own, path).expect("the fixture is renamed into place");
}

/// The first `seconds` of a clip, keeping one frame in `every`.
fn shorten(clip: &Clip, seconds: f64, every: usize) -> Clip {
    let frames: Vec<usize> = (0..clip.frame_count())
        .step_by(every)
        .take_while(|&f| f as f64 * clip.frame_time() <= seconds + 1e-9)
        .collect();
    let roots = frames.iter().map(|&f| clip.root_position(f)).collect();
    let rotations = frames
        .iter()
        .flat_map(|&f| clip.rotations(f).iter().copied())
        .collect();
    let translations = clip.translations(0).map(|_| {
        frames
            .iter()
            .flat_map(|&f| clip.translations(f).unwrap().iter().copied())
            .collect()
    });
    Clip::new(
        Arc::clone(clip.skeleton()),
        clip.frame_time() * every as f64,
        roots,
        rotations,
        translations,
    )
    .expect("a shortened clip is a clip")
}

/// A states file from the repository with its clip paths pointed at the
/// fixture (by file name).
pub fn on_fixture(text: &str) -> String {
    let mut out = text.replace("../assets/", "");
    for (from, to) in [
        ("${CLIPGRAPH_MOCAP_DIR}/games105/idle.bvh", "idle.bvh"),
        (
            "${CLIPGRAPH_MOCAP_DIR}/games105/motion_walking.bvh",
            "walk.bvh",
        ),
        (
            "${CLIPGRAPH_MOCAP_DIR}/games105/motion_running.bvh",
            "run.bvh",
        ),
        (
            "${CLIPGRAPH_MOCAP_DIR}/games105/walk_and_turn_left.bvh",
            "walk_turn_left.bvh",
        ),
        (
            "${CLIPGRAPH_MOCAP_DIR}/games105/walk_and_turn_right.bvh",
            "walk_turn_right.bvh",
        ),
        (
            "${CLIPGRAPH_MOCAP_DIR}/bandai/dataset-2_walk_normal_001.bvh",
            "walk.bvh",
        ),
    ] {
        out = out.replace(from, to);
    }
    out
}

/// Where a fuzzed states file is said to be: beside the fixture clips, so
/// that relative clip paths find them.
pub fn fixture_states_path() -> PathBuf {
    fixture_dir().join("states.ron")
}

/// The shipped locomotion definition (`states/locomotion.ron` on the
/// assets), loaded once.
pub fn locomotion() -> &'static Arc<Definition> {
    static DEF: OnceLock<Arc<Definition>> = OnceLock::new();
    DEF.get_or_init(|| {
        let path = repo_root().join("states/locomotion.ron");
        Arc::new(
            clipgraph::machine::load::load(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display())),
        )
    })
}

/// The game parameters' test controller (`tests/states/params.ron`: the
/// locomotion graph with a float, a bool and a trigger), loaded once.
pub fn params() -> &'static Arc<Definition> {
    static DEF: OnceLock<Arc<Definition>> = OnceLock::new();
    DEF.get_or_init(|| {
        let path = repo_root().join("tests/states/params.ron");
        Arc::new(
            clipgraph::machine::load::load(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display())),
        )
    })
}

/// Definitions a controller may be hot-reloaded into, loaded once: the
/// shipped locomotion one, the same file on the fixture clips (same
/// skeleton, other clip lengths), a variant with other speeds and blends
/// and one without foot locking.
pub fn reload_targets() -> &'static [Arc<Definition>] {
    static DEFS: OnceLock<Vec<Arc<Definition>>> = OnceLock::new();
    DEFS.get_or_init(|| {
        let source = std::fs::read_to_string(repo_root().join("states/locomotion.ron"))
            .expect("states/locomotion.ron");
        let fixture = on_fixture(&source);
        let fast = fixture
            .replace("(clip: \"walk\")", "(clip: \"walk\", speed: 100.0)")
            .replace("(clip: \"run\")", "(clip: \"run\", speed: 0.01)")
            .replace(
                "blend: Inertialize(halflife: 0.1)",
                "blend: Crossfade(duration: 0.5)",
            );
        let no_locks = match fixture.find("    foot_locking:") {
            Some(at) => format!("{})\n", &fixture[..at]),
            None => fixture.clone(),
        };
        let mut defs = vec![Arc::clone(locomotion())];
        for text in [fixture, fast, no_locks] {
            let def = clipgraph::machine::load::load_source_with(
                &fixture_states_path(),
                &text,
                &LOAD_OPTIONS,
            )
            .unwrap_or_else(|e| panic!("a reload target: {e}\n{text}"));
            defs.push(Arc::new(def));
        }
        defs
    })
}
