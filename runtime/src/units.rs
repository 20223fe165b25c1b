//! Units and axes: converting clips into the runtime's canonical frame
//! (metres, Y-up, facing +Z) and guessing what a file uses.
//!
//! Clips come in metres, centimetres or CMU units (1/0.45 inch), Y-up or
//! Z-up. Conversion is a uniform scale and, for Z-up sources, a rotation of
//! −90° about X, which maps +Z to +Y and +Y to −Z. The rotation is applied by
//! conjugation (`q' = R q R⁻¹`, offsets `R o`), so the rest pose stands up too.

use crate::clip::Clip;
use crate::fk::{ModelPose, clip_frame_to_model};
use crate::rotation::Axis;
use crate::skeleton::{EndSite, Skeleton};
use glam::{DVec3, Quat};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// A length unit that motion capture files use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Unit {
    /// Metres.
    Metres,
    /// Centimetres.
    Centimetres,
    /// Millimetres.
    Millimetres,
    /// Inches.
    Inches,
    /// CMU database units: 1/0.45 inch, 0.056444 m.
    Cmu,
}

impl Unit {
    /// How many metres one of this unit is.
    #[must_use]
    pub fn metres(self) -> f64 {
        match self {
            Unit::Metres => 1.0,
            Unit::Centimetres => 0.01,
            Unit::Millimetres => 0.001,
            Unit::Inches => 0.0254,
            Unit::Cmu => 0.056444,
        }
    }

    /// The unit whose plausible human height range holds `height`, if any.
    /// Ranges: metres 0.3–3, CMU 20–45, inches 45–100, centimetres 100–300,
    /// millimetres 1000–3000.
    #[must_use]
    pub fn from_human_height(height: f64) -> Option<Unit> {
        match height {
            h if (0.3..3.0).contains(&h) => Some(Unit::Metres),
            h if (20.0..45.0).contains(&h) => Some(Unit::Cmu),
            h if (45.0..100.0).contains(&h) => Some(Unit::Inches),
            h if (100.0..300.0).contains(&h) => Some(Unit::Centimetres),
            h if (1000.0..3000.0).contains(&h) => Some(Unit::Millimetres),
            _ => None,
        }
    }
}

/// A conversion into the canonical frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Conversion {
    /// Metres per file unit.
    pub scale: f64,
    /// The file's up axis: `Y` or `Z`.
    pub up: Axis,
}

impl Default for Conversion {
    fn default() -> Self {
        Conversion {
            scale: 1.0,
            up: Axis::Y,
        }
    }
}

impl Conversion {
    /// The rotation that takes the file's axes to Y-up.
    #[must_use]
    pub fn rotation(&self) -> Quat {
        match self.up {
            Axis::Z => Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2),
            Axis::X => Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            Axis::Y => Quat::IDENTITY,
        }
    }

    /// Whether this conversion changes nothing.
    #[must_use]
    pub fn is_identity(&self) -> bool {
        self.scale == 1.0 && self.up == Axis::Y
    }
}

/// Converts a clip into the canonical frame: scales every length and turns
/// a Z-up clip Y-up.
#[must_use]
pub fn convert(clip: Clip, conversion: Conversion) -> Clip {
    if conversion.is_identity() {
        return clip;
    }
    let r = conversion.rotation();
    let r64 = r.as_dquat();
    let s = conversion.scale;
    let (skeleton, frame_time, mut roots, mut rotations, mut translations) = clip.into_parts();
    let mut skeleton = Skeleton::clone(&skeleton);
    for o in &mut skeleton.offsets {
        *o = (r * *o) * s as f32;
    }
    for EndSite { offset, .. } in &mut skeleton.end_sites {
        *offset = (r * *offset) * s as f32;
    }
    for p in &mut roots {
        *p = (r64 * *p) * s;
    }
    for q in &mut rotations {
        *q = (r * *q * r.inverse()).normalize();
    }
    if let Some(t) = &mut translations {
        for v in t {
            *v = (r * *v) * s as f32;
        }
    }
    Clip::new(
        Arc::new(skeleton),
        frame_time,
        roots,
        rotations,
        translations,
    )
    .expect("conversion keeps every array's shape")
}

/// What `inspect` reports about a file's units and axes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Guess {
    /// The axis the posed skeleton stands along.
    pub up: Axis,
    /// The posed skeleton's typical height along `up`, in file units.
    pub height: f64,
    /// The unit that makes `height` a human height, if one does.
    pub unit: Option<Unit>,
}

/// Guesses a clip's up axis and unit from its motion: the up axis is the one
/// (of Y and Z) along which the posed skeleton has the largest median extent
/// over up to 64 sampled frames, and the unit is the one that makes that
/// extent a human height. The motion, not the rest pose, decides, since some
/// rigs (Bandai's) lie on their side at rest.
#[must_use]
pub fn guess(clip: &Clip) -> Guess {
    let frames = clip.frame_count();
    let samples = frames.clamp(1, 64);
    let mut extents: [Vec<f64>; 3] = Default::default();
    let mut pose = ModelPose::new(clip.joint_count());
    for k in 0..samples.min(frames) {
        let frame = k * frames / samples;
        clip_frame_to_model(clip, frame, &mut pose);
        let e = extent(&pose, clip.skeleton());
        for axis in 0..3 {
            extents[axis].push(e[axis]);
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(0.0)
    };
    let [_, y, z] = extents.each_mut().map(median);
    let (up, height) = if z > y { (Axis::Z, z) } else { (Axis::Y, y) };
    Guess {
        up,
        height,
        unit: Unit::from_human_height(height),
    }
}

/// The extent of a posed body (joints and end sites) along each axis.
/// Joints above the hips are left out: Bandai rigs keep a static ROOT at the
/// origin while the body walks away from it.
#[must_use]
pub fn extent(pose: &ModelPose, skeleton: &Skeleton) -> [f64; 3] {
    let mut above_hips = vec![false; skeleton.len()];
    let mut j = skeleton.hips();
    while let Some(p) = skeleton.parents[j] {
        above_hips[p] = true;
        j = p;
    }
    let joints = pose
        .positions
        .iter()
        .zip(&above_hips)
        .filter(|(_, above)| !**above)
        .map(|(p, _)| *p);
    let mut min = DVec3::splat(f64::INFINITY);
    let mut max = DVec3::splat(f64::NEG_INFINITY);
    for p in joints.chain(pose.end_site_positions(skeleton)) {
        min = min.min(p.as_dvec3());
        max = max.max(p.as_dvec3());
    }
    (max - min).max(DVec3::ZERO).to_array()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_up_maps_to_y_up() {
        let c = Conversion {
            scale: 1.0,
            up: Axis::Z,
        };
        let v = c.rotation() * glam::Vec3::Z;
        assert!(v.abs_diff_eq(glam::Vec3::Y, 1e-6));
    }

    #[test]
    fn human_heights_pick_units() {
        assert_eq!(Unit::from_human_height(1.6), Some(Unit::Metres));
        assert_eq!(Unit::from_human_height(30.0), Some(Unit::Cmu));
        assert_eq!(Unit::from_human_height(170.0), Some(Unit::Centimetres));
        assert_eq!(Unit::from_human_height(1700.0), Some(Unit::Millimetres));
        assert_eq!(Unit::from_human_height(7.0), None);
    }
}
