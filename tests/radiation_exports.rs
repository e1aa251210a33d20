//! The simulation exports of issue 25 (`--format gate,nexus,mcstas`), read back by the tools
//! their users open (`tests/py/radiation_exports_check.py`): the NeXus fields through h5py,
//! nexusformat and its NXDL validator; the opengate snippet through `ast`, opengate's API
//! names and its repeat parameterisation's placement rule; the McStas line against
//! `Collimator_linear`'s parameters. Every expected figure is recomputed here from the
//! design's own numbers (d = pitch − wall, L = height), never read from soller's output.

use std::path::Path;
use std::process::Command;

fn soller(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

const LEHR: &str = "examples/gamma-lehr.json";

/// A printed-tungsten X-ray Soller grid: square holes in a disc (the Tubs plate, the square
/// hole volume, a user density).
const DISC: &str = r#"{
  "name": "soller-disc",
  "collimator": {
    "height": "20 mm", "pitch": "1 mm", "wall": "0.2 mm", "lattice": "square",
    "outline": {"circle": {"diameter": "30 mm"}}, "border": "1 mm"
  },
  "radiation": {"kind": "xray-soller", "energy": "60 keV", "material": "tungsten-printed", "density": "17.5 g/cm3"}
}"#;

/// `soller build DESIGN --format gate,nexus,mcstas --no-report` with `extra`, which must succeed.
fn build_exports(design: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "build",
        design,
        "--format",
        "gate,nexus,mcstas",
        "--no-report",
    ];
    args.extend_from_slice(extra);
    let o = soller(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn build(design: &str, out: &Path) {
    build_exports(design, &["-q", "--out", out.to_str().unwrap()]);
}

fn dry_run(design: &str) -> serde_json::Value {
    serde_json::from_slice(&build_exports(design, &["--dry-run", "--json"]).stdout).unwrap()
}

/// Runs the checker on `out`.
fn run_check(out: &Path) -> std::process::Output {
    let py = std::env::var("SOLLER_PYTHON")
        .expect("SOLLER_PYTHON must point at the test venv (scripts/setup-test-env.sh)");
    Command::new(py)
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/py/radiation_exports_check.py"
        ))
        .arg(out)
        .output()
        .unwrap()
}

/// The checker's JSON (its last stdout line: nexusformat's validator logs above it).
fn check(out: &Path) -> serde_json::Value {
    let o = run_check(out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let v: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    assert_eq!(v["h5py"], "3.16.0");
    assert_eq!(v["nexusformat"], "2.1.0");
    v
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * b.abs().max(1e-300),
        "{what}: {a} against {b}"
    );
}

/// What every export must say about a collimator of hole d, septa t and length L in an
/// outline of bounding box `extent` (mm).
fn check_figures(
    v: &serde_json::Value,
    (d, t, l): (f64, f64, f64),
    extent: [f64; 2],
    hexagonal: bool,
) {
    let fwhm = (d / l).atan();
    // NeXus: names, enumeration and unit categories are checked against the NXDL by the
    // script; the values here.
    let n = &v["nexus"]["fields"];
    close(
        f(&n["soller_angle"]["value"]),
        fwhm.to_degrees(),
        1e-12,
        "soller_angle",
    );
    assert_eq!(n["soller_angle"]["units"], "degrees");
    close(
        f(&n["divergence_x"]["value"]),
        fwhm.to_degrees(),
        1e-12,
        "divergence_x",
    );
    close(
        f(&n["divergence_y"]["value"]),
        fwhm.to_degrees(),
        1e-12,
        "divergence_y",
    );
    close(
        f(&n["blade_thickness"]["value"]),
        t,
        1e-12,
        "blade_thickness",
    );
    close(f(&n["blade_spacing"]["value"]), d, 1e-12, "blade_spacing");
    assert_eq!(n["blade_spacing"]["units"], "mm");
    assert_eq!(
        n["type"]["value"],
        if hexagonal { "honeycomb" } else { "Soller" }
    );
    close(
        f(&v["nexus"]["nexusformat_soller_angle"]),
        fwhm.to_degrees(),
        1e-12,
        "soller_angle through nexusformat",
    );
    assert_eq!(
        v["nexus"]["validator"],
        serde_json::json!([0, 0]),
        "nexusformat's validator: (warnings, errors)"
    );
    // McStas: divergence in arc minutes in both axes; the weight is multiplied by
    // `transmission` once per axis, so its square is the open fraction.
    let m = &v["mcstas"];
    close(
        f(&m["divergence"]),
        fwhm.to_degrees() * 60.0,
        1e-12,
        "divergence",
    );
    close(
        f(&m["divergenceV"]),
        fwhm.to_degrees() * 60.0,
        1e-12,
        "divergenceV",
    );
    close(
        f(&m["transmission"]).powi(2),
        (d / (d + t)).powi(2),
        1e-12,
        "transmission² = open fraction",
    );
    close(f(&m["length"]), l / 1000.0, 1e-12, "length (m)");
    let [w, dep] = extent.map(|e| e / 2000.0);
    assert_eq!(
        [&m["xmin"], &m["xmax"], &m["ymin"], &m["ymax"]].map(f),
        [-w, w, -dep, dep],
        "the bounding box, m"
    );
}

/// The opengate plate: every hole soller places (`holes`, the dry run's count), once; the
/// plate's shape, size and material.
fn check_plate(
    g: &serde_json::Value,
    holes: u64,
    plate: &str,
    size_mm: [f64; 3],
    (element, density): (&str, f64),
    pitch: f64,
) {
    assert_eq!(g["holes"].as_u64(), Some(holes), "every placed hole");
    assert_eq!(g["unique_positions"].as_u64(), Some(holes), "each once");
    assert_eq!(g["plate_type"], plate);
    assert_eq!(g["plate_size_mm"], serde_json::json!(size_mm));
    assert_eq!(g["material"]["elements"], serde_json::json!([element]));
    close(
        f(&g["material"]["density_g_cm3"]),
        density,
        1e-12,
        "density",
    );
    for nn in [&g["nearest_neighbour_mm"][0], &g["nearest_neighbour_mm"][1]] {
        close(f(nn), pitch, 1e-9, "nearest neighbour = pitch");
    }
}

#[test]
fn exports_of_a_clinical_lehr_are_read_back_with_its_figures_planned_and_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    build(LEHR, &a);
    build(LEHR, &b);
    let plan = dry_run(LEHR);
    planned_as_written(&plan, &a, &b);
    let holes = plan["holes"].as_u64().unwrap();
    assert_eq!(holes, 78_514);
    let v = check(&a);
    let (pitch, t, l) = (1.7, 0.2, 35.0);
    let d = pitch - t;
    check_figures(&v, (d, t, l), [540.0, 400.0], true);
    let g = &v["gate"];
    check_plate(
        g,
        holes,
        "BoxVolume",
        [540.0, 400.0, 35.0],
        ("Pb", 11.35),
        pitch,
    );
    // Hexagons across flats d, a vertex along +y, the hole length L.
    assert_eq!(
        g["hole_shapes"],
        serde_json::json!([["hexagon", 6, 30.0, d, l]])
    );
    close(
        f(&g["min_row_step_mm"]),
        pitch * 3f64.sqrt() / 2.0,
        1e-6,
        "row spacing",
    );
    // Inside the 540 × 400 mm outline less its 10 mm border: flats (d/2) along x, a vertex
    // (d/√3) along y.
    assert!(f(&g["x_range_mm"][1]) + d / 2.0 <= 260.0 + 1e-9);
    assert!(f(&g["x_range_mm"][0]) - d / 2.0 >= -260.0 - 1e-9);
    assert!(f(&g["y_range_mm"][1]) + d / 3f64.sqrt() <= 190.0 + 1e-9);
}

#[test]
fn exports_of_a_square_grid_in_a_disc_are_read_back_with_its_figures() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("disc.json");
    std::fs::write(&design, DISC).unwrap();
    let out = dir.path().join("out");
    build(design.to_str().unwrap(), &out);
    let v = check(&out);
    let (pitch, t, l) = (1.0, 0.2, 20.0);
    let d = pitch - t;
    check_figures(&v, (d, t, l), [30.0, 30.0], false);
    let g = &v["gate"];
    let path = design.to_str().unwrap();
    check_plate(
        g,
        dry_run(path)["holes"].as_u64().unwrap(),
        "TubsVolume",
        [30.0, 30.0, 20.0],
        ("W", 17.5),
        pitch,
    );
    assert_eq!(
        g["hole_shapes"],
        serde_json::json!([["square", 4, 0.0, d, l]])
    );
    // A disc of 1 mm border: more than one run (the rows differ), all inside.
    assert!(g["repeated_volumes"].as_u64().unwrap() > 2);
    let r = 15.0 - 1.0;
    for x in [&g["x_range_mm"][0], &g["x_range_mm"][1]] {
        assert!(f(x).abs() + d / 2.0 <= r + 1e-9);
    }
}

/// Every file of `plan` within ±25 % of its written size in `a` (the exports exactly), and
/// byte-identical in the second build `b`; summary.json lists the exports with their units.
fn planned_as_written(plan: &serde_json::Value, a: &Path, b: &Path) {
    let mut seen = 0;
    for file in plan["files"].as_array().unwrap() {
        let path = file["path"].as_str().unwrap();
        let written = std::fs::read(a.join(path)).unwrap();
        assert_eq!(written, std::fs::read(b.join(path)).unwrap(), "{path}");
        let planned = file["bytes"].as_u64().unwrap() as f64;
        let size = written.len() as f64;
        assert!(
            (planned - size).abs() <= 0.25 * size,
            "{path}: planned {planned} B, written {size} B"
        );
        if ["gate/", "nexus/", "mcstas/"]
            .iter()
            .any(|p| path.starts_with(p))
        {
            assert_eq!(file["exact"], true, "{path}");
            assert_eq!(planned, size, "{path}");
            seen += 1;
        }
    }
    assert_eq!(
        seen, 4,
        "gate/collimator.py, nexus/NXcollimator.json and write_nxs.py, mcstas/collimator_linear.instr"
    );
    // summary.json lists each with its format and unit.
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    let listed = summary["files"].as_array().unwrap();
    let mcstas = listed
        .iter()
        .find(|f| f["path"] == "mcstas/collimator_linear.instr")
        .expect("listed");
    assert_eq!(mcstas["unit"], "m, arc minutes");
}

#[test]
fn exports_refuse_a_design_without_radiation_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    for format in ["gate", "stl,nexus", "mcstas"] {
        let o = soller(&[
            "build",
            "examples/prototype.json",
            "--format",
            format,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{format}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(
            err.contains("--format") && err.contains("radiation section"),
            "{err}"
        );
        assert!(!out.exists(), "nothing written");
    }
    // A valid radiation design with a bad format name is refused by the format parser.
    let o = soller(&["build", LEHR, "--format", "geant", "--dry-run"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("gate, nexus, mcstas"));
}

/// The checker is not a rubber stamp: an opengate attribute that does not exist, a unit of
/// the wrong NeXus category and a parameter Collimator_linear lacks are each refused.
#[test]
fn the_checker_refuses_broken_exports() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("disc.json");
    std::fs::write(&design, DISC).unwrap();
    let out = dir.path().join("out");
    build(design.to_str().unwrap(), &out);
    let breaks: [(&str, &str, &str, &str); 3] = [
        (
            "gate/collimator.py",
            "hole.size = ",
            "hole.width = ",
            "has no user_info 'width'",
        ),
        (
            "nexus/NXcollimator.json",
            "\"units\": \"degrees\"",
            "\"units\": \"mm\"",
            "AssertionError",
        ),
        (
            "mcstas/collimator_linear.instr",
            "divergenceV = ",
            "divergenceH = ",
            "divergenceH",
        ),
    ];
    for (file, from, to, needle) in breaks {
        let path = out.join(file);
        let good = std::fs::read_to_string(&path).unwrap();
        assert!(good.contains(from), "{file} lacks {from}");
        std::fs::write(&path, good.replacen(from, to, 1)).unwrap();
        let o = run_check(&out);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(needle), "{file}: {err}");
        std::fs::write(&path, good).unwrap();
    }
}
