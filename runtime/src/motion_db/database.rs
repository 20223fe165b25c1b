//! The database: clips laid end to end, one normalised feature row per
//! frame, which frames may be searched, and the search boxes.

use super::search::{self, Decision, Match, SearchIndex, Visits};
use super::tree::SearchTree;
use super::{
    DIMS, FeatureGroup, FeatureRow, MotionDbError, STRIDE, TRAJECTORY_SAMPLES, TrajectoryPoint,
};
use crate::body_parts::BodyPart;
use crate::clip::Clip;
use crate::features::{self, ClipFeatures, FeatureConfig};
use crate::fk::ModelPose;
use crate::root_frame::{RootFrame, wrap_angle};
use crate::sampling::{Wrap, cycle_displacement, frame_ref};
use crate::skeleton::Skeleton;
use glam::{DVec3, Vec2, Vec3};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// The weight of each [`FeatureGroup`]; zero leaves a group out of the
/// cost. The defaults are Holden's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct GroupWeights {
    /// Both feet's positions.
    pub foot_position: f32,
    /// Both feet's velocities.
    pub foot_velocity: f32,
    /// The hips' velocity.
    pub hips_velocity: f32,
    /// The future root positions.
    pub trajectory_position: f32,
    /// The future root facings.
    pub trajectory_facing: f32,
}

impl Default for GroupWeights {
    /// Holden's `controller.cpp`: 0.75, 1, 1, 1 and 1.5.
    fn default() -> GroupWeights {
        GroupWeights {
            foot_position: 0.75,
            foot_velocity: 1.0,
            hips_velocity: 1.0,
            trajectory_position: 1.0,
            trajectory_facing: 1.5,
        }
    }
}

impl GroupWeights {
    /// The weight of one group.
    #[must_use]
    pub fn of(&self, group: FeatureGroup) -> f32 {
        match group {
            FeatureGroup::FootPositions => self.foot_position,
            FeatureGroup::FootVelocities => self.foot_velocity,
            FeatureGroup::HipsVelocity => self.hips_velocity,
            FeatureGroup::TrajectoryPositions => self.trajectory_position,
            FeatureGroup::TrajectoryFacings => self.trajectory_facing,
        }
    }
}

/// How a database is built.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DatabaseConfig {
    /// The feature groups' weights.
    pub weights: GroupWeights,
    /// The ticks ahead at which the trajectory is sampled, increasing.
    pub trajectory_ticks: [u32; TRAJECTORY_SAMPLES],
    /// Frames this close to the end of a clip that does not loop are not
    /// searched: there is too little left to play.
    pub end_margin: usize,
    /// Frames per box of [`SearchIndex`] at each level, largest first, each
    /// a multiple of the next (default Holden's, [`search::BOX_SIZES`]).
    pub box_sizes: Vec<usize>,
}

impl Default for DatabaseConfig {
    /// Holden's: the trajectory 20, 40 and 60 ticks ahead, and the last 20
    /// frames of each clip left out of the search; boxes of 64 and 16
    /// frames over the runs.
    fn default() -> DatabaseConfig {
        DatabaseConfig {
            weights: GroupWeights::default(),
            trajectory_ticks: [20, 40, 60],
            end_margin: 20,
            box_sizes: search::BOX_SIZES.to_vec(),
        }
    }
}

impl DatabaseConfig {
    fn check(&self) -> Result<(), MotionDbError> {
        for group in FeatureGroup::ALL {
            let w = self.weights.of(group);
            if !(w.is_finite() && w >= 0.0) {
                return Err(MotionDbError::Parameter(format!(
                    "weight {} must be finite and 0 or more, found {w}",
                    group.name()
                )));
            }
        }
        let t = self.trajectory_ticks;
        if t[0] == 0 || !t.windows(2).all(|p| p[0] < p[1]) {
            return Err(MotionDbError::Parameter(format!(
                "trajectory ticks must be positive and increasing, found {t:?}"
            )));
        }
        Ok(())
    }
}

/// One clip of the database as the caller gives it.
#[derive(Debug, Clone)]
pub struct DatabaseClip<'a> {
    /// The clip, already at the tick rate.
    pub clip: &'a Clip,
    /// Whether it loops: a looping clip's trajectory wraps around its
    /// seam, and its last frames stay searchable.
    pub wrap: Wrap,
    /// Frames of the clip never to jump to (tagged in the states file).
    pub excluded: Vec<Range<usize>>,
}

impl<'a> DatabaseClip<'a> {
    /// A clip with nothing excluded.
    #[must_use]
    pub fn new(clip: &'a Clip, wrap: Wrap) -> DatabaseClip<'a> {
        DatabaseClip {
            clip,
            wrap,
            excluded: Vec::new(),
        }
    }
}

/// The joints the features track, resolved in the database's skeleton.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FeatureJoints {
    /// The left ankle.
    pub left_foot: usize,
    /// The right ankle.
    pub right_foot: usize,
    /// The hips (the joint under which the root frame sits).
    pub hips: usize,
}

impl FeatureJoints {
    /// Finds the ankles by name ([`BodyPart::LeftFoot`],
    /// [`BodyPart::RightFoot`]) and the hips.
    ///
    /// # Errors
    /// [`MotionDbError::MissingJoint`] if an ankle is not found.
    pub fn find(skeleton: &Skeleton) -> Result<FeatureJoints, MotionDbError> {
        let find =
            |part: BodyPart, name| part.find(skeleton).ok_or(MotionDbError::MissingJoint(name));
        Ok(FeatureJoints {
            left_foot: find(BodyPart::LeftFoot, "left ankle")?,
            right_foot: find(BodyPart::RightFoot, "right ankle")?,
            hips: skeleton.hips(),
        })
    }
}

/// The pose half of a feature row, raw (not normalised), in the
/// character's floor frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PoseFeatures {
    /// The left ankle's position.
    pub left_foot_position: Vec3,
    /// The right ankle's position.
    pub right_foot_position: Vec3,
    /// The left ankle's velocity, per second.
    pub left_foot_velocity: Vec3,
    /// The right ankle's velocity, per second.
    pub right_foot_velocity: Vec3,
    /// The hips' velocity, per second.
    pub hips_velocity: Vec3,
}

impl PoseFeatures {
    /// The pose features of a posed character from its model poses one
    /// tick apart (`dt` seconds), in the floor frame `frame` (velocities by
    /// a backward difference). Allocation-free, for the tick.
    #[must_use]
    pub fn from_model_poses(
        joints: &FeatureJoints,
        frame: &RootFrame,
        previous: &ModelPose,
        current: &ModelPose,
        dt: f32,
    ) -> PoseFeatures {
        let velocity = |j: usize| {
            frame.vector_to_local(
                ((current.world_position(j) - previous.world_position(j)) / f64::from(dt))
                    .as_vec3(),
            )
        };
        PoseFeatures {
            left_foot_position: frame.point_to_local(current.world_position(joints.left_foot)),
            right_foot_position: frame.point_to_local(current.world_position(joints.right_foot)),
            left_foot_velocity: velocity(joints.left_foot),
            right_foot_velocity: velocity(joints.right_foot),
            hips_velocity: velocity(joints.hips),
        }
    }

    fn write(&self, row: &mut FeatureRow) {
        let values = [
            self.left_foot_position,
            self.right_foot_position,
            self.left_foot_velocity,
            self.right_foot_velocity,
            self.hips_velocity,
        ];
        for (k, v) in values.iter().enumerate() {
            row[3 * k..3 * k + 3].copy_from_slice(&v.to_array());
        }
    }
}

/// The trajectory half of a feature row, raw, in the character's floor
/// frame: floor positions `(x, z)` and unit facings `(x, z)` at the
/// configured ticks ahead.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryFeatures {
    /// Where the root will be.
    pub positions: [Vec2; TRAJECTORY_SAMPLES],
    /// Which way it will face.
    pub facings: [Vec2; TRAJECTORY_SAMPLES],
}

impl Default for TrajectoryFeatures {
    /// Standing still, facing ahead.
    fn default() -> TrajectoryFeatures {
        TrajectoryFeatures {
            positions: [Vec2::ZERO; TRAJECTORY_SAMPLES],
            facings: [Vec2::Y; TRAJECTORY_SAMPLES],
        }
    }
}

impl TrajectoryFeatures {
    /// World trajectory points (such as [`super::TrajectoryState::predict`]
    /// gives) seen from the character's floor frame `frame`.
    #[must_use]
    pub fn relative_to(
        frame: &RootFrame,
        points: &[TrajectoryPoint; TRAJECTORY_SAMPLES],
    ) -> TrajectoryFeatures {
        let mut out = TrajectoryFeatures::default();
        for (k, p) in points.iter().enumerate() {
            let local = frame.point_to_local(p.position);
            out.positions[k] = Vec2::new(local.x, local.z);
            out.facings[k] = facing(wrap_angle(p.yaw - frame.yaw));
        }
        out
    }

    fn write(&self, row: &mut FeatureRow) {
        let (pos, dir) = (
            FeatureGroup::TrajectoryPositions.range().start,
            FeatureGroup::TrajectoryFacings.range().start,
        );
        for k in 0..TRAJECTORY_SAMPLES {
            row[pos + 2 * k..pos + 2 * k + 2].copy_from_slice(&self.positions[k].to_array());
            row[dir + 2 * k..dir + 2 * k + 2].copy_from_slice(&self.facings[k].to_array());
        }
    }
}

/// The unit floor direction `(x, z)` of a yaw (from +Z towards +X).
fn facing(yaw: f32) -> Vec2 {
    let (s, c) = yaw.sin_cos();
    Vec2::new(s, c)
}

/// A normalised query: what the search compares every row with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    row: FeatureRow,
}

impl Query {
    /// A query from normalised values (the pad is set to zero).
    #[must_use]
    pub fn from_normalised(mut row: FeatureRow) -> Query {
        row[DIMS..].fill(0.0);
        Query { row }
    }

    /// The normalised values, padding included.
    #[must_use]
    pub fn values(&self) -> &FeatureRow {
        &self.row
    }
}

/// Clips laid end to end as one array of normalised feature rows, with
/// which frames may be searched and the boxes that speed the search up
/// (a tree, and Holden's runs). Built once at load; searching it allocates
/// nothing. The tree keeps its own copy of the searchable rows, in leaf
/// order, so the database holds its rows about twice.
#[derive(Debug, Clone, PartialEq)]
pub struct Database {
    config: DatabaseConfig,
    frame_time: f64,
    joints: FeatureJoints,
    ranges: Vec<Range<usize>>,
    searchable: Vec<bool>,
    /// Runs of consecutive searchable frames, in order.
    runs: Vec<Range<usize>>,
    rows: Vec<FeatureRow>,
    means: FeatureRow,
    scales: FeatureRow,
    index: SearchIndex,
    tree: SearchTree,
}

impl Database {
    /// Builds the database of `clips` (one skeleton, one frame time):
    /// features of every frame, their normalisation over all of them, the
    /// searchable frames and the search boxes.
    ///
    /// # Errors
    /// If there are no clips, a clip is empty, on another skeleton or frame
    /// rate, the ankles are not found, an excluded range leaves its clip, a
    /// feature is not finite, a setting is out of range, or nothing is left
    /// to search.
    pub fn build(
        clips: &[DatabaseClip],
        config: &DatabaseConfig,
    ) -> Result<Database, MotionDbError> {
        config.check()?;
        let first = clips.first().ok_or(MotionDbError::NoClips)?.clip;
        let joints = FeatureJoints::find(first.skeleton())?;
        let mut ranges = Vec::with_capacity(clips.len());
        let mut raw: Vec<FeatureRow> = Vec::new();
        let mut searchable = Vec::new();
        for (index, entry) in clips.iter().enumerate() {
            check_clip(index, entry, first)?;
            let start = raw.len();
            clip_rows(index, entry, &joints, config, &mut raw)?;
            ranges.push(start..raw.len());
            searchable.extend(searchable_frames(index, entry, config.end_margin)?);
        }
        if !searchable.contains(&true) {
            return Err(MotionDbError::NothingSearchable);
        }
        let (means, scales) = group_stats(&raw, &config.weights);
        for row in &mut raw {
            normalise(row, &means, &scales);
        }
        let runs = runs_of(&searchable);
        let index = SearchIndex::build(&raw, &searchable, &config.box_sizes)?;
        let tree = SearchTree::build(&raw, &searchable);
        Ok(Database {
            config: config.clone(),
            frame_time: first.frame_time(),
            joints,
            ranges,
            searchable,
            runs,
            rows: raw,
            means,
            scales,
            index,
            tree,
        })
    }

    /// The settings it was built with.
    #[must_use]
    pub fn config(&self) -> &DatabaseConfig {
        &self.config
    }

    /// Seconds per frame (the tick).
    #[must_use]
    pub fn frame_time(&self) -> f64 {
        self.frame_time
    }

    /// The joints the pose features track.
    #[must_use]
    pub fn joints(&self) -> &FeatureJoints {
        &self.joints
    }

    /// Frames in all, over every clip.
    #[must_use]
    pub fn frames(&self) -> usize {
        self.rows.len()
    }

    /// The number of clips.
    #[must_use]
    pub fn clip_count(&self) -> usize {
        self.ranges.len()
    }

    /// The database frames of clip `clip`.
    ///
    /// # Panics
    /// If there is no such clip.
    #[must_use]
    pub fn clip_range(&self, clip: usize) -> Range<usize> {
        self.ranges[clip].clone()
    }

    /// Which clip a database frame is in, and its frame in that clip.
    ///
    /// # Panics
    /// If the frame is past the end.
    #[must_use]
    pub fn locate(&self, frame: usize) -> (usize, usize) {
        assert!(
            frame < self.frames(),
            "frame {frame} is past the database's {}",
            self.frames()
        );
        let clip = self.ranges.partition_point(|r| r.end <= frame);
        (clip, frame - self.ranges[clip].start)
    }

    /// Whether the search may land on a frame.
    #[must_use]
    pub fn is_searchable(&self, frame: usize) -> bool {
        self.searchable[frame]
    }

    /// How many frames the search may land on.
    #[must_use]
    pub fn searchable_count(&self) -> usize {
        self.runs.iter().map(ExactSizeIterator::len).sum()
    }

    /// Every normalised row, frame-major and contiguous.
    #[must_use]
    pub fn rows(&self) -> &[FeatureRow] {
        &self.rows
    }

    /// One frame's normalised row.
    #[must_use]
    pub fn row(&self, frame: usize) -> &FeatureRow {
        &self.rows[frame]
    }

    /// The per-dimension means subtracted before scaling.
    #[must_use]
    pub fn means(&self) -> &FeatureRow {
        &self.means
    }

    /// The per-dimension scales `w_g / σ̄_g` (0 for a left-out group).
    #[must_use]
    pub fn scales(&self) -> &FeatureRow {
        &self.scales
    }

    /// Holden's boxes over runs of frames, which
    /// [`Database::search_runs_below`] uses.
    #[must_use]
    pub fn index(&self) -> &SearchIndex {
        &self.index
    }

    /// Rebuilds the boxes over runs of frames at other sizes (largest first, each a
    /// multiple of the next), keeping everything else.
    ///
    /// # Errors
    /// [`MotionDbError::Parameter`] for sizes that do not nest.
    pub fn set_box_sizes(&mut self, sizes: &[usize]) -> Result<(), MotionDbError> {
        self.index = SearchIndex::build(&self.rows, &self.searchable, sizes)?;
        self.config.box_sizes = sizes.to_vec();
        Ok(())
    }

    /// The query for a raw pose and trajectory, normalised as the rows are
    /// (the same arithmetic, so a frame's own raw features give its row
    /// bit for bit).
    #[must_use]
    pub fn query(&self, pose: &PoseFeatures, trajectory: &TrajectoryFeatures) -> Query {
        let mut row = [0.0; STRIDE];
        pose.write(&mut row);
        trajectory.write(&mut row);
        normalise(&mut row, &self.means, &self.scales);
        Query { row }
    }

    /// The query that keeps database frame `frame`'s pose features (the
    /// pose being played) and puts `trajectory` in place of its own, as
    /// Holden's controller does.
    #[must_use]
    pub fn query_from_frame(&self, frame: usize, trajectory: &TrajectoryFeatures) -> Query {
        let mut row = [0.0; STRIDE];
        trajectory.write(&mut row);
        normalise(&mut row, &self.means, &self.scales);
        let pose = 0..FeatureGroup::TrajectoryPositions.range().start;
        row[pose.clone()].copy_from_slice(&self.rows[frame][pose]);
        Query { row }
    }

    /// The cost of playing frame `frame` for a query: the squared distance
    /// of their rows, the same bits as every search computes.
    #[must_use]
    pub fn cost(&self, query: &Query, frame: usize) -> f32 {
        search::squared_distance(&query.row, &self.rows[frame])
    }

    /// The searchable frame of least cost, through the box tree; ties go
    /// to the lowest frame. The same frame and cost bits as
    /// [`Database::search_brute`]. `None` only if every cost is NaN or
    /// infinite. The fastest of the three searches.
    #[must_use]
    pub fn search(&self, query: &Query) -> Option<Match> {
        self.search_below(query, f32::INFINITY)
    }

    /// [`Database::search`] counting only frames that cost strictly less
    /// than `limit`.
    #[must_use]
    pub fn search_below(&self, query: &Query, limit: f32) -> Option<Match> {
        self.search_counting(query, limit, &mut Visits::default())
    }

    /// [`Database::search_below`], counting into `visits` the boxes and
    /// frames it looked at.
    #[must_use]
    pub fn search_counting(&self, query: &Query, limit: f32, visits: &mut Visits) -> Option<Match> {
        self.tree.search(&query.row, limit, visits)
    }

    /// [`Database::search_below`] by Holden's boxes over runs of frames
    /// ([`SearchIndex`]) instead of the tree: the same answer, bit for bit.
    #[must_use]
    pub fn search_runs_below(
        &self,
        query: &Query,
        limit: f32,
        visits: &mut Visits,
    ) -> Option<Match> {
        self.index
            .search(&self.rows, &self.searchable, &query.row, limit, visits)
    }

    /// The box tree that [`Database::search`] descends.
    #[must_use]
    pub fn tree(&self) -> &SearchTree {
        &self.tree
    }

    /// The reference search: every searchable frame in order.
    #[must_use]
    pub fn search_brute(&self, query: &Query) -> Option<Match> {
        self.search_brute_below(query, f32::INFINITY)
    }

    /// [`Database::search_brute`] counting only frames that cost strictly
    /// less than `limit`.
    #[must_use]
    pub fn search_brute_below(&self, query: &Query, limit: f32) -> Option<Match> {
        search::brute_force(&self.rows, &self.runs, &query.row, limit)
    }

    /// Whether to jump from the frame being played, `current`, or play on:
    /// jump to the best searchable frame only if its cost is below the
    /// current frame's by more than `margin` (`cost < current − margin`,
    /// in f32). The current frame may be unsearchable (near a clip's end).
    ///
    /// # Panics
    /// If `current` is past the end.
    #[must_use]
    pub fn decide(&self, query: &Query, current: usize, margin: f32) -> Decision {
        let stay = self.cost(query, current);
        match self.search_below(query, stay - margin) {
            Some(best) if best.frame != current => Decision::Jump(best),
            _ => Decision::Stay { cost: stay },
        }
    }
}

fn check_clip(index: usize, entry: &DatabaseClip, first: &Clip) -> Result<(), MotionDbError> {
    let clip = entry.clip;
    if clip.frame_count() == 0 {
        return Err(MotionDbError::EmptyClip { clip: index });
    }
    let (a, b) = (first.skeleton(), clip.skeleton());
    if a.names != b.names || a.parents != b.parents {
        return Err(MotionDbError::Skeleton { clip: index });
    }
    let (expected, found) = (first.frame_time(), clip.frame_time());
    // Within 0.1%, as resampling snaps: BVH headers round 1/60 to 0.016667.
    if (expected - found).abs() > 1e-3 * expected {
        return Err(MotionDbError::FrameTime {
            clip: index,
            expected,
            found,
        });
    }
    Ok(())
}

/// Appends the raw rows of one clip.
fn clip_rows(
    index: usize,
    entry: &DatabaseClip,
    joints: &FeatureJoints,
    config: &DatabaseConfig,
    out: &mut Vec<FeatureRow>,
) -> Result<(), MotionDbError> {
    let clip = entry.clip;
    let feature_config = FeatureConfig {
        wrap: entry.wrap,
        ..FeatureConfig::default()
    };
    let feats = features::compute(clip, &feature_config)
        .map_err(|_| MotionDbError::EmptyClip { clip: index })?;
    let cycle = match entry.wrap {
        Wrap::Loop => cycle_displacement(clip),
        Wrap::Clamp => DVec3::ZERO,
    };
    for f in 0..clip.frame_count() {
        let mut row = [0.0; STRIDE];
        pose_features(&feats, joints, f).write(&mut row);
        clip_trajectory(&feats, entry, cycle, &config.trajectory_ticks, f).write(&mut row);
        if !row.iter().all(|v| v.is_finite()) {
            return Err(MotionDbError::NonFinite {
                clip: index,
                frame: f,
            });
        }
        out.push(row);
    }
    Ok(())
}

/// The clip's own trajectory from frame `f`: its root frames `ticks` later
/// (clamped at the end of a clip that does not loop, wrapped with a cycle
/// of travel for one that does), seen from frame `f`'s.
fn clip_trajectory(
    feats: &ClipFeatures,
    entry: &DatabaseClip,
    cycle: DVec3,
    ticks: &[u32; TRAJECTORY_SAMPLES],
    f: usize,
) -> TrajectoryFeatures {
    let mut points = [TrajectoryPoint::default(); TRAJECTORY_SAMPLES];
    for (p, &t) in points.iter_mut().zip(ticks) {
        let r = frame_ref(entry.clip, f as isize + t as isize, entry.wrap, cycle);
        let then = feats.root_frames[r.index];
        *p = TrajectoryPoint {
            position: then.origin + r.root_offset,
            yaw: then.yaw,
        };
    }
    TrajectoryFeatures::relative_to(&feats.root_frames[f], &points)
}

/// The pose features of one frame from the clip's motion features.
fn pose_features(feats: &ClipFeatures, joints: &FeatureJoints, f: usize) -> PoseFeatures {
    let frame = &feats.root_frames[f];
    let velocity = |j: usize| frame.vector_to_local(feats.world_velocities[f * feats.joints + j]);
    PoseFeatures {
        left_foot_position: frame.point_to_local(feats.world_position(f, joints.left_foot)),
        right_foot_position: frame.point_to_local(feats.world_position(f, joints.right_foot)),
        left_foot_velocity: velocity(joints.left_foot),
        right_foot_velocity: velocity(joints.right_foot),
        hips_velocity: velocity(joints.hips),
    }
}

/// Which frames of one clip may be searched.
fn searchable_frames(
    index: usize,
    entry: &DatabaseClip,
    end_margin: usize,
) -> Result<Vec<bool>, MotionDbError> {
    let frames = entry.clip.frame_count();
    let mut ok = vec![true; frames];
    if entry.wrap == Wrap::Clamp {
        ok[frames.saturating_sub(end_margin)..].fill(false);
    }
    for r in &entry.excluded {
        if r.start >= r.end || r.end > frames {
            return Err(MotionDbError::Excluded {
                clip: index,
                start: r.start,
                end: r.end,
                frames,
            });
        }
        ok[r.clone()].fill(false);
    }
    Ok(ok)
}

/// The runs of consecutive `true`s, in order.
fn runs_of(flags: &[bool]) -> Vec<Range<usize>> {
    let mut runs = Vec::new();
    let mut f = 0;
    while f < flags.len() {
        if flags[f] {
            let start = f;
            while f < flags.len() && flags[f] {
                f += 1;
            }
            runs.push(start..f);
        } else {
            f += 1;
        }
    }
    runs
}

/// Per-dimension means, and per-dimension scales `w_g / σ̄_g` with `σ̄_g`
/// the mean of the group's per-dimension standard deviations over every
/// frame (Holden's `normalize_feature`). Sums run in f64, in frame order.
/// A group that never varies (`σ̄_g` below 1e-6) is scaled by its weight
/// alone, so that it still counts rather than dividing by zero.
fn group_stats(raw: &[FeatureRow], weights: &GroupWeights) -> (FeatureRow, FeatureRow) {
    let count = raw.len() as f64;
    let mut sum = [0.0f64; STRIDE];
    for row in raw {
        for (s, &v) in sum.iter_mut().zip(row) {
            *s += f64::from(v);
        }
    }
    let mean: Vec<f64> = sum.iter().map(|s| s / count).collect();
    let mut var = [0.0f64; STRIDE];
    for row in raw {
        for d in 0..DIMS {
            var[d] += (f64::from(row[d]) - mean[d]).powi(2);
        }
    }
    let mut means = [0.0f32; STRIDE];
    let mut scales = [0.0f32; STRIDE];
    for group in FeatureGroup::ALL {
        let dims = group.range();
        let spread = dims.clone().map(|d| (var[d] / count).sqrt()).sum::<f64>() / dims.len() as f64;
        let spread = if spread < 1e-6 { 1.0 } else { spread };
        let scale = (f64::from(weights.of(group)) / spread) as f32;
        for d in dims {
            means[d] = mean[d] as f32;
            scales[d] = scale;
        }
    }
    (means, scales)
}

/// `row = (raw − mean) · scale` per dimension, in f32; the pad stays 0.
fn normalise(row: &mut FeatureRow, means: &FeatureRow, scales: &FeatureRow) {
    for d in 0..DIMS {
        row[d] = (row[d] - means[d]) * scales[d];
    }
    row[DIMS..].fill(0.0);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::walk;

    fn database(clips: &[Clip], wrap: Wrap) -> Database {
        let entries: Vec<DatabaseClip> = clips.iter().map(|c| DatabaseClip::new(c, wrap)).collect();
        Database::build(&entries, &DatabaseConfig::default()).unwrap()
    }

    #[test]
    fn a_straight_walk_has_its_trajectory_ahead() {
        let clip = walk(200, 1.5, 0.7, 0.0, 0.5);
        let db = database(std::slice::from_ref(&clip), Wrap::Clamp);
        assert_eq!(db.frames(), 200);
        assert_eq!(db.searchable_count(), 180);
        assert!(db.is_searchable(179) && !db.is_searchable(180));
        // Un-normalise frame 10's trajectory: 20, 40, 60 ticks at 1.5 m/s
        // straight ahead (the synthetic hips sway ±0.1 rad, so allow that).
        let row = db.row(10);
        let raw = |d: usize| row[d] / db.scales()[d] + db.means()[d];
        for (k, ticks) in [20.0f32, 40.0, 60.0].into_iter().enumerate() {
            let ahead = 1.5 * ticks / 60.0;
            let (x, z) = (raw(15 + 2 * k), raw(16 + 2 * k));
            assert!(
                (Vec2::new(x, z).length() - ahead).abs() < 1e-3,
                "{k}: {x} {z}"
            );
            assert!(x.abs() < 0.11 * ahead, "{k}: sideways {x}");
            let (fx, fz) = (raw(21 + 2 * k), raw(22 + 2 * k));
            assert!((Vec2::new(fx, fz).length() - 1.0).abs() < 1e-4);
            assert!(fz > 0.97, "{k}: facing {fx} {fz}");
        }
        // The hips move forward at the walking speed.
        let (hx, hz) = (raw(12), raw(14));
        assert!((hz - 1.5).abs() < 0.2 && hx.abs() < 0.3, "{hx} {hz}");
        // The ankles are either side of the hips: left at +x.
        assert!(raw(0) > 0.05 && raw(3) < -0.05, "{} {}", raw(0), raw(3));
    }

    #[test]
    fn groups_are_normalised_by_their_mean_spread() {
        let clips = [walk(150, 1.2, 0.0, 0.0, 0.5), walk(150, 2.5, 1.0, 1.0, 0.8)];
        let db = database(&clips, Wrap::Clamp);
        let weights = GroupWeights::default();
        for group in FeatureGroup::ALL {
            let dims = group.range();
            let n = db.frames() as f64;
            let spread: f64 = dims
                .clone()
                .map(|d| {
                    let m = db.rows().iter().map(|r| f64::from(r[d])).sum::<f64>() / n;
                    assert!(m.abs() < 1e-4, "{} dim {d} mean {m}", group.name());
                    (db.rows()
                        .iter()
                        .map(|r| (f64::from(r[d]) - m).powi(2))
                        .sum::<f64>()
                        / n)
                        .sqrt()
                })
                .sum::<f64>()
                / dims.len() as f64;
            let w = f64::from(weights.of(group));
            assert!(
                (spread - w).abs() < 1e-3 * w,
                "{}: {spread} vs {w}",
                group.name()
            );
        }
        assert!(db.rows().iter().all(|r| r[DIMS] == 0.0));
    }

    #[test]
    fn a_frames_own_features_find_it_at_zero_cost() {
        let clips = [walk(120, 1.2, 0.0, 0.0, 0.5), walk(120, 2.4, 0.5, 2.0, 0.7)];
        let db = database(&clips, Wrap::Loop);
        assert_eq!(db.searchable_count(), 240);
        for frame in [0, 37, 119, 120, 200] {
            let row = db.row(frame);
            let query = Query::from_normalised(*row);
            let found = db.search(&query).unwrap();
            assert_eq!((found.frame, found.cost), (frame, 0.0));
            assert_eq!(db.search_brute(&query), Some(found));
        }
        assert_eq!(db.locate(130), (1, 10));
        assert_eq!(db.clip_range(1), 120..240);
    }

    #[test]
    fn the_query_normalises_as_the_rows_do() {
        let clip = walk(100, 1.2, 0.3, 0.0, 0.5);
        let db = database(std::slice::from_ref(&clip), Wrap::Loop);
        let feats = features::compute(
            &clip,
            &FeatureConfig {
                wrap: Wrap::Loop,
                ..FeatureConfig::default()
            },
        )
        .unwrap();
        let cycle = cycle_displacement(&clip);
        let entry = DatabaseClip::new(&clip, Wrap::Loop);
        let ticks = db.config().trajectory_ticks;
        for f in [0, 42, 99] {
            let pose = pose_features(&feats, db.joints(), f);
            let trajectory = clip_trajectory(&feats, &entry, cycle, &ticks, f);
            let own = Query::from_normalised(*db.row(f));
            assert_eq!(db.query(&pose, &trajectory), own);
            assert_eq!(db.query_from_frame(f, &trajectory), own);
            // Another frame's trajectory changes only the trajectory half.
            let other = clip_trajectory(&feats, &entry, cycle, &ticks, (f + 30) % 100);
            let mixed = db.query_from_frame(f, &other);
            assert_eq!(mixed.values()[..15], own.values()[..15]);
            assert_ne!(mixed.values()[15..], own.values()[15..]);
        }
    }

    #[test]
    fn bad_input_is_refused_with_a_reason() {
        let a = walk(50, 1.0, 0.0, 0.0, 0.4);
        let b = crate::editing::retime(&walk(50, 1.0, 0.0, 0.0, 0.4), 2.0).unwrap();
        let err = Database::build(
            &[
                DatabaseClip::new(&a, Wrap::Clamp),
                DatabaseClip::new(&b, Wrap::Clamp),
            ],
            &DatabaseConfig::default(),
        )
        .unwrap_err();
        assert!(
            matches!(err, MotionDbError::FrameTime { clip: 1, .. }),
            "{err}"
        );
        let excluded = DatabaseClip {
            excluded: vec![5..9, 40..60],
            ..DatabaseClip::new(&a, Wrap::Clamp)
        };
        let err = Database::build(&[excluded], &DatabaseConfig::default()).unwrap_err();
        assert!(err.to_string().contains("40..60"), "{err}");
        let config = DatabaseConfig {
            trajectory_ticks: [20, 20, 60],
            ..DatabaseConfig::default()
        };
        let err = Database::build(&[DatabaseClip::new(&a, Wrap::Clamp)], &config).unwrap_err();
        assert!(err.to_string().contains("increasing"), "{err}");
        let short = walk(10, 1.0, 0.0, 0.0, 0.4);
        let err = Database::build(
            &[DatabaseClip::new(&short, Wrap::Clamp)],
            &DatabaseConfig::default(),
        )
        .unwrap_err();
        assert_eq!(err, MotionDbError::NothingSearchable);
        assert_eq!(
            Database::build(&[], &DatabaseConfig::default()).unwrap_err(),
            MotionDbError::NoClips
        );
    }
}
