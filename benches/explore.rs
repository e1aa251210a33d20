//! `soller explore` speed: 10⁴ grid points (100 pitches × 100 heights of the paper's
//! prototype, every fabrication preset), and 10⁴ points over a log pitch range from 10 µm to
//! 1 mm (100 distinct layouts of up to 6000 rows each). The goal is < 1 s per grid. A user
//! would otherwise call `soller optics --json` once per point (one process each, ~ms).
//!
//! Also times the report's 3D preview (`soller::report::preview::preview_svg`, the mesh
//! rasterised twice: whole plate and close-up) for the examples, against the report's
//! < 2 s budget.
//!
//! Run: `cargo bench --bench explore`.

use std::path::Path;
use std::time::Instant;

use soller::explore::{self, Spec};

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --all-targets` runs a 10 × 10 smoke run.
    let benching = std::env::args().any(|a| a == "--bench");
    let d = soller::design::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/prototype.json"),
    )
    .expect("prototype design");
    for (label, vary) in [
        (
            "pitch 1–3 mm × height 2–8 mm",
            ["pitch=1 mm:3 mm:100", "height=2 mm:8 mm:100"],
        ),
        (
            "pitch 10 µm–1 mm (log) × height 2–8 mm",
            ["pitch=10 um:1 mm:100:log", "height=2 mm:8 mm:100"],
        ),
    ] {
        let mut c = d.collimator.clone();
        if label.contains("log") {
            c.wall = 0.005;
        }
        let spec = Spec {
            collimator: c,
            optics: d.optics.clone(),
            process: None,
            two_photon: d.two_photon.unwrap_or_default(),
            chord_tolerance: d.mesh.chord_tolerance,
            solved: None,
            vary: vary
                .iter()
                .map(|s| {
                    let s = if benching {
                        s.to_string()
                    } else {
                        s.replace(":100", ":10")
                    };
                    explore::parse_range(&s).expect("range")
                })
                .collect(),
        };
        let mut best = f64::INFINITY;
        let mut rows = 0;
        for _ in 0..if benching { 5 } else { 1 } {
            let t = Instant::now();
            let e = explore::explore(&spec).expect("explore");
            let mut csv = Vec::new();
            explore::write_csv(&e, &mut csv).expect("csv");
            let json = serde_json::to_vec(&e).expect("json");
            best = best.min(t.elapsed().as_secs_f64());
            rows = e.rows.len() + e.skipped.len();
            std::hint::black_box((csv, json));
        }
        println!(
            "explore {label}: {rows} points in {:.3} s (best of 5, rows + CSV + JSON; goal < 1 s)",
            best
        );
    }
    for name in [
        "prototype.json",
        "honeycomb-disc.json",
        "lithography-7p5um.json",
        "lc-camera.json",
    ] {
        let d = soller::design::load(
            &Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("examples")
                .join(name),
        )
        .expect("example");
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            let svg =
                soller::report::preview::preview_svg(&d.collimator, &d.mesh).expect("preview");
            best = best.min(t.elapsed().as_secs_f64());
            std::hint::black_box(svg);
        }
        println!("report 3D preview {name}: {best:.3} s (best of 3; part of the report's < 2 s)");
    }
}
