//! Invariant: the surface is closed — every edge has a triangle on each side.
//!
//! # Design
//!
//! An edge used exactly once is *open*: it lies on a hole of the surface. The use counts
//! come from the edge tally (`edges.rs`): exact in memory, from the frontier when
//! streaming, where an edge still waiting for its twin at the end is open. Both forms end
//! in [`judge_edge`]; the report's `watertight` flag ([`watertight`]) also requires that no
//! edge has three or more uses, as trimesh's `is_watertight`.

use super::edges::EdgeCounts;
use super::{Findings, ValidationError};

/// Claims an edge used once (`fwd + rev == 1`): counts it and records
/// [`ValidationError::OpenEdge`] in the direction it is used.
pub(super) fn judge_edge(
    lo: u32,
    hi: u32,
    fwd: u32,
    rev: u32,
    c: &mut EdgeCounts,
    f: &mut Findings,
) -> bool {
    let (a, b) = match (fwd, rev) {
        (1, 0) => (lo, hi),
        (0, 1) => (hi, lo),
        _ => return false,
    };
    c.boundary += 1;
    f.add(ValidationError::OpenEdge { a, b });
    true
}

/// Every edge has exactly two triangles (and there is at least one triangle).
pub(super) fn watertight(triangles: u64, c: &EdgeCounts) -> bool {
    triangles > 0 && c.boundary == 0 && c.non_manifold == 0
}

#[cfg(test)]
mod tests {
    use super::super::testmesh::{both, remove_triangle, torus, unit_cube};
    use super::super::{Expect, ValidationError};

    #[test]
    fn closed_meshes_pass() {
        for m in [unit_cube(), torus(8, 5)] {
            for r in both(&m) {
                assert!(r.watertight, "{} check", r.check);
                assert_eq!(r.boundary_edges, 0);
                assert_eq!(r.verify(&Expect::default()), Ok(()));
            }
        }
    }

    #[test]
    fn a_missing_triangle_leaves_three_open_edges() {
        // Triangle 0 of the cube is [0, 2, 3]: its neighbours keep the twins 2 → 0, 3 → 2
        // and 0 → 3, which are now open; the first in id order is edge 0 – 2, used 2 → 0.
        let m = remove_triangle(&unit_cube(), 0);
        for r in both(&m) {
            assert!(!r.watertight);
            assert_eq!(r.boundary_edges, 3, "{} check", r.check);
            assert_eq!(
                r.verify(&Expect::default()),
                Err(ValidationError::OpenEdge { a: 2, b: 0 }),
                "{} check",
                r.check
            );
        }
    }
}
