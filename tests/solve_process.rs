//! `soller solve --process`: every free dimension searched within the process's limits and
//! every candidate judged by the one verdict (issue 19, defects 5 and 6).
//!
//! * FDM at 15.19°: a passing design exists (H = 15 mm, g = 1.5 mm) although the minimum wall
//!   with the tallest plate it allows does not pass; the search finds it, checked here against
//!   an independent computation from the preset's figures.
//! * Two-photon at 15.19°: the 5 µm plate the old rule picked is not verified to collimate
//!   (its lattice's RCWA is above the summary's cost bound; the single-hole BPM gave T(0) =
//!   0.003 at 650 nm); the search returns a design that collimates.
//! * Every process either yields a design the verdict passes, or names the limits that
//!   conflict; the verdicts `solve --json` prints are the ones `soller build` writes.

use std::process::Command;

use serde_json::Value;

fn soller(args: &[&str]) -> (Option<i32>, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn solve_json(args: &[&str]) -> Value {
    let mut all = vec!["solve", "--json"];
    all.extend_from_slice(args);
    let (code, out, err) = soller(&all);
    assert_eq!(code, Some(0), "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

/// `a` and `b` alike, numbers within 1e-12 relative (serde_json's float parser may miss the
/// nearest f64 by one unit in the last place, so dimensions read back from JSON move by that).
fn assert_close(a: &Value, b: &Value, at: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-12 * x.abs().max(y.abs()),
                "{at}: {x} vs {y}"
            );
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                assert_close(x, y, &format!("{at}[{i}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            let kx: Vec<&String> = x.keys().collect();
            let ky: Vec<&String> = y.keys().collect();
            assert_eq!(kx, ky, "{at}");
            for (k, v) in x {
                assert_close(v, &y[k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

/// FDM's figures as src/fab/preset.rs gives them (a change there must show here).
const FDM_MIN_WALL: f64 = 0.8;
const FDM_MIN_HOLE: f64 = 2.0;
const FDM_MAX_HG: f64 = 10.0;
const FDM_MAX_HA: f64 = 10.0;
const FDM_MAX_HEIGHT: f64 = 220.0;

#[test]
fn fdm_at_15_19_deg_finds_the_passing_design() {
    let v = solve_json(&["--alpha", "15.19 deg", "--process", "fdm"]);
    let (h, w, g) = (f(&v, "height_mm"), f(&v, "pitch_mm"), f(&v, "wall_mm"));
    let a = w - g;
    println!("H = {h} mm, w = {w} mm, g = {g} mm, a = {a} mm");
    // Independently: a = H·tan(α/2); the hole needs H ≥ 2 mm / tan(α/2) = 14.9993 mm, where
    // the wall must be H/10 ≥ 0.8 mm; f = a/(2(a + g)) is then the same at every taller
    // height, so the thinnest plate with the most light is H = 2 mm / tan(α/2), g = H/10.
    let t = (15.19f64.to_radians() / 2.0).tan();
    let tol = 1e-9;
    assert!(
        (a / (h * t) - 1.0).abs() < 1e-9,
        "α not kept: a = {a}, H = {h}"
    );
    assert!(g >= FDM_MIN_WALL * (1.0 - tol), "wall {g}");
    assert!(a >= FDM_MIN_HOLE * (1.0 - tol), "hole {a}");
    assert!(h / g <= FDM_MAX_HG * (1.0 + tol), "H/g {}", h / g);
    assert!(h / a <= FDM_MAX_HA * (1.0 + tol), "H/a {}", h / a);
    assert!(h <= FDM_MAX_HEIGHT);
    let h_best = FDM_MIN_HOLE / t;
    let g_best = (h_best / FDM_MAX_HG).max(FDM_MIN_WALL);
    assert!(
        (h / h_best - 1.0).abs() < 1e-5,
        "H = {h}, expected {h_best}"
    );
    assert!(
        (g / g_best - 1.0).abs() < 1e-5,
        "g = {g}, expected {g_best}"
    );
    // The issue's design: H = 15 mm, g = 1.5 mm.
    assert!(
        (h - 15.0).abs() < 0.01 && (g - 1.5).abs() < 0.001,
        "{h} {g}"
    );
    // The most light any FDM design at this α can have: L = (NA·f)², f = t/(2(t + 1/10)).
    let na = (15.19f64.to_radians() / 2.0).sin();
    let l_best = (na * t / (2.0 * (t + 1.0 / FDM_MAX_HG))).powi(2);
    let vd = &v["verdicts"];
    assert_eq!(vd["passes"], true, "{vd}");
    assert_eq!(vd["collimation"], "geometric", "{vd}");
    let l = vd["light_gathering_effective"].as_f64().unwrap();
    assert!((l / l_best - 1.0).abs() < 1e-5, "L = {l}, best {l_best}");
    let fdm = vd["processes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["process"] == "fdm")
        .unwrap();
    assert_eq!(fdm["selected"], true);
    assert_eq!(fdm["pass"], true);
    // No outline given: said so.
    assert_eq!(v["outline_checked"], false);
    assert!(
        v["notes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|n| n.as_str().unwrap().contains("one cell")),
        "{}",
        v["notes"]
    );
}

#[test]
fn fdm_with_a_given_height_takes_the_wall_the_aspect_ratio_needs() {
    // H = 20 mm: the minimum wall 0.8 mm breaks H/g ≤ 10; the thinnest passing wall is 2 mm.
    let v = solve_json(&[
        "--alpha",
        "15.19 deg",
        "--height",
        "20 mm",
        "--process",
        "fdm",
    ]);
    assert!((f(&v, "wall_mm") - 2.0).abs() < 1e-12, "{}", v["wall_mm"]);
    assert_eq!(v["verdicts"]["passes"], true);
}

#[test]
fn a_conflict_names_the_limits() {
    // α = 5°: H/a = 1/tan(2.5°) = 22.9 at every height, above FDM's maximum H/a of 10.
    let (code, _, err) = soller(&["solve", "--alpha", "5 deg", "--process", "fdm"]);
    assert_eq!(code, Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("limits in conflict"), "{err}");
    assert!(err.contains("hole aspect ratio H/a"), "{err}");
    assert!(err.contains("22.9"), "{err}");
}

#[test]
fn two_photon_at_15_19_deg_collimates_and_beats_the_5um_plate() {
    let v = solve_json(&["--alpha", "15.19 deg", "--process", "two-photon"]);
    let vd = &v["verdicts"];
    println!(
        "H = {} mm, w = {} mm, g = {} mm: {vd}",
        v["height_mm"], v["pitch_mm"], v["wall_mm"]
    );
    assert_ne!(vd["collimation"], "fails", "{vd}");
    assert_ne!(vd["collimation"], "unverified", "{vd}");
    assert_eq!(vd["passes"], true, "{vd}");
    let l = vd["light_gathering_effective"].as_f64().unwrap();
    // The design the old rule picked: H = max H/g × minimum wall = 10 × 0.5 µm.
    let old = solve_json(&[
        "--alpha",
        "15.19 deg",
        "--height",
        "5 um",
        "--wall",
        "0.5 um",
    ]);
    let od = &old["verdicts"];
    // Issue 26: its square lattice (Λ/λ ≈ 3) is the 2-D RCWA's, above the optics summary's
    // cost bound, so its collimation is unverified (no BPM stand-in) rather than `fails`.
    assert_eq!(od["collimation"], "unverified", "{od}");
    assert!(od["light_gathering_effective"].is_null(), "{od}");
    // And at least the geometric light of that plate: the search gave nothing away.
    assert!(l >= od["light_gathering"].as_f64().unwrap() * (1.0 - 1e-6));
}

/// Every preset key, as src/fab/preset.rs lists them.
const PRESETS: [&str; 6] = [
    "fdm",
    "sla",
    "polyjet",
    "two-photon",
    "deep-xray",
    "uv-mask",
];

#[test]
fn every_process_passes_or_names_the_conflict() {
    use soller::evaluate::{assess, wave_samples};
    use soller::fab::{Preset, ProcessChoice};
    use soller::model::{Collimator, Lattice, Outline, TwoPhotonSettings};
    for key in PRESETS {
        let (code, out, err) =
            soller(&["solve", "--json", "--alpha", "15.19 deg", "--process", key]);
        if code == Some(0) {
            let v: Value = serde_json::from_str(&out).unwrap();
            let (h, w, g) = (f(&v, "height_mm"), f(&v, "pitch_mm"), f(&v, "wall_mm"));
            println!("{key}: H = {h}, w = {w}, g = {g}: {}", v["verdicts"]);
            assert_eq!(v["verdicts"]["passes"], true, "{key}: {v}");
            // The verdict of the same dimensions, computed here (the same nominal outline).
            let report = soller::optics::report(&soller::optics::OpticsInput {
                height: h,
                pitch: w,
                wall: g,
                bend_radius: None,
                width: None,
                hole: soller::optics::HoleShape::Square,
                wavelengths: vec![650e-6],
                distances: soller::optics::DEFAULT_DISTANCES.to_vec(),
            })
            .unwrap();
            let c = Collimator {
                height: h,
                pitch: w,
                wall: g,
                alpha_deg: report.alpha_deg,
                lattice: Lattice::Square,
                outline: Outline::Rectangle { width: w, depth: w },
                border: 0.0,
                bend_radius: None,
            };
            let choice = ProcessChoice::preset(Preset::parse("p", key).unwrap());
            let a = assess(
                &c,
                Some(&choice),
                &TwoPhotonSettings::default(),
                report.light_gathering,
                &wave_samples(&report),
            );
            assert!(a.verdicts.passes, "{key}: {a:?}");
            assert_close(
                &serde_json::to_value(a.verdicts()).unwrap(),
                &v["verdicts"],
                key,
            );
        } else {
            assert_eq!(code, Some(2), "{key}: {err}");
            assert!(err.contains("limits in conflict"), "{key}: {err}");
        }
    }
}

#[test]
fn solve_verdicts_are_the_builds() {
    let dir = tempfile::tempdir().unwrap();
    let design = |name: &str, dims: &str| {
        format!(
            r#"{{"name": "{name}", "collimator": {{{dims}, "lattice": "square",
               "outline": {{"rectangle": {{"width": "40 mm", "depth": "30 mm"}}}}}},
               "process": {{"preset": "fdm"}}}}"#
        )
    };
    let target = dir.path().join("target.json");
    std::fs::write(&target, design("target", r#""alpha": "15.19 deg""#)).unwrap();
    let v = solve_json(&["--design", target.to_str().unwrap()]);
    assert_eq!(v["outline_checked"], true, "{v}");
    assert_eq!(v["verdicts"]["passes"], true, "{v}");
    let dims = format!(
        r#""height": "{} mm", "pitch": "{} mm", "wall": "{} mm""#,
        f(&v, "height_mm"),
        f(&v, "pitch_mm"),
        f(&v, "wall_mm")
    );
    let solved = dir.path().join("solved.json");
    std::fs::write(&solved, design("solved", &dims)).unwrap();
    let out = dir.path().join("out");
    let (code, _, err) = soller(&[
        "build",
        solved.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--format",
        "stl",
        "--no-report",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_close(&summary["verdicts"], &v["verdicts"], "verdicts");
    assert_eq!(summary["verdicts"]["passes"], true);
}
