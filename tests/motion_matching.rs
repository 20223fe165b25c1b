//! Motion-matching states (`matching:` in a states file) on the project's
//! own clips, `states/locomotion_matched.ron`: loading, validation with
//! positions, deterministic replays (a pinned hash, the same in debug and
//! release), inertialized jumps, and trajectory following over the square,
//! figure-eight and reversal traces.

mod common;

use clipgraph::fk::{ModelPose, local_to_model};
use clipgraph::machine::following::{FollowingFigures, FollowingRecorder};
use clipgraph::machine::load::load_source;
use clipgraph::machine::replay::{ReplayOptions, replay};
use clipgraph::machine::replay_figures::{FigureRecorder, ReplayFigures};
use clipgraph::machine::{Controller, EventKind, InputFrame};
use common::{assert_reported, position};
use std::path::PathBuf;
use std::sync::Arc;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn states_path() -> PathBuf {
    root().join("states/locomotion_matched.ron")
}

fn matched() -> Controller {
    Controller::load(states_path()).unwrap()
}

fn inputs(c: &Controller, trace: &str) -> Vec<InputFrame> {
    common::trace_inputs(c, trace)
}

/// What one replay of a trace measured.
struct Followed {
    following: FollowingFigures,
    figures: ReplayFigures,
    searches: usize,
    jumps: usize,
}

/// Replays a trace with the trajectory-following and the player's figures.
fn follow(mut c: Controller, trace: &str) -> Followed {
    let frames = inputs(&c, trace);
    let mut following = FollowingRecorder::new(&c);
    let mut figures = FigureRecorder::new(&c);
    let (mut searches, mut jumps) = (0, 0);
    for input in &frames {
        c.tick(input);
        following.observe(&c);
        figures.observe(&c);
        searches += c.match_searches().len();
        jumps += c.match_searches().iter().filter(|m| m.jumped).count();
        c.clear_events();
    }
    Followed {
        following: following.figures(),
        figures: figures.figures(),
        searches,
        jumps,
    }
}

/// The trajectory-following traces.
const FOLLOWING: [&str; 3] = ["square.ron", "figure_eight.ron", "reversals.ron"];

#[test]
fn the_matched_controller_loads_its_database() {
    let c = matched();
    let def = c.definition();
    assert_eq!(c.state_name(), "idle");
    let s = &def.states()[def.state_index("move").unwrap()];
    let m = s.matching.as_ref().expect("a matching state");
    assert_eq!(m.clips.len(), 9);
    assert_eq!(m.database.clip_count(), 9);
    let frames: usize = m.clips.iter().map(|&k| def.clips()[k].frames()).sum();
    assert_eq!(m.database.frames(), frames);
    // Every clip loops: nothing is cut from the ends.
    assert_eq!(m.database.searchable_count(), frames);
    assert_eq!((m.interval, m.max_speed), (6, 3.5));
    // Leaving for idle searches a matrix from every database clip.
    let idle = def.clips().iter().position(|c| c.name == "idle").unwrap();
    for &k in &m.clips {
        assert!(def.matrix(k, idle).is_some(), "{}", def.clips()[k].name);
    }
}

#[test]
fn a_matched_replay_is_deterministic_and_pinned() {
    // The same in debug and release (`.ci/run` runs the tests in both).
    const GOLDEN: &str = "4a65b195f967fc3e";
    let run = |trace: &str| {
        let mut c = matched();
        let frames = inputs(&c, trace);
        replay(&mut c, frames, ReplayOptions::default())
    };
    let a = run("reversals.ron");
    let b = run("reversals.ron");
    assert_eq!(a.hash.hex(), b.hash.hex());
    assert_eq!(a.timeline_json(), b.timeline_json());
    let json = a.timeline_json();
    let matches: Vec<&serde_json::Value> = json
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["event"] == "match")
        .collect();
    assert!(matches.len() > 100, "{} searches", matches.len());
    for m in &matches {
        for key in ["tick", "state", "clip", "frame", "cost", "jumped"] {
            assert!(!m[key].is_null(), "{key} missing in {m}");
        }
    }
    assert!(matches.iter().any(|m| m["jumped"] == true));
    assert!(matches.iter().any(|m| m["jumped"] == false));
    assert_eq!(a.hash.hex(), GOLDEN, "golden hash of reversals.ron");
}

/// The largest change of velocity (second difference of world positions,
/// over every joint) from tick to tick of the blended output.
fn jerks(mut c: Controller, trace: &str) -> (Vec<f64>, Vec<bool>) {
    let frames = inputs(&c, trace);
    let n = c.skeleton().len();
    let mut models = [ModelPose::new(n), ModelPose::new(n), ModelPose::new(n)];
    let (mut out, mut jumped) = (Vec::new(), Vec::new());
    for (t, input) in frames.iter().enumerate() {
        c.tick(input);
        models.rotate_left(1);
        local_to_model(c.skeleton(), c.blended_pose(), &mut models[2]);
        let jump = c.match_searches().iter().any(|m| m.jumped);
        c.clear_events();
        if t < 2 {
            continue;
        }
        let worst = (0..n)
            .map(|j| {
                let [a, b, d] = [0, 1, 2].map(|k| models[k].world_position(j));
                (d - 2.0 * b + a).length()
            })
            .fold(0.0, f64::max);
        out.push(worst);
        jumped.push(jump);
    }
    (out, jumped)
}

/// The states file with the jumps' blend replaced.
fn with_blend(blend: &str) -> Controller {
    let text = std::fs::read_to_string(states_path()).unwrap();
    let text = text.replace(
        "blend: Inertialize(halflife: 0.1),\n                steering",
        &format!("blend: {blend},\n                steering"),
    );
    let def = load_source(&states_path(), &text).unwrap();
    Controller::new(Arc::new(def))
}

#[test]
fn jumps_are_inertialized_without_a_seam() {
    let (smooth, jumps) = jerks(matched(), "figure_eight.ron");
    let (cut, cut_jumps) = jerks(with_blend("Cut"), "figure_eight.ron");
    let at_jumps = |v: &[f64], j: &[bool]| -> Vec<f64> {
        v.iter()
            .zip(j)
            .filter(|(_, j)| **j)
            .map(|(x, _)| *x)
            .collect()
    };
    let (s, c) = (at_jumps(&smooth, &jumps), at_jumps(&cut, &cut_jumps));
    assert!(
        s.len() > 20 && c.len() > 20,
        "{} and {} jumps",
        s.len(),
        c.len()
    );
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let others: Vec<f64> = smooth
        .iter()
        .zip(&jumps)
        .filter(|(_, j)| !**j)
        .map(|(x, _)| *x)
        .collect();
    let (ms, mc, mo) = (median(s.clone()), median(c.clone()), median(others));
    println!(
        "velocity change at jumps: inertialized {ms:.4} m/tick, cut {mc:.4}, other ticks {mo:.4}"
    );
    assert!(
        ms <= 1.5 * mo,
        "inertialized jumps {ms} against {mo} elsewhere"
    );
    assert!(
        mc >= 3.0 * ms,
        "a cut {mc} should show the seam the inertializer hides ({ms})"
    );
}

/// Prints a replay's trajectory figures and asserts the issue's bars: the
/// facing within 15° of a new stick direction in 0.3 s (median), the root
/// within 0.3 m of where the simulation put it 0.5 s before (median).
fn assert_follows(label: &str, trace: &str, f: &Followed) {
    let g = &f.following;
    println!(
        "{label}{trace}: {g}; {} searches, {} jumps, skating {:.2} cm/s (clips {:.2}), sliding {:.2} (clips {:.2})",
        f.searches,
        f.jumps,
        f.figures.skating,
        f.figures.skating_clips,
        f.figures.sliding,
        f.figures.sliding_clips
    );
    assert!(g.turns >= 7 && g.distance_ticks > 600, "{trace}: {g:?}");
    assert!(
        g.turn_median <= 0.3,
        "{trace}: facing took {} s",
        g.turn_median
    );
    assert!(
        g.distance_median < 0.3,
        "{trace}: {} m off",
        g.distance_median
    );
}

#[test]
fn the_character_follows_the_stick_on_the_synthetic_database() {
    for trace in FOLLOWING {
        let f = follow(matched(), trace);
        assert_follows("", trace, &f);
        assert!(f.jumps > 10, "{trace}: {} jumps", f.jumps);
        // The steering's pull is what the feet skate by on these clips
        // (none turns in place): measured 1.5 to 2.6 cm/s with the locks.
        assert!(
            f.figures.skating < 4.0,
            "{trace}: skating {}",
            f.figures.skating
        );
    }
}

/// Loads the shipped file with `edit` applied and returns its diagnostics.
fn problems(edit: impl Fn(String) -> String) -> (String, Vec<(usize, usize, String)>) {
    let text = edit(std::fs::read_to_string(states_path()).unwrap());
    let err = load_source(&states_path(), &text).expect_err("the file is bad");
    let found = err
        .0
        .into_iter()
        .map(|d| (d.line, d.column, d.message))
        .collect();
    (text, found)
}

#[test]
fn matching_problems_are_reported_at_once_with_positions() {
    let (text, found) = problems(|t| {
        t.replace("(clip: \"jog\")", "(clip: \"jgo\")")
            .replace("(clip: \"run\")", "(clip: \"run\", exclude: [(0.5, 9.0)])")
            .replace("interval: 6,", "interval: 0,")
            .replace("max_speed: 3.5,", "max_speed: -2.0,")
            .replace("radius: 0.3,", "radius: 0.0,")
            .replace("foot_velocity: 1.0,", "foot_velocity: -1.0,")
    });
    assert_reported(
        &found,
        position(&text, "\"jgo\"", 0),
        "unknown clip \"jgo\"",
    );
    assert_reported(&found, position(&text, "0.5, 9.0", 0), "exclude (0.5, 9)");
    let (line, column) = position(&text, "interval: 0", 0);
    assert_reported(
        &found,
        (line, column + 10),
        "interval must be 1 tick or more",
    );
    assert_reported(
        &found,
        position(&text, "-2.0", 0),
        "max_speed must be positive",
    );
    assert_reported(
        &found,
        position(&text, "0.0,\n                ),", 0),
        "radius must be positive",
    );
    assert_reported(&found, position(&text, "-1.0", 0), "weight foot_velocity");
    // An empty database, and a matching state that also names a clip.
    let (text, found) = problems(|t| {
        let start = t
            .find("clips: [\n                    (clip: \"idle\")")
            .unwrap();
        let end = t[start..].find("],").unwrap() + start + 2;
        let mut t = t.clone();
        t.replace_range(start..end, "clips: [],");
        t.replace(
            "\"move\": (\n",
            "\"move\": (\n            clip: \"walk\",\n",
        )
    });
    let at = position(&text, "\"move\"", 0);
    assert_reported(&found, at, "needs at least one clip");
    assert_reported(&found, at, "names `matching` and a `clip`");
}

#[test]
fn a_jump_ends_the_entry_transition_it_takes_over_from() {
    // The entering transition's inertialization is restarted by the first
    // jump, so that transition ends there (interrupted) instead of staying
    // in flight for as long as the state keeps jumping.
    let mut c = matched();
    let forward = InputFrame {
        stick: glam::Vec2::Y,
        ..InputFrame::default()
    };
    let (mut entered, mut ended) = (false, false);
    for _ in 0..240 {
        c.tick(&forward);
        entered |= c.events().iter().any(|e| e.kind == EventKind::Started);
        let jumped = c.match_searches().iter().any(|s| s.jumped);
        if entered && jumped && c.events().iter().any(|e| e.kind == EventKind::Interrupted) {
            ended = true;
            assert!(c.transition_in_flight().is_none());
        }
        c.clear_events();
    }
    assert!(
        entered && ended,
        "entered {entered}, ended by a jump {ended}"
    );
    assert!(c.transition_in_flight().is_none());
}

#[test]
fn entering_searches_the_database_from_the_pose_on_screen() {
    // Standing, then the stick pushed ahead: the idle clip state hands over
    // to the matching state, which enters where the search says (logged as
    // a jump on the tick the transition starts), and letting go goes back.
    let mut c = matched();
    let mut entered = None;
    for t in 0..240 {
        let stick = if (20..160).contains(&t) {
            glam::Vec2::Y
        } else {
            glam::Vec2::ZERO
        };
        c.tick(&InputFrame {
            stick,
            ..InputFrame::default()
        });
        let started = c.events().iter().find(|e| e.kind == EventKind::Started);
        if let Some(e) = started.filter(|e| c.definition().states()[e.to].name == "move") {
            let search = c
                .match_searches()
                .first()
                .expect("the entry search is logged");
            assert!(search.jumped && search.tick == e.tick);
            assert_eq!((search.clip, search.frame), (e.target_clip, e.target_frame));
            entered = Some(e.tick);
        }
        c.clear_events();
        if t == 150 {
            assert_eq!(c.state_name(), "move");
            assert!(
                c.root_frame().origin.z > 1.0,
                "walked {}",
                c.root_frame().origin.z
            );
        }
    }
    assert!(entered.is_some_and(|t| t < 30), "entered at {entered:?}");
    assert_eq!(c.state_name(), "idle");
}

#[test]
fn the_readme_example_loads() {
    // The README's complete matching state, in place of the shipped one.
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let section = &readme[readme.find("### Motion-matching states").unwrap()..];
    let start = section.find("```ron\n").unwrap() + 7;
    let example = &section[start..start + section[start..].find("```").unwrap()];
    let text = std::fs::read_to_string(states_path()).unwrap();
    let from = text.find("        \"move\": (").unwrap();
    let to = text.find("    },\n    transitions").unwrap();
    let text = format!("{}{example}{}", &text[..from], &text[to..]);
    let def = load_source(&states_path(), &text).unwrap();
    let m = def.states()[def.state_index("move").unwrap()]
        .matching
        .as_ref()
        .unwrap();
    assert_eq!(m.clips.len(), 3);
    // The run's first 0.2 s (frames 0..=12) are never searched.
    let run = m.database.clip_range(1);
    assert!((run.start..run.start + 13).all(|f| !m.database.is_searchable(f)));
    assert!(m.database.is_searchable(run.start + 13));
}

fn games105() -> Controller {
    assert!(
        std::path::Path::new(&clipgraph::testdata::mocap_dir())
            .join("games105")
            .is_dir()
    );
    Controller::load(root().join("states/games105_matched.ron")).unwrap()
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn games105_follows_the_stick_and_replays_deterministically() {
    for trace in FOLLOWING {
        let f = follow(games105(), trace);
        assert_follows("games105 ", trace, &f);
        // No more than the captured clips' own skating, with some room.
        let (skating, own) = (f.figures.skating, f.figures.skating_clips);
        assert!(
            skating <= 1.5 * own,
            "{trace}: skating {skating}, clips' {own}"
        );
    }
    const GOLDEN: &str = "62e8e3d03558f46e";
    let run = || {
        let mut c = games105();
        let frames = inputs(&c, "figure_eight.ron");
        replay(&mut c, frames, ReplayOptions::default())
    };
    let (a, b) = (run(), run());
    assert_eq!(a.hash.hex(), b.hash.hex());
    assert_eq!(
        a.hash.hex(),
        GOLDEN,
        "golden hash of figure_eight.ron on games105"
    );
}
