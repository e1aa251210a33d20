//! The film as a watertight solid with its slits cut through, built directly (no booleans).
//!
//! # Construction
//!
//! 1. One constrained Delaunay triangulation (spade) of the film face: its vertices are the
//!    four outline corners and every slit vertex; its constraint edges are the outline and
//!    every slit boundary. The face is the region inside the outline and outside every slit;
//!    triangles are classified by flood fill from the convex hull (= the outline), flipping
//!    side at every constraint edge.
//! 2. The face is extruded: the top face (z = t) with the triangles counter-clockwise seen
//!    from +z, the bottom face (z = 0) reversed, and one wall quad (two triangles) per boundary
//!    edge — outline traversed counter-clockwise, slits clockwise, so that every wall faces out
//!    of the material.
//!
//! Top and bottom share the face's vertices and the walls share the boundary's, so the mesh
//! is conforming by construction: V = 2·n, F = 2·f + 2·n with n the face's vertices and f its
//! triangles. It is a closed, oriented 2-manifold of genus = number of slits.
//!
//! Vertex ids: top layer `0..n` (outline corners, then the slits in order), bottom layer
//! `n..2n` in the same order.

use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use super::LcError;
use super::cut::{P2, Sheet};
use crate::mesh::IndexedMesh;

/// Triangulates the film face: its vertices (outline corners, then slit vertices) and its
/// triangles (counter-clockwise, indices into the vertices).
pub fn triangulate_face(sheet: &Sheet) -> Result<(Vec<P2>, Vec<[u32; 3]>), LcError> {
    let mut pts: Vec<P2> = sheet.outline.to_vec();
    let mut loops: Vec<(usize, usize)> = vec![(0, 4)];
    for s in &sheet.slits {
        loops.push((pts.len(), s.polygon.len()));
        pts.extend_from_slice(&s.polygon);
    }
    let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
        ConstrainedDelaunayTriangulation::new();
    let mut handles = Vec::with_capacity(pts.len());
    for (i, p) in pts.iter().enumerate() {
        let h = cdt
            .insert(Point2::new(p[0], p[1]))
            .map_err(|e| LcError::Triangulation(format!("{e:?} at {p:?}")))?;
        if h.index() != i {
            return Err(LcError::Triangulation(format!(
                "two cut vertices coincide at {p:?}"
            )));
        }
        handles.push(h);
    }
    for &(start, len) in &loops {
        for i in 0..len {
            let (a, b) = (handles[start + i], handles[start + (i + 1) % len]);
            if cdt.try_add_constraint(a, b).is_empty() && !cdt.exists_constraint(a, b) {
                return Err(LcError::Triangulation(format!(
                    "cut edge {:?}–{:?} crosses another cut",
                    pts[start + i],
                    pts[start + (i + 1) % len]
                )));
            }
        }
    }
    let inside = crate::geometry::cdt::inside_faces(&cdt)
        .map_err(|e| LcError::Triangulation(format!("film face: {e}")))?;
    let tris = cdt
        .inner_faces()
        .filter(|face| inside[face.fix().index()])
        .map(|face| face.vertices().map(|v| v.fix().index() as u32))
        .collect();
    Ok((pts, tris))
}

/// The film solid, z ∈ [0, thickness], millimetres.
pub fn film_mesh(sheet: &Sheet, thickness: f64) -> Result<IndexedMesh, LcError> {
    let (pts, tris) = triangulate_face(sheet)?;
    let n = pts.len() as u32;
    let mut positions: Vec<[f64; 3]> = pts.iter().map(|p| [p[0], p[1], thickness]).collect();
    positions.extend(pts.iter().map(|p| [p[0], p[1], 0.0]));
    let mut triangles = Vec::with_capacity(2 * tris.len() + 2 * pts.len());
    for t in &tris {
        triangles.push(*t);
    }
    for t in &tris {
        triangles.push([t[0] + n, t[2] + n, t[1] + n]);
    }
    // Walls: outline counter-clockwise, slits (stored counter-clockwise) traversed backwards.
    let mut walls = |ring: Vec<u32>| {
        for i in 0..ring.len() {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            triangles.push([a + n, b + n, b]);
            triangles.push([a + n, b, a]);
        }
    };
    walls((0..4).collect());
    let mut start = 4u32;
    for s in &sheet.slits {
        let len = s.polygon.len() as u32;
        walls((start..start + len).rev().collect());
        start += len;
    }
    Ok(IndexedMesh {
        positions,
        triangles,
    })
}
