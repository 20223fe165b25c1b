//! A bounding-box tree over the searchable frames, split where the frames
//! spread most (a k-d tree whose nodes keep their boxes): the same exact
//! search as the runs of [`super::search`], with boxes that group alike
//! frames from every clip rather than neighbours in time.
//!
//! ```text
//!                 root: every searchable frame, one box
//!                /                                  \
//!     dimension of widest spread ≤ median     > median     (and so on,
//!        /          \                          /     \       down to
//!    leaf (≤16)   leaf                     leaf    leaf      ≤ 16 frames)
//! ```
//!
//! The search goes depth first, into the child whose box is nearer first,
//! and skips a box whose bound is strictly above the best cost so far.
//! Frames are no longer met in frame order, so a tie is broken explicitly:
//! the best is the least `(cost, frame)`, which is exactly what the brute
//! force's in-order scan keeps (the least cost, and of those the first
//! frame). Costs come from the same [`squared_distance`] on the same rows,
//! and the bound is the same conservative one, so the answer is the brute
//! force's frame and cost bits.

use super::search::{Match, Visits, box_distance, squared_distance};
use super::{DIMS, FeatureRow, STRIDE};

/// The most frames in a leaf.
pub const LEAF_FRAMES: usize = 16;

/// One node's box and what it holds.
#[derive(Debug, Clone, PartialEq)]
struct Node {
    lo: FeatureRow,
    hi: FeatureRow,
    kind: NodeKind,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum NodeKind {
    /// Two children, by node index.
    Split(u32, u32),
    /// Rows `start..end` of the tree's own copy of the rows.
    Leaf(u32, u32),
}

/// The tree, with its own copy of the searchable rows in leaf order.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchTree {
    nodes: Vec<Node>,
    /// Rows in leaf order.
    rows: Vec<FeatureRow>,
    /// The database frame of each of `rows`.
    frames: Vec<u32>,
}

impl SearchTree {
    /// The tree over the frames of `rows` flagged in `searchable`.
    #[must_use]
    pub fn build(rows: &[FeatureRow], searchable: &[bool]) -> SearchTree {
        let mut order: Vec<u32> = (0..rows.len() as u32)
            .filter(|&f| searchable[f as usize])
            .collect();
        let mut tree = SearchTree {
            nodes: Vec::new(),
            rows: Vec::with_capacity(order.len()),
            frames: Vec::with_capacity(order.len()),
        };
        if !order.is_empty() {
            tree.split(rows, &mut order);
        }
        tree
    }

    /// The number of nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Builds the node over `order` (database frames) and returns its
    /// index: a leaf of up to [`LEAF_FRAMES`], or a split at the median of
    /// the dimension that spreads most.
    fn split(&mut self, rows: &[FeatureRow], order: &mut [u32]) -> u32 {
        let (lo, hi) = bounds(rows, order);
        let index = self.nodes.len();
        self.nodes.push(Node {
            lo,
            hi,
            kind: NodeKind::Leaf(0, 0),
        });
        let kind = if order.len() <= LEAF_FRAMES {
            let start = self.rows.len() as u32;
            for &f in order.iter() {
                self.rows.push(rows[f as usize]);
                self.frames.push(f);
            }
            NodeKind::Leaf(start, self.rows.len() as u32)
        } else {
            let widest = (0..DIMS)
                .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
                .unwrap_or(0);
            let middle = order.len() / 2;
            // Ties on the value by frame, so the split is the same on every run.
            order.select_nth_unstable_by(middle, |&a, &b| {
                rows[a as usize][widest]
                    .total_cmp(&rows[b as usize][widest])
                    .then(a.cmp(&b))
            });
            let (left, right) = order.split_at_mut(middle);
            let l = self.split(rows, left);
            let r = self.split(rows, right);
            NodeKind::Split(l, r)
        };
        self.nodes[index].kind = kind;
        index as u32
    }

    /// The least `(cost, frame)` with cost strictly below `limit`: the
    /// brute force's answer, bit for bit (see the module docs).
    #[must_use]
    pub fn search(&self, query: &FeatureRow, limit: f32, visits: &mut Visits) -> Option<Match> {
        let root = self.nodes.first()?;
        let mut best = Lowest {
            cost: limit,
            frame: None,
        };
        visits.boxes += 1;
        let bound = box_distance(query, &root.lo, &root.hi);
        self.visit(0, bound, query, &mut best, visits);
        best.frame.map(|frame| Match {
            frame: frame as usize,
            cost: best.cost,
        })
    }

    /// Node `n`, whose bound is `bound`: skipped if the bound is above the
    /// best; a leaf's frames costed; a split's children visited nearer
    /// first.
    fn visit(
        &self,
        n: u32,
        bound: f32,
        query: &FeatureRow,
        best: &mut Lowest,
        visits: &mut Visits,
    ) {
        if bound > best.cost {
            return;
        }
        match self.nodes[n as usize].kind {
            NodeKind::Leaf(start, end) => {
                let range = start as usize..end as usize;
                for (row, &frame) in self.rows[range.clone()].iter().zip(&self.frames[range]) {
                    visits.frames += 1;
                    best.offer(frame, squared_distance(query, row));
                }
            }
            NodeKind::Split(l, r) => {
                visits.boxes += 2;
                let (a, b) = (&self.nodes[l as usize], &self.nodes[r as usize]);
                let bl = box_distance(query, &a.lo, &a.hi);
                let br = box_distance(query, &b.lo, &b.hi);
                if bl <= br {
                    self.visit(l, bl, query, best, visits);
                    self.visit(r, br, query, best, visits);
                } else {
                    self.visit(r, br, query, best, visits);
                    self.visit(l, bl, query, best, visits);
                }
            }
        }
    }
}

/// The least `(cost, frame)` so far, under a starting limit.
struct Lowest {
    cost: f32,
    frame: Option<u32>,
}

impl Lowest {
    #[inline(always)]
    fn offer(&mut self, frame: u32, cost: f32) {
        let better = match self.frame {
            Some(best) => cost < self.cost || (cost == self.cost && frame < best),
            None => cost < self.cost,
        };
        if better {
            self.cost = cost;
            self.frame = Some(frame);
        }
    }
}

/// Per-dimension least and greatest values of the rows of `order`.
fn bounds(rows: &[FeatureRow], order: &[u32]) -> (FeatureRow, FeatureRow) {
    let mut lo = [f32::INFINITY; STRIDE];
    let mut hi = [f32::NEG_INFINITY; STRIDE];
    for &f in order {
        for (d, &v) in rows[f as usize].iter().enumerate() {
            lo[d] = lo[d].min(v);
            hi[d] = hi[d].max(v);
        }
    }
    (lo, hi)
}
