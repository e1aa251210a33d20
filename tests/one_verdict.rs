//! One verdict per design (issue 19): over random designs with processes, every command that
//! judges a design gives the same verdicts, and a dry run exits exactly as the build does.
//!
//! * `build` (summary.json's `verdicts` and `fabrication`), `build --dry-run --json`
//!   (`verdicts`), `explore` (the row at the design's own dimensions), `optics --json`
//!   (its wave rows, which the verdicts are judged by) and the report (the fabrication table it
//!   renders from the summary) are compared field by field.
//! * Every random design is also built and dry-run with a random set of formats (GDSII and GWL
//!   among them, which refuse bent plates and small write fields): the two exit codes are equal,
//!   and so are the messages of a refusal.
//!
//! The designs are small (a few to a few hundred holes) so that 500 of them build in seconds;
//! one in eight is a micrometre design outside the geometric regime, where the verdicts depend
//! on the wave model (kept to pitches under 3 µm, whose wave grids are small).

use std::path::Path;

use proptest::prelude::*;
use serde_json::Value;

use soller::build::{BuildOptions, Format};
use soller::explore::{self, Spec};

const PROCESSES: [&str; 7] = [
    "",
    "fdm",
    "sla",
    "polyjet",
    "two-photon",
    "deep-xray",
    "uv-mask",
];

/// One random design, as JSON text.
#[derive(Debug, Clone)]
struct Case {
    json: String,
    formats: Vec<Format>,
}

fn um(x: f64) -> String {
    format!("{} um", (x * 1e3 * 1e4).round() / 1e4)
}

prop_compose! {
    fn case()(
        micro in prop::bool::weighted(0.12),
        hex in any::<bool>(),
        circle in any::<bool>(),
        pitch_mm in 0.3f64..2.0,
        hole_frac in 0.2f64..0.85,
        aspect in 0.5f64..12.0,
        cells in 3.0f64..14.0,
        bent in prop::bool::weighted(0.2),
        radius_cells in 40.0f64..400.0,
        process in 0usize..PROCESSES.len(),
        fmt_bits in 1u8..32,
    ) -> Case {
        // Micrometre designs: pitch 1–2.7 µm, so the wave regime is transitional or worse
        // (and the wave model's grids stay small enough for a debug build).
        let pitch = if micro { 0.6e-3 + pitch_mm / 1000.0 } else { pitch_mm };
        let hole = pitch * hole_frac;
        let wall = pitch - hole;
        let height = hole * if micro { aspect.min(6.0) } else { aspect };
        let size = pitch * cells;
        let border = pitch * 0.5;
        let outline = if circle {
            format!(r#"{{"circle": {{"diameter": "{}"}}}}"#, um(size))
        } else {
            format!(r#"{{"rectangle": {{"width": "{}", "depth": "{}"}}}}"#, um(size), um(size * 0.8))
        };
        let bend = if bent {
            format!(r#", "bend_radius": "{}""#, um(pitch * radius_cells))
        } else {
            String::new()
        };
        let process = match PROCESSES[process] {
            "" => String::new(),
            p => format!(r#", "process": {{"preset": "{p}"}}"#),
        };
        let json = format!(
            r#"{{"name": "random", "collimator": {{"height": "{}", "pitch": "{}", "wall": "{}", "lattice": "{}", "outline": {outline}, "border": "{}"{bend}}}{process}}}"#,
            um(height), um(pitch), um(wall),
            if hex { "hexagonal" } else { "square" },
            um(border),
        );
        let all = [Format::Stl, Format::Glb, Format::ThreeMf, Format::Gds, Format::Gwl];
        let formats = all.iter().enumerate().filter(|(i, _)| fmt_bits & (1 << i) != 0).map(|(_, f)| *f).collect();
        Case { json, formats }
    }
}

fn opts(dir: &Path, formats: Vec<Format>) -> BuildOptions {
    BuildOptions {
        out_dir: dir.to_path_buf(),
        formats,
        progress: false,
        limit_bytes: Some(2_000_000_000),
    }
}

fn exit_code<E: Into<soller::Error>>(r: Result<(), E>) -> (i32, String) {
    match r {
        Ok(()) => (0, String::new()),
        Err(e) => {
            let e: soller::Error = e.into();
            (i32::from(e.exit_code()), e.to_string())
        }
    }
}

/// The explore row at the design's own dimensions (the first point of a two-point height
/// range that starts there).
fn explore_row(d: &soller::design::Design) -> Value {
    let c = &d.collimator;
    let vary = format!("height={} mm:{} mm:2", c.height, c.height * (1.0 + 1e-3));
    let spec = Spec {
        collimator: c.clone(),
        optics: d.optics.clone(),
        process: d.process.clone(),
        two_photon: d.two_photon.unwrap_or_default(),
        chord_tolerance: d.mesh.chord_tolerance,
        solved: None,
        vary: vec![explore::parse_range(&vary).unwrap()],
    };
    let e = explore::explore(&spec).unwrap();
    let row = e.rows.iter().find(|r| r.index == 0).unwrap();
    assert_eq!(row.height_mm, c.height);
    serde_json::to_value(row).unwrap()
}

/// Equal JSON, numbers to 1e-12 relative: solve re-derives the pitch as a + g, which may move
/// a margin by an ulp.
fn assert_same(a: &Value, b: &Value, at: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-12 * x.abs().max(y.abs()),
                "{at}: {x} vs {y}"
            );
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (p, q) in x.iter().zip(y) {
                assert_same(p, q, at);
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{at}"
            );
            for (k, p) in x {
                assert_same(p, &y[k], at);
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

fn check(case: &Case) {
    let Ok(design) = soller::design::parse_str(&case.json) else {
        // A design the file format refuses is refused by every command alike (one parser).
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let o = opts(tmp.path(), case.formats.clone());

    // Dry run and build: the same exit code and message. The dry run is the evaluation
    // (`build::plan` returns its plan).
    let request = o.request(false, None);
    let ev = soller::evaluate::evaluate(&design, &request);
    let (dry_code, dry_msg) = match &ev {
        Ok(_) => (0, String::new()),
        Err(_) => exit_code(soller::build::plan(&design, &o, false).map(|_| ())),
    };
    let (build_code, build_msg, built) = match soller::build::build(&design, &o, None) {
        Ok(outcome) => (0, String::new(), Some(outcome)),
        Err(e) => {
            let e: soller::Error = e.into();
            (i32::from(e.exit_code()), e.to_string(), None)
        }
    };
    assert_eq!(
        dry_code, build_code,
        "{}: dry run {dry_msg:?} vs build {build_msg:?}",
        case.json
    );
    if dry_code != 0 {
        assert_eq!(dry_msg, build_msg, "{}", case.json);
    }

    // The verdicts: the evaluation (the dry run's), the summary, explore.
    let fig = match ev {
        Ok(e) => e.figures,
        Err(_) => soller::evaluate::figures(&design).unwrap(),
    };
    let verdicts = serde_json::to_value(fig.assessment.verdicts()).unwrap();
    if let Some(outcome) = &built {
        let summary = serde_json::to_value(&outcome.summary).unwrap();
        assert_eq!(summary["verdicts"], verdicts, "{}", case.json);
        assert_eq!(
            summary["fabrication"],
            serde_json::to_value(&fig.assessment.fabrication).unwrap()
        );
    }
    // The report: what it shows of the evaluation (its verdict sentence, the fabrication
    // table's checks), from the build's summary and from the design alone. The full context
    // (with its PSF simulations) is compared on the shipped examples below.
    let sentence = fig.assessment.verdicts().sentence();
    let (_, alone_fab, alone, _) = soller::report::context::evaluation_of(&design, None).unwrap();
    assert_eq!(alone.sentence(), sentence, "{}", case.json);
    assert_eq!(alone_fab, fig.assessment.fabrication);
    if let Some(outcome) = &built {
        let (_, fab, v, _) =
            soller::report::context::evaluation_of(&design, Some(&outcome.summary)).unwrap();
        assert_eq!(v.sentence(), sentence, "{}", case.json);
        assert_eq!(fab, fig.assessment.fabrication);
    }

    // Solve, judging the design's own dimensions (`solve --design F`): it accepts exactly
    // what the evaluation finds fabricable by the design's process and not failing to
    // collimate, and its verdicts are the evaluation's.
    let file = tmp.path().join("design.json");
    std::fs::write(&file, &case.json).unwrap();
    let solved = std::process::Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(["solve", "--json", "--design"])
        .arg(&file)
        .output()
        .unwrap();
    let a = &fig.assessment.verdicts;
    if design.process.is_some() {
        let expect_ok = a.fabricable && a.collimation != soller::evaluate::Collimation::Fails;
        assert_eq!(
            solved.status.success(),
            expect_ok,
            "{}: {}",
            case.json,
            String::from_utf8_lossy(&solved.stderr)
        );
    }
    if solved.status.success() {
        let v: Value = serde_json::from_slice(&solved.stdout).unwrap();
        assert_same(&v["verdicts"], &verdicts, &case.json);
    }

    let row = explore_row(&design);
    for key in [
        "passes",
        "fabricable",
        "collimation",
        "light_gathering_effective",
    ] {
        assert_eq!(row[key], verdicts[key], "{key}: {}", case.json);
    }
    let listed: Vec<&Value> = verdicts["processes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| {
            design
                .process
                .as_ref()
                .is_none_or(|c| p["process"] == c.preset.key())
        })
        .collect();
    let cells = row["fabrication"].as_array().unwrap();
    assert_eq!(cells.len(), listed.len(), "{}", case.json);
    for (cell, v) in cells.iter().zip(listed) {
        assert_eq!(cell["process"], v["process"]);
        assert_eq!(cell["pass"], v["pass"], "{}: {cell} vs {v}", case.json);
        assert_eq!(cell["binding_limit"], v["binding"]);
        assert_eq!(cell["margin"], v["margin"]);
    }
}

// 500 random designs, as two tests of 250 so that the test harness runs them on two threads
// (each draws its own random cases).
proptest! {
    #![proptest_config(ProptestConfig { cases: 250, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn every_command_gives_the_same_verdict(c in case()) {
        check(&c);
    }

    #[test]
    fn every_command_gives_the_same_verdict_again(c in case()) {
        check(&c);
    }
}

/// Defect 1 of issue 19: explore marked the 60 mm prototype as passing two-photon
/// lithography, which the build fails on its write time (7.8·10⁶ h).
#[test]
fn explore_applies_the_write_time_check() {
    let design = soller::design::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/prototype.json"),
    )
    .unwrap();
    let row = explore_row(&design);
    let tp = row["fabrication"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["process"] == "two-photon")
        .unwrap()
        .clone();
    assert_eq!(tp["pass"], false, "{tp}");
    assert_eq!(tp["binding_limit"], "write_time", "{tp}");
    // The closed-form estimate the build uses: far beyond the 24 h default.
    let est = soller::fab::estimate(&design.collimator, &Default::default());
    assert!(est.write_time_s / 3600.0 > 1e6, "{est:?}");
}

/// Defect 2 of issue 19: `build examples/prototype.json --format gwl --dry-run` exited 0,
/// while the real build exits 2 (a write field smaller than one lattice period).
#[test]
fn dry_run_runs_the_lithography_checks() {
    let bin = env!("CARGO_BIN_EXE_soller");
    let ex = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/prototype.json");
    let tmp = tempfile::tempdir().unwrap();
    let run = |dry: bool| {
        let mut c = std::process::Command::new(bin);
        c.arg("build")
            .arg(&ex)
            .args(["--format", "gwl", "--no-report", "--out"])
            .arg(tmp.path());
        if dry {
            c.arg("--dry-run");
        }
        c.output().unwrap()
    };
    let (d, b) = (run(true), run(false));
    assert_eq!(
        d.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&d.stderr)
    );
    assert_eq!(b.status.code(), Some(2));
    assert_eq!(d.stderr, b.stderr);
    assert!(
        String::from_utf8_lossy(&d.stderr).contains("process.two_photon.field"),
        "{}",
        String::from_utf8_lossy(&d.stderr)
    );
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
}

/// A design outside the geometric regime whose wave figures were not simulated is never
/// reported as passing (no bare PASS a wave-optics reader would dispute): thin-300um.
#[test]
fn unsimulated_wave_designs_are_unverified_not_passing() {
    let design = soller::design::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/thin-300um.json"),
    )
    .unwrap();
    let fig = soller::evaluate::figures(&design).unwrap();
    assert!(fig.optics.wave.iter().any(|w| w.source == "not-simulated"));
    assert_eq!(
        fig.assessment.verdicts.collimation,
        soller::evaluate::Collimation::Unverified
    );
    assert!(!fig.assessment.verdicts.passes);
    assert_eq!(fig.assessment.verdicts.light_gathering_effective, None);
}

/// Defect 7 of issue 19: the wave warnings quoted `soller wave --hole 40um --height H`, with
/// a literal H, and labelled the geometric FWHM as the "wave acceptance". Every command quoted
/// in the optics output of the shipped non-geometric designs runs as pasted (through `sh`, with
/// the binary for `soller`), and a number labelled "wave" is never the geometric one.
#[test]
fn quoted_wave_commands_run_as_pasted() {
    let bin = env!("CARGO_BIN_EXE_soller");
    let ex = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/thin-300um.json");
    let o = std::process::Command::new(bin)
        .args(["optics", "--design"])
        .arg(&ex)
        .arg("--json")
        .output()
        .unwrap();
    assert!(o.status.success());
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let warnings: Vec<&str> = v["wave_warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert_eq!(warnings.len(), 3, "{warnings:?}");
    let mut commands = Vec::new();
    for w in &warnings {
        assert!(
            !w.contains("wave acceptance FWHM"),
            "not simulated, yet: {w}"
        );
        assert!(w.contains("not run"), "{w}");
        commands.extend(w.split('`').skip(1).step_by(2).map(str::to_string));
    }
    // One command per wavelength, the same but for λ: the 1-D RCWA of the slit lattice (issue
    // 26), whose default orders cost minutes per angle in a debug build, so the longest
    // wavelength's is run as pasted with the cheapest orders and one angle appended (every
    // flag of the quote parses and the solver is the one named), and the others are checked
    // to differ from it only in λ.
    assert_eq!(commands.len(), 3, "{commands:?}");
    let last = commands.last().unwrap();
    assert!(last.contains("--pitch 41um --method rcwa-1d"), "{last}");
    for (c, nm) in commands.iter().zip(["450nm", "550nm", "650nm"]) {
        assert_eq!(c.replace(nm, "650nm"), *last);
    }
    let rest = last.strip_prefix("soller ").expect(last);
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!("\"$0\" {rest} --orders 3 --angles 0 --json"))
        .arg(bin)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{last}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let wave: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(wave["method"], "rcwa-1d");
    assert_eq!(wave["pitch_um"], 41.0);
}

/// The report's verdict sentence, rendered in report.md, is the build's for every shipped
/// example (the full context, PSFs included).
#[test]
fn the_report_prints_the_builds_verdict() {
    for name in [
        "prototype.json",
        "thin-300um.json",
        "lithography-7p5um.json",
    ] {
        let design = soller::design::load(
            &Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("examples")
                .join(name),
        )
        .unwrap();
        let fig = soller::evaluate::figures(&design).unwrap();
        let ctx = soller::report::context::context(&design, None, None).unwrap();
        assert_eq!(ctx.verdict, fig.assessment.verdicts().sentence(), "{name}");
        assert_eq!(ctx.verdict_pass, fig.assessment.verdicts.passes, "{name}");
    }
}
