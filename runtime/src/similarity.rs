//! The pose-similarity matrix between a window of clip A and a window of
//! clip B: the cost of every transition `A[i]` → `B[j]`.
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
//! The kernel is a small matrix-multiply micro-kernel. B's rows are packed
//! into panels of `PANEL` frames, one frame per SIMD lane, so that a tile
//! of `TILE_ROWS` A rows against one panel keeps its sums in registers:
//! every feature dimension is one broadcast of an A value and one fused
//! multiply-add per register, with no horizontal sums. Each cell sums its
//! products in feature order. A fused multiply-add rounds once, exactly as
//! IEEE 754 defines it, so the FMA instructions of a processor that has them
//! and the software `fmaf` of one that lacks them give the same bits. Rows are shared out with rayon; every cell is computed
//! the same way whichever thread computes it, so the matrix is identical for
//! any thread count. Row norms use the very same summation, so a frame
//! compared with itself costs exactly zero.

use crate::clip::Clip;
use crate::matching::{MatchConfig, MatchError, MatchFeatures, RowLayout};
#[cfg(feature = "parallel")]
use rayon::prelude::*;
use std::ops::Range;

/// Rows of A per rayon task (a multiple of `TILE_ROWS`).
const BLOCK_ROWS: usize = 32;

/// B frames per packed panel: two eight-lane registers.
const PANEL: usize = 16;

/// A rows per tile: four rows against one panel is eight registers of sums.
const TILE_ROWS: usize = 4;

/// One transition candidate: A's frame `i`, B's frame `j` and its cost.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Match {
    /// The frame of clip A.
    pub i: usize,
    /// The frame of clip B.
    pub j: usize,
    /// The cost of going from `A[i]` to `B[j]`.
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
        let kernel = Kernel::new(a.layout(), a.stride(), a_rows, b_rows, has_avx2_fma());
        let fill = |(block, out): (usize, &mut [f32])| {
            kernel.fill_block_dispatch(BLOCK_ROWS * block, out);
        };
        #[cfg(feature = "parallel")]
        costs
            .par_chunks_mut(BLOCK_ROWS * width)
            .enumerate()
            .for_each(fill);
        #[cfg(not(feature = "parallel"))]
        costs
            .chunks_mut(BLOCK_ROWS * width)
            .enumerate()
            .for_each(fill);
        Ok(SimilarityMatrix { rows, cols, costs })
    }

    /// A matrix from its parts, as [`SimilarityMatrix::rows`],
    /// [`SimilarityMatrix::cols`] and [`SimilarityMatrix::costs`] give them
    /// (a baked definition stores them so); the costs must fill the windows
    /// exactly.
    pub fn from_parts(
        rows: Range<usize>,
        cols: Range<usize>,
        costs: Vec<f32>,
    ) -> Result<SimilarityMatrix, MatchError> {
        let cells = rows.len().checked_mul(cols.len());
        if rows.start > rows.end || cols.start > cols.end || cells != Some(costs.len()) {
            return Err(MatchError::Parameter(format!(
                "{} costs do not fill frames {rows:?} × {cols:?}",
                costs.len()
            )));
        }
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

    /// The matrix's spread: its median cost minus its least, the gap between
    /// a typical pair and the best one. Wait penalties are stated in this
    /// unit so that one value means the same on every matrix. Zero for an
    /// empty matrix.
    #[must_use]
    pub fn spread(&self) -> f32 {
        let mut costs: Vec<f32> = self
            .costs
            .iter()
            .copied()
            .filter(|c| c.is_finite())
            .collect();
        if costs.is_empty() {
            return 0.0;
        }
        let least = costs.iter().copied().fold(f32::INFINITY, f32::min);
        let middle = costs.len() / 2;
        let (_, median, _) = costs.select_nth_unstable_by(middle, f32::total_cmp);
        *median - least
    }

    /// The costs of A's frame `i` against every covered frame of B.
    #[must_use]
    pub fn row(&self, i: usize) -> Option<&[f32]> {
        let w = self.cols.len();
        self.rows
            .contains(&i)
            .then(|| &self.costs[(i - self.rows.start) * w..(i - self.rows.start + 1) * w])
    }

    /// The cost of `A[i]` → `B[j]` (clip frame numbers), if the matrix covers it.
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

/// The matrix kernel: A's rows as they are, B's rows packed into panels.
struct Kernel<'a> {
    layout: RowLayout,
    /// Floats per feature row.
    stride: usize,
    /// A's rows, `stride` floats each.
    a: &'a [f32],
    /// B frames (matrix columns).
    width: usize,
    /// B packed panel by panel: panel `p` holds, for each dimension `k`, the
    /// values of frames `p·PANEL .. (p+1)·PANEL` (zero past the last frame).
    panels: Vec<f32>,
    /// Per row of A and B: the squared norms the layout needs (the whole row
    /// for Euclidean; heights and floor block for point clouds).
    a_norms: Vec<[f32; 2]>,
    b_norms: Vec<[f32; 2]>,
    /// Whether to run the AVX2 and FMA build of the loops.
    simd: bool,
}

impl<'a> Kernel<'a> {
    /// Packs B and computes the norms. `simd` may be set only where the
    /// processor has AVX2 and FMA.
    fn new(layout: RowLayout, stride: usize, a: &'a [f32], b: &[f32], simd: bool) -> Kernel<'a> {
        let width = b.len() / stride;
        Kernel {
            layout,
            stride,
            a,
            width,
            panels: pack_panels(b, stride),
            a_norms: norms_dispatch(layout, stride, a, simd),
            b_norms: norms_dispatch(layout, stride, b, simd),
            simd,
        }
    }

    /// Fills a block of output rows starting at A row `r0`, compiled for
    /// AVX2 and FMA where the processor has them. Both builds do the same
    /// fused multiply-adds in the same order, so they give the same bits.
    fn fill_block_dispatch(&self, r0: usize, out: &mut [f32]) {
        #[cfg(target_arch = "x86_64")]
        if self.simd {
            // SAFETY: `simd` is set only when the processor has AVX2 and FMA.
            unsafe { self.fill_block_simd(r0, out) };
            return;
        }
        self.fill_block(r0, out);
    }

    /// [`Kernel::fill_block`] compiled for AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn fill_block_simd(&self, r0: usize, out: &mut [f32]) {
        self.fill_block(r0, out);
    }

    /// Panel by panel, so that each panel stays in cache while every row
    /// tile of the block passes over it.
    #[inline(always)]
    fn fill_block(&self, r0: usize, out: &mut [f32]) {
        let nrows = out.len() / self.width;
        let panel_len = self.stride * PANEL;
        for (p, panel) in self.panels.chunks_exact(panel_len).enumerate() {
            let c0 = p * PANEL;
            for t in (0..nrows).step_by(TILE_ROWS) {
                let rows = &mut out[t * self.width..(t + TILE_ROWS).min(nrows) * self.width];
                self.tile(r0 + t, r0 + nrows, panel, c0, rows);
            }
        }
    }

    /// Writes the costs of A rows `r ..` (up to `TILE_ROWS`, stopping at
    /// `end`) against one panel of B frames starting at `c0` into `out`,
    /// the output rows of those A rows. Tile rows past `end` repeat the last
    /// row and are not written.
    #[inline(always)]
    fn tile(&self, r: usize, end: usize, panel: &[f32], c0: usize, out: &mut [f32]) {
        let rows: [&[f32]; TILE_ROWS] = std::array::from_fn(|dr| {
            let i = (r + dr).min(end - 1);
            &self.a[i * self.stride..(i + 1) * self.stride]
        });
        match self.layout {
            RowLayout::Euclidean => {
                let ab = dot_tile(rows, panel, 0..self.stride, 0);
                self.finish(r, c0, out, |na, nb, dr, dc| {
                    na[0] + nb[0] - 2.0 * ab[dr][dc]
                });
            }
            RowLayout::PointCloud { height, floor } => {
                let u = height..height + floor;
                let y = dot_tile(rows, panel, 0..height, 0);
                let cc = dot_tile(rows, panel, u.clone(), height);
                let s = dot_tile(rows, panel, u, height + floor);
                self.finish(r, c0, out, |na, nb, dr, dc| {
                    let heights = na[0] + nb[0] - 2.0 * y[dr][dc];
                    heights + na[1] + nb[1] - 2.0 * cc[dr][dc].hypot(s[dr][dc])
                });
            }
        }
    }

    /// Writes `cost(na, nb, dr, dc)`, never below zero, for row `r + dr` and
    /// column `c0 + dc` of the tile into `out` (the tile's output rows).
    #[inline(always)]
    fn finish(
        &self,
        r: usize,
        c0: usize,
        out: &mut [f32],
        cost: impl Fn([f32; 2], [f32; 2], usize, usize) -> f32,
    ) {
        let cols = (self.width - c0).min(PANEL);
        let b_norms = &self.b_norms[c0..c0 + cols];
        for (dr, row) in out.chunks_exact_mut(self.width).enumerate() {
            let na = self.a_norms[r + dr];
            for (dc, (cell, &nb)) in row[c0..c0 + cols].iter_mut().zip(b_norms).enumerate() {
                *cell = cost(na, nb, dr, dc).max(0.0);
            }
        }
    }
}

/// B's rows packed panel by panel (see [`Kernel::panels`]).
fn pack_panels(b: &[f32], stride: usize) -> Vec<f32> {
    let width = b.len() / stride;
    let mut panels = vec![0.0f32; width.div_ceil(PANEL) * PANEL * stride];
    for (c, row) in b.chunks_exact(stride).enumerate() {
        let (p, lane) = (c / PANEL, c % PANEL);
        for (k, &x) in row.iter().enumerate() {
            panels[(p * stride + k) * PANEL + lane] = x;
        }
    }
    panels
}

/// Whether the processor has AVX2 and FMA.
fn has_avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Squared norms of every row (see [`Kernel::a_norms`]), with AVX2 and FMA
/// where `simd` says the processor has them.
fn norms_dispatch(layout: RowLayout, stride: usize, rows: &[f32], simd: bool) -> Vec<[f32; 2]> {
    #[cfg(target_arch = "x86_64")]
    if simd {
        // SAFETY: `simd` is set only when the processor has AVX2 and FMA.
        return unsafe { norms_simd(layout, stride, rows) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = simd; // only x86-64 has a SIMD build
    norms(layout, stride, rows)
}

/// [`norms`] compiled for AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn norms_simd(layout: RowLayout, stride: usize, rows: &[f32]) -> Vec<[f32; 2]> {
    norms(layout, stride, rows)
}

/// Squared norms of every row, summed in the same order as [`dot_tile`], so
/// that a frame compared with itself costs exactly zero.
#[inline(always)]
fn norms(layout: RowLayout, stride: usize, rows: &[f32]) -> Vec<[f32; 2]> {
    let mut out = Vec::with_capacity(rows.len() / stride);
    for r in rows.chunks_exact(stride) {
        out.push(match layout {
            RowLayout::Euclidean => [dot(r, r), 0.0],
            RowLayout::PointCloud { height, floor } => {
                let (y, u) = (&r[..height], &r[height..height + floor]);
                [dot(y, y), dot(u, u)]
            }
        });
    }
    out
}

/// `a·b`, one fused multiply-add per dimension in order.
#[inline(always)]
fn dot(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).fold(0.0, |acc, (x, y)| x.mul_add(*y, acc))
}

/// Dot products of `TILE_ROWS` A rows, over their dimensions `ra`,
/// against every frame of a panel, over its dimensions `rb.. rb + ra.len()`.
/// Each sum runs in dimension order, as [`dot`] does.
#[inline(always)]
fn dot_tile(
    rows: [&[f32]; TILE_ROWS],
    panel: &[f32],
    ra: Range<usize>,
    rb: usize,
) -> [[f32; PANEL]; TILE_ROWS] {
    let n = ra.len();
    let rows = rows.map(|row| &row[ra.clone()]);
    let columns = &panel.as_chunks::<PANEL>().0[rb..rb + n];
    let mut acc = [[0.0f32; PANEL]; TILE_ROWS];
    for (k, b) in columns.iter().enumerate() {
        for (sums, row) in acc.iter_mut().zip(rows) {
            let x = row[k];
            for (sum, y) in sums.iter_mut().zip(b) {
                *sum = x.mul_add(*y, *sum);
            }
        }
    }
    acc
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
    fn simd_and_portable_paths_give_the_same_bits() {
        let a = walk(41, 1.2, 0.0, 0.0, 0.6);
        let b = walk(29, 2.5, 1.0, 0.7, 0.9);
        for config in [MatchConfig::default(), MatchConfig::point_cloud(4)] {
            let feats = MatchFeatures::build(&[&a, &b], &config).unwrap();
            let (ra, rb) = (feats[0].rows(0, 41), feats[1].rows(0, 29));
            let fill = |simd: bool| {
                let kernel = Kernel::new(feats[0].layout(), feats[0].stride(), ra, rb, simd);
                let mut out = vec![0.0f32; 41 * 29];
                kernel.fill_block_dispatch(0, &mut out);
                out.iter().map(|c| c.to_bits()).collect::<Vec<_>>()
            };
            assert_eq!(fill(false), fill(has_avx2_fma()), "{config:?}");
        }
    }

    #[cfg(feature = "parallel")]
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
