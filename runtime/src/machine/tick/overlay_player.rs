//! Playing the animation layers (`layers:`, called overlays here; see
//! [`crate::machine::overlay`]) each tick, allocation-free: each one's
//! state machine, clip times, crossfade and smoothed weight, and its pose
//! blended onto the controller's output.

use crate::interp::{SlerpWeights, lerp};
use crate::machine::condition::Context;
use crate::machine::definition::Definition;
use crate::machine::overlay::{Overlay, OverlayWeight, blend_onto};
use crate::pose::Pose;
use crate::sampling::split_frame;

/// Where one state of an overlay is in its clip.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Playing {
    /// The overlay state.
    state: usize,
    /// The frame position.
    time: f64,
    /// Whether its clip has ended (or wrapped) since it started.
    ended: bool,
}

/// One overlay as it plays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OverlayPlayer {
    current: Playing,
    /// The state faded out of, while a crossfade runs.
    previous: Option<Playing>,
    /// Seconds into the crossfade, and its duration.
    fade: (f32, f32),
    /// Seconds in the current state.
    state_time: f64,
    /// The weight shown, following the overlay's weight.
    pub weight: f32,
}

/// A weight this close to 0 is 0, so that a faded-out overlay gives the
/// base pose bit for bit.
const WEIGHT_FLOOR: f32 = 1e-4;

impl OverlayPlayer {
    /// An overlay at frame 0 of its initial state, its weight at its value
    /// with `parameters` as they are.
    #[must_use]
    pub fn new(overlay: &Overlay, parameters: &[f32]) -> OverlayPlayer {
        OverlayPlayer {
            current: Playing {
                state: overlay.initial,
                time: 0.0,
                ended: false,
            },
            previous: None,
            fade: (0.0, 0.0),
            state_time: 0.0,
            weight: target_weight(overlay, parameters),
        }
    }

    /// The overlay state playing now.
    #[must_use]
    pub fn state(&self) -> usize {
        self.current.state
    }

    /// Plays one tick: its weight follows its target, the first transition
    /// that holds is taken, and its clips advance.
    pub fn advance(&mut self, def: &Definition, overlay: &Overlay, parameters: &[f32]) {
        let dt = def.dt() as f32;
        let target = target_weight(overlay, parameters);
        self.weight = if overlay.smoothing > 0.0 {
            target + (self.weight - target) * (-dt / overlay.smoothing).exp2()
        } else {
            target
        };
        if (self.weight - target).abs() < WEIGHT_FLOOR {
            self.weight = target;
        }
        self.take_transition(def, overlay, parameters);
        for playing in std::iter::once(&mut self.current).chain(self.previous.as_mut()) {
            step(def, overlay, playing);
        }
        self.state_time += def.dt();
        if self.previous.is_some() {
            self.fade.0 += dt;
            if self.fade.0 >= self.fade.1 {
                self.previous = None;
            }
        }
    }

    /// Takes the first transition out of the current state whose condition
    /// holds.
    fn take_transition(&mut self, def: &Definition, overlay: &Overlay, parameters: &[f32]) {
        let state = &overlay.states[self.current.state];
        let data = &def.clips[state.clip];
        let last = (data.frames() - 1) as f64;
        let cx = Context {
            parameters,
            state_time: self.state_time,
            clip_ended: self.current.ended,
            clip_remaining: (last - self.current.time) * def.dt() / f64::from(state.speed),
        };
        let from = self.current.state;
        let Some(t) = overlay
            .transitions
            .iter()
            .find(|t| t.from.map_or(t.to != from, |f| f == from) && t.condition.holds(&cx))
        else {
            return;
        };
        self.previous = (t.duration > 0.0).then_some(self.current);
        self.fade = (0.0, t.duration);
        self.current = Playing {
            state: t.to,
            time: 0.0,
            ended: false,
        };
        self.state_time = 0.0;
    }

    /// Blends the overlay onto `pose`; `scratch` holds its clips' poses.
    pub fn apply(
        &self,
        def: &Definition,
        overlay: &Overlay,
        pose: &mut Pose,
        [now, before]: [&mut Pose; 2],
    ) {
        if self.weight <= 0.0 {
            return;
        }
        sample(def, overlay, &self.current, now);
        if let Some(previous) = &self.previous {
            sample(def, overlay, previous, before);
            let w = (self.fade.0 / self.fade.1).clamp(0.0, 1.0);
            let slerp = SlerpWeights::new(w);
            for &j in &overlay.mask.joints {
                now.rotations[j] = slerp.apply(before.rotations[j], now.rotations[j]);
                now.translations[j] = lerp(before.translations[j], now.translations[j], w);
            }
        }
        blend_onto(pose, now, &overlay.mask, self.weight, overlay.mode);
    }
}

/// The overlay's weight now: its parameter clamped to 0..1, or its constant.
fn target_weight(overlay: &Overlay, parameters: &[f32]) -> f32 {
    match overlay.weight {
        OverlayWeight::Parameter(p) => parameters[p].clamp(0.0, 1.0),
        OverlayWeight::Constant(w) => w,
    }
}

/// One tick of a state's clip: `speed` frames on, wrapping a loop, holding
/// the last frame of a clip that does not.
fn step(def: &Definition, overlay: &Overlay, playing: &mut Playing) {
    let state = &overlay.states[playing.state];
    let data = &def.clips[state.clip];
    let last = (data.frames() - 1) as f64;
    let next = playing.time + f64::from(state.speed);
    if data.looping && last > 0.0 {
        playing.ended |= next >= last;
        playing.time = next.rem_euclid(last);
    } else {
        playing.ended |= next >= last;
        playing.time = next.min(last);
    }
}

/// A state's pose at its time, on the overlay's masked joints only (the
/// rest of `out` is left as it was): the clip's, or its differences from
/// the reference in an additive overlay. Rotations slerp and translations
/// lerp between the two frames around the time.
fn sample(def: &Definition, overlay: &Overlay, playing: &Playing, out: &mut Pose) {
    let state = &overlay.states[playing.state];
    let clip = state
        .additive
        .as_ref()
        .unwrap_or(&def.clips[state.clip].clip);
    let last = clip.frame_count() - 1;
    let (frame, alpha) = split_frame(playing.time);
    let a = (frame.max(0) as usize).min(last);
    let b = (a + 1).min(last);
    let (ra, rb) = (clip.rotations(a), clip.rotations(b));
    // Masks never hold the root, so every joint's translation is its
    // animated one or its rest offset.
    let offsets = &clip.skeleton().offsets;
    let (ta, tb) = (
        clip.translations(a).unwrap_or(offsets),
        clip.translations(b).unwrap_or(offsets),
    );
    if alpha == 0.0 {
        for &j in &overlay.mask.joints {
            out.rotations[j] = ra[j];
            out.translations[j] = ta[j];
        }
        return;
    }
    let slerp = SlerpWeights::new(alpha);
    for &j in &overlay.mask.joints {
        out.rotations[j] = slerp.apply(ra[j], rb[j]);
        out.translations[j] = lerp(ta[j], tb[j], alpha);
    }
}
