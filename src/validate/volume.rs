//! Invariant: the enclosed volume equals the expected one within a relative tolerance.
//!
//! # Design
//!
//! The volume is the divergence-theorem sum of signed tetrahedra `(a−c)·((b−c)×(d−c))/6`
//! from the bounding-box centre `c` (not the origin, to limit cancellation for parts far
//! from it), summed with Neumaier's compensated summation. The sum is the same in both
//! checkers: the in-memory one adds triangles in index order, the streaming one in arrival
//! order, which is the same order when a mesh is replayed. The check itself
//! ([`check`]) compares `|V − V₀| / |V₀|` (absolute when `V₀ = 0`) with the tolerance and
//! fails on NaN.

use super::ValidationError;
use super::measure::{cross, sub};
use crate::mesh::Point3;

/// Neumaier's compensated sum.
#[derive(Debug, Default, Clone, Copy)]
pub(super) struct Neumaier {
    sum: f64,
    comp: f64,
}

impl Neumaier {
    /// Adds `x`.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.comp += (self.sum - t) + x;
        } else {
            self.comp += (x - t) + self.sum;
        }
        self.sum = t;
    }

    /// The compensated total.
    pub fn value(&self) -> f64 {
        self.sum + self.comp
    }
}

/// Signed volume of the tetrahedron from `c` to triangle `p` (positive when `p` is
/// counter-clockwise seen from outside and `c` inside).
#[inline]
pub(super) fn signed_tetra(c: Point3, p: &[Point3; 3]) -> f64 {
    let a = sub(p[0], c);
    let b = sub(p[1], c);
    let d = sub(p[2], c);
    let bxd = cross(b, d);
    (a[0] * bxd[0] + a[1] * bxd[1] + a[2] * bxd[2]) / 6.0
}

/// Compares the found volume with the expected one.
pub(super) fn check(expected: f64, found: f64, tolerance: f64) -> Result<(), ValidationError> {
    let diff = (found - expected).abs();
    let rel_error = if expected == 0.0 {
        diff
    } else {
        diff / expected.abs()
    };
    // NaN fails too.
    if rel_error.is_nan() || rel_error > tolerance {
        return Err(ValidationError::WrongVolume {
            expected,
            found,
            rel_error,
            tolerance,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::testmesh::{both, cube, scale};
    use super::super::{Expect, ValidationError};

    fn expect(v: f64) -> Expect {
        Expect {
            volume_mm3: Some(v),
            volume_rel_tol: 1e-9,
            ..Expect::default()
        }
    }

    #[test]
    fn cube_of_side_two_far_from_origin_has_volume_eight() {
        // 2 × 2 × 2 = 8 mm³, at 10⁶ mm from the origin: the centre-based sum keeps it exact.
        let m = cube([1e6, -1e6, 1e6], 2.0);
        for r in both(&m) {
            assert_eq!(r.verify(&expect(8.0)), Ok(()));
            assert!((r.volume_mm3 - 8.0).abs() < 1e-9, "{}", r.volume_mm3);
        }
    }

    #[test]
    fn stretched_cube_fails_with_the_relative_error() {
        // Stretching z by 1.5 makes the volume 1.5 instead of 1: relative error 0.5.
        let m = scale(&cube([0.0; 3], 1.0), [1.0, 1.0, 1.5]);
        for r in both(&m) {
            match r.verify(&expect(1.0)) {
                Err(ValidationError::WrongVolume {
                    expected,
                    found,
                    rel_error,
                    tolerance,
                }) => {
                    assert_eq!(expected, 1.0);
                    assert!((found - 1.5).abs() < 1e-12);
                    assert!((rel_error - 0.5).abs() < 1e-12);
                    assert_eq!(tolerance, 1e-9);
                }
                other => panic!("{} check: expected WrongVolume, got {other:?}", r.check),
            }
        }
    }

    #[test]
    fn nan_volume_fails() {
        assert!(super::check(1.0, f64::NAN, 1.0).is_err());
        assert_eq!(super::check(0.0, 0.0, 0.0), Ok(()));
    }
}
