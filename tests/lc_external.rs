//! The LC outputs checked by independent tools: ezdxf, trimesh and manifold3d (PyPI, through
//! `tests/py/lc_check.py`) and the Khronos glTF validator (npm, through
//! `tests/js/validate_gltf.js`).
//!
//! Interpreters: `SOLLER_PYTHON` (default `target/pyenv/bin/python`) and `node` with
//! `NODE_PATH` from `SOLLER_NODE_PATH` (default `target/node/node_modules`); both are set up by
//! `scripts/setup-test-env.sh`. These tests never skip: a missing interpreter or package is a
//! failure that says what to install.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::json;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn env_path(var: &str, default: &str) -> PathBuf {
    std::env::var_os(var).map_or_else(|| root().join(default), PathBuf::from)
}

/// The paper's prototype collimator (60 mm, H 6 mm, w 1.6 mm, g 0.8 mm) on the default film
/// with two layers, as in Fig. 2.
fn build(dir: &Path) -> (soller::design::LcDesign, soller::geometry::Plate) {
    let design = json!({
        "name": "stack",
        "collimator": {"alpha": "15.19 deg", "height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
                       "outline": {"rectangle": {"width": "60 mm", "depth": "60 mm"}}, "border": "2 mm"},
        "lc": {"layers": [
            {"name": "green", "dye": "Makrofol LISA Green", "colour": "#3cb043"},
            {"name": "red", "dye": "Makrofol LISA Red", "colour": "#d03030"}
        ]}
    });
    let d = soller::design::parse_lc_design(&design.to_string(), "<test>").unwrap();
    soller::build::build_lc(&d, dir, 16).unwrap();
    let full = d.design.clone().unwrap();
    let plate = soller::geometry::Plate::new(soller::geometry::PlateSpec::new(
        &full.collimator,
        &full.mesh,
    ))
    .unwrap();
    (d, plate)
}

#[test]
fn lc_outputs_pass_ezdxf_trimesh_and_manifold3d() {
    let dir = tempfile::tempdir().unwrap();
    let (d, plate) = build(dir.path());
    // Expectations derived from the design, not from the files: 31 slits between the 32
    // chambers of each edge plus one per corner; the film area from the cut's triangles.
    let (a, h, w, b, t) = (216.0f64, 3.0, 0.25, 0.5, 0.3);
    let p = a / 32.0;
    let area = (a + 2.0 * h).powi(2)
        - 124.0 * 0.5 * (p - w) * (h - b)
        - 4.0 * (0.5 * (p - w) * (h - b) / 2.0 * 2.0 + 0.5 * (h - b) * (h - b));
    let expect = json!({
        "slits": 128,
        "film_side_mm": a + 2.0 * h,
        "film_volume_mm3": area * t,
        "thickness_mm": t,
        "layers": d.lc.layers.iter().map(|l| l.name.clone()).collect::<Vec<_>>(),
        "collimator": {"genus": plate.holes(), "volume_mm3": plate.analytic_volume(), "height_mm": 6.0},
    });
    let ex = dir.path().join("expect.json");
    std::fs::write(&ex, expect.to_string()).unwrap();
    let python = env_path("SOLLER_PYTHON", "target/pyenv/bin/python");
    let out = Command::new(&python)
        .arg(root().join("tests/py/lc_check.py"))
        .arg(dir.path())
        .arg(&ex)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run {} ({e}); run scripts/setup-test-env.sh or set SOLLER_PYTHON to a \
                 Python with ezdxf, trimesh, manifold3d and numpy",
                python.display()
            )
        });
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "lc_check.py failed:\n{text}");
    assert!(text.contains("all LC checks passed"), "{text}");
}

#[test]
fn lc_glbs_pass_the_gltf_validator() {
    let dir = tempfile::tempdir().unwrap();
    build(dir.path());
    let node_path = env_path("SOLLER_NODE_PATH", "target/node/node_modules");
    let script = root().join("tests/js/validate_gltf.js");
    assert!(
        script.is_file(),
        "{} is missing (it comes with the external-validation harness)",
        script.display()
    );
    for f in ["lc.glb", "assembly.glb"] {
        let out = Command::new("node")
            .arg(&script)
            .arg(dir.path().join(f))
            .env("NODE_PATH", &node_path)
            .output()
            .unwrap_or_else(|e| {
                panic!("cannot run node ({e}); install Node.js and gltf-validator")
            });
        assert!(
            out.status.success(),
            "{f}: glTF validator failed:\n{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
