//! Mesh invariant checks: one named check per invariant, a full in-memory checker and a
//! bounded-memory streaming one that produce the same [`MeshReport`].
//!
//! # Invariants
//!
//! A mesh soller ships must be a closed, consistently and outwardly oriented 2-manifold
//! without degenerate or duplicate triangles, connected, with every vertex used, of the
//! expected genus and volume. Each failure is a [`ValidationError`] variant that carries
//! what is needed to find it (vertex ids, triangle indices, counts).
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
//! [`StreamValidator`] is a [`MeshSink`] whose memory is bounded by the *frontier*: a hash
//! map of undirected edges that have been used once, removed as soon as the twin arrives
//! (the geometry generator's sweep order keeps that map at O(perimeter)), plus a `Vec<u32>`
//! union–find parent table and a bit set over the `V` vertex ids (4⅛ bytes per vertex —
//! acceptable for the meshes soller makes, and the price of connectivity and
//! unreferenced-vertex checks). It sees open edges, edges used twice in the same direction,
//! edges with three or more uses *while they are still in the frontier*, duplicate triangles
//! that arrive while their first copy's edges are still open, degenerate triangles,
//! volume, area, components and unreferenced vertices. It **cannot** see:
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
//! The streaming check also enforces the sink protocol (ids in range, counts and bounding
//! box as announced) and returns [`MeshError::Protocol`] when the producer breaks it.

use rustc_hash::FxHashMap;
use serde::Serialize;
use thiserror::Error;

use super::{Aabb, IndexedMesh, MeshError, MeshHeader, MeshSink, Point3};

/// How many problem descriptions a report keeps (all are counted).
pub const MAX_PROBLEMS: usize = 20;

/// Relative area threshold below which a triangle is near-degenerate (see module docs).
pub const DEGENERATE_REL_AREA: f64 = 1e-12;

/// A failed invariant, with what is needed to find it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ValidationError {
    /// The mesh has no triangles.
    #[error("empty mesh: no triangles")]
    Empty,
    /// The mesh is too large for the in-memory checker's u32 triangle indices.
    #[error("{triangles} triangles exceed the full checker's limit of 2^32")]
    TooLarge {
        /// Number of triangles.
        triangles: u64,
    },
    /// A triangle references a vertex id that does not exist.
    #[error("triangle {triangle} references vertex {vertex}, but there are only {vertices}")]
    IndexOutOfRange {
        /// Triangle index.
        triangle: u64,
        /// The bad vertex id.
        vertex: u32,
        /// Number of vertices.
        vertices: u64,
    },
    /// A vertex position is NaN or infinite.
    #[error("vertex {vertex} has a non-finite position")]
    NonFinitePosition {
        /// Vertex id.
        vertex: u32,
    },
    /// A directed edge `a → b` has no twin `b → a`: the surface has a hole there.
    #[error("open edge {a} → {b} (no triangle on the other side)")]
    OpenEdge {
        /// Start vertex.
        a: u32,
        /// End vertex.
        b: u32,
    },
    /// An edge is shared by three or more triangles.
    #[error("non-manifold edge {a} – {b} shared by {count} triangles")]
    NonManifoldEdge {
        /// One end (smaller id).
        a: u32,
        /// Other end.
        b: u32,
        /// Number of triangles using it.
        count: u32,
    },
    /// The directed edge `a → b` is used by two triangles: one of them is flipped.
    #[error("inconsistent orientation: directed edge {a} → {b} used twice")]
    InconsistentOrientation {
        /// Start vertex.
        a: u32,
        /// End vertex.
        b: u32,
    },
    /// The triangles around a vertex form several fans (a pinch, "bow tie").
    #[error("non-manifold vertex {vertex}: its triangles form {fans} separate fans")]
    NonManifoldVertex {
        /// Vertex id.
        vertex: u32,
        /// Number of fans.
        fans: u32,
    },
    /// χ and the component count are impossible for closed orientable surfaces
    /// (`2C − χ` odd or negative): a vertex pinch the streaming check cannot localise.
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
    /// A triangle has a repeated vertex id (area 0) or is near-collinear.
    #[error("degenerate triangle {triangle} (area {area:e} mm²)")]
    DegenerateTriangle {
        /// Triangle index.
        triangle: u64,
        /// Its area in mm².
        area: f64,
    },
    /// A triangle has the same three vertices as an earlier one (either orientation).
    #[error("triangle {triangle} duplicates triangle {first}")]
    DuplicateTriangle {
        /// The later triangle's index.
        triangle: u64,
        /// The earlier one's.
        first: u64,
    },
    /// The closed, oriented surface has negative signed volume: normals point inwards.
    /// (Only judged for watertight, oriented meshes; an open mesh has no inside.)
    #[error("normals point inwards: signed volume {volume} mm³")]
    InwardOrientation {
        /// Signed volume in mm³.
        volume: f64,
    },
    /// The genus differs from the expected one.
    #[error("wrong genus: expected {expected}, found {found}")]
    WrongGenus {
        /// Expected.
        expected: i64,
        /// Found.
        found: i64,
    },
    /// A genus was expected but is undefined (the surface is not closed, oriented, manifold).
    #[error("genus {expected} expected, but the genus is undefined for this mesh")]
    GenusUndefined {
        /// Expected.
        expected: i64,
    },
    /// The volume differs from the expected one by more than the tolerance.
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
    /// The mesh has more than one connected component.
    #[error("mesh is disconnected: {components} components")]
    Disconnected {
        /// Number of components.
        components: u64,
    },
    /// A vertex is used by no triangle.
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

/// What a mesh is expected to be, beyond the invariants every mesh must satisfy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Expect {
    /// Expected total genus (number of through-holes for a plate), if known.
    pub genus: Option<i64>,
    /// Expected volume in mm³, if known.
    pub volume_mm3: Option<f64>,
    /// Allowed relative volume error.
    pub volume_rel_tol: f64,
}

impl Default for Expect {
    /// No genus or volume expectation; tolerance 1e-6.
    fn default() -> Self {
        Expect {
            genus: None,
            volume_mm3: None,
            volume_rel_tol: 1e-6,
        }
    }
}

/// The result of checking a mesh (full or streaming); serialisable for `--json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshReport {
    /// `"full"` ([`check_mesh`]) or `"stream"` ([`StreamValidator`]).
    pub check: &'static str,
    /// Number of triangles.
    pub triangles: u64,
    /// Number of vertices (including unreferenced ones).
    pub vertices: u64,
    /// Number of distinct undirected edges.
    pub edges: u64,
    /// Connected components (over referenced vertices, joined by triangles).
    pub components: u64,
    /// Edges with one triangle.
    pub boundary_edges: u64,
    /// Edges with three or more triangles.
    pub non_manifold_edges: u64,
    /// Edges used twice in the same direction.
    pub inconsistent_edges: u64,
    /// Vertices whose triangles form several fans; `None` when not checked (streaming).
    pub non_manifold_vertices: Option<u64>,
    /// Triangles with a repeated id or (near-)zero area.
    pub degenerate_triangles: u64,
    /// Triangles repeating an earlier one's vertex set.
    pub duplicate_triangles: u64,
    /// Vertices used by no triangle.
    pub unreferenced_vertices: u64,
    /// Every edge has exactly two triangles.
    pub watertight: bool,
    /// No edge is used twice in the same direction.
    pub oriented: bool,
    /// No non-manifold edge or vertex, no duplicate triangle (streaming: as far as it sees).
    pub manifold: bool,
    /// V − E + F (referenced vertices, non-degenerate-by-index triangles).
    pub euler_characteristic: i64,
    /// Total genus, only when closed, oriented and manifold.
    pub genus: Option<i64>,
    /// Signed volume, mm³ (positive for outward normals).
    pub volume_mm3: f64,
    /// Surface area, mm².
    pub area_mm2: f64,
    /// Bounding box `[[x0, y0, z0], [x1, y1, z1]]`, mm (zeros for an empty mesh).
    pub bbox_mm: [[f64; 3]; 2],
    /// Largest number of simultaneously open edges (streaming only).
    pub peak_open_edges: Option<u64>,
    /// The first [`MAX_PROBLEMS`] problems found, as text.
    pub problems: Vec<String>,
    /// How many problems were found in all.
    pub problem_count: u64,
    /// The first problem of each kind, for [`MeshReport::verify`].
    #[serde(skip)]
    first_of_kind: Vec<ValidationError>,
}

impl MeshReport {
    /// The first failed invariant, in the order: empty / bad indices / non-finite
    /// positions, closed (open edges), manifold (duplicate triangles, non-manifold edges,
    /// non-manifold vertices or an impossible Euler characteristic), oriented, outward,
    /// connected, degenerate triangles, unreferenced vertices, then the expected genus and
    /// the expected volume (relative error `|V − V₀| / |V₀|`, absolute if `V₀ = 0`).
    pub fn verify(&self, e: &Expect) -> Result<(), ValidationError> {
        if let Some(f) = self.first_of_kind.iter().min_by_key(|f| f.rank()) {
            return Err(f.clone());
        }
        if let Some(expected) = e.genus {
            match self.genus {
                Some(found) if found == expected => {}
                Some(found) => return Err(ValidationError::WrongGenus { expected, found }),
                None => return Err(ValidationError::GenusUndefined { expected }),
            }
        }
        if let Some(expected) = e.volume_mm3 {
            let found = self.volume_mm3;
            let diff = (found - expected).abs();
            let rel_error = if expected == 0.0 {
                diff
            } else {
                diff / expected.abs()
            };
            // NaN fails too.
            if rel_error.is_nan() || rel_error > e.volume_rel_tol {
                return Err(ValidationError::WrongVolume {
                    expected,
                    found,
                    rel_error,
                    tolerance: e.volume_rel_tol,
                });
            }
        }
        Ok(())
    }

    /// True when every invariant holds (no expectation on genus or volume).
    pub fn is_valid(&self) -> bool {
        self.first_of_kind.is_empty()
    }

    /// The first problem of each kind found (at most one per [`ValidationError`] variant).
    pub fn first_problems(&self) -> &[ValidationError] {
        &self.first_of_kind
    }
}

/// Neumaier's compensated sum.
#[derive(Debug, Default, Clone, Copy)]
struct Neumaier {
    sum: f64,
    comp: f64,
}

impl Neumaier {
    #[inline]
    fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.comp += (self.sum - t) + x;
        } else {
            self.comp += (x - t) + self.sum;
        }
        self.sum = t;
    }
    fn value(&self) -> f64 {
        self.sum + self.comp
    }
}

/// Problems found so far: texts of the first few, the first of each kind, a total count.
#[derive(Debug, Default)]
struct Findings {
    texts: Vec<String>,
    count: u64,
    first_of_kind: Vec<ValidationError>,
}

impl Findings {
    fn add(&mut self, e: ValidationError) {
        self.count += 1;
        if self.texts.len() < MAX_PROBLEMS {
            self.texts.push(e.to_string());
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

/// Per-triangle geometry shared by both checkers: area, signed volume, degeneracy.
#[derive(Debug, Default)]
struct Geometry {
    centre: Point3,
    volume: Neumaier,
    area: Neumaier,
}

impl Geometry {
    /// Adds a triangle; returns `Some(area)` when it is near-degenerate.
    #[inline]
    fn add(&mut self, p: &[Point3; 3]) -> Option<f64> {
        let c = self.centre;
        let a = [p[0][0] - c[0], p[0][1] - c[1], p[0][2] - c[2]];
        let b = [p[1][0] - c[0], p[1][1] - c[1], p[1][2] - c[2]];
        let d = [p[2][0] - c[0], p[2][1] - c[1], p[2][2] - c[2]];
        let bxd = cross(b, d);
        self.volume
            .add((a[0] * bxd[0] + a[1] * bxd[1] + a[2] * bxd[2]) / 6.0);
        let e0 = sub(p[1], p[0]);
        let e1 = sub(p[2], p[0]);
        let e2 = sub(p[2], p[1]);
        let n = cross(e0, e1);
        let area = 0.5 * dot(n, n).sqrt();
        self.area.add(area);
        let longest2 = dot(e0, e0).max(dot(e1, e1)).max(dot(e2, e2));
        // NaN counts as degenerate.
        if area.is_nan() || area <= DEGENERATE_REL_AREA * longest2 {
            Some(area)
        } else {
            None
        }
    }
}

#[inline]
fn sub(a: Point3, b: Point3) -> Point3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
fn cross(a: Point3, b: Point3) -> Point3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline]
fn dot(a: Point3, b: Point3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn centre(b: &Aabb) -> Point3 {
    if b.is_empty() {
        [0.0; 3]
    } else {
        [0, 1, 2].map(|k| 0.5 * (b.min[k] + b.max[k]))
    }
}

fn bbox_array(b: &Aabb) -> [[f64; 3]; 2] {
    if b.is_empty() {
        [[0.0; 3]; 2]
    } else {
        [b.min, b.max]
    }
}

/// Union–find with path halving over `u32` ids.
#[derive(Debug, Default)]
struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n as u32).collect(),
        }
    }
    #[inline]
    fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let g = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = g;
            x = g;
        }
        x
    }
    #[inline]
    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            // Smaller root wins: deterministic, and with path halving good enough.
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi as usize] = lo;
        }
    }
}

/// Classifies one undirected edge `lo – hi` from its use counts: `fwd` uses `lo → hi`,
/// `rev` uses `hi → lo`. Updates the counters and records a problem if it is not a pair.
fn classify_edge(lo: u32, hi: u32, fwd: u32, rev: u32, c: &mut EdgeCounts, f: &mut Findings) {
    match (fwd, rev) {
        (1, 1) => {}
        (1, 0) => {
            c.boundary += 1;
            f.add(ValidationError::OpenEdge { a: lo, b: hi });
        }
        (0, 1) => {
            c.boundary += 1;
            f.add(ValidationError::OpenEdge { a: hi, b: lo });
        }
        (2, 0) => {
            c.inconsistent += 1;
            f.add(ValidationError::InconsistentOrientation { a: lo, b: hi });
        }
        (0, 2) => {
            c.inconsistent += 1;
            f.add(ValidationError::InconsistentOrientation { a: hi, b: lo });
        }
        _ => {
            c.non_manifold += 1;
            f.add(ValidationError::NonManifoldEdge {
                a: lo,
                b: hi,
                count: fwd + rev,
            });
        }
    }
}

#[derive(Debug, Default)]
struct EdgeCounts {
    edges: u64,
    boundary: u64,
    inconsistent: u64,
    non_manifold: u64,
}

/// Everything both checkers need to assemble a report.
struct Summary {
    check: &'static str,
    triangles: u64,
    vertices: u64,
    referenced: u64,
    topo_triangles: u64,
    components: u64,
    edges: EdgeCounts,
    non_manifold_vertices: Option<u64>,
    degenerate: u64,
    duplicates: u64,
    geometry: Geometry,
    bbox: Aabb,
    peak_open: Option<u64>,
}

fn assemble(s: Summary, mut f: Findings) -> MeshReport {
    let chi = s.referenced as i64 - s.edges.edges as i64 + s.topo_triangles as i64;
    let watertight = s.triangles > 0 && s.edges.boundary == 0 && s.edges.non_manifold == 0;
    let oriented = s.edges.inconsistent == 0;
    let mut manifold =
        s.edges.non_manifold == 0 && s.duplicates == 0 && s.non_manifold_vertices.unwrap_or(0) == 0;
    let twice_genus = 2 * s.components as i64 - chi;
    let mut genus = None;
    if watertight && oriented && manifold {
        if twice_genus >= 0 && twice_genus % 2 == 0 {
            genus = Some(twice_genus / 2);
        } else {
            manifold = false;
            f.add(ValidationError::ImpossibleEuler {
                euler_characteristic: chi,
                components: s.components,
            });
        }
    }
    let volume = s.geometry.volume.value();
    if watertight && oriented && volume < 0.0 {
        f.add(ValidationError::InwardOrientation { volume });
    }
    if s.components > 1 {
        f.add(ValidationError::Disconnected {
            components: s.components,
        });
    }
    MeshReport {
        check: s.check,
        triangles: s.triangles,
        vertices: s.vertices,
        edges: s.edges.edges,
        components: s.components,
        boundary_edges: s.edges.boundary,
        non_manifold_edges: s.edges.non_manifold,
        inconsistent_edges: s.edges.inconsistent,
        non_manifold_vertices: s.non_manifold_vertices,
        degenerate_triangles: s.degenerate,
        duplicate_triangles: s.duplicates,
        unreferenced_vertices: s.vertices - s.referenced,
        watertight,
        oriented,
        manifold,
        euler_characteristic: chi,
        genus,
        volume_mm3: volume,
        area_mm2: s.geometry.area.value(),
        bbox_mm: bbox_array(&s.bbox),
        peak_open_edges: s.peak_open,
        problems: f.texts,
        problem_count: f.count,
        first_of_kind: f.first_of_kind,
    }
}

/// Checks every invariant of an in-memory mesh (see the module docs).
pub fn check_mesh(mesh: &IndexedMesh) -> MeshReport {
    let mut f = Findings::default();
    let nv = mesh.positions.len();
    let nt = mesh.triangles.len();
    let mut bbox = Aabb::empty();
    for (i, p) in mesh.positions.iter().enumerate() {
        if p.iter().all(|v| v.is_finite()) {
            bbox.extend(*p);
        } else {
            f.add(ValidationError::NonFinitePosition { vertex: i as u32 });
        }
    }
    let mut s = Summary {
        check: "full",
        triangles: nt as u64,
        vertices: nv as u64,
        referenced: 0,
        topo_triangles: 0,
        components: 0,
        edges: EdgeCounts::default(),
        non_manifold_vertices: Some(0),
        degenerate: 0,
        duplicates: 0,
        geometry: Geometry {
            centre: centre(&bbox),
            ..Geometry::default()
        },
        bbox,
        peak_open: None,
    };
    if nt == 0 {
        f.add(ValidationError::Empty);
    }
    if nt > u32::MAX as usize || nv > u32::MAX as usize {
        f.add(ValidationError::TooLarge {
            triangles: nt as u64,
        });
        return assemble(s, f);
    }

    // Pass 1: indices, degeneracy, geometry, incidence counts, connectivity.
    let mut uf = UnionFind::new(nv);
    let mut degree = vec![0u32; nv + 1];
    let mut referenced = vec![false; nv];
    let mut topo = vec![false; nt];
    for (ti, t) in mesh.triangles.iter().enumerate() {
        if let Some(&bad) = t.iter().find(|&&i| i as usize >= nv) {
            f.add(ValidationError::IndexOutOfRange {
                triangle: ti as u64,
                vertex: bad,
                vertices: nv as u64,
            });
            continue;
        }
        for &i in t {
            referenced[i as usize] = true;
        }
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            s.degenerate += 1;
            f.add(ValidationError::DegenerateTriangle {
                triangle: ti as u64,
                area: 0.0,
            });
            continue;
        }
        let p = t.map(|i| mesh.positions[i as usize]);
        if let Some(area) = s.geometry.add(&p) {
            s.degenerate += 1;
            f.add(ValidationError::DegenerateTriangle {
                triangle: ti as u64,
                area,
            });
        }
        topo[ti] = true;
        s.topo_triangles += 1;
        for &i in t {
            degree[i as usize] += 1;
        }
        uf.union(t[0], t[1]);
        uf.union(t[1], t[2]);
    }

    // Incidence table: triangles around each vertex (compressed rows).
    let mut start = vec![0usize; nv + 1];
    for v in 0..nv {
        start[v + 1] = start[v] + degree[v] as usize;
    }
    let mut fill = start.clone();
    let mut inc = vec![0u32; start[nv]];
    for (ti, t) in mesh.triangles.iter().enumerate() {
        if topo[ti] {
            for &i in t {
                inc[fill[i as usize]] = ti as u32;
                fill[i as usize] += 1;
            }
        }
    }
    drop(fill);
    drop(topo);

    // Pass 2, vertex by vertex: edges (at their smaller end), fans, duplicates.
    // local: (other vertex, direction 0 = v→other / 1 = other→v, local triangle index)
    let mut local: Vec<(u32, u8, u32)> = Vec::new();
    let mut fan = UnionFind::default();
    let mut dup: Vec<([u32; 2], u32)> = Vec::new();
    let mut nm_vertices = 0u64;
    for v in 0..nv as u32 {
        let tris = &inc[start[v as usize]..start[v as usize + 1]];
        if tris.is_empty() {
            continue;
        }
        local.clear();
        dup.clear();
        for (li, &ti) in tris.iter().enumerate() {
            let t = mesh.triangles[ti as usize];
            let k = if t[0] == v {
                0
            } else if t[1] == v {
                1
            } else {
                2
            };
            let a = t[(k + 1) % 3];
            let b = t[(k + 2) % 3];
            local.push((a, 0, li as u32));
            local.push((b, 1, li as u32));
            if t[0].min(t[1]).min(t[2]) == v {
                dup.push(([a.min(b), a.max(b)], ti));
            }
        }
        local.sort_unstable();
        fan.parent.clear();
        fan.parent.extend(0..tris.len() as u32);
        let mut i = 0;
        while i < local.len() {
            let u = local[i].0;
            let mut j = i;
            let (mut out, mut inn) = (0u32, 0u32);
            while j < local.len() && local[j].0 == u {
                if local[j].1 == 0 {
                    out += 1;
                } else {
                    inn += 1;
                }
                fan.union(local[i].2, local[j].2);
                j += 1;
            }
            if v < u {
                s.edges.edges += 1;
                classify_edge(v, u, out, inn, &mut s.edges, &mut f);
            }
            i = j;
        }
        let mut fans = 0u32;
        for li in 0..tris.len() as u32 {
            if fan.find(li) == li {
                fans += 1;
            }
        }
        if fans > 1 {
            nm_vertices += 1;
            f.add(ValidationError::NonManifoldVertex { vertex: v, fans });
        }
        dup.sort_unstable();
        let mut k = 0;
        while k < dup.len() {
            let mut j = k + 1;
            while j < dup.len() && dup[j].0 == dup[k].0 {
                s.duplicates += 1;
                f.add(ValidationError::DuplicateTriangle {
                    triangle: u64::from(dup[j].1),
                    first: u64::from(dup[k].1),
                });
                j += 1;
            }
            k = j;
        }
    }
    s.non_manifold_vertices = Some(nm_vertices);

    let mut components = 0u64;
    for (v, &used) in referenced.iter().enumerate() {
        if used {
            s.referenced += 1;
            if uf.find(v as u32) == v as u32 {
                components += 1;
            }
        } else {
            f.add(ValidationError::UnreferencedVertex { vertex: v as u32 });
        }
    }
    s.components = components;
    assemble(s, f)
}

/// State of an undirected edge `lo – hi` in the streaming frontier.
#[derive(Debug, Clone, Copy)]
struct EdgeState {
    /// Uses `lo → hi`.
    fwd: u16,
    /// Uses `hi → lo`.
    rev: u16,
    /// The edge had more than a single clean pair of uses: keep it until `finish`.
    sticky: bool,
    /// Vertex opposite the edge in the first triangle that used it.
    first_opp: u32,
    /// Index of that triangle.
    first_tri: u64,
}

/// Bounded-memory streaming validator (see the module docs for what it can and cannot see).
///
/// Feed it as a [`MeshSink`] (typically through [`super::Tee`] beside a writer); after
/// `finish`, [`StreamValidator::report`] gives the [`MeshReport`].
#[derive(Debug, Default)]
pub struct StreamValidator {
    header: Option<MeshHeader>,
    open: FxHashMap<u64, EdgeState>,
    peak_open: usize,
    uf: UnionFind,
    referenced: Vec<u64>,
    next_vertex: u64,
    seen_bbox: Option<Aabb>,
    triangles: u64,
    topo_triangles: u64,
    edges: EdgeCounts,
    degenerate: u64,
    duplicates: u64,
    geometry: Geometry,
    findings: Findings,
    report: Option<MeshReport>,
}

impl StreamValidator {
    /// A validator waiting for `begin`.
    pub fn new() -> Self {
        Self::default()
    }

    /// The report, once `finish` has succeeded.
    pub fn report(&self) -> Option<&MeshReport> {
        self.report.as_ref()
    }

    /// Takes the report, once `finish` has succeeded.
    pub fn into_report(self) -> Option<MeshReport> {
        self.report
    }

    /// Number of edges currently open (the frontier).
    pub fn open_edges(&self) -> usize {
        self.open.len()
    }

    #[inline]
    fn use_edge(&mut self, a: u32, b: u32, opp: u32, tri: u64) -> Option<u64> {
        let (lo, hi, fwd) = if a < b { (a, b, true) } else { (b, a, false) };
        let key = (u64::from(lo) << 32) | u64::from(hi);
        let mut duplicate_of = None;
        match self.open.entry(key) {
            std::collections::hash_map::Entry::Vacant(e) => {
                e.insert(EdgeState {
                    fwd: u16::from(fwd),
                    rev: u16::from(!fwd),
                    sticky: false,
                    first_opp: opp,
                    first_tri: tri,
                });
                if self.open.len() > self.peak_open {
                    self.peak_open = self.open.len();
                }
            }
            std::collections::hash_map::Entry::Occupied(mut e) => {
                let st = e.get_mut();
                if st.fwd + st.rev == 1 && st.first_opp == opp {
                    duplicate_of = Some(st.first_tri);
                }
                if fwd {
                    st.fwd = st.fwd.saturating_add(1);
                } else {
                    st.rev = st.rev.saturating_add(1);
                }
                if st.fwd == 1 && st.rev == 1 && !st.sticky {
                    e.remove();
                    self.edges.edges += 1;
                } else {
                    st.sticky = true;
                }
            }
        }
        duplicate_of
    }
}

impl MeshSink for StreamValidator {
    fn begin(&mut self, h: &MeshHeader) -> Result<(), MeshError> {
        if self.header.is_some() {
            return Err(MeshError::Protocol(
                "StreamValidator: begin called twice".into(),
            ));
        }
        if h.vertices > u64::from(u32::MAX) {
            return Err(MeshError::Protocol(format!(
                "StreamValidator: {} vertices do not fit u32 ids",
                h.vertices
            )));
        }
        self.header = Some(*h);
        self.uf = UnionFind::new(h.vertices as usize);
        self.referenced = vec![0u64; (h.vertices as usize).div_ceil(64)];
        self.geometry.centre = centre(&h.bbox);
        Ok(())
    }

    fn vertex(&mut self, id: u32, p: Point3) -> Result<(), MeshError> {
        if self.header.is_none() {
            return Err(MeshError::Protocol(
                "StreamValidator: vertex before begin".into(),
            ));
        }
        if u64::from(id) != self.next_vertex {
            return Err(MeshError::Protocol(format!(
                "StreamValidator: vertex id {id} arrived, expected {}",
                self.next_vertex
            )));
        }
        self.next_vertex += 1;
        if p.iter().all(|v| v.is_finite()) {
            self.seen_bbox.get_or_insert_with(Aabb::empty).extend(p);
        } else {
            self.findings
                .add(ValidationError::NonFinitePosition { vertex: id });
        }
        Ok(())
    }

    fn triangle(&mut self, t: [u32; 3], p: [Point3; 3]) -> Result<(), MeshError> {
        let Some(h) = self.header else {
            return Err(MeshError::Protocol(
                "StreamValidator: triangle before begin".into(),
            ));
        };
        if t.iter().any(|&i| u64::from(i) >= h.vertices) {
            return Err(MeshError::Protocol(format!(
                "StreamValidator: triangle {t:?} references a vertex beyond the {} announced",
                h.vertices
            )));
        }
        let ti = self.triangles;
        self.triangles += 1;
        for &i in &t {
            self.referenced[(i / 64) as usize] |= 1u64 << (i % 64);
        }
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            self.degenerate += 1;
            self.findings.add(ValidationError::DegenerateTriangle {
                triangle: ti,
                area: 0.0,
            });
            return Ok(());
        }
        if let Some(area) = self.geometry.add(&p) {
            self.degenerate += 1;
            self.findings
                .add(ValidationError::DegenerateTriangle { triangle: ti, area });
        }
        self.topo_triangles += 1;
        let d0 = self.use_edge(t[0], t[1], t[2], ti);
        let d1 = self.use_edge(t[1], t[2], t[0], ti);
        let d2 = self.use_edge(t[2], t[0], t[1], ti);
        if let Some(first) = d0.or(d1).or(d2) {
            self.duplicates += 1;
            self.findings.add(ValidationError::DuplicateTriangle {
                triangle: ti,
                first,
            });
        }
        self.uf.union(t[0], t[1]);
        self.uf.union(t[1], t[2]);
        Ok(())
    }

    fn finish(&mut self) -> Result<(), MeshError> {
        let Some(h) = self.header else {
            return Err(MeshError::Protocol(
                "StreamValidator: finish without begin".into(),
            ));
        };
        if self.next_vertex != h.vertices || self.triangles != h.triangles {
            return Err(MeshError::Protocol(format!(
                "StreamValidator: header announced {} vertices and {} triangles, stream had {} and {}",
                h.vertices, h.triangles, self.next_vertex, self.triangles
            )));
        }
        if let Some(seen) = self.seen_bbox
            && seen != h.bbox
        {
            return Err(MeshError::Protocol(format!(
                "StreamValidator: header bounding box {:?} is not the box of the vertices {:?}",
                h.bbox, seen
            )));
        }
        let mut f = std::mem::take(&mut self.findings);
        if h.triangles == 0 {
            f.add(ValidationError::Empty);
        }
        let mut rest: Vec<(u64, EdgeState)> = self.open.drain().collect();
        rest.sort_unstable_by_key(|e| e.0);
        for (key, st) in rest {
            self.edges.edges += 1;
            let (lo, hi) = ((key >> 32) as u32, key as u32);
            classify_edge(
                lo,
                hi,
                u32::from(st.fwd),
                u32::from(st.rev),
                &mut self.edges,
                &mut f,
            );
        }
        let mut referenced = 0u64;
        let mut components = 0u64;
        for v in 0..h.vertices as u32 {
            if self.referenced[(v / 64) as usize] & (1u64 << (v % 64)) != 0 {
                referenced += 1;
                if self.uf.find(v) == v {
                    components += 1;
                }
            } else {
                f.add(ValidationError::UnreferencedVertex { vertex: v });
            }
        }
        let s = Summary {
            check: "stream",
            triangles: self.triangles,
            vertices: h.vertices,
            referenced,
            topo_triangles: self.topo_triangles,
            components,
            edges: std::mem::take(&mut self.edges),
            non_manifold_vertices: None,
            degenerate: self.degenerate,
            duplicates: self.duplicates,
            geometry: std::mem::take(&mut self.geometry),
            bbox: h.bbox,
            peak_open: Some(self.peak_open as u64),
        };
        self.report = Some(assemble(s, f));
        self.uf = UnionFind::default();
        self.referenced = Vec::new();
        Ok(())
    }
}
