//! Fabrication presets and checks, the design file's `process` section and
//! `soller solve --process`.

use std::path::Path;
use std::process::Command;

use serde_json::Value;
use soller::design::{self, Design};
use soller::fab::{self, Preset};

fn example(name: &str) -> Design {
    design::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join(name),
    )
    .unwrap()
}

fn soller(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn prototype_passes_polyjet() {
    // The paper printed it on a J750: 800 µm walls and holes, H = 6 mm, 60 × 60 mm.
    let r = example("prototype.json").fab_report();
    let p = r.get(Preset::Polyjet).unwrap();
    assert!(p.pass, "{}", p.summary);
    assert!(p.checks.iter().all(|c| c.pass));
    // Wall and hole both sit exactly at the 0.8 mm limit: margin 1, the wall binds.
    assert_eq!(p.binding, "wall");
    assert!(r.feasible.contains(&"polyjet"));
    // FDM cannot make 0.8 mm holes (2 mm minimum).
    let fdm = r.get(Preset::Fdm).unwrap();
    assert!(!fdm.pass);
    assert_eq!(fdm.binding_field, "collimator.pitch");
}

#[test]
fn lithography_version_fails_polyjet_on_the_wall_and_passes_deep_xray() {
    let d = example("lithography-7p5um.json");
    let r = d.fab_report();
    let p = r.get(Preset::Polyjet).unwrap();
    assert!(!p.pass);
    let wall = p.checks.iter().find(|c| c.id == "wall").unwrap();
    assert!(!wall.pass);
    assert_eq!(wall.field, "collimator.wall");
    assert_eq!(p.binding, "wall");
    assert_eq!(p.binding_field, "collimator.wall");
    assert!(p.summary.contains("collimator.wall"), "{}", p.summary);
    assert!(
        p.summary.contains("1 µm") && p.summary.contains("800 µm"),
        "{}",
        p.summary
    );
    let x = r.get(Preset::DeepXray).unwrap();
    assert!(x.pass, "{}", x.summary);
    // H/g = 7.5 µm / 1 µm, far inside the 50–100 aspect ratios of deep X-ray lithography.
    let ar = x.checks.iter().find(|c| c.id == "aspect_wall").unwrap();
    assert!((ar.value - 7.5).abs() < 1e-9);
    // Two-photon: sub-µm capable, but the 0.4 mm part needs stitching of 200 µm fields.
    let tp = r.get(Preset::TwoPhoton).unwrap();
    assert!(tp.pass, "{}", tp.summary);
    assert!(
        tp.notes.iter().any(|n| n.contains("stitched")),
        "{:?}",
        tp.notes
    );
}

#[test]
fn process_section_overrides_and_errors() {
    let base = r#"{"name": "p", "collimator": {"height": "6 mm", "pitch": "1.3 mm", "wall": "0.6 mm",
        "outline": {"rectangle": {"width": "60 mm", "depth": "60 mm"}}}, "process": PROC}"#;
    let with = |p: &str| design::parse_str(&base.replace("PROC", p));
    // 0.6 mm walls fail the paper's practical 0.8 mm, pass the vendor's 0.6 mm as override.
    let d = with(r#"{"preset": "polyjet"}"#).unwrap();
    let r = d.fab_report();
    let p = r.get(Preset::Polyjet).unwrap();
    assert!(p.selected && !p.pass && p.binding == "wall");
    let d = with(r#"{"preset": "polyjet", "min_wall": "0.6 mm", "min_hole": "0.5 mm"}"#).unwrap();
    let p = d.fab_report().get(Preset::Polyjet).unwrap().clone();
    assert!(p.pass, "{}", p.summary);
    assert_eq!(p.limits.min_wall.source, fab::Source::Design);
    // Ratios are plain numbers; they round-trip through the resolved design.
    let d =
        with(r#"{"preset": "deep-xray", "max_aspect_wall": "50", "max_height": "1 mm"}"#).unwrap();
    assert_eq!(
        design::parse_str(&d.resolved_json().unwrap().to_string()).unwrap(),
        d
    );
    // Errors name the field.
    let e = with(r#"{"preset": "laser-sintering"}"#)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("process.preset") && e.contains("deep-xray"),
        "{e}"
    );
    let e = with(r#"{"preset": "sla", "min_wall": "0.3"}"#)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("process.min_wall") && e.contains("no unit"),
        "{e}"
    );
    let e = with(r#"{"preset": "sla", "max_aspect_hole": "-3"}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("process.max_aspect_hole"), "{e}");
    let e = with(r#"{"preset": "sla", "nozzle": "0.4 mm"}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("nozzle"), "{e}");
    // The schema has the section.
    let s = design::schema().unwrap();
    let txt = s.to_string();
    assert!(
        txt.contains("ProcessFile") && txt.contains("max_aspect_wall"),
        "{txt}"
    );
}

#[test]
fn solve_with_process() {
    // α and H with PolyJet: the thinnest wall the process allows, 0.8 mm.
    let (code, out, err) = soller(&[
        "solve",
        "--alpha",
        "15.19 deg",
        "--height",
        "6 mm",
        "--process",
        "polyjet",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert!((v["wall_mm"].as_f64().unwrap() - 0.8).abs() < 1e-12);
    assert_eq!(v["fabrication"]["pass"], true);
    // α alone with deep X-ray lithography: along the H/g = 100 limit the light gathering is
    // the same for every height from 100 µm (g = 1 µm) to 3 mm, f = t/(2(t + 0.01)) with
    // t = tan(α/2); the thinnest such plate that is geometric at the longest wavelength
    // (N_F = a²/(λH) = H·t²/λ ≥ 25 at 650 nm) collimates as Eq. 1 says and wins: H =
    // 25 · 650 nm / t² ≈ 914 µm, g = H/100. Thinner plates are transitional, where the wave
    // model transmits less.
    let (code, out, err) = soller(&[
        "solve",
        "--alpha",
        "15.19 deg",
        "--process",
        "deep-xray",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let t = (15.19f64.to_radians() / 2.0).tan();
    let h_geometric = 25.0 * 650e-6 / (t * t);
    let h = v["height_mm"].as_f64().unwrap();
    assert!(
        (h / h_geometric - 1.0).abs() < 1e-3,
        "{h} vs {h_geometric}: {v}"
    );
    let g = v["wall_mm"].as_f64().unwrap();
    assert!((h / g - 100.0).abs() < 1e-6 * 100.0, "H/g = {}", h / g);
    let a = v["pitch_mm"].as_f64().unwrap() - g;
    assert!((a - h * t).abs() < 1e-9, "{a}");
    assert_eq!(v["verdicts"]["collimation"], "geometric", "{v}");
    // A 6 mm plate is too tall for deep X-ray lithography: exit 2, naming the limit.
    let (code, _, err) = soller(&[
        "solve",
        "--alpha",
        "15.19 deg",
        "--height",
        "6 mm",
        "--process",
        "deep-xray",
    ]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("collimator.height") && err.contains("3 mm"),
        "{err}"
    );
    let (code, _, err) = soller(&["solve", "--alpha", "15.19 deg", "--process", "cnc"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("--process"), "{err}");
}
