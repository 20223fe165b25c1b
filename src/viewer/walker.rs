//! A procedural walker: a small humanoid whose gait is computed from the
//! stick, so the viewer has something to steer and draw with no clips loaded.
//!
//! The root's velocity approaches `stick · speed` with a first-order lag,
//! `v ← v + (v* − v)(1 − e^(−k·dt))`; the body turns to face its velocity and
//! the limbs swing with a phase that advances with speed.

use super::input::InputFrame;
use crate::pose::Pose;
use crate::skeleton::{ChannelLayout, EndSite, Skeleton};
use glam::{DVec3, Quat, Vec2, Vec3};
use std::f32::consts::{PI, TAU};

/// Walking speed at full stick, m/s.
const WALK_SPEED: f32 = 1.4;
/// Running speed at full stick with the run action held, m/s.
const RUN_SPEED: f32 = 3.2;
/// Velocity response rate, 1/s.
const RESPONSE: f32 = 5.0;
/// Turning response rate, 1/s.
const TURN_RATE: f32 = 8.0;
/// Hip height at rest, m.
const HIP_HEIGHT: f32 = 0.95;

/// Joint indices of the walker's skeleton.
mod joint {
    pub const SPINE: usize = 1;
    pub const L_ARM: usize = 5;
    pub const L_ELBOW: usize = 6;
    pub const R_ARM: usize = 8;
    pub const R_ELBOW: usize = 9;
    pub const L_HIP: usize = 11;
    pub const L_KNEE: usize = 12;
    pub const R_HIP: usize = 14;
    pub const R_KNEE: usize = 15;
}

/// The walker's skeleton: 17 joints, Y up, facing +Z, metres.
#[must_use]
pub fn walker_skeleton() -> Skeleton {
    let joints: [(&str, Option<usize>, [f32; 3]); 17] = [
        ("Hips", None, [0.0, HIP_HEIGHT, 0.0]),
        ("Spine", Some(0), [0.0, 0.12, 0.0]),
        ("Chest", Some(1), [0.0, 0.22, 0.0]),
        ("Neck", Some(2), [0.0, 0.22, 0.0]),
        ("Head", Some(3), [0.0, 0.10, 0.02]),
        ("LeftArm", Some(2), [0.19, 0.17, 0.0]),
        ("LeftForeArm", Some(5), [0.0, -0.28, 0.0]),
        ("LeftHand", Some(6), [0.0, -0.25, 0.0]),
        ("RightArm", Some(2), [-0.19, 0.17, 0.0]),
        ("RightForeArm", Some(8), [0.0, -0.28, 0.0]),
        ("RightHand", Some(9), [0.0, -0.25, 0.0]),
        ("LeftUpLeg", Some(0), [0.10, -0.05, 0.0]),
        ("LeftLeg", Some(11), [0.0, -0.43, 0.0]),
        ("LeftFoot", Some(12), [0.0, -0.42, 0.0]),
        ("RightUpLeg", Some(0), [-0.10, -0.05, 0.0]),
        ("RightLeg", Some(14), [0.0, -0.43, 0.0]),
        ("RightFoot", Some(15), [0.0, -0.42, 0.0]),
    ];
    let end = |parent, offset: [f32; 3]| EndSite {
        parent,
        offset: Vec3::from(offset),
    };
    Skeleton {
        names: joints.iter().map(|j| j.0.to_string()).collect(),
        parents: joints.iter().map(|j| j.1).collect(),
        offsets: joints.iter().map(|j| Vec3::from(j.2)).collect(),
        end_sites: vec![
            end(4, [0.0, 0.17, 0.0]),
            end(7, [0.0, -0.09, 0.0]),
            end(10, [0.0, -0.09, 0.0]),
            end(13, [0.0, -0.05, 0.15]),
            end(16, [0.0, -0.05, 0.15]),
        ],
        channels: vec![ChannelLayout::default(); joints.len()],
    }
}

/// The walker's motion state.
#[derive(Debug, Clone, PartialEq)]
pub struct Walker {
    /// Ground position (x, z), f64 for precision far from the origin.
    position: [f64; 2],
    velocity: Vec2,
    yaw: f32,
    phase: f32,
    run: usize,
}

impl Walker {
    /// A walker standing at `(x, z)` facing +Z; `run` is the bit of the run action.
    #[must_use]
    pub fn new(x: f64, z: f64, run: usize) -> Walker {
        Walker {
            position: [x, z],
            velocity: Vec2::ZERO,
            yaw: 0.0,
            phase: 0.0,
            run,
        }
    }

    /// Changes which action bit makes the walker run.
    pub fn set_run_action(&mut self, run: usize) {
        self.run = run;
    }

    /// Current speed on the ground, m/s.
    #[must_use]
    pub fn speed(&self) -> f32 {
        self.velocity.length()
    }

    /// A name for what the walker is doing, for the overlay.
    #[must_use]
    pub fn activity(&self) -> &'static str {
        match self.speed() {
            s if s < 0.1 => "idle",
            s if s < (WALK_SPEED + RUN_SPEED) * 0.5 => "walk",
            _ => "run",
        }
    }

    /// Advances one fixed step of `dt` seconds.
    pub fn tick(&mut self, input: &InputFrame, dt: f32) {
        let top = if input.held(self.run) {
            RUN_SPEED
        } else {
            WALK_SPEED
        };
        let target = input.stick.clamp_length_max(1.0) * top;
        self.velocity += (target - self.velocity) * (1.0 - (-RESPONSE * dt).exp());
        self.position[0] += f64::from(self.velocity.x * dt);
        self.position[1] += f64::from(self.velocity.y * dt);
        if self.speed() > 0.05 {
            let heading = self.velocity.x.atan2(self.velocity.y);
            let turn = crate::root_frame::wrap_angle(heading - self.yaw);
            self.yaw =
                crate::root_frame::wrap_angle(self.yaw + turn * (1.0 - (-TURN_RATE * dt).exp()));
        }
        // Stride frequency rises with speed: f = 0.9 + 0.45·|v| Hz.
        let frequency = 0.9 + 0.45 * self.speed();
        self.phase = (self.phase + TAU * frequency * dt * (self.speed() / 0.3).min(1.0)) % TAU;
    }

    /// Writes the current pose; `pose` must have the walker skeleton's joint count.
    pub fn write_pose(&self, skeleton: &Skeleton, pose: &mut Pose) {
        pose.translations.copy_from_slice(&skeleton.offsets);
        pose.translations[0] = Vec3::ZERO;
        pose.rotations.fill(Quat::IDENTITY);
        let amount = (self.speed() / WALK_SPEED).min(1.6);
        let swing = 0.45 * amount;
        let (s, c) = self.phase.sin_cos();
        let bob = 0.025 * amount * (2.0 * self.phase).cos().abs();
        pose.root = DVec3::new(
            self.position[0],
            f64::from(HIP_HEIGHT - 0.03 * amount + bob),
            self.position[1],
        );
        let lean = Quat::from_rotation_x(0.05 * amount);
        pose.rotations[0] = Quat::from_rotation_y(self.yaw) * lean;
        pose.rotations[joint::SPINE] = Quat::from_rotation_y(-0.15 * swing * s);
        let legs = [
            (joint::L_HIP, joint::L_KNEE, 0.0),
            (joint::R_HIP, joint::R_KNEE, PI),
        ];
        for (hip, knee, offset) in legs {
            let (ls, lc) = (self.phase + offset).sin_cos();
            pose.rotations[hip] = Quat::from_rotation_x(-swing * ls);
            pose.rotations[knee] = Quat::from_rotation_x(1.1 * swing * lc.max(0.0) + 0.05);
        }
        let arms = [
            (joint::L_ARM, joint::L_ELBOW, 1.0),
            (joint::R_ARM, joint::R_ELBOW, -1.0),
        ];
        for (arm, elbow, side) in arms {
            pose.rotations[arm] =
                Quat::from_rotation_z(side * 0.12) * Quat::from_rotation_x(0.8 * swing * s * side);
            pose.rotations[elbow] = Quat::from_rotation_x(-0.3 - 0.4 * swing * (c * side).max(0.0));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walker_walks_where_the_stick_points_and_faces_that_way() {
        let mut walker = Walker::new(0.0, 0.0, 0);
        let input = InputFrame {
            stick: Vec2::new(1.0, 0.0),
            buttons: 0,
        };
        for _ in 0..240 {
            walker.tick(&input, 1.0 / 60.0);
        }
        assert!(
            walker.position[0] > 3.0,
            "moved along +X: {:?}",
            walker.position
        );
        assert!(walker.position[1].abs() < 1e-6);
        assert!(
            (walker.yaw - PI / 2.0).abs() < 0.05,
            "faces +X: {}",
            walker.yaw
        );
        assert_eq!(walker.activity(), "walk");
    }

    #[test]
    fn running_is_faster_and_releasing_stops() {
        let run = InputFrame {
            stick: Vec2::Y,
            buttons: 1,
        };
        let mut walker = Walker::new(0.0, 0.0, 0);
        for _ in 0..120 {
            walker.tick(&run, 1.0 / 60.0);
        }
        assert_eq!(walker.activity(), "run");
        for _ in 0..240 {
            walker.tick(&InputFrame::default(), 1.0 / 60.0);
        }
        assert_eq!(walker.activity(), "idle");
    }

    #[test]
    fn pose_keeps_the_feet_near_the_ground() {
        let skeleton = walker_skeleton();
        let mut walker = Walker::new(0.0, 0.0, 0);
        let mut pose = Pose::identity(skeleton.len());
        let mut model = crate::fk::ModelPose::new(skeleton.len());
        let input = InputFrame {
            stick: Vec2::Y,
            buttons: 0,
        };
        for _ in 0..120 {
            walker.tick(&input, 1.0 / 60.0);
            walker.write_pose(&skeleton, &mut pose);
            crate::fk::local_to_model(&skeleton, &pose, &mut model);
            let lowest = model
                .end_site_positions(&skeleton)
                .map(|p| model.root.y as f32 + p.y)
                .fold(f32::MAX, f32::min);
            assert!(lowest > -0.1 && lowest < 0.2, "lowest point {lowest}");
        }
    }
}
