//! Reading GLB files from any tool, with the `gltf` crate.
//!
//! The crate parses the container and the JSON into a typed document, validates its
//! cross-references, walks the scene graph and decodes accessors. What is ours is only what
//! the crate leaves to its caller, because hostile or broken files must give an error, never
//! a panic or a wrong mesh:
//!
//! * the 12-byte header is checked first (magic, version 2, stated length = file size): the
//!   crate subtracts the header size from the stated length unchecked and, without the magic,
//!   would parse the bytes as glTF JSON;
//! * the document is validated as the crate does, except that a missing `min`/`max` on a
//!   POSITION accessor is tolerated (the spec requires them, but nothing here needs them, and
//!   hand-written files often omit them); required extensions the crate does not support
//!   (e.g. Draco) are refused by that validation;
//! * every accessor read is bounds-checked with checked arithmetic before the crate's
//!   iterators run (they add offsets and strides unchecked), must have a buffer view and no
//!   sparse part, and POSITION must be FLOAT VEC3;
//! * buffers must be the GLB's BIN chunk (an external URI is refused), every index must be
//!   below the vertex count, every transformed position finite, and a node reached twice (a
//!   cycle or a shared child) is an error.
//!
//! Every triangle primitive (modes 4, 5, 6) of the default scene (or of every root node when
//! there is no scene, or of every mesh when there are no nodes) is transformed by its node's
//! world matrix (in f64), converted back to millimetres z-up with [`from_gltf`], and
//! concatenated; a mirroring transform (negative determinant) has its triangles flipped to
//! keep them outward. Vertices are not welded.
//!
//! [`read_glb_parts`] keeps the scene's parts apart instead: one [`GlbPart`] per node that
//! shows a mesh (all of that mesh's triangle primitives, under the node's world matrix),
//! named after the node (or its mesh), in the order the scene graph is walked (depth
//! first). A multi-part scene such as soller's `assembly.glb` (collimator and LC layers,
//! which touch) is then checked part by part, since the touching parts would otherwise
//! share faces and read as one non-manifold surface.

use std::path::Path;

use gltf::accessor::{DataType, Dimensions};
use gltf::json::validation::{Error as ValidationError, Validate};
use gltf::mesh::Mode;
use gltf::scene::Transform;

use super::{GLB_MAGIC, GLB_VERSION, from_gltf};
use crate::mesh::{IndexedMesh, MeshError};

/// One part of a glTF scene: the triangles of one node's mesh, in millimetres z-up.
#[derive(Debug, Clone, PartialEq)]
pub struct GlbPart {
    /// The node's name, else its mesh's name, else `node <i>` (`mesh <i>` without nodes).
    pub name: String,
    /// Its triangles, node transforms applied, vertices not welded.
    pub mesh: IndexedMesh,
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

/// A node's local matrix (glTF stores matrices column-major, TRS as T·R·S).
fn local_matrix(t: Transform) -> Mat {
    match t {
        Transform::Matrix { matrix } => {
            let mut m = [[0.0; 4]; 4];
            for (c, col) in matrix.iter().enumerate() {
                for (r, v) in col.iter().enumerate() {
                    m[r][c] = f64::from(*v);
                }
            }
            m
        }
        Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let [x, y, z, w] = rotation.map(f64::from);
            let s = scale.map(f64::from);
            let t = translation.map(f64::from);
            let rot = [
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
            for r in 0..3 {
                for c in 0..3 {
                    m[r][c] = rot[r][c] * s[c];
                }
                m[r][3] = t[r];
            }
            m
        }
    }
}

fn det3(m: &Mat) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Checks the 12-byte header before the crate sees the bytes.
fn check_header(bytes: &[u8]) -> Result<(), String> {
    if bytes.len() < 12 {
        return Err(format!(
            "truncated: {} bytes, a GLB header has 12",
            bytes.len()
        ));
    }
    let u32_at =
        |o: usize| u32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    if u32_at(0) != GLB_MAGIC {
        return Err("bad magic (expected `glTF`)".into());
    }
    let version = u32_at(4);
    if version != GLB_VERSION {
        return Err(format!("GLB version {version}, only 2 is supported"));
    }
    let length = u64::from(u32_at(8));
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
    Ok(())
}

/// Says what the crate found wrong with the container or the JSON.
fn describe(e: gltf::Error) -> String {
    use gltf::binary::Error as B;
    match e {
        gltf::Error::Binary(B::ChunkLength {
            ty,
            length,
            length_read,
        }) => format!(
            "{ty:?} chunk of {length} bytes extends beyond the file ({length_read} bytes left)"
        ),
        gltf::Error::Binary(B::Io(e)) => format!("truncated chunk header: {e}"),
        gltf::Error::Binary(B::ChunkType(ty)) => format!("unexpected {ty:?} chunk"),
        gltf::Error::Binary(other) => format!("GLB container: {other}"),
        gltf::Error::Deserialize(e) => format!("JSON chunk: {e}"),
        other => other.to_string(),
    }
}

/// Validates like `gltf::Document::validate`, tolerating only a missing POSITION min/max.
fn validate(root: &gltf::json::Root) -> Result<(), String> {
    // gltf-json 1.4's primitive hook indexes `accessors` by the POSITION attribute before its
    // own index check, and panics on an index past the end: check every accessor a
    // primitive names first (found by fuzzing, fuzz/corpus/glb/crash-position-accessor-*).
    let n = root.accessors.len();
    for (mi, m) in root.meshes.iter().enumerate() {
        for (pi, p) in m.primitives.iter().enumerate() {
            let named = p.attributes.values().chain(p.indices.as_ref()).chain(
                p.targets
                    .iter()
                    .flatten()
                    .flat_map(|t| t.positions.iter().chain(&t.normals).chain(&t.tangents)),
            );
            if let Some(bad) = named.map(|i| i.value()).find(|&i| i >= n) {
                return Err(format!(
                    "invalid glTF document: meshes[{mi}].primitives[{pi}] names accessor {bad}, but there are {n}"
                ));
            }
        }
    }
    let mut errors = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |path, error| {
        let p = path().to_string();
        let bounds = p.ends_with(".min") || p.ends_with(".max");
        if !(bounds && error == ValidationError::Missing) {
            errors.push(format!("{p}: {error}"));
        }
    });
    match errors.first() {
        None => Ok(()),
        Some(first) => Err(format!(
            "invalid glTF document: {first}{}",
            if errors.len() > 1 {
                format!(" (and {} more problems)", errors.len() - 1)
            } else {
                String::new()
            }
        )),
    }
}

/// The loaded document and its buffers' bytes, by buffer index.
struct Doc {
    document: gltf::Document,
    buffers: Vec<Vec<u8>>,
}

impl Doc {
    /// Checks that `accessor` (elements of `element` bytes) lies inside its view and buffer.
    fn check_accessor(&self, accessor: &gltf::Accessor, what: &str) -> Result<(), String> {
        let i = accessor.index();
        if accessor.sparse().is_some() {
            return Err(format!("{what} accessor {i} is sparse (not supported)"));
        }
        let view = accessor
            .view()
            .ok_or_else(|| format!("{what} accessor {i} has no bufferView"))?;
        let element = accessor.size();
        let stride = view.stride().unwrap_or(element);
        if stride < element {
            return Err(format!(
                "{what} accessor {i}: byteStride {stride} is less than its element size {element}"
            ));
        }
        let count = accessor.count();
        if count == 0 {
            return Err(format!("{what} accessor {i} has count 0"));
        }
        let end = stride
            .checked_mul(count - 1)
            .and_then(|v| v.checked_add(element))
            .and_then(|v| v.checked_add(accessor.offset()));
        if end.is_none_or(|e| e > view.length()) {
            return Err(format!(
                "{what} accessor {i} ({count} elements at byte {}) extends beyond its bufferView \
                 of {} bytes",
                accessor.offset(),
                view.length()
            ));
        }
        let data = self.buffers.get(view.buffer().index()).map_or(0, Vec::len);
        let view_end = view.offset().checked_add(view.length());
        if view_end.is_none_or(|e| e > data) {
            return Err(format!(
                "bufferView {} (bytes {}..+{}) extends beyond buffer {} of {data} bytes",
                view.index(),
                view.offset(),
                view.length(),
                view.buffer().index()
            ));
        }
        Ok(())
    }

    fn add_mesh(&self, mesh: gltf::Mesh, m: &Mat, out: &mut IndexedMesh) -> Result<(), String> {
        let mi = mesh.index();
        let flip = det3(m) < 0.0;
        for prim in mesh.primitives() {
            let pi = prim.index();
            let mode = prim.mode();
            if !matches!(
                mode,
                Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
            ) {
                continue; // points and lines have no surface
            }
            let pa = prim
                .get(&gltf::Semantic::Positions)
                .ok_or_else(|| format!("mesh {mi} primitive {pi} has no POSITION"))?;
            if pa.data_type() != DataType::F32 || pa.dimensions() != Dimensions::Vec3 {
                return Err(format!(
                    "mesh {mi} primitive {pi}: POSITION must be componentType 5126 (FLOAT) VEC3, \
                     found {:?} {:?}",
                    pa.data_type(),
                    pa.dimensions()
                ));
            }
            self.check_accessor(&pa, "POSITION")?;
            if let Some(ia) = prim.indices() {
                if ia.dimensions() != Dimensions::Scalar {
                    return Err(format!("mesh {mi} primitive {pi}: indices must be SCALAR"));
                }
                if !matches!(ia.data_type(), DataType::U8 | DataType::U16 | DataType::U32) {
                    return Err(format!(
                        "mesh {mi} primitive {pi}: indices componentType {:?} is not an \
                         unsigned integer",
                        ia.data_type()
                    ));
                }
                self.check_accessor(&ia, "index")?;
            }
            let reader = prim.reader(|b| self.buffers.get(b.index()).map(Vec::as_slice));
            let pos: Vec<[f32; 3]> = reader
                .read_positions()
                .ok_or_else(|| format!("mesh {mi} primitive {pi}: POSITION cannot be read"))?
                .collect();
            let n = pos.len() as u64;
            let idx: Vec<u32> = match reader.read_indices() {
                Some(ix) => ix.into_u32().collect(),
                None if prim.indices().is_some() => {
                    return Err(format!("mesh {mi} primitive {pi}: indices cannot be read"));
                }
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
                Mode::Triangles => {
                    if !idx.len().is_multiple_of(3) {
                        return Err(format!(
                            "mesh {mi} primitive {pi}: {} indices is not a multiple of 3",
                            idx.len()
                        ));
                    }
                    tris.extend(idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
                }
                Mode::TriangleStrip => {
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
                if p.iter().any(|v| !v.is_finite()) {
                    return Err(format!(
                        "mesh {mi} primitive {pi}: non-finite position {p:?}"
                    ));
                }
                let p = p.map(f64::from);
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
        node: gltf::Node,
        parent: &Mat,
        visited: &mut [bool],
        out: &mut Vec<GlbPart>,
    ) -> Result<(), String> {
        let i = node.index();
        let seen = visited
            .get_mut(i)
            .ok_or_else(|| format!("node {i} does not exist"))?;
        if *seen {
            return Err(format!(
                "node {i} is reached twice: the node graph is not a forest"
            ));
        }
        *seen = true;
        let m = mat_mul(parent, &local_matrix(node.transform()));
        if let Some(mesh) = node.mesh() {
            let name = node
                .name()
                .or(mesh.name())
                .map_or_else(|| format!("node {i}"), str::to_string);
            let mut part = IndexedMesh::default();
            self.add_mesh(mesh, &m, &mut part)?;
            out.push(GlbPart { name, mesh: part });
        }
        for c in node.children() {
            self.walk(c, &m, visited, out)?;
        }
        Ok(())
    }
}

fn parse_glb(bytes: &[u8]) -> Result<Vec<GlbPart>, String> {
    check_header(bytes)?;
    let gltf = gltf::Gltf::from_slice_without_validation(bytes).map_err(describe)?;
    let root = gltf.document.as_json();
    if !root.asset.version.starts_with("2.") {
        return Err(format!("asset.version {} is not 2.x", root.asset.version));
    }
    validate(root)?;
    let blob = gltf.blob.clone().unwrap_or_default();
    let mut buffers = Vec::new();
    for b in gltf.document.buffers() {
        match b.source() {
            gltf::buffer::Source::Bin => {
                if blob.len() < b.length() {
                    return Err(format!(
                        "buffer {} needs {} bytes, the BIN chunk has {}",
                        b.index(),
                        b.length(),
                        blob.len()
                    ));
                }
                buffers.push(blob[..b.length()].to_vec());
            }
            gltf::buffer::Source::Uri(uri) => {
                return Err(format!(
                    "buffer {} refers to the external URI `{uri}` (only GLB-embedded data is read)",
                    b.index()
                ));
            }
        }
    }
    let doc = Doc {
        document: gltf.document,
        buffers,
    };
    let mut out = Vec::new();
    let d = &doc.document;
    let node_count = d.nodes().len();
    if node_count == 0 {
        for mesh in d.meshes() {
            let name = mesh
                .name()
                .map_or_else(|| format!("mesh {}", mesh.index()), str::to_string);
            let mut part = IndexedMesh::default();
            doc.add_mesh(mesh, &IDENTITY, &mut part)?;
            out.push(GlbPart { name, mesh: part });
        }
        return Ok(out);
    }
    let mut visited = vec![false; node_count];
    let roots: Vec<gltf::Node> = match d.default_scene().or_else(|| d.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut is_child = vec![false; node_count];
            for n in d.nodes() {
                for c in n.children() {
                    is_child[c.index()] = true;
                }
            }
            d.nodes().filter(|n| !is_child[n.index()]).collect()
        }
    };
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
    read_glb_bytes(&bytes, &path.display().to_string())
}

/// As [`read_glb`], from bytes in memory; `name` stands for the file in messages.
pub fn read_glb_bytes(bytes: &[u8], name: &str) -> Result<IndexedMesh, MeshError> {
    let parts = read_glb_parts_bytes(bytes, name)?;
    let mut out = IndexedMesh::default();
    for p in parts {
        let base = u32::try_from(out.positions.len())
            .ok()
            .filter(|b| u64::from(*b) + p.mesh.positions.len() as u64 <= u64::from(u32::MAX))
            .ok_or_else(|| MeshError::Parse {
                path: name.to_string(),
                format: "GLB",
                reason: "more than 2^32 vertices in total".into(),
            })?;
        out.positions.extend(p.mesh.positions);
        out.triangles
            .extend(p.mesh.triangles.into_iter().map(|t| t.map(|i| i + base)));
    }
    Ok(out)
}

/// Reads a GLB file part by part: one [`GlbPart`] per node showing a mesh (see the module
/// docs), node transforms applied, in millimetres z-up, vertices not welded. Parts without
/// triangles (points, lines) are kept, empty. Errors as [`read_glb`].
pub fn read_glb_parts(path: &Path) -> Result<Vec<GlbPart>, MeshError> {
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        path: path.display().to_string(),
        source,
    })?;
    read_glb_parts_bytes(&bytes, &path.display().to_string())
}

/// As [`read_glb_parts`], from bytes in memory; `name` stands for the file in messages.
pub fn read_glb_parts_bytes(bytes: &[u8], name: &str) -> Result<Vec<GlbPart>, MeshError> {
    parse_glb(bytes).map_err(|reason| MeshError::Parse {
        path: name.to_string(),
        format: "GLB",
        reason,
    })
}
