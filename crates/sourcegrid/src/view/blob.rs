//! Numeric arrays as text a page can hold: little-endian bytes, compressed by zlib (deflate),
//! in base64. The page inflates them with the browser's own `DecompressionStream("deflate")`,
//! so it needs no decoder of its own.

use std::io::Write;

use base64::Engine;
use serde::Serialize;

/// An encoded array: its element type (`f32`, `u32`, `u16`), its length and its data.
#[derive(Clone, Debug, Serialize)]
pub struct Blob {
    /// The typed array the page reads it as.
    pub kind: &'static str,
    /// Elements.
    pub len: usize,
    /// zlib, then base64.
    pub data: String,
}

fn encode(kind: &'static str, len: usize, bytes: &[u8]) -> Blob {
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::new(6));
    z.write_all(bytes).expect("writing to memory");
    let packed = z.finish().expect("writing to memory");
    Blob { kind, len, data: base64::engine::general_purpose::STANDARD.encode(packed) }
}

/// Single-precision numbers.
pub fn f32s(values: &[f32]) -> Blob {
    encode("f32", values.len(), &values.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())
}

/// Unsigned 32-bit integers.
pub fn u32s(values: &[u32]) -> Blob {
    encode("u32", values.len(), &values.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())
}

/// Unsigned 16-bit integers.
pub fn u16s(values: &[u16]) -> Blob {
    encode("u16", values.len(), &values.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())
}
