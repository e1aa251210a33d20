//! Issue 19: `soller build --dry-run` sizes agree with what the build writes. For every
//! shipped example (camera off) and every format it can be written in, each planned file is
//! within ±25 % of the file written (the figures as one entry, `figures/*.svg`) and the total
//! within ±10 %; every written file was planned, every planned file written. The 3MF bound
//! (the uncompressed XML) was 10–12× the deflated file and the report 6–7× the written one, so
//! these comparisons failed before the estimates were rebuilt on their real drivers.
//!
//! One test per example, so that they run in parallel. In a debug build a format whose files
//! exceed 30 MB on an example is left out of that example (see [`DEBUG_FORMAT_BUDGET`]); the
//! release run (`cargo test --release --test dry_run_sizes`) compares everything, some GB of
//! STEP and meshes, and the 10⁵-hole plates.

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

/// In a debug build (the CI's), a format whose files would exceed this many bytes for one
/// example is left out of that example's comparison (and named on stderr): writing the
/// clinical LEHR's 620 MB single-solid STEP in debug took some 100 s. Every format is still
/// compared on every example where it is smaller, the lithography formats on a small plate
/// below, and everything at full size in the release run
/// (`cargo test --release --test dry_run_sizes`).
const DEBUG_FORMAT_BUDGET: u64 = 30_000_000;

/// Whether the planned or written file `path` is one of `format`'s outputs.
fn owns(format: &str, path: &str) -> bool {
    match format {
        "stl" => path == "collimator.stl",
        "glb" => path == "collimator.glb",
        "3mf" => path == "collimator.3mf",
        "step" => path == "collimator.step",
        "step-solid" => path == "collimator-solid.step",
        "gds" => path == "collimator.gds",
        "gwl" => path.starts_with("gwl/"),
        _ => false,
    }
}

/// The dry run's plan: (path, bytes) of every file, and the total.
fn plan(design: &Path, out: &Path, args: &[&str], tag: &str) -> (BTreeMap<String, u64>, u64) {
    let mut dry_args = args.to_vec();
    dry_args.extend(["--dry-run", "--json"]);
    let (code, stdout, stderr) = soller(design, out, &dry_args);
    assert_eq!(code, Some(0), "{tag}: dry run refused: {stderr}");
    let plan: Value = serde_json::from_str(&stdout).unwrap();
    let files = plan["files"]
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
    (files, plan["total_bytes"].as_u64().unwrap())
}

/// Builds `design` with `formats` (and `extra` flags), dry and for real, and compares; returns
/// the report lines. Panics naming every file out of tolerance. In a debug build the formats
/// over [`DEBUG_FORMAT_BUDGET`] are left out (the smallest format is always kept).
fn compare(dir: &Path, design: &Path, formats: &str, extra: &[&str]) -> Vec<String> {
    let tag = format!(
        "{}-{}",
        design.file_stem().unwrap().to_string_lossy(),
        formats.replace(',', "-")
    );
    let out = dir.join(&tag);
    let mut lines = Vec::new();
    let mut kept: Vec<&str> = formats.split(',').collect();
    if cfg!(debug_assertions) {
        let mut args = vec!["--format", formats];
        args.extend_from_slice(extra);
        let (files, _) = plan(design, &out, &args, &tag);
        let size = |f: &str| -> u64 {
            files
                .iter()
                .filter(|(p, _)| owns(f, p))
                .map(|(_, b)| b)
                .sum()
        };
        let smallest = kept.iter().copied().min_by_key(|f| size(f)).unwrap();
        let (small, large): (Vec<&str>, Vec<&str>) = kept
            .iter()
            .partition(|&&f| f == smallest || size(f) <= DEBUG_FORMAT_BUDGET);
        for f in &large {
            lines.push(format!(
                "{tag}: {f} left out in debug (planned {} B > {DEBUG_FORMAT_BUDGET} B)",
                size(f)
            ));
        }
        kept = small;
    }
    let kept = kept.join(",");
    let mut args = vec!["--format", kept.as_str()];
    args.extend_from_slice(extra);
    let (planned, planned_total) = plan(design, &out, &args, &tag);
    let (code, _, stderr) = soller(design, &out, &args);
    assert_eq!(code, Some(0), "{tag}: build failed: {stderr}");
    let real = written(&out);
    let mut bad = Vec::new();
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

/// The mesh formats and STEP (exact B-rep, the bent hexagonal disc's faceted one; the
/// sample-plate estimate above 4000 holes) with the report, then the lithography `formats`
/// where the design allows them.
fn check_example(name: &str, lithography: Option<&str>) {
    let dir = tempfile::tempdir().unwrap();
    let mut lines = compare(
        dir.path(),
        &example(name),
        "stl,glb,3mf,step,step-solid",
        &[],
    );
    if let Some(formats) = lithography {
        lines.extend(compare(dir.path(), &example(name), formats, &[]));
    }
    eprintln!("{}", lines.join("\n"));
}

/// The shipped examples, each with its lithography formats (GDSII wherever the plate is
/// flat, the two-photon job where a block holds a period). One test each, so that the test
/// harness runs them in parallel.
const EXAMPLES: [(&str, Option<&str>); 7] = [
    ("prototype", Some("gds")),
    ("thin-300um", Some("gds")),
    ("lc-camera", Some("gds")),
    ("lithography-7p5um", Some("stl,glb,3mf,step,gds,gwl")),
    ("honeycomb-disc", None),
    ("gamma-lehr", None),
    ("gamma-hegp", None),
];

macro_rules! example_test {
    ($test:ident, $i:literal) => {
        #[test]
        fn $test() {
            let (name, lithography) = EXAMPLES[$i];
            check_example(name, lithography);
        }
    };
}
example_test!(dry_run_sizes_match_for_prototype, 0);
example_test!(dry_run_sizes_match_for_thin_300um, 1);
example_test!(dry_run_sizes_match_for_lc_camera, 2);
example_test!(dry_run_sizes_match_for_lithography_7p5um, 3);
example_test!(dry_run_sizes_match_for_honeycomb_disc, 4);
example_test!(dry_run_sizes_match_for_gamma_lehr, 5);
example_test!(dry_run_sizes_match_for_gamma_hegp, 6);

/// Every shipped example has its test above.
#[test]
fn every_shipped_example_is_compared() {
    let mut names: Vec<String> =
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples"))
            .unwrap()
            .filter_map(|e| {
                let p = e.unwrap().path();
                (p.extension()? == "json")
                    .then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
            })
            .collect();
    names.sort();
    let mut listed: Vec<String> = EXAMPLES.iter().map(|(n, _)| n.to_string()).collect();
    listed.sort();
    assert_eq!(names, listed, "add the new example to EXAMPLES");
}

/// The two-photon job (GWL) and GDSII on a lithography plate small enough for a debug build
/// (the shipped 0.4 mm example's GWL is 120 MB): a 0.12 mm square of the same design.
#[test]
fn dry_run_sizes_match_for_a_small_lithography_plate() {
    let dir = tempfile::tempdir().unwrap();
    let json = std::fs::read_to_string(example("lithography-7p5um"))
        .unwrap()
        .replace("\"0.4 mm\"", "\"0.12 mm\"");
    assert!(json.contains("0.12 mm"), "the example's outline changed");
    let d = dir.path().join("lithography-small.json");
    std::fs::write(&d, json).unwrap();
    let lines = compare(dir.path(), &d, "gds,gwl", &[]);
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
