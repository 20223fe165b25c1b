//! Motion as a player sees it, on the shipped controllers over the
//! repository's traces: how soon input moves the character, and how much
//! the feet slide, with foot locking on and off. The locomotion controller
//! (the project's own clips) runs in plain `cargo test`; games105 (real
//! mocap) with `--ignored`.

use clipgraph::fk::{ModelPose, local_to_model};
use clipgraph::machine::replay_figures::{ReplayFigures, measure_replay};
use clipgraph::machine::{Controller, Definition, InputFrame, Trace};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The traces a player would try: walk and run, circles, sharp turns,
/// rapid toggling.
const TRACES: [&str; 4] = [
    "walk_run.ron",
    "circles.ron",
    "sharp_turns.ron",
    "toggling.ron",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn definition(states: &str) -> Definition {
    clipgraph::machine::load::load(&root().join("states").join(states)).unwrap()
}

fn inputs(def: &Definition, trace: &str) -> Vec<InputFrame> {
    Trace::load(&root().join("tests/traces").join(trace))
        .unwrap()
        .player(&def.button_names(), def.tick_rate())
        .unwrap()
        .collect()
}

/// The figures of each trace, in [`TRACES`] order, for a definition.
fn per_trace(def: &Arc<Definition>) -> Vec<ReplayFigures> {
    TRACES
        .iter()
        .map(|trace| measure_replay(&mut Controller::new(Arc::clone(def)), inputs(def, trace)))
        .collect()
}

/// The figures of every trace, pooled, for a definition.
fn figures(def: &Arc<Definition>) -> ReplayFigures {
    ReplayFigures::pooled(&per_trace(def)).unwrap()
}

/// The pooled figures with foot locking as shipped and switched off.
fn with_and_without_locks(states: &str) -> (ReplayFigures, ReplayFigures) {
    let locked = definition(states);
    assert!(
        locked.foot_locking().is_some(),
        "{states} ships with foot locking on"
    );
    let mut free = definition(states);
    free.disable_foot_locking();
    (figures(&Arc::new(locked)), figures(&Arc::new(free)))
}

/// Input reaches the pose within 100 ms on every trace: median at most 3
/// ticks and 95th percentile at most 6, from the tick a transition's
/// condition holds (and its search finds a pair) to the tick the pose
/// leaves the old state.
fn assert_responsive(states: &str) {
    let all = per_trace(&Arc::new(definition(states)));
    let pooled = ReplayFigures::pooled(&all).unwrap();
    assert!(pooled.delay.count >= 50, "{:?}", pooled.delay);
    for (trace, f) in TRACES.iter().zip(&all) {
        assert!(f.delay.count > 0, "{states} {trace}: no transitions");
        assert!(
            f.delay.median <= 3.0 && f.delay.p95 <= 6.0,
            "{states} {trace}: {:?}",
            f.delay
        );
    }
}

#[test]
fn locomotion_responds_within_100_ms_and_locks_cut_the_sliding() {
    assert_responsive("locomotion.ron");
    let (locked, free) = with_and_without_locks("locomotion.ron");
    // Without locks, blends slide the feet at many times the clips' own
    // skating; the locks cut that at least fourfold inside blends and
    // leave the rest no worse.
    assert!(
        locked.skating_in_blends * 4.0 <= free.skating_in_blends,
        "in blends {:.2} with locks, {:.2} without",
        locked.skating_in_blends,
        free.skating_in_blends
    );
    assert!(
        locked.skating * 4.0 <= free.skating,
        "whole {:.2} with locks, {:.2} without",
        locked.skating,
        free.skating
    );
    assert!(locked.skating_outside <= free.skating_outside * 1.05);
    // Against the clips' own skating (0.3 cm/s: clips made with planted
    // feet): turns pivot on the planted foot and carried feet are lifted, so
    // the whole replays stay within a quarter of it and blends within 2.5 ×
    // (measured 1.11 × and 2.2 ×). The aim is 1 × and 1.5 ×.
    let own = locked.skating_clips;
    assert!(
        locked.skating <= 1.25 * own && locked.skating_in_blends <= 2.5 * own,
        "whole {:.3}, in blends {:.3}, clips' own {own:.3} cm/s",
        locked.skating,
        locked.skating_in_blends
    );
}

#[test]
fn a_locked_foot_does_not_move_on_the_floor() {
    // Steering in circles turns the body over a planted foot: while a foot
    // is locked, its toe stays where it was put. Where the leg would have
    // to stretch past its reach the IK stops the ankle there, so the toe
    // may give a little: nearly always under 5 mm, never 3 cm.
    let def = Arc::new(definition("locomotion.ron"));
    let feet = def.foot_locking().as_ref().unwrap().feet.clone();
    let mut c = Controller::new(Arc::clone(&def));
    let mut model = ModelPose::new(def.skeleton().len());
    let mut held: Vec<Option<glam::DVec3>> = vec![None; feet.len()];
    let mut locked_ticks = 0;
    let mut gave = 0;
    for input in inputs(&def, "circles.ron") {
        c.tick(&input);
        c.clear_events();
        local_to_model(def.skeleton(), c.pose(), &mut model);
        for (k, foot) in feet.iter().enumerate() {
            let toe = model.world_position(foot.toe);
            if !c.foot_locked(k) {
                held[k] = None;
                continue;
            }
            locked_ticks += 1;
            let at = *held[k].get_or_insert(toe);
            let slid = (toe.x - at.x).hypot(toe.z - at.z);
            assert!(slid < 0.03, "tick {}: locked toe slid {slid} m", c.ticks());
            gave += usize::from(slid > 0.005);
        }
    }
    assert!(locked_ticks > 500, "only {locked_ticks} locked foot-ticks");
    assert!(
        gave * 20 <= locked_ticks,
        "{gave} of {locked_ticks} locked foot-ticks gave more than 5 mm"
    );
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn games105_responds_within_100_ms_and_skates_no_more_than_its_clips() {
    assert!(
        Path::new(&clipgraph::testdata::mocap_dir())
            .join("games105")
            .is_dir()
    );
    assert_responsive("games105.ron");
    let (locked, free) = with_and_without_locks("games105.ron");
    assert!(
        locked.skating_in_blends <= 1.5 * locked.skating_clips,
        "in blends {:.2}, clips' own {:.2}",
        locked.skating_in_blends,
        locked.skating_clips
    );
    assert!(
        locked.skating <= locked.skating_clips,
        "whole {:.2}, clips' own {:.2}",
        locked.skating,
        locked.skating_clips
    );
    assert!(locked.skating < free.skating, "the locks must help");
}

/// No knee pops: over the toggling trace (run held and let go every few
/// steps, so locks are let go in every phase of the stride), no knee's angle
/// changes faster in a tick than the definition's own clips ever change
/// one. Without the lock's knee limit the locomotion controller's knees
/// moved 13.8°/tick here, against the clips' 12.0.
fn assert_knees_keep_the_clips_pace(states: &str) {
    let def = Arc::new(definition(states));
    let f = measure_replay(
        &mut Controller::new(Arc::clone(&def)),
        inputs(&def, "toggling.ron"),
    );
    assert!(
        f.knee.max_rate <= f.knee.clips_max_rate,
        "{states}: knees moved {:.2}°/tick, the clips at most {:.2}",
        f.knee.max_rate,
        f.knee.clips_max_rate
    );
    assert!(
        f.knee.min_from_straight > 0.0,
        "{states}: a knee went straight"
    );
}

#[test]
fn locomotion_knees_never_move_faster_than_the_clips() {
    assert_knees_keep_the_clips_pace("locomotion.ron");
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn games105_knees_never_move_faster_than_the_clips() {
    assert_knees_keep_the_clips_pace("games105.ron");
}
