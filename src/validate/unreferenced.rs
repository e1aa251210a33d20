//! Invariant: every vertex is used by some triangle.
//!
//! # Design
//!
//! A stray vertex is harmless to a slicer but is a sign of a generator bug (an id counted
//! but never connected), and it changes χ. Both checkers mark the ids of every triangle in
//! one bit set over the vertex ids ([`Referenced`], V/8 bytes: the streaming validator's
//! memory bound allows it) and walk it once at the end ([`Referenced::check`]), which also
//! counts the components among the referenced vertices (`components.rs`).

use super::components::UnionFind;
use super::{Findings, ValidationError};

/// One bit per vertex id: used by a triangle.
#[derive(Debug, Default)]
pub(super) struct Referenced {
    bits: Vec<u64>,
    n: u32,
}

impl Referenced {
    /// `n` unused vertices.
    pub fn new(n: u32) -> Self {
        Referenced {
            bits: vec![0u64; (n as usize).div_ceil(64)],
            n,
        }
    }

    /// Marks the three ids of a triangle (all `< n`).
    #[inline]
    pub fn mark(&mut self, t: [u32; 3]) {
        for i in t {
            self.bits[(i / 64) as usize] |= 1u64 << (i % 64);
        }
    }

    /// True when `v` is used.
    #[inline]
    pub fn get(&self, v: u32) -> bool {
        self.bits[(v / 64) as usize] & (1u64 << (v % 64)) != 0
    }

    /// Records [`ValidationError::UnreferencedVertex`] for every unused vertex; returns the
    /// number of used vertices and the number of components among them (roots of `uf`).
    pub fn check(&self, uf: &mut UnionFind, f: &mut Findings) -> (u64, u64) {
        let (mut used, mut components) = (0u64, 0u64);
        for v in 0..self.n {
            if self.get(v) {
                used += 1;
                if uf.is_root(v) {
                    components += 1;
                }
            } else {
                f.add(ValidationError::UnreferencedVertex { vertex: v });
            }
        }
        (used, components)
    }
}

#[cfg(test)]
mod tests {
    use super::super::testmesh::{both, unit_cube};
    use super::super::{Expect, ValidationError};

    #[test]
    fn every_cube_vertex_is_used() {
        for r in both(&unit_cube()) {
            assert_eq!(r.unreferenced_vertices, 0);
            assert_eq!(r.verify(&Expect::default()), Ok(()));
        }
    }

    #[test]
    fn a_stray_vertex_is_reported() {
        let mut m = unit_cube();
        m.positions.push([0.5, 0.5, 0.5]);
        for r in both(&m) {
            assert_eq!(r.vertices, 9);
            assert_eq!(r.unreferenced_vertices, 1);
            // The stray vertex takes no part in χ: still 8 − 18 + 12 = 2.
            assert_eq!(r.genus, Some(0));
            assert_eq!(
                r.verify(&Expect::default()),
                Err(ValidationError::UnreferencedVertex { vertex: 8 })
            );
        }
    }
}
