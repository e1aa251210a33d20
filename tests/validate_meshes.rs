//! The validators on hand-built meshes: reference counts, χ, genus and volumes are derived
//! by hand in `fixtures/meshes.rs`, and every defect is checked in both the full and the
//! streaming validator.

#[path = "fixtures/meshes.rs"]
mod meshes;

use meshes::*;
use soller::mesh::{IndexedMesh, MeshError, MeshSink};
use soller::validate::{Expect, MeshReport, StreamValidator, ValidationError, check_mesh};

fn both(m: &IndexedMesh) -> (MeshReport, MeshReport) {
    (check_mesh(m), stream_report(m))
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

/// The fields both validators must agree on whenever the stream one can see everything.
fn assert_agree(full: &MeshReport, stream: &MeshReport) {
    assert_eq!(full.check, "full");
    assert_eq!(stream.check, "stream");
    assert_eq!(full.triangles, stream.triangles, "triangles");
    assert_eq!(full.vertices, stream.vertices, "vertices");
    assert_eq!(full.edges, stream.edges, "edges");
    assert_eq!(full.components, stream.components, "components");
    assert_eq!(full.boundary_edges, stream.boundary_edges, "boundary edges");
    assert_eq!(
        full.non_manifold_edges, stream.non_manifold_edges,
        "nm edges"
    );
    assert_eq!(
        full.inconsistent_edges, stream.inconsistent_edges,
        "inconsistent"
    );
    assert_eq!(
        full.degenerate_triangles, stream.degenerate_triangles,
        "degenerate"
    );
    assert_eq!(
        full.unreferenced_vertices, stream.unreferenced_vertices,
        "unreferenced"
    );
    assert_eq!(full.watertight, stream.watertight, "watertight");
    assert_eq!(full.oriented, stream.oriented, "oriented");
    assert_eq!(full.euler_characteristic, stream.euler_characteristic, "χ");
    assert_eq!(full.genus, stream.genus, "genus");
    assert!(close(full.volume_mm3, stream.volume_mm3, 1e-12), "volume");
    assert!(close(full.area_mm2, stream.area_mm2, 1e-12), "area");
    assert_eq!(full.bbox_mm, stream.bbox_mm, "bbox");
    assert_eq!(stream.non_manifold_vertices, None);
    assert!(stream.peak_open_edges.is_some());
}

#[allow(clippy::too_many_arguments)]
fn assert_good(r: &MeshReport, v: u64, t: u64, e: u64, chi: i64, genus: i64, vol: f64, area: f64) {
    assert_eq!(r.vertices, v, "V");
    assert_eq!(r.triangles, t, "F");
    assert_eq!(r.edges, e, "E");
    assert_eq!(r.euler_characteristic, chi, "χ");
    assert_eq!(r.genus, Some(genus), "genus");
    assert_eq!(r.components, 1);
    assert!(r.watertight && r.oriented && r.manifold);
    assert_eq!(
        r.boundary_edges + r.non_manifold_edges + r.inconsistent_edges,
        0
    );
    assert_eq!(
        r.degenerate_triangles + r.duplicate_triangles + r.unreferenced_vertices,
        0
    );
    assert!(
        close(r.volume_mm3, vol, 1e-12),
        "volume {} vs {vol}",
        r.volume_mm3
    );
    assert!(
        close(r.area_mm2, area, 1e-12),
        "area {} vs {area}",
        r.area_mm2
    );
    assert_eq!(r.problem_count, 0, "{:?}", r.problems);
    assert!(r.problems.is_empty());
    let e = Expect {
        genus: Some(genus),
        volume_mm3: Some(vol),
        volume_rel_tol: 1e-9,
        min_edge_mm: None,
    };
    assert_eq!(r.verify(&e), Ok(()));
    assert!(r.is_valid());
}

#[test]
fn unit_cube_counts_genus_volume() {
    let (f, s) = both(&unit_cube());
    // V = 8, F = 12, E = 18, χ = 2, genus 0, volume 1, area 6.
    assert_good(&f, 8, 12, 18, 2, 0, 1.0, 6.0);
    assert_good(&s, 8, 12, 18, 2, 0, 1.0, 6.0);
    assert_eq!(f.non_manifold_vertices, Some(0));
    assert_eq!(f.bbox_mm, [[0.0; 3], [1.0; 3]]);
    assert_agree(&f, &s);
}

#[test]
fn square_torus_has_genus_one() {
    let (f, s) = both(&square_torus());
    // V = 16, F = 32, E = 48, χ = 0, genus 1, volume (9 − 1)·1 = 8, area 32.
    assert_good(&f, 16, 32, 48, 0, 1, 8.0, 32.0);
    assert_good(&s, 16, 32, 48, 0, 1, 8.0, 32.0);
    assert_agree(&f, &s);
    let wrong = Expect {
        genus: Some(0),
        ..Expect::default()
    };
    assert_eq!(
        f.verify(&wrong),
        Err(ValidationError::WrongGenus {
            expected: 0,
            found: 1
        })
    );
}

#[test]
fn grid_plates_have_one_handle_per_hole() {
    // Same solid as the hand-written square torus, built from cells: V = 32, F = 64.
    let (f, s) = both(&grid_plate(3, 3, &[(1, 1)], 1.0));
    assert_good(&f, 32, 64, 96, 0, 1, 8.0, 32.0);
    assert_agree(&f, &s);
    // Two holes: V = 48, F = 100, E = 150, χ = −2, genus 2, volume 13, area 50.
    let (f, s) = both(&two_hole_plate());
    assert_good(&f, 48, 100, 150, -2, 2, 13.0, 50.0);
    assert_agree(&f, &s);
    // 7 × 7 cells with 9 holes at odd (i, j), height 2.5: S = 40, W = 28 + 36 = 64,
    // F = 160 + 128 = 288, V = 128, E = 432, χ = −16, genus 9, volume 100, area 2·40 + 64·2.5.
    let holes: Vec<(u32, u32)> = [1, 3, 5]
        .iter()
        .flat_map(|&i| [1, 3, 5].map(move |j| (i, j)))
        .collect();
    let (f, s) = both(&grid_plate(7, 7, &holes, 2.5));
    assert_good(&f, 128, 288, 432, -16, 9, 100.0, 240.0);
    assert_agree(&f, &s);
}

#[test]
fn removed_triangle_is_an_open_edge() {
    for base in [unit_cube(), square_torus(), two_hole_plate()] {
        let t = 1;
        let [x, y, z] = base.triangles[t];
        let m = remove_triangle(&base, t);
        let (f, s) = both(&m);
        assert_agree(&f, &s);
        for r in [&f, &s] {
            assert!(!r.watertight);
            assert!(r.oriented);
            assert_eq!(r.boundary_edges, 3);
            assert_eq!(r.genus, None);
            // Edges unchanged, one face fewer.
            assert_eq!(
                r.euler_characteristic,
                check_mesh(&base).euler_characteristic - 1
            );
            // The open directed edges are the twins of the removed triangle's edges.
            match r.verify(&Expect::default()) {
                Err(ValidationError::OpenEdge { a, b }) => {
                    assert!([(y, x), (z, y), (x, z)].contains(&(a, b)), "{a} → {b}")
                }
                other => panic!("expected OpenEdge, got {other:?}"),
            }
        }
    }
}

#[test]
fn flipped_triangle_is_inconsistent_orientation() {
    for base in [unit_cube(), square_torus(), two_hole_plate()] {
        let t = 3;
        let m = flip_triangle(&base, t);
        let [x, y, z] = m.triangles[t];
        let (f, s) = both(&m);
        assert_agree(&f, &s);
        for r in [&f, &s] {
            assert!(r.watertight, "each edge still has two triangles");
            assert!(!r.oriented);
            assert_eq!(r.inconsistent_edges, 3);
            assert_eq!(r.genus, None);
            match r.verify(&Expect::default()) {
                Err(ValidationError::InconsistentOrientation { a, b }) => {
                    assert!([(x, y), (y, z), (z, x)].contains(&(a, b)), "{a} → {b}")
                }
                other => panic!("expected InconsistentOrientation, got {other:?}"),
            }
        }
        assert_eq!(f.non_manifold_vertices, Some(0));
    }
}

#[test]
fn all_flipped_is_inward_with_negative_volume() {
    for (base, vol, genus) in [
        (unit_cube(), 1.0, 0),
        (square_torus(), 8.0, 1),
        (two_hole_plate(), 13.0, 2),
    ] {
        let (f, s) = both(&flip_all(&base));
        assert_agree(&f, &s);
        for r in [&f, &s] {
            assert!(r.watertight && r.oriented);
            assert!(close(r.volume_mm3, -vol, 1e-12));
            assert_eq!(
                r.genus,
                Some(genus),
                "topology does not care about the direction"
            );
            match r.verify(&Expect::default()) {
                Err(ValidationError::InwardOrientation { volume }) => {
                    assert!(close(volume, -vol, 1e-12))
                }
                other => panic!("expected InwardOrientation, got {other:?}"),
            }
        }
    }
}

#[test]
fn duplicated_triangle_is_found() {
    for base in [unit_cube(), square_torus(), two_hole_plate()] {
        let n = base.triangles.len();
        // Appended at the end: the full check names it; the stream one has already closed
        // the original's edges, so it sees the copy as three open edges.
        let m = duplicate_triangle(&base, 0, n);
        let f = check_mesh(&m);
        assert_eq!(f.duplicate_triangles, 1);
        assert_eq!(f.non_manifold_edges, 3);
        assert!(!f.watertight && !f.manifold);
        assert_eq!(
            f.verify(&Expect::default()),
            Err(ValidationError::DuplicateTriangle {
                triangle: n as u64,
                first: 0
            })
        );
        let s = stream_report(&m);
        assert!(!s.watertight);
        assert_eq!(s.boundary_edges, 3);
        assert!(s.verify(&Expect::default()).is_err());
        // Right after the original, while its edges are open: the stream one names it too.
        let m = duplicate_triangle(&base, 0, 1);
        let (f, s) = both(&m);
        assert_agree(&f, &s);
        for r in [&f, &s] {
            assert_eq!(r.duplicate_triangles, 1);
            assert_eq!(r.non_manifold_edges, 3);
            assert_eq!(
                r.verify(&Expect::default()),
                Err(ValidationError::DuplicateTriangle {
                    triangle: 1,
                    first: 0
                })
            );
        }
    }
}

#[test]
fn reversed_copy_counts_as_duplicate_in_full_check() {
    let mut m = unit_cube();
    let [a, b, c] = m.triangles[0];
    m.triangles.push([a, c, b]);
    let f = check_mesh(&m);
    assert_eq!(f.duplicate_triangles, 1);
    assert!(!f.manifold);
}

#[test]
fn sliver_is_degenerate_but_closed() {
    let m = cube_with_sliver();
    let (f, s) = both(&m);
    assert_agree(&f, &s);
    for r in [&f, &s] {
        // V = 9, F = 14, E = 21, χ = 2, genus 0, volume 1.
        assert_eq!((r.vertices, r.triangles, r.edges), (9, 14, 21));
        assert!(r.watertight && r.oriented && r.manifold);
        assert_eq!(r.genus, Some(0));
        assert!(close(r.volume_mm3, 1.0, 1e-12));
        assert_eq!(r.degenerate_triangles, 1);
        assert_eq!(
            r.verify(&Expect::default()),
            Err(ValidationError::DegenerateTriangle {
                triangle: 13,
                area: 0.0
            })
        );
    }
}

#[test]
fn near_collinear_threshold() {
    // Height 1e-13 over a base of 1: area 5e-14 ≤ 1e-12 · 1 → degenerate.
    // Height 1e-9: area 5e-10 > 1e-12 → not degenerate.
    for (hgt, degenerate) in [(1e-13, true), (1e-9, false)] {
        let m = IndexedMesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, hgt, 0.0]],
            triangles: vec![[0, 1, 2]],
        };
        let (f, s) = both(&m);
        assert_eq!(f.degenerate_triangles, u64::from(degenerate), "h = {hgt}");
        assert_eq!(s.degenerate_triangles, u64::from(degenerate), "h = {hgt}");
    }
}

#[test]
fn repeated_vertex_id_is_degenerate_and_opens_edges() {
    let mut m = unit_cube();
    m.triangles[0] = [0, 0, 1];
    let (f, s) = both(&m);
    assert_agree(&f, &s);
    for r in [&f, &s] {
        assert_eq!(r.degenerate_triangles, 1);
        assert_eq!(r.boundary_edges, 3);
        assert!(matches!(
            r.verify(&Expect::default()),
            Err(ValidationError::OpenEdge { .. })
        ));
        assert!(
            r.first_problems()
                .contains(&ValidationError::DegenerateTriangle {
                    triangle: 0,
                    area: 0.0
                })
        );
    }
}

#[test]
fn cubes_sharing_a_vertex_are_not_manifold() {
    let m = cubes_sharing_vertex();
    let (f, s) = both(&m);
    for r in [&f, &s] {
        // V = 15, E = 36, F = 24, χ = 3, one component: 2C − χ = −1 is impossible.
        assert_eq!((r.vertices, r.edges, r.triangles), (15, 36, 24));
        assert_eq!(r.euler_characteristic, 3);
        assert_eq!(r.components, 1);
        assert!(r.watertight && r.oriented, "every edge is a proper pair");
        assert!(!r.manifold);
        assert_eq!(r.genus, None);
        assert!(close(r.volume_mm3, 2.0, 1e-12));
    }
    assert_eq!(f.non_manifold_vertices, Some(1));
    assert_eq!(
        f.verify(&Expect::default()),
        Err(ValidationError::NonManifoldVertex { vertex: 6, fans: 2 })
    );
    // The stream validator cannot see the pinch itself, only through χ.
    assert_eq!(
        s.verify(&Expect::default()),
        Err(ValidationError::ImpossibleEuler {
            euler_characteristic: 3,
            components: 1
        })
    );
}

#[test]
fn disjoint_cubes_are_disconnected() {
    let (f, s) = both(&two_disjoint_cubes());
    assert_agree(&f, &s);
    for r in [&f, &s] {
        assert_eq!(r.components, 2);
        assert_eq!(r.euler_characteristic, 4);
        assert_eq!(r.genus, Some(0));
        assert!(close(r.volume_mm3, 2.0, 1e-12));
        assert_eq!(
            r.verify(&Expect::default()),
            Err(ValidationError::Disconnected { components: 2 })
        );
    }
}

#[test]
fn unreferenced_vertex_is_reported() {
    let mut m = unit_cube();
    m.positions.push([0.5, 0.5, 0.5]);
    let (f, s) = both(&m);
    assert_agree(&f, &s);
    for r in [&f, &s] {
        assert_eq!(r.vertices, 9);
        assert_eq!(r.unreferenced_vertices, 1);
        assert_eq!(
            r.euler_characteristic, 2,
            "χ counts referenced vertices only"
        );
        assert_eq!(r.genus, Some(0));
        assert_eq!(
            r.verify(&Expect::default()),
            Err(ValidationError::UnreferencedVertex { vertex: 8 })
        );
    }
}

#[test]
fn empty_and_out_of_range() {
    let (f, s) = both(&IndexedMesh::default());
    for r in [&f, &s] {
        assert_eq!(r.verify(&Expect::default()), Err(ValidationError::Empty));
        assert!(!r.watertight);
    }
    let mut m = unit_cube();
    m.triangles[5] = [0, 1, 99];
    let f = check_mesh(&m);
    assert_eq!(
        f.verify(&Expect::default()),
        Err(ValidationError::IndexOutOfRange {
            triangle: 5,
            vertex: 99,
            vertices: 8
        })
    );
}

#[test]
fn wrong_volume_reports_relative_error() {
    let r = check_mesh(&unit_cube());
    let e = Expect {
        genus: Some(0),
        volume_mm3: Some(1.25),
        volume_rel_tol: 1e-6,
        min_edge_mm: None,
    };
    match r.verify(&e) {
        Err(ValidationError::WrongVolume {
            expected,
            found,
            rel_error,
            tolerance,
        }) => {
            assert_eq!(expected, 1.25);
            assert!(close(found, 1.0, 1e-12));
            assert!(close(rel_error, 0.2, 1e-12));
            assert_eq!(tolerance, 1e-6);
        }
        other => panic!("expected WrongVolume, got {other:?}"),
    }
}

#[test]
fn volume_far_from_origin_is_exact() {
    // A naive sum of tetrahedra from the origin loses everything at 1e6 mm (terms of
    // ~1e17 cancelling to 1); from the bbox centre with compensated summation it is exact.
    for o in [[1e6, -2e6, 3e6], [123456.789, 0.001, -98765.4321]] {
        let (f, s) = both(&cube(o, 1.0));
        for r in [&f, &s] {
            assert!((r.volume_mm3 - 1.0).abs() < 1e-9, "{}", r.volume_mm3);
        }
    }
    // Exactly representable coordinates (scale 1/8): the volume 8/512 must come out exact.
    let (f, s) = both(&square_torus_scaled(0.125, [5e5, -5e5, 1e3]));
    for r in [&f, &s] {
        assert_eq!(r.volume_mm3, 0.015625);
        assert_eq!(r.genus, Some(1));
    }
}

#[test]
fn stream_frontier_stays_at_perimeter_size() {
    // 60 × 60 cells, sweep order: open edges stay O(n), far below the 2·10⁴ edges.
    let n = 60;
    let holes: Vec<(u32, u32)> = (0..n / 2 - 1)
        .flat_map(|i| (0..n / 2 - 1).map(move |j| (2 * i + 1, 2 * j + 1)))
        .collect();
    let m = grid_plate(n, n, &holes, 1.0);
    let (f, s) = both(&m);
    assert_agree(&f, &s);
    assert_eq!(f.genus, Some(holes.len() as i64));
    let peak = s.peak_open_edges.unwrap();
    assert!(peak < 40 * u64::from(n), "peak frontier {peak} for n = {n}");
    assert!(peak * 20 < s.edges, "peak {peak}, edges {}", s.edges);
}

#[test]
fn stream_accepts_any_interleaving() {
    let m = two_hole_plate();
    let mut a = StreamValidator::new();
    feed_interleaved(&m, &mut a).unwrap();
    let mut b = StreamValidator::new();
    m.replay(&mut b).unwrap();
    let (a, b) = (a.into_report().unwrap(), b.into_report().unwrap());
    assert_eq!(a, b);
    assert_eq!(a.genus, Some(2));
}

#[test]
fn stream_enforces_the_protocol() {
    let m = unit_cube();
    let h = header(&m);
    // Vertex ids out of order.
    let mut v = StreamValidator::new();
    v.begin(&h).unwrap();
    v.vertex(0, m.positions[0]).unwrap();
    assert!(matches!(
        v.vertex(2, m.positions[2]),
        Err(MeshError::Protocol(_))
    ));
    // Id beyond the header.
    let mut v = StreamValidator::new();
    v.begin(&h).unwrap();
    assert!(matches!(
        v.triangle([0, 1, 8], [[0.0; 3]; 3]),
        Err(MeshError::Protocol(_))
    ));
    // Fewer triangles than announced.
    let mut v = StreamValidator::new();
    v.begin(&h).unwrap();
    for (i, p) in m.positions.iter().enumerate() {
        v.vertex(i as u32, *p).unwrap();
    }
    assert!(matches!(v.finish(), Err(MeshError::Protocol(_))));
    // A header bounding box that is not the vertices' box.
    let mut bad = h;
    bad.bbox.max[2] = 1.5;
    let mut v = StreamValidator::new();
    v.begin(&bad).unwrap();
    for (i, p) in m.positions.iter().enumerate() {
        v.vertex(i as u32, *p).unwrap();
    }
    for t in &m.triangles {
        v.triangle(*t, t.map(|i| m.positions[i as usize])).unwrap();
    }
    assert!(matches!(v.finish(), Err(MeshError::Protocol(_))));
    assert!(v.report().is_none());
}

#[test]
fn report_serialises_to_json() {
    let r = check_mesh(&square_torus());
    let j: serde_json::Value = serde_json::to_value(&r).unwrap();
    assert_eq!(j["genus"], 1);
    assert_eq!(j["euler_characteristic"], 0);
    assert_eq!(j["watertight"], true);
    assert_eq!(j["volume_mm3"], 8.0);
    assert_eq!(
        j["bbox_mm"],
        serde_json::json!([[0.0, 0.0, 0.0], [3.0, 3.0, 1.0]])
    );
    assert!(j.get("first_of_kind").is_none());
    let bad = check_mesh(&remove_triangle(&square_torus(), 0));
    let j = serde_json::to_value(&bad).unwrap();
    assert_eq!(j["genus"], serde_json::Value::Null);
    assert_eq!(j["problem_count"], 3);
    assert!(j["problems"][0].as_str().unwrap().contains("open edge"));
}
