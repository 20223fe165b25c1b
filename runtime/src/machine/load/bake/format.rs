//! The payload of a baked definition: plain data, kept apart from the
//! runtime's types so that the format changes only when
//! [`super::FORMAT_VERSION`] does. Every number is stored with its exact
//! bits (little-endian IEEE 754), so a baked definition replays to the same
//! hash as the states file it came from.
//!
//! Large float arrays (clip frames, root frames, matrix costs) are stored as
//! one byte string each ([`Packed`]), which decodes at memory speed.

use crate::blend::InertializeConfig;
use crate::machine::bindings::{GamepadAxis, GamepadButton};
use crate::matching::MatchConfig;
use crate::motion_db::{DatabaseConfig, Halflives};
use crate::root_frame::RootFrame;
use glam::{DVec3, Quat, Vec3};
use serde::de::Visitor;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// The whole definition.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct Baked {
    pub tick_rate: f64,
    pub skeleton: SkeletonData,
    pub clips: Vec<ClipRecord>,
    pub states: Vec<StateRecord>,
    pub transitions: Vec<TransitionRecord>,
    pub parameters: Vec<ParameterRecord>,
    pub bindings: BindingsRecord,
    pub initial: usize,
    pub turn_rate: f32,
    pub matching: MatchConfig,
    pub matrices: Vec<MatrixRecord>,
    pub matrix_index: Vec<Option<usize>>,
    pub matrix_spreads: Vec<f32>,
    pub foot_locking: Option<FootLockingRecord>,
    pub overlays: Vec<OverlayRecord>,
}

/// An animation layer (`layers:`). Additive clips are not stored: decoding
/// makes them again from the clips and the reference, with the same bits.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct OverlayRecord {
    pub name: String,
    /// Name, clip, speed per state.
    pub states: Vec<(String, usize, f32)>,
    pub transitions: Vec<OverlayTransitionRecord>,
    pub initial: usize,
    /// `Some(parameter)` or the constant in `constant`.
    pub parameter: Option<usize>,
    pub constant: f32,
    pub smoothing: f32,
    pub mask: Vec<f32>,
    pub additive: bool,
    pub reference: Option<usize>,
}

/// A transition between a layer's states.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct OverlayTransitionRecord {
    pub from: Option<usize>,
    pub to: usize,
    pub condition: Vec<Node>,
    pub duration: f32,
}

/// The controller's skeleton. Channels are coded 0–2 for X, Y, Z position
/// and 3–5 for X, Y, Z rotation.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct SkeletonData {
    pub names: Vec<String>,
    pub parents: Vec<Option<usize>>,
    pub offsets: Packed<Vec3>,
    pub end_sites: Vec<(usize, [f32; 3])>,
    pub channels: Vec<Vec<u8>>,
}

/// A prepared clip: frames at the tick rate on the controller's skeleton.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct ClipRecord {
    pub name: String,
    pub file: String,
    pub looping: bool,
    pub frame_time: f64,
    pub root_positions: Packed<DVec3>,
    pub rotations: Packed<Quat>,
    pub translations: Option<Packed<Vec3>>,
    pub root_frames: Packed<RootFrame>,
    pub deltas: Packed<RootFrame>,
    pub mirror_of: Option<String>,
    pub markers: Vec<MarkerRecord>,
}

/// A clip's marker: its name and frame.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct MarkerRecord {
    pub name: String,
    pub frame: usize,
}

/// A state.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct StateRecord {
    pub name: String,
    pub clip: usize,
    pub speed: f32,
    pub root_motion: bool,
    pub steer: bool,
    pub blend: Option<BlendSpaceRecord>,
    /// A motion-matching state's database clips and settings (format
    /// version 3); the database itself is built again from the clips.
    pub matching: Option<MatchingRecord>,
}

/// A motion-matching state: the database's clips (definition clip
/// indices), each one's frames never searched (`start..end`), the
/// database's settings, and the state's.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct MatchingRecord {
    pub clips: Vec<usize>,
    pub unsearchable: Vec<Vec<(usize, usize)>>,
    pub config: DatabaseConfig,
    pub interval: u32,
    pub margin: f32,
    pub force_search: Option<Vec<Node>>,
    pub halflives: Halflives,
    pub max_speed: f32,
    pub blend: BlendRecord,
    /// Position halflife, speed ratio, facing halflife, turn rate, radius.
    pub steering: [f32; 5],
}

/// A blend space: its parameter, smoothing and clips with their markers.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct BlendSpaceRecord {
    pub parameter: usize,
    pub parameter_y: Option<usize>,
    pub smoothing: f32,
    pub members: Vec<MemberRecord>,
}

/// One clip of a blend space.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct MemberRecord {
    pub clip: usize,
    pub position: (f32, f32),
    pub markers: Vec<f64>,
}

/// A compiled transition; its condition in postfix order ([`Node`]).
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct TransitionRecord {
    pub index: usize,
    pub from: Option<usize>,
    pub to: usize,
    pub condition: Vec<Node>,
    pub priority: i32,
    pub blend: BlendRecord,
    pub max_wait_frames: usize,
    pub entry: (usize, usize),
    pub wait_penalty: f32,
}

/// One node of a condition written in postfix order: operands first, then
/// the operator that takes the last `n` of them. Flat, so that decoding an
/// untrusted file never recurses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(super) enum Node {
    Always,
    /// Parameter, operator (0 `>`, 1 `>=`, 2 `<`, 3 `<=`), value.
    Compare(usize, u8, f32),
    Held(usize),
    /// A trigger parameter is set (format version 2).
    Triggered(usize),
    StateTime(f64),
    ClipEnded,
    ClipRemaining(f64),
    And(usize),
    Or(usize),
    Not,
}

/// A blend.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub(super) enum BlendRecord {
    Cut,
    Crossfade(f32),
    Inertialize(InertializeConfig),
    Dead(f32, f32),
}

/// A parameter.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct ParameterRecord {
    pub name: String,
    pub source: SourceRecord,
}

/// Where a parameter comes from.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub(super) enum SourceRecord {
    StickMagnitude,
    StickAngle,
    Button(usize),
    /// Default, min, max (format version 2, as are `Bool` and `Trigger`).
    Float(f32, f32, f32),
    Bool(bool),
    Trigger,
}

/// The input bindings.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct BindingsRecord {
    pub dead_zone: f32,
    pub stick: Vec<StickRecord>,
    pub buttons: Vec<(String, Vec<ButtonRecord>)>,
    /// Name, parameter index, sources (format version 2).
    pub parameters: Vec<(String, usize, Vec<ButtonRecord>)>,
}

/// A stick source.
#[derive(Debug, Serialize, Deserialize)]
pub(super) enum StickRecord {
    /// Up, down, left, right.
    Keys([String; 4]),
    Gamepad(GamepadAxis, GamepadAxis),
}

/// A button source.
#[derive(Debug, Serialize, Deserialize)]
pub(super) enum ButtonRecord {
    Key(String),
    Gamepad(GamepadButton),
}

/// A similarity matrix over frames `rows` × `cols`.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct MatrixRecord {
    pub rows: (usize, usize),
    pub cols: (usize, usize),
    pub costs: Packed<f32>,
}

/// Foot locking with its contacts.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct FootLockingRecord {
    pub feet: Vec<FootRecord>,
    pub release_distance: f32,
    pub reach: f32,
    pub blend_out: f32,
    pub contacts: Vec<Vec<bool>>,
    pub floors: Vec<f32>,
    pub knee_rate: f32,
}

/// A locked foot.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct FootRecord {
    pub name: String,
    pub toe: usize,
    pub ankle: usize,
    pub knee: usize,
    pub hip: usize,
    pub chain: Vec<usize>,
}

/// A value stored as a fixed number of little-endian bytes.
pub(super) trait Pod: Sized {
    /// Its size in bytes.
    const SIZE: usize;
    /// Appends its bytes.
    fn put(&self, out: &mut Vec<u8>);
    /// Reads it from exactly [`Pod::SIZE`] bytes.
    fn get(bytes: &[u8]) -> Self;
}

/// The `i`-th little-endian f32 of a byte slice.
fn f32_at(bytes: &[u8], i: usize) -> f32 {
    let mut b = [0; 4];
    b.copy_from_slice(&bytes[4 * i..4 * i + 4]);
    f32::from_le_bytes(b)
}

/// The little-endian f64 at byte `at`.
fn f64_at(bytes: &[u8], at: usize) -> f64 {
    let mut b = [0; 8];
    b.copy_from_slice(&bytes[at..at + 8]);
    f64::from_le_bytes(b)
}

impl Pod for f32 {
    const SIZE: usize = 4;
    fn put(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
    fn get(bytes: &[u8]) -> Self {
        f32_at(bytes, 0)
    }
}

impl Pod for Vec3 {
    const SIZE: usize = 12;
    fn put(&self, out: &mut Vec<u8>) {
        self.to_array().iter().for_each(|v| v.put(out));
    }
    fn get(bytes: &[u8]) -> Self {
        Vec3::new(f32_at(bytes, 0), f32_at(bytes, 1), f32_at(bytes, 2))
    }
}

impl Pod for Quat {
    const SIZE: usize = 16;
    fn put(&self, out: &mut Vec<u8>) {
        self.to_array().iter().for_each(|v| v.put(out));
    }
    fn get(bytes: &[u8]) -> Self {
        let [x, y, z, w] = [0, 1, 2, 3].map(|i| f32_at(bytes, i));
        Quat::from_xyzw(x, y, z, w)
    }
}

impl Pod for DVec3 {
    const SIZE: usize = 24;
    fn put(&self, out: &mut Vec<u8>) {
        for v in self.to_array() {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    fn get(bytes: &[u8]) -> Self {
        DVec3::new(f64_at(bytes, 0), f64_at(bytes, 8), f64_at(bytes, 16))
    }
}

impl Pod for RootFrame {
    const SIZE: usize = 28;
    fn put(&self, out: &mut Vec<u8>) {
        self.origin.put(out);
        self.yaw.put(out);
    }
    fn get(bytes: &[u8]) -> Self {
        RootFrame {
            origin: DVec3::get(bytes),
            yaw: f32_at(&bytes[24..], 0),
        }
    }
}

/// A list of [`Pod`] values stored as one byte string.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Packed<T>(pub Vec<T>);

impl<T: Pod> Serialize for Packed<T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut bytes = Vec::with_capacity(self.0.len() * T::SIZE);
        self.0.iter().for_each(|v| v.put(&mut bytes));
        serializer.serialize_bytes(&bytes)
    }
}

impl<'de, T: Pod> Deserialize<'de> for Packed<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_bytes(PackedVisitor(std::marker::PhantomData))
    }
}

/// Reads a [`Packed`] list from its byte string.
struct PackedVisitor<T>(std::marker::PhantomData<T>);

impl<T: Pod> Visitor<'_> for PackedVisitor<T> {
    type Value = Packed<T>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a byte string of {}-byte values", T::SIZE)
    }

    fn visit_bytes<E: serde::de::Error>(self, bytes: &[u8]) -> Result<Self::Value, E> {
        if !bytes.len().is_multiple_of(T::SIZE) {
            return Err(E::custom(format!(
                "{} bytes is not a whole number of {}-byte values",
                bytes.len(),
                T::SIZE
            )));
        }
        Ok(Packed(bytes.chunks_exact(T::SIZE).map(T::get).collect()))
    }
}
