//! The glTF writer: a skeleton as nodes with a skin, and one animation per
//! clip, in one binary buffer. Built by hand with `serde_json`.

use super::GltfError;
use crate::clip::Clip;
use crate::skeleton::Skeleton;
use base64::Engine as _;
use glam::{Quat, Vec3};
use serde_json::{Value, json};
use std::path::Path;

/// How to write clips as glTF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WriteOptions {
    /// Metres per clip unit: every length is multiplied by it (0.01 for a
    /// clip in centimetres). glTF is in metres.
    pub scale: f64,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions { scale: 1.0 }
    }
}

/// `glTF`, `JSON` and `BIN\0` as little-endian words.
const GLB_MAGIC: u32 = 0x4654_6C67;
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// Writes named clips of one skeleton to a `.glb` or `.gltf` file, by the
/// path's extension. The first clip's skeleton gives the rest pose.
pub fn write_file(
    path: impl AsRef<Path>,
    clips: &[(&str, &Clip)],
    options: &WriteOptions,
) -> Result<(), GltfError> {
    let path = path.as_ref();
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let bytes = if ext.eq_ignore_ascii_case("glb") {
        to_glb(clips, options)?
    } else if ext.eq_ignore_ascii_case("gltf") {
        to_gltf(clips, options)?.into_bytes()
    } else {
        return Err(GltfError::Write(format!(
            "{}: a glTF file must end in .glb or .gltf",
            path.display()
        )));
    };
    std::fs::write(path, bytes).map_err(|source| GltfError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// The clips as a binary glTF (`.glb`) file.
pub fn to_glb(clips: &[(&str, &Clip)], options: &WriteOptions) -> Result<Vec<u8>, GltfError> {
    let (mut doc, bin) = document(clips, options)?;
    doc["buffers"] = json!([{ "byteLength": bin.len() }]);
    let json = serde_json::to_vec(&doc).map_err(|e| GltfError::Write(e.to_string()))?;
    Ok(glb(json, bin))
}

/// The clips as a JSON glTF (`.gltf`) file, its buffer embedded as a base64
/// `data:` URI.
pub fn to_gltf(clips: &[(&str, &Clip)], options: &WriteOptions) -> Result<String, GltfError> {
    let (mut doc, bin) = document(clips, options)?;
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    doc["buffers"] = json!([{ "byteLength": bin.len(), "uri": uri }]);
    serde_json::to_string(&doc).map_err(|e| GltfError::Write(e.to_string()))
}

/// A GLB container: 12-byte header, JSON chunk padded with spaces and BIN
/// chunk padded with zeros, both to 4 bytes.
fn glb(mut json: Vec<u8>, mut bin: Vec<u8>) -> Vec<u8> {
    pad(&mut json, b' ');
    pad(&mut bin, 0);
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    for word in [GLB_MAGIC, 2, total as u32, json.len() as u32, CHUNK_JSON] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&json);
    for word in [bin.len() as u32, CHUNK_BIN] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&bin);
    out
}

fn pad(bytes: &mut Vec<u8>, with: u8) {
    while !bytes.len().is_multiple_of(4) {
        bytes.push(with);
    }
}

/// The binary buffer with its views and accessors, built up as data is
/// added. Every value is an f32, so every view starts 4-byte aligned.
#[derive(Default)]
struct Buffer {
    data: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Buffer {
    /// Appends `values` as one accessor of `kind` (`SCALAR`, `VEC3`, ...)
    /// with `width` floats per element; returns the accessor's index.
    fn push(&mut self, values: &[f32], kind: &str, width: usize, extra: Value) -> usize {
        let offset = self.data.len();
        for v in values {
            self.data.extend_from_slice(&v.to_le_bytes());
        }
        self.views.push(json!({
            "buffer": 0,
            "byteOffset": offset,
            "byteLength": values.len() * 4,
        }));
        let mut accessor = json!({
            "bufferView": self.views.len() - 1,
            "componentType": 5126,
            "count": values.len() / width,
            "type": kind,
        });
        if let (Value::Object(a), Value::Object(e)) = (&mut accessor, extra) {
            a.extend(e);
        }
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }
}

/// The glTF JSON (without `buffers`) and the binary buffer.
fn document(
    clips: &[(&str, &Clip)],
    options: &WriteOptions,
) -> Result<(Value, Vec<u8>), GltfError> {
    let first = clips
        .first()
        .ok_or_else(|| GltfError::Write("no clip to write".into()))?
        .1;
    check_clips(clips)?;
    let skeleton = first.skeleton();
    let scale = options.scale as f32;
    let mut buffer = Buffer::default();
    let ibm = buffer.push(
        &inverse_bind_matrices(skeleton, scale),
        "MAT4",
        16,
        json!({}),
    );
    let animations: Vec<Value> = clips
        .iter()
        .map(|(name, clip)| animation(name, clip, scale, &mut buffer))
        .collect();
    let doc = json!({
        "asset": { "version": "2.0", "generator": "clipgraph" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": nodes(skeleton, scale),
        "skins": [{ "inverseBindMatrices": ibm, "joints": (0..skeleton.len()).collect::<Vec<_>>(), "skeleton": 0 }],
        "animations": animations,
        "bufferViews": buffer.views,
        "accessors": buffer.accessors,
    });
    Ok((doc, buffer.data))
}

/// Every clip has frames and the first clip's joint tree.
fn check_clips(clips: &[(&str, &Clip)]) -> Result<(), GltfError> {
    let skeleton = clips[0].1.skeleton();
    for (name, clip) in clips {
        if clip.frame_count() == 0 {
            return Err(GltfError::Write(format!("clip `{name}` has no frames")));
        }
        let other = clip.skeleton();
        if other.names != skeleton.names || other.parents != skeleton.parents {
            return Err(GltfError::Write(format!(
                "clip `{name}` has another skeleton than `{}`; one file holds one skeleton",
                clips[0].0
            )));
        }
    }
    Ok(())
}

/// One node per joint (index = joint index), then one per end site.
fn nodes(skeleton: &Skeleton, scale: f32) -> Vec<Value> {
    let n = skeleton.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for j in 1..n {
        if let Some(p) = skeleton.parents[j] {
            children[p].push(j);
        }
    }
    for (k, site) in skeleton.end_sites.iter().enumerate() {
        children[site.parent].push(n + k);
    }
    let mut nodes: Vec<Value> = (0..n)
        .map(|j| {
            node(
                &skeleton.names[j],
                skeleton.offsets[j] * scale,
                &children[j],
            )
        })
        .collect();
    for site in &skeleton.end_sites {
        let name = format!("{}_end", skeleton.names[site.parent]);
        nodes.push(node(&name, site.offset * scale, &[]));
    }
    nodes
}

fn node(name: &str, translation: Vec3, children: &[usize]) -> Value {
    let mut node = json!({ "name": name, "translation": translation.to_array() });
    if !children.is_empty() {
        node["children"] = json!(children);
    }
    node
}

/// Each joint's inverse rest world transform, column-major. Rest rotations
/// are identity, so it is a translation by minus the rest position.
fn inverse_bind_matrices(skeleton: &Skeleton, scale: f32) -> Vec<f32> {
    let mut world = vec![Vec3::ZERO; skeleton.len()];
    let mut out = Vec::with_capacity(16 * skeleton.len());
    for j in 0..skeleton.len() {
        let parent = skeleton.parents[j].map_or(Vec3::ZERO, |p| world[p]);
        world[j] = parent + skeleton.offsets[j] * scale;
        let m = glam::Mat4::from_translation(-world[j]);
        out.extend_from_slice(&m.to_cols_array());
    }
    out
}

/// One clip's animation: a shared time accessor, a rotation sampler per
/// joint and a translation sampler for the root and every joint with
/// position channels.
fn animation(name: &str, clip: &Clip, scale: f32, buffer: &mut Buffer) -> Value {
    let times: Vec<f32> = (0..clip.frame_count())
        .map(|f| (f as f64 * clip.frame_time()) as f32)
        .collect();
    let last = times.last().copied().unwrap_or(0.0);
    let input = buffer.push(&times, "SCALAR", 1, json!({ "min": [0.0], "max": [last] }));
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    let mut add = |node: usize, path: &str, values: Vec<f32>, kind: &str, width: usize| {
        let output = buffer.push(&values, kind, width, json!({}));
        samplers.push(json!({ "input": input, "output": output, "interpolation": "LINEAR" }));
        channels.push(
            json!({ "sampler": samplers.len() - 1, "target": { "node": node, "path": path } }),
        );
    };
    add(0, "translation", root_translations(clip, scale), "VEC3", 3);
    for j in 0..clip.joint_count() {
        add(j, "rotation", rotations(clip, j), "VEC4", 4);
        if j > 0 && animates_translation(clip, j) {
            add(j, "translation", translations(clip, j, scale), "VEC3", 3);
        }
    }
    json!({ "name": name, "samplers": samplers, "channels": channels })
}

fn animates_translation(clip: &Clip, joint: usize) -> bool {
    clip.translations(0).is_some() && clip.skeleton().channels[joint].has_position()
}

fn root_translations(clip: &Clip, scale: f32) -> Vec<f32> {
    clip.root_positions()
        .iter()
        .flat_map(|p| (p.as_vec3() * scale).to_array())
        .collect()
}

fn translations(clip: &Clip, joint: usize, scale: f32) -> Vec<f32> {
    (0..clip.frame_count())
        .flat_map(|f| (clip.local_translation(f, joint) * scale).to_array())
        .collect()
}

/// A joint's rotations as `[x, y, z, w]`, each on the same side of the 4D
/// sphere as the frame before, so that interpolation takes the short way.
fn rotations(clip: &Clip, joint: usize) -> Vec<f32> {
    let mut previous = Quat::IDENTITY;
    let mut out = Vec::with_capacity(4 * clip.frame_count());
    for f in 0..clip.frame_count() {
        let mut q = clip.rotations(f)[joint];
        if q.dot(previous) < 0.0 {
            q = -q;
        }
        previous = q;
        out.extend_from_slice(&q.to_array());
    }
    out
}
