//! The in-memory checker: [`check_mesh`] composes every invariant's in-memory form.
//!
//! # Design
//!
//! Pass 1 walks the triangles in index order: well-formedness, degeneracy and the shared
//! per-triangle measurements, vertex use, connectivity, and each vertex's triangle count.
//! A vertex → triangle incidence table (compressed rows, `3F` u32 plus `V+1` offsets) is
//! then filled, and pass 2 visits each vertex once: it sorts the vertex's local edges
//! `(other end, direction, local triangle)`, which gives every edge's exact use counts (at
//! its smaller end, `edges.rs`), joins the local triangles that share an edge into fans
//! (`vertex_manifold.rs`) and lists the triangles whose smallest vertex this is for the
//! duplicate search (`duplicate.rs`). The findings are recorded in that order, which the
//! report's problem list keeps.

use super::components::UnionFind;
use super::degenerate::repeated_id;
use super::edges::{self, EdgeCounts};
use super::measure::{Geometry, centre};
use super::report::{MeshReport, Summary, assemble};
use super::unreferenced::Referenced;
use super::vertex_manifold::Fans;
use super::{Findings, ValidationError, duplicate, well_formed};
use crate::mesh::{Aabb, IndexedMesh, Point3, TriangleId, VertexId};

/// Checks every invariant of an in-memory mesh (see the module docs of `validate`).
pub fn check_mesh(mesh: &IndexedMesh) -> MeshReport {
    let mut f = Findings::default();
    let nv = mesh.positions.len();
    let nt = mesh.triangles.len();
    let mut bbox = Aabb::empty();
    let too_large = VertexId::new(nv as u64).is_err() || TriangleId::new(nt as u64).is_err();
    for (i, p) in mesh.positions.iter().enumerate() {
        if well_formed::finite(i as u32, *p, &mut f) {
            bbox.extend(*p);
        }
    }
    let mut s = full_summary(nv as u64, nt as u64, bbox);
    well_formed::non_empty(nt as u64, &mut f);
    if too_large {
        f.add(ValidationError::TooLarge {
            triangles: nt as u64,
        });
        return assemble(s, f);
    }
    // From here on, every vertex and triangle index fits u32 (checked just above).

    // Pass 1: indices, degeneracy, geometry, incidence counts, connectivity.
    let mut p1 = Pass1::new(nv);
    let mut topo = vec![false; nt];
    for (ti, t) in mesh.triangles.iter().enumerate() {
        topo[ti] = p1.triangle(
            ti as u64,
            *t,
            || t.map(|i| mesh.positions[i as usize]),
            &mut s,
            &mut f,
        );
    }
    let Pass1 {
        mut uf,
        degree,
        referenced,
    } = p1;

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
    let mut pass = VertexPass::default();
    for v in 0..nv as u32 {
        let tris = &inc[start[v as usize]..start[v as usize + 1]];
        pass.visit(
            v,
            tris.iter().map(|&ti| (ti, mesh.triangles[ti as usize])),
            &mut s,
            &mut f,
        );
    }
    s.non_manifold_vertices = Some(pass.non_manifold);

    let (used, components) = referenced.check(&mut uf, &mut f);
    s.referenced = used;
    s.components = components;
    assemble(s, f)
}

/// The empty summary of the full check of `nv` vertices and `nt` triangles in `bbox`.
pub(super) fn full_summary(nv: u64, nt: u64, bbox: Aabb) -> Summary {
    Summary {
        check: "full",
        triangles: nt,
        vertices: nv,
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
    }
}

/// Pass 1 at one triangle, shared by [`check_mesh`] and the bounded checker (`bounded.rs`):
/// ids in range, degeneracy, the measurements, vertex use, connectivity and the vertex
/// degrees of the incidence table.
#[derive(Debug)]
pub(super) struct Pass1 {
    pub uf: UnionFind,
    /// Non-degenerate triangles at each vertex (one spare entry at the end).
    pub degree: Vec<u32>,
    pub referenced: Referenced,
}

impl Pass1 {
    /// `nv` vertices (fits u32, checked by the caller).
    pub fn new(nv: usize) -> Self {
        Pass1 {
            uf: UnionFind::new(nv),
            degree: vec![0u32; nv + 1],
            referenced: Referenced::new(nv as u32),
        }
    }

    /// Triangle `ti` with ids `t`, its positions from `pos` (called only when the ids are in
    /// range). Returns true when it takes part in the topology (distinct ids in range).
    pub fn triangle(
        &mut self,
        ti: u64,
        t: [u32; 3],
        pos: impl FnOnce() -> [Point3; 3],
        s: &mut Summary,
        f: &mut Findings,
    ) -> bool {
        let nv = self.degree.len() - 1;
        if let Some(bad) = well_formed::bad_index(&t, nv) {
            f.add(ValidationError::IndexOutOfRange {
                triangle: ti,
                vertex: bad,
                vertices: nv as u64,
            });
            return false;
        }
        self.referenced.mark(t);
        if repeated_id(t) {
            s.degenerate += 1;
            f.add(ValidationError::DegenerateTriangle {
                triangle: ti,
                area: 0.0,
            });
            return false;
        }
        let p = pos();
        if let Some(area) = s.geometry.add(t, &p) {
            s.degenerate += 1;
            f.add(ValidationError::DegenerateTriangle { triangle: ti, area });
        }
        s.topo_triangles += 1;
        for &i in &t {
            self.degree[i as usize] += 1;
        }
        self.uf.join_triangle(t);
        true
    }
}

/// Pass 2 at one vertex, shared by [`check_mesh`] and the bounded checker
/// (`bounded.rs`): its local edges sorted, each edge classified at its smaller end, the fans
/// joined and the duplicates among the triangles whose smallest vertex it is.
#[derive(Debug, Default)]
pub(super) struct VertexPass {
    /// (other vertex, direction 0 = v→other / 1 = other→v, local triangle index)
    local: Vec<(u32, u8, u32)>,
    fans: Fans,
    dup: Vec<([u32; 2], u32)>,
    /// Vertices found to be pinches so far.
    pub non_manifold: u64,
}

impl VertexPass {
    /// Visits vertex `v` with its non-degenerate triangles `(index, ids)`, in index order.
    pub fn visit(
        &mut self,
        v: u32,
        tris: impl ExactSizeIterator<Item = (u32, [u32; 3])>,
        s: &mut Summary,
        f: &mut Findings,
    ) {
        let n = tris.len();
        if n == 0 {
            return;
        }
        self.local.clear();
        self.dup.clear();
        for (li, (ti, t)) in tris.enumerate() {
            let k = if t[0] == v {
                0
            } else if t[1] == v {
                1
            } else {
                2
            };
            let a = t[(k + 1) % 3];
            let b = t[(k + 2) % 3];
            self.local.push((a, 0, li as u32));
            self.local.push((b, 1, li as u32));
            if t[0].min(t[1]).min(t[2]) == v {
                self.dup.push(([a.min(b), a.max(b)], ti));
            }
        }
        let local = &mut self.local;
        local.sort_unstable();
        self.fans.start(n as u32);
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
                self.fans.join(local[i].2, local[j].2);
                j += 1;
            }
            if v < u {
                s.edges.edges += 1;
                edges::classify(v, u, out, inn, &mut s.edges, f);
            }
            i = j;
        }
        if self.fans.finish(v, f) {
            self.non_manifold += 1;
        }
        s.duplicates += duplicate::find_in_fan(&mut self.dup, f);
    }
}
