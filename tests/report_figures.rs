//! Issue 19, the report's figures: every label inside its figure, figure numbers in document
//! order, the hexagonal wave rows named by direction, and the LC cut drawn at page scale.
//! Each property is read back from the written files (SVG, Markdown, HTML).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use regex::Regex;
use soller::design;
use soller::report;

/// The report of an example design (`soller report`: no build), written once per test run.
fn report_of(name: &str) -> PathBuf {
    static DIRS: OnceLock<Mutex<HashMap<String, PathBuf>>> = OnceLock::new();
    let mut dirs = DIRS
        .get_or_init(|| Mutex::new(HashMap::new()))
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    dirs.entry(name.to_string())
        .or_insert_with(|| {
            let root = Path::new(env!("CARGO_MANIFEST_DIR"));
            let d = design::load(&root.join("examples").join(name)).unwrap();
            let dir = tempfile::tempdir().unwrap().keep();
            report::write_report(&d, &dir, None).unwrap();
            dir
        })
        .clone()
}

fn read(dir: &Path, rel: &str) -> String {
    std::fs::read_to_string(dir.join(rel)).unwrap()
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let re = Regex::new(&format!(r#"\s{}="([^"]*)""#, regex::escape(name))).unwrap();
    re.captures(tag).map(|c| c[1].to_string())
}

/// Characters a text occupies: entities count as one.
fn chars(text: &str) -> usize {
    Regex::new(r"&[a-zA-Z#0-9]+;")
        .unwrap()
        .replace_all(text, "x")
        .chars()
        .count()
}

/// The box of every `<text>` of an SVG whose position is its own (no translated group):
/// (text, [left, top, right, bottom]) in user units. The width is a conservative estimate,
/// 0.62 em per character (Helvetica averages about 0.55); the height 0.8 em above the
/// baseline and 0.25 em below. `rotate(-90 cx cy)` and `translate(x y) rotate(-90)` turn
/// the box upright.
fn text_boxes(svg: &str) -> Vec<(String, [f64; 4])> {
    let root = Regex::new(r"<svg[^>]*>")
        .unwrap()
        .find(svg)
        .unwrap()
        .as_str();
    let base: f64 = attr(root, "font-size").map_or(16.0, |v| v.parse().unwrap());
    let text = Regex::new(r"<text([^>]*)>([^<]*)</text>").unwrap();
    let rot = Regex::new(r"^rotate\(-90 [-0-9.]+ [-0-9.]+\)$").unwrap();
    let tr_rot = Regex::new(r"^translate\(([-0-9.]+) ([-0-9.]+)\) rotate\(-90\)$").unwrap();
    text.captures_iter(svg)
        .map(|c| {
            let tag = &c[1];
            let get = |n: &str| attr(tag, n).map_or(0.0, |v| v.parse::<f64>().unwrap());
            let (mut x, mut y) = (get("x"), get("y"));
            let fs = attr(tag, "font-size").map_or(base, |v| v.parse().unwrap());
            let w = 0.62 * fs * chars(&c[2]) as f64;
            let lead = match attr(tag, "text-anchor").as_deref() {
                Some("middle") => w / 2.0,
                Some("end") => w,
                _ => 0.0,
            };
            let upright = match attr(tag, "transform") {
                None => false,
                Some(t) if rot.is_match(&t) => true,
                Some(t) => {
                    let m = tr_rot
                        .captures(&t)
                        .unwrap_or_else(|| panic!("transform {t}"));
                    x += m[1].parse::<f64>().unwrap();
                    y += m[2].parse::<f64>().unwrap();
                    true
                }
            };
            let b = if upright {
                // Rotated by −90° about (x, y): the text runs upwards from y + lead.
                [x - 0.8 * fs, y + lead - w, x + 0.25 * fs, y + lead]
            } else {
                [x - lead, y - 0.8 * fs, x - lead + w, y + 0.25 * fs]
            };
            (c[2].to_string(), b)
        })
        .collect()
}

fn view_box(svg: &str) -> [f64; 4] {
    let root = Regex::new(r"<svg[^>]*>")
        .unwrap()
        .find(svg)
        .unwrap()
        .as_str();
    let v: Vec<f64> = attr(root, "viewBox")
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    [v[0], v[1], v[0] + v[2], v[1] + v[3]]
}

/// Issue 19: no label of any figure is clipped: each text box (a conservative width
/// estimate) lies inside the figure's viewBox. The PSF profiles' axis label ran 120 px past
/// the right edge in every report; the hexagon's "across corners" label and the unresolved
/// single-emitter note did too. The 3D preview is left out: its texts sit in translated
/// groups, which this reader does not follow.
#[test]
fn every_figure_label_lies_inside_its_viewbox() {
    let mut checked = 0;
    for name in ["prototype.json", "honeycomb-disc.json", "lc-camera.json"] {
        let dir = report_of(name);
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("figures"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| !p.ends_with("fig-preview.svg"))
            .collect();
        files.sort();
        assert!(files.iter().any(|p| p.ends_with("fig-psf.svg")), "{name}");
        for f in files {
            let svg = std::fs::read_to_string(&f).unwrap();
            let vb = view_box(&svg);
            let boxes = text_boxes(&svg);
            assert!(!boxes.is_empty(), "{}", f.display());
            for (t, b) in boxes {
                assert!(
                    b[0] >= vb[0] && b[1] >= vb[1] && b[2] <= vb[2] && b[3] <= vb[3],
                    "{name} {}: {t:?} at {b:?} leaves the viewBox {vb:?}",
                    f.file_name().unwrap().to_string_lossy()
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 100, "{checked} labels");
}

/// The PSF profile's axis label in particular: the prototype's longest, ±b/2 = ±17.3333 mm.
#[test]
fn psf_profile_axis_label_fits() {
    let svg = read(&report_of("prototype.json"), "figures/fig-psf.svg");
    let vb = view_box(&svg);
    let labels: Vec<_> = text_boxes(&svg)
        .into_iter()
        .filter(|(t, _)| t.contains("profiles along x") || t.contains("±b/2"))
        .collect();
    // Two distances, each with the label.
    assert!(labels.iter().filter(|(t, _)| t.contains("±b/2")).count() == 2);
    assert!(labels.iter().any(|(t, _)| t.contains("17.3333 mm")));
    for (t, b) in labels {
        assert!(b[0] >= vb[0] && b[2] <= vb[2], "{t:?} at {b:?} vs {vb:?}");
    }
}

/// The figure numbers of one rendered page, in document order, one per figure.
fn numbers(text: &str, caption: &str) -> Vec<usize> {
    Regex::new(caption)
        .unwrap()
        .captures_iter(text)
        .map(|c| c[1].parse().unwrap())
        .collect()
}

/// Issue 19: figure numbers follow document order in both pages (report.html drew Figure 6,
/// the 3D preview, before Figure 5, the PSFs, which it kept for section 6), and number every
/// figure file once, 1, 2, … n.
#[test]
fn figure_numbers_follow_document_order() {
    for name in ["prototype.json", "lc-camera.json"] {
        let dir = report_of(name);
        let n = std::fs::read_dir(dir.join("figures")).unwrap().count();
        let want: Vec<usize> = (1..=n).collect();
        let html = read(&dir, "report.html");
        assert_eq!(
            numbers(&html, r"<figcaption><b>Figure (\d+)\."),
            want,
            "{name}: report.html"
        );
        let md = read(&dir, "report.md");
        assert_eq!(
            numbers(&md, r"(?m)^\*Figure (\d+)\."),
            want,
            "{name}: report.md"
        );
        // Every figure file is shown, each where its number says.
        for f in std::fs::read_dir(dir.join("figures")).unwrap() {
            let file = f.unwrap().file_name().to_string_lossy().to_string();
            let id = file.trim_end_matches(".svg");
            assert!(html.contains(&format!("<figure id=\"{id}\">")), "{id}");
            assert!(md.contains(&format!("](figures/{file})")), "{file}");
        }
    }
}

/// Issue 19: hexagonal holes have a wave row per wavelength and direction; the wave bullet
/// names the direction of each, so no wavelength reads as listed twice.
#[test]
fn hexagonal_wave_bullet_names_each_direction_once() {
    let md = read(&report_of("honeycomb-disc.json"), "report.md");
    let bullet = md
        .lines()
        .find(|l| l.starts_with("- the scalar wave model agrees"))
        .unwrap();
    for nm in ["450", "550", "650"] {
        assert_eq!(
            bullet.matches(&format!("λ = {nm} nm")).count(),
            2,
            "{bullet}"
        );
        for dir in ["across flats", "across corners"] {
            assert_eq!(
                bullet.matches(&format!("λ = {nm} nm ({dir}):")).count(),
                1,
                "{bullet}"
            );
        }
    }
    // Square holes: one row per wavelength, no direction.
    let md = read(&report_of("prototype.json"), "report.md");
    let bullet = md
        .lines()
        .find(|l| l.starts_with("- the scalar wave model agrees"))
        .unwrap();
    assert!(!bullet.contains("across"), "{bullet}");
    assert_eq!(bullet.matches("λ = ").count(), 3, "{bullet}");
}

/// Issue 19: the LC cut in the report is a numbered figure at page scale (pixels, not a
/// 22 cm square of 0.05 mm hairlines): cropped to the film, mm axes on both panels, every
/// slit drawn, a caption with the film's dimensions, and one corner enlarged.
#[test]
fn lc_cut_figure_has_a_scale_and_a_caption() {
    let dir = report_of("lc-camera.json");
    let svg = read(&dir, "figures/fig-lc-cut.svg");
    let root = Regex::new(r"<svg[^>]*>")
        .unwrap()
        .find(&svg)
        .unwrap()
        .as_str();
    let width: f64 = attr(root, "width").unwrap().parse().unwrap();
    assert!(width <= 800.0, "page scale in px: {root}");
    let film: f64 = attr(root, "data-film-side-mm").unwrap().parse().unwrap();
    // lc-camera: A = 216 mm, h = 3 mm: the film is 222 mm square.
    assert!((film - 222.0).abs() < 1e-9, "{film}");
    let panel = Regex::new(r#"<g class="lc-panel" id="([^"]+)"[^>]*>"#).unwrap();
    let panels: Vec<(String, String)> = panel
        .captures_iter(&svg)
        .map(|c| (c[1].to_string(), c[0].to_string()))
        .collect();
    assert_eq!(panels.len(), 2, "{panels:?}");
    let dom = |tag: &str, n: &str| -> [f64; 2] {
        let v: Vec<f64> = attr(tag, n)
            .unwrap()
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        [v[0], v[1]]
    };
    // The whole film: cropped to the outline (the film fills at least 90 % of the window).
    let whole = &panels[0].1;
    let x = dom(whole, "data-x-domain");
    assert!(x[0] <= -film / 2.0 && x[1] >= film / 2.0, "{x:?}");
    assert!(film / (x[1] - x[0]) >= 0.9, "{x:?}");
    // The corner: a few apertures across (the pitch is 6.75 mm), at least 5× enlarged.
    let corner = &panels[1].1;
    let cx = dom(corner, "data-x-domain");
    assert!(
        cx[0] <= -film / 2.0 && cx[1] - cx[0] <= (x[1] - x[0]) / 5.0,
        "{cx:?}"
    );
    // Axes in mm on both panels: tick labels are the domain's round numbers.
    let body = |id: &str| {
        let start = svg.find(&format!("id=\"{id}\"")).unwrap();
        let end = svg[start + 1..]
            .find("<g class=\"lc-panel\"")
            .map_or(svg.len(), |e| start + 1 + e);
        svg[start..end].to_string()
    };
    let tick = Regex::new(r#"<text class="tick-label"[^>]*>([^<]*)</text>"#).unwrap();
    for (id, tag) in &panels {
        let b = body(id);
        let ticks: Vec<f64> = tick
            .captures_iter(&b)
            .map(|c| c[1].parse().unwrap())
            .collect();
        assert!(ticks.len() >= 6, "{id}: {ticks:?}");
        let [lo, hi] = dom(tag, "data-x-domain");
        assert!(ticks.iter().all(|t| *t >= lo - 1e-9 && *t <= hi + 1e-9 || {
            let [ylo, yhi] = dom(tag, "data-y-domain");
            *t >= ylo - 1e-9 && *t <= yhi + 1e-9
        }));
        assert!(
            b.contains(">x (mm)</text>") && b.contains(">y (mm)</text>"),
            "{id}"
        );
    }
    // Every slit of the film on the whole panel: 4 × 32 apertures, 128 closed slits.
    assert_eq!(
        body("lc-whole").matches("<path class=\"slit\"").count(),
        128
    );
    assert_eq!(attr(root, "data-slits").as_deref(), Some("128"));
    // Numbered and captioned in the LC section of both pages.
    let html = read(&dir, "report.html");
    let lc = &html[html.find("<section id=\"lc\">").unwrap()..];
    let cap = Regex::new(r#"(?s)<figure id="fig-lc-cut">.*?<figcaption><b>Figure (\d+)\. LC film cut layout\.</b>(.*?)</figcaption>"#)
        .unwrap()
        .captures(lc)
        .expect("the LC cut figure with its caption in the LC section");
    for needle in [
        "222 mm × 222 mm",
        "216 mm × 216 mm",
        "128 apertures",
        "6.75 mm",
    ] {
        assert!(
            cap[2].contains(needle),
            "caption lacks {needle}: {}",
            &cap[2]
        );
    }
    let md = read(&dir, "report.md");
    let lc_md = &md[md.find("## Luminescent concentrator").unwrap()..];
    assert!(lc_md.contains(&format!(
        "![Figure {}. LC film cut layout](figures/fig-lc-cut.svg)",
        &cap[1]
    )));
}
