//! Stick-figure strips of a clip as PNG pictures, for looking at motion.
//!
//! ```text
//!   side view (travel → right)            front view (character's left → right)
//!   ┌────┬────┬────┬────┐                 ┌────┬────┬────┬────┐
//!   │ o  │ o  │ o  │ o  │  frame k·n/K     │ o  │ o  │ o  │ o  │
//!   │/|\ │ |\ │/|  │ |\ │                  │/|\ │/|\ │/|\ │/|\ │
//!   │/ \ │ |\ │/ | │/ \ │                  │/ \ │| \ │/ \ │/ |│
//!   └────┴────┴────┴────┘ floor            └────┴────┴────┴────┘
//! ```
//!
//! Left limbs are blue, right limbs red, the trunk and head dark grey. Each
//! panel is centred on the root's floor position and turned to the direction
//! of travel around that frame (a curved walk stays side-on), and a faint trail shows
//! where the ankles and toes of every frame of the clip were, relative to
//! that panel's root, so planted feet read as still points.

use crate::clip::Clip;
use crate::fk::{ModelPose, clip_frame_to_model, clip_world_positions};
use glam::{Quat, Vec3};
use std::path::Path;
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PreviewError {
    /// The clip has no frames, or the picture would be empty.
    #[error("nothing to draw: {0}")]
    Empty(String),
    /// Encoding or writing failed.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

/// How to lay out a strip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StripOptions {
    /// How many frames to draw, evenly spaced over `span` frames.
    pub panels: usize,
    /// The frames to spread the panels over (one gait cycle, say).
    pub span: usize,
    /// Pixels per metre.
    pub scale: f32,
}

/// A side-view row above a front-view row of `options.panels` frames of
/// `clip`, encoded as PNG bytes.
pub fn stick_strip(clip: &Clip, options: &StripOptions) -> Result<Vec<u8>, PreviewError> {
    let frames = clip.frame_count();
    if frames == 0 || options.panels == 0 {
        return Err(PreviewError::Empty(format!(
            "{frames} frames, {} panels",
            options.panels
        )));
    }
    let joints = clip.joint_count();
    let world: Vec<Vec3> = clip_world_positions(clip)
        .iter()
        .map(|p| p.as_vec3())
        .collect();
    let panel_w = (1.3 * options.scale).ceil() as u32;
    let panel_h = (2.05 * options.scale).ceil() as u32;
    let width = panel_w * options.panels as u32;
    let mut pixmap = Pixmap::new(width, 2 * panel_h)
        .ok_or_else(|| PreviewError::Empty("zero-sized picture".to_owned()))?;
    pixmap.fill(Color::from_rgba8(250, 250, 247, 255));
    let span = options.span.clamp(1, frames);
    for k in 0..options.panels {
        let frame = k * span / options.panels;
        let frame_world = &world[frame * joints..(frame + 1) * joints];
        let root = clip.root_position(frame).as_vec3();
        let turn = Quat::from_rotation_y(-travel_yaw(clip, frame, span / 2));
        for (row, view) in [View::Side, View::Front].into_iter().enumerate() {
            let origin = (
                (k as f32 + 0.5) * panel_w as f32,
                (row as u32 * panel_h) as f32 + panel_h as f32 - 0.08 * options.scale,
            );
            let project = |p: Vec3| {
                let (h, v) = view.project(turn * (p - Vec3::new(root.x, 0.0, root.z)));
                (origin.0 + h * options.scale, origin.1 - v * options.scale)
            };
            draw_floor(&mut pixmap, origin, panel_w as f32);
            draw_trail(
                &mut pixmap,
                clip,
                &world,
                (origin.0, panel_w as f32 * 0.5),
                &project,
            );
            draw_figure(&mut pixmap, clip, frame, frame_world, &project);
        }
    }
    encode(&pixmap)
}

/// Writes [`stick_strip`] to a file.
pub fn write_stick_strip(
    clip: &Clip,
    options: &StripOptions,
    path: impl AsRef<Path>,
) -> Result<(), PreviewError> {
    let path = path.as_ref();
    let bytes = stick_strip(clip, options)?;
    std::fs::write(path, bytes).map_err(|e| PreviewError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

#[derive(Clone, Copy)]
enum View {
    /// Looking along −X: +Z (travel) to the right.
    Side,
    /// Looking along −Z at the character's front: its left (+X) to the right.
    Front,
}

impl View {
    fn project(self, p: Vec3) -> (f32, f32) {
        match self {
            View::Side => (p.z, p.y),
            View::Front => (p.x, p.y),
        }
    }
}

/// The direction of travel around a frame, as a yaw from +Z: where the root
/// goes over the `2·half` frames centred on it (moved inside the clip near
/// its ends, so that a whole gait cycle's sway cancels). A clip that does not
/// travel (idle) faces +Z.
fn travel_yaw(clip: &Clip, frame: usize, half: usize) -> f32 {
    let last = clip.frame_count() - 1;
    let start = frame
        .saturating_sub(half)
        .min(last.saturating_sub(2 * half));
    let end = (start + 2 * half).min(last);
    let d = clip.root_position(end) - clip.root_position(start);
    if d.x.hypot(d.z) < 0.05 {
        0.0
    } else {
        d.x.atan2(d.z) as f32
    }
}

/// The colour of the bone ending at `joint`, by its name's side.
fn bone_color(name: &str) -> Color {
    let lower = name.to_ascii_lowercase();
    if lower.starts_with("left") || lower.starts_with("l_") {
        Color::from_rgba8(40, 90, 200, 255)
    } else if lower.starts_with("right") || lower.starts_with("r_") {
        Color::from_rgba8(205, 50, 45, 255)
    } else {
        Color::from_rgba8(60, 60, 60, 255)
    }
}

fn draw_floor(pixmap: &mut Pixmap, origin: (f32, f32), width: f32) {
    let color = Color::from_rgba8(170, 165, 150, 255);
    line(
        pixmap,
        (origin.0 - width * 0.48, origin.1),
        (origin.0 + width * 0.48, origin.1),
        color,
        1.5,
    );
}

/// Faint dots at the ankles and toe joints of every frame, relative to the
/// drawn frame's root and inside its panel: a planted foot draws one dot.
fn draw_trail(
    pixmap: &mut Pixmap,
    clip: &Clip,
    world: &[Vec3],
    (center, half): (f32, f32),
    project: &dyn Fn(Vec3) -> (f32, f32),
) {
    let skeleton = clip.skeleton();
    let joints = clip.joint_count();
    let feet: Vec<usize> = (0..joints)
        .filter(|&j| {
            let n = skeleton.names[j].to_ascii_lowercase();
            n.ends_with("foot") || n.ends_with("toebase") || n.ends_with("toe")
        })
        .collect();
    for f in 0..clip.frame_count() {
        for &j in &feet {
            let (x, y) = project(world[f * joints + j]);
            if (x - center).abs() > half {
                continue;
            }
            let mut color = bone_color(&skeleton.names[j]);
            color.set_alpha(0.12);
            dot(pixmap, (x, y), 1.5, color);
        }
    }
}

fn draw_figure(
    pixmap: &mut Pixmap,
    clip: &Clip,
    frame: usize,
    world: &[Vec3],
    project: &dyn Fn(Vec3) -> (f32, f32),
) {
    let skeleton = clip.skeleton();
    let mut model = ModelPose::new(skeleton.len());
    clip_frame_to_model(clip, frame, &mut model);
    let root = model.root.as_vec3();
    for (site, tip) in skeleton
        .end_sites
        .iter()
        .zip(model.end_site_positions(skeleton))
    {
        let color = bone_color(&skeleton.names[site.parent]);
        line(
            pixmap,
            project(world[site.parent]),
            project(root + tip),
            color,
            3.0,
        );
    }
    // Far-side limbs first would need depth; draw the trunk, then limbs.
    for j in 1..skeleton.len() {
        let Some(p) = skeleton.parents[j] else {
            continue;
        };
        line(
            pixmap,
            project(world[p]),
            project(world[j]),
            bone_color(&skeleton.names[j]),
            3.0,
        );
    }
    for (p, name) in world.iter().zip(&skeleton.names) {
        dot(pixmap, project(*p), 2.5, bone_color(name));
    }
}

fn line(pixmap: &mut Pixmap, a: (f32, f32), b: (f32, f32), color: Color, width: f32) {
    let mut path = PathBuilder::new();
    path.move_to(a.0, a.1);
    path.line_to(b.0, b.1);
    let Some(path) = path.finish() else { return };
    let mut paint = Paint::default();
    paint.set_color(color);
    paint.anti_alias = true;
    let stroke = Stroke {
        width,
        line_cap: tiny_skia::LineCap::Round,
        ..Stroke::default()
    };
    pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
}

fn dot(pixmap: &mut Pixmap, c: (f32, f32), radius: f32, color: Color) {
    let Some(path) = PathBuilder::from_circle(c.0, c.1, radius) else {
        return;
    };
    let mut paint = Paint::default();
    paint.set_color(color);
    paint.anti_alias = true;
    pixmap.fill_path(
        &path,
        &paint,
        FillRule::Winding,
        Transform::identity(),
        None,
    );
}

/// PNG-encodes an opaque pixmap as 8-bit RGB.
fn encode(pixmap: &Pixmap) -> Result<Vec<u8>, PreviewError> {
    let rgb: Vec<u8> = pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|px| [px[0], px[1], px[2]])
        .collect();
    let mut out = Vec::new();
    let failed = |e: png::EncodingError| PreviewError::Write {
        path: "<memory>".to_owned(),
        message: e.to_string(),
    };
    let mut encoder = png::Encoder::new(&mut out, pixmap.width(), pixmap.height());
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(failed)?;
    writer.write_image_data(&rgb).map_err(failed)?;
    writer.finish().map_err(failed)?;
    Ok(out)
}
