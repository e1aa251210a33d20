//! The [`MeshReport`] both checkers produce, and the composition of the invariants into it.
//!
//! # Design
//!
//! Each checker gathers a `Summary` (counts and sums) and its `Findings` (every problem,
//! in the order found); [`assemble`] derives the flags (`watertight`, `oriented`,
//! `manifold`), runs the checks that need the totals (Euler characteristic, outward
//! orientation, components) and builds the report. [`MeshReport::verify`] then returns the
//! first failed invariant in a fixed order (`ValidationError::rank`), followed by the
//! expectations (genus, volume) the caller passes; [`MeshReport::warnings`] the warnings.

use serde::Serialize;

use super::edges::EdgeCounts;
use super::measure::{Geometry, bbox_array};
use super::sliver::{self, ShortestEdge};
use super::{
    Expect, Findings, ValidationError, ValidationWarning, closed, components, genus, oriented,
    vertex_manifold, volume,
};
use crate::mesh::Aabb;

/// The result of checking a mesh (full or streaming); serialisable for `--json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshReport {
    /// `"full"` ([`check_mesh`](super::check_mesh)) or `"stream"`
    /// ([`StreamValidator`](super::StreamValidator)).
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
    /// The shortest edge among triangles with distinct ids (`None` without such triangles).
    /// Not serialised (yet): `summary.json` keeps its bytes; callers print it.
    #[serde(skip)]
    pub shortest_edge: Option<ShortestEdge>,
    /// The first [`MAX_PROBLEMS`](super::MAX_PROBLEMS) problems found, as text.
    pub problems: Vec<String>,
    /// How many problems were found in all.
    pub problem_count: u64,
    /// The first problem of each kind, for [`MeshReport::verify`].
    #[serde(skip)]
    first_of_kind: Vec<ValidationError>,
    /// The problems behind `problems`, for [`MeshReport::number_vertices_from`].
    #[serde(skip)]
    shown: Vec<ValidationError>,
}

impl MeshReport {
    /// The first failed invariant, in the order: empty / bad indices / non-finite
    /// positions, closed (open edges), manifold (duplicate triangles, non-manifold edges,
    /// non-manifold vertices or an impossible Euler characteristic), oriented, outward,
    /// connected, degenerate triangles, unreferenced vertices, then the expected genus and
    /// the expected volume (relative error `|V − V₀| / |V₀|`, absolute if `V₀ = 0`).
    /// Warnings ([`MeshReport::warnings`]) never fail.
    pub fn verify(&self, e: &Expect) -> Result<(), ValidationError> {
        if let Some(f) = self.first_of_kind.iter().min_by_key(|f| f.rank()) {
            return Err(f.clone());
        }
        e.check_figures(self.genus, self.volume_mm3)
    }

    /// The warnings under `e`: a [`ValidationWarning::Sliver`] when the shortest edge is
    /// shorter than `e.min_edge_mm`.
    pub fn warnings(&self, e: &Expect) -> Vec<ValidationWarning> {
        sliver::warning(self.shortest_edge, e).into_iter().collect()
    }

    /// True when every invariant holds (no expectation on genus or volume).
    pub fn is_valid(&self) -> bool {
        self.first_of_kind.is_empty()
    }

    /// Renumbers every vertex id the report cites (its problems, the failure
    /// [`MeshReport::verify`] returns, the shortest edge) as `id + first`: pass 1 for a
    /// format that numbers vertices from 1, as OBJ does, so that messages name the vertices
    /// as the file does. Counts and triangle indices are unchanged.
    pub fn number_vertices_from(&mut self, first: u32) {
        for e in self.shown.iter_mut().chain(self.first_of_kind.iter_mut()) {
            *e = e.clone().vertices_numbered_from(first);
        }
        self.problems = self.shown.iter().map(ToString::to_string).collect();
        if let Some(s) = self.shortest_edge.as_mut() {
            s.a = s.a.saturating_add(first);
            s.b = s.b.saturating_add(first);
        }
    }

    /// The first problem of each kind found (at most one per [`ValidationError`] variant).
    pub fn first_problems(&self) -> &[ValidationError] {
        &self.first_of_kind
    }
}

impl Expect {
    /// Compares a genus (`None`: undefined) and a volume in mm³ with the expected ones, as
    /// [`MeshReport::verify`] does after the invariants; also for totals over several
    /// meshes (the parts of a scene), whose genera and volumes add up.
    pub fn check_figures(
        &self,
        genus: Option<i64>,
        volume_mm3: f64,
    ) -> Result<(), ValidationError> {
        if let Some(expected) = self.genus {
            genus::check(expected, genus)?;
        }
        if let Some(expected) = self.volume_mm3 {
            volume::check(expected, volume_mm3, self.volume_rel_tol)?;
        }
        Ok(())
    }
}

/// Everything both checkers gather before the report is assembled.
pub(super) struct Summary {
    pub check: &'static str,
    pub triangles: u64,
    pub vertices: u64,
    pub referenced: u64,
    pub topo_triangles: u64,
    pub components: u64,
    pub edges: EdgeCounts,
    pub non_manifold_vertices: Option<u64>,
    pub degenerate: u64,
    pub duplicates: u64,
    pub geometry: Geometry,
    pub bbox: Aabb,
    pub peak_open: Option<u64>,
}

/// Derives the flags, runs the whole-mesh checks and builds the report.
pub(super) fn assemble(s: Summary, mut f: Findings) -> MeshReport {
    let chi = s.referenced as i64 - s.edges.edges as i64 + s.topo_triangles as i64;
    let watertight = closed::watertight(s.triangles, &s.edges);
    let oriented = oriented::consistent(&s.edges);
    let mut manifold =
        s.edges.non_manifold == 0 && s.duplicates == 0 && s.non_manifold_vertices.unwrap_or(0) == 0;
    let mut genus = None;
    if watertight && oriented && manifold {
        if vertex_manifold::euler_possible(chi, s.components, &mut f) {
            genus = genus::genus(chi, s.components);
        } else {
            manifold = false;
        }
    }
    let volume = s.geometry.volume.value();
    oriented::outward(watertight, oriented, volume, &mut f);
    components::check(s.components, &mut f);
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
        shortest_edge: s.geometry.shortest.get(),
        problems: f.shown.iter().map(ToString::to_string).collect(),
        problem_count: f.count,
        first_of_kind: f.first_of_kind,
        shown: f.shown,
    }
}
