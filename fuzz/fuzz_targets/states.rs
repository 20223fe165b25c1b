//! States-file text through parsing, validation and preparation, on the
//! fixture clips and under a small memory budget: an error carries
//! `FILE:LINE:COLUMN` (line 0 for whole-file problems such as sizes); a file
//! that loads runs a controller for a few hundred ticks of scripted input
//! with finite output and unit quaternions.
#![no_main]

use clipgraph::machine::load::load_source_with;
use clipgraph_fuzz::{LOAD_OPTIONS, fixture_states_path, run_scripted};
use libfuzzer_sys::fuzz_target;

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
    run_scripted(def, TICKS);
});
