//! The baked payload checked and put back together as a [`Definition`].
//!
//! A file that passes its checksum may still have been written by a buggy
//! or hostile tool, so everything the tick indexes or divides by is checked
//! here: indices in range, array lengths that agree with the clips' frames
//! and the skeleton's joints, finite numbers, unit quaternions, and the
//! ranges a states file is held to. What passes cannot make the tick panic.

use super::format::{
    Baked, BindingsRecord, BlendRecord, ButtonRecord, ClipRecord, FootLockingRecord,
    MatchingRecord, MatrixRecord, Node, OverlayRecord, SkeletonData, SourceRecord, StickRecord,
    TransitionRecord,
};
use crate::blend::{Crossfade, DeadBlend, Inertializer};
use crate::bvh::MAX_MAGNITUDE;
use crate::clip::Clip;
use crate::machine::bindings::{
    Bindings, ButtonBinding, ButtonInput, ParameterBinding, StickSource,
};
use crate::machine::blend_space::{BlendSpace, Member, SyncMap, outline, triangulate};
use crate::machine::condition::{Compare, Condition};
use crate::machine::definition::{
    BlendSpec, ClipData, Definition, FootLocking, LockedFoot, Marker, Parameter, ParameterSource,
    State, Transition,
};
use crate::machine::input::Buttons;
use crate::machine::load::{MAX_CLIP_FRAMES, SPEEDS, TICK_RATES};
use crate::machine::motion_matching::{MatchSteering, MatchingState};
use crate::machine::overlay::{
    Mask, Overlay, OverlayMode, OverlayState, OverlayTransition, OverlayWeight, additive_clip,
    base_joints,
};
use crate::machine::params::ParameterKind;
use crate::motion_db::{Database, DatabaseClip};
use crate::root_frame::RootFrame;
use crate::rotation::Axis;
use crate::similarity::SimilarityMatrix;
use crate::skeleton::{Channel, ChannelLayout, EndSite, Skeleton};
use glam::{DVec3, Quat, Vec2, Vec3};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The deepest condition a baked file may hold (a states file's nesting is
/// bounded by the RON parser's recursion limit, 128).
pub(super) const MAX_CONDITION_DEPTH: usize = 128;

/// How far a stored rotation's squared length may be from 1.
const UNIT_TOLERANCE: f32 = 1e-3;

/// What is wrong, in words.
type Invalid = String;

/// `Err(message)` unless `ok`.
fn ensure(ok: bool, message: impl FnOnce() -> String) -> Result<(), Invalid> {
    if ok { Ok(()) } else { Err(message()) }
}

/// `index` is below `len`, or an error naming `what`.
fn in_range(index: usize, len: usize, what: &str) -> Result<usize, Invalid> {
    ensure(index < len, || {
        format!("{what} {index} is out of range (there are {len})")
    })?;
    Ok(index)
}

/// Puts a checked definition together; `path` becomes [`Definition::path`].
pub(super) fn definition(b: Baked, path: &Path) -> Result<Definition, Invalid> {
    ensure(TICK_RATES.contains(&b.tick_rate), || {
        format!("tick rate {} is out of range", b.tick_rate)
    })?;
    let skeleton = Arc::new(skeleton(b.skeleton)?);
    ensure(!b.clips.is_empty(), || "there are no clips".into())?;
    let clips = b
        .clips
        .into_iter()
        .map(|c| clip(c, &skeleton, b.tick_rate))
        .collect::<Result<Vec<_>, _>>()?;
    mirrors_name_clips(&clips)?;
    let (bindings, bound) = bindings(b.bindings)?;
    let parameters = parameters(b.parameters, bindings.buttons.len())?;
    let bindings = Bindings {
        parameters: parameter_bindings(bound, &parameters)?,
        ..bindings
    };
    let states = states(b.states, &clips, &parameters)?;
    let transitions = b
        .transitions
        .into_iter()
        .map(|t| transition(t, (&states, &clips), &parameters))
        .collect::<Result<Vec<_>, _>>()?;
    let initial = in_range(b.initial, states.len(), "initial state")?;
    ensure(b.turn_rate.is_finite() && b.turn_rate >= 0.0, || {
        format!("turn rate {} is not finite and 0 or more", b.turn_rate)
    })?;
    let matrices = matrices(b.matrices, &b.matrix_index, &b.matrix_spreads, &clips)?;
    check_pairs(&b.matrix_index, &clips, &states, &transitions)?;
    let foot_locking = b
        .foot_locking
        .map(|f| foot_locking(f, &skeleton, &clips))
        .transpose()?;
    let overlays = b
        .overlays
        .into_iter()
        .map(|o| {
            let mut feet = crate::body_parts::contact_joints(&skeleton);
            feet.extend(
                foot_locking
                    .iter()
                    .flat_map(|f| f.feet.iter().map(|k| k.toe)),
            );
            let base = base_joints(&skeleton, &feet);
            overlay(o, &clips, &parameters, &base)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Definition {
        id: crate::machine::params::next_definition_id(),
        path: path.to_path_buf(),
        tick_rate: b.tick_rate,
        skeleton,
        clips,
        states,
        transitions,
        parameters,
        bindings,
        initial,
        turn_rate: b.turn_rate,
        matching: b.matching,
        matrices,
        matrix_index: b.matrix_index,
        matrix_spreads: b.matrix_spreads,
        foot_locking,
        overlays,
    })
}

/// An animation layer, checked: states, clips and parameters in range,
/// weights in 0..1, no weight on a base joint (`base`); its additive clips made again.
fn overlay(
    o: OverlayRecord,
    clips: &[ClipData],
    parameters: &[Parameter],
    base: &[bool],
) -> Result<Overlay, Invalid> {
    let unit = |w: f32| (0.0..=1.0).contains(&w);
    let what = |m: &str| format!("layer {}: {m}", o.name);
    ensure(!o.states.is_empty(), || what("it has no states"))?;
    let reference = o
        .reference
        .map(|c| in_range(c, clips.len(), "a layer's reference clip"))
        .transpose()?;
    let states = o
        .states
        .into_iter()
        .map(|(name, clip, speed)| {
            let clip = in_range(clip, clips.len(), "a layer's clip")?;
            ensure(SPEEDS.contains(&speed), || {
                what("a state's speed is out of range")
            })?;
            let additive = o.additive.then(|| {
                let from = &clips[reference.unwrap_or(clip)].clip;
                additive_clip(&clips[clip].clip, &from.pose(0))
            });
            Ok(OverlayState {
                name,
                clip,
                speed,
                additive,
            })
        })
        .collect::<Result<Vec<_>, Invalid>>()?;
    let transitions = o
        .transitions
        .into_iter()
        .map(|t| {
            if let Some(from) = t.from {
                in_range(from, states.len(), "a layer transition's source")?;
            }
            ensure(t.duration.is_finite() && t.duration >= 0.0, || {
                what("a transition's duration is negative")
            })?;
            Ok(OverlayTransition {
                from: t.from,
                to: in_range(t.to, states.len(), "a layer transition's target")?,
                condition: condition(&t.condition, parameters)?,
                duration: t.duration,
            })
        })
        .collect::<Result<Vec<_>, Invalid>>()?;
    let weight = match o.parameter {
        Some(p) => OverlayWeight::Parameter(in_range(p, parameters.len(), "a layer's parameter")?),
        None => {
            ensure(unit(o.constant), || what("its weight is out of 0..1"))?;
            OverlayWeight::Constant(o.constant)
        }
    };
    let joints = clips[0].clip.joint_count();
    ensure(
        o.mask.len() == joints && o.mask.iter().all(|&w| unit(w)),
        || what("its mask does not hold a weight in 0..1 per joint"),
    )?;
    ensure(
        o.mask.iter().zip(base).all(|(&w, &b)| w == 0.0 || !b),
        || what("its mask reaches the root, the hips or a leg"),
    )?;
    ensure(o.smoothing.is_finite() && o.smoothing >= 0.0, || {
        what("its smoothing is negative")
    })?;
    Ok(Overlay {
        name: o.name,
        initial: in_range(o.initial, states.len(), "a layer's initial state")?,
        states,
        transitions,
        weight,
        smoothing: o.smoothing,
        mask: Mask::new(o.mask),
        mode: if o.additive {
            OverlayMode::Additive
        } else {
            OverlayMode::Override
        },
        reference,
    })
}

/// Finite and within ±[`MAX_MAGNITUDE`] (1e9), the bound a BVH file's
/// numbers keep: past it, forward kinematics and leg IK overflow.
fn finite3(v: Vec3) -> bool {
    v.is_finite() && f64::from(v.abs().max_element()) <= MAX_MAGNITUDE
}

/// [`finite3`] for an f64 position.
fn finite_d3(v: DVec3) -> bool {
    v.is_finite() && v.abs().max_element() <= MAX_MAGNITUDE
}

fn skeleton(s: SkeletonData) -> Result<Skeleton, Invalid> {
    let n = s.names.len();
    ensure(n > 0, || "the skeleton has no joints".into())?;
    ensure(
        s.parents.len() == n && s.offsets.0.len() == n && s.channels.len() == n,
        || format!("the skeleton's arrays disagree with its {n} joints"),
    )?;
    for (j, p) in s.parents.iter().enumerate() {
        let ok = match p {
            None => j == 0,
            Some(p) => *p < j,
        };
        ensure(ok, || {
            format!("joint {j}'s parent {p:?} is not an earlier joint")
        })?;
    }
    ensure(s.offsets.0.iter().copied().all(finite3), || {
        "a joint offset is not finite within ±1e9".into()
    })?;
    let end_sites = s
        .end_sites
        .into_iter()
        .map(|(parent, offset)| {
            let offset = Vec3::from_array(offset);
            in_range(parent, n, "end site parent")?;
            ensure(finite3(offset), || {
                "an end site is not finite within ±1e9".into()
            })?;
            Ok(EndSite { parent, offset })
        })
        .collect::<Result<Vec<_>, Invalid>>()?;
    let channels = s
        .channels
        .into_iter()
        .map(channel_layout)
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Skeleton {
        names: s.names,
        parents: s.parents,
        offsets: s.offsets.0,
        end_sites,
        channels,
    })
}

fn channel_layout(codes: Vec<u8>) -> Result<ChannelLayout, Invalid> {
    ensure(codes.len() <= 6, || {
        "a joint has more than 6 channels".into()
    })?;
    let axis = |c: u8| [Axis::X, Axis::Y, Axis::Z][usize::from(c % 3)];
    codes
        .into_iter()
        .map(|c| match c {
            0..=2 => Ok(Channel::Position(axis(c))),
            3..=5 => Ok(Channel::Rotation(axis(c))),
            _ => Err(format!("channel code {c} is unknown")),
        })
        .collect::<Result<Vec<_>, _>>()
        .map(ChannelLayout)
}

fn unit(q: &Quat) -> bool {
    q.is_finite() && (q.length_squared() - 1.0).abs() <= UNIT_TOLERANCE
}

fn root_frames_finite(frames: &[RootFrame]) -> bool {
    frames
        .iter()
        .all(|f| finite_d3(f.origin) && f.yaw.is_finite())
}

fn clip(c: ClipRecord, skeleton: &Arc<Skeleton>, tick_rate: f64) -> Result<ClipData, Invalid> {
    let name = c.name;
    let bad = |what: &str| format!("clip \"{name}\": {what}");
    let frames = c.root_positions.0.len();
    ensure((2..=MAX_CLIP_FRAMES).contains(&frames), || {
        bad(&format!("{frames} frames, not 2 to {MAX_CLIP_FRAMES}"))
    })?;
    ensure((c.frame_time * tick_rate - 1.0).abs() < 1e-3, || {
        bad("its frame time is not one tick")
    })?;
    ensure(c.root_positions.0.iter().copied().all(finite_d3), || {
        bad("a root position is not finite within ±1e9")
    })?;
    ensure(c.rotations.0.iter().all(unit), || {
        bad("a rotation is not a finite unit quaternion")
    })?;
    if let Some(t) = &c.translations {
        ensure(t.0.iter().copied().all(finite3), || {
            bad("a translation is not finite within ±1e9")
        })?;
    }
    ensure(
        c.root_frames.0.len() == frames && c.deltas.0.len() == frames - 1,
        || bad("its root frames disagree with its frames"),
    )?;
    ensure(
        root_frames_finite(&c.root_frames.0) && root_frames_finite(&c.deltas.0),
        || bad("a root frame is not finite within ±1e9"),
    )?;
    // The tick reads markers in frame order and within the clip (a loop's
    // within its period).
    let period = if c.looping { frames - 1 } else { frames };
    ensure(c.markers.iter().all(|m| m.frame < period), || {
        bad("a marker is outside the clip")
    })?;
    ensure(
        c.markers.windows(2).all(|w| w[0].frame <= w[1].frame),
        || bad("its markers are not in frame order"),
    )?;
    let clip = Clip::new(
        Arc::clone(skeleton),
        c.frame_time,
        c.root_positions.0,
        c.rotations.0,
        c.translations.map(|t| t.0),
    )
    .map_err(|e| bad(&e.to_string()))?;
    Ok(ClipData {
        name,
        file: PathBuf::from(c.file),
        clip,
        looping: c.looping,
        root_frames: c.root_frames.0,
        deltas: c.deltas.0,
        markers: c
            .markers
            .into_iter()
            .map(|m| Marker {
                name: m.name,
                frame: m.frame,
            })
            .collect(),
        mirror_of: c.mirror_of,
    })
}

/// A clip's `mirror_of` names another clip, which mirrors none.
fn mirrors_name_clips(clips: &[ClipData]) -> Result<(), Invalid> {
    for c in clips {
        if let Some(source) = &c.mirror_of {
            let found = clips.iter().find(|s| &s.name == source);
            ensure(found.is_some_and(|s| s.mirror_of.is_none()), || {
                format!(
                    "clip {} mirrors {source}, which is not a clip that mirrors none",
                    c.name
                )
            })?;
        }
    }
    Ok(())
}

fn states(
    records: Vec<super::format::StateRecord>,
    clips: &[ClipData],
    parameters: &[Parameter],
) -> Result<Vec<State>, Invalid> {
    ensure(!records.is_empty(), || "there are no states".into())?;
    records
        .into_iter()
        .map(|s| {
            in_range(s.clip, clips.len(), "a state's clip")?;
            let blend = s
                .blend
                .map(|b| blend_space(b, clips, parameters.len()))
                .transpose()?;
            let matching = s
                .matching
                .map(|m| matching(m, clips, parameters).map(Box::new))
                .transpose()?;
            ensure(
                matching.as_ref().is_none_or(|m| m.clips[0] == s.clip),
                || format!("state \"{}\": its clip is not its database's first", s.name),
            )?;
            ensure(
                blend.as_ref().is_none_or(|b| b.members[0].clip == s.clip),
                || {
                    format!(
                        "state \"{}\": its clip is not its blend space's first",
                        s.name
                    )
                },
            )?;
            ensure(SPEEDS.contains(&s.speed), || {
                format!("state \"{}\": speed {} is out of range", s.name, s.speed)
            })?;
            Ok(State {
                name: s.name,
                clip: s.clip,
                blend,
                matching,
                speed: s.speed,
                root_motion: s.root_motion,
                steer: s.steer,
            })
        })
        .collect()
}

/// A blend space whose clips loop, ascend along the axis and have valid
/// markers, as many each.
fn blend_space(
    b: super::format::BlendSpaceRecord,
    clips: &[ClipData],
    parameters: usize,
) -> Result<BlendSpace, Invalid> {
    in_range(b.parameter, parameters, "a blend space's parameter")?;
    if let Some(y) = b.parameter_y {
        in_range(y, parameters, "a blend space's y parameter")?;
    }
    ensure(
        b.smoothing.is_finite() && (0.0..=10.0).contains(&b.smoothing),
        || format!("blend-space smoothing {} is out of range", b.smoothing),
    )?;
    ensure(b.members.len() >= 2, || {
        "a blend space has fewer than two clips".into()
    })?;
    let mut members = Vec::with_capacity(b.members.len());
    for m in b.members {
        let data = &clips[in_range(m.clip, clips.len(), "a blend-space clip")?];
        ensure(data.looping && data.frames() >= 3, || {
            format!("blend-space clip {} does not loop", m.clip)
        })?;
        let sync = SyncMap::new(m.markers, (data.frames() - 1) as f64)
            .ok_or_else(|| format!("blend-space clip {}: its sync markers are invalid", m.clip))?;
        members.push(Member {
            clip: m.clip,
            position: Vec2::new(m.position.0, m.position.1),
            sync,
        });
    }
    let finite = members.iter().all(|m| m.position.is_finite());
    let same = members
        .iter()
        .all(|m| m.sync.segments() == members[0].sync.segments());
    // On an axis the clips ascend; in a plane they triangulate as at load.
    let (triangles, placed) = match b.parameter_y {
        None => {
            let ascending = members
                .windows(2)
                .all(|w| w[0].position.x < w[1].position.x);
            let flat = members.iter().all(|m| m.position.y == 0.0);
            (Vec::new(), ascending && flat)
        }
        Some(_) => {
            let points: Vec<Vec2> = members.iter().map(|m| m.position).collect();
            let triangles = if finite { triangulate(&points) } else { None };
            let placed = triangles.is_some();
            (triangles.unwrap_or_default(), placed)
        }
    };
    ensure(finite && same && placed, || {
        "blend-space clips are misplaced or have unequal markers".into()
    })?;
    Ok(BlendSpace {
        parameter: b.parameter,
        parameter_y: b.parameter_y,
        hull: outline(&triangles),
        triangles,
        members,
        smoothing: b.smoothing,
    })
}

fn button_input(s: ButtonRecord) -> ButtonInput {
    match s {
        ButtonRecord::Key(k) => ButtonInput::Key(k),
        ButtonRecord::Gamepad(g) => ButtonInput::Gamepad(g),
    }
}

/// Parameter key bindings as stored: name, parameter index, sources.
type ParameterBindingRecords = Vec<(String, usize, Vec<ButtonRecord>)>;

/// The bindings, and the parameters' key bindings to check once the
/// parameters are known ([`parameter_bindings`]).
fn bindings(b: BindingsRecord) -> Result<(Bindings, ParameterBindingRecords), Invalid> {
    ensure(
        b.dead_zone.is_finite() && (0.0..1.0).contains(&b.dead_zone),
        || format!("dead zone {} is not in [0, 1)", b.dead_zone),
    )?;
    ensure(b.buttons.len() <= Buttons::CAPACITY, || {
        format!(
            "{} buttons, more than {}",
            b.buttons.len(),
            Buttons::CAPACITY
        )
    })?;
    let stick = b
        .stick
        .into_iter()
        .map(|s| match s {
            StickRecord::Keys([up, down, left, right]) => StickSource::Keys {
                up,
                down,
                left,
                right,
            },
            StickRecord::Gamepad(x, y) => StickSource::Gamepad { x, y },
        })
        .collect();
    let buttons = b
        .buttons
        .into_iter()
        .map(|(name, sources)| ButtonBinding {
            name,
            sources: sources.into_iter().map(button_input).collect(),
        })
        .collect();
    Ok((
        Bindings {
            dead_zone: b.dead_zone,
            stick,
            buttons,
            parameters: Vec::new(),
        },
        b.parameters,
    ))
}

/// The key bindings of parameters: each names a bool or a trigger.
fn parameter_bindings(
    records: ParameterBindingRecords,
    parameters: &[Parameter],
) -> Result<Vec<ParameterBinding>, Invalid> {
    records
        .into_iter()
        .map(|(name, parameter, sources)| {
            in_range(parameter, parameters.len(), "a bound parameter")?;
            ensure(
                matches!(
                    parameters[parameter].source,
                    ParameterSource::Bool { .. } | ParameterSource::Trigger
                ),
                || format!("bound parameter {parameter} is not a bool or a trigger"),
            )?;
            Ok(ParameterBinding {
                name,
                parameter,
                sources: sources.into_iter().map(button_input).collect(),
            })
        })
        .collect()
}

fn parameters(
    records: Vec<super::format::ParameterRecord>,
    buttons: usize,
) -> Result<Vec<Parameter>, Invalid> {
    records
        .into_iter()
        .map(|p| {
            let source = match p.source {
                SourceRecord::StickMagnitude => ParameterSource::StickMagnitude,
                SourceRecord::StickAngle => ParameterSource::StickAngle,
                SourceRecord::Button(b) => {
                    ParameterSource::Button(in_range(b, buttons, "a parameter's button")?)
                }
                SourceRecord::Float(default, min, max) => {
                    ensure(
                        default.is_finite() && !min.is_nan() && !max.is_nan(),
                        || {
                            format!(
                                "parameter \"{}\": its default or range is not a number",
                                p.name
                            )
                        },
                    )?;
                    ensure(min <= default && default <= max, || {
                        format!(
                            "parameter \"{}\": default {default} is outside {min} to {max}",
                            p.name
                        )
                    })?;
                    ParameterSource::Float { default, min, max }
                }
                SourceRecord::Bool(default) => ParameterSource::Bool { default },
                SourceRecord::Trigger => ParameterSource::Trigger,
            };
            Ok(Parameter {
                name: p.name,
                source,
            })
        })
        .collect()
}

/// A matching state: clips in range, settings in range, and its database
/// built again from the clips (which checks the rest).
fn matching(
    m: MatchingRecord,
    clips: &[ClipData],
    parameters: &[Parameter],
) -> Result<MatchingState, Invalid> {
    ensure(
        !m.clips.is_empty() && m.unsearchable.len() == m.clips.len(),
        || "a matching state's database has no clips, or exclusions for other clips".into(),
    )?;
    let mut list = Vec::with_capacity(m.clips.len());
    for (&c, runs) in m.clips.iter().zip(&m.unsearchable) {
        let data = &clips[in_range(c, clips.len(), "a matching state's clip")?];
        let wrap = if data.looping {
            crate::sampling::Wrap::Loop
        } else {
            crate::sampling::Wrap::Clamp
        };
        list.push(DatabaseClip {
            clip: &data.clip,
            wrap,
            excluded: runs.iter().map(|&(a, b)| a..b).collect(),
        });
    }
    let [
        position_halflife,
        speed_ratio,
        facing_halflife,
        turn_rate,
        radius,
    ] = m.steering;
    let positive = |v: f32| v.is_finite() && v > 0.0;
    let some = |v: f32| v.is_finite() && v >= 0.0;
    ensure(
        m.interval >= 1
            && some(m.margin)
            && positive(m.max_speed)
            && positive(m.halflives.velocity)
            && positive(m.halflives.facing)
            && positive(position_halflife)
            && some(speed_ratio)
            && positive(facing_halflife)
            && some(turn_rate)
            && positive(radius),
        || "a matching state's settings are out of range".into(),
    )?;
    let blend = blend(m.blend)?;
    ensure(!matches!(blend, BlendSpec::Crossfade { .. }), || {
        "a matching state's blend is a crossfade".into()
    })?;
    let database = Database::build(&list, &m.config)
        .map_err(|e| format!("a matching state's database: {e}"))?;
    Ok(MatchingState {
        database,
        clips: m.clips,
        interval: m.interval,
        margin: m.margin,
        force_search: m
            .force_search
            .map(|nodes| condition(&nodes, parameters))
            .transpose()?,
        halflives: m.halflives,
        max_speed: m.max_speed,
        blend,
        steering: MatchSteering {
            position_halflife,
            speed_ratio,
            facing_halflife,
            turn_rate,
            radius,
        },
    })
}

fn transition(
    t: TransitionRecord,
    (states, clips): (&[State], &[ClipData]),
    parameters: &[Parameter],
) -> Result<Transition, Invalid> {
    if let Some(from) = t.from {
        in_range(from, states.len(), "a transition's source state")?;
    }
    let to = in_range(t.to, states.len(), "a transition's target state")?;
    let frames = clips[states[to].clip].frames();
    let (start, end) = t.entry;
    ensure(start < end && end <= frames, || {
        format!(
            "transition {}: entry {start}..{end} is outside its target clip of {frames} frames",
            t.index
        )
    })?;
    ensure(t.wait_penalty.is_finite() && t.wait_penalty >= 0.0, || {
        format!("transition {}: wait penalty is not 0 or more", t.index)
    })?;
    Ok(Transition {
        index: t.index,
        from: t.from,
        to,
        condition: condition(&t.condition, parameters)?,
        priority: t.priority,
        blend: blend(t.blend)?,
        max_wait_frames: t.max_wait_frames,
        entry: t.entry,
        wait_penalty: t.wait_penalty,
    })
}

fn blend(b: BlendRecord) -> Result<BlendSpec, Invalid> {
    let checked = |r: Result<(), String>| r.map_err(|e| format!("a transition's blend: {e}"));
    match b {
        BlendRecord::Cut => Ok(BlendSpec::Cut),
        BlendRecord::Crossfade(duration) => {
            checked(
                Crossfade::new(duration)
                    .map(drop)
                    .map_err(|e| e.to_string()),
            )?;
            Ok(BlendSpec::Crossfade { duration })
        }
        BlendRecord::Inertialize(config) => {
            let made = Inertializer::new(1, config);
            checked(made.map(drop).map_err(|e| e.to_string()))?;
            Ok(BlendSpec::Inertialize(config))
        }
        BlendRecord::Dead(duration, halflife) => {
            let made = DeadBlend::new(1, duration, halflife);
            checked(made.map(drop).map_err(|e| e.to_string()))?;
            Ok(BlendSpec::Dead { duration, halflife })
        }
    }
}

/// A condition from its postfix nodes, built with an explicit stack (no
/// recursion) and at most [`MAX_CONDITION_DEPTH`] deep.
fn condition(nodes: &[Node], parameters: &[Parameter]) -> Result<Condition, Invalid> {
    let mut stack: Vec<(Condition, usize)> = Vec::new();
    for node in nodes {
        let made = match *node {
            Node::And(n) | Node::Or(n) => combine(&mut stack, n, matches!(node, Node::And(_)))?,
            Node::Not => {
                let (inner, depth) = stack.pop().ok_or("a Not has no operand")?;
                (Condition::Not(Box::new(inner)), depth + 1)
            }
            leaf => (leaf_condition(leaf, parameters)?, 1),
        };
        ensure(made.1 <= MAX_CONDITION_DEPTH, || {
            format!("a condition is nested deeper than {MAX_CONDITION_DEPTH}")
        })?;
        stack.push(made);
    }
    match (stack.pop(), stack.is_empty()) {
        (Some((c, _)), true) => Ok(c),
        _ => Err("a condition is not one expression".into()),
    }
}

/// `And` or `Or` of the last `n` conditions on the stack.
fn combine(
    stack: &mut Vec<(Condition, usize)>,
    n: usize,
    and: bool,
) -> Result<(Condition, usize), Invalid> {
    ensure(n <= stack.len(), || {
        format!("a condition combines {n} operands but has {}", stack.len())
    })?;
    let operands = stack.split_off(stack.len() - n);
    let depth = 1 + operands.iter().map(|o| o.1).max().unwrap_or(0);
    let all = operands.into_iter().map(|o| o.0).collect();
    Ok((
        if and {
            Condition::And(all)
        } else {
            Condition::Or(all)
        },
        depth,
    ))
}

/// A leaf, its parameter in range and of the type the test reads.
fn leaf_condition(node: Node, parameters: &[Parameter]) -> Result<Condition, Invalid> {
    let param = |p: usize, kind: ParameterKind| {
        in_range(p, parameters.len(), "a condition's parameter")?;
        ensure(parameters[p].source.kind() == kind, || {
            format!("a condition reads parameter {p} as a {kind}, which it is not")
        })?;
        Ok::<usize, Invalid>(p)
    };
    let seconds = |t: f64| {
        ensure(t.is_finite() && t >= 0.0, || {
            format!("a condition's time {t} is not 0 or more")
        })
        .map(|()| t)
    };
    Ok(match node {
        Node::Always => Condition::Always,
        Node::Compare(p, op, v) => {
            let op = [Compare::Gt, Compare::Ge, Compare::Lt, Compare::Le]
                .get(usize::from(op))
                .copied()
                .ok_or_else(|| format!("comparison code {op} is unknown"))?;
            Condition::Compare(param(p, ParameterKind::Float)?, op, v)
        }
        Node::Held(p) => Condition::Held(param(p, ParameterKind::Bool)?),
        Node::Triggered(p) => Condition::Triggered(param(p, ParameterKind::Trigger)?),
        Node::StateTime(t) => Condition::StateTime(seconds(t)?),
        Node::ClipEnded => Condition::ClipEnded,
        Node::ClipRemaining(t) => Condition::ClipRemaining(seconds(t)?),
        Node::And(_) | Node::Or(_) | Node::Not => return Err("an operator is not a leaf".into()),
    })
}

fn matrices(
    records: Vec<MatrixRecord>,
    index: &[Option<usize>],
    spreads: &[f32],
    clips: &[ClipData],
) -> Result<Vec<SimilarityMatrix>, Invalid> {
    let n = clips.len();
    ensure(index.len() == n * n, || {
        format!("the matrix index has {} entries for {n} clips", index.len())
    })?;
    ensure(spreads.len() == records.len(), || {
        "the matrix spreads disagree with the matrices".into()
    })?;
    ensure(spreads.iter().all(|s| s.is_finite() && *s >= 0.0), || {
        "a matrix spread is not finite and 0 or more".into()
    })?;
    let mut used = vec![false; records.len()];
    for (pair, m) in index.iter().enumerate() {
        let Some(m) = *m else { continue };
        let record = records
            .get(m)
            .ok_or_else(|| format!("matrix {m} is missing"))?;
        ensure(!std::mem::replace(&mut used[m], true), || {
            format!("matrix {m} serves two clip pairs")
        })?;
        let (a, b) = (clips[pair / n].frames(), clips[pair % n].frames());
        ensure(record.rows == (0, a) && record.cols == (0, b), || {
            format!("matrix {m} does not cover its clips' {a} × {b} frames")
        })?;
    }
    ensure(used.iter().all(|u| *u), || {
        "a matrix belongs to no clip pair".into()
    })?;
    records.into_iter().map(matrix).collect()
}

fn matrix(m: MatrixRecord) -> Result<SimilarityMatrix, Invalid> {
    ensure(m.costs.0.iter().all(|c| !c.is_nan()), || {
        "a matrix cost is not a number".into()
    })?;
    SimilarityMatrix::from_parts(m.rows.0..m.rows.1, m.cols.0..m.cols.1, m.costs.0)
        .map_err(|e| e.to_string())
}

/// Every clip pair a transition can use has a matrix.
fn check_pairs(
    index: &[Option<usize>],
    clips: &[ClipData],
    states: &[State],
    transitions: &[Transition],
) -> Result<(), Invalid> {
    let n = clips.len();
    for (a, b) in crate::machine::matrices::pairs(n, states, transitions) {
        ensure(index[a * n + b].is_some(), || {
            format!(
                "no matrix for clips \"{}\" → \"{}\", which a transition uses",
                clips[a].name, clips[b].name
            )
        })?;
    }
    Ok(())
}

fn foot_locking(
    f: FootLockingRecord,
    skeleton: &Skeleton,
    clips: &[ClipData],
) -> Result<FootLocking, Invalid> {
    ensure(!f.feet.is_empty(), || "foot locking has no feet".into())?;
    let feet = f
        .feet
        .into_iter()
        .map(|k| foot(k, skeleton))
        .collect::<Result<Vec<_>, _>>()?;
    // The states file's own ranges (`foot_contacts`).
    let ranges = [
        (f.release_distance, 10.0),
        (f.reach, 1.0),
        (f.blend_out, 10.0),
    ];
    ensure(
        ranges.iter().all(|&(v, most)| v > 0.0 && v <= most) && f.reach >= 0.5,
        || "a foot-locking distance or time is out of its range".into(),
    )?;
    ensure(
        f.floors.len() == feet.len()
            && f.floors
                .iter()
                .all(|v| v.is_finite() && f64::from(v.abs()) <= MAX_MAGNITUDE),
        || "the feet's floors disagree with the feet".into(),
    )?;
    ensure(
        f.knee_rate.is_finite() && (0.0..=std::f32::consts::PI).contains(&f.knee_rate),
        || format!("the knee rate {} is not 0 to π", f.knee_rate),
    )?;
    ensure(f.contacts.len() == clips.len(), || {
        "the contacts disagree with the clips".into()
    })?;
    for (c, clip) in f.contacts.iter().zip(clips) {
        ensure(c.len() == clip.frames() * feet.len(), || {
            format!(
                "the contacts of clip \"{}\" disagree with its frames",
                clip.name
            )
        })?;
    }
    Ok(FootLocking {
        feet,
        release_distance: f.release_distance,
        reach: f.reach,
        blend_out: f.blend_out,
        contacts: f.contacts,
        floors: f.floors,
        knee_rate: f.knee_rate,
    })
}

/// A locked foot whose joints are a toe → ankle → knee → hip chain and whose
/// FK chain runs from the root down to the toe.
fn foot(k: super::format::FootRecord, skeleton: &Skeleton) -> Result<LockedFoot, Invalid> {
    let toe = in_range(k.toe, skeleton.len(), "a locked foot's toe")?;
    let not_a_leg = || {
        format!(
            "locked foot \"{}\" is not a toe → ankle → knee → hip chain",
            k.name
        )
    };
    let mut joint = toe;
    for expected in [k.ankle, k.knee, k.hip] {
        joint = skeleton.parents[joint]
            .filter(|&p| p == expected)
            .ok_or_else(not_a_leg)?;
    }
    let mut chain = vec![toe];
    while let Some(p) = skeleton.parents[chain[chain.len() - 1]] {
        chain.push(p);
    }
    chain.reverse();
    ensure(chain == k.chain, || {
        format!(
            "locked foot \"{}\": its chain is not the path from the root",
            k.name
        )
    })?;
    Ok(LockedFoot {
        name: k.name,
        toe,
        ankle: k.ankle,
        knee: k.knee,
        hip: k.hip,
        chain,
    })
}
