//! Triangle meshes: the sink trait that geometry writes into, and the sinks that consume it.
//!
//! # Design
//!
//! Geometry never builds a mesh in a particular format. It streams an *indexed* triangle
//! mesh into a [`MeshSink`], in the spirit of lyon's `GeometryBuilder`:
//!
//! 1. [`MeshSink::begin`] announces the exact vertex and triangle counts and the bounding box,
//!    so that formats with a header (binary STL's triangle count, glTF's accessors) can be
//!    streamed without a second pass.
//! 2. [`MeshSink::vertex`] is called once per vertex, with ids strictly increasing from 0.
//! 3. [`MeshSink::triangle`] is called once per triangle, with the three vertex ids *and*
//!    their positions, so that a sink which does not need the indices (STL) keeps no vertex
//!    table at all. Triangles may reference ids whose `vertex` call has not happened yet;
//!    every id is in `0..header.vertices`.
//! 4. [`MeshSink::finish`] is called once at the end.
//!
//! Positions are millimetres, z up, in a right-handed frame; triangles are counter-clockwise
//! seen from outside the solid (outward normals by the right-hand rule).
//!
//! Ids are u32 on the sink interface; generators that count in u64 build them through the
//! checked [`VertexId`] / [`TriangleId`] (module `ids`), which refuse values past `u32::MAX`.
//!
//! Sinks: the file writers of the `io` layer (streaming binary STL, glTF 2.0 binary, 3MF),
//! the validator's bounded-memory `StreamValidator`, [`IndexedMesh`] (in memory, for tests and
//! the full validator), [`Counter`], and [`Tee`] to feed two sinks from one pass.

mod ids;

pub use ids::{TriangleId, VertexId};

use thiserror::Error;

/// A point or vector in millimetres.
pub type Point3 = [f64; 3];

/// Axis-aligned bounding box, `[min, max]`, in millimetres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Smallest x, y, z.
    pub min: Point3,
    /// Largest x, y, z.
    pub max: Point3,
}

impl Default for Aabb {
    /// The empty box.
    fn default() -> Self {
        Aabb::empty()
    }
}

impl Aabb {
    /// An empty box that any point extends.
    pub fn empty() -> Self {
        Aabb {
            min: [f64::INFINITY; 3],
            max: [f64::NEG_INFINITY; 3],
        }
    }

    /// Grow the box to contain `p`.
    pub fn extend(&mut self, p: Point3) {
        for ((lo, hi), x) in self.min.iter_mut().zip(self.max.iter_mut()).zip(p) {
            *lo = lo.min(x);
            *hi = hi.max(x);
        }
    }

    /// True when no point has been added.
    pub fn is_empty(&self) -> bool {
        self.min[0] > self.max[0]
    }
}

/// What a sink is told before the first vertex: exact counts and the bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshHeader {
    /// Number of distinct vertices; ids run over `0..vertices`.
    pub vertices: u64,
    /// Number of triangles that will follow.
    pub triangles: u64,
    /// Bounding box of all vertices, in millimetres.
    pub bbox: Aabb,
}

/// Errors raised by sinks, readers and writers of mesh files.
#[derive(Debug, Error)]
pub enum MeshError {
    /// An I/O operation on a mesh file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file concerned.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The mesh exceeds what a format can represent.
    #[error("{format}: {what} = {value} exceeds the format's limit of {limit}")]
    FormatLimit {
        /// Format name, e.g. "glTF".
        format: &'static str,
        /// The quantity, e.g. "vertex count (u32 indices)".
        what: &'static str,
        /// The value the mesh needs.
        value: u64,
        /// The largest value the format allows.
        limit: u64,
    },
    /// A mesh file could not be parsed.
    #[error("{}: not a valid {format} file: {}", crate::units::one_line(.path), crate::units::one_line(.reason))]
    Parse {
        /// The file concerned.
        path: String,
        /// The format it was read as.
        format: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A sink was driven against the protocol of [`MeshSink`] (a bug in the caller).
    #[error("mesh sink protocol violated: {0}")]
    Protocol(String),
    /// An id does not fit the u32 indices of the sinks and formats ([`VertexId`],
    /// [`TriangleId`]).
    #[error("{kind} id {value} exceeds the u32 limit of {limit}", limit = u32::MAX)]
    IdOverflow {
        /// `"vertex"` or `"triangle"`.
        kind: &'static str,
        /// The id that does not fit.
        value: u64,
    },
    /// The plate generator asked for the id of a lattice corner it never numbered (a bug:
    /// the mesh would otherwise connect to vertex 0).
    #[error("no vertex id for lattice corner (level {level}, index {index})")]
    UnknownCorner {
        /// Corner level (row of corners).
        level: i64,
        /// Corner index within the level.
        index: i64,
    },
    /// A mesh adapter met a vertex id it has no record of (a bug in the producer or the
    /// adapter).
    #[error("{context}: vertex id {id} is unknown")]
    UnknownVertex {
        /// The id.
        id: u32,
        /// Where it was met.
        context: &'static str,
    },
}

impl MeshError {
    /// True when the user can fix this by changing the input (exit code 2).
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            MeshError::FormatLimit { .. } | MeshError::Parse { .. }
        )
    }
}

/// A consumer of a streamed indexed triangle mesh. See the module docs for the protocol.
pub trait MeshSink {
    /// Called once, before any vertex or triangle.
    fn begin(&mut self, header: &MeshHeader) -> Result<(), MeshError>;
    /// Called once per vertex, ids strictly increasing from 0.
    fn vertex(&mut self, id: u32, p: Point3) -> Result<(), MeshError>;
    /// Called once per triangle: vertex ids and their positions, counter-clockwise from outside.
    fn triangle(&mut self, ids: [u32; 3], p: [Point3; 3]) -> Result<(), MeshError>;
    /// Called once, after the last vertex and triangle.
    fn finish(&mut self) -> Result<(), MeshError>;
}

impl<S: MeshSink + ?Sized> MeshSink for &mut S {
    fn begin(&mut self, header: &MeshHeader) -> Result<(), MeshError> {
        (**self).begin(header)
    }
    fn vertex(&mut self, id: u32, p: Point3) -> Result<(), MeshError> {
        (**self).vertex(id, p)
    }
    fn triangle(&mut self, ids: [u32; 3], p: [Point3; 3]) -> Result<(), MeshError> {
        (**self).triangle(ids, p)
    }
    fn finish(&mut self) -> Result<(), MeshError> {
        (**self).finish()
    }
}

/// Feeds every call to two sinks, so one generation pass can write a file and validate it.
pub struct Tee<A, B>(pub A, pub B);

impl<A: MeshSink, B: MeshSink> MeshSink for Tee<A, B> {
    fn begin(&mut self, header: &MeshHeader) -> Result<(), MeshError> {
        self.0.begin(header)?;
        self.1.begin(header)
    }
    fn vertex(&mut self, id: u32, p: Point3) -> Result<(), MeshError> {
        self.0.vertex(id, p)?;
        self.1.vertex(id, p)
    }
    fn triangle(&mut self, ids: [u32; 3], p: [Point3; 3]) -> Result<(), MeshError> {
        self.0.triangle(ids, p)?;
        self.1.triangle(ids, p)
    }
    fn finish(&mut self) -> Result<(), MeshError> {
        self.0.finish()?;
        self.1.finish()
    }
}

/// Counts what it is fed and checks it against the header.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Counter {
    /// The header received by `begin`.
    pub header: Option<MeshHeader>,
    /// Vertices received.
    pub vertices: u64,
    /// Triangles received.
    pub triangles: u64,
}

impl MeshSink for Counter {
    fn begin(&mut self, header: &MeshHeader) -> Result<(), MeshError> {
        self.header = Some(*header);
        Ok(())
    }
    fn vertex(&mut self, _id: u32, _p: Point3) -> Result<(), MeshError> {
        self.vertices += 1;
        Ok(())
    }
    fn triangle(&mut self, _ids: [u32; 3], _p: [Point3; 3]) -> Result<(), MeshError> {
        self.triangles += 1;
        Ok(())
    }
    fn finish(&mut self) -> Result<(), MeshError> {
        match self.header {
            Some(h) if h.vertices == self.vertices && h.triangles == self.triangles => Ok(()),
            Some(h) => Err(MeshError::Protocol(format!(
                "header announced {} vertices and {} triangles, stream had {} and {}",
                h.vertices, h.triangles, self.vertices, self.triangles
            ))),
            None => Err(MeshError::Protocol("finish without begin".into())),
        }
    }
}

/// An indexed triangle mesh held in memory (millimetres, z up).
#[derive(Debug, Default, Clone, PartialEq)]
pub struct IndexedMesh {
    /// Vertex positions; index = vertex id.
    pub positions: Vec<Point3>,
    /// Triangles as vertex ids, counter-clockwise from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl MeshSink for IndexedMesh {
    fn begin(&mut self, header: &MeshHeader) -> Result<(), MeshError> {
        self.positions = Vec::with_capacity(header.vertices as usize);
        self.triangles = Vec::with_capacity(header.triangles as usize);
        Ok(())
    }
    fn vertex(&mut self, id: u32, p: Point3) -> Result<(), MeshError> {
        if id as usize != self.positions.len() {
            return Err(MeshError::Protocol(format!(
                "vertex id {id} arrived, expected {}",
                self.positions.len()
            )));
        }
        self.positions.push(p);
        Ok(())
    }
    fn triangle(&mut self, ids: [u32; 3], _p: [Point3; 3]) -> Result<(), MeshError> {
        self.triangles.push(ids);
        Ok(())
    }
    fn finish(&mut self) -> Result<(), MeshError> {
        let n = self.positions.len() as u32;
        if let Some(t) = self.triangles.iter().find(|t| t.iter().any(|&i| i >= n)) {
            return Err(MeshError::Protocol(format!(
                "triangle {t:?} references a vertex beyond the {n} received"
            )));
        }
        Ok(())
    }
}

impl IndexedMesh {
    /// Replays the mesh into another sink (header computed from the data).
    pub fn replay<S: MeshSink>(&self, sink: &mut S) -> Result<(), MeshError> {
        let mut bbox = Aabb::empty();
        for &p in &self.positions {
            bbox.extend(p);
        }
        sink.begin(&MeshHeader {
            vertices: self.positions.len() as u64,
            triangles: self.triangles.len() as u64,
            bbox,
        })?;
        for (i, &p) in self.positions.iter().enumerate() {
            sink.vertex(i as u32, p)?;
        }
        for t in &self.triangles {
            let mut p = [[0.0; 3]; 3];
            for (q, &i) in p.iter_mut().zip(t) {
                *q = *self.positions.get(i as usize).ok_or_else(|| {
                    MeshError::Protocol(format!(
                        "triangle {t:?} references vertex {i}, beyond the {} vertices",
                        self.positions.len()
                    ))
                })?;
            }
            sink.triangle(*t, p)?;
        }
        sink.finish()
    }
}

impl IndexedMesh {
    /// Merges vertices with bit-identical positions (−0.0 taken as 0.0); the surviving
    /// vertices keep their relative order (first occurrence in the vertex array), so a mesh
    /// without coincident vertices comes back unchanged. Returns the welded mesh and the
    /// number of vertices merged away. Used to check meshes whose format duplicates
    /// vertices along attribute seams (glTF from other tools).
    pub fn weld_by_position(&self) -> (IndexedMesh, usize) {
        let mut map: rustc_hash::FxHashMap<[u64; 3], u32> = rustc_hash::FxHashMap::default();
        let mut remap = Vec::with_capacity(self.positions.len());
        let mut positions = Vec::with_capacity(self.positions.len());
        for &p in &self.positions {
            let key = p.map(|v| (v + 0.0).to_bits());
            let next = positions.len() as u32;
            let id = *map.entry(key).or_insert(next);
            if id == next {
                positions.push(p);
            }
            remap.push(id);
        }
        let merged = self.positions.len() - positions.len();
        let triangles = self
            .triangles
            .iter()
            .map(|t| t.map(|i| remap.get(i as usize).copied().unwrap_or(u32::MAX)))
            .collect();
        (
            IndexedMesh {
                positions,
                triangles,
            },
            merged,
        )
    }
}
