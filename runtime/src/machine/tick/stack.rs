//! The layer stack: the clips playing at once while crossfades run, played
//! and steered together each tick and blended bottom to top.

use super::layer::Layer;
use super::steering::steer;
use crate::machine::definition::Definition;
use crate::pose::Pose;
use crate::root_frame::wrap_angle;
use glam::Vec2;

/// Plays every layer one tick. The top layer's heading error sets the
/// turning rate ([`steer`]); every layer whose state steers turns by it, so
/// that layers still fading out of a crossfade turn with the character
/// instead of walking on straight.
pub(crate) fn advance_layers(
    def: &Definition,
    layers: &mut [Layer],
    stick: Vec2,
    turning: &mut f32,
) {
    let top = layers.len() - 1;
    let dt = def.dt() as f32;
    for layer in layers.iter_mut() {
        let state = &def.states[layer.state];
        layer.advance(
            &def.clips[layer.clip],
            f64::from(state.speed),
            state.root_motion,
        );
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
    for layer in layers[..top].iter_mut() {
        if def.states[layer.state].steer {
            layer.placement.yaw = wrap_angle(layer.placement.yaw + turn);
        }
    }
}

/// Blends the layers bottom to top into `out`, advancing their fades.
pub(crate) fn evaluate_stack(
    def: &Definition,
    layers: &mut [Layer],
    out: &mut Pose,
    a: &mut Pose,
    b: &mut Pose,
) {
    layers[0].write_pose(&def.clips[layers[0].clip], out);
    for layer in layers.iter_mut().skip(1) {
        layer.write_pose(&def.clips[layer.clip], a);
        match layer.fade.as_mut() {
            Some(fade) => {
                fade.update(def.dt() as f32, out, a, b);
                std::mem::swap(out, b);
            }
            None => std::mem::swap(out, a),
        }
    }
}
