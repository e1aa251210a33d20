//! End-to-end timings of `soller build` through the library (a plain harness:
//! `cargo bench --bench end_to_end`). Each case is the best of three runs; the targets from
//! the issues are printed beside the figures, so a regression is visible at a glance. Under
//! `cargo test --all-targets` (no `--bench` argument) every case runs once, as a smoke test.
//!
//! * the paper's prototype (`examples/prototype.json`): meshes, summary and the full report
//!   (target: under 2 s);
//! * a bent 100 × 100-hole plate (r = 200 mm): STL + GLB + 3MF (target: under 1 s);
//! * a flat 200 × 200-hole plate: STL + GLB, no report.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use soller::build::{BuildOptions, Format, build};

fn best(runs: usize, mut f: impl FnMut()) -> Duration {
    (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed()
        })
        .min()
        .unwrap_or_default()
}

fn plate(name: &str, n: usize, bend: Option<&str>) -> String {
    let side = n as f64 * 1.6 + 2.0;
    let bend = bend.map_or(String::new(), |r| format!(r#", "bend_radius": "{r}""#));
    format!(
        r#"{{"name": "{name}", "collimator": {{"height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
        "outline": {{"rectangle": {{"width": "{side} mm", "depth": "{side} mm"}}}}, "border": "1 mm"{bend}}}}}"#
    )
}

fn case(
    label: &str,
    target: &str,
    runs: usize,
    json: &str,
    out: &Path,
    formats: Vec<Format>,
    report: bool,
) {
    let design = soller::design::parse_str(json).expect("design");
    let opts = BuildOptions {
        out_dir: out.to_path_buf(),
        formats,
        progress: false,
        limit_bytes: None,
    };
    let attachment = soller::report::ReportAttachment {
        templates: soller::report::Templates::default(),
    };
    let report = report.then_some(&attachment as &dyn soller::build::Attachment);
    let mut triangles = 0;
    let d = best(runs, || {
        let o = build(&design, &opts, report).expect("build");
        triangles = o.report.as_ref().map_or(0, |r| r.triangles);
    });
    println!(
        "{label:<44} {:8.3} s  {:>9} triangles  (target: {target})",
        d.as_secs_f64(),
        triangles
    );
}

fn main() {
    let benching = std::env::args().any(|a| a == "--bench");
    let runs = if benching { 3 } else { 1 };
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let out = root.join("target/bench-end-to-end");
    let proto = std::fs::read_to_string(root.join("examples/prototype.json")).expect("example");
    case(
        "prototype: STL + GLB + summary + report",
        "< 2 s",
        runs,
        &proto,
        &out.join("prototype"),
        vec![Format::Stl, Format::Glb],
        true,
    );
    let n = if benching { 100 } else { 10 };
    case(
        &format!("bent {n} x {n} (r = 200 mm): STL + GLB + 3MF"),
        "< 1 s",
        runs,
        &plate("bent", n, Some("200 mm")),
        &out.join("bent"),
        vec![Format::Stl, Format::Glb, Format::ThreeMf],
        false,
    );
    let n = if benching { 200 } else { 10 };
    case(
        &format!("flat {n} x {n}: STL + GLB"),
        "100x faster than manifold3d: benches/compare.sh",
        runs,
        &plate("flat", n, None),
        &out.join("flat"),
        vec![Format::Stl, Format::Glb],
        false,
    );
}
