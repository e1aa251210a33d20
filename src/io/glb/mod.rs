//! glTF 2.0 binary (GLB): the container, the streaming mesh writer, the scene writer and the
//! reader.
//!
//! # Frame and units
//!
//! glTF is metres with +Y up; soller is millimetres with +Z up. A point `(x, y, z)` mm is
//! written as `(x, z, −y) / 1000` m, a proper rotation (−90° about x) followed by a scale,
//! so triangle winding — and therefore outward orientation — is preserved. [`read_glb`]
//! applies the inverse, `(X, Y, Z)` m → `1000·(X, −Z, Y)` mm.
//!
//! # Streaming layout
//!
//! The writer knows the exact vertex and triangle counts at [`MeshSink::begin`], hence the
//! whole file layout:
//!
//! ```text
//! 0            12-byte GLB header (magic, version 2, total length)
//! 12           JSON chunk header + JSON, padded with spaces to 4 bytes
//! P            BIN chunk header
//! P+8          positions: f32 VEC3 per vertex, in vertex-id order   (12·V bytes)
//! P+8+12·V     indices:   u32 ×3 per triangle, in triangle order    (12·T bytes)
//! ```
//!
//! Both regions are filled at once as the stream arrives, through two handles on the same
//! file, each with its own 1 MiB buffer. Every buffer flush seeks its handle to the region's
//! absolute offset first, so the two handles may share a file offset (`File::try_clone`) or
//! not (a reopened file, e.g. `AtomicFile::reopen`); one could even be `&File` and the other
//! `File`. Memory is two buffers whatever the mesh size. Both lengths are multiples of 4, so
//! the BIN chunk needs no padding. Output is deterministic (no timestamps, sorted JSON keys).
//!
//! The POSITION accessor's `min`/`max` must equal the data's exact min/max (the glTF
//! validator checks this). They are computed by applying the same f64→f32 conversion used
//! for every vertex to the header's bounding box (rounding is monotonic, so the converted
//! box is the box of the converted vertices), written as the exact decimal of the f32
//! values, and cross-checked against the vertices actually received at `finish`.
//!
//! # One container, two writers
//!
//! The GLB container (12-byte header, JSON chunk padded with spaces, BIN chunk) is written by
//! [`glb_preamble`] for both of soller's GLB files: [`GlbWriter`] streams one mesh
//! (`collimator.glb`) into two regions at once, [`scene::write_scene_glb`] writes a scene of
//! several meshes front to back (the LC camera stack, `assembly.glb`). Both convert points
//! with [`to_gltf`] and take accessor bounds from [`gltf_bounds`].
//!
//! # Reading
//!
//! [`read::read_glb`] reads GLB files from any tool with the `gltf` crate.

pub mod read;
pub mod scene;

pub use read::{read_glb, read_glb_bytes};

use std::fs::File;
use std::io::{Seek, SeekFrom, Write};

use serde_json::json;

use crate::mesh::{MeshError, MeshHeader, MeshSink, Point3};

/// The GLB magic, `glTF` read as a little-endian u32.
pub const GLB_MAGIC: u32 = 0x4654_6C67;
/// The GLB container version soller writes and reads.
pub const GLB_VERSION: u32 = 2;
/// Chunk type of the JSON chunk, `JSON`.
pub const CHUNK_JSON: u32 = 0x4E4F_534A;
/// Chunk type of the binary chunk, `BIN\0`.
pub const CHUNK_BIN: u32 = 0x004E_4942;
const BUF_BYTES: usize = 1 << 20;

/// The text in `asset.extras.units`.
pub const UNITS_NOTE: &str = "metres, +Y up (converted from millimetres, Z up)";

/// Name of the material the writer emits.
pub const MATERIAL_NAME: &str = "soller grey";

/// The one f64 mm z-up → f32 m y-up conversion used for vertices *and* for min/max.
#[inline]
pub fn to_gltf(p: Point3) -> [f32; 3] {
    [
        (p[0] / 1000.0) as f32,
        (p[2] / 1000.0) as f32,
        (-p[1] / 1000.0) as f32,
    ]
}

/// The inverse mapping: glTF metres y-up → millimetres z-up.
#[inline]
pub fn from_gltf(q: [f64; 3]) -> Point3 {
    [q[0] * 1000.0, -q[2] * 1000.0, q[1] * 1000.0]
}

/// The exact glTF-space bounds (min, max) of the vertices a header's box holds, through the
/// same conversion as [`to_gltf`]: rounding is monotonic, so the converted box is the box of
/// the converted vertices; the −y of the conversion takes the minimum from the largest y.
pub fn gltf_bounds(h: &MeshHeader) -> ([f32; 3], [f32; 3]) {
    let lo = to_gltf([h.bbox.min[0], h.bbox.max[1], h.bbox.min[2]]);
    let hi = to_gltf([h.bbox.max[0], h.bbox.min[1], h.bbox.max[2]]);
    (lo, hi)
}

/// Everything of a GLB before the BIN chunk's data: the 12-byte header, the JSON chunk
/// (`json` padded with spaces to 4 bytes) and the BIN chunk header for `bin` bytes of data
/// (a multiple of 4, which both writers' data always is).
///
/// Refuses, before anything is written, a BIN chunk or a total length beyond the u32 the
/// container stores them in.
pub fn glb_preamble(mut json: Vec<u8>, bin: u64) -> Result<Vec<u8>, MeshError> {
    let limit = u64::from(u32::MAX);
    if bin > limit {
        return Err(MeshError::FormatLimit {
            format: "GLB",
            what: "BIN chunk bytes (u32)",
            value: bin,
            limit,
        });
    }
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() as u64 + 8 + bin;
    let (Ok(total32), Ok(json32), Ok(bin32)) = (
        u32::try_from(total),
        u32::try_from(json.len()),
        u32::try_from(bin),
    ) else {
        return Err(MeshError::FormatLimit {
            format: "GLB",
            what: "file length (u32)",
            value: total,
            limit,
        });
    };
    let mut pre = Vec::with_capacity(28 + json.len());
    pre.extend_from_slice(&GLB_MAGIC.to_le_bytes());
    pre.extend_from_slice(&GLB_VERSION.to_le_bytes());
    pre.extend_from_slice(&total32.to_le_bytes());
    pre.extend_from_slice(&json32.to_le_bytes());
    pre.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    pre.extend_from_slice(&json);
    pre.extend_from_slice(&bin32.to_le_bytes());
    pre.extend_from_slice(&CHUNK_BIN.to_le_bytes());
    Ok(pre)
}

/// One output region: a handle, its buffer and the absolute offset of the next byte.
struct Region<W> {
    out: W,
    buf: Vec<u8>,
    offset: u64,
}

impl<W: Write + Seek> Region<W> {
    fn new(out: W) -> Self {
        Region {
            out,
            buf: Vec::new(),
            offset: 0,
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        if !self.buf.is_empty() {
            self.out.seek(SeekFrom::Start(self.offset))?;
            self.out.write_all(&self.buf)?;
            self.offset += self.buf.len() as u64;
            self.buf.clear();
        }
        Ok(())
    }

    #[inline]
    fn push(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.buf.extend_from_slice(bytes);
        if self.buf.len() >= BUF_BYTES {
            self.flush()?;
        }
        Ok(())
    }
}

struct Layout {
    vertices: u32,
    triangles: u64,
    total: u64,
    min: [f32; 3],
    max: [f32; 3],
}

/// Streaming glTF 2.0 binary writer. See the module docs for the layout.
///
/// `A` writes the header, JSON and positions, `B` the indices; both must be handles on the
/// same, initially empty, file (the GLB occupies bytes `0..len`). Typical use:
///
/// ```no_run
/// # fn f() -> Result<(), Box<dyn std::error::Error>> {
/// use soller::io::glb::GlbWriter;
/// let file = std::fs::File::create("plate.glb")?;
/// let second = file.try_clone()?;
/// let mut glb = GlbWriter::new(file, second, "collimator").with_path("plate.glb");
/// // ... drive `glb` as a MeshSink ...
/// # Ok(()) }
/// ```
///
/// or with an `AtomicFile` `af`: `GlbWriter::new(af.file(), af.reopen()?, "collimator")`.
pub struct GlbWriter<A: Write + Seek = File, B: Write + Seek = File> {
    head: Region<A>,
    idx: Region<B>,
    name: String,
    path: String,
    layout: Option<Layout>,
    next_vertex: u64,
    triangles: u64,
    seen_min: [f32; 3],
    seen_max: [f32; 3],
}

impl<A: Write + Seek, B: Write + Seek> GlbWriter<A, B> {
    /// The file's size in bytes once [`MeshSink::begin`] has laid it out (the size is fixed by
    /// the header: the preamble plus 12 bytes per vertex and per triangle).
    pub fn planned_size(&self) -> Option<u64> {
        self.layout.as_ref().map(|l| l.total)
    }

    /// A writer whose node and mesh are called `name`; `positions` receives the header, JSON
    /// and vertex data, `indices` the index data (two handles on the same empty file).
    pub fn new(positions: A, indices: B, name: impl Into<String>) -> Self {
        GlbWriter {
            head: Region::new(positions),
            idx: Region::new(indices),
            name: name.into(),
            path: "<glb output>".into(),
            layout: None,
            next_vertex: 0,
            triangles: 0,
            seen_min: [f32::INFINITY; 3],
            seen_max: [f32::NEG_INFINITY; 3],
        }
    }

    /// Names the file in I/O error messages.
    pub fn with_path(mut self, path: impl Into<String>) -> Self {
        self.path = path.into();
        self
    }

    /// Gives back the two handles (call after `finish`).
    pub fn into_inner(self) -> (A, B) {
        (self.head.out, self.idx.out)
    }

    /// Total file length in bytes, known once `begin` succeeded.
    pub fn file_len(&self) -> Option<u64> {
        self.layout.as_ref().map(|l| l.total)
    }

    fn io(&self, source: std::io::Error) -> MeshError {
        MeshError::Io {
            path: self.path.clone(),
            source,
        }
    }

    fn json(&self, h: &MeshHeader, min: [f32; 3], max: [f32; 3]) -> serde_json::Value {
        let pos_bytes = 12 * h.vertices;
        let idx_bytes = 12 * h.triangles;
        // Exact decimal of each f32, so that a reader parsing f64 gets the f32 value.
        let exact = |v: [f32; 3]| v.map(f64::from).to_vec();
        json!({
            "asset": {
                "version": "2.0",
                "generator": format!("soller {}", env!("CARGO_PKG_VERSION")),
                "extras": { "units": UNITS_NOTE },
            },
            "scene": 0,
            "scenes": [{ "name": self.name, "nodes": [0] }],
            "nodes": [{ "name": self.name, "mesh": 0 }],
            "meshes": [{
                "name": self.name,
                "primitives": [{
                    "attributes": { "POSITION": 0 },
                    "indices": 1,
                    "material": 0,
                    "mode": 4,
                }],
            }],
            "materials": [{
                "name": MATERIAL_NAME,
                "pbrMetallicRoughness": {
                    "baseColorFactor": [0.6, 0.6, 0.6, 1.0],
                    "metallicFactor": 0.0,
                    "roughnessFactor": 0.8,
                },
                "doubleSided": false,
            }],
            "buffers": [{ "byteLength": pos_bytes + idx_bytes }],
            "bufferViews": [
                { "buffer": 0, "byteOffset": 0, "byteLength": pos_bytes, "target": 34962 },
                { "buffer": 0, "byteOffset": pos_bytes, "byteLength": idx_bytes, "target": 34963 },
            ],
            "accessors": [
                {
                    "bufferView": 0, "componentType": 5126, "count": h.vertices, "type": "VEC3",
                    "min": exact(min), "max": exact(max),
                },
                { "bufferView": 1, "componentType": 5125, "count": 3 * h.triangles, "type": "SCALAR" },
            ],
        })
    }
}

impl<A: Write + Seek, B: Write + Seek> MeshSink for GlbWriter<A, B> {
    fn begin(&mut self, h: &MeshHeader) -> Result<(), MeshError> {
        if self.layout.is_some() {
            return Err(MeshError::Protocol("GlbWriter: begin called twice".into()));
        }
        if h.vertices == 0 || h.triangles == 0 {
            return Err(MeshError::Protocol(
                "GlbWriter: glTF cannot hold an empty mesh (accessor count must be ≥ 1)".into(),
            ));
        }
        let vertices = u32::try_from(h.vertices).map_err(|_| MeshError::FormatLimit {
            format: "glTF",
            what: "vertex count (u32 indices)",
            value: h.vertices,
            limit: u64::from(u32::MAX),
        })?;
        let bin = h
            .vertices
            .checked_mul(12)
            .and_then(|p| h.triangles.checked_mul(12).and_then(|i| p.checked_add(i)))
            .unwrap_or(u64::MAX);
        let all_finite = h.bbox.min.iter().chain(&h.bbox.max).all(|v| v.is_finite());
        if !all_finite || h.bbox.is_empty() {
            return Err(MeshError::Protocol(format!(
                "GlbWriter: header bounding box {:?} is not finite",
                h.bbox
            )));
        }
        let (min, max) = gltf_bounds(h);
        let json = serde_json::to_vec(&self.json(h, min, max))
            .map_err(|e| MeshError::Protocol(format!("GlbWriter: JSON encoding failed: {e}")))?;
        let pre = glb_preamble(json, bin)?;
        let total = pre.len() as u64 + bin;
        self.head.buf = Vec::with_capacity(BUF_BYTES + 64);
        self.head.buf.extend_from_slice(&pre);
        self.head.offset = 0;
        self.idx.buf = Vec::with_capacity(BUF_BYTES + 64);
        self.idx.offset = pre.len() as u64 + 12 * h.vertices;
        self.layout = Some(Layout {
            vertices,
            triangles: h.triangles,
            total,
            min,
            max,
        });
        Ok(())
    }

    #[inline]
    fn vertex(&mut self, id: u32, p: Point3) -> Result<(), MeshError> {
        if self.layout.is_none() {
            return Err(MeshError::Protocol("GlbWriter: vertex before begin".into()));
        }
        if u64::from(id) != self.next_vertex {
            return Err(MeshError::Protocol(format!(
                "GlbWriter: vertex id {id} arrived, expected {}",
                self.next_vertex
            )));
        }
        self.next_vertex += 1;
        let q = to_gltf(p);
        let mut rec = [0u8; 12];
        for k in 0..3 {
            self.seen_min[k] = self.seen_min[k].min(q[k]);
            self.seen_max[k] = self.seen_max[k].max(q[k]);
            rec[4 * k..4 * k + 4].copy_from_slice(&q[k].to_le_bytes());
        }
        if let Err(e) = self.head.push(&rec) {
            return Err(self.io(e));
        }
        Ok(())
    }

    #[inline]
    fn triangle(&mut self, ids: [u32; 3], _p: [Point3; 3]) -> Result<(), MeshError> {
        let Some(l) = &self.layout else {
            return Err(MeshError::Protocol(
                "GlbWriter: triangle before begin".into(),
            ));
        };
        if ids.iter().any(|&i| i >= l.vertices) {
            return Err(MeshError::Protocol(format!(
                "GlbWriter: triangle {ids:?} references a vertex beyond the {} announced",
                l.vertices
            )));
        }
        self.triangles += 1;
        let mut rec = [0u8; 12];
        for k in 0..3 {
            rec[4 * k..4 * k + 4].copy_from_slice(&ids[k].to_le_bytes());
        }
        if let Err(e) = self.idx.push(&rec) {
            return Err(self.io(e));
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), MeshError> {
        let Some(l) = &self.layout else {
            return Err(MeshError::Protocol(
                "GlbWriter: finish without begin".into(),
            ));
        };
        if self.next_vertex != u64::from(l.vertices) || self.triangles != l.triangles {
            return Err(MeshError::Protocol(format!(
                "GlbWriter: header announced {} vertices and {} triangles, stream had {} and {}",
                l.vertices, l.triangles, self.next_vertex, self.triangles
            )));
        }
        if self.seen_min != l.min || self.seen_max != l.max {
            return Err(MeshError::Protocol(format!(
                "GlbWriter: header bounding box is not the exact box of the vertices \
                 (glTF min/max {:?}/{:?}, data {:?}/{:?})",
                l.min, l.max, self.seen_min, self.seen_max
            )));
        }
        let r = self
            .head
            .flush()
            .and_then(|_| self.idx.flush())
            .and_then(|_| self.head.out.flush())
            .and_then(|_| self.idx.out.flush());
        if let Err(e) = r {
            return Err(self.io(e));
        }
        Ok(())
    }
}
