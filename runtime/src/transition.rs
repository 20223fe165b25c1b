//! The course's concatenation as one library call: bring clip B onto clip
//! A's skeleton and frame rate, find the best pair of frames, align B under
//! A and blend, and measure the result.
//!
//! ```text
//!  B ─remap by name─► resample to A's fps ─┐
//!  A ──────────────────────────────────────┴► SimilarityMatrix (windows)
//!                                             └► argmin (i, j) ─► blend_clips
//!                                                                   └► quality
//! ```

use crate::blend::{BlendError, BlendKind, Concatenation, blend_clips};
use crate::clip::Clip;
use crate::editing::{EditError, resample};
use crate::matching::{MatchConfig, MatchError};
use crate::quality::{TransitionQuality, transition_quality};
use crate::remap::{RemapError, Renames, remap};
use crate::sampling::Interp;
use crate::similarity::{Match, SimilarityMatrix};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// Why a transition could not be made.
#[derive(Debug, thiserror::Error)]
pub enum TransitionError {
    /// B's joints could not be matched to A's by name.
    #[error(transparent)]
    Remap(#[from] RemapError),
    /// B could not be resampled to A's frame rate.
    #[error(transparent)]
    Resample(#[from] EditError),
    /// The search failed (bad window, bad metric settings).
    #[error(transparent)]
    Match(#[from] MatchError),
    /// The blend failed.
    #[error(transparent)]
    Blend(#[from] BlendError),
}

/// Clip B with A's joint order (matched by name) and A's frame rate.
pub fn conform(a: &Clip, b: &Clip) -> Result<Clip, TransitionError> {
    let b = remap(b, a.skeleton(), &Renames::new())?;
    if (b.frame_time() - a.frame_time()).abs() <= 1e-6 * a.frame_time() {
        return Ok(b);
    }
    let b = resample(&b, a.fps(), Interp::Cubic)?;
    // Resampling snaps to whole ratios; carry A's exact frame time.
    let (skeleton, _, roots, rotations, translations) = b.into_parts();
    Ok(
        Clip::new(skeleton, a.frame_time(), roots, rotations, translations)
            .map_err(BlendError::from)?,
    )
}

/// What a concatenation searched, found and measured; the `concat`
/// command's JSON report.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TransitionReport {
    /// A's frame.
    pub i: usize,
    /// B's frame (after resampling to A's rate).
    pub j: usize,
    /// The matrix cost of the pair.
    pub cost: f32,
    /// The first and last output frames of the transition.
    pub transition: [usize; 2],
    /// Seam and foot-skating figures.
    pub quality: TransitionQuality,
}

/// Searches frames `window_a` of A and `window_b` of B (B already
/// [`conform`]ed) for the cheapest pair under `matching`, then blends there.
pub fn concatenate(
    a: &Clip,
    window_a: Range<usize>,
    b: &Clip,
    window_b: Range<usize>,
    matching: &MatchConfig,
    blend: &BlendKind,
) -> Result<(Concatenation, TransitionReport), TransitionError> {
    let matrix = SimilarityMatrix::between(a, window_a, b, window_b, matching)?;
    let best = matrix.argmin();
    concatenate_at(a, b, best, blend)
}

/// Blends A into B at a chosen pair and measures the result.
pub fn concatenate_at(
    a: &Clip,
    b: &Clip,
    at: Match,
    blend: &BlendKind,
) -> Result<(Concatenation, TransitionReport), TransitionError> {
    let cat = blend_clips(a, at.i, b, at.j, blend)?;
    let quality = transition_quality(&cat.clip, cat.transition, (a, at.i), (b, at.j));
    let report = TransitionReport {
        i: at.i,
        j: at.j,
        cost: at.cost,
        transition: cat.transition,
        quality,
    };
    Ok((cat, report))
}
