//! A self-contained demo controller: a procedural humanoid with an idle and
//! a walk clip, written as BVH files with a states file beside them. Tests,
//! benchmarks and first-time users get a character to steer without any
//! motion capture.
//!
//! The walk is one gait cycle moving along +Z; the legs swing as
//! `θ_hip = −A·sin φ`, the knees bend on the forward swing, the arms swing
//! against the legs, and the hips bob at twice the stride frequency.

use crate::bvh::{BvhError, WriteOptions, write_file};
use crate::clip::Clip;
use crate::pose::Pose;
use crate::skeleton::{ChannelLayout, EndSite, Skeleton};
use glam::{DVec3, Quat, Vec3};
use std::f32::consts::{PI, TAU};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Hip height at rest, m.
const HIP_HEIGHT: f32 = 0.95;
/// Frames per second of the demo clips.
const FPS: f64 = 60.0;
/// Frames in one walk cycle (two steps).
const CYCLE: usize = 66;
/// Walking speed, m/s.
const WALK_SPEED: f64 = 1.35;

/// Why the demo could not be written.
#[derive(Debug, thiserror::Error)]
pub enum DemoError {
    /// A file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A clip could not be built or written.
    #[error(transparent)]
    Bvh(#[from] BvhError),
    /// A clip was inconsistent (a bug in this module).
    #[error(transparent)]
    Clip(#[from] crate::clip::ClipError),
}

/// Joint indices used by the gait.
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

/// The demo skeleton: 17 joints, Y up, facing +Z, metres.
#[must_use]
pub fn skeleton() -> Skeleton {
    let joints: [(&str, Option<usize>, [f32; 3]); 17] = [
        ("Hips", None, [0.0, 0.0, 0.0]),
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

/// One gait pose: `phase` in radians along the cycle, `amount` 0 (standing)
/// to 1 (walking), with the root at `root`.
fn gait_pose(skeleton: &Skeleton, phase: f32, amount: f32, root: DVec3) -> Pose {
    let mut pose = Pose::identity(skeleton.len());
    pose.translations.copy_from_slice(&skeleton.offsets);
    pose.translations[0] = Vec3::ZERO;
    let swing = 0.45 * amount;
    let (s, c) = phase.sin_cos();
    let bob = 0.025 * amount * (2.0 * phase).cos().abs();
    pose.root = root + DVec3::new(0.0, f64::from(HIP_HEIGHT - 0.03 * amount + bob), 0.0);
    pose.rotations[0] = Quat::from_rotation_x(0.05 * amount);
    pose.rotations[joint::SPINE] = Quat::from_rotation_y(-0.15 * swing * s);
    for (hip, knee, offset) in [
        (joint::L_HIP, joint::L_KNEE, 0.0),
        (joint::R_HIP, joint::R_KNEE, PI),
    ] {
        let (ls, lc) = (phase + offset).sin_cos();
        pose.rotations[hip] = Quat::from_rotation_x(-swing * ls);
        pose.rotations[knee] = Quat::from_rotation_x(1.1 * swing * lc.max(0.0) + 0.05);
    }
    for (arm, elbow, side) in [
        (joint::L_ARM, joint::L_ELBOW, 1.0),
        (joint::R_ARM, joint::R_ELBOW, -1.0),
    ] {
        pose.rotations[arm] =
            Quat::from_rotation_z(side * 0.12) * Quat::from_rotation_x(0.8 * swing * s * side);
        pose.rotations[elbow] = Quat::from_rotation_x(-0.3 - 0.4 * swing * (c * side).max(0.0));
    }
    pose
}

/// The walk: one cycle of [`CYCLE`] frames moving along +Z.
pub fn walk_clip() -> Result<Clip, DemoError> {
    let skeleton = Arc::new(skeleton());
    let poses: Vec<Pose> = (0..CYCLE)
        .map(|f| {
            let t = f as f64 / FPS;
            let phase = TAU * f as f32 / CYCLE as f32;
            gait_pose(&skeleton, phase, 1.0, DVec3::new(0.0, 0.0, WALK_SPEED * t))
        })
        .collect();
    Ok(Clip::from_poses(skeleton, 1.0 / FPS, &poses)?)
}

/// The idle: two seconds of standing with a slow sway.
pub fn idle_clip() -> Result<Clip, DemoError> {
    let skeleton = Arc::new(skeleton());
    let poses: Vec<Pose> = (0..120)
        .map(|f| {
            let sway = 0.06 * (TAU * f as f32 / 120.0).sin();
            gait_pose(&skeleton, PI / 2.0, sway.abs(), DVec3::ZERO)
        })
        .collect();
    Ok(Clip::from_poses(skeleton, 1.0 / FPS, &poses)?)
}

/// The demo states file; clip paths are relative to it.
pub const STATES: &str = r#"// The demo controller: a procedural humanoid that idles and walks.
Controller(
    tick_rate: 60,
    clips: {
        "idle": (file: "idle.bvh", looping: true),
        "walk": (file: "walk.bvh", looping: true),
    },
    parameters: {
        "speed": StickMagnitude,
    },
    states: {
        "idle": (clip: "idle", root_motion: false),
        "walk": (clip: "walk"),
    },
    transitions: [
        (
            from: "idle", to: "walk",
            when: Gt("speed", 0.1),
            blend: Inertialize(halflife: 0.1),
            search: (look_ahead: 0.3, wait_penalty: 0.5),
        ),
        (
            from: "walk", to: "idle",
            when: Lt("speed", 0.1),
            blend: Inertialize(halflife: 0.15),
            search: (look_ahead: 0.5, wait_penalty: 0.5),
        ),
    ],
    initial: "idle",
    bindings: (
        dead_zone: 0.15,
        stick: [
            Keys(up: "KeyW", down: "KeyS", left: "KeyA", right: "KeyD"),
            Keys(up: "ArrowUp", down: "ArrowDown", left: "ArrowLeft", right: "ArrowRight"),
            Gamepad(x: LeftStickX, y: LeftStickY),
        ],
        buttons: {
            "run": [Key("ShiftLeft"), Key("ShiftRight"), Gamepad(RightTrigger2)],
        },
    ),
    locomotion: (turn_rate: 180.0),
)
"#;

/// A ten-second trace for the demo: stand, walk ahead, turn right, walk
/// back diagonally, stop.
pub const TRACE: &str = r#"Trace(
    tick_rate: 60,
    ticks: 600,
    events: [
        (tick: 0, stick: (0.0, 0.0)),
        (tick: 30, stick: (0.0, 1.0)),
        (tick: 200, stick: (1.0, 0.0)),
        (tick: 330, stick: (0.7, -0.7)),
        (tick: 480, stick: (0.0, 0.0)),
    ],
)
"#;

/// Writes `idle.bvh`, `walk.bvh`, the states file `demo.ron` and the trace
/// `demo_trace.ron` into `dir`; returns the states file's path.
pub fn write_demo(dir: &Path) -> Result<PathBuf, DemoError> {
    let options = WriteOptions::default();
    write_file(&idle_clip()?, dir.join("idle.bvh"), &options)?;
    write_file(&walk_clip()?, dir.join("walk.bvh"), &options)?;
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|source| DemoError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Ok::<_, DemoError>(path)
    };
    write("demo_trace.ron", TRACE)?;
    write("demo.ron", STATES)
}
