//! Design reports: the plotted data read back from the SVG files (not from soller's
//! functions), self-containment, determinism, templates, build statistics and speed.

use std::path::{Path, PathBuf};

use regex::Regex;
use soller::design::{self, Design};
use soller::report;

fn example(name: &str) -> Design {
    design::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join(name),
    )
    .unwrap()
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let re = Regex::new(&format!(r#"\s{}="([^"]*)""#, regex::escape(name))).unwrap();
    re.captures(tag).map(|c| c[1].to_string())
}

fn pairs(s: &str) -> Vec<(f64, f64)> {
    s.split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

/// (data-series, data points, pixel points, the whole tag).
type Polyline = (String, Vec<(f64, f64)>, Vec<(f64, f64)>, String);

/// Each `<polyline class="series">` of an SVG.
fn series(svg: &str) -> Vec<Polyline> {
    let re = Regex::new(r#"<polyline class="series"[^>]*/>"#).unwrap();
    re.find_iter(svg)
        .filter_map(|m| {
            let t = m.as_str();
            Some((
                attr(t, "data-series")?,
                pairs(&attr(t, "data-points")?),
                pairs(&attr(t, "points")?),
                t.to_string(),
            ))
        })
        .collect()
}

/// The data → pixel calibration of the chart's plot group.
fn calibration(svg: &str) -> ([f64; 2], [f64; 2], [f64; 2], [f64; 2]) {
    let re = Regex::new(r#"<g class="plot"[^>]*>"#).unwrap();
    let g = re.find(svg).unwrap().as_str();
    let two = |n: &str| {
        let v: Vec<f64> = attr(g, n)
            .unwrap()
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        [v[0], v[1]]
    };
    (
        two("data-x-domain"),
        two("data-x-range"),
        two("data-y-domain"),
        two("data-y-range"),
    )
}

fn write(
    design: &Design,
    summary: Option<&soller::build::Summary>,
) -> (tempfile::TempDir, Vec<PathBuf>) {
    let dir = tempfile::tempdir().unwrap();
    let paths = match summary {
        None => report::write_report(design, dir.path(), None).unwrap(),
        Some(s) => {
            let files = report::render_files(design, Some(s), None, &Default::default()).unwrap();
            let mut paths = Vec::new();
            for f in files {
                let p = dir.path().join(&f.path);
                std::fs::create_dir_all(p.parent().unwrap()).unwrap();
                std::fs::write(&p, &f.bytes).unwrap();
                paths.push(p);
            }
            paths
        }
    };
    (dir, paths)
}

#[test]
fn fig8_curves_at_90_degrees_are_f2_sin2_45() {
    let (dir, _) = write(&example("prototype.json"), None);
    let svg = std::fs::read_to_string(dir.path().join("figures/fig-light-gathering.svg")).unwrap();
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(
        html.contains(
            svg.trim_start_matches("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n")
                .trim_end()
        )
    );
    let (xd, xr, yd, yr) = calibration(&svg);
    let s = series(&svg);
    let half = 45f64.to_radians().sin().powi(2);
    let mut seen = Vec::new();
    for (name, data, pix, tag) in &s {
        let f: f64 = attr(tag, "data-f").unwrap().parse().unwrap();
        let (x, y) = *data
            .iter()
            .find(|p| p.0 == 90.0)
            .unwrap_or_else(|| panic!("{name}: no α = 90°"));
        assert_eq!(x, 90.0);
        let want = f * f * half;
        assert!(
            (y - want).abs() <= 1e-12 * want,
            "{name}: L(90°) = {y}, want {want}"
        );
        // The drawn geometry agrees: invert the pixel point at α = 90°.
        let i = data.iter().position(|p| p.0 == 90.0).unwrap();
        let (px, py) = pix[i];
        let xb = xd[0] + (px - xr[0]) / (xr[1] - xr[0]) * (xd[1] - xd[0]);
        let yb = yd[0] + (py - yr[0]) / (yr[1] - yr[0]) * (yd[1] - yd[0]);
        let tol_y = 0.01 / (yr[0] - yr[1]).abs() * (yd[1] - yd[0]);
        assert!((xb - 90.0).abs() < 0.01, "{name}: x from pixels {xb}");
        assert!(
            (yb - want).abs() < tol_y,
            "{name}: y from pixels {yb} vs {want}"
        );
        seen.push(f);
    }
    seen.sort_by(f64::total_cmp);
    assert_eq!(seen, vec![0.25, 0.375, 0.5]);
    // The design is marked at α = 2·atan(0.8/6) and L = (sin(α/2)·0.25)² = 0.0010917.
    let m = Regex::new(r#"<circle class="marker"[^>]*>"#)
        .unwrap()
        .find(&svg)
        .unwrap()
        .as_str()
        .to_string();
    let mx: f64 = attr(&m, "data-x").unwrap().parse().unwrap();
    let my: f64 = attr(&m, "data-y").unwrap().parse().unwrap();
    assert!((mx - 15.18928674).abs() < 1e-6, "{mx}");
    assert!((my - 0.0010917).abs() < 5e-8, "{my}");
}

#[test]
fn fig8_adds_the_design_curve_when_f_differs() {
    let (dir, _) = write(&example("thin-300um.json"), None);
    let svg = std::fs::read_to_string(dir.path().join("figures/fig-light-gathering.svg")).unwrap();
    let s = series(&svg);
    assert_eq!(s.len(), 4);
    let own = s.iter().find(|x| x.0.starts_with("this design")).unwrap();
    let f: f64 = attr(&own.3, "data-f").unwrap().parse().unwrap();
    assert!((f - 40.0 / 82.0).abs() < 1e-9);
}

#[test]
fn fig9_and_blur_data() {
    let d = example("prototype.json");
    let (dir, _) = write(&d, None);
    let svg = std::fs::read_to_string(dir.path().join("figures/fig-alpha-curvature.svg")).unwrap();
    let s = series(&svg);
    // Three sweep heights at the design's α₀, three example angles at its H.
    assert_eq!(s.len(), 6);
    // Eq. 1 written out here: α = 2·acos(H·√(1 − (aκ/2)²) / √(a² + a²Hκ + H²)).
    let eq1 = |h: f64, a: f64, k: f64| {
        2.0 * (h * (1.0 - (a * k / 2.0).powi(2)).sqrt() / (a * a + a * a * h * k + h * h).sqrt())
            .acos()
    };
    let mut at_0016 = Vec::new();
    for (name, data, _, tag) in &s {
        let h: f64 = attr(tag, "data-height-mm").unwrap().parse().unwrap();
        let a0: f64 = attr(tag, "data-alpha-flat-deg").unwrap().parse().unwrap();
        let a = h * (a0.to_radians() / 2.0).tan();
        assert!(data.len() > 100, "{name}");
        for &(k, pct) in data {
            let want = if k == 0.0 {
                0.0
            } else {
                100.0 * (eq1(h, a, k) / a0.to_radians() - 1.0)
            };
            assert!(
                (pct - want).abs() < 1e-6 * (1.0 + want.abs()),
                "{name}: κ = {k}: {pct} vs {want}"
            );
        }
        // The range is `optics --sweep-bend`'s: max(0.016, π/W) with W = 60 mm.
        let kmax = data.last().unwrap().0;
        assert!(
            (kmax - std::f64::consts::PI / 60.0).abs() < 1e-12,
            "{name}: {kmax}"
        );
        let p = data
            .iter()
            .min_by(|x, y| (x.0 - 0.016).abs().total_cmp(&(y.0 - 0.016).abs()))
            .unwrap();
        at_0016.push((h, a0, p.1));
    }
    let heights: Vec<f64> = at_0016.iter().map(|x| x.0).collect();
    for h in [6.0, 0.3, 0.0075] {
        assert!(
            heights.iter().any(|&x| (x - h).abs() < 1e-12),
            "{h} in {heights:?}"
        );
    }
    // The paper's Fig. 9 claims: at most 5 % at H = 6 mm, 0.3 % at 300 µm (κ ≤ 0.016).
    let six = at_0016
        .iter()
        .find(|x| x.0 == 6.0 && (x.1 - 15.19).abs() < 0.01)
        .unwrap();
    assert!(six.2 > 3.0 && six.2 < 5.0, "{six:?}");
    let thin = at_0016.iter().find(|x| (x.0 - 0.3).abs() < 1e-12).unwrap();
    assert!(thin.2 > 0.1 && thin.2 < 0.3, "{thin:?}");
    // The example angles → 0°, 15.19°, 90° at H = 6 mm.
    for t in [0.01, 15.19, 90.0] {
        assert!(
            at_0016.iter().any(|x| x.0 == 6.0 && (x.1 - t).abs() < 1e-9),
            "{t}"
        );
    }
    // κ for a 180° bend of the 60 mm width is marked.
    let re = Regex::new(r#"<line class="refline" data-at="([^"]+)" data-orientation="vertical""#)
        .unwrap();
    let at: Vec<f64> = re
        .captures_iter(&svg)
        .map(|c| c[1].parse().unwrap())
        .collect();
    assert!(
        at.iter()
            .any(|&k| (k - std::f64::consts::PI / 60.0).abs() < 1e-12),
        "{at:?}"
    );
    // Blur: b = 2·(a/H)·d = 0.2667·d.
    let svg = std::fs::read_to_string(dir.path().join("figures/fig-blur.svg")).unwrap();
    let s = series(&svg);
    let b = s.iter().find(|x| x.0.starts_with("b = ")).unwrap();
    for &(dd, bb) in &b.1 {
        assert!(
            (bb - 2.0 * 0.8 / 6.0 * dd).abs() < 1e-9 * (1.0 + bb),
            "{dd} {bb}"
        );
    }
    // PSF panels: the simulated support is Eq. 3's b within one pixel.
    let svg = std::fs::read_to_string(dir.path().join("figures/fig-psf.svg")).unwrap();
    let re = Regex::new(r#"<g class="psf-panel"[^>]*>"#).unwrap();
    let panels: Vec<_> = re.find_iter(&svg).map(|m| m.as_str().to_string()).collect();
    assert_eq!(panels.len(), 2);
    for p in panels {
        let d: f64 = attr(&p, "data-distance-mm").unwrap().parse().unwrap();
        let sx: f64 = attr(&p, "data-support-x-mm").unwrap().parse().unwrap();
        let px: f64 = attr(&p, "data-pixel-mm").unwrap().parse().unwrap();
        assert!((sx - 2.0 * 0.8 * d / 6.0).abs() <= px, "d = {d}: {sx}");
        // A flat plate's cell average is the exact autocorrelation, and the figure says so.
        assert!(
            attr(&p, "data-method").unwrap().starts_with("exact:"),
            "{p}"
        );
    }
    assert!(svg.contains(">cell average, exact<"), "image label");
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(
        html.contains("Cell average at d = 30 mm, 130 mm: exact: the hole"),
        "caption names the method"
    );
}

#[test]
fn resolution_target_line() {
    let d = design::parse_str(
        r#"{"name": "t", "collimator": {"height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
            "outline": {"rectangle": {"width": "60 mm", "depth": "60 mm"}}},
            "optics": {"resolution_target": "4 mm"}}"#,
    )
    .unwrap();
    let (dir, _) = write(&d, None);
    let svg = std::fs::read_to_string(dir.path().join("figures/fig-blur.svg")).unwrap();
    let re = Regex::new(r#"<line class="refline"[^>]*>"#).unwrap();
    let lines: Vec<_> = re.find_iter(&svg).map(|m| m.as_str().to_string()).collect();
    let at = |o: &str| -> f64 {
        attr(lines.iter().find(|l| l.contains(o)).unwrap(), "data-at")
            .unwrap()
            .parse()
            .unwrap()
    };
    assert_eq!(at("horizontal"), 4.0);
    // b = 4 mm at d = 4 / (2·0.8/6) = 15 mm.
    assert!((at("vertical") - 15.0).abs() < 1e-9);
}

#[test]
fn self_contained_deterministic_and_complete() {
    let d = example("prototype.json");
    let (a, pa) = write(&d, None);
    let (b, _) = write(&d, None);
    for p in &pa {
        let rel = p.strip_prefix(a.path()).unwrap();
        assert_eq!(
            std::fs::read(p).unwrap(),
            std::fs::read(b.path().join(rel)).unwrap(),
            "{rel:?}"
        );
    }
    let html = std::fs::read_to_string(a.path().join("report.html")).unwrap();
    assert!(!html.to_ascii_lowercase().contains("<script"));
    // No external resources: every URL is the SVG namespace or a data URI.
    let url = Regex::new(r##"(?i)(src|href)\s*=\s*"([^"#][^"]*)""##).unwrap();
    for c in url.captures_iter(&html) {
        assert!(
            c[2].starts_with("data:image/png;base64,"),
            "external reference {}",
            &c[2]
        );
    }
    assert!(!html.contains("@import") && !html.contains("url(http"));
    for needle in [
        "Eq. 1",
        "Eq. 3",
        "Eq. 5",
        "Eq. 6",
        "PASS at every wavelength",
        "PolyJet (Stratasys J750)",
        "full base width",
        "figure of merit",
        "id=\"fig-light-gathering\"",
        "id=\"fig-alpha-curvature\"",
        "id=\"fig-blur\"",
        "id=\"fig-psf\"",
        "id=\"fig-section\"",
        "@media print",
    ] {
        assert!(html.contains(needle), "missing {needle}");
    }
    let md = std::fs::read_to_string(a.path().join("report.md")).unwrap();
    assert!(
        md.contains("| collimation angle | α | 15.1893 | deg |"),
        "{md}"
    );
    assert!(md.contains("](figures/fig-psf.svg)"));
    assert!(!html.contains("id=\"mesh\""));
}

#[test]
fn build_summary_adds_mesh_and_files() {
    // A real build's summary, with a file list and an explanation the report must show.
    let design = example("prototype.json");
    let out = tempfile::tempdir().unwrap();
    let opts = soller::build::BuildOptions {
        out_dir: out.path().to_path_buf(),
        formats: vec![soller::build::Format::Stl],
        progress: false,
        limit_bytes: None,
    };
    let mut summary = soller::build::build(&design, &opts, None).unwrap().summary;
    summary.files = vec![soller::build::FileEntry {
        path: "collimator.stl".into(),
        bytes: 1555584,
        format: "binary STL",
        unit: "mm, Z up",
        sha256: "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad".into(),
    }];
    summary.layout.explanation = "36 × 36 holes, centred".into();
    let (dir, _) = write(&design, Some(&summary));
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(html.contains("id=\"mesh\""));
    assert!(html.contains("ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"));
    assert!(html.contains("36 × 36 holes, centred"));
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("| `collimator.stl` | 1555584 |"), "{md}");
}

#[test]
fn user_templates() {
    let t = tempfile::tempdir().unwrap();
    std::fs::write(
        t.path().join("report.html.j2"),
        "<p>{{ name }}: {{ optics_rows[0].value }} {{ optics_rows[0].unit }}</p>",
    )
    .unwrap();
    let out = tempfile::tempdir().unwrap();
    report::write_report(&example("prototype.json"), out.path(), Some(t.path())).unwrap();
    assert_eq!(
        std::fs::read_to_string(out.path().join("report.html")).unwrap(),
        "<p>prototype-6mm: 15.1893 deg</p>"
    );
    // The Markdown twin stays built-in.
    assert!(
        std::fs::read_to_string(out.path().join("report.md"))
            .unwrap()
            .starts_with("# Söller")
    );
    // A broken template: exit code 2, the file and the line named, nothing written.
    std::fs::write(t.path().join("report.html.j2"), "line one\n{% for x in %}").unwrap();
    let out2 = tempfile::tempdir().unwrap();
    let ex = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/prototype.json");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(["report", ex.to_str().unwrap(), "--template"])
        .arg(t.path())
        .arg("--out")
        .arg(out2.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("report.html.j2") && err.contains("line 2"),
        "{err}"
    );
    assert!(!out2.path().join("report.html").exists());
    // An undefined variable is an error too (strict), not a silent blank.
    std::fs::write(t.path().join("report.html.j2"), "{{ no_such_thing }}").unwrap();
    let e =
        report::write_report(&example("prototype.json"), out2.path(), Some(t.path())).unwrap_err();
    assert_eq!(e.exit_code(), 2);
}

#[test]
fn every_example_reports() {
    let number = Regex::new(r"(?:^|[^\w.#])(\d+\.\d+|\d{7,})").unwrap();
    for name in [
        "prototype.json",
        "thin-300um.json",
        "lithography-7p5um.json",
        "honeycomb-disc.json",
    ] {
        // (The report's speed is measured in benches/end_to_end.rs, not asserted here.)
        let d = example(name);
        let (dir, paths) = write(&d, None);
        // report.html, report.md and six figures (the 3D preview is the sixth), and the
        // blur map across the film for the bent honeycomb disc (the 7.5 µm design's square
        // lattice is the RCWA's, above the summary's cost bound: no wave T(θ) figure, a note).
        let want = if name == "honeycomb-disc.json" { 9 } else { 8 };
        assert_eq!(paths.len(), want, "{name}");
        assert!(dir.path().join("report.html").is_file());
        // Engineering formatting (issue 14): outside the file table and the resolved design's
        // JSON no figure carries more than 6 significant digits (a two-photon write time
        // of 7820000 h once did; it reads 7.82 × 10⁶ h now).
        let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
        let prose = md.split("```json").next().unwrap();
        for line in prose.lines().filter(|l| !l.starts_with("| `")) {
            for c in number.captures_iter(line) {
                let t = &c[1];
                let significant = t.replace('.', "");
                let significant = significant.trim_start_matches('0');
                assert!(significant.len() <= 6, "{name}: {t} in {line}");
            }
        }
    }
}

/// The PNG of one preview view and its projection, read back from the SVG.
fn preview_view(svg: &str, id: &str) -> (Vec<u8>, usize, usize, f64, f64, f64) {
    let re = Regex::new(&format!(
        r#"<g id="{id}"[^>]*data-projection="([^"]+)"[^>]*>.*?href="data:image/png;base64,([^"]+)""#
    ))
    .unwrap();
    let c = re.captures(svg).unwrap_or_else(|| panic!("no view {id}"));
    let p: Vec<f64> = c[1].split(' ').map(|v| v.parse().unwrap()).collect();
    use base64::Engine;
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(&c[2])
        .unwrap();
    let dec = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (
        buf,
        info.width as usize,
        info.height as usize,
        p[0],
        p[1],
        p[2],
    )
}

#[test]
fn preview_silhouette_matches_the_projected_box() {
    let d = example("prototype.json");
    let (dir, _) = write(&d, None);
    let svg = std::fs::read_to_string(dir.path().join("figures/fig-preview.svg")).unwrap();
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(html.contains("id=\"fig-preview\""));
    let (rgb, w, h, scale, u0, v0) = preview_view(&svg, "preview-whole");
    // Drawn pixels: anything not the white background.
    let (mut x0, mut x1, mut y0, mut y1, mut n) = (usize::MAX, 0, usize::MAX, 0, 0usize);
    let mut shades = std::collections::BTreeSet::new();
    for y in 0..h {
        for x in 0..w {
            let px = &rgb[3 * (y * w + x)..3 * (y * w + x) + 3];
            if px != [255, 255, 255] {
                n += 1;
                shades.insert(px.to_vec());
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    assert!(n > w * h / 4, "mostly blank: {n} of {} pixels drawn", w * h);
    assert!(
        shades.len() >= 3,
        "top, two sides and hole walls shade differently"
    );
    // The 60 × 60 × 6 mm box seen from (1, −1, 1): screen right (1, 1, 0)/√2, up
    // (−1, 1, 2)/√6 (an orthonormal basis perpendicular to the view direction).
    let (mut u_lo, mut u_hi, mut v_lo, mut v_hi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for x in [-30.0, 30.0] {
        for y in [-30.0, 30.0] {
            for z in [0.0, 6.0] {
                let u: f64 = (x + y) / 2f64.sqrt();
                let v: f64 = (-x + y + 2.0 * z) / 6f64.sqrt();
                u_lo = u_lo.min(u);
                u_hi = u_hi.max(u);
                v_lo = v_lo.min(v);
                v_hi = v_hi.max(v);
            }
        }
    }
    let col = |u: f64| u * scale - u0;
    let row = |v: f64| v0 - v * scale;
    let near = |a: f64, b: usize| (a - b as f64).abs() <= 2.0;
    assert!(
        near(col(u_lo), x0) && near(col(u_hi), x1 + 1),
        "x {x0}..{x1} vs {}..{}",
        col(u_lo),
        col(u_hi)
    );
    assert!(
        near(row(v_hi), y0) && near(row(v_lo), y1 + 1),
        "y {y0}..{y1} vs {}..{}",
        row(v_hi),
        row(v_lo)
    );
    // The scale bar's pixels are its length times the image scale.
    let bar = Regex::new(r#"data-length-mm="([^"]+)" data-length-px="([^"]+)""#).unwrap();
    let c = bar.captures(&svg).unwrap();
    let (mm, pxl): (f64, f64) = (c[1].parse().unwrap(), c[2].parse().unwrap());
    assert!((mm * scale - pxl).abs() < 0.01 && pxl > 20.0);
    // The close-up shows cells: some pixels are hole walls, darker than the top face.
    let (rgb, ..) = preview_view(&svg, "preview-corner");
    assert!(rgb.chunks(3).any(|p| p != [255, 255, 255]));
}

#[test]
fn preview_shows_bent_plates_bent() {
    let bent = example("honeycomb-disc.json");
    let mut flat = bent.clone();
    flat.collimator.bend_radius = None;
    flat.collimator.alpha_deg =
        soller::optics::alpha_rad(flat.collimator.height, flat.collimator.hole_width(), 0.0)
            .unwrap()
            .to_degrees();
    let (a, _) = soller::report::preview::preview_svg(&bent.collimator, &bent.mesh).unwrap();
    let (b, _) = soller::report::preview::preview_svg(&flat.collimator, &flat.mesh).unwrap();
    let (pa, ..) = preview_view(&a, "preview-whole");
    let (pb, ..) = preview_view(&b, "preview-whole");
    let differ = pa.iter().zip(&pb).filter(|(x, y)| x != y).count();
    assert!(
        differ > 1000,
        "bent and flat previews differ in {differ} bytes"
    );
}

#[test]
fn bent_fabrication_note_is_said_once() {
    let d = example("honeycomb-disc.json");
    let (dir, _) = write(&d, None);
    for f in ["report.html", "report.md"] {
        let text = std::fs::read_to_string(dir.path().join(f)).unwrap();
        let n = text.matches("bent design (r = 150 mm)").count();
        assert_eq!(
            n, 1,
            "{f}: the note common to all five processes appears {n} times"
        );
    }
}

#[test]
fn section_labels_agree_with_the_numbers_for_bent_designs() {
    let d = example("honeycomb-disc.json");
    let (dir, _) = write(&d, None);
    let svg = std::fs::read_to_string(dir.path().join("figures/fig-section.svg")).unwrap();
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    let c = &d.collimator;
    let a = c.pitch - c.wall;
    let flat = 2.0 * (a / c.height).atan().to_degrees();
    // Eq. 1 with κ = 1/r, written out here.
    let k = 1.0 / c.bend_radius.unwrap();
    let h = c.height;
    let bent = 2.0
        * (h * (1.0 - (a * k / 2.0).powi(2)).sqrt() / (a * a + a * a * h * k + h * h).sqrt())
            .acos()
            .to_degrees();
    let re =
        Regex::new(r#"<text class="alpha-label" data-alpha-deg="([^"]+)"[^>]*>([^<]*)</text>"#)
            .unwrap();
    let labels: Vec<(f64, String)> = re
        .captures_iter(&svg)
        .map(|c| (c[1].parse().unwrap(), c[2].to_string()))
        .collect();
    assert_eq!(labels.len(), 2, "{labels:?}");
    let num_re = Regex::new(r"= ([0-9.]+)°").unwrap();
    for (v, text) in &labels {
        let shown: f64 = num_re.captures(text).unwrap()[1].parse().unwrap();
        assert!((shown - v).abs() < 5e-4 * v, "{text} vs {v}");
        if text.starts_with("α₀") {
            assert!((v - flat).abs() < 1e-9, "{text}: flat α₀ = {flat}");
        } else {
            assert!(text.starts_with("bent: α"), "{text}");
            assert!((v - bent).abs() < 1e-9, "{text}: Eq. 1 gives {bent}");
        }
    }
    // Hexagonal holes: α across corners (width 2a/√3, Eq. 1 with the bend) in the figure
    // and in the optics table.
    let ac_w = 2.0 * a / 3f64.sqrt();
    let ac = 2.0
        * (h * (1.0 - (ac_w * k / 2.0).powi(2)).sqrt()
            / (ac_w * ac_w + ac_w * ac_w * h * k + h * h).sqrt())
        .acos()
        .to_degrees();
    let corners: f64 = Regex::new(r#"class="alpha-corners-label" data-alpha-deg="([^"]+)""#)
        .unwrap()
        .captures(&svg)
        .unwrap()[1]
        .parse()
        .unwrap();
    assert!((corners - ac).abs() < 1e-9, "{corners} vs {ac}");
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    let row = md
        .lines()
        .find(|l| l.contains("across corners"))
        .expect("optics table row across corners");
    let v: f64 = row.split('|').nth(3).unwrap().trim().parse().unwrap();
    assert!((v - ac).abs() < 1e-4 * ac, "{row}");
    // The caption states the same two numbers.
    let cap = Regex::new(r#"(?s)<figure id="fig-section">.*?<figcaption>(.*?)</figcaption>"#)
        .unwrap()
        .captures(&html)
        .unwrap()[1]
        .to_string();
    for (v, _) in &labels {
        let five = format!("{}", soller::units::round_sig(*v, 5));
        assert!(cap.contains(&five), "caption lacks {five}: {cap}");
    }
    // No subtitle runs past the 640 px figure (Helvetica 12 px: < 0.62 em per character).
    let sub = Regex::new(r#"<text class="subtitle" x="10" y="[^"]+">([^<]*)</text>"#).unwrap();
    let subs: Vec<String> = sub.captures_iter(&svg).map(|c| c[1].to_string()).collect();
    assert_eq!(subs.len(), 3);
    for t in &subs {
        let width = 10.0 + t.chars().count() as f64 * 12.0 * 0.62;
        assert!(width < 640.0, "clipped subtitle ({width} px): {t}");
    }
    // The outer walls are half walls (g/2 wide), their outer side a dashed cut.
    let scale: f64 = Regex::new(r#"data-scale-px-per-mm="([^"]+)""#)
        .unwrap()
        .captures(&svg)
        .unwrap()[1]
        .parse()
        .unwrap();
    let walls =
        Regex::new(r#"<rect class="(wall[^"]*)" x="[^"]+" y="[^"]+" width="([^"]+)""#).unwrap();
    let mut halves = 0;
    for m in walls.captures_iter(&svg) {
        let wpx: f64 = m[2].parse().unwrap();
        let want = if &m[1] == "wall half-wall" {
            halves += 1;
            c.wall / 2.0
        } else {
            c.wall
        };
        assert!((wpx - want * scale).abs() < 0.02, "{} {wpx}", &m[1]);
    }
    assert_eq!(halves, 2);
    assert_eq!(svg.matches("<line class=\"cut\"").count(), 2);
}

/// Pixel points of every curve of a chart, sampled every ≤ 2 px along its segments.
fn curve_pixels(svg: &str) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for (_, _, pxs, _) in series(svg) {
        for w in pxs.windows(2) {
            let n = ((w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) / 2.0)
                .ceil()
                .max(1.0) as usize;
            for k in 0..=n {
                let t = k as f64 / n as f64;
                out.push((
                    w[0].0 + t * (w[1].0 - w[0].0),
                    w[0].1 + t * (w[1].1 - w[0].1),
                ));
            }
        }
    }
    out
}

#[test]
fn labels_overprint_no_legend_or_curve() {
    let legend_re = Regex::new(r#"<g class="legend"[^>]*>"#).unwrap();
    let label_re = Regex::new(r#"<text class="marker-label"[^>]*>"#).unwrap();
    for name in ["prototype.json", "honeycomb-disc.json", "thin-300um.json"] {
        let d = example(name);
        let (dir, _) = write(&d, None);
        for fig in ["fig-light-gathering", "fig-blur", "fig-alpha-curvature"] {
            let svg =
                std::fs::read_to_string(dir.path().join(format!("figures/{fig}.svg"))).unwrap();
            let (_, xr, _, yr) = calibration(&svg);
            let bottom = yr[0].max(yr[1]);
            let curves = curve_pixels(&svg);
            assert!(!curves.is_empty());
            let bbox = |tag: &str| -> [f64; 4] {
                let b: Vec<f64> = attr(tag, "data-bbox")
                    .unwrap()
                    .split(' ')
                    .map(|v| v.parse().unwrap())
                    .collect();
                [b[0], b[1], b[2], b[3]]
            };
            let legend = legend_re.find(&svg).unwrap().as_str().to_string();
            let lg = bbox(&legend);
            // The legend lies below the plot area (and its x-axis label), so no curve.
            assert!(lg[1] > bottom + 20.0, "{name} {fig}: legend at {lg:?}");
            for m in label_re.find_iter(&svg) {
                let b = bbox(m.as_str());
                let hits = curves
                    .iter()
                    .filter(|p| {
                        p.0 >= b[0] && p.0 <= b[0] + b[2] && p.1 >= b[1] && p.1 <= b[1] + b[3]
                    })
                    .count();
                assert_eq!(
                    hits, 0,
                    "{name} {fig}: marker label {b:?} overprints a curve"
                );
                assert!(b[0] >= xr[0].min(xr[1]) && b[0] + b[2] <= xr[0].max(xr[1]));
                assert!(b[1] + b[3] < lg[1], "{name} {fig}: label on the legend");
            }
        }
    }
}

#[test]
fn psf_profiles_have_axes_and_are_not_cut_short() {
    let d = example("honeycomb-disc.json");
    let (dir, _) = write(&d, None);
    let svg = std::fs::read_to_string(dir.path().join("figures/fig-psf.svg")).unwrap();
    let panel = Regex::new(r#"(?s)<g class="psf-panel"([^>]*)>(.*?)</g>"#).unwrap();
    let axes_re = Regex::new(r#"class="profile-axes" data-x-domain="([^ ]+) ([^"]+)""#).unwrap();
    let mut n = 0;
    for p in panel.captures_iter(&svg) {
        n += 1;
        let head = format!("<g {}>", &p[1]);
        let body = &p[2];
        let b: f64 = attr(&head, "data-eq3-b-mm").unwrap().parse().unwrap();
        let dom: Vec<f64> = axes_re
            .captures(body)
            .map(|c| vec![c[1].parse().unwrap(), c[2].parse().unwrap()])
            .unwrap();
        // The axis spans the Eq. 3 support ±b/2 with room to spare.
        assert!(
            dom[0] <= -b / 2.0 && dom[1] >= b / 2.0,
            "{dom:?} vs b = {b}"
        );
        // Ticks with labels (mm) on x, 0 / 0.5 / 1 on y.
        assert!(body.matches("class=\"tick-label\"").count() >= 6);
        assert!(body.contains("profiles along x (mm)"));
        // The single-emitter profile reaches its light's full extent: its last lit sample
        // is not at the edge of a zoomed window (it is well inside the axis).
        let single = series(body)
            .into_iter()
            .find(|s| s.0 == "single emitter")
            .unwrap();
        let lit: Vec<f64> = single
            .1
            .iter()
            .filter(|q| q.1 > 1e-6)
            .map(|q| q.0)
            .collect();
        let reach = lit.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let last = single.1.iter().fold(0.0f64, |m, q| m.max(q.0.abs()));
        assert!(
            reach < last * 0.99,
            "single profile cut at ±{last} mm (lit to ±{reach})"
        );
        // Scale bars sit on a dark backing.
        assert_eq!(body.matches("class=\"scale-backing\"").count(), 2);
    }
    assert_eq!(n, 2);
}

#[test]
fn fig2_inset_lifts_the_design_point_off_the_axis() {
    let inset_re = Regex::new(r#"<g class="inset"[^>]*>"#).unwrap();
    let marker_re = Regex::new(
        r#"<circle class="inset-marker" data-x="([^"]+)" data-y="([^"]+)" cx="([^"]+)" cy="([^"]+)""#,
    )
    .unwrap();
    for name in [
        "prototype.json",
        "thin-300um.json",
        "lithography-7p5um.json",
    ] {
        let d = example(name);
        let (dir, _) = write(&d, None);
        let svg =
            std::fs::read_to_string(dir.path().join("figures/fig-light-gathering.svg")).unwrap();
        let g = inset_re.find(&svg).unwrap().as_str().to_string();
        let two = |k: &str| -> Vec<f64> {
            attr(&g, k)
                .unwrap()
                .split(' ')
                .map(|v| v.parse().unwrap())
                .collect()
        };
        let (yd, yr) = (two("data-y-domain"), two("data-y-range"));
        let m = marker_re.captures(&svg).unwrap();
        let (a, l, cy): (f64, f64, f64) = (
            m[1].parse().unwrap(),
            m[2].parse().unwrap(),
            m[4].parse().unwrap(),
        );
        // L = (sin(α/2)·f)² with f = (w − g)/(2w), independently.
        let c = &d.collimator;
        let f = (c.pitch - c.wall) / (2.0 * c.pitch);
        let want = ((a.to_radians() / 2.0).sin() * f).powi(2);
        assert!(
            (l - want).abs() < 1e-12 * (1.0 + want),
            "{name}: {l} vs {want}"
        );
        // The pixel row follows the inset's calibration, and the point sits well off its axis.
        let row = yr[0] + (l - yd[0]) / (yd[1] - yd[0]) * (yr[1] - yr[0]);
        assert!((row - cy).abs() < 0.02, "{name}: {row} vs {cy}");
        let frac = (l - yd[0]) / (yd[1] - yd[0]);
        assert!(
            frac > 0.2,
            "{name}: the design point at {frac} of the inset height"
        );
    }
}

/// Issue 14: a micrometre design reads in µm, volumes in the unit their size calls for,
/// tiny numbers in engineering notation; no figure outside the resolved design's JSON is a
/// run of zeros or a 17-digit float.
#[test]
fn micrometre_design_reads_in_engineering_units() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/lithography-7p5um.json"),
    )
    .unwrap()
    .replace("0.4 mm", "0.1 mm");
    let file = dir.path().join("small-7p5um.json");
    std::fs::write(&file, text).unwrap();
    let design = design::load(&file).unwrap();
    let opts = soller::build::BuildOptions {
        out_dir: dir.path().join("out"),
        formats: vec![soller::build::Format::Stl],
        progress: false,
        limit_bytes: None,
    };
    let summary = soller::build::build(&design, &opts, None).unwrap().summary;
    let (rdir, _) = write(&design, Some(&summary));
    let md = std::fs::read_to_string(rdir.path().join("report.md")).unwrap();
    let prose = md.split("```json").next().unwrap();
    assert!(prose.contains("pitch 2 µm, hole 1 µm"), "{prose}");
    assert!(prose.contains("20 µm border"), "{prose}");
    // (100 − 2·20 µm)² less the holes, times 7.5 µm: of order 10⁴ µm³, so in µm³.
    assert!(
        Regex::new(r"\| volume, analytic \| [0-9.]+ µm³ \|")
            .unwrap()
            .is_match(prose),
        "{prose}"
    );
    assert!(!prose.contains("0.0000"), "a run of zeros:\n{prose}");
    // At most 6 significant digits in any decimal (integers such as byte counts are exact).
    let decimal = Regex::new(r"[0-9]+\.[0-9]+").unwrap();
    for m in decimal.find_iter(prose) {
        let significant = m.as_str().replace('.', "");
        let significant = significant.trim_start_matches('0');
        assert!(
            significant.len() <= 6,
            "an unrounded float {:?}",
            m.as_str()
        );
    }
    assert!(
        Regex::new(r"\| bounding box \| \(-50, -50, 0\) µm to \(50, 50, 7\.5\) µm \|")
            .unwrap()
            .is_match(prose),
        "{prose}"
    );
}

/// A design outside the geometric regime never reads as if geometric optics held: the
/// assumptions say the PSFs use the wave model, and no "diffraction enters only through
/// the cut-off check"; the prototype keeps the geometric statement (issue 15).
#[test]
fn assumptions_follow_the_regime() {
    let (dir, _) = write(&example("lithography-7p5um.json"), None);
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    let assumptions = md.split("## Assumptions").nth(1).unwrap();
    assert!(!assumptions.contains("diffraction enters only through the waveguide cut-off check"));
    assert!(
        assumptions.contains("scalar wave model's angular response"),
        "{assumptions}"
    );
    let (dir, _) = write(&example("prototype.json"), None);
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("diffraction enters only through the waveguide cut-off check"));
}
