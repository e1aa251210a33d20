//! Per-triangle measurements shared by several invariants: signed volume (`volume.rs`),
//! area and near-degeneracy (`degenerate.rs`), and edge lengths (`sliver.rs`).
//!
//! # Design
//!
//! Both checkers call [`Geometry::add`] once per triangle with a repeated-id-free vertex
//! triple. It reads the three positions once and feeds every quantity from the same
//! differences, so splitting the invariants into files costs the hot loop nothing; each
//! accumulator and threshold is defined in its invariant's file.

use super::degenerate;
use super::sliver::ShortestEdgeTracker;
use super::volume::{Neumaier, signed_tetra};
use crate::mesh::{Aabb, Point3};

/// Running sums over the triangles seen so far.
#[derive(Debug, Default)]
pub(super) struct Geometry {
    /// Reference point for the signed tetrahedra (bounding-box centre).
    pub centre: Point3,
    /// Signed volume, mm³.
    pub volume: Neumaier,
    /// Area, mm².
    pub area: Neumaier,
    /// The shortest edge so far.
    pub shortest: ShortestEdgeTracker,
}

impl Geometry {
    /// Adds triangle `ids` at positions `p`; returns `Some(area)` when it is near-degenerate.
    #[inline]
    pub fn add(&mut self, ids: [u32; 3], p: &[Point3; 3]) -> Option<f64> {
        self.volume.add(signed_tetra(self.centre, p));
        let e0 = sub(p[1], p[0]);
        let e1 = sub(p[2], p[0]);
        let e2 = sub(p[2], p[1]);
        let n = cross(e0, e1);
        let area = 0.5 * dot(n, n).sqrt();
        self.area.add(area);
        let l = [dot(e0, e0), dot(e1, e1), dot(e2, e2)];
        self.shortest.add(ids, l);
        let longest2 = l[0].max(l[1]).max(l[2]);
        degenerate::near_degenerate(area, longest2).then_some(area)
    }
}

#[inline]
pub(super) fn sub(a: Point3, b: Point3) -> Point3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub(super) fn cross(a: Point3, b: Point3) -> Point3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
pub(super) fn dot(a: Point3, b: Point3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Centre of a box (the origin for an empty one).
pub(super) fn centre(b: &Aabb) -> Point3 {
    if b.is_empty() {
        [0.0; 3]
    } else {
        [0, 1, 2].map(|k| 0.5 * (b.min[k] + b.max[k]))
    }
}

/// A box as `[min, max]` (zeros for an empty one).
pub(super) fn bbox_array(b: &Aabb) -> [[f64; 3]; 2] {
    if b.is_empty() {
        [[0.0; 3]; 2]
    } else {
        [b.min, b.max]
    }
}
