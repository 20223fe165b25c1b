//! The glTF reader: a skeleton from the skin's joints (or the node tree),
//! and every animation sampled into a [`Clip`].

use super::accessor::read_floats;
use super::sample::{Interpolation, Track, as_quat, as_vec3, frame_time};
use super::{GltfError, split_animation};
use crate::clip::Clip;
use crate::rotation::RotationOrder;
use crate::skeleton::{ChannelLayout, EndSite, Skeleton};
use ::gltf::animation::{Channel, Property};
use ::gltf::{Document, Gltf, Node};
use base64::Engine as _;
use glam::{DVec3, Mat4, Quat, Vec3, Vec4};
use std::path::Path;
use std::sync::Arc;

/// A clip read from a glTF file, with its animation's name (`animationN`
/// for an unnamed one).
#[derive(Debug, Clone, PartialEq)]
pub struct NamedClip {
    /// The animation's name.
    pub name: String,
    /// Its motion.
    pub clip: Clip,
}

/// The most frames one animation may be sampled to.
const MAX_FRAMES: usize = 10_000_000;

/// Reads every animation of a `.gltf` or `.glb` file, in file order.
pub fn read_file(path: impl AsRef<Path>) -> Result<Vec<NamedClip>, GltfError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| GltfError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse(&bytes, &path.display().to_string(), path.parent())
}

/// Reads one animation: the one named after `#` in the path
/// (`walk.glb#Run`), or the file's first.
pub fn read_animation(path: impl AsRef<Path>) -> Result<NamedClip, GltfError> {
    let path = path.as_ref();
    let (file, name) = split_animation(path);
    let file = file.unwrap_or_else(|| path.to_path_buf());
    let mut clips = read_file(&file)?;
    let Some(name) = name else {
        return Ok(clips.swap_remove(0));
    };
    match clips.iter().position(|c| c.name == name) {
        Some(k) => Ok(clips.swap_remove(k)),
        None => Err(GltfError::UnknownAnimation {
            path: file.display().to_string(),
            name,
            available: clips
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        }),
    }
}

/// Refuses what the `gltf` crate's accessors would panic on: unknown enum
/// values (`Checked::Invalid`) and indices past their arrays. Its
/// validation lets a channel's target path and target node through (both
/// found by the `gltf` fuzz target); the rest are checked here too, so that
/// the reader does not lean on which ones it validates.
fn check_references(root: &gltf::json::Root) -> Result<(), String> {
    use gltf::json::validation::Checked;
    let within = |what: String, index: usize, len: usize| {
        if index < len {
            Ok(())
        } else {
            Err(format!("{what} {index} is past the {len} there are"))
        }
    };
    let (nodes, accessors) = (root.nodes.len(), root.accessors.len());
    for (a, animation) in root.animations.iter().enumerate() {
        for (c, channel) in animation.channels.iter().enumerate() {
            if matches!(channel.target.path, Checked::Invalid) {
                return Err(format!("animation {a}, channel {c}: unknown target path"));
            }
            let at = format!("animation {a}, channel {c}:");
            within(format!("{at} node"), channel.target.node.value(), nodes)?;
            let samplers = animation.samplers.len();
            within(format!("{at} sampler"), channel.sampler.value(), samplers)?;
        }
        for (k, sampler) in animation.samplers.iter().enumerate() {
            if matches!(sampler.interpolation, Checked::Invalid) {
                return Err(format!("animation {a}, sampler {k}: unknown interpolation"));
            }
            let at = format!("animation {a}, sampler {k}:");
            within(
                format!("{at} input accessor"),
                sampler.input.value(),
                accessors,
            )?;
            within(
                format!("{at} output accessor"),
                sampler.output.value(),
                accessors,
            )?;
        }
    }
    for (k, accessor) in root.accessors.iter().enumerate() {
        if matches!(accessor.component_type, Checked::Invalid)
            || matches!(accessor.type_, Checked::Invalid)
        {
            return Err(format!("accessor {k}: unknown component or element type"));
        }
        if let Some(view) = accessor.buffer_view {
            let views = root.buffer_views.len();
            within(format!("accessor {k}: buffer view"), view.value(), views)?;
        }
    }
    for (k, view) in root.buffer_views.iter().enumerate() {
        let buffers = root.buffers.len();
        within(
            format!("buffer view {k}: buffer"),
            view.buffer.value(),
            buffers,
        )?;
    }
    for (k, node) in root.nodes.iter().enumerate() {
        for child in node.children.iter().flatten() {
            within(format!("node {k}: child"), child.value(), nodes)?;
        }
        if let Some(skin) = node.skin {
            within(format!("node {k}: skin"), skin.value(), root.skins.len())?;
        }
    }
    for (k, skin) in root.skins.iter().enumerate() {
        for joint in &skin.joints {
            within(format!("skin {k}: joint"), joint.value(), nodes)?;
        }
        if let Some(m) = skin.inverse_bind_matrices {
            within(
                format!("skin {k}: inverse bind matrices"),
                m.value(),
                accessors,
            )?;
        }
        if let Some(top) = skin.skeleton {
            within(format!("skin {k}: skeleton"), top.value(), nodes)?;
        }
    }
    for (k, scene) in root.scenes.iter().enumerate() {
        for n in &scene.nodes {
            within(format!("scene {k}: node"), n.value(), nodes)?;
        }
    }
    Ok(())
}

/// Reads every animation of glTF data (JSON or binary). `path` names the
/// data in errors; `base` is the folder that relative buffer URIs are read
/// from (none: such buffers are an error). At least one clip comes back.
pub fn parse(bytes: &[u8], path: &str, base: Option<&Path>) -> Result<Vec<NamedClip>, GltfError> {
    let format = |message: String| GltfError::Format {
        path: path.to_string(),
        message,
    };
    check_container(bytes).map_err(format)?;
    let gltf = Gltf::from_slice(bytes).map_err(|e| format(e.to_string()))?;
    check_references(gltf.document.as_json()).map_err(format)?;
    let buffers = load_buffers(&gltf, base).map_err(format)?;
    let unsupported = |message: String| GltfError::Unsupported {
        path: path.to_string(),
        message,
    };
    let rig = Rig::new(&gltf.document).map_err(unsupported)?;
    let clips = gltf
        .document
        .animations()
        .map(|a| {
            let name = a
                .name()
                .map_or_else(|| format!("animation{}", a.index()), str::to_string);
            let clip = rig
                .clip(a.channels(), &buffers)
                .map_err(|e| unsupported(format!("animation `{name}`: {e}")))?;
            Ok(NamedClip { name, clip })
        })
        .collect::<Result<Vec<_>, GltfError>>()?;
    if clips.is_empty() {
        return Err(unsupported("the file has no animation".into()));
    }
    Ok(clips)
}

/// Checks a binary container's header before the `gltf` crate reads it: a
/// length shorter than the header or longer than the data (a truncated
/// file).
fn check_container(bytes: &[u8]) -> Result<(), String> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let Some(length) = bytes.get(8..12) else {
        return Err(format!(
            "truncated: {} bytes, shorter than the 12-byte GLB header",
            bytes.len()
        ));
    };
    let length = u32::from_le_bytes([length[0], length[1], length[2], length[3]]) as usize;
    if length < 20 {
        return Err(format!(
            "GLB header gives a length of {length} bytes, too short for a JSON chunk"
        ));
    }
    if length > bytes.len() {
        return Err(format!(
            "truncated: the GLB header gives {length} bytes, the file has {}",
            bytes.len()
        ));
    }
    Ok(())
}

/// Every buffer's bytes: the GLB BIN chunk, a base64 `data:` URI or a file
/// relative to `base`.
fn load_buffers(gltf: &Gltf, base: Option<&Path>) -> Result<Vec<Vec<u8>>, String> {
    gltf.document
        .buffers()
        .map(|b| {
            let data = match b.source() {
                ::gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                    format!("buffer {} refers to a BIN chunk the file lacks", b.index())
                })?,
                ::gltf::buffer::Source::Uri(uri) => uri_bytes(uri, base)?,
            };
            if data.len() < b.length() {
                return Err(format!(
                    "buffer {} has {} bytes where {} were declared",
                    b.index(),
                    data.len(),
                    b.length()
                ));
            }
            Ok(data)
        })
        .collect()
}

fn uri_bytes(uri: &str, base: Option<&Path>) -> Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) = rest
            .split_once(";base64,")
            .ok_or("a data URI that is not base64")?;
        return base64::engine::general_purpose::STANDARD
            .decode(data)
            .map_err(|e| format!("bad base64 in a data URI: {e}"));
    }
    let base = base.ok_or_else(|| {
        format!("buffer `{uri}` is an external file, which in-memory data cannot refer to")
    })?;
    let file = base.join(uri);
    std::fs::read(&file).map_err(|e| format!("buffer {}: {e}", file.display()))
}

/// The skeleton a file animates, and what turns its node transforms into a
/// clip.
struct Rig {
    skeleton: Skeleton,
    /// The joint each node is, if any.
    joint_of_node: Vec<Option<usize>>,
    /// Each joint's rest rotation and translation (local, in file units).
    rest: Vec<(Quat, Vec3)>,
    /// The static transform above the root joint: uniform scale, rotation
    /// and translation.
    above: (f32, Quat, Vec3),
}

impl Rig {
    fn new(doc: &Document) -> Result<Rig, String> {
        let nodes: Vec<Node> = doc.nodes().collect();
        let parents = parent_table(&nodes)?;
        let (root, members) = joint_set(doc, &nodes, &parents)?;
        let order = joint_order(&nodes, root, &members)?;
        let mut joint_of_node = vec![None; nodes.len()];
        for (j, &n) in order.iter().enumerate() {
            joint_of_node[n] = Some(j);
        }
        let above = transform_above(&nodes, &parents, root)?;
        let mut rest = Vec::with_capacity(order.len());
        for &n in &order {
            let (t, r, s) = nodes[n].transform().decomposed();
            if s.iter().any(|s| (s - 1.0).abs() > 1e-3) {
                return Err(format!(
                    "joint `{}` has scale {s:?}; scaled joints are not supported",
                    node_name(&nodes[n])
                ));
            }
            rest.push((Quat::from_array(r).normalize(), Vec3::from_array(t)));
        }
        let skeleton = skeleton(&nodes, &order, &joint_of_node, &parents, &rest, above);
        Ok(Rig {
            skeleton,
            joint_of_node,
            rest,
            above,
        })
    }

    /// One animation's channels sampled into a clip.
    fn clip<'a>(
        &self,
        channels: impl Iterator<Item = Channel<'a>>,
        buffers: &[Vec<u8>],
    ) -> Result<Clip, String> {
        let n = self.skeleton.len();
        let mut rotations: Vec<Option<Track>> = vec![None; n];
        let mut translations: Vec<Option<Track>> = vec![None; n];
        for channel in channels {
            let Some(j) = self
                .joint_of_node
                .get(channel.target().node().index())
                .copied()
                .flatten()
            else {
                continue;
            };
            match channel.target().property() {
                Property::Rotation => rotations[j] = Some(track(&channel, buffers, true)?),
                Property::Translation => translations[j] = Some(track(&channel, buffers, false)?),
                _ => {}
            }
        }
        let tracks: Vec<&Track> = rotations.iter().chain(&translations).flatten().collect();
        if tracks.is_empty() {
            return Err("it animates none of the skeleton's joints".into());
        }
        let start = tracks
            .iter()
            .map(|t| t.times[0])
            .fold(f64::INFINITY, f64::min);
        let end = tracks
            .iter()
            .map(|t| t.times[t.times.len() - 1])
            .fold(f64::NEG_INFINITY, f64::max);
        let dt = frame_time(&tracks);
        let frames = ((end - start) / dt).round() + 1.0;
        if !(frames.is_finite() && frames <= MAX_FRAMES as f64) {
            return Err(format!("{frames} frames at {dt} s is too many"));
        }
        let moving: Vec<bool> = (0..n)
            .map(|j| {
                j > 0
                    && translations[j]
                        .as_ref()
                        .is_some_and(|t| moves(t, self.rest[j].1))
            })
            .collect();
        let frames = frames as usize;
        let mut out = Sampled::new(frames, n, moving.contains(&true));
        for f in 0..frames {
            let t = start + f as f64 * dt;
            self.sample_frame(t, &rotations, &translations, &moving, &mut out);
        }
        let mut skeleton = self.skeleton.clone();
        for (j, layout) in skeleton.channels.iter_mut().enumerate() {
            *layout = ChannelLayout::standard(j == 0 || moving[j], RotationOrder::ZXY);
        }
        Clip::new(
            Arc::new(skeleton),
            dt,
            out.roots,
            out.rotations,
            out.translations,
        )
        .map_err(|e| e.to_string())
    }

    /// Appends one frame, at time `t`, to `out`.
    fn sample_frame(
        &self,
        t: f64,
        rotations: &[Option<Track>],
        translations: &[Option<Track>],
        moving: &[bool],
        out: &mut Sampled,
    ) {
        let (scale, above_rotation, above_translation) = self.above;
        for (j, (rest_rotation, rest_translation)) in self.rest.iter().enumerate() {
            let q = rotations[j]
                .as_ref()
                .map_or(*rest_rotation, |k| as_quat(k.sample(t)));
            let p = translations[j]
                .as_ref()
                .map_or(*rest_translation, |k| as_vec3(k.sample(t)));
            if j == 0 {
                out.rotations.push(above_rotation * q);
                let root = above_translation.as_dvec3()
                    + (above_rotation * p).as_dvec3() * f64::from(scale);
                out.roots.push(root);
            } else {
                out.rotations.push(q);
            }
            if let Some(all) = &mut out.translations {
                let local = if moving[j] {
                    p * scale
                } else {
                    self.skeleton.offsets[j]
                };
                all.push(if j == 0 { Vec3::ZERO } else { local });
            }
        }
    }
}

/// A clip's arrays as they are filled.
struct Sampled {
    roots: Vec<DVec3>,
    rotations: Vec<Quat>,
    translations: Option<Vec<Vec3>>,
}

impl Sampled {
    fn new(frames: usize, joints: usize, translated: bool) -> Sampled {
        Sampled {
            roots: Vec::with_capacity(frames),
            rotations: Vec::with_capacity(frames * joints),
            translations: translated.then(|| Vec::with_capacity(frames * joints)),
        }
    }
}

/// Whether a translation track leaves its rest value by more than 1e-5 of
/// its length (or of a millimetre): exporters such as Blender's write a
/// translation for every bone, equal to the rest within float rounding.
fn moves(track: &Track, rest: Vec3) -> bool {
    let tolerance = 1e-5 * rest.length().max(1e-3);
    track
        .values
        .iter()
        .any(|v| as_vec3(*v).distance(rest) > tolerance)
}

/// A channel's keys, checked.
fn track(channel: &Channel, buffers: &[Vec<u8>], rotation: bool) -> Result<Track, String> {
    let sampler = channel.sampler();
    let width = if rotation { 4 } else { 3 };
    let times = read_floats(&sampler.input(), buffers, 1)?;
    let values = read_floats(&sampler.output(), buffers, width)?;
    let values = values
        .chunks_exact(width)
        .map(|c| {
            if rotation {
                Vec4::from_slice(c)
            } else {
                Vec3::from_slice(c).extend(0.0)
            }
        })
        .collect();
    let interpolation = match sampler.interpolation() {
        ::gltf::animation::Interpolation::Linear => Interpolation::Linear,
        ::gltf::animation::Interpolation::Step => Interpolation::Step,
        ::gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
    };
    let track = Track {
        times: times.into_iter().map(f64::from).collect(),
        values,
        interpolation,
        rotation,
    };
    track.check()?;
    Ok(track)
}

/// Each node's parent; an error if a node has two parents.
fn parent_table(nodes: &[Node]) -> Result<Vec<Option<usize>>, String> {
    let mut parents = vec![None; nodes.len()];
    for node in nodes {
        for child in node.children() {
            if parents[child.index()].replace(node.index()).is_some() {
                return Err(format!("node {} has two parents", child.index()));
            }
        }
    }
    Ok(parents)
}

/// The root joint and which nodes are joints: the first skin's joints, or,
/// without a skin, the scene's node tree (the root node with the most
/// animated nodes under it) less meshes and cameras.
fn joint_set(
    doc: &Document,
    nodes: &[Node],
    parents: &[Option<usize>],
) -> Result<(usize, Vec<bool>), String> {
    let mut members = vec![false; nodes.len()];
    if let Some(skin) = doc.skins().next() {
        for joint in skin.joints() {
            members[joint.index()] = true;
        }
        let roots: Vec<usize> = (0..nodes.len())
            .filter(|&n| members[n] && !parents[n].is_some_and(|p| members[p]))
            .collect();
        return match roots[..] {
            [root] => Ok((root, members)),
            [] => Err("the skin has no joints".into()),
            _ => Err(format!(
                "the skin's joints form {} trees ({}); one skeleton was expected",
                roots.len(),
                roots
                    .iter()
                    .map(|&n| node_name(&nodes[n]))
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
        };
    }
    let root = tree_root(doc, nodes, parents).ok_or("the file has no nodes")?;
    mark_tree(&nodes[root], &mut members, nodes.len());
    Ok((root, members))
}

/// The top node whose tree holds the most animated nodes (the first top
/// node when nothing is animated).
fn tree_root(doc: &Document, nodes: &[Node], parents: &[Option<usize>]) -> Option<usize> {
    let mut counts = vec![0usize; nodes.len()];
    for channel in doc
        .animations()
        .flat_map(|a| a.channels().collect::<Vec<_>>())
    {
        let mut n = channel.target().node().index();
        for _ in 0..nodes.len() {
            match parents[n] {
                Some(p) => n = p,
                None => break,
            }
        }
        counts[n] += 1;
    }
    (0..nodes.len())
        .filter(|&n| parents[n].is_none())
        .max_by_key(|&n| (counts[n], std::cmp::Reverse(n)))
}

/// Marks a node's tree as joints, skipping meshes and cameras (and what
/// hangs under them). `budget` bounds the depth against cycles.
fn mark_tree(node: &Node, members: &mut [bool], budget: usize) {
    if budget == 0 || node.mesh().is_some() || node.camera().is_some() || members[node.index()] {
        return;
    }
    members[node.index()] = true;
    for child in node.children() {
        mark_tree(&child, members, budget - 1);
    }
}

/// The joints in parent-first (depth-first) order from the root; an error
/// if some joint is not under the root through joints only.
fn joint_order(nodes: &[Node], root: usize, members: &[bool]) -> Result<Vec<usize>, String> {
    let mut order = Vec::new();
    let mut seen = vec![false; nodes.len()];
    let mut stack = vec![root];
    while let Some(n) = stack.pop() {
        if std::mem::replace(&mut seen[n], true) {
            return Err(format!("node {n} is reached twice (a cycle)"));
        }
        order.push(n);
        let children: Vec<usize> = nodes[n]
            .children()
            .map(|c| c.index())
            .filter(|&c| members[c])
            .collect();
        stack.extend(children.into_iter().rev());
    }
    if let Some(stray) = (0..nodes.len()).find(|&n| members[n] && !seen[n]) {
        return Err(format!(
            "joint `{}` is not under the root joint `{}` through joints",
            node_name(&nodes[stray]),
            node_name(&nodes[root])
        ));
    }
    Ok(order)
}

/// The world transform of the root joint's parent, as uniform scale,
/// rotation and translation.
fn transform_above(
    nodes: &[Node],
    parents: &[Option<usize>],
    root: usize,
) -> Result<(f32, Quat, Vec3), String> {
    let mut m = Mat4::IDENTITY;
    let mut n = root;
    for _ in 0..nodes.len() {
        let Some(p) = parents[n] else { break };
        m = Mat4::from_cols_array_2d(&nodes[p].transform().matrix()) * m;
        n = p;
    }
    let (s, r, t) = m.to_scale_rotation_translation();
    let uniform = (s.x - s.y).abs().max((s.x - s.z).abs()) <= 1e-4 * s.x.abs();
    if !(uniform && s.x > 0.0 && s.is_finite()) {
        return Err(format!(
            "the nodes above the root joint scale by {s}; only a uniform positive scale is supported"
        ));
    }
    Ok((s.x, r.normalize(), t))
}

/// The skeleton: unique names, parents, offsets (scaled by the transform
/// above the root; the root's is its world rest position) and end sites.
fn skeleton(
    nodes: &[Node],
    order: &[usize],
    joint_of_node: &[Option<usize>],
    parents: &[Option<usize>],
    rest: &[(Quat, Vec3)],
    above: (f32, Quat, Vec3),
) -> Skeleton {
    let (scale, rotation, translation) = above;
    let mut names: Vec<String> = Vec::with_capacity(order.len());
    for &n in order {
        let mut name = node_name(&nodes[n]);
        if names.contains(&name) {
            name = format!("{name}_{n}");
        }
        names.push(name);
    }
    let offsets = rest
        .iter()
        .enumerate()
        .map(|(j, (_, t))| {
            if j == 0 {
                translation + rotation * *t * scale
            } else {
                *t * scale
            }
        })
        .collect();
    let joint_parents = order
        .iter()
        .map(|&n| parents[n].and_then(|p| joint_of_node[p]))
        .collect();
    let end_sites = order
        .iter()
        .enumerate()
        .flat_map(|(j, &n)| {
            nodes[n]
                .children()
                .filter(|c| joint_of_node[c.index()].is_none() && is_bare_leaf(c))
                .map(move |c| EndSite {
                    parent: j,
                    offset: Vec3::from_array(c.transform().decomposed().0) * scale,
                })
        })
        .collect();
    Skeleton {
        names,
        parents: joint_parents,
        offsets,
        end_sites,
        channels: vec![ChannelLayout::default(); order.len()],
    }
}

/// A node with no children, mesh or camera: an end site when under a joint.
fn is_bare_leaf(node: &Node) -> bool {
    node.children().next().is_none() && node.mesh().is_none() && node.camera().is_none()
}

/// A node's name, trimmed; `nodeN` when it has none.
fn node_name(node: &Node) -> String {
    match node.name().map(str::trim) {
        Some(name) if !name.is_empty() => name.to_string(),
        _ => format!("node{}", node.index()),
    }
}
