//! States-file text through parsing, validation and preparation, on the
//! fixture clips and under a small memory budget: an error carries
//! `FILE:LINE:COLUMN` (line 0 for whole-file problems such as sizes); a file
//! that loads runs a controller for a few hundred ticks of scripted input
//! with finite output and unit quaternions.
#![no_main]

use clipgraph::fk::ModelPose;
use clipgraph::machine::Controller;
use clipgraph::machine::load::load_source_with;
use clipgraph_fuzz::{LOAD_OPTIONS, check_controller, fixture_states_path, scripted_input};
use libfuzzer_sys::fuzz_target;
use std::sync::Arc;

/// Ticks run on a definition that loads.
const TICKS: usize = 300;

fuzz_target!(|data: &[u8]| {
    let Ok(source) = std::str::from_utf8(data) else {
        return;
    };
    let path = fixture_states_path();
    let def = match load_source_with(&path, source, &LOAD_OPTIONS) {
        Ok(def) => def,
        Err(errors) => {
            assert!(!errors.0.is_empty(), "an error without a diagnostic");
            let lines = source.split('\n').count();
            for d in &errors.0 {
                assert_eq!(d.file, path, "{d}");
                assert!(d.line <= lines, "{d}: past the {lines} lines");
                assert!(!d.message.is_empty(), "an empty message");
            }
            return;
        }
    };
    let mut c = Controller::new(Arc::new(def));
    let mut model = ModelPose::new(c.skeleton().len());
    check_controller(&c, &mut model);
    for t in 0..TICKS {
        c.tick(&scripted_input(t));
        check_controller(&c, &mut model);
        c.clear_events();
    }
});
