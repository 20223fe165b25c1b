//! The trace reader on arbitrary text: a parse error names a line and
//! column; a trace that parses writes back to text that parses to the same
//! trace, and one that also fits the shipped locomotion controller plays
//! into it (at most [`TICKS`] ticks) with finite output and unit quaternions.
#![no_main]

use clipgraph::fk::ModelPose;
use clipgraph::machine::{Controller, Trace, TraceError};
use clipgraph_fuzz::{check_controller, locomotion};
use libfuzzer_sys::fuzz_target;
use std::sync::{Arc, OnceLock};

/// The most ticks one input plays.
const TICKS: usize = 120;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let trace = match Trace::parse(text, "fuzz.ron") {
        Ok(trace) => trace,
        Err(TraceError::Parse { line, column, .. }) => {
            let lines = text.split('\n').count();
            assert!(line >= 1 && line <= lines && column >= 1, "{line}:{column}");
            return;
        }
        Err(e) => panic!("parsing gave a non-parse error: {e}"),
    };
    let again = Trace::parse(&trace.to_ron(), "again.ron")
        .unwrap_or_else(|e| panic!("{e}:\n{}", trace.to_ron()));
    assert_eq!(again.to_ron(), trace.to_ron(), "the written trace changed");

    let def = locomotion();
    static BUTTONS: OnceLock<Vec<String>> = OnceLock::new();
    let buttons = BUTTONS.get_or_init(|| def.button_names());
    let Ok(player) = trace.player(buttons, def.tick_rate()) else {
        return;
    };
    let mut c = Controller::new(Arc::clone(def));
    let mut model = ModelPose::new(c.skeleton().len());
    for input in player.take(TICKS) {
        c.tick(&input);
        check_controller(&c, &mut model);
        c.clear_events();
    }
});
