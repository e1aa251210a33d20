//! Invariant: every edge is shared by at most two triangles.
//!
//! # Design
//!
//! An edge with three or more uses (a "fin", or two solids glued along an edge) has no
//! well-defined inside on either side. In memory the per-vertex sort counts every use
//! exactly. The streaming frontier sees such an edge only while it is still in the map: the
//! first clean pair of uses removes it, and later uses then reappear as a new (open or
//! paired) edge; see the module docs of `validate` for what the stream cannot see. Any use
//! pattern that is neither a clean pair, nor open (`closed.rs`), nor twice one way
//! (`oriented.rs`) is non-manifold ([`judge_edge`]).

use super::edges::EdgeCounts;
use super::{Findings, ValidationError};

/// Claims every edge the other judgements left: three or more uses (or a mixed pattern).
pub(super) fn judge_edge(
    lo: u32,
    hi: u32,
    fwd: u32,
    rev: u32,
    c: &mut EdgeCounts,
    f: &mut Findings,
) {
    c.non_manifold += 1;
    f.add(ValidationError::NonManifoldEdge {
        a: lo,
        b: hi,
        count: fwd + rev,
    });
}

#[cfg(test)]
mod tests {
    use super::super::testmesh::{both, cube, unit_cube};
    use super::super::{Expect, ValidationError};

    #[test]
    fn cube_edges_have_two_triangles() {
        for r in both(&unit_cube()) {
            assert_eq!(r.non_manifold_edges, 0);
            assert!(r.manifold);
            assert_eq!(r.verify(&Expect::default()), Ok(()));
        }
    }

    #[test]
    fn two_cubes_sharing_an_edge_make_it_four_fold() {
        // A second cube at (1, 1, 0) shares the vertical edge x = y = 1 of the first. Its
        // ids are 8..16 but its vertices 0 (1,1,0) and 4 (1,1,1) are replaced by the first
        // cube's 3 and 7, so edge 3 – 7 has four uses, two in each direction.
        let a = unit_cube();
        let b = cube([1.0, 1.0, 0.0], 1.0);
        let mut m = a.clone();
        let map = |i: u32| match i {
            0 => 3,
            4 => 7,
            i => i + 8,
        };
        m.positions.extend(b.positions.iter().copied());
        m.triangles.extend(b.triangles.iter().map(|t| t.map(map)));
        // The two replaced vertices (ids 8 and 12) are unused: remove them from the picture
        // by checking the edge result only.
        let [full, _stream] = both(&m);
        assert_eq!(full.non_manifold_edges, 1);
        assert!(!full.manifold);
        assert!(
            full.first_problems()
                .contains(&ValidationError::NonManifoldEdge {
                    a: 3,
                    b: 7,
                    count: 4
                })
        );
        assert_eq!(
            full.verify(&Expect::default()),
            Err(ValidationError::NonManifoldEdge {
                a: 3,
                b: 7,
                count: 4
            })
        );
    }

    #[test]
    fn stream_sees_a_fin_while_the_edge_is_open() {
        // The cube's triangles on edge 0 – 1 are [0, 1, 5] (0 → 1) and [0, 3, 1] (1 → 0). A
        // fin [0, 1, extra] uses 0 → 1 a second time. Sent as fin, [0, 1, 5], then the rest,
        // the third use arrives while the edge is still in the stream's frontier.
        let mut m = unit_cube();
        let extra = m.positions.len() as u32;
        m.positions.push([0.5, -1.0, 0.5]);
        let k = m
            .triangles
            .iter()
            .position(|t| *t == [0, 1, 5])
            .expect("cube triangle");
        let t = m.triangles.remove(k);
        m.triangles.insert(0, t);
        m.triangles.insert(0, [0, 1, extra]);
        for r in both(&m) {
            assert!(r.non_manifold_edges >= 1, "{} check", r.check);
            assert!(
                r.first_problems().iter().any(|e| matches!(
                    e,
                    ValidationError::NonManifoldEdge {
                        a: 0,
                        b: 1,
                        count: 3
                    }
                )),
                "{} check: {:?}",
                r.check,
                r.first_problems()
            );
        }
    }
}
