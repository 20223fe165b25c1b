//! What the renderer draws: a plain description of posed characters and a
//! camera, independent of where the poses came from.
//!
//! Positions are f32 and relative to [`Scene::origin`], a world point near the
//! camera. The simulation keeps f64 world positions; subtracting the origin
//! before the cast keeps the precision of a character that has walked far.
//!
//! ```text
//!   world (f64) ──(− origin)──▶ scene (f32) ──(view·proj)──▶ clip space
//! ```

use crate::fk::ModelPose;
use crate::skeleton::Skeleton;
use glam::{DVec3, Vec3};

/// One posed character, ready to draw.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CharacterPose {
    /// Joint and end-site positions, relative to the scene origin.
    pub points: Vec<Vec3>,
    /// Bones as pairs of indices into `points` (parent end, child end).
    pub bones: Vec<[u16; 2]>,
    /// Recent root positions on the ground, oldest first, relative to the origin.
    pub trail: Vec<Vec3>,
    /// The bone radius in metres; joints are drawn a little larger.
    pub bone_radius: f32,
    /// Linear RGB colour of the bones.
    pub color: [f32; 3],
}

impl CharacterPose {
    /// Fills the points and bones from a posed skeleton, reusing the buffers.
    ///
    /// Points are the joints in skeleton order followed by the end sites;
    /// each joint with a parent, and each end site, makes one bone.
    pub fn set_pose(&mut self, skeleton: &Skeleton, pose: &ModelPose, origin: DVec3) {
        let root = (pose.root - origin).as_vec3();
        self.points.clear();
        self.points.extend(pose.positions.iter().map(|p| root + *p));
        self.points
            .extend(pose.end_site_positions(skeleton).map(|p| root + p));
        self.bones.clear();
        for (j, parent) in skeleton.parents.iter().enumerate() {
            if let Some(p) = parent {
                self.bones.push([*p as u16, j as u16]);
            }
        }
        let joints = skeleton.len();
        for (e, site) in skeleton.end_sites.iter().enumerate() {
            self.bones.push([site.parent as u16, (joints + e) as u16]);
        }
    }
}

/// An orbit camera around a target point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The point looked at, relative to the scene origin.
    pub target: Vec3,
    /// Heading of the camera around the target in radians; 0 looks along +Z.
    pub yaw: f32,
    /// Elevation above the horizon in radians.
    pub pitch: f32,
    /// Distance from the target in metres.
    pub distance: f32,
    /// Vertical field of view in radians.
    pub fov_y: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            target: Vec3::new(0.0, 0.9, 0.0),
            yaw: 0.6,
            pitch: 0.26,
            distance: 3.8,
            fov_y: 45f32.to_radians(),
        }
    }
}

impl Camera {
    /// The unit vector the camera looks along:
    /// `f = (sin yaw·cos pitch, −sin pitch, cos yaw·cos pitch)`.
    #[must_use]
    pub fn forward(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(sy * cp, -sp, cy * cp)
    }

    /// The camera position: `eye = target − f·distance`.
    #[must_use]
    pub fn eye(&self) -> Vec3 {
        self.target - self.forward() * self.distance
    }

    /// The view-projection matrix for an aspect ratio (width / height), with
    /// wgpu's 0..1 depth range.
    #[must_use]
    pub fn view_projection(&self, aspect: f32) -> glam::Mat4 {
        let view = glam::Mat4::look_at_rh(self.eye(), self.target, Vec3::Y);
        let proj = glam::Mat4::perspective_rh(self.fov_y, aspect.max(1e-3), 0.05, 200.0);
        proj * view
    }

    /// Turns a stick given in screen terms (x right, y away from the viewer)
    /// into world terms on the ground (x = world +X, y = world +Z), so that
    /// pushing up walks away from the camera.
    #[must_use]
    pub fn screen_to_world_stick(&self, stick: glam::Vec2) -> glam::Vec2 {
        let (s, c) = self.yaw.sin_cos();
        let forward = glam::Vec2::new(s, c);
        let right = glam::Vec2::new(-c, s);
        forward * stick.y + right * stick.x
    }
}

/// Everything one frame shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scene {
    /// The world point that scene coordinates are measured from.
    pub origin: DVec3,
    /// The camera, relative to `origin`.
    pub camera: Camera,
    /// The characters to draw.
    pub characters: Vec<CharacterPose>,
}
