//! Invariant: the surface is oriented consistently, and outwards.
//!
//! # Design
//!
//! *Consistent*: two triangles sharing an edge must traverse it in opposite directions; an
//! edge used twice in the same direction means one of them is flipped
//! ([`ValidationError::InconsistentOrientation`], judged on the edge tally's use counts in
//! [`judge_edge`], the same for both checkers).
//!
//! *Outward*: a closed, consistently oriented surface encloses a positive signed volume
//! when its normals point out ([`outward`]); a negative volume means the whole surface is
//! inside out ([`ValidationError::InwardOrientation`]). An open surface has no inside, so
//! the sign is only judged for watertight, oriented meshes. The volume is the same sum in
//! both checkers (`volume.rs`).

use super::edges::EdgeCounts;
use super::{Findings, ValidationError};

/// Claims an edge used twice in one direction and never in the other.
pub(super) fn judge_edge(
    lo: u32,
    hi: u32,
    fwd: u32,
    rev: u32,
    c: &mut EdgeCounts,
    f: &mut Findings,
) -> bool {
    let (a, b) = match (fwd, rev) {
        (2, 0) => (lo, hi),
        (0, 2) => (hi, lo),
        _ => return false,
    };
    c.inconsistent += 1;
    f.add(ValidationError::InconsistentOrientation { a, b });
    true
}

/// No edge is used twice in the same direction.
pub(super) fn consistent(c: &EdgeCounts) -> bool {
    c.inconsistent == 0
}

/// Records [`ValidationError::InwardOrientation`] for a closed, consistent surface of
/// negative volume.
pub(super) fn outward(watertight: bool, consistent: bool, volume: f64, f: &mut Findings) {
    if watertight && consistent && volume < 0.0 {
        f.add(ValidationError::InwardOrientation { volume });
    }
}

#[cfg(test)]
mod tests {
    use super::super::testmesh::{both, flip_triangle, torus, unit_cube};
    use super::super::{Expect, ValidationError};
    use crate::mesh::IndexedMesh;

    #[test]
    fn outward_meshes_pass() {
        for m in [unit_cube(), torus(6, 4)] {
            for r in both(&m) {
                assert!(r.oriented, "{} check", r.check);
                assert!(r.volume_mm3 > 0.0);
                assert_eq!(r.verify(&Expect::default()), Ok(()));
            }
        }
    }

    #[test]
    fn one_flipped_triangle_is_inconsistent() {
        // Cube triangle 0 = [0, 2, 3] flipped to [0, 3, 2]: its edges now run 0 → 3, 3 → 2,
        // 2 → 0, each the same direction as the neighbour's; the first in id order is 0 – 2,
        // used twice as 2 → 0.
        let m = flip_triangle(&unit_cube(), 0);
        for r in both(&m) {
            assert!(!r.oriented);
            assert_eq!(r.inconsistent_edges, 3, "{} check", r.check);
            assert_eq!(
                r.verify(&Expect::default()),
                Err(ValidationError::InconsistentOrientation { a: 2, b: 0 })
            );
        }
    }

    #[test]
    fn inside_out_cube_points_inwards() {
        let mut m: IndexedMesh = unit_cube();
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
        for r in both(&m) {
            assert!(r.watertight && r.oriented);
            match r.verify(&Expect::default()) {
                Err(ValidationError::InwardOrientation { volume }) => {
                    assert!((volume + 1.0).abs() < 1e-12, "{volume}")
                }
                other => panic!("{} check: {other:?}", r.check),
            }
        }
    }
}
