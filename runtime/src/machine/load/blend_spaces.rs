//! Blend spaces at load: their clips checked and placed on the axis, and
//! each clip's sync markers found from its footfalls.
//!
//! A clip's markers are the frames where each foot comes down (contacts
//! from [`crate::features`], on the feet [`contact_joints`] finds),
//! starting from a left footfall, left and right alternating. A clip whose
//! feet are not found, or whose footfalls do not alternate, has one marker
//! at frame 0: its blend then syncs by normalised time.

use super::NameIndex;
use crate::body_parts::contact_joints;
use crate::machine::blend_space::{BlendSpace, Member, SyncMap, outline, triangulate};
use crate::machine::definition::{ClipData, Parameter};
use crate::machine::diagnostics::Reporter;
use crate::machine::foot_contacts::contacts;
use crate::machine::markers::onsets;
use crate::machine::schema::{BlendMemberDef, BlendSpaceDef, ClipDef, Named, SyncDef};
use crate::machine::source::Spanned;
use glam::Vec2;

/// Checks a state's blend space, reporting every problem: unknown clips or
/// parameters, clips that do not loop, positions out of order (1D) or
/// degenerate (2D), clips whose footfalls do not match the first clip's.
pub fn check(
    r: &mut Reporter<'_>,
    def: &BlendSpaceDef,
    (named, index): (&Named<ClipDef>, &NameIndex<'_>),
    clips: &[Option<ClipData>],
    parameters: &[Parameter],
) -> Option<BlendSpace> {
    let mut find_parameter = |name: &Spanned<String>| {
        let found = parameters.iter().position(|p| p.name == name.value);
        if found.is_none() {
            let known = parameters.iter().map(|p| p.name.as_str());
            r.error(name.offset, super::unknown("parameter", &name.value, known));
        }
        found
    };
    let parameter = find_parameter(&def.parameter);
    let parameter_y = def.parameter_y.as_ref().map(&mut find_parameter);
    let two_d = def.parameter_y.is_some();
    let (least, dims) = if two_d { (3, "2D") } else { (2, "1D") };
    if def.clips.len() < least {
        r.error(
            def.parameter.offset,
            format!(
                "a {dims} blend space needs {least} clips or more, found {}",
                def.clips.len()
            ),
        );
    }
    let smoothing = def.smoothing.value;
    if !(smoothing.is_finite() && (0.0..=10.0).contains(&smoothing)) {
        r.error(
            def.smoothing.offset,
            format!("smoothing must be 0 to 10 seconds, found {smoothing}"),
        );
    }
    let mut members = Vec::with_capacity(def.clips.len());
    let mut last: Option<f32> = None;
    for m in &def.clips {
        let Some(position) = member_position(r, m, two_d, &mut last) else {
            continue;
        };
        let clip = super::find(r, "clip", &m.clip, (named, index));
        let Some((clip, data)) = clip.and_then(|c| clips[c].as_ref().map(|d| (c, d))) else {
            continue;
        };
        if !data.looping || data.frames() < 3 {
            r.error(
                m.clip.offset,
                format!(
                    "blend-space clip \"{}\" must loop (say `looping: true`), with 3 frames or more",
                    m.clip.value
                ),
            );
            continue;
        }
        let sync = match def.sync {
            SyncDef::Footfalls => sync_map(data),
            SyncDef::Time => normalised_time(data),
        };
        members.push((
            m,
            Member {
                clip,
                position,
                sync,
            },
        ));
    }
    same_markers(r, &members);
    let members: Vec<Member> = members.into_iter().map(|(_, m)| m).collect();
    let (triangles, hull) = if two_d {
        let points: Vec<Vec2> = members.iter().map(|m| m.position).collect();
        let Some(triangles) = triangulate(&points) else {
            r.error(
                def.parameter_y.as_ref().and_then(|p| p.offset),
                "the 2D blend space's clips are degenerate: fewer than three, two at one point, \
                 or all on one line",
            );
            return None;
        };
        let hull = outline(&triangles);
        (triangles, hull)
    } else {
        (Vec::new(), Vec::new())
    };
    Some(BlendSpace {
        parameter: parameter?,
        parameter_y: parameter_y.flatten(),
        members,
        triangles,
        hull,
        smoothing,
    })
}

/// A member's position, checked: in 1D after the one before (`last`), in
/// 2D with a `y`; `None` (reported) where it is wrong.
fn member_position(
    r: &mut Reporter<'_>,
    m: &BlendMemberDef,
    two_d: bool,
    last: &mut Option<f32>,
) -> Option<Vec2> {
    let at = m.at.value;
    match (&m.y, two_d) {
        (Some(y), true) if at.is_finite() && y.value.is_finite() => Some(Vec2::new(at, y.value)),
        (None, true) => {
            r.error(
                m.at.offset,
                "a clip of a 2D blend space (one with `parameter_y`) needs a `y`",
            );
            None
        }
        (Some(y), false) => {
            r.error(
                y.offset,
                "`y` belongs to a 2D blend space: add `parameter_y`",
            );
            None
        }
        _ if !at.is_finite() || last.is_some_and(|l| at <= l) => {
            let after = last.map_or("nothing".into(), |l| l.to_string());
            r.error(
                m.at.offset,
                format!(
                    "blend-space clips must be in ascending order of `at`, found {at} after {after}"
                ),
            );
            *last = Some(at);
            None
        }
        (_, true) => {
            r.error(m.at.offset, "blend-space positions must be finite");
            None
        }
        (None, false) => {
            *last = Some(at);
            Some(Vec2::new(at, 0.0))
        }
    }
}

/// Reports members whose number of sync markers differs from the first's.
fn same_markers(
    r: &mut Reporter<'_>,
    members: &[(&crate::machine::schema::BlendMemberDef, Member)],
) {
    let Some((first_def, first)) = members.first() else {
        return;
    };
    let want = first.sync.segments();
    for (def, m) in &members[1..] {
        let found = m.sync.segments();
        if found != want {
            r.error(
                def.clip.offset,
                format!(
                    "blend-space clip \"{}\" has {found} sync marker(s) per cycle but \"{}\" has {want}: \
                     the clips must have as many footfalls per loop",
                    def.clip.value, first_def.clip.value
                ),
            );
        }
    }
}

/// A looping clip's sync markers: its footfalls from a left one, or frame 0
/// alone.
#[must_use]
pub fn sync_map(data: &ClipData) -> SyncMap {
    let period = (data.frames() - 1) as f64;
    footfalls(data)
        .and_then(|markers| SyncMap::new(markers, period))
        .unwrap_or_else(|| normalised_time(data))
}

/// One marker at frame 0: the clip syncs by normalised time.
fn normalised_time(data: &ClipData) -> SyncMap {
    let period = (data.frames() - 1) as f64;
    SyncMap::new(vec![0.0], period).expect("one marker at 0 is valid")
}

/// The frames where each foot touches down over one cycle, from the first
/// left footfall, if the two feet are found and alternate.
fn footfalls(data: &ClipData) -> Option<Vec<f64>> {
    let skeleton = data.clip.skeleton();
    let feet = contact_joints(skeleton);
    if feet.len() != 2 {
        return None;
    }
    let names: Vec<String> = feet.iter().map(|&j| skeleton.names[j].clone()).collect();
    let contacts = contacts(data, &names);
    // (frame, foot) of every touch-down in the cycle, in frame order.
    let mut downs: Vec<(usize, usize)> = (0..2)
        .flat_map(|foot| {
            onsets(&contacts, 2, foot, true)
                .into_iter()
                .map(move |f| (f, foot))
        })
        .collect();
    downs.sort_unstable();
    let start = downs.iter().position(|&(_, foot)| foot == 0)?;
    downs.rotate_left(start);
    let alternate = downs
        .iter()
        .enumerate()
        .all(|(k, &(_, foot))| foot == k % 2);
    if downs.len() < 2 || !downs.len().is_multiple_of(2) || !alternate {
        return None;
    }
    let (first, period) = (downs[0].0, data.frames() - 1);
    Some(
        downs
            .iter()
            .map(|&(f, _)| if f < first { f + period } else { f } as f64)
            .collect(),
    )
}
