//! Small procedural clips for unit tests: a chain that walks forward while
//! its joints swing, so that every blend has velocities to match.

use crate::clip::Clip;
use crate::skeleton::Skeleton;
use glam::{DVec3, Quat, Vec3};
use std::sync::Arc;

/// A five-joint rig: hips, two legs (ankle, toe) named like games105.
pub fn skeleton() -> Arc<Skeleton> {
    Arc::new(Skeleton {
        names: ["RootJoint", "lAnkle", "lToeJoint", "rAnkle", "rToeJoint"]
            .map(String::from)
            .to_vec(),
        parents: vec![None, Some(0), Some(1), Some(0), Some(3)],
        offsets: vec![
            Vec3::ZERO,
            Vec3::new(0.1, -0.8, 0.0),
            Vec3::new(0.0, -0.08, 0.1),
            Vec3::new(-0.1, -0.8, 0.0),
            Vec3::new(0.0, -0.08, 0.1),
        ],
        end_sites: vec![],
        channels: vec![Default::default(); 5],
    })
}

/// A walk of `frames` frames at 60 fps: speed `speed` m/s along heading
/// `heading`, legs swinging with phase `phase` and amplitude `swing`.
pub fn walk(frames: usize, speed: f64, heading: f32, phase: f32, swing: f32) -> Clip {
    let dt = 1.0 / 60.0;
    let facing = Quat::from_rotation_y(heading);
    let mut roots = Vec::with_capacity(frames);
    let mut rotations = Vec::with_capacity(frames * 5);
    for f in 0..frames {
        let t = f as f32 * dt as f32;
        let w = 2.0 * std::f32::consts::PI * 1.8 * t + phase;
        let forward = (facing * Vec3::Z).as_dvec3();
        roots.push(forward * speed * f64::from(t) + DVec3::Y * (0.9 + 0.02 * f64::from(w.sin())));
        let turn = Quat::from_rotation_y(0.1 * (0.7 * w).sin());
        rotations.extend([
            facing * turn,
            Quat::from_rotation_x(swing * w.sin()),
            Quat::from_rotation_x(0.5 * swing * (w + 0.5).cos()),
            Quat::from_rotation_x(-swing * w.sin()),
            Quat::from_rotation_x(-0.5 * swing * (w + 0.5).cos()),
        ]);
    }
    Clip::new(skeleton(), dt, roots, rotations, None).unwrap()
}
