//! Binary STL writer and STL reader (binary, ASCII, welding, malformed files).

#[path = "fixtures/meshes.rs"]
mod meshes;

use std::path::{Path, PathBuf};

use meshes::*;
use soller::io::stl::{StlFlavor, StlWriter, read_stl, read_stl_flavor};
use soller::mesh::{Aabb, IndexedMesh, MeshError, MeshHeader, MeshSink};
use soller::validate::check_mesh;

fn stl_bytes(m: &IndexedMesh) -> Vec<u8> {
    let mut w = StlWriter::new(Vec::new());
    m.replay(&mut w).unwrap();
    w.into_inner()
}

fn write_tmp(dir: &tempfile::TempDir, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn f32_at(b: &[u8], o: usize) -> f32 {
    f32::from_le_bytes(b[o..o + 4].try_into().unwrap())
}

fn parse_reason(r: Result<IndexedMesh, MeshError>) -> String {
    match r {
        Err(MeshError::Parse { reason, format, .. }) => {
            assert_eq!(format, "STL");
            reason
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

/// An unwelded binary STL written by hand: every triangle with its own vertex copies.
fn hand_binary(header: &[u8; 80], tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut b = header.to_vec();
    b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in tris {
        b.extend_from_slice(&[0u8; 12]); // normal left zero, as some exporters do
        for v in t {
            for c in v {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0, 0]);
    }
    b
}

fn soup(m: &IndexedMesh) -> Vec<[[f32; 3]; 3]> {
    m.triangles
        .iter()
        .map(|t| t.map(|i| m.positions[i as usize].map(|c| c as f32)))
        .collect()
}

#[test]
fn header_count_and_records() {
    let m = unit_cube();
    let b = stl_bytes(&m);
    assert_eq!(b.len(), 84 + 50 * 12);
    let head = std::str::from_utf8(&b[..80]).unwrap();
    assert!(head.starts_with("soller "), "{head:?}");
    assert!(!head.starts_with("solid"));
    assert!(
        head.trim_end().ends_with("binary STL, units: mm"),
        "{head:?}"
    );
    assert!(head.contains(env!("CARGO_PKG_VERSION")));
    assert!(head.ends_with(' '), "padded with spaces");
    assert_eq!(u32::from_le_bytes(b[80..84].try_into().unwrap()), 12);
    // Face normals of the cube, in the fixture's triangle order.
    let normals = [
        [0.0, 0.0, -1.0],
        [0.0, 0.0, 1.0],
        [0.0, -1.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [-1.0, 0.0, 0.0],
    ];
    for (k, t) in m.triangles.iter().enumerate() {
        let r = &b[84 + 50 * k..84 + 50 * (k + 1)];
        let n = [f32_at(r, 0), f32_at(r, 4), f32_at(r, 8)];
        assert_eq!(n, normals[k / 2], "triangle {k}");
        for (j, &vid) in t.iter().enumerate() {
            let v = [0, 1, 2].map(|c| f32_at(r, 12 + 12 * j + 4 * c));
            assert_eq!(v, m.positions[vid as usize].map(|c| c as f32));
        }
        assert_eq!(&r[48..50], &[0, 0], "attribute byte count");
    }
}

#[test]
fn normals_are_unit_for_skewed_triangles() {
    let m = IndexedMesh {
        positions: vec![[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 4.0, 12.0]],
        triangles: vec![[0, 1, 2]],
    };
    let b = stl_bytes(&m);
    // (3,0,0) × (0,4,12) = (0, −36, 12); |·| = √1440.
    let l = 1440f64.sqrt();
    let n = [f32_at(&b, 84), f32_at(&b, 88), f32_at(&b, 92)];
    assert_eq!(n, [0.0, (-36.0 / l) as f32, (12.0 / l) as f32]);
}

#[test]
fn round_trip_welds_back() {
    let dir = tempfile::tempdir().unwrap();
    // Coordinates that are not f32-exact, and a negative offset.
    for (m, genus, vol) in [
        (square_torus(), 1, 8.0),
        (
            square_torus_scaled(3.3, [-1.7, 2.9, 0.3]),
            1,
            8.0 * 3.3f64.powi(3),
        ),
        (two_hole_plate(), 2, 13.0),
    ] {
        let p = write_tmp(&dir, "a.stl", &stl_bytes(&m));
        let (back, flavor) = read_stl_flavor(&p).unwrap();
        assert_eq!(flavor, StlFlavor::Binary);
        assert_eq!(back.positions.len(), m.positions.len());
        assert_eq!(back.triangles.len(), m.triangles.len());
        let r = check_mesh(&back);
        assert_eq!(r.genus, Some(genus));
        assert!(r.watertight && r.oriented && r.manifold);
        assert!(
            (r.volume_mm3 - vol).abs() <= 1e-6 * vol,
            "{} vs {vol}",
            r.volume_mm3
        );
        // Ids are in first-appearance order.
        let mut seen = 0u32;
        for t in &back.triangles {
            for &i in t {
                assert!(i <= seen);
                if i == seen {
                    seen += 1;
                }
            }
        }
    }
}

#[test]
fn unwelded_soup_welds_including_negative_zero() {
    let dir = tempfile::tempdir().unwrap();
    let m = unit_cube();
    let mut tris = soup(&m);
    // Some copies of the zero coordinates written as −0.0: they must weld with +0.0.
    for (k, t) in tris.iter_mut().enumerate() {
        for v in t.iter_mut() {
            for c in v.iter_mut() {
                if *c == 0.0 && k % 2 == 1 {
                    *c = -0.0;
                }
            }
        }
    }
    let mut head = [b' '; 80];
    head[..9].copy_from_slice(b"other cad");
    let p = write_tmp(&dir, "soup.stl", &hand_binary(&head, &tris));
    let back = read_stl(&p).unwrap();
    assert_eq!(
        back.positions.len(),
        8,
        "36 corner copies weld to 8 vertices"
    );
    assert_eq!(back.triangles.len(), 12);
    assert!(
        back.positions
            .iter()
            .flatten()
            .all(|c| c.to_bits() != (-0.0f64).to_bits())
    );
    let r = check_mesh(&back);
    assert_eq!((r.genus, r.euler_characteristic), (Some(0), 2));
    assert_eq!(r.volume_mm3, 1.0);
}

#[test]
fn ascii_fixture_parses() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/cube_ascii.stl");
    let (m, flavor) = read_stl_flavor(&p).unwrap();
    assert_eq!(flavor, StlFlavor::Ascii);
    assert_eq!((m.positions.len(), m.triangles.len()), (8, 12));
    let r = check_mesh(&m);
    assert!(r.is_valid(), "{:?}", r.problems);
    assert_eq!(r.genus, Some(0));
    assert_eq!(r.volume_mm3, 1.0);
    assert_eq!(r.area_mm2, 6.0);
}

#[test]
fn ascii_polygon_facets_and_multiple_solids() {
    let dir = tempfile::tempdir().unwrap();
    // A quad facet (fanned into two triangles) in one solid, a triangle in a second one.
    let text = "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                vertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid a\n\
                solid b\nfacet normal 0 0 1\nouter loop\nvertex 0 0 1\nvertex 1 0 1\n\
                vertex 1 1 1e0\nendloop\nendfacet\nendsolid\n";
    let p = write_tmp(&dir, "multi.stl", text.as_bytes());
    let m = read_stl(&p).unwrap();
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [4, 5, 6]]);
}

#[test]
fn binary_with_solid_header_is_binary() {
    let dir = tempfile::tempdir().unwrap();
    let mut b = stl_bytes(&square_torus());
    b[..12].copy_from_slice(b"solid  torus");
    let p = write_tmp(&dir, "solid.stl", &b);
    let (m, flavor) = read_stl_flavor(&p).unwrap();
    assert_eq!(flavor, StlFlavor::Binary);
    assert_eq!((m.positions.len(), m.triangles.len()), (16, 32));
    assert_eq!(check_mesh(&m).genus, Some(1));
}

#[test]
fn malformed_files_are_parse_errors() {
    let dir = tempfile::tempdir().unwrap();
    let good = stl_bytes(&unit_cube());
    // Truncated in the last record.
    let p = write_tmp(&dir, "t.stl", &good[..good.len() - 10]);
    assert!(parse_reason(read_stl(&p)).contains("truncated"));
    // Shorter than a header.
    let p = write_tmp(&dir, "short.stl", &good[..40]);
    assert!(parse_reason(read_stl(&p)).contains("truncated"));
    // Empty file.
    let p = write_tmp(&dir, "empty.stl", b"");
    assert!(parse_reason(read_stl(&p)).contains("truncated"));
    // Count too small for the data.
    let mut b = good.clone();
    b[80..84].copy_from_slice(&11u32.to_le_bytes());
    let p = write_tmp(&dir, "count.stl", &b);
    assert!(parse_reason(read_stl(&p)).contains("bad triangle count"));
    // A NaN coordinate.
    let mut b = good.clone();
    b[84 + 50 * 3 + 16..84 + 50 * 3 + 20].copy_from_slice(&f32::NAN.to_le_bytes());
    let p = write_tmp(&dir, "nan.stl", &b);
    let r = parse_reason(read_stl(&p));
    assert!(r.contains("non-finite") && r.contains("triangle 3"), "{r}");
    // ASCII: missing endsolid, bad number, infinite coordinate, wrong keyword.
    let cube = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/cube_ascii.stl"),
    )
    .unwrap();
    let cut = cube.rfind("endsolid").unwrap();
    for (name, text, needle) in [
        ("noend.stl", cube[..cut].to_string(), "endsolid"),
        (
            "num.stl",
            cube.replacen("vertex   1.0", "vertex   1.0x", 1),
            "not a number",
        ),
        (
            "inf.stl",
            cube.replacen("vertex   1.0", "vertex   inf", 1),
            "non-finite",
        ),
        (
            "kw.stl",
            cube.replacen("outer loop", "outer lop", 1),
            "expected `loop`",
        ),
    ] {
        let p = write_tmp(&dir, name, text.as_bytes());
        let r = parse_reason(read_stl(&p));
        assert!(r.contains(needle), "{name}: {r}");
    }
    // Missing file: an I/O error, not a parse error.
    assert!(matches!(
        read_stl(&dir.path().join("nope.stl")),
        Err(MeshError::Io { .. })
    ));
}

#[test]
fn too_many_triangles_is_a_format_limit_before_writing() {
    let mut w = StlWriter::new(Vec::new());
    let h = MeshHeader {
        vertices: 3,
        triangles: u64::from(u32::MAX) + 1,
        bbox: Aabb {
            min: [0.0; 3],
            max: [1.0; 3],
        },
    };
    match w.begin(&h) {
        Err(e @ MeshError::FormatLimit { .. }) => assert!(e.is_input_error()),
        other => panic!("expected FormatLimit, got {other:?}"),
    }
    assert!(w.into_inner().is_empty());
}

#[test]
fn wrong_triangle_count_is_a_protocol_error() {
    let m = unit_cube();
    let mut w = StlWriter::new(Vec::new());
    let mut h = header(&m);
    h.triangles = 13;
    w.begin(&h).unwrap();
    for t in &m.triangles {
        w.triangle(*t, t.map(|i| m.positions[i as usize])).unwrap();
    }
    assert!(matches!(w.finish(), Err(MeshError::Protocol(_))));
}

#[test]
fn large_stream_spans_several_buffers() {
    // 80 × 80 plate with 39² holes: 32 324 triangles, more than one 1 MiB buffer.
    let holes: Vec<(u32, u32)> = (0..39)
        .flat_map(|i| (0..39).map(move |j| (2 * i + 1, 2 * j + 1)))
        .collect();
    let m = grid_plate(80, 80, &holes, 1.0);
    assert_eq!(m.triangles.len(), 32_324);
    assert!(m.triangles.len() * 50 > 1 << 20);
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("big.stl");
    let f = std::fs::File::create(&p).unwrap();
    let mut w = StlWriter::with_path(f, p.display().to_string());
    feed_interleaved(&m, &mut w).unwrap();
    drop(w.into_inner());
    assert_eq!(
        std::fs::metadata(&p).unwrap().len(),
        84 + 50 * m.triangles.len() as u64
    );
    let back = read_stl(&p).unwrap();
    assert_eq!(back.positions.len(), m.positions.len());
    let r = check_mesh(&back);
    assert_eq!(r.genus, Some(holes.len() as i64));
    // 6400 − 1521 solid cells of height 1.
    assert_eq!(r.volume_mm3, 4879.0);
}
