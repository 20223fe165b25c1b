//! Pelvis, trunk, head and arms as functions of the cycle phase.
//!
//! ```text
//!   phase φ:   0 ─────────── 0.5 ─────────── 1      (left heel strike at 0)
//!   pelvis y:  walk: high at mid-stance (vaulting); run: low at mid-stance
//!   pelvis x:  over the stance leg
//!   yaw:       left hip forward at left strike; thorax turns the other way
//!   drop:      the swing side's hip dips in single support
//!   arms:      each swings forward with the opposite leg
//! ```
//!
//! All curves are sums of sinusoids in φ, so every one of them loops.

use super::gait::{Gait, GaitParams, IDLE_BREATHS};

/// Breaths per loop of a standing gait: idle's 8 s hold two, wave's 4 s one.
fn breaths(gait: Gait) -> f64 {
    if gait == Gait::Wave {
        1.0
    } else {
        IDLE_BREATHS
    }
}
use glam::{DVec3, Quat};
use std::f64::consts::TAU;

/// Phase of mid-stance (left foot), where the pelvis passes over it.
fn mid_stance(params: &GaitParams) -> f64 {
    match params.gait {
        Gait::Walk => 0.3,
        Gait::Run => 0.5 * params.stance,
        Gait::Idle | Gait::Wave => 0.25,
    }
}

/// The pelvis offset from its travelling base `(0, h0, v·t)`: bob, sway and
/// the small surge of speed, in metres.
#[must_use]
pub fn pelvis_offset(params: &GaitParams, phase: f64) -> DVec3 {
    let mid = mid_stance(params);
    let bob = f64::from(params.bob) / 2.0;
    let sway = f64::from(params.sway);
    match params.gait {
        Gait::Walk | Gait::Run => {
            let sign = if params.gait == Gait::Walk { 1.0 } else { -1.0 };
            let surge = if params.gait == Gait::Walk {
                0.008
            } else {
                0.006
            };
            DVec3::new(
                sway * (TAU * (phase - mid)).cos(),
                sign * bob * (2.0 * TAU * (phase - mid)).cos(),
                -surge * (2.0 * TAU * (phase - mid)).sin(),
            )
        }
        Gait::Idle | Gait::Wave => DVec3::new(
            sway * (TAU * phase).sin(),
            bob * (2.0 * TAU * (phase - mid)).cos(),
            0.004 * (TAU * phase + 1.0).sin(),
        ),
    }
}

/// The pelvis (Hips) world rotation: `R_y(ψ) · R_z(β) · R_x(τ)` with
/// rotation ψ, obliquity β and forward tilt τ.
#[must_use]
pub fn pelvis_rotation(params: &GaitParams, phase: f64) -> Quat {
    let (yaw, drop) = match params.gait {
        Gait::Walk | Gait::Run => {
            let drop_peak = if params.gait == Gait::Walk {
                0.17
            } else {
                mid_stance(params)
            };
            (
                -f64::from(params.pelvis_rotation) * (TAU * phase).cos(),
                f64::from(params.pelvis_drop) * (TAU * (phase - drop_peak)).cos(),
            )
        }
        Gait::Idle | Gait::Wave => (
            f64::from(params.pelvis_rotation) * (TAU * phase).sin(),
            f64::from(params.pelvis_drop) * (TAU * phase).sin(),
        ),
    };
    let tilt = f64::from(params.pelvis_tilt) + 0.015 * (2.0 * TAU * phase).cos();
    Quat::from_rotation_y(yaw as f32)
        * Quat::from_rotation_z(drop as f32)
        * Quat::from_rotation_x(tilt as f32)
}

/// A breathing cycle in [−1, 1]: inhaling while rising (idle only).
fn breath(params: &GaitParams, phase: f64) -> f32 {
    match params.gait {
        Gait::Idle | Gait::Wave => (TAU * breaths(params.gait) * phase).sin() as f32,
        Gait::Walk | Gait::Run => 0.0,
    }
}

/// The thorax (Spine2) world rotation: counter-rotated against the pelvis,
/// leaning forward, level side to side, lifting a little with each breath.
#[must_use]
pub fn thorax_rotation(params: &GaitParams, phase: f64) -> Quat {
    let yaw = match params.gait {
        Gait::Walk | Gait::Run => f64::from(params.thorax_rotation) * (TAU * (phase - 0.02)).cos(),
        Gait::Idle | Gait::Wave => f64::from(params.thorax_rotation) * (TAU * phase + 2.0).sin(),
    };
    let lean = params.trunk_lean - 1.5f32.to_radians() * breath(params, phase);
    Quat::from_rotation_y(yaw as f32) * Quat::from_rotation_x(lean)
}

/// The head's world rotation: stabilised, facing the direction of travel
/// (idle: a slow glance around).
#[must_use]
pub fn head_rotation(params: &GaitParams, phase: f64) -> Quat {
    match params.gait {
        Gait::Walk | Gait::Run => Quat::from_rotation_x(2f32.to_radians()),
        Gait::Idle | Gait::Wave => {
            Quat::from_rotation_y(4f32.to_radians() * (TAU * phase + 1.3).sin() as f32)
                * Quat::from_rotation_x(
                    2f32.to_radians() + 1f32.to_radians() * (2.0 * TAU * phase).sin() as f32,
                )
        }
    }
}

/// One arm's angles: shoulder flexion (forward positive), elbow flexion and
/// clavicle elevation, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmAngles {
    /// Shoulder flexion; negative swings the arm behind the body.
    pub shoulder: f32,
    /// Elbow flexion.
    pub elbow: f32,
    /// Clavicle elevation.
    pub clavicle: f32,
    /// Clavicle protraction (forward).
    pub protraction: f32,
}

/// The arm's angles at a phase. The right arm is forward when the left leg
/// is (left heel strike, φ = 0), lagging the legs a little.
#[must_use]
pub fn arm_angles(params: &GaitParams, phase: f64, left: bool) -> ArmAngles {
    let forward_at = if left { 0.5 } else { 0.0 } + 0.03;
    let swing = match params.gait {
        Gait::Walk | Gait::Run => (TAU * (phase - forward_at)).cos() as f32,
        Gait::Idle | Gait::Wave => (TAU * phase + if left { 0.0 } else { 0.7 }).sin() as f32,
    };
    let breath = breath(params, phase);
    let elevation = match params.gait {
        Gait::Run => 4f32.to_radians(),
        Gait::Walk | Gait::Idle | Gait::Wave => 0.0,
    };
    ArmAngles {
        shoulder: params.arm_mean + params.arm_swing * swing,
        elbow: params.elbow_mean + params.elbow_swing * swing,
        clavicle: elevation + 1f32.to_radians() * breath,
        protraction: 2.5f32.to_radians() * swing,
    }
}
