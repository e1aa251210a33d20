//! Unit tests of the plate: closedness, genus and volume on every lattice and outline, the
//! closed-form counts of a square plate, the one-hole plate, and the input errors.

use super::*;
use crate::mesh::{Counter, IndexedMesh};
use std::collections::HashSet;

/// A self-contained check (the real validator lives in `crate::validate`): every directed
/// edge once, its twin once; Euler characteristic; signed volume; no zero-area triangle.
fn check(plate: &Plate) -> (i64, f64) {
    let mut m = IndexedMesh::default();
    plate.emit(&mut m).unwrap();
    let mut c = Counter::default();
    plate.emit(&mut c).unwrap();
    let mut directed = HashSet::new();
    for t in &m.triangles {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            assert_ne!(a, b, "repeated vertex in {t:?}");
            assert!(directed.insert((a, b)), "directed edge {a}->{b} twice");
        }
    }
    for &(a, b) in &directed {
        assert!(directed.contains(&(b, a)), "open edge {a}->{b}");
    }
    let mut used = vec![false; m.positions.len()];
    let mut vol = 0.0;
    for t in &m.triangles {
        let [p, q, r] = t.map(|i| m.positions[i as usize]);
        for &i in t {
            used[i as usize] = true;
        }
        let u = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
        let v = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let area2 = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!(area2 > 1e-12, "degenerate triangle {t:?}");
        vol += (p[0] * (q[1] * r[2] - q[2] * r[1]) - p[1] * (q[0] * r[2] - q[2] * r[0])
            + p[2] * (q[0] * r[1] - q[1] * r[0]))
            / 6.0;
    }
    assert!(used.iter().all(|&u| u), "unreferenced vertex");
    let chi = m.positions.len() as i64 - (directed.len() / 2) as i64 + m.triangles.len() as i64;
    (chi, vol)
}

fn spec(lattice: Lattice, outline: Outline, w: f64, g: f64, b: f64) -> PlateSpec {
    PlateSpec {
        lattice,
        pitch: w,
        wall: g,
        height: 6.0,
        outline,
        border: b,
        chord_tolerance: 0.01,
        bend_radius: None,
        bend_tolerance: 0.001,
    }
}

#[test]
fn plates_are_closed_with_genus_and_volume() {
    let rect = Outline::Rectangle {
        width: 20.0,
        depth: 12.0,
    };
    let disc = Outline::Circle { diameter: 17.0 };
    let tiny = Outline::Rectangle {
        width: 2.0,
        depth: 2.0,
    };
    for lattice in [Lattice::Square, Lattice::Hexagonal] {
        for (outline, b) in [(rect, 1.0), (disc, 0.7), (tiny, 0.5), (rect, 0.05)] {
            let p = Plate::new(spec(lattice, outline, 1.6, 0.8, b)).unwrap();
            let (chi, vol) = check(&p);
            assert_eq!(chi, 2 - 2 * p.holes() as i64, "{lattice:?} {outline:?}");
            let rel = (vol - p.analytic_volume()).abs() / p.analytic_volume();
            assert!(
                rel < 1e-12,
                "{lattice:?} {outline:?}: volume {vol} vs {}",
                p.analytic_volume()
            );
        }
    }
}

#[test]
fn square_rectangle_counts_follow_closed_form() {
    // 20 × 12 mm, border 1, w 1.6, a 0.8: nx = floor(17.2/1.6)+1 = 11, ny = floor(9.2/1.6)+1 = 6.
    let p = Plate::new(spec(
        Lattice::Square,
        Outline::Rectangle {
            width: 20.0,
            depth: 12.0,
        },
        1.6,
        0.8,
        1.0,
    ))
    .unwrap();
    assert_eq!(p.holes(), 66);
    let parts = p.part_counts();
    assert_eq!(parts.interior_cells, 66);
    // 24 triangles per interior hole, plus the rim and the outline wall.
    let rim = 2 * parts.rim_triangles + 2 * parts.outline_vertices;
    assert_eq!(p.header().triangles, 66 * 24 + rim);
}

#[test]
fn one_hole_plate() {
    for lattice in [Lattice::Square, Lattice::Hexagonal] {
        let p = Plate::new(spec(
            lattice,
            Outline::Rectangle {
                width: 3.0,
                depth: 3.0,
            },
            1.6,
            0.8,
            1.0,
        ))
        .unwrap();
        assert_eq!(p.holes(), 1);
        let (chi, _) = check(&p);
        assert_eq!(chi, 0);
    }
}

#[test]
fn no_hole_fits_is_an_input_error() {
    let e = Plate::new(spec(
        Lattice::Square,
        Outline::Rectangle {
            width: 2.5,
            depth: 2.5,
        },
        1.6,
        0.8,
        0.9,
    ))
    .unwrap_err();
    assert!(matches!(e, GeometryError::NoHoleFits { .. }) && e.is_input_error());
    let e = Plate::new(spec(
        Lattice::Square,
        Outline::Rectangle {
            width: 10.0,
            depth: 4.0,
        },
        1.6,
        0.8,
        2.0,
    ))
    .unwrap_err();
    assert!(e.to_string().contains("collimator.border"), "{e}");
}
