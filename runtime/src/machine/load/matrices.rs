//! The similarity matrices a controller precomputes at load: one per
//! (source clip, target clip) pair that some transition can use, over whole
//! clips, with features normalised over the clips the states play, so
//! that costs compare across pairs. Clips that only animation layers play
//! are never searched and do not count.

use crate::machine::definition::{ClipData, State, Transition};
use crate::matching::{MatchConfig, MatchFeatures, feature_bytes_per_frame};
use crate::similarity::SimilarityMatrix;

/// The clip pairs the transitions can use, in a fixed order.
#[must_use]
pub fn pairs(clips: usize, states: &[State], transitions: &[Transition]) -> Vec<(usize, usize)> {
    let mut needed = vec![false; clips * clips];
    for t in transitions {
        for target in states[t.to].entry_clips() {
            for (s, state) in states.iter().enumerate() {
                let leaves = t.from.map_or(s != t.to, |f| f == s);
                for source in state.clips().filter(|_| leaves) {
                    needed[source * clips + target] = true;
                }
            }
        }
    }
    (0..clips * clips)
        .filter(|&k| needed[k])
        .map(|k| (k / clips, k % clips))
        .collect()
}

/// The bytes of one pair's matrix: one f32 per (source, target) frame.
#[must_use]
pub fn matrix_bytes(source_frames: usize, target_frames: usize) -> f64 {
    4.0 * source_frames as f64 * target_frames as f64
}

/// What [`build`] will allocate, estimated before it does: the features of
/// every clip, then each needed pair's matrix in [`pairs`] order.
#[must_use]
pub fn estimate(
    clips: &[ClipData],
    pairs: &[(usize, usize)],
    config: &MatchConfig,
) -> (f64, Vec<f64>) {
    let features = clips
        .iter()
        .map(|c| c.frames() as f64 * feature_bytes_per_frame(config, c.clip.joint_count()))
        .sum();
    let matrices = pairs
        .iter()
        .map(|&(a, b)| matrix_bytes(clips[a].frames(), clips[b].frames()))
        .collect();
    (features, matrices)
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
    let mut played = vec![false; n];
    for c in states.iter().flat_map(State::clips) {
        played[c] = true;
    }
    let graph: Vec<usize> = (0..n).filter(|&c| played[c]).collect();
    let all: Vec<&crate::Clip> = graph.iter().map(|&c| &clips[c].clip).collect();
    let built = MatchFeatures::build(&all, config).map_err(|e| format!("matching: {e}"))?;
    // Per clip, its features (none for a clip no state plays).
    let mut features: Vec<Option<MatchFeatures>> = (0..n).map(|_| None).collect();
    for (k, f) in graph.into_iter().zip(built) {
        features[k] = Some(f);
    }
    let of = |c: usize| {
        features[c]
            .as_ref()
            .expect("a transition's clips are played")
    };
    let mut matrices = Vec::new();
    let mut index = vec![None; n * n];
    for (a, b) in pairs(n, states, transitions) {
        let m = SimilarityMatrix::compute(of(a), 0..clips[a].frames(), of(b), 0..clips[b].frames())
            .map_err(|e| format!("similarity {} → {}: {e}", clips[a].name, clips[b].name))?;
        index[a * n + b] = Some(matrices.len());
        matrices.push(m);
    }
    Ok((matrices, index))
}
