//! Invariant: around every vertex the triangles form one fan (no "bow tie" pinch).
//!
//! # Design
//!
//! *In memory* (`full.rs`), the triangles around each vertex are joined whenever they share
//! one of its edges ([`Fans`]); more than one resulting fan is
//! [`ValidationError::NonManifoldVertex`], naming the vertex.
//!
//! *Streaming*, a pinch cannot be seen locally without keeping every vertex's triangles.
//! It shows in the Euler characteristic instead: each pinch of two fans adds one to χ, and
//! closed orientable components satisfy `2C − χ = 2g ≥ 0, even`. [`euler_possible`] rejects
//! an odd or negative `2C − χ` ([`ValidationError::ImpossibleEuler`]); an even number of
//! pinches can pass as a lower genus, which the expected genus (`genus.rs`) then catches.
//! The Euler test runs in both checkers, after the edge invariants have passed.

use super::components::UnionFind;
use super::{Findings, ValidationError};

/// The fans around one vertex: a union–find over its local triangle indices.
#[derive(Debug, Default)]
pub(super) struct Fans {
    uf: UnionFind,
}

impl Fans {
    /// Starts a vertex with `n` triangles, each its own fan.
    pub fn start(&mut self, n: u32) {
        self.uf.reset(n);
    }

    /// Local triangles `a` and `b` share an edge at the vertex.
    #[inline]
    pub fn join(&mut self, a: u32, b: u32) {
        self.uf.union(a, b);
    }

    /// Counts the fans; records [`ValidationError::NonManifoldVertex`] for `vertex` if there
    /// are several. Returns true when the vertex is a pinch.
    pub fn finish(&mut self, vertex: u32, f: &mut Findings) -> bool {
        let n = self.uf.parent.len() as u32;
        let fans = (0..n).filter(|&li| self.uf.is_root(li)).count() as u32;
        if fans > 1 {
            f.add(ValidationError::NonManifoldVertex { vertex, fans });
            true
        } else {
            false
        }
    }
}

/// Streaming (and final) form: true when `χ` and `C` are possible for closed orientable
/// surfaces; otherwise records [`ValidationError::ImpossibleEuler`].
pub(super) fn euler_possible(chi: i64, components: u64, f: &mut Findings) -> bool {
    let twice_genus = 2 * components as i64 - chi;
    if twice_genus >= 0 && twice_genus % 2 == 0 {
        true
    } else {
        f.add(ValidationError::ImpossibleEuler {
            euler_characteristic: chi,
            components,
        });
        false
    }
}

#[cfg(test)]
mod tests {
    use super::super::testmesh::{both, cube, torus, unit_cube};
    use super::super::{Expect, ValidationError};
    use crate::mesh::IndexedMesh;

    /// Two unit cubes touching at one corner, sharing that vertex (id 7 of the first =
    /// corner 0 of the second): V = 15, E = 36, F = 24, χ = 3, C = 1.
    fn cubes_sharing_a_vertex() -> IndexedMesh {
        let mut m = unit_cube();
        let b = cube([1.0; 3], 1.0);
        m.positions.extend(b.positions.iter().skip(1).copied());
        let map = |i: u32| if i == 0 { 7 } else { i + 7 };
        m.triangles.extend(b.triangles.iter().map(|t| t.map(map)));
        m
    }

    #[test]
    fn manifold_vertices_pass() {
        for m in [unit_cube(), torus(4, 4)] {
            let [full, stream] = both(&m);
            assert_eq!(full.non_manifold_vertices, Some(0));
            assert_eq!(stream.non_manifold_vertices, None);
            for r in [full, stream] {
                assert!(r.manifold);
                assert_eq!(r.verify(&Expect::default()), Ok(()));
            }
        }
    }

    #[test]
    fn a_pinched_vertex_fails_in_both_forms() {
        let m = cubes_sharing_a_vertex();
        let [full, stream] = both(&m);
        assert_eq!(full.non_manifold_vertices, Some(1));
        assert_eq!(
            full.verify(&Expect::default()),
            Err(ValidationError::NonManifoldVertex { vertex: 7, fans: 2 })
        );
        // 2C − χ = 2 − 3 = −1: impossible for a closed orientable surface.
        assert_eq!(stream.euler_characteristic, 3);
        assert!(!stream.manifold);
        assert_eq!(
            stream.verify(&Expect::default()),
            Err(ValidationError::ImpossibleEuler {
                euler_characteristic: 3,
                components: 1
            })
        );
    }
}
