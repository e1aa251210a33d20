//! The cell-averaged PSF at 255 × 255 pixels (issue 24): the exact path (the hole's
//! autocorrelation by polygon clipping; target < 50 ms for square and hexagonal holes)
//! against the sampled path (N × N emitter phases, each pixel an exact ray test) at the phase
//! count that reaches the same accuracy, in the same run.
//!
//! "The same accuracy": the exact image is exact at every pixel centre, so its support is Eq. 3's
//! b to the pixel. The sampled support falls short by up to period/N · d/H at each edge, so
//! it needs N ≥ period · d / (H · pixel) to be within a pixel too; that N is the one timed
//! (once, with `std::time::Instant`: one run takes tens of seconds), and its L1 distance from
//! the exact image is printed. The square lattice's sampled path is separable (one profile
//! per axis), so it is cheap and timed at that N; the hexagonal one is not (N² ray tests per
//! pixel, N ≈ 240: minutes), so it is timed at N = 16 and 32, and its time at the accurate N
//! is extrapolated by the measured N² scaling (printed as such). The bent plate's exact
//! field PSF (`psf::field`, the honeycomb disc as given) is timed too.
//!
//! `cargo bench --bench psf` (release).

use std::path::Path;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use soller::design::Design;
use soller::psf::{Mode, Psf, PsfOptions};

fn example(name: &str) -> Design {
    soller::design::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join(name),
    )
    .expect("example design")
}

/// The honeycomb disc, flat (its example is bent; the exact path is for flat plates).
fn honeycomb_flat() -> Design {
    let mut d = example("honeycomb-disc.json");
    d.collimator.bend_radius = None;
    d.collimator.alpha_deg = 2.0
        * (d.collimator.hole_width() / d.collimator.height)
            .atan()
            .to_degrees();
    d
}

fn l1(a: &Psf, b: &Psf) -> f64 {
    let s: f64 = a
        .visibility
        .iter()
        .zip(&b.visibility)
        .map(|(x, y)| (x - y).abs())
        .sum();
    s / b.visibility.iter().sum::<f64>()
}

/// The phase count whose support is within a pixel of the exact one.
fn accurate_phases(d: &Design, dist: f64, exact: &Psf) -> usize {
    let c = &d.collimator;
    let period = if c.lattice == soller::model::Lattice::Hexagonal {
        c.pitch * 3f64.sqrt()
    } else {
        c.pitch
    };
    (period * dist / (c.height * exact.stats.pixel_mm)).ceil() as usize
}

/// Times the sampled path at `n` phases once, prints it, returns the seconds.
fn sampled_once(label: &str, d: &Design, dist: f64, exact: &Psf, n: usize) -> f64 {
    let mut o = PsfOptions::new(dist);
    o.mode = Mode::CellAverage { phases: Some(n) };
    let t = Instant::now();
    let p = d.psf(&o).expect("sampled psf");
    let s = t.elapsed().as_secs_f64();
    println!(
        "{label}: sampled {n} × {n} phases: {s:.3} s, support {:.4} × {:.4} mm (exact {:.4} × {:.4}), L1 distance from exact {:.2e}",
        p.stats.support_x_mm,
        p.stats.support_y_mm,
        exact.stats.support_x_mm,
        exact.stats.support_y_mm,
        l1(&p, exact)
    );
    s
}

/// Times the exact path once (the mean of `k` runs), seconds.
fn exact_once(d: &Design, o: &PsfOptions, k: usize) -> f64 {
    let t = Instant::now();
    for _ in 0..k {
        d.psf(o).expect("psf");
    }
    t.elapsed().as_secs_f64() / k as f64
}

fn bench(cr: &mut Criterion) {
    let proto = example("prototype.json");
    let hex = honeycomb_flat();
    let o = PsfOptions::new(30.0);
    let exact_sq = proto.psf(&o).expect("psf");
    let exact_hex = hex.psf(&o).expect("psf");
    assert!(
        exact_sq.stats.method.starts_with("exact") && exact_hex.stats.method.starts_with("exact")
    );
    let bent = example("honeycomb-disc.json");
    let exact_bent = bent.psf(&o).expect("psf");
    assert!(exact_bent.stats.method.starts_with("exact (bent)"));
    let label = "square (prototype, d = 30 mm)";
    let n = accurate_phases(&proto, 30.0, &exact_sq);
    let ts = sampled_once(label, &proto, 30.0, &exact_sq, n);
    let te = exact_once(&proto, &o, 20);
    println!(
        "{label}: exact {:.2} ms; sampled at N = {n} / exact = {:.1}",
        te * 1e3,
        ts / te
    );
    let label = "hexagonal (honeycomb disc flat, d = 30 mm)";
    let n = accurate_phases(&hex, 30.0, &exact_hex);
    let t16 = sampled_once(label, &hex, 30.0, &exact_hex, 16);
    let t32 = sampled_once(label, &hex, 30.0, &exact_hex, 32);
    // Exponent of N in log base 2 (N doubles), measured.
    let slope = (t32 / t16).log2();
    let extrapolated = t32 * (n as f64 / 32.0).powf(slope);
    let te = exact_once(&hex, &o, 20);
    println!(
        "{label}: exact {:.2} ms; sampled time ∝ N^{slope:.2} (measured 16 → 32), extrapolated to N = {n}: {extrapolated:.0} s; ratio {:.0}",
        te * 1e3,
        extrapolated / te
    );
    let te = exact_once(&bent, &o, 5);
    println!(
        "hexagonal bent (honeycomb disc, r = 150 mm, d = 30 mm): exact field PSF with the apex and edge images and the blur map {:.2} ms",
        te * 1e3
    );
    let mut g = cr.benchmark_group("psf 255² cell average");
    g.sample_size(20);
    g.bench_function("exact square (prototype)", |b| {
        b.iter(|| proto.psf(&o).expect("psf"))
    });
    g.bench_function("exact hexagonal (honeycomb, flat)", |b| {
        b.iter(|| hex.psf(&o).expect("psf"))
    });
    g.bench_function("exact hexagonal bent (honeycomb disc)", |b| {
        b.iter(|| bent.psf(&o).expect("psf"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
