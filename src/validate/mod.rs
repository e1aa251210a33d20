//! Mesh validation: every invariant a shipped mesh must satisfy, one file per invariant,
//! composed into a full in-memory checker ([`check_mesh`]) and a bounded-memory streaming
//! one ([`StreamValidator`]) that produce the same [`MeshReport`].
//!
//! # Purpose
//!
//! A mesh soller ships must be a closed, consistently and outwardly oriented 2-manifold
//! without degenerate or duplicate triangles, connected, with every vertex used, of the
//! expected genus and volume. Each failure is a [`ValidationError`] variant that carries
//! what is needed to find it (vertex ids, triangle indices, counts, expected and found
//! values). Very short edges (slivers) are not an error but a [`ValidationWarning`].
//!
//! # Layout: one invariant per file
//!
//! | file | invariant | error variants |
//! |---|---|---|
//! | `well_formed.rs` | non-empty, ids in range, finite positions, size fits u32 ids | [`ValidationError::Empty`], [`ValidationError::TooLarge`], [`ValidationError::IndexOutOfRange`], [`ValidationError::NonFinitePosition`] |
//! | `closed.rs` | every edge has a triangle on both sides | [`ValidationError::OpenEdge`] |
//! | `oriented.rs` | no edge used twice in one direction; normals point outwards | [`ValidationError::InconsistentOrientation`], [`ValidationError::InwardOrientation`] |
//! | `edge_manifold.rs` | no edge shared by three or more triangles | [`ValidationError::NonManifoldEdge`] |
//! | `duplicate.rs` | no triangle repeats another's vertex set | [`ValidationError::DuplicateTriangle`] |
//! | `vertex_manifold.rs` | the triangles around a vertex form one fan | [`ValidationError::NonManifoldVertex`], [`ValidationError::ImpossibleEuler`] |
//! | `components.rs` | one connected component | [`ValidationError::Disconnected`] |
//! | `degenerate.rs` | no repeated id, no (near-)zero area | [`ValidationError::DegenerateTriangle`] |
//! | `unreferenced.rs` | every vertex is used | [`ValidationError::UnreferencedVertex`] |
//! | `genus.rs` | the expected genus | [`ValidationError::WrongGenus`], [`ValidationError::GenusUndefined`] |
//! | `volume.rs` | the expected volume | [`ValidationError::WrongVolume`] |
//! | `sliver.rs` | the shortest edge, and the sliver warning | [`ValidationWarning::Sliver`] |
//!
//! Each invariant file holds the in-memory and the streaming form of its check side by side
//! (where the two differ, e.g. a fan count in memory against an Euler-characteristic test
//! in the stream for vertex manifoldness), and its own tests: a valid mesh passes, and a
//! mesh broken in exactly that way fails with that variant, in both checkers.
//!
//! The machinery several invariants share lives in its own files: `edges.rs` tallies the uses
//! of every undirected edge (a frontier hash map in the stream, a per-vertex sort in memory)
//! and hands each edge's use counts to the closed / oriented / edge-manifold judgements;
//! `measure.rs` computes each triangle's area, signed volume, degeneracy and edge lengths
//! in one pass over its three positions (so the hot loop touches them once); `full.rs` and
//! `stream.rs` are the two drivers; `report.rs` assembles the [`MeshReport`] and orders the
//! failures ([`MeshReport::verify`]).
//!
//! # Edges, genus, volume
//!
//! Edges are classified by how many triangles use them and in which direction:
//! one use → *open* (boundary) edge; two uses in opposite directions → fine; two uses in the
//! same direction → *inconsistent orientation*; three or more → *non-manifold edge*.
//! `watertight` means every edge has exactly two triangles (as trimesh's `is_watertight`),
//! `oriented` means no edge is used twice in the same direction.
//!
//! Triangles with a repeated vertex id are degenerate and take no part in the topology
//! (edges, fans, Euler characteristic); their neighbours then show open edges. A triangle
//! with three distinct ids is *near-degenerate* when its area is at most
//! `1e-12 × (longest edge)²`, i.e. its height is below `2e-12` of its longest edge.
//!
//! Genus: for a closed, oriented, manifold mesh with `C` components and Euler characteristic
//! `χ = V − E + F` (V counts referenced vertices), each component has `χᵢ = 2 − 2gᵢ`, so the
//! total genus is `Σgᵢ = C − χ/2`. It is reported only when that is defined.
//!
//! Volume is the divergence-theorem sum of signed tetrahedra `(a−c)·((b−c)×(d−c))/6` taken
//! from the bounding-box centre `c` (to limit cancellation), summed with Neumaier's
//! compensated summation; the area is summed the same way.
//!
//! # Full versus streaming
//!
//! [`check_mesh`] has the whole mesh. It builds a vertex → triangle incidence table
//! (compressed rows, `3F` u32 plus `V+1` offsets) and, vertex by vertex, sorts the local
//! edges: this classifies every edge exactly, finds duplicate triangles (same vertex set,
//! either orientation) and checks that the triangles around each vertex form a single fan
//! (otherwise [`ValidationError::NonManifoldVertex`]).
//!
//! [`StreamValidator`] is a [`MeshSink`](crate::mesh::MeshSink) whose memory is bounded by
//! the *frontier*: a hash map of undirected edges that have been used once, removed as soon
//! as the twin arrives (the geometry generator's sweep order keeps that map at
//! O(perimeter)), plus a `Vec<u32>` union–find parent table and a bit set over the `V`
//! vertex ids (4⅛ bytes per vertex — acceptable for the meshes soller makes, and the price
//! of connectivity and unreferenced-vertex checks). It sees open edges, edges used twice in
//! the same direction, edges with three or more uses *while they are still in the
//! frontier*, duplicate triangles that arrive while their first copy's edges are still
//! open, degenerate triangles, volume, area, components, unreferenced vertices and the
//! shortest edge. It **cannot** see:
//!
//! * vertex-manifold pinches (two fans meeting at one vertex) directly — they are caught
//!   only through the Euler characteristic: an odd `2C − χ` or `χ > 2C` is reported as
//!   [`ValidationError::ImpossibleEuler`]; an even number of pinches can look like a lower
//!   genus, which [`MeshReport::verify`] catches when the expected genus is given;
//! * an edge whose uses arrive as one complete pair and later another (it shows as open
//!   edges, or — if the later uses also pair up — is invisible except through χ/genus);
//! * a duplicate triangle arriving after its first copy's edges were all closed (it shows as
//!   open edges).
//!
//! [`BoundedCheck`] is the full check without the mesh: the caller feeds pass 1 triangle by
//! triangle and replays the triangles' ids for each vertex range of pass 2, whose incidence
//! fits a budget (`bounded.rs`); it shares both passes' code with [`check_mesh`] and gives
//! its report exactly. `io::stl_check` drives it for binary STL files.
//!
//! The streaming check also enforces the sink protocol (ids in range, counts and bounding
//! box as announced) and returns [`MeshError::Protocol`](crate::mesh::MeshError::Protocol)
//! when the producer breaks it.
//!
//! # Why hand-written
//!
//! trimesh and manifold3d (Python/C++) check these properties and the test suite runs them
//! on our files, but neither streams: a 10⁸-triangle plate would have to be held in memory
//! twice over. No Rust crate validates a streamed indexed mesh with bounded memory; the
//! checks here are small and each is proven against hand-derived counts in its tests.
//!
//! This layer imports only `crate::mesh` (the sink protocol and the mesh types).

mod bounded;
mod closed;
mod components;
mod degenerate;
mod duplicate;
mod edge_manifold;
mod edges;
mod full;
mod genus;
mod measure;
mod oriented;
mod report;
mod sliver;
mod stream;
mod unreferenced;
mod vertex_manifold;
mod volume;
mod well_formed;

#[cfg(test)]
mod testmesh;

use thiserror::Error;

pub use bounded::{BoundedCheck, INCIDENCE_BYTES, plan_ranges};
pub use degenerate::DEGENERATE_REL_AREA;
pub use full::check_mesh;
pub use report::MeshReport;
pub use sliver::ShortestEdge;
pub use stream::StreamValidator;

/// How many problem descriptions a report keeps (all are counted).
pub const MAX_PROBLEMS: usize = 20;

/// A failed invariant, with what is needed to find it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ValidationError {
    /// The mesh has no triangles (`well_formed.rs`).
    #[error("empty mesh: no triangles")]
    Empty,
    /// The mesh is too large for the in-memory checker's u32 triangle indices
    /// (`well_formed.rs`).
    #[error("{triangles} triangles exceed the full checker's limit of 2^32")]
    TooLarge {
        /// Number of triangles.
        triangles: u64,
    },
    /// A triangle references a vertex id that does not exist (`well_formed.rs`).
    #[error("triangle {triangle} references vertex {vertex}, but there are only {vertices}")]
    IndexOutOfRange {
        /// Triangle index.
        triangle: u64,
        /// The bad vertex id.
        vertex: u32,
        /// Number of vertices.
        vertices: u64,
    },
    /// A vertex position is NaN or infinite (`well_formed.rs`).
    #[error("vertex {vertex} has a non-finite position")]
    NonFinitePosition {
        /// Vertex id.
        vertex: u32,
    },
    /// A directed edge `a → b` has no twin `b → a`: the surface has a hole there
    /// (`closed.rs`).
    #[error("open edge {a} → {b} (no triangle on the other side)")]
    OpenEdge {
        /// Start vertex.
        a: u32,
        /// End vertex.
        b: u32,
    },
    /// An edge is shared by three or more triangles (`edge_manifold.rs`).
    #[error("non-manifold edge {a} – {b} shared by {count} triangles")]
    NonManifoldEdge {
        /// One end (smaller id).
        a: u32,
        /// Other end.
        b: u32,
        /// Number of triangles using it.
        count: u32,
    },
    /// The directed edge `a → b` is used by two triangles: one of them is flipped
    /// (`oriented.rs`).
    #[error("inconsistent orientation: directed edge {a} → {b} used twice")]
    InconsistentOrientation {
        /// Start vertex.
        a: u32,
        /// End vertex.
        b: u32,
    },
    /// The triangles around a vertex form several fans (a pinch, "bow tie")
    /// (`vertex_manifold.rs`, in-memory form).
    #[error("non-manifold vertex {vertex}: its triangles form {fans} separate fans")]
    NonManifoldVertex {
        /// Vertex id.
        vertex: u32,
        /// Number of fans.
        fans: u32,
    },
    /// χ and the component count are impossible for closed orientable surfaces
    /// (`2C − χ` odd or negative): a vertex pinch the streaming check cannot localise
    /// (`vertex_manifold.rs`, streaming form).
    #[error(
        "Euler characteristic {euler_characteristic} is impossible for {components} closed \
         orientable component(s): pinched (non-manifold) vertices"
    )]
    ImpossibleEuler {
        /// V − E + F.
        euler_characteristic: i64,
        /// Connected components.
        components: u64,
    },
    /// A triangle has a repeated vertex id (area 0) or is near-collinear (`degenerate.rs`).
    #[error("degenerate triangle {triangle} (area {area:e} mm²)")]
    DegenerateTriangle {
        /// Triangle index.
        triangle: u64,
        /// Its area in mm².
        area: f64,
    },
    /// A triangle has the same three vertices as an earlier one (either orientation)
    /// (`duplicate.rs`).
    #[error("triangle {triangle} duplicates triangle {first}")]
    DuplicateTriangle {
        /// The later triangle's index.
        triangle: u64,
        /// The earlier one's.
        first: u64,
    },
    /// The closed, oriented surface has negative signed volume: normals point inwards.
    /// (Only judged for watertight, oriented meshes; an open mesh has no inside.)
    /// (`oriented.rs`.)
    #[error("normals point inwards: signed volume {volume} mm³")]
    InwardOrientation {
        /// Signed volume in mm³.
        volume: f64,
    },
    /// The genus differs from the expected one (`genus.rs`).
    #[error("wrong genus: expected {expected}, found {found}")]
    WrongGenus {
        /// Expected.
        expected: i64,
        /// Found.
        found: i64,
    },
    /// A genus was expected but is undefined (the surface is not closed, oriented, manifold)
    /// (`genus.rs`).
    #[error("genus {expected} expected, but the genus is undefined for this mesh")]
    GenusUndefined {
        /// Expected.
        expected: i64,
    },
    /// The volume differs from the expected one by more than the tolerance (`volume.rs`).
    #[error(
        "wrong volume: expected {expected} mm³, found {found} mm³ (relative error {rel_error:e} \
         > tolerance {tolerance:e})"
    )]
    WrongVolume {
        /// Expected, mm³.
        expected: f64,
        /// Found, mm³.
        found: f64,
        /// |found − expected| / |expected|.
        rel_error: f64,
        /// Allowed relative error.
        tolerance: f64,
    },
    /// The mesh has more than one connected component (`components.rs`).
    #[error("mesh is disconnected: {components} components")]
    Disconnected {
        /// Number of components.
        components: u64,
    },
    /// A vertex is used by no triangle (`unreferenced.rs`).
    #[error("vertex {vertex} is not used by any triangle")]
    UnreferencedVertex {
        /// Vertex id.
        vertex: u32,
    },
}

impl ValidationError {
    /// Position in the order [`MeshReport::verify`] reports failures: well-formed, closed,
    /// manifold, oriented, outward, connected, non-degenerate, no stray vertices, genus,
    /// volume.
    fn rank(&self) -> u8 {
        use ValidationError::*;
        match self {
            Empty => 0,
            TooLarge { .. } => 1,
            IndexOutOfRange { .. } => 2,
            NonFinitePosition { .. } => 3,
            OpenEdge { .. } => 4,
            DuplicateTriangle { .. } => 5,
            NonManifoldEdge { .. } => 6,
            NonManifoldVertex { .. } => 7,
            ImpossibleEuler { .. } => 8,
            InconsistentOrientation { .. } => 9,
            InwardOrientation { .. } => 10,
            Disconnected { .. } => 11,
            DegenerateTriangle { .. } => 12,
            UnreferencedVertex { .. } => 13,
            GenusUndefined { .. } | WrongGenus { .. } => 14,
            WrongVolume { .. } => 15,
        }
    }
}

/// A property worth a look that does not make the mesh invalid.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ValidationWarning {
    /// The shortest edge is shorter than [`Expect::min_edge_mm`] (`sliver.rs`): printers'
    /// slicers and tools that weld vertices by a tolerance (trimesh merges positions rounded
    /// to 1e-8 of the file's unit) can collapse it and open the surface.
    #[error(
        "sliver: edge {a} – {b} is {length_mm:e} mm long, shorter than the minimum \
         {min_edge_mm:e} mm"
    )]
    Sliver {
        /// One end of the shortest edge.
        a: u32,
        /// Its other end.
        b: u32,
        /// Its length, mm.
        length_mm: f64,
        /// The threshold it fell below, mm.
        min_edge_mm: f64,
    },
}

/// What a mesh is expected to be, beyond the invariants every mesh must satisfy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Expect {
    /// Expected total genus (number of through-holes for a plate), if known.
    pub genus: Option<i64>,
    /// Expected volume in mm³, if known.
    pub volume_mm3: Option<f64>,
    /// Allowed relative volume error.
    pub volume_rel_tol: f64,
    /// Edges shorter than this (mm) raise a [`ValidationWarning::Sliver`] (never an error);
    /// a caller typically passes a small fraction of the wall thickness, e.g. `1e-3 · g`.
    pub min_edge_mm: Option<f64>,
}

impl Default for Expect {
    /// No genus, volume or edge-length expectation; tolerance 1e-6.
    fn default() -> Self {
        Expect {
            genus: None,
            volume_mm3: None,
            volume_rel_tol: 1e-6,
            min_edge_mm: None,
        }
    }
}

impl ValidationError {
    /// The same problem with every vertex id it cites moved by `first` (`id + first`,
    /// saturating): what a file that numbers its vertices from `first` calls them. Triangle
    /// indices and counts are unchanged.
    fn vertices_numbered_from(self, first: u32) -> Self {
        use ValidationError::*;
        let v = |id: u32| id.saturating_add(first);
        match self {
            IndexOutOfRange {
                triangle,
                vertex,
                vertices,
            } => IndexOutOfRange {
                triangle,
                vertex: v(vertex),
                vertices,
            },
            NonFinitePosition { vertex } => NonFinitePosition { vertex: v(vertex) },
            OpenEdge { a, b } => OpenEdge { a: v(a), b: v(b) },
            NonManifoldEdge { a, b, count } => NonManifoldEdge {
                a: v(a),
                b: v(b),
                count,
            },
            InconsistentOrientation { a, b } => InconsistentOrientation { a: v(a), b: v(b) },
            NonManifoldVertex { vertex, fans } => NonManifoldVertex {
                vertex: v(vertex),
                fans,
            },
            UnreferencedVertex { vertex } => UnreferencedVertex { vertex: v(vertex) },
            other => other,
        }
    }
}

/// Problems found so far: the first few, the first of each kind, a total count.
#[derive(Debug, Default)]
struct Findings {
    shown: Vec<ValidationError>,
    count: u64,
    first_of_kind: Vec<ValidationError>,
}

impl Findings {
    fn add(&mut self, e: ValidationError) {
        self.count += 1;
        if self.shown.len() < MAX_PROBLEMS {
            self.shown.push(e.clone());
        }
        let d = std::mem::discriminant(&e);
        if !self
            .first_of_kind
            .iter()
            .any(|f| std::mem::discriminant(f) == d)
        {
            self.first_of_kind.push(e);
        }
    }
}
