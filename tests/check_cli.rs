//! `soller check` through the real binary: exit codes, table, JSON.

#[path = "fixtures/meshes.rs"]
mod meshes;

use std::path::{Path, PathBuf};
use std::process::Command;

use meshes::*;
use serde_json::Value;
use soller::io::glb::GlbWriter;
use soller::io::stl::StlWriter;
use soller::mesh::IndexedMesh;

fn soller(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn stl(dir: &tempfile::TempDir, name: &str, m: &IndexedMesh) -> PathBuf {
    let p = dir.path().join(name);
    let mut w = StlWriter::new(std::fs::File::create(&p).unwrap());
    m.replay(&mut w).unwrap();
    p
}

fn glb(dir: &tempfile::TempDir, name: &str, m: &IndexedMesh) -> PathBuf {
    let p = dir.path().join(name);
    let f = std::fs::File::create(&p).unwrap();
    let g = f.try_clone().unwrap();
    let mut w = GlbWriter::new(f, g, "collimator");
    m.replay(&mut w).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn good_stl_passes_with_genus_and_volume() {
    let dir = tempfile::tempdir().unwrap();
    let p = stl(&dir, "torus.stl", &square_torus());
    let (code, out, err) = soller(&[
        "check",
        s(&p),
        "--expect-genus",
        "1",
        "--expect-volume",
        "8 mm3",
    ]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(
        out.contains("genus") && out.contains("result: PASS"),
        "{out}"
    );
    assert!(out.contains(" 8 mm³\n"), "{out}");
    // Engineering formatting: no figure carries f32 noise or a run of zeros (issue 14).
    for tok in out.split(|c: char| !(c.is_ascii_digit() || c == '.')) {
        let digits = tok.chars().filter(char::is_ascii_digit).count();
        assert!(
            !tok.contains('.') || digits <= 7,
            "{tok} has {digits} digits in:\n{out}"
        );
    }
    assert!(out.contains("binary"), "{out}");
    // Other units for the expected volume: 8 mm³ = 0.008 cm³.
    let (code, out, _) = soller(&["check", s(&p), "--expect-volume", "0.008 cm3"]);
    assert_eq!(code, 0, "{out}");
}

#[test]
fn json_output_parses() {
    let dir = tempfile::tempdir().unwrap();
    for (p, format) in [
        (stl(&dir, "plate.stl", &two_hole_plate()), "stl-binary"),
        (glb(&dir, "plate.glb", &two_hole_plate()), "glb"),
    ] {
        let (code, out, err) = soller(&["check", s(&p), "--json", "--expect-genus", "2"]);
        assert_eq!(code, 0, "{out}\n{err}");
        let j: Value = serde_json::from_str(&out).unwrap();
        assert_eq!(j["format"], format);
        assert_eq!(j["units"]["length"], "mm");
        assert_eq!(j["units"]["volume"], "mm3");
        assert_eq!(j["passed"], true);
        assert_eq!(j["failure"], Value::Null);
        assert_eq!(j["genus"], 2);
        assert_eq!(j["euler_characteristic"], -2);
        assert_eq!(j["watertight"], true);
        assert_eq!(j["triangles"], 100);
        assert_eq!(j["vertices"], 48);
        // GLB stores f32 metres: 5 mm comes back as 5.0000001 mm.
        let vol = j["volume_mm3"].as_f64().unwrap();
        assert!((vol - 13.0).abs() < 1e-6 * 13.0, "{vol}");
        let x1 = j["bbox_mm"][1][0].as_f64().unwrap();
        assert!((x1 - 5.0).abs() < 1e-6, "{x1}");
    }
}

#[test]
fn open_edge_fails_with_exit_1_and_still_reports() {
    let dir = tempfile::tempdir().unwrap();
    let p = stl(&dir, "open.stl", &remove_triangle(&unit_cube(), 4));
    let (code, out, _) = soller(&["check", s(&p)]);
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("open edge") && out.contains("result: FAIL"),
        "{out}"
    );
    let (code, out, _) = soller(&["check", s(&p), "--json"]);
    assert_eq!(code, 1);
    let j: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["passed"], false);
    assert_eq!(j["watertight"], false);
    assert_eq!(j["boundary_edges"], 3);
    assert!(j["failure"].as_str().unwrap().contains("open edge"));
}

#[test]
fn wrong_expectations_fail_with_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let p = glb(&dir, "torus.glb", &square_torus());
    let (code, out, _) = soller(&["check", s(&p), "--expect-genus", "0"]);
    assert_eq!(code, 1);
    assert!(out.contains("wrong genus: expected 0, found 1"), "{out}");
    let (code, out, _) = soller(&["check", s(&p), "--expect-volume", "9 mm3"]);
    assert_eq!(code, 1);
    assert!(out.contains("wrong volume"), "{out}");
}

#[test]
fn unreadable_input_or_bad_flags_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let junk = dir.path().join("junk.stl");
    std::fs::write(
        &junk,
        b"this is not a mesh at all, just some text that is long enough to pass 84 bytes ......",
    )
    .unwrap();
    let (code, _, err) = soller(&["check", s(&junk)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.starts_with("error: "), "{err}");
    let junk_glb = dir.path().join("junk.glb");
    std::fs::write(&junk_glb, b"glTF\x02\0\0\0garbage").unwrap();
    let (code, _, err) = soller(&["check", s(&junk_glb)]);
    assert_eq!(code, 2, "{err}");
    let (code, _, _) = soller(&["check", s(&dir.path().join("missing.stl"))]);
    assert_eq!(code, 2);
    let good = stl(&dir, "cube.stl", &unit_cube());
    for bad in [
        vec!["--expect-volume", "8"],
        vec!["--expect-volume", "8 furlongs"],
        vec!["--expect-genus", "one"],
        vec!["--no-such-flag"],
    ] {
        let mut args = vec!["check", s(&good)];
        args.extend(bad.iter());
        let (code, _, err) = soller(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
    }
}

#[test]
fn ascii_fixture_and_unknown_extension() {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/cube_ascii.stl");
    let (code, out, err) = soller(&["check", s(&fixture), "--json", "--expect-volume", "1 mm3"]);
    assert_eq!(code, 0, "{out}\n{err}");
    let j: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["format"], "stl-ascii");
    assert_eq!(j["vertices"], 8);
    // A GLB with another extension is recognised by its magic bytes.
    let dir = tempfile::tempdir().unwrap();
    let p = glb(&dir, "mesh.bin", &unit_cube());
    let (code, out, _) = soller(&["check", s(&p), "--json"]);
    assert_eq!(code, 0, "{out}");
    let j: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["format"], "glb");
}

// ---------------------------------------------------------------------------------------
// 3MF, OBJ, and files that are not meshes: told apart by content.
// ---------------------------------------------------------------------------------------

fn threemf(dir: &tempfile::TempDir, name: &str, m: &IndexedMesh) -> PathBuf {
    let p = dir.path().join(name);
    let f = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
    let mut w = soller::io::threemf::ThreeMfWriter::new(f, "collimator");
    m.replay(&mut w).unwrap();
    use std::io::Write;
    w.into_inner().unwrap().flush().unwrap();
    p
}

fn check_json(p: &Path) -> Value {
    let (code, out, err) = soller(&["check", s(p), "--json"]);
    assert_eq!(code, 0, "{out}\n{err}");
    serde_json::from_str(&out).unwrap()
}

/// A plate from soller, as STL and as 3MF: the same verdict, genus and volume (3MF keeps the
/// f64 coordinates, STL rounds them to f32, hence the 1e-6).
#[test]
fn threemf_from_soller_matches_its_stl() {
    use soller::geometry::{Plate, PlateSpec};
    use soller::model::{Lattice, Outline};
    let plate = Plate::new(PlateSpec {
        lattice: Lattice::Hexagonal,
        pitch: 1.6,
        wall: 0.8,
        height: 6.0,
        outline: Outline::Circle { diameter: 12.0 },
        border: 0.7,
        chord_tolerance: 0.01,
        bend_radius: None,
        bend_tolerance: 0.001,
    })
    .unwrap();
    let mut m = IndexedMesh::default();
    plate.emit(&mut m).unwrap();
    let dir = tempfile::tempdir().unwrap();
    // Named .stl on purpose: the content decides, not the name.
    let a = check_json(&threemf(&dir, "plate-really-3mf.stl", &m));
    let b = check_json(&stl(&dir, "plate.stl", &m));
    assert_eq!(a["format"], "3mf");
    assert_eq!(a["source_unit"], "millimeter");
    assert_eq!(b["format"], "stl-binary");
    for k in [
        "passed",
        "genus",
        "euler_characteristic",
        "triangles",
        "vertices",
    ] {
        assert_eq!(a[k], b[k], "{k}");
    }
    assert_eq!(a["genus"], plate.holes() as i64);
    let (va, vb) = (
        a["volume_mm3"].as_f64().unwrap(),
        b["volume_mm3"].as_f64().unwrap(),
    );
    let v = plate.analytic_volume();
    assert!((va - v).abs() <= 1e-9 * v, "3MF {va} vs analytic {v}");
    assert!((vb - va).abs() <= 1e-6 * va, "STL {vb} vs 3MF {va}");
}

/// trimesh writes the 3MF (an annulus moved by a build transform); check must pass it with
/// trimesh's own volume, genus 1 and the moved bounds.
#[test]
fn threemf_from_trimesh_passes() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("trimesh.3mf");
    let script = format!(
        r#"
import trimesh, json
ring = trimesh.creation.annulus(r_min=2, r_max=4, height=5, sections=24)
s = trimesh.Scene()
s.add_geometry(ring, transform=trimesh.transformations.translation_matrix([40, 2, 3]))
open({path:?}, "wb").write(s.export(file_type="3mf"))
back = trimesh.load({path:?}, force="mesh")
print(json.dumps({{"volume": ring.volume, "bounds": back.bounds.tolist()}}))
"#,
        path = p.display().to_string()
    );
    let py = python();
    let out = Command::new(&py)
        .args(["-c", &script])
        .output()
        .unwrap_or_else(|e| panic!("cannot run {py}: {e}"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let t: Value = serde_json::from_slice(&out.stdout).unwrap();
    let j = check_json(&p);
    assert_eq!(j["format"], "3mf");
    assert_eq!(j["passed"], true);
    assert_eq!(j["genus"], 1, "an annulus");
    let v = t["volume"].as_f64().unwrap();
    let got = j["volume_mm3"].as_f64().unwrap();
    assert!((got - v).abs() <= 1e-9 * v, "{got} vs trimesh {v}");
    // The build transform moved the ring to x ∈ [36, 44]: the same bounds as trimesh's.
    assert!(
        (j["bbox_mm"][0][0].as_f64().unwrap() - 36.0).abs() < 1e-9,
        "{j}"
    );
    for a in 0..2 {
        for c in 0..3 {
            let ours = j["bbox_mm"][a][c].as_f64().unwrap();
            let theirs = t["bounds"][a][c].as_f64().unwrap();
            assert!(
                (ours - theirs).abs() < 1e-9,
                "bbox {a} {c}: {ours} vs {theirs}"
            );
        }
    }
}

/// A hand-made 3MF in inches: a 1-inch cube is 25.4³ mm³.
#[test]
fn threemf_units_are_converted_to_mm() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("inch.3mf");
    let mut z = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
    let o = zip::write::SimpleFileOptions::default();
    z.start_file("_rels/.rels", o).unwrap();
    z.write_all(br#"<?xml version="1.0"?><Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships"><Relationship Target="/3D/cube.model" Id="r" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>"#).unwrap();
    z.start_file("3D/cube.model", o).unwrap();
    let c = unit_cube();
    let mut xml = String::from(
        r#"<?xml version="1.0"?><model unit="inch" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02"><resources><object id="5"><mesh><vertices>"#,
    );
    for q in &c.positions {
        xml += &format!(r#"<vertex x="{}" y="{}" z="{}"/>"#, q[0], q[1], q[2]);
    }
    xml += "</vertices><triangles>";
    for t in &c.triangles {
        xml += &format!(r#"<triangle v1="{}" v2="{}" v3="{}"/>"#, t[0], t[1], t[2]);
    }
    xml += r#"</triangles></mesh></object></resources><build><item objectid="5"/></build></model>"#;
    z.write_all(xml.as_bytes()).unwrap();
    z.finish().unwrap();
    let j = check_json(&p);
    assert_eq!(j["source_unit"], "inch");
    let v = j["volume_mm3"].as_f64().unwrap();
    assert!((v - 25.4f64.powi(3)).abs() < 1e-9 * v, "{v}");
    let (code, out, _) = soller(&["check", s(&p)]);
    assert_eq!(code, 0);
    assert!(out.contains("inch (shown in mm)"), "{out}");
}

#[test]
fn obj_is_read_as_a_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("torus.obj");
    let m = square_torus();
    let mut text = String::from("# square torus\no torus\n");
    for q in &m.positions {
        text += &format!("v {} {} {}\n", q[0], q[1], q[2]);
    }
    for t in &m.triangles {
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(&p, text).unwrap();
    let (code, out, err) = soller(&[
        "check",
        s(&p),
        "--expect-genus",
        "1",
        "--expect-volume",
        "8 mm3",
    ]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("(obj)") && out.contains("read as mm"), "{out}");
}

/// Runs check on `bytes` saved as `name`; it must exit 2 with one `error:` line that names
/// what the file is.
fn refused(name: &str, bytes: &[u8], needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(name);
    std::fs::write(&p, bytes).unwrap();
    let (code, out, err) = soller(&["check", s(&p)]);
    assert_eq!(code, 2, "{name}: {out}\n{err}");
    assert!(out.is_empty(), "{name}: nothing on stdout, got {out}");
    assert_eq!(err.lines().count(), 1, "{name}: one line, got {err}");
    assert!(err.starts_with("error: file = "), "{name}: {err}");
    assert!(err.contains(needle), "{name}: expected `{needle}` in {err}");
    assert!(
        err.contains("reads STL, GLB, 3MF, OBJ and PLY"),
        "{name}: {err}"
    );
}

#[test]
fn step_is_refused_naming_its_schema() {
    use soller::geometry::{Plate, PlateSpec};
    use soller::model::{Lattice, Outline};
    let plate = Plate::new(PlateSpec {
        lattice: Lattice::Square,
        pitch: 1.6,
        wall: 0.8,
        height: 6.0,
        outline: Outline::Rectangle {
            width: 6.0,
            depth: 6.0,
        },
        border: 1.0,
        chord_tolerance: 0.01,
        bend_radius: None,
        bend_tolerance: 0.001,
    })
    .unwrap();
    let (_, bytes) = soller::io::step::write_step(&plate, Vec::new(), "c.step", "<t>").unwrap();
    // Named .stl: a STEP file must not be parsed as an STL whatever its name.
    refused(
        "collimator.stl",
        &bytes,
        "STEP file (ISO 10303-21, schema AUTOMOTIVE_DESIGN",
    );
}

/// A PLY from another writer (trimesh, binary and ASCII) reads as a mesh: trimesh's own
/// volume and an annulus's genus 1.
#[test]
fn ply_from_trimesh_is_read_as_a_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("ring-binary.ply");
    let ascii = dir.path().join("ring-ascii.ply");
    let script = format!(
        r#"
import trimesh, json
ring = trimesh.creation.annulus(r_min=2, r_max=4, height=5, sections=24)
open({bin:?}, "wb").write(ring.export(file_type="ply", encoding="binary"))
open({ascii:?}, "wb").write(ring.export(file_type="ply", encoding="ascii"))
print(json.dumps({{"volume": ring.volume, "faces": len(ring.faces)}}))
"#,
        bin = bin.display().to_string(),
        ascii = ascii.display().to_string()
    );
    let py = python();
    let out = Command::new(&py).args(["-c", &script]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let t: Value = serde_json::from_slice(&out.stdout).unwrap();
    let v = t["volume"].as_f64().unwrap();
    for p in [&bin, &ascii] {
        let j = check_json(p);
        assert_eq!(j["format"], "ply", "{j}");
        assert_eq!(j["passed"], true, "{j}");
        assert_eq!(j["genus"], 1, "an annulus: {j}");
        assert_eq!(j["triangles"].as_u64(), t["faces"].as_u64());
        let got = j["volume_mm3"].as_f64().unwrap();
        // trimesh writes float32 coordinates; the volume agrees to float precision.
        assert!((got - v).abs() <= 1e-6 * v, "{got} vs trimesh {v}");
    }
}

/// A PLY whose payload is cut short is a parse error naming the format, not a panic.
#[test]
fn truncated_ply_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("mesh.ply");
    std::fs::write(
        &p,
        b"ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nend_header\n\x00\x00",
    )
    .unwrap();
    let (code, out, err) = soller(&["check", s(&p)]);
    assert_ne!(code, 0, "{out}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("PLY"), "{err}");
}

#[test]
fn html_is_refused() {
    refused(
        "report.stl",
        b"<!DOCTYPE html>\n<html lang=\"en\"><head><title>Soller report</title></head></html>\n",
        "an HTML document",
    );
}

#[test]
fn svg_is_refused() {
    refused(
        "lc_cut.svg",
        b"<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\"></svg>\n",
        "an SVG drawing",
    );
}

#[test]
fn gltf_json_is_refused_with_advice() {
    refused(
        "scene.gltf",
        br#"{"asset": {"version": "2.0"}, "buffers": [{"uri": "scene.bin", "byteLength": 8}]}"#,
        "export it as GLB",
    );
}

#[test]
fn zip_without_a_model_is_refused() {
    use std::io::Write;
    let mut buf = std::io::Cursor::new(Vec::new());
    let mut z = zip::ZipWriter::new(&mut buf);
    z.start_file("readme.txt", zip::write::SimpleFileOptions::default())
        .unwrap();
    z.write_all(b"hello").unwrap();
    z.finish().unwrap();
    refused(
        "parts.3mf",
        buf.get_ref(),
        "ZIP archive without a 3MF model part",
    );
}

#[test]
fn unknown_binary_is_refused_with_its_first_bytes() {
    refused(
        "blob.dat",
        b"\x7fELF\x02\x01\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00",
        "first bytes 7f 45 4c 46 02 01 01 00",
    );
}

#[test]
fn plain_text_is_refused() {
    refused(
        "notes.stl",
        b"just some notes about the collimator\n",
        "a text file",
    );
}

/// The test venv's Python (`SOLLER_PYTHON`, set by scripts/test.sh).
fn python() -> String {
    std::env::var("SOLLER_PYTHON").unwrap_or_else(|_| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("target/pyenv/bin/python")
            .display()
            .to_string()
    })
}
