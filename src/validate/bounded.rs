//! The full check in bounded memory: [`BoundedCheck`] gives exactly [`check_mesh`]'s
//! report for a mesh that is never held, fed twice by its caller.
//!
//! # Design
//!
//! [`check_mesh`] needs the triangles twice: pass 1 in index order (ids, degeneracy,
//! measurements, vertex use, connectivity, degrees) and pass 2 vertex by vertex over an
//! incidence table of `3F` entries. Here pass 1 is fed one triangle at a time
//! ([`BoundedCheck::triangle`]) and keeps only per-vertex arrays (union–find parents, degrees,
//! the use bit set: 8⅛ bytes per vertex). Pass 2 is cut into vertex ranges whose incidence
//! (12 bytes per entry: triangle index and the other two ids) fits the caller's budget
//! ([`BoundedCheck::ranges`]); for each range the caller replays the triangles' ids in index
//! order ([`BoundedCheck::vertex_range`]), the range's incidence is filled from them and every
//! vertex of the range is visited by the same code as in [`check_mesh`] (`full.rs`'s
//! `Pass1` and `VertexPass`). Ranges ascend, so the findings arrive in the same order and the
//! report is identical, problem list included.
//!
//! Positions are not kept: the caller passes each triangle's positions with it, and the
//! bounding box (whose centre the volume sum is taken from) up front, so every position
//! must be finite (the caller's reader refuses others; binary STL does).
//!
//! Where the triangles come from (a file read twice, spilled ids on disk) is the caller's:
//! this layer does no I/O.
//!
//! [`check_mesh`]: super::check_mesh

use std::ops::Range;

use super::full::{Pass1, VertexPass, full_summary};
use super::report::{MeshReport, Summary, assemble};
use super::{Findings, ValidationError, well_formed};
use crate::mesh::{Aabb, Point3, TriangleId, VertexId};

/// Bytes of pass-2 incidence per entry (triangle index and the two other ids, u32 each).
pub const INCIDENCE_BYTES: usize = 12;

/// The full check of a mesh fed in two passes (see the module docs).
pub struct BoundedCheck {
    s: Summary,
    f: Findings,
    p1: Option<Pass1>,
    next: u64,
    pass: VertexPass,
    done_to: u32,
}

impl BoundedCheck {
    /// A check of `vertices` vertices (all finite, inside `bbox`) and `triangles`
    /// triangles. A mesh too large for u32 ids is reported as such at once (feed nothing).
    pub fn new(vertices: u64, triangles: u64, bbox: Aabb) -> Self {
        let mut f = Findings::default();
        let s = full_summary(vertices, triangles, bbox);
        well_formed::non_empty(triangles, &mut f);
        let fits = VertexId::new(vertices).is_ok() && TriangleId::new(triangles).is_ok();
        if !fits {
            f.add(ValidationError::TooLarge { triangles });
        }
        BoundedCheck {
            s,
            f,
            p1: fits.then(|| Pass1::new(vertices as usize)),
            next: 0,
            pass: VertexPass::default(),
            done_to: 0,
        }
    }

    /// Pass 1: the next triangle, in index order, with its ids and positions.
    pub fn triangle(&mut self, t: [u32; 3], p: [Point3; 3]) {
        if let Some(p1) = self.p1.as_mut() {
            p1.triangle(self.next, t, || p, &mut self.s, &mut self.f);
        }
        self.next += 1;
    }

    /// The vertex ranges of pass 2, ascending, each with at most `budget` bytes of
    /// incidence (a vertex of more is a range of its own). Empty when the mesh is too large.
    pub fn ranges(&self, budget: usize) -> Vec<Range<u32>> {
        match &self.p1 {
            Some(p1) => plan_ranges(&p1.degree[..p1.degree.len() - 1], budget),
            None => Vec::new(),
        }
    }

    /// Pass 2 over the vertices of `r`: the ranges must be visited in order and cover the
    /// vertices without gaps (those of [`BoundedCheck::ranges`], or of [`plan_ranges`] over
    /// bounds of the degrees). `tris` replays, in index order, `(index, ids)` of at least every
    /// triangle with a vertex in `r` (others are ignored).
    pub fn vertex_range(&mut self, r: Range<u32>, tris: impl Iterator<Item = (u32, [u32; 3])>) {
        let Some(p1) = &self.p1 else { return };
        debug_assert_eq!(r.start, self.done_to, "ranges in order");
        let nv = p1.degree.len() - 1;
        let (lo, n) = (r.start as usize, r.len());
        let mut start = vec![0usize; n + 1];
        for k in 0..n {
            start[k + 1] = start[k] + p1.degree[lo + k] as usize;
        }
        let mut fill = start[..n].to_vec();
        // (triangle, the ids after this vertex in the triangle's order): the triangle rotated
        // to start at the vertex, which is all `VertexPass` reads.
        let mut inc = vec![(0u32, [0u32; 2]); start[n]];
        for (ti, t) in tris {
            // The triangles pass 1 counted: ids in range and distinct.
            if well_formed::bad_index(&t, nv).is_some() || super::degenerate::repeated_id(t) {
                continue;
            }
            for (c, &i) in t.iter().enumerate() {
                if r.contains(&i) {
                    let k = i as usize - lo;
                    inc[fill[k]] = (ti, [t[(c + 1) % 3], t[(c + 2) % 3]]);
                    fill[k] += 1;
                }
            }
        }
        for k in 0..n {
            let v = (lo + k) as u32;
            let tris = inc[start[k]..start[k + 1]]
                .iter()
                .map(|&(ti, [a, b])| (ti, [v, a, b]));
            self.pass.visit(v, tris, &mut self.s, &mut self.f);
        }
        self.done_to = r.end;
    }

    /// The report, once every vertex has been visited.
    pub fn finish(mut self) -> MeshReport {
        if let Some(p1) = self.p1.as_mut() {
            self.s.non_manifold_vertices = Some(self.pass.non_manifold);
            let (used, components) = p1.referenced.check(&mut p1.uf, &mut self.f);
            self.s.referenced = used;
            self.s.components = components;
        }
        assemble(self.s, self.f)
    }
}

/// Vertex ranges, ascending and covering `0..degrees.len()`, each with at most `budget`
/// bytes of incidence for vertices of `degrees` triangles (a vertex of more is a range of
/// its own).
pub fn plan_ranges(degrees: &[u32], budget: usize) -> Vec<Range<u32>> {
    let per = (budget / INCIDENCE_BYTES).max(1) as u64;
    let nv = degrees.len() as u32;
    let mut out = Vec::new();
    let (mut lo, mut load) = (0u32, 0u64);
    for (v, &d) in degrees.iter().enumerate() {
        let v = v as u32;
        let d = u64::from(d);
        if v > lo && load + d > per {
            out.push(lo..v);
            (lo, load) = (v, 0);
        }
        load += d;
    }
    if nv > lo {
        out.push(lo..nv);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::check_mesh;
    use super::super::testmesh::unit_cube;
    use super::*;
    use crate::mesh::IndexedMesh;

    /// The bounded check of `m` with a pass-2 budget of `budget` bytes.
    fn bounded(m: &IndexedMesh, budget: usize) -> (MeshReport, usize) {
        let mut bbox = Aabb::empty();
        m.positions.iter().for_each(|&p| bbox.extend(p));
        let mut c = BoundedCheck::new(m.positions.len() as u64, m.triangles.len() as u64, bbox);
        for t in &m.triangles {
            let p = t.map(|i| m.positions.get(i as usize).copied().unwrap_or([0.0; 3]));
            c.triangle(*t, p);
        }
        let ranges = c.ranges(budget);
        let n = ranges.len();
        for r in ranges {
            c.vertex_range(
                r,
                m.triangles.iter().enumerate().map(|(i, t)| (i as u32, *t)),
            );
        }
        (c.finish(), n)
    }

    #[test]
    fn same_report_as_check_mesh_in_one_or_many_ranges() {
        let good = unit_cube();
        let mut flipped = unit_cube();
        flipped.triangles[2].swap(0, 1);
        let mut dup = unit_cube();
        dup.triangles.push(dup.triangles[4]);
        let mut bad = unit_cube();
        bad.triangles[3] = [0, 1, 8];
        let mut degenerate = unit_cube();
        degenerate.triangles[7] = [2, 2, 5];
        for m in [good, flipped, dup, bad, degenerate] {
            let full = check_mesh(&m);
            let (one, n1) = bounded(&m, 1 << 20);
            assert_eq!(n1, 1);
            assert_eq!(one, full);
            // One entry's bytes: a range per vertex.
            let (many, n) = bounded(&m, INCIDENCE_BYTES);
            assert_eq!(n, 8);
            assert_eq!(many, full);
        }
    }
}
