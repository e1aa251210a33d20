//! `soller build` runs the camera simulation for a design with an `lc` section: the files
//! under `camera/` staged with the build and listed on stdout and in `summary.json`, the
//! dry run listing the same files, `--no-camera` writing none, and the report's Camera
//! section carrying the numbers of `camera/camera.json` (read back from the SSIM plot).
//!
//! A small film (48 mm, 6 apertures per edge, 288 measurements) at 16 × 16 pixels and 400
//! training images keeps each build to seconds in a debug build; the paper-size run is
//! `cargo bench --bench camera`.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::{Value, json};
use sha2::{Digest, Sha256};

fn soller(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(args)
        .output()
        .unwrap()
}

fn design_file(dir: &Path, with_lc: bool) -> PathBuf {
    let mut d = json!({
        "name": "cam",
        "collimator": {"alpha": "15.19 deg", "height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
                       "outline": {"rectangle": {"width": "48 mm", "depth": "48 mm"}}, "border": "1 mm"},
        "optics": {"distances": ["30 mm", "80 mm", "130 mm"]},
    });
    if with_lc {
        d["lc"] = json!({"sensing_side": "48 mm", "apertures_per_edge": 6, "neck_width": "0.5 mm",
                         "chamber_depth": "3.5 mm", "bridge_width": "0.4 mm",
                         "fibres_per_aperture": 6, "fibre_diameter": "1.3 mm"});
    }
    let p = dir.join(if with_lc { "cam.json" } else { "nolc.json" });
    std::fs::write(&p, d.to_string()).unwrap();
    p
}

const SMALL: [&str; 4] = ["--camera-pixels", "16", "--camera-train", "400"];

fn build(design: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "build",
        design.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--format",
        "stl",
    ];
    args.extend_from_slice(extra);
    soller(&args)
}

fn read_json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Every file under `dir/camera`, relative to `dir`.
fn camera_files(dir: &Path) -> BTreeSet<String> {
    match std::fs::read_dir(dir.join("camera")) {
        Ok(rd) => rd
            .map(|e| format!("camera/{}", e.unwrap().file_name().to_string_lossy()))
            .collect(),
        Err(_) => BTreeSet::new(),
    }
}

/// The `data-points` of the series whose `data-collimator` is `with`, from an SVG chart.
fn series(svg: &str, with: bool) -> Vec<(f64, f64)> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    let node = doc
        .descendants()
        .find(|n| n.attribute("data-collimator") == Some(if with { "true" } else { "false" }))
        .expect("no series");
    node.attribute("data-points")
        .unwrap()
        .split(' ')
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

fn unescape(s: &str) -> String {
    s.replace("&#x2f;", "/")
        .replace("&#x27;", "'")
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

#[test]
fn build_with_lc_writes_and_lists_the_camera_files_and_reports_them() {
    let dir = tempfile::tempdir().unwrap();
    let design = design_file(dir.path(), true);

    // The dry run lists the camera files, as estimates.
    let plan_out = soller(&[
        "build",
        design.to_str().unwrap(),
        "--out",
        dir.path().join("o").to_str().unwrap(),
        "--format",
        "stl",
        "--dry-run",
        "--json",
        SMALL[0],
        SMALL[1],
    ]);
    assert!(plan_out.status.success(), "{plan_out:?}");
    let plan: Value = serde_json::from_slice(&plan_out.stdout).unwrap();
    let planned: Vec<&Value> = plan["files"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["path"].as_str().unwrap().starts_with("camera/"))
        .collect();
    // Exact for the truths (encoded by the plan), estimates for the rest.
    for f in &planned {
        let truth = f["path"].as_str().unwrap().starts_with("camera/truth-");
        assert_eq!(f["exact"], truth, "{f}");
    }
    let total: u64 = plan["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["bytes"].as_u64().unwrap())
        .sum();
    assert_eq!(plan["total_bytes"].as_u64().unwrap(), total);

    let out = dir.path().join("o");
    let o = build(&design, &out, &SMALL);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    // stderr is not a terminal: no spinner.
    assert!(!stderr.contains("training images"), "{stderr}");
    let stdout = String::from_utf8_lossy(&o.stdout);

    let written = camera_files(&out);
    // 1 camera.json + 3 truths + 3 distances × 2 optics × 3 images × (sensor, recon) + Fig. 6.
    assert_eq!(written.len(), 1 + 3 + 3 * 2 * 3 * 2 + 1, "{written:?}");
    assert!(written.contains("camera/camera.json") && written.contains("camera/fig-camera.svg"));
    let planned_paths: BTreeSet<String> = planned
        .iter()
        .map(|f| f["path"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(planned_paths, written, "dry run and build differ");
    for f in &planned {
        let p = f["path"].as_str().unwrap();
        let real = std::fs::metadata(out.join(p)).unwrap().len() as f64;
        let est = f["bytes"].as_u64().unwrap() as f64;
        // PNG estimates are the uncompressed size: never below the file.
        if f["exact"] == true {
            assert_eq!(est, real, "{p}");
        } else if p.ends_with(".png") {
            assert!(est >= real, "{p}: estimate {est} < {real}");
        }
        assert!(est / real < 4.0 && real / est < 4.0, "{p}: {est} vs {real}");
    }

    // Listed on stdout and in summary.json, with the true sizes and digests.
    let s = read_json(&out.join("summary.json"));
    let cam = &s["camera"];
    let listed: BTreeSet<String> = cam["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            let p = f["path"].as_str().unwrap().to_string();
            let bytes = std::fs::read(out.join(&p)).unwrap();
            assert_eq!(f["bytes"].as_u64().unwrap(), bytes.len() as u64, "{p}");
            let sha: String = Sha256::digest(&bytes)
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect();
            assert_eq!(f["sha256"], sha.as_str(), "{p}");
            p
        })
        .collect();
    assert_eq!(listed, written);
    for p in &written {
        let line = format!("wrote      {} (", out.join(p).display());
        assert!(
            stdout.contains(&line),
            "{p} not listed on stdout:\n{stdout}"
        );
    }

    // The summary's block is camera.json's numbers.
    let cj = read_json(&out.join("camera/camera.json"));
    assert_eq!(cam["radon_coverage"], cj["radon_coverage"]);
    assert!(cam["radon_coverage"].as_f64().unwrap() >= 0.99);
    assert_eq!(cam["training_images"], 400);
    assert_eq!(cj["training_images"], 400);
    assert_eq!(cam["seed"], cj["seed"]);
    assert_eq!(cam["snr_db"], cj["snr_db"]);
    assert_eq!(cam["pixels"], 16);
    assert_eq!(cam["measurements"], 288);
    assert_eq!(cam["rows"], cj["rows"]);
    assert_eq!(cam["assumptions"], cj["assumptions"]);
    assert_eq!(cam["distances_mm"], json!([30.0, 80.0, 130.0]));
    // No timings in a build's files (they would differ between runs).
    assert!(cam.get("timings").is_none() && cj.get("timings").is_none());

    // The report's SSIM plot: two curves, each the mean over the test images of camera.json.
    let rows = cj["rows"].as_array().unwrap();
    let mean = |d: f64, with: bool| {
        let v: Vec<f64> = rows
            .iter()
            .filter(|r| r["distance_mm"].as_f64() == Some(d) && r["collimator"] == with)
            .map(|r| r["ssim"].as_f64().unwrap())
            .collect();
        assert_eq!(v.len(), 3);
        v.iter().sum::<f64>() / 3.0
    };
    let plot = std::fs::read_to_string(out.join("figures/fig-camera-ssim.svg")).unwrap();
    for with in [true, false] {
        let pts = series(&plot, with);
        assert_eq!(pts.len(), 3);
        for (&(x, y), d) in pts.iter().zip([30.0, 80.0, 130.0]) {
            assert_eq!(x, d);
            assert!((y - mean(d, with)).abs() < 1e-12, "{with} {d}: {y}");
        }
    }
    // Physics the plot must show: the collimator helps at every distance.
    let (w, b) = (series(&plot, true), series(&plot, false));
    assert!(w.iter().zip(&b).all(|(w, b)| w.1 > b.1), "{w:?} {b:?}");

    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let start = html
        .find(r#"<section id="camera">"#)
        .expect("no Camera section");
    let section = &html[start..start + html[start..].find("</section>").unwrap()];
    // Fig. 6 inlined (the same SVG as camera/fig-camera.svg), and the SSIM plot inlined.
    let fig6 = std::fs::read_to_string(out.join("camera/fig-camera.svg")).unwrap();
    assert!(section.contains(fig6.trim_end()));
    assert!(section.contains(r#"id="fig-camera-ssim-svg""#));
    let inline_start = section
        .find("<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"fig-camera-ssim-svg\"")
        .unwrap();
    let inline_end = inline_start + section[inline_start..].find("</svg>").unwrap() + 6;
    assert_eq!(series(&section[inline_start..inline_end], true), w);
    let cov = cj["radon_coverage"].as_f64().unwrap();
    let text = unescape(section);
    assert!(
        text.contains(&format!("{} %", soller::units::round_sig(100.0 * cov, 5))),
        "coverage not shown"
    );
    assert!(text.contains("trained on 400"), "training size not shown");
    assert!(text.contains("(seed 1;"), "seed not shown");
    assert!(text.contains("40 dB"));
    // The exposure sweep: summary = camera.json, drawn inline and as a file, its crossover
    // stated per distance.
    assert_eq!(cam["exposure_sweep"], cj["exposure_sweep"]);
    assert_eq!(cam["crossover"], cj["crossover"]);
    assert!(cj["exposure_sweep"].as_array().unwrap().len() >= 3 * 2 * 6);
    let sweep = std::fs::read_to_string(out.join("figures/fig-camera-sweep.svg")).unwrap();
    roxmltree::Document::parse(&sweep).unwrap();
    assert!(section.contains(r#"id="fig-camera-sweep-svg""#));
    assert!(text.contains("Where the collimator starts to win"));
    for a in cj["assumptions"].as_array().unwrap() {
        assert!(
            text.contains(a.as_str().unwrap()),
            "assumption missing: {a}"
        );
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Camera") && md.contains("](camera/fig-camera.svg)"));

    // --no-camera: nothing under camera/, no camera block, no Camera section.
    let out2 = dir.path().join("o2");
    let o = build(&design, &out2, &["--no-camera"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(camera_files(&out2).is_empty());
    assert!(
        read_json(&out2.join("summary.json"))
            .get("camera")
            .is_none()
    );
    let html = std::fs::read_to_string(out2.join("report.html")).unwrap();
    assert!(!html.contains(r#"<section id="camera">"#));
    assert!(!out2.join("figures/fig-camera-ssim.svg").exists());
    assert!(!String::from_utf8_lossy(&o.stdout).contains("camera/"));
}

#[test]
fn a_design_without_lc_has_no_camera_and_bad_camera_flags_are_refused_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let nolc = design_file(dir.path(), false);
    let out = dir.path().join("n");
    let o = build(&nolc, &out, &SMALL);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(camera_files(&out).is_empty());
    assert!(read_json(&out.join("summary.json")).get("camera").is_none());
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(!html.contains(r#"<section id="camera">"#) && !html.contains("href=\"#camera\""));

    let design = design_file(dir.path(), true);
    for (extra, field) in [
        (vec!["--camera-train", "0"], "--camera-train"),
        (vec!["--camera-pixels", "8"], "--camera-pixels"),
    ] {
        let out = dir.path().join("bad");
        let o = build(&design, &out, &extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.starts_with(&format!("error: {field} = ")), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(!out.join("summary.json").exists() && !out.join("collimator.stl").exists());
    }
}

/// Two builds of one design: every file the same bytes, the camera's included.
#[test]
fn two_builds_are_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let design = design_file(dir.path(), true);
    let outs: Vec<PathBuf> = (0..2).map(|k| dir.path().join(format!("o{k}"))).collect();
    for out in &outs {
        let o = build(&design, out, &SMALL);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let files = camera_files(&outs[0]);
    assert_eq!(files, camera_files(&outs[1]));
    for f in files
        .iter()
        .map(String::as_str)
        .chain(["report.html", "report.md", "summary.json"])
    {
        let (a, b) = (
            std::fs::read(outs[0].join(f)).unwrap(),
            std::fs::read(outs[1].join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs between two builds");
    }
}

/// A film whose chambers are as deep as its pitch covers about 61 % of the Radon angles
/// (fans of ±atan(1/2) = ±26.6° miss θ ≈ 27–63° and 117–153°, which is 40 % of 180°): the
/// build warns on stderr, in summary.json and in the report.
#[test]
fn a_limited_angle_film_is_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let p = design_file(dir.path(), true);
    let mut d = read_json(&p);
    d["lc"]["chamber_depth"] = json!("8 mm");
    std::fs::write(&p, d.to_string()).unwrap();
    let out = dir.path().join("o");
    let o = build(&p, &out, &SMALL);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.lines()
            .any(|l| l.starts_with("warning: camera: ") && l.contains("limited-angle")),
        "{err}"
    );
    let s = read_json(&out.join("summary.json"));
    let cov = s["camera"]["radon_coverage"].as_f64().unwrap();
    assert!((0.5..0.7).contains(&cov), "{cov}");
    assert!(
        s["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().starts_with("camera: ")),
        "{}",
        s["warnings"]
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("(a limited-angle tomograph)"));
    assert!(html.contains("Warning: the LC film"));
}
