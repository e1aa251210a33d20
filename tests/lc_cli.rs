//! `soller lc` through the binary: a file with only `name` + `lc`, a full design, refusals with
//! exit code 2 naming the field, determinism, and the SVG/DXF counts parsed back.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::{Value, json};

fn soller(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(args)
        .output()
        .expect("run soller")
}

fn write(dir: &Path, name: &str, v: &Value) -> String {
    let p = dir.join(name);
    std::fs::write(&p, v.to_string()).unwrap();
    p.display().to_string()
}

fn lc_only(lc: Value) -> Value {
    json!({"name": "film", "lc": lc})
}

/// A small film (8 apertures per edge, 3 fibres, 1 sample) so that runs stay quick.
fn small() -> Value {
    json!({
        "sensing_side": "40 mm", "apertures_per_edge": 8, "neck_width": "0.3 mm",
        "chamber_depth": "4 mm", "bridge_width": "0.4 mm", "fibres_per_aperture": 3,
        "fibre_diameter": "1 mm", "samples_per_fibre": 1, "thickness": "0.3 mm",
        "layers": [{"name": "green", "colour": "#00ff00"}, {"name": "red", "dye": "LISA Red", "colour": "#ff0000"}]
    })
}

#[test]
fn lc_only_design_writes_every_file() {
    let dir = tempfile::tempdir().unwrap();
    let design = write(dir.path(), "d.json", &lc_only(small()));
    let out = dir.path().join("out");
    let o = soller(&[
        "lc",
        &design,
        "--out",
        out.to_str().unwrap(),
        "--pixels",
        "16",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["counts"]["apertures"], 32);
    assert_eq!(s["counts"]["fibres"], 96);
    assert_eq!(s["counts"]["measurements"], 96);
    assert_eq!(s["counts"]["slits"], 32);
    assert_eq!(s["transport"]["shape"], json!([96, 256]));
    assert_eq!(
        s["assembly"]["nodes"],
        json!(["lc layer 0: green", "lc layer 1: red"])
    );
    for f in soller::build::lc::FILES {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let listed: Vec<&str> = s["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["path"].as_str().unwrap())
        .collect();
    assert_eq!(listed, soller::build::lc::FILES.to_vec());
    // Sizes and hashes in the summary are those of the files.
    for f in s["files"].as_array().unwrap() {
        let (bytes, sha) =
            soller::build::stage::file_digest(&out.join(f["path"].as_str().unwrap())).unwrap();
        assert_eq!(f["bytes"], bytes);
        assert_eq!(f["sha256"], sha);
    }
    assert!(out.join("lc_summary.json").is_file());

    // The cut SVG: 1 outline path + 32 slit paths, all closed; the Radon plot: 96 samples.
    let svg = std::fs::read_to_string(out.join("lc_cut.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let paths: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("path"))
        .collect();
    assert_eq!(paths.len(), 1 + 32);
    assert!(
        paths
            .iter()
            .all(|p| p.attribute("d").unwrap().trim_end().ends_with('Z'))
    );
    let in_group = |id: &str| {
        doc.descendants()
            .find(|n| n.attribute("id") == Some(id))
            .unwrap()
            .children()
            .filter(|n| n.has_tag_name("path"))
            .count()
    };
    assert_eq!((in_group("outline"), in_group("slits")), (1, 32));
    let radon = std::fs::read_to_string(out.join("radon_sampling.svg")).unwrap();
    let doc = roxmltree::Document::parse(&radon).unwrap();
    let samples = doc
        .descendants()
        .find(|n| n.attribute("id") == Some("samples"))
        .unwrap()
        .children()
        .filter(|n| n.has_tag_name("circle"))
        .count();
    assert_eq!(samples, 96);

    // The DXF: 33 closed LWPOLYLINEs (flag 70 = 1), 1 on OUTLINE and 32 on SLITS.
    let dxf = dxf::Drawing::load_file(out.join("lc_cut.dxf")).unwrap();
    let mut layers = (0, 0);
    for e in dxf.entities() {
        match &e.specific {
            dxf::entities::EntityType::LwPolyline(p) => {
                assert!(p.is_closed());
                match e.common.layer.as_str() {
                    "OUTLINE" => layers.0 += 1,
                    "SLITS" => layers.1 += 1,
                    l => panic!("layer {l}"),
                }
            }
            other => panic!("unexpected entity {other:?}"),
        }
    }
    assert_eq!(layers, (1, 32));

    // CSV: a header and one line per measurement.
    let csv = std::fs::read_to_string(out.join("fibres.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 96);
    // Matrix Market header: shape and non-zero count as in transport.json.
    let mtx = std::fs::read_to_string(out.join("transport.mtx")).unwrap();
    assert!(mtx.starts_with("%%MatrixMarket matrix coordinate real general\n"));
    let size = mtx.lines().find(|l| !l.starts_with('%')).unwrap();
    let nnz = s["transport"]["nnz"].as_u64().unwrap();
    assert_eq!(size, format!("96 256 {nnz}"));
    assert_eq!(mtx.lines().count() as u64, 5 + nnz);
    let tj: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("transport.json")).unwrap())
            .unwrap();
    assert_eq!(tj["row_sums"].as_array().unwrap().len(), 96);
}

#[test]
fn same_design_gives_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let design = write(dir.path(), "d.json", &lc_only(small()));
    for o in ["a", "b"] {
        let out = dir.path().join(o);
        let r = soller(&[
            "lc",
            &design,
            "--out",
            out.to_str().unwrap(),
            "--pixels",
            "8",
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    for f in soller::build::lc::FILES.iter().chain(&["lc_summary.json"]) {
        let a = std::fs::read(dir.path().join("a").join(f)).unwrap();
        let b = std::fs::read(dir.path().join("b").join(f)).unwrap();
        assert!(a == b, "{f} differs between runs");
    }
}

#[test]
fn full_design_with_collimator_puts_it_on_top() {
    let dir = tempfile::tempdir().unwrap();
    let d = json!({
        "name": "cam",
        "collimator": {"height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
                       "outline": {"rectangle": {"width": "20 mm", "depth": "20 mm"}}},
        "lc": small(),
    });
    let design = write(dir.path(), "d.json", &d);
    let out = dir.path().join("out");
    let o = soller(&[
        "lc",
        &design,
        "--out",
        out.to_str().unwrap(),
        "--pixels",
        "8",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        s["assembly"]["nodes"],
        json!(["collimator", "lc layer 0: green", "lc layer 1: red"])
    );
    // read_glb applies the node translations: the stack spans z = −2 × 0.3 mm … 6 mm.
    let m = soller::io::glb::read_glb(&out.join("assembly.glb")).unwrap();
    let zs: Vec<f64> = m.positions.iter().map(|p| p[2]).collect();
    let (lo, hi) = zs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &z| {
            (a.min(z), b.max(z))
        });
    assert!(
        (lo + 0.6).abs() < 1e-6 && (hi - 6.0).abs() < 1e-6,
        "{lo} {hi}"
    );
    // And `soller build` still reads the design (its lc section validated, not built there).
    let o = soller(&[
        "build",
        &design,
        "--out",
        dir.path().join("b").to_str().unwrap(),
        "--json",
        "--no-camera",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let resolved: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("b/design.json")).unwrap())
            .unwrap();
    assert_eq!(resolved["lc"]["apertures_per_edge"], 8);
    assert_eq!(resolved["lc"]["attenuation"], "0.01 /mm");
    let again = soller::design::parse_str(&resolved.to_string()).unwrap();
    assert_eq!(again.lc.unwrap().apertures_per_edge, 8);
}

fn refused(design: &Value, extra: &[&str], needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "d.json", design);
    let out = dir.path().join("out");
    let mut args = vec!["lc", p.as_str(), "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = soller(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{design}: {err}");
    for n in needles {
        assert!(err.contains(n), "{design}: {err:?} lacks {n:?}");
    }
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        !out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(),
        "wrote files"
    );
}

#[test]
fn unbuildable_films_are_refused_with_the_field() {
    let with = |k: &str, v: Value| {
        let mut lc = small();
        lc[k] = v;
        lc_only(lc)
    };
    // Pitch 40 mm / 8 = 5 mm.
    refused(
        &with("neck_width", json!("5 mm")),
        &[],
        &["lc.neck_width", "5 mm", "pitch"],
    );
    refused(
        &with("bridge_width", json!("4 mm")),
        &[],
        &["lc.bridge_width", "4 mm", "chamber_depth"],
    );
    // 3 fibres × 1.7 mm = 5.1 mm > 5 mm.
    refused(
        &with("fibre_diameter", json!("1.7 mm")),
        &[],
        &["lc.fibre_diameter", "chamber base"],
    );
    refused(
        &with("apertures_per_edge", json!(0)),
        &[],
        &["lc.apertures_per_edge", "at least 1"],
    );
    refused(
        &with("attenuation", json!("0.01")),
        &[],
        &["lc.attenuation", "no unit"],
    );
    refused(
        &with("attenuation", json!(0.01)),
        &[],
        &["lc.attenuation", "no unit"],
    );
    refused(
        &with("attenuation", json!("-1 /mm")),
        &[],
        &["lc.attenuation"],
    );
    refused(
        &with("thickness", json!("0 mm")),
        &[],
        &["lc.thickness", "positive"],
    );
    refused(&with("colour", json!("red")), &[], &["lc", "colour"]);
    let mut lc = small();
    lc["layers"][1]["colour"] = json!("#12345");
    refused(&lc_only(lc), &[], &["lc.layers[1].colour", "#rrggbb"]);
    let mut lc = small();
    lc["layers"][1]["name"] = json!("green");
    refused(&lc_only(lc), &[], &["lc.layers[1].name", "unique"]);
    refused(
        &with("layers", json!([])),
        &[],
        &["lc.layers", "at least one"],
    );
    refused(&lc_only(small()), &["--pixels", "0"], &["--pixels"]);
    // Without lc: a file with a collimator but no lc section, and one with neither.
    refused(
        &json!({"name": "c", "collimator": {"height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
            "outline": {"circle": {"diameter": "10 mm"}}}}),
        &[],
        &["lc", "no lc section"],
    );
    refused(&json!({"name": "c"}), &[], &["lc"]);
    refused(
        &json!({"name": "c", "lc": {}, "optics": {}}),
        &[],
        &["optics"],
    );
    refused(&json!({"name": "../x", "lc": {}}), &[], &["name"]);
}
