//! The streaming checker: [`StreamValidator`] composes every invariant's streaming form.
//!
//! # Design
//!
//! A [`MeshSink`] that sees each vertex and triangle once, in the producer's order, and
//! keeps only the edge frontier (`edges.rs`), the union–find parents (`components.rs`) and
//! the vertex-use bit set (`unreferenced.rs`). Per triangle it marks the ids, rejects
//! repeated ids (`degenerate.rs`), measures the triangle (`measure.rs`), records its three
//! edges and joins its vertices. `finish` classifies the edges left in the frontier, walks
//! the vertices once and assembles the report (`report.rs`). What this cannot see is listed
//! in the module docs of `validate`.

use super::components::UnionFind;
use super::degenerate::repeated_id;
use super::edges::{self, EdgeCounts, Frontier};
use super::measure::{Geometry, centre};
use super::report::{MeshReport, Summary, assemble};
use super::unreferenced::Referenced;
use super::{Findings, ValidationError, well_formed};
use crate::mesh::{Aabb, MeshError, MeshHeader, MeshSink, Point3, VertexId};

/// Bounded-memory streaming validator (see the module docs of `validate` for what it can
/// and cannot see).
///
/// Feed it as a [`MeshSink`] (typically through [`Tee`](crate::mesh::Tee) beside a writer);
/// after `finish`, [`StreamValidator::report`] gives the [`MeshReport`].
#[derive(Debug, Default)]
pub struct StreamValidator {
    header: Option<MeshHeader>,
    frontier: Frontier,
    uf: UnionFind,
    referenced: Referenced,
    next_vertex: u64,
    seen_bbox: Option<Aabb>,
    triangles: u64,
    topo_triangles: u64,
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
        self.frontier.len()
    }
}

impl MeshSink for StreamValidator {
    fn begin(&mut self, h: &MeshHeader) -> Result<(), MeshError> {
        if self.header.is_some() {
            return Err(MeshError::Protocol(
                "StreamValidator: begin called twice".into(),
            ));
        }
        // Every id below `h.vertices` must fit u32.
        let n = match VertexId::new(h.vertices) {
            Ok(n) => n.get(),
            Err(_) => {
                return Err(MeshError::Protocol(format!(
                    "StreamValidator: {} vertices do not fit u32 ids",
                    h.vertices
                )));
            }
        };
        self.header = Some(*h);
        self.uf = UnionFind::new(n as usize);
        self.referenced = Referenced::new(n);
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
        if well_formed::finite(id, p, &mut self.findings) {
            self.seen_bbox.get_or_insert_with(Aabb::empty).extend(p);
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
        self.referenced.mark(t);
        if repeated_id(t) {
            self.degenerate += 1;
            self.findings.add(ValidationError::DegenerateTriangle {
                triangle: ti,
                area: 0.0,
            });
            return Ok(());
        }
        if let Some(area) = self.geometry.add(t, &p) {
            self.degenerate += 1;
            self.findings
                .add(ValidationError::DegenerateTriangle { triangle: ti, area });
        }
        self.topo_triangles += 1;
        let d0 = self.frontier.use_edge(t[0], t[1], t[2], ti);
        let d1 = self.frontier.use_edge(t[1], t[2], t[0], ti);
        let d2 = self.frontier.use_edge(t[2], t[0], t[1], ti);
        if let Some(first) = d0.or(d1).or(d2) {
            self.duplicates += 1;
            self.findings.add(ValidationError::DuplicateTriangle {
                triangle: ti,
                first,
            });
        }
        self.uf.join_triangle(t);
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
        well_formed::non_empty(h.triangles, &mut f);
        let mut counts = EdgeCounts {
            edges: self.frontier.paired,
            ..EdgeCounts::default()
        };
        for (lo, hi, st) in self.frontier.drain_sorted() {
            counts.edges += 1;
            edges::classify(
                lo,
                hi,
                u32::from(st.fwd),
                u32::from(st.rev),
                &mut counts,
                &mut f,
            );
        }
        let (referenced, components) = self.referenced.check(&mut self.uf, &mut f);
        let s = Summary {
            check: "stream",
            triangles: self.triangles,
            vertices: h.vertices,
            referenced,
            topo_triangles: self.topo_triangles,
            components,
            edges: counts,
            non_manifold_vertices: None,
            degenerate: self.degenerate,
            duplicates: self.duplicates,
            geometry: std::mem::take(&mut self.geometry),
            bbox: h.bbox,
            peak_open: Some(self.frontier.peak() as u64),
        };
        self.report = Some(assemble(s, f));
        self.uf = UnionFind::default();
        self.referenced = Referenced::default();
        Ok(())
    }
}
