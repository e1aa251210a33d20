//! Invariant: no triangle repeats another's vertex set (in either orientation).
//!
//! # Design
//!
//! In memory (`full.rs`), each triangle is listed at its smallest vertex id with the sorted
//! pair of its other two ids; sorting that list per vertex ([`find_in_fan`]) finds every
//! duplicate exactly, whatever the orientation of the copies.
//!
//! Streaming, a duplicate shows on the frontier (`edges.rs`): a triangle meeting an edge
//! whose single earlier use had the same opposite vertex repeats that earlier triangle
//! ([`stream_repeats_first`]). This sees the copy only while the first one's edges are
//! still open; a copy arriving later shows as open edges instead.

use super::{Findings, ValidationError};

/// Streaming form: an edge with `uses` earlier uses, the first with opposite vertex
/// `first_opp`, is met again by a triangle with opposite vertex `opp`.
#[inline]
pub(super) fn stream_repeats_first(uses: u16, first_opp: u32, opp: u32) -> bool {
    uses == 1 && first_opp == opp
}

/// In-memory form: `fan` lists `([b, c] sorted, triangle)` for the triangles whose smallest
/// vertex is the current one; sorts it and records every repeat. Returns how many.
pub(super) fn find_in_fan(fan: &mut [([u32; 2], u32)], f: &mut Findings) -> u64 {
    fan.sort_unstable();
    let mut found = 0;
    let mut k = 0;
    while k < fan.len() {
        let mut j = k + 1;
        while j < fan.len() && fan[j].0 == fan[k].0 {
            found += 1;
            f.add(ValidationError::DuplicateTriangle {
                triangle: u64::from(fan[j].1),
                first: u64::from(fan[k].1),
            });
            j += 1;
        }
        k = j;
    }
    found
}

#[cfg(test)]
mod tests {
    use super::super::testmesh::{both, check_mesh_only, unit_cube};
    use super::super::{Expect, ValidationError};

    #[test]
    fn cube_has_no_duplicates() {
        for r in both(&unit_cube()) {
            assert_eq!(r.duplicate_triangles, 0);
            assert_eq!(r.verify(&Expect::default()), Ok(()));
        }
    }

    #[test]
    fn a_copied_triangle_is_a_duplicate() {
        // Triangle 0 = [0, 2, 3] copied to the position right after it (index 1): the copy
        // meets edge 0 → 2 while it is still open with the same opposite vertex 3.
        let mut m = unit_cube();
        let t = m.triangles[0];
        m.triangles.insert(1, t);
        for r in both(&m) {
            assert_eq!(r.duplicate_triangles, 1, "{} check", r.check);
            assert!(!r.manifold);
            assert_eq!(
                r.verify(&Expect::default()),
                Err(ValidationError::DuplicateTriangle {
                    triangle: 1,
                    first: 0
                }),
                "{} check",
                r.check
            );
        }
    }

    #[test]
    fn a_reversed_copy_is_a_duplicate_in_memory() {
        let mut m = unit_cube();
        let [a, b, c] = m.triangles[0];
        m.triangles.push([a, c, b]);
        let r = check_mesh_only(&m);
        assert_eq!(r.duplicate_triangles, 1);
        assert!(
            r.first_problems()
                .contains(&ValidationError::DuplicateTriangle {
                    triangle: 12,
                    first: 0
                })
        );
    }
}
