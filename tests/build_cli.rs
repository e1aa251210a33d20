//! `soller build` through the real binary: outputs, bad input, atomicity, determinism.

use std::path::Path;
use std::process::Command;

fn soller() -> Command {
    Command::new(env!("CARGO_BIN_EXE_soller"))
}

fn write(dir: &Path, name: &str, json: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, json).expect("write design");
    p
}

fn design(name: &str, outline: &str, border: &str) -> String {
    format!(
        r#"{{"name": "{name}", "collimator": {{"height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
        "lattice": "square", "outline": {outline}, "border": "{border}"}}}}"#
    )
}

fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(p).expect("read")).expect("json")
}

#[test]
fn build_writes_every_file_with_summary_keys() {
    let dir = tempfile::tempdir().unwrap();
    let d = write(
        dir.path(),
        "d.json",
        &design(
            "t",
            r#"{"rectangle": {"width": "20 mm", "depth": "12 mm"}}"#,
            "1 mm",
        ),
    );
    let out = dir.path().join("o");
    let st = soller()
        .arg("build")
        .arg(&d)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    for f in [
        "collimator.stl",
        "collimator.glb",
        "design.json",
        "summary.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let s = read_json(&out.join("summary.json"));
    // 20 × 12 mm, border 1 mm, a = 0.8, w = 1.6: 11 × 6 holes (floor((L − 2b − a)/w) + 1).
    assert_eq!(s["holes"], 66);
    assert_eq!(s["genus"], 66);
    let v = s["volume_mm3"].as_f64().unwrap();
    let expected = (20.0 * 12.0 - 66.0 * 0.64) * 6.0;
    assert!((v - expected).abs() < 1e-9 * expected, "{v} vs {expected}");
    assert_eq!(s["analytic_volume_mm3"].as_f64().unwrap(), expected);
    assert_eq!(
        s["bbox_mm"],
        serde_json::json!([[-10.0, -6.0, 0.0], [10.0, 6.0, 6.0]])
    );
    for key in ["triangles", "vertices", "files", "optics"] {
        assert!(!s[key].is_null(), "{key}");
    }
    // The listed sizes and digests are those of the files.
    for f in s["files"].as_array().unwrap() {
        let p = out.join(f["path"].as_str().unwrap());
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(f["bytes"].as_u64().unwrap(), bytes.len() as u64);
        assert!(f["unit"].is_string() && f["sha256"].as_str().unwrap().len() == 64);
    }
    // STL: 84 + 50 bytes per triangle.
    let stl = std::fs::metadata(out.join("collimator.stl")).unwrap().len();
    assert_eq!(stl, 84 + 50 * s["triangles"].as_u64().unwrap());
    // --format picks a subset.
    let out2 = dir.path().join("o2");
    let st = soller()
        .arg("build")
        .arg(&d)
        .args(["--format", "glb"])
        .arg("--out")
        .arg(&out2)
        .output()
        .unwrap();
    assert!(st.status.success());
    assert!(out2.join("collimator.glb").is_file() && !out2.join("collimator.stl").exists());
}

#[test]
fn same_design_gives_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = write(
        dir.path(),
        "d.json",
        &design("t", r#"{"circle": {"diameter": "21 mm"}}"#, "0.7 mm"),
    );
    let mut digests = Vec::new();
    for k in 0..2 {
        let out = dir.path().join(format!("o{k}"));
        let st = soller()
            .arg("build")
            .arg(&d)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(st.status.success());
        let files: Vec<Vec<u8>> = [
            "collimator.stl",
            "collimator.glb",
            "design.json",
            "summary.json",
        ]
        .iter()
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .collect();
        digests.push(files);
    }
    assert!(digests[0] == digests[1], "two builds of one design differ");
}

fn expect_refusal(json: &str, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let d = write(dir.path(), "d.json", json);
    let out = dir.path().join("o");
    let st = soller()
        .arg("build")
        .arg(&d)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(2), "stderr: {err}");
    assert!(err.contains(needle), "{needle:?} not in {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "not one line: {err}");
    // Nothing half-written: no mesh file and no temporary file left behind.
    if out.exists() {
        let left: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert!(left.is_empty(), "left behind: {left:?}");
    }
}

#[test]
fn bad_designs_exit_2_and_leave_nothing() {
    // No hole fits: 2.5 mm less two 0.9 mm borders leaves 0.7 mm < a = 0.8 mm.
    expect_refusal(
        &design(
            "t",
            r#"{"rectangle": {"width": "2.5 mm", "depth": "2.5 mm"}}"#,
            "0.9 mm",
        ),
        "no hole fits",
    );
    // Border wider than half the outline.
    expect_refusal(
        &design(
            "t",
            r#"{"rectangle": {"width": "10 mm", "depth": "4 mm"}}"#,
            "2 mm",
        ),
        "border",
    );
    // Unknown format.
    let dir = tempfile::tempdir().unwrap();
    let d = write(
        dir.path(),
        "d.json",
        &design(
            "t",
            r#"{"rectangle": {"width": "10 mm", "depth": "10 mm"}}"#,
            "1 mm",
        ),
    );
    let st = soller()
        .arg("build")
        .arg(&d)
        .args(["--format", "obj"])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&st.stderr).contains("--format"));
}

#[test]
fn a_killed_build_leaves_the_previous_files_intact() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let small = write(
        dir.path(),
        "s.json",
        &design(
            "t",
            r#"{"rectangle": {"width": "10 mm", "depth": "10 mm"}}"#,
            "1 mm",
        ),
    );
    let st = soller()
        .arg("build")
        .arg(&small)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(st.status.success());
    let before: Vec<Vec<u8>> = ["collimator.stl", "collimator.glb", "summary.json"]
        .iter()
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .collect();
    // A large build (≈ 250 000 holes), killed while it writes.
    let big = write(
        dir.path(),
        "b.json",
        &design(
            "t",
            r#"{"rectangle": {"width": "802 mm", "depth": "802 mm"}}"#,
            "1 mm",
        ),
    );
    let mut child = soller()
        .arg("build")
        .arg(&big)
        .arg("--out")
        .arg(&out)
        .spawn()
        .unwrap();
    // Wait until it has started writing a temporary file, then kill it.
    let start = std::time::Instant::now();
    loop {
        let writing = std::fs::read_dir(&out)
            .unwrap()
            .any(|e| e.unwrap().file_name().to_string_lossy().ends_with(".part"));
        if writing || start.elapsed().as_secs() > 20 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let finished_early = child.try_wait().unwrap().is_some();
    child.kill().ok();
    child.wait().ok();
    assert!(
        !finished_early,
        "the large build finished before it could be interrupted"
    );
    let after: Vec<Vec<u8>> = ["collimator.stl", "collimator.glb", "summary.json"]
        .iter()
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .collect();
    assert!(
        before == after,
        "an interrupted build changed the previous outputs"
    );
}

#[test]
fn a_bend_past_180_degrees_warns_and_still_builds() {
    let dir = tempfile::tempdir().unwrap();
    // 40 mm bent on r = 10 mm: 40/10 rad = 229°.
    let d = write(
        dir.path(),
        "d.json",
        r#"{"name": "fold", "collimator": {"height": "1 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
        "outline": {"rectangle": {"width": "40 mm", "depth": "10 mm"}}, "border": "1 mm",
        "bend_radius": "10 mm"}}"#,
    );
    let out = dir.path().join("o");
    let st = soller()
        .arg("build")
        .arg(&d)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(
        err.contains("229.2°") && err.contains("more than 180°"),
        "{err}"
    );
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["warnings"].as_array().unwrap().len(), 1);
    let angle = s["bend"]["angle_deg"].as_f64().unwrap();
    assert!((angle - 40f64.to_degrees() / 10.0).abs() < 1e-9, "{angle}");
}

#[test]
fn a_design_with_an_lc_section_builds_the_camera_stack_and_reports_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let design = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/lc-camera.json");
    // The camera simulation is tested in tests/camera_build.rs (at the paper's size it takes
    // an hour in a debug build).
    let st = soller()
        .arg("build")
        .arg(&design)
        .arg("--out")
        .arg(&out)
        .arg("--no-camera")
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let s = read_json(&out.join("summary.json"));
    // The paper: 32 apertures per edge, 27 fibres each, l = 54 × 32 × 4 = 6912 measurements.
    assert_eq!(s["lc"]["counts"]["apertures"], 128);
    assert_eq!(s["lc"]["counts"]["fibres"], 3456);
    assert_eq!(s["lc"]["counts"]["measurements"], 6912);
    for f in [
        "lc_cut.svg",
        "lc_cut.dxf",
        "lc.stl",
        "lc.glb",
        "assembly.glb",
        "transport.mtx",
        "fibres.csv",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains(r#"<section id="lc">"#) && html.contains("<td>6912</td>"));
    // Inlined, not linked: the report stays self-contained.
    assert!(!html.contains("src=\"lc_cut.svg\""));
}

/// Issue 14: every stage of a build announces itself on the progress display (drawn on a
/// terminal only), so none sits silent: each mesh writer and the validator as row bars,
/// the exact STEP, the lithography files, the LC film, the report and the final renames as
/// stage lines.
#[test]
fn every_build_stage_shows_progress() {
    use soller::build::{self, BuildOptions, Format, Progress};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let design = soller::design::load(&root.join("tests/designs/sq-litho.json")).unwrap();
    let out = tempfile::tempdir().unwrap();
    let opts = BuildOptions {
        out_dir: out.path().join("o"),
        formats: vec![Format::Stl, Format::Glb, Format::Step, Format::Gds],
        progress: false,
        limit_bytes: None,
    };
    let progress = Progress::recording();
    let report = soller::report::ReportAttachment {
        templates: Default::default(),
    };
    build::build_with(&design, &opts, Some(&report), None, &progress).unwrap();
    let stages = progress.stages();
    for want in [
        "writing collimator.stl",
        "writing collimator.glb",
        "writing collimator.step (exact B-rep)",
        "validating the mesh",
        "writing the lithography files (GDSII, GWL)",
        "report",
        "moving the files into place",
    ] {
        assert!(
            stages.iter().any(|s| s == want),
            "{want} missing: {stages:?}"
        );
    }
    // The renames come last.
    assert_eq!(
        stages.last().map(String::as_str),
        Some("moving the files into place")
    );
}

/// The same stages drawn on a real terminal (a pty from util-linux `script`), and nothing
/// of it when stderr is a pipe.
#[test]
fn progress_is_drawn_on_a_terminal_and_hidden_in_a_pipe() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let design = root.join("tests/designs/sq-litho.json");
    let dir = tempfile::tempdir().unwrap();
    let bin = env!("CARGO_BIN_EXE_soller");
    let log = dir.path().join("pty.log");
    let cmd = format!(
        "{bin} build {} --out {} --format stl,step,gds",
        design.display(),
        dir.path().join("tty").display()
    );
    let st = std::process::Command::new("script")
        .args(["-qec", &cmd])
        .arg(&log)
        .stdout(std::process::Stdio::null())
        .status()
        .expect("util-linux `script` runs the build in a pty");
    assert!(st.success());
    let drawn = String::from_utf8_lossy(&std::fs::read(&log).unwrap()).to_string();
    for want in [
        "writing collimator.stl",
        "writing collimator.step (exact B-rep)",
        "validating the mesh",
        "writing the lithography files",
        "moving the files into place",
    ] {
        assert!(drawn.contains(want), "{want} not drawn:\n{drawn}");
    }
    let o = std::process::Command::new(bin)
        .args(["build", &design.display().to_string(), "--out"])
        .arg(dir.path().join("pipe"))
        .args(["--format", "stl,step,gds"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !err.contains('\u{1b}') && !err.contains("moving the files"),
        "{err}"
    );
}
