//! Motion-matching states (`matching:` in a states file) on the project's
//! own clips: `states/locomotion_matched.ron`.

use clipgraph::machine::following::{FollowingFigures, FollowingRecorder};
use clipgraph::machine::replay_figures::{FigureRecorder, ReplayFigures};
use clipgraph::machine::{Controller, InputFrame, Trace};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn matched() -> Controller {
    Controller::load(root().join("states/locomotion_matched.ron")).unwrap()
}

fn inputs(c: &Controller, trace: &Path) -> Vec<InputFrame> {
    let def = c.definition();
    Trace::load(trace)
        .unwrap()
        .player(&def.button_names(), def.tick_rate())
        .unwrap()
        .collect()
}

/// Replays a trace, with the trajectory-following and the player's figures.
fn follow(mut c: Controller, trace: &str) -> (FollowingFigures, ReplayFigures, usize, usize) {
    let frames = inputs(&c, &root().join("tests/traces").join(trace));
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
    (following.figures(), figures.figures(), searches, jumps)
}

#[test]
fn explore() {
    for trace in [
        "square.ron",
        "figure_eight.ron",
        "reversals.ron",
        "sharp_turns.ron",
    ] {
        let (f, r, s, j) = follow(matched(), trace);
        println!(
            "{trace}: {f:?}\n  searches {s} jumps {j} skating {:.2} (clips {:.2}) sliding {:.2} (clips {:.2})",
            r.skating, r.skating_clips, r.sliding, r.sliding_clips
        );
    }
}
