//! The similarity matrices a controller precomputes at load: one per
//! (source clip, target clip) pair that some transition can use, over whole
//! clips, with features normalised over all of the controller's clips so
//! that costs compare across pairs.

use super::definition::{ClipData, State, Transition};
use crate::matching::{MatchConfig, MatchFeatures};
use crate::similarity::SimilarityMatrix;

/// The clip pairs the transitions can use, in a fixed order.
#[must_use]
pub fn pairs(clips: usize, states: &[State], transitions: &[Transition]) -> Vec<(usize, usize)> {
    let mut needed = vec![false; clips * clips];
    for t in transitions {
        let target = states[t.to].clip;
        for (s, state) in states.iter().enumerate() {
            let leaves = t.from.map_or(s != t.to, |f| f == s);
            if leaves {
                needed[state.clip * clips + target] = true;
            }
        }
    }
    (0..clips * clips)
        .filter(|&k| needed[k])
        .map(|k| (k / clips, k % clips))
        .collect()
}

/// Builds every needed matrix; entry `a * clips + b` of the index points
/// into the list.
pub fn build(
    clips: &[ClipData],
    states: &[State],
    transitions: &[Transition],
    config: &MatchConfig,
) -> Result<(Vec<SimilarityMatrix>, Vec<Option<usize>>), String> {
    let n = clips.len();
    let all: Vec<&crate::Clip> = clips.iter().map(|c| &c.clip).collect();
    let features = MatchFeatures::build(&all, config).map_err(|e| format!("matching: {e}"))?;
    let mut matrices = Vec::new();
    let mut index = vec![None; n * n];
    for (a, b) in pairs(n, states, transitions) {
        let m = SimilarityMatrix::compute(
            &features[a],
            0..clips[a].frames(),
            &features[b],
            0..clips[b].frames(),
        )
        .map_err(|e| format!("similarity {} → {}: {e}", clips[a].name, clips[b].name))?;
        index[a * n + b] = Some(matrices.len());
        matrices.push(m);
    }
    Ok((matrices, index))
}
