//! Mirroring clips: left and right swapped, the motion reflected across the
//! character's sagittal plane, so that a left turn becomes a right turn.
//!
//! Joints are paired by name ([`pair_by_name`]: `Left`/`Right`, `l`/`r` and
//! `L`/`R` prefixes, `_L`/`_R`, `.L`/`.R` suffixes), or by a table; a joint
//! with no partner is a centre joint and pairs with itself.
//!
//! ## The maths
//!
//! Mirroring reflects the world by `M` (a reflection, `det M = −1`) and
//! swaps each joint `k` with its partner `k'`. A joint's world rotation
//! cannot simply be reflected: `M R` is not a rotation. Instead the mirror's
//! joint `k'` gets
//!
//! ```text
//!   R'(k') = M · R(k) · C(k)        C(k): how k's frame maps onto k''s, det −1
//!   L'(k') = C(p)⁻¹ · L(k) · C(k)   local rotations, p the parent of k
//!   t'(k') = C(p)⁻¹ · t(k)          local translations (offsets)
//!   root'  = M(root)                 through the plane, f64
//! ```
//!
//! Writing `C = −Q` with `Q` a rotation, every product is one of quaternions:
//! `L' = Q(p)⁻¹ L Q(k)`, and `M R C = Q_M R Q(k)` with `Q_M` the half turn
//! about the plane's normal. For a rig whose joint frames are all aligned to
//! the world in a symmetric rest pose (games105, CMU, Edinburgh: every BVH
//! joint's frame is the world's when its channels are zero), `C` is the same
//! reflection `x → −x` for every joint and this is the familiar
//! `(w, x, y, z) → (w, x, −y, −z)`.
//!
//! `C(k)` must carry the partner's bones onto `k`'s own:
//! `C(k) · t(c') = t(c)` for every child `c` of `k`. [`MirrorMap::new`] finds it
//! from a *reference pose* in which the character is symmetric (the rest
//! pose, or a frame of a clip for rigs whose rest pose is not symmetric, such
//! as the Bandai files, whose offsets lie along each bone's own X axis) and
//! then turns it, by the smallest rotation, so that the bones match exactly.
//! Bone directions of the mirror are therefore exact mirror images, whatever
//! the reference, and `C(k') = C(k)⁻¹`, so mirroring twice gives back the
//! clip. A pair whose bones differ in length, or a centre joint whose bones
//! are not symmetric, is a [`MirrorError::Mismatch`].
//!
//! The plane goes through the hips at the clip's first frame, upright, with
//! its normal along the hips' own axis across the body there
//! ([`sagittal_plane`]): the character's sagittal plane at the start. A
//! mirrored clip therefore starts where its source starts, facing the same
//! way. Where the plane lies changes only where the mirror is on the floor,
//! not its motion, which is what a controller plays.

use crate::clip::Clip;
use crate::fk::{ModelPose, clip_frame_to_model};
use crate::skeleton::Skeleton;
use glam::{DVec3, Quat, Vec3};
use std::sync::Arc;

/// Why a clip could not be mirrored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MirrorError {
    /// A joint named in a pair table is not in the skeleton.
    #[error("no joint named {name:?} to pair{}", suggestion_text(.suggestion))]
    UnknownJoint {
        /// The name as written.
        name: String,
        /// The closest joint name, if one is close.
        suggestion: Option<String>,
    },
    /// A joint is named in two pairs.
    #[error("joint {0:?} is in more than one mirror pair")]
    PairedTwice(String),
    /// No left/right pair was found, so the mirror would be a plain
    /// reflection of a body that cannot be reflected.
    #[error(
        "no left/right joint pairs found by name (Left…/Right…, l…/r…, …_L/…_R); give a pair table"
    )]
    NoPairs,
    /// The root is paired with another joint.
    #[error("the root joint {0:?} must be a centre joint, not one of a pair")]
    RootPaired(String),
    /// A pair whose parents are not partners (or the same centre joint).
    #[error(
        "mirror pair {joint}/{partner} does not match: their parents {parent} and {partner_parent} are not a mirror pair"
    )]
    Hierarchy {
        /// One joint.
        joint: String,
        /// Its partner.
        partner: String,
        /// The joint's parent.
        parent: String,
        /// The partner's parent.
        partner_parent: String,
    },
    /// Every mirror pair sits in the same place in the reference pose.
    #[error(
        "every mirror pair sits in one place in the reference pose, which so has no plane of symmetry"
    )]
    NoPlane,
    /// Bones that are not mirror images of each other.
    #[error("{}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("; "))]
    Mismatch(Vec<Mismatch>),
}

/// A pair of joints whose bones are not mirror images of each other.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("mirror pair {joint}/{partner} does not match: {detail}")]
pub struct Mismatch {
    /// One joint (or end site) of the pair.
    pub joint: String,
    /// Its partner.
    pub partner: String,
    /// How they differ.
    pub detail: String,
}

fn suggestion_text(s: &Option<String>) -> String {
    s.as_ref()
        .map_or_else(String::new, |s| format!(" (did you mean {s:?}?)"))
}

/// How far apart two bones that should be mirror images may be, as a
/// fraction of the longer one (plus [`ABSOLUTE_TOLERANCE`] of the skeleton's
/// size): 10%. Captured skeletons are measured side by side (the CMU subject
/// 131's right forearm is 5% longer than the left, its right collar bone
/// 7% shorter), so a tighter bound refuses real data; a wrong pair (an arm
/// with a leg, a thigh with a shin, a bone with its neighbour's) is off by
/// far more. Where bones differ, the mirror keeps each bone's own length, so
/// its joints are the reflection to within that difference.
pub const RELATIVE_TOLERANCE: f32 = 0.1;

/// The part of the tolerance that does not scale with the bone, as a
/// fraction of the skeleton's size: 0.5%, 8 mm on a 1.7 m body, so that
/// short bones compare too (the Edinburgh rig's index fingers are 4.0 and
/// 3.5 cm long).
pub const ABSOLUTE_TOLERANCE: f32 = 0.005;

/// The largest angle, in degrees, between a bone and its partner's
/// reflected in the rest pose for the rest pose to count as symmetric
/// ([`reference_for`]): captured rigs are a few degrees off (CMU's
/// shoulders by 4°), while a rig whose rest pose is folded is off by right
/// angles.
pub const REST_ANGLE_TOLERANCE: f32 = 20.0;

/// The partner of every joint: itself for a centre joint.
pub type Partners = Vec<usize>;

/// The names a joint's partner may have, most specific first: `Left` ↔
/// `Right` (also `left`, `LEFT`), an `l`/`r` or `L`/`R` prefix before a
/// capital, a digit or a separator (`lHip`, `LHipJoint`, `L_arm`), the
/// lower-case prefix before lower case (`lhand`), and `_L`/`_R`, `.L`/`.R`,
/// `-L`/`-R` suffixes in either case.
#[must_use]
pub fn partner_names(name: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (a, b) in [("Left", "Right"), ("left", "right"), ("LEFT", "RIGHT")] {
        for (from, to) in [(a, b), (b, a)] {
            if name.contains(from) {
                out.push(name.replacen(from, to, 1));
            }
        }
    }
    let mut chars = name.chars();
    if let (Some(first), Some(second)) = (chars.next(), chars.next()) {
        let swapped = match first {
            'l' => Some('r'),
            'r' => Some('l'),
            'L' => Some('R'),
            'R' => Some('L'),
            _ => None,
        };
        let boundary = second.is_ascii_uppercase()
            || second.is_ascii_digit()
            || matches!(second, '_' | '.' | '-' | ' ');
        let lower_prefix = first.is_ascii_lowercase() && second.is_ascii_lowercase();
        if let Some(s) = swapped
            && (boundary || lower_prefix)
        {
            out.push(format!("{s}{}", &name[1..]));
        }
    }
    for sep in ['_', '.', '-', ' '] {
        for (a, b) in [('L', 'R'), ('l', 'r')] {
            for (from, to) in [(a, b), (b, a)] {
                if let Some(stem) = name.strip_suffix(&format!("{sep}{from}")) {
                    out.push(format!("{stem}{sep}{to}"));
                }
            }
        }
    }
    out
}

/// Pairs joints by name ([`partner_names`]): a joint and the first of its
/// candidate partner names that is a joint, where that joint names it back.
/// Joints without one pair with themselves.
#[must_use]
pub fn pair_by_name(skeleton: &Skeleton) -> Partners {
    let candidate = |j: usize| {
        partner_names(skeleton.names[j].trim())
            .iter()
            .find_map(|n| skeleton.find(n))
            .filter(|&k| k != j)
    };
    (0..skeleton.len())
        .map(|j| match candidate(j) {
            Some(k) if candidate(k) == Some(j) => k,
            _ => j,
        })
        .collect()
}

/// Pairs joints by name, then applies a table of explicit pairs, which
/// overrides what the names say about either joint.
///
/// # Errors
/// A name in the table that is not a joint, or a joint in two table pairs.
pub fn pairs(skeleton: &Skeleton, table: &[(String, String)]) -> Result<Partners, MirrorError> {
    let mut partners = pair_by_name(skeleton);
    let find = |name: &str| {
        skeleton
            .find(name)
            .ok_or_else(|| MirrorError::UnknownJoint {
                name: name.to_owned(),
                suggestion: closest(name, skeleton),
            })
    };
    let mut seen = Vec::new();
    for (a, b) in table {
        let (a, b) = (find(a)?, find(b)?);
        for j in [a, b] {
            if seen.contains(&j) && a != b {
                return Err(MirrorError::PairedTwice(skeleton.names[j].clone()));
            }
            seen.push(j);
            // Whatever the names paired it with is now a centre joint,
            // unless the table pairs that one too.
            let old = partners[j];
            if old != j && !seen.contains(&old) {
                partners[old] = old;
            }
        }
        partners[a] = b;
        partners[b] = a;
    }
    Ok(partners)
}

/// The joint name closest to `name`, for did-you-mean.
#[must_use]
pub fn closest(name: &str, skeleton: &Skeleton) -> Option<String> {
    skeleton
        .names
        .iter()
        .map(|n| (strsim::jaro_winkler(name, n), n))
        .filter(|(s, _)| *s > 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, n)| n.clone())
}

/// What mirroring a skeleton's clips needs: each joint's partner and the
/// frame correspondence `Q(k)` (see the module docs), found once per
/// skeleton and reference pose.
#[derive(Debug, Clone, PartialEq)]
pub struct MirrorMap {
    partners: Partners,
    /// `Q(k) = −C(k)`, a rotation.
    frames: Vec<Quat>,
    /// `±1`: keeps `L'' = L` exact in sign where a side joint hangs from a
    /// centre joint (`Q Q = −1` for a centre joint's half turn).
    signs: Vec<f32>,
}

/// A reference pose in which the character is symmetric: each joint's world
/// rotation and world position.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// World rotation per joint.
    pub rotations: Vec<Quat>,
    /// Position per joint (any origin).
    pub positions: Vec<Vec3>,
    /// Whether this is the rest pose, whose plane of symmetry is taken to
    /// be the nearest plane of the axes: rest poses are built square to the
    /// axes, and a bone a few centimetres off should be reported, not tilt
    /// the plane.
    pub rest: bool,
}

impl Reference {
    /// The rest pose: every local rotation zero, every frame the world's.
    #[must_use]
    pub fn rest(skeleton: &Skeleton) -> Reference {
        let rest = crate::fk::rest_pose(skeleton);
        Reference {
            rotations: rest.rotations,
            positions: rest.positions,
            rest: true,
        }
    }

    /// A frame of a clip.
    #[must_use]
    pub fn frame(clip: &Clip, frame: usize) -> Reference {
        let mut pose = ModelPose::new(clip.joint_count());
        clip_frame_to_model(clip, frame, &mut pose);
        Reference {
            rotations: pose.rotations,
            positions: pose.positions,
            rest: false,
        }
    }
}

impl MirrorMap {
    /// The mirror map of a skeleton for `partners`, with joint frames matched
    /// in `reference` (see the module docs).
    ///
    /// # Errors
    /// The root in a pair, a pair whose parents are not partners, no pair
    /// at all, or bones that are not mirror images within the tolerances.
    pub fn new(
        skeleton: &Skeleton,
        partners: Partners,
        reference: &Reference,
    ) -> Result<MirrorMap, MirrorError> {
        check_hierarchy(skeleton, &partners)?;
        let normal = reference_normal(&partners, reference)?;
        let children = Children::of(skeleton, &partners);
        let mut frames = vec![Quat::IDENTITY; skeleton.len()];
        for j in 0..skeleton.len() {
            let k = partners[j];
            if k < j {
                frames[j] = frames[k].conjugate();
                continue;
            }
            let g = (reference.rotations[j], reference.rotations[k]);
            frames[j] = if k == j {
                centre_frame(g.0.conjugate() * normal, &children.of[j])
            } else {
                side_frame(g.0.conjugate() * half_turn(normal) * g.1, &children.of[j])
            };
        }
        let signs = (0..skeleton.len())
            .map(|k| {
                let centre_parent = skeleton.parents[k].is_some_and(|p| partners[p] == p);
                if centre_parent && partners[k] < k {
                    -1.0
                } else {
                    1.0
                }
            })
            .collect();
        let map = MirrorMap {
            partners,
            frames,
            signs,
        };
        map.check_bones(skeleton, &children)?;
        Ok(map)
    }

    /// The map for a skeleton paired by name and `table`, with frames taken
    /// from the rest pose if it is symmetric, else from the clip's first
    /// frame ([`reference_for`]).
    ///
    /// # Errors
    /// As [`pairs`] and [`MirrorMap::new`].
    pub fn for_clip(clip: &Clip, table: &[(String, String)]) -> Result<MirrorMap, MirrorError> {
        let partners = pairs(clip.skeleton(), table)?;
        let reference = reference_for(clip, &partners)?;
        MirrorMap::new(clip.skeleton(), partners, &reference)
    }

    /// Each joint's partner (itself for a centre joint).
    #[must_use]
    pub fn partners(&self) -> &[usize] {
        &self.partners
    }

    /// The left/right pairs, each once, lower index first.
    pub fn pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.partners
            .iter()
            .enumerate()
            .filter(|(j, k)| j < k)
            .map(|(j, &k)| (j, k))
    }

    /// `L'(k') = ±Q(p)⁻¹ · L(k) · Q(k)`: joint `k`'s local rotation as its
    /// partner's in the mirror; the root's parent frame is the world's,
    /// reflected through the plane with normal `plane_normal`.
    fn local_rotation(&self, skeleton: &Skeleton, k: usize, q: Quat, plane_normal: Vec3) -> Quat {
        let parent = match skeleton.parents[k] {
            Some(p) => self.frames[p].conjugate(),
            None => half_turn(plane_normal),
        };
        parent * q * self.frames[k] * self.signs[k]
    }

    /// `t'(k') = C(p)⁻¹ · t(k)`: joint `k`'s local translation as its
    /// partner's in the mirror.
    fn local_translation(&self, skeleton: &Skeleton, k: usize, t: Vec3) -> Vec3 {
        match skeleton.parents[k] {
            Some(p) => -(self.frames[p].conjugate() * t),
            None => t,
        }
    }

    /// Every bone of the mirror must be its partner's bone: checks the
    /// offsets (and end sites) against what the frames make of them.
    fn check_bones(&self, skeleton: &Skeleton, children: &Children) -> Result<(), MirrorError> {
        let size = skeleton_size(skeleton);
        let mut problems = Vec::new();
        for (j, bones) in children.of.iter().enumerate() {
            let k = self.partners[j];
            if k < j {
                continue;
            }
            for bone in bones.iter().filter(|b| b.name <= b.partner_name || j != k) {
                let made = -(self.frames[j] * bone.partner_offset);
                let off = made.distance(bone.offset);
                let longer = bone.offset.length().max(bone.partner_offset.length());
                if off > RELATIVE_TOLERANCE * longer + ABSOLUTE_TOLERANCE * size {
                    problems.push(Mismatch {
                        joint: bone.name.clone(),
                        partner: bone.partner_name.clone(),
                        detail: format!(
                            "their offsets ({}) from {} and ({}) from {} are not mirror images ({off:.4} apart once mirrored)",
                            show(bone.offset),
                            skeleton.names[j],
                            show(bone.partner_offset),
                            skeleton.names[k],
                        ),
                    });
                }
            }
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(MirrorError::Mismatch(problems))
        }
    }
}

fn show(v: Vec3) -> String {
    format!("{:.4} {:.4} {:.4}", v.x, v.y, v.z)
}

/// The half turn about a unit axis, `(0, n)`: minus the reflection across
/// the plane with normal `n`.
fn half_turn(n: Vec3) -> Quat {
    Quat::from_xyzw(n.x, n.y, n.z, 0.0)
}

/// A centre joint's frame: the half turn about its own plane normal. That
/// is the normal its pairs of side bones say (the line between each pair's
/// ends), or, without them, the reference's kept square to its centre bones;
/// whichever of that and the reference's own fits the bones better.
fn centre_frame(reference_normal: Vec3, bones: &[Bone]) -> Quat {
    let mut across = Vec3::ZERO;
    for b in bones.iter().filter(|b| !b.centre) {
        let d = b.offset - b.partner_offset;
        across += if d.dot(across) < 0.0 { -d } else { d };
    }
    let fitted = if across.length() > 1e-6 {
        across
    } else {
        bones
            .iter()
            .filter(|b| b.centre && b.offset.length() > 1e-6)
            .max_by(|a, b| a.offset.length().total_cmp(&b.offset.length()))
            .map_or(reference_normal, |b| {
                let along = b.offset.normalize();
                reference_normal - along * reference_normal.dot(along)
            })
    };
    let misfit = |q: Quat| {
        bones
            .iter()
            .map(|b| (-(q * b.partner_offset)).distance(b.offset))
            .fold(0.0f32, f32::max)
    };
    let reference = half_turn(reference_normal.normalize());
    if fitted.length() < 1e-3 {
        return reference;
    }
    let fitted = fitted.normalize();
    let fitted = half_turn(if fitted.dot(reference_normal) < 0.0 {
        -fitted
    } else {
        fitted
    });
    if misfit(fitted) <= misfit(reference) {
        fitted
    } else {
        reference
    }
}

/// A side joint's frame: the reference's, turned by the smallest rotation
/// that carries its partner's longest bone onto its own (`Q t(c') = −t(c)`).
fn side_frame(reference: Quat, bones: &[Bone]) -> Quat {
    let Some(bone) = bones
        .iter()
        .max_by(|a, b| a.offset.length().total_cmp(&b.offset.length()))
        .filter(|b| b.offset.length() > 1e-6 && b.partner_offset.length() > 1e-6)
    else {
        return reference;
    };
    let from = (reference * bone.partner_offset).normalize();
    let to = (-bone.offset).normalize();
    (Quat::from_rotation_arc(from, to) * reference).normalize()
}

/// One bone below a joint and the same bone below its partner.
#[derive(Debug, Clone)]
struct Bone {
    name: String,
    offset: Vec3,
    partner_name: String,
    partner_offset: Vec3,
    /// Whether the bone's child is a centre joint.
    centre: bool,
}

/// Every joint's bones (child joints and end sites) beside its partner's.
struct Children {
    of: Vec<Vec<Bone>>,
}

impl Children {
    fn of(skeleton: &Skeleton, partners: &[usize]) -> Children {
        let of = (0..skeleton.len())
            .map(|j| {
                let k = partners[j];
                let joints = skeleton.children(j).map(|c| Bone {
                    name: skeleton.names[c].clone(),
                    offset: skeleton.offsets[c],
                    partner_name: skeleton.names[partners[c]].clone(),
                    partner_offset: skeleton.offsets[partners[c]],
                    centre: partners[c] == c,
                });
                let ends =
                    |joint: usize| skeleton.end_sites.iter().filter(move |e| e.parent == joint);
                let sites = ends(j).zip(ends(k)).map(|(a, b)| Bone {
                    name: format!("{}'s end site", skeleton.names[j]),
                    offset: a.offset,
                    partner_name: format!("{}'s end site", skeleton.names[k]),
                    partner_offset: b.offset,
                    centre: j == k,
                });
                joints.chain(sites).collect()
            })
            .collect();
        Children { of }
    }
}

/// The root must be a centre joint, each pair's parents partners, and at
/// least one pair must exist.
fn check_hierarchy(skeleton: &Skeleton, partners: &[usize]) -> Result<(), MirrorError> {
    if partners[0] != 0 {
        return Err(MirrorError::RootPaired(skeleton.names[0].clone()));
    }
    if partners.iter().enumerate().all(|(j, &k)| j == k) {
        return Err(MirrorError::NoPairs);
    }
    let name = |p: Option<usize>| p.map_or("(none)".to_owned(), |p| skeleton.names[p].clone());
    for (j, &k) in partners.iter().enumerate() {
        let (p, q) = (skeleton.parents[j], skeleton.parents[k]);
        if p.map(|p| partners[p]) != q {
            return Err(MirrorError::Hierarchy {
                joint: skeleton.names[j].clone(),
                partner: skeleton.names[k].clone(),
                parent: name(p),
                partner_parent: name(q),
            });
        }
    }
    Ok(())
}

/// The normal of the reference pose's plane of symmetry: the mean of the
/// lines from each joint to its partner, snapped to the nearest axis for
/// the rest pose and to one within 1° for others.
fn reference_normal(partners: &[usize], reference: &Reference) -> Result<Vec3, MirrorError> {
    let mut across = Vec3::ZERO;
    for (j, &k) in partners.iter().enumerate().filter(|(j, k)| j < *k) {
        let d = reference.positions[j] - reference.positions[k];
        across += if d.dot(across) < 0.0 { -d } else { d };
    }
    if across.length() < 1e-9 {
        return Err(MirrorError::NoPlane);
    }
    let n = across.normalize();
    // Every direction is within 54.7° of an axis.
    let snap: f32 = if reference.rest { 55.0 } else { 1.0 };
    let snapped = [Vec3::X, Vec3::Y, Vec3::Z]
        .into_iter()
        .map(|a| if n.dot(a) < 0.0 { -a } else { a })
        .find(|a| n.dot(*a) > snap.to_radians().cos());
    Ok(snapped.unwrap_or(n))
}

/// The reference pose for mirroring a clip: the rest pose if the rest pose
/// is symmetric as it stands (every bone within [`REST_ANGLE_TOLERANCE`] of
/// the reflection of its partner's, as in the games105, CMU and Edinburgh
/// files), else the clip's first frame (as for the Bandai rig, whose rest
/// pose lies folded).
///
/// # Errors
/// As [`MirrorMap::new`], for the hierarchy.
pub fn reference_for(clip: &Clip, partners: &[usize]) -> Result<Reference, MirrorError> {
    let skeleton = clip.skeleton();
    check_hierarchy(skeleton, partners)?;
    let rest = Reference::rest(skeleton);
    let normal = reference_normal(partners, &rest)?;
    let children = Children::of(skeleton, partners);
    let symmetric = children.of.iter().flatten().all(|b| {
        let reflected = b.partner_offset - 2.0 * b.partner_offset.dot(normal) * normal;
        let short = b.offset.length().min(reflected.length()) < 1e-6;
        short || reflected.angle_between(b.offset) <= REST_ANGLE_TOLERANCE.to_radians()
    });
    Ok(if symmetric {
        rest
    } else {
        Reference::frame(clip, 0)
    })
}

/// The size of a skeleton, for tolerances: the largest extent of its rest
/// pose, at least 1e-6.
fn skeleton_size(skeleton: &Skeleton) -> f32 {
    let rest = crate::fk::rest_pose(skeleton);
    let (lo, hi) = rest.positions.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    (hi - lo).max_element().max(1e-6)
}

/// The plane a clip is mirrored through: a point on it and its unit normal,
/// in world space. Upright through the hips at the first frame, its normal
/// the hips' own axis across the body there (the normal of their plane of
/// symmetry, levelled), so that the mirror's plane is the same one and
/// mirroring twice is exact even on a rig whose two sides differ in length.
#[must_use]
pub fn sagittal_plane(clip: &Clip, map: &MirrorMap) -> (DVec3, Vec3) {
    let mut pose = ModelPose::new(clip.joint_count());
    clip_frame_to_model(clip, 0, &mut pose);
    let hips = clip.hips();
    let hips = if map.partners[hips] == hips { hips } else { 0 };
    let axis = map.frames[hips].xyz();
    let mut across = pose.rotations[hips] * axis;
    across.y = 0.0;
    let normal = if across.length() > 1e-6 {
        across.normalize()
    } else {
        Vec3::X
    };
    let at = pose.world_position(hips);
    (DVec3::new(at.x, 0.0, at.z), normal)
}

/// The mirror image of a clip: left and right swapped, reflected through
/// the character's sagittal plane at the first frame ([`sagittal_plane`]).
/// Mirroring the result again with the same map gives back the clip.
#[must_use]
pub fn mirror_clip(clip: &Clip, map: &MirrorMap) -> Clip {
    let (point, normal) = sagittal_plane(clip, map);
    mirror_through(clip, map, point, normal)
}

/// [`mirror_clip`] through a given plane: a point on it and its unit
/// normal, in world space.
#[must_use]
pub fn mirror_through(clip: &Clip, map: &MirrorMap, point: DVec3, normal: Vec3) -> Clip {
    let skeleton = clip.skeleton();
    let n = clip.joint_count();
    let frames = clip.frame_count();
    let normal64 = normal.as_dvec3();
    let roots = clip
        .root_positions()
        .iter()
        .map(|&p| p - 2.0 * (p - point).dot(normal64) * normal64)
        .collect();
    let mut rotations = vec![Quat::IDENTITY; frames * n];
    let mut translations = clip.translations(0).map(|_| vec![Vec3::ZERO; frames * n]);
    for f in 0..frames {
        let from = clip.rotations(f);
        let to = &mut rotations[f * n..(f + 1) * n];
        for k in 0..n {
            to[map.partners[k]] = map.local_rotation(skeleton, k, from[k], normal);
        }
        if let (Some(out), Some(from)) = (&mut translations, clip.translations(f)) {
            let to = &mut out[f * n..(f + 1) * n];
            for k in 1..n {
                to[map.partners[k]] = map.local_translation(skeleton, k, from[k]);
            }
        }
    }
    Clip::new(
        Arc::clone(skeleton),
        clip.frame_time(),
        roots,
        rotations,
        translations,
    )
    .expect("mirroring keeps every array's shape")
}

/// Mirrors a clip with joints paired by name and `table`
/// ([`MirrorMap::for_clip`]).
///
/// # Errors
/// As [`MirrorMap::for_clip`].
pub fn mirror(clip: &Clip, table: &[(String, String)]) -> Result<Clip, MirrorError> {
    let map = MirrorMap::for_clip(clip, table)?;
    Ok(mirror_clip(clip, &map))
}

#[cfg(test)]
mod tests;
