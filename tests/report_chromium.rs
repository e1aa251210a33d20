//! Renders `report.html` in headless Chromium (Debian's `chromium`, installed by
//! `scripts/setup-chromium.sh`; path from `SOLLER_CHROMIUM`, default `/usr/bin/chromium`):
//! no console messages at all (the report has no scripts, so any message is a fault), and
//! every figure, rendered alone, covers a non-blank area. Fails, never skips, when Chromium
//! cannot run.
//!
//! Per-figure check: a copy of the report gets one extra style rule that hides everything
//! except figure `#ID` and pins it to the top-left corner; the screenshot is decoded with
//! the `png` crate and its non-white pixels counted. Negative controls prove both detectors
//! work: a page with a script error must produce a console line, and a copy hiding a
//! figure id that does not exist must come out blank.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use soller::design;

static CHROMIUM_LOCK: Mutex<()> = Mutex::new(());

fn chromium() -> PathBuf {
    let p = PathBuf::from(
        std::env::var("SOLLER_CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into()),
    );
    assert!(
        p.is_file(),
        "Chromium not found at {} (set SOLLER_CHROMIUM, or run scripts/setup-chromium.sh): the report render test cannot run",
        p.display()
    );
    p
}

/// Screenshots `page` at `w` × `h`; returns (stderr, RGBA pixels, width, height).
fn shoot(page: &Path, w: u32, h: u32) -> (String, Vec<u8>, u32, u32) {
    let profile = tempfile::tempdir().unwrap();
    let shot = profile.path().join("shot.png");
    let out = Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!(
            "--user-data-dir={}",
            profile.path().join("profile").display()
        ))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("--window-size={w},{h}"))
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", chromium().display()));
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "chromium failed: {stderr}");
    let mut dec = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&shot).unwrap_or_else(|e| panic!("no screenshot ({e}): {stderr}")),
    ));
    dec.set_transformations(
        png::Transformations::normalize_to_color8() | png::Transformations::ALPHA,
    );
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgba);
    buf.truncate(info.buffer_size());
    (stderr, buf, info.width, info.height)
}

fn console_lines(stderr: &str) -> Vec<&str> {
    stderr
        .lines()
        .filter(|l| {
            l.contains(":CONSOLE")
                || l.contains("Uncaught")
                || l.contains("Failed to load resource")
        })
        .collect()
}

/// (non-white pixels, dark pixels).
fn ink(rgba: &[u8]) -> (usize, usize) {
    let mut non_white = 0;
    let mut dark = 0;
    for p in rgba.chunks(4) {
        let m = p[0].min(p[1]).min(p[2]);
        if m < 235 {
            non_white += 1;
        }
        if m < 100 {
            dark += 1;
        }
    }
    (non_white, dark)
}

fn isolate(html: &str, id: &str) -> String {
    let style = format!(
        "<style>html, body {{ background: #ffffff !important; }} body * {{ visibility: hidden !important; }} #{id}, #{id} * {{ visibility: visible !important; }} #{id} {{ position: fixed !important; left: 0 !important; top: 0 !important; margin: 0 !important; }}</style></head>"
    );
    html.replacen("</head>", &style, 1)
}

#[test]
fn report_renders_in_chromium() {
    let _g = CHROMIUM_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    // Negative control: the console detector sees a script error.
    let bad = dir.path().join("bad.html");
    std::fs::write(
        &bad,
        "<html><body><script>throw new Error('kaput')</script></body></html>",
    )
    .unwrap();
    let (stderr, ..) = shoot(&bad, 400, 300);
    assert!(
        !console_lines(&stderr).is_empty(),
        "the console detector saw nothing in a failing page: {stderr}"
    );

    for example in ["prototype.json", "honeycomb-disc.json"] {
        let d = design::load(
            &Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("examples")
                .join(example),
        )
        .unwrap();
        let out = dir.path().join(&d.name);
        soller::report::write_report(&d, &out, None).unwrap();
        let page = out.join("report.html");
        let (stderr, rgba, w, h) = shoot(&page, 1200, 3000);
        let msgs = console_lines(&stderr);
        assert!(msgs.is_empty(), "{example}: console messages: {msgs:?}");
        assert_eq!((w, h), (1200, 3000));
        let (non_white, dark) = ink(&rgba);
        assert!(
            non_white > 50_000 && dark > 5_000,
            "{example}: page nearly blank ({non_white}, {dark})"
        );

        let html = std::fs::read_to_string(&page).unwrap();
        // Control: hiding everything but a missing id leaves a blank page.
        let ctl = out.join("isolated-none.html");
        std::fs::write(&ctl, isolate(&html, "no-such-figure")).unwrap();
        let (_, rgba, ..) = shoot(&ctl, 1200, 1000);
        let (nw, _) = ink(&rgba);
        assert!(
            nw < 50,
            "{example}: isolation control not blank: {nw} pixels"
        );

        for (id, min_dark) in [
            ("fig-section", 800),
            ("fig-light-gathering", 800),
            ("fig-alpha-curvature", 800),
            ("fig-blur", 800),
            // Four PSF images, mostly black, 180 × 180 px each.
            ("fig-psf", 4 * 180 * 180 / 3),
        ] {
            assert!(
                html.contains(&format!("<figure id=\"{id}\">")),
                "{example}: no figure {id}"
            );
            let p = out.join(format!("isolated-{id}.html"));
            std::fs::write(&p, isolate(&html, id)).unwrap();
            let (stderr, rgba, ..) = shoot(&p, 1200, 1000);
            assert!(
                console_lines(&stderr).is_empty(),
                "{example} {id}: {stderr}"
            );
            let (nw, dark) = ink(&rgba);
            assert!(
                nw > 5_000 && dark > min_dark,
                "{example}: figure {id} looks blank: {nw} non-white, {dark} dark pixels"
            );
        }
    }
}

/// The Camera section of a built lc design (a small film, 16 × 16 pixels, 400 training
/// images, so the build takes seconds): no console messages, and Fig. 6 and the SSIM plot,
/// each rendered alone, are not blank.
#[test]
fn camera_section_renders_in_chromium() {
    let _g = CHROMIUM_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let text = serde_json::json!({
        "name": "cam",
        "collimator": {"alpha": "15.19 deg", "height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
                       "outline": {"rectangle": {"width": "48 mm", "depth": "48 mm"}}, "border": "1 mm"},
        "lc": {"sensing_side": "48 mm", "apertures_per_edge": 6, "neck_width": "0.5 mm",
               "chamber_depth": "3.5 mm", "bridge_width": "0.4 mm",
               "fibres_per_aperture": 6, "fibre_diameter": "1.3 mm"}
    });
    let d = design::parse_str(&text.to_string()).unwrap();
    let out = dir.path().join("cam");
    let opts = soller::build::BuildOptions {
        out_dir: out.clone(),
        formats: vec![soller::build::Format::Stl],
        progress: false,
        limit_bytes: None,
    };
    let mut cam = soller::camera::CameraOptions::new(d.optics.distances.clone());
    cam.pixels = 16;
    cam.training = 400;
    let report = soller::report::ReportAttachment {
        templates: Default::default(),
    };
    soller::build::build_with_camera(&d, &opts, Some(&report), Some(&cam)).unwrap();
    let page = out.join("report.html");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains(r#"<section id="camera">"#));
    let (stderr, rgba, ..) = shoot(&page, 1200, 3000);
    let msgs = console_lines(&stderr);
    assert!(msgs.is_empty(), "console messages: {msgs:?}");
    let (non_white, dark) = ink(&rgba);
    assert!(non_white > 50_000 && dark > 5_000, "page nearly blank");
    // Fig. 6: 39 grey panels of 128 × 128 px; the SSIM plot: axes, ticks, two curves; the
    // exposure sweep: axes, ticks, a curve per distance and configuration.
    for (id, min_dark) in [
        ("fig-camera", 20_000),
        ("fig-camera-ssim", 800),
        ("fig-camera-sweep", 800),
    ] {
        let p = out.join(format!("isolated-{id}.html"));
        std::fs::write(&p, isolate(&html, id)).unwrap();
        let (stderr, rgba, ..) = shoot(&p, 1200, 1000);
        assert!(console_lines(&stderr).is_empty(), "{id}: {stderr}");
        let (nw, dark) = ink(&rgba);
        assert!(
            nw > 5_000 && dark > min_dark,
            "figure {id} looks blank: {nw} non-white, {dark} dark pixels"
        );
    }
}
