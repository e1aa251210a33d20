//! The shortest edge, and the *sliver* warning when it is shorter than a given length.
//!
//! # Design
//!
//! A very short edge is not invalid, but it is fragile: tools that weld vertices by a
//! tolerance (trimesh merges positions within 1e-8 of the file's unit, i.e. 10 nm for a GLB
//! in metres) can collapse it and leave the surface open, and printers' slicers drop it.
//! Bent plates can carry such edges where a slicing plane passes nanometres from a vertex.
//!
//! Both checkers measure the three edges of every triangle with distinct ids in the shared
//! per-triangle pass (`measure.rs`) and keep the shortest ([`ShortestEdgeTracker`]): a
//! running minimum of squared lengths, first one wins on ties, so the full and the
//! streaming check agree for the same triangle order. The report carries it as
//! [`MeshReport::shortest_edge`](super::MeshReport::shortest_edge); given
//! [`Expect::min_edge_mm`](super::Expect::min_edge_mm), [`warning`] turns it into a
//! [`ValidationWarning::Sliver`] — a warning, never an error: the mesh stays valid.

use serde::Serialize;

use super::{Expect, ValidationWarning};

/// The shortest edge of a mesh.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShortestEdge {
    /// One end (the smaller id).
    pub a: u32,
    /// The other end.
    pub b: u32,
    /// Its length, mm.
    pub length_mm: f64,
}

/// Running minimum over edges (squared lengths).
#[derive(Debug, Clone, Copy)]
pub(super) struct ShortestEdgeTracker {
    len2: f64,
    ids: [u32; 2],
}

impl Default for ShortestEdgeTracker {
    fn default() -> Self {
        ShortestEdgeTracker {
            len2: f64::INFINITY,
            ids: [0, 0],
        }
    }
}

impl ShortestEdgeTracker {
    /// Adds the edges of triangle `t`: `l2` holds the squared lengths of `t0 – t1`,
    /// `t0 – t2` and `t1 – t2`.
    #[inline]
    pub fn add(&mut self, t: [u32; 3], l2: [f64; 3]) {
        let m = l2[0].min(l2[1]).min(l2[2]);
        if m < self.len2 {
            self.take(t, l2, m);
        }
    }

    #[cold]
    fn take(&mut self, t: [u32; 3], l2: [f64; 3], m: f64) {
        let (a, b) = if l2[0] == m {
            (t[0], t[1])
        } else if l2[1] == m {
            (t[0], t[2])
        } else {
            (t[1], t[2])
        };
        self.len2 = m;
        self.ids = [a.min(b), a.max(b)];
    }

    /// The shortest edge, if any edge was seen.
    pub fn get(&self) -> Option<ShortestEdge> {
        self.len2.is_finite().then(|| ShortestEdge {
            a: self.ids[0],
            b: self.ids[1],
            length_mm: self.len2.sqrt(),
        })
    }
}

/// The sliver warning for `shortest` under `e.min_edge_mm`, if it applies.
pub(super) fn warning(shortest: Option<ShortestEdge>, e: &Expect) -> Option<ValidationWarning> {
    let (min_edge_mm, s) = (e.min_edge_mm?, shortest?);
    (s.length_mm < min_edge_mm).then_some(ValidationWarning::Sliver {
        a: s.a,
        b: s.b,
        length_mm: s.length_mm,
        min_edge_mm,
    })
}

#[cfg(test)]
mod tests {
    use super::super::testmesh::{both, unit_cube};
    use super::super::{Expect, ValidationWarning};
    use super::ShortestEdge;

    fn min_edge(mm: f64) -> Expect {
        Expect {
            min_edge_mm: Some(mm),
            ..Expect::default()
        }
    }

    #[test]
    fn cube_edges_are_one_long_and_raise_no_warning() {
        for r in both(&unit_cube()) {
            // Sides 1, face diagonals √2: the shortest is a side; triangle 0 = [0, 2, 3]
            // has sides 0 – 2 and 2 – 3, and 0 – 2 comes first.
            assert_eq!(
                r.shortest_edge,
                Some(ShortestEdge {
                    a: 0,
                    b: 2,
                    length_mm: 1.0
                })
            );
            assert_eq!(r.warnings(&min_edge(1e-3)), vec![]);
            assert_eq!(r.warnings(&Expect::default()), vec![]);
        }
    }

    #[test]
    fn a_3_nm_edge_warns_but_stays_valid() {
        // Move vertex 7 (1, 1, 1) to within 3 nm of vertex 6 (0, 1, 1) along x: the
        // edge 6 – 7 is 3e-6 mm, the cube becomes a wedge-like solid, still closed and
        // oriented, and its faces keep non-zero area.
        let mut m = unit_cube();
        m.positions[7] = [3e-6, 1.0, 1.0];
        for r in both(&m) {
            let s = r.shortest_edge.expect("edges");
            assert_eq!((s.a, s.b), (6, 7), "{} check", r.check);
            assert!((s.length_mm - 3e-6).abs() < 1e-15, "{}", s.length_mm);
            assert_eq!(
                r.warnings(&min_edge(1e-5)),
                vec![ValidationWarning::Sliver {
                    a: 6,
                    b: 7,
                    length_mm: s.length_mm,
                    min_edge_mm: 1e-5
                }]
            );
            assert_eq!(r.warnings(&min_edge(1e-6)), vec![]);
            // A warning, not an error.
            assert_eq!(r.verify(&min_edge(1e-5)), Ok(()), "{:?}", r.problems);
        }
    }

    #[test]
    fn empty_mesh_has_no_shortest_edge() {
        for r in both(&crate::mesh::IndexedMesh::default()) {
            assert_eq!(r.shortest_edge, None);
            assert_eq!(r.warnings(&min_edge(1.0)), vec![]);
        }
    }
}
