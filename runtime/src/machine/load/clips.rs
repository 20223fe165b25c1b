//! Preparing a states file's clips: read (BVH or glTF), convert to metres and Y-up, rename
//! and reorder joints onto the controller's skeleton, trim, and resample to
//! one frame per tick. Also the per-frame root frames and root motion that
//! locomotion uses.

use crate::blend::motion_root::clip_world_transform;
use crate::clip::Clip;
use crate::editing::resample;
use crate::machine::definition::ClipData;
use crate::machine::schema::ClipDef;
use crate::remap::{Renames, remap};
use crate::root_frame::{RootFrame, wrap_angle};
use crate::sampling::Interp;
use crate::skeleton::Skeleton;
use crate::units::{Conversion, convert};
use glam::Vec3;
use std::path::Path;
use std::sync::Arc;

/// A problem with one clip, at a byte offset of the states file.
#[derive(Debug, Clone, PartialEq)]
pub struct ClipProblem {
    /// Where in the states file.
    pub offset: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl ClipProblem {
    /// The problem, placed at `offset` if it has no place of its own.
    #[must_use]
    pub fn or_at(self, offset: Option<usize>) -> ClipProblem {
        ClipProblem {
            offset: self.offset.or(offset),
            ..self
        }
    }
}

/// Reads the clip file at `file` (the resolved form of `written`, the path
/// as the states file wrote it) as it is on disk.
pub fn read_clip_file(written: &str, file: &Path) -> Result<Clip, String> {
    if !crate::clip_file::exists(file) {
        return Err(missing_file_message(written, file));
    }
    // BVH, or glTF for `.gltf`/`.glb` (`FILE.glb#Name` picks an animation).
    crate::clip_file::read_clip(file).map_err(|e| format!("cannot read clip: {e}"))
}

/// Checks that a clip as read (from a file or from memory, `named` in
/// messages) has at least 2 frames and converts its units and axes.
pub fn prepare_read(clip: Clip, def: &ClipDef, named: &str) -> Result<Clip, ClipProblem> {
    if clip.frame_count() < 2 {
        return Err(ClipProblem {
            offset: def.at(),
            message: format!("clip {named} has fewer than 2 frames"),
        });
    }
    Ok(convert(
        clip,
        Conversion {
            scale: def.scale.value,
            up: def.up,
        },
    ))
}

/// "not found", and why when the mocap folder is to blame.
fn missing_file_message(written: &str, file: &Path) -> String {
    let mut message = format!("clip file not found: {}", file.display());
    if written.contains(&format!("${{{}}}", crate::machine::paths::MOCAP_DIR_VAR)) {
        let dir = crate::machine::paths::variable(crate::machine::paths::MOCAP_DIR_VAR)
            .unwrap_or_default();
        if Path::new(&dir).is_dir() {
            message.push_str(&format!(" (CLIPGRAPH_MOCAP_DIR is {dir})"));
        } else {
            message.push_str(&format!(
                "; the shared mocap clips are absent: CLIPGRAPH_MOCAP_DIR is {dir}, which does not exist; set CLIPGRAPH_MOCAP_DIR to the folder that holds games105/"
            ));
        }
    }
    message
}

/// The rename table of a clip, checking that every renamed joint exists.
pub fn renames(def: &ClipDef, skeleton: &Skeleton, problems: &mut Vec<ClipProblem>) -> Renames {
    let mut table = Renames::new();
    for (from, to) in &def.joint_map.0 {
        if skeleton.find(&from.value).is_none() {
            problems.push(ClipProblem {
                offset: from.offset,
                message: crate::machine::diagnostics::unknown_name(
                    "joint",
                    &from.value,
                    skeleton.names.iter().map(String::as_str),
                ),
            });
        }
        table.insert(from.value.clone(), to.value.clone());
    }
    table
}

/// A skeleton with its joints renamed by a table: the controller's skeleton
/// when this is the first clip.
#[must_use]
pub fn renamed_skeleton(skeleton: &Skeleton, table: &Renames) -> Skeleton {
    let mut out = skeleton.clone();
    for name in &mut out.names {
        if let Some(to) = table.get(name.trim()) {
            name.clone_from(to);
        }
    }
    out
}

/// Maps a clip onto the controller's skeleton by joint name.
pub fn onto(
    clip: &Clip,
    target: &Arc<Skeleton>,
    table: &Renames,
    def: &ClipDef,
) -> Result<Clip, ClipProblem> {
    remap(clip, target, table).map_err(|e| ClipProblem {
        offset: def.at(),
        message: format!("clip skeleton does not match the controller's (the first clip's) after the joint map: {e}"),
    })
}

/// Trims a clip to `(start, end)` seconds, both frames kept.
pub fn trim(clip: &Clip, def: &ClipDef) -> Result<Clip, ClipProblem> {
    let Some((start, end)) = &def.trim else {
        return Ok(clip.clone());
    };
    let duration = clip.duration();
    let slack = clip.frame_time() * 0.5;
    let bad = |s: &crate::machine::source::Spanned<f64>, message: String| ClipProblem {
        offset: s.offset,
        message,
    };
    if !(start.value.is_finite() && start.value >= 0.0) {
        return Err(bad(
            start,
            format!("trim start {} s must be 0 or more", start.value),
        ));
    }
    if !(end.value.is_finite() && end.value <= duration + slack) {
        return Err(bad(
            end,
            format!(
                "trim end {} s is past the clip's end ({duration:.3} s)",
                end.value
            ),
        ));
    }
    if end.value <= start.value {
        return Err(bad(
            end,
            format!(
                "trim end {} s must be after its start {} s",
                end.value, start.value
            ),
        ));
    }
    let first = (start.value / clip.frame_time()).round() as usize;
    let last = ((end.value / clip.frame_time()).round() as usize).min(clip.frame_count() - 1);
    if last <= first {
        return Err(bad(end, "trim keeps fewer than 2 frames".into()));
    }
    Ok(slice(clip, first, last))
}

/// Frames `first..=last` of a clip.
fn slice(clip: &Clip, first: usize, last: usize) -> Clip {
    let n = clip.joint_count();
    let roots = clip.root_positions()[first..=last].to_vec();
    let rotations = clip.all_rotations()[first * n..(last + 1) * n].to_vec();
    let translations = clip.translations(0).map(|_| {
        (first..=last)
            .flat_map(|f| clip.translations(f).unwrap_or_default().iter().copied())
            .collect()
    });
    Clip::new(
        Arc::clone(clip.skeleton()),
        clip.frame_time(),
        roots,
        rotations,
        translations,
    )
    .expect("a slice keeps every array's shape")
}

/// Resamples to one frame per tick (a no-op when the rates already agree).
pub fn at_tick_rate(clip: Clip, tick_rate: f64, def: &ClipDef) -> Result<Clip, ClipProblem> {
    if (clip.fps() - tick_rate).abs() < 1e-3 * tick_rate {
        return Ok(clip);
    }
    let at_rate = resample(&clip, tick_rate, Interp::Slerp).map_err(|e| ClipProblem {
        offset: def.at(),
        message: format!("cannot resample to {tick_rate} fps: {e}"),
    })?;
    if at_rate.frame_count() < 2 {
        return Err(ClipProblem {
            offset: def.at(),
            message: format!("clip is shorter than one tick at {tick_rate} per second"),
        });
    }
    Ok(at_rate)
}

/// Half the width of the window over which a clip's facing is averaged,
/// in seconds: about half a walk cycle, so that the hips' sway from step to
/// step averages out and only the heading remains.
pub const FACING_SMOOTHING: f64 = 0.5;

/// The root frame of every frame and the root motion of every frame step.
///
/// The origin is the hips ([`Skeleton::hips`]) on the floor, so a rig that
/// moves its hips under a static ROOT has root motion too. The yaw is the
/// hips' facing averaged over ±[`FACING_SMOOTHING`] seconds (a circular mean,
/// wrapping around a loop), so that the frame follows the heading and not the
/// sway of each step: steering then turns the heading, and the sway stays in
/// the pose.
#[must_use]
pub fn clip_data(name: &str, file: &Path, clip: Clip, looping: bool) -> ClipData {
    let raw: Vec<RootFrame> = (0..clip.frame_count())
        .map(|f| {
            let (position, rotation) = clip_world_transform(&clip, f);
            RootFrame::from_hips(position, rotation, Vec3::Z)
        })
        .collect();
    let half = (FACING_SMOOTHING / clip.frame_time()).round() as isize;
    let root_frames: Vec<RootFrame> = (0..raw.len())
        .map(|f| RootFrame {
            origin: raw[f].origin,
            yaw: mean_yaw(&raw, f as isize, half, looping),
        })
        .collect();
    let deltas = root_frames
        .windows(2)
        .map(|w| w[0].relative(&w[1]))
        .collect();
    ClipData {
        name: name.to_string(),
        file: file.to_path_buf(),
        clip,
        looping,
        root_frames,
        deltas,
        markers: Vec::new(),
        mirror_of: None,
    }
}

/// The circular mean of the yaws within `half` frames of `center`:
/// `atan2(Σ sin ψ, Σ cos ψ)`. A loop wraps with period `n − 1`, each cycle
/// on turned by the heading its cycle turns (its last frame's facing less
/// its first's: 0 for a loop that ends as it starts, so that a loop which
/// turns, a curving walk, keeps turning); other clips clamp the window to
/// their frames.
fn mean_yaw(frames: &[RootFrame], center: isize, half: isize, looping: bool) -> f32 {
    let last = frames.len() as isize - 1;
    let cycle_turn = if looping && last > 0 {
        f64::from(wrap_angle(frames[last as usize].yaw - frames[0].yaw))
    } else {
        0.0
    };
    let (mut s, mut c) = (0.0f64, 0.0f64);
    for k in center - half..=center + half {
        let (index, cycles) = if looping && last > 0 {
            (k.rem_euclid(last), k.div_euclid(last))
        } else if (0..=last).contains(&k) {
            (k, 0)
        } else {
            continue;
        };
        let yaw = f64::from(frames[index as usize].yaw) + cycles as f64 * cycle_turn;
        s += yaw.sin();
        c += yaw.cos();
    }
    if s == 0.0 && c == 0.0 {
        return frames[center as usize].yaw;
    }
    s.atan2(c) as f32
}
