//! Forward kinematics: local joint transforms to model and world space.
//!
//! Model space here is *root-relative*: positions are measured from the root
//! joint's world position, in f32, and orientations are world orientations.
//! Adding the f64 root position gives world space. Splitting it this way keeps
//! joint positions exact relative to the body however far the character has
//! walked, and keeps the per-joint loop in f32.

use crate::clip::Clip;
use crate::pose::Pose;
use crate::skeleton::Skeleton;
use glam::{DVec3, Mat4, Quat, Vec3, Vec4};

/// A posed skeleton: every joint's world orientation and root-relative
/// position, plus the root's world position.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelPose {
    /// The root joint's world position.
    pub root: DVec3,
    /// World orientation of each joint.
    pub rotations: Vec<Quat>,
    /// Position of each joint relative to `root`.
    pub positions: Vec<Vec3>,
}

impl ModelPose {
    /// An empty model pose for `joints` joints, to be filled by [`local_to_model`].
    #[must_use]
    pub fn new(joints: usize) -> ModelPose {
        ModelPose {
            root: DVec3::ZERO,
            rotations: vec![Quat::IDENTITY; joints],
            positions: vec![Vec3::ZERO; joints],
        }
    }

    /// A joint's world position, in f64.
    #[must_use]
    pub fn world_position(&self, joint: usize) -> DVec3 {
        self.root + self.positions[joint].as_dvec3()
    }

    /// The root-relative positions of the end sites of a skeleton.
    pub fn end_site_positions<'a>(
        &'a self,
        skeleton: &'a Skeleton,
    ) -> impl Iterator<Item = Vec3> + 'a {
        skeleton
            .end_sites
            .iter()
            .map(|e| self.positions[e.parent] + self.rotations[e.parent] * e.offset)
    }
}

/// Computes every joint's world orientation and root-relative position from a
/// local pose, writing into caller-owned buffers. Allocation-free.
///
/// # Panics
/// If the buffers' lengths differ from the skeleton's joint count.
pub fn local_to_model(skeleton: &Skeleton, pose: &Pose, out: &mut ModelPose) {
    out.root = pose.root;
    model_from_slices(
        &skeleton.parents,
        &pose.rotations,
        &pose.translations,
        &mut out.rotations,
        &mut out.positions,
    );
}

/// The core loop: parents come before children, so one pass in index order
/// suffices. `translations[0]` is ignored (the root sits at the origin of
/// model space).
fn model_from_slices(
    parents: &[Option<usize>],
    local_rotations: &[Quat],
    local_translations: &[Vec3],
    rotations: &mut [Quat],
    positions: &mut [Vec3],
) {
    let n = parents.len();
    assert!(
        local_rotations.len() == n
            && local_translations.len() == n
            && rotations.len() == n
            && positions.len() == n,
        "FK buffers must hold one entry per joint"
    );
    rotations[0] = local_rotations[0];
    positions[0] = Vec3::ZERO;
    // The previous joint's result stays in registers: most joints are the
    // child of the one before, and reading it back from memory would put a
    // store-to-load round trip on the chain of dependent products.
    let (mut rotation, mut position) = (rotations[0], Vec3::ZERO);
    for j in 1..n {
        let p = parents[j].unwrap_or(0);
        let (parent_rotation, parent_position) = if p + 1 == j {
            (rotation, position)
        } else {
            (rotations[p], positions[p])
        };
        position = parent_position + parent_rotation * local_translations[j];
        rotation = parent_rotation * local_rotations[j];
        positions[j] = position;
        rotations[j] = rotation;
    }
}

/// Forward kinematics for one frame of a clip, into a caller's buffer.
pub fn clip_frame_to_model(clip: &Clip, frame: usize, out: &mut ModelPose) {
    let skeleton = clip.skeleton();
    out.root = clip.root_position(frame);
    let translations = clip.translations(frame).unwrap_or(&skeleton.offsets);
    model_from_slices(
        &skeleton.parents,
        clip.rotations(frame),
        translations,
        &mut out.rotations,
        &mut out.positions,
    );
}

/// Every world joint position of a clip in f64, frame-major.
#[must_use]
pub fn clip_world_positions(clip: &Clip) -> Vec<DVec3> {
    let n = clip.joint_count();
    clip_positions(clip)
        .chunks_exact(n)
        .enumerate()
        .flat_map(|(f, frame)| {
            let root = clip.root_position(f);
            frame.iter().map(move |p| root + p.as_dvec3())
        })
        .collect()
}

/// Root-relative joint positions for every frame of a clip, frame-major
/// (`frames × joints`). The world position of joint `j` at frame `f` is
/// `clip.root_position(f) + positions[f * joints + j]`.
///
/// Frames are independent, so they are evaluated four at a time with one
/// frame per SIMD lane (structure of arrays): the quaternion products need no
/// shuffles that way, which is what limits the one-pose loop. The last
/// `frames % 4` frames take the one-pose path; both give the same values to
/// within f32 rounding.
#[must_use]
pub fn clip_positions(clip: &Clip) -> Vec<Vec3> {
    let n = clip.joint_count();
    let frames = clip.frame_count();
    let mut positions = vec![Vec3::ZERO; frames * n];
    let batched = frames - frames % LANES;
    let mut batch = LaneBuffers::new(clip);
    for (k, out) in positions[..batched * n]
        .chunks_exact_mut(LANES * n)
        .enumerate()
    {
        batch.run(clip, k * LANES, out);
    }
    let mut rotations = vec![Quat::IDENTITY; n];
    let skeleton = clip.skeleton();
    for frame in batched..frames {
        let translations = clip.translations(frame).unwrap_or(&skeleton.offsets);
        model_from_slices(
            &skeleton.parents,
            clip.rotations(frame),
            translations,
            &mut rotations,
            &mut positions[frame * n..(frame + 1) * n],
        );
    }
    positions
}

/// Frames evaluated together by [`clip_positions`].
const LANES: usize = 4;

/// Four quaternions, one per lane: `x` holds the four x components, and so on.
#[derive(Clone, Copy)]
struct QuatLanes {
    x: Vec4,
    y: Vec4,
    z: Vec4,
    w: Vec4,
}

/// Four vectors, one per lane.
#[derive(Clone, Copy)]
struct Vec3Lanes {
    x: Vec4,
    y: Vec4,
    z: Vec4,
}

impl QuatLanes {
    const IDENTITY: QuatLanes = QuatLanes {
        x: Vec4::ZERO,
        y: Vec4::ZERO,
        z: Vec4::ZERO,
        w: Vec4::ONE,
    };

    fn from_quats(q: [Quat; LANES]) -> QuatLanes {
        let m = Mat4::from_cols(q[0].into(), q[1].into(), q[2].into(), q[3].into()).transpose();
        QuatLanes {
            x: m.x_axis,
            y: m.y_axis,
            z: m.z_axis,
            w: m.w_axis,
        }
    }

    /// The Hamilton product `a · b` in every lane.
    fn mul(a: QuatLanes, b: QuatLanes) -> QuatLanes {
        QuatLanes {
            x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
            w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
        }
    }

    /// `q v q⁻¹` in every lane, as `v + w t + q × t` with `t = 2 q × v`.
    fn rotate(q: QuatLanes, v: Vec3Lanes) -> Vec3Lanes {
        let two = Vec4::splat(2.0);
        let tx = two * (q.y * v.z - q.z * v.y);
        let ty = two * (q.z * v.x - q.x * v.z);
        let tz = two * (q.x * v.y - q.y * v.x);
        Vec3Lanes {
            x: v.x + q.w * tx + (q.y * tz - q.z * ty),
            y: v.y + q.w * ty + (q.z * tx - q.x * tz),
            z: v.z + q.w * tz + (q.x * ty - q.y * tx),
        }
    }
}

impl Vec3Lanes {
    const ZERO: Vec3Lanes = Vec3Lanes {
        x: Vec4::ZERO,
        y: Vec4::ZERO,
        z: Vec4::ZERO,
    };

    fn splat(v: Vec3) -> Vec3Lanes {
        Vec3Lanes {
            x: Vec4::splat(v.x),
            y: Vec4::splat(v.y),
            z: Vec4::splat(v.z),
        }
    }

    fn from_vecs(v: [Vec3; LANES]) -> Vec3Lanes {
        Vec3Lanes {
            x: Vec4::new(v[0].x, v[1].x, v[2].x, v[3].x),
            y: Vec4::new(v[0].y, v[1].y, v[2].y, v[3].y),
            z: Vec4::new(v[0].z, v[1].z, v[2].z, v[3].z),
        }
    }

    fn add(a: Vec3Lanes, b: Vec3Lanes) -> Vec3Lanes {
        Vec3Lanes {
            x: a.x + b.x,
            y: a.y + b.y,
            z: a.z + b.z,
        }
    }

    fn lane(&self, k: usize) -> Vec3 {
        Vec3::new(self.x[k], self.y[k], self.z[k])
    }
}

/// Per-joint scratch for [`clip_positions`], allocated once per clip.
struct LaneBuffers {
    rotations: Vec<QuatLanes>,
    positions: Vec<Vec3Lanes>,
    offsets: Vec<Vec3Lanes>,
}

impl LaneBuffers {
    fn new(clip: &Clip) -> LaneBuffers {
        let n = clip.joint_count();
        LaneBuffers {
            rotations: vec![QuatLanes::IDENTITY; n],
            positions: vec![Vec3Lanes::ZERO; n],
            offsets: clip
                .skeleton()
                .offsets
                .iter()
                .map(|&o| Vec3Lanes::splat(o))
                .collect(),
        }
    }

    /// Evaluates frames `first .. first + LANES` into `out` (frame-major).
    fn run(&mut self, clip: &Clip, first: usize, out: &mut [Vec3]) {
        let n = clip.joint_count();
        let parents = &clip.skeleton().parents;
        let rotations: [&[Quat]; LANES] = std::array::from_fn(|k| clip.rotations(first + k));
        let animated: Option<[&[Vec3]; LANES]> = clip
            .translations(first)
            .map(|_| std::array::from_fn(|k| clip.translations(first + k).unwrap_or_default()));
        self.rotations[0] = QuatLanes::from_quats(rotations.map(|r| r[0]));
        self.positions[0] = Vec3Lanes::ZERO;
        for j in 1..n {
            let p = parents[j].unwrap_or(0);
            let local = QuatLanes::from_quats(rotations.map(|r| r[j]));
            let translation = match &animated {
                Some(t) => Vec3Lanes::from_vecs(t.map(|t| t[j])),
                None => self.offsets[j],
            };
            let parent = self.rotations[p];
            self.positions[j] =
                Vec3Lanes::add(self.positions[p], QuatLanes::rotate(parent, translation));
            self.rotations[j] = QuatLanes::mul(parent, local);
        }
        for (k, frame) in out.chunks_exact_mut(n).enumerate() {
            for (dst, src) in frame.iter_mut().zip(&self.positions) {
                *dst = src.lane(k);
            }
        }
    }
}

/// The rest pose (T-pose) from the offsets alone: identity rotations, the
/// root at its own offset.
#[must_use]
pub fn rest_pose(skeleton: &Skeleton) -> ModelPose {
    let mut pose = Pose::identity(skeleton.len());
    pose.translations.copy_from_slice(&skeleton.offsets);
    pose.root = skeleton.offsets[0].as_dvec3();
    let mut out = ModelPose::new(skeleton.len());
    local_to_model(skeleton, &pose, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::{ChannelLayout, EndSite};
    use std::sync::Arc;

    fn chain() -> Skeleton {
        Skeleton {
            names: vec!["Hips".into(), "Spine".into(), "Head".into()],
            parents: vec![None, Some(0), Some(1)],
            offsets: vec![
                Vec3::ZERO,
                Vec3::new(0.0, 0.5, 0.0),
                Vec3::new(0.0, 0.4, 0.1),
            ],
            end_sites: vec![EndSite {
                parent: 2,
                offset: Vec3::new(0.0, 0.2, 0.0),
            }],
            channels: vec![ChannelLayout::default(); 3],
        }
    }

    #[test]
    fn twenty_km_from_the_origin_keeps_joint_positions_exact() {
        let skeleton = Arc::new(chain());
        let rotation = Quat::from_rotation_z(0.3) * Quat::from_rotation_x(-0.2);
        let roots = vec![
            DVec3::new(0.0, 0.9, 0.0),
            DVec3::new(20_000.0, 0.9, -13_000.0),
        ];
        let clip = Clip::new(skeleton, 1.0 / 60.0, roots, vec![rotation; 6], None).unwrap();
        let mut near = ModelPose::new(3);
        let mut far = ModelPose::new(3);
        clip_frame_to_model(&clip, 0, &mut near);
        clip_frame_to_model(&clip, 1, &mut far);
        assert_eq!(
            near.positions, far.positions,
            "root-relative positions are identical"
        );
        let head_far = far.world_position(2) - clip.root_position(1);
        assert!((head_far - near.positions[2].as_dvec3()).length() < 1e-9);
    }

    #[test]
    fn batched_clip_positions_match_the_one_pose_path() {
        let skeleton = Arc::new(chain());
        let frames = 11;
        let rotations: Vec<Quat> = (0..frames * 3)
            .map(|k| {
                Quat::from_euler(
                    glam::EulerRot::ZXY,
                    k as f32 * 0.1,
                    0.3 - k as f32 * 0.05,
                    0.2,
                )
            })
            .collect();
        let roots = vec![DVec3::ZERO; frames];
        for translations in [None, Some(vec![Vec3::new(0.1, 0.2, 0.3); frames * 3])] {
            let clip = Clip::new(
                skeleton.clone(),
                0.1,
                roots.clone(),
                rotations.clone(),
                translations,
            )
            .unwrap();
            let all = clip_positions(&clip);
            let mut one = ModelPose::new(3);
            for f in 0..frames {
                clip_frame_to_model(&clip, f, &mut one);
                for j in 0..3 {
                    assert!(
                        all[f * 3 + j].abs_diff_eq(one.positions[j], 1e-6),
                        "frame {f} joint {j}"
                    );
                }
            }
        }
    }

    #[test]
    fn rest_pose_stacks_offsets_and_places_end_sites() {
        let skeleton = chain();
        let rest = rest_pose(&skeleton);
        assert!(rest.positions[2].abs_diff_eq(Vec3::new(0.0, 0.9, 0.1), 1e-6));
        let tip: Vec<Vec3> = rest.end_site_positions(&skeleton).collect();
        assert!(tip[0].abs_diff_eq(Vec3::new(0.0, 1.1, 0.1), 1e-6));
    }

    #[test]
    fn child_positions_follow_parent_rotations() {
        let skeleton = chain();
        let mut pose = Pose::identity(3);
        pose.translations.copy_from_slice(&skeleton.offsets);
        pose.translations[0] = Vec3::ZERO;
        pose.rotations[1] = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
        let mut out = ModelPose::new(3);
        local_to_model(&skeleton, &pose, &mut out);
        // The spine turned 90° about Z, so the head's (0, 0.4, 0.1) offset points along −X.
        assert!(out.positions[2].abs_diff_eq(Vec3::new(-0.4, 0.5, 0.1), 1e-6));
        assert!(out.rotations[2].abs_diff_eq(pose.rotations[1], 1e-6));
    }
}
