//! Reading accessor data with every offset and length checked, so that a
//! hostile file gives an error rather than a panic.

use ::gltf::accessor::{Accessor, DataType, Dimensions};

/// The most floats one accessor may hold (1 GiB of them).
const MAX_FLOATS: usize = 1 << 28;

/// The floats of an accessor, `width` per element: f32 components, or
/// normalized integers (as rotations may be stored) mapped to [−1, 1] or
/// [0, 1] as the glTF specification says.
pub fn read_floats(
    accessor: &Accessor,
    buffers: &[Vec<u8>],
    width: usize,
) -> Result<Vec<f32>, String> {
    let index = accessor.index();
    if accessor.sparse().is_some() {
        return Err(format!(
            "accessor {index} is sparse, which is not supported"
        ));
    }
    if multiplicity(accessor.dimensions()) != width {
        return Err(format!(
            "accessor {index} has {:?} elements where {width} components were expected",
            accessor.dimensions()
        ));
    }
    let count = accessor.count();
    if count.checked_mul(width).is_none_or(|n| n > MAX_FLOATS) {
        return Err(format!("accessor {index} has too many elements ({count})"));
    }
    let Some(view) = accessor.view() else {
        return Ok(vec![0.0; count * width]);
    };
    let component = component_size(accessor)?;
    let element = component * width;
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        return Err(format!(
            "accessor {index}: stride {stride} is smaller than an element"
        ));
    }
    let buffer = buffers
        .get(view.buffer().index())
        .ok_or_else(|| format!("accessor {index}: no buffer {}", view.buffer().index()))?;
    let view_end = view.offset().checked_add(view.length());
    let view_bytes = view_end
        .and_then(|end| buffer.get(view.offset()..end))
        .ok_or_else(|| format!("buffer view {} runs past its buffer", view.index()))?;
    let needed = match count {
        0 => Some(0),
        _ => (count - 1)
            .checked_mul(stride)
            .and_then(|b| b.checked_add(element))
            .and_then(|b| b.checked_add(accessor.offset())),
    };
    let bytes = needed
        .and_then(|end| view_bytes.get(accessor.offset()..end))
        .ok_or_else(|| format!("accessor {index} runs past its buffer view"))?;
    let mut out = Vec::with_capacity(count * width);
    for e in 0..count {
        let start = e * stride;
        for c in 0..width {
            let at = start + c * component;
            out.push(decode(accessor, &bytes[at..at + component]));
        }
    }
    Ok(out)
}

fn multiplicity(d: Dimensions) -> usize {
    match d {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 => 4,
        Dimensions::Mat2 => 4,
        Dimensions::Mat3 => 9,
        Dimensions::Mat4 => 16,
    }
}

/// The bytes per component of an accessor this reader can decode.
fn component_size(accessor: &Accessor) -> Result<usize, String> {
    let normalized = accessor.normalized();
    match accessor.data_type() {
        DataType::F32 => Ok(4),
        DataType::I8 | DataType::U8 if normalized => Ok(1),
        DataType::I16 | DataType::U16 if normalized => Ok(2),
        other => Err(format!(
            "accessor {} has components of type {other:?}{}, where floats were expected",
            accessor.index(),
            if normalized { "" } else { " (not normalized)" }
        )),
    }
}

/// One component as an f32; `bytes` holds exactly one component.
fn decode(accessor: &Accessor, bytes: &[u8]) -> f32 {
    match accessor.data_type() {
        DataType::I8 => (f32::from(bytes[0] as i8) / 127.0).max(-1.0),
        DataType::U8 => f32::from(bytes[0]) / 255.0,
        DataType::I16 => (f32::from(i16::from_le_bytes([bytes[0], bytes[1]])) / 32767.0).max(-1.0),
        DataType::U16 => f32::from(u16::from_le_bytes([bytes[0], bytes[1]])) / 65535.0,
        _ => f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
    }
}
