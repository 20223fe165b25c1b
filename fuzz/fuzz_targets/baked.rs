//! The baked-definition reader on arbitrary bytes. Half the inputs are read
//! as they are (the header's magic, version, length and checksum must
//! refuse them); the other half get a valid header put in front, so that
//! the payload decoder and the structure checks see every payload the
//! fuzzer makes. A bake that reads runs a controller for a few hundred ticks
//! with finite output and unit quaternions, and a bake of it reads and bakes
//! to itself.
#![no_main]

use clipgraph::machine::{Definition, FORMAT_VERSION};
use clipgraph_fuzz::run_scripted;
use libfuzzer_sys::fuzz_target;

/// Ticks run on a bake that reads.
const TICKS: usize = 200;

/// The 8 magic bytes a bake starts with.
const MAGIC: [u8; 8] = [0x89, b'C', b'G', b'B', b'\r', b'\n', 0x1a, b'\n'];

/// `payload` behind a header that passes: magic, version, length, CRC-32.
fn with_header(payload: &[u8]) -> Vec<u8> {
    let mut bytes = MAGIC.to_vec();
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
    bytes.extend_from_slice(payload);
    bytes
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let bytes = if mode % 2 == 0 {
        rest.to_vec()
    } else if rest.starts_with(&MAGIC) && rest.len() >= 24 {
        // A whole bake (the seeds): keep its payload, fix its header.
        with_header(&rest[24..])
    } else {
        with_header(rest)
    };
    let def = match Definition::from_baked_bytes(&bytes) {
        Ok(def) => def,
        Err(e) => {
            assert!(!e.to_string().is_empty(), "an empty message");
            return;
        }
    };
    // The payload may spell a value another way (postcard varints, say),
    // so a bake read back need not be these bytes; but baked again it reads,
    // and bakes to itself.
    let once = def.to_baked_bytes();
    let again = Definition::from_baked_bytes(&once).expect("a re-baked definition reads");
    assert_eq!(
        again.to_baked_bytes(),
        once,
        "a re-baked definition changed"
    );
    run_scripted(def, TICKS);
});
