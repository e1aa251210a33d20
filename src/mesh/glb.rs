//! glTF 2.0 binary (GLB): a streaming writer and a reader.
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
//! # Reading
//!
//! [`read_glb`] loads the file into memory, parses the JSON chunk with `serde_json`, walks the
//! default scene's node tree (translation / rotation / scale or matrix), and concatenates
//! every triangle primitive (modes 4, 5, 6; indices u8/u16/u32 or none), honouring
//! bufferView `byteOffset`/`byteStride` and accessor `byteOffset`. Vertices are not welded.

use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::path::Path;

use serde::Deserialize;
use serde_json::json;

use super::{IndexedMesh, MeshError, MeshHeader, MeshSink, Point3};

const GLB_MAGIC: u32 = 0x4654_6C67; // "glTF"
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"
const CHUNK_BIN: u32 = 0x004E_4942; // "BIN\0"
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
/// use soller::mesh::glb::GlbWriter;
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
        let limit = u64::from(u32::MAX);
        let bin = h
            .vertices
            .checked_mul(12)
            .and_then(|p| h.triangles.checked_mul(12).and_then(|i| p.checked_add(i)))
            .unwrap_or(u64::MAX);
        if bin > limit {
            return Err(MeshError::FormatLimit {
                format: "GLB",
                what: "BIN chunk bytes (u32)",
                value: bin,
                limit,
            });
        }
        let all_finite = h.bbox.min.iter().chain(&h.bbox.max).all(|v| v.is_finite());
        if !all_finite || h.bbox.is_empty() {
            return Err(MeshError::Protocol(format!(
                "GlbWriter: header bounding box {:?} is not finite",
                h.bbox
            )));
        }
        // Same conversion as the vertices; −y flips which end of the y range is the minimum.
        let lo = to_gltf(h.bbox.min);
        let hi = to_gltf(h.bbox.max);
        let min = [lo[0], lo[1], hi[2]];
        let max = [hi[0], hi[1], lo[2]];
        let mut json = serde_json::to_vec(&self.json(h, min, max))
            .map_err(|e| MeshError::Protocol(format!("GlbWriter: JSON encoding failed: {e}")))?;
        while json.len() % 4 != 0 {
            json.push(b' ');
        }
        let total = 12 + 8 + json.len() as u64 + 8 + bin;
        if total > limit {
            return Err(MeshError::FormatLimit {
                format: "GLB",
                what: "file length (u32)",
                value: total,
                limit,
            });
        }
        let mut pre = Vec::with_capacity(28 + json.len());
        pre.extend_from_slice(&GLB_MAGIC.to_le_bytes());
        pre.extend_from_slice(&2u32.to_le_bytes());
        pre.extend_from_slice(&(total as u32).to_le_bytes());
        pre.extend_from_slice(&(json.len() as u32).to_le_bytes());
        pre.extend_from_slice(&CHUNK_JSON.to_le_bytes());
        pre.extend_from_slice(&json);
        pre.extend_from_slice(&(bin as u32).to_le_bytes());
        pre.extend_from_slice(&CHUNK_BIN.to_le_bytes());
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

// ---------------------------------------------------------------------------------------
// Reader
// ---------------------------------------------------------------------------------------

#[derive(Deserialize)]
struct Gltf {
    asset: Asset,
    scene: Option<usize>,
    #[serde(default)]
    scenes: Vec<Scene>,
    #[serde(default)]
    nodes: Vec<Node>,
    #[serde(default)]
    meshes: Vec<Mesh>,
    #[serde(default)]
    accessors: Vec<Accessor>,
    #[serde(default, rename = "bufferViews")]
    buffer_views: Vec<BufferView>,
    #[serde(default)]
    buffers: Vec<Buffer>,
    #[serde(default, rename = "extensionsRequired")]
    extensions_required: Vec<String>,
}

#[derive(Deserialize)]
struct Asset {
    version: String,
}

#[derive(Deserialize)]
struct Scene {
    #[serde(default)]
    nodes: Vec<usize>,
}

#[derive(Deserialize)]
struct Node {
    mesh: Option<usize>,
    #[serde(default)]
    children: Vec<usize>,
    matrix: Option<[f64; 16]>,
    translation: Option<[f64; 3]>,
    rotation: Option<[f64; 4]>,
    scale: Option<[f64; 3]>,
}

#[derive(Deserialize)]
struct Mesh {
    #[serde(default)]
    primitives: Vec<Primitive>,
}

#[derive(Deserialize)]
struct Primitive {
    attributes: std::collections::BTreeMap<String, usize>,
    indices: Option<usize>,
    mode: Option<u32>,
}

#[derive(Deserialize)]
struct Accessor {
    #[serde(rename = "bufferView")]
    buffer_view: Option<usize>,
    #[serde(default, rename = "byteOffset")]
    byte_offset: u64,
    #[serde(rename = "componentType")]
    component_type: u32,
    count: u64,
    #[serde(rename = "type")]
    kind: String,
    sparse: Option<serde_json::Value>,
}

#[derive(Deserialize)]
struct BufferView {
    buffer: usize,
    #[serde(default, rename = "byteOffset")]
    byte_offset: u64,
    #[serde(rename = "byteLength")]
    byte_length: u64,
    #[serde(rename = "byteStride")]
    byte_stride: Option<u64>,
}

#[derive(Deserialize)]
struct Buffer {
    #[serde(rename = "byteLength")]
    byte_length: u64,
    uri: Option<String>,
}

/// Row-major affine 4×4 matrix.
type Mat = [[f64; 4]; 4];

const IDENTITY: Mat = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

fn mat_mul(a: &Mat, b: &Mat) -> Mat {
    let mut m = [[0.0; 4]; 4];
    for (r, row) in m.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = (0..4).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    m
}

fn local_matrix(n: &Node) -> Result<Mat, String> {
    if let Some(m) = n.matrix {
        // glTF stores matrices column-major.
        let mut out = [[0.0; 4]; 4];
        for (r, row) in out.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = m[c * 4 + r];
            }
        }
        return Ok(out);
    }
    let t = n.translation.unwrap_or([0.0; 3]);
    let s = n.scale.unwrap_or([1.0; 3]);
    let [x, y, z, w] = n.rotation.unwrap_or([0.0, 0.0, 0.0, 1.0]);
    let norm = (x * x + y * y + z * z + w * w).sqrt();
    if !(norm > 0.0 && norm.is_finite()) {
        return Err(format!(
            "node rotation {:?} is not a quaternion",
            [x, y, z, w]
        ));
    }
    let (x, y, z, w) = (x / norm, y / norm, z / norm, w / norm);
    let r = [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ];
    let mut m = IDENTITY;
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = r[i][j] * s[j];
        }
        m[i][3] = t[i];
    }
    Ok(m)
}

fn det3(m: &Mat) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

struct Doc<'a> {
    gltf: Gltf,
    bin: Option<&'a [u8]>,
}

impl Doc<'_> {
    /// The bytes of buffer `i`.
    fn buffer(&self, i: usize) -> Result<&[u8], String> {
        let b = self
            .gltf
            .buffers
            .get(i)
            .ok_or_else(|| format!("buffer {i} does not exist"))?;
        if b.uri.is_some() {
            return Err(format!(
                "buffer {i} refers to an external or data URI (only the GLB BIN chunk is supported)"
            ));
        }
        if i != 0 {
            return Err(format!(
                "buffer {i} has no URI; only buffer 0 may use the BIN chunk"
            ));
        }
        let bin = self
            .bin
            .ok_or_else(|| "buffer 0 has no URI but the file has no BIN chunk".to_string())?;
        if b.byte_length > bin.len() as u64 {
            return Err(format!(
                "buffer 0 byteLength {} exceeds the BIN chunk length {}",
                b.byte_length,
                bin.len()
            ));
        }
        Ok(&bin[..b.byte_length as usize])
    }

    /// Reads accessor `a` as `count` elements of `comps` components of `size` bytes each,
    /// returning the element start offsets' backing slice, stride and base.
    fn elements(
        &self,
        a: usize,
        kind: &str,
        types: &[u32],
    ) -> Result<(&[u8], u64, u64, u64, u32), String> {
        let acc = self
            .gltf
            .accessors
            .get(a)
            .ok_or_else(|| format!("accessor {a} does not exist"))?;
        if acc.sparse.is_some() {
            return Err(format!("accessor {a} is sparse (not supported)"));
        }
        if acc.kind != kind {
            return Err(format!(
                "accessor {a} has type {}, expected {kind}",
                acc.kind
            ));
        }
        if !types.contains(&acc.component_type) {
            return Err(format!(
                "accessor {a} has componentType {}, expected one of {types:?}",
                acc.component_type
            ));
        }
        let size: u64 = match acc.component_type {
            5121 => 1,
            5123 => 2,
            5125 | 5126 => 4,
            t => return Err(format!("accessor {a}: componentType {t} not supported")),
        };
        let comps: u64 = if kind == "VEC3" { 3 } else { 1 };
        let elem = size * comps;
        let bvi = acc
            .buffer_view
            .ok_or_else(|| format!("accessor {a} has no bufferView (not supported)"))?;
        let bv = self
            .gltf
            .buffer_views
            .get(bvi)
            .ok_or_else(|| format!("accessor {a}: bufferView {bvi} does not exist"))?;
        let buf = self.buffer(bv.buffer)?;
        let view_end = bv
            .byte_offset
            .checked_add(bv.byte_length)
            .filter(|&e| e <= buf.len() as u64)
            .ok_or_else(|| format!("bufferView {bvi} extends beyond its buffer"))?;
        let view = &buf[bv.byte_offset as usize..view_end as usize];
        let stride = bv.byte_stride.unwrap_or(elem);
        if stride < elem {
            return Err(format!(
                "bufferView {bvi}: byteStride {stride} < element size {elem}"
            ));
        }
        if acc.count > 0 {
            let last_end = (acc.count - 1)
                .checked_mul(stride)
                .and_then(|x| x.checked_add(acc.byte_offset))
                .and_then(|x| x.checked_add(elem));
            if last_end.is_none_or(|e| e > view.len() as u64) {
                return Err(format!(
                    "accessor {a} ({} elements) extends beyond bufferView {bvi}",
                    acc.count
                ));
            }
        }
        Ok((view, acc.byte_offset, stride, acc.count, acc.component_type))
    }

    fn positions(&self, a: usize) -> Result<Vec<[f64; 3]>, String> {
        let (view, base, stride, count, _) = self.elements(a, "VEC3", &[5126])?;
        let mut out = Vec::with_capacity(count as usize);
        for i in 0..count {
            let o = (base + i * stride) as usize;
            let mut p = [0.0; 3];
            for (k, pk) in p.iter_mut().enumerate() {
                let b = &view[o + 4 * k..o + 4 * k + 4];
                let v = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
                if !v.is_finite() {
                    return Err(format!(
                        "accessor {a}: non-finite coordinate at element {i}"
                    ));
                }
                *pk = f64::from(v);
            }
            out.push(p);
        }
        Ok(out)
    }

    fn indices(&self, a: usize) -> Result<Vec<u32>, String> {
        let (view, base, stride, count, ct) = self.elements(a, "SCALAR", &[5121, 5123, 5125])?;
        let mut out = Vec::with_capacity(count as usize);
        for i in 0..count {
            let o = (base + i * stride) as usize;
            out.push(match ct {
                5121 => u32::from(view[o]),
                5123 => u32::from(u16::from_le_bytes([view[o], view[o + 1]])),
                _ => u32::from_le_bytes([view[o], view[o + 1], view[o + 2], view[o + 3]]),
            });
        }
        Ok(out)
    }

    fn add_mesh(&self, mi: usize, m: &Mat, out: &mut IndexedMesh) -> Result<(), String> {
        let mesh = self
            .gltf
            .meshes
            .get(mi)
            .ok_or_else(|| format!("mesh {mi} does not exist"))?;
        let flip = det3(m) < 0.0;
        for (pi, prim) in mesh.primitives.iter().enumerate() {
            let mode = prim.mode.unwrap_or(4);
            if !(4..=6).contains(&mode) {
                continue; // points and lines have no surface
            }
            let pa = *prim
                .attributes
                .get("POSITION")
                .ok_or_else(|| format!("mesh {mi} primitive {pi} has no POSITION"))?;
            let pos = self.positions(pa)?;
            let n = pos.len() as u64;
            let idx: Vec<u32> = match prim.indices {
                Some(ia) => self.indices(ia)?,
                None => {
                    let n32 = u32::try_from(n)
                        .map_err(|_| format!("mesh {mi} primitive {pi}: too many vertices"))?;
                    (0..n32).collect()
                }
            };
            if let Some(&bad) = idx.iter().find(|&&i| u64::from(i) >= n) {
                return Err(format!(
                    "mesh {mi} primitive {pi}: index {bad} ≥ vertex count {n}"
                ));
            }
            let mut tris: Vec<[u32; 3]> = Vec::new();
            match mode {
                4 => {
                    if !idx.len().is_multiple_of(3) {
                        return Err(format!(
                            "mesh {mi} primitive {pi}: {} indices is not a multiple of 3",
                            idx.len()
                        ));
                    }
                    tris.extend(idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
                }
                5 => {
                    for k in 0..idx.len().saturating_sub(2) {
                        tris.push(if k % 2 == 0 {
                            [idx[k], idx[k + 1], idx[k + 2]]
                        } else {
                            [idx[k + 1], idx[k], idx[k + 2]]
                        });
                    }
                }
                _ => {
                    for k in 1..idx.len().saturating_sub(1) {
                        tris.push([idx[0], idx[k], idx[k + 1]]);
                    }
                }
            }
            let base = u32::try_from(out.positions.len())
                .ok()
                .filter(|b| u64::from(*b) + n <= u64::from(u32::MAX))
                .ok_or_else(|| "more than 2^32 vertices in total".to_string())?;
            for p in pos {
                let q =
                    [0, 1, 2].map(|r| m[r][0] * p[0] + m[r][1] * p[1] + m[r][2] * p[2] + m[r][3]);
                if q.iter().any(|v| !v.is_finite()) {
                    return Err(format!(
                        "mesh {mi}: node transform gives a non-finite position"
                    ));
                }
                out.positions.push(from_gltf(q));
            }
            for t in tris {
                let t = t.map(|i| i + base);
                out.triangles
                    .push(if flip { [t[0], t[2], t[1]] } else { t });
            }
        }
        Ok(())
    }

    fn walk(
        &self,
        node: usize,
        parent: &Mat,
        visited: &mut [bool],
        out: &mut IndexedMesh,
    ) -> Result<(), String> {
        let n = self
            .gltf
            .nodes
            .get(node)
            .ok_or_else(|| format!("node {node} does not exist"))?;
        let seen = visited
            .get_mut(node)
            .ok_or_else(|| format!("node {node} does not exist"))?;
        if *seen {
            return Err(format!(
                "node {node} is reached twice: the node graph is not a forest"
            ));
        }
        *seen = true;
        let m = mat_mul(parent, &local_matrix(n)?);
        if let Some(mi) = n.mesh {
            self.add_mesh(mi, &m, out)?;
        }
        for &c in &n.children {
            self.walk(c, &m, visited, out)?;
        }
        Ok(())
    }
}

fn parse_glb(bytes: &[u8]) -> Result<IndexedMesh, String> {
    let u32_at = |o: usize| -> Option<u32> {
        bytes
            .get(o..o + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    if bytes.len() < 12 {
        return Err(format!(
            "truncated: {} bytes, a GLB header has 12",
            bytes.len()
        ));
    }
    if u32_at(0) != Some(GLB_MAGIC) {
        return Err("bad magic (expected `glTF`)".into());
    }
    let version = u32_at(4).unwrap_or(0);
    if version != 2 {
        return Err(format!("GLB version {version}, only 2 is supported"));
    }
    let length = u64::from(u32_at(8).unwrap_or(0));
    if length != bytes.len() as u64 {
        return Err(format!(
            "header length {length} differs from the file size {}{}",
            bytes.len(),
            if length > bytes.len() as u64 {
                " (truncated)"
            } else {
                ""
            }
        ));
    }
    let mut json: Option<&[u8]> = None;
    let mut bin: Option<&[u8]> = None;
    let mut o = 12usize;
    let mut index = 0;
    while o < bytes.len() {
        let (Some(len), Some(kind)) = (u32_at(o), u32_at(o + 4)) else {
            return Err(format!("truncated chunk header at byte {o}"));
        };
        let start = o + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| format!("chunk {index} (length {len}) extends beyond the file"))?;
        let data = &bytes[start..end];
        match (index, kind) {
            (0, CHUNK_JSON) => json = Some(data),
            (0, _) => return Err("the first chunk is not JSON".into()),
            (_, CHUNK_BIN) if bin.is_none() => bin = Some(data),
            (_, CHUNK_JSON) => return Err("more than one JSON chunk".into()),
            _ => {} // unknown chunk types are skipped, as the spec requires
        }
        o = end;
        index += 1;
    }
    let json = json.ok_or_else(|| "no JSON chunk".to_string())?;
    let gltf: Gltf = serde_json::from_slice(json).map_err(|e| format!("JSON chunk: {e}"))?;
    if !gltf.asset.version.starts_with("2.") {
        return Err(format!("asset.version {} is not 2.x", gltf.asset.version));
    }
    if let Some(ext) = gltf.extensions_required.first() {
        return Err(format!("requires extension {ext} (not supported)"));
    }
    let doc = Doc { gltf, bin };
    let mut out = IndexedMesh::default();
    let g = &doc.gltf;
    if g.nodes.is_empty() {
        for mi in 0..g.meshes.len() {
            doc.add_mesh(mi, &IDENTITY, &mut out)?;
        }
        return Ok(out);
    }
    let roots: Vec<usize> = if g.scenes.is_empty() {
        let mut is_child = vec![false; g.nodes.len()];
        for n in &g.nodes {
            for &c in &n.children {
                if let Some(f) = is_child.get_mut(c) {
                    *f = true;
                }
            }
        }
        (0..g.nodes.len()).filter(|&i| !is_child[i]).collect()
    } else {
        let s = g.scene.unwrap_or(0);
        g.scenes
            .get(s)
            .ok_or_else(|| format!("scene {s} does not exist"))?
            .nodes
            .clone()
    };
    let mut visited = vec![false; g.nodes.len()];
    for r in roots {
        doc.walk(r, &IDENTITY, &mut visited, &mut out)?;
    }
    Ok(out)
}

/// Reads a GLB file: every triangle primitive of the default scene, node transforms
/// applied, converted back to millimetres z-up and concatenated (no welding).
///
/// Errors: [`MeshError::Io`] if the file cannot be read, [`MeshError::Parse`] with a reason
/// for anything malformed or unsupported (external buffers, sparse accessors, required
/// extensions such as Draco).
pub fn read_glb(path: &Path) -> Result<IndexedMesh, MeshError> {
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse_glb(&bytes).map_err(|reason| MeshError::Parse {
        path: path.display().to_string(),
        format: "GLB",
        reason,
    })
}
