//! A multi-mesh glTF 2.0 binary scene, written front to back into the one GLB container of
//! [`super`].
//!
//! [`write_scene_glb`] writes one scene of named nodes. Each node shows one *geometry* (an
//! indexed triangle mesh given as a [`MeshSource`]: exact header, then a stream that may be
//! replayed) in one material, moved by a translation. Geometries are stored once and shared:
//! nodes that show the same geometry in different materials get their own glTF mesh whose
//! primitive points at the same two accessors.
//!
//! Frame and units as [`super`]: metres, +Y up; a point (x, y, z) mm is written as
//! (x, z, −y)/1000 by [`to_gltf`], translations likewise. Layout:
//!
//! ```text
//! 12-byte header · JSON chunk (space-padded) · BIN chunk:
//!   geometry 0 positions (f32 VEC3) · geometry 0 indices (u32) · geometry 1 positions · …
//! ```
//!
//! The JSON needs only the headers (counts and bounding boxes); each geometry is then
//! streamed twice, once for its positions and once for its indices, so memory does not grow
//! with the meshes' size. Accessor min/max come from [`gltf_bounds`] and are checked against
//! the vertices actually written. Output is deterministic (sorted JSON keys, no timestamps).

use std::io::Write;

use serde_json::{Value, json};

use super::{UNITS_NOTE, glb_preamble, gltf_bounds, to_gltf};
use crate::mesh::{IndexedMesh, MeshError, MeshHeader, MeshSink, Point3};

/// Something that can describe and stream an indexed mesh any number of times.
pub trait MeshSource {
    /// Exact counts and the exact bounding box of the vertices.
    fn header(&self) -> MeshHeader;
    /// Streams the mesh (the [`MeshSink`] protocol).
    fn emit(&self, sink: &mut dyn MeshSink) -> Result<(), MeshError>;
}

impl MeshSource for IndexedMesh {
    fn header(&self) -> MeshHeader {
        let mut bbox = crate::mesh::Aabb::empty();
        for &p in &self.positions {
            bbox.extend(p);
        }
        MeshHeader {
            vertices: self.positions.len() as u64,
            triangles: self.triangles.len() as u64,
            bbox,
        }
    }
    fn emit(&self, mut sink: &mut dyn MeshSink) -> Result<(), MeshError> {
        self.replay(&mut sink)
    }
}

/// A material: a name and a base colour (linear RGBA as glTF stores it).
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name.
    pub name: String,
    /// Base colour factor, linear RGBA in [0, 1].
    pub rgba: [f64; 4],
}

impl Material {
    /// A material from an sRGB colour (converted to glTF's linear base colour).
    pub fn from_srgb(name: impl Into<String>, rgb: [u8; 3], alpha: f64) -> Material {
        let lin = |c: u8| {
            let c = f64::from(c) / 255.0;
            let l = if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            };
            crate::units::round_sig(l, 6)
        };
        Material {
            name: name.into(),
            rgba: [lin(rgb[0]), lin(rgb[1]), lin(rgb[2]), alpha],
        }
    }
}

/// A node of the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Node (and mesh) name.
    pub name: String,
    /// Index into the scene's geometries.
    pub geometry: usize,
    /// Index into the scene's materials.
    pub material: usize,
    /// Translation, mm (soller frame, z up).
    pub translation_mm: Point3,
    /// Free-form extras written on the node (e.g. thickness, dye).
    pub extras: Value,
}

/// One scene: geometries, materials and the nodes that place them.
pub struct Scene<'a> {
    /// Scene name.
    pub name: String,
    /// Geometries (name, source).
    pub geometries: Vec<(String, &'a dyn MeshSource)>,
    /// Materials.
    pub materials: Vec<Material>,
    /// Nodes, in scene order.
    pub nodes: Vec<Node>,
}

fn io(path: &str) -> impl Fn(std::io::Error) -> MeshError + '_ {
    move |source| MeshError::Io {
        path: path.to_string(),
        source,
    }
}

/// Streams positions (f32 VEC3) and checks ids, count and the bounding box.
struct PositionPass<'w, W: Write> {
    out: &'w mut W,
    path: &'w str,
    next: u64,
    min: [f32; 3],
    max: [f32; 3],
}

impl<W: Write> MeshSink for PositionPass<'_, W> {
    fn begin(&mut self, _: &MeshHeader) -> Result<(), MeshError> {
        Ok(())
    }
    fn vertex(&mut self, id: u32, p: Point3) -> Result<(), MeshError> {
        if u64::from(id) != self.next {
            return Err(MeshError::Protocol(format!(
                "vertex id {id} arrived, expected {}",
                self.next
            )));
        }
        self.next += 1;
        let q = to_gltf(p);
        for (a, &v) in q.iter().enumerate() {
            self.min[a] = self.min[a].min(v);
            self.max[a] = self.max[a].max(v);
        }
        let mut b = [0u8; 12];
        for (a, v) in q.iter().enumerate() {
            b[4 * a..4 * a + 4].copy_from_slice(&v.to_le_bytes());
        }
        self.out.write_all(&b).map_err(io(self.path))
    }
    fn triangle(&mut self, _: [u32; 3], _: [Point3; 3]) -> Result<(), MeshError> {
        Ok(())
    }
    fn finish(&mut self) -> Result<(), MeshError> {
        Ok(())
    }
}

/// Streams indices (u32 ×3) and counts triangles.
struct IndexPass<'w, W: Write> {
    out: &'w mut W,
    path: &'w str,
    vertices: u64,
    triangles: u64,
}

impl<W: Write> MeshSink for IndexPass<'_, W> {
    fn begin(&mut self, _: &MeshHeader) -> Result<(), MeshError> {
        Ok(())
    }
    fn vertex(&mut self, _: u32, _: Point3) -> Result<(), MeshError> {
        Ok(())
    }
    fn triangle(&mut self, ids: [u32; 3], _: [Point3; 3]) -> Result<(), MeshError> {
        if let Some(&bad) = ids.iter().find(|&&i| u64::from(i) >= self.vertices) {
            return Err(MeshError::Protocol(format!(
                "triangle references vertex {bad} of {}",
                self.vertices
            )));
        }
        self.triangles += 1;
        let mut b = [0u8; 12];
        for (a, v) in ids.iter().enumerate() {
            b[4 * a..4 * a + 4].copy_from_slice(&v.to_le_bytes());
        }
        self.out.write_all(&b).map_err(io(self.path))
    }
    fn finish(&mut self) -> Result<(), MeshError> {
        Ok(())
    }
}

fn scene_json(scene: &Scene, headers: &[MeshHeader]) -> Value {
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut offset = 0u64;
    for h in headers {
        let (pos, idx) = (12 * h.vertices, 12 * h.triangles);
        let (lo, hi) = gltf_bounds(h);
        let exact = |v: [f32; 3]| v.map(f64::from).to_vec();
        views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": pos, "target": 34962}));
        views.push(
            json!({"buffer": 0, "byteOffset": offset + pos, "byteLength": idx, "target": 34963}),
        );
        let v = views.len();
        accessors.push(json!({
            "bufferView": v - 2, "componentType": 5126, "count": h.vertices, "type": "VEC3",
            "min": exact(lo), "max": exact(hi),
        }));
        accessors.push(json!({
            "bufferView": v - 1, "componentType": 5125, "count": 3 * h.triangles, "type": "SCALAR",
        }));
        offset += pos + idx;
    }
    let nodes: Vec<Value> = scene
        .nodes
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let mut node = json!({"name": n.name, "mesh": i});
            if n.translation_mm != [0.0; 3] {
                let t = n.translation_mm;
                node["translation"] = json!([t[0] / 1000.0, t[2] / 1000.0, -t[1] / 1000.0 + 0.0]);
            }
            if !n.extras.is_null() {
                node["extras"] = n.extras.clone();
            }
            node
        })
        .collect();
    let meshes: Vec<Value> = scene
        .nodes
        .iter()
        .map(|n| {
            json!({
                "name": n.name,
                "primitives": [{
                    "attributes": {"POSITION": 2 * n.geometry},
                    "indices": 2 * n.geometry + 1,
                    "material": n.material,
                    "mode": 4,
                }],
            })
        })
        .collect();
    let materials: Vec<Value> = scene
        .materials
        .iter()
        .map(|m| {
            let mut v = json!({
                "name": m.name,
                "pbrMetallicRoughness": {
                    "baseColorFactor": m.rgba,
                    "metallicFactor": 0.0,
                    "roughnessFactor": 0.6,
                },
                "doubleSided": false,
            });
            if m.rgba[3] < 1.0 {
                v["alphaMode"] = json!("BLEND");
            }
            v
        })
        .collect();
    json!({
        "asset": {
            "version": "2.0",
            "generator": format!("soller {}", env!("CARGO_PKG_VERSION")),
            "extras": {"units": UNITS_NOTE},
        },
        "scene": 0,
        "scenes": [{"name": scene.name, "nodes": (0..scene.nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "buffers": [{"byteLength": offset}],
        "bufferViews": views,
        "accessors": accessors,
    })
}

/// Writes `scene` as one GLB to `out` (front to back). `path` names the file in messages.
pub fn write_scene_glb<W: Write>(scene: &Scene, out: &mut W, path: &str) -> Result<(), MeshError> {
    for n in &scene.nodes {
        if n.geometry >= scene.geometries.len() || n.material >= scene.materials.len() {
            return Err(MeshError::Protocol(format!(
                "node {} refers to a missing geometry or material",
                n.name
            )));
        }
    }
    let headers: Vec<MeshHeader> = scene.geometries.iter().map(|g| g.1.header()).collect();
    for h in &headers {
        if h.vertices > u64::from(u32::MAX) {
            return Err(MeshError::FormatLimit {
                format: "glTF",
                what: "vertex count (u32 indices)",
                value: h.vertices,
                limit: u64::from(u32::MAX),
            });
        }
    }
    let json = serde_json::to_vec(&scene_json(scene, &headers))
        .map_err(|e| MeshError::Protocol(format!("glTF JSON: {e}")))?;
    let bin: u64 = headers
        .iter()
        .map(|h| 12 * (h.vertices + h.triangles))
        .sum();
    let head = glb_preamble(json, bin)?;
    out.write_all(&head).map_err(io(path))?;
    for ((name, g), h) in scene.geometries.iter().zip(&headers) {
        let (lo, hi) = gltf_bounds(h);
        let mut p = PositionPass {
            out,
            path,
            next: 0,
            min: [f32::INFINITY; 3],
            max: [f32::NEG_INFINITY; 3],
        };
        g.emit(&mut p)?;
        if p.next != h.vertices {
            return Err(MeshError::Protocol(format!(
                "{name}: header announced {} vertices, stream had {}",
                h.vertices, p.next
            )));
        }
        if h.vertices > 0 && (p.min != lo || p.max != hi) {
            return Err(MeshError::Protocol(format!(
                "{name}: vertices span {:?}–{:?}, header box gives {lo:?}–{hi:?}",
                p.min, p.max
            )));
        }
        let mut ix = IndexPass {
            out,
            path,
            vertices: h.vertices,
            triangles: 0,
        };
        g.emit(&mut ix)?;
        if ix.triangles != h.triangles {
            return Err(MeshError::Protocol(format!(
                "{name}: header announced {} triangles, stream had {}",
                h.triangles, ix.triangles
            )));
        }
    }
    Ok(())
}
