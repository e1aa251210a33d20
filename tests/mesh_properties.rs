//! Property and metamorphic tests of the plate mesher, checked by the full in-memory
//! validator (`check_mesh`) — closed, 2-manifold, oriented outward, genus = holes, volume.

use proptest::prelude::*;
use soller::geometry::{Plate, PlateSpec};
use soller::mesh::IndexedMesh;
use soller::model::{Lattice, Outline};
use soller::validate::{Expect, check_mesh};

fn mesh(p: &Plate) -> IndexedMesh {
    let mut m = IndexedMesh::default();
    p.emit(&mut m).expect("emit");
    m
}

fn hole_area(lattice: Lattice, a: f64) -> f64 {
    match lattice {
        Lattice::Square => a * a,
        Lattice::Hexagonal => 3f64.sqrt() / 2.0 * a * a,
    }
}

fn arb_spec() -> impl Strategy<Value = PlateSpec> {
    (
        prop_oneof![Just(Lattice::Square), Just(Lattice::Hexagonal)],
        any::<bool>(),
        0.05f64..2.0,  // pitch
        0.05f64..0.95, // wall / pitch
        0.01f64..10.0, // height
        2.0f64..25.0,  // outline size in pitches
        0.3f64..1.7,   // aspect
        0.02f64..0.4,  // border / (outline/2)
    )
        .prop_map(|(lattice, circle, w, gf, h, size, aspect, bf)| {
            let l = size * w;
            let outline = if circle {
                Outline::Circle { diameter: l }
            } else {
                Outline::Rectangle {
                    width: l,
                    depth: l * aspect,
                }
            };
            let half = if circle {
                l / 2.0
            } else {
                l.min(l * aspect) / 2.0
            };
            PlateSpec {
                lattice,
                pitch: w,
                wall: gf * w,
                height: h,
                outline,
                border: bf * half,
                chord_tolerance: l * 1e-3,
                bend_radius: None,
                bend_tolerance: 1e-3,
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Any design that places a hole meshes to a valid solid of genus = holes whose volume
    /// is (polygon area − holes × hole area) × H, computed here from the spec alone.
    #[test]
    fn random_plates_are_valid(spec in arb_spec()) {
        let plate = match Plate::new(spec) {
            Ok(p) => p,
            Err(e) => {
                // The only acceptable refusal for these ranges is that no hole fits.
                prop_assert!(e.to_string().contains("no hole fits"), "{}", e);
                return Ok(());
            }
        };
        let m = mesh(&plate);
        let rep = check_mesh(&m);
        let holes = plate.holes() as i64;
        let a = spec.pitch - spec.wall;
        let expected = (plate.outline.area() - holes as f64 * hole_area(spec.lattice, a)) * spec.height;
        let r = rep.verify(&Expect { genus: Some(holes), volume_mm3: Some(expected), volume_rel_tol: 1e-9, min_edge_mm: None });
        prop_assert!(r.is_ok(), "{:?}: {:?} {:?}", spec, r, rep.problems);
        prop_assert_eq!(rep.euler_characteristic, 2 - 2 * holes);
        prop_assert_eq!(rep.degenerate_triangles, 0);
        prop_assert_eq!(rep.components, 1);
        // Triangle budget: 24 per square hole, 36 per hexagonal hole, plus rim and walls.
        let per_hole = if spec.lattice == Lattice::Square { 24 } else { 36 };
        let parts = plate.part_counts();
        prop_assert!(rep.triangles <= per_hole * plate.holes() + 2 * parts.rim_triangles + 2 * parts.outline_vertices + 2 * 6 * parts.rim_holes);
    }
}

/// Scaling every length by s keeps every count and scales the volume by s³.
#[test]
fn scaling_scales_volume_by_the_cube_and_keeps_counts() {
    let base = PlateSpec {
        lattice: Lattice::Hexagonal,
        pitch: 1.6,
        wall: 0.8,
        height: 6.0,
        outline: Outline::Circle { diameter: 23.0 },
        border: 1.0,
        chord_tolerance: 0.01,
        bend_radius: None,
        bend_tolerance: 0.001,
    };
    let p0 = Plate::new(base).expect("base");
    let r0 = check_mesh(&mesh(&p0));
    for s in [1e-3, 0.37, 8.0] {
        let scaled = PlateSpec {
            pitch: base.pitch * s,
            wall: base.wall * s,
            height: base.height * s,
            outline: Outline::Circle { diameter: 23.0 * s },
            border: base.border * s,
            chord_tolerance: base.chord_tolerance * s,
            ..base
        };
        let p = Plate::new(scaled).expect("scaled");
        let r = check_mesh(&mesh(&p));
        assert_eq!(
            (r.triangles, r.vertices, r.genus),
            (r0.triangles, r0.vertices, r0.genus),
            "s = {s}"
        );
        let rel = (r.volume_mm3 / (r0.volume_mm3 * s * s * s) - 1.0).abs();
        assert!(rel < 1e-9, "s = {s}: volume ratio off by {rel}");
    }
}

/// A square-lattice rectangle rotated by 90° (width and depth swapped) has the same counts
/// and volume.
#[test]
fn rotating_a_square_design_keeps_counts_and_volume() {
    let mk = |w: f64, d: f64| PlateSpec {
        lattice: Lattice::Square,
        pitch: 0.9,
        wall: 0.15,
        height: 2.0,
        outline: Outline::Rectangle { width: w, depth: d },
        border: 0.4,
        chord_tolerance: 0.01,
        bend_radius: None,
        bend_tolerance: 0.001,
    };
    let a = check_mesh(&mesh(&Plate::new(mk(17.3, 9.1)).expect("a")));
    let b = check_mesh(&mesh(&Plate::new(mk(9.1, 17.3)).expect("b")));
    assert_eq!(
        (a.triangles, a.vertices, a.genus),
        (b.triangles, b.vertices, b.genus)
    );
    assert!((a.volume_mm3 - b.volume_mm3).abs() < 1e-9 * a.volume_mm3);
}
