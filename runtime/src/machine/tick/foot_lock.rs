//! Foot locking at run time: planted feet stay where they landed while the
//! animation under them blends, steers or loops.
//!
//! ```text
//!   animated toe ●─────▶ o ─────● held toe      o: the foot's offset
//!                                               (horizontal; with a yaw δ)
//!   contact begins  lock: remember the toe's world point and the foot's yaw
//!   while in contact  o = locked point − animated toe, δ = locked − animated yaw;
//!                   IK puts the ankle at toe + o − R(δ)(toe − ankle) and
//!                   turns it by δ, so the toe lands on the locked point
//!   release         the animation lifts the foot (contact ends and the toe
//!                   is off the floor), or |o| > release distance, or the
//!                   leg cannot reach the point (the ankle stops at `reach`
//!                   of the straight leg) without pulling the toe more than
//!                   DRAG_LIMIT off it: o and δ follow Bollo's quintic from
//!                   their last value and rate to zero over `blend_out`; a
//!                   foot let go on the floor steps (lifts and sets down)
//!                   on its way back
//!   swinging        a free foot moving fast is kept SWING_CLEARANCE above
//!                   its floor, so that a blend does not scuff it
//! ```
//!
//! The lock runs after blending, on the pose that leaves the tick; the
//! controller keeps the unlocked pose for its own blends, so an
//! inertialization never has to undo a lock. The knee bends towards where
//! the animation bends it (the pole is the animated knee), and the ankle is
//! never placed beyond `reach` of the straight leg, so the knee never
//! snaps straight. Only the legs are placed by forward kinematics (the chain
//! from the root to each toe), so a lock costs a few dozen quaternion
//! products. Allocation-free.

use crate::blend::decay::{polynomial, quintic_vec};
use crate::ik::Limb;
use crate::machine::definition::{FootLocking, LockedFoot};
use crate::machine::foot_contacts::knee_angle;
use crate::pose::Pose;
use crate::root_frame::{RootFrame, wrap_angle};
use crate::skeleton::Skeleton;
use glam::{DVec3, Quat, Vec3};

/// What a foot did this tick, for the event log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FootChange {
    /// It touched down and was locked.
    Locked,
    /// It was let go and fades back to the animation.
    Unlocked,
}

/// Where a foot is in its lock cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Following the animation.
    Free,
    /// Held at a world point and yaw.
    Locked {
        /// The toe's locked world position (its height follows the
        /// animation).
        point: DVec3,
        /// The foot's locked yaw.
        yaw: f32,
    },
    /// Fading back to the animation along Bollo's quintic (value, rate and
    /// zero acceleration at the release; zero value, rate and acceleration
    /// `blend_out` later).
    Releasing {
        /// Seconds since the release.
        elapsed: f32,
        /// The offset's quintic coefficients.
        curve: [Vec3; 6],
        /// The yaw's quintic coefficients (in `x`).
        yaw_curve: [Vec3; 6],
    },
}

/// One foot's lock: its phase and its offset from the animated foot, with
/// the offset's rate.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FootState {
    phase: Phase,
    /// Held toe minus animated toe, world metres (horizontal).
    offset: Vec3,
    /// Its rate, metres per second.
    offset_rate: Vec3,
    /// Held yaw minus animated yaw, radians.
    yaw: f32,
    /// Its rate, radians per second.
    yaw_rate: f32,
    /// Whether the animation had the foot in contact last tick.
    was_in_contact: bool,
    /// How high a foot let go on the ground steps while it returns to the
    /// animation (0 for one let go in the air).
    step_height: f32,
    /// The animated toe's world position last tick (for its speed).
    last_toe: Option<DVec3>,
    /// The swing clearance lift applied last tick, metres.
    lift: f32,
    /// The knee's inner angle as the last tick left it, radians.
    knee: Option<f32>,
}

impl FootState {
    /// See [`FootLocker::move_rigidly`]: world points and offsets turn and
    /// shift; yaw offsets are relative, so only a locked yaw turns.
    fn move_rigidly(&mut self, by: &RootFrame) {
        match &mut self.phase {
            Phase::Free => {}
            Phase::Locked { point, yaw } => {
                *point = by.move_point(*point);
                *yaw = wrap_angle(*yaw + by.yaw);
            }
            Phase::Releasing { curve, .. } => {
                for c in curve {
                    *c = by.move_vector(*c);
                }
            }
        }
        self.offset = by.move_vector(self.offset);
        self.offset_rate = by.move_vector(self.offset_rate);
        self.last_toe = self.last_toe.map(|p| by.move_point(p));
    }

    const FREE: FootState = FootState {
        phase: Phase::Free,
        offset: Vec3::ZERO,
        offset_rate: Vec3::ZERO,
        yaw: 0.0,
        yaw_rate: 0.0,
        was_in_contact: false,
        step_height: 0.0,
        last_toe: None,
        lift: 0.0,
        knee: None,
    };

    /// The offset the IK applies now: the held or fading offset, and during
    /// a release on the ground a step up and down, `h · 16 s²(1 − s)²` over
    /// the release's progress `s` (flat at both ends), so that the foot is
    /// lifted while it moves instead of sliding along the floor.
    fn shown_offset(&self, blend_out: f32) -> Vec3 {
        let lift = match self.phase {
            Phase::Releasing { elapsed, .. } => {
                let s = (elapsed / blend_out).clamp(0.0, 1.0);
                let bump = 4.0 * s * (1.0 - s);
                self.step_height * bump * bump
            }
            _ => 0.0,
        };
        self.offset + Vec3::Y * lift
    }
}

/// The legs as forward kinematics places them, for one foot.
#[derive(Debug, Clone, Copy)]
struct Leg {
    /// Hip, knee, ankle and toe positions, root-relative.
    hip: Vec3,
    knee: Vec3,
    ankle: Vec3,
    toe: Vec3,
    /// The hip's parent's, the hip's and the ankle's world orientations.
    hip_parent: Quat,
    hip_world: Quat,
    ankle_world: Quat,
}

/// Every foot's lock for one controller.
#[derive(Debug, Clone, PartialEq)]
pub struct FootLocker {
    feet: Vec<FootState>,
    /// The locks and releases of the last [`FootLocker::apply`], by foot.
    changes: Vec<(usize, FootChange)>,
}

impl FootLocker {
    /// A locker for `feet` feet, all free.
    #[must_use]
    pub fn new(feet: usize) -> FootLocker {
        FootLocker {
            feet: vec![FootState::FREE; feet],
            // A foot can lock and be let go again in one tick.
            changes: Vec::with_capacity(2 * feet),
        }
    }

    /// The locks and releases of the last [`FootLocker::apply`]: foot index
    /// and what happened, in foot order.
    #[must_use]
    pub fn changes(&self) -> &[(usize, FootChange)] {
        &self.changes
    }

    /// Whether foot `k` is locked now.
    #[must_use]
    pub fn is_locked(&self, k: usize) -> bool {
        matches!(self.feet[k].phase, Phase::Locked { .. })
    }

    /// The point a turn pivots on: the locked toes' world point (their
    /// midpoint when both are locked), or `None` with no foot locked.
    #[must_use]
    pub fn pivot(&self) -> Option<DVec3> {
        let (mut sum, mut n) = (DVec3::ZERO, 0.0);
        for foot in &self.feet {
            if let Phase::Locked { point, .. } = foot.phase {
                sum += point;
                n += 1.0;
            }
        }
        (n > 0.0).then(|| sum / n)
    }

    /// Moves every lock rigidly over the floor by `by`, with the character
    /// the game moved: a planted foot stays planted where it now stands.
    pub fn move_rigidly(&mut self, by: &RootFrame) {
        for foot in &mut self.feet {
            foot.move_rigidly(by);
        }
    }

    /// Writes `animated` with the locks applied into `out`, one tick of `dt`
    /// seconds on; `contact(k)` says whether the animation has foot `k` on
    /// the floor now. [`FootLocker::changes`] then lists this tick's locks
    /// and releases. Allocation-free.
    pub fn apply(
        &mut self,
        settings: &FootLocking,
        skeleton: &Skeleton,
        animated: &Pose,
        contact: impl Fn(usize) -> bool,
        dt: f32,
        out: &mut Pose,
    ) {
        out.copy_from(animated);
        self.changes.clear();
        for (k, foot) in settings.feet.iter().enumerate() {
            let leg = place_leg(skeleton, animated, foot);
            let state = &mut self.feet[k];
            let animated_toe = animated.root + leg.toe.as_dvec3();
            let ground = Ground {
                contact: contact(k),
                low: animated_toe.y - f64::from(settings.floors[k]) < f64::from(LIFT_HEIGHT),
            };
            let changes = &mut self.changes;
            state.step(settings, animated.root, &leg, ground, dt, &mut |c| {
                changes.push((k, c));
            });
            let floor = f64::from(settings.floors[k]);
            let offset = state.shown_offset(settings.blend_out)
                + Vec3::Y * state.clearance(animated_toe, floor, dt);
            let animated_knee = knee_angle(leg.hip, leg.knee, leg.ankle);
            let last_knee = state.knee.unwrap_or(animated_knee);
            let knee_jumps = (animated_knee - last_knee).abs() > KNEE_MARGIN * settings.knee_rate;
            state.knee = Some(if offset != Vec3::ZERO || state.yaw != 0.0 || knee_jumps {
                let knee = KneeLimit {
                    last: last_knee,
                    rate: KNEE_MARGIN * settings.knee_rate,
                };
                solve_leg(settings, (foot, &leg), (offset, state.yaw), knee, out)
            } else {
                animated_knee
            });
        }
    }
}

/// Metres above its floor (the lowest the foot's toe goes in any clip)
/// below which an animated toe counts as on the ground. A foot is locked
/// only where the clip says it is in contact and it is this low (not in
/// mid-air while a blend brings it down), and a locked foot is held until
/// the animation lifts it above this, even where the clip playing says it
/// is already in the air, so that a blend out of a stance lifts the foot
/// before moving it instead of sliding it along the floor.
pub const LIFT_HEIGHT: f32 = 0.03;

/// How high a foot let go on the ground steps, per metre it has to travel
/// back to the animation...
const STEP_RISE: f32 = 0.4;

/// ...and at most, in metres.
const MAX_STEP_HEIGHT: f32 = 0.06;

/// Metres a swinging toe is kept above its floor (Winter's minimum toe
/// clearance is 1.3 ± 0.5 cm, games105's walks clear 4–5 cm; 3 cm keeps a
/// partly lifted toe clear of the skating measure's 2.5 cm band too).
const SWING_CLEARANCE: f32 = 0.03;

/// The toe speed, metres per second, from which a swinging foot is kept
/// fully clear of the floor. Half a metre a second is a foot being carried,
/// not set down (a landing foot of the clips moves under a tenth of that),
/// and blends carry feet at that pace: at 1.5 m/s the locomotion
/// controller's blends slid its feet three times as much.
const SWING_SPEED: f32 = 0.5;

/// How fast the swing clearance lift may change, metres per second.
const LIFT_RATE: f32 = 0.3;

/// What the animation says about a foot this tick.
#[derive(Debug, Clone, Copy)]
struct Ground {
    /// The clip playing has the foot in contact.
    contact: bool,
    /// The animated toe is within [`LIFT_HEIGHT`] of its floor.
    low: bool,
}

impl FootState {
    /// Advances the lock one tick and updates the offset the IK applies;
    /// `changed` hears of each lock and release.
    fn step(
        &mut self,
        settings: &FootLocking,
        root: DVec3,
        leg: &Leg,
        ground: Ground,
        dt: f32,
        changed: &mut impl FnMut(FootChange),
    ) {
        let touched_down = ground.contact && ground.low && !self.was_in_contact;
        self.was_in_contact = ground.contact && ground.low;
        let animated_toe = root + leg.toe.as_dvec3();
        let animated_yaw = foot_yaw(leg);
        let locked = matches!(self.phase, Phase::Locked { .. });
        let lands = ground.contact && ground.low;
        if lands && !locked && (touched_down || self.phase == Phase::Free) {
            // Lock where the foot is shown now (animated plus whatever
            // offset is still fading), so the lock itself never moves it.
            let shown = animated_toe + self.offset.as_dvec3();
            self.phase = Phase::Locked {
                point: DVec3::new(shown.x, 0.0, shown.z),
                yaw: wrap_angle(animated_yaw + self.yaw),
            };
            changed(FootChange::Locked);
        }
        match self.phase {
            Phase::Locked { point, yaw } => {
                let offset =
                    DVec3::new(point.x - animated_toe.x, 0.0, point.z - animated_toe.z).as_vec3();
                let turn = wrap_angle(yaw - animated_yaw);
                // Past reach the IK stops the ankle on it, and the toe gives
                // a little (lifting, as a trailing foot lifts); once it would
                // give more than DRAG_LIMIT, or the foot is off the ground,
                // the foot is let go (and steps if it is on the ground).
                let reached = reachable_offset(settings, leg, offset, turn);
                let holds = (ground.contact || ground.low)
                    && offset.length() <= settings.release_distance
                    && reached.distance(offset)
                        <= if ground.low {
                            DRAG_LIMIT
                        } else {
                            AIR_DRAG_LIMIT
                        };
                if holds {
                    // What the IK can reach: past reach, the ankle stops on
                    // it and the toe with it, and that is the offset a later
                    // release fades from.
                    let offset = reached;
                    self.offset_rate = (offset - self.offset) / dt;
                    self.yaw_rate = wrap_angle(turn - self.yaw) / dt;
                    self.offset = offset;
                    self.yaw = turn;
                } else {
                    self.release(settings, ground.low);
                    changed(FootChange::Unlocked);
                    self.decay(settings, dt);
                }
            }
            Phase::Releasing { .. } => self.decay(settings, dt),
            Phase::Free => {}
        }
    }

    /// How far to raise a fast-moving foot so that its toe clears the
    /// floor by [`SWING_CLEARANCE`]: blends between two clips can bring a
    /// swinging foot lower than either clip does, and a toe brushing the
    /// floor at walking speed is what a player sees as a scuff. Full for
    /// toes moving faster than [`SWING_SPEED`], none below a third of it
    /// (a landing foot) or for a locked one, smooth in between.
    fn clearance(&mut self, animated_toe: DVec3, floor: f64, dt: f32) -> f32 {
        let last = self.last_toe.replace(animated_toe);
        let wanted = match last {
            Some(last) if !matches!(self.phase, Phase::Locked { .. }) => {
                let step = animated_toe - last;
                let speed = (step.x.hypot(step.z) / f64::from(dt)) as f32;
                let low = (floor + f64::from(SWING_CLEARANCE) - animated_toe.y) as f32;
                let t = ((speed / SWING_SPEED - 1.0 / 3.0) * 1.5).clamp(0.0, 1.0);
                low.max(0.0) * t * t * (3.0 - 2.0 * t)
            }
            _ => 0.0,
        };
        // The lift itself changes at most LIFT_RATE, so that a foot whose
        // speed jumps (a blend starting) is not jerked up or down.
        let most = LIFT_RATE * dt;
        self.lift += (wanted - self.lift).clamp(-most, most);
        self.lift
    }

    /// Lets the foot go: its offset and yaw will follow quintics from their
    /// value and rate now to zero over `blend_out`, and a foot let go on
    /// the ground steps on its way.
    fn release(&mut self, settings: &FootLocking, on_ground: bool) {
        let duration = Vec3::splat(settings.blend_out);
        let (curve, _) = quintic_vec(self.offset, self.offset_rate, Vec3::ZERO, duration, false);
        let (yaw_curve, _) = quintic_vec(
            Vec3::X * self.yaw,
            Vec3::X * self.yaw_rate,
            Vec3::ZERO,
            duration,
            false,
        );
        self.phase = Phase::Releasing {
            elapsed: 0.0,
            curve,
            yaw_curve,
        };
        self.step_height = if on_ground {
            (STEP_RISE * self.offset.length()).min(MAX_STEP_HEIGHT)
        } else {
            0.0
        };
    }

    /// One tick of a release; the foot is free (exactly the animation)
    /// once `blend_out` has passed.
    fn decay(&mut self, settings: &FootLocking, dt: f32) {
        let Phase::Releasing {
            elapsed,
            curve,
            yaw_curve,
        } = self.phase
        else {
            return;
        };
        let elapsed = elapsed + dt;
        if elapsed >= settings.blend_out {
            // Free again; what it knows of the foot's motion (its last toe,
            // its clearance lift and its knee) goes on, so nothing jumps.
            *self = FootState {
                was_in_contact: self.was_in_contact,
                last_toe: self.last_toe,
                lift: self.lift,
                knee: self.knee,
                ..FootState::FREE
            };
            return;
        }
        let duration = Vec3::splat(settings.blend_out);
        self.offset = polynomial(&curve, elapsed, duration);
        self.yaw = polynomial(&yaw_curve, elapsed, duration).x;
        self.phase = Phase::Releasing {
            elapsed,
            curve,
            yaw_curve,
        };
    }
}

/// The foot's heading: the yaw of the ankle → toe direction on the floor.
fn foot_yaw(leg: &Leg) -> f32 {
    let d = leg.toe - leg.ankle;
    d.x.atan2(d.z)
}

/// Where IK should put the ankle for a toe offset and a yaw turn.
fn ankle_target(leg: &Leg, offset: Vec3, turn: f32) -> Vec3 {
    let toe = leg.toe + offset;
    toe - Quat::from_rotation_y(turn) * (leg.toe - leg.ankle)
}

/// How far, in metres, a locked foot on the ground may be pulled off its
/// point when the leg cannot reach it before it is let go...
const DRAG_LIMIT: f32 = 0.01;

/// ...and one already off the ground (1 mm: rounding, not a pull).
const AIR_DRAG_LIMIT: f32 = 0.001;

/// The leg's straight length, hip to ankle.
fn leg_length(leg: &Leg) -> f32 {
    leg.hip.distance(leg.knee) + leg.knee.distance(leg.ankle)
}

/// How far from the hip a lock may put the ankle: `reach` of the leg's
/// straight length, or as far as the animation itself puts it where that is
/// further (a standing leg is nearly straight), so that the limit never
/// moves a foot the animation placed.
fn allowed_reach(settings: &FootLocking, leg: &Leg) -> f32 {
    (settings.reach * leg_length(leg)).max(leg.ankle.distance(leg.hip))
}

/// The toe offset the IK achieves for a wanted one: the ankle target pulled
/// back onto [`allowed_reach`] of the hip where it lies beyond, the foot
/// kept turned by `turn`.
fn reachable_offset(settings: &FootLocking, leg: &Leg, offset: Vec3, turn: f32) -> Vec3 {
    let target = ankle_target(leg, offset, turn);
    let reach = target - leg.hip;
    let allowed = allowed_reach(settings, leg);
    if reach.length() <= allowed {
        return offset;
    }
    let ankle = leg.hip + reach * (allowed / reach.length());
    ankle + Quat::from_rotation_y(turn) * (leg.toe - leg.ankle) - leg.toe
}

/// Places one leg by forward kinematics down its chain alone.
fn place_leg(skeleton: &Skeleton, pose: &Pose, foot: &LockedFoot) -> Leg {
    let mut rotation = Quat::IDENTITY;
    let mut position = Vec3::ZERO;
    let mut leg = Leg {
        hip: Vec3::ZERO,
        knee: Vec3::ZERO,
        ankle: Vec3::ZERO,
        toe: Vec3::ZERO,
        hip_parent: Quat::IDENTITY,
        hip_world: Quat::IDENTITY,
        ankle_world: Quat::IDENTITY,
    };
    for &j in &foot.chain {
        if j == foot.hip {
            leg.hip_parent = rotation;
        }
        if skeleton.parents[j].is_some() {
            position += rotation * pose.translations[j];
        }
        rotation *= pose.rotations[j];
        match j {
            _ if j == foot.hip => (leg.hip, leg.hip_world) = (position, rotation),
            _ if j == foot.knee => leg.knee = position,
            _ if j == foot.ankle => (leg.ankle, leg.ankle_world) = (position, rotation),
            _ if j == foot.toe => leg.toe = position,
            _ => {}
        }
    }
    leg
}

/// The share of the clips' fastest knee change a lock's IK may use: a
/// margin under it for the IK's rounding (the solved knee lands within a
/// few hundredths of a degree of the angle asked for).
const KNEE_MARGIN: f32 = 0.99;

/// How far a knee may move this tick: from its angle last tick by at most
/// the clips' own fastest change.
#[derive(Debug, Clone, Copy)]
struct KneeLimit {
    /// The knee's inner angle last tick, radians.
    last: f32,
    /// The most it may change in a tick, radians.
    rate: f32,
}

/// The inner knee angle of a leg of thigh `l1` and shank `l2` whose ankle
/// lies `d` from the hip (law of cosines), radians.
fn knee_for_distance(l1: f32, l2: f32, d: f32) -> f32 {
    let cos = (l1 * l1 + l2 * l2 - d * d) / (2.0 * l1 * l2);
    cos.clamp(-1.0, 1.0).acos()
}

/// The hip–ankle distance at which the knee's inner angle is `angle`.
fn distance_for_knee(l1: f32, l2: f32, angle: f32) -> f32 {
    (l1 * l1 + l2 * l2 - 2.0 * l1 * l2 * angle.cos())
        .max(0.0)
        .sqrt()
}

/// Solves one leg so that its toe lies `offset` from the animated toe and
/// the foot is turned by `turn` about the vertical: two-bone IK on
/// hip–knee–ankle (bending towards the animated knee), the ankle kept
/// within [`allowed_reach`] and the knee's change kept within `knee` (the
/// ankle then stops short on the line from the hip), then the ankle's
/// rotation turned. Returns the knee angle it left.
fn solve_leg(
    settings: &FootLocking,
    (foot, leg): (&LockedFoot, &Leg),
    (offset, turn): (Vec3, f32),
    knee: KneeLimit,
    out: &mut Pose,
) -> f32 {
    let allowed = allowed_reach(settings, leg);
    let mut target = ankle_target(leg, offset, turn);
    let reach = target - leg.hip;
    if reach.length() > allowed {
        target = leg.hip + reach * (allowed / reach.length());
    }
    let (l1, l2) = (leg.hip.distance(leg.knee), leg.knee.distance(leg.ankle));
    let d = target.distance(leg.hip).clamp((l1 - l2).abs(), l1 + l2);
    let wanted = knee_for_distance(l1, l2, d);
    let angle = wanted.clamp(knee.last - knee.rate, knee.last + knee.rate);
    if angle != wanted
        && let Some(direction) = (target - leg.hip).try_normalize()
    {
        target = leg.hip + direction * distance_for_knee(l1, l2, angle);
    }
    // The pole: the animated knee pushed out from the hip–ankle line, so
    // the knee keeps the plane the animation bends it in.
    let pole = leg.knee + (leg.knee - 0.5 * (leg.hip + leg.ankle));
    let limb = Limb {
        upper: leg.hip,
        middle: leg.knee,
        end: leg.ankle,
        upper_world: leg.hip_world,
        parent_world: leg.hip_parent,
        middle_local: out.rotations[foot.knee],
    };
    let solved = limb.solve(target, pole);
    out.rotations[foot.hip] = solved.upper_local;
    out.rotations[foot.knee] = solved.middle_local;
    let ankle_world = Quat::from_rotation_y(turn) * leg.ankle_world;
    out.rotations[foot.ankle] = (solved.middle_world.inverse() * ankle_world).normalize();
    angle
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::{ModelPose, local_to_model};
    use crate::skeleton::Skeleton;

    /// Root, hip, knee, ankle, toe: a leg 0.9 m long, knee bent forward.
    fn leg_skeleton() -> Skeleton {
        Skeleton {
            names: ["Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase"]
                .map(String::from)
                .to_vec(),
            parents: vec![None, Some(0), Some(1), Some(2), Some(3)],
            offsets: vec![
                Vec3::ZERO,
                Vec3::new(0.1, -0.05, 0.0),
                Vec3::new(0.0, -0.45, 0.0),
                Vec3::new(0.0, -0.45, 0.0),
                Vec3::new(0.0, -0.05, 0.15),
            ],
            end_sites: vec![],
            channels: vec![Default::default(); 5],
        }
    }

    fn settings() -> FootLocking {
        FootLocking {
            feet: vec![LockedFoot {
                name: "LeftToeBase".into(),
                toe: 4,
                ankle: 3,
                knee: 2,
                hip: 1,
                chain: (0..5).collect(),
            }],
            release_distance: 0.25,
            reach: 0.97,
            blend_out: 0.2,
            contacts: vec![],
            // The toe's height in `pose` at ground level: on the floor.
            floors: vec![toe(&leg_skeleton(), &pose(&leg_skeleton(), 0.0)).y as f32],
            knee_rate: 0.2,
        }
    }

    /// A pose with the root at `x` along +X, `y` above 0.95 m, knee bent
    /// by 1 rad (the ankle 88% of the leg's length from the hip).
    fn pose_at(skeleton: &Skeleton, x: f64, y: f64) -> Pose {
        let mut p = Pose::identity(skeleton.len());
        p.translations.clone_from(&skeleton.offsets);
        p.root = DVec3::new(x, 0.95 + y, 0.0);
        p.rotations[1] = Quat::from_rotation_x(-0.5);
        p.rotations[2] = Quat::from_rotation_x(1.0);
        p.rotations[3] = Quat::from_rotation_x(-0.5);
        p
    }

    /// [`pose_at`] on the ground.
    fn pose(skeleton: &Skeleton, x: f64) -> Pose {
        pose_at(skeleton, x, 0.0)
    }

    fn toe(skeleton: &Skeleton, pose: &Pose) -> DVec3 {
        let mut model = ModelPose::new(skeleton.len());
        local_to_model(skeleton, pose, &mut model);
        model.world_position(4)
    }

    #[test]
    fn a_locked_foot_stays_put_while_the_body_moves_then_fades_back() {
        let skeleton = leg_skeleton();
        let settings = settings();
        let mut locker = FootLocker::new(1);
        let mut out = Pose::identity(5);
        let mut changes = Vec::new();
        let dt = 1.0 / 60.0;
        let mut locked_at = None;
        for tick in 0..20 {
            let animated = pose(&skeleton, 0.004 * f64::from(tick));
            locker.apply(&settings, &skeleton, &animated, |_| true, dt, &mut out);
            changes.extend(locker.changes().iter().map(|&(k, c)| (tick, k, c)));
            let held = toe(&skeleton, &out);
            let at = *locked_at.get_or_insert(held);
            assert!(
                (held.x - at.x).abs() < 1e-3 && (held.z - at.z).abs() < 1e-3,
                "tick {tick}: toe at {held}, locked at {at}"
            );
        }
        assert_eq!(changes, vec![(0, 0, FootChange::Locked)]);
        // Contact ends and the animation lifts the foot, a centimetre a
        // tick: the foot leaves its point without a jump and is back on the
        // animated foot once `blend_out` has passed.
        let mut last = toe(&skeleton, &out);
        let lift = |tick: i32| 0.01 * f64::from(tick - 19);
        for tick in 20..40 {
            let animated = pose_at(&skeleton, 0.004 * f64::from(tick), lift(tick));
            locker.apply(&settings, &skeleton, &animated, |_| false, dt, &mut out);
            changes.extend(locker.changes().iter().map(|&(k, c)| (tick, k, c)));
            let now = toe(&skeleton, &out);
            assert!(
                now.distance(last) < 0.03,
                "tick {tick}: stepped {}",
                now.distance(last)
            );
            last = now;
        }
        assert_eq!(changes[1].2, FootChange::Unlocked);
        assert!(
            changes[1].0 <= 23,
            "let go once the toe is {LIFT_HEIGHT} m up: {changes:?}"
        );
        assert_eq!(
            out,
            pose_at(&skeleton, 0.156, lift(39)),
            "free again: exactly the animation"
        );
    }

    #[test]
    fn a_lock_that_would_stretch_the_leg_lets_go_before_the_knee_locks() {
        let skeleton = leg_skeleton();
        let settings = settings();
        let mut locker = FootLocker::new(1);
        let mut out = Pose::identity(5);
        let mut released = None;
        for tick in 0..60 {
            // The body runs away at 3 cm a tick while the foot is held.
            let animated = pose(&skeleton, 0.03 * f64::from(tick));
            locker.apply(
                &settings,
                &skeleton,
                &animated,
                |_| true,
                1.0 / 60.0,
                &mut out,
            );
            if locker
                .changes()
                .iter()
                .any(|&(_, c)| c == FootChange::Unlocked)
            {
                released.get_or_insert(tick);
            }
            let mut model = ModelPose::new(5);
            local_to_model(&skeleton, &out, &mut model);
            let (hip, ankle) = (model.positions[1], model.positions[3]);
            assert!(
                hip.distance(ankle) <= 0.97 * 0.9 + 1e-4,
                "tick {tick}: leg stretched to {}",
                hip.distance(ankle)
            );
        }
        assert!(released.is_some(), "the lock must let go");
    }
}
