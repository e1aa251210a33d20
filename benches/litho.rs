//! Timing of the micro-fabrication writers (a plain harness: `cargo bench --bench litho`).
//!
//! * GDSII: a 10 mm × 10 mm plate at 2 µm pitch (1.5 µm holes, 50 µm border), square and
//!   hexagonal, about 25 M holes: placement + plan + stream into a counting sink (target
//!   < 1 s). Memory: the process's peak RSS (VmHWM) after a 1 mm plate (250 k holes) and after
//!   the 10 mm one; instancing keeps it flat.
//! * GWL: square plates of 5 mm and 10 mm (and a hexagonal 10 mm one) at 20 µm pitch, 2 µm walls, H = 10 µm, default
//!   two-photon settings (300 µm field, 0.3 µm slices, 0.2 µm hatch): plan + every file into a
//!   counting sink (target < 2 s for 10 mm). The files and bytes stay the same between the two
//!   sizes while the interior blocks quadruple.
//!
//! Each figure is the best of three runs.

use std::io::Write;
use std::time::{Duration, Instant};

use soller::geometry::lattice::CellLattice;
use soller::geometry::layout::Layout;
use soller::geometry::outline::OutlinePolygon;
use soller::io::gds::{GdsInput, GdsOptions, GdsPlan};
use soller::io::gwl::{GwlInput, GwlJob, TwoPhotonSettings};
use soller::model::Lattice;

/// A sink that counts bytes.
#[derive(Default)]
struct Count(u64);

impl Write for Count {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0 += b.len() as u64;
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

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

/// Peak resident set size of this process, kB (Linux), or 0.
fn peak_rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse().ok()))
        })
        .unwrap_or(0)
}

fn gds(kind: Lattice, side: f64) -> (u64, u64) {
    let outline = OutlinePolygon::rectangle(side, side, 0.002);
    let lat = CellLattice {
        kind,
        pitch: 0.002,
        hole: 0.0015,
        origin: [0.0, 0.0],
    };
    let layout = Layout::place(lat, &outline, 0.05);
    let input = GdsInput {
        name: "bench",
        layout: &layout,
        outline: &outline,
        border: 0.05,
        height: 0.02,
        wall: 0.0005,
        alpha_deg: 8.53,
    };
    let mut sink = Count::default();
    let stats = GdsPlan::new(&input, &GdsOptions::default())
        .and_then(|p| p.write(&mut sink))
        .expect("gds");
    (stats.holes, sink.0)
}

fn gwl(kind: Lattice, side: f64) -> (u64, u64, u64, u64) {
    let outline = OutlinePolygon::rectangle(side, side, 0.02);
    let lat = CellLattice {
        kind,
        pitch: 0.02,
        hole: 0.018,
        origin: [0.0, 0.0],
    };
    let layout = Layout::place(lat, &outline, 0.1);
    let input = GwlInput {
        name: "bench",
        layout: &layout,
        outline: &outline,
        height: 0.01,
    };
    let job = GwlJob::plan(&input, &TwoPhotonSettings::default()).expect("plan");
    let mut bytes = 0;
    for f in job.files() {
        let mut c = Count::default();
        f.write(&mut c).expect("write");
        bytes += c.0;
    }
    let st = job.stats();
    (st.blocks, st.interior_blocks, st.block_files + 1, bytes)
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --all-targets` runs a smoke run at 1/20 size.
    let benching = std::env::args().any(|a| a == "--bench");
    let scale = if benching { 1.0 } else { 0.05 };
    let runs = if benching { 3 } else { 1 };
    println!("GDSII (placement + plan + stream), best of {runs}:");
    let (t, (holes, bytes)) = best(runs, || gds(Lattice::Square, scale));
    println!(
        "  square  1 mm: {holes:>10} holes {bytes:>8} B {:8.3} s, peak RSS {} kB",
        t.as_secs_f64(),
        peak_rss_kb()
    );
    for kind in [Lattice::Square, Lattice::Hexagonal] {
        let (t, (holes, bytes)) = best(runs, || gds(kind, 10.0 * scale));
        println!(
            "  {kind:?} 10 mm: {holes:>10} holes {bytes:>8} B {:8.3} s, peak RSS {} kB",
            t.as_secs_f64(),
            peak_rss_kb()
        );
    }
    println!("GWL (plan + every file into a counting sink), best of {runs}:");
    for (kind, side) in [
        (Lattice::Square, 5.0),
        (Lattice::Square, 10.0),
        (Lattice::Hexagonal, 10.0),
    ] {
        let side = side * scale;
        let (t, (blocks, interior, files, bytes)) = best(runs, || gwl(kind, side));
        println!(
            "  {kind:?} {side:>4} mm: {blocks:>5} blocks ({interior} interior), {files} files, {bytes} B, {:8.3} s",
            t.as_secs_f64()
        );
    }
}
