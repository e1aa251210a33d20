//! Issue 19: `soller build --dry-run` sizes agree with what the build writes. For every
//! shipped example (camera off) and every format it can be written in, each planned file is
//! within ±25 % of the file written (the figures as one entry, `figures/*.svg`) and the total
//! within ±10 %; every written file was planned, every planned file written. The 3MF bound
//! (the uncompressed XML) was 10–12× the deflated file and the report 6–7× the written one, so
//! these comparisons failed before the estimates were rebuilt on their real drivers.
//!
//! Run in release (`cargo test --release --test dry_run_sizes`): the examples write some
//! hundred MB of STEP and meshes.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use serde_json::Value;

/// Runs `soller build` on `design` into `out` with `args`; returns (exit code, stdout, stderr).
fn soller(design: &Path, out: &Path, args: &[&str]) -> (Option<i32>, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_soller"))
        .arg("build")
        .arg(design)
        .arg("--out")
        .arg(out)
        .args(["--no-camera", "--quiet"])
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Every file under `dir`, by path relative to it, the figures summed as `figures/*.svg`.
fn written(dir: &Path) -> BTreeMap<String, u64> {
    let mut m = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let e = e.unwrap();
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let rel = p
                .strip_prefix(dir)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            let key = if rel.starts_with("figures/") {
                "figures/*.svg".to_string()
            } else {
                rel
            };
            *m.entry(key).or_insert(0) += e.metadata().unwrap().len();
        }
    }
    m
}

/// Builds `design` with `formats` (and `extra` flags), dry and for real, and compares; returns
/// the report lines. Panics naming every file out of tolerance.
fn compare(dir: &Path, design: &Path, formats: &str, extra: &[&str]) -> Vec<String> {
    let tag = format!(
        "{}-{}",
        design.file_stem().unwrap().to_string_lossy(),
        formats.replace(',', "-")
    );
    let out = dir.join(&tag);
    let mut args = vec!["--format", formats];
    args.extend_from_slice(extra);
    let mut dry_args = args.clone();
    dry_args.extend(["--dry-run", "--json"]);
    let (code, stdout, stderr) = soller(design, &out, &dry_args);
    assert_eq!(code, Some(0), "{tag}: dry run refused: {stderr}");
    let plan: Value = serde_json::from_str(&stdout).unwrap();
    let (code, _, stderr) = soller(design, &out, &args);
    assert_eq!(code, Some(0), "{tag}: build failed: {stderr}");
    let real = written(&out);
    let planned: BTreeMap<String, u64> = plan["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["path"].as_str().unwrap().to_string(),
                f["bytes"].as_u64().unwrap(),
            )
        })
        .collect();
    let mut bad = Vec::new();
    let mut lines = Vec::new();
    for (path, &bytes) in &real {
        let Some(&est) = planned.get(path) else {
            bad.push(format!("{path}: written ({bytes} B), not planned"));
            continue;
        };
        let ratio = est as f64 / bytes as f64;
        lines.push(format!(
            "{tag}: {path}: planned {est} written {bytes} ({ratio:.3})"
        ));
        if !(0.75..=1.25).contains(&ratio) {
            bad.push(format!(
                "{path}: planned {est} B, written {bytes} B (ratio {ratio:.3})"
            ));
        }
    }
    for path in planned.keys() {
        if !real.contains_key(path) {
            bad.push(format!("{path}: planned, not written"));
        }
    }
    let total: u64 = real.values().sum();
    let planned_total = plan["total_bytes"].as_u64().unwrap();
    let ratio = planned_total as f64 / total as f64;
    lines.push(format!(
        "{tag}: total planned {planned_total} written {total} ({ratio:.3})"
    ));
    if !(0.9..=1.1).contains(&ratio) {
        bad.push(format!(
            "total: planned {planned_total} B, written {total} B (ratio {ratio:.3})"
        ));
    }
    assert!(bad.is_empty(), "{tag}:\n{}", bad.join("\n"));
    std::fs::remove_dir_all(&out).unwrap();
    lines
}

fn example(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(format!("{name}.json"))
}

/// Every shipped example with the mesh formats and STEP (exact B-rep, the bent hexagonal
/// disc's faceted one; the sample-plate estimate above 4000 holes), and the lithography
/// formats where the design allows them; with the report.
#[test]
fn dry_run_sizes_match_the_written_files_for_every_example() {
    let dir = tempfile::tempdir().unwrap();
    let names: Vec<String> =
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples"))
            .unwrap()
            .filter_map(|e| {
                let p = e.unwrap().path();
                (p.extension()? == "json")
                    .then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
            })
            .collect();
    assert!(names.len() >= 5, "{names:?}");
    let mut lines = Vec::new();
    for name in &names {
        lines.extend(compare(
            dir.path(),
            &example(name),
            "stl,glb,3mf,step,step-solid",
            &[],
        ));
    }
    // GDSII wherever the plate is flat, the two-photon job where a block holds a period.
    for (name, formats) in [
        ("prototype", "gds"),
        ("thin-300um", "gds"),
        ("lc-camera", "gds"),
        ("lithography-7p5um", "stl,glb,3mf,step,gds,gwl"),
    ] {
        lines.extend(compare(dir.path(), &example(name), formats, &[]));
    }
    eprintln!("{}", lines.join("\n"));
}

/// A plate of about 10⁵ holes (square in a rectangle, hexagonal in a disc), where the 3MF
/// estimate extrapolates from its sample and the ids have more digits than the sample's, and
/// the STEP assembly holds one row product (square) or some two hundred (the disc).
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "writes ~10⁵-hole meshes: run with cargo test --release"
)]
fn dry_run_sizes_match_for_a_hundred_thousand_holes() {
    let dir = tempfile::tempdir().unwrap();
    let mut lines = Vec::new();
    for (name, lattice, outline) in [
        (
            "sq-100k",
            "square",
            r#"{"rectangle": {"width": "130 mm", "depth": "125 mm"}}"#,
        ),
        (
            "hex-100k",
            "hexagonal",
            r#"{"circle": {"diameter": "150 mm"}}"#,
        ),
    ] {
        let d = dir.path().join(format!("{name}.json"));
        std::fs::write(
            &d,
            format!(
                r#"{{"name": "{name}", "collimator": {{"height": "3 mm", "pitch": "0.4 mm",
                "wall": "0.1 mm", "lattice": "{lattice}", "outline": {outline},
                "border": "1 mm"}}}}"#
            ),
        )
        .unwrap();
        lines.extend(compare(
            dir.path(),
            &d,
            "stl,glb,3mf,step",
            &["--no-report"],
        ));
    }
    eprintln!("{}", lines.join("\n"));
}
