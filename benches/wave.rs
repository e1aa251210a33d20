//! Wave-model throughput (src/wave.rs): T(θ) at 11 angles (rayon over angles) for the
//! paper's 7.5 µm design (a = 1 µm, H = 7.5 µm; target < 1 s) and 300 µm design (a = 40 µm,
//! H = 300 µm; target < 10 s on 2 cores), with the default black-resin wall, plus the
//! acceptance FWHM search, and the 1-D RCWA of both as slit lattices against grcwa. Run with
//! `cargo bench --bench wave`. A user would otherwise write
//! the same split-step loop in numpy (one FFT pair per step); no timing assertions.

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Instant;

use soller::wave::{
    self, Factorisation, Grid, Hole, Lamellar, Polarisation, SquareLattice, WallIndex,
};

/// 1-D RCWA (`--method rcwa-1d`) of a slit lattice: 2 polarisations × `angles` at N and ≈ 1.5 N
/// orders (what `soller wave` runs), against grcwa (PyPI, numpy) solving the same angles and
/// polarisations at the refined order count only, through tests/py/rcwa1d_grcwa.py (its time
/// includes the Python start-up and import, ≈ 0.5–1 s). Prints both times and T(0) of each.
fn rcwa_case(name: &str, pitch: f64, a: f64, h: f64, angles: usize) {
    let g = Lamellar::new(pitch, a, h, 550e-6, WallIndex::BLACK_RESIN).expect("lattice");
    let rad: Vec<f64> = (0..angles).map(|i| (2.0 * i as f64).to_radians()).collect();
    let t0 = Instant::now();
    let c = wave::curve_1d(&g, &rad, None).expect("rcwa");
    let ours_s = t0.elapsed().as_secs_f64();
    let n = c.orders;
    let cases: Vec<String> = rad
        .iter()
        .flat_map(|&t| {
            ["s", "p"].map(|p| {
                format!(
                    "{{\"pitch_um\":{},\"hole_um\":{},\"height_um\":{},\"wavelength_um\":0.55,\
                     \"n\":{},\"kappa\":{},\"theta_deg\":{},\"pol\":\"{p}\",\"orders\":{n}}}",
                    pitch * 1e3,
                    a * 1e3,
                    h * 1e3,
                    g.wall.n,
                    g.wall.kappa,
                    t.to_degrees()
                )
            })
        })
        .collect();
    let (reference, ref_s) = python("rcwa1d_grcwa.py", &cases);
    let ref_t0 = reference.and_then(|v| Some((v[0]["T"].as_f64()? + v[1]["T"].as_f64()?) / 2.0));
    let s0 = wave::solve_1d(&g, Polarisation::S, 0.0, (n - 1) / 2).map(|d| d.transmission);
    println!(
        "rcwa-1d {name}: {angles} angles × 2 pol, N = {} → {n} orders in {ours_s:.3} s; T(0) = {:.5} \
         (s alone {:.5}); grcwa at N = {n} only: {ref_s:.3} s, T(0) = {}",
        c.orders_coarse,
        c.points[0].transmission,
        s0.unwrap_or(f64::NAN),
        ref_t0.map_or("unavailable".to_string(), |t| format!("{t:.5}"))
    );
}

/// Runs a tests/py script on a JSON list of cases; its output and wall time.
fn python(script: &str, cases: &[String]) -> (Option<serde_json::Value>, f64) {
    let py = std::env::var("SOLLER_PYTHON")
        .unwrap_or_else(|_| "/work/main/target/pyenv/bin/python".into());
    let path = format!("{}/tests/py/{script}", env!("CARGO_MANIFEST_DIR"));
    let t = Instant::now();
    let out = Command::new(py)
        .arg(path)
        .env("OPENBLAS_NUM_THREADS", "2")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .and_then(|mut child| {
            if let Some(mut stdin) = child.stdin.take() {
                stdin.write_all(format!("[{}]", cases.join(",")).as_bytes())?;
            }
            child.wait_with_output()
        });
    let v = out
        .ok()
        .and_then(|o| serde_json::from_slice::<serde_json::Value>(&o.stdout).ok());
    (v, t.elapsed().as_secs_f64())
}

/// 2-D RCWA (`--method rcwa`) of the square lattice: what `soller wave` runs (Li's rules,
/// s and p, N and ≈ 1.5 N orders per angle), then the same refined truncation with the plain
/// Laurent rule against grcwa (PyPI, numpy, Laurent, parallelogramic truncation: the same
/// problem, both polarisations at the refined count only). Prints times, the ratio and T(0).
fn rcwa2d_case(name: &str, pitch: f64, a: f64, h: f64, angles: usize, orders_axis: Option<usize>) {
    let g = SquareLattice::new(pitch, a, h, 550e-6, WallIndex::BLACK_RESIN).expect("lattice");
    let rad: Vec<f64> = (0..angles).map(|i| (2.0 * i as f64).to_radians()).collect();
    let t0 = Instant::now();
    let c = wave::curve_2d(&g, &rad, orders_axis).expect("rcwa");
    let ours_s = t0.elapsed().as_secs_f64();
    let m_hi =
        wave::refined_half_orders(orders_axis.map_or(g.default_half_orders(), |n| (n - 1) / 2));
    let t1 = Instant::now();
    let laurent: Vec<_> = rad
        .iter()
        .map(|&t| wave::solve_2d_with(&g, t, m_hi, Factorisation::Laurent).expect("laurent"))
        .collect();
    let laurent_s = t1.elapsed().as_secs_f64();
    let cases: Vec<String> = rad
        .iter()
        .map(|&t| {
            format!(
                "{{\"pitch_um\":{},\"hole_um\":{},\"height_um\":{},\"wavelength_um\":0.55,\
                 \"n\":{},\"kappa\":{},\"theta_deg\":{},\"orders_axis\":{},\"grid\":400}}",
                pitch * 1e3,
                a * 1e3,
                h * 1e3,
                g.wall.n,
                g.wall.kappa,
                t.to_degrees(),
                2 * m_hi + 1
            )
        })
        .collect();
    let (reference, ref_s) = python("rcwa2d_grcwa.py", &cases);
    let ref_t0 = reference
        .and_then(|v| Some((v[0]["Ts"].as_f64()? + v[0]["Tp"].as_f64()?) / 2.0))
        .map_or("unavailable".to_string(), |t| format!("{t:.3e}"));
    let l0 = (laurent[0].s.transmission + laurent[0].p.transmission) / 2.0;
    println!(
        "rcwa {name}: {angles} angles × 2 pol, N = {} → {} orders (Li) in {ours_s:.3} s, T(0) = {:.3e}; \
         Laurent at N = {} only: ours {laurent_s:.3} s, T(0) = {l0:.3e}; grcwa {ref_s:.3} s, T(0) = {ref_t0} \
         (grcwa / ours at equal truncation: {:.1}×); {} threads",
        c.orders_coarse,
        c.orders,
        c.points[0].transmission,
        c.orders,
        ref_s / laurent_s,
        rayon::current_num_threads()
    );
}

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
    // `cargo bench` passes `--bench`; `cargo test --all-targets` runs the small cases only.
    if !std::env::args().any(|a| a == "--bench") {
        rcwa_case("Λ 2 µm, a 1 µm, H 7.5 µm", 2e-3, 1e-3, 7.5e-3, 2);
        rcwa2d_case("Λ 2 µm, a 1 µm, H 7.5 µm", 2e-3, 1e-3, 7.5e-3, 2, Some(3));
        return;
    }
    rcwa2d_case("Λ 2 µm, a 1 µm, H 7.5 µm", 2e-3, 1e-3, 7.5e-3, 16, None);
    rcwa_case("Λ 2 µm, a 1 µm, H 7.5 µm", 2e-3, 1e-3, 7.5e-3, 16);
    rcwa_case("Λ 42 µm, a 41 µm, H 300 µm", 0.042, 0.041, 0.3, 21);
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
