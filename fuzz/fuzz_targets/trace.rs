//! The trace reader on arbitrary text: a parse error names a line and
//! column; a trace that parses writes back to text that parses to the same
//! trace, and one that also fits the shipped locomotion controller, or the
//! game parameters' test controller (its params and triggers applied),
//! plays into it (at most [`TICKS`] ticks) with finite output and unit
//! quaternions; a parameter error names a place inside the text.
#![no_main]

use clipgraph::fk::ModelPose;
use clipgraph::machine::{Controller, Trace, TraceError};
use clipgraph_fuzz::{check_controller, locomotion, params};
use libfuzzer_sys::fuzz_target;
use std::sync::Arc;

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

    let lines = text.split('\n').count();
    for def in [locomotion(), params()] {
        let mut player = match trace.player_for(def, "fuzz.ron") {
            Ok(player) => player,
            Err(TraceError::Parameter { line, column, .. }) => {
                assert!(
                    line <= lines && (line == 0) == (column == 0),
                    "{line}:{column}"
                );
                continue;
            }
            Err(_) => continue,
        };
        let mut c = Controller::new(Arc::clone(def));
        let mut model = ModelPose::new(c.skeleton().len());
        for _ in 0..TICKS {
            let Some(input) = player.next_tick(&mut c).expect("made for this definition") else {
                break;
            };
            c.tick(&input);
            check_controller(&c, &mut model);
            c.clear_events();
        }
    }
});
