//! Sliver-free bending (issue 14): the slicing planes of a bent plate never pass close beside
//! a vertex, so no edge is shorter than 10⁻³ of the wall or of the plane spacing, and the GLB
//! (in metres) stays watertight when trimesh welds it on loading.
//!
//! Shortest edges are measured here by brute force over every triangle's three edges, not
//! taken from the validator; the reference volume is V_flat·(1 + H/(2r)) with V_flat from the
//! outline and hole areas.
//!
//! The trimesh check needs `$SOLLER_PYTHON` (default `target/pyenv/bin/python`, see
//! scripts/test.sh); it is not skipped when missing, it fails.

use std::path::{Path, PathBuf};
use std::process::Command;

use soller::build::{BuildOptions, Format, build};
use soller::geometry::{Plate, PlateSpec};
use soller::mesh::IndexedMesh;
use soller::validate::{Expect, check_mesh};

/// The issue's example: a circle 10.06 mm across, H 69.5 µm, w 347.6 µm, g 10.4 µm, square
/// lattice, border 1.9 mm, bend radius −4.758 mm.
const ISSUE: &str = r#"{
  "name": "sliver-issue",
  "collimator": {
    "height": "69.5 um",
    "pitch": "347.6 um",
    "wall": "10.4 um",
    "lattice": "square",
    "outline": {"circle": {"diameter": "10.06 mm"}},
    "border": "1.9 mm",
    "bend_radius": "-4.758 mm"
  }
}"#;

/// The shortest edge (length, ends) over all triangles' edges.
fn shortest_edge(m: &IndexedMesh) -> (f64, [f64; 3], [f64; 3]) {
    let mut best = (f64::INFINITY, [0.0; 3], [0.0; 3]);
    for t in &m.triangles {
        for k in 0..3 {
            let a = m.positions[t[k] as usize];
            let b = m.positions[t[(k + 1) % 3] as usize];
            let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
            if d < best.0 {
                best = (d, a, b);
            }
        }
    }
    best
}

fn mesh_of(p: &Plate) -> IndexedMesh {
    let mut m = IndexedMesh::default();
    p.emit(&mut m).expect("emit");
    m
}

/// V_flat·(1 + H/(2r)) from the outline polygon and the hole areas.
fn bent_volume(p: &Plate) -> f64 {
    let s = p.spec();
    let flat = (p.outline.area() - p.holes() as f64 * p.layout.lattice.hole_area()) * s.height;
    flat * (1.0 + s.height / (2.0 * s.bend_radius.expect("bent")))
}

fn python() -> String {
    std::env::var("SOLLER_PYTHON").unwrap_or_else(|_| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("target/pyenv/bin/python")
            .display()
            .to_string()
    })
}

/// trimesh's default loading of a GLB (`trimesh.load(path)`: merged vertices, processed),
/// as JSON: watertight, winding, volume (m³), Euler number, vertex count.
fn trimesh_default(glb: &Path) -> serde_json::Value {
    let script = r#"
import json, sys, trimesh
s = trimesh.load(sys.argv[1])
m = s.to_geometry() if isinstance(s, trimesh.Scene) else s
print(json.dumps({"watertight": bool(m.is_watertight),
                  "winding": bool(m.is_winding_consistent),
                  "volume_m3": float(m.volume),
                  "euler": int(m.euler_number),
                  "vertices": int(len(m.vertices))}))
"#;
    let py = python();
    let out = Command::new(&py)
        .arg("-c")
        .arg(script)
        .arg(glb)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {py} (set SOLLER_PYTHON): {e}"));
    assert!(
        out.status.success(),
        "trimesh: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("trimesh JSON")
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn the_issue_example_has_no_sliver_and_welds_watertight() {
    let design = soller::design::parse_str(ISSUE).expect("design");
    let g = 10.4e-3;
    let p = Plate::new(PlateSpec::new(&design.collimator, &design.mesh)).expect("plate");
    let bend = p.bend().expect("bent").clone();
    let m = mesh_of(&p);
    let (d, a, b) = shortest_edge(&m);
    println!(
        "issue example: {} triangles, {} cuts, spacing {:.3e} mm, clearance {:.3e} mm, \
         shortest edge {d:.3e} mm = {:.2e} g",
        m.triangles.len(),
        bend.cuts.len(),
        bend.spacing,
        bend.clearance,
        d / g
    );
    assert!(d >= 1e-3 * g, "edge {d} mm from {a:?} to {b:?}");
    // The bend tolerance still holds (default min(1 µm, 1 % of g)), and the cuts really
    // subdivide the plate.
    assert!(bend.sagitta <= design.mesh.bend_tolerance, "{bend:?}");
    assert!(bend.cuts.len() > 100, "{}", bend.cuts.len());

    // Through the build: the GLB as trimesh loads it by default.
    let out = scratch("sliver-issue");
    let opts = BuildOptions {
        out_dir: out.clone(),
        formats: vec![Format::Glb],
        progress: false,
        limit_bytes: None,
    };
    let o = build(&design, &opts, None).expect("build");
    assert_eq!(
        o.summary.warnings,
        Vec::<String>::new(),
        "no sliver warning"
    );
    let s = o.report.expect("a mesh").shortest_edge.expect("edges");
    assert!((s.length_mm - d).abs() <= 1e-12, "{} vs {d}", s.length_mm);
    let t = trimesh_default(&out.join("collimator.glb"));
    assert_eq!(t["watertight"], true, "{t}");
    assert_eq!(t["winding"], true, "{t}");
    assert_eq!(
        t["vertices"].as_u64(),
        Some(m.positions.len() as u64),
        "{t}"
    );
    assert_eq!(t["euler"].as_i64(), Some(2 - 2 * p.holes() as i64), "{t}");
    let exact = bent_volume(&p);
    let got = t["volume_m3"].as_f64().expect("volume") * 1e9;
    // The chord bound, plus float32 positions (relative 6e-8 per coordinate).
    let bound = p.volume_error_bound() + 1e-6 * exact;
    assert!(
        (got - exact).abs() <= bound,
        "trimesh volume {got} mm³ vs {exact} ± {bound}"
    );
}

#[test]
fn huge_radii_are_nearly_flat_plates_not_degenerate_ones() {
    for r in [1e12, -1e12, 1e100, 1e308, -1e308, f64::MAX] {
        let json = format!(
            r#"{{"name": "huge", "collimator": {{"height": "2 mm", "pitch": "1 mm",
            "wall": "0.3 mm", "outline": {{"rectangle": {{"width": "8 mm", "depth": "5 mm"}}}},
            "border": "0.5 mm", "bend_radius": "{r:e} mm"}}}}"#
        );
        let design = match soller::design::parse_str(&json) {
            Ok(d) => d,
            // Refusing such a radius up front is a legitimate answer too; a validation
            // error later is not.
            Err(e) => {
                println!("r = {r:e}: refused: {e}");
                continue;
            }
        };
        let p = Plate::new(PlateSpec::new(&design.collimator, &design.mesh)).expect("plate");
        let m = mesh_of(&p);
        let rep = check_mesh(&m);
        let e = Expect {
            genus: Some(p.holes() as i64),
            volume_mm3: Some(bent_volume(&p)),
            volume_rel_tol: 1e-9,
            min_edge_mm: Some(1e-3 * 0.3),
        };
        assert_eq!(rep.verify(&e), Ok(()), "r = {r:e}: {:?}", rep.problems);
        assert_eq!(rep.degenerate_triangles, 0, "r = {r:e}");
        assert_eq!(rep.warnings(&e), vec![], "r = {r:e}");
        // Nearly flat: the height is still H (nothing collapsed), the sag is nanometres.
        let dz = rep.bbox_mm[1][2] - rep.bbox_mm[0][2];
        assert!((dz - 2.0).abs() < 1e-9, "r = {r:e}: z extent {dz}");
    }
}

/// One random bent design as a design file (module docs of the property below).
#[derive(Debug, Clone)]
struct Case {
    json: String,
    wall: f64,
}

fn case() -> impl proptest::strategy::Strategy<Value = Case> {
    use proptest::prelude::*;
    (
        (any::<bool>(), any::<bool>(), any::<bool>()),
        (0.02f64..2.0, 0.01f64..0.6, 0.05f64..8.0),
        (3.0f64..14.0, 0.3f64..30.0),
    )
        .prop_map(|((hex, circle, convex), (w, gf, hf), (size, rf))| {
            let (g, h, l) = (gf * w, hf * w, size * w);
            let r = if convex {
                rf * l + h
            } else {
                -(rf * l + 1.5 * h)
            };
            let outline = if circle {
                format!(r#"{{"circle": {{"diameter": "{l} mm"}}}}"#)
            } else {
                format!(
                    r#"{{"rectangle": {{"width": "{l} mm", "depth": "{} mm"}}}}"#,
                    0.7 * l
                )
            };
            let json = format!(
                r#"{{"name": "random", "collimator": {{"height": "{h} mm", "pitch": "{w} mm",
                "wall": "{g} mm", "lattice": "{}", "outline": {outline},
                "border": "{} mm", "bend_radius": "{r} mm"}}}}"#,
                if hex { "hexagonal" } else { "square" },
                0.1 * l
            );
            Case { json, wall: g }
        })
}

/// What one case came to.
enum Outcome {
    Refused,
    Meshed,
}

/// Checks one case; `Err` with the reason when a property fails.
fn check_case(c: &Case) -> Result<Outcome, String> {
    let Ok(design) = soller::design::parse_str(&c.json) else {
        return Ok(Outcome::Refused);
    };
    let p = match Plate::new(PlateSpec::new(&design.collimator, &design.mesh)) {
        Ok(p) => p,
        // The plate may still refuse what the design check cannot know cheaply (no hole
        // fits, a bend of 360°); anything else after an accepted design is a bug.
        Err(e) if e.to_string().contains("no hole fits") || e.to_string().contains("360") => {
            return Ok(Outcome::Refused);
        }
        Err(e) => return Err(format!("accepted design refused by the plate: {e}")),
    };
    if p.holes() > 200 {
        return Ok(Outcome::Refused);
    }
    let bend = p.bend().ok_or("not bent")?.clone();
    let m = mesh_of(&p);
    let rep = check_mesh(&m);
    let exact = bent_volume(&p);
    let e = Expect {
        genus: Some(p.holes() as i64),
        volume_mm3: Some(exact),
        volume_rel_tol: p.volume_error_bound() / exact.abs() + 1e-9,
        min_edge_mm: Some(1e-3 * c.wall),
    };
    rep.verify(&e)
        .map_err(|err| format!("validation failed: {err} ({:?})", rep.problems))?;
    if !(rep.watertight && rep.oriented && rep.manifold && rep.degenerate_triangles == 0) {
        return Err(format!("not a clean solid: {:?}", rep.problems));
    }
    if rep.genus != Some(p.holes() as i64) {
        return Err(format!("genus {:?} for {} holes", rep.genus, p.holes()));
    }
    if (rep.volume_mm3 - exact).abs() > p.volume_error_bound() + 1e-9 * exact.abs() {
        return Err(format!("volume {} vs {exact}", rep.volume_mm3));
    }
    if bend.sagitta > design.mesh.bend_tolerance * (1.0 + 1e-12) {
        return Err(format!(
            "sagitta {} > {}",
            bend.sagitta, design.mesh.bend_tolerance
        ));
    }
    let (d, a, b) = shortest_edge(&m);
    let floor = 1e-3 * c.wall.min(bend.spacing);
    if d < floor {
        return Err(format!(
            "edge {d:e} mm < {floor:e} mm, {a:?} – {b:?}, clearance {:e}",
            bend.clearance
        ));
    }
    Ok(Outcome::Meshed)
}

/// Random bent designs (≤ 200 holes; convex and concave; square and hexagonal; rectangle and
/// circle), given as design files: every accepted design meshes to a valid solid (closed,
/// oriented, genus = holes, volume within the chord bound of V_flat·(1 + H/(2r)), sagitta
/// within the tolerance) with no edge shorter than 10⁻³·min(g, plane spacing). A validation
/// error after an accepted design is a bug, so it fails the property.
#[test]
fn random_bent_plates_have_no_slivers() {
    use proptest::test_runner::{Config, TestCaseError, TestRunner};
    use std::cell::Cell;
    let (meshed, refused) = (Cell::new(0usize), Cell::new(0usize));
    let mut runner = TestRunner::new(Config {
        cases: 256,
        failure_persistence: None,
        ..Config::default()
    });
    let result = runner.run(&case(), |c| match check_case(&c) {
        Ok(Outcome::Meshed) => {
            meshed.set(meshed.get() + 1);
            Ok(())
        }
        Ok(Outcome::Refused) => {
            refused.set(refused.get() + 1);
            Ok(())
        }
        Err(why) => Err(TestCaseError::fail(format!("{}\n{why}", c.json))),
    });
    println!(
        "random bent plates: {} meshed and checked, {} refused or over 200 holes",
        meshed.get(),
        refused.get()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(
        meshed.get() >= 128,
        "too few cases meshed: {}",
        meshed.get()
    );
}
