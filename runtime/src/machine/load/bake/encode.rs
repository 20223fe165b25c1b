//! A definition taken apart into the baked payload.

use super::format::{
    Baked, BindingsRecord, BlendRecord, BlendSpaceRecord, ButtonRecord, ClipRecord,
    FootLockingRecord, FootRecord, MarkerRecord, MatchingRecord, MatrixRecord, MemberRecord, Node,
    OverlayRecord, OverlayTransitionRecord, Packed, ParameterRecord, SkeletonData, SourceRecord,
    StateRecord, StickRecord, TransitionRecord,
};
use crate::machine::bindings::{Bindings, ButtonInput, StickSource};
use crate::machine::blend_space::BlendSpace;
use crate::machine::condition::{Compare, Condition};
use crate::machine::definition::{
    BlendSpec, ClipData, Definition, FootLocking, ParameterSource, Transition,
};
use crate::machine::motion_matching::MatchingState;
use crate::machine::overlay::{Overlay, OverlayMode, OverlayWeight};
use crate::similarity::SimilarityMatrix;
use crate::skeleton::{Channel, Skeleton};

fn blend_space(space: &BlendSpace) -> BlendSpaceRecord {
    BlendSpaceRecord {
        parameter: space.parameter,
        parameter_y: space.parameter_y,
        smoothing: space.smoothing,
        members: space
            .members
            .iter()
            .map(|m| MemberRecord {
                clip: m.clip,
                position: (m.position.x, m.position.y),
                markers: m.sync.markers().to_vec(),
            })
            .collect(),
    }
}

/// The payload of a definition.
pub(super) fn baked(def: &Definition) -> Baked {
    Baked {
        tick_rate: def.tick_rate,
        skeleton: skeleton(&def.skeleton),
        clips: def.clips.iter().map(clip).collect(),
        states: def
            .states
            .iter()
            .map(|s| StateRecord {
                name: s.name.clone(),
                clip: s.clip,
                speed: s.speed,
                root_motion: s.root_motion,
                steer: s.steer,
                blend: s.blend.as_ref().map(blend_space),
                matching: s.matching.as_deref().map(matching),
            })
            .collect(),
        transitions: def.transitions.iter().map(transition).collect(),
        parameters: def
            .parameters
            .iter()
            .map(|p| ParameterRecord {
                name: p.name.clone(),
                source: match p.source {
                    ParameterSource::StickMagnitude => SourceRecord::StickMagnitude,
                    ParameterSource::StickAngle => SourceRecord::StickAngle,
                    ParameterSource::Button(b) => SourceRecord::Button(b),
                    ParameterSource::Float { default, min, max } => {
                        SourceRecord::Float(default, min, max)
                    }
                    ParameterSource::Bool { default } => SourceRecord::Bool(default),
                    ParameterSource::Trigger => SourceRecord::Trigger,
                },
            })
            .collect(),
        bindings: bindings(&def.bindings),
        initial: def.initial,
        turn_rate: def.turn_rate,
        matching: def.matching.clone(),
        matrices: def.matrices.iter().map(matrix).collect(),
        matrix_index: def.matrix_index.clone(),
        matrix_spreads: def.matrix_spreads.clone(),
        foot_locking: def.foot_locking.as_ref().map(foot_locking),
        overlays: def.overlays.iter().map(overlay).collect(),
    }
}

fn overlay(o: &Overlay) -> OverlayRecord {
    let (parameter, constant) = match o.weight {
        OverlayWeight::Parameter(p) => (Some(p), 0.0),
        OverlayWeight::Constant(w) => (None, w),
    };
    OverlayRecord {
        name: o.name.clone(),
        states: o
            .states
            .iter()
            .map(|s| (s.name.clone(), s.clip, s.speed))
            .collect(),
        transitions: o
            .transitions
            .iter()
            .map(|t| {
                let mut condition = Vec::new();
                postfix(&t.condition, &mut condition);
                OverlayTransitionRecord {
                    from: t.from,
                    to: t.to,
                    condition,
                    duration: t.duration,
                }
            })
            .collect(),
        initial: o.initial,
        parameter,
        constant,
        smoothing: o.smoothing,
        mask: o.mask.weights.clone(),
        additive: o.mode == OverlayMode::Additive,
        reference: o.reference,
    }
}

/// The code of a channel (see [`SkeletonData`]).
pub(super) fn channel_code(c: Channel) -> u8 {
    match c {
        Channel::Position(a) => a as u8,
        Channel::Rotation(a) => 3 + a as u8,
    }
}

fn skeleton(s: &Skeleton) -> SkeletonData {
    SkeletonData {
        names: s.names.clone(),
        parents: s.parents.clone(),
        offsets: Packed(s.offsets.clone()),
        end_sites: s
            .end_sites
            .iter()
            .map(|e| (e.parent, e.offset.to_array()))
            .collect(),
        channels: s
            .channels
            .iter()
            .map(|l| l.0.iter().map(|&c| channel_code(c)).collect())
            .collect(),
    }
}

fn clip(c: &ClipData) -> ClipRecord {
    let clip = &c.clip;
    ClipRecord {
        name: c.name.clone(),
        file: c.file.to_string_lossy().into_owned(),
        looping: c.looping,
        frame_time: clip.frame_time(),
        root_positions: Packed(clip.root_positions().to_vec()),
        rotations: Packed(clip.all_rotations().to_vec()),
        translations: clip.translations(0).map(|_| {
            Packed(
                (0..clip.frame_count())
                    .flat_map(|f| clip.translations(f).unwrap_or_default().iter().copied())
                    .collect(),
            )
        }),
        root_frames: Packed(c.root_frames.clone()),
        deltas: Packed(c.deltas.clone()),
        markers: c
            .markers
            .iter()
            .map(|m| MarkerRecord {
                name: m.name.clone(),
                frame: m.frame,
            })
            .collect(),
        mirror_of: c.mirror_of.clone(),
    }
}

fn blend_record(b: BlendSpec) -> BlendRecord {
    match b {
        BlendSpec::Cut => BlendRecord::Cut,
        BlendSpec::Crossfade { duration } => BlendRecord::Crossfade(duration),
        BlendSpec::Inertialize(config) => BlendRecord::Inertialize(config),
        BlendSpec::Dead { duration, halflife } => BlendRecord::Dead(duration, halflife),
    }
}

/// A matching state: its clips, each clip's unsearchable runs of frames
/// (end margins and exclusions together) and its settings.
fn matching(m: &MatchingState) -> MatchingRecord {
    let db = &m.database;
    let unsearchable = (0..db.clip_count())
        .map(|k| {
            let range = db.clip_range(k);
            let mut runs: Vec<(usize, usize)> = Vec::new();
            for f in range.clone().filter(|&f| !db.is_searchable(f)) {
                let at = f - range.start;
                match runs.last_mut() {
                    Some(run) if run.1 == at => run.1 = at + 1,
                    _ => runs.push((at, at + 1)),
                }
            }
            runs
        })
        .collect();
    let s = &m.steering;
    MatchingRecord {
        clips: m.clips.clone(),
        unsearchable,
        config: db.config().clone(),
        interval: m.interval,
        margin: m.margin,
        force_search: m.force_search.as_ref().map(|c| {
            let mut nodes = Vec::new();
            postfix(c, &mut nodes);
            nodes
        }),
        halflives: m.halflives,
        max_speed: m.max_speed,
        blend: blend_record(m.blend),
        steering: [
            s.position_halflife,
            s.speed_ratio,
            s.facing_halflife,
            s.turn_rate,
            s.radius,
        ],
    }
}

fn transition(t: &Transition) -> TransitionRecord {
    let mut condition = Vec::new();
    postfix(&t.condition, &mut condition);
    TransitionRecord {
        index: t.index,
        from: t.from,
        to: t.to,
        condition,
        priority: t.priority,
        blend: blend_record(t.blend),
        max_wait_frames: t.max_wait_frames,
        entry: t.entry,
        wait_penalty: t.wait_penalty,
    }
}

/// The code of a comparison (see [`Node::Compare`]).
pub(super) fn compare_code(op: Compare) -> u8 {
    match op {
        Compare::Gt => 0,
        Compare::Ge => 1,
        Compare::Lt => 2,
        Compare::Le => 3,
    }
}

/// Writes a condition in postfix order. A loaded condition is only as deep
/// as its states file's nesting, which the RON parser bounds.
fn postfix(c: &Condition, out: &mut Vec<Node>) {
    let node = match c {
        Condition::Always => Node::Always,
        Condition::Compare(p, op, v) => Node::Compare(*p, compare_code(*op), *v),
        Condition::Held(p) => Node::Held(*p),
        Condition::Triggered(p) => Node::Triggered(*p),
        Condition::StateTime(t) => Node::StateTime(*t),
        Condition::ClipEnded => Node::ClipEnded,
        Condition::ClipRemaining(t) => Node::ClipRemaining(*t),
        Condition::And(all) | Condition::Or(all) => {
            all.iter().for_each(|c| postfix(c, out));
            if matches!(c, Condition::And(_)) {
                Node::And(all.len())
            } else {
                Node::Or(all.len())
            }
        }
        Condition::Not(inner) => {
            postfix(inner, out);
            Node::Not
        }
    };
    out.push(node);
}

fn button_record(s: &ButtonInput) -> ButtonRecord {
    match s {
        ButtonInput::Key(k) => ButtonRecord::Key(k.clone()),
        ButtonInput::Gamepad(g) => ButtonRecord::Gamepad(*g),
    }
}

fn bindings(b: &Bindings) -> BindingsRecord {
    BindingsRecord {
        dead_zone: b.dead_zone,
        stick: b
            .stick
            .iter()
            .map(|s| match s {
                StickSource::Keys {
                    up,
                    down,
                    left,
                    right,
                } => StickRecord::Keys([up, down, left, right].map(Clone::clone)),
                StickSource::Gamepad { x, y } => StickRecord::Gamepad(*x, *y),
            })
            .collect(),
        buttons: b
            .buttons
            .iter()
            .map(|b| {
                (
                    b.name.clone(),
                    b.sources.iter().map(button_record).collect(),
                )
            })
            .collect(),
        parameters: b
            .parameters
            .iter()
            .map(|p| {
                let sources = p.sources.iter().map(button_record).collect();
                (p.name.clone(), p.parameter, sources)
            })
            .collect(),
    }
}

fn matrix(m: &SimilarityMatrix) -> MatrixRecord {
    let (rows, cols) = (m.rows(), m.cols());
    MatrixRecord {
        rows: (rows.start, rows.end),
        cols: (cols.start, cols.end),
        costs: Packed(m.costs().to_vec()),
    }
}

fn foot_locking(f: &FootLocking) -> FootLockingRecord {
    FootLockingRecord {
        feet: f
            .feet
            .iter()
            .map(|k| FootRecord {
                name: k.name.clone(),
                toe: k.toe,
                ankle: k.ankle,
                knee: k.knee,
                hip: k.hip,
                chain: k.chain.clone(),
            })
            .collect(),
        release_distance: f.release_distance,
        reach: f.reach,
        blend_out: f.blend_out,
        contacts: f.contacts.clone(),
        floors: f.floors.clone(),
        knee_rate: f.knee_rate,
    }
}
