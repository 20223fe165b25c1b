//! Blend spaces on the project's own clips (`states/locomotion_blend.ron`):
//! speed follows the stick, the clips stay in step, and the state files say
//! what is wrong with one.

use clipgraph::machine::{Controller, Definition, InputFrame, PoseHash};
use glam::Vec2;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn states() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("states/locomotion_blend.ron")
}

fn definition() -> Arc<Definition> {
    Arc::new(Definition::load(states()).expect("the test controller loads"))
}

fn forward(m: f32) -> InputFrame {
    InputFrame {
        stick: Vec2::new(0.0, m),
        ..InputFrame::default()
    }
}

/// Metres per second of the root frame over one tick.
fn speed(c: &Controller, before: glam::DVec3) -> f64 {
    (c.root_frame().origin - before).length() * c.definition().tick_rate()
}

/// A clip's mean speed over its cycle, m/s.
fn mean_speed(def: &Definition, clip: usize) -> f64 {
    let data = &def.clips()[clip];
    let travel: f64 = data.deltas.iter().map(|d| d.origin.length()).sum();
    travel / data.deltas.len() as f64 * def.tick_rate()
}

/// The steepest rise of mean speed along the blend space's axis, m/s per
/// unit of position.
fn steepest_axis(def: &Definition) -> f64 {
    let space = def.states().iter().find_map(|s| s.blend.as_ref()).unwrap();
    space
        .members
        .windows(2)
        .map(|w| {
            let dv = mean_speed(def, w[1].clip) - mean_speed(def, w[0].clip);
            dv / f64::from(w[1].position.x - w[0].position.x)
        })
        .fold(0.0, f64::max)
}

/// The largest change of root speed from one frame to the next in the blend
/// space's clips themselves, m/s.
fn clips_speed_step(def: &Definition) -> f64 {
    let space = def.states().iter().find_map(|s| s.blend.as_ref()).unwrap();
    let mut worst = 0.0f64;
    for m in &space.members {
        let data = &def.clips()[m.clip];
        let speeds: Vec<f64> = data
            .deltas
            .iter()
            .map(|d| d.origin.length() * def.tick_rate())
            .collect();
        for w in speeds.windows(2) {
            worst = worst.max((w[1] - w[0]).abs());
        }
    }
    worst
}

#[test]
fn speed_follows_the_stick_monotonically_and_without_steps() {
    assert_speed_follows_the_stick(&definition(), 3.0);
}

/// Held magnitudes give mean speeds that rise with the stick up to more
/// than `full` m/s, and a sweep from 0.3 to 1.0 steps no more than the
/// clips themselves do.
fn assert_speed_follows_the_stick(def: &Arc<Definition>, full: f64) {
    // Held magnitudes: the mean speed over two seconds rises with the stick.
    let mut last = 0.0;
    for m in [0.3, 0.45, 0.6, 0.7, 0.8, 0.9, 1.0] {
        let mut c = Controller::new(Arc::clone(def));
        for _ in 0..120 {
            c.tick(&forward(m));
        }
        let start = c.root_frame().origin;
        for _ in 0..120 {
            c.tick(&forward(m));
        }
        assert_eq!(c.state_name(), "move");
        let mean = (c.root_frame().origin - start).length() / 2.0;
        assert!(
            mean >= last - 1e-3,
            "stick {m}: {mean:.3} m/s after {last:.3}"
        );
        last = mean;
    }
    assert!(last > full, "a full stick runs: {last:.3} m/s");
    // A sweep from 0.3 to 1.0 over seven seconds: no step in speed larger
    // than the clips' own from one frame to the next.
    let mut c = Controller::new(Arc::clone(def));
    for _ in 0..120 {
        c.tick(&forward(0.3));
    }
    let (mut before, mut worst) = (c.root_frame().origin, 0.0f64);
    let mut last_speed: Option<f64> = None;
    for t in 0..420 {
        c.tick(&forward(0.3 + 0.7 * t as f32 / 419.0));
        let v = speed(&c, before);
        before = c.root_frame().origin;
        if let Some(l) = last_speed {
            worst = worst.max((v - l).abs());
        }
        last_speed = Some(v);
    }
    // The sweep itself adds its ramp to the clips' own variation: where the
    // axis is steepest (speed per unit of position, between neighbouring
    // clips' mean speeds) times how fast the sweep moves the position (the
    // dead zone of 0.15 rescales the stick by 1 / 0.85). The bound is 10%
    // above the two together.
    let own = clips_speed_step(def);
    let ramp = steepest_axis(def) * (0.7 / 419.0) / 0.85;
    let bound = 1.1 * (own + ramp);
    println!("largest step {worst:.4} m/s; the clips' own {own:.4}, the ramp {ramp:.4}");
    assert!(
        worst <= bound,
        "speed stepped {worst:.4} m/s in a tick; the clips' own steps reach {own:.4}, the ramp {ramp:.4}"
    );
}

/// Ticks at which a clip's foot touches down, as played at some frames.
fn touch_downs(
    locking: &clipgraph::machine::FootLocking,
    played: &[(usize, f64)],
    foot: usize,
) -> Vec<usize> {
    (1..played.len())
        .filter(|&t| {
            let (clip, frame) = played[t];
            let (last_clip, last_frame) = played[t - 1];
            clip == last_clip
                && locking.contact(clip, frame, foot)
                && !locking.contact(clip, last_frame, foot)
        })
        .collect()
}

#[test]
fn blended_clips_keep_their_feet_in_step() {
    // Held between the walk and the jog (0.55 to 0.74 on the axis, once the
    // dead zone is taken off).
    assert_feet_in_step(&definition(), 0.7, 0.08);
}

/// With the stick held about `center` (± `swing`), between two clips, after
/// settling: both clips' sync phases agree within a frame, and each foot
/// lands within a tick in both.
fn assert_feet_in_step(def: &Arc<Definition>, center: f32, swing: f32) {
    let locking = def.foot_locking().expect("the test controller locks feet");
    let space = def.states().iter().find_map(|s| s.blend.as_ref()).unwrap();
    let sync = |clip: usize| &space.members.iter().find(|m| m.clip == clip).unwrap().sync;
    let mut c = Controller::new(Arc::clone(def));
    let (mut low, mut high) = (Vec::new(), Vec::new());
    for t in 0..900 {
        c.tick(&forward(center + swing * ((t as f32) / 120.0).sin()));
        if t < 120 {
            continue;
        }
        let b = c.blend_playback().expect("the state is a blend space");
        let [(lc, lf, _), (hc, hf, hw), _] = b.clips;
        assert!(hw > 0.0 && lc != hc, "tick {t}: {b:?}");
        // The high clip's frame at the low clip's phase, round its loop.
        let period = (def.clips()[hc].frames() - 1) as f64;
        let at = sync(hc).frame(sync(lc).phase(lf));
        let apart = (hf - at).rem_euclid(period);
        assert!(
            apart.min(period - apart) <= 1.0,
            "tick {t}: frame {hf:.2} of one clip, {at:.2} at the other's phase"
        );
        low.push((lc, lf));
        high.push((hc, hf));
    }
    for foot in 0..locking.feet.len() {
        let (a, b) = (
            touch_downs(locking, &low, foot),
            touch_downs(locking, &high, foot),
        );
        assert!(a.len() >= 10, "foot {foot}: {a:?}");
        assert_eq!(a.len(), b.len(), "foot {foot}: {a:?} against {b:?}");
        for (x, y) in a.iter().zip(&b) {
            assert!(
                x.abs_diff(*y) <= 1,
                "foot {foot} lands at tick {x} in one clip, {y} in the other"
            );
        }
    }
}

#[test]
fn blend_space_replays_bit_for_bit_and_bakes() {
    let def = definition();
    let run = |def: Arc<Definition>| {
        let mut c = Controller::new(def);
        let mut hash = PoseHash::new();
        for t in 0..900 {
            let m = if t % 300 < 150 { 1.0 } else { 0.5 };
            let a = t as f32 / 200.0;
            c.tick(&InputFrame {
                stick: Vec2::new(a.sin(), a.cos()) * m,
                ..InputFrame::default()
            });
            hash.add(c.pose());
        }
        hash.value()
    };
    let first = run(Arc::clone(&def));
    assert_eq!(first, run(Arc::clone(&def)));
    let baked = Definition::from_baked_bytes(&def.to_baked_bytes()).expect("the bake reads back");
    assert_eq!(first, run(Arc::new(baked)));
}

/// Loads the test controller with `from` replaced by `to`, expecting errors.
fn errors_with(from: &str, to: &str) -> String {
    errors_in(&states(), from, to)
}

/// Loads a states file with `from` replaced by `to`, expecting errors.
fn errors_in(states: &Path, from: &str, to: &str) -> String {
    let (_dir, path) = changed(states, from, to);
    Definition::load(&path)
        .expect_err("the changed file is refused")
        .to_string()
}

/// A states file with `from` replaced by `to`, written as `broken.ron` in a
/// temporary folder (its clip paths made absolute).
fn changed(states: &Path, from: &str, to: &str) -> (tempfile::TempDir, PathBuf) {
    let text = std::fs::read_to_string(states).unwrap();
    assert!(text.contains(from), "{from}");
    let changed = text.replace(from, to);
    let dir = tempfile::tempdir().unwrap();
    let states_dir = dir.path().join("states");
    std::fs::create_dir_all(&states_dir).unwrap();
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let path = states_dir.join("broken.ron");
    let changed = changed
        .replace("../../assets", &assets.display().to_string())
        .replace("../assets", &assets.display().to_string());
    std::fs::write(&path, changed).unwrap();
    (dir, path)
}

#[test]
fn broken_blend_spaces_are_reported_with_positions() {
    let order = errors_with("(clip: \"run\", at: 1.0)", "(clip: \"run\", at: 0.2)");
    assert!(order.contains("ascending order of `at`"), "{order}");
    assert!(order.contains("broken.ron:"), "{order}");
    let unknown = errors_with("parameter: \"speed\",\n", "parameter: \"sped\",\n");
    assert!(unknown.contains("unknown parameter \"sped\""), "{unknown}");
    let looping = errors_with(
        "\"run\": (file: \"../assets/run.bvh\", looping: true,",
        "\"run\": (file: \"../assets/run.bvh\", looping: false,",
    );
    assert!(looping.contains("must loop"), "{looping}");
    let neither = errors_with(
        "\"idle\": (clip: \"idle\", root_motion: false),",
        "\"idle\": (root_motion: false),",
    );
    assert!(
        neither.contains("either a `clip` or a `blend`"),
        "{neither}"
    );
}

/// Loads the test controller with `from` replaced by `to`.
fn loaded_with(from: &str, to: &str) -> Definition {
    let (_dir, path) = changed(&states(), from, to);
    Definition::load(&path).expect("the changed file loads")
}

#[test]
fn close_loop_leaves_an_exact_cycle_as_it_is_and_closes_an_open_one() {
    // The jog is trimmed at its exact repeat: closing changes nothing.
    let jog = "\"jog\": (file: \"../assets/jog.bvh\", looping: true,";
    let closed = loaded_with(
        jog,
        &jog.replace("looping: true,", "looping: true, close_loop: true,"),
    );
    let def = definition();
    let find = |d: &Definition, name: &str| d.clips().iter().position(|c| c.name == name).unwrap();
    let (a, b) = (
        &def.clips()[find(&def, "jog")].clip,
        &closed.clips()[find(&closed, "jog")].clip,
    );
    for f in 0..a.frame_count() {
        for (x, y) in a.rotations(f).iter().zip(b.rotations(f)) {
            assert!(x.dot(*y).abs() > 1.0 - 1e-6, "frame {f}: {x} against {y}");
        }
    }
    // The idle cut short, its ends differ; closed, they meet.
    let idle = "\"idle\": (file: \"../assets/idle.bvh\", looping: true";
    let open = loaded_with(idle, &format!("{idle}, trim: (0.0, 3.0)"));
    let shut = loaded_with(idle, &format!("{idle}, trim: (0.0, 3.0), close_loop: true"));
    let gap = |d: &Definition| {
        let c = &d.clips()[find(d, "idle")].clip;
        let last = c.frame_count() - 1;
        c.rotations(0)[1..]
            .iter()
            .zip(&c.rotations(last)[1..])
            .map(|(x, y)| 1.0 - x.dot(*y).abs())
            .fold(0.0f32, f32::max)
    };
    assert!(
        gap(&open) > 1e-5,
        "the cut idle is open by {} only",
        gap(&open)
    );
    assert!(
        gap(&shut) < 1e-7,
        "the closed idle is open by {}",
        gap(&shut)
    );
}

#[test]
fn close_loop_is_refused_where_it_cannot_apply() {
    let open = errors_with(
        "\"run\": (file: \"../assets/run.bvh\", looping: true,",
        "\"run\": (file: \"../assets/run.bvh\", close_loop: true,",
    );
    assert!(open.contains("close_loop needs a looping clip"), "{open}");
    assert!(open.contains("broken.ron:"), "{open}");
    let locomotion = Path::new(env!("CARGO_MANIFEST_DIR")).join("states/locomotion.ron");
    let mirror = errors_in(
        &locomotion,
        "(mirror_of: \"walk_turn_left\")",
        "(mirror_of: \"walk_turn_left\", close_loop: true)",
    );
    assert!(
        mirror.contains("its close_loop is its source's"),
        "{mirror}"
    );
}

#[test]
fn footsteps_alternate_through_a_blend_space_sweep() {
    assert_footsteps_alternate(&definition());
}

/// The lead clip fires its footfalls as the shared phase passes them,
/// whichever clip leads: through a sweep of the stick the steps alternate
/// and come once per stride.
fn assert_footsteps_alternate(def: &Arc<Definition>) {
    let mut c = Controller::new(Arc::clone(def));
    let mut steps = Vec::new();
    for t in 0..1200 {
        let m = 0.4 + 0.6 * ((t as f32) / 200.0).sin().abs();
        c.tick(&forward(m));
        for n in c.notifies() {
            if c.state_name() == "move" {
                steps.push((n.tick, n.name(def).to_string()));
            }
        }
        c.clear_events();
    }
    assert!(steps.len() > 30, "only {} footsteps", steps.len());
    for w in steps.windows(2) {
        assert_ne!(
            w[0].1, w[1].1,
            "two {} in a row at ticks {} and {}",
            w[0].1, w[0].0, w[1].0
        );
        assert!(
            w[1].0 - w[0].0 >= 10,
            "steps {} ticks apart",
            w[1].0 - w[0].0
        );
    }
}

/// How far the character of the 2D test controller turns in its first
/// second with the stick held at `degrees` from its facing (the `angle`
/// parameter, which the curving-left clip sits at +90 of), radians.
fn turned_in_a_second(def: &Arc<Definition>, degrees: f32) -> f32 {
    let mut c = Controller::new(Arc::clone(def));
    let a = degrees.to_radians();
    let input = InputFrame {
        stick: Vec2::new(a.sin(), a.cos()) * 0.6,
        ..InputFrame::default()
    };
    let start = c.root_frame().yaw;
    let mut turned = 0.0f32;
    let mut last = start;
    for _ in 0..60 {
        c.tick(&input);
        let yaw = c.root_frame().yaw;
        turned += clipgraph::root_frame::wrap_angle(yaw - last);
        last = yaw;
    }
    turned
}

#[test]
fn a_2d_space_turns_with_the_stick_angle_and_its_mirror_turns_back() {
    // The stick's angle and magnitude place a 2D blend of the walks and a
    // curving walk and its mirror: the character turns the more the further
    // the stick points aside, each way alike.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/states/blend_2d.ron");
    let def = Arc::new(Definition::load(path).expect("the 2D test controller loads"));
    let space = def.states()[0].blend.as_ref().unwrap();
    assert_eq!(space.triangles.len(), 4, "{:?}", space.triangles);
    let turns: Vec<f32> = [-80.0, -40.0, 0.0, 40.0, 80.0]
        .iter()
        .map(|&d| turned_in_a_second(&def, d))
        .collect();
    assert!(turns[2].abs() < 0.01, "straight ahead turned {}", turns[2]);
    assert!(
        turns.windows(2).all(|w| w[1] > w[0]),
        "not monotonic: {turns:?}"
    );
    assert!(turns[4] > 0.2, "a stick far left turned {}", turns[4]);
    for (left, right) in [(turns[4], turns[0]), (turns[3], turns[1])] {
        assert!(
            (left + right).abs() <= 0.06 * left.abs(),
            "left {left} and right {right} are not mirror images"
        );
    }
}

#[test]
fn broken_2d_blend_spaces_are_reported_with_positions() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/states/blend_2d.ron");
    // The curving walk on the walk's own point: two clips at one point.
    let line = errors_in(
        &path,
        "(clip: \"curve_left\", at: 90.0, y: 0.45)",
        "(clip: \"curve_left\", at: 0.0, y: 0.45)",
    );
    assert!(line.contains("degenerate"), "{line}");
    assert!(line.contains("broken.ron:"), "{line}");
    let missing = errors_in(
        &path,
        "(clip: \"run\", at: 0.0, y: 1.0)",
        "(clip: \"run\", at: 0.0)",
    );
    assert!(missing.contains("needs a `y`"), "{missing}");
}

/// The same on the games105 capture (`states/games105_blend.ron`): a walk
/// and a run on stick magnitude, the run's loop closed at load.
mod games105 {
    use super::*;

    fn definition() -> Arc<Definition> {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("states/games105_blend.ron");
        Arc::new(Definition::load(path).expect("the games105 blend controller loads"))
    }

    #[test]
    #[ignore = "needs ../shared/mocap"]
    fn speed_follows_the_stick_from_walk_to_run() {
        assert_speed_follows_the_stick(&definition(), 2.5);
    }

    #[test]
    #[ignore = "needs ../shared/mocap"]
    fn walk_and_run_keep_their_feet_in_step() {
        // Between the walk (0.4 on the axis) and the run (1.0): stick 0.75
        // ± 0.1 is 0.59 to 0.82 once the dead zone is taken off.
        assert_feet_in_step(&definition(), 0.75, 0.1);
    }

    #[test]
    #[ignore = "needs ../shared/mocap"]
    fn footsteps_alternate_from_walk_to_run() {
        assert_footsteps_alternate(&definition());
    }

    #[test]
    #[ignore = "needs ../shared/mocap"]
    fn the_closed_run_loop_meets_itself() {
        // The capture's first and last frames differ; closed at load, the
        // last frame is the first pose again (but for the travel).
        let def = definition();
        let run = def.clips().iter().find(|c| c.name == "run").unwrap();
        let (first, last) = (run.clip.rotations(0), run.clip.rotations(run.frames() - 1));
        let worst = first[1..]
            .iter()
            .zip(&last[1..])
            .map(|(a, b)| a.angle_between(*b))
            .fold(0.0f32, f32::max);
        assert!(worst < 2e-3, "joints differ by {worst} rad across the loop");
        let open = clipgraph::bvh::read_file(clipgraph::testdata::mocap_file(
            "games105/motion_running.bvh",
        ))
        .unwrap();
        let (a, b) = (open.rotations(0), open.rotations(open.frame_count() - 1));
        let gap = a
            .iter()
            .zip(b)
            .skip(1)
            .map(|(x, y)| x.angle_between(*y))
            .fold(0.0f32, f32::max);
        assert!(gap > 0.05, "the capture itself is open by {gap} rad only");
    }
}
