//! `soller check`, issue 19 ("one verdict per design"): a multi-part GLB scene is checked
//! part by part, the problems list says why a result fails, OBJ vertices are cited 1-based,
//! and a closed stdout does not kill the command.

#[path = "fixtures/meshes.rs"]
mod meshes;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use meshes::*;
use serde_json::{Value, json};
use soller::io::glb::scene::{Material, Node, Scene, write_scene_glb};
use soller::mesh::IndexedMesh;
use soller::validate::check_mesh;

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

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A scene as `soller build` writes `assembly.glb`: named nodes, one geometry each.
fn scene_glb(dir: &tempfile::TempDir, parts: &[(&str, &IndexedMesh)]) -> PathBuf {
    let p = dir.path().join("assembly.glb");
    let scene = Scene {
        name: "test stack".into(),
        geometries: parts
            .iter()
            .map(|(n, m)| (n.to_string(), *m as &dyn soller::io::glb::scene::MeshSource))
            .collect(),
        materials: vec![Material::from_srgb("grey", [128, 128, 128], 1.0)],
        nodes: parts
            .iter()
            .enumerate()
            .map(|(i, (n, _))| Node {
                name: n.to_string(),
                geometry: i,
                material: 0,
                translation_mm: [0.0; 3],
                extras: json!({}),
            })
            .collect(),
    };
    let mut f = std::fs::File::create(&p).unwrap();
    write_scene_glb(&scene, &mut f, s(&p)).unwrap();
    p
}

/// A square torus (genus 1, volume 8) with a unit cube standing on its top face: the two
/// parts share the square (0,0,1)–(1,1,1), so the concatenated, welded mesh is not manifold,
/// but each part is a valid closed surface.
fn touching_parts() -> (IndexedMesh, IndexedMesh) {
    (square_torus(), cube([0.0, 0.0, 1.0], 1.0))
}

#[test]
fn a_scene_of_touching_parts_passes_part_by_part() {
    let dir = tempfile::tempdir().unwrap();
    let (torus, block) = touching_parts();
    let p = scene_glb(&dir, &[("plate", &torus), ("block", &block)]);
    // The bug: read as one mesh, the touching parts fail as non-manifold.
    let (whole, _) = soller::io::glb::read_glb(&p).unwrap().weld_by_position();
    let r = check_mesh(&whole);
    assert!(!r.is_valid(), "the concatenation should fail: {r:?}");

    let (code, out, err) = soller(&["check", s(&p)]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("2 parts"), "{out}");
    assert!(out.contains("part 1 of 2: plate"), "{out}");
    assert!(out.contains("part 2 of 2: block"), "{out}");
    let sum = out
        .lines()
        .find(|l| l.trim_start().starts_with("genus (sum)"));
    assert_eq!(
        sum.and_then(|l| l.split_whitespace().last()),
        Some("1"),
        "{out}"
    );
    assert!(out.ends_with("result: PASS (2 of 2 parts pass)\n"), "{out}");

    let (code, out, _) = soller(&["check", s(&p), "--json", "--expect-genus", "1"]);
    assert_eq!(code, 0, "{out}");
    let j: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["passed"], true);
    assert_eq!(j["genus"], 1);
    assert_eq!(j["triangles"], 32 + 12);
    let v = j["volume_mm3"].as_f64().unwrap();
    assert!((v - 9.0).abs() < 1e-5, "{v}");
    let parts = j["parts"].as_array().unwrap();
    assert_eq!(parts.len(), 2);
    assert_eq!(parts[0]["name"], "plate");
    assert_eq!(parts[0]["genus"], 1);
    assert_eq!(parts[0]["triangles"], 32);
    assert_eq!(parts[1]["name"], "block");
    assert_eq!(parts[1]["genus"], 0);
    assert_eq!(parts[1]["vertices"], 8);
    assert_eq!(parts[1]["watertight"], true);
}

#[test]
fn a_broken_part_fails_the_scene_by_name_and_totals_meet_expectations() {
    let dir = tempfile::tempdir().unwrap();
    let (torus, block) = touching_parts();
    let open = remove_triangle(&block, 0);
    let p = scene_glb(&dir, &[("plate", &torus), ("lid", &open)]);
    let (code, out, _) = soller(&["check", s(&p)]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("part `lid`: open edge"), "{out}");
    assert!(out.contains("(1 of 2 parts pass)"), "{out}");

    // Expectations apply to the totals: genus 1 + 0, volume 8 + 1.
    let p = scene_glb(&dir, &[("plate", &torus), ("block", &block)]);
    let (code, out, _) = soller(&["check", s(&p), "--expect-genus", "1"]);
    assert_eq!(code, 0, "{out}");
    let (code, out, _) = soller(&[
        "check",
        s(&p),
        "--expect-volume",
        "9 mm3",
        "--volume-tol",
        "1e-5",
    ]);
    assert_eq!(code, 0, "{out}");
    let (code, out, _) = soller(&["check", s(&p), "--expect-genus", "2"]);
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("      - all parts: wrong genus: expected 2, found 1\n"),
        "{out}"
    );
}

/// The `problems` row and the lines listed under it.
fn problems_block(out: &str) -> (String, Vec<String>) {
    let mut lines = out
        .lines()
        .skip_while(|l| !l.trim_start().starts_with("problems"));
    let head = lines.next().unwrap_or_default().to_string();
    let items = lines
        .take_while(|l| l.trim_start().starts_with("- "))
        .map(|l| l.trim_start()[2..].to_string())
        .collect();
    (head, items)
}

#[test]
fn a_failed_expectation_is_listed_under_problems() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("torus.stl");
    let mut w = soller::io::stl::StlWriter::new(std::fs::File::create(&p).unwrap());
    square_torus().replay(&mut w).unwrap();
    let (code, out, _) = soller(&["check", s(&p), "--expect-genus", "0"]);
    assert_eq!(code, 1, "{out}");
    let (head, items) = problems_block(&out);
    assert!(!head.contains("none"), "{out}");
    assert!(head.trim_end().ends_with(" 1"), "{head}");
    assert_eq!(items, ["wrong genus: expected 0, found 1"], "{out}");
    assert!(out.ends_with("result: FAIL: wrong genus: expected 0, found 1\n"));

    let (code, out, _) = soller(&["check", s(&p), "--expect-volume", "9 mm3", "--json"]);
    assert_eq!(code, 1, "{out}");
    let j: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["problem_count"], 1);
    assert!(
        j["problems"][0]
            .as_str()
            .unwrap()
            .starts_with("wrong volume: expected 9 mm³")
    );
    assert_eq!(j["problems"][0], j["failure"]);

    // A pass still says none.
    let (code, out, _) = soller(&["check", s(&p), "--expect-genus", "1"]);
    assert_eq!(code, 0);
    assert_eq!(
        problems_block(&out).0.split_whitespace().last(),
        Some("none")
    );
}

/// The vertex numbers a problem text cites (after "vertex", "edge" and "→"/"–").
fn cited_vertices(text: &str) -> Vec<u32> {
    let words: Vec<&str> = text.split_whitespace().collect();
    let mut v = Vec::new();
    for (i, w) in words.iter().enumerate() {
        if matches!(*w, "vertex" | "edge" | "→" | "–")
            && let Some(n) = words
                .get(i + 1)
                .and_then(|n| n.trim_end_matches(':').parse().ok())
        {
            v.push(n);
        }
    }
    v
}

#[test]
fn obj_problems_cite_vertices_as_the_file_numbers_them() {
    // A unit cube without its first triangle [0, 2, 1] (OBJ vertices 1, 3, 2) and with a
    // ninth vertex no face uses.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("open.obj");
    let m = remove_triangle(&unit_cube(), 0);
    let mut text = String::new();
    for q in &m.positions {
        text += &format!("v {} {} {}\n", q[0], q[1], q[2]);
    }
    text += "v 5 5 5\n";
    for t in &m.triangles {
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(&p, text).unwrap();
    let (code, out, _) = soller(&["check", s(&p)]);
    assert_eq!(code, 1, "{out}");
    let (_, items) = problems_block(&out);
    assert!(
        items
            .iter()
            .any(|t| t == "vertex 9 is not used by any triangle"),
        "{out}"
    );
    let open: Vec<u32> = items
        .iter()
        .filter(|t| t.starts_with("open edge"))
        .flat_map(|t| cited_vertices(t))
        .collect();
    assert_eq!(open.len(), 6, "three open edges: {out}");
    assert!(
        open.iter().all(|v| [1, 2, 3].contains(v)),
        "{open:?}\n{out}"
    );
    assert!(out.contains("result: FAIL: open edge"), "{out}");
    let shortest = out.lines().find(|l| l.contains("shortest edge")).unwrap();
    assert!(!shortest.contains("vertices 0 "), "{shortest}");

    // The JSON cites the same numbers.
    let (_, out, _) = soller(&["check", s(&p), "--json"]);
    let j: Value = serde_json::from_str(&out).unwrap();
    let all: Vec<u32> = j["problems"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|t| cited_vertices(t.as_str().unwrap()))
        .collect();
    assert!(
        !all.is_empty() && all.iter().all(|v| (1..=9).contains(v)),
        "{all:?}"
    );
    assert!(
        cited_vertices(j["failure"].as_str().unwrap())
            .iter()
            .all(|v| *v >= 1)
    );

    // STL and GLB keep 0-based ids (they have no vertex numbers of their own).
    let q = dir.path().join("open.stl");
    let mut w = soller::io::stl::StlWriter::new(std::fs::File::create(&q).unwrap());
    m.replay(&mut w).unwrap();
    let (_, out, _) = soller(&["check", s(&q), "--json"]);
    let j: Value = serde_json::from_str(&out).unwrap();
    let ids: Vec<u32> = j["problems"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|t| cited_vertices(t.as_str().unwrap()))
        .collect();
    assert!(ids.contains(&0), "{ids:?}");
}

#[test]
fn a_closed_stdout_does_not_kill_check() {
    // The reader is gone before check writes anything (the worst case of `| head -1`):
    // check must exit with its own code (0 for a pass), not die of SIGPIPE (141 in a shell).
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("cube.stl");
    let mut w = soller::io::stl::StlWriter::new(std::fs::File::create(&p).unwrap());
    unit_cube().replay(&mut w).unwrap();
    for args in [vec!["check", s(&p)], vec!["check", s(&p), "--json"]] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let status = Command::new(env!("CARGO_BIN_EXE_soller"))
            .args(&args)
            .stdout(writer)
            .stderr(Stdio::null())
            .status()
            .unwrap();
        assert_eq!(status.code(), Some(0), "{args:?}: {status:?}");
    }
    // And through a real `head -1`, with the pipeline's first status.
    let sh = format!(
        "'{}' check '{}' | head -1 >/dev/null; echo ${{PIPESTATUS[0]}}",
        env!("CARGO_BIN_EXE_soller"),
        s(&p)
    );
    let out = Command::new("bash").args(["-c", &sh]).output().unwrap();
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "0");
}
