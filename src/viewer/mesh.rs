//! CPU-side geometry: the unit capsule every bone and joint is drawn from,
//! the per-instance records, and the ground decals (shadows, trail).
//!
//! A capsule vertex stores a unit direction in the bone's own frame and which
//! end of the bone it belongs to; the vertex shader places it at
//! `mix(a, b, end) + direction · mix(radius_a, radius_b, end)`.
//!
//! ```text
//!        end = 1  ╭───╮  hemisphere, direction.z ≥ 0
//!                 │   │  cylinder: the two equator rings
//!        end = 0  ╰───╯  hemisphere, direction.z ≤ 0
//! ```

use super::scene::CharacterPose;
use bytemuck::{Pod, Zeroable};
use glam::Vec3;

/// One vertex of the unit capsule.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct CapsuleVertex {
    /// Unit direction in the bone's frame; z runs along the bone.
    pub direction: [f32; 3],
    /// 0 for the start cap, 1 for the end cap.
    pub end: f32,
}

/// One drawn capsule: a bone between two points, or a joint sphere (a = b).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct CapsuleInstance {
    /// Start point, scene coordinates.
    pub a: [f32; 3],
    /// Radius at the start.
    pub radius_a: f32,
    /// End point, scene coordinates.
    pub b: [f32; 3],
    /// Radius at the end.
    pub radius_b: f32,
    /// Linear RGBA colour (alpha unused).
    pub color: [f32; 4],
}

/// One vertex of a ground decal.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct DecalVertex {
    /// Scene position, just above the ground.
    pub position: [f32; 3],
    /// Offset from the decal's centre in half widths; opacity falls off with its length.
    pub uv: [f32; 2],
    /// Linear RGB and peak opacity.
    pub color: [f32; 4],
}

/// The unit capsule as an indexed triangle list, with `segments` vertices
/// around and `rings` latitude steps per hemisphere.
#[must_use]
pub fn unit_capsule(segments: u32, rings: u32) -> (Vec<CapsuleVertex>, Vec<u16>) {
    let mut vertices = Vec::new();
    // Latitudes from the start pole (−90°) to the equator, then equator to end pole.
    let mut latitudes = Vec::new();
    for r in 0..=rings {
        latitudes.push((-90.0 + 90.0 * r as f32 / rings as f32, 0.0));
    }
    for r in 0..=rings {
        latitudes.push((90.0 * r as f32 / rings as f32, 1.0));
    }
    for &(lat, end) in &latitudes {
        let (sl, cl) = lat.to_radians().sin_cos();
        for s in 0..=segments {
            let (sa, ca) = (std::f32::consts::TAU * s as f32 / segments as f32).sin_cos();
            vertices.push(CapsuleVertex {
                direction: [cl * ca, cl * sa, sl],
                end,
            });
        }
    }
    let row = segments + 1;
    let mut indices = Vec::new();
    for ring in 0..latitudes.len() as u32 - 1 {
        for s in 0..segments {
            let i0 = ring * row + s;
            let i1 = i0 + 1;
            let j0 = i0 + row;
            let j1 = j0 + 1;
            indices.extend([i0, j0, i1, i1, j0, j1].map(|i| i as u16));
        }
    }
    (vertices, indices)
}

/// Colour of the joint spheres, slightly darker than the bones.
const JOINT_TINT: f32 = 0.75;
/// Joint sphere radius relative to the bone radius.
const JOINT_SCALE: f32 = 1.25;
/// Bone radius at the child end relative to the parent end (the taper).
const TAPER: f32 = 0.7;

/// Appends a character's bones (tapered capsules) and joints (spheres).
pub fn push_capsules(character: &CharacterPose, out: &mut Vec<CapsuleInstance>) {
    let r = character.bone_radius;
    let [cr, cg, cb] = character.color;
    let bone_color = [cr, cg, cb, 1.0];
    for [a, b] in &character.bones {
        let (a, b) = (character.points[*a as usize], character.points[*b as usize]);
        if a.distance_squared(b) < 1e-6 {
            continue;
        }
        out.push(CapsuleInstance {
            a: a.to_array(),
            radius_a: r,
            b: b.to_array(),
            radius_b: r * TAPER,
            color: bone_color,
        });
    }
    let joint_color = [cr * JOINT_TINT, cg * JOINT_TINT, cb * JOINT_TINT, 1.0];
    for p in &character.points {
        out.push(CapsuleInstance {
            a: p.to_array(),
            radius_a: r * JOINT_SCALE,
            b: p.to_array(),
            radius_b: r * JOINT_SCALE,
            color: joint_color,
        });
    }
}

/// Height of the decals above the ground, to stay in front of the grid.
const DECAL_LIFT: f32 = 0.003;

/// Appends one square decal centred on `centre` (on the ground).
fn push_blob(centre: Vec3, radius: f32, color: [f32; 4], out: &mut Vec<DecalVertex>) {
    let corners = [
        (-1.0, -1.0),
        (1.0, -1.0),
        (1.0, 1.0),
        (-1.0, -1.0),
        (1.0, 1.0),
        (-1.0, 1.0),
    ];
    for (u, v) in corners {
        out.push(DecalVertex {
            position: [centre.x + u * radius, DECAL_LIFT, centre.z + v * radius],
            uv: [u, v],
            color,
        });
    }
}

/// Appends the soft contact shadow: one blob per point, wider and fainter the
/// higher the point is: `radius = r₀ + k·h`, `opacity = o₀·e^(−h/h₀)`.
pub fn push_shadow(character: &CharacterPose, out: &mut Vec<DecalVertex>) {
    for p in &character.points {
        let h = p.y.max(0.0);
        let radius = 0.12 + 0.3 * h;
        let opacity = 0.6 * (-h / 0.3).exp();
        if opacity > 0.01 {
            push_blob(*p, radius, [0.05, 0.05, 0.06, opacity], out);
        }
    }
}

/// Trail half width in metres.
const TRAIL_HALF_WIDTH: f32 = 0.035;

/// Appends the root trail as a ground ribbon that fades out with age.
pub fn push_trail(character: &CharacterPose, out: &mut Vec<DecalVertex>) {
    let n = character.trail.len();
    for (i, pair) in character.trail.windows(2).enumerate() {
        let (a, b) = (pair[0], pair[1]);
        let d = Vec3::new(b.x - a.x, 0.0, b.z - a.z);
        if d.length_squared() < 1e-8 {
            continue;
        }
        let side = Vec3::new(-d.z, 0.0, d.x).normalize() * TRAIL_HALF_WIDTH;
        let age = |k: usize| 0.7 * (k as f32 + 1.0) / n as f32;
        let (ca, cb) = ([0.15, 0.45, 0.85, age(i)], [0.15, 0.45, 0.85, age(i + 1)]);
        let vertex = |p: Vec3, s: f32, color| DecalVertex {
            position: [p.x, DECAL_LIFT * 2.0, p.z],
            uv: [s * 0.9, 0.0],
            color,
        };
        out.extend([
            vertex(a - side, -1.0, ca),
            vertex(a + side, 1.0, ca),
            vertex(b + side, 1.0, cb),
            vertex(a - side, -1.0, ca),
            vertex(b + side, 1.0, cb),
            vertex(b - side, -1.0, cb),
        ]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capsule_directions_are_unit_and_caps_point_outwards() {
        let (vertices, indices) = unit_capsule(12, 4);
        assert_eq!(indices.len() % 3, 0);
        assert!(indices.iter().all(|&i| (i as usize) < vertices.len()));
        for v in &vertices {
            let d = Vec3::from(v.direction);
            assert!((d.length() - 1.0).abs() < 1e-5);
            // The start cap bulges backwards along the bone, the end cap forwards.
            if v.end == 0.0 {
                assert!(d.z <= 1e-6);
            } else {
                assert!(d.z >= -1e-6);
            }
        }
    }

    fn two_bone_character(height: f32) -> CharacterPose {
        CharacterPose {
            points: vec![
                Vec3::ZERO,
                Vec3::new(0.0, height, 0.0),
                Vec3::new(0.0, height, 0.0),
            ],
            bones: vec![[0, 1], [1, 2]],
            trail: vec![
                Vec3::ZERO,
                Vec3::new(0.5, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
            ],
            bone_radius: 0.04,
            color: [0.5, 0.5, 0.5],
        }
    }

    #[test]
    fn zero_length_bones_are_skipped_and_every_point_gets_a_sphere() {
        let mut out = Vec::new();
        push_capsules(&two_bone_character(1.0), &mut out);
        assert_eq!(out.len(), 1 + 3);
        assert!(out[0].radius_b < out[0].radius_a, "bones taper");
    }

    #[test]
    fn shadows_fade_with_height() {
        let mut low = Vec::new();
        push_shadow(&two_bone_character(0.2), &mut low);
        let mut high = Vec::new();
        push_shadow(&two_bone_character(1.5), &mut high);
        let peak = |v: &[DecalVertex]| v.iter().map(|d| d.color[3]).fold(0.0, f32::max);
        let min = |v: &[DecalVertex]| v.iter().map(|d| d.color[3]).fold(1.0, f32::min);
        assert!(min(&low) > min(&high) || high.len() < low.len());
        assert!(peak(&low) >= peak(&high));
        assert!(
            low.iter()
                .all(|d| d.position[1] > 0.0 && d.position[1] < 0.01)
        );
    }

    #[test]
    fn trail_is_a_ribbon_fading_towards_the_oldest_point() {
        let mut out = Vec::new();
        push_trail(&two_bone_character(1.0), &mut out);
        assert_eq!(out.len(), 2 * 6);
        assert!(out[0].color[3] < out[out.len() - 1].color[3]);
    }
}
