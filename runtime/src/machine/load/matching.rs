//! Motion-matching states at load: their clips, exclusions and settings
//! checked (every problem at its place in the file), and the database
//! built from the clips as the rest of the loader prepared them (trims,
//! mirrors, resampling to the tick rate).

use super::{NameIndex, check_blend, compile_condition, find};
use crate::machine::definition::{BlendSpec, ClipData, Parameter};
use crate::machine::diagnostics::Reporter;
use crate::machine::motion_matching::{MatchSteering, MatchingState};
use crate::machine::schema::{ClipDef, DatabaseClipDef, MotionMatchingDef, Named};
use crate::machine::source::Spanned;
use crate::motion_db::{Database, DatabaseClip, DatabaseConfig, GroupWeights, Halflives};
use crate::sampling::Wrap;
use std::ops::Range;

/// Checks a state's `matching:` and builds its database. `at` is where
/// problems of the whole database are reported (the state's name).
pub fn check(
    r: &mut Reporter<'_>,
    def: &MotionMatchingDef,
    (named, index): (&Named<ClipDef>, &NameIndex<'_>),
    clips: &[Option<ClipData>],
    (parameters, tick_rate, at): (&[Parameter], f64, Option<usize>),
) -> Option<MatchingState> {
    if def.clips.is_empty() {
        r.error(
            at,
            "a matching state needs at least one clip in its database",
        );
    }
    let mut entries = Vec::with_capacity(def.clips.len());
    for entry in &def.clips {
        let Some(clip) = find(r, "clip", &entry.clip, (named, index)) else {
            continue;
        };
        let Some(data) = clips[clip].as_ref() else {
            continue;
        };
        if let Some(excluded) = excluded_frames(r, entry, data, tick_rate) {
            entries.push((clip, excluded));
        }
    }
    let weights = group_weights(r, def, at);
    let settings = settings(r, def, parameters, tick_rate, at);
    if r.has_errors() || entries.len() != def.clips.len() {
        return None;
    }
    let (interval, margin, force_search, halflives, max_speed, blend, steering, end_margin) =
        settings?;
    let config = DatabaseConfig {
        weights: weights?,
        end_margin,
        ..DatabaseConfig::default()
    };
    let list: Vec<DatabaseClip> = entries
        .iter()
        .map(|(clip, excluded)| {
            let data = clips[*clip].as_ref().expect("checked above");
            let wrap = if data.looping {
                Wrap::Loop
            } else {
                Wrap::Clamp
            };
            DatabaseClip {
                clip: &data.clip,
                wrap,
                excluded: excluded.clone(),
            }
        })
        .collect();
    let database = match Database::build(&list, &config) {
        Ok(db) => db,
        Err(e) => {
            r.error(at, format!("motion database: {e}"));
            return None;
        }
    };
    Some(MatchingState {
        database,
        clips: entries.iter().map(|(c, _)| *c).collect(),
        interval,
        margin,
        force_search,
        halflives,
        max_speed,
        blend,
        steering,
    })
}

/// The settings of a matching state, checked: interval, margin, force
/// search, halflives, max speed, blend, steering, end margin in frames.
type Settings = (
    u32,
    f32,
    Option<crate::machine::condition::Condition>,
    Halflives,
    f32,
    BlendSpec,
    MatchSteering,
    usize,
);

fn settings(
    r: &mut Reporter<'_>,
    def: &MotionMatchingDef,
    parameters: &[Parameter],
    tick_rate: f64,
    at: Option<usize>,
) -> Option<Settings> {
    let mut ok = true;
    let mut check = |r: &mut Reporter<'_>, v: &Spanned<f32>, what: &str, zero: bool| {
        let good = v.value.is_finite() && (v.value > 0.0 || (zero && v.value == 0.0));
        if !good {
            let bound = if zero { "0 or more" } else { "positive" };
            r.error(
                v.offset.or(at),
                format!("{what} must be {bound}, found {}", v.value),
            );
            ok = false;
        }
        v.value
    };
    let margin = check(r, &def.margin, "margin", true);
    let max_speed = check(r, &def.max_speed, "max_speed", false);
    let velocity = check(r, &def.halflives.velocity, "velocity halflife", false);
    let facing = check(r, &def.halflives.facing, "facing halflife", false);
    let s = &def.steering;
    let steering = MatchSteering {
        position_halflife: check(r, &s.position_halflife, "position_halflife", false),
        speed_ratio: check(r, &s.speed_ratio, "speed_ratio", true),
        facing_halflife: check(r, &s.facing_halflife, "facing_halflife", false),
        turn_rate: check(r, &s.turn_rate, "turn_rate", true).to_radians(),
        radius: check(r, &s.radius, "radius", false),
    };
    let interval = def.interval.value;
    if interval == 0 {
        r.error(
            def.interval.offset.or(at),
            "interval must be 1 tick or more, found 0",
        );
        ok = false;
    }
    let end = def.end_margin.value;
    if !(end.is_finite() && end >= 0.0) {
        r.error(
            def.end_margin.offset.or(at),
            format!("end_margin must be 0 or more seconds, found {end}"),
        );
        ok = false;
    }
    let force_search = match &def.force_search {
        Some(c) => Some(compile_condition(r, c, parameters)?),
        None => None,
    };
    let blend = match &def.blend {
        None => Some(BlendSpec::Inertialize(
            crate::blend::InertializeConfig::spring(0.1),
        )),
        Some(b) => check_blend(r, Some(b)),
    };
    if let Some(BlendSpec::Crossfade { .. }) = blend {
        r.error(
            at,
            "a matching state's blend must be Inertialize, Quintic, Dead or Cut: its jumps replace the one layer it plays",
        );
        ok = false;
    }
    let halflives = Halflives { velocity, facing };
    let end_margin = (end.max(0.0) * tick_rate).round() as usize;
    ok.then_some((
        interval,
        margin,
        force_search,
        halflives,
        max_speed,
        blend?,
        steering,
        end_margin,
    ))
}

/// The weights written, each finite and 0 or more, the rest Holden's.
fn group_weights(
    r: &mut Reporter<'_>,
    def: &MotionMatchingDef,
    at: Option<usize>,
) -> Option<GroupWeights> {
    let mut weights = GroupWeights::default();
    let mut ok = true;
    for (name, weight) in def.weights.written() {
        let Some(w) = weight else { continue };
        if !(w.value.is_finite() && w.value >= 0.0) {
            r.error(
                w.offset.or(at),
                format!(
                    "weight {name} must be finite and 0 or more, found {}",
                    w.value
                ),
            );
            ok = false;
        }
        let slot = match name {
            "foot_position" => &mut weights.foot_position,
            "foot_velocity" => &mut weights.foot_velocity,
            "hips_velocity" => &mut weights.hips_velocity,
            "trajectory_position" => &mut weights.trajectory_position,
            _ => &mut weights.trajectory_facing,
        };
        *slot = w.value;
    }
    ok.then_some(weights)
}

/// A database clip's `exclude` ranges as frames: `(start, end)` seconds
/// cover frames `round(start·rate) .. round(end·rate) + 1`, inside the clip.
fn excluded_frames(
    r: &mut Reporter<'_>,
    entry: &DatabaseClipDef,
    data: &ClipData,
    tick_rate: f64,
) -> Option<Vec<Range<usize>>> {
    let frames = data.frames();
    let duration = (frames - 1) as f64 / tick_rate;
    let slack = 0.5 / tick_rate;
    let mut out = Vec::with_capacity(entry.exclude.len());
    let mut ok = true;
    for (start, end) in &entry.exclude {
        let (s, e) = (start.value, end.value);
        let inside = s.is_finite() && e.is_finite() && s >= 0.0 && s <= e && e <= duration + slack;
        if !inside {
            r.error(
                start.offset.or(entry.clip.offset),
                format!(
                    "exclude ({s}, {e}) must lie inside clip \"{}\" (0 to {duration:.3} s), start before end",
                    entry.clip.value
                ),
            );
            ok = false;
            continue;
        }
        let first = (s * tick_rate).round() as usize;
        let last = ((e * tick_rate).round() as usize).min(frames - 1);
        out.push(first..last + 1);
    }
    ok.then_some(out)
}
