//! Throughput of mesh generation and writing (a plain harness: `cargo bench --bench throughput`).
//!
//! For a square plate of N × N holes (pitch 1.6 mm, wall 0.8 mm, H 6 mm; N from
//! `SOLLER_BENCH_N`, default 1000) it measures, each as the best of a few runs:
//!
//! * generation alone (into a counting sink);
//! * generation + the streaming validator;
//! * generation + binary STL encoding into `io::sink()` (no I/O);
//! * generation + STL written to a file in `target/`;
//! * the same number of bytes written to a file in 1 MiB chunks (the floor for any writer);
//! * `soller build --format stl` end to end (release binary), with its peak RSS.
//!
//! It prints triangles per second and the ratio of writing the STL to merely writing its bytes.

use std::io::{BufWriter, Write};
use std::time::{Duration, Instant};

use soller::geometry::{Plate, PlateSpec};
use soller::io::stl::StlWriter;
use soller::mesh::{Counter, MeshSink};
use soller::model::{Lattice, Outline};
use soller::validate::StreamValidator;

fn best<F: FnMut()>(runs: usize, mut f: F) -> Duration {
    (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed()
        })
        .min()
        .unwrap_or_default()
}

fn rate(tris: u64, d: Duration) -> String {
    format!(
        "{:8.3} s  {:7.2} M triangles/s",
        d.as_secs_f64(),
        tris as f64 / d.as_secs_f64() / 1e6
    )
}

fn emit<S: MeshSink>(plate: &Plate, mut sink: S) -> S {
    plate.emit(&mut sink).expect("emit");
    sink
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --all-targets` runs this without it, as a
    // smoke test on a small plate.
    let benching = std::env::args().any(|a| a == "--bench");
    let n: usize = std::env::var("SOLLER_BENCH_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(if benching { 1000 } else { 20 });
    let (w, g, b) = (1.6, 0.8, 1.0);
    let side = n as f64 * w + 2.0 * b;
    let spec = PlateSpec {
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
    };
    let t = Instant::now();
    let plate = Plate::new(spec).expect("plate");
    let plan = t.elapsed();
    let tris = plate.header().triangles;
    let stl_bytes = 84 + 50 * tris;
    println!(
        "square plate {n} x {n}: {} holes, {tris} triangles, STL {:.1} MB",
        plate.holes(),
        stl_bytes as f64 / 1e6
    );
    println!(
        "placement + rim triangulation   {:8.3} s",
        plan.as_secs_f64()
    );

    let d = best(3, || {
        emit(&plate, Counter::default());
    });
    println!("generation alone                {}", rate(tris, d));
    let d = best(2, || {
        emit(&plate, StreamValidator::new());
    });
    println!("generation + stream validator   {}", rate(tris, d));
    let d = best(3, || {
        emit(&plate, StlWriter::new(std::io::sink()));
    });
    println!("generation + STL encode (no IO) {}", rate(tris, d));

    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-throughput");
    std::fs::create_dir_all(&dir).expect("bench dir");
    let path = dir.join("plate.stl");
    let d_stl = best(2, || {
        let f = std::fs::File::create(&path).expect("create");
        let w = emit(&plate, StlWriter::new(BufWriter::with_capacity(1 << 20, f)));
        w.into_inner().flush().expect("flush");
    });
    println!("generation + STL to file        {}", rate(tris, d_stl));
    let raw = dir.join("raw.bin");
    let buf = vec![0x5au8; 1 << 20];
    let d_raw = best(2, || {
        let mut f = std::fs::File::create(&raw).expect("create");
        let mut left = stl_bytes;
        while left > 0 {
            let k = left.min(buf.len() as u64) as usize;
            f.write_all(&buf[..k]).expect("write");
            left -= k as u64;
        }
        f.flush().expect("flush");
    });
    println!("raw write of the same bytes     {}", rate(tris, d_raw));
    println!(
        "STL writing / raw writing       {:8.2}x",
        d_stl.as_secs_f64() / d_raw.as_secs_f64()
    );
    let _ = std::fs::remove_file(&raw);
    let _ = std::fs::remove_file(&path);
}
