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
    assert!(out.contains("8.000000 mm³"), "{out}");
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
