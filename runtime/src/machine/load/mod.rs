//! Loading a states file: parse, check everything, report every problem at
//! once with `FILE:LINE:COLUMN`, then prepare clips and matrices.
//!
//! Checks, in order of the file:
//! * names: duplicate clips, states, parameters, buttons; unknown clip,
//!   state and parameter names (with a did-you-mean);
//! * clips: the file exists (and, if it sits under `${CLIPGRAPH_MOCAP_DIR}`,
//!   whether that folder does), reads as BVH, and maps onto the controller's
//!   skeleton after its joint map; trims inside the clip;
//! * mirrors (`mirror_of`): the source is a clip with a file, no field of
//!   the source is written on the mirror, the joints of `mirror_pairs`
//!   exist, and each pair's parents and bones match;
//! * parameters used by conditions but never declared, or used as another
//!   type (a bool compared with a number, a float tested as a trigger);
//!   buttons used by parameters but never bound; game parameters named like
//!   a button; float defaults outside their range; keys that do not exist,
//!   and key bindings of parameters that are not bools or triggers;
//! * numbers: tick rate, speeds, durations, halflives, windows, penalties,
//!   dead zone, turn rate, foot-locking distances;
//! * foot locking: each foot is a joint with a toe → ankle → knee → hip
//!   chain above it;
//! * clip events: named, inside their clip, not named like the footsteps
//!   the clip's contacts make;
//! * layers (`layers:`): clips, states, transitions and weights as above;
//!   mask joints that exist, mask weights in 0..1, no mask reaching the
//!   root, the hips or a leg (see [`crate::machine::overlay`]);
//! * states that no chain of transitions reaches from the initial state.

//!
//! The load-time half of the state machine lives here: the file's `schema`,
//! its text positions (`source`), `diagnostics`, [`paths`], clip
//! preparation (`clips`, from a `clip_source`), the similarity `matrices`,
//! `foot_contacts`, clip `markers` (written events and footsteps), and
//! `bake`d definitions. The per-tick half is in
//! `machine::tick`.

pub(super) mod bake;
mod blend_spaces;
pub(super) mod clip_source;
pub(super) mod clips;
pub(super) mod diagnostics;
pub(super) mod foot_contacts;
pub(super) mod markers;
mod matching;
pub(super) mod matrices;
mod overlays;
pub mod paths;
pub(super) mod schema;
pub(super) mod source;

use crate::blend::InertializeConfig;
use crate::machine::bindings::{
    Bindings, ButtonBinding, ButtonInput, ParameterBinding, StickSource, known_keys,
};
use crate::machine::clip_source::{ClipSource, FileClips};
use crate::machine::clips::{
    ClipProblem, at_tick_rate, clip_data, onto, prepare_read, renamed_skeleton, renames, trim,
};
use crate::machine::condition::{Compare, Condition};
use crate::machine::definition::{
    BlendSpec, ClipData, Definition, Parameter, ParameterSource, State, Transition,
};
use crate::machine::diagnostics::{Diagnostic, LoadErrors, Reporter, unknown_name};
use crate::machine::markers::written;
use crate::machine::params::ParameterKind;
use crate::machine::schema::{
    BlendDef, ButtonSource, ClipDef, ConditionDef, ControllerFile, MotionMatchingDef, Named,
    ParameterDef, StateDef, StickBinding, TransitionDef,
};
use crate::machine::source::{Spanned, with_scanner};
use crate::similarity::SimilarityMatrix;
use crate::skeleton::Skeleton;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// The name that means "any state" in a transition's `from`.
pub const ANY_STATE: &str = "*";

/// The tick rates a states file may ask for, per second. A tick of 1 ms is
/// finer than any display or physics step needs, and the similarity
/// matrices grow with the square of the rate: at 10,000 per second a pair
/// of 30 s clips needs 3.6 GB.
pub const TICK_RATES: std::ops::RangeInclusive<f64> = 1.0..=1000.0;

/// The playback speeds a state may have. The top bound is also the most
/// frames of its clip one tick may advance; the bottom keeps every pending
/// transition's countdown (frames left ÷ speed ticks) finite and short.
pub const SPEEDS: std::ops::RangeInclusive<f32> = 0.01..=100.0;

/// The scales a clip may have, metres per file unit. The BVH reader keeps
/// numbers within 10⁹, so scaled lengths stay within 10¹⁵, which foot
/// locking's IK can still square; at 10³⁰ its leg lengths overflowed to NaN.
pub const SCALES: std::ops::RangeInclusive<f64> = 1e-6..=1e6;

/// The most frames a clip may have once resampled to the tick rate: about
/// 17 minutes at 1000 per second, 4.9 hours at 60.
pub const MAX_CLIP_FRAMES: usize = 1 << 20;

/// The largest states file, in bytes (4 MiB): a file of 10,000 states is
/// about 0.6 MiB.
pub const MAX_SOURCE_BYTES: usize = 4 << 20;

/// The memory budget when neither the states file (`memory_budget_mb`) nor
/// [`LoadOptions`] sets one: 1 GiB for the resampled clips, their matching
/// features and the similarity matrices together.
pub const DEFAULT_MEMORY_BUDGET: u64 = 1 << 30;

/// How a states file is loaded from code.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// The most bytes the prepared clips, features and matrices may take;
    /// it overrides the file's `memory_budget_mb`. `None`: the file's, or
    /// [`DEFAULT_MEMORY_BUDGET`].
    pub memory_budget: Option<u64>,
}

/// Bytes promised against the memory budget so far.
struct Budget {
    limit: f64,
    used: f64,
}

impl Budget {
    /// Takes `bytes` from the budget, or returns the total it would reach.
    fn take(&mut self, bytes: f64) -> Result<(), f64> {
        let total = self.used + bytes;
        if total > self.limit {
            return Err(total);
        }
        self.used = total;
        Ok(())
    }
}

/// The error for a states file of `bytes` bytes, over [`MAX_SOURCE_BYTES`].
fn too_large(path: &Path, bytes: u64) -> LoadErrors {
    LoadErrors(vec![Diagnostic {
        file: path.to_path_buf(),
        line: 0,
        column: 0,
        message: format!(
            "the states file is {}, larger than the {} a states file may be",
            mib(bytes as f64),
            mib(MAX_SOURCE_BYTES as f64)
        ),
    }])
}

/// Bytes as MiB, for messages.
fn mib(bytes: f64) -> String {
    format!("{:.1} MiB", bytes / f64::from(1u32 << 20))
}

/// Loads and validates a states file.
pub fn load(path: &Path) -> Result<Definition, LoadErrors> {
    load_with(path, &LoadOptions::default())
}

/// Loads and validates a states file with options (a memory budget).
pub fn load_with(path: &Path, options: &LoadOptions) -> Result<Definition, LoadErrors> {
    if let Some(bytes) = std::fs::metadata(path)
        .map(|m| m.len())
        .ok()
        .filter(|&b| b > MAX_SOURCE_BYTES as u64)
    {
        return Err(too_large(path, bytes));
    }
    let source = std::fs::read_to_string(path).map_err(|e| {
        LoadErrors(vec![Diagnostic {
            file: path.to_path_buf(),
            line: 0,
            column: 0,
            message: format!("cannot read states file: {e}"),
        }])
    })?;
    load_source_with(path, &source, options)
}

/// Loads and validates states-file text; `path` names it in errors and
/// anchors its relative clip paths.
pub fn load_source(path: &Path, source: &str) -> Result<Definition, LoadErrors> {
    load_source_with(path, source, &LoadOptions::default())
}

/// [`load_source`] with options (a memory budget).
pub fn load_source_with(
    path: &Path,
    source: &str,
    options: &LoadOptions,
) -> Result<Definition, LoadErrors> {
    load_source_from(path, source, options, &mut FileClips::new(path))
}

/// Loads and validates states-file text whose clips come from `clips`;
/// `path` names it in errors. A clip the source cannot hand over is
/// reported at its `file:`, like a missing file.
pub fn load_source_from(
    path: &Path,
    source: &str,
    options: &LoadOptions,
    clips: &mut dyn ClipSource,
) -> Result<Definition, LoadErrors> {
    if source.len() > MAX_SOURCE_BYTES {
        return Err(too_large(path, source.len() as u64));
    }
    let mut r = Reporter::new(path, source);
    let ron_options =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let file: ControllerFile = match with_scanner(source, || ron_options.from_str(source)) {
        Ok(file) => file,
        Err(e) => {
            r.error_at(e.span.start.line, e.span.start.col, e.code.to_string());
            return Err(r.finish().expect_err("an error was reported"));
        }
    };
    let tick_rate = file.tick_rate.value;
    if !TICK_RATES.contains(&tick_rate) {
        r.error(
            file.tick_rate.offset,
            format!(
                "tick_rate must be between {} and {} per second, found {tick_rate}",
                TICK_RATES.start(),
                TICK_RATES.end()
            ),
        );
    }
    let tick_rate = if r.has_errors() { 60.0 } else { tick_rate };
    let mut budget = memory_budget(&mut r, &file, options);
    check_weights(&mut r, &file, source);
    duplicates(&mut r, "clip", &file.clips);
    duplicates(&mut r, "state", &file.states);
    duplicates(&mut r, "parameter", &file.parameters);
    duplicates(&mut r, "button", &file.bindings.buttons);
    duplicates(&mut r, "parameter binding", &file.bindings.parameters);
    let (skeleton, clips) = load_clips(&mut r, clips, &file, tick_rate, &mut budget);
    let mut bindings = check_bindings(&mut r, &file);
    let parameters = check_parameters(&mut r, &file, &bindings);
    bindings.parameters = check_parameter_bindings(&mut r, &file, &parameters);
    let state_index = NameIndex::of(&file.states);
    let states = check_states(&mut r, &file, &clips, (&parameters, tick_rate));
    let overlays = overlays::check(&mut r, &file, &clips, skeleton.as_deref(), &parameters);
    always_cycles(&mut r, &file, &state_index);
    let initial = find(&mut r, "state", &file.initial, (&file.states, &state_index));
    let transitions = check_transitions(
        &mut r,
        (&file, &state_index),
        &states,
        &clips,
        &parameters,
        tick_rate,
    );
    let turn_rate = file.locomotion.turn_rate.value;
    if !(turn_rate.is_finite() && turn_rate >= 0.0) {
        r.error(
            file.locomotion.turn_rate.offset,
            format!("turn_rate must be 0 or more degrees per second, found {turn_rate}"),
        );
    }
    if let Some(initial) = initial {
        unreachable_states(&mut r, &file, &state_index, initial);
    }
    let feet = file
        .foot_locking
        .as_ref()
        .filter(|f| f.enabled)
        .and_then(|f| skeleton.as_ref().map(|s| (f, s)))
        .map(|(f, s)| crate::machine::foot_contacts::check(&mut r, f, s));
    r.finish()?;
    let skeleton = skeleton.expect("no errors means the clips loaded");
    let mut clips: Vec<ClipData> = clips.into_iter().map(|c| c.expect("no errors")).collect();
    let mut played = vec![false; clips.len()];
    for c in states.iter().flatten().flat_map(State::clips) {
        played[c] = true;
    }
    let foot_locking =
        feet.map(|settings| crate::machine::foot_contacts::prepare(settings, &clips, &played));
    let footsteps: Vec<bool> = file.clips.0.iter().map(|(_, c)| c.footsteps).collect();
    crate::machine::markers::add_footsteps(
        &mut clips,
        &footsteps,
        &skeleton,
        foot_locking.as_ref(),
    );
    let mut transitions: Vec<Transition> = transitions.into_iter().flatten().collect();
    transitions.sort_by_key(|t| (std::cmp::Reverse(t.priority), t.index));
    let states: Vec<State> = states.into_iter().map(|s| s.expect("no errors")).collect();
    let overlays = overlays
        .into_iter()
        .map(|o| o.expect("no errors"))
        .collect();
    let matching = file.matching.config();
    check_matrix_budget(
        path,
        source,
        &file,
        &clips,
        &states,
        &transitions,
        &mut budget,
    )?;
    let (matrices, matrix_index) =
        crate::machine::matrices::build(&clips, &states, &transitions, &matching).map_err(
            |message| {
                let mut r = Reporter::new(path, source);
                r.error(None, message);
                r.finish().expect_err("an error was reported")
            },
        )?;
    let matrix_spreads = matrices.iter().map(SimilarityMatrix::spread).collect();
    Ok(Definition {
        id: crate::machine::params::next_definition_id(),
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
        overlays,
    })
}

/// The memory budget in bytes: the options', the file's or the default.
fn memory_budget(r: &mut Reporter<'_>, file: &ControllerFile, options: &LoadOptions) -> Budget {
    let written = file.memory_budget_mb.as_ref().and_then(|mb| {
        let ok = mb.value.is_finite() && mb.value > 0.0;
        if !ok {
            r.error(
                mb.offset,
                format!(
                    "memory_budget_mb must be a positive number of MiB, found {}",
                    mb.value
                ),
            );
        }
        ok.then(|| mb.value * f64::from(1u32 << 20))
    });
    let limit = match options.memory_budget {
        Some(bytes) => bytes as f64,
        None => written.unwrap_or(DEFAULT_MEMORY_BUDGET as f64),
    };
    Budget { limit, used: 0.0 }
}

/// Matching weights must be finite and not negative.
fn check_weights(r: &mut Reporter<'_>, file: &ControllerFile, source: &str) {
    for (name, weight) in file.matching.weights.written() {
        if let Some(w) = weight.filter(|w| !(w.value.is_finite() && w.value >= 0.0)) {
            r.error(
                w.offset.or_else(|| key_offset(source, name)),
                format!(
                    "weight {name} must be finite and 0 or more, found {}",
                    w.value
                ),
            );
        }
    }
}

/// Where the value of the field `key:` is written, for a value no token holds (`NaN`
/// and `inf` are not numbers to the span scanner): the first occurrence of
/// the key not inside a name or a string and followed by a colon. The
/// weight names are fields nowhere else in a states file.
fn key_offset(source: &str, key: &str) -> Option<usize> {
    source.match_indices(key).find_map(|(at, _)| {
        let before = source[..at].chars().next_back();
        let word = |c: char| c.is_alphanumeric() || c == '_' || c == '"';
        let after = source[at + key.len()..].trim_start().strip_prefix(':')?;
        let value = after.trim_start();
        before
            .is_none_or(|c| !word(c))
            .then(|| source.len() - value.len())
    })
}

/// Checks, before any is built, that the matching features and the
/// similarity matrices fit the memory budget left after the clips; an error
/// names the pair that does not fit, at the first transition needing it.
fn check_matrix_budget(
    path: &Path,
    source: &str,
    file: &ControllerFile,
    clips: &[ClipData],
    states: &[State],
    transitions: &[Transition],
    budget: &mut Budget,
) -> Result<(), LoadErrors> {
    let pairs = crate::machine::matrices::pairs(clips.len(), states, transitions);
    let (features, matrices) =
        crate::machine::matrices::estimate(clips, &pairs, &file.matching.config());
    let mut r = Reporter::new(path, source);
    if let Err(total) = budget.take(features) {
        r.error(
            None,
            format!(
                "the matching features need {}, which brings the total to {}, over the memory budget of {}; trim the clips, lower tick_rate, or raise memory_budget_mb",
                mib(features),
                mib(total),
                mib(budget.limit)
            ),
        );
        return r.finish();
    }
    for (&(a, b), &bytes) in pairs.iter().zip(&matrices) {
        if let Err(total) = budget.take(bytes) {
            let at = first_transition_using(file, states, transitions, (a, b));
            r.error(
                at,
                format!(
                    "the similarity matrix of clips \"{}\" → \"{}\" ({} × {} frames) needs {}, which brings the total to {}, over the memory budget of {}; trim the clips, lower tick_rate, or raise memory_budget_mb",
                    clips[a].name,
                    clips[b].name,
                    clips[a].frames(),
                    clips[b].frames(),
                    mib(bytes),
                    mib(total),
                    mib(budget.limit)
                ),
            );
            return r.finish();
        }
    }
    Ok(())
}

/// Where the first transition (in file order) that needs the matrix of a
/// clip pair is written: its `to`.
fn first_transition_using(
    file: &ControllerFile,
    states: &[State],
    transitions: &[Transition],
    (a, b): (usize, usize),
) -> Option<usize> {
    transitions
        .iter()
        .filter(|t| states[t.to].entry_clips().any(|c| c == b))
        .filter(|t| {
            states.iter().enumerate().any(|(s, state)| {
                state.clips().any(|c| c == a) && t.from.map_or(s != t.to, |f| f == s)
            })
        })
        .map(|t| t.index)
        .min()
        .and_then(|i| file.transitions[i].to.offset)
}

/// Reports names that appear twice in a map.
fn duplicates<T>(r: &mut Reporter<'_>, what: &str, named: &Named<T>) {
    let index = NameIndex::of(named);
    for (i, (name, _)) in named.0.iter().enumerate() {
        if index.get(&name.value) != Some(i) {
            r.error(
                name.offset,
                format!("{what} \"{}\" is defined twice", name.value),
            );
        }
    }
}

/// The position of each name in a map (its first entry), so that a file
/// of thousands of states is looked up in linear time.
struct NameIndex<'a>(HashMap<&'a str, usize>);

impl<'a> NameIndex<'a> {
    fn of<T>(named: &'a Named<T>) -> NameIndex<'a> {
        let mut index = HashMap::with_capacity(named.0.len());
        for (i, (name, _)) in named.0.iter().enumerate() {
            index.entry(name.value.as_str()).or_insert(i);
        }
        NameIndex(index)
    }

    fn get(&self, name: &str) -> Option<usize> {
        self.0.get(name).copied()
    }
}

/// The index of a name in a map, or an "unknown" error with a suggestion.
fn find<T>(
    r: &mut Reporter<'_>,
    what: &str,
    name: &Spanned<String>,
    (named, index): (&Named<T>, &NameIndex<'_>),
) -> Option<usize> {
    let found = index.get(&name.value);
    if found.is_none() {
        let known = named.0.iter().map(|(n, _)| n.value.as_str());
        r.error(name.offset, unknown(what, &name.value, known));
    }
    found
}

/// Names longer than this are not compared for a did-you-mean (the
/// comparison costs the product of the lengths) and are shortened in
/// messages.
const LONG_NAME: usize = 256;

/// `unknown {what} "name"`, as [`unknown_name`] says it, but without a
/// suggestion and shortened for a name longer than [`LONG_NAME`].
fn unknown<'c>(
    what: &str,
    name: &str,
    candidates: impl IntoIterator<Item = &'c str> + Clone,
) -> String {
    if name.len() <= LONG_NAME {
        return unknown_name(what, name, candidates);
    }
    let start: String = name.chars().take(32).collect();
    format!("unknown {what} \"{start}…\" ({} bytes long)", name.len())
}

/// A did-you-mean for names up to [`LONG_NAME`] bytes.
fn suggestion<'c>(name: &str, candidates: impl IntoIterator<Item = &'c str>) -> Option<&'c str> {
    if name.len() > LONG_NAME {
        return None;
    }
    crate::machine::diagnostics::did_you_mean(name, candidates)
}

/// Reads, converts, maps and resamples every clip with a file, then makes
/// the mirrors of them ([`mirrors`]). The first clip that loads sets the
/// controller's skeleton.
fn load_clips(
    r: &mut Reporter<'_>,
    source: &mut dyn ClipSource,
    file: &ControllerFile,
    tick_rate: f64,
    budget: &mut Budget,
) -> (Option<Arc<Skeleton>>, Vec<Option<ClipData>>) {
    let mut skeleton: Option<Arc<Skeleton>> = None;
    let mut out = Vec::with_capacity(file.clips.0.len());
    for (name, def) in &file.clips.0 {
        if def.mirror_of.is_some() {
            out.push(None);
            continue;
        }
        let mut problems = Vec::new();
        let scale = def.scale.value;
        if !SCALES.contains(&scale) {
            problems.push(ClipProblem {
                offset: def.scale.offset,
                message: format!(
                    "scale must be between {:e} and {:e} (metres per file unit), found {scale}",
                    SCALES.start(),
                    SCALES.end()
                ),
            });
        }
        if let Some((first, _)) = def.mirror_pairs.0.first() {
            problems.push(ClipProblem {
                offset: first.offset,
                message: "mirror_pairs belong to a clip with mirror_of".into(),
            });
        }
        let prepared = if problems.is_empty() {
            let at = (&name.value[..], def);
            prepare_clip(
                source,
                at,
                (&mut skeleton, &mut problems),
                tick_rate,
                budget,
            )
            .map_err(|p| p.or_at(name.offset))
        } else {
            Err(problems.remove(0))
        };
        for p in problems {
            r.error(p.offset, p.message);
        }
        match prepared {
            Ok(mut data) => {
                data.markers = written(r, (&name.value, def), Some(&data), tick_rate);
                out.push(Some(data));
            }
            Err(p) => {
                r.error(p.offset, p.message);
                written(r, (&name.value, def), None, tick_rate);
                out.push(None);
            }
        }
    }
    if file.clips.0.is_empty() {
        r.error(Some(0), "the controller has no clips");
    }
    mirrors(r, file, &mut out, tick_rate, budget);
    (skeleton, out)
}

/// Makes every `mirror_of` clip from its source, once the sources are
/// loaded. A mirror of a mirror is refused (it would be the clip itself),
/// as are fields that belong to the source (`file`, `scale`, `trim`,
/// `joint_map`, `close_loop`), unknown joints in `mirror_pairs`, and pairs whose bones
/// are not mirror images.
fn mirrors(
    r: &mut Reporter<'_>,
    file: &ControllerFile,
    out: &mut [Option<ClipData>],
    tick_rate: f64,
    budget: &mut Budget,
) {
    let index = NameIndex::of(&file.clips);
    for (i, (name, def)) in file.clips.0.iter().enumerate() {
        let Some(of) = &def.mirror_of else { continue };
        for (offset, field) in [
            (def.file.as_ref().and_then(|f| f.offset), "file"),
            (def.scale.offset, "scale"),
            (def.trim.as_ref().and_then(|t| t.0.offset), "trim"),
            (
                def.joint_map.0.first().and_then(|(k, _)| k.offset),
                "joint_map",
            ),
        ] {
            if offset.is_some() {
                r.error(
                    offset,
                    format!(
                        "clip {} is a mirror: its {field} is its source's ({}); write it there",
                        name.value, of.value
                    ),
                );
            }
        }
        if def.close_loop {
            r.error(
                of.offset,
                format!(
                    "clip {} is a mirror: its close_loop is its source's ({}); write it there",
                    name.value, of.value
                ),
            );
        }
        let Some(s) = find(r, "clip", of, (&file.clips, &index)) else {
            continue;
        };
        if let Some(chain) = &file.clips.0[s].1.mirror_of {
            r.error(
                of.offset,
                format!(
                    "clip {} is itself a mirror (of {}), and a mirror of a mirror is the clip itself: use {} instead",
                    of.value, chain.value, chain.value
                ),
            );
            continue;
        }
        let Some(source) = out[s].as_ref() else {
            continue; // its own errors are reported
        };
        match mirrored((&name.value, def), of, source) {
            Ok(data) => {
                if let Err(p) = check_clip_size(&data.clip, tick_rate, budget, def) {
                    r.error(p.offset, p.message);
                }
                out[i] = Some(data);
            }
            Err(problems) => {
                for p in problems {
                    r.error(p.offset, p.message);
                }
            }
        }
    }
}

/// The clip `name`, the mirror image of a loaded clip, with the pairs of
/// `def`'s `mirror_pairs` on top of those paired by name; it loops as its
/// source does unless `def` says. Problems point at the pair table's
/// entries where they name one, else at `mirror_of`.
fn mirrored(
    (name, def): (&str, &ClipDef),
    of: &Spanned<String>,
    source: &ClipData,
) -> Result<ClipData, Vec<ClipProblem>> {
    use crate::mirror::{MirrorError, MirrorMap, mirror_clip};
    let skeleton = source.clip.skeleton();
    let mut problems = Vec::new();
    for name in def.mirror_pairs.0.iter().flat_map(|(a, b)| [a, b]) {
        if skeleton.find(&name.value).is_none() {
            problems.push(ClipProblem {
                offset: name.offset,
                message: unknown_name(
                    "joint",
                    &name.value,
                    skeleton.names.iter().map(String::as_str),
                ),
            });
        }
    }
    if !problems.is_empty() {
        return Err(problems);
    }
    let table: Vec<(String, String)> = def
        .mirror_pairs
        .0
        .iter()
        .map(|(a, b)| (a.value.clone(), b.value.clone()))
        .collect();
    // The table entry that names a joint, for positions.
    let entry = |joint: &str| {
        def.mirror_pairs
            .0
            .iter()
            .find(|(a, b)| joint.starts_with(&a.value) || joint.starts_with(&b.value))
            .and_then(|(a, _)| a.offset)
            .or(of.offset)
    };
    let at_source = |message: String| ClipProblem {
        offset: of.offset,
        message: format!("cannot mirror clip {}: {message}", of.value),
    };
    let map = MirrorMap::for_clip(&source.clip, &table).map_err(|e| match e {
        MirrorError::Mismatch(pairs) => pairs
            .iter()
            .map(|m| ClipProblem {
                offset: entry(&m.joint),
                message: m.to_string(),
            })
            .collect(),
        MirrorError::Hierarchy { ref joint, .. } => vec![ClipProblem {
            offset: entry(joint),
            message: e.to_string(),
        }],
        other => vec![at_source(other.to_string())],
    })?;
    let mut data = clip_data(
        name,
        &source.file,
        mirror_clip(&source.clip, &map),
        def.looping.unwrap_or(source.looping),
    );
    data.mirror_of = Some(of.value.clone());
    Ok(data)
}

/// Takes one clip from the source and prepares it: converted, mapped onto
/// the controller's skeleton (set by the first clip), trimmed and resampled.
/// Problems with the joint map are pushed to `problems`.
fn prepare_clip(
    source: &mut dyn ClipSource,
    (name, def): (&str, &ClipDef),
    (skeleton, problems): (&mut Option<Arc<Skeleton>>, &mut Vec<ClipProblem>),
    tick_rate: f64,
    budget: &mut Budget,
) -> Result<ClipData, ClipProblem> {
    let Some(written) = &def.file else {
        return Err(ClipProblem {
            offset: None,
            message: "the clip has no file (or mirror_of)".into(),
        });
    };
    let written = &written.value;
    let at_file = |message| ClipProblem {
        offset: def.at(),
        message,
    };
    let clip = source.clip(written).map_err(at_file)?;
    let file = source.file(written);
    let clip = prepare_read(clip, def, &file.display().to_string())?;
    let table = renames(def, clip.skeleton(), problems);
    let target = skeleton
        .get_or_insert_with(|| Arc::new(renamed_skeleton(clip.skeleton(), &table)))
        .clone();
    let clip = onto(&clip, &target, &table, def)?;
    let clip = trim(&clip, def)?;
    check_clip_size(&clip, tick_rate, budget, def)?;
    let clip = at_tick_rate(clip, tick_rate, def)?;
    let looping = def.looping.unwrap_or(false);
    let clip = match (def.close_loop, looping) {
        (false, _) => clip,
        (true, true) => crate::editing::close_loop(&clip),
        (true, false) => {
            return Err(ClipProblem {
                offset: def.at(),
                message: "close_loop needs a looping clip: say `looping: true`".into(),
            });
        }
    };
    Ok(clip_data(name, &file, clip, looping))
}

/// Checks, before resampling, that a clip at the tick rate has at most
/// [`MAX_CLIP_FRAMES`] frames and fits the memory budget.
fn check_clip_size(
    clip: &crate::Clip,
    tick_rate: f64,
    budget: &mut Budget,
    def: &crate::machine::schema::ClipDef,
) -> Result<(), ClipProblem> {
    let problem = |message| ClipProblem {
        offset: def.at(),
        message,
    };
    let frames = ((clip.frame_count() - 1) as f64 * clip.frame_time() * tick_rate).floor() + 1.0;
    if frames > MAX_CLIP_FRAMES as f64 {
        return Err(problem(format!(
            "the clip has {frames:.0} frames at {tick_rate} per second, more than the {MAX_CLIP_FRAMES} a clip may have; trim it or lower tick_rate"
        )));
    }
    let joints = clip.joint_count() as f64;
    // Rotations, translations where the file has them, the root position,
    // and the root frame and root motion of every frame.
    let translations = if clip.translations(0).is_some() {
        12.0
    } else {
        0.0
    };
    let bytes = frames * (joints * (16.0 + translations) + 24.0 + 64.0);
    budget.take(bytes).map_err(|total| {
        problem(format!(
            "the clip at {tick_rate} per second ({frames:.0} frames of {} joints) needs {}, which brings the clips to {}, over the memory budget of {}; trim it, lower tick_rate, or raise memory_budget_mb",
            clip.joint_count(),
            mib(bytes),
            mib(total),
            mib(budget.limit)
        ))
    })
}

/// Compiles the bindings, checking key names, the dead zone and the
/// button count.
fn check_bindings(r: &mut Reporter<'_>, file: &ControllerFile) -> Bindings {
    let keys = known_keys();
    let mut key = |k: &Spanned<String>| {
        if !keys.contains(&k.value) {
            r.error(
                k.offset,
                unknown("key", &k.value, keys.iter().map(String::as_str)),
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
    if buttons.len() > crate::machine::input::Buttons::CAPACITY {
        r.error(
            file.bindings.buttons.0[64].0.offset,
            "a controller binds at most 64 buttons",
        );
    }
    Bindings {
        dead_zone: dz.value,
        stick,
        buttons,
        parameters: Vec::new(),
    }
}

/// Compiles the parameters: a button parameter must name a bound button; a
/// float's default and range must be finite, ordered, and hold the default;
/// a game parameter may not take a button's name.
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
                        if let Some(best) = suggestion(&b.value, names) {
                            message.push_str(&format!("; did you mean \"{best}\"?"));
                        }
                        r.error(b.offset, message);
                        ParameterSource::Button(0)
                    }
                },
                ParameterDef::Float { default, min, max } => {
                    check_float(r, &name.value, default, min.as_ref(), max.as_ref())
                }
                ParameterDef::Bool { default } => ParameterSource::Bool { default: *default },
                ParameterDef::Trigger => ParameterSource::Trigger,
            };
            if source.is_game() && bindings.button_index(&name.value).is_some() {
                r.error(
                    name.offset,
                    format!(
                        "parameter \"{}\" has the name of a button, which is input the tick derives; give the game's parameter a name of its own",
                        name.value
                    ),
                );
            }
            Parameter {
                name: name.value.clone(),
                source,
            }
        })
        .collect()
}

/// A float parameter's default and range: finite, `min <= max`, the
/// default inside.
fn check_float(
    r: &mut Reporter<'_>,
    name: &str,
    default: &Spanned<f32>,
    min: Option<&Spanned<f32>>,
    max: Option<&Spanned<f32>>,
) -> ParameterSource {
    let mut ok = true;
    for (what, v) in [("default", Some(default)), ("min", min), ("max", max)] {
        let Some(v) = v.filter(|v| !v.value.is_finite()) else {
            continue;
        };
        r.error(
            v.offset,
            format!(
                "the {what} of parameter \"{name}\" must be a finite number, found {}",
                v.value
            ),
        );
        ok = false;
    }
    let lo = min.map_or(f32::NEG_INFINITY, |m| m.value);
    let hi = max.map_or(f32::INFINITY, |m| m.value);
    if ok {
        if let (Some(min), Some(max)) = (min, max)
            && lo > hi
        {
            r.error(
                max.offset.or(min.offset),
                format!(
                    "parameter \"{name}\" has max {} below its min {}",
                    max.value, min.value
                ),
            );
        } else if !(lo..=hi).contains(&default.value) {
            r.error(
                default.offset.or(min.and_then(|m| m.offset)),
                format!(
                    "the default {} of parameter \"{name}\" is outside its range {lo} to {hi}",
                    default.value
                ),
            );
        }
    }
    ParameterSource::Float {
        default: default.value,
        min: lo,
        max: hi,
    }
}

/// Compiles `bindings.parameters`: each names a bool or trigger parameter.
fn check_parameter_bindings(
    r: &mut Reporter<'_>,
    file: &ControllerFile,
    parameters: &[Parameter],
) -> Vec<ParameterBinding> {
    let keys = known_keys();
    let mut bound = Vec::new();
    for (name, sources) in &file.bindings.parameters.0 {
        let found = parameters.iter().position(|p| p.name == name.value);
        let sources = sources
            .iter()
            .map(|s| match s {
                ButtonSource::Key(k) => {
                    if !keys.contains(&k.value) {
                        r.error(
                            k.offset,
                            unknown("key", &k.value, keys.iter().map(String::as_str)),
                        );
                    }
                    ButtonInput::Key(k.value.clone())
                }
                ButtonSource::Gamepad(g) => ButtonInput::Gamepad(*g),
            })
            .collect();
        match found.map(|i| (i, &parameters[i].source)) {
            None => r.error(
                name.offset,
                unknown(
                    "parameter",
                    &name.value,
                    parameters.iter().map(|p| p.name.as_str()),
                ),
            ),
            Some((parameter, ParameterSource::Bool { .. } | ParameterSource::Trigger)) => {
                bound.push(ParameterBinding {
                    name: name.value.clone(),
                    parameter,
                    sources,
                });
            }
            Some((_, source)) => r.error(
                name.offset,
                format!(
                    "parameter \"{}\" is a {}{}; keys bind only to the game's bool and trigger parameters",
                    name.value,
                    source.kind(),
                    if source.is_game() { "" } else { " derived from input" }
                ),
            ),
        }
    }
    bound
}

/// Compiles the states: their clips (or blend spaces) exist and their
/// speeds are positive.
/// A matching state: only `matching:` names its clips, its root moves by
/// root motion and speed is 1 (the database is at the tick rate).
fn matched_state(
    r: &mut Reporter<'_>,
    (name, def, matching): (&Spanned<String>, &StateDef, &MotionMatchingDef),
    (file, clip_index): (&ControllerFile, &NameIndex<'_>),
    clips: &[Option<ClipData>],
    (parameters, tick_rate): (&[Parameter], f64),
) -> Option<State> {
    let state = &name.value;
    if def.clip.is_some() || def.blend.is_some() {
        r.error(
            name.offset,
            format!(
                "state \"{state}\" names `matching` and a `clip` or `blend`: it plays one of them"
            ),
        );
    }
    if !def.root_motion || def.steer.is_some() || def.speed.value != 1.0 {
        r.error(
            name.offset,
            format!("matching state \"{state}\" moves by its clips' root motion at speed 1, steered by its trajectory: leave out root_motion, steer and speed"),
        );
    }
    let matching = matching::check(
        r,
        matching,
        (&file.clips, clip_index),
        clips,
        (parameters, tick_rate, name.offset),
    )?;
    Some(State {
        name: state.clone(),
        clip: matching.clips[0],
        blend: None,
        matching: Some(Box::new(matching)),
        speed: 1.0,
        root_motion: true,
        steer: false,
    })
}

fn check_states(
    r: &mut Reporter<'_>,
    file: &ControllerFile,
    clips: &[Option<ClipData>],
    (parameters, tick_rate): (&[Parameter], f64),
) -> Vec<Option<State>> {
    let clip_index = NameIndex::of(&file.clips);
    file.states
        .0
        .iter()
        .map(|(name, def)| {
            let speed = def.speed.value;
            if !SPEEDS.contains(&speed) {
                r.error(
                    def.speed.offset,
                    format!(
                        "speed must be between {} and {} (frames of the clip per tick), found {speed}",
                        SPEEDS.start(),
                        SPEEDS.end()
                    ),
                );
            }
            if let Some(matching) = &def.matching {
                return matched_state(r, (name, def, matching), (file, &clip_index), clips, (parameters, tick_rate));
            }
            let (clip, blend) = match (&def.clip, &def.blend) {
                (Some(clip), None) => (find(r, "clip", clip, (&file.clips, &clip_index))?, None),
                (None, Some(space)) => {
                    let space = blend_spaces::check(
                        r,
                        space,
                        (&file.clips, &clip_index),
                        clips,
                        parameters,
                    )?;
                    (space.members.first()?.clip, Some(space))
                }
                _ => {
                    r.error(
                        name.offset,
                        format!(
                            "state \"{}\" must name either a `clip` or a `blend` space",
                            name.value
                        ),
                    );
                    return None;
                }
            };
            clips[clip].as_ref()?;
            Some(State {
                name: name.value.clone(),
                clip,
                blend,
                matching: None,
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
    (file, state_index): (&ControllerFile, &NameIndex<'_>),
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
                find(r, "state", &t.from, (&file.states, state_index)).map(Some)
            };
            let to = find(r, "state", &t.to, (&file.states, state_index));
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

/// Compiles a condition, resolving parameter names and checking that each
/// is used as its type allows: floats compared with numbers, bools and
/// buttons tested with `Held` or `Is`, triggers with `Triggered`.
fn compile_condition(
    r: &mut Reporter<'_>,
    def: &ConditionDef,
    parameters: &[Parameter],
) -> Option<Condition> {
    let mut param = |name: &Spanned<String>, wanted: ParameterKind| {
        let Some(found) = parameters.iter().position(|p| p.name == name.value) else {
            let mut message = format!(
                "parameter \"{}\" is used but never bound (declare it under parameters)",
                name.value
            );
            if let Some(best) = suggestion(&name.value, parameters.iter().map(|p| p.name.as_str()))
            {
                message.push_str(&format!("; did you mean \"{best}\"?"));
            }
            r.error(name.offset, message);
            return None;
        };
        let kind = parameters[found].source.kind();
        if kind != wanted {
            r.error(name.offset, wrong_type(&name.value, kind, wanted));
            return None;
        }
        Some(found)
    };
    let compare = |p: Option<usize>, op, v: f32| p.map(|p| Condition::Compare(p, op, v));
    match def {
        ConditionDef::Always => Some(Condition::Always),
        ConditionDef::Gt(p, v) => compare(param(p, ParameterKind::Float), Compare::Gt, *v),
        ConditionDef::Ge(p, v) => compare(param(p, ParameterKind::Float), Compare::Ge, *v),
        ConditionDef::Lt(p, v) => compare(param(p, ParameterKind::Float), Compare::Lt, *v),
        ConditionDef::Le(p, v) => compare(param(p, ParameterKind::Float), Compare::Le, *v),
        ConditionDef::Held(p) | ConditionDef::Is(p) => {
            param(p, ParameterKind::Bool).map(Condition::Held)
        }
        ConditionDef::Triggered(p) => param(p, ParameterKind::Trigger).map(Condition::Triggered),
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

/// What a condition that uses a parameter as the wrong type is told.
fn wrong_type(name: &str, kind: ParameterKind, wanted: ParameterKind) -> String {
    let how = match kind {
        ParameterKind::Float => format!("compare it with a number, as in Gt(\"{name}\", 0.5)"),
        ParameterKind::Bool => format!("test it with Is(\"{name}\") or Held(\"{name}\")"),
        ParameterKind::Trigger => format!("test it with Triggered(\"{name}\")"),
    };
    let used = match wanted {
        ParameterKind::Float => "compared with a number",
        ParameterKind::Bool => "tested as a bool",
        ParameterKind::Trigger => "tested as a trigger",
    };
    format!("parameter \"{name}\" is a {kind} but is {used} here; {how}")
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
/// problem still counts as an edge (one mistake gives one error). Linear in
/// states and transitions: an any-state transition is reached from the
/// initial state itself (or leads to it), so its target is always reached.
fn unreachable_states(
    r: &mut Reporter<'_>,
    file: &ControllerFile,
    index: &NameIndex<'_>,
    initial: usize,
) {
    let n = file.states.0.len();
    let mut reached = vec![false; n];
    let mut out: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut queue = vec![initial];
    for t in &file.transitions {
        let Some(to) = index.get(&t.to.value) else {
            continue;
        };
        if t.from.value == ANY_STATE {
            queue.push(to);
        } else if let Some(from) = index.get(&t.from.value) {
            out[from].push(to);
        }
    }
    while let Some(s) = queue.pop() {
        if !std::mem::replace(&mut reached[s], true) {
            queue.extend_from_slice(&out[s]);
        }
    }
    let initial_name = &file.initial.value;
    let unreached: Vec<usize> = (0..n)
        .filter(|&s| !reached[s] && index.get(&file.states.0[s].0.value) == Some(s))
        .collect();
    for &s in unreached.iter().take(MAX_UNREACHABLE_REPORTS) {
        let name = &file.states.0[s].0;
        r.error(
            name.offset,
            format!(
                "state \"{}\" is unreachable: no chain of transitions leads to it from the initial state \"{initial_name}\"",
                name.value
            ),
        );
    }
    if let Some(&s) = unreached.get(MAX_UNREACHABLE_REPORTS) {
        r.error(
            file.states.0[s].0.offset,
            format!(
                "and {} more unreachable states from here on",
                unreached.len() - MAX_UNREACHABLE_REPORTS
            ),
        );
    }
}

/// The most unreachable states reported one by one; the rest are counted.
const MAX_UNREACHABLE_REPORTS: usize = 100;

/// Reports transitions whose condition is `Always` and that form a cycle
/// (self-transitions aside): the character would move on from every state
/// of it as soon as it arrived, and never settle. An any-state one leads
/// from every state but its target, so two of them to different targets
/// are a cycle, and so is one with an `Always` transition out of its
/// target.
fn always_cycles(r: &mut Reporter<'_>, file: &ControllerFile, index: &NameIndex<'_>) {
    let n = file.states.0.len();
    let always = file
        .transitions
        .iter()
        .filter(|t| matches!(t.when, ConditionDef::Always) && t.from.value != t.to.value);
    let mut out: Vec<Vec<(usize, &TransitionDef)>> = vec![Vec::new(); n];
    let mut any: Vec<(usize, &TransitionDef)> = Vec::new();
    for t in always {
        let Some(to) = index.get(&t.to.value) else {
            continue;
        };
        if t.from.value == ANY_STATE {
            any.push((to, t));
        } else if let Some(from) = index.get(&t.from.value) {
            out[from].push((to, t));
        }
    }
    let found = any
        .iter()
        .find(|(to, _)| any.iter().any(|(other, _)| other != to))
        .or_else(|| any.iter().find(|(to, _)| !out[*to].is_empty()))
        .map(|(_, t)| *t)
        .or_else(|| explicit_cycle(&out));
    if let Some(t) = found {
        r.error(
            t.to.offset,
            format!(
                "transitions that are Always taken form a cycle through \"{}\": the character would never settle in a state; give one of them a condition",
                t.to.value
            ),
        );
    }
}

/// A transition on a cycle of the graph `out` (state → (target, transition)),
/// found by an iterative depth-first search.
fn explicit_cycle<'t>(out: &[Vec<(usize, &'t TransitionDef)>]) -> Option<&'t TransitionDef> {
    // 0: not seen, 1: on the current path, 2: done.
    let mut mark = vec![0u8; out.len()];
    for start in 0..out.len() {
        if mark[start] != 0 {
            continue;
        }
        let mut stack = vec![(start, 0usize)];
        mark[start] = 1;
        while let Some((s, next)) = stack.pop() {
            let Some(&(to, t)) = out[s].get(next) else {
                mark[s] = 2;
                continue;
            };
            stack.push((s, next + 1));
            match mark[to] {
                1 => return Some(t),
                0 => {
                    mark[to] = 1;
                    stack.push((to, 0));
                }
                _ => {}
            }
        }
    }
    None
}
