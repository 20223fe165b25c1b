//! Blend spaces: looping clips placed along one parameter (a walk at 0.3, a
//! run at 1.0 on stick magnitude) or in the plane of two (stick angle and
//! magnitude, triangulated), played at one shared phase, so that their feet
//! strike together while the blend moves.
//!
//! ```text
//!   axis    walk ●──────────x────────● run        x: the parameter, smoothed
//!                  (1 − w)        w               two neighbours blend
//!   markers  L    R    L             each clip's footfalls (left down, right
//!   walk    |----|----|              down) split its cycle into segments;
//!   run     |--|--|                  phase k + s is fraction s of segment k
//!   phase   0    1    2=0            in every clip at once
//!   rate    dphase/dframe = 1 / ((1 − w)·len_walk(k) + w·len_run(k))
//! ```
//!
//! The clips' durations are blended segment by segment, as Unreal's sync
//! markers and ozz's normalised-time blend do: the blended cycle lasts
//! `(1 − w)·T_walk + w·T_run`, and both clips reach each footfall on the same
//! tick. Markers come from the feet's contacts at load; a clip whose feet
//! cannot be found falls back to one marker at frame 0 (normalised time).
//!
//! In a plane the clips are Delaunay-triangulated ([`triangulate`]); a
//! position blends the three corners of its triangle by barycentric weights,
//! or, outside, the two ends of the nearest edge of the outline
//! ([`BlendSpace::weights`]). At most three clips blend at once.

use glam::Vec2;

/// A clip's cycle cut at its sync markers.
#[derive(Debug, Clone, PartialEq)]
pub struct SyncMap {
    /// Marker frames, ascending, from the first (in `0..period`) to less
    /// than a period after it: phase 0 is the first, so markers after the
    /// loop point are written past `period`.
    markers: Vec<f64>,
    /// The cycle's length in frames (a loop of `n` frames has period
    /// `n − 1`).
    period: f64,
}

impl SyncMap {
    /// A map from marker frames over a cycle of `period` frames, or `None`
    /// unless they ascend at least a frame apart from a first one in
    /// `0..period` to a last one at least a frame short of a period after
    /// it.
    #[must_use]
    pub fn new(markers: Vec<f64>, period: f64) -> Option<SyncMap> {
        let ordered = markers.windows(2).all(|w| w[1] - w[0] >= 1.0);
        let fits = match (markers.first(), markers.last()) {
            (Some(&first), Some(&last)) => {
                (0.0..period).contains(&first) && first + period - last >= 1.0
            }
            _ => false,
        };
        (period.is_finite() && ordered && fits).then_some(SyncMap { markers, period })
    }

    /// The marker frames.
    #[must_use]
    pub fn markers(&self) -> &[f64] {
        &self.markers
    }

    /// The number of segments (markers) in one cycle.
    #[must_use]
    pub fn segments(&self) -> usize {
        self.markers.len()
    }

    /// Segment `k`'s length in frames.
    #[must_use]
    pub fn segment_len(&self, k: usize) -> f64 {
        let next = self.markers.get(k + 1).copied();
        next.unwrap_or(self.markers[0] + self.period) - self.markers[k]
    }

    /// The phase of a frame position, in `0..segments`.
    #[must_use]
    pub fn phase(&self, frame: f64) -> f64 {
        let k = self.segments();
        let first = self.markers[0];
        // Frames before the first marker belong to the last segment.
        let f = (frame - first).rem_euclid(self.period) + first;
        let seg = self.markers.partition_point(|&m| m <= f).saturating_sub(1);
        let phase = seg as f64 + (f - self.markers[seg]) / self.segment_len(seg);
        phase.clamp(0.0, k as f64).rem_euclid(k as f64)
    }

    /// The frame position at a phase (taken modulo the segment count), in
    /// `0..period`.
    #[must_use]
    pub fn frame(&self, phase: f64) -> f64 {
        let k = self.segments() as f64;
        let phase = phase.rem_euclid(k);
        let seg = (phase.floor() as usize).min(self.segments() - 1);
        let frame = self.markers[seg] + (phase - seg as f64) * self.segment_len(seg);
        frame.rem_euclid(self.period)
    }
}

/// One clip placed in a blend space.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// The clip (index into the definition's clips).
    pub clip: usize,
    /// Where it sits: `x` on a 1D axis (`y` is 0), or `(x, y)` in 2D.
    pub position: Vec2,
    /// Its cycle's sync markers.
    pub sync: SyncMap,
}

/// A blend space, validated: looping clips with the same number of sync
/// markers, on one axis (ascending) or in a plane (triangulated).
#[derive(Debug, Clone, PartialEq)]
pub struct BlendSpace {
    /// The parameter along `x` (index into the definition's parameters).
    pub parameter: usize,
    /// The parameter along `y`, in a 2D space.
    pub parameter_y: Option<usize>,
    /// Its clips: by ascending `x` in 1D.
    pub members: Vec<Member>,
    /// A 2D space's Delaunay triangles (member indices); empty in 1D.
    pub triangles: Vec<[usize; 3]>,
    /// A 2D space's outline: the triangles' edges that only one triangle
    /// has, where a position outside is brought back.
    pub hull: Vec<[usize; 2]>,
    /// The halflife, seconds, with which the blend position follows the
    /// parameters (0: at once).
    pub smoothing: f32,
}

/// Which members blend at a position, and their weights: up to three (two
/// on an axis or an edge, one at a clip or past an end), summing to 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// Member indices; a slot of weight 0 repeats the first.
    pub members: [usize; 3],
    /// Their weights.
    pub w: [f32; 3],
}

impl Weights {
    /// One member alone.
    fn only(member: usize) -> Weights {
        Weights {
            members: [member; 3],
            w: [1.0, 0.0, 0.0],
        }
    }

    /// Two members, `t` of the way from `a` to `b`.
    fn between(a: usize, b: usize, t: f32) -> Weights {
        Weights {
            members: [a, b, a],
            w: [1.0 - t, t, 0.0],
        }
    }

    /// The member that weighs most (the earlier slot on a tie): the clip the
    /// controller searches, locks feet and fires events from.
    #[must_use]
    pub fn lead(&self) -> usize {
        let mut best = 0;
        for k in 1..3 {
            if self.w[k] > self.w[best] {
                best = k;
            }
        }
        self.members[best]
    }

    /// The slots that carry weight, with their members and weights.
    pub fn active(&self) -> impl Iterator<Item = (usize, f32)> + '_ {
        (0..3)
            .filter(|&k| self.w[k] > 0.0)
            .map(|k| (self.members[k], self.w[k]))
    }
}

impl BlendSpace {
    /// The members around `at` and their weights. On an axis: the two
    /// neighbours, linearly, and past either end the end clip alone. In a
    /// plane: the triangle holding the point, by barycentric weights, or
    /// for a point outside, the nearest point of the outline.
    #[must_use]
    pub fn weights(&self, at: Vec2) -> Weights {
        if self.parameter_y.is_some() {
            return self.weights_2d(at);
        }
        let (m, x) = (&self.members, at.x);
        let last = m.len() - 1;
        // At or before the first clip, and for a position that is not a
        // number.
        if x.is_nan() || x <= m[0].position.x {
            return Weights::only(0);
        }
        if x >= m[last].position.x {
            return Weights::only(last);
        }
        let high = m.partition_point(|p| p.position.x <= x);
        let (a, b) = (m[high - 1].position.x, m[high].position.x);
        Weights::between(high - 1, high, (x - a) / (b - a))
    }

    fn weights_2d(&self, at: Vec2) -> Weights {
        if !at.is_finite() {
            return Weights::only(0);
        }
        let p = |k: usize| self.members[k].position;
        for t in &self.triangles {
            if let Some(w) = barycentric(at, [p(t[0]), p(t[1]), p(t[2])]) {
                return Weights { members: *t, w };
            }
        }
        // Outside: the nearest point on the outline.
        let mut best = (f32::INFINITY, Weights::only(0));
        for &[a, b] in &self.hull {
            let (pa, pb) = (p(a), p(b));
            let edge = pb - pa;
            let t = ((at - pa).dot(edge) / edge.length_squared()).clamp(0.0, 1.0);
            let d = at.distance_squared(pa + edge * t);
            if d < best.0 {
                best = (d, Weights::between(a, b, t));
            }
        }
        best.1
    }

    /// The position `dt` seconds on, following `target` with the space's
    /// smoothing halflife.
    #[must_use]
    pub fn follow(&self, position: Vec2, target: Vec2, dt: f32) -> Vec2 {
        if self.smoothing <= 0.0 || self.smoothing.is_nan() || !position.is_finite() {
            return target;
        }
        let keep = (-dt / self.smoothing).exp2();
        target + (position - target) * keep
    }

    /// The blended length of segment `seg` in frames.
    #[must_use]
    pub fn segment_len(&self, weights: Weights, seg: usize) -> f64 {
        weights
            .active()
            .map(|(m, w)| self.members[m].sync.segment_len(seg) * f64::from(w))
            .sum()
    }

    /// The phase after playing `frames` blended frames from `phase`, and
    /// whether a cycle ended on the way.
    #[must_use]
    pub fn advance_phase(&self, weights: Weights, phase: f64, frames: f64) -> (f64, bool) {
        let k = self.members[0].sync.segments();
        let mut phase = phase;
        let mut remaining = if frames.is_finite() && frames > 0.0 {
            frames
        } else {
            0.0
        };
        // Whole cycles at once, so that a huge step costs nothing more.
        let cycle: f64 = (0..k).map(|s| self.segment_len(weights, s)).sum();
        let mut wrapped = false;
        if remaining > 2.0 * cycle {
            remaining %= cycle;
            wrapped = true;
        }
        while remaining > 1e-12 {
            let seg = (phase.floor() as usize).min(k - 1);
            let len = self.segment_len(weights, seg);
            let to_end = (seg as f64 + 1.0 - phase) * len;
            if remaining < to_end {
                phase += remaining / len;
                break;
            }
            remaining -= to_end;
            phase = seg as f64 + 1.0;
            if seg + 1 == k {
                phase = 0.0;
                wrapped = true;
            }
        }
        (phase, wrapped)
    }
}

/// The barycentric weights of `p` in a triangle, if it lies inside (or on
/// an edge, within rounding).
fn barycentric(p: Vec2, [a, b, c]: [Vec2; 3]) -> Option<[f32; 3]> {
    let (v0, v1, v2) = (b - a, c - a, p - a);
    let det = v0.perp_dot(v1);
    if det.abs() <= f32::EPSILON {
        return None;
    }
    let wb = v2.perp_dot(v1) / det;
    let wc = v0.perp_dot(v2) / det;
    let wa = 1.0 - wb - wc;
    let eps = -1e-5;
    (wa >= eps && wb >= eps && wc >= eps).then(|| {
        let (wa, wb, wc) = (wa.max(0.0), wb.max(0.0), wc.max(0.0));
        let sum = wa + wb + wc;
        [wa / sum, wb / sum, wc / sum]
    })
}

/// Delaunay triangles of some points (Bowyer–Watson), as index triples in a
/// fixed order, or `None` when the points are fewer than three, repeat, or
/// all lie on one line.
#[must_use]
pub fn triangulate(points: &[Vec2]) -> Option<Vec<[usize; 3]>> {
    let n = points.len();
    let repeats = (0..n).any(|i| (i + 1..n).any(|j| points[i].distance(points[j]) < 1e-6));
    if n < 3 || repeats || points.iter().any(|p| !p.is_finite()) {
        return None;
    }
    // In f64, with a super-triangle far outside the points.
    let pts: Vec<glam::DVec2> = points.iter().map(|p| p.as_dvec2()).collect();
    let (lo, hi) = pts
        .iter()
        .fold((pts[0], pts[0]), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    let (centre, size) = ((lo + hi) * 0.5, (hi - lo).max_element().max(1e-9) * 100.0);
    let mut all = pts.clone();
    all.push(centre + glam::DVec2::new(-size, -size));
    all.push(centre + glam::DVec2::new(size, -size));
    all.push(centre + glam::DVec2::new(0.0, size));
    let mut tris: Vec<[usize; 3]> = vec![[n, n + 1, n + 2]];
    for i in 0..n {
        let p = all[i];
        let (bad, good): (Vec<[usize; 3]>, Vec<[usize; 3]>) = tris
            .into_iter()
            .partition(|t| in_circumcircle(p, t.map(|k| all[k])));
        let mut edges: Vec<[usize; 2]> = Vec::new();
        for t in &bad {
            for e in [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]] {
                let shared = bad
                    .iter()
                    .filter(|u| *u != t)
                    .any(|u| u.contains(&e[0]) && u.contains(&e[1]));
                if !shared {
                    edges.push(e);
                }
            }
        }
        tris = good;
        tris.extend(edges.into_iter().map(|[a, b]| [a, b, i]));
    }
    let mut out: Vec<[usize; 3]> = tris
        .into_iter()
        .filter(|t| t.iter().all(|&k| k < n))
        .map(|mut t| {
            t.sort_unstable();
            t
        })
        .filter(|t| {
            let [a, b, c] = t.map(|k| pts[k]);
            (b - a).perp_dot(c - a).abs() > 1e-12
        })
        .collect();
    out.sort_unstable();
    (!out.is_empty()).then_some(out)
}

/// Whether `p` lies inside the circle through a triangle's corners.
fn in_circumcircle(p: glam::DVec2, [a, b, c]: [glam::DVec2; 3]) -> bool {
    let (a, b, c) = (a - p, b - p, c - p);
    let det = (a.length_squared()) * b.perp_dot(c) - (b.length_squared()) * a.perp_dot(c)
        + (c.length_squared()) * a.perp_dot(b);
    // Counter-clockwise triangles have a positive determinant inside.
    let orientation = (b - a).perp_dot(c - a);
    if orientation > 0.0 {
        det > 0.0
    } else {
        det < 0.0
    }
}

/// The edges of some triangles that only one of them has: their outline.
#[must_use]
pub fn outline(triangles: &[[usize; 3]]) -> Vec<[usize; 2]> {
    let edges = |t: &[usize; 3]| {
        [[t[0], t[1]], [t[1], t[2]], [t[0], t[2]]].map(|[a, b]| [a.min(b), a.max(b)])
    };
    let mut all: Vec<[usize; 2]> = triangles.iter().flat_map(edges).collect();
    all.sort_unstable();
    all.iter()
        .filter(|e| all.iter().filter(|f| f == e).count() == 1)
        .copied()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(markers: &[f64], period: f64) -> SyncMap {
        SyncMap::new(markers.to_vec(), period).expect("valid markers")
    }

    fn space() -> BlendSpace {
        BlendSpace {
            parameter: 0,
            parameter_y: None,
            members: vec![
                Member {
                    clip: 0,
                    position: Vec2::new(0.3, 0.0),
                    sync: map(&[10.0, 40.0], 60.0),
                },
                Member {
                    clip: 1,
                    position: Vec2::new(1.0, 0.0),
                    sync: map(&[5.0, 25.0], 40.0),
                },
            ],
            triangles: Vec::new(),
            hull: Vec::new(),
            smoothing: 0.1,
        }
    }

    fn x(v: f32) -> Vec2 {
        Vec2::new(v, 0.0)
    }

    #[test]
    fn phase_and_frame_are_inverse() {
        let m = map(&[10.0, 40.0], 60.0);
        for f in [0.0, 5.0, 10.0, 25.0, 39.9, 40.0, 59.5] {
            let back = m.frame(m.phase(f));
            assert!((back - f).abs() < 1e-9, "{f} -> {back}");
        }
        assert_eq!(m.phase(10.0), 0.0);
        assert_eq!(m.phase(40.0), 1.0);
        assert!((m.phase(5.0) - 1.8333333).abs() < 1e-6);
        // Phase 0 on a marker after another: the later wraps past the period.
        let r = map(&[40.0, 70.0], 60.0);
        assert_eq!(r.phase(40.0), 0.0);
        assert_eq!(r.phase(10.0), 1.0);
        assert_eq!(r.frame(1.5), 25.0);
    }

    #[test]
    fn markers_out_of_order_or_outside_are_refused() {
        assert!(SyncMap::new(vec![40.0, 10.0], 60.0).is_none());
        assert!(SyncMap::new(vec![10.0, 70.0], 60.0).is_none());
        assert!(SyncMap::new(vec![70.0], 60.0).is_none());
        assert!(SyncMap::new(vec![], 60.0).is_none());
        assert!(SyncMap::new(vec![0.0, 59.5], 60.0).is_none());
    }

    #[test]
    fn weights_interpolate_and_clamp() {
        let s = space();
        assert_eq!(s.weights(x(0.0)).lead(), 0);
        assert_eq!(s.weights(x(2.0)).lead(), 1);
        let w = s.weights(x(0.65));
        assert_eq!(&w.members[..2], &[0, 1]);
        assert!((w.w[1] - 0.5).abs() < 1e-6);
        assert_eq!(s.weights(x(f32::NAN)).w, [1.0, 0.0, 0.0]);
    }

    /// A plane of five clips: four corners of a diamond and its centre.
    fn plane() -> BlendSpace {
        let points = [(0.0, 0.0), (1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)];
        let members: Vec<Member> = points
            .iter()
            .enumerate()
            .map(|(clip, &(px, py))| Member {
                clip,
                position: Vec2::new(px, py),
                sync: map(&[0.0], 30.0),
            })
            .collect();
        let positions: Vec<Vec2> = members.iter().map(|m| m.position).collect();
        let triangles = triangulate(&positions).expect("a diamond triangulates");
        BlendSpace {
            parameter: 0,
            parameter_y: Some(1),
            hull: outline(&triangles),
            members,
            triangles,
            smoothing: 0.0,
        }
    }

    #[test]
    fn a_plane_triangulates_and_weighs_by_barycentre() {
        let s = plane();
        assert_eq!(s.triangles.len(), 4, "{:?}", s.triangles);
        assert_eq!(s.hull.len(), 4, "{:?}", s.hull);
        // At a clip: that clip alone.
        let at = s.weights(Vec2::new(1.0, 0.0));
        assert_eq!(at.lead(), 1);
        assert!(at.active().all(|(m, w)| m == 1 || w < 1e-6));
        // Inside: three weights that sum to one and rebuild the point.
        let p = Vec2::new(0.2, 0.3);
        let w = s.weights(p);
        let sum: f32 = w.w.iter().sum();
        let rebuilt: Vec2 = w.active().map(|(m, w)| s.members[m].position * w).sum();
        assert!(
            (sum - 1.0).abs() < 1e-6 && rebuilt.distance(p) < 1e-5,
            "{w:?}"
        );
        // Outside: the nearest point of the outline, on one edge.
        let out = s.weights(Vec2::new(2.0, 2.0));
        assert_eq!(out.active().count(), 2, "{out:?}");
        let rebuilt: Vec2 = out.active().map(|(m, w)| s.members[m].position * w).sum();
        assert!(rebuilt.distance(Vec2::new(0.5, 0.5)) < 1e-5, "{rebuilt}");
    }

    #[test]
    fn degenerate_planes_do_not_triangulate() {
        let line = [Vec2::ZERO, Vec2::X, Vec2::new(2.0, 0.0)];
        assert!(triangulate(&line).is_none());
        assert!(triangulate(&[Vec2::ZERO, Vec2::X, Vec2::X, Vec2::Y]).is_none());
        assert!(triangulate(&[Vec2::ZERO, Vec2::X]).is_none());
    }

    #[test]
    fn a_blended_cycle_lasts_the_blended_durations() {
        let s = space();
        let w = s.weights(x(0.65));
        // Walk 60 frames, run 40: half and half last 50.
        let (phase, _) = s.advance_phase(w, 0.0, 50.0);
        // The weight is f32: 0.5 within its rounding.
        let off = phase.min(2.0 - phase);
        assert!(off < 1e-6, "{phase}");
        let (_, wrapped) = s.advance_phase(w, 0.0, 50.1);
        assert!(wrapped);
        let (half, _) = s.advance_phase(w, 0.0, 25.0);
        assert!((half - 1.0).abs() < 1e-6, "{half}");
        // Both clips reach their second marker at that phase.
        assert!((s.members[0].sync.frame(half) - 40.0).abs() < 1e-4);
        assert!((s.members[1].sync.frame(half) - 25.0).abs() < 1e-4);
    }

    #[test]
    fn huge_steps_return_at_once() {
        let s = space();
        let w = s.weights(x(0.5));
        for frames in [1e30, f64::INFINITY, f64::NAN, -3.0] {
            let (phase, _) = s.advance_phase(w, 0.5, frames);
            assert!((0.0..2.0).contains(&phase), "{frames}: {phase}");
        }
    }

    #[test]
    fn smoothing_follows_with_its_halflife() {
        let s = space();
        let after = s.follow(x(0.0), x(1.0), 0.1);
        assert!((after.x - 0.5).abs() < 1e-6, "{after}");
        assert_eq!(s.follow(x(f32::NAN), x(1.0), 0.1), x(1.0));
    }
}
