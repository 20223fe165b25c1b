//! Motion features of a clip, computed once at load into contiguous arrays.
//!
//! ```text
//!   per joint and frame   world velocity, root-frame velocity,
//!                         angular velocity (world)
//!   per frame             root frame (origin on the floor + yaw),
//!                         root velocity / speed / turning rate in the
//!                         character's own frame, predicted and actual
//!                         root position and facing T seconds ahead
//!   per foot and frame    contact (height and speed with hysteresis)
//! ```
//!
//! **Derivatives** are finite differences that stay second-order accurate
//! everywhere:
//!
//! ```text
//!   inside           v_f = (x_{f+1} − x_{f−1}) / 2dt
//!   first frame      v_0 = (4(x_1 − x_0) − (x_2 − x_0)) / 2dt
//!   last frame       the same, mirrored (dt → −dt, frames n−1, n−2, n−3)
//!   looping clips    central everywhere: frame 0's previous frame is
//!                    frame n−2 moved back one cycle of root travel, frame
//!                    n−1's next is frame 1 moved on one cycle
//! ```
//!
//! A "difference" of rotations is the rotation vector of `q_b · q_a⁻¹`
//! ([`scaled_angle_axis`], sign corrected so it is the shorter way), so
//! angular velocities are in radians per second about world axes, and
//! turning rates are the same thing about +Y.

use crate::body_parts::BodyPart;
use crate::clip::Clip;
use crate::fk::{ModelPose, local_to_model};
use crate::interp::scaled_angle_axis;
use crate::pose::Pose;
use crate::root_frame::{RootFrame, wrap_angle};
use crate::sampling::{FrameRef, Wrap, cycle_displacement, frame_ref};
use glam::{DVec3, Quat, Vec3};

/// Which side of the body a foot is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The character's left.
    Left,
    /// The character's right.
    Right,
}

impl Side {
    /// The side a joint name says: `left…`/`l` + capital (`lAnkle`) /
    /// `…_l` / `…left…` for left, and the same with r for right.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Side> {
        let lower = name.to_ascii_lowercase();
        let second_upper = name.chars().nth(1).is_some_and(|c| c.is_ascii_uppercase());
        let says = |word: &str, letter: char| {
            lower.contains(word)
                || (lower.starts_with(letter) && second_upper)
                || lower.ends_with(&format!("_{letter}"))
        };
        match (says("left", 'l'), says("right", 'r')) {
            (true, false) => Some(Side::Left),
            (false, true) => Some(Side::Right),
            _ => None,
        }
    }
}

/// The body parts whose joints count as feet without configuration: the
/// ankles and toes of [`BodyPart::names`] (games105, CMU, Edinburgh,
/// Bandai), so that one table names feet everywhere.
pub const KNOWN_FEET: [BodyPart; 4] = [
    BodyPart::LeftFoot,
    BodyPart::LeftToe,
    BodyPart::RightFoot,
    BodyPart::RightToe,
];

/// A joint whose ground contact is tracked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Foot {
    /// The joint index.
    pub joint: usize,
    /// Which side it is on.
    pub side: Side,
}

/// Why features could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FeatureError {
    /// A configured foot name is not a joint of the skeleton.
    #[error("no joint named {0:?} to use as a foot")]
    UnknownFoot(String),
    /// A configured foot's side cannot be told from its name.
    #[error("cannot tell which side foot {0:?} is on (name it left…/l…/…_L or right…)")]
    FootSide(String),
    /// The clip has no frames.
    #[error("the clip has no frames")]
    Empty,
}

/// Finds the feet: the configured names, or else every joint named in
/// the parts of [`KNOWN_FEET`] (matched case-insensitively), in joint order.
///
/// # Errors
/// If a configured name is not a joint or its side is not clear.
pub fn find_feet(
    skeleton: &crate::Skeleton,
    names: Option<&[String]>,
) -> Result<Vec<Foot>, FeatureError> {
    match names {
        Some(names) => names
            .iter()
            .map(|name| {
                let joint = skeleton
                    .find(name)
                    .ok_or_else(|| FeatureError::UnknownFoot(name.clone()))?;
                let side =
                    Side::from_name(name).ok_or_else(|| FeatureError::FootSide(name.clone()))?;
                Ok(Foot { joint, side })
            })
            .collect(),
        None => Ok((0..skeleton.len())
            .filter(|&j| {
                KNOWN_FEET
                    .iter()
                    .flat_map(|part| part.names())
                    .any(|k| k.eq_ignore_ascii_case(skeleton.names[j].trim()))
            })
            .filter_map(|j| Side::from_name(&skeleton.names[j]).map(|side| Foot { joint: j, side }))
            .collect()),
    }
}

/// Contact thresholds, in the clip's units (and units per second). A foot
/// goes down when it is below `height_on` **and** slower than `speed_on`,
/// and comes up only when it rises above `height_off` **or** moves faster
/// than `speed_off`. The gap between the on and off values is the
/// hysteresis that stops a contact flickering on a noisy frame.
///
/// Heights are measured above the lowest point that joint reaches in the
/// clip, so ankle joints (which stand above the sole) and floors that are
/// not at y = 0 both work.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactThresholds {
    /// Below this height a slow foot touches down.
    pub height_on: f32,
    /// Above this height a foot lifts off.
    pub height_off: f32,
    /// Below this speed a low foot touches down.
    pub speed_on: f32,
    /// Above this speed a foot lifts off.
    pub speed_off: f32,
}

impl ContactThresholds {
    /// Thresholds scaled to a character `size` tall (the vertical extent of
    /// its joints, about 1.4 m for a 1.6 m person): on below 3% of it and
    /// 0.4 sizes per second, off above 5% or 0.7 sizes per second. For a
    /// 1.4 m extent that is 4 cm / 0.56 m/s on and 7 cm / 1 m/s off.
    #[must_use]
    pub fn for_size(size: f32) -> ContactThresholds {
        ContactThresholds {
            height_on: 0.03 * size,
            height_off: 0.05 * size,
            speed_on: 0.4 * size,
            speed_off: 0.7 * size,
        }
    }
}

/// What to compute and how.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureConfig {
    /// Whether the clip loops (derivatives across the seam) or clamps.
    pub wrap: Wrap,
    /// The hips' forward axis in their own frame (+Z for most rigs).
    pub forward: Vec3,
    /// How far ahead to predict the root, in seconds (rounded to frames).
    pub horizon: f64,
    /// Foot joints by name; `None` finds them from [`KNOWN_FEET`].
    pub feet: Option<Vec<String>>,
    /// Contact thresholds; `None` scales [`ContactThresholds::for_size`] to
    /// the clip's first frame.
    pub contact: Option<ContactThresholds>,
}

impl Default for FeatureConfig {
    fn default() -> FeatureConfig {
        FeatureConfig {
            wrap: Wrap::Clamp,
            forward: Vec3::Z,
            horizon: 0.5,
            feet: None,
            contact: None,
        }
    }
}

/// The root's position and facing some time ahead, in the character's
/// current frame (x to its left, z ahead; y is 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuturePoint {
    /// Where the root frame's origin will be.
    pub position: Vec3,
    /// How far it will have turned, in radians (positive towards +X, i.e.
    /// left for a character facing +Z in a right-handed Y-up world).
    pub yaw: f32,
}

/// Every feature of one clip. Per-joint arrays are frame-major
/// (`frames × joints`), per-foot arrays `frames × feet`.
#[derive(Debug, Clone, PartialEq)]
pub struct ClipFeatures {
    /// Number of frames.
    pub frames: usize,
    /// Number of joints.
    pub joints: usize,
    /// Seconds between frames.
    pub frame_time: f64,
    /// World root position per frame (the clip's root joint).
    pub roots: Vec<DVec3>,
    /// Joint positions relative to `roots`, per frame and joint.
    pub positions: Vec<Vec3>,
    /// World velocity per frame and joint (units per second).
    pub world_velocities: Vec<Vec3>,
    /// The world velocity expressed in that frame's root frame.
    pub local_velocities: Vec<Vec3>,
    /// World angular velocity per frame and joint (rad/s, about world axes).
    pub angular_velocities: Vec<Vec3>,
    /// The character's root frame per frame.
    pub root_frames: Vec<RootFrame>,
    /// Velocity of the root frame's origin in the character's own frame.
    pub root_velocities: Vec<Vec3>,
    /// `|root_velocities|`: ground speed.
    pub root_speeds: Vec<f32>,
    /// Rate of change of the facing yaw, rad/s.
    pub turning_rates: Vec<f32>,
    /// The horizon used for the predictions, in seconds (whole frames).
    pub horizon: f64,
    /// Predicted root at +horizon by extrapolation: `v·T` and `ω·T`.
    pub future_extrapolated: Vec<FuturePoint>,
    /// The clip's actual root at +horizon, where the clip reaches that far
    /// (always, for a looping clip).
    pub future_actual: Vec<Option<FuturePoint>>,
    /// The tracked feet.
    pub feet: Vec<Foot>,
    /// The thresholds used for contacts.
    pub contact_thresholds: ContactThresholds,
    /// Whether each foot is on the ground, per frame and foot.
    pub contacts: Vec<bool>,
}

impl ClipFeatures {
    /// A joint's world position at a frame.
    #[must_use]
    pub fn world_position(&self, frame: usize, joint: usize) -> DVec3 {
        self.roots[frame] + self.positions[frame * self.joints + joint].as_dvec3()
    }

    /// The contacts of one frame, one per foot.
    #[must_use]
    pub fn frame_contacts(&self, frame: usize) -> &[bool] {
        let n = self.feet.len();
        &self.contacts[frame * n..(frame + 1) * n]
    }
}

/// Which frames a derivative at one frame uses.
enum Stencil {
    /// `(x_next − x_prev) / 2dt`.
    Central(FrameRef, FrameRef),
    /// `(4(x_1 − x_0) − (x_2 − x_0)) / (2·sign·dt)`: one-sided, second order.
    OneSided([FrameRef; 3], f32),
    /// `(x_1 − x_0) / dt`, for two-frame clips.
    Two(FrameRef, FrameRef),
    /// A one-frame clip: zero.
    Still,
}

/// The stencil for the derivative at `frame`.
fn stencil(clip: &Clip, frame: usize, wrap: Wrap, cycle: DVec3) -> Stencil {
    let n = clip.frame_count();
    let at = |f: isize| frame_ref(clip, f, wrap, cycle);
    let f = frame as isize;
    match (n, wrap) {
        (1, _) => Stencil::Still,
        (2, _) => Stencil::Two(at(0), at(1)),
        (_, Wrap::Loop) => Stencil::Central(at(f - 1), at(f + 1)),
        _ if frame == 0 => Stencil::OneSided([at(0), at(1), at(2)], 1.0),
        _ if frame == n - 1 => Stencil::OneSided([at(f), at(f - 1), at(f - 2)], -1.0),
        _ => Stencil::Central(at(f - 1), at(f + 1)),
    }
}

/// The derivative at one frame from a difference function
/// `diff(a, b) ≈ x(b) − x(a)`.
fn derivative(s: &Stencil, dt: f32, diff: impl Fn(FrameRef, FrameRef) -> Vec3) -> Vec3 {
    match s {
        Stencil::Central(p, n) => diff(*p, *n) / (2.0 * dt),
        Stencil::OneSided([a, b, c], sign) => {
            (4.0 * diff(*a, *b) - diff(*a, *c)) / (2.0 * sign * dt)
        }
        Stencil::Two(a, b) => diff(*a, *b) / dt,
        Stencil::Still => Vec3::ZERO,
    }
}

/// Forward kinematics over every frame: root-relative positions and world
/// orientations, frame-major.
fn model_arrays(clip: &Clip) -> (Vec<Vec3>, Vec<Quat>) {
    let joints = clip.joint_count();
    let mut positions = Vec::with_capacity(clip.frame_count() * joints);
    let mut rotations = Vec::with_capacity(clip.frame_count() * joints);
    let mut pose = Pose::identity(joints);
    let mut model = ModelPose::new(joints);
    for f in 0..clip.frame_count() {
        clip.write_pose(f, &mut pose);
        local_to_model(clip.skeleton(), &pose, &mut model);
        positions.extend_from_slice(&model.positions);
        rotations.extend_from_slice(&model.rotations);
    }
    (positions, rotations)
}

/// Computes every feature of a clip (see the module docs).
///
/// # Errors
/// If the clip is empty or the configured feet are not usable.
pub fn compute(clip: &Clip, config: &FeatureConfig) -> Result<ClipFeatures, FeatureError> {
    let frames = clip.frame_count();
    if frames == 0 {
        return Err(FeatureError::Empty);
    }
    let joints = clip.joint_count();
    let dt = clip.frame_time() as f32;
    let wrap = config.wrap;
    let cycle = if wrap == Wrap::Loop {
        cycle_displacement(clip)
    } else {
        DVec3::ZERO
    };
    let (positions, orientations) = model_arrays(clip);
    let world = |r: FrameRef, j: usize| {
        clip.root_position(r.index) + r.root_offset + positions[r.index * joints + j].as_dvec3()
    };
    let hips = clip.skeleton().hips();
    let root_frames: Vec<RootFrame> = (0..frames)
        .map(|f| {
            let r = FrameRef {
                index: f,
                root_offset: DVec3::ZERO,
            };
            RootFrame::from_hips(
                world(r, hips),
                orientations[f * joints + hips],
                config.forward,
            )
        })
        .collect();
    let mut features = ClipFeatures {
        frames,
        joints,
        frame_time: clip.frame_time(),
        roots: clip.root_positions().to_vec(),
        positions: Vec::new(),
        world_velocities: Vec::with_capacity(frames * joints),
        local_velocities: Vec::with_capacity(frames * joints),
        angular_velocities: Vec::with_capacity(frames * joints),
        root_frames: Vec::new(),
        root_velocities: Vec::with_capacity(frames),
        root_speeds: Vec::with_capacity(frames),
        turning_rates: Vec::with_capacity(frames),
        horizon: 0.0,
        future_extrapolated: Vec::new(),
        future_actual: Vec::new(),
        feet: find_feet(clip.skeleton(), config.feet.as_deref())?,
        contact_thresholds: ContactThresholds::for_size(1.0),
        contacts: Vec::new(),
    };
    for f in 0..frames {
        let s = stencil(clip, f, wrap, cycle);
        let frame = &root_frames[f];
        for j in 0..joints {
            let v = derivative(&s, dt, |a, b| (world(b, j) - world(a, j)).as_vec3());
            let w = derivative(&s, dt, |a, b| {
                let qa = orientations[a.index * joints + j];
                scaled_angle_axis(orientations[b.index * joints + j] * qa.inverse())
            });
            features.world_velocities.push(v);
            features.local_velocities.push(frame.vector_to_local(v));
            features.angular_velocities.push(w);
        }
        let origin = |r: FrameRef| root_frames[r.index].origin + r.root_offset;
        let v = derivative(&s, dt, |a, b| (origin(b) - origin(a)).as_vec3());
        let turn = derivative(&s, dt, |a, b| {
            Vec3::Y * wrap_angle(root_frames[b.index].yaw - root_frames[a.index].yaw)
        });
        let local = frame.vector_to_local(v);
        features.root_velocities.push(local);
        features.root_speeds.push(local.length());
        features.turning_rates.push(turn.y);
    }
    features.positions = positions;
    features.root_frames = root_frames;
    predict_future(clip, config, cycle, &mut features);
    find_contacts(config, &mut features);
    Ok(features)
}

/// Fills the predicted and actual root `horizon` seconds ahead.
fn predict_future(clip: &Clip, config: &FeatureConfig, cycle: DVec3, out: &mut ClipFeatures) {
    let ahead = (config.horizon / clip.frame_time()).round().max(0.0) as usize;
    let horizon = ahead as f64 * clip.frame_time();
    out.horizon = horizon;
    let t = horizon as f32;
    for f in 0..out.frames {
        out.future_extrapolated.push(FuturePoint {
            position: out.root_velocities[f] * t,
            yaw: out.turning_rates[f] * t,
        });
        let now = out.root_frames[f];
        let reaches = config.wrap == Wrap::Loop || f + ahead < out.frames;
        out.future_actual.push(reaches.then(|| {
            let r = frame_ref(clip, (f + ahead) as isize, config.wrap, cycle);
            let then = out.root_frames[r.index];
            FuturePoint {
                position: now.point_to_local(then.origin + r.root_offset),
                yaw: then.relative_yaw(&now),
            }
        }));
    }
}

/// The vertical extent of a frame's joints: the character's size, for
/// default thresholds.
fn body_size(features: &ClipFeatures, frame: usize) -> f32 {
    let ys = (0..features.joints).map(|j| features.positions[frame * features.joints + j].y);
    let (lo, hi) = ys.fold((f32::MAX, f32::MIN), |(lo, hi), y| (lo.min(y), hi.max(y)));
    (hi - lo).max(f32::EPSILON)
}

/// Fills the foot contacts with hysteresis (see [`ContactThresholds`]).
fn find_contacts(config: &FeatureConfig, out: &mut ClipFeatures) {
    let thresholds = config
        .contact
        .unwrap_or_else(|| ContactThresholds::for_size(body_size(out, 0)));
    out.contact_thresholds = thresholds;
    let feet = out.feet.len();
    let mut contacts = vec![false; out.frames * feet];
    for (k, foot) in out.feet.iter().enumerate() {
        let height = |f: usize| out.world_position(f, foot.joint).y;
        let floor = (0..out.frames).map(height).fold(f64::MAX, f64::min);
        let mut down = false;
        for f in 0..out.frames {
            let h = (height(f) - floor) as f32;
            let speed = out.world_velocities[f * out.joints + foot.joint].length();
            down = if down {
                h <= thresholds.height_off && speed <= thresholds.speed_off
            } else {
                h < thresholds.height_on && speed < thresholds.speed_on
            };
            contacts[f * feet + k] = down;
        }
    }
    out.contacts = contacts;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::tests::{chain, wavy_clip};
    use std::sync::Arc;

    #[test]
    fn velocities_are_exact_for_quadratic_motion_at_the_ends() {
        // Root moving with constant acceleration: x = t², so v = 2t.
        let dt = 0.1;
        let roots: Vec<DVec3> = (0..6)
            .map(|f| {
                let t = f as f64 * dt;
                DVec3::new(t * t, 1.0, 3.0 * t)
            })
            .collect();
        let clip = Clip::new(chain(2), dt, roots, vec![Quat::IDENTITY; 12], None).unwrap();
        let feats = compute(&clip, &FeatureConfig::default()).unwrap();
        for f in 0..6 {
            let t = f as f32 * dt as f32;
            let v = feats.world_velocities[f * 2];
            assert!(
                v.abs_diff_eq(Vec3::new(2.0 * t, 0.0, 3.0), 1e-4),
                "frame {f}: {v}"
            );
        }
    }

    #[test]
    fn angular_velocity_of_constant_spin() {
        let dt = 1.0 / 30.0;
        let rate = 2.0f32; // rad/s about +X
        let rots: Vec<Quat> = (0..10)
            .flat_map(|f| {
                [
                    Quat::from_rotation_x(rate * f as f32 * dt as f32),
                    Quat::IDENTITY,
                ]
            })
            .collect();
        // Flip the sign of every other frame: the same rotations.
        let rots: Vec<Quat> = rots
            .iter()
            .enumerate()
            .map(|(i, q)| if i % 4 == 0 { -*q } else { *q })
            .collect();
        let clip = Clip::new(chain(2), dt, vec![DVec3::ZERO; 10], rots, None).unwrap();
        let feats = compute(&clip, &FeatureConfig::default()).unwrap();
        for f in 0..10 {
            for j in 0..2 {
                let w = feats.angular_velocities[f * 2 + j];
                assert!(
                    w.abs_diff_eq(Vec3::X * rate, 1e-3),
                    "frame {f} joint {j}: {w}"
                );
            }
        }
    }

    #[test]
    fn loop_seam_velocity_matches_interior() {
        let clip = wavy_clip(4, 61, 60.0, 60.0, 1.2);
        let config = FeatureConfig {
            wrap: Wrap::Loop,
            ..FeatureConfig::default()
        };
        let feats = compute(&clip, &config).unwrap();
        // Frames 0 and n−1 are the same pose one cycle apart: same velocity.
        let n = clip.frame_count();
        for j in 0..4 {
            let a = feats.world_velocities[j];
            let b = feats.world_velocities[(n - 1) * 4 + j];
            assert!(a.abs_diff_eq(b, 1e-4), "joint {j}: {a} vs {b}");
        }
        assert!((feats.root_speeds[0] - feats.root_speeds[n - 1]).abs() < 1e-4);
        assert!(feats.future_actual.iter().all(Option::is_some));
    }

    #[test]
    fn root_speed_turning_and_future_of_a_circle() {
        // Hips walking a circle of radius 2 at 1 rad/s, facing along the path.
        let dt = 1.0 / 60.0;
        let frames = 120;
        let mut roots = Vec::new();
        let mut rots = Vec::new();
        for f in 0..frames {
            let a = f as f64 * dt;
            roots.push(DVec3::new(2.0 * a.cos(), 0.9, 2.0 * a.sin()));
            // Tangent direction (−sin a, 0, cos a) is yaw = atan2(−sin a, cos a) = −a.
            rots.push(Quat::from_rotation_y(-a as f32));
        }
        let clip = Clip::new(chain(1), dt, roots, rots, None).unwrap();
        let feats = compute(&clip, &FeatureConfig::default()).unwrap();
        for f in 0..frames {
            assert!((feats.root_speeds[f] - 2.0).abs() < 1e-3);
            assert!((feats.turning_rates[f] + 1.0).abs() < 1e-3);
            // Moving straight ahead in its own frame.
            assert!(feats.root_velocities[f].x.abs() < 1e-3);
        }
        let half = feats.future_actual[0].unwrap();
        assert!((half.yaw + 0.5).abs() < 1e-4);
        assert!((half.position.length() - 2.0 * 2.0 * (0.25f32).sin()).abs() < 1e-4);
        assert!(feats.future_actual[frames - 1].is_none());
        let simple = feats.future_extrapolated[0];
        assert!((simple.position.z - 1.0).abs() < 1e-3);
    }

    #[test]
    fn contacts_have_hysteresis() {
        // One foot bobbing: low and still, then rising, then noisy near the
        // on-threshold.
        let skeleton = Arc::new(crate::Skeleton {
            names: vec!["Hips".into(), "LeftFoot".into()],
            ..(*chain(2)).clone()
        });
        let heights = [
            0.0, 0.0, 0.0, 0.031, 0.0, 0.2, 0.4, 0.2, 0.045, 0.04, 0.045, 0.0,
        ];
        let roots = heights
            .iter()
            .map(|h| DVec3::new(0.0, *h - 0.1, 0.0))
            .collect();
        let clip = Clip::new(skeleton, 1.0, roots, vec![Quat::IDENTITY; 24], None).unwrap();
        let config = FeatureConfig {
            contact: Some(ContactThresholds {
                height_on: 0.03,
                height_off: 0.05,
                speed_on: 10.0,
                speed_off: 10.0,
            }),
            ..FeatureConfig::default()
        };
        let feats = compute(&clip, &config).unwrap();
        assert_eq!(
            feats.feet,
            vec![Foot {
                joint: 1,
                side: Side::Left
            }]
        );
        let got: Vec<bool> = feats.contacts.clone();
        // Stays down through the 3.1 cm blip; stays up through the 4–4.5 cm wobble.
        let want = [
            true, true, true, true, true, false, false, false, false, false, false, true,
        ];
        assert_eq!(got, want);
    }

    #[test]
    fn side_from_names() {
        for (n, s) in [
            ("lAnkle", Some(Side::Left)),
            ("rToeJoint", Some(Side::Right)),
            ("LeftToeBase", Some(Side::Left)),
            ("Foot_R", Some(Side::Right)),
            ("Hips", None),
        ] {
            assert_eq!(Side::from_name(n), s, "{n}");
        }
    }
}
