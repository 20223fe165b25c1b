//! Foot locking at load: which joints are the locked feet, and when each
//! clip has them on the floor.
//!
//! ```text
//!   hip ○            a locked foot is a chain toe → ankle → knee → hip;
//!        ╲           the toe is held, the ankle placed by two-bone IK on
//!    knee ○          hip–knee–ankle, the ankle turned so the toe lands
//!        ╱           where it was locked
//!  ankle ○──● toe
//! ```
//!
//! Contacts come from [`crate::features`] (height and speed over each clip's
//! own floor, with hysteresis), once per clip and foot.

use crate::body_parts::contact_joints;
use crate::features::{FeatureConfig, Side, compute};
use crate::fk::{ModelPose, clip_frame_to_model};
use crate::machine::definition::{ClipData, FootLocking, LockedFoot};
use crate::machine::diagnostics::Reporter;
use crate::machine::schema::FootLockingDef;
use crate::sampling::Wrap;
use crate::skeleton::Skeleton;
use glam::Vec3;

/// Foot locking without the contacts: what the states file says, checked.
#[derive(Debug, Clone)]
pub struct FootSettings {
    feet: Vec<LockedFoot>,
    release_distance: f32,
    reach: f32,
    blend_out: f32,
}

/// Checks a `foot_locking` block against the skeleton, reporting every
/// problem: unknown joints, joints without a leg above them, numbers out of
/// range.
pub fn check(r: &mut Reporter<'_>, def: &FootLockingDef, skeleton: &Skeleton) -> FootSettings {
    let feet = if def.feet.is_empty() {
        let found: Vec<LockedFoot> = contact_joints(skeleton)
            .into_iter()
            .filter_map(|toe| leg(skeleton, toe))
            .collect();
        if found.is_empty() {
            r.error(
                def.release_distance.offset,
                "foot_locking finds no feet by name in this skeleton: name the toe joints in `feet`",
            );
        }
        found
    } else {
        def.feet
            .iter()
            .filter_map(|name| named_leg(r, skeleton, name))
            .collect()
    };
    let mut number =
        |value: &crate::machine::source::Spanned<f32>, what: &str, range: (f32, f32)| {
            let ok = value.value.is_finite() && value.value > range.0 && value.value <= range.1;
            if !ok {
                r.error(
                    value.offset,
                    format!(
                        "{what} must be above {} and at most {}, found {}",
                        range.0, range.1, value.value
                    ),
                );
            }
            value.value
        };
    FootSettings {
        release_distance: number(
            &def.release_distance,
            "release_distance (metres)",
            (0.0, 10.0),
        ),
        reach: number(&def.reach, "reach (a fraction of the leg)", (0.5, 1.0)),
        blend_out: number(&def.blend_out, "blend_out (seconds)", (0.0, 10.0)),
        feet,
    }
}

/// The leg above a named joint, or an error at the name.
fn named_leg(
    r: &mut Reporter<'_>,
    skeleton: &Skeleton,
    name: &crate::machine::source::Spanned<String>,
) -> Option<LockedFoot> {
    let Some(toe) = skeleton.find(&name.value) else {
        let known = skeleton.names.iter().map(String::as_str);
        r.error(
            name.offset,
            crate::machine::diagnostics::unknown_name("joint", &name.value, known),
        );
        return None;
    };
    if Side::from_name(&name.value).is_none() {
        r.error(
            name.offset,
            format!(
                "cannot tell which side foot \"{}\" is on from its name (Left/Right, l/r, _L/_R)",
                name.value
            ),
        );
        return None;
    }
    let found = leg(skeleton, toe);
    if found.is_none() {
        r.error(
            name.offset,
            format!(
                "foot \"{}\" needs an ankle, a knee and a hip above it (three ancestors below the root)",
                name.value
            ),
        );
    }
    found
}

/// The toe → ankle → knee → hip chain ending at `toe`, if the joint has
/// three ancestors.
fn leg(skeleton: &Skeleton, toe: usize) -> Option<LockedFoot> {
    let ankle = skeleton.parents[toe]?;
    let knee = skeleton.parents[ankle]?;
    let hip = skeleton.parents[knee]?;
    let mut chain = vec![toe];
    while let Some(p) = skeleton.parents[*chain.last().expect("never empty")] {
        chain.push(p);
    }
    chain.reverse();
    Some(LockedFoot {
        name: skeleton.names[toe].clone(),
        toe,
        ankle,
        knee,
        hip,
        chain,
    })
}

/// Foot locking with every clip's contacts computed.
#[must_use]
pub fn prepare(settings: FootSettings, clips: &[ClipData], played: &[bool]) -> FootLocking {
    let contacts = clips
        .iter()
        .map(|c| clip_contacts(c, &settings.feet))
        .collect();
    // Floors and knee rates come from the clips the base graph plays: the
    // legs are the base graph's, never an animation layer's.
    let graph: Vec<&ClipData> = clips
        .iter()
        .zip(played)
        .filter(|c| *c.1)
        .map(|c| c.0)
        .collect();
    let floors = settings
        .feet
        .iter()
        .map(|foot| floor(&graph, foot.toe))
        .collect();
    FootLocking {
        knee_rate: knee_rate(&graph, &settings.feet),
        floors,
        feet: settings.feet,
        release_distance: settings.release_distance,
        reach: settings.reach,
        blend_out: settings.blend_out,
        contacts,
    }
}

/// The largest change of a locked leg's knee angle from one frame to the
/// next in any clip, radians (a loop's wrap from its last frame to its first
/// is not a step: they are one pose).
fn knee_rate(clips: &[&ClipData], feet: &[LockedFoot]) -> f32 {
    let joints = clips.first().map_or(0, |c| c.clip.joint_count());
    let mut model = ModelPose::new(joints);
    let mut fastest = 0.0f32;
    for data in clips {
        let mut last: Option<Vec<f32>> = None;
        for f in 0..data.frames() {
            clip_frame_to_model(&data.clip, f, &mut model);
            let at = |j: usize| model.positions[j];
            let knees: Vec<f32> = feet
                .iter()
                .map(|foot| knee_angle(at(foot.hip), at(foot.knee), at(foot.ankle)))
                .collect();
            if let Some(last) = &last {
                for (a, b) in knees.iter().zip(last) {
                    fastest = fastest.max((a - b).abs());
                }
            }
            last = Some(knees);
        }
    }
    fastest
}

/// The inner angle at the knee between thigh and shank, radians (π for a
/// straight leg).
#[must_use]
pub fn knee_angle(hip: Vec3, knee: Vec3, ankle: Vec3) -> f32 {
    let (thigh, shank) = (hip - knee, ankle - knee);
    thigh.cross(shank).length().atan2(thigh.dot(shank))
}

/// The lowest a joint goes in any of the clips, in world y.
fn floor(clips: &[&ClipData], joint: usize) -> f32 {
    let joints = clips.first().map_or(0, |c| c.clip.joint_count());
    let mut model = ModelPose::new(joints);
    let mut lowest = f64::INFINITY;
    for data in clips {
        for f in 0..data.frames() {
            clip_frame_to_model(&data.clip, f, &mut model);
            lowest = lowest.min(model.world_position(joint).y);
        }
    }
    lowest as f32
}

/// One clip's contacts, frame-major, one per foot (the feature code keeps
/// the order of the names it is given).
fn clip_contacts(data: &ClipData, feet: &[LockedFoot]) -> Vec<bool> {
    let names: Vec<String> = feet.iter().map(|f| f.name.clone()).collect();
    contacts(data, &names)
}

/// A clip's contacts for the feet (contact joints) named, frame-major, one
/// per foot in the order given. A clip it cannot measure counts as never in
/// contact, so its feet are never locked and it has no footsteps.
#[must_use]
pub fn contacts(data: &ClipData, feet: &[String]) -> Vec<bool> {
    let config = FeatureConfig {
        wrap: if data.looping {
            Wrap::Loop
        } else {
            Wrap::Clamp
        },
        feet: Some(feet.to_vec()),
        ..FeatureConfig::default()
    };
    compute(&data.clip, &config)
        .map(|features| features.contacts)
        .unwrap_or_else(|_| vec![false; data.frames() * feet.len()])
}
