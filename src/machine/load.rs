//! Loading a states file: parse, check everything, report every problem at
//! once with `FILE:LINE:COLUMN`, then prepare clips and matrices.
//!
//! Checks, in order of the file:
//! * names: duplicate clips, states, parameters, buttons; unknown clip,
//!   state and parameter names (with a did-you-mean);
//! * clips: the file exists (and, if it sits under `${CLIPGRAPH_MOCAP_DIR}`,
//!   whether that folder does), reads as BVH, and maps onto the controller's
//!   skeleton after its joint map; trims inside the clip;
//! * parameters used by conditions but never declared, buttons used by
//!   parameters but never bound, keys that do not exist;
//! * numbers: tick rate, speeds, durations, halflives, windows, penalties,
//!   dead zone, turn rate, foot-locking distances;
//! * foot locking: each foot is a joint with a toe → ankle → knee → hip
//!   chain above it;
//! * states that no chain of transitions reaches from the initial state.

use super::bindings::{Bindings, ButtonBinding, ButtonInput, StickSource, known_keys};
use super::clips::{
    ClipProblem, at_tick_rate, clip_data, onto, read_clip, renamed_skeleton, renames, trim,
};
use super::condition::{Compare, Condition};
use super::definition::{
    BlendSpec, ClipData, Definition, Parameter, ParameterSource, State, Transition,
};
use super::diagnostics::{Diagnostic, LoadErrors, Reporter, unknown_name};
use super::schema::{
    BlendDef, ButtonSource, ConditionDef, ControllerFile, Named, ParameterDef, StickBinding,
    TransitionDef,
};
use super::source::{Spanned, with_scanner};
use crate::blend::InertializeConfig;
use crate::similarity::SimilarityMatrix;
use crate::skeleton::Skeleton;
use std::path::Path;
use std::sync::Arc;

/// The name that means "any state" in a transition's `from`.
pub const ANY_STATE: &str = "*";

/// Loads and validates a states file.
pub fn load(path: &Path) -> Result<Definition, LoadErrors> {
    let source = std::fs::read_to_string(path).map_err(|e| {
        LoadErrors(vec![Diagnostic {
            file: path.to_path_buf(),
            line: 0,
            column: 0,
            message: format!("cannot read states file: {e}"),
        }])
    })?;
    load_source(path, &source)
}

/// Loads and validates states-file text; `path` names it in errors and
/// anchors its relative clip paths.
pub fn load_source(path: &Path, source: &str) -> Result<Definition, LoadErrors> {
    let mut r = Reporter::new(path, source);
    let options =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let file: ControllerFile = match with_scanner(source, || options.from_str(source)) {
        Ok(file) => file,
        Err(e) => {
            r.error_at(e.span.start.line, e.span.start.col, e.code.to_string());
            return Err(r.finish().expect_err("an error was reported"));
        }
    };
    let tick_rate = file.tick_rate.value;
    if !(tick_rate.is_finite() && tick_rate > 0.0 && tick_rate <= 10_000.0) {
        r.error(
            file.tick_rate.offset,
            format!("tick_rate must be between 0 and 10000 per second, found {tick_rate}"),
        );
    }
    let tick_rate = if r.has_errors() { 60.0 } else { tick_rate };
    duplicates(&mut r, "clip", &file.clips);
    duplicates(&mut r, "state", &file.states);
    duplicates(&mut r, "parameter", &file.parameters);
    duplicates(&mut r, "button", &file.bindings.buttons);
    let (skeleton, clips) = load_clips(&mut r, path, &file, tick_rate);
    let bindings = check_bindings(&mut r, &file);
    let parameters = check_parameters(&mut r, &file, &bindings);
    let states = check_states(&mut r, &file, &clips);
    let initial = find(&mut r, "state", &file.initial, &file.states);
    let transitions = check_transitions(&mut r, &file, &states, &clips, &parameters, tick_rate);
    let turn_rate = file.locomotion.turn_rate.value;
    if !(turn_rate.is_finite() && turn_rate >= 0.0) {
        r.error(
            file.locomotion.turn_rate.offset,
            format!("turn_rate must be 0 or more degrees per second, found {turn_rate}"),
        );
    }
    if let Some(initial) = initial {
        unreachable_states(&mut r, &file, initial);
    }
    let feet = file
        .foot_locking
        .as_ref()
        .filter(|f| f.enabled)
        .and_then(|f| skeleton.as_ref().map(|s| (f, s)))
        .map(|(f, s)| super::foot_contacts::check(&mut r, f, s));
    r.finish()?;
    let skeleton = skeleton.expect("no errors means the clips loaded");
    let clips: Vec<ClipData> = clips.into_iter().map(|c| c.expect("no errors")).collect();
    let foot_locking = feet.map(|settings| super::foot_contacts::prepare(settings, &clips));
    let mut transitions: Vec<Transition> = transitions.into_iter().flatten().collect();
    transitions.sort_by_key(|t| (std::cmp::Reverse(t.priority), t.index));
    let states: Vec<State> = states.into_iter().map(|s| s.expect("no errors")).collect();
    let matching = file.matching.config();
    let (matrices, matrix_index) = super::matrices::build(&clips, &states, &transitions, &matching)
        .map_err(|message| {
            let mut r = Reporter::new(path, source);
            r.error(None, message);
            r.finish().expect_err("an error was reported")
        })?;
    let matrix_spreads = matrices.iter().map(SimilarityMatrix::spread).collect();
    Ok(Definition {
        path: path.to_path_buf(),
        tick_rate,
        skeleton,
        clips,
        states,
        transitions,
        parameters,
        bindings,
        initial: initial.expect("no errors"),
        turn_rate: turn_rate.to_radians(),
        matching,
        matrices,
        matrix_index,
        matrix_spreads,
        foot_locking,
    })
}

/// Reports names that appear twice in a map.
fn duplicates<T>(r: &mut Reporter<'_>, what: &str, named: &Named<T>) {
    for (i, (name, _)) in named.0.iter().enumerate() {
        if named.0[..i].iter().any(|(n, _)| n.value == name.value) {
            r.error(
                name.offset,
                format!("{what} \"{}\" is defined twice", name.value),
            );
        }
    }
}

/// The index of a name in a map, or an "unknown" error with a suggestion.
fn find<T>(
    r: &mut Reporter<'_>,
    what: &str,
    name: &Spanned<String>,
    named: &Named<T>,
) -> Option<usize> {
    let found = named.0.iter().position(|(n, _)| n.value == name.value);
    if found.is_none() {
        let known = named.0.iter().map(|(n, _)| n.value.as_str());
        r.error(name.offset, unknown_name(what, &name.value, known));
    }
    found
}

/// Reads, converts, maps and resamples every clip. The first clip that
/// loads sets the controller's skeleton.
fn load_clips(
    r: &mut Reporter<'_>,
    path: &Path,
    file: &ControllerFile,
    tick_rate: f64,
) -> (Option<Arc<Skeleton>>, Vec<Option<ClipData>>) {
    let mut skeleton: Option<Arc<Skeleton>> = None;
    let mut out = Vec::with_capacity(file.clips.0.len());
    for (name, def) in &file.clips.0 {
        let mut problems = Vec::new();
        let scale = def.scale.value;
        if !(scale.is_finite() && scale > 0.0) {
            problems.push(ClipProblem {
                offset: def.scale.offset,
                message: format!("scale must be positive, found {scale}"),
            });
        }
        let prepared = super::paths::resolve(path, &def.file.value)
            .map_err(|message| ClipProblem {
                offset: def.file.offset,
                message,
            })
            .and_then(|resolved| {
                if !problems.is_empty() {
                    return Err(problems.remove(0));
                }
                let clip = read_clip(def, &resolved)?;
                let table = renames(def, clip.skeleton(), &mut problems);
                let target = skeleton
                    .get_or_insert_with(|| Arc::new(renamed_skeleton(clip.skeleton(), &table)))
                    .clone();
                let clip = onto(&clip, &target, &table, def)?;
                let clip = trim(&clip, def)?;
                let clip = at_tick_rate(clip, tick_rate, def)?;
                Ok(clip_data(&name.value, &resolved, clip, def.looping))
            });
        for p in problems {
            r.error(p.offset, p.message);
        }
        match prepared {
            Ok(data) => out.push(Some(data)),
            Err(p) => {
                r.error(p.offset, p.message);
                out.push(None);
            }
        }
    }
    if file.clips.0.is_empty() {
        r.error(Some(0), "the controller has no clips");
    }
    (skeleton, out)
}

/// Compiles the bindings, checking key names, the dead zone and the
/// button count.
fn check_bindings(r: &mut Reporter<'_>, file: &ControllerFile) -> Bindings {
    let keys = known_keys();
    let mut key = |k: &Spanned<String>| {
        if !keys.contains(&k.value) {
            r.error(
                k.offset,
                unknown_name("key", &k.value, keys.iter().map(String::as_str)),
            );
        }
        k.value.clone()
    };
    let stick = file
        .bindings
        .stick
        .iter()
        .map(|s| match s {
            StickBinding::Keys {
                up,
                down,
                left,
                right,
            } => StickSource::Keys {
                up: key(up),
                down: key(down),
                left: key(left),
                right: key(right),
            },
            StickBinding::Gamepad { x, y } => StickSource::Gamepad { x: *x, y: *y },
        })
        .collect();
    let buttons = file
        .bindings
        .buttons
        .0
        .iter()
        .map(|(name, sources)| ButtonBinding {
            name: name.value.clone(),
            sources: sources
                .iter()
                .map(|s| match s {
                    ButtonSource::Key(k) => ButtonInput::Key(key(k)),
                    ButtonSource::Gamepad(g) => ButtonInput::Gamepad(*g),
                })
                .collect(),
        })
        .collect::<Vec<_>>();
    let dz = &file.bindings.dead_zone;
    if !(dz.value.is_finite() && (0.0..1.0).contains(&dz.value)) {
        r.error(
            dz.offset,
            format!("dead_zone must be in [0, 1), found {}", dz.value),
        );
    }
    if buttons.len() > super::input::Buttons::CAPACITY {
        r.error(
            file.bindings.buttons.0[64].0.offset,
            "a controller binds at most 64 buttons",
        );
    }
    Bindings {
        dead_zone: dz.value,
        stick,
        buttons,
    }
}

/// Compiles the parameters; a button parameter must name a bound button.
fn check_parameters(
    r: &mut Reporter<'_>,
    file: &ControllerFile,
    bindings: &Bindings,
) -> Vec<Parameter> {
    file.parameters
        .0
        .iter()
        .map(|(name, def)| {
            let source = match def {
                ParameterDef::StickMagnitude => ParameterSource::StickMagnitude,
                ParameterDef::StickAngle => ParameterSource::StickAngle,
                ParameterDef::Button(b) => match bindings.button_index(&b.value) {
                    Some(i) => ParameterSource::Button(i),
                    None => {
                        let mut message = format!(
                            "button \"{}\" is never bound (add it under bindings.buttons)",
                            b.value
                        );
                        let names = bindings.buttons.iter().map(|b| b.name.as_str());
                        if let Some(best) = super::diagnostics::did_you_mean(&b.value, names) {
                            message.push_str(&format!("; did you mean \"{best}\"?"));
                        }
                        r.error(b.offset, message);
                        ParameterSource::Button(0)
                    }
                },
            };
            Parameter {
                name: name.value.clone(),
                source,
            }
        })
        .collect()
}

/// Compiles the states: their clips exist and their speeds are positive.
fn check_states(
    r: &mut Reporter<'_>,
    file: &ControllerFile,
    clips: &[Option<ClipData>],
) -> Vec<Option<State>> {
    file.states
        .0
        .iter()
        .map(|(name, def)| {
            let clip = find(r, "clip", &def.clip, &file.clips);
            let speed = def.speed.value;
            if !(speed.is_finite() && speed > 0.0) {
                r.error(
                    def.speed.offset,
                    format!("speed must be positive, found {speed}"),
                );
            }
            let clip = clip.filter(|&c| clips[c].is_some())?;
            Some(State {
                name: name.value.clone(),
                clip,
                speed,
                root_motion: def.root_motion,
                steer: def.steer.unwrap_or(def.root_motion),
            })
        })
        .collect()
}

/// Compiles every transition, reporting what is wrong with each.
fn check_transitions(
    r: &mut Reporter<'_>,
    file: &ControllerFile,
    states: &[Option<State>],
    clips: &[Option<ClipData>],
    parameters: &[Parameter],
    tick_rate: f64,
) -> Vec<Option<Transition>> {
    file.transitions
        .iter()
        .enumerate()
        .map(|(index, t)| {
            let from = if t.from.value == ANY_STATE {
                Some(None)
            } else {
                find(r, "state", &t.from, &file.states).map(Some)
            };
            let to = find(r, "state", &t.to, &file.states);
            let condition = compile_condition(r, &t.when, parameters);
            let blend = check_blend(r, t.blend.as_ref());
            let target = to
                .and_then(|s| states[s].as_ref())
                .and_then(|s| clips[s.clip].as_ref());
            let search = check_search(r, t, target, tick_rate);
            Some(Transition {
                index,
                from: from?,
                to: to?,
                condition: condition?,
                priority: t.priority,
                blend: blend?,
                max_wait_frames: search?.0,
                entry: search?.1,
                wait_penalty: t.search.wait_penalty.value,
            })
        })
        .collect()
}

/// Compiles a condition, resolving parameter names.
fn compile_condition(
    r: &mut Reporter<'_>,
    def: &ConditionDef,
    parameters: &[Parameter],
) -> Option<Condition> {
    let mut param = |name: &Spanned<String>| {
        let found = parameters.iter().position(|p| p.name == name.value);
        if found.is_none() {
            let mut message = format!(
                "parameter \"{}\" is used but never bound (declare it under parameters)",
                name.value
            );
            if let Some(best) = super::diagnostics::did_you_mean(
                &name.value,
                parameters.iter().map(|p| p.name.as_str()),
            ) {
                message.push_str(&format!("; did you mean \"{best}\"?"));
            }
            r.error(name.offset, message);
        }
        found
    };
    let compare = |p: Option<usize>, op, v: f32| p.map(|p| Condition::Compare(p, op, v));
    match def {
        ConditionDef::Always => Some(Condition::Always),
        ConditionDef::Gt(p, v) => compare(param(p), Compare::Gt, *v),
        ConditionDef::Ge(p, v) => compare(param(p), Compare::Ge, *v),
        ConditionDef::Lt(p, v) => compare(param(p), Compare::Lt, *v),
        ConditionDef::Le(p, v) => compare(param(p), Compare::Le, *v),
        ConditionDef::Held(p) => param(p).map(Condition::Held),
        ConditionDef::StateTime(t) => {
            if !(t.value.is_finite() && t.value >= 0.0) {
                r.error(
                    t.offset,
                    format!("state time must be 0 or more seconds, found {}", t.value),
                );
                return None;
            }
            Some(Condition::StateTime(f64::from(t.value)))
        }
        ConditionDef::ClipEnded => Some(Condition::ClipEnded),
        ConditionDef::ClipRemaining(t) => {
            if !(t.value.is_finite() && t.value >= 0.0) {
                r.error(
                    t.offset,
                    format!(
                        "remaining time must be 0 or more seconds, found {}",
                        t.value
                    ),
                );
                return None;
            }
            Some(Condition::ClipRemaining(f64::from(t.value)))
        }
        ConditionDef::And(all) => all_of(r, all, parameters).map(Condition::And),
        ConditionDef::Or(any) => all_of(r, any, parameters).map(Condition::Or),
        ConditionDef::Not(inner) => {
            compile_condition(r, inner, parameters).map(|c| Condition::Not(Box::new(c)))
        }
    }
}

/// Compiles a list of conditions, reporting every bad one.
fn all_of(
    r: &mut Reporter<'_>,
    defs: &[ConditionDef],
    parameters: &[Parameter],
) -> Option<Vec<Condition>> {
    let compiled: Vec<Option<Condition>> = defs
        .iter()
        .map(|d| compile_condition(r, d, parameters))
        .collect();
    compiled.into_iter().collect()
}

/// Checks a blend's numbers and builds its spec.
fn check_blend(r: &mut Reporter<'_>, def: Option<&BlendDef>) -> Option<BlendSpec> {
    let positive = |r: &mut Reporter<'_>, what: &str, v: &Spanned<f32>| {
        let ok = v.value.is_finite() && v.value > 0.0;
        if !ok {
            r.error(
                v.offset,
                format!("{what} must be positive, found {}", v.value),
            );
        }
        ok.then_some(v.value)
    };
    match def {
        None => Some(BlendSpec::Inertialize(InertializeConfig::default())),
        Some(BlendDef::Cut) => Some(BlendSpec::Cut),
        Some(BlendDef::Crossfade { duration }) => positive(r, "crossfade duration", duration)
            .map(|duration| BlendSpec::Crossfade { duration }),
        Some(BlendDef::Inertialize { halflife }) => positive(r, "halflife", halflife)
            .map(|h| BlendSpec::Inertialize(InertializeConfig::spring(h))),
        Some(BlendDef::Dead { duration, halflife }) => {
            let d = positive(r, "dead-blend duration", duration);
            let h = positive(r, "halflife", halflife);
            Some(BlendSpec::Dead {
                duration: d?,
                halflife: h?,
            })
        }
        Some(BlendDef::Quintic { duration }) => positive(r, "quintic duration", duration)
            .map(|d| BlendSpec::Inertialize(InertializeConfig::quintic(d, false))),
    }
}

/// Checks the search settings against the target clip; returns the
/// longest wait in frames and the entry range in frames.
fn check_search(
    r: &mut Reporter<'_>,
    t: &TransitionDef,
    target: Option<&ClipData>,
    tick_rate: f64,
) -> Option<(usize, (usize, usize))> {
    let s = &t.search;
    let mut ok = true;
    let look = s.max_wait.value;
    if !(look.is_finite() && look >= 0.0) {
        r.error(
            s.max_wait.offset,
            format!("max_wait must be 0 or more seconds, found {look}"),
        );
        ok = false;
    }
    let penalty = s.wait_penalty.value;
    if !(penalty.is_finite() && penalty >= 0.0) {
        r.error(
            s.wait_penalty.offset,
            format!("wait_penalty must be 0 or more, found {penalty}"),
        );
        ok = false;
    }
    let target = target?;
    let frames = target.frames();
    let duration = (frames - 1) as f64 / tick_rate;
    let entry =
        match &s.entry {
            None => (0, frames),
            Some((start, end)) => {
                let (a, b) = (f64::from(start.value), f64::from(end.value));
                let slack = 0.5 / tick_rate;
                if !(a.is_finite() && a >= 0.0 && a <= duration + slack) {
                    r.error(start.offset, format!(
                    "entry start {a} s is outside the target clip \"{}\" (0 to {duration:.3} s)",
                    target.name
                ));
                    ok = false;
                }
                if !(b.is_finite() && b <= duration + slack) {
                    r.error(end.offset, format!(
                    "entry end {b} s is outside the target clip \"{}\" (0 to {duration:.3} s)",
                    target.name
                ));
                    ok = false;
                } else if b < a {
                    r.error(
                        end.offset,
                        format!("entry end {b} s is before its start {a} s"),
                    );
                    ok = false;
                }
                let first = (a * tick_rate).round().max(0.0) as usize;
                let last = ((b * tick_rate).round() as usize).min(frames - 1);
                (first.min(frames - 1), last.max(first) + 1)
            }
        };
    ok.then(|| ((f64::from(look) * tick_rate).round() as usize, entry))
}

/// Reports states that no chain of transitions reaches from the initial one.
/// Works on the names as written, so that a transition with some other
/// problem still counts as an edge (one mistake gives one error).
fn unreachable_states(r: &mut Reporter<'_>, file: &ControllerFile, initial: usize) {
    let n = file.states.0.len();
    let index = |name: &str| file.states.0.iter().position(|(s, _)| s.value == name);
    let edges: Vec<(Option<usize>, usize)> = file
        .transitions
        .iter()
        .filter_map(|t| {
            let to = index(&t.to.value)?;
            let from = if t.from.value == ANY_STATE {
                None
            } else {
                Some(index(&t.from.value)?)
            };
            Some((from, to))
        })
        .collect();
    let mut reached = vec![false; n];
    reached[initial] = true;
    let mut changed = true;
    while changed {
        changed = false;
        for &(from, to) in &edges {
            let from_reached = match from {
                Some(f) => reached[f],
                None => (0..n).any(|s| s != to && reached[s]),
            };
            if from_reached && !reached[to] {
                reached[to] = true;
                changed = true;
            }
        }
    }
    let initial_name = &file.initial.value;
    for (s, (name, _)) in file.states.0.iter().enumerate() {
        if !reached[s]
            && file.states.0[..s]
                .iter()
                .all(|(n, _)| n.value != name.value)
        {
            r.error(
                name.offset,
                format!(
                    "state \"{}\" is unreachable: no chain of transitions leads to it from the initial state \"{initial_name}\"",
                    name.value
                ),
            );
        }
    }
}
