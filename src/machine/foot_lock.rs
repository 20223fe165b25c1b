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
//!   release         contact ends, or |o| > release distance, or the ankle
//!                   would lie beyond `reach` of the straight leg:
//!                   o and δ decay to zero (a critically damped spring from
//!                   their last value and rate) over `blend_out`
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

use super::definition::{FootLocking, LockedFoot};
use crate::ik::Limb;
use crate::pose::Pose;
use crate::root_frame::wrap_angle;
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
    /// Fading back to the animation, for this many seconds so far.
    Releasing {
        /// Seconds since the release.
        elapsed: f32,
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
}

impl FootState {
    const FREE: FootState = FootState {
        phase: Phase::Free,
        offset: Vec3::ZERO,
        offset_rate: Vec3::ZERO,
        yaw: 0.0,
        yaw_rate: 0.0,
        was_in_contact: false,
    };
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
}

impl FootLocker {
    /// A locker for `feet` feet, all free.
    #[must_use]
    pub fn new(feet: usize) -> FootLocker {
        FootLocker {
            feet: vec![FootState::FREE; feet],
        }
    }

    /// Whether foot `k` is locked now.
    #[must_use]
    pub fn is_locked(&self, k: usize) -> bool {
        matches!(self.feet[k].phase, Phase::Locked { .. })
    }

    /// Writes `animated` with the locks applied into `out`, one tick of `dt`
    /// seconds on; `contact(k)` says whether the animation has foot `k` on
    /// the floor now. `changed` hears of every lock and release.
    /// Allocation-free.
    pub fn apply(
        &mut self,
        settings: &FootLocking,
        skeleton: &Skeleton,
        animated: &Pose,
        contact: impl Fn(usize) -> bool,
        dt: f32,
        out: &mut Pose,
        mut changed: impl FnMut(usize, FootChange),
    ) {
        crate::blend::copy_pose(animated, out);
        for (k, foot) in settings.feet.iter().enumerate() {
            let leg = place_leg(skeleton, animated, foot);
            let state = &mut self.feet[k];
            let in_contact = contact(k);
            if let Some(change) = state.step(settings, animated.root, &leg, in_contact, dt) {
                changed(k, change);
            }
            if state.offset != Vec3::ZERO || state.yaw != 0.0 {
                solve_leg(settings, foot, &leg, state.offset, state.yaw, out);
            }
        }
    }
}

impl FootState {
    /// Advances the lock one tick and updates the offset the IK applies.
    fn step(
        &mut self,
        settings: &FootLocking,
        root: DVec3,
        leg: &Leg,
        in_contact: bool,
        dt: f32,
    ) -> Option<FootChange> {
        let touched_down = in_contact && !self.was_in_contact;
        self.was_in_contact = in_contact;
        let animated_toe = root + leg.toe.as_dvec3();
        let animated_yaw = foot_yaw(leg);
        let mut change = None;
        if in_contact && (touched_down || self.phase == Phase::Free) {
            // Lock where the foot is shown now (animated plus whatever
            // offset is still fading), so the lock itself never moves it.
            let shown = animated_toe + self.offset.as_dvec3();
            self.phase = Phase::Locked {
                point: DVec3::new(shown.x, 0.0, shown.z),
                yaw: wrap_angle(animated_yaw + self.yaw),
            };
            change = Some(FootChange::Locked);
        }
        match self.phase {
            Phase::Locked { point, yaw } => {
                let offset =
                    DVec3::new(point.x - animated_toe.x, 0.0, point.z - animated_toe.z).as_vec3();
                let turn = wrap_angle(yaw - animated_yaw);
                let holds = in_contact
                    && offset.length() <= settings.release_distance
                    && within_reach(settings, leg, offset, turn);
                if holds {
                    self.offset_rate = (offset - self.offset) / dt;
                    self.yaw_rate = wrap_angle(turn - self.yaw) / dt;
                    self.offset = offset;
                    self.yaw = turn;
                } else {
                    self.phase = Phase::Releasing { elapsed: 0.0 };
                    change = Some(FootChange::Unlocked);
                    self.decay(settings, dt);
                }
            }
            Phase::Releasing { .. } => self.decay(settings, dt),
            Phase::Free => {}
        }
        change
    }

    /// One tick of the release: the offset and yaw decay as a critically
    /// damped spring whose halflife is a sixth of `blend_out`, and are zero
    /// from `blend_out` on (by then 0.2% of the offset is left).
    fn decay(&mut self, settings: &FootLocking, dt: f32) {
        let Phase::Releasing { elapsed } = self.phase else {
            return;
        };
        let elapsed = elapsed + dt;
        if elapsed >= settings.blend_out {
            *self = FootState {
                was_in_contact: self.was_in_contact,
                ..FootState::FREE
            };
            return;
        }
        let halflife = settings.blend_out / 6.0;
        (self.offset, self.offset_rate) = spring_decay(self.offset, self.offset_rate, halflife, dt);
        (self.yaw, self.yaw_rate) = spring_decay_scalar(self.yaw, self.yaw_rate, halflife, dt);
        self.phase = Phase::Releasing { elapsed };
    }
}

/// A critically damped spring toward zero, advanced exactly by `dt`:
/// with `y = 2 ln 2 / h` and `j = v + y x`,
/// `x' = e^{−y dt} (x + j dt)`, `v' = e^{−y dt} (v − y j dt)`.
fn spring_decay(x: Vec3, v: Vec3, halflife: f32, dt: f32) -> (Vec3, Vec3) {
    let y = 2.0 * std::f32::consts::LN_2 / halflife;
    let j = v + y * x;
    let e = (-y * dt).exp();
    (e * (x + j * dt), e * (v - y * dt * j))
}

/// [`spring_decay`] for one number.
fn spring_decay_scalar(x: f32, v: f32, halflife: f32, dt: f32) -> (f32, f32) {
    let (x, v) = spring_decay(Vec3::new(x, 0.0, 0.0), Vec3::new(v, 0.0, 0.0), halflife, dt);
    (x.x, v.x)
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

/// Whether the ankle target lies within `reach` of the leg's straight
/// length.
fn within_reach(settings: &FootLocking, leg: &Leg, offset: Vec3, turn: f32) -> bool {
    let length = leg.hip.distance(leg.knee) + leg.knee.distance(leg.ankle);
    ankle_target(leg, offset, turn).distance(leg.hip) <= settings.reach * length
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

/// Solves one leg so that its toe lies `offset` from the animated toe and
/// the foot is turned by `turn` about the vertical: two-bone IK on
/// hip–knee–ankle (bending towards the animated knee), the ankle kept
/// within `reach` of the straight leg, then the ankle's rotation turned.
fn solve_leg(
    settings: &FootLocking,
    foot: &LockedFoot,
    leg: &Leg,
    offset: Vec3,
    turn: f32,
    out: &mut Pose,
) {
    let length = leg.hip.distance(leg.knee) + leg.knee.distance(leg.ankle);
    let mut target = ankle_target(leg, offset, turn);
    let reach = target - leg.hip;
    if reach.length() > settings.reach * length {
        target = leg.hip + reach * (settings.reach * length / reach.length());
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
        }
    }

    /// A pose with the root at `x` along +X, knee bent by 0.4 rad.
    fn pose(skeleton: &Skeleton, x: f64) -> Pose {
        let mut p = Pose::identity(skeleton.len());
        p.translations.clone_from(&skeleton.offsets);
        p.root = DVec3::new(x, 0.95, 0.0);
        p.rotations[1] = Quat::from_rotation_x(-0.2);
        p.rotations[2] = Quat::from_rotation_x(0.4);
        p.rotations[3] = Quat::from_rotation_x(-0.2);
        p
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
            let animated = pose(&skeleton, 0.01 * f64::from(tick));
            locker.apply(
                &settings,
                &skeleton,
                &animated,
                |_| true,
                dt,
                &mut out,
                |k, c| {
                    changes.push((tick, k, c));
                },
            );
            let held = toe(&skeleton, &out);
            let at = *locked_at.get_or_insert(held);
            assert!(
                (held.x - at.x).abs() < 1e-4 && (held.z - at.z).abs() < 1e-4,
                "tick {tick}: toe at {held}, locked at {at}"
            );
        }
        assert_eq!(changes, vec![(0, 0, FootChange::Locked)]);
        // Contact ends: the foot leaves its point without a jump and is back
        // on the animated foot once `blend_out` has passed.
        let mut last = toe(&skeleton, &out);
        for tick in 20..40 {
            let animated = pose(&skeleton, 0.01 * f64::from(tick));
            locker.apply(
                &settings,
                &skeleton,
                &animated,
                |_| false,
                dt,
                &mut out,
                |k, c| {
                    changes.push((tick, k, c));
                },
            );
            let now = toe(&skeleton, &out);
            assert!(
                now.distance(last) < 0.02,
                "tick {tick}: stepped {}",
                now.distance(last)
            );
            last = now;
        }
        assert_eq!(changes[1], (20, 0, FootChange::Unlocked));
        assert_eq!(
            out,
            pose(&skeleton, 0.39),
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
                |_, c| {
                    if c == FootChange::Unlocked {
                        released.get_or_insert(tick);
                    }
                },
            );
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
