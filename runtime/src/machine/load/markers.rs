//! Clip markers at load: the events a states file writes on its clips,
//! checked against each clip's length, and the footsteps made from the
//! clips' foot contacts.
//!
//! ```text
//!   left toe contact   ▁▁▁█████████▁▁▁▁▁▁▁▁▁▁▁█████████▁▁   (frames at the tick rate)
//!                         ▲ onset                ▲ onset     footstep_left at each
//!   right toe contact  ████▁▁▁▁▁▁▁▁▁▁▁█████████▁▁▁▁▁▁▁▁▁██
//!                                     ▲ onset                footstep_right
//! ```
//!
//! A footstep is a contact onset: a frame in contact after one that is not.
//! A looping clip's first frame follows its last cycle's end (period
//! `n − 1`); a clip that does not loop has no onset at its first frame, where
//! a foot that is down was already down.

use crate::body_parts::contact_joints;
use crate::features::Side;
use crate::machine::definition::{ClipData, FootLocking, Marker};
use crate::machine::diagnostics::Reporter;
use crate::machine::foot_contacts::contacts;
use crate::machine::schema::ClipDef;
use crate::skeleton::Skeleton;

/// The name of the markers made where the left foot touches down.
pub const FOOTSTEP_LEFT: &str = "footstep_left";

/// The name of the markers made where the right foot touches down.
pub const FOOTSTEP_RIGHT: &str = "footstep_right";

/// Checks a clip's written markers (`events`) and places them on frames at
/// the tick rate, reporting each one outside the clip, without a name, or
/// named like a footstep that the clip's contacts make. `data` is the
/// prepared clip, when it loaded; without it only what does not depend on
/// its length is checked.
pub fn written(
    r: &mut Reporter<'_>,
    (name, def): (&str, &ClipDef),
    data: Option<&ClipData>,
    tick_rate: f64,
) -> Vec<Marker> {
    let mut out = Vec::with_capacity(def.events.len());
    for event in &def.events {
        let marker = &event.name.value;
        if marker.is_empty() {
            r.error(event.name.offset, "an event needs a name");
        } else if def.footsteps && (marker == FOOTSTEP_LEFT || marker == FOOTSTEP_RIGHT) {
            r.error(
                event.name.offset,
                format!(
                    "\"{marker}\" is made from the clip's foot contacts; set `footsteps: false` on clip \"{name}\" to write its footsteps by hand"
                ),
            );
        }
        let time = event.time.value;
        let duration = data.map_or(f64::INFINITY, |d| (d.frames() - 1) as f64 / tick_rate);
        // Half a frame of slack, as trims and entries have: a time written
        // to the millisecond may round past the last frame.
        let inside = time.is_finite() && time >= 0.0 && time <= duration + 0.5 / tick_rate;
        if !inside {
            let range = if duration.is_finite() {
                format!(" (0 to {duration:.3} s)")
            } else {
                String::new()
            };
            r.error(
                event.time.offset,
                format!("event \"{marker}\" at {time} s is outside clip \"{name}\"{range}"),
            );
            continue;
        }
        if let Some(data) = data {
            out.push(Marker {
                name: marker.clone(),
                frame: frame_of(data, time * tick_rate),
            });
        }
    }
    out.sort_by_key(|m| m.frame);
    out
}

/// The frame of a marker at frame position `position`: the nearest frame,
/// and for a looping clip its last frame read as its first.
fn frame_of(data: &ClipData, position: f64) -> usize {
    let last = data.frames() - 1;
    let frame = (position.round().max(0.0) as usize).min(last);
    if data.looping && frame == last {
        0
    } else {
        frame
    }
}

/// Adds `footstep_left` and `footstep_right` markers to every clip whose
/// `wanted` flag is set (`footsteps`, default true), at the contact onsets of
/// each foot whose side its name tells. The feet are foot locking's, with
/// the contacts it computed, or else the toes found by name
/// ([`contact_joints`]), whose contacts are computed here. A skeleton where
/// no foot is found gets no footsteps. Keeps each clip's markers in frame
/// order, written ones first on a shared frame.
pub fn add_footsteps(
    clips: &mut [ClipData],
    wanted: &[bool],
    skeleton: &Skeleton,
    locking: Option<&FootLocking>,
) {
    let names: Vec<String> = match locking {
        Some(l) => l.feet.iter().map(|f| f.name.clone()).collect(),
        None => contact_joints(skeleton)
            .into_iter()
            .map(|j| skeleton.names[j].clone())
            .collect(),
    };
    let sides: Vec<Option<&str>> = names
        .iter()
        .map(|n| match Side::from_name(n) {
            Some(Side::Left) => Some(FOOTSTEP_LEFT),
            Some(Side::Right) => Some(FOOTSTEP_RIGHT),
            None => None,
        })
        .collect();
    if sides.iter().all(Option::is_none) {
        return;
    }
    for (c, data) in clips.iter_mut().enumerate() {
        if !wanted[c] {
            continue;
        }
        let computed;
        let contacts = match locking {
            Some(l) => &l.contacts[c],
            None => {
                computed = contacts(data, &names);
                &computed
            }
        };
        for (foot, side) in sides.iter().enumerate() {
            let Some(side) = side else { continue };
            for frame in onsets(contacts, names.len(), foot, data.looping) {
                data.markers.push(Marker {
                    name: (*side).to_string(),
                    frame,
                });
            }
        }
        data.markers.sort_by_key(|m| m.frame);
    }
}

/// The frames where `foot` touches down, in order, from frame-major
/// contacts of `feet` feet: in contact after a frame that is not. A looping
/// clip (period `n − 1`) looks at its frames `0..n−1`, frame 0 following
/// frame `n − 2`; one that does not loop has no onset at frame 0.
#[must_use]
pub fn onsets(contacts: &[bool], feet: usize, foot: usize, looping: bool) -> Vec<usize> {
    let frames = contacts.len() / feet.max(1);
    let period = if looping {
        frames.saturating_sub(1)
    } else {
        frames
    };
    let at = |f: usize| contacts[f * feet + foot];
    (0..period)
        .filter(|&f| {
            let before = match (f, looping) {
                (0, true) => Some(period - 1),
                (0, false) => None,
                _ => Some(f - 1),
            };
            before.is_some_and(|b| at(f) && !at(b))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_foot(pattern: &str) -> Vec<bool> {
        pattern.chars().map(|c| c == '#').collect()
    }

    #[test]
    fn onsets_are_touchdowns() {
        let c = one_foot("..###...##.");
        assert_eq!(onsets(&c, 1, 0, false), [2, 8]);
        // A clip that starts planted has no footstep at frame 0.
        assert_eq!(onsets(&one_foot("##...##"), 1, 0, false), [5]);
        assert!(onsets(&one_foot("#######"), 1, 0, false).is_empty());
    }

    #[test]
    fn a_loop_wraps_its_seam_once() {
        // Period 6 (the last frame repeats the first): frames 0..6. Frame 0
        // follows frame 5, which is off: a touchdown at the loop point.
        let c = one_foot("###...#");
        assert_eq!(onsets(&c, 1, 0, true), [0]);
        // In contact across the seam: the touchdown is where it starts.
        let c = one_foot("##..###");
        assert_eq!(onsets(&c, 1, 0, true), [4]);
    }

    #[test]
    fn feet_are_read_frame_major() {
        // Two feet: left on frames 1–2, right on frames 3–4.
        let c: Vec<bool> = [
            (false, true),
            (true, false),
            (true, false),
            (false, true),
            (false, true),
        ]
        .iter()
        .flat_map(|&(l, r)| [l, r])
        .collect();
        assert_eq!(onsets(&c, 2, 0, false), [1]);
        assert_eq!(onsets(&c, 2, 1, false), [3]);
    }
}
