//! Matching features: one vector per frame that says how a pose looks and
//! moves, in the character's own root frame, so that frames can be compared
//! wherever the character stands.
//!
//! ```text
//!  frame f ──► [ positions | velocities | root velocity, turning | rotations ]
//!               3 per joint  3 per joint   3 + 1                   9 per joint
//!               each group scaled by √weight / spread
//! ```
//!
//! With [`Metric::Features`] the cost of a pair is the squared distance of
//! these vectors, `Σ_g w_g |Δ_g|² / σ_g²`, where `σ_g²` is the group's mean
//! per-dimension variance over every clip given together (as motion matching
//! normalises), so that a weight means the same for every group. Rotations
//! are compared through their rotation matrices, `|R_a − R_b|²_F = 8 sin²(θ/2)`
//! for the geodesic angle `θ` between them (monotone in `θ`, ≈ 2θ² when small).
//!
//! [`Metric::PointCloud`] is Kovar's distance (Motion Graphs, 2002): world
//! joint positions over a window of `k` frames, compared after the best rigid
//! motion of the floor (a turn about up and a floor shift). For centred
//! floor coordinates `(x, z)` and weights summing to one the best turn has
//! the closed form (see [`align_point_clouds`])
//!
//! `θ = atan2(Σ w (x z' − x' z), Σ w (x x' + z z'))`,
//!
//! which turns cloud B onto cloud A by `R_y(θ)`, and the remaining cost is
//! `Σw|ỹ−ỹ'|² + Σw|q̃|² + Σw|q̃'|² − 2√(C² + S²)` with `C`, `S` the two sums.
//! Both sums are dot products of per-window vectors, so the matrix kernel
//! computes this metric as fast as the feature one.

use crate::alignment::clip_root_frame;
use crate::body_parts::BodyPart;
use crate::clip::Clip;
use crate::fk::clip_world_positions as world_positions;
use crate::root_frame::{RootFrame, wrap_angle};
use glam::{DVec3, Quat, Vec2, Vec3};
use serde::{Deserialize, Serialize};

/// Why features could not be built or compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MatchError {
    /// No clips were given.
    #[error("no clips to build features from")]
    NoClips,
    /// A joint named in the configuration is not in a clip's skeleton.
    #[error("joint {0:?} is not in the skeleton")]
    UnknownJoint(String),
    /// No joints were selected (no known names, or an empty list).
    #[error("no joints selected for matching")]
    NoJoints,
    /// The clips to compare have different skeleton layouts.
    #[error("clips differ in joints: {0} against {1}")]
    Joints(usize, usize),
    /// Every feature group has zero weight.
    #[error("every feature weight is zero")]
    NoFeatures,
    /// A frame window is empty or leaves its clip.
    #[error("frame window {start}..{end} is empty or outside a clip of {frames} frames")]
    Window {
        /// First frame of the window.
        start: usize,
        /// One past its last frame.
        end: usize,
        /// The clip's frame count.
        frames: usize,
    },
    /// Two feature sets were built with different settings.
    #[error("features were built with different settings")]
    Mismatch,
    /// A parameter is out of range.
    #[error("bad matching parameter: {0}")]
    Parameter(String),
}

/// How two frames are compared.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Metric {
    /// Weighted, normalised root-frame features.
    Features,
    /// Kovar's point-cloud distance over `window` frames starting at each
    /// frame (clamped at the clip's end).
    PointCloud {
        /// The number of frames in each compared window.
        window: usize,
    },
}

/// Which joints the features track.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum JointSelection {
    /// Feet, hands, hips and head ([`BodyPart::MATCHING`]), found by name;
    /// parts a rig lacks are skipped.
    Default,
    /// Every joint.
    All,
    /// These body parts.
    Parts(Vec<BodyPart>),
    /// These joints by name.
    Names(Vec<String>),
}

impl JointSelection {
    /// The selected joints of a skeleton, in a fixed order.
    pub fn resolve(&self, skeleton: &crate::Skeleton) -> Result<Vec<usize>, MatchError> {
        let joints: Vec<usize> = match self {
            JointSelection::Default => BodyPart::MATCHING
                .iter()
                .filter_map(|p| p.find(skeleton))
                .collect(),
            JointSelection::All => (0..skeleton.len()).collect(),
            JointSelection::Parts(parts) => parts.iter().filter_map(|p| p.find(skeleton)).collect(),
            JointSelection::Names(names) => names
                .iter()
                .map(|n| {
                    skeleton
                        .find(n)
                        .ok_or_else(|| MatchError::UnknownJoint(n.clone()))
                })
                .collect::<Result<_, _>>()?,
        };
        if joints.is_empty() {
            return Err(MatchError::NoJoints);
        }
        Ok(joints)
    }
}

/// The weight of each feature group (zero leaves a group out).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FeatureWeights {
    /// Root-local positions of the selected joints.
    pub position: f32,
    /// Their velocities in the root frame.
    pub velocity: f32,
    /// The root's velocity in its own frame.
    pub root_velocity: f32,
    /// The root's turning rate about up.
    pub turning: f32,
    /// Local rotations of every joint (geodesic, through rotation matrices).
    pub rotation: f32,
}

impl Default for FeatureWeights {
    /// Positions, velocities and the root's motion, equally; no rotations.
    fn default() -> Self {
        FeatureWeights {
            position: 1.0,
            velocity: 1.0,
            root_velocity: 1.0,
            turning: 1.0,
            rotation: 0.0,
        }
    }
}

/// The whole matching configuration, as a state machine's RON file embeds
/// it: `(metric: Features, joints: Default, weights: (position: 1.0, ...))`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MatchConfig {
    /// How frames are compared.
    pub metric: Metric,
    /// Which joints are tracked (also the point cloud's joints).
    pub joints: JointSelection,
    /// Feature group weights (ignored by the point-cloud metric).
    pub weights: FeatureWeights,
}

impl Default for MatchConfig {
    fn default() -> Self {
        MatchConfig {
            metric: Metric::Features,
            joints: JointSelection::Default,
            weights: FeatureWeights::default(),
        }
    }
}

impl MatchConfig {
    /// The course's seed metric: local joint rotations only.
    #[must_use]
    pub fn joint_rotations() -> MatchConfig {
        MatchConfig {
            metric: Metric::Features,
            joints: JointSelection::All,
            weights: FeatureWeights {
                position: 0.0,
                velocity: 0.0,
                root_velocity: 0.0,
                turning: 0.0,
                rotation: 1.0,
            },
        }
    }

    /// Root-local joint positions only: the pose, with no velocities or
    /// root motion.
    #[must_use]
    pub fn joint_positions() -> MatchConfig {
        MatchConfig {
            weights: FeatureWeights {
                position: 1.0,
                velocity: 0.0,
                root_velocity: 0.0,
                turning: 0.0,
                rotation: 0.0,
            },
            ..MatchConfig::default()
        }
    }

    /// Kovar's point cloud over `window` frames of the selected joints.
    #[must_use]
    pub fn point_cloud(window: usize) -> MatchConfig {
        MatchConfig {
            metric: Metric::PointCloud { window },
            ..MatchConfig::default()
        }
    }

    /// A named preset, as the command line takes it: `features`,
    /// `positions`, `rotations` or `point-cloud` (window 10, or
    /// `point-cloud:K`).
    pub fn named(name: &str) -> Result<MatchConfig, MatchError> {
        match name {
            "features" => Ok(MatchConfig::default()),
            "positions" => Ok(MatchConfig::joint_positions()),
            "rotations" => Ok(MatchConfig::joint_rotations()),
            "point-cloud" => Ok(MatchConfig::point_cloud(10)),
            _ => name
                .strip_prefix("point-cloud:")
                .and_then(|k| k.parse().ok())
                .filter(|&k: &usize| k > 0)
                .map(MatchConfig::point_cloud)
                .ok_or_else(|| {
                    MatchError::Parameter(format!(
                        "unknown metric {name:?} (features, positions, rotations, point-cloud[:K])"
                    ))
                }),
        }
    }
}

/// How a row of [`MatchFeatures`] is laid out, which decides the kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowLayout {
    /// One vector; cost `|a − b|²`.
    Euclidean,
    /// Kovar's windows: heights (`height` floats), then floor coordinates
    /// `u` and the same turned by 90° `v` (`floor` floats each); cost
    /// `|y_a − y_b|² + |u_a|² + |u_b|² − 2√((u_a·u_b)² + (u_a·v_b)²)`.
    PointCloud {
        /// Padded length of the height block.
        height: usize,
        /// Padded length of each floor block.
        floor: usize,
    },
}

/// Per-frame matching vectors of one clip, as contiguous padded f32 rows.
#[derive(Debug, Clone, PartialEq)]
pub struct MatchFeatures {
    layout: RowLayout,
    stride: usize,
    rows: Vec<f32>,
}

/// Rows are padded to a multiple of this many floats (the kernel's lanes).
pub const LANES: usize = 8;

fn padded(n: usize) -> usize {
    n.div_ceil(LANES) * LANES
}

impl MatchFeatures {
    /// Builds the features of several clips together, so that the feature
    /// groups are normalised by their spread over all of them. Every clip
    /// must animate the same joint layout.
    pub fn build(clips: &[&Clip], config: &MatchConfig) -> Result<Vec<MatchFeatures>, MatchError> {
        let first = clips.first().ok_or(MatchError::NoClips)?;
        for c in clips {
            if c.joint_count() != first.joint_count() {
                return Err(MatchError::Joints(first.joint_count(), c.joint_count()));
            }
        }
        let joints = config.joints.resolve(first.skeleton())?;
        match config.metric {
            Metric::Features => build_features(clips, &joints, &config.weights),
            Metric::PointCloud { window } => {
                if !(1..=MAX_WINDOW).contains(&window) {
                    return Err(MatchError::Parameter(format!(
                        "point-cloud window must be 1 to {MAX_WINDOW} frames, found {window}"
                    )));
                }
                Ok(clips
                    .iter()
                    .map(|c| build_clouds(c, &joints, window))
                    .collect())
            }
        }
    }

    /// The number of frames (rows).
    #[must_use]
    pub fn frames(&self) -> usize {
        self.rows.len() / self.stride
    }

    /// Floats per row, padding included.
    #[must_use]
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// The row layout.
    #[must_use]
    pub fn layout(&self) -> RowLayout {
        self.layout
    }

    /// One frame's row.
    #[must_use]
    pub fn row(&self, frame: usize) -> &[f32] {
        &self.rows[frame * self.stride..(frame + 1) * self.stride]
    }

    /// Rows `start..end`, contiguous.
    #[must_use]
    pub fn rows(&self, start: usize, end: usize) -> &[f32] {
        &self.rows[start * self.stride..end * self.stride]
    }
}

/// The feature groups of one frame, before normalisation.
struct RawGroups {
    groups: Vec<Vec<f32>>,
}

/// The longest point-cloud window, in frames: 4 s at 1000 frames per
/// second; longer ones make every feature row megabytes long.
pub const MAX_WINDOW: usize = 4096;

/// Checks that every weight is finite and not negative: a NaN weight makes
/// every cost NaN, and a search over NaN costs picks its first pair.
///
/// # Errors
/// [`MatchError::Parameter`] naming the first bad weight.
pub fn check_weights(weights: &FeatureWeights) -> Result<(), MatchError> {
    let named = [
        ("position", weights.position),
        ("velocity", weights.velocity),
        ("root_velocity", weights.root_velocity),
        ("turning", weights.turning),
        ("rotation", weights.rotation),
    ];
    match named.iter().find(|(_, w)| !(w.is_finite() && *w >= 0.0)) {
        Some((name, w)) => Err(MatchError::Parameter(format!(
            "weight {name} must be finite and 0 or more, found {w}"
        ))),
        None => Ok(()),
    }
}

/// An upper bound on the bytes that building the features of one frame
/// takes (world positions, raw groups and the finished row), for a
/// skeleton of `joints` joints: what a loader checks against its memory
/// budget before building.
#[must_use]
pub fn feature_bytes_per_frame(config: &MatchConfig, joints: usize) -> f64 {
    let n = joints as f64;
    let world = 24.0 * n;
    match config.metric {
        // Raw groups (five vectors) and the row: 6 values per tracked
        // joint, 4 for the root, 9 per joint for rotations, in f32.
        Metric::Features => world + 8.0 * (15.0 * n + 4.0 + 2.0 * LANES as f64) + 5.0 * 24.0,
        // Heights and two floor blocks of every point of the window.
        Metric::PointCloud { window } => world + 20.0 * (window as f64 * n + LANES as f64),
    }
}

/// Builds raw groups per clip, measures each group's spread over all of
/// them, and writes normalised padded rows.
fn build_features(
    clips: &[&Clip],
    joints: &[usize],
    weights: &FeatureWeights,
) -> Result<Vec<MatchFeatures>, MatchError> {
    let group_weights = [
        weights.position,
        weights.velocity,
        weights.root_velocity,
        weights.turning,
        weights.rotation,
    ];
    check_weights(weights)?;
    if group_weights.iter().all(|&w| w <= 0.0) {
        return Err(MatchError::NoFeatures);
    }
    let raw: Vec<Vec<RawGroups>> = clips.iter().map(|c| raw_features(c, joints)).collect();
    let (scales, means) = group_stats(&raw, &group_weights);
    let dims: usize = (0..group_weights.len())
        .filter(|&g| scales[g] > 0.0)
        .map(|g| raw[0][0].groups[g].len())
        .sum();
    let stride = padded(dims.max(1));
    Ok(raw
        .iter()
        .map(|frames| {
            let mut rows = vec![0.0f32; frames.len() * stride];
            for (row, frame) in rows.chunks_exact_mut(stride).zip(frames) {
                let mut k = 0;
                for (g, values) in frame.groups.iter().enumerate() {
                    if scales[g] > 0.0 {
                        for (v, mean) in values.iter().zip(&means[g]) {
                            row[k] = (v - mean) * scales[g];
                            k += 1;
                        }
                    }
                }
            }
            MatchFeatures {
                layout: RowLayout::Euclidean,
                stride,
                rows,
            }
        })
        .collect())
}

/// Per group: the scale `√w_g / σ_g`, with `σ_g²` the mean per-dimension
/// variance of the group over every frame of every clip (0 for a group that
/// is left out or never varies), and each dimension's mean. Rows are centred
/// on those means: costs are differences, so centring leaves them as they
/// are, but it keeps `|a|² + |b|² − 2 a·b` from cancelling away f32 digits.
fn group_stats(raw: &[Vec<RawGroups>], weights: &[f32; 5]) -> ([f32; 5], [Vec<f32>; 5]) {
    let mut scales = [0.0f32; 5];
    let mut means: [Vec<f32>; 5] = Default::default();
    for (g, scale) in scales.iter_mut().enumerate() {
        if weights[g] <= 0.0 {
            continue;
        }
        let dims = raw[0][0].groups[g].len();
        let mut sum = vec![0.0f64; dims];
        let mut sq = vec![0.0f64; dims];
        let mut count = 0.0f64;
        for frame in raw.iter().flatten() {
            for (d, &v) in frame.groups[g].iter().enumerate() {
                sum[d] += f64::from(v);
                sq[d] += f64::from(v) * f64::from(v);
            }
            count += 1.0;
        }
        let variance = (0..dims)
            .map(|d| (sq[d] / count - (sum[d] / count).powi(2)).max(0.0))
            .sum::<f64>()
            / dims.max(1) as f64;
        if variance > 1e-12 {
            *scale = (f64::from(weights[g]).sqrt() / variance.sqrt()) as f32;
        }
        means[g] = sum.iter().map(|s| (s / count) as f32).collect();
    }
    (scales, means)
}

/// The raw groups of every frame of a clip: root-local positions and
/// velocities of `joints`, the root's velocity and turning rate, and every
/// joint's local rotation matrix (the root's relative to its facing).
fn raw_features(clip: &Clip, joints: &[usize]) -> Vec<RawGroups> {
    let n = clip.joint_count();
    let frames = clip.frame_count();
    let world = world_positions(clip);
    let root_frames: Vec<RootFrame> = (0..frames).map(|f| clip_root_frame(clip, f)).collect();
    let hips = clip.skeleton().hips();
    let dt = clip.frame_time();
    let (prev, next) = (
        |f: usize| f.saturating_sub(1),
        |f: usize| (f + 1).min(frames - 1),
    );
    (0..frames)
        .map(|f| {
            let rf = &root_frames[f];
            let span = (next(f) - prev(f)).max(1) as f64 * dt;
            let rate = |j: usize| -> Vec3 {
                ((world[next(f) * n + j] - world[prev(f) * n + j]) / span).as_vec3()
            };
            let mut positions = Vec::with_capacity(3 * joints.len());
            let mut velocities = Vec::with_capacity(3 * joints.len());
            for &j in joints {
                positions.extend(rf.point_to_local(world[f * n + j]).to_array());
                velocities.extend(rf.vector_to_local(rate(j)).to_array());
            }
            let root_velocity = rf.vector_to_local(rate(hips)).to_array().to_vec();
            let turn =
                wrap_angle(root_frames[next(f)].yaw - root_frames[prev(f)].yaw) / span as f32;
            let mut rotations = Vec::with_capacity(9 * n);
            for (j, &q) in clip.rotations(f).iter().enumerate() {
                let q = if j == 0 {
                    rf.rotation().inverse() * q
                } else {
                    q
                };
                rotations.extend(glam::Mat3::from_quat(q).to_cols_array());
            }
            RawGroups {
                groups: vec![positions, velocities, root_velocity, vec![turn], rotations],
            }
        })
        .collect()
}

/// Kovar's per-frame window vectors: for the `window` frames from `f`
/// (clamped at the end), each selected joint's world position with uniform
/// weights `w = 1 / (window · joints)`: heights `√w·y`, centred floor
/// coordinates `u = √w·(x − x̄, z − z̄)` and `v = √w·(z − z̄, −(x − x̄))`,
/// so that `u_a·u_b = Σ w (x x' + z z')` and `u_a·v_b = Σ w (x z' − z x')`.
fn build_clouds(clip: &Clip, joints: &[usize], window: usize) -> MatchFeatures {
    let n = clip.joint_count();
    let frames = clip.frame_count();
    let world = world_positions(clip);
    let points = window * joints.len();
    let (height, floor) = (padded(points), padded(2 * points));
    let stride = height + 2 * floor;
    let w = (1.0 / points as f64).sqrt();
    let mut rows = vec![0.0f32; frames * stride];
    for (f, row) in rows.chunks_exact_mut(stride).enumerate() {
        let cloud: Vec<DVec3> = (0..window)
            .flat_map(|t| {
                let frame = (f + t).min(frames - 1);
                joints.iter().map(move |&j| frame * n + j)
            })
            .map(|k| world[k])
            .collect();
        let centre = cloud.iter().copied().sum::<DVec3>() / points as f64;
        let (ys, rest) = row.split_at_mut(height);
        let (us, vs) = rest.split_at_mut(floor);
        for (k, p) in cloud.iter().enumerate() {
            let (x, z) = (p.x - centre.x, p.z - centre.z);
            ys[k] = (w * p.y) as f32;
            us[2 * k] = (w * x) as f32;
            us[2 * k + 1] = (w * z) as f32;
            vs[2 * k] = (w * z) as f32;
            vs[2 * k + 1] = (-w * x) as f32;
        }
    }
    MatchFeatures {
        layout: RowLayout::PointCloud { height, floor },
        stride,
        rows,
    }
}

/// The best rigid motion of the floor that carries cloud `b` onto cloud `a`
/// (same length, corresponding points, weights `w`): a turn `yaw` about +Y
/// (glam's `Quat::from_rotation_y`, so +Z turns towards +X for positive yaw)
/// followed by a floor shift. Kovar and Gleicher's closed form, with weights
/// normalised to sum to one and floor coordinates `(x, z)`:
///
/// `θ = atan2(Σw(x z' − x' z) − (x̄ z̄' − x̄' z̄), Σw(x x' + z z') − (x̄ x̄' + z̄ z̄'))`,
/// `t = ā − R_y(θ) b̄` on the floor.
///
/// Applying it, `R_y(θ) b_k + t` is as close to `a_k` as any floor motion
/// gets (least squares).
#[must_use]
pub fn align_point_clouds(a: &[Vec3], b: &[Vec3], w: &[f32]) -> (f32, Vec2) {
    let total: f64 = w.iter().map(|&x| f64::from(x)).sum();
    let mut sums = [0.0f64; 6]; // x̄ z̄ x̄' z̄' C S
    for ((pa, pb), &wk) in a.iter().zip(b).zip(w) {
        let wk = f64::from(wk) / total;
        let (x, z, xb, zb) = (
            f64::from(pa.x),
            f64::from(pa.z),
            f64::from(pb.x),
            f64::from(pb.z),
        );
        sums[0] += wk * x;
        sums[1] += wk * z;
        sums[2] += wk * xb;
        sums[3] += wk * zb;
        sums[4] += wk * (x * xb + z * zb);
        sums[5] += wk * (x * zb - xb * z);
    }
    let [xm, zm, xbm, zbm, c, s] = sums;
    let theta = (s - (xm * zbm - xbm * zm)).atan2(c - (xm * xbm + zm * zbm));
    let turned = Quat::from_rotation_y(theta as f32) * Vec3::new(xbm as f32, 0.0, zbm as f32);
    (
        theta as f32,
        Vec2::new(xm as f32 - turned.x, zm as f32 - turned.z),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::walk;

    #[test]
    fn point_cloud_alignment_recovers_a_known_motion() {
        // Positive yaw turns +Z towards +X (glam's convention, RootFrame's too).
        let q = Quat::from_rotation_y(0.5);
        assert!((q * Vec3::Z).x > 0.0);
        let b: Vec<Vec3> = (0..12)
            .map(|k| {
                Vec3::new(
                    (k as f32 * 0.7).sin(),
                    0.1 * k as f32,
                    (k as f32 * 1.3).cos() * 2.0,
                )
            })
            .collect();
        let (yaw, shift) = (0.9f32, Vec2::new(-3.0, 1.5));
        let a: Vec<Vec3> = b
            .iter()
            .map(|p| Quat::from_rotation_y(yaw) * *p + Vec3::new(shift.x, 0.0, shift.y))
            .collect();
        let w = vec![1.0; b.len()];
        let (found, t) = align_point_clouds(&a, &b, &w);
        assert!((found - yaw).abs() < 1e-5, "{found}");
        assert!(t.abs_diff_eq(shift, 1e-5));
        // The other way round gives the inverse turn.
        let (back, _) = align_point_clouds(&b, &a, &w);
        assert!((back + yaw).abs() < 1e-5);
    }

    #[test]
    fn named_presets_and_bad_names() {
        assert_eq!(MatchConfig::named("features"), Ok(MatchConfig::default()));
        assert_eq!(
            MatchConfig::named("positions"),
            Ok(MatchConfig::joint_positions())
        );
        assert_eq!(
            MatchConfig::named("point-cloud:4"),
            Ok(MatchConfig::point_cloud(4))
        );
        for bad in ["nope", "point-cloud:0", "point-cloud:x"] {
            let err = MatchConfig::named(bad).unwrap_err().to_string();
            assert!(err.contains("positions"), "{bad}: {err}");
        }
    }

    #[test]
    fn point_cloud_rows_ignore_floor_motion() {
        let a = walk(40, 1.2, 0.0, 0.0, 0.5);
        let b = walk(40, 1.2, 2.2, 0.0, 0.5);
        let config = MatchConfig {
            joints: JointSelection::All,
            ..MatchConfig::point_cloud(5)
        };
        let feats = MatchFeatures::build(&[&a, &b], &config).unwrap();
        let m = crate::similarity::SimilarityMatrix::compute(&feats[0], 0..40, &feats[1], 0..40)
            .unwrap();
        for f in 0..35 {
            assert!(m.cost(f, f).unwrap() < 1e-5, "{}", m.cost(f, f).unwrap());
        }
        let far = m.cost(0, 10).unwrap();
        assert!(far > 1e3 * m.cost(0, 0).unwrap().max(1e-9), "{far}");
    }

    #[test]
    fn features_are_normalised_per_group() {
        let a = walk(60, 1.2, 0.3, 0.0, 0.5);
        let b = walk(60, 2.6, -1.0, 1.0, 0.8);
        let config = MatchConfig::default();
        let feats = MatchFeatures::build(&[&a, &b], &config).unwrap();
        // 4 joints found by name (hips + 2 ankles... + toes are not chosen).
        let joints = config.joints.resolve(a.skeleton()).unwrap();
        let dims = 6 * joints.len() + 4;
        assert_eq!(feats[0].stride(), padded(dims));
        // Mean squared value per group, after centring, is weight/dims-ish:
        // total variance sums to the number of groups.
        let mut mean = vec![0.0f64; dims];
        let mut sq = vec![0.0f64; dims];
        let count = 120.0;
        for f in feats.iter() {
            for k in 0..f.frames() {
                for d in 0..dims {
                    let v = f64::from(f.row(k)[d]);
                    mean[d] += v / count;
                    sq[d] += v * v / count;
                }
            }
        }
        let var: Vec<f64> = (0..dims).map(|d| sq[d] - mean[d] * mean[d]).collect();
        let pos: f64 = var[..3 * joints.len()].iter().sum::<f64>() / (3 * joints.len()) as f64;
        let turn = var[dims - 1];
        assert!((pos - 1.0).abs() < 1e-3, "{pos}");
        assert!((turn - 1.0).abs() < 1e-3, "{turn}");
    }

    #[test]
    fn config_reads_from_ron() {
        let text = "(metric: PointCloud(window: 7), joints: Names([\"lAnkle\"]), weights: (rotation: 2.0))";
        let config: MatchConfig = ron::from_str(text).unwrap();
        assert_eq!(config.metric, Metric::PointCloud { window: 7 });
        assert_eq!(config.weights.rotation, 2.0);
        assert_eq!(config.weights.position, 1.0);
        let unknown = MatchConfig {
            joints: JointSelection::Names(vec!["Nope".into()]),
            ..MatchConfig::default()
        };
        let a = walk(10, 1.0, 0.0, 0.0, 0.3);
        assert_eq!(
            MatchFeatures::build(&[&a], &unknown).unwrap_err(),
            MatchError::UnknownJoint("Nope".into())
        );
    }
}
