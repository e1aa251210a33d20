//! The rim: the region between the outline polygon, the boundary of the union of interior
//! cells, and the rim holes, triangulated once by a constrained Delaunay triangulation
//! (spade). Collecting the constraints visits the rows' boundary cells only, O(perimeter).
//!
//! The constraint edges are exactly those boundaries, so the triangulation conforms to the
//! cells' corner vertices; faces are classified inside or outside by flood fill, flipping side
//! at every constraint edge. Its size is O(perimeter).

use std::collections::HashMap;

use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use super::{Plate, VRef};
use crate::geometry::GeometryError;

impl Plate {
    /// Triangulates the rim with a constrained Delaunay triangulation and keeps its faces.
    pub(super) fn triangulate_rim(&mut self) -> Result<(), GeometryError> {
        let lat = self.layout.lattice;
        let s = self.sides();
        let mut index: HashMap<VRef, usize> = HashMap::new();
        let mut refs: Vec<VRef> = Vec::new();
        let mut points: Vec<Point2<f64>> = Vec::new();
        let mut edges: Vec<(VRef, VRef)> = Vec::new();
        let n_o = self.outline.vertices().len();
        for k in 0..n_o {
            edges.push((VRef::Outline(k), VRef::Outline((k + 1) % n_o)));
        }
        for r in 0..self.rim_holes.len() {
            for k in 0..s {
                edges.push((VRef::RimHole(r, k), VRef::RimHole(r, (k + 1) % s)));
            }
        }
        for row in &self.layout.rows {
            let Some((c0, c1)) = row.interior else {
                continue;
            };
            // Only cells with a side on the boundary of the interior union push edges: across
            // side k the neighbours of the run are a shifted run of the neighbouring row, so
            // those cells are a prefix `c0..=pre` and a suffix `suf..=c1` of the run. Visiting
            // just them (in the same order) costs O(perimeter), not O(holes).
            let (mut pre, mut suf) = (c0 - 1, c1 + 1);
            for k in 0..s {
                let (ni, nj) = lat.neighbour(c0, row.j, k);
                let di = ni - c0;
                match self.layout.row(nj).and_then(|r| r.interior) {
                    Some((a, b)) => {
                        pre = pre.max((a - di - 1).min(c1));
                        suf = suf.min((b - di + 1).max(c0));
                    }
                    None => pre = c1,
                }
            }
            for i in (c0..=pre).chain((pre + 1).max(suf)..=c1) {
                for k in 0..s {
                    let (ni, nj) = lat.neighbour(i, row.j, k);
                    if !self.layout.is_interior(ni, nj) {
                        edges.push((
                            VRef::Corner(lat.corner_key(i, row.j, k)),
                            VRef::Corner(lat.corner_key(i, row.j, (k + 1) % s)),
                        ));
                    }
                }
            }
        }
        let mut constraints = Vec::with_capacity(edges.len());
        for &(a, b) in &edges {
            let mut id = |v: VRef| {
                *index.entry(v).or_insert_with(|| {
                    let p = self.pos2(v);
                    points.push(Point2::new(p[0], p[1]));
                    refs.push(v);
                    refs.len() - 1
                })
            };
            constraints.push([id(a), id(b)]);
        }
        // Bulk loading sorts the points spatially before inserting them: inserting the
        // boundaries one after the other (the outline first, then the cell block's ends,
        // alternating between the far left and the far right of every row) made the rim
        // O(rows × columns) through long walks and cascades of flips.
        let n_points = points.len();
        let mut conflict = None;
        let cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
            ConstrainedDelaunayTriangulation::try_bulk_load_cdt(points, constraints, |e| {
                conflict.get_or_insert(e);
            })
            .map_err(|e| GeometryError::Triangulation(format!("{e:?}")))?;
        if cdt.num_vertices() != n_points {
            return Err(GeometryError::Triangulation(format!(
                "{} of the {n_points} rim vertices coincide with others",
                n_points - cdt.num_vertices()
            )));
        }
        if let Some([a, b]) = conflict {
            return Err(GeometryError::Triangulation(format!(
                "rim constraint {:?}–{:?} crosses another boundary",
                refs[a], refs[b]
            )));
        }
        // Faces touching the convex hull (the outline) are rim; crossing a constraint edge
        // flips between rim and not-rim.
        let rim = crate::geometry::cdt::inside_faces(&cdt)
            .map_err(|e| GeometryError::Triangulation(format!("rim: {e}")))?;
        let mut faces = Vec::new();
        for face in cdt.inner_faces() {
            if rim[face.fix().index()] {
                let v = face.vertices().map(|v| refs[v.fix().index()]);
                faces.push(v);
            }
        }
        self.rim_faces = faces;
        Ok(())
    }
}
