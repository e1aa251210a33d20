//! Invariant: no triangle is degenerate — no repeated vertex id, no (near-)zero area.
//!
//! # Design
//!
//! A triangle with a repeated id ([`repeated_id`]) has area 0 and takes no part in the
//! topology (edges, fans, Euler characteristic); its neighbours then show open edges. A
//! triangle with three distinct ids is *near-degenerate* ([`near_degenerate`]) when its
//! area is at most `1e-12 × (longest edge)²`, i.e. its height is below `2e-12` of its
//! longest edge — scale-free, so a 10 nm triangle on a µm part is as fine as a 1 mm one.
//! The area comes from the shared per-triangle pass (`measure.rs`); both checkers apply the
//! same two tests to every triangle and record
//! [`ValidationError::DegenerateTriangle`] with the triangle index and area.

/// Relative area threshold below which a triangle is near-degenerate (see module docs).
pub const DEGENERATE_REL_AREA: f64 = 1e-12;

/// True when two of the ids are equal.
#[inline]
pub(super) fn repeated_id(t: [u32; 3]) -> bool {
    t[0] == t[1] || t[1] == t[2] || t[0] == t[2]
}

/// True when `area` is at most [`DEGENERATE_REL_AREA`] × `longest2` (or NaN).
#[inline]
pub(super) fn near_degenerate(area: f64, longest2: f64) -> bool {
    // NaN counts as degenerate.
    area.is_nan() || area <= DEGENERATE_REL_AREA * longest2
}

#[cfg(test)]
mod tests {
    use super::super::testmesh::{both, unit_cube};
    use super::super::{Expect, ValidationError};
    use crate::mesh::IndexedMesh;

    fn triangle(height: f64) -> IndexedMesh {
        IndexedMesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, height, 0.0]],
            triangles: vec![[0, 1, 2]],
        }
    }

    #[test]
    fn proper_triangles_pass() {
        for r in both(&unit_cube()) {
            assert_eq!(r.degenerate_triangles, 0);
            assert_eq!(r.verify(&Expect::default()), Ok(()));
        }
        // Height 1e-9 over base 1: area 5e-10 > 1e-12 · 1.
        for r in both(&triangle(1e-9)) {
            assert_eq!(r.degenerate_triangles, 0);
        }
    }

    #[test]
    fn near_collinear_triangle_is_degenerate() {
        // Height 1e-13: area 5e-14 ≤ 1e-12 · 1 (longest edge 1).
        for r in both(&triangle(1e-13)) {
            assert_eq!(r.degenerate_triangles, 1);
            match r
                .first_problems()
                .iter()
                .find(|e| matches!(e, ValidationError::DegenerateTriangle { .. }))
            {
                Some(ValidationError::DegenerateTriangle { triangle, area }) => {
                    assert_eq!(*triangle, 0);
                    assert!((area - 5e-14).abs() < 1e-20, "{area}");
                }
                other => panic!("{} check: {other:?}", r.check),
            }
        }
    }

    #[test]
    fn repeated_id_is_degenerate_and_opens_its_neighbours() {
        let mut m = unit_cube();
        m.triangles[0] = [0, 0, 2];
        for r in both(&m) {
            assert_eq!(r.degenerate_triangles, 1);
            assert!(
                r.first_problems()
                    .contains(&ValidationError::DegenerateTriangle {
                        triangle: 0,
                        area: 0.0
                    })
            );
            // The original [0, 2, 3] no longer closes its three neighbours' edges.
            assert_eq!(r.boundary_edges, 3);
        }
    }

    #[test]
    fn a_collapsed_closed_surface_fails_with_the_variant() {
        // The cube with its top pressed to z = 1e-13 stays closed and oriented, but every
        // side triangle is then near-collinear: verify reports the first one.
        let mut m = unit_cube();
        for p in &mut m.positions {
            if p[2] > 0.5 {
                p[2] = 1e-13;
            }
        }
        for r in both(&m) {
            assert!(r.watertight && r.oriented);
            assert_eq!(r.degenerate_triangles, 8, "{} check", r.check);
            assert!(matches!(
                r.verify(&Expect::default()),
                Err(ValidationError::DegenerateTriangle { triangle: 4, .. })
            ));
        }
    }
}
