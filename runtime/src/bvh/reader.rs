//! The BVH reader: the HIERARCHY section by tokens, then the MOTION rows.

use super::motion::{in_range, parse_number, scan_rows};
use super::{BvhError, TextPos};
use crate::clip::Clip;
use crate::rotation::Axis;
use crate::skeleton::{Channel, ChannelLayout, EndSite, Skeleton};
use glam::{DVec3, Quat, Vec3};
use std::path::Path;
use std::sync::Arc;

/// Joints nested deeper than this are rejected rather than risking the stack.
const MAX_DEPTH: usize = 256;

/// Reads a BVH file from disk. Errors name the file as given.
pub fn read_file(path: impl AsRef<Path>) -> Result<Clip, BvhError> {
    let path = path.as_ref();
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| BvhError::Io {
        path: shown.clone(),
        source,
    })?;
    parse_bytes(&bytes, &shown)
}

/// Parses BVH from raw bytes, which must be UTF-8 text. `path` names the
/// source in error messages.
pub fn parse_bytes(bytes: &[u8], path: &str) -> Result<Clip, BvhError> {
    match std::str::from_utf8(bytes) {
        Ok(text) => parse(text, path),
        Err(e) => {
            let valid = &bytes[..e.valid_up_to()];
            let text = std::str::from_utf8(valid).unwrap_or_default();
            let line = text.matches('\n').count() + 1;
            let column = text.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            Err(BvhError::Syntax {
                path: path.to_owned(),
                pos: TextPos { line, column },
                message: "expected UTF-8 text, found bytes that are not text".to_owned(),
            })
        }
    }
}

/// Parses BVH text. `path` names the source in error messages.
pub fn parse(text: &str, path: &str) -> Result<Clip, BvhError> {
    let syntax = |(pos, message): (TextPos, String)| BvhError::Syntax {
        path: path.to_owned(),
        pos,
        message,
    };
    let mut lexer = Lexer::new(text);
    let hierarchy = parse_hierarchy(&mut lexer).map_err(syntax)?;
    let (frames, frame_time) = parse_motion_header(&mut lexer).map_err(syntax)?;
    let mut builder = ClipBuilder::new(&hierarchy, frames);
    let channels = hierarchy.channel_count();
    scan_rows(text, lexer.offset, lexer.line, channels, frames, |row| {
        builder.push_row(row)
    })
    .map_err(syntax)?;
    let skeleton = Arc::new(hierarchy.skeleton);
    Clip::new(
        skeleton,
        frame_time,
        builder.root_positions,
        builder.rotations,
        builder.translations,
    )
    .map_err(|e| {
        syntax((
            TextPos { line: 1, column: 1 },
            format!("inconsistent clip: {e}"),
        ))
    })
}

/// A token with the position where it starts.
type Token<'a> = (&'a str, TextPos);

/// Splits text into whitespace-separated tokens, with `{` and `}` as tokens
/// of their own, tracking line and column.
struct Lexer<'a> {
    text: &'a str,
    offset: usize,
    line: usize,
    line_start: usize,
}

impl<'a> Lexer<'a> {
    fn new(text: &'a str) -> Lexer<'a> {
        let offset = usize::from(text.starts_with('\u{feff}')) * 3;
        Lexer {
            text,
            offset,
            line: 1,
            line_start: offset,
        }
    }

    fn here(&self) -> TextPos {
        TextPos {
            line: self.line,
            column: self.text[self.line_start..self.offset].chars().count() + 1,
        }
    }

    fn skip_whitespace(&mut self, newlines: bool) {
        let bytes = self.text.as_bytes();
        while self.offset < bytes.len() {
            match bytes[self.offset] {
                b'\n' if newlines => {
                    self.offset += 1;
                    self.line += 1;
                    self.line_start = self.offset;
                }
                b'\n' => return,
                b' ' | b'\t' | b'\r' | b'\x0b' | b'\x0c' => self.offset += 1,
                _ => return,
            }
        }
    }

    fn next(&mut self) -> Option<Token<'a>> {
        self.skip_whitespace(true);
        let bytes = self.text.as_bytes();
        if self.offset >= bytes.len() {
            return None;
        }
        let pos = self.here();
        let start = self.offset;
        if matches!(bytes[start], b'{' | b'}') {
            self.offset += 1;
        } else {
            while self.offset < bytes.len()
                && !bytes[self.offset].is_ascii_whitespace()
                && !matches!(bytes[self.offset], b'{' | b'}')
            {
                self.offset += 1;
            }
        }
        Some((&self.text[start..self.offset], pos))
    }

    /// The rest of the current line, trimmed, and where it starts.
    fn rest_of_line(&mut self) -> Token<'a> {
        self.skip_whitespace(false);
        let pos = self.here();
        let start = self.offset;
        let end = self.text[start..]
            .find('\n')
            .map_or(self.text.len(), |k| start + k);
        self.offset = end;
        (self.text[start..end].trim_end(), pos)
    }

    fn end_pos(&mut self) -> TextPos {
        self.skip_whitespace(true);
        self.here()
    }

    fn expect(&mut self, word: &str, context: &str) -> Result<TextPos, (TextPos, String)> {
        match self.next() {
            Some((t, pos)) if t == word => Ok(pos),
            Some((t, pos)) => Err((pos, format!("expected `{word}` {context}, found `{t}`"))),
            None => Err((
                self.end_pos(),
                format!("expected `{word}` {context}, found end of file"),
            )),
        }
    }

    /// A finite number, within ±1e9 ([`super::motion::MAX_MAGNITUDE`]) where
    /// `bounded`.
    fn number(&mut self, what: &str, bounded: bool) -> Result<f64, (TextPos, String)> {
        match self.next() {
            Some((t, pos)) => match parse_number(t.as_bytes()) {
                Some(v) if v.is_finite() && (!bounded || in_range(v)) => Ok(v),
                Some(_) => Err((
                    pos,
                    format!(
                        "expected a finite number{} for {what}, found `{t}`",
                        if bounded { " within ±1e9" } else { "" }
                    ),
                )),
                None => Err((pos, format!("expected a number for {what}, found `{t}`"))),
            },
            None => Err((
                self.end_pos(),
                format!("expected a number for {what}, found end of file"),
            )),
        }
    }
}

/// The parsed HIERARCHY section.
struct Hierarchy {
    skeleton: Skeleton,
    /// Where each joint's values start in a motion row.
    first_channel: Vec<usize>,
}

impl Hierarchy {
    fn channel_count(&self) -> usize {
        self.skeleton.channels.iter().map(|c| c.0.len()).sum()
    }
}

fn parse_hierarchy(lexer: &mut Lexer) -> Result<Hierarchy, (TextPos, String)> {
    match lexer.next() {
        Some(("HIERARCHY", _)) => {}
        Some((t, pos)) => return Err((pos, format!("expected `HIERARCHY`, found `{t}`"))),
        None => {
            return Err((
                lexer.end_pos(),
                "expected `HIERARCHY`, found an empty file".to_owned(),
            ));
        }
    }
    match lexer.next() {
        Some(("ROOT", _)) => {}
        Some((t, pos)) => {
            return Err((
                pos,
                format!("expected `ROOT` (the hierarchy is empty), found `{t}`"),
            ));
        }
        None => {
            return Err((
                lexer.end_pos(),
                "expected `ROOT` (the hierarchy is empty), found end of file".to_owned(),
            ));
        }
    }
    let mut skeleton = Skeleton {
        names: Vec::new(),
        parents: Vec::new(),
        offsets: Vec::new(),
        end_sites: Vec::new(),
        channels: Vec::new(),
    };
    parse_joint(lexer, &mut skeleton, None, 0)?;
    let mut first_channel = Vec::with_capacity(skeleton.len());
    let mut next = 0;
    for layout in &skeleton.channels {
        first_channel.push(next);
        next += layout.0.len();
    }
    Ok(Hierarchy {
        skeleton,
        first_channel,
    })
}

fn parse_joint(
    lexer: &mut Lexer,
    skeleton: &mut Skeleton,
    parent: Option<usize>,
    depth: usize,
) -> Result<(), (TextPos, String)> {
    let (mut name, name_pos) = lexer.rest_of_line();
    let mut brace_done = false;
    if let Some(stripped) = name.strip_suffix('{') {
        name = stripped.trim_end();
        brace_done = true;
    }
    if name.is_empty() {
        return Err((
            name_pos,
            "expected a joint name, found the end of the line".to_owned(),
        ));
    }
    if depth > MAX_DEPTH {
        return Err((
            name_pos,
            format!("joints nest deeper than {MAX_DEPTH} levels"),
        ));
    }
    if skeleton.find(name).is_some() {
        return Err((name_pos, format!("duplicate joint name `{name}`")));
    }
    let open = if brace_done {
        name_pos
    } else {
        lexer.expect("{", &format!("after joint `{name}`"))?
    };
    let index = skeleton.len();
    skeleton.names.push(name.to_owned());
    skeleton.parents.push(parent);
    skeleton.offsets.push(Vec3::ZERO);
    skeleton.channels.push(ChannelLayout::default());
    let mut has_offset = false;
    loop {
        let Some((token, pos)) = lexer.next() else {
            return Err((
                lexer.end_pos(),
                format!(
                    "unbalanced braces: expected `}}` to close joint `{name}` opened at line {}, found end of file",
                    open.line
                ),
            ));
        };
        match token {
            "OFFSET" => {
                skeleton.offsets[index] = read_vec3(lexer, "OFFSET")?;
                has_offset = true;
            }
            "CHANNELS" => skeleton.channels[index] = read_channels(lexer)?,
            "JOINT" => parse_joint(lexer, skeleton, Some(index), depth + 1)?,
            "End" => {
                lexer.expect("Site", "after `End`")?;
                skeleton.end_sites.push(EndSite {
                    parent: index,
                    offset: parse_end_site(lexer)?,
                });
            }
            "}" => break,
            "MOTION" | "ROOT" => {
                return Err((
                    pos,
                    format!(
                        "unbalanced braces: expected `}}` to close joint `{name}`, found `{token}`"
                    ),
                ));
            }
            _ => {
                return Err((
                    pos,
                    format!(
                        "expected OFFSET, CHANNELS, JOINT, End Site or `}}` in joint `{name}`, found `{token}`"
                    ),
                ));
            }
        }
    }
    if !has_offset {
        return Err((name_pos, format!("joint `{name}` has no OFFSET")));
    }
    Ok(())
}

fn parse_end_site(lexer: &mut Lexer) -> Result<Vec3, (TextPos, String)> {
    lexer.expect("{", "after `End Site`")?;
    lexer.expect("OFFSET", "in End Site")?;
    let offset = read_vec3(lexer, "End Site OFFSET")?;
    lexer.expect("}", "to close End Site")?;
    Ok(offset)
}

fn read_vec3(lexer: &mut Lexer, what: &str) -> Result<Vec3, (TextPos, String)> {
    let x = lexer.number(what, true)?;
    let y = lexer.number(what, true)?;
    let z = lexer.number(what, true)?;
    Ok(DVec3::new(x, y, z).as_vec3())
}

fn read_channels(lexer: &mut Lexer) -> Result<ChannelLayout, (TextPos, String)> {
    let count_token = lexer.next();
    let (count, count_pos) = match count_token {
        Some((t, pos)) => match t.parse::<usize>() {
            Ok(n) if n <= 6 => (n, pos),
            _ => {
                return Err((
                    pos,
                    format!("expected a channel count from 0 to 6 after CHANNELS, found `{t}`"),
                ));
            }
        },
        None => {
            return Err((
                lexer.end_pos(),
                "expected a channel count after CHANNELS, found end of file".to_owned(),
            ));
        }
    };
    let (rest, rest_pos) = lexer.rest_of_line();
    let names: Vec<&str> = rest.split_ascii_whitespace().collect();
    if names.len() != count {
        return Err((
            count_pos,
            format!(
                "CHANNELS says {count} channels, but {} channel names follow",
                names.len()
            ),
        ));
    }
    let mut channels = Vec::with_capacity(count);
    let mut column = rest_pos.column;
    let mut remaining = rest;
    for name in names {
        let skip = remaining.find(name).unwrap_or(0);
        column += remaining[..skip].chars().count();
        remaining = &remaining[skip + name.len()..];
        let pos = TextPos {
            line: rest_pos.line,
            column,
        };
        column += name.chars().count();
        let channel = Channel::parse(name).ok_or_else(|| {
            (
                pos,
                format!("expected a channel name such as Xposition or Zrotation, found `{name}`"),
            )
        })?;
        if channels.contains(&channel) {
            return Err((pos, format!("channel `{name}` is listed twice")));
        }
        channels.push(channel);
    }
    Ok(ChannelLayout(channels))
}

/// The frame times a BVH file may give, in seconds: from 100,000 frames a
/// second to one frame a minute. Outside them, resampling to a tick rate
/// makes no frames or billions of them.
pub const FRAME_TIMES: std::ops::RangeInclusive<f64> = 1e-5..=60.0;

fn parse_motion_header(lexer: &mut Lexer) -> Result<(usize, f64), (TextPos, String)> {
    lexer.expect("MOTION", "after the hierarchy")?;
    let frames_pos = lexer.expect("Frames:", "after MOTION")?;
    let frames = match lexer.next() {
        Some((t, pos)) => t.parse::<usize>().map_err(|_| {
            (
                pos,
                format!("expected a whole number of frames after `Frames:`, found `{t}`"),
            )
        })?,
        None => {
            return Err((
                frames_pos,
                "expected a frame count after `Frames:`, found end of file".to_owned(),
            ));
        }
    };
    lexer.expect("Frame", "after the frame count")?;
    lexer.expect("Time:", "after `Frame`")?;
    let time_pos = lexer.end_pos();
    // Any finite value: the range below says what a frame time may be.
    let frame_time = lexer.number("Frame Time", false)?;
    if !FRAME_TIMES.contains(&frame_time) {
        return Err((
            time_pos,
            format!(
                "expected a Frame Time between {} and {} seconds, found {frame_time}",
                FRAME_TIMES.start(),
                FRAME_TIMES.end()
            ),
        ));
    }
    // The motion rows start on the next line.
    lexer.rest_of_line();
    Ok((frames, frame_time))
}

/// Where one joint's values sit in a motion row.
struct JointPlan {
    /// Rotation channels in file order: (row index, axis).
    rotations: Vec<(usize, Axis)>,
    /// Row index of the x, y and z position channels, where present.
    positions: [Option<usize>; 3],
}

/// Turns motion rows into the clip's arrays as they are scanned.
struct ClipBuilder {
    plans: Vec<JointPlan>,
    offsets: Vec<Vec3>,
    root_positions: Vec<DVec3>,
    rotations: Vec<Quat>,
    translations: Option<Vec<Vec3>>,
}

impl ClipBuilder {
    fn new(hierarchy: &Hierarchy, frames: usize) -> ClipBuilder {
        let skeleton = &hierarchy.skeleton;
        let plans = skeleton
            .channels
            .iter()
            .zip(&hierarchy.first_channel)
            .map(|(layout, &first)| {
                let mut plan = JointPlan {
                    rotations: Vec::new(),
                    positions: [None; 3],
                };
                for (k, channel) in layout.0.iter().enumerate() {
                    match *channel {
                        Channel::Rotation(a) => plan.rotations.push((first + k, a)),
                        Channel::Position(a) => plan.positions[a.index()] = Some(first + k),
                    }
                }
                plan
            })
            .collect();
        let n = skeleton.len();
        let frames_hint = frames.min(1 << 20);
        ClipBuilder {
            plans,
            offsets: skeleton.offsets.clone(),
            root_positions: Vec::with_capacity(frames_hint),
            rotations: Vec::with_capacity(frames_hint * n),
            translations: skeleton
                .has_joint_translations()
                .then(|| Vec::with_capacity(frames_hint * n)),
        }
    }

    fn push_row(&mut self, row: &[f64]) {
        self.rotations
            .extend(self.plans.iter().map(|plan| plan.rotation(row)));
        self.root_positions
            .push(self.plans[0].position(row, self.offsets[0]));
        if let Some(t) = &mut self.translations {
            // The root's slot is unused: its translation is the root position.
            t.push(Vec3::ZERO);
            let joints = self.plans.iter().zip(&self.offsets).skip(1);
            t.extend(joints.map(|(plan, &offset)| plan.position(row, offset).as_vec3()));
        }
    }
}

impl JointPlan {
    /// The joint's local rotation in this row: the channels' rotations
    /// composed in file order.
    fn rotation(&self, row: &[f64]) -> Quat {
        let mut channels = self.rotations.iter();
        let Some(&(index, axis)) = channels.next() else {
            return Quat::IDENTITY;
        };
        let mut q = axis_rotation(axis, row[index]);
        for &(index, axis) in channels {
            q *= axis_rotation(axis, row[index]);
        }
        q.normalize()
    }

    /// The joint's translation in this row: position channels replace the
    /// offset's components.
    fn position(&self, row: &[f64], offset: Vec3) -> DVec3 {
        let offset = offset.as_dvec3();
        DVec3::new(
            self.positions[0].map_or(offset.x, |i| row[i]),
            self.positions[1].map_or(offset.y, |i| row[i]),
            self.positions[2].map_or(offset.z, |i| row[i]),
        )
    }
}

/// A rotation of `degrees` about one axis, as a unit quaternion.
///
/// The angle is reduced into [−180°, 180°] in f64 first, so values beyond
/// ±360° keep their precision, and the half-angle (within ±π/2) goes through
/// a Taylor polynomial in f64, whose truncation error there is below 6e-8:
/// far inside the reader's 1e-5 rad contract and several times cheaper than
/// two calls into libm for every channel of every frame.
fn axis_rotation(axis: Axis, degrees: f64) -> Quat {
    let (s, c) = half_angle_sin_cos(degrees);
    let (s, c) = (s as f32, c as f32);
    match axis {
        Axis::X => Quat::from_xyzw(s, 0.0, 0.0, c),
        Axis::Y => Quat::from_xyzw(0.0, s, 0.0, c),
        Axis::Z => Quat::from_xyzw(0.0, 0.0, s, c),
    }
}

/// `(sin θ/2, cos θ/2)` for an angle θ in degrees.
fn half_angle_sin_cos(degrees: f64) -> (f64, f64) {
    let d = if degrees.abs() <= 180.0 {
        degrees
    } else {
        // `%` is exact in IEEE arithmetic, however large the angle; a
        // subtraction of rounded turns would leave an error of one ulp of
        // the input, which for 1e300 overflows the polynomial.
        let r = degrees % 360.0;
        if r > 180.0 {
            r - 360.0
        } else if r < -180.0 {
            r + 360.0
        } else {
            r
        }
    };
    let x = d * (std::f64::consts::PI / 360.0);
    let x2 = x * x;
    // sin x = x − x³/3! + x⁵/5! − … − x¹¹/11!;  cos x = 1 − x²/2! + … + x¹²/12!
    let sin = x
        * (1.0
            - x2 / 6.0
                * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0 * (1.0 - x2 / 110.0)))));
    let cos = 1.0
        - x2 / 2.0
            * (1.0
                - x2 / 12.0
                    * (1.0
                        - x2 / 30.0 * (1.0 - x2 / 56.0 * (1.0 - x2 / 90.0 * (1.0 - x2 / 132.0)))));
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::half_angle_sin_cos;

    #[test]
    fn half_angle_polynomial_matches_libm() {
        for k in -7200..=7200 {
            let degrees = f64::from(k) * 0.1;
            let (s, c) = half_angle_sin_cos(degrees);
            let half = (degrees / 2.0).to_radians();
            // The same rotation: (s, c) may be the negated quaternion.
            let sign = if (c * half.cos() + s * half.sin()) < 0.0 {
                -1.0
            } else {
                1.0
            };
            assert!((sign * s - half.sin()).abs() < 1e-7, "{degrees}");
            assert!((sign * c - half.cos()).abs() < 1e-7, "{degrees}");
        }
        for degrees in [1e17, -3.3e150, 1e300, f64::MAX, -f64::MAX] {
            let (s, c) = half_angle_sin_cos(degrees);
            assert!((s * s + c * c - 1.0).abs() < 1e-6, "{degrees}");
        }
    }
}
