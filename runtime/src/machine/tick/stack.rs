//! The layer stack: the clips playing at once while crossfades run, played
//! and steered together each tick and blended bottom to top.

use super::layer::Layer;
use super::steering::steer;
use crate::machine::definition::Definition;
use crate::pose::Pose;
use crate::root_frame::{RootFrame, wrap_angle};
use glam::DVec3;
use glam::Vec2;

/// Plays every layer one tick. The top layer's heading error sets the
/// turning rate ([`steer`]); every layer whose state steers turns by it, so
/// that layers still fading out of a crossfade turn with the character
/// instead of walking on straight. The turn pivots on `pivot` (the locked
/// feet's point) when a
/// foot is planted, so that the body swings round the planted foot as a
/// walker's does, instead of dragging it sideways for the lock to take up;
/// otherwise on the top layer's root.
pub(crate) fn advance_layers(
    def: &Definition,
    layers: &mut [Layer],
    stick: Vec2,
    turning: &mut f32,
    pivot: Option<DVec3>,
) {
    let top = layers.len() - 1;
    let dt = def.dt() as f32;
    for layer in layers.iter_mut() {
        let state = &def.states[layer.state];
        let frames = f64::from(state.speed);
        match &state.blend {
            Some(space) => layer.advance_blend(def, space, frames, state.root_motion),
            None => layer.advance(&def.clips[layer.clip], frames, state.root_motion),
        }
    }
    if !def.states[layers[top].state].steer {
        *turning = 0.0;
        return;
    }
    let before = layers[top].placement.yaw;
    steer(
        &mut layers[top].placement,
        turning,
        stick,
        def.turn_rate,
        dt,
    );
    let turn = wrap_angle(layers[top].placement.yaw - before);
    layers[top].placement.yaw = before;
    let about = turn_about(&layers[top].placement, turn, pivot);
    for layer in layers.iter_mut() {
        if def.states[layer.state].steer {
            layer.placement = about.compose(&layer.placement);
        }
    }
}

/// The floor motion that turns by `turn` radians about `pivot` (the locked
/// feet's point) when a foot is planted, so that the body swings round the
/// planted foot as a walker's does instead of dragging it sideways for the
/// lock to take up; otherwise about `placement`'s own origin. Applied on
/// the left: `about.compose(&placement)`.
pub(crate) fn turn_about(placement: &RootFrame, turn: f32, pivot: Option<DVec3>) -> RootFrame {
    let pivot = pivot.map_or(placement.origin, |p| DVec3::new(p.x, 0.0, p.z));
    let spin = RootFrame {
        origin: DVec3::ZERO,
        yaw: turn,
    };
    RootFrame {
        origin: pivot - spin.move_point(pivot),
        yaw: turn,
    }
}

/// Writes one layer's pose into `out`: its clip, or its blend space's
/// members blended (with `scratch` for them).
pub(crate) fn write_layer(
    def: &Definition,
    layer: &Layer,
    scratch: (&mut Pose, &mut Pose),
    out: &mut Pose,
) {
    match &def.states[layer.state].blend {
        Some(space) => layer.write_blend_pose(def, space, scratch, out),
        None => layer.write_pose(&def.clips[layer.clip], out),
    }
}

/// Blends the layers bottom to top into `out`, advancing their fades;
/// `a` and `b` are scratch, and `members` hold a blend space's clips.
pub(crate) fn evaluate_stack(
    def: &Definition,
    layers: &mut [Layer],
    (out, a, b): (&mut Pose, &mut Pose, &mut Pose),
    [m0, m1]: &mut [Pose; 2],
) {
    write_layer(def, &layers[0], (m0, m1), out);
    for layer in layers.iter_mut().skip(1) {
        write_layer(def, layer, (m0, m1), a);
        match layer.fade.as_mut() {
            Some(fade) => {
                fade.update(def.dt() as f32, out, a, b);
                std::mem::swap(out, b);
            }
            None => std::mem::swap(out, a),
        }
    }
}
