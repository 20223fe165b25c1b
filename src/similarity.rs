//! The pose-similarity matrix between a window of clip A and a window of
//! clip B: the cost of every transition A[i] → B[j].
//!
//! ```text
//!            B frames j →
//!          ┌──────────────┐
//!   A  i   │ ░░▒▒▓▓██▓▓▒▒ │   cost(i, j) = |a_i|² + |b_j|² − 2 a_i·b_j
//!   frames │ ▒▒░░▒▒▓▓██▓▓ │   (or Kovar's aligned point-cloud cost)
//!   ↓      │ ▓▓▒▒░·░▒▓▓██ │   · argmin, local minima below a threshold
//!          └──────────────┘
//! ```
//!
//! The kernel works on contiguous, padded f32 rows: each cell accumulates
//! eight lanes of products in a fixed order and sums the lanes in a fixed
//! order, on a 2 × 4 tile of rows and columns so that each loaded value is
//! used several times. Rows are shared out with rayon; every cell is computed
//! the same way whichever thread computes it, so the matrix is identical for
//! any thread count. Row norms use the very same summation, so a frame
//! compared with itself costs exactly zero.

use crate::clip::Clip;
use crate::matching::{LANES, MatchConfig, MatchError, MatchFeatures, RowLayout};
use rayon::prelude::*;
use std::ops::Range;

/// Rows of A per rayon task.
const BLOCK_ROWS: usize = 32;

/// Columns of B per cache band (64 rows of 96 floats is 24 KiB).
const BLOCK_COLS: usize = 128;

/// One transition candidate: A's frame `i`, B's frame `j` and its cost.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Match {
    /// The frame of clip A.
    pub i: usize,
    /// The frame of clip B.
    pub j: usize,
    /// The cost of going from A[i] to B[j].
    pub cost: f32,
}

/// Dense transition costs between frames `rows` of A and `cols` of B.
#[derive(Debug, Clone, PartialEq)]
pub struct SimilarityMatrix {
    rows: Range<usize>,
    cols: Range<usize>,
    costs: Vec<f32>,
}

impl SimilarityMatrix {
    /// Builds features for both clips (normalised over both) and computes the
    /// matrix over the given frame windows.
    pub fn between(
        a: &Clip,
        rows: Range<usize>,
        b: &Clip,
        cols: Range<usize>,
        config: &MatchConfig,
    ) -> Result<SimilarityMatrix, MatchError> {
        let feats = MatchFeatures::build(&[a, b], config)?;
        SimilarityMatrix::compute(&feats[0], rows, &feats[1], cols)
    }

    /// Computes the matrix from prebuilt features (built together, so that
    /// they share a normalisation and a layout).
    pub fn compute(
        a: &MatchFeatures,
        rows: Range<usize>,
        b: &MatchFeatures,
        cols: Range<usize>,
    ) -> Result<SimilarityMatrix, MatchError> {
        if a.layout() != b.layout() || a.stride() != b.stride() {
            return Err(MatchError::Mismatch);
        }
        for (w, f) in [(&rows, a), (&cols, b)] {
            if w.start >= w.end || w.end > f.frames() {
                return Err(MatchError::Window {
                    start: w.start,
                    end: w.end,
                    frames: f.frames(),
                });
            }
        }
        let width = cols.len();
        let mut costs = vec![0.0f32; rows.len() * width];
        let a_rows = a.rows(rows.start, rows.end);
        let b_rows = b.rows(cols.start, cols.end);
        let kernel = Kernel::new(a.layout(), a.stride(), a_rows, b_rows);
        costs
            .par_chunks_mut(BLOCK_ROWS * width)
            .enumerate()
            .for_each(|(block, out)| kernel.fill_block_dispatch(BLOCK_ROWS * block, out, width));
        Ok(SimilarityMatrix { rows, cols, costs })
    }

    /// The frames of A the matrix covers.
    #[must_use]
    pub fn rows(&self) -> Range<usize> {
        self.rows.clone()
    }

    /// The frames of B the matrix covers.
    #[must_use]
    pub fn cols(&self) -> Range<usize> {
        self.cols.clone()
    }

    /// Every cost, row-major (A's frames down, B's across).
    #[must_use]
    pub fn costs(&self) -> &[f32] {
        &self.costs
    }

    /// The costs of A's frame `i` against every covered frame of B.
    #[must_use]
    pub fn row(&self, i: usize) -> Option<&[f32]> {
        let w = self.cols.len();
        self.rows
            .contains(&i)
            .then(|| &self.costs[(i - self.rows.start) * w..(i - self.rows.start + 1) * w])
    }

    /// The cost of A[i] → B[j] (clip frame numbers), if the matrix covers it.
    #[must_use]
    pub fn cost(&self, i: usize, j: usize) -> Option<f32> {
        if !self.cols.contains(&j) {
            return None;
        }
        self.row(i).map(|r| r[j - self.cols.start])
    }

    fn at(&self, r: usize, c: usize) -> Match {
        Match {
            i: self.rows.start + r,
            j: self.cols.start + c,
            cost: self.costs[r * self.cols.len() + c],
        }
    }

    /// The cheapest pair; ties go to the first in row-major order.
    #[must_use]
    pub fn argmin(&self) -> Match {
        let (k, _) = self
            .costs
            .iter()
            .enumerate()
            .fold(
                (0, f32::INFINITY),
                |best, (k, &c)| if c < best.1 { (k, c) } else { best },
            );
        let w = self.cols.len();
        self.at(k / w, k % w)
    }

    /// Every local minimum with cost at most `threshold`, cheapest first: a
    /// cell none of whose eight neighbours is cheaper (ties broken by
    /// row-major order, so a flat valley gives one minimum).
    #[must_use]
    pub fn local_minima(&self, threshold: f32) -> Vec<Match> {
        let (h, w) = (self.rows.len(), self.cols.len());
        let key = |r: usize, c: usize| (self.costs[r * w + c], r * w + c);
        let mut out: Vec<Match> = (0..h)
            .flat_map(|r| (0..w).map(move |c| (r, c)))
            .filter(|&(r, c)| {
                let me = key(r, c);
                me.0 <= threshold
                    && neighbours(r, c, h, w).all(|(nr, nc)| {
                        let other = key(nr, nc);
                        other.0 > me.0 || (other.0 == me.0 && other.1 > me.1)
                    })
            })
            .map(|(r, c)| self.at(r, c))
            .collect();
        out.sort_by(|x, y| x.cost.total_cmp(&y.cost).then((x.i, x.j).cmp(&(y.i, y.j))));
        out
    }

    /// Local minima at most `threshold`, cheapest first, each at least
    /// `separation` frames away (in A or in B) from every cheaper one kept:
    /// the distinct transition candidates, without the ripples of one
    /// valley.
    #[must_use]
    pub fn distinct_minima(&self, threshold: f32, separation: usize) -> Vec<Match> {
        let mut kept: Vec<Match> = Vec::new();
        for m in self.local_minima(threshold) {
            if kept
                .iter()
                .all(|k| k.i.abs_diff(m.i) >= separation || k.j.abs_diff(m.j) >= separation)
            {
                kept.push(m);
            }
        }
        kept
    }
}

/// The up to eight neighbours of a cell inside an `h × w` grid.
fn neighbours(r: usize, c: usize, h: usize, w: usize) -> impl Iterator<Item = (usize, usize)> {
    (-1i64..=1)
        .flat_map(|dr| (-1i64..=1).map(move |dc| (dr, dc)))
        .filter(|&d| d != (0, 0))
        .filter_map(move |(dr, dc)| {
            let (nr, nc) = (r as i64 + dr, c as i64 + dc);
            (nr >= 0 && nc >= 0 && (nr as usize) < h && (nc as usize) < w)
                .then_some((nr as usize, nc as usize))
        })
}

/// The matrix kernel over two blocks of rows.
struct Kernel<'a> {
    layout: RowLayout,
    stride: usize,
    a: &'a [f32],
    b: &'a [f32],
    /// Per row of A and B: the squared norms the layout needs (the whole row
    /// for Euclidean; heights and floor block for point clouds).
    a_norms: Vec<[f32; 2]>,
    b_norms: Vec<[f32; 2]>,
    /// Whether the processor has AVX2, so tiles can use eight-lane registers.
    avx2: bool,
}

impl<'a> Kernel<'a> {
    fn new(layout: RowLayout, stride: usize, a: &'a [f32], b: &'a [f32]) -> Kernel<'a> {
        let norms = |rows: &[f32]| -> Vec<[f32; 2]> {
            rows.chunks_exact(stride)
                .map(|r| match layout {
                    RowLayout::Euclidean => [dot(r, r), 0.0],
                    RowLayout::PointCloud { height, floor } => {
                        let (y, u) = (&r[..height], &r[height..height + floor]);
                        [dot(y, y), dot(u, u)]
                    }
                })
                .collect()
        };
        Kernel {
            layout,
            stride,
            a,
            b,
            a_norms: norms(a),
            b_norms: norms(b),
            avx2: has_avx2(),
        }
    }

    #[inline(always)]
    fn a_row(&self, r: usize) -> &[f32] {
        &self.a[r * self.stride..(r + 1) * self.stride]
    }

    #[inline(always)]
    fn b_row(&self, c: usize) -> &[f32] {
        &self.b[c * self.stride..(c + 1) * self.stride]
    }

    /// Fills a block of output rows, compiled for AVX2 where the processor
    /// has it. Both paths do the same IEEE multiplications and additions in
    /// the same order (no fused multiply-add), so they give the same bits.
    fn fill_block_dispatch(&self, r0: usize, out: &mut [f32], width: usize) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `avx2` is set only when the processor supports AVX2.
            unsafe { self.fill_block_avx2(r0, out, width) };
            return;
        }
        self.fill_block(r0, out, width);
    }

    /// [`Kernel::fill_block`] compiled for AVX2 (eight f32 lanes per register).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn fill_block_avx2(&self, r0: usize, out: &mut [f32], width: usize) {
        self.fill_block(r0, out, width);
    }

    /// Fills the output rows of a block starting at A row `r0`, a band of
    /// [`BLOCK_COLS`] columns at a time so that those B rows stay in cache
    /// while every row pair of the block passes over them.
    #[inline(always)]
    fn fill_block(&self, r0: usize, out: &mut [f32], width: usize) {
        let nrows = out.len() / width;
        for c0 in (0..width).step_by(BLOCK_COLS) {
            let c1 = (c0 + BLOCK_COLS).min(width);
            for r in (0..nrows).step_by(2) {
                let pair = (nrows - r).min(2);
                let rows = &mut out[r * width..(r + pair) * width];
                self.fill_band(r0 + r, rows, width, c0, c1);
            }
        }
    }

    /// Fills columns `c0..c1` of one or two output rows starting at A row `r`.
    #[inline(always)]
    fn fill_band(&self, r: usize, out: &mut [f32], width: usize, c0: usize, c1: usize) {
        let nrows = out.len() / width;
        let mut c = c0;
        while c < c1 {
            let ncols = (c1 - c).min(4);
            let mut cells = [[0.0f32; 4]; 2];
            if nrows == 2 && ncols == 4 {
                cells = self.tile(r, c);
            } else {
                for (dr, row) in cells.iter_mut().enumerate().take(nrows) {
                    for (dc, cell) in row.iter_mut().enumerate().take(ncols) {
                        *cell = self.cell(r + dr, c + dc);
                    }
                }
            }
            for (dr, row) in cells.iter().enumerate().take(nrows) {
                out[dr * width + c..dr * width + c + ncols].copy_from_slice(&row[..ncols]);
            }
            c += ncols;
        }
    }

    /// One cell on its own (edges of the matrix).
    #[inline(always)]
    fn cell(&self, r: usize, c: usize) -> f32 {
        let (a, b) = (self.a_row(r), self.b_row(c));
        match self.layout {
            RowLayout::Euclidean => self.finish_euclidean(r, c, dot(a, b)),
            RowLayout::PointCloud { height, floor } => {
                let y = dot(&a[..height], &b[..height]);
                let (ua, rest) = (&a[height..height + floor], &b[height..]);
                let cc = dot(ua, &rest[..floor]);
                let s = dot(ua, &rest[floor..2 * floor]);
                self.finish_cloud(r, c, y, cc, s)
            }
        }
    }

    /// Two A rows against four B rows over the given slices, as a separate
    /// (not inlined) function with AVX2 where the processor has it: the
    /// point-cloud tile needs three of these, and inlined together they do
    /// not vectorise.
    #[inline(always)]
    fn dots(
        &self,
        a: [&[f32]; 2],
        b: [&[f32]; 4],
        ra: Range<usize>,
        rb: Range<usize>,
    ) -> [[f32; 4]; 2] {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `avx2` is set only when the processor supports AVX2.
            return unsafe { dot_tile_avx2(a, b, ra, rb) };
        }
        dot_tile_base(a, b, ra, rb)
    }

    /// A 2 × 4 tile of cells.
    #[inline(always)]
    fn tile(&self, r: usize, c: usize) -> [[f32; 4]; 2] {
        let a = [self.a_row(r), self.a_row(r + 1)];
        let b = [
            self.b_row(c),
            self.b_row(c + 1),
            self.b_row(c + 2),
            self.b_row(c + 3),
        ];
        let mut out = [[0.0f32; 4]; 2];
        match self.layout {
            RowLayout::Euclidean => {
                let d = dot_tile(a, b, 0..self.stride, 0..self.stride);
                for (dr, row) in out.iter_mut().enumerate() {
                    for (dc, cell) in row.iter_mut().enumerate() {
                        *cell = self.finish_euclidean(r + dr, c + dc, d[dr][dc]);
                    }
                }
            }
            RowLayout::PointCloud { height, floor } => {
                let u = height..height + floor;
                let y = self.dots(a, b, 0..height, 0..height);
                let cc = self.dots(a, b, u.clone(), u.clone());
                let s = self.dots(a, b, u, height + floor..height + 2 * floor);
                for (dr, row) in out.iter_mut().enumerate() {
                    for (dc, cell) in row.iter_mut().enumerate() {
                        *cell = self.finish_cloud(r + dr, c + dc, y[dr][dc], cc[dr][dc], s[dr][dc]);
                    }
                }
            }
        }
        out
    }

    /// `|a|² + |b|² − 2 a·b`, never below zero.
    #[inline(always)]
    fn finish_euclidean(&self, r: usize, c: usize, ab: f32) -> f32 {
        (self.a_norms[r][0] + self.b_norms[c][0] - 2.0 * ab).max(0.0)
    }

    /// Kovar's aligned cost from the three dot products.
    #[inline(always)]
    fn finish_cloud(&self, r: usize, c: usize, y: f32, cc: f32, s: f32) -> f32 {
        let (na, nb) = (self.a_norms[r], self.b_norms[c]);
        let heights = na[0] + nb[0] - 2.0 * y;
        let floor = na[1] + nb[1] - 2.0 * cc.hypot(s);
        (heights + floor).max(0.0)
    }
}

/// Whether the processor has AVX2.
fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// [`dot_tile`] compiled for the baseline instruction set.
#[inline(never)]
fn dot_tile_base(
    a: [&[f32]; 2],
    b: [&[f32]; 4],
    ra: Range<usize>,
    rb: Range<usize>,
) -> [[f32; 4]; 2] {
    dot_tile(a, b, ra, rb)
}

/// [`dot_tile`] compiled for AVX2 (eight f32 lanes per register).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn dot_tile_avx2(
    a: [&[f32]; 2],
    b: [&[f32]; 4],
    ra: Range<usize>,
    rb: Range<usize>,
) -> [[f32; 4]; 2] {
    dot_tile(a, b, ra, rb)
}

/// Sums eight lanes in a fixed order.
#[inline(always)]
fn lane_sum(acc: &[f32; LANES]) -> f32 {
    ((acc[0] + acc[4]) + (acc[2] + acc[6])) + ((acc[1] + acc[5]) + (acc[3] + acc[7]))
}

/// A slice seen as whole groups of [`LANES`] floats.
#[inline(always)]
fn lanes(x: &[f32]) -> &[[f32; LANES]] {
    x.as_chunks::<LANES>().0
}

/// `a·b` over lengths that are multiples of [`LANES`]: eight running sums,
/// then [`lane_sum`]. The tile kernel does exactly the same operations per
/// cell, so both give the same bits.
#[inline(always)]
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; LANES];
    for (x, y) in lanes(a).iter().zip(lanes(b)) {
        for l in 0..LANES {
            acc[l] += x[l] * y[l];
        }
    }
    lane_sum(&acc)
}

/// Dot products of two A rows against four B rows, A's slice `ra` against
/// B's slice `rb` (same length, a multiple of [`LANES`]).
#[inline(always)]
fn dot_tile(a: [&[f32]; 2], b: [&[f32]; 4], ra: Range<usize>, rb: Range<usize>) -> [[f32; 4]; 2] {
    let a0 = lanes(&a[0][ra.clone()]);
    let n = a0.len();
    let a1 = &lanes(&a[1][ra])[..n];
    let b0 = &lanes(&b[0][rb.clone()])[..n];
    let b1 = &lanes(&b[1][rb.clone()])[..n];
    let b2 = &lanes(&b[2][rb.clone()])[..n];
    let b3 = &lanes(&b[3][rb])[..n];
    let mut acc = [[[0.0f32; LANES]; 4]; 2];
    for k in 0..n {
        let (x0, x1) = (&a0[k], &a1[k]);
        let ys = [&b0[k], &b1[k], &b2[k], &b3[k]];
        for (c, y) in ys.iter().enumerate() {
            for l in 0..LANES {
                acc[0][c][l] += x0[l] * y[l];
                acc[1][c][l] += x1[l] * y[l];
            }
        }
    }
    let mut out = [[0.0f32; 4]; 2];
    for r in 0..2 {
        for c in 0..4 {
            out[r][c] = lane_sum(&acc[r][c]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matching::MatchConfig;
    use crate::synthetic::walk;

    #[test]
    fn clip_against_itself_has_zero_diagonal_and_argmin_on_it() {
        let a = walk(75, 1.2, 0.4, 0.0, 0.6);
        for config in [MatchConfig::default(), MatchConfig::joint_rotations()] {
            let m = SimilarityMatrix::between(&a, 0..75, &a, 0..75, &config).unwrap();
            for f in 0..75 {
                assert_eq!(m.cost(f, f), Some(0.0), "{config:?} {f}");
            }
            let best = m.argmin();
            assert_eq!(best.i, best.j);
            assert_eq!(best.cost, 0.0);
            let off: f32 = (1..75).map(|f| m.cost(f, f - 1).unwrap()).sum();
            assert!(off > 0.0);
        }
    }

    #[test]
    fn tile_and_single_cells_agree_and_match_a_plain_sum() {
        let a = walk(37, 1.2, 0.0, 0.0, 0.6);
        let b = walk(23, 2.5, 1.0, 0.7, 0.9);
        let feats = MatchFeatures::build(&[&a, &b], &MatchConfig::default()).unwrap();
        let m = SimilarityMatrix::compute(&feats[0], 3..37, &feats[1], 1..23).unwrap();
        for i in 3..37 {
            for j in 1..23 {
                let plain: f64 = feats[0]
                    .row(i)
                    .iter()
                    .zip(feats[1].row(j))
                    .map(|(x, y)| f64::from(x - y).powi(2))
                    .sum();
                let got = f64::from(m.cost(i, j).unwrap());
                assert!(
                    (got - plain).abs() < 1e-4 * (1.0 + plain),
                    "{i} {j}: {got} vs {plain}"
                );
            }
        }
        assert_eq!(m.cost(2, 5), None);
        assert_eq!(m.cost(5, 23), None);
    }

    #[test]
    fn identical_for_any_thread_count() {
        let a = walk(61, 1.2, 0.0, 0.0, 0.6);
        let b = walk(47, 2.5, 1.0, 0.7, 0.9);
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    SimilarityMatrix::between(&a, 0..61, &b, 0..47, &MatchConfig::point_cloud(4))
                        .unwrap()
                })
        };
        let one = run(1);
        assert_eq!(one, run(3));
        assert_eq!(one, run(8));
    }

    #[test]
    fn local_minima_are_sorted_and_below_threshold() {
        let a = walk(120, 1.2, 0.0, 0.0, 0.6);
        let m = SimilarityMatrix::between(&a, 0..120, &a, 0..120, &MatchConfig::default()).unwrap();
        let all = m.local_minima(f32::INFINITY);
        assert!(all.len() > 1);
        assert_eq!(all[0], m.argmin());
        assert!(all.windows(2).all(|p| p[0].cost <= p[1].cost));
        let cut = all[all.len() / 2].cost;
        assert!(m.local_minima(cut).iter().all(|x| x.cost <= cut));
        // The walk repeats every 1/1.8 s ≈ 33 frames: a minimum sits there.
        assert!(
            all.iter()
                .any(|x| x.i.abs_diff(x.j) > 25 && x.i.abs_diff(x.j) < 40)
        );
    }

    #[test]
    fn bad_windows_are_errors() {
        let a = walk(20, 1.2, 0.0, 0.0, 0.6);
        let config = MatchConfig::default();
        assert!(matches!(
            SimilarityMatrix::between(&a, 5..5, &a, 0..20, &config),
            Err(MatchError::Window { .. })
        ));
        assert!(matches!(
            SimilarityMatrix::between(&a, 0..20, &a, 0..21, &config),
            Err(MatchError::Window { .. })
        ));
    }
}
