//! The search: the brute-force reference and the exact accelerated search
//! over nested bounding boxes of runs of frames (by default Holden's two
//! levels, 64 and 16 frames; any nesting can be asked for).
//!
//! ```text
//!  frames  0 ······· 15 16 ······ 31 32 ····· 47 48 ····· 63 64 ···
//!          └  16 box  ┘└  16 box   ┘└  16 box  ┘└  16 box  ┘
//!          └──────────────────── 64 box ─────────────────────┘
//! ```
//!
//! Each box holds, per dimension, the least and greatest value over its
//! searchable frames. The distance from the query to the box,
//! `Σ_d (max(lo_d − q_d, 0) + max(q_d − hi_d, 0))²`, is a lower bound of
//! the cost of every frame in it, so a box whose bound is above the best
//! cost so far cannot hold the answer and is skipped with all it holds.
//!
//! **Why the answer is bit for bit brute force's.** Both paths visit
//! frames in increasing order, compute each cost with the one function
//! [`squared_distance`], and keep a frame only if it is strictly cheaper
//! than the best so far, so ties go to the lowest frame. The bound is
//! summed in the same lanes and order as the cost, and each of its terms is
//! at most the matching cost term even after rounding: for `q < lo ≤ x`,
//! `fl(q − lo)` and `fl(q − x)` are both ≤ 0 and rounding is monotone, so
//! `|fl(q − lo)| ≤ |fl(q − x)|` and the squares keep that order; inside the
//! box the term is 0. Rounded addition of non-negative terms is monotone
//! too, so the rounded bound is never above any rounded cost in its box. A
//! box is skipped only when its bound is *strictly* above the best cost,
//! so every skipped frame costs strictly more than a frame already found:
//! never the answer, and never a tie.

use super::{FeatureRow, MotionDbError, STRIDE};
use std::ops::Range;

/// The default box sizes, largest first: Holden's 64 and 16 frames.
pub const BOX_SIZES: [usize; 2] = [64, 16];

/// Lanes the cost is summed in: four partial sums over dimensions
/// `d ≡ lane (mod 4)`, added `(s₀ + s₁) + (s₂ + s₃)` at the end.
const LANES: usize = 4;

/// A search result: a database frame and what it costs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Match {
    /// The database frame.
    pub frame: usize,
    /// Its squared distance to the query.
    pub cost: f32,
}

/// What a search with a margin ([`super::Database::decide`]) says to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Decision {
    /// Play on: nothing beats the current frame by the margin.
    Stay {
        /// The current frame's cost.
        cost: f32,
    },
    /// Jump to this frame.
    Jump(Match),
}

/// `Σ_d (a_d − b_d)²` over a whole row: the cost of a frame. Summed in
/// four lanes, so the compiler keeps it in vector registers.
#[inline]
#[must_use]
pub fn squared_distance(a: &FeatureRow, b: &FeatureRow) -> f32 {
    sum_of_squares(|d| a[d] - b[d])
}

/// The distance from `q` to the box `lo..=hi`, summed exactly as
/// [`squared_distance`] sums, so it never exceeds the cost of a row inside
/// the box (see the module docs).
#[inline]
pub(super) fn box_distance(q: &FeatureRow, lo: &FeatureRow, hi: &FeatureRow) -> f32 {
    sum_of_squares(|d| positive(lo[d] - q[d]) + positive(q[d] - hi[d]))
}

/// `max(x, 0)` as one `maxps` (a NaN gives 0: a query with a NaN costs NaN
/// at every frame, so no frame is ever found, boxes or not).
#[inline(always)]
fn positive(x: f32) -> f32 {
    if x > 0.0 { x } else { 0.0 }
}

/// `Σ diff(d)²` for `d` in `0..STRIDE`, in a fixed order of lanes.
#[inline(always)]
fn sum_of_squares(diff: impl Fn(usize) -> f32) -> f32 {
    let mut acc = [0.0f32; LANES];
    for chunk in 0..STRIDE / LANES {
        for (lane, sum) in acc.iter_mut().enumerate() {
            let d = diff(chunk * LANES + lane);
            *sum += d * d;
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// The reference search over runs of searchable frames: the least cost
/// strictly below `limit`, ties to the lowest frame.
pub(super) fn brute_force(
    rows: &[FeatureRow],
    runs: &[Range<usize>],
    query: &FeatureRow,
    limit: f32,
) -> Option<Match> {
    let mut best = Best::new(limit);
    for run in runs {
        for (k, row) in rows[run.clone()].iter().enumerate() {
            best.offer(run.start + k, squared_distance(query, row));
        }
    }
    best.found()
}

/// The best frame so far.
struct Best {
    cost: f32,
    frame: Option<usize>,
}

impl Best {
    fn new(limit: f32) -> Best {
        Best {
            cost: limit,
            frame: None,
        }
    }

    #[inline(always)]
    fn offer(&mut self, frame: usize, cost: f32) {
        if cost < self.cost {
            self.cost = cost;
            self.frame = Some(frame);
        }
    }

    fn found(&self) -> Option<Match> {
        self.frame.map(|frame| Match {
            frame,
            cost: self.cost,
        })
    }
}

/// Per-dimension bounds of the searchable frames of one run of frames.
#[derive(Debug, Clone, PartialEq)]
struct Bounds {
    lo: FeatureRow,
    hi: FeatureRow,
    /// Whether any frame of the run is searchable (else lo > hi).
    any: bool,
}

impl Bounds {
    fn of(rows: &[FeatureRow], searchable: &[bool]) -> Bounds {
        let mut b = Bounds {
            lo: [f32::INFINITY; STRIDE],
            hi: [f32::NEG_INFINITY; STRIDE],
            any: false,
        };
        for (row, _) in rows.iter().zip(searchable).filter(|(_, s)| **s) {
            for (d, &v) in row.iter().enumerate() {
                b.lo[d] = b.lo[d].min(v);
                b.hi[d] = b.hi[d].max(v);
            }
            b.any = true;
        }
        b
    }

    /// Whether every frame in the box costs strictly more than `best`.
    #[inline]
    fn beyond(&self, query: &FeatureRow, best: f32) -> bool {
        !self.any || box_distance(query, &self.lo, &self.hi) > best
    }
}

/// Nested bounding boxes over the database's rows (see the module docs),
/// built at load from the searchable frames only.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchIndex {
    /// Frames per box at each level, largest first; each a multiple of
    /// the next.
    sizes: Vec<usize>,
    /// The boxes of each level, in frame order.
    levels: Vec<Vec<Bounds>>,
}

impl SearchIndex {
    /// The boxes of `rows` at each size of `sizes` (largest first, each a
    /// multiple of the next; frames `k·size..(k+1)·size`), bounding only
    /// the frames flagged in `searchable`.
    ///
    /// # Errors
    /// [`MotionDbError::Parameter`] if `sizes` is empty, holds a 0, or a
    /// size is not a multiple of the next.
    pub fn build(
        rows: &[FeatureRow],
        searchable: &[bool],
        sizes: &[usize],
    ) -> Result<SearchIndex, MotionDbError> {
        let nested = sizes
            .windows(2)
            .all(|w| w[1] > 0 && w[0] > w[1] && w[0] % w[1] == 0);
        if sizes.is_empty() || sizes.contains(&0) || !nested {
            return Err(MotionDbError::Parameter(format!(
                "search box sizes must be decreasing multiples of each other, found {sizes:?}"
            )));
        }
        let levels = sizes
            .iter()
            .map(|&size| {
                rows.chunks(size)
                    .zip(searchable.chunks(size))
                    .map(|(r, s)| Bounds::of(r, s))
                    .collect()
            })
            .collect();
        Ok(SearchIndex {
            sizes: sizes.to_vec(),
            levels,
        })
    }

    /// Frames per box at each level, largest first.
    #[must_use]
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// The number of boxes at each level, largest first.
    #[must_use]
    pub fn box_counts(&self) -> Vec<usize> {
        self.levels.iter().map(Vec::len).collect()
    }

    /// The least cost strictly below `limit` over the searchable frames,
    /// ties to the lowest frame: the same result as the brute force, bit
    /// for bit, skipping every box whose bound is above the best so far.
    /// `visits` counts the boxes and frames it looked at.
    pub(super) fn search(
        &self,
        rows: &[FeatureRow],
        searchable: &[bool],
        query: &FeatureRow,
        limit: f32,
        visits: &mut Visits,
    ) -> Option<Match> {
        let mut search = Descent {
            index: self,
            rows,
            searchable,
            query,
            best: Best::new(limit),
            visits,
        };
        for b in 0..self.levels[0].len() {
            search.visit(0, b);
        }
        search.best.found()
    }
}

/// One accelerated search in progress: boxes are visited depth first, in
/// frame order.
struct Descent<'a> {
    index: &'a SearchIndex,
    rows: &'a [FeatureRow],
    searchable: &'a [bool],
    query: &'a FeatureRow,
    best: Best,
    visits: &'a mut Visits,
}

impl Descent<'_> {
    /// Box `b` of level `level`: skipped if its bound is above the best so
    /// far, else its boxes one level down, or at the last level its frames.
    fn visit(&mut self, level: usize, b: usize) {
        self.visits.boxes += 1;
        if self.index.levels[level][b].beyond(self.query, self.best.cost) {
            return;
        }
        let size = self.index.sizes[level];
        match self.index.sizes.get(level + 1) {
            Some(&next) => {
                let inner = self.index.levels[level + 1].len();
                let per = size / next;
                for c in b * per..((b + 1) * per).min(inner) {
                    self.visit(level + 1, c);
                }
            }
            None => {
                let frames = b * size..((b + 1) * size).min(self.rows.len());
                let start = frames.start;
                let rows = self.rows[frames.clone()].iter();
                for (k, (row, &ok)) in rows.zip(&self.searchable[frames]).enumerate() {
                    if ok {
                        self.visits.frames += 1;
                        self.best
                            .offer(start + k, squared_distance(self.query, row));
                    }
                }
            }
        }
    }
}

/// How much of the database one accelerated search looked at: what the
/// boxes saved, for reports and benchmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Visits {
    /// Boxes whose bound was computed, at every level.
    pub boxes: usize,
    /// Frames whose cost was computed.
    pub frames: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (xorshift), for test data.
    fn noise(state: &mut u64) -> f32 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        ((*state >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    }

    fn rows(n: usize, seed: u64) -> Vec<FeatureRow> {
        let mut s = seed;
        let mut walk = [0.0f32; STRIDE];
        (0..n)
            .map(|_| {
                for v in walk.iter_mut().take(super::super::DIMS) {
                    *v += 0.1 * noise(&mut s);
                }
                walk
            })
            .collect()
    }

    #[test]
    fn the_box_bound_never_exceeds_a_cost_inside_it() {
        let data = rows(64, 3);
        let all = vec![true; 64];
        let b = Bounds::of(&data, &all);
        let mut s = 11;
        for _ in 0..2000 {
            let mut q = [0.0; STRIDE];
            for v in q.iter_mut().take(super::super::DIMS) {
                *v = 3.0 * noise(&mut s);
            }
            let bound = box_distance(&q, &b.lo, &b.hi);
            for r in &data {
                assert!(bound <= squared_distance(&q, r));
            }
        }
    }

    #[test]
    fn boxes_agree_with_brute_force_and_ties_go_low() {
        let mut data = rows(1000, 5);
        // Frames 700..716 repeat 100..116 exactly: ties.
        let copy: Vec<FeatureRow> = data[100..116].to_vec();
        data[700..716].copy_from_slice(&copy);
        let mut searchable = vec![true; data.len()];
        searchable[300..340].fill(false);
        searchable[990..].fill(false);
        let runs = vec![0..300, 340..990];
        let index = SearchIndex::build(&data, &searchable, &BOX_SIZES).unwrap();
        assert_eq!(index.box_counts(), vec![16, 63]);
        let three = SearchIndex::build(&data, &searchable, &[256, 64, 16]).unwrap();
        assert_eq!(three.box_counts(), vec![4, 16, 63]);
        let mut s = 99;
        for i in 0..3000 {
            let q = if i % 3 == 0 {
                data[(i * 7) % 1000]
            } else {
                let mut q = data[(i * 13) % 1000];
                for v in q.iter_mut().take(super::super::DIMS) {
                    *v += 0.2 * noise(&mut s);
                }
                q
            };
            let brute = brute_force(&data, &runs, &q, f32::INFINITY);
            let b = brute.unwrap();
            for boxes in [&index, &three] {
                let f = boxes.search(
                    &data,
                    &searchable,
                    &q,
                    f32::INFINITY,
                    &mut Visits::default(),
                );
                let f = f.unwrap();
                assert_eq!((b.frame, b.cost.to_bits()), (f.frame, f.cost.to_bits()));
            }
            assert!(searchable[b.frame]);
        }
        // A copied frame is found at its first occurrence.
        let found = index
            .search(
                &data,
                &searchable,
                &data[705],
                f32::INFINITY,
                &mut Visits::default(),
            )
            .unwrap();
        assert_eq!((found.frame, found.cost), (105, 0.0));
        // An excluded frame is never returned, even for its own row.
        let found = index
            .search(
                &data,
                &searchable,
                &data[320],
                f32::INFINITY,
                &mut Visits::default(),
            )
            .unwrap();
        assert!(!(300..340).contains(&found.frame) && found.cost > 0.0);
        for bad in [&[][..], &[64, 0], &[64, 24], &[16, 64]] {
            assert!(
                SearchIndex::build(&data, &searchable, bad).is_err(),
                "{bad:?}"
            );
        }
        // A limit below every cost finds nothing, in both.
        let limit = found.cost;
        assert_eq!(
            index.search(
                &data,
                &searchable,
                &data[320],
                limit,
                &mut Visits::default()
            ),
            None
        );
        assert_eq!(brute_force(&data, &runs, &data[320], limit), None);
    }
}
