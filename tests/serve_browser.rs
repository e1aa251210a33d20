//! The studio in a real browser: `soller serve --port 0` as the README starts it, then
//! headless Chromium (Debian's `chromium`, `scripts/setup-chromium.sh`; path from
//! `SOLLER_CHROMIUM`) driven by puppeteer-core (npm, pinned in tests/js/package.json, found
//! through `NODE_PATH`) running `tests/js/studio_test.js` under `SOLLER_NODE`:
//!
//! * the page loads with no console error;
//! * the height is edited and α becomes Eq. 1's 2·atan(a/H) (computed by the script);
//! * the WebGL canvas is drawn (not blank), and the arrow keys orbit it;
//! * a build started from the keyboard ends with a download link whose STL trimesh (via
//!   `SOLLER_PYTHON`) finds watertight, a volume, of genus = holes and of the analytic volume
//!   derived here;
//! * an exploration over the height draws its 7 points, and choosing one (keyboard) loads it;
//! * a design file loaded through the file input shows its figures, and saving gives the same
//!   JSON back; no request leaves the server (the page works offline);
//! * screenshots of every step stay in `target/studio-artifacts/`.

#[path = "support/studio.rs"]
mod studio;

use std::path::PathBuf;
use std::process::Command;

use studio::{Server, root};

fn tool(var: &str, what: &str) -> String {
    std::env::var(var).unwrap_or_else(|_| {
        panic!("{var} is not set: {what} (scripts/test.sh sets it; see scripts/setup-test-env.sh)")
    })
}

#[test]
fn the_studio_works_in_chromium() {
    let node = tool("SOLLER_NODE", "Node.js runs the puppeteer-core script");
    let python = tool(
        "SOLLER_PYTHON",
        "the Python with trimesh that checks the STL",
    );
    let chromium: PathBuf = std::env::var("SOLLER_CHROMIUM")
        .unwrap_or_else(|_| "/usr/bin/chromium".into())
        .into();
    assert!(
        chromium.exists(),
        "Chromium not found at {} (run scripts/setup-chromium.sh or set SOLLER_CHROMIUM)",
        chromium.display()
    );
    let artefacts = root().join("target/studio-artifacts");
    let _ = std::fs::remove_dir_all(&artefacts);
    let s = Server::start(&[]);
    let out = Command::new(node)
        .arg(root().join("tests/js/studio_test.js"))
        .arg(&s.url)
        .arg(&artefacts)
        .arg(&chromium)
        .arg(root().join("examples/thin-300um.json"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let line = stdout.lines().last().unwrap_or("");
    assert!(
        out.status.success(),
        "studio_test.js failed ({}):\n{stdout}\n{stderr}",
        out.status
    );
    let r: serde_json::Value = serde_json::from_str(line).unwrap();
    println!("studio in chromium: {r}");
    // Eq. 1 for H = 8 mm, a = 0.8 mm, derived here too.
    let alpha = 2.0 * (0.8f64 / 8.0).atan().to_degrees();
    assert!(
        (r["alpha_deg"].as_f64().unwrap() - alpha).abs() < 1e-6,
        "{r}"
    );
    assert_eq!(r["console_errors"], serde_json::json!([]));
    assert_eq!(r["job_state"], "done");
    assert_eq!(r["explore_point"]["height"], "3 mm", "{r}");
    // examples/thin-300um.json, loaded: α = 2·atan(40 µm / 300 µm).
    assert_eq!(r["loaded"]["pitch"], "41 um", "{r}");
    let thin = 2.0 * (0.040f64 / 0.3).atan().to_degrees();
    assert!(
        (r["loaded"]["alpha_deg"].as_f64().unwrap() - thin).abs() < 1e-6,
        "{r}"
    );
    assert_eq!(r["external_requests"], serde_json::json!([]));
    for shot in [
        "01-loaded",
        "02-inline-error",
        "03-edited",
        "04-built",
        "05-explore",
    ] {
        let p = artefacts.join(format!("{shot}.png"));
        let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!(&bytes[1..4], b"PNG", "{shot}");
    }

    // The downloaded STL, judged by trimesh: the 60 mm plate with H = 8 mm keeps its
    // 35 × 35 holes of 0.8 mm, so genus 1225 and volume (60² − 1225·0.8²)·8 mm³.
    let stl = r["stl"].as_str().unwrap();
    let holes = 35 * 35;
    let volume = (60.0 * 60.0 - holes as f64 * 0.8 * 0.8) * 8.0;
    let check = Command::new(python)
        .args([
            "-c",
            "import sys, trimesh\n\
             m = trimesh.load(sys.argv[1], force='mesh')\n\
             print(m.is_watertight, m.is_winding_consistent, m.is_volume, m.euler_number, repr(float(m.volume)))",
            stl,
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&check.stdout);
    assert!(
        check.status.success(),
        "trimesh: {}",
        String::from_utf8_lossy(&check.stderr)
    );
    let f: Vec<&str> = text.split_whitespace().collect();
    assert_eq!(&f[..3], ["True", "True", "True"], "trimesh: {text}");
    assert_eq!(f[3].parse::<i64>().unwrap(), 2 - 2 * holes, "{text}");
    let v: f64 = f[4].parse().unwrap();
    assert!((v - volume).abs() / volume < 1e-5, "{v} vs {volume}");
}
