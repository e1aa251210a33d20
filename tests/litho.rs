//! Micro-fabrication outputs (issue 10): `--format gds` and `--format gwl`, read back by tools
//! that share nothing with soller's writers.
//!
//! * KLayout and gdstk (PyPI, through `tests/py/litho_check.py`) read every GDS: database unit,
//!   top cell, holes counted through the hierarchy = summary, rectangular arrays only, merged
//!   hole area = holes × hole area, `space_check(g)` / `width_check(a)` clean, every hole inside
//!   the outline less the border, walls + holes = outline without overlap.
//! * A GWL parser written in that script rebuilds every written line of the job (stage
//!   positions + block coordinates): wall cores covered within the hatch at mid-height, hole
//!   cores never written, every block inside its field, z from 0 to H, path length = summary.
//! * The 25 M-hole plate is written through the library and its bytes parsed here.
//!
//! The Python interpreter is `$SOLLER_PYTHON` (default `target/pyenv/bin/python`); a missing
//! interpreter or package fails the test, it never skips it.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use soller::geometry::lattice::CellLattice;
use soller::geometry::layout::Layout;
use soller::geometry::outline::OutlinePolygon;
use soller::io::gds::{GdsInput, GdsOptions, GdsPlan, real8_value};
use soller::model::Lattice;

fn python() -> PathBuf {
    match std::env::var_os("SOLLER_PYTHON") {
        Some(p) => PathBuf::from(p),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("target/pyenv/bin/python"),
    }
}

fn check(mode: &str, out: &Path, extra: &[&str]) -> Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/py/litho_check.py");
    let py = python();
    let o = Command::new(&py)
        .arg(&script)
        .arg(mode)
        .arg(out)
        .args(extra)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run {} (needs klayout, gdstk, numpy): {e}",
                py.display()
            )
        });
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success(),
        "litho_check.py {mode} {} failed:\n{stdout}\n{stderr}",
        out.display()
    );
    eprintln!("{mode} {}: {}", out.display(), stdout.trim());
    serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("bad JSON {stdout:?}: {e}"))
}

fn build(dir: &Path, name: &str, json: &str, formats: &str) -> (Option<i32>, String, PathBuf) {
    let d = dir.join(format!("{name}.json"));
    std::fs::write(&d, json).unwrap();
    let out = dir.join(name);
    let o = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(["build", d.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(["--format", formats, "--no-report", "--quiet"])
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        out,
    )
}

fn summary(out: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap()
}

fn design(name: &str, lattice: &str, outline: &str, extra: &str) -> String {
    format!(
        r#"{{"name": "{name}", "collimator": {{"height": "4 um", "pitch": "20 um", "wall": "4 um",
        "lattice": "{lattice}", "outline": {outline}, "border": "25 um"}},
        "mesh": {{"chord_tolerance": "0.5 um"}}{extra}}}"#
    )
}

const RECT: &str = r#"{"rectangle": {"width": "0.46 mm", "depth": "0.34 mm"}}"#;
const DISC: &str = r#"{"circle": {"diameter": "0.5 mm"}}"#;

#[test]
fn gds_is_read_by_klayout_and_gdstk() {
    let dir = tempfile::tempdir().unwrap();
    for (name, lattice, outline) in [
        ("sq-rect", "square", RECT),
        ("hex-rect", "hexagonal", RECT),
        ("sq-disc", "square", DISC),
        ("hex-disc", "hexagonal", DISC),
    ] {
        let (code, err, out) = build(dir.path(), name, &design(name, lattice, outline, ""), "gds");
        assert_eq!(code, Some(0), "{name}: {err}");
        let s = summary(&out);
        let r = check("gds", &out, &[]);
        let holes = s["holes"].as_u64().unwrap();
        assert!(holes > 100, "{name}: {holes}");
        assert_eq!(r["holes_klayout"].as_u64(), Some(holes));
        assert_eq!(r["holes_gdstk"].as_u64(), Some(holes));
        assert!(
            r["merged_hole_area_rel_error"].as_f64().unwrap() < 1e-4,
            "{r}"
        );
        assert!(r["walls_area_rel_error"].as_f64().unwrap() < 1e-6, "{r}");
        // Hierarchy: a rectangle is one (square) or a few (hexagonal: split to keep the 1 nm
        // accuracy of the 2·s row step) arrays of HOLE, WALL and frame cells; a disc about
        // one array per row, never one record per hole.
        let arrays = r["arrays"].as_u64().unwrap();
        assert!(
            arrays < holes / 3,
            "{name}: {arrays} arrays for {holes} holes"
        );
        let listed: Vec<&str> = s["files"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["path"].as_str().unwrap())
            .collect();
        assert!(listed.contains(&"collimator.gds"), "{listed:?}");
        assert_eq!(s["litho"]["gds"]["holes"].as_u64(), Some(holes));
    }
}

#[test]
fn gds_is_deterministic_and_dated_by_source_date_epoch() {
    let dir = tempfile::tempdir().unwrap();
    let j = design("det", "hexagonal", DISC, "");
    let (c1, e1, o1) = build(dir.path(), "a", &j, "gds");
    let (c2, e2, o2) = build(dir.path(), "b", &j, "gds");
    assert_eq!((c1, c2), (Some(0), Some(0)), "{e1}{e2}");
    let (a, b) = (
        std::fs::read(o1.join("collimator.gds")).unwrap(),
        std::fs::read(o2.join("collimator.gds")).unwrap(),
    );
    assert_eq!(a, b);
    // BGNLIB (record 0x0102) holds the modification date: 1970-01-01 without the variable.
    assert_eq!(&a[8..12], &[0x01, 0x02, 0x07, 0xB2]);
    let d = dir.path().join("a.json");
    let out = dir.path().join("dated");
    let o = Command::new(env!("CARGO_BIN_EXE_soller"))
        .env("SOURCE_DATE_EPOCH", "1700000000") // 2023-11-14 22:13:20 UTC
        .args(["build", d.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(["--format", "gds", "--no-report", "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let c = std::fs::read(out.join("collimator.gds")).unwrap();
    let year = u16::from_be_bytes([c[10], c[11]]);
    let month = u16::from_be_bytes([c[12], c[13]]);
    let hour = u16::from_be_bytes([c[16], c[17]]);
    assert_eq!((year, month, hour), (2023, 11, 22));
    assert_eq!(a.len(), c.len());
    // The two-photon job too: every file byte-identical.
    let j = design("detj", "hexagonal", DISC, "");
    let (c1, e1, o1) = build(dir.path(), "ja", &j, "gwl");
    let (c2, e2, o2) = build(dir.path(), "jb", &j, "gwl");
    assert_eq!((c1, c2), (Some(0), Some(0)), "{e1}{e2}");
    let mut names: Vec<_> = std::fs::read_dir(o1.join("gwl"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    assert!(names.len() > 2, "{names:?}");
    for n in names {
        let (x, y) = (
            std::fs::read(o1.join("gwl").join(&n)).unwrap(),
            std::fs::read(o2.join("gwl").join(&n)).unwrap(),
        );
        assert!(x == y, "{n:?} differs between two builds");
    }
}

/// Parses GDSII records: returns (record type, payload) pairs.
fn records(bytes: &[u8]) -> Vec<(u16, &[u8])> {
    let mut v = Vec::new();
    let mut k = 0;
    while k + 4 <= bytes.len() {
        let len = u16::from_be_bytes([bytes[k], bytes[k + 1]]) as usize;
        let kind = u16::from_be_bytes([bytes[k + 2], bytes[k + 3]]);
        assert!(len >= 4 && k + len <= bytes.len(), "bad record at {k}");
        v.push((kind, &bytes[k + 4..k + len]));
        k += len;
    }
    assert_eq!(k, bytes.len());
    v
}

/// The 10 mm × 10 mm plate at 2 µm pitch (about 25 M holes) is a few hundred kB at most;
/// its holes, counted from the AREF records parsed here, are the placement's.
#[test]
fn twenty_five_million_holes_fit_in_a_small_gds() {
    let dir = tempfile::tempdir().unwrap();
    for kind in [Lattice::Square, Lattice::Hexagonal] {
        let outline = OutlinePolygon::rectangle(10.0, 10.0, 0.002);
        let lat = CellLattice {
            kind,
            pitch: 0.002,
            hole: 0.0015,
            origin: [0.0, 0.0],
        };
        let layout = Layout::place(lat, &outline, 0.05);
        let input = GdsInput {
            name: "big",
            layout: &layout,
            outline: &outline,
            border: 0.05,
            height: 0.02,
            wall: 0.0005,
            alpha_deg: 8.53,
        };
        let mut bytes = Vec::new();
        let stats = GdsPlan::new(&input, &GdsOptions::default())
            .unwrap()
            .write(&mut bytes)
            .unwrap();
        assert!(layout.holes > 20_000_000, "{}", layout.holes);
        assert_eq!(stats.holes, layout.holes);
        assert_eq!(stats.bytes as usize, bytes.len());
        assert!(bytes.len() < 400_000, "{kind:?}: {} bytes", bytes.len());
        eprintln!(
            "{kind:?}: {} holes, {} bytes, {stats:?}",
            layout.holes,
            bytes.len()
        );
        // Independent count: the HOLE structure's references in the top cell.
        let recs = records(&bytes);
        let units = &recs.iter().find(|r| r.0 == 0x0305).unwrap().1;
        let uu = real8_value(units[..8].try_into().unwrap());
        let mu = real8_value(units[8..16].try_into().unwrap());
        assert!((uu - 1e-3).abs() < 1e-18 && (mu - 1e-9).abs() < 1e-24);
        let (mut n, mut in_ref, mut sname, mut colrow) = (0u64, false, Vec::new(), (1u64, 1u64));
        for (kind, data) in &recs {
            match kind {
                0x0B00 | 0x0A00 => {
                    in_ref = true;
                    colrow = (1, 1);
                }
                0x1206 if in_ref => sname = data.to_vec(),
                0x1302 if in_ref => {
                    colrow = (
                        u16::from_be_bytes([data[0], data[1]]) as u64,
                        u16::from_be_bytes([data[2], data[3]]) as u64,
                    )
                }
                0x1100 if in_ref => {
                    if sname.starts_with(b"HOLE") {
                        assert!(colrow.0 <= 32767 && colrow.1 <= 32767);
                        n += colrow.0 * colrow.1;
                    }
                    in_ref = false;
                }
                _ => {}
            }
        }
        assert_eq!(n, layout.holes, "{kind:?}");
        // KLayout reads it too (hierarchically; the flat checks are for small plates).
        if kind == Lattice::Square {
            let out = dir.path().join("big");
            std::fs::create_dir_all(&out).unwrap();
            std::fs::write(out.join("collimator.gds"), &bytes).unwrap();
            let summary = serde_json::json!({
                "name": "big", "holes": layout.holes, "hole_area_mm2": lat.hole_area(),
                "litho": {"layers": soller::io::gds::LayerMap::default(), "border_mm": 0.05,
                          "pitch_mm": 0.002, "wall_mm": 0.0005, "lattice": "square",
                          "outline_sagitta_mm": 0.0},
            });
            std::fs::write(out.join("summary.json"), summary.to_string()).unwrap();
            let r = check("gds", &out, &["--flat-limit", "100000"]);
            assert_eq!(r["holes_klayout"].as_u64(), Some(layout.holes));
        }
    }
}

#[test]
fn gwl_job_is_rebuilt_by_an_independent_parser() {
    let dir = tempfile::tempdir().unwrap();
    // 0.9 mm square plate: 280 µm blocks, the central ones interior.
    let big = r#"{"rectangle": {"width": "0.9 mm", "depth": "0.9 mm"}}"#;
    let tp = r#", "process": {"preset": "two-photon", "two_photon": {"slice": "0.5 um", "hatch": "0.25 um"}}"#;
    for (name, lattice, outline) in [("sq-job", "square", big), ("hex-job", "hexagonal", DISC)] {
        let (code, err, out) = build(
            dir.path(),
            name,
            &design(name, lattice, outline, tp),
            "gds,gwl",
        );
        assert_eq!(code, Some(0), "{name}: {err}");
        let s = summary(&out);
        let r = check("gwl", &out, &[]);
        let t = &s["two_photon"];
        assert_eq!(r["blocks"].as_u64(), t["blocks"].as_u64());
        assert!(r["worst_wall_core_distance_um"].as_f64().unwrap() <= 0.25);
        assert_eq!(r["z_max"].as_f64(), Some(4.0));
        assert!(r["max_block_half_extent_um"].as_f64().unwrap() <= 150.0);
        if name == "sq-job" {
            // 0.9 mm / 280 µm: 4 × 4 blocks; the interior one and the repeated side blocks
            // share files.
            assert_eq!(t["blocks"].as_u64(), Some(16), "{t}");
            assert!(t["interior_blocks"].as_u64().unwrap() >= 1, "{t}");
            let files = t["block_files"].as_u64().unwrap();
            assert!(files < 16, "{t}");
            assert_eq!(r["files"].as_u64(), Some(files));
        }
        // Write time = path / speed + blocks × stage move.
        let want = t["path_length_um"].as_f64().unwrap() / t["scan_speed_um_s"].as_f64().unwrap()
            + t["blocks"].as_f64().unwrap() * t["stage_move_s"].as_f64().unwrap();
        assert!((t["write_time_s"].as_f64().unwrap() - want).abs() < 1e-6 * want);
    }
}

#[test]
fn bad_input_exits_2_naming_the_field_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let rect = RECT;
    let cases: Vec<(&str, String, &str, &str)> = vec![
        (
            "mask-wall",
            design("mask-wall", "square", rect, r#", "process": {"preset": "uv-mask"}"#)
                .replace(r#""wall": "4 um""#, r#""wall": "1.5 um""#),
            "gds",
            "collimator.wall",
        ),
        (
            "tp-hole",
            design(
                "tp-hole",
                "square",
                rect,
                r#", "process": {"preset": "two-photon", "min_hole": "17 um"}"#,
            ),
            "gwl",
            "collimator.pitch",
        ),
        (
            "block-pitch",
            r#"{"name": "block-pitch", "collimator": {"height": "40 um", "pitch": "0.4 mm", "wall": "40 um",
               "outline": {"rectangle": {"width": "4 mm", "depth": "4 mm"}}, "border": "0.2 mm"}}"#
                .into(),
            "gwl",
            "process.two_photon.field",
        ),
        (
            "overlap",
            r#"{"name": "overlap", "collimator": {"height": "40 um", "pitch": "100 um", "wall": "10 um",
               "outline": {"rectangle": {"width": "2 mm", "depth": "2 mm"}}, "border": "0.2 mm"},
               "process": {"preset": "two-photon", "two_photon": {"overlap": "150 um"}}}"#
                .into(),
            "gwl",
            "process.two_photon.overlap",
        ),
        (
            "field",
            design(
                "field",
                "square",
                rect,
                r#", "process": {"preset": "two-photon", "two_photon": {"field": "500 um"}}"#,
            ),
            "gwl",
            "process.two_photon.field",
        ),
        (
            "huge",
            r#"{"name": "huge", "collimator": {"height": "20 mm", "pitch": "40 mm", "wall": "10 mm",
               "outline": {"rectangle": {"width": "4.4 m", "depth": "0.2 m"}}, "border": "20 mm"}}"#
                .into(),
            "gds",
            "collimator.outline",
        ),
    ];
    for (name, json, formats, field) in cases {
        let (code, err, out) = build(dir.path(), name, &json, formats);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(field),
            "{name}: {err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "{name}: {err}");
        assert!(!out.exists(), "{name}: {} was created", out.display());
    }
}

#[test]
fn fabrication_checks_name_the_binding_mask_limit_and_the_write_time() {
    use soller::design;
    use soller::fab::Preset;
    let proto =
        design::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/prototype.json"))
            .unwrap();
    let r = proto.fab_report();
    let tp = r.get(Preset::TwoPhoton).unwrap();
    assert!(!tp.pass, "{}", tp.summary);
    assert_eq!(tp.binding, "write_time", "{}", tp.summary);
    let t = tp.checks.iter().find(|c| c.id == "write_time").unwrap();
    // 60 × 60 mm × 6 mm, about 3/4 solid: ≥ 1e4 mm³ hatched at 0.2 × 0.3 µm² is > 1e11 mm of
    // path, more than 1e7 h at 10 mm/s.
    assert!(t.value > 1e6, "{t:?}");
    let litho = design::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/lithography-7p5um.json"),
    )
    .unwrap();
    let r = litho.fab_report();
    let x = r.get(Preset::DeepXray).unwrap();
    assert!(x.pass, "{}", x.summary);
    for id in ["mask_feature", "mask_space", "mask_field", "mask_aspect"] {
        assert!(x.checks.iter().any(|c| c.id == id), "{id}");
    }
    // UV mask: 1 µm walls and holes are below SU-8 contact lithography's 2 µm.
    let uv = r.get(Preset::UvMask).unwrap();
    assert!(!uv.pass);
    assert!(uv.summary.contains("collimator."), "{}", uv.summary);
    // The small plate's write time passes (0.4 mm × 0.4 mm × 7.5 µm: well under an hour).
    let tp = r.get(Preset::TwoPhoton).unwrap();
    assert!(tp.pass, "{}", tp.summary);
    let t = tp.checks.iter().find(|c| c.id == "write_time").unwrap();
    assert!(t.value < 1.0, "{t:?}");
}

/// Issue 19: a 100 mm wafer at 4 µm pitch (4.7·10⁸ holes) is a GDSII build (placement is
/// row-wise, the mask one array per row; measured by hand: 0.36 s in release, no timing
/// asserted here). Its dry run plans the file's exact size (it planned 1 MB for any GDSII
/// file), and KLayout and gdstk count summary.json's holes through the arrays.
#[test]
fn a_100_mm_wafer_at_4_um_pitch_is_written_and_its_holes_counted_by_klayout() {
    let dir = tempfile::tempdir().unwrap();
    let json = r#"{"name": "wafer", "collimator": {"height": "5 um", "pitch": "4 um",
        "wall": "1 um", "lattice": "square", "outline": {"circle": {"diameter": "100 mm"}},
        "border": "1 mm"}, "mesh": {"chord_tolerance": "1 um"}}"#;
    let (code, err, out) = build(dir.path(), "wafer", json, "gds");
    assert_eq!(code, Some(0), "{err}");
    let s = summary(&out);
    let holes = s["holes"].as_u64().unwrap();
    assert!(holes > 450_000_000, "{holes}");
    let o = Command::new(env!("CARGO_BIN_EXE_soller"))
        .arg("build")
        .arg(dir.path().join("wafer.json"))
        .arg("--out")
        .arg(&out)
        .args(["--format", "gds", "--no-report", "--dry-run", "--json"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let plan: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(plan["holes"].as_u64(), Some(holes));
    let gds = std::fs::metadata(out.join("collimator.gds")).unwrap().len();
    let planned = plan["files"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["path"] == "collimator.gds")
        .unwrap();
    assert_eq!(planned["bytes"].as_u64(), Some(gds), "{planned}");
    let written: u64 = ["collimator.gds", "design.json", "summary.json"]
        .iter()
        .map(|f| std::fs::metadata(out.join(f)).unwrap().len())
        .sum();
    let ratio = plan["total_bytes"].as_f64().unwrap() / written as f64;
    assert!((0.9..=1.1).contains(&ratio), "total {ratio}");
    let r = check("gds", &out, &["--flat-limit", "100000"]);
    assert_eq!(r["holes_klayout"].as_u64(), Some(holes));
    assert_eq!(r["holes_gdstk"].as_u64(), Some(holes));
}
