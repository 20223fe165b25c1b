//! Animation layers over the base graph, called *overlays* in the code so
//! that they are not confused with the crossfade stack's
//! `Layer` (a clip playing under a placement, in the tick's layer module).
//! A states file writes them under `layers:`.
//!
//! An overlay is one clip, or a small state machine of clips whose
//! transitions are taken as soon as their condition holds (no search) and
//! cut or crossfade. Each tick, after the base graph's pose is blended and
//! settled, every overlay in the file's order plays one step and blends its
//! pose onto the result, joint by joint, at `w·mask[j]` (`w` its weight,
//! smoothed):
//!
//! ```text
//!   override:  q_j ← slerp(q_j, layer_j, w·mask_j)        t_j ← lerp(t_j, layer_j, w·mask_j)
//!   additive:  q_j ← q_j · slerp(1, Δ_j, w·mask_j)        t_j ← t_j + Δt_j · w·mask_j
//!              Δ_j = ref_j⁻¹ · clip_j,  Δt_j = clip_t_j − ref_t_j   (made at load, as ozz's
//!              additive builder: ref is the clip's first frame or a named clip's)
//! ```
//!
//! **Masks leave the root, the hips and the legs to the base.** Loading
//! refuses a mask that gives weight to any of them (the base joints,
//! [`base_joints`]), so root motion, the transition search, the seam
//! figures and foot locking see exactly the base graph's legs. Overlays
//! apply to the output only: the pose the blends, the inertializer and the
//! transitions work on ([`Controller::blended_pose`]) is the base pose, and
//! foot locking runs last on the layered pose.
//!
//! [`Controller::blended_pose`]: crate::machine::Controller::blended_pose

use crate::clip::Clip;
use crate::interp::{SlerpWeights, lerp};
use crate::machine::condition::Condition;
use crate::pose::Pose;
use crate::skeleton::Skeleton;
use glam::Quat;

/// How an overlay blends onto the pose under it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OverlayMode {
    /// Moves the masked joints towards the overlay's clip.
    Override,
    /// Adds the clip's difference from its reference pose.
    Additive,
}

impl OverlayMode {
    /// The mode as the states file writes it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            OverlayMode::Override => "Override",
            OverlayMode::Additive => "Additive",
        }
    }
}

/// Where an overlay's weight comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OverlayWeight {
    /// A parameter, by index, clamped to 0..1.
    Parameter(usize),
    /// A constant in 0..1.
    Constant(f32),
}

/// A bone mask: a weight in 0..1 per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Mask {
    /// Per joint of the skeleton, its weight.
    pub weights: Vec<f32>,
    /// The joints of weight above 0, ascending: the ones the tick visits.
    pub joints: Vec<usize>,
}

impl Mask {
    /// A mask from per-joint weights.
    #[must_use]
    pub fn new(weights: Vec<f32>) -> Mask {
        let joints = (0..weights.len()).filter(|&j| weights[j] > 0.0).collect();
        Mask { weights, joints }
    }
}

/// One state of an overlay.
#[derive(Debug, Clone, PartialEq)]
pub struct OverlayState {
    /// Its name (the overlay's own, for a one-clip overlay).
    pub name: String,
    /// The clip it plays (index into the definition's clips).
    pub clip: usize,
    /// Playback speed, frames per tick.
    pub speed: f32,
    /// In an additive overlay, the clip as differences from the reference
    /// pose: what the tick samples instead of the clip.
    pub additive: Option<Clip>,
}

/// A transition between two states of an overlay.
#[derive(Debug, Clone, PartialEq)]
pub struct OverlayTransition {
    /// The source state, or `None` for any state but the target.
    pub from: Option<usize>,
    /// The target state.
    pub to: usize,
    /// When it is taken.
    pub condition: Condition,
    /// Seconds of crossfade; 0 cuts.
    pub duration: f32,
}

/// One overlay, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Overlay {
    /// Its name.
    pub name: String,
    /// Its states; a one-clip overlay has one, named after it.
    pub states: Vec<OverlayState>,
    /// Its transitions, in the file's order (the first that holds is taken).
    pub transitions: Vec<OverlayTransition>,
    /// The state it starts in.
    pub initial: usize,
    /// Its weight's source.
    pub weight: OverlayWeight,
    /// The halflife, seconds, with which the shown weight follows it.
    pub smoothing: f32,
    /// The joints it moves and how much.
    pub mask: Mask,
    /// How it blends.
    pub mode: OverlayMode,
    /// An additive overlay's reference clip (its first frame), if it names
    /// one; else each clip's own first frame.
    pub reference: Option<usize>,
}

/// The joints an overlay's mask may not reach: the root, the hips, and each
/// leg (for each foot, the joints from the root down to it, and the whole
/// subtree of its leg: below the last joint above it with other children).
#[must_use]
pub fn base_joints(skeleton: &Skeleton, feet: &[usize]) -> Vec<bool> {
    let mut base = vec![false; skeleton.len()];
    base[0] = true;
    base[skeleton.hips()] = true;
    for &foot in feet {
        let mut leg = foot;
        let mut joint = Some(foot);
        while let Some(j) = joint {
            base[j] = true;
            let parent = skeleton.parents[j];
            if let Some(p) = parent
                && leg == j
                && skeleton.children(p).count() == 1
            {
                leg = p;
            }
            joint = parent;
        }
        for (j, is_base) in base.iter_mut().enumerate() {
            if is_below(skeleton, j, leg) {
                *is_base = true;
            }
        }
    }
    base
}

/// Whether `joint` is `top` or below it.
#[must_use]
pub fn is_below(skeleton: &Skeleton, joint: usize, top: usize) -> bool {
    let mut at = Some(joint);
    while let Some(j) = at {
        if j == top {
            return true;
        }
        at = skeleton.parents[j];
    }
    false
}

/// The clip as differences from `reference` (ozz's additive builder):
/// `Δ = ref⁻¹ · rot` per joint and `Δt = t − ref_t`; the root position is
/// zero (the root is never masked).
#[must_use]
pub fn additive_clip(clip: &Clip, reference: &Pose) -> Clip {
    let n = clip.joint_count();
    let frames = clip.frame_count();
    let mut rotations = Vec::with_capacity(frames * n);
    let mut translations = Vec::with_capacity(frames * n);
    for f in 0..frames {
        for (j, q) in clip.rotations(f).iter().enumerate() {
            let delta = (reference.rotations[j].conjugate() * *q).normalize();
            rotations.push(delta);
            translations.push(clip.local_translation(f, j) - reference.translations[j]);
        }
    }
    Clip::new(
        clip.skeleton().clone(),
        clip.frame_time(),
        vec![glam::DVec3::ZERO; frames],
        rotations,
        Some(translations),
    )
    .expect("the shape of the clip it came from")
}

/// Blends `layer` onto `pose` inside `mask` at weight `w` (0..1), by
/// `mode`. Joints outside the mask are not touched; at `w = 0` nothing is.
pub fn blend_onto(pose: &mut Pose, layer: &Pose, mask: &Mask, w: f32, mode: OverlayMode) {
    if w <= 0.0 {
        return;
    }
    // Most masks weigh most joints 1: their slerp weights are built once.
    let mut cached = (f32::NAN, SlerpWeights::new(0.0));
    for &j in &mask.joints {
        let t = w * mask.weights[j];
        if t != cached.0 {
            cached = (t, SlerpWeights::new(t));
        }
        let slerp = &cached.1;
        match mode {
            OverlayMode::Override => {
                pose.rotations[j] = slerp.apply(pose.rotations[j], layer.rotations[j]);
                pose.translations[j] = lerp(pose.translations[j], layer.translations[j], t);
            }
            OverlayMode::Additive => {
                // A product of unit quaternions: no renormalising needed,
                // and nothing accumulates (the pose is rebuilt every tick).
                let delta = if t == 1.0 {
                    layer.rotations[j]
                } else {
                    slerp.apply(Quat::IDENTITY, layer.rotations[j])
                };
                pose.rotations[j] *= delta;
                pose.translations[j] += layer.translations[j] * t;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::walk;

    #[test]
    fn an_additive_clip_is_its_difference_from_the_reference() {
        let clip = walk(40, 1.2, 0.3, 0.0, 0.6);
        let reference = walk(40, 0.0, 0.0, 1.0, 0.2).pose(7);
        let delta = additive_clip(&clip, &reference);
        for f in [0, 13, 39] {
            for j in 0..clip.joint_count() {
                let back = reference.rotations[j] * delta.rotations(f)[j];
                assert!(
                    back.dot(clip.rotations(f)[j]).abs() > 1.0 - 1e-6,
                    "frame {f} joint {j}"
                );
            }
        }
        // Against its own first frame, frame 0 adds nothing.
        let own = additive_clip(&clip, &clip.pose(0));
        assert!(
            own.rotations(0)
                .iter()
                .all(|q| q.abs_diff_eq(Quat::IDENTITY, 1e-6))
        );
    }

    #[test]
    fn blends_touch_only_the_mask_and_scale_with_weight() {
        let clip = walk(20, 1.0, 0.0, 0.0, 0.8);
        let base = clip.pose(3);
        let layer = clip.pose(11);
        let mask = Mask::new(vec![0.0, 1.0, 0.5, 0.0, 0.0]);
        for mode in [OverlayMode::Override, OverlayMode::Additive] {
            let mut off = base.clone();
            blend_onto(&mut off, &layer, &mask, 0.0, mode);
            assert_eq!(off, base, "{mode:?} at weight 0");
            let mut on = base.clone();
            blend_onto(&mut on, &layer, &mask, 1.0, mode);
            for j in [0, 3, 4] {
                assert_eq!(on.rotations[j], base.rotations[j], "{mode:?} joint {j}");
            }
            let full = match mode {
                OverlayMode::Override => layer.rotations[1],
                OverlayMode::Additive => base.rotations[1] * layer.rotations[1],
            };
            assert!(on.rotations[1].dot(full).abs() > 1.0 - 1e-6, "{mode:?}");
            let half = base.rotations[2].angle_between(on.rotations[2]);
            let target = match mode {
                OverlayMode::Override => base.rotations[2].angle_between(layer.rotations[2]),
                OverlayMode::Additive => Quat::IDENTITY.angle_between(layer.rotations[2]),
            };
            assert!(
                (half - 0.5 * target).abs() < 1e-3,
                "{mode:?}: {half} vs {target}"
            );
        }
    }

    #[test]
    fn base_joints_reach_up_the_legs_to_the_branch() {
        // root ─ hip joint ─ thigh ─ foot ─ toe, and root ─ spine ─ arm.
        let skeleton = Skeleton {
            names: [
                "Hips",
                "LHipJoint",
                "LeftUpLeg",
                "LeftFoot",
                "LeftToe",
                "Spine",
                "Arm",
            ]
            .map(String::from)
            .to_vec(),
            parents: vec![None, Some(0), Some(1), Some(2), Some(3), Some(0), Some(5)],
            offsets: vec![glam::Vec3::Y; 7],
            end_sites: vec![],
            channels: vec![Default::default(); 7],
        };
        let base = base_joints(&skeleton, &[4]);
        assert_eq!(base, [true, true, true, true, true, false, false]);
        assert!(is_below(&skeleton, 6, 5) && !is_below(&skeleton, 5, 6));
    }
}
