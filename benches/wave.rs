//! Wave-model throughput (src/wave.rs): T(θ) at 11 angles (rayon over angles) for the
//! paper's 7.5 µm design (a = 1 µm, H = 7.5 µm; target < 1 s) and 300 µm design (a = 40 µm,
//! H = 300 µm; target < 10 s on 2 cores), with the default black-resin wall, plus the
//! acceptance FWHM search. Run with `cargo bench --bench wave`. A user would otherwise write
//! the same split-step loop in numpy (one FFT pair per step); no timing assertions.

use std::time::Instant;

use soller::wave::{self, Grid, Hole, WallIndex};

fn case(name: &str, a: f64, h: f64, wall: WallIndex, target_s: f64) {
    let hole = Hole::new(a, h, 550e-6, wall).expect("valid hole");
    let grid = Grid::auto(&hole).expect("grid");
    let angles: Vec<f64> = (0..11).map(|i| (2.0 * i as f64).to_radians()).collect();
    // Warm-up (FFT planning, thread pool).
    let _ = wave::transmission_curve_on(&hole, &grid, &angles[..1]);
    let t0 = Instant::now();
    let t = wave::transmission_curve_on(&hole, &grid, &angles).expect("curve");
    let curve_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let acc = wave::acceptance_on(&hole, &grid).expect("acceptance");
    let acc_s = t1.elapsed().as_secs_f64();
    println!(
        "{name} walls {wall}: grid {} points × {} steps; 11 angles in {curve_s:.3} s (target < {target_s} s); acceptance FWHM {:.3}° (geometric {:.3}°) in {acc_s:.3} s; T(0) = {:.4}, T(20°) = {:.4}; {} threads",
        grid.points,
        grid.steps,
        acc.fwhm_deg.unwrap_or(f64::NAN),
        acc.fwhm_geometric_deg,
        t[0],
        t[10],
        rayon::current_num_threads()
    );
}

fn main() {
    case("1 µm × 7.5 µm", 1e-3, 7.5e-3, WallIndex::BLACK_RESIN, 1.0);
    // `cargo bench` passes `--bench`; `cargo test --all-targets` runs the small case only.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    case("40 µm × 300 µm", 0.04, 0.3, WallIndex::BLACK_RESIN, 10.0);
    case(
        "40 µm × 300 µm",
        0.04,
        0.3,
        WallIndex {
            n: 1.0,
            kappa: 0.05,
        },
        10.0,
    );
}
