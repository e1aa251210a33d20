//! `soller explore`: every row's α recomputed independently from Eq. 1, the Pareto set
//! checked by brute force, the CSV and the JSON compared cell by cell, the hole count
//! compared with the meshed plate, and every bad input refused with exit code 2 naming the
//! flag.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use soller::explore::{self, Spec};

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn run(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn explore_json(design: &Path, vary: &[&str], extra: &[&str]) -> (Value, PathBuf) {
    let dir = tempfile::tempdir().unwrap().keep();
    let mut args = vec!["explore", design.to_str().unwrap()];
    for v in vary {
        args.push("--vary");
        args.push(v);
    }
    args.extend_from_slice(extra);
    args.push("--out");
    let out = dir.to_str().unwrap().to_string();
    args.push(&out);
    args.push("--json");
    let (code, stdout, stderr) = run(&args);
    assert_eq!(code, 0, "{stderr}");
    (serde_json::from_str(&stdout).unwrap(), dir)
}

/// Eq. 1 written out here, independently of soller::optics.
fn eq1_deg(h: f64, a: f64, r: Option<f64>) -> f64 {
    match r {
        None => 2.0 * (a / h).atan().to_degrees(),
        Some(r) => {
            let k = 1.0 / r;
            let c =
                h * (1.0 - (a * k / 2.0).powi(2)).sqrt() / (a * a + a * a * h * k + h * h).sqrt();
            2.0 * c.acos().to_degrees()
        }
    }
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

/// serde_json's default float parser may be one ulp off the shortest round-trip text.
fn same(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs())
}

#[test]
fn every_row_obeys_eq1_and_the_paper_prototype_is_on_the_grid() {
    let (j, _) = explore_json(
        &example("prototype.json"),
        &["pitch=1 mm:3 mm:11", "height=2 mm:8 mm:7"],
        &[],
    );
    let rows = j["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 77);
    for r in rows {
        let (h, w, g) = (f(&r["height_mm"]), f(&r["pitch_mm"]), f(&r["wall_mm"]));
        assert_eq!(g, 0.8, "the wall is not varied");
        let a = eq1_deg(h, w - g, None);
        assert!((f(&r["alpha_deg"]) - a).abs() < 1e-9, "{r}");
        // Eq. 3 at the first distance, b = 2·tan(α/2)·d = 2·(a/H)·d when flat.
        let b = 2.0 * (w - g) / h * 30.0;
        assert!((f(&r["blur"][0]["diameter_mm"]) - b).abs() < 1e-9);
        // L = (NA·f)² with NA = sin(α/2), f = a/(2w) (Eq. 4, 5).
        let na = (a.to_radians() / 2.0).sin();
        let l = (na * (w - g) / (2.0 * w)).powi(2);
        assert!((f(&r["light_gathering"]) - l).abs() < 1e-12 * l.max(1.0));
        // The wave column: N_F = a²/(λH) at the design's longest wavelength, 650 nm.
        let nf = (w - g).powi(2) / (650e-6 * h);
        assert!((f(&r["wave"]["fresnel_number"]) / nf - 1.0).abs() < 1e-12);
    }
    // H = 6 mm, w = 1.6 mm is a grid point: the paper's 15.19° (Sec. 4).
    let p = rows
        .iter()
        .find(|r| {
            (f(&r["height_mm"]) - 6.0).abs() < 1e-12 && (f(&r["pitch_mm"]) - 1.6).abs() < 1e-9
        })
        .unwrap();
    assert!((f(&p["alpha_deg"]) - 15.19).abs() < 0.005);
}

#[test]
fn bent_rows_obey_eq1_with_curvature() {
    let (j, _) = explore_json(
        &example("honeycomb-disc.json"),
        &["bend_radius=40 mm:400 mm:7:log", "height=1 mm:3 mm:5"],
        &[],
    );
    let rows = j["rows"].as_array().unwrap();
    assert_eq!(rows.len() + j["skipped"].as_array().unwrap().len(), 35);
    assert!(!rows.is_empty());
    for r in rows {
        let rr = f(&r["bend_radius_mm"]);
        let a = eq1_deg(f(&r["height_mm"]), f(&r["hole_mm"]), Some(rr));
        assert!((f(&r["alpha_deg"]) - a).abs() < 1e-9, "{r}");
        // FOV = α + W·κ (Eq. 2), W = the 20 mm diameter.
        let fov = a + (20.0 / rr).to_degrees();
        assert!((f(&r["fov_deg"]) - fov).abs() < 1e-9);
    }
    // Log spacing: 40 · 10^(k/6).
    let v: Vec<f64> = j["varied"][0]["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    for (k, x) in v.iter().enumerate() {
        assert!((x / (40.0 * 10f64.powf(k as f64 / 6.0)) - 1.0).abs() < 1e-12);
    }
}

#[test]
fn pareto_set_is_the_brute_force_one() {
    for (design, vary) in [
        (
            "prototype.json",
            vec!["pitch=1 mm:3 mm:11", "height=2 mm:8 mm:7"],
        ),
        (
            "honeycomb-disc.json",
            vec![
                "wall=50 um:300 um:6",
                "height=1 mm:4 mm:7",
                "pitch=0.4 mm:0.8 mm:3",
            ],
        ),
    ] {
        let (j, _) = explore_json(&example(design), &vary, &[]);
        let rows = j["rows"].as_array().unwrap();
        let eligible =
            |r: &Value| r["passes"].as_bool().unwrap() && r["holes"].as_u64().unwrap() > 0;
        let b = |r: &Value| f(&r["blur"][0]["diameter_mm"]);
        let l = |r: &Value| r["light_gathering_effective"].as_f64().unwrap_or(0.0);
        let mut n = 0;
        for p in rows {
            // "fabricable" is the OR over the processes checked; "passes" adds that it
            // collimates (geometric, or by the wave model).
            let any = p["fabrication"]
                .as_array()
                .unwrap()
                .iter()
                .any(|c| c["pass"].as_bool().unwrap());
            assert_eq!(p["fabricable"].as_bool().unwrap(), any);
            let collimates = matches!(p["collimation"].as_str(), Some("geometric" | "wave"));
            assert_eq!(p["passes"].as_bool().unwrap(), any && collimates);
            // Issue 19: L and b compare with a relative tolerance of 1e-9 (b = 5.999999999999998
            // ties with b = 6), as the front's docs say.
            let tol = |x: f64, y: f64| 1e-9 * x.abs().max(y.abs());
            let le = |x: f64, y: f64| x <= y + tol(x, y);
            let lt = |x: f64, y: f64| x + tol(x, y) < y;
            let dominated = rows.iter().any(|q| {
                eligible(q)
                    && le(l(p), l(q))
                    && le(b(q), b(p))
                    && (lt(l(p), l(q)) || lt(b(q), b(p)))
            });
            let want = eligible(p) && !dominated;
            assert_eq!(p["pareto"].as_bool().unwrap(), want, "{design}: {p}");
            n += want as usize;
        }
        assert!(n > 0, "{design}: an empty front tests nothing");
        assert!(
            n < rows.len(),
            "{design}: everything on the front tests nothing"
        );
    }
}

#[test]
fn csv_and_json_agree() {
    let (j, dir) = explore_json(
        &example("prototype.json"),
        &["wall=0.4 mm:1.2 mm:5", "height=3 mm:9 mm:4"],
        &[],
    );
    let csv = std::fs::read_to_string(dir.join("explore.csv")).unwrap();
    let on_disk: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("explore.json")).unwrap()).unwrap();
    assert_eq!(on_disk, j, "--json prints explore.json");
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows = j["rows"].as_array().unwrap();
    let body: Vec<&str> = lines.collect();
    assert_eq!(body.len(), rows.len());
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    for (line, r) in body.iter().zip(rows) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), head.len());
        for key in [
            "height_mm",
            "pitch_mm",
            "wall_mm",
            "hole_mm",
            "alpha_deg",
            "fov_deg",
            "light_gathering",
            "wavelength_nm",
        ] {
            let v: f64 = cells[col(key)].parse().unwrap();
            assert!(same(v, f(&r[key])), "{key}: {v} vs {}", r[key]);
        }
        assert_eq!(cells[col("index")], r["index"].to_string());
        assert_eq!(cells[col("holes")], r["holes"].to_string());
        assert_eq!(cells[col("pareto")], r["pareto"].to_string());
        assert_eq!(cells[col("passes")], r["passes"].to_string());
        for b in r["blur"].as_array().unwrap() {
            let name = format!("blur_mm_at_{}mm", f(&b["distance_mm"]));
            let v: f64 = cells[col(&name)].parse().unwrap();
            assert!(same(v, f(&b["diameter_mm"])));
        }
        for c in r["fabrication"].as_array().unwrap() {
            let p = c["process"].as_str().unwrap();
            assert_eq!(cells[col(&format!("pass_{p}"))], c["pass"].to_string());
            assert_eq!(
                cells[col(&format!("binding_{p}"))],
                c["binding_limit"].as_str().unwrap()
            );
            let m: f64 = cells[col(&format!("margin_{p}"))].parse().unwrap();
            assert!(same(m, f(&c["margin"])));
        }
    }
    // The page shows every row and marks the same front.
    let html = std::fs::read_to_string(dir.join("explore.html")).unwrap();
    let pts = html.matches("<circle class=\"point").count();
    assert_eq!(pts, rows.len());
    let front = rows
        .iter()
        .filter(|r| r["pareto"].as_bool().unwrap())
        .count();
    assert_eq!(html.matches("class=\"point pareto\"").count(), front);
    assert_eq!(html.matches("<tr data-index=").count(), front);
    assert!(
        !html.contains("http://")
            || html.matches("http://").count()
                == html.matches("xmlns=\"http://www.w3.org/2000/svg\"").count(),
        "self-contained"
    );
}

#[test]
fn hole_count_matches_the_meshed_plate() {
    for name in ["prototype.json", "honeycomb-disc.json"] {
        let d = soller::design::load(&example(name)).unwrap();
        for (w, g) in [(1.3, 0.3), (1.6, 0.8), (2.1, 0.5), (0.55, 0.2)] {
            let mut c = d.collimator.clone();
            c.pitch = w;
            c.wall = g;
            c.bend_radius = None;
            let plate = soller::geometry::Plate::new(soller::geometry::PlateSpec::new(&c, &d.mesh));
            let counted = explore::hole_count(&d.collimator, w, g, d.mesh.chord_tolerance);
            match plate {
                Ok(p) => assert_eq!(counted, p.holes(), "{name} w={w} g={g}"),
                Err(_) => assert_eq!(counted, 0, "{name} w={w} g={g}"),
            }
        }
    }
    // And against `soller build`'s summary for one explored point.
    let (j, dir) = explore_json(
        &example("prototype.json"),
        &["pitch=1.2 mm:2 mm:3", "height=5 mm:7 mm:2"],
        &[],
    );
    let r = j["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["pareto"].as_bool().unwrap())
        .unwrap();
    let design = dir.join(format!("pareto/{:05}.json", r["index"].as_u64().unwrap()));
    let out = dir.join("built");
    let (code, _, err) = run(&[
        "build",
        design.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--format",
        "stl",
        "--no-report",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let text = summary.to_string();
    let holes = r["holes"].as_u64().unwrap();
    assert!(
        text.contains(&format!("\"holes\":{holes}")),
        "build's summary has {holes} holes: {text:.400}"
    );
}

#[test]
fn varying_alpha_solves_the_design_dimension() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("solve-pitch.json");
    std::fs::write(
        &design,
        r#"{"name": "sp", "collimator": {"alpha": "15.19 deg", "height": "6 mm", "wall": "0.8 mm",
            "outline": {"rectangle": {"width": "60 mm", "depth": "60 mm"}}, "border": "2 mm"}}"#,
    )
    .unwrap();
    let (j, _) = explore_json(
        &design,
        &["alpha=5 deg:25 deg:5", "height=4 mm:8 mm:3"],
        &[],
    );
    assert_eq!(j["solved"], "pitch");
    for r in j["rows"].as_array().unwrap() {
        let (h, w, g) = (f(&r["height_mm"]), f(&r["pitch_mm"]), f(&r["wall_mm"]));
        assert_eq!(g, 0.8);
        let a = eq1_deg(h, w - g, None);
        assert!((f(&r["alpha_deg"]) - a).abs() < 1e-9);
    }
    let alphas: Vec<f64> = j["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| f(&r["alpha_deg"]))
        .collect();
    assert!((alphas[0] - 5.0).abs() < 1e-9 && (alphas[alphas.len() - 1] - 25.0).abs() < 1e-9);
    // The solved dimension may not be varied.
    let (code, _, err) = run(&[
        "explore",
        design.to_str().unwrap(),
        "--vary",
        "pitch=1 mm:2 mm:3",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.starts_with("error: --vary = pitch: the design solves pitch"),
        "{err}"
    );
}

#[test]
fn bad_input_exits_2_naming_the_flag() {
    let d = example("prototype.json");
    let d = d.to_str().unwrap();
    for (vary, needle) in [
        (vec!["pitch=1 mm:3 mm"], "START:STOP:COUNT"),
        (vec!["pitch=1 mm:3 mm:1"], "count = 1: must be at least 2"),
        (vec!["pitch=1 mm:3 mm:x"], "not a whole number"),
        (vec!["pitch=1:3:5"], "unit"),
        (vec!["colour=1 mm:3 mm:3"], "unknown dimension"),
        (
            vec!["pitch=1 mm:3 mm:3", "pitch=1 mm:2 mm:3"],
            "varied only once",
        ),
        (vec!["alpha=5 deg:20 deg:3"], "needs a solved dimension"),
        (
            vec![
                "pitch=1 mm:3 mm:3",
                "height=1 mm:3 mm:3",
                "wall=0.1 mm:0.3 mm:3",
                "wavelength=400 nm:700 nm:3",
            ],
            "one to three",
        ),
    ] {
        let mut args = vec!["explore", d];
        for v in &vary {
            args.push("--vary");
            args.push(v);
        }
        let (code, out, err) = run(&args);
        assert_eq!(code, 2, "{vary:?}: {err}");
        assert!(out.is_empty());
        assert!(err.starts_with("error: --vary = "), "{vary:?}: {err}");
        assert!(err.contains(needle), "{vary:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

#[test]
fn impossible_points_are_skipped_not_nan() {
    let d = soller::design::load(&example("prototype.json")).unwrap();
    let spec = Spec {
        collimator: d.collimator.clone(),
        optics: d.optics.clone(),
        process: None,
        two_photon: d.two_photon.unwrap_or_default(),
        chord_tolerance: d.mesh.chord_tolerance,
        solved: None,
        vary: vec![explore::parse_range("pitch=0.5 mm:1.5 mm:11").unwrap()],
    };
    let e = explore::explore(&spec).unwrap();
    // g = 0.8 mm: pitches 0.5 … 0.8 mm leave no hole.
    assert_eq!(e.skipped.len(), 4, "{:?}", e.skipped);
    assert_eq!(e.rows.len(), 7);
    let json = serde_json::to_string(&e).unwrap();
    assert!(
        !json.contains("NaN") && !json.contains("null,\"holes\"") || json.contains("\"wave\":null")
    );
    for r in &e.rows {
        assert!(r.alpha_deg.is_finite() && r.light_gathering.is_finite());
    }
}

/// The `wave` column: for the paper's 7.5 µm design, every row's Fresnel number is a²/(λH)
/// recomputed here at the row's wavelength (the design's longest, 650 nm), the regime follows
/// the documented thresholds, and the figures are the summary's: its square lattice is the
/// RCWA's, above the summary's cost bound, so `not-simulated` (issue 26); the CSV carries the
/// same figures. The prototype's rows are geometric and labelled so (no simulation).
#[test]
fn wave_column_is_filled() {
    let (j, dir) = explore_json(
        &example("lithography-7p5um.json"),
        &["height=6 um:9 um:3", "pitch=2 um:3 um:2"],
        &[],
    );
    let rows = j["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 6);
    let csv = std::fs::read_to_string(dir.join("explore.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    for (r, line) in rows.iter().zip(lines) {
        let cells: Vec<&str> = line.split(',').collect();
        let w = &r["wave"];
        let (a, h, l) = (f(&r["hole_mm"]), f(&r["height_mm"]), 650e-6);
        assert_eq!(f(&r["wavelength_nm"]), 650.0);
        let nf = a * a / (l * h);
        assert!((f(&w["fresnel_number"]) / nf - 1.0).abs() < 1e-12);
        let want_regime = if nf >= 25.0 {
            "geometric"
        } else if nf >= 0.7 {
            "transitional"
        } else {
            "diffraction-limited"
        };
        assert_eq!(w["regime"], want_regime, "N_F = {nf}");
        // Square lattices are the RCWA's (issue 26); at these periods (Λ/λ ≥ 3) its cost is
        // above the summary's bound, so the rows are geometric stand-ins labelled so.
        assert_eq!(w["source"], "not-simulated", "{w}");
        assert_eq!(f(&w["transmission_normal"]), 1.0);
        assert!(w["converged"].is_null());
        assert_eq!(cells[col("wave_regime")], want_regime);
        assert_eq!(cells[col("wave_source")], "not-simulated");
        let t: f64 = cells[col("wave_transmission_normal")].parse().unwrap();
        assert!(same(t, f(&w["transmission_normal"])));
        let n: f64 = cells[col("fresnel_number")].parse().unwrap();
        assert!(same(n, f(&w["fresnel_number"])));
    }
    let (j, _) = explore_json(
        &example("prototype.json"),
        &["height=4 mm:8 mm:3", "pitch=1.6 mm:2.4 mm:2"],
        &[],
    );
    for r in j["rows"].as_array().unwrap() {
        let w = &r["wave"];
        assert_eq!(w["regime"], "geometric");
        assert_eq!(w["source"], "geometric");
        assert_eq!(f(&w["transmission_normal"]), 1.0);
        let (a, h) = (f(&r["hole_mm"]), f(&r["height_mm"]));
        let geo = 2.0 * (a / (2.0 * h)).atan().to_degrees();
        assert!((f(&w["acceptance_fwhm_deg"]) - geo).abs() < 1e-12);
    }
}

/// The text between the first `<svg … id="{id}"` and its `</svg>`.
fn svg_by_id<'a>(html: &'a str, id: &str) -> &'a str {
    let start = html.find(&format!("id=\"{id}\"")).unwrap();
    let end = start + html[start..].find("</svg>").unwrap();
    &html[start..end]
}

fn html_unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&amp;", "&")
}

/// The explore page of the prototype over pitch × height (9 heights, failing and skipped
/// points, passing points off the front), written to a folder whose name has a space.
fn spaced_page() -> (PathBuf, String) {
    let dir = tempfile::tempdir().unwrap().keep();
    let out = dir.join("with space").join("it's here");
    let design = example("prototype.json");
    let (code, _, stderr) = run(&[
        "explore",
        design.to_str().unwrap(),
        "--vary",
        "pitch=0.5 mm:3 mm:11",
        "--vary",
        "height=2 mm:10 mm:9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let html = std::fs::read_to_string(out.join("explore.html")).unwrap();
    (out, html)
}

/// Issue 19: every command the page quotes runs as pasted into a POSIX shell, even with
/// spaces (and a quote) in the output path: sh parses it into `soller build <one file>`.
#[test]
fn explore_page_commands_run_as_pasted_with_spaces_in_the_path() {
    let (out, html) = spaced_page();
    let re = regex::Regex::new(r"<code>(soller [^<]*)</code>").unwrap();
    let commands: Vec<String> = re
        .captures_iter(&html)
        .map(|c| html_unescape(&c[1]))
        .collect();
    assert!(!commands.is_empty());
    for cmd in &commands {
        // A stand-in `soller` that prints its arguments one a line.
        let script =
            format!("soller() {{ for a in \"$@\"; do printf '%s\\n' \"$a\"; done; }}\n{cmd}\n");
        let o = Command::new("sh").arg("-c").arg(&script).output().unwrap();
        assert!(
            o.status.success(),
            "{cmd}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let stdout = String::from_utf8(o.stdout).unwrap();
        let args: Vec<&str> = stdout.lines().collect();
        assert_eq!(args.len(), 2, "{cmd} → {args:?}");
        assert_eq!(args[0], "build");
        let file = Path::new(args[1]);
        assert!(file.starts_with(&out) && file.is_file(), "{cmd} → {args:?}");
    }
    // And the first one runs for real, as pasted, with the binary for `soller`, from an
    // empty folder: it builds the Pareto point it names.
    let cwd = tempfile::tempdir().unwrap();
    let script = format!("soller() {{ \"$0\" \"$@\"; }}\n{}\n", commands[0]);
    let o = Command::new("sh")
        .arg("-c")
        .arg(&script)
        .arg(env!("CARGO_BIN_EXE_soller"))
        .current_dir(cwd.path())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}: {}",
        commands[0],
        String::from_utf8_lossy(&o.stderr)
    );
    let built: Vec<_> = std::fs::read_dir(cwd.path().join("out"))
        .unwrap()
        .map(|e| e.unwrap().path().join("collimator.stl"))
        .collect();
    assert!(built.len() == 1 && built[0].is_file(), "{built:?}");
}

/// Issue 19: the heat map labels evenly spaced grid values on both axes (9 heights: 2, 4,
/// …, 10 mm, not 2, 3, 5, 6, 8, 10), each with a tick mark, starting at the first value.
#[test]
fn explore_heat_map_ticks_are_evenly_spaced() {
    let (_, html) = spaced_page();
    let svg = svg_by_id(&html, "explore-alpha");
    for (anchor, first, step) in [("middle", 0.5, 0.5), ("end", 2.0, 2.0)] {
        let re = regex::Regex::new(&format!(
            r#"<text class="tick-label"[^>]*text-anchor="{anchor}">([^<]*)</text>"#
        ))
        .unwrap();
        let labels: Vec<f64> = re
            .captures_iter(svg)
            .map(|c| c[1].parse().unwrap())
            .collect();
        assert!(labels.len() >= 4, "{anchor}: {labels:?}");
        for (k, v) in labels.iter().enumerate() {
            assert!(
                (v - (first + step * k as f64)).abs() < 1e-9,
                "{anchor}: {labels:?}"
            );
        }
        let marks = svg.matches(r#"<line class="tick""#).count();
        assert!(marks >= labels.len());
    }
    // pitch 0.5 … 3 mm in 11 values: 6 labels; height 2 … 10 mm in 9: 5 labels; one mark each.
    assert_eq!(svg.matches(r#"<line class="tick""#).count(), 11);
}

/// Issue 19: the trade-off plot has a legend with one marker per kind of point, in the
/// points' own colours, and the caption names each colour the points are drawn in (the
/// dominated passing points are light blue, not grey).
#[test]
fn explore_tradeoff_legend_and_caption_match_the_point_colours() {
    let (_, html) = spaced_page();
    let svg = svg_by_id(&html, "explore-tradeoff");
    let names = [
        ("#D55E00", "Orange"),
        ("#56B4E9", "Light blue"),
        ("#c8c8c8", "Grey"),
    ];
    let cap_start = html.find("</svg><figcaption>").unwrap();
    let caption = &html[cap_start..cap_start + html[cap_start..].find("</figcaption>").unwrap()];
    let point = regex::Regex::new(r#"<circle class="point ([a-z]+)"[^>]*fill="([^"]*)""#).unwrap();
    let marker = regex::Regex::new(
        r#"<circle class="legend-marker" data-kind="([a-z]+)"[^>]*fill="([^"]*)""#,
    )
    .unwrap();
    let legend: std::collections::HashMap<String, String> = marker
        .captures_iter(svg)
        .map(|c| (c[1].to_string(), c[2].to_string()))
        .collect();
    let mut kinds = std::collections::HashSet::new();
    for c in point.captures_iter(svg) {
        let (kind, fill) = (&c[1], &c[2]);
        kinds.insert(kind.to_string());
        assert_eq!(
            legend.get(kind),
            Some(&fill.to_string()),
            "legend for {kind}"
        );
        let name = names.iter().find(|n| n.0 == fill).unwrap().1;
        assert!(
            caption.contains(&format!("{name}:")) || caption.contains(&format!("{name},")),
            "caption names {name}: {caption}"
        );
    }
    // The grid has all three kinds, so each check above ran.
    assert_eq!(kinds.len(), 3, "{kinds:?}");
    // And the caption calls nothing grey that is drawn in another colour.
    let grey = caption.find("Grey:").unwrap();
    assert!(caption[grey..].contains("fails fabrication"));
}
