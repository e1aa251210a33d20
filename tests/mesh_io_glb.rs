//! GLB writer and reader: layout, JSON content, exact POSITION min/max, round trip, format
//! limits, node transforms, accessor layouts, malformed files.

#[path = "fixtures/meshes.rs"]
mod meshes;

use std::fs::File;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use meshes::*;
use serde_json::{Value, json};
use soller::io::glb::{GlbWriter, MATERIAL_NAME, UNITS_NOTE, read_glb};
use soller::mesh::{Aabb, IndexedMesh, MeshError, MeshHeader, MeshSink};
use soller::validate::check_mesh;

/// Writes `m` to `path` with two handles from `File::try_clone` (shared file offset).
fn write_glb(m: &IndexedMesh, path: &Path) {
    let f = File::create(path).unwrap();
    let g = f.try_clone().unwrap();
    let mut w = GlbWriter::new(f, g, "collimator").with_path(path.display().to_string());
    feed_interleaved(m, &mut w).unwrap();
    assert_eq!(w.file_len(), Some(std::fs::metadata(path).unwrap().len()));
}

struct Glb {
    json: Value,
    json_len: usize,
    bin: Vec<u8>,
}

/// Splits a GLB by hand, asserting the container invariants.
fn split(bytes: &[u8]) -> Glb {
    let u = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap()) as usize;
    assert_eq!(&bytes[0..4], b"glTF");
    assert_eq!(u(4), 2, "version");
    assert_eq!(u(8), bytes.len(), "header length = file length");
    let jl = u(12);
    assert_eq!(&bytes[16..20], b"JSON");
    assert_eq!(jl % 4, 0, "JSON chunk length multiple of 4");
    let json_bytes = &bytes[20..20 + jl];
    let text = std::str::from_utf8(json_bytes).unwrap();
    assert_eq!(
        text.trim_end_matches(' ').len() + (jl - text.trim_end().len()),
        jl
    );
    let json: Value = serde_json::from_str(text.trim_end()).unwrap();
    let bo = 20 + jl;
    let bl = u(bo);
    assert_eq!(&bytes[bo + 4..bo + 8], b"BIN\0");
    assert_eq!(bl % 4, 0, "BIN chunk length multiple of 4");
    assert_eq!(bo + 8 + bl, bytes.len(), "chunks fill the file exactly");
    Glb {
        json,
        json_len: jl,
        bin: bytes[bo + 8..].to_vec(),
    }
}

fn f32s(b: &[u8]) -> Vec<f32> {
    b.chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// A mesh with coordinates that are not f32-exact, negative y, and non-trivial extents.
fn test_mesh() -> IndexedMesh {
    square_torus_scaled(1.1, [-3.3, -7.7, 0.1])
}

#[test]
fn container_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.glb");
    let m = test_mesh();
    write_glb(&m, &p);
    let bytes = std::fs::read(&p).unwrap();
    let g = split(&bytes);
    let j = &g.json;
    assert_eq!(j["asset"]["version"], "2.0");
    assert_eq!(
        j["asset"]["generator"],
        format!("soller {}", env!("CARGO_PKG_VERSION"))
    );
    assert_eq!(j["asset"]["extras"]["units"], UNITS_NOTE);
    assert_eq!(j["scene"], 0);
    assert_eq!(j["scenes"][0]["nodes"], json!([0]));
    assert_eq!(j["nodes"][0]["name"], "collimator");
    assert_eq!(j["nodes"][0]["mesh"], 0);
    assert_eq!(j["meshes"][0]["name"], "collimator");
    let prim = &j["meshes"][0]["primitives"][0];
    assert_eq!(prim["mode"], 4);
    assert_eq!(prim["attributes"]["POSITION"], 0);
    assert_eq!(prim["indices"], 1);
    assert_eq!(prim["material"], 0);
    let mat = &j["materials"][0];
    assert_eq!(mat["name"], MATERIAL_NAME);
    assert_eq!(mat["pbrMetallicRoughness"]["metallicFactor"], 0.0);
    assert_eq!(mat["pbrMetallicRoughness"]["roughnessFactor"], 0.8);
    assert_eq!(mat["doubleSided"], false);
    let (v, t) = (m.positions.len() as u64, m.triangles.len() as u64);
    let pos = &j["accessors"][0];
    assert_eq!(pos["componentType"], 5126);
    assert_eq!(pos["type"], "VEC3");
    assert_eq!(pos["count"], v);
    let idx = &j["accessors"][1];
    assert_eq!(idx["componentType"], 5125);
    assert_eq!(idx["type"], "SCALAR");
    assert_eq!(idx["count"], 3 * t);
    assert!(idx.get("min").is_none() && idx.get("max").is_none());
    assert_eq!(j["bufferViews"][0]["target"], 34962);
    assert_eq!(j["bufferViews"][1]["target"], 34963);
    assert_eq!(j["bufferViews"][0]["byteLength"], 12 * v);
    assert_eq!(j["bufferViews"][1]["byteOffset"], 12 * v);
    assert_eq!(j["bufferViews"][1]["byteLength"], 12 * t);
    assert_eq!(j["buffers"][0]["byteLength"], 12 * (v + t));
    assert_eq!(g.bin.len() as u64, 12 * (v + t));
    assert_eq!(bytes.len(), 12 + 8 + g.json_len + 8 + g.bin.len());
    // Indices are the mesh's, in order.
    let ids: Vec<u32> = g.bin[12 * v as usize..]
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(ids, m.triangles.concat());
}

#[test]
fn positions_are_metres_y_up_and_min_max_exact() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.glb");
    let m = test_mesh();
    write_glb(&m, &p);
    let g = split(&std::fs::read(&p).unwrap());
    let v = m.positions.len();
    let data = f32s(&g.bin[..12 * v]);
    for (k, q) in data.chunks_exact(3).enumerate() {
        let [x, y, z] = m.positions[k];
        assert_eq!(
            q,
            [
                (x / 1000.0) as f32,
                (z / 1000.0) as f32,
                (-y / 1000.0) as f32
            ]
        );
    }
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for q in data.chunks_exact(3) {
        for c in 0..3 {
            lo[c] = lo[c].min(q[c]);
            hi[c] = hi[c].max(q[c]);
        }
    }
    let acc = &g.json["accessors"][0];
    for c in 0..3 {
        // Parsed as f64 (as a validator does), the JSON value must *be* the f32 extreme.
        assert_eq!(
            acc["min"][c].as_f64().unwrap(),
            f64::from(lo[c]),
            "min[{c}]"
        );
        assert_eq!(
            acc["max"][c].as_f64().unwrap(),
            f64::from(hi[c]),
            "max[{c}]"
        );
    }
    // The mapping is a proper rotation: the signed volume in glTF coordinates is positive
    // and equals 8·1.1³ mm³ = 8·1.1³·1e-9 m³ (to f32 precision).
    let pt = |i: u32| {
        let q = &data[3 * i as usize..3 * i as usize + 3];
        [q[0] as f64, q[1] as f64, q[2] as f64]
    };
    let mut vol = 0.0;
    for t in &m.triangles {
        let [a, b, c] = t.map(pt);
        vol += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0]))
            / 6.0;
    }
    let expected = 8.0 * 1.1f64.powi(3) * 1e-9;
    assert!(
        (vol - expected).abs() < 1e-5 * expected,
        "{vol} vs {expected}"
    );
}

#[test]
fn round_trip_gives_the_mesh_back_in_mm_z_up() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.glb");
    for (m, genus, vol) in [
        (test_mesh(), 1, 8.0 * 1.1f64.powi(3)),
        (two_hole_plate(), 2, 13.0),
        (unit_cube(), 0, 1.0),
    ] {
        write_glb(&m, &p);
        let back = read_glb(&p).unwrap();
        assert_eq!(back.triangles, m.triangles);
        assert_eq!(back.positions.len(), m.positions.len());
        for (a, b) in back.positions.iter().zip(&m.positions) {
            for c in 0..3 {
                // f32 metres: relative 2⁻²⁴ of the coordinate, plus the ×1000 rounding.
                assert!(
                    (a[c] - b[c]).abs() <= 1.2e-7 * b[c].abs() + 1e-12,
                    "{a:?} vs {b:?}"
                );
            }
        }
        let r = check_mesh(&back);
        assert!(r.is_valid(), "{:?}", r.problems);
        assert_eq!(r.genus, Some(genus));
        assert!((r.volume_mm3 - vol).abs() <= 1e-6 * vol);
    }
}

#[test]
fn works_with_atomic_file_handles() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("atomic.glb");
    let af = soller::build::stage::AtomicFile::create(&target).unwrap();
    {
        let mut w = GlbWriter::new(af.file(), af.reopen().unwrap(), "collimator");
        two_hole_plate().replay(&mut w).unwrap();
    }
    af.commit().unwrap();
    let back = read_glb(&target).unwrap();
    assert_eq!(check_mesh(&back).genus, Some(2));
    // Same bytes as through File::try_clone, and deterministic.
    let other = dir.path().join("other.glb");
    write_glb(&two_hole_plate(), &other);
    assert_eq!(
        std::fs::read(&target).unwrap(),
        std::fs::read(&other).unwrap()
    );
    // And through one in-memory cursor pair copied together.
    let mut w = GlbWriter::new(
        Cursor::new(Vec::new()),
        Cursor::new(Vec::new()),
        "collimator",
    );
    two_hole_plate().replay(&mut w).unwrap();
    let (a, b) = w.into_inner();
    let (a, b) = (a.into_inner(), b.into_inner());
    // Each cursor holds its own region; overlaying them gives the file.
    let mut merged = a.clone();
    merged.resize(b.len().max(a.len()), 0);
    let idx_start = a.len();
    merged[idx_start..].copy_from_slice(&b[idx_start..]);
    assert_eq!(merged, std::fs::read(&other).unwrap());
}

#[test]
fn format_limits_are_reported_before_writing() {
    let bbox = Aabb {
        min: [0.0; 3],
        max: [1.0; 3],
    };
    for (vertices, triangles, what) in [
        (u64::from(u32::MAX) + 1, 10, "vertex count"),
        (100_000_000, 300_000_000, "BIN chunk"),
        // 12·(V + T) = 4 294 967 292 fits u32, but not with the headers and JSON.
        (300_000_000, 57_913_941, "file length"),
    ] {
        let mut w = GlbWriter::new(Cursor::new(Vec::new()), Cursor::new(Vec::new()), "x");
        match w.begin(&MeshHeader {
            vertices,
            triangles,
            bbox,
        }) {
            Err(e @ MeshError::FormatLimit { .. }) => {
                assert!(e.to_string().contains(what), "{e}");
                assert!(e.is_input_error());
            }
            other => panic!("expected FormatLimit for {vertices}/{triangles}, got {other:?}"),
        }
        let (a, b) = w.into_inner();
        assert!(a.into_inner().is_empty() && b.into_inner().is_empty());
    }
}

#[test]
fn protocol_violations() {
    let m = unit_cube();
    let h = header(&m);
    let new = || GlbWriter::new(Cursor::new(Vec::new()), Cursor::new(Vec::new()), "x");
    // Out-of-order vertex.
    let mut w = new();
    w.begin(&h).unwrap();
    assert!(matches!(
        w.vertex(1, m.positions[1]),
        Err(MeshError::Protocol(_))
    ));
    // A header box larger than the data: min/max would be wrong, so finish refuses.
    let mut bad = h;
    bad.bbox.min[0] = -1.0;
    let mut w = new();
    w.begin(&bad).unwrap();
    for (i, p) in m.positions.iter().enumerate() {
        w.vertex(i as u32, *p).unwrap();
    }
    for t in &m.triangles {
        w.triangle(*t, t.map(|i| m.positions[i as usize])).unwrap();
    }
    assert!(matches!(w.finish(), Err(MeshError::Protocol(_))));
    // Empty mesh.
    let mut w = new();
    let e = w.begin(&header(&IndexedMesh::default()));
    assert!(matches!(e, Err(MeshError::Protocol(_))));
}

// ---------------------------------------------------------------------------------------
// Reading GLB files written by hand (as other tools write them).
// ---------------------------------------------------------------------------------------

fn build_glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut j = serde_json::to_vec(json).unwrap();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    out.extend_from_slice(&(b.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&b);
    out
}

fn save(dir: &tempfile::TempDir, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// The unit cube in glTF coordinates (metres, y up): corner (x,y,z) mm ↦ (x, z, −y)/1000…
/// here simply a 0.01 m cube [0, 0.01]³ in glTF space, triangles CCW from outside in that
/// (right-handed) space. Returned as (positions, indices).
fn gltf_cube() -> (Vec<[f32; 3]>, Vec<u32>) {
    let c = unit_cube();
    let pos = c
        .positions
        .iter()
        .map(|p| p.map(|v| (v * 0.01) as f32))
        .collect();
    (pos, c.triangles.concat())
}

fn pos_bytes(p: &[[f32; 3]]) -> Vec<u8> {
    p.iter()
        .flat_map(|v| v.iter().flat_map(|c| c.to_le_bytes()))
        .collect()
}

fn doc(accessors: Value, views: Value, bin_len: usize, nodes: Value, meshes: Value) -> Value {
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "meshes": meshes,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin_len}],
    })
}

/// glTF (X, Y, Z) m → (1000X, −1000Z, 1000Y) mm.
fn to_mm(q: [f64; 3]) -> [f64; 3] {
    [1000.0 * q[0], -1000.0 * q[2], 1000.0 * q[1]]
}

fn assert_points(got: &[[f64; 3]], want: &[[f64; 3]]) {
    assert_eq!(got.len(), want.len());
    for (a, b) in got.iter().zip(want) {
        for c in 0..3 {
            assert!((a[c] - b[c]).abs() < 1e-4, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn reads_u16_indices_and_node_transforms() {
    let dir = tempfile::tempdir().unwrap();
    let (pos, idx) = gltf_cube();
    let mut bin = pos_bytes(&pos);
    let ioff = bin.len();
    bin.extend(idx.iter().flat_map(|&i| (i as u16).to_le_bytes()));
    let accessors = json!([
        {"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3"},
        {"bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR"},
    ]);
    let views = json!([
        {"buffer": 0, "byteOffset": 0, "byteLength": ioff},
        {"buffer": 0, "byteOffset": ioff, "byteLength": 72},
    ]);
    let meshes = json!([{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}]);
    // Root: translation (1, 2, 3) m; child: scale 2; grandchild: 90° about +Y, with the mesh.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let nodes = json!([
        {"translation": [1.0, 2.0, 3.0], "children": [1]},
        {"scale": [2.0, 2.0, 2.0], "children": [2]},
        {"rotation": [0.0, h, 0.0, h], "mesh": 0},
    ]);
    let p = save(
        &dir,
        "tr.glb",
        &build_glb(&doc(accessors, views, bin.len(), nodes, meshes), &bin),
    );
    let m = read_glb(&p).unwrap();
    // Rotation by +90° about Y maps (x, y, z) → (z, y, −x); then ×2, then +(1, 2, 3).
    let want: Vec<[f64; 3]> = pos
        .iter()
        .map(|q| {
            let [x, y, z] = q.map(f64::from);
            to_mm([1.0 + 2.0 * z, 2.0 + 2.0 * y, 3.0 - 2.0 * x])
        })
        .collect();
    assert_points(&m.positions, &want);
    let r = check_mesh(&m);
    assert!(r.is_valid(), "{:?}", r.problems);
    // A 0.02 m = 20 mm cube.
    assert!((r.volume_mm3 - 8000.0).abs() < 1e-2, "{}", r.volume_mm3);
}

#[test]
fn reads_interleaved_u8_strips_matrix_and_mirror() {
    let dir = tempfile::tempdir().unwrap();
    let (pos, idx) = gltf_cube();
    // Interleaved POSITION + a dummy 3-float attribute: stride 24, POSITION at offset 12,
    // and a 4-byte prefix in the view.
    let mut bin = vec![0u8; 4];
    for p in &pos {
        bin.extend_from_slice(&[0u8; 12]);
        bin.extend(p.iter().flat_map(|c| c.to_le_bytes()));
    }
    let ioff = bin.len();
    bin.extend(idx.iter().map(|&i| i as u8));
    let accessors = json!([
        {"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": 8, "type": "VEC3"},
        {"bufferView": 1, "componentType": 5121, "count": 36, "type": "SCALAR"},
    ]);
    let views = json!([
        {"buffer": 0, "byteOffset": 4, "byteLength": ioff - 4, "byteStride": 24},
        {"buffer": 0, "byteOffset": ioff, "byteLength": 36},
    ]);
    let meshes = json!([{"primitives": [
        {"attributes": {"POSITION": 0}, "indices": 1, "mode": 4},
        {"attributes": {"POSITION": 0}, "mode": 1}
    ]}]);
    // Column-major matrix: mirror x (det < 0) and translate by (0.5, 0, 0).
    let nodes = json!([{"matrix": [
        -1.0, 0.0, 0.0, 0.0,
        0.0, 1.0, 0.0, 0.0,
        0.0, 0.0, 1.0, 0.0,
        0.5, 0.0, 0.0, 1.0
    ], "mesh": 0}]);
    let p = save(
        &dir,
        "mx.glb",
        &build_glb(&doc(accessors, views, bin.len(), nodes, meshes), &bin),
    );
    let m = read_glb(&p).unwrap();
    assert_eq!(m.triangles.len(), 12, "the line primitive is skipped");
    let want: Vec<[f64; 3]> = pos
        .iter()
        .map(|q| {
            let [x, y, z] = q.map(f64::from);
            to_mm([0.5 - x, y, z])
        })
        .collect();
    assert_points(&m.positions, &want);
    let r = check_mesh(&m);
    // A mirror reverses winding; the reader flips triangles back to keep normals outward.
    assert!(r.is_valid(), "{:?}", r.problems);
    assert!((r.volume_mm3 - 1000.0).abs() < 1e-3, "{}", r.volume_mm3);
}

#[test]
fn reads_non_indexed_and_triangle_strip() {
    let dir = tempfile::tempdir().unwrap();
    // Non-indexed soup of the cube + a strip (two triangles of a unit square).
    let (pos, idx) = gltf_cube();
    let soup: Vec<[f32; 3]> = idx.iter().map(|&i| pos[i as usize]).collect();
    let strip: Vec<[f32; 3]> = vec![
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [0.0, 1.0, 1.0],
        [1.0, 1.0, 1.0],
    ];
    let mut bin = pos_bytes(&soup);
    let soff = bin.len();
    bin.extend(pos_bytes(&strip));
    let accessors = json!([
        {"bufferView": 0, "componentType": 5126, "count": 36, "type": "VEC3"},
        {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
    ]);
    let views = json!([
        {"buffer": 0, "byteOffset": 0, "byteLength": soff},
        {"buffer": 0, "byteOffset": soff, "byteLength": 48},
    ]);
    let meshes = json!([{"primitives": [
        {"attributes": {"POSITION": 0}},
        {"attributes": {"POSITION": 1}, "mode": 5}
    ]}]);
    let p = save(
        &dir,
        "soup.glb",
        &build_glb(
            &doc(accessors, views, bin.len(), json!([{"mesh": 0}]), meshes),
            &bin,
        ),
    );
    let m = read_glb(&p).unwrap();
    assert_eq!(m.positions.len(), 40);
    assert_eq!(m.triangles.len(), 14);
    // Strip (glTF spec): triangle i is (v_i, v_{i+1+i%2}, v_{i+2-i%2}): (0,1,2), (1,3,2);
    // the latter is the same cycle as (2,1,3). Vertices 36.. are the strip's.
    assert_eq!(m.triangles[12], [36, 37, 38]);
    assert_eq!(m.triangles[13], [38, 37, 39]);
    // Welding recovers the closed cube from the soup part.
    let cube_only = IndexedMesh {
        positions: m.positions[..36].to_vec(),
        triangles: m.triangles[..12].to_vec(),
    };
    let (w, merged) = cube_only.weld_by_position();
    assert_eq!(merged, 28);
    let r = check_mesh(&w);
    assert!(r.is_valid(), "{:?}", r.problems);
    assert_eq!(r.genus, Some(0));
}

#[test]
fn malformed_glb_is_a_parse_error() {
    let dir = tempfile::tempdir().unwrap();
    let good_path = dir.path().join("good.glb");
    write_glb(&unit_cube(), &good_path);
    let good = std::fs::read(&good_path).unwrap();
    let g = split(&good);
    let reason = |bytes: &[u8]| match read_glb(&save(&dir, "bad.glb", bytes)) {
        Err(MeshError::Parse { reason, format, .. }) => {
            assert_eq!(format, "GLB");
            reason
        }
        other => panic!("expected a parse error, got {other:?}"),
    };
    assert!(reason(&good[..good.len() - 4]).contains("truncated"));
    assert!(reason(&good[..8]).contains("truncated"));
    let mut b = good.clone();
    b[0] = b'x';
    assert!(reason(&b).contains("magic"));
    let mut b = good.clone();
    b[4] = 1;
    assert!(reason(&b).contains("version"));
    // Chunk length beyond the file.
    let mut b = good.clone();
    b[12..16].copy_from_slice(&(good.len() as u32).to_le_bytes());
    assert!(reason(&b).contains("beyond"));
    // Broken JSON.
    let mut b = good.clone();
    b[20] = b'[';
    assert!(reason(&b).contains("JSON"));
    // Index beyond the vertex count.
    let mut bin = g.bin.clone();
    let at = 12 * 8 + 4 * 5;
    bin[at..at + 4].copy_from_slice(&9u32.to_le_bytes());
    assert!(reason(&build_glb(&g.json, &bin)).contains("index 9"));
    // Accessor beyond its view.
    let mut j = g.json.clone();
    j["accessors"][0]["count"] = json!(9);
    assert!(reason(&build_glb(&j, &g.bin)).contains("beyond"));
    // Huge offsets must not overflow.
    let mut j = g.json.clone();
    j["accessors"][0]["byteOffset"] = json!(u64::MAX - 3);
    assert!(reason(&build_glb(&j, &g.bin)).contains("beyond"));
    // Wrong component type for POSITION.
    let mut j = g.json.clone();
    j["accessors"][0]["componentType"] = json!(5123);
    assert!(reason(&build_glb(&j, &g.bin)).contains("componentType"));
    // Required extension (e.g. Draco).
    let mut j = g.json.clone();
    j["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    assert!(reason(&build_glb(&j, &g.bin)).contains("KHR_draco_mesh_compression"));
    // External buffer.
    let mut j = g.json.clone();
    j["buffers"][0]["uri"] = json!("data.bin");
    assert!(reason(&build_glb(&j, &g.bin)).contains("URI"));
    // Node cycle.
    let mut j = g.json.clone();
    j["nodes"][0]["children"] = json!([0]);
    assert!(reason(&build_glb(&j, &g.bin)).contains("twice"));
    // Non-finite position.
    let mut bin = g.bin.clone();
    bin[0..4].copy_from_slice(&f32::INFINITY.to_le_bytes());
    assert!(reason(&build_glb(&g.json, &bin)).contains("non-finite"));
    // Missing file is I/O.
    assert!(matches!(
        read_glb(&dir.path().join("missing.glb")),
        Err(MeshError::Io { .. })
    ));
}
