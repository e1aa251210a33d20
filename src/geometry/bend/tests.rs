//! Unit tests of the bend: the cuts keep the tolerance and clear every vertex column, a huge
//! radius is flat, and non-finite coordinates are refused.

use super::*;

/// Vertex columns of a square lattice (pitch 1, wall 0.1: cell edges at k, hole edges
/// at k ± 0.45 around centres k + 0.5) plus a few stray outline coordinates.
fn columns() -> Vec<f64> {
    let mut xs = Vec::new();
    for k in 0..20 {
        let c = k as f64 + 0.5;
        xs.extend([c - 0.5, c - 0.45, c + 0.45, c + 0.5]);
    }
    xs.extend([3.2, 7.77, 12.0004]);
    xs
}

#[test]
fn cuts_keep_the_tolerance_and_clear_every_vertex() {
    let (r, h, tol, g) = (10.0, 0.5, 1e-3, 0.1);
    let b = Bend::new(r, h, columns(), tol, g).expect("bend");
    assert!(b.cuts.len() > 20, "{}", b.cuts.len());
    assert!(b.sagitta <= tol, "{b:?}");
    // Independent: the largest gap, ends included, within the chord of the tolerance.
    let mut ends = vec![0.0];
    ends.extend(&b.cuts);
    ends.push(20.0);
    let widest = ends.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    let rho = r + h;
    assert!(rho * (1.0 - ((widest + 2.0 * b.snap) / (2.0 * r)).cos()) <= tol * (1.0 + 1e-9));
    // No cut closer than g/4 to a vertex column it does not pass through.
    let mut xs = columns();
    distinct(&mut xs);
    for &c in &b.cuts {
        for &x in &xs {
            let d = (x - c).abs();
            assert!(
                d <= b.snap || d >= 0.25 * g * (1.0 - 1e-6),
                "cut {c}, vertex {x}"
            );
        }
    }
    assert!(b.clearance >= 0.25 * g * (1.0 - 1e-6), "{}", b.clearance);
}

#[test]
fn a_huge_radius_is_flat_and_the_map_keeps_z() {
    for r in [1e12, 1e308, -1e308, f64::MAX] {
        let b = Bend::new(r, 2.0, vec![0.0, 8.0], 1e-3, 0.3).expect("bend");
        assert!(b.cuts.is_empty(), "r = {r:e}");
        let q = b.map([4.0, 1.0, 2.0]);
        // Series of the map to first order in 1/r: x(1 + z/r), z − x²/(2r) − z·x²/(2r²).
        let (x, z) = (4.0, 2.0);
        assert!((q[0] - x * (1.0 + z / r)).abs() < 1e-14, "r = {r:e}: {q:?}");
        assert!(
            (q[2] - (z - x * x / (2.0 * r))).abs() < 1e-14,
            "r = {r:e}: {q:?}"
        );
    }
    // An ordinary radius: the map equals the textbook form.
    let b = Bend::new(-7.0, 0.5, vec![0.0, 1.0], 1.0, 0.3).expect("bend");
    let (x, z, r) = (1.3f64, 0.4, -7.0f64);
    let t = x / r;
    let q = b.map([x, 0.0, z]);
    assert!(((r + z) * t.sin() - q[0]).abs() < 1e-14);
    assert!(((r + z) * t.cos() - r - q[2]).abs() < 1e-14);
}

#[test]
fn non_finite_coordinates_are_refused() {
    assert!(Bend::new(10.0, 1.0, vec![0.0, f64::NAN], 1e-3, 0.1).is_err());
}
