//! Bent plates: closed, oriented, genus = holes, volume within the chord-error bound of
//! V_flat·(1 + H/(2r)); walls radial; α measured on the mesh equals Eq. 1.

use soller::geometry::{Plate, PlateSpec};
use soller::mesh::IndexedMesh;
use soller::model::{Lattice, Outline};
use soller::validate::check_mesh;

fn spec(lattice: Lattice, outline: Outline, r: f64) -> PlateSpec {
    PlateSpec {
        lattice,
        pitch: 1.6,
        wall: 0.8,
        height: 6.0,
        outline,
        border: 1.0,
        chord_tolerance: 0.01,
        bend_radius: Some(r),
        bend_tolerance: 0.001,
    }
}

fn mesh_of(p: &Plate) -> IndexedMesh {
    let mut m = IndexedMesh::default();
    p.emit(&mut m).expect("emit");
    m
}

const RECT: Outline = Outline::Rectangle {
    width: 30.0,
    depth: 12.0,
};
const DISC: Outline = Outline::Circle { diameter: 24.0 };

#[test]
fn bent_plates_are_valid_solids_with_the_bent_volume() {
    for lattice in [Lattice::Square, Lattice::Hexagonal] {
        for outline in [RECT, DISC] {
            for r in [40.0, -40.0, 300.0] {
                let p = Plate::new(spec(lattice, outline, r)).expect("plate");
                let m = mesh_of(&p);
                let rep = check_mesh(&m);
                let what = format!("{lattice:?} {outline:?} r = {r}");
                assert!(
                    rep.watertight && rep.oriented && rep.manifold,
                    "{what}: {:?}",
                    rep.problems
                );
                assert_eq!(rep.genus, Some(p.holes() as i64), "{what}");
                assert_eq!(rep.components, 1, "{what}");
                assert_eq!(rep.degenerate_triangles, 0, "{what}");
                // Independent value: flat volume from the layout, times 1 + H/(2r).
                let flat =
                    (p.outline.area() - p.holes() as f64 * p.layout.lattice.hole_area()) * 6.0;
                let exact = flat * (1.0 + 6.0 / (2.0 * r));
                let bound = p.volume_error_bound();
                assert!(bound > 0.0 && bound < 1e-3 * exact, "{what}: bound {bound}");
                assert!(
                    (rep.volume_mm3 - exact).abs() <= bound,
                    "{what}: volume {} vs {exact} ± {bound}",
                    rep.volume_mm3
                );
                // The mesh really is bent: its bounding box is not the flat one.
                let sag = r.abs() - (r * r - (15.0f64).powi(2)).sqrt();
                if let Outline::Rectangle { .. } = outline {
                    let dz = rep.bbox_mm[1][2] - rep.bbox_mm[0][2];
                    assert!((dz - 6.0).abs() > 0.5 * sag, "{what}: z extent {dz}");
                }
            }
        }
    }
}

#[test]
fn facets_stay_within_the_tolerance_of_the_cylinders() {
    let r = 40.0;
    let p = Plate::new(spec(Lattice::Square, RECT, r)).expect("plate");
    let m = mesh_of(&p);
    let tol = 0.001;
    // Every vertex lies on one of the two cylinders ρ = r or ρ = r + H about (0, y, −r).
    let rho = |q: [f64; 3]| (q[0] * q[0] + (q[2] + r) * (q[2] + r)).sqrt();
    let mut worst: f64 = 0.0;
    for t in &m.triangles {
        let q = t.map(|i| m.positions[i as usize]);
        let r0 = rho(q[0]);
        if q.iter().all(|v| (rho(*v) - r0).abs() < 1e-9) {
            // A facet on a cylinder: its centroid is inside the arc by the facet's sagitta.
            let c = [
                (q[0][0] + q[1][0] + q[2][0]) / 3.0,
                (q[0][1] + q[1][1] + q[2][1]) / 3.0,
                (q[0][2] + q[1][2] + q[2][2]) / 3.0,
            ];
            worst = worst.max(r0 - rho(c));
        }
    }
    assert!(
        worst > 0.0 && worst <= tol,
        "worst facet deviation {worst} mm"
    );
}

/// Walls are radial and the steepest corner-to-corner ray gives Eq. 1 (with the hole's
/// chord on the LC side), measured on the mesh's own vertices.
#[test]
fn hole_axes_are_radial_and_alpha_matches_eq1() {
    for r in [40.0, -40.0, 150.0] {
        let p = Plate::new(spec(Lattice::Square, RECT, r)).expect("plate");
        let m = mesh_of(&p);
        let bend = p.bend().expect("bent");
        let lat = p.layout.lattice;
        let find = |q: [f64; 3]| -> [f64; 3] {
            let v = m
                .positions
                .iter()
                .min_by(|a, b| dist(**a, q).total_cmp(&dist(**b, q)))
                .copied()
                .expect("vertex");
            assert!(dist(v, q) < 1e-9, "no mesh vertex at {q:?}");
            v
        };
        for row in [p.layout.rows[0], p.layout.rows[p.layout.rows.len() / 2]] {
            for i in [row.holes.0, row.holes.1] {
                let c = lat.centre(i, row.j);
                let a = lat.hole;
                let corner =
                    |sx: f64, z: f64| find(bend.map([c[0] + sx * a / 2.0, c[1] + a / 2.0, z]));
                let (bl, br) = (corner(-1.0, 0.0), corner(1.0, 0.0));
                let (tl, tr) = (corner(-1.0, 6.0), corner(1.0, 6.0));
                // Radial: each wall edge points away from the axis (0, y, −r).
                for (b, t) in [(bl, tl), (br, tr)] {
                    let d = sub(t, b);
                    let radial = [b[0], 0.0, b[2] + r];
                    let ang = angle(d, if r > 0.0 { radial } else { neg(radial) });
                    assert!(ang < 1e-9, "r = {r}: wall off radial by {ang} rad");
                }
                // Axis of the hole: the radial direction through its centre line.
                let axis = sub(bend.map([c[0], 0.0, 6.0]), bend.map([c[0], 0.0, 0.0]));
                let chord = dist(bl, br);
                let phi = angle(sub(tr, bl), axis).max(angle(sub(tl, br), axis));
                let alpha = soller::optics::alpha_rad(6.0, chord, 1.0 / r).expect("Eq. 1");
                assert!(
                    (2.0 * phi - alpha).abs() < 1e-9,
                    "r = {r}: mesh α {} vs Eq. 1 {}",
                    2.0 * phi,
                    alpha
                );
            }
        }
    }
}

#[test]
fn refused_bends() {
    let e = Plate::new(spec(Lattice::Square, RECT, -5.0)).unwrap_err();
    assert!(
        e.is_input_error() && e.to_string().contains("bend_radius"),
        "{e}"
    );
    // 30 mm wide around r = 4.7 mm is more than a full turn.
    let mut s = spec(Lattice::Square, RECT, 4.7);
    s.height = 1.0;
    let e = Plate::new(s).unwrap_err();
    assert!(e.to_string().contains("360"), "{e}");
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn neg(a: [f64; 3]) -> [f64; 3] {
    [-a[0], -a[1], -a[2]]
}
fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub(a, b);
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}
fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cr = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    (cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2])
        .sqrt()
        .atan2(dot)
}

mod random {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

        /// Random bent designs (either sign, either lattice and outline) stay valid solids of
        /// genus = holes with the volume inside the bound.
        #[test]
        fn random_bent_plates_are_valid(
            hex in any::<bool>(),
            circle in any::<bool>(),
            w in 0.3f64..2.0,
            gf in 0.1f64..0.8,
            h in 0.2f64..4.0,
            size in 3.0f64..14.0,
            rf in 1.2f64..30.0,
            convex in any::<bool>(),
        ) {
            let l = size * w;
            let outline = if circle { Outline::Circle { diameter: l } } else { Outline::Rectangle { width: l, depth: 0.7 * l } };
            let r = if convex { rf * l / 6.0 + h } else { -(rf * l / 6.0 + 1.5 * h) };
            let spec = PlateSpec {
                lattice: if hex { Lattice::Hexagonal } else { Lattice::Square },
                pitch: w, wall: gf * w, height: h, outline, border: 0.1 * l,
                chord_tolerance: 1e-3 * l, bend_radius: Some(r), bend_tolerance: (0.01 * gf * w).min(1e-3),
            };
            let p = match Plate::new(spec) {
                Ok(p) => p,
                Err(e) => { prop_assert!(e.to_string().contains("no hole fits") || e.to_string().contains("360"), "{}", e); return Ok(()); }
            };
            let rep = check_mesh(&mesh_of(&p));
            prop_assert!(rep.watertight && rep.oriented && rep.manifold, "{:?}", rep.problems);
            prop_assert_eq!(rep.genus, Some(p.holes() as i64));
            prop_assert_eq!(rep.degenerate_triangles, 0);
            let exact = p.flat_volume() * (1.0 + h / (2.0 * r));
            prop_assert!((rep.volume_mm3 - exact).abs() <= p.volume_error_bound() + 1e-9 * exact);
        }
    }
}
