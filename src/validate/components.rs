//! Invariant: the mesh is one connected piece.
//!
//! # Design
//!
//! Vertices are joined by the triangles that use them in a union–find over `u32` ids (path
//! halving, the smaller root wins so the result is deterministic). Both checkers feed every
//! non-degenerate triangle to the same structure ([`UnionFind::join_triangle`]) and count
//! the roots among referenced vertices at the end; the in-memory one allocates it for the
//! whole mesh, the streaming one from the announced vertex count (4 bytes per vertex).
//! More than one component is [`ValidationError::Disconnected`] ([`check`]).

use super::{Findings, ValidationError};

/// Union–find with path halving over `u32` ids.
#[derive(Debug, Default)]
pub(super) struct UnionFind {
    pub parent: Vec<u32>,
}

impl UnionFind {
    /// `n` singletons.
    pub fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n as u32).collect(),
        }
    }

    /// Resets to `n` singletons, keeping the allocation.
    pub fn reset(&mut self, n: u32) {
        self.parent.clear();
        self.parent.extend(0..n);
    }

    /// Root of `x`.
    #[inline]
    pub fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let g = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = g;
            x = g;
        }
        x
    }

    /// Joins the sets of `a` and `b`.
    #[inline]
    pub fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            // Smaller root wins: deterministic, and with path halving good enough.
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi as usize] = lo;
        }
    }

    /// Joins the three vertices of a triangle.
    #[inline]
    pub fn join_triangle(&mut self, t: [u32; 3]) {
        self.union(t[0], t[1]);
        self.union(t[1], t[2]);
    }

    /// True when `x` is the root of its set.
    #[inline]
    pub fn is_root(&mut self, x: u32) -> bool {
        self.find(x) == x
    }
}

/// Records [`ValidationError::Disconnected`] for more than one component.
pub(super) fn check(components: u64, f: &mut Findings) {
    if components > 1 {
        f.add(ValidationError::Disconnected { components });
    }
}

#[cfg(test)]
mod tests {
    use super::super::testmesh::{both, cube, torus, union, unit_cube};
    use super::super::{Expect, ValidationError};

    #[test]
    fn one_piece_passes() {
        for m in [unit_cube(), torus(5, 3)] {
            for r in both(&m) {
                assert_eq!(r.components, 1);
                assert_eq!(r.verify(&Expect::default()), Ok(()));
            }
        }
    }

    #[test]
    fn two_separate_cubes_are_disconnected() {
        let m = union(&unit_cube(), &cube([3.0, 0.0, 0.0], 1.0));
        for r in both(&m) {
            assert_eq!(r.components, 2);
            // Each cube is a sphere: χ = 2 + 2 = 4, genus 0 + 0.
            assert_eq!(r.genus, Some(0));
            assert_eq!(
                r.verify(&Expect::default()),
                Err(ValidationError::Disconnected { components: 2 }),
                "{} check",
                r.check
            );
        }
    }
}
