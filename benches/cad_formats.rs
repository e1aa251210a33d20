//! Timing of the CAD and print exporters (a plain harness: `cargo bench --bench cad_formats`).
//!
//! For a flat square plate of N × N holes (pitch 1.6 mm, wall 0.8 mm, H 6 mm, border 1 mm;
//! N from `SOLLER_BENCH_N`, default 100) it measures, each as the best of three runs:
//!
//! * the exact-B-rep STEP into `io::sink()` and into a file in `target/` (target: < 2 s);
//! * for comparison, truck building the same solid (`try_attach_plane` + `tsweep`), compressing
//!   it and formatting its STEP text with `truck-stepio` (not a product path);
//! * 3MF: generation + the streaming 3MF sink into a file;
//! * the faceted-B-rep STEP of the plate's triangle mesh (what bent designs get);
//! * the exact STEP of the same plate bent to r = 200 mm (cylinders and radial planes);
//! * when `SOLLER_PYTHON` names the test venv and `SOLLER_BENCH_OCC=1`, what a user would
//!   otherwise wait for: OpenCascade (OCP) reading and transferring the exact STEP file
//!   (`tests/py/check_cad.py`, which also checks the solid and its volume to 1e-9);
//! * the instanced STEP assembly (`--format step`) into a file;
//! * when `SOLLER_PYTHON` is set, OpenCascade's stock import (`benches/occ_import.py`: CPU and
//!   wall time of `STEPControl_Reader` read + transfer, one fresh process per file, and the
//!   volume's relative error) of flat plates of `SOLLER_BENCH_OCC_SIZES` (default 30,100,300)
//!   × as many holes (border 1 mm), each as the instanced assembly and as the single solid
//!   (`--format step-solid`; only at the sizes of `SOLLER_BENCH_SOLID_SIZES`, default all), and
//!   of the bent 100 × 100 plate, with the growth exponent of the CPU time in the hole count
//!   per structure. Under `cargo test` the smoke run imports only the small plate. No time is
//!   asserted.

use std::io::{BufWriter, Write};
use std::path::Path;
use std::time::{Duration, Instant};

use soller::geometry::{Plate, PlateSpec};
use soller::io::{step, threemf};
use soller::mesh::IndexedMesh;
use soller::model::{Lattice, Outline};

fn best<T, F: FnMut() -> T>(runs: usize, mut f: F) -> (Duration, T) {
    let mut out = None;
    let mut best = Duration::MAX;
    for _ in 0..runs {
        let t = Instant::now();
        let v = f();
        best = best.min(t.elapsed());
        out = Some(v);
    }
    (best, out.expect("at least one run"))
}

fn secs(d: Duration) -> String {
    format!("{:8.3} s", d.as_secs_f64())
}

fn truck_step(plate: &Plate) -> (Duration, Duration, Duration, usize) {
    use truck_modeling::*;
    let t = Instant::now();
    let wire = |pts: &[[f64; 2]]| -> Wire {
        let vs: Vec<Vertex> = pts
            .iter()
            .map(|q| builder::vertex(Point3::new(q[0], q[1], 0.0)))
            .collect();
        (0..vs.len())
            .map(|k| builder::line(&vs[k], &vs[(k + 1) % vs.len()]))
            .collect()
    };
    let lat = plate.layout.lattice;
    let mut wires = vec![wire(plate.outline.vertices())];
    for r in &plate.layout.rows {
        for i in r.holes.0..=r.holes.1 {
            let c = lat.centre(i, r.j);
            let mut h: Vec<[f64; 2]> = (0..lat.sides())
                .map(|k| lat.polygon_vertex(c, lat.hole, k))
                .collect();
            h.reverse();
            wires.push(wire(&h));
        }
    }
    let face = builder::try_attach_plane(&wires).expect("plane");
    let solid = builder::tsweep(&face, Vector3::new(0.0, 0.0, plate.spec().height));
    let built = t.elapsed();
    let c = solid.compress();
    let compressed = t.elapsed();
    let text = truck_stepio::out::CompleteStepDisplay::new(
        truck_stepio::out::StepModel::from(&c),
        truck_stepio::out::StepHeaderDescriptor {
            time_stamp: String::new(),
            ..Default::default()
        },
    )
    .to_string();
    (
        built,
        compressed - built,
        t.elapsed() - compressed,
        text.len(),
    )
}

fn square_plate(n: usize, bend_radius: Option<f64>) -> Plate {
    square_plate_with_border(n, bend_radius, 0.4)
}

fn square_plate_with_border(n: usize, bend_radius: Option<f64>, b: f64) -> Plate {
    let (w, g) = (1.6, 0.8);
    let side = n as f64 * w + 2.0 * b;
    Plate::new(PlateSpec {
        lattice: Lattice::Square,
        pitch: w,
        wall: g,
        height: 6.0,
        outline: Outline::Rectangle {
            width: side,
            depth: side,
        },
        border: b,
        chord_tolerance: 0.01,
        bend_radius,
        bend_tolerance: 0.001,
    })
    .expect("plate")
}

/// Writes the exact STEP of `plate` to `path`.
fn step_file(plate: &Plate, path: &Path) -> step::StepInfo {
    let f = BufWriter::with_capacity(1 << 20, std::fs::File::create(path).expect("file"));
    let (info, mut w) = step::write_step(plate, f, "collimator.step", "<bench>").expect("step");
    w.flush().expect("flush");
    info
}

/// Writes the instanced STEP assembly of `plate` to `path`.
fn assembly_file(plate: &Plate, path: &Path) -> step::StepInfo {
    let f = BufWriter::with_capacity(1 << 20, std::fs::File::create(path).expect("file"));
    let (info, mut w) =
        step::assembly::write_assembly(&plate.placement(), f, "collimator.step", "<bench>")
            .expect("assembly");
    w.flush().expect("flush");
    info
}

/// A file for [`occ_import`]: label, holes, path, the exact volume (mm³).
type OccFile = (String, u64, std::path::PathBuf, f64);

/// OpenCascade's stock import of each file (benches/occ_import.py), with the relative error
/// of its volume, and the growth of the CPU time per kind of file (the label's first word).
fn occ_import(py: &str, files: &[OccFile]) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/occ_import.py");
    let mut growth: Vec<(String, f64, f64)> = Vec::new();
    println!("OpenCascade import (STEPControl_Reader defaults), CPU and wall time:");
    for (label, holes, path, volume) in files {
        let out = std::process::Command::new(py)
            .arg(&script)
            .arg(path)
            .output()
            .expect("run occ_import.py");
        let text = String::from_utf8_lossy(&out.stdout);
        let Ok(v) = serde_json::from_str::<serde_json::Value>(text.trim()) else {
            println!(
                "  {label}: failed: {} {}",
                text.trim(),
                String::from_utf8_lossy(&out.stderr).trim()
            );
            continue;
        };
        let f = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
        let size = std::fs::metadata(path).map_or(0, |m| m.len());
        println!(
            "  {label:<26} {holes:>7} holes {:>7} solids {:>7} faces {:>9.1} MB  read {:7.2} s  transfer {:7.2} s  total CPU {:7.2} s  wall {:7.2} s  volume rel. error {:.1e}",
            v["solids"],
            v["faces"],
            size as f64 / 1e6,
            f("read_cpu_s"),
            f("transfer_cpu_s"),
            f("import_cpu_s"),
            f("import_wall_s"),
            (f("volume_mm3") - volume).abs() / volume
        );
        let kind = label.split(' ').next().unwrap_or("").to_string();
        if kind != "bent" {
            growth.push((kind, *holes as f64, f("import_cpu_s")));
        }
    }
    let mut kinds: Vec<&str> = growth.iter().map(|g| g.0.as_str()).collect();
    kinds.dedup();
    for kind in kinds {
        let of: Vec<_> = growth.iter().filter(|g| g.0 == kind).collect();
        if let (Some(a), Some(b)) = (of.first(), of.last())
            && b.1 > a.1
        {
            println!(
                "  {kind}: growth of the CPU time in the hole count: n^{:.2} ({} to {} holes)",
                (b.2 / a.2).ln() / (b.1 / a.1).ln(),
                a.1,
                b.1
            );
        }
    }
}

fn main() {
    // Under `cargo test --all-targets` (no `--bench`) this is a smoke run on a small plate.
    let benching = std::env::args().any(|a| a == "--bench");
    let n: usize = std::env::var("SOLLER_BENCH_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(if benching { 100 } else { 8 });
    let (w, g, b) = (1.6, 0.8, 1.0);
    let side = n as f64 * w + 2.0 * b;
    let plate = Plate::new(PlateSpec {
        lattice: Lattice::Square,
        pitch: w,
        wall: g,
        height: 6.0,
        outline: Outline::Rectangle {
            width: side,
            depth: side,
        },
        border: b,
        chord_tolerance: 0.01,
        bend_radius: None,
        bend_tolerance: 0.001,
    })
    .expect("plate");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-cad");
    std::fs::create_dir_all(&dir).expect("bench folder");
    println!(
        "flat square plate, {n} x {n} = {} holes, {} triangles",
        plate.holes(),
        plate.header().triangles
    );

    let (d, info) = best(3, || {
        step::write_step(&plate, std::io::sink(), "collimator.step", "<sink>")
            .expect("step")
            .0
    });
    println!(
        "STEP exact B-rep, encode only   {}  {} faces, {} entities, {:.1} MB",
        secs(d),
        info.faces,
        info.entities,
        info.bytes as f64 / 1e6
    );
    let path = dir.join("collimator.step");
    let (d, _) = best(3, || {
        let f = BufWriter::with_capacity(1 << 20, std::fs::File::create(&path).expect("file"));
        let (_, mut w) = step::write_step(&plate, f, "collimator.step", "<bench>").expect("step");
        w.flush().expect("flush")
    });
    println!(
        "STEP exact B-rep, to file       {}  (target < 2 s)",
        secs(d)
    );

    if let (Ok(py), Ok("1")) = (
        std::env::var("SOLLER_PYTHON"),
        std::env::var("SOLLER_BENCH_OCC").as_deref(),
    ) {
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/py/check_cad.py");
        let v = step::exact_volume(&plate);
        let out = std::process::Command::new(py)
            .arg(script)
            .args(["step", &path.display().to_string(), "--faces"])
            .arg(info.faces.to_string())
            .args(["--volume", &format!("{v:.17e}"), "--rel", "1e-9"])
            .output()
            .expect("run check_cad.py");
        println!(
            "OpenCascade read + transfer     {}",
            String::from_utf8_lossy(&out.stdout).trim()
        );
    }

    let assembly_path = dir.join("assembly.step");
    let (d, info) = best(3, || assembly_file(&plate, &assembly_path));
    println!(
        "STEP instanced assembly, to file {}  {} cells in {} row products, {:.2} MB (target well under 1 s)",
        secs(d),
        info.cell_instances,
        info.row_products,
        info.bytes as f64 / 1e6
    );

    let bent = square_plate(n, Some(200.0));
    let bent_path = dir.join("bent.step");
    let (d, info) = best(3, || step_file(&bent, &bent_path));
    println!(
        "STEP exact bent B-rep (r 200 mm) {}  {} faces, {:.1} MB (target < 0.5 s)",
        secs(d),
        info.faces,
        info.bytes as f64 / 1e6
    );

    if let Ok(py) = std::env::var("SOLLER_PYTHON") {
        let sizes: Vec<usize> = if benching {
            std::env::var("SOLLER_BENCH_OCC_SIZES")
                .unwrap_or_else(|_| "30,100,300".into())
                .split(',')
                .filter_map(|s| s.trim().parse().ok())
                .collect()
        } else {
            vec![n]
        };
        // The single solid is imported only at the sizes of SOLLER_BENCH_SOLID_SIZES (default:
        // all; its 300² import takes a quarter of an hour of CPU).
        let solid_sizes: Vec<usize> = match std::env::var("SOLLER_BENCH_SOLID_SIZES") {
            Ok(s) => s.split(',').filter_map(|s| s.trim().parse().ok()).collect(),
            Err(_) => sizes.clone(),
        };
        let mut files: Vec<OccFile> = Vec::new();
        // Border 1 mm ≥ the wall, so every cell of the assembly is instanced; the same plate
        // as the single solid.
        for &m in &sizes {
            let p = square_plate_with_border(m, None, 1.0);
            let v = step::exact_volume(&p);
            let path = dir.join(format!("assembly-{m}.step"));
            assembly_file(&p, &path);
            files.push((format!("assembly {m} x {m}"), p.holes(), path, v));
        }
        for &m in sizes.iter().filter(|m| solid_sizes.contains(m)) {
            let p = square_plate_with_border(m, None, 1.0);
            let v = step::exact_volume(&p);
            let path = dir.join(format!("solid-{m}.step"));
            step_file(&p, &path);
            files.push((format!("solid {m} x {m}"), p.holes(), path, v));
        }
        let m = if benching { 100 } else { n };
        let p = square_plate(m, Some(200.0));
        let path = dir.join(format!("bent-{m}.step"));
        step_file(&p, &path);
        let v = step::exact_volume(&p);
        if solid_sizes.contains(&m) {
            files.push((format!("bent {m} x {m}, r 200 mm"), p.holes(), path, v));
        }
        occ_import(&py, &files);
    }

    let (d, (built, compressed, text, bytes)) = best(1, || truck_step(&plate));
    println!(
        "truck tsweep + stepio (compare) {}  build {:.3} s, compress {:.3} s, format {:.3} s, {:.1} MB",
        secs(d),
        built.as_secs_f64(),
        compressed.as_secs_f64(),
        text.as_secs_f64(),
        bytes as f64 / 1e6
    );

    let path = dir.join("collimator.3mf");
    let (d, _) = best(3, || {
        let f = BufWriter::with_capacity(1 << 20, std::fs::File::create(&path).expect("file"));
        let mut s = threemf::ThreeMfWriter::new(f, "collimator");
        plate.emit(&mut s).expect("3mf");
        s.into_inner().expect("3mf").flush().expect("flush")
    });
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    println!(
        "3MF (generation + write)        {}  {:.1} MB (deflate level {})",
        secs(d),
        size as f64 / 1e6,
        threemf::DEFLATE_LEVEL
    );
    let (d, _) = best(3, || {
        let f = std::fs::File::create(dir.join("sink.3mf")).expect("file");
        let mut s = threemf::ThreeMfWriter::new(BufWriter::new(f), "collimator");
        plate.emit(&mut s).expect("3mf");
        s.into_inner().expect("3mf")
    });
    println!("3MF sink, second run           {}", secs(d));

    let mut mesh = IndexedMesh::default();
    plate.emit(&mut mesh).expect("mesh");
    let path = dir.join("faceted.step");
    let (d, info) = best(3, || {
        let f = BufWriter::with_capacity(1 << 20, std::fs::File::create(&path).expect("file"));
        let (info, mut w) =
            step::write_faceted_step(&mesh, f, "collimator.step", "<bench>").expect("faceted");
        w.flush().expect("flush");
        info
    });
    println!(
        "STEP faceted B-rep of the mesh  {}  {} faces, {:.1} MB",
        secs(d),
        info.faces,
        info.bytes as f64 / 1e6
    );
}
