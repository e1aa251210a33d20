//! `soller optics`, `soller solve` and `soller schema` through the real binary: output shape,
//! and one-line errors with exit code 2 for every kind of bad input.

use std::process::{Command, Output};

use serde_json::Value;

fn soller(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap()
}

fn example(name: &str) -> String {
    format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn json_of(args: &[&str]) -> Value {
    let o = soller(args);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// Runs, expects exit code 2 and one line on stderr containing every needle.
fn bad(args: &[&str], needles: &[&str]) {
    let o = soller(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    assert!(
        !err.contains("panicked") && !err.contains("backtrace"),
        "{err}"
    );
    assert!(err.starts_with("error: "), "{err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: expected {n:?} in {err}");
    }
    assert!(o.stdout.is_empty(), "{args:?}: printed to stdout on error");
}

const PROTO: [&str; 6] = ["--height", "6 mm", "--pitch", "1.6mm", "--wall", "800 um"];

#[test]
fn help_and_version() {
    let o = soller(&["--help"]);
    assert_eq!(o.status.code(), Some(0));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("optics") && s.contains("solve") && s.contains("schema"),
        "{s}"
    );
    let o = soller(&["--version"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).contains(env!("CARGO_PKG_VERSION")));
    for sub in ["optics", "solve"] {
        let o = soller(&[sub, "--help"]);
        assert_eq!(o.status.code(), Some(0));
        assert!(String::from_utf8_lossy(&o.stdout).contains("--height"));
    }
}

const REQUIRED: [&str; 13] = [
    "alpha_deg",
    "alpha_flat_deg",
    "beta_deg",
    "fov_deg",
    "numerical_aperture",
    "transmission_1d",
    "open_area_fraction",
    "light_gathering",
    "light_gathering_bound",
    "blur",
    "diffraction",
    "inputs",
    "ray_count",
];

fn assert_no_nulls(v: &Value, path: &str) {
    match v {
        Value::Null => assert!(
            path == "inputs.bend_radius_mm" || path == "inputs.width_mm",
            "null at {path}"
        ),
        Value::Array(a) => a.iter().for_each(|x| assert_no_nulls(x, path)),
        Value::Object(o) => o.iter().for_each(|(k, x)| {
            let p = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            assert_no_nulls(x, &p)
        }),
        _ => {}
    }
}

#[test]
fn optics_json_has_every_key() {
    let mut args = vec!["optics", "--json"];
    args.extend(PROTO);
    let v = json_of(&args);
    for k in REQUIRED {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_no_nulls(&v, "");
    assert!((v["alpha_deg"].as_f64().unwrap() - 15.19).abs() < 0.01);
    assert_eq!(v["transmission_1d"].as_f64(), Some(0.25));
    assert!(v["inputs"]["bend_radius_mm"].is_null() && v["inputs"]["width_mm"].is_null());
    for k in ["height_mm", "pitch_mm", "wall_mm", "hole_mm"] {
        assert!(v["inputs"][k].is_number(), "{k}");
    }
    // Defaults: 2 distances, 3 wavelengths.
    let blur = v["blur"].as_array().unwrap();
    assert_eq!(blur.len(), 2);
    for (row, (d, b)) in blur
        .iter()
        .zip([(30.0, 8.0), (130.0, 2.0 * 0.8 / 6.0 * 130.0)])
    {
        assert_eq!(row["distance_mm"].as_f64(), Some(d));
        assert!((row["diameter_mm"].as_f64().unwrap() - b).abs() < 1e-9);
        assert!((row["fwhm_mm"].as_f64().unwrap() - b / 2.0).abs() < 1e-9);
    }
    let diff = v["diffraction"].as_array().unwrap();
    assert_eq!(diff.len(), 3);
    for (row, nm) in diff.iter().zip([450.0, 550.0, 650.0]) {
        assert_eq!(row["wavelength_nm"].as_f64(), Some(nm));
        for k in ["paper_cutoff_um", "mode_cutoff_um", "hole_um"] {
            assert!(row[k].is_number(), "{k}");
        }
        assert_eq!(row["ok"], Value::Bool(true));
    }
    // One object: the whole of stdout parses as a single value.
    let o = soller(&args);
    let mut it = serde_json::Deserializer::from_slice(&o.stdout).into_iter::<Value>();
    assert!(it.next().is_some() && it.next().is_none());
}

#[test]
fn optics_table_names_equations() {
    let mut args = vec!["optics"];
    args.extend(PROTO);
    let o = soller(&args);
    assert_eq!(o.status.code(), Some(0));
    let s = String::from_utf8_lossy(&o.stdout);
    for eq in [
        "Eq. 1", "Eq. 2", "Eq. 3", "Eq. 4", "Eq. 5", "Eq. 6", "15.1893", "deg",
    ] {
        assert!(s.contains(eq), "table lacks {eq}:\n{s}");
    }
}

#[test]
fn optics_bent_with_width_and_options() {
    let mut args = vec![
        "optics",
        "--json",
        "--bend-radius",
        "-150 mm",
        "--width",
        "20 cm",
        "--hole",
        "hexagon",
        "--wavelength",
        "550nm",
        "--distance",
        "5 cm",
    ];
    args.extend(PROTO);
    let v = json_of(&args);
    // β = W·κ = 200 / −150 rad = −76.39°.
    assert!((v["beta_deg"].as_f64().unwrap() - (-200.0f64 / 150.0).to_degrees()).abs() < 1e-6);
    assert!(v["alpha_deg"].as_f64().unwrap() < v["alpha_flat_deg"].as_f64().unwrap());
    assert_eq!(v["inputs"]["bend_radius_mm"].as_f64(), Some(-150.0));
    assert_eq!(v["inputs"]["width_mm"].as_f64(), Some(200.0));
    assert_eq!(v["diffraction"].as_array().unwrap().len(), 1);
    assert_eq!(v["blur"][0]["distance_mm"].as_f64(), Some(50.0));
    assert_no_nulls(&v, "");
}

#[test]
fn optics_from_design_equals_report_for_design() {
    for f in [
        "prototype.json",
        "honeycomb-disc.json",
        "thin-300um.json",
        "lithography-7p5um.json",
    ] {
        let v = json_of(&["optics", "--json", "--design", &example(f)]);
        let d = soller::design::load(std::path::Path::new(&example(f))).unwrap();
        let r = serde_json::to_value(d.optics_report().unwrap()).unwrap();
        assert_eq!(v, r, "{f}");
    }
}

#[test]
fn solve_paper_designs() {
    let v = json_of(&[
        "solve",
        "--json",
        "--alpha",
        "15.19 deg",
        "--height",
        "300 um",
        "--wall",
        "1 um",
    ]);
    assert!((v["pitch_mm"].as_f64().unwrap() - 0.041).abs() < 1e-4);
    for k in REQUIRED.iter().chain(&["height_mm", "pitch_mm", "wall_mm"]) {
        assert!(v.get(*k).is_some(), "missing {k}");
    }
    assert!((v["alpha_deg"].as_f64().unwrap() - 15.19).abs() < 1e-9);
    let v = json_of(&[
        "solve",
        "--json",
        "--alpha",
        "15.19°",
        "--light-gathering",
        "0.001089",
        "--wall",
        "1µm",
    ]);
    assert!((v["height_mm"].as_f64().unwrap() / 0.0075 - 1.0).abs() < 0.01);
    assert!((v["pitch_mm"].as_f64().unwrap() / 0.002 - 1.0).abs() < 0.01);
    let v = json_of(&[
        "solve",
        "--json",
        "--alpha",
        "15.19deg",
        "--height",
        "6mm",
        "--min-wall",
        "0.8mm",
    ]);
    assert!((v["pitch_mm"].as_f64().unwrap() - 1.6).abs() < 1e-3);
    // Bent: Eq. 1 with κ reproduces the target.
    let v = json_of(&[
        "solve",
        "--json",
        "--alpha",
        "15.19deg",
        "--pitch",
        "1.6mm",
        "--wall",
        "0.8mm",
        "--bend-radius",
        "-100mm",
    ]);
    assert!((v["alpha_deg"].as_f64().unwrap() - 15.19).abs() < 1e-9);
    assert!(v["height_mm"].as_f64().unwrap() < 6.0);
    // From a design file: the file's α, H, g give w.
    let v = json_of(&["solve", "--json", "--design", &example("thin-300um.json")]);
    assert!((v["pitch_mm"].as_f64().unwrap() - 0.041).abs() < 1e-12);
}

#[test]
fn bad_lengths() {
    for (val, needle) in [
        ("0 mm", "positive"),
        ("-6 mm", "positive"),
        ("NaN", "finite"),
        ("nan mm", "finite"),
        ("inf mm", "finite"),
        ("1e400 mm", "finite"),
        ("6", "no unit"),
        ("6 furlong", "furlong"),
        ("six mm", "not a number"),
    ] {
        let mut args = vec![
            "optics", "--pitch", "1.6 mm", "--wall", "0.8 mm", "--height", val,
        ];
        bad(&args, &["--height", val, needle]);
        args = vec![
            "solve", "--alpha", "15 deg", "--pitch", "1.6 mm", "--wall", val,
        ];
        bad(&args, &["--wall", val]);
    }
    bad(
        &[
            "optics", "--height", "6mm", "--pitch", "1.6mm", "--wall", "1.6mm",
        ],
        &["--wall", "1.6mm", "--pitch"],
    );
    bad(
        &[
            "optics", "--height", "6mm", "--pitch", "1.6mm", "--wall", "2mm",
        ],
        &["--wall", "2mm"],
    );
    let mut a = vec!["optics", "--distance", "4 mm"];
    a.extend(PROTO);
    bad(&a, &["--distance", "4 mm", "height"]);
    let mut a = vec!["optics", "--wavelength", "550"];
    a.extend(PROTO);
    bad(&a, &["--wavelength", "550", "no unit"]);
}

#[test]
fn bad_bend_radius() {
    // |a·κ/2| ≥ 1: a = 0.8 mm needs |r| > 0.4 mm.
    let mut a = vec!["optics", "--bend-radius", "0.4 mm"];
    a.extend(PROTO);
    bad(&a, &["--bend-radius", "0.4 mm", "a·κ/2"]);
    // Denominator of Eq. 1 ≤ 0: H = 1, a = 1, r = −0.4 → 1 − 2.5 + 1 < 0.
    bad(
        &[
            "optics",
            "--height",
            "1mm",
            "--pitch",
            "2mm",
            "--wall",
            "1mm",
            "--bend-radius",
            "-0.4mm",
        ],
        &["--bend-radius", "-0.4mm", "a² + a²·H·κ + H²"],
    );
    // Concave with |r| ≤ H.
    let mut a = vec!["optics", "--bend-radius=-6mm"];
    a.extend(PROTO);
    bad(&a, &["--bend-radius", "-6mm", "|r| > H"]);
    let mut a = vec!["optics", "--bend-radius", "0 mm"];
    a.extend(PROTO);
    bad(&a, &["--bend-radius", "nonzero"]);
    bad(
        &[
            "solve",
            "--alpha",
            "15deg",
            "--pitch",
            "1.6mm",
            "--wall",
            "0.8mm",
            "--bend-radius",
            "0.3mm",
        ],
        &["--bend-radius", "0.3mm", "a·κ/2"],
    );
}

#[test]
fn impossible_targets() {
    bad(
        &[
            "solve", "--alpha", "0 deg", "--height", "6mm", "--pitch", "1mm",
        ],
        &["--alpha", "0 deg", "180"],
    );
    bad(
        &[
            "solve", "--alpha", "180 deg", "--height", "6mm", "--pitch", "1mm",
        ],
        &["--alpha", "180 deg"],
    );
    bad(
        &[
            "solve",
            "--alpha",
            "15.19deg",
            "--light-gathering",
            "0.005",
            "--wall",
            "1um",
        ],
        &["--light-gathering", "0.005", "NA²/4"],
    );
    bad(
        &[
            "solve",
            "--alpha",
            "15.19deg",
            "--transmission",
            "0.6",
            "--wall",
            "1um",
        ],
        &["--transmission", "0.6"],
    );
    bad(
        &[
            "solve", "--alpha", "90deg", "--height", "6mm", "--pitch", "1mm",
        ],
        &["--pitch", "no wall"],
    );
    bad(
        &[
            "solve", "--alpha", "16deg", "--height", "6mm", "--pitch", "1.6mm", "--wall", "0.8mm",
        ],
        &["inconsistent", "--alpha", "15.189"],
    );
    bad(
        &["solve", "--alpha", "16deg", "--height", "6mm"],
        &["--alpha", "--height", "supported"],
    );
    bad(
        &[
            "solve",
            "--alpha",
            "40deg",
            "--pitch",
            "1.6mm",
            "--wall",
            "0.8mm",
            "--bend-radius",
            "1mm",
        ],
        &["2·asin"],
    );
    bad(
        &[
            "solve",
            "--alpha",
            "15deg",
            "--light-gathering",
            "1 mm",
            "--wall",
            "1um",
        ],
        &["--light-gathering", "1 mm"],
    );
}

#[test]
fn bad_design_files() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let unknown = write(
        "unknown.json",
        r#"{"name": "x", "collimator": {"height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
            "outline": {"rectangle": {"width": "10 mm", "depth": "10 mm"}}, "colour": "red"}}"#,
    );
    bad(
        &["optics", "--design", &unknown],
        &["collimator.colour", "unknown field"],
    );
    bad(&["solve", "--design", &unknown], &["collimator.colour"]);
    let wall = write(
        "wall.json",
        r#"{"name": "x", "collimator": {"height": "6 mm", "pitch": "1.6 mm", "wall": "2 mm",
            "outline": {"rectangle": {"width": "10 mm", "depth": "10 mm"}}}}"#,
    );
    bad(&["optics", "--design", &wall], &["collimator.wall", "2 mm"]);
    let unit = write(
        "unit.json",
        r#"{"name": "x", "collimator": {"height": "6", "pitch": "1.6 mm", "wall": "0.8 mm",
            "outline": {"rectangle": {"width": "10 mm", "depth": "10 mm"}}}}"#,
    );
    bad(
        &["optics", "--design", &unit],
        &["collimator.height", "\"6\"", "no unit"],
    );
    let syntax = write("syntax.json", "{\"name\": \"x\",\n \"collimator\": }");
    bad(&["optics", "--design", &syntax], &["line 2", "column"]);
    bad(
        &["optics", "--design", "/nonexistent/x.json"],
        &["/nonexistent/x.json"],
    );
}

#[test]
fn schema_prints_json_schema() {
    let v = json_of(&["schema"]);
    assert_eq!(v["type"], Value::String("object".into()));
    assert_eq!(v["additionalProperties"], Value::Bool(false));
    assert_eq!(v["required"], serde_json::json!(["name", "collimator"]));
    assert!(v["$schema"].as_str().unwrap().contains("json-schema.org"));
}

/// Issue 15: the wave rows of `optics`. The 7.5 µm design (a = 1 µm) is diffraction-limited
/// at every default wavelength (N_F = a²/(λH) = 0.296, 0.242, 0.205) and warned about; its
/// square lattice is the 2-D RCWA's (issue 26), whose cost is above the summary's bound, so
/// the rows say so (`not-simulated`, the reason in `note`, no wave figure) and quote the
/// `soller wave --pitch … --method rcwa` command; the prototype (N_F ≈ 160–240) is geometric
/// without a warning; the table keeps the paper's cut-off as "the paper's criterion".
#[test]
fn optics_wave_regime_rows() {
    let v = json_of(&[
        "optics",
        "--json",
        "--design",
        &example("lithography-7p5um.json"),
    ]);
    let wave = v["wave"].as_array().unwrap();
    assert_eq!(wave.len(), 3);
    for (w, l) in wave.iter().zip([450.0, 550.0, 650.0]) {
        let nf = 1.0 / (l * 1e-3 * 7.5);
        assert!(
            (w["fresnel_number"].as_f64().unwrap() / nf - 1.0).abs() < 1e-6,
            "{w}"
        );
        assert_eq!(w["regime"], "diffraction-limited");
        assert_eq!(w["source"], "not-simulated");
        assert!(w["note"].as_str().unwrap().contains("2-D RCWA"), "{w}");
        assert_eq!(w["transmission_normal"].as_f64().unwrap(), 1.0);
        let half = (l * 1e-3 / 1.0f64).to_degrees();
        assert!((w["diffraction_half_angle_deg"].as_f64().unwrap() - half).abs() < 1e-6);
    }
    let warn = v["wave_warnings"].as_array().unwrap();
    assert_eq!(warn.len(), 3);
    let w0 = warn[0].as_str().unwrap();
    assert!(
        w0.contains("diffraction-limited")
            && w0.contains("α = ")
            && w0.contains("not run")
            && w0.contains("--pitch 2um --method rcwa`")
            && !w0.contains("wave acceptance FWHM"),
        "{w0}"
    );
    let o = soller(&["optics", "--design", &example("lithography-7p5um.json")]);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("the paper's criterion") && table.contains("WARNING"),
        "{table}"
    );
    let p = json_of(&["optics", "--json", "--design", &example("prototype.json")]);
    for w in p["wave"].as_array().unwrap() {
        assert_eq!(w["regime"], "geometric");
        assert_eq!(w["source"], "geometric");
    }
    assert!(p["wave_warnings"].as_array().unwrap().is_empty());
    // Hexagonal holes: one row across flats (a) and one across corners (2a/√3) per wavelength.
    let h = json_of(&[
        "optics",
        "--json",
        "--design",
        &example("honeycomb-disc.json"),
    ]);
    let rows = h["wave"].as_array().unwrap();
    let a_um = h["inputs"]["hole_mm"].as_f64().unwrap() * 1e3;
    assert_eq!(rows.len(), 2 * h["diffraction"].as_array().unwrap().len());
    assert_eq!(rows[0]["direction"], "across flats");
    assert_eq!(rows[1]["direction"], "across corners");
    assert!((rows[0]["hole_um"].as_f64().unwrap() - a_um).abs() < 1e-9);
    assert!((rows[1]["hole_um"].as_f64().unwrap() / a_um - 2.0 / 3f64.sqrt()).abs() < 1e-9);
    // A bad wall index names the flag.
    bad(
        &[
            "optics",
            "--design",
            &example("prototype.json"),
            "--wall-index",
            "1.5-0.1i",
        ],
        &["--wall-index", "1.5-0.1i"],
    );
}

/// `solve --require-geometric` refuses the 7.5 µm solution (exit 2, one line) and accepts the
/// prototype; without the flag the 7.5 µm solution carries the warnings.
#[test]
fn solve_require_geometric() {
    let litho = [
        "solve", "--alpha", "15.19deg", "--height", "7.5um", "--wall", "1um",
    ];
    let mut args = litho.to_vec();
    args.push("--require-geometric");
    bad(&args, &["--require-geometric", "diffraction-limited"]);
    let mut args = litho.to_vec();
    args.push("--json");
    let v = json_of(&args);
    assert!(!v["wave_warnings"].as_array().unwrap().is_empty());
    let v = json_of(&[
        "solve",
        "--json",
        "--require-geometric",
        "--alpha",
        "15.19deg",
        "--height",
        "6mm",
        "--wall",
        "0.8mm",
    ]);
    assert!((v["pitch_mm"].as_f64().unwrap() - 1.6).abs() < 1e-3);
}

/// Issue 14: the command line overrides the design file. `solve --design F --alpha X`
/// re-solves one dimension (the pitch unless `--solve-for` names another); Eq. 1,
/// α = 2·atan(a/H), is checked here independently.
#[test]
fn solve_overrides_the_design_file() {
    let proto = example("prototype.json");
    // --alpha on a file that gives α, H, w, g: the pitch is re-solved, H and g kept.
    let v = json_of(&["solve", "--json", "--design", &proto, "--alpha", "12 deg"]);
    let (h, w, g) = (
        v["height_mm"].as_f64().unwrap(),
        v["pitch_mm"].as_f64().unwrap(),
        v["wall_mm"].as_f64().unwrap(),
    );
    assert_eq!((h, g), (6.0, 0.8));
    let a = 6.0 * (6f64.to_radians()).tan();
    assert!((w - (a + 0.8)).abs() < 1e-12, "w = {w}");
    assert_eq!(v["solved"], serde_json::json!(["pitch"]));
    assert!(v["method"].as_str().unwrap().contains("pitch re-solved"));
    // --solve-for height keeps w and g: H = a / tan(α/2) with a = 0.8 mm.
    let v = json_of(&[
        "solve",
        "--json",
        "--design",
        &proto,
        "--alpha",
        "12 deg",
        "--solve-for",
        "height",
    ]);
    let h = v["height_mm"].as_f64().unwrap();
    assert!((h - 0.8 / 6f64.to_radians().tan()).abs() < 1e-9, "H = {h}");
    assert_eq!(v["solved"], serde_json::json!(["height"]));
    // --height on the same file keeps the file's α = 15.19° and re-solves the pitch.
    let v = json_of(&["solve", "--json", "--design", &proto, "--height", "3 mm"]);
    let w = v["pitch_mm"].as_f64().unwrap();
    let a = 3.0 * (15.19f64 / 2.0).to_radians().tan();
    assert!((w - (a + 0.8)).abs() < 1e-9, "w = {w}");
    // Solving for a dimension the command line also gives is refused, naming the flag.
    bad(
        &[
            "solve",
            "--design",
            &proto,
            "--alpha",
            "12 deg",
            "--height",
            "5 mm",
            "--solve-for",
            "height",
        ],
        &["--solve-for", "height", "--height"],
    );
}

/// `optics --design F --height …` evaluates the design with that height: α from Eq. 1.
#[test]
fn optics_flags_override_the_design_file() {
    let proto = example("prototype.json");
    let v = json_of(&["optics", "--json", "--design", &proto, "--height", "8 mm"]);
    let alpha = v["alpha_deg"].as_f64().unwrap();
    assert!((alpha - 2.0 * (0.8f64 / 8.0).atan().to_degrees()).abs() < 1e-9);
    assert_eq!(v["inputs"]["height_mm"].as_f64(), Some(8.0));
    // The design's other values stay: its 60 mm width along the bend.
    assert_eq!(v["inputs"]["width_mm"].as_f64(), Some(60.0));
    let v = json_of(&[
        "optics", "--json", "--design", &proto, "--hole", "hexagon", "--wall", "0.4 mm",
    ]);
    assert_eq!(v["inputs"]["hole_shape"], "hexagon");
    assert_eq!(v["inputs"]["wall_mm"].as_f64(), Some(0.4));
    // A wall the design's pitch cannot hold names the flag and the design's pitch.
    bad(
        &["optics", "--design", &proto, "--wall", "2 mm"],
        &["--wall", "2 mm", "the design's pitch"],
    );
}

/// Hexagons report α across corners as well as across flats (issues 12 and 15): a hexagon
/// a across flats is 2a/√3 across corners, so α_c = 2·atan(2a/(√3·H)) on a flat plate.
#[test]
fn hexagons_report_alpha_across_corners() {
    let v = json_of(&[
        "optics", "--json", "--height", "2 mm", "--pitch", "0.6 mm", "--wall", "0.2 mm", "--hole",
        "hexagon",
    ]);
    let ac = 2.0 * 0.4 / 3f64.sqrt();
    let want = 2.0 * (ac / 2.0f64).atan().to_degrees();
    let got = v["alpha_corners_deg"].as_f64().unwrap();
    assert!((got - want).abs() < 1e-9, "{got} vs {want}");
    assert!(got > v["alpha_deg"].as_f64().unwrap());
    let o = soller(&[
        "optics", "--height", "2 mm", "--pitch", "0.6 mm", "--wall", "0.2 mm", "--hole", "hexagon",
    ]);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("collimation angle α, across corners"),
        "{table}"
    );
    let v = json_of(&[
        "optics", "--json", "--height", "2 mm", "--pitch", "0.6 mm", "--wall", "0.2 mm",
    ]);
    assert!(v.get("alpha_corners_deg").is_none());
}

/// The documented length ranges hold on the command line too, not only in design files:
/// a 1.6 mm "wavelength", a 1e-308 mm height or a 1e13 mm bend radius is refused in one
/// line naming the flag (before any wave simulation or ray count runs).
#[test]
fn flags_obey_the_length_ranges() {
    let proto = example("prototype.json");
    bad(
        &["optics", "--design", &proto, "--wavelength", "1.6 mm"],
        &["--wavelength", "1.6 mm", "at most 1 mm"],
    );
    bad(
        &["solve", "--design", &proto, "--wavelength", "1.6 mm"],
        &["--wavelength", "at most 1 mm"],
    );
    bad(
        &[
            "optics",
            "--height",
            "1e-308 mm",
            "--pitch",
            "1.6 mm",
            "--wall",
            "0.8 mm",
        ],
        &["--height", "at least 1 nm"],
    );
    bad(
        &[
            "solve", "--alpha", "15 deg", "--height", "20 m", "--wall", "0.8 mm",
        ],
        &["--height", "at most 10 m"],
    );
    bad(
        &[
            "optics",
            "--height",
            "6 mm",
            "--pitch",
            "1.6 mm",
            "--wall",
            "0.8 mm",
            "--bend-radius",
            "1e13 mm",
        ],
        &["--bend-radius", "omit it for a flat plate"],
    );
    bad(
        &[
            "optics",
            "--height",
            "6 mm",
            "--pitch",
            "1.6 mm",
            "--wall",
            "0.8 mm",
            "--distance",
            "1e13 mm",
        ],
        &["--distance", "at most"],
    );
}
