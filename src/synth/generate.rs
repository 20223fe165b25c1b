//! The frame loop: body curves, foot plans and leg IK into a clip.

use super::SynthError;
use super::body::{arm_angles, head_rotation, pelvis_offset, pelvis_rotation, thorax_rotation};
use super::foot::{FootPlan, FootState};
use super::gait::{DEFAULT_FPS, Gait, GaitParams, WAVE_BEATS};
use super::humanoid::{HEEL_BACK, HIP_HEIGHT, Joint, SHANK, THIGH, humanoid};
use super::path::Path;
use crate::clip::Clip;
use crate::fk::ModelPose;
use crate::ik::TwoBone;
use crate::pose::Pose;
use crate::skeleton::Skeleton;
use glam::{DVec3, Quat, Vec3};
use std::f64::consts::TAU;
use std::sync::Arc;

/// How a clip is laid out in time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Frames per gait cycle.
    pub cycle_frames: usize,
    /// Seconds per cycle (whole frames).
    pub period: f64,
    /// Metres per cycle: `speed · period`.
    pub stride: f64,
}

impl Timing {
    /// The cycle rounded to whole frames at `fps`, so that the clip loops on
    /// a frame boundary; the stride follows so that the speed is exact.
    #[must_use]
    pub fn new(params: &GaitParams, fps: f64) -> Timing {
        let cycle_frames = ((params.nominal_period() * fps).round() as usize).max(8);
        let period = cycle_frames as f64 / fps;
        Timing {
            cycle_frames,
            period,
            stride: params.speed * period,
        }
    }
}

/// Where the feet land and how high the pelvis rides.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Layout {
    /// The left heel print's z relative to the pelvis at left heel strike.
    print_ahead: f64,
    /// The pelvis base height.
    height: f64,
}

/// The phase each gait's clip starts at: a quiet moment of the cycle (walk:
/// left mid-stance; run: just before left toe-off, between the swing leg's
/// fast moments), so that the loop seam falls where nothing changes abruptly.
fn start_phase(params: &GaitParams) -> f64 {
    match params.gait {
        Gait::Walk => 0.3,
        Gait::Run => params.stance - 0.05,
        Gait::Idle | Gait::Wave => 0.0,
    }
}

/// How much clip to make.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipOptions {
    /// Gait cycles in the clip.
    pub cycles: usize,
    /// Frames per second.
    pub fps: f64,
    /// The heading change over the whole clip, radians (positive: turning
    /// left, towards +X). 0 walks straight; ±2π walks a full circle, which
    /// loops without any displacement.
    pub turn: f64,
}

impl ClipOptions {
    /// A straight clip of the gait's default length at the default rate.
    #[must_use]
    pub fn straight(gait: Gait) -> ClipOptions {
        ClipOptions {
            cycles: gait.default_cycles(),
            fps: DEFAULT_FPS,
            turn: 0.0,
        }
    }
}

/// The tightest turn the generator makes, as a radius in metres.
pub const MIN_TURN_RADIUS: f64 = 1.0;

/// Generates a clip of a gait. The clip starts with the root above the
/// origin and travels at the gait's speed, along +Z or round a circle, and
/// loops: the frame after the last is the first, moved along by the clip's
/// travel (and turned by its heading change).
pub fn synthesize(params: &GaitParams, options: &ClipOptions) -> Result<Clip, SynthError> {
    let ClipOptions { cycles, fps, turn } = *options;
    if cycles == 0 || cycles > 1000 {
        return Err(SynthError::Cycles(cycles));
    }
    if !(fps.is_finite() && (10.0..=1000.0).contains(&fps)) {
        return Err(SynthError::Fps(fps));
    }
    let skeleton = Arc::new(humanoid());
    let timing = Timing::new(params, fps);
    let path = Path {
        stride: timing.stride,
        turn: turn / cycles as f64,
    };
    let radius = timing.stride * cycles as f64 / turn.abs();
    if !turn.is_finite()
        || (turn != 0.0
            && (matches!(params.gait, Gait::Idle | Gait::Wave) || radius < MIN_TURN_RADIUS))
    {
        return Err(SynthError::Turn { radius });
    }
    let lean = turn_lean(params.speed, path.turn / timing.period);
    let layout = solve_layout(params, &skeleton, &path, lean)?;
    let feet = [true, false].map(|left| FootPlan::new(params, left, layout.print_ahead, path));
    let frames = cycles * timing.cycle_frames;
    let start = start_phase(params);
    let mut model = ModelPose::new(skeleton.len());
    let mut poses = Vec::with_capacity(frames);
    let mut origin = None;
    for i in 0..frames {
        let phase = start + i as f64 / timing.cycle_frames as f64;
        let mut pose = body_pose(params, &skeleton, phase, &path, lean, layout.height);
        for (leg, plan) in feet.iter().enumerate() {
            solve_leg(
                &skeleton,
                &mut pose,
                &mut model,
                leg == 0,
                &plan.state(phase),
            )?;
        }
        let shift = *origin.get_or_insert(DVec3::new(pose.root.x, 0.0, pose.root.z));
        pose.root -= shift;
        poses.push(pose);
    }
    Ok(Clip::from_poses(skeleton, 1.0 / fps, &poses)?)
}

/// Every joint but the legs' at a phase, with the legs at a neutral start
/// (knees slightly bent so that the knee's bending plane is defined).
fn body_pose(
    params: &GaitParams,
    skeleton: &Skeleton,
    phase: f64,
    path: &Path,
    lean: Quat,
    height: f64,
) -> Pose {
    let mut pose = Pose::identity(skeleton.len());
    pose.translations.copy_from_slice(&skeleton.offsets);
    pose.translations[0] = Vec3::ZERO;
    pose.root = path.place(
        phase,
        DVec3::new(0.0, height, 0.0) + pelvis_offset(params, phase),
    );
    let frame = path.rotation(phase);
    let pelvis = frame * lean * pelvis_rotation(params, phase);
    let thorax = frame * lean * thorax_rotation(params, phase);
    let head = frame * head_rotation(params, phase);
    pose.rotations[Joint::Hips.index()] = pelvis;
    let spine = Quat::IDENTITY.slerp(pelvis.inverse() * thorax, 1.0 / 3.0);
    for j in [Joint::Spine, Joint::Spine1, Joint::Spine2] {
        pose.rotations[j.index()] = spine;
    }
    let neck = Quat::IDENTITY.slerp(thorax.inverse() * head, 0.5);
    pose.rotations[Joint::Neck.index()] = neck;
    pose.rotations[Joint::Head.index()] = neck;
    for left in [true, false] {
        set_arm(&mut pose, params, phase, left);
    }
    if params.gait == Gait::Wave {
        wave_right_arm(&mut pose, phase);
    }
    for knee in [Joint::LeftLeg, Joint::RightLeg] {
        pose.rotations[knee.index()] = Quat::from_rotation_x(5f32.to_radians());
    }
    pose
}

/// How far the relaxed arms hang out from the sides.
const ARM_ABDUCTION: f32 = 8.0 * std::f32::consts::PI / 180.0;
/// The forearm's roll from the T-pose's palm-down towards palm-in.
const FOREARM_PRONATION: f32 = 0.4;
/// The relaxed wrist's flexion.
const WRIST_FLEXION: f32 = 8.0 * std::f32::consts::PI / 180.0;

/// One arm: the clavicle lifts and protracts, the arm hangs from the T-pose
/// with a little abduction and swings about the lateral axis, the elbow
/// flexes forward, the wrist is relaxed.
fn set_arm(pose: &mut Pose, params: &GaitParams, phase: f64, left: bool) {
    let a = arm_angles(params, phase, left);
    let s = if left { 1.0 } else { -1.0 };
    let [clavicle, arm, forearm, hand] = if left {
        [
            Joint::LeftShoulder,
            Joint::LeftArm,
            Joint::LeftForeArm,
            Joint::LeftHand,
        ]
    } else {
        [
            Joint::RightShoulder,
            Joint::RightArm,
            Joint::RightForeArm,
            Joint::RightHand,
        ]
    };
    let hang = 90f32.to_radians() - ARM_ABDUCTION;
    pose.rotations[clavicle.index()] =
        Quat::from_rotation_y(-s * a.protraction) * Quat::from_rotation_z(s * a.clavicle);
    pose.rotations[arm.index()] =
        Quat::from_rotation_x(-a.shoulder) * Quat::from_rotation_z(-s * hang);
    pose.rotations[forearm.index()] =
        Quat::from_rotation_y(-s * a.elbow) * Quat::from_rotation_x(s * FOREARM_PRONATION);
    pose.rotations[hand.index()] = Quat::from_rotation_y(-s * WRIST_FLEXION);
}

/// The right arm raised for a wave: the upper arm 20° below the horizontal
/// and a little forward, the forearm up and swinging ±25° in the frontal
/// plane [`WAVE_BEATS`] times a loop, the hand following it.
fn wave_right_arm(pose: &mut Pose, phase: f64) {
    let beat = (TAU * WAVE_BEATS * phase).sin() as f32;
    pose.rotations[Joint::RightShoulder.index()] = Quat::from_rotation_z(-8f32.to_radians());
    pose.rotations[Joint::RightArm.index()] =
        Quat::from_rotation_y(-25f32.to_radians()) * Quat::from_rotation_z(20f32.to_radians());
    pose.rotations[Joint::RightForeArm.index()] =
        Quat::from_rotation_z(-(100f32 + 25.0 * beat).to_radians())
            * Quat::from_rotation_x(-FOREARM_PRONATION);
    pose.rotations[Joint::RightHand.index()] = Quat::from_rotation_z(-(12.0 * beat).to_radians());
}

/// Solves one leg onto a foot state: two-bone IK from the hip to the ankle,
/// the knee bending towards the foot's forward direction, then the foot and
/// toes set to their world pitch.
fn solve_leg(
    skeleton: &Skeleton,
    pose: &mut Pose,
    model: &mut ModelPose,
    left: bool,
    foot: &FootState,
) -> Result<(), SynthError> {
    let (hip, ankle_joint, toe) = if left {
        (Joint::LeftUpLeg, Joint::LeftFoot, Joint::LeftToeBase)
    } else {
        (Joint::RightUpLeg, Joint::RightFoot, Joint::RightToeBase)
    };
    let limb = TwoBone::new(skeleton, ankle_joint.index())
        .map_err(|e| SynthError::Internal(e.to_string()))?;
    let heading = Quat::from_rotation_y(foot.yaw);
    crate::fk::local_to_model(skeleton, pose, model);
    let hip_world = model.world_position(hip.index());
    let pole = (hip_world + foot.ankle) * 0.5 + (heading * Vec3::Z).as_dvec3();
    let report = limb.solve(skeleton, foot.ankle, pole, pose, model);
    if report.error > 1e-4 {
        return Err(SynthError::Unreachable {
            leg: if left { "left" } else { "right" },
            error: report.error,
        });
    }
    let foot_world = heading * Quat::from_rotation_x(-foot.pitch);
    let shank = model.rotations[limb.middle];
    pose.rotations[ankle_joint.index()] = (shank.inverse() * foot_world).normalize();
    pose.rotations[toe.index()] = Quat::from_rotation_x(-foot.toe_bend);
    Ok(())
}

/// The lean into a turn that balances the centripetal acceleration:
/// `tan φ = v·ω / g`, about the direction of travel (left turns lean left).
fn turn_lean(speed: f64, turn_rate: f64) -> Quat {
    let angle = (speed * turn_rate / 9.81).atan();
    Quat::from_rotation_z(-angle as f32)
}

/// Chooses where the heel lands relative to the pelvis and how high the
/// pelvis rides: the print is placed so that the leg is as long at heel
/// strike (reaching forward) as at toe-off (reaching back), and the pelvis as
/// high as lets the longest leg be `max_reach` of thigh + shank, over a cycle
/// of the actual path (a turn's outer leg reaches further).
fn solve_layout(
    params: &GaitParams,
    skeleton: &Skeleton,
    path: &Path,
    lean: Quat,
) -> Result<Layout, SynthError> {
    let reach = f64::from(params.max_reach * (THIGH + SHANK));
    let mut layout = Layout {
        print_ahead: -f64::from(HEEL_BACK),
        height: f64::from(HIP_HEIGHT),
    };
    let body = Body {
        params,
        skeleton,
        path,
        lean,
    };
    if params.gait == Gait::Idle {
        layout.height = body.max_height(layout.print_ahead, reach)?;
        return Ok(layout);
    }
    for _ in 0..4 {
        let (mut lo, mut hi) = (-path.stride, path.stride);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            let (front, back) = body.extremes(mid, layout.height);
            if front > back { hi = mid } else { lo = mid }
        }
        layout.print_ahead = 0.5 * (lo + hi);
        layout.height = body.max_height(layout.print_ahead, reach)?;
    }
    Ok(layout)
}

const LAYOUT_SAMPLES: usize = 240;

/// What the layout search needs to place the hips over a cycle.
struct Body<'a> {
    params: &'a GaitParams,
    skeleton: &'a Skeleton,
    path: &'a Path,
    lean: Quat,
}

impl Body<'_> {
    /// The left leg's longest hip-to-ankle distance with the ankle ahead of
    /// the hip and with it behind, over a cycle.
    fn extremes(&self, print: f64, height: f64) -> (f64, f64) {
        let plan = FootPlan::new(self.params, true, print, *self.path);
        let (mut front, mut back) = (0.0f64, 0.0f64);
        for k in 0..LAYOUT_SAMPLES {
            let phase = k as f64 / LAYOUT_SAMPLES as f64;
            let hip = self.hip(phase, height, Joint::LeftUpLeg);
            let ankle = plan.state(phase).ankle;
            let heading = self.path.heading(phase);
            let ahead = (ankle - hip).dot(DVec3::new(heading.sin(), 0.0, heading.cos()));
            let d = ankle.distance(hip);
            if ahead > 0.0 {
                front = front.max(d);
            } else {
                back = back.max(d);
            }
        }
        (front, back)
    }

    /// The highest pelvis base height at which both legs reach their ankles
    /// with at most `reach` of leg length.
    fn max_height(&self, print: f64, reach: f64) -> Result<f64, SynthError> {
        let mut best = f64::INFINITY;
        for (left, joint) in [(true, Joint::LeftUpLeg), (false, Joint::RightUpLeg)] {
            let plan = FootPlan::new(self.params, left, print, *self.path);
            for k in 0..LAYOUT_SAMPLES {
                let phase = k as f64 / LAYOUT_SAMPLES as f64;
                let hip = self.hip(phase, 0.0, joint);
                let ankle = plan.state(phase).ankle;
                let horizontal = DVec3::new(ankle.x - hip.x, 0.0, ankle.z - hip.z).length();
                if horizontal >= reach {
                    return Err(SynthError::Stride {
                        stride: self.path.stride,
                    });
                }
                best = best.min(ankle.y + (reach * reach - horizontal * horizontal).sqrt() - hip.y);
            }
        }
        Ok(best)
    }

    /// A hip joint's world position from the pelvis curves alone, as
    /// [`body_pose`] places it.
    fn hip(&self, phase: f64, height: f64, joint: Joint) -> DVec3 {
        let offset = DVec3::new(0.0, height, 0.0) + pelvis_offset(self.params, phase);
        let root = self.path.place(phase, offset);
        let pelvis = self.path.rotation(phase) * self.lean * pelvis_rotation(self.params, phase);
        root + (pelvis * self.skeleton.offsets[joint.index()]).as_dvec3()
    }
}
