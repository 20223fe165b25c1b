//! The BVH writer: the plain form that other tools read.
//!
//! Output uses tabs for indentation, `%.6f` values, three rotation channels
//! on every joint and three position channels on the root (plus on any joint
//! that animates its translation). Each joint keeps the channel order it was
//! read with unless [`WriteOptions::order`] asks for another. `Frame Time` is
//! written with the shortest decimal that reads back to the same f64, so a
//! resampled clip keeps its exact rate.

use super::BvhError;
use crate::clip::Clip;
use crate::rotation::RotationOrder;
use crate::skeleton::{Channel, ChannelLayout, Skeleton};
use glam::Vec3;
use std::fmt::Write as _;
use std::path::Path;

/// The line ending to write.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineEnding {
    /// `\n`.
    #[default]
    Lf,
    /// `\r\n`.
    CrLf,
}

/// How to write a clip.
#[derive(Debug, Clone, Default)]
pub struct WriteOptions {
    /// One rotation order for every joint, instead of each joint's own.
    pub order: Option<RotationOrder>,
    /// The line ending.
    pub line_ending: LineEnding,
}

/// Writes a clip as BVH text.
#[must_use]
pub fn write(clip: &Clip, options: &WriteOptions) -> String {
    let skeleton = clip.skeleton();
    let layouts: Vec<ChannelLayout> = (0..skeleton.len())
        .map(|j| output_layout(skeleton, j, options.order))
        .collect();
    let nl = match options.line_ending {
        LineEnding::Lf => "\n",
        LineEnding::CrLf => "\r\n",
    };
    let mut out = String::with_capacity(64 * skeleton.len() + clip.frame_count() * 60 * 12);
    out.push_str("HIERARCHY");
    out.push_str(nl);
    write_joint(&mut out, skeleton, &layouts, 0, 0, nl);
    let _ = write!(
        out,
        "MOTION{nl}Frames: {}{nl}Frame Time: {}{nl}",
        clip.frame_count(),
        clip.frame_time()
    );
    write_motion(&mut out, clip, &layouts, nl);
    out
}

/// Writes a clip to a BVH file.
pub fn write_file(
    clip: &Clip,
    path: impl AsRef<Path>,
    options: &WriteOptions,
) -> Result<(), BvhError> {
    let path = path.as_ref();
    std::fs::write(path, write(clip, options)).map_err(|source| BvhError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// The channels joint `j` is written with: its source layout completed to
/// three rotations (and three positions where it has any, or on the root),
/// with the rotation order replaced if asked.
fn output_layout(skeleton: &Skeleton, j: usize, order: Option<RotationOrder>) -> ChannelLayout {
    let source = &skeleton.channels[j];
    let rotation = order
        .or_else(|| source.rotation_order())
        .unwrap_or(RotationOrder::XYZ);
    let positions = source
        .0
        .iter()
        .filter(|c| matches!(c, Channel::Position(_)))
        .count();
    let rotations = source.0.len() - positions;
    let wants_position = j == 0 || positions > 0;
    let complete = rotations == 3 && (positions == 3 || (positions == 0 && !wants_position));
    if !complete {
        return ChannelLayout::standard(wants_position, rotation);
    }
    let mut next_axis = rotation.0.into_iter();
    ChannelLayout(
        source
            .0
            .iter()
            .map(|c| match c {
                Channel::Position(a) => Channel::Position(*a),
                Channel::Rotation(_) => {
                    Channel::Rotation(next_axis.next().unwrap_or(rotation.0[0]))
                }
            })
            .collect(),
    )
}

fn indent(out: &mut String, depth: usize) {
    for _ in 0..depth {
        out.push('\t');
    }
}

fn write_offset(out: &mut String, offset: Vec3, depth: usize, nl: &str) {
    indent(out, depth);
    let _ = write!(
        out,
        "OFFSET {:.6} {:.6} {:.6}{nl}",
        offset.x, offset.y, offset.z
    );
}

fn write_joint(
    out: &mut String,
    skeleton: &Skeleton,
    layouts: &[ChannelLayout],
    j: usize,
    depth: usize,
    nl: &str,
) {
    indent(out, depth);
    let keyword = if j == 0 { "ROOT" } else { "JOINT" };
    let _ = write!(out, "{keyword} {}{nl}", skeleton.names[j]);
    indent(out, depth);
    let _ = write!(out, "{{{nl}");
    write_offset(out, skeleton.offsets[j], depth + 1, nl);
    indent(out, depth + 1);
    let _ = write!(out, "CHANNELS {}", layouts[j].0.len());
    for channel in &layouts[j].0 {
        let _ = write!(out, " {}", channel.name());
    }
    out.push_str(nl);
    for child in skeleton.children(j) {
        write_joint(out, skeleton, layouts, child, depth + 1, nl);
    }
    for site in skeleton.end_sites.iter().filter(|e| e.parent == j) {
        indent(out, depth + 1);
        let _ = write!(out, "End Site{nl}");
        indent(out, depth + 1);
        let _ = write!(out, "{{{nl}");
        write_offset(out, site.offset, depth + 2, nl);
        indent(out, depth + 1);
        let _ = write!(out, "}}{nl}");
    }
    indent(out, depth);
    let _ = write!(out, "}}{nl}");
}

/// The joints in the order the hierarchy is written (depth first, children
/// in index order), which is the order of values in a motion row.
fn file_order(skeleton: &Skeleton) -> Vec<usize> {
    let mut order = Vec::with_capacity(skeleton.len());
    let mut stack = vec![0];
    while let Some(j) = stack.pop() {
        order.push(j);
        let children: Vec<usize> = skeleton.children(j).collect();
        stack.extend(children.into_iter().rev());
    }
    order
}

fn write_motion(out: &mut String, clip: &Clip, layouts: &[ChannelLayout], nl: &str) {
    let skeleton = clip.skeleton();
    let joints = file_order(skeleton);
    let orders: Vec<RotationOrder> = layouts
        .iter()
        .map(|l| l.rotation_order().unwrap_or(RotationOrder::XYZ))
        .collect();
    // Previous frame's angles, to keep each Euler curve continuous.
    let mut previous: Vec<[f64; 3]> = vec![[0.0; 3]; skeleton.len()];
    for frame in 0..clip.frame_count() {
        let mut first = true;
        for &j in &joints {
            let angles = continuous(
                orders[j].from_quat(clip.rotations(frame)[j]),
                previous[j],
                frame > 0,
            );
            previous[j] = angles;
            let translation = if j == 0 {
                clip.root_position(frame)
            } else {
                clip.local_translation(frame, j).as_dvec3()
            };
            for channel in &layouts[j].0 {
                let value = match channel {
                    Channel::Position(a) => translation[a.index()],
                    Channel::Rotation(a) => {
                        let k = orders[j].0.iter().position(|x| x == a).unwrap_or(0);
                        angles[k]
                    }
                };
                if !first {
                    out.push(' ');
                }
                first = false;
                let _ = write!(out, "{value:.6}");
            }
        }
        out.push_str(nl);
    }
}

/// Shifts each angle by whole turns to lie within 180° of the previous
/// frame's, so that curves do not jump by 360° in other tools.
fn continuous(angles: [f64; 3], previous: [f64; 3], has_previous: bool) -> [f64; 3] {
    if !has_previous {
        return angles;
    }
    let mut out = angles;
    for k in 0..3 {
        let turns = ((previous[k] - angles[k]) / 360.0).round();
        out[k] = angles[k] + turns * 360.0;
    }
    out
}
