//! A controller ticking over fuzzed input: sticks (in range, and any `f32`
//! at all), buttons, held for some ticks, swaps between definitions (same
//! and other clips, speeds and blends) and hot reloads from disk, good and
//! broken. After every tick the output is finite with unit quaternions; the
//! ticks per input are bounded, so a tick that hangs shows as a timeout.
#![no_main]

use arbitrary::Arbitrary;
use clipgraph::fk::ModelPose;
use clipgraph::machine::{Buttons, Controller, InputFrame};
use clipgraph_fuzz::{
    check_controller, fixture_dir, on_fixture, reload_targets, repo_root, write_shared,
};
use glam::Vec2;
use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

/// The most ticks one input runs.
const MAX_TICKS: usize = 300;

/// The most reloads from disk one input makes. Loading the good file takes
/// about 17 ms here (five clips, their matrices and foot contacts), 10 times
/// the ticks of an input, so only one input in [`GOOD_RELOAD_EVERY`] (by its
/// `start`) may make one; [`Op::Swap`] swaps in loaded definitions cheaply,
/// and the `states` target fuzzes loading itself.
const MAX_RELOADS: usize = 2;

/// See [`MAX_RELOADS`].
const GOOD_RELOAD_EVERY: u8 = 16;

#[derive(Debug, Arbitrary)]
enum Op {
    /// A stick in [−1, 1]² in steps of 1/127.
    Stick(i8, i8),
    /// Any stick at all: NaN, infinite, huge.
    RawStick(f32, f32),
    /// The buttons held.
    Buttons(u64),
    /// Ticks with the input as it is.
    Tick(u8),
    /// Swaps in one of the prepared definitions.
    Swap(u8),
    /// Reloads from disk: the fixture locomotion file, or a broken one.
    Reload(bool),
    /// Empties the event logs.
    ClearEvents,
}

#[derive(Debug, Arbitrary)]
struct Input {
    start: u8,
    ops: Vec<Op>,
}

/// A good and a broken states file on disk, beside the fixture clips.
fn reload_files() -> &'static (PathBuf, PathBuf) {
    static FILES: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    FILES.get_or_init(|| {
        let source = std::fs::read_to_string(repo_root().join("states/locomotion.ron"))
            .expect("states/locomotion.ron");
        let good = fixture_dir().join("reload.ron");
        write_shared(&good, &on_fixture(&source));
        let broken = fixture_dir().join("broken.ron");
        write_shared(
            &broken,
            &source.replace("\"idle\": (clip", "\"idle\": (clop"),
        );
        (good, broken)
    })
}

fuzz_target!(|input: Input| {
    let defs = reload_targets();
    let mut c = Controller::new(Arc::clone(&defs[usize::from(input.start) % defs.len()]));
    let mut model = ModelPose::new(c.skeleton().len());
    let mut frame = InputFrame::NEUTRAL;
    let (mut ticks, mut reloads) = (0, 0);
    for op in input.ops {
        match op {
            Op::Stick(x, y) => {
                frame.stick = Vec2::new(f32::from(x), f32::from(y)) / 127.0;
                frame.stick = frame.stick.clamp(Vec2::NEG_ONE, Vec2::ONE);
            }
            Op::RawStick(x, y) => frame.stick = Vec2::new(x, y),
            Op::Buttons(b) => frame.buttons = Buttons(b),
            Op::Tick(n) => {
                for _ in 0..=n {
                    if ticks == MAX_TICKS {
                        return;
                    }
                    c.tick(&frame);
                    ticks += 1;
                    check_controller(&c, &mut model);
                }
            }
            Op::Swap(k) => {
                c.swap_definition(Arc::clone(&defs[usize::from(k) % defs.len()]));
                model = ModelPose::new(c.skeleton().len());
                check_controller(&c, &mut model);
            }
            Op::Reload(good) => {
                if reloads == MAX_RELOADS
                    || (good && !input.start.is_multiple_of(GOOD_RELOAD_EVERY))
                {
                    continue;
                }
                reloads += 1;
                let (ok, broken) = reload_files();
                let before = c.definition().path().to_path_buf();
                match c.reload(if good { ok } else { broken }) {
                    Ok(()) => assert!(good, "the broken file loaded"),
                    Err(e) => {
                        assert!(!good, "the fixture file failed: {e}");
                        assert_eq!(c.definition().path(), before, "a failed reload swapped");
                    }
                }
                model = ModelPose::new(c.skeleton().len());
                check_controller(&c, &mut model);
            }
            Op::ClearEvents => c.clear_events(),
        }
    }
});
