//! Safe at any size and under any interruption (issue 14), through the real binary:
//! preflight and the output limit, `--dry-run`, signals, stale temporary files, concurrent
//! builds into one folder, closed pipes and `--out` naming a file.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn soller() -> Command {
    Command::new(env!("CARGO_BIN_EXE_soller"))
}

fn write(dir: &Path, name: &str, json: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, json).unwrap();
    p
}

/// A square-lattice plate of `side` × `side` with pitch `pitch` and wall `wall`, H 4·pitch.
fn plate(name: &str, side: &str, pitch_um: f64, wall_um: f64) -> String {
    format!(
        r#"{{"name": "{name}", "collimator": {{"height": "{h} um", "pitch": "{pitch_um} um", "wall": "{wall_um} um",
        "outline": {{"rectangle": {{"width": "{side}", "depth": "{side}"}}}}}}}}"#,
        h = 4.0 * pitch_um
    )
}

fn parts(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".part"))
                .collect()
        })
        .unwrap_or_default()
}

fn sha256(p: &Path) -> String {
    use sha2::{Digest, Sha256};
    let d = Sha256::digest(std::fs::read(p).unwrap());
    d.iter().map(|b| format!("{b:02x}")).collect()
}

#[test]
fn dry_run_gives_exact_counts_and_sizes_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    // 20 mm square, pitch 1 mm, wall 0.5 mm, default border 1 mm: 18 × 18 holes.
    let d = write(dir.path(), "d.json", &plate("dry", "20 mm", 1000.0, 500.0));
    let out = dir.path().join("o");
    let o = soller()
        .args(["build", d.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(["--format", "stl,glb", "--dry-run", "--json"])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!out.exists(), "a dry run created the output folder");
    let plan: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(plan["holes"], 324);
    // Build it for real: the plan's counts and exact sizes are what is written.
    let st = soller()
        .args(["build", d.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(["--format", "stl,glb", "--no-report"])
        .output()
        .unwrap();
    assert!(st.status.success());
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    for key in ["holes", "triangles", "vertices"] {
        assert_eq!(plan[key], summary[key], "{key}");
    }
    let t = summary["triangles"].as_u64().unwrap();
    for f in plan["files"].as_array().unwrap() {
        let path = f["path"].as_str().unwrap();
        if f["exact"] == true {
            let on_disk = std::fs::metadata(out.join(path)).unwrap().len();
            assert_eq!(f["bytes"].as_u64().unwrap(), on_disk, "{path}");
        }
        if path == "collimator.stl" {
            // Binary STL: 80-byte header, u32 count, 50 bytes per triangle.
            assert_eq!(f["bytes"].as_u64().unwrap(), 84 + 50 * t);
        }
    }
}

#[test]
fn a_design_ten_thousand_times_too_fine_is_refused_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    // The issue's mistake: "10 um" where 10 mm was meant, on a 100 mm plate: ~10⁸ holes.
    let d = write(dir.path(), "d.json", &plate("huge", "100 mm", 10.0, 2.0));
    let out = dir.path().join("o");
    let t = Instant::now();
    let o = soller()
        .args(["build", d.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(["--format", "stl"])
        .output()
        .unwrap();
    let secs = t.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("--allow-large") && err.contains("GB"), "{err}");
    assert!(parts(&out).is_empty() && !out.join("collimator.stl").exists());
    eprintln!("refused in {secs:.2} s");
    // The dry run answers with the counts: (100 − 2·1 mm border) / 10 µm = 9800 per side, and
    // exits as the build does (code 2, the same one-line refusal) after printing its plan.
    let o = soller()
        .args(["build", d.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(["--format", "stl", "--dry-run", "--json"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let dry_err = String::from_utf8_lossy(&o.stderr);
    // The free space (part of the limit) may move between the two runs; the rest is the same.
    let cut = |s: &str| s.split(" (the smallest").nth(1).map(str::to_string);
    assert_eq!(cut(&dry_err), cut(&err), "{dry_err}");
    assert!(dry_err.starts_with("error: output size = 115 GB: exceeds the output limit"));
    let o = soller()
        .args(["build", d.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(["--dry-run", "--json", "--allow-large"])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "GLB cannot hold it, with or without the limit"
    );
    let plan: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(plan["holes"], 9800 * 9800);
    // GLB cannot hold it: the plan says so, and a build asking for GLB is refused.
    let glb = plan["files"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["path"] == "collimator.glb")
        .unwrap();
    assert!(glb["refused"].as_str().unwrap().contains("u32"), "{glb}");
}

#[test]
fn absurd_sizes_are_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    for (name, outline) in [
        (
            "wide",
            r#"{"rectangle": {"width": "1e308 mm", "depth": "10 mm"}}"#,
        ),
        ("disc", r#"{"circle": {"diameter": "1e12 mm"}}"#),
    ] {
        let d = write(
            dir.path(),
            &format!("{name}.json"),
            &format!(
                r#"{{"name": "{name}", "collimator": {{"height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm", "outline": {outline}}}}}"#
            ),
        );
        let t = Instant::now();
        let o = soller()
            .args(["build", d.to_str().unwrap(), "--out"])
            .arg(dir.path().join(name))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{name}");
        assert!(t.elapsed() < Duration::from_secs(20), "{name}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

/// Starts a build of a plate large enough to be interrupted, waits until its temporary files
/// exist, sends `signal` and returns the exit code.
fn interrupt(signal: i32, out: &Path, design: &Path) -> (Option<i32>, String) {
    let child = soller()
        .args([
            "build",
            design.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--format", "stl,glb", "--no-report", "--allow-large"])
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while parts(out).is_empty() && t.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(!parts(out).is_empty(), "the build never started writing");
    // SAFETY: sending a signal to our own child.
    unsafe {
        libc::kill(child.id() as i32, signal);
    }
    let o = child.wait_with_output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn sigint_and_sigterm_remove_temporaries_and_keep_previous_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    // A small build first: the files an interrupted build must leave as they were.
    let small = write(
        dir.path(),
        "small.json",
        &plate("p", "10 mm", 1000.0, 500.0),
    );
    assert!(
        soller()
            .args([
                "build",
                small.to_str().unwrap(),
                "--out",
                out.to_str().unwrap()
            ])
            .args(["--format", "stl,glb", "--no-report"])
            .status()
            .unwrap()
            .success()
    );
    let before = sha256(&out.join("collimator.stl"));
    // ~10⁶ holes: long enough to catch in the middle.
    let big = write(dir.path(), "big.json", &plate("p", "100 mm", 100.0, 20.0));
    for (signal, code) in [(libc::SIGINT, 130), (libc::SIGTERM, 143)] {
        let (got, err) = interrupt(signal, &out, &big);
        assert_eq!(got, Some(code), "{err}");
        assert!(err.contains("interrupted; previous files kept"), "{err}");
        assert!(parts(&out).is_empty(), "left: {:?}", parts(&out));
        assert_eq!(sha256(&out.join("collimator.stl")), before);
    }
}

#[test]
fn a_killed_build_leaves_temporaries_the_next_build_removes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    std::fs::create_dir_all(&out).unwrap();
    let big = write(dir.path(), "big.json", &plate("p", "100 mm", 100.0, 20.0));
    let (code, _) = interrupt(libc::SIGKILL, &out, &big);
    assert_eq!(code, None, "SIGKILL has no exit code");
    let left = parts(&out);
    assert!(!left.is_empty(), "SIGKILL should leave its temporaries");
    // A file named like ours but owned by a running soller is left alone: our own test
    // process is not soller, so fake a running owner with a pid that is soller's.
    let mut runner = soller()
        .args(["build", big.to_str().unwrap(), "--out"])
        .arg(dir.path().join("elsewhere"))
        .args(["--format", "stl", "--no-report", "--allow-large"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let live = out.join(format!(".soller-{}-test.part", runner.id()));
    std::fs::write(&live, b"in progress").unwrap();
    let small = write(
        dir.path(),
        "small.json",
        &plate("p", "10 mm", 1000.0, 500.0),
    );
    let o = soller()
        .args([
            "build",
            small.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--format", "stl", "--no-report"])
        .output()
        .unwrap();
    let _ = runner.kill();
    let _ = runner.wait();
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no longer running"), "{err}");
    let after = parts(&out);
    assert_eq!(
        after,
        vec![live.file_name().unwrap().to_string_lossy().into_owned()],
        "only the running build's file may stay"
    );
}

#[test]
fn two_concurrent_builds_into_one_folder_leave_one_complete_set() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let a = write(dir.path(), "a.json", &plate("same", "40 mm", 200.0, 50.0));
    let b = write(dir.path(), "b.json", &plate("same", "40 mm", 250.0, 50.0));
    let spawn = |d: &Path| {
        soller()
            .args(["build", d.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .args(["--format", "stl,glb,3mf", "--no-report"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    for _ in 0..3 {
        let (ca, cb) = (spawn(&a), spawn(&b));
        assert!(ca.wait_with_output().unwrap().status.success());
        assert!(cb.wait_with_output().unwrap().status.success());
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        for f in summary["files"].as_array().unwrap() {
            let p = out.join(f["path"].as_str().unwrap());
            assert_eq!(
                f["sha256"].as_str().unwrap(),
                sha256(&p),
                "{} is not from the build summary.json describes",
                p.display()
            );
        }
        assert!(parts(&out).is_empty());
    }
}

#[test]
fn a_closed_pipe_ends_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let d = write(dir.path(), "d.json", &plate("p", "10 mm", 1000.0, 500.0));
    let mut child = soller()
        .args(["build", d.to_str().unwrap(), "--out"])
        .arg(dir.path().join("o"))
        .args(["--format", "stl,glb,3mf", "--no-report"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read one line, then close the pipe, as `| head -1` does.
    {
        use std::io::BufRead;
        let mut r = std::io::BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        r.read_line(&mut line).unwrap();
        assert!(line.starts_with("design"), "{line}");
    }
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_ne!(o.status.code(), Some(101), "{err}");
}

#[test]
fn out_naming_a_file_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let d = write(dir.path(), "d.json", &plate("p", "10 mm", 1000.0, 500.0));
    let file = write(dir.path(), "not-a-folder", "x");
    for cmd in ["build", "report", "lc"] {
        let o = soller()
            .args([cmd, d.to_str().unwrap(), "--out", file.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        if cmd == "lc" {
            // No lc section: refused first for that, still exit 2.
            assert_eq!(o.status.code(), Some(2), "{err}");
            continue;
        }
        assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
        assert!(err.starts_with("error: --out"), "{cmd}: {err}");
    }
}

#[test]
fn a_bare_wavelength_is_suggested_in_nanometres() {
    let o = soller()
        .args([
            "optics", "--height", "6 mm", "--pitch", "1.6 mm", "--wall", "0.8 mm",
        ])
        .args(["--wavelength", "550"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("\"550 nm\""), "{err}");
}

#[test]
fn the_paper_prototype_given_by_its_rounded_angle_is_at_polyjets_limit_not_below() {
    // α = 15.19° and H = 6 mm, w = 1.6 mm give g = 1.6 − 2·6·tan(7.595°) = 0.79996 mm: 38 nm
    // under PolyJet's 0.8 mm minimum wall, which is the rounding of the input angle.
    let dir = tempfile::tempdir().unwrap();
    let d = write(
        dir.path(),
        "p.json",
        r#"{"name": "p", "collimator": {"alpha": "15.19 deg", "height": "6 mm", "pitch": "1.6 mm",
            "outline": {"rectangle": {"width": "60 mm", "depth": "60 mm"}}}}"#,
    );
    let design = soller::design::load(&d).unwrap();
    let g = design.collimator.wall;
    assert!(g < 0.8 && (0.8 - g) < 5e-5, "{g}");
    let r = design.fab_report();
    let p = r.get(soller::fab::Preset::Polyjet).unwrap();
    let wall = p
        .checks
        .iter()
        .find(|c| c.field == "collimator.wall")
        .unwrap();
    assert!(wall.pass, "{}", wall.message);
    assert!(wall.message.contains("at the minimum"), "{}", wall.message);
    // A wall 1 % under the limit still fails.
    let mut c = design.collimator.clone();
    c.wall = 0.792;
    let r = soller::fab::check(&c, None, &Default::default());
    let p = r.get(soller::fab::Preset::Polyjet).unwrap();
    assert!(
        !p.checks
            .iter()
            .find(|c| c.field == "collimator.wall")
            .unwrap()
            .pass
    );
}

#[test]
fn schema_and_report_take_json() {
    let o = soller().args(["schema", "--json"]).output().unwrap();
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["title"], "soller design");
    let dir = tempfile::tempdir().unwrap();
    let d = write(dir.path(), "d.json", &plate("r", "10 mm", 1000.0, 500.0));
    let o = soller()
        .args(["report", d.to_str().unwrap(), "--json", "--out"])
        .arg(dir.path().join("o"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let files = v["files"].as_array().unwrap();
    assert!(
        files
            .iter()
            .any(|f| f.as_str().unwrap().ends_with("report.html"))
    );
    for f in files {
        assert!(Path::new(f.as_str().unwrap()).is_file(), "{f}");
    }
}

/// Issue 19: "1.6 um" where 1.6 mm was meant, on a 60 mm plate (35000² = 1.225·10⁹ holes), is
/// refused in one line naming the hole count and hinting at the unit, by the closed-form
/// bound on the vertices (2·S per hole), before any per-hole work; the dry run refuses alike.
/// It used to name only "vertex count (u32 indices) = 12250440002".
#[test]
fn a_pitch_in_um_is_refused_naming_the_holes_and_the_unit() {
    let dir = tempfile::tempdir().unwrap();
    let d = write(
        dir.path(),
        "um.json",
        r#"{"name": "um", "collimator": {"height": "6 mm", "pitch": "1.6 um", "wall": "0.8 um",
        "outline": {"rectangle": {"width": "60 mm", "depth": "60 mm"}}, "border": "2 mm"}}"#,
    );
    let out = dir.path().join("o");
    for dry in [false, true] {
        let mut c = soller();
        c.args(["build", d.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        if dry {
            c.arg("--dry-run");
        }
        let o = c.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "dry {dry}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("1225000000 holes"), "{err}");
        assert!(err.contains("a pitch in um where mm was meant?"), "{err}");
        assert!(err.contains("4294967295"), "{err}");
        assert!(!out.exists() || parts(&out).is_empty());
        assert!(!out.join("collimator.stl").exists());
    }
}

/// Issue 19: a 1 m plate at 50 µm (3.97·10⁸ holes, whose vertices still fit u32) is refused
/// by the formats' limits naming the holes; the rim's constraints and rim holes are collected
/// from the rows' boundary cells only, so the refusal costs the rim, not the holes (measured
/// by hand: 8.8 s before, 3.0 s after on the loaded 2-core machine; no timing is asserted).
#[test]
fn a_one_metre_plate_at_fifty_micrometres_is_refused_naming_the_holes() {
    let dir = tempfile::tempdir().unwrap();
    let d = write(
        dir.path(),
        "m.json",
        r#"{"name": "m", "collimator": {"height": "6 mm", "pitch": "50 um", "wall": "20 um",
        "outline": {"rectangle": {"width": "1000 mm", "depth": "1000 mm"}}, "border": "2 mm"}}"#,
    );
    let out = dir.path().join("o");
    let o = soller()
        .args(["build", d.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(["--dry-run", "--format", "stl"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    // (1000 − 4 − 0.03) / 0.05 + 1 = 19920 per side.
    assert!(err.contains("396806400 holes"), "{err}");
    assert!(err.contains("triangle count (u32)"), "{err}");
}
