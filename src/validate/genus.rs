//! Invariant: the surface has the expected genus (for a plate, the number of through-holes).
//!
//! # Design
//!
//! For a closed, oriented, manifold mesh with `C` components and Euler characteristic
//! `χ = V − E + F` (V counts referenced vertices, F non-degenerate-by-index triangles),
//! each component has `χᵢ = 2 − 2gᵢ`, so the total genus is `Σgᵢ = C − χ/2` ([`genus`]).
//! Both checkers count V, E, F and C exactly the same way (the streaming one counts each
//! edge once, when its twin arrives or at the end), so the computation is shared. The
//! genus is defined only when the surface is closed, oriented and manifold and `2C − χ` is
//! even and non-negative (`vertex_manifold.rs`); [`check`] compares it with the
//! expectation.

use super::ValidationError;

/// Total genus `C − χ/2`, when `2C − χ` is even and non-negative.
pub(super) fn genus(chi: i64, components: u64) -> Option<i64> {
    let twice = 2 * components as i64 - chi;
    (twice >= 0 && twice % 2 == 0).then_some(twice / 2)
}

/// Compares the found genus (`None`: undefined) with the expected one.
pub(super) fn check(expected: i64, found: Option<i64>) -> Result<(), ValidationError> {
    match found {
        Some(found) if found == expected => Ok(()),
        Some(found) => Err(ValidationError::WrongGenus { expected, found }),
        None => Err(ValidationError::GenusUndefined { expected }),
    }
}

#[cfg(test)]
mod tests {
    use super::super::testmesh::{both, remove_triangle, torus, unit_cube};
    use super::super::{Expect, ValidationError};

    fn genus(g: i64) -> Expect {
        Expect {
            genus: Some(g),
            ..Expect::default()
        }
    }

    #[test]
    fn sphere_and_torus_have_genus_zero_and_one() {
        // Cube: V 8, E 18, F 12, χ 2 → genus 0. Torus 7 × 4: V 28, E 84, F 56, χ 0 → 1.
        for (m, v, e, f, g) in [(unit_cube(), 8, 18, 12, 0), (torus(7, 4), 28, 84, 56, 1)] {
            for r in both(&m) {
                assert_eq!((r.vertices, r.edges, r.triangles), (v, e, f));
                assert_eq!(r.euler_characteristic, v as i64 - e as i64 + f as i64);
                assert_eq!(r.genus, Some(g));
                assert_eq!(r.verify(&genus(g)), Ok(()));
            }
        }
    }

    #[test]
    fn torus_expected_as_sphere_has_the_wrong_genus() {
        for r in both(&torus(6, 3)) {
            assert_eq!(
                r.verify(&genus(0)),
                Err(ValidationError::WrongGenus {
                    expected: 0,
                    found: 1
                })
            );
        }
    }

    #[test]
    fn open_surface_has_no_genus() {
        // Holes in the surface come first in verify; the genus itself is undefined.
        for r in both(&remove_triangle(&torus(6, 3), 4)) {
            assert_eq!(r.genus, None);
            assert_eq!(
                super::check(1, r.genus),
                Err(ValidationError::GenusUndefined { expected: 1 })
            );
        }
    }
}
