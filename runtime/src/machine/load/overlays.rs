//! The states file's `layers:` at load: their clips, states, transitions,
//! weights and masks checked (every problem reported at once), and the
//! additive clips made as differences from their reference pose.
//!
//! A mask is refused where it gives weight to a base joint (the root, the
//! hips or a leg, [`base_joints`]): the legs are the base graph's, so root
//! motion and foot locking stay as they are.

use super::{ANY_STATE, NameIndex, compile_condition, duplicates, find, unknown};
use crate::body_parts::contact_joints;
use crate::machine::definition::{ClipData, Parameter};
use crate::machine::diagnostics::Reporter;
use crate::machine::overlay::{
    Mask, Overlay, OverlayMode, OverlayState, OverlayTransition, OverlayWeight, additive_clip,
    base_joints, is_below,
};
use crate::machine::schema::{
    ClipDef, ControllerFile, LayerBlendDef, LayerDef, LayerMode, LayerWeightDef, MaskDef, Named,
};
use crate::machine::source::Spanned;
use crate::skeleton::Skeleton;

/// The crossfade of a layer transition that names no blend, seconds.
const DEFAULT_FADE: f32 = 0.2;

/// Checks and compiles every layer; `None` for one with a problem (which
/// is reported).
pub fn check(
    r: &mut Reporter<'_>,
    file: &ControllerFile,
    clips: &[Option<ClipData>],
    skeleton: Option<&Skeleton>,
    parameters: &[Parameter],
) -> Vec<Option<Overlay>> {
    let clip_index = NameIndex::of(&file.clips);
    let clip_names = (&file.clips, &clip_index);
    let base = skeleton.map(|s| base_joints(s, &feet(file, s)));
    let mut seen: Vec<&str> = Vec::new();
    file.layers
        .iter()
        .map(|layer| {
            if seen.contains(&layer.name.value.as_str()) {
                r.error(
                    layer.name.offset,
                    format!("layer \"{}\" is defined twice", layer.name.value),
                );
            }
            seen.push(&layer.name.value);
            let weight = check_weight(r, layer, parameters);
            let smoothing = layer.smoothing.value;
            if !(smoothing.is_finite() && (0.0..=10.0).contains(&smoothing)) {
                r.error(
                    layer.smoothing.offset,
                    format!("smoothing must be 0 to 10 seconds, found {smoothing}"),
                );
            }
            let mask = skeleton
                .zip(base.as_deref())
                .and_then(|(s, base)| check_mask(r, &layer.mask, s, base, &layer.name));
            let reference = check_reference(r, layer, clip_names, clips);
            let states = check_states(r, layer, clip_names, clips, reference);
            let transitions = check_transitions(r, layer, parameters);
            let initial = match &layer.initial {
                None => Some(0),
                Some(name) => find(
                    r,
                    "layer state",
                    name,
                    (&layer.states, &NameIndex::of(&layer.states)),
                ),
            };
            Some(Overlay {
                name: layer.name.value.clone(),
                states: states?,
                transitions: transitions?,
                initial: initial?,
                weight: weight?,
                smoothing,
                mask: mask?,
                mode: match layer.mode {
                    LayerMode::Override => OverlayMode::Override,
                    LayerMode::Additive => OverlayMode::Additive,
                },
                reference: reference?,
            })
        })
        .collect()
}

/// The feet whose legs are the base's: the foot-locking feet as written
/// (those that exist) and the toes found by name.
fn feet(file: &ControllerFile, skeleton: &Skeleton) -> Vec<usize> {
    let written = file
        .foot_locking
        .iter()
        .flat_map(|f| f.feet.iter())
        .filter_map(|name| skeleton.find(&name.value));
    let mut feet: Vec<usize> = written.chain(contact_joints(skeleton)).collect();
    feet.sort_unstable();
    feet.dedup();
    feet
}

/// The weight: a known parameter, or a constant in 0..1.
fn check_weight(
    r: &mut Reporter<'_>,
    layer: &LayerDef,
    parameters: &[Parameter],
) -> Option<OverlayWeight> {
    match &layer.weight {
        LayerWeightDef::Parameter(name) => {
            let found = parameters.iter().position(|p| p.name == name.value);
            if found.is_none() {
                let known = parameters.iter().map(|p| p.name.as_str());
                r.error(name.offset, unknown("parameter", &name.value, known));
            }
            found.map(OverlayWeight::Parameter)
        }
        LayerWeightDef::Constant(w) => {
            in_unit(r, "layer weight", w).then_some(OverlayWeight::Constant(w.value))
        }
    }
}

/// Whether `v` is in 0..1; reports it if not.
fn in_unit(r: &mut Reporter<'_>, what: &str, v: &Spanned<f32>) -> bool {
    let ok = (0.0..=1.0).contains(&v.value);
    if !ok {
        r.error(
            v.offset,
            format!("{what} must be 0 to 1, found {}", v.value),
        );
    }
    ok
}

/// Builds the mask: `include` subtrees at 1, `exclude` subtrees at 0, then
/// `weights` on single joints. Unknown joints, weights out of 0..1, an
/// empty mask and any weight on a base joint are reported.
fn check_mask(
    r: &mut Reporter<'_>,
    def: &MaskDef,
    skeleton: &Skeleton,
    base: &[bool],
    layer: &Spanned<String>,
) -> Option<Mask> {
    let mut unknown_joints = false;
    let mut joint = |r: &mut Reporter<'_>, name: &Spanned<String>| {
        let found = skeleton.find(&name.value);
        if found.is_none() {
            let known = skeleton.names.iter().map(String::as_str);
            r.error(name.offset, unknown("joint", &name.value, known));
            unknown_joints = true;
        }
        found
    };
    let mut weights = vec![0.0f32; skeleton.len()];
    // Which entry gave each joint its weight, for positions.
    let mut by: Vec<Option<usize>> = vec![None; skeleton.len()];
    let subtree = |top: usize| (0..skeleton.len()).filter(move |&j| is_below(skeleton, j, top));
    for name in &def.include {
        if let Some(top) = joint(r, name) {
            for j in subtree(top) {
                weights[j] = 1.0;
                by[j] = name.offset;
            }
        }
    }
    for name in &def.exclude {
        if let Some(top) = joint(r, name) {
            subtree(top).for_each(|j| weights[j] = 0.0);
        }
    }
    let mut ok = true;
    for (name, w) in &def.weights.0 {
        let j = joint(r, name);
        ok &= in_unit(r, "mask weight", w);
        if let Some(j) = j {
            weights[j] = w.value;
            by[j] = name.offset;
        }
    }
    // Base joints are reported too when other entries are wrong: every
    // problem at once.
    ok &= !unknown_joints;
    let mut reported: Vec<Option<usize>> = Vec::new();
    for j in (0..skeleton.len()).filter(|&j| base[j] && weights[j] > 0.0) {
        ok = false;
        if reported.contains(&by[j]) {
            continue;
        }
        reported.push(by[j]);
        r.error(
            by[j],
            format!(
                "the mask of layer \"{}\" reaches {}, which belongs to the base graph: masks leave the root, the hips and the legs alone (exclude it, or include joints above the legs only)",
                layer.value, skeleton.names[j]
            ),
        );
    }
    if ok && weights.iter().all(|&w| w == 0.0) {
        r.error(
            layer.offset,
            format!(
                "the mask of layer \"{}\" moves no joint: include some",
                layer.value
            ),
        );
        ok = false;
    }
    ok.then(|| Mask::new(weights))
}

/// The reference clip of an additive layer, if it names one; a reference
/// on an override layer is refused. `Some(None)`: no reference named.
fn check_reference(
    r: &mut Reporter<'_>,
    layer: &LayerDef,
    clip_names: (&Named<ClipDef>, &NameIndex<'_>),
    clips: &[Option<ClipData>],
) -> Option<Option<usize>> {
    let Some(name) = &layer.reference else {
        return Some(None);
    };
    if layer.mode == LayerMode::Override {
        r.error(
            name.offset,
            "a reference belongs to an Additive layer; an Override layer has none",
        );
        return None;
    }
    let clip = find(r, "clip", name, clip_names)?;
    clips[clip].as_ref()?;
    Some(Some(clip))
}

/// The layer's states: its one clip (a state named after the layer), or
/// its `states`; additive clips made here.
fn check_states(
    r: &mut Reporter<'_>,
    layer: &LayerDef,
    clip_names: (&Named<ClipDef>, &NameIndex<'_>),
    clips: &[Option<ClipData>],
    reference: Option<Option<usize>>,
) -> Option<Vec<OverlayState>> {
    let single = [(
        layer.name.clone(),
        crate::machine::schema::LayerStateDef {
            clip: layer
                .clip
                .clone()
                .unwrap_or_else(|| Spanned::bare(String::new())),
            speed: Spanned::bare(1.0),
        },
    )];
    let written: &[_] = match (&layer.clip, layer.states.0.is_empty()) {
        (Some(_), true) => &single,
        (None, false) => &layer.states.0,
        _ => {
            r.error(
                layer.name.offset,
                format!(
                    "layer \"{}\" must name either a `clip` or its `states`",
                    layer.name.value
                ),
            );
            return None;
        }
    };
    duplicates(r, "layer state", &layer.states);
    let states: Vec<Option<OverlayState>> = written
        .iter()
        .map(|(name, def)| {
            let speed = def.speed.value;
            if !super::SPEEDS.contains(&speed) {
                r.error(
                    def.speed.offset,
                    format!(
                        "speed must be between {} and {}, found {speed}",
                        super::SPEEDS.start(),
                        super::SPEEDS.end()
                    ),
                );
            }
            let clip = find(r, "clip", &def.clip, clip_names)?;
            let data = clips[clip].as_ref()?;
            let additive = match (layer.mode, reference?) {
                (LayerMode::Override, _) => None,
                (LayerMode::Additive, at) => {
                    let from = at.map_or(Some(data), |c| clips[c].as_ref())?;
                    Some(additive_clip(&data.clip, &from.clip.pose(0)))
                }
            };
            super::SPEEDS.contains(&speed).then(|| OverlayState {
                name: name.value.clone(),
                clip,
                speed,
                additive,
            })
        })
        .collect();
    states.into_iter().collect()
}

/// The layer's transitions: known states, conditions on known parameters,
/// positive crossfades.
fn check_transitions(
    r: &mut Reporter<'_>,
    layer: &LayerDef,
    parameters: &[Parameter],
) -> Option<Vec<OverlayTransition>> {
    if layer.clip.is_some() && !layer.transitions.is_empty() {
        r.error(
            layer.transitions[0].from.offset,
            "a layer with one clip has no transitions: give it `states`",
        );
        return None;
    }
    let index = NameIndex::of(&layer.states);
    let names = (&layer.states, &index);
    let compiled: Vec<Option<OverlayTransition>> = layer
        .transitions
        .iter()
        .map(|t| {
            let from = if t.from.value == ANY_STATE {
                Some(None)
            } else {
                find(r, "layer state", &t.from, names).map(Some)
            };
            let to = find(r, "layer state", &t.to, names);
            let condition = compile_condition(r, &t.when, parameters);
            let duration = match &t.blend {
                None => Some(DEFAULT_FADE),
                Some(LayerBlendDef::Cut) => Some(0.0),
                Some(LayerBlendDef::Crossfade { duration }) => {
                    let ok = duration.value.is_finite() && duration.value > 0.0;
                    if !ok {
                        r.error(
                            duration.offset,
                            format!(
                                "crossfade duration must be positive, found {}",
                                duration.value
                            ),
                        );
                    }
                    ok.then_some(duration.value)
                }
            };
            Some(OverlayTransition {
                from: from?,
                to: to?,
                condition: condition?,
                duration: duration?,
            })
        })
        .collect();
    compiled.into_iter().collect()
}
