//! The scalar wave model of one hole (src/wave.rs): geometric and Fraunhofer limits, wall
//! trends, power conservation, convergence, the regime thresholds, the paper's three designs
//! and the `soller wave` command line. Reference values are derived here (T_geo, the
//! single-slit zero, the Fresnel numbers), not copied from soller's output; the figures each
//! test measures are printed (`cargo test --test wave -- --nocapture`).

use std::process::{Command, Output};

use soller::wave::{self, Grid, Hole, Regime, Resolution, WallIndex};

const L: f64 = 550e-6; // 550 nm in mm

fn hole(a: f64, h: f64, l: f64, n: f64, kappa: f64) -> Hole {
    Hole::new(a, h, l, WallIndex { n, kappa }).unwrap()
}

fn t(h: &Hole, deg: f64) -> f64 {
    wave::propagate(h, &Grid::auto(h).unwrap(), deg.to_radians())
        .unwrap()
        .transmission
}

fn curve(h: &Hole, degs: &[f64]) -> Vec<f64> {
    let rad: Vec<f64> = degs.iter().map(|d| d.to_radians()).collect();
    wave::transmission_curve(h, &rad).unwrap()
}

/// N_F = 200 with a wall that reflects nothing (index-matched, loss-free: every ray that
/// leaves the hole is lost): T(θ) is T_geo(θ) = max(0, 1 − H·tanθ/a) within 0.02 at every
/// angle outside ±1° of the cut-off θc = atan(a/H), widened only by the Fresnel rounding
/// of the shadow edge. Why the widening: the shadow edge at the exit is a half-plane
/// diffraction edge after a path H; its intensity departs from the geometric step by more than
/// a few per cent out to the Fresnel parameter v ≈ 3.5, i.e. a distance 3.5·√(λH/2) ≈ 2.5·√(λH)
/// from the edge. Near the cut-off the lit width a − H·tanθ is that narrow while
/// |tanθ − a/H| < 2.5·√(λH)/H = 2.5·√(λ/H); in angle 2.5·√(λ/H)·cos²θc = 4.05° here
/// (a = 100λ, H = 50λ, θc = 63.43°). So the excluded band is ±max(1°, 4.05°): every 2°
/// sample from 0° to 76° except 60°–66° is checked (measured: 60° misses T_geo by 0.024,
/// 1.9·√(λ/H) in tanθ from the cut-off). The issue's plain ±1° needs
/// 2.5·√(λ/H)·cos²θc ≤ 1°, i.e. H ≥ 820λ at this aspect ratio: a grid (N_F = 200 at a ≈ 400λ)
/// too large for a debug test. (At N_F = 100 the edge-diffraction loss at normal incidence
/// is ≈ 0.023, printed; it falls as 1/√N_F.)
#[test]
fn geometric_limit() {
    let l = 500e-6;
    let (a, h) = (100.0 * l, 50.0 * l); // N_F = a²/(λH) = 200, cut-off atan(2) = 63.43°
    let p = hole(a, h, l, 1.0, 0.0);
    assert!((p.fresnel_number() - 200.0).abs() < 1e-9);
    let cut = (a / h).atan();
    let band = 1f64
        .to_radians()
        .max(2.5 * (l / h).sqrt() * cut.cos().powi(2));
    let degs: Vec<f64> = (0..=38)
        .map(|i| 2.0 * i as f64)
        .filter(|d| (d.to_radians() - cut).abs() > band)
        .collect();
    assert_eq!(degs.len(), 35, "{degs:?}");
    let ts = curve(&p, &degs);
    let mut worst: f64 = 0.0;
    for (d, tv) in degs.iter().zip(&ts) {
        let g = wave::transmission_geometric(a, h, d.to_radians());
        worst = worst.max((tv - g).abs());
        assert!((tv - g).abs() <= 0.02, "θ = {d}°: T = {tv}, T_geo = {g}");
    }
    let p100 = hole(100.0 * l, 100.0 * l, l, 1.0, 0.0);
    println!(
        "geometric limit N_F = 200: max |T − T_geo| = {worst:.4} over {} angles; N_F = 100: T(0) = {:.4}",
        degs.len(),
        t(&p100, 0.0)
    );
}

/// H ≪ a²/λ (a = 10λ; H = λ, N_F = 100, and H = λ/20, N_F = 2000): the exit field tends to
/// the aperture's, so the far field of the exit tends to the single slit's,
/// I ∝ sinc²(π·a·sinφ/λ), whose half maximum lies at π·a·sinφ/λ = 1.39156 (FWHM
/// 2·asin(0.44295·λ/a)). The width error shrinks as H → 0 and is < 1 % at N_F = 2000.
#[test]
fn fraunhofer_limit() {
    let l = 500e-6;
    let a = 10.0 * l;
    let slit = 2.0 * (1.39156 / std::f64::consts::PI * l / a).asin();
    let mut errors = Vec::new();
    for h in [l, l / 20.0] {
        let p = hole(a, h, l, 1.0, 0.0);
        let r = wave::propagate(&p, &Grid::auto(&p).unwrap(), 0.0).unwrap();
        let fwhm = wave::half_max_width(|phi| r.far_field(phi), 0.1f64.to_radians()).unwrap();
        println!(
            "Fraunhofer N_F = {:.0}: far-field FWHM {:.4}° vs single slit {:.4}°",
            p.fresnel_number(),
            fwhm.to_degrees(),
            slit.to_degrees()
        );
        errors.push((fwhm / slit - 1.0).abs());
        // The far field carries the exit power.
        let n = 4000;
        let dphi = std::f64::consts::PI / n as f64;
        let total: f64 = (0..n)
            .map(|i| r.far_field(-std::f64::consts::FRAC_PI_2 + (i as f64 + 0.5) * dphi) * dphi)
            .sum();
        assert!(
            (total / r.exit_power - 1.0).abs() < 0.01,
            "{total} vs {}",
            r.exit_power
        );
    }
    assert!(errors[1] < errors[0] && errors[1] < 0.01, "{errors:?}");
}

/// Wall trends, a = 40λ, H = 80λ (N_F = 20, geometric cut-off 26.6°). Beyond the cut-off every
/// ray meets a wall; what comes out is what the wall sends back.
/// * An index-matched wall with small κ has almost no index step, so grazing light enters it
///   and is absorbed: T beyond the cut-off ≈ 0 (swallowed).
/// * A large κ makes the wall's wave impedance very different from air's even at n = 1: like a
///   metal it reflects at grazing incidence, so light bounces on through the hole and the
///   acceptance widens.
/// * A large real-index step (n = 1.5) also reflects at grazing incidence (Fresnel reflection
///   → 1 as the grazing angle → 0), so it too widens the acceptance.
#[test]
fn wall_trends() {
    let l = 500e-6;
    let (a, h) = (40.0 * l, 80.0 * l);
    let degs = [0.0, 20.0, 30.0];
    let weak = curve(&hole(a, h, l, 1.0, 0.002), &degs);
    let metal = curve(&hole(a, h, l, 1.0, 2.0), &degs);
    let contrast = curve(&hole(a, h, l, 1.5, 0.05), &degs);
    println!(
        "wall trends T(0, 20°, 30°): 1+0.002i {weak:.4?}, 1+2i {metal:.4?}, 1.5+0.05i {contrast:.4?}"
    );
    assert!(weak[2] < 0.02, "weak wall swallows grazing light: {weak:?}");
    assert!(metal[2] > 3.0 * weak[2] + 0.02, "{metal:?} vs {weak:?}");
    assert!(
        contrast[2] > 3.0 * weak[2] + 0.02,
        "{contrast:?} vs {weak:?}"
    );
    assert!(metal[1] > weak[1] && contrast[1] > weak[1]);
    let fw = |n, k| {
        wave::acceptance(&hole(a, h, l, n, k))
            .unwrap()
            .fwhm_deg
            .unwrap()
    };
    let (f_weak, f_metal, f_contrast) = (fw(1.0, 0.002), fw(1.0, 2.0), fw(1.5, 0.05));
    println!(
        "wall trends FWHM: 1+0.002i {f_weak:.3}°, 1+2i {f_metal:.3}°, 1.5+0.05i {f_contrast:.3}°, geometric {:.3}°",
        wave::geometric_fwhm_rad(a, h).to_degrees()
    );
    assert!(f_metal > f_weak * 1.05 && f_contrast > f_weak * 1.05);
}

/// κ = 0 and n = 1: the whole grid is free space; with the absorbing layer off the
/// propagating power over the grid is conserved to 1e-9 (the exact-k_z propagator is unitary).
#[test]
fn power_conserved_index_matched() {
    let p = hole(1e-3, 7.5e-3, L, 1.0, 0.0);
    let g = Grid::with_resolution(
        &p,
        Resolution {
            absorbing_boundary: false,
            ..Resolution::default()
        },
    )
    .unwrap();
    for deg in [0.0, 10.0, 40.0] {
        let r = wave::propagate_with(&p, &g, f64::to_radians(deg), false).unwrap();
        let rel = (r.grid_power_exit / r.grid_power_entrance - 1.0).abs();
        println!("conservation θ = {deg}°: relative change {rel:.2e}");
        assert!(rel < 1e-9, "{rel}");
    }
}

/// Halving dz, halving dx, doubling the window: index-matched black wall (1+0.05i) changes
/// T by < 0.005; the high-contrast wall (1.5+0.05i) converges in dz (< 0.01) but depends on dx
/// and the window by more (printed, bounded): the split-step medium step with an air
/// reference is approximate for |n − 1| = 0.5 (see docs/wave.md).
#[test]
fn convergence() {
    let degs: [f64; 3] = [0.0, 8.0, 15.0];
    let run = |p: &Hole, r: Resolution| {
        let g = Grid::with_resolution(p, r).unwrap();
        let rad: Vec<f64> = degs.iter().map(|d| d.to_radians()).collect();
        wave::transmission_curve_on(p, &g, &rad).unwrap()
    };
    let base = Resolution::default();
    let mut rel_grid = Vec::new();
    for (n, k, tol_dz, tol_grid) in [(1.0, 0.05, 0.005, 0.005), (1.5, 0.05, 0.01, 0.05)] {
        let p = hole(1e-3, 7.5e-3, L, n, k);
        let t0 = run(&p, base);
        let dz = run(&p, Resolution { step: 2.0, ..base });
        let dx = run(
            &p,
            Resolution {
                transverse: 2.0,
                ..base
            },
        );
        let win = run(
            &p,
            Resolution {
                window: 2.0,
                ..base
            },
        );
        println!(
            "convergence 1 µm × 7.5 µm, {n}+{k}i: T {t0:.4?}, dz/2 {dz:.4?}, dx/2 {dx:.4?}, window×2 {win:.4?}"
        );
        for i in 0..degs.len() {
            assert!(
                (dz[i] - t0[i]).abs() < tol_dz,
                "dz {n}+{k}i: {dz:?} vs {t0:?}"
            );
            assert!(
                (dx[i] - t0[i]).abs() < tol_grid,
                "dx {n}+{k}i: {dx:?} vs {t0:?}"
            );
            assert!(
                (win[i] - t0[i]).abs() < tol_grid,
                "window {n}+{k}i: {win:?} vs {t0:?}"
            );
        }
        // Largest relative change under dx/2 or window × 2.
        let rel = (0..degs.len())
            .map(|i| ((dx[i] - t0[i]).abs().max((win[i] - t0[i]).abs())) / t0[i])
            .fold(0.0, f64::max);
        rel_grid.push(rel);
    }
    // The caveat's trend, pinned: the index-matched wall is converged to a few per cent, the
    // high-contrast (n = 1.5) one moves by tens of per cent (31–46 % measured), so `soller
    // wave` states the caveat for it and not for the index-matched wall.
    println!(
        "convergence relative grid change: 1+0.05i {:.3}, 1.5+0.05i {:.3}",
        rel_grid[0], rel_grid[1]
    );
    assert!(rel_grid[0] < 0.03, "{rel_grid:?}");
    assert!(rel_grid[1] > 0.2 && rel_grid[1] < 0.6, "{rel_grid:?}");
    assert!(rel_grid[1] > 8.0 * rel_grid[0]);
    let high = |w| {
        wave::caveats(w)
            .iter()
            .any(|c| c.contains("high-contrast") || c.contains("metal-like"))
    };
    assert!(high(WallIndex {
        n: 1.5,
        kappa: 0.05
    }));
    assert!(high(WallIndex { n: 1.0, kappa: 2.0 }));
    assert!(!high(WallIndex {
        n: 1.0,
        kappa: 0.05
    }));
}

/// The thresholds of the module doc, re-derived with the loss-free index-matched wall at the
/// paper's aspect ratio a/H = 2/15: T(0) crosses 0.95 between N_F = 20 and 30 (geometric at
/// 25); FWHM/geometric crosses 1.5 and T(0) crosses 0.6 between N_F = 0.5 and 1
/// (diffraction-limited below 0.7).
#[test]
fn regime_thresholds() {
    let at = |nf: f64| {
        let a = nf * 7.5 * L;
        hole(a, 7.5 * a, L, 1.0, 0.0)
    };
    let (t20, t30) = (t(&at(20.0), 0.0), t(&at(30.0), 0.0));
    println!("regime: T(0) at N_F = 20: {t20:.4}, at 30: {t30:.4}");
    assert!(t20 < 0.95 && t30 >= 0.95);
    let a05 = wave::acceptance(&at(0.5)).unwrap();
    let a1 = wave::acceptance(&at(1.0)).unwrap();
    let r05 = a05.fwhm_deg.unwrap() / a05.fwhm_geometric_deg;
    let r1 = a1.fwhm_deg.unwrap() / a1.fwhm_geometric_deg;
    println!(
        "regime: N_F = 0.5: T(0) {:.4}, FWHM/geo {r05:.3}; N_F = 1: T(0) {:.4}, FWHM/geo {r1:.3}",
        a05.transmission_normal, a1.transmission_normal
    );
    assert!(r05 >= 1.5 && a05.transmission_normal < 0.6);
    assert!(r1 < 1.5 && a1.transmission_normal >= 0.6);
    // The thresholds lie between the measured crossings.
    assert_eq!(wave::regime(0.5), Regime::DiffractionLimited);
    assert_eq!(wave::regime(1.0), Regime::Transitional);
    assert_eq!(wave::regime(20.0), Regime::Transitional);
    assert_eq!(wave::regime(30.0), Regime::Geometric);
}

/// The paper's three designs (Section 5): the prototype (H 6 mm, a 0.8 mm) is geometric at
/// 450–650 nm (N_F = a²/(λH) = 237, 194, 164); the 7.5 µm design (a 1 µm) is
/// diffraction-limited (N_F = 0.296, 0.242, 0.205); the 300 µm design (a = 41 − 1 = 40 µm) is
/// transitional (N_F = 11.9, 9.70, 8.21).
#[test]
fn paper_designs() {
    for l in [450e-6, 550e-6, 650e-6] {
        let nf = |a: f64, h: f64| wave::fresnel_number(a, h, l);
        assert_eq!(wave::regime(nf(0.8, 6.0)), Regime::Geometric);
        assert_eq!(wave::regime(nf(1e-3, 7.5e-3)), Regime::DiffractionLimited);
        assert_eq!(wave::regime(nf(0.04, 0.3)), Regime::Transitional);
    }
    assert!((wave::fresnel_number(1e-3, 7.5e-3, L) - 0.242424).abs() < 1e-5);
    // Issue 15's figures for 1 µm × 7.5 µm with index-matched absorbing walls (1+0.05i):
    // ≈ 16 % at normal incidence, 85 % of the peak at 7.6°, 31 % at 20°.
    let p = hole(1e-3, 7.5e-3, L, 1.0, 0.05);
    let ts = curve(&p, &[0.0, 7.6, 20.0]);
    println!(
        "7.5 µm design, 1+0.05i: T(0) = {:.4}, T(7.6°)/T(0) = {:.3}, T(20°)/T(0) = {:.3}",
        ts[0],
        ts[1] / ts[0],
        ts[2] / ts[0]
    );
    assert!((ts[0] - 0.16).abs() < 0.02, "{ts:?}");
    assert!(ts[1] / ts[0] > 0.8 && ts[1] / ts[0] < 0.95, "{ts:?}");
    assert!((ts[2] / ts[0] - 0.31).abs() < 0.04, "{ts:?}");
    // With the default black resin (1.5+0.05i) it transmits less still.
    let resin = t(&hole(1e-3, 7.5e-3, L, 1.5, 0.05), 0.0);
    println!("7.5 µm design, 1.5+0.05i: T(0) = {resin:.4}");
    assert!(resin < ts[0]);
}

/// Issue 15's ≈ 12° FWHM for the 300 µm design holds for index-matched absorbing walls
/// (1+0.05i); it is a grazing-reflection effect of the wall (κ = 0.05 has an impedance step),
/// not diffraction: the loss-free index-matched wall gives ≈ 8°, 5 % over the geometric 7.63°.
#[test]
fn thin_300um_acceptance() {
    let black = wave::acceptance(&hole(0.04, 0.3, L, 1.0, 0.05)).unwrap();
    let f = black.fwhm_deg.unwrap();
    println!(
        "300 µm design, 1+0.05i: FWHM {f:.3}° (geometric {:.3}°), T(0) = {:.4}",
        black.fwhm_geometric_deg, black.transmission_normal
    );
    assert!(f > 11.0 && f < 13.0, "{f}");
    assert!((black.fwhm_geometric_deg - 7.628).abs() < 0.01);
}

fn soller(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn cli_json_and_table() {
    let o = soller(&[
        "wave",
        "--hole",
        "1um",
        "--height",
        "7.5um",
        "--wavelength",
        "550nm",
        "--wall-index",
        "1+0.05i",
        "--angles",
        "0:20:2",
        "--json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["angles_deg"].as_array().unwrap().len(), 11);
    assert_eq!(v["transmission"].as_array().unwrap().len(), 11);
    assert!((v["fresnel_number"].as_f64().unwrap() - 0.242424).abs() < 1e-5);
    let geo = 2.0 * (1.0f64 / 15.0).atan().to_degrees();
    assert!((v["acceptance_fwhm_geometric_deg"].as_f64().unwrap() - geo).abs() < 1e-4);
    assert!(v["acceptance_fwhm_deg"].as_f64().unwrap() > 3.0 * geo);
    assert_eq!(v["regime"], "diffraction-limited");
    assert_eq!(v["units"]["angle"], "deg");
    // Index-matched wall: only the scalar model's general caveat.
    let cav = v["caveats"].as_array().unwrap();
    assert_eq!(cav.len(), 1, "{cav:?}");
    assert!(cav[0].as_str().unwrap().contains("scalar"));
    let o = soller(&[
        "wave", "--hole", "1um", "--height", "7.5um", "--angles", "0,10",
    ]);
    let s = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0));
    assert!(
        s.contains("Fresnel number")
            && s.contains("diffraction-limited")
            && s.contains("T geometric"),
        "{s}"
    );
    // The default wall (black resin, 1.5+0.05i) is high-contrast: the caveat is printed.
    assert!(
        s.contains("caveat: high-contrast wall (|n − 1| = 0.5)"),
        "{s}"
    );
    // It states the BPM's measured error against the RCWA (tests/rcwa.rs re-measures it).
    assert!(
        s.contains("× too high at 0°") && s.contains("--pitch"),
        "{s}"
    );
}

#[test]
fn cli_bad_input() {
    let base = ["wave", "--hole", "1um", "--height", "7.5um"];
    for (extra, needles) in [
        (vec!["--wall-index", "1.5-0.05i"], vec!["--wall-index", "κ"]),
        (
            vec!["--wall-index", "nan+0.05i"],
            vec!["--wall-index", "finite"],
        ),
        (vec!["--wall-index", "1.5+infi"], vec!["--wall-index"]),
        (vec!["--angles", "0:90:10"], vec!["--angles", "90"]),
        (vec!["--angles", "95"], vec!["--angles", "90"]),
        (vec!["--wavelength", "550"], vec!["--wavelength", "no unit"]),
        (
            vec!["--method", "rcwa"],
            vec!["--method = rcwa", "needs --pitch"],
        ),
        (
            vec!["--pitch", "2um", "--method", "fdtd"],
            vec!["--method = fdtd", "rcwa-1d"],
        ),
        (
            vec!["--pitch", "0.8um", "--method", "bpm"],
            vec!["--hole = 1 µm", "< the pitch 0.8 µm"],
        ),
    ] {
        let mut args: Vec<&str> = base.to_vec();
        args.extend(extra.iter());
        let o = soller(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.starts_with("error: "), "{err}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: {n} not in {err}");
        }
        assert!(o.stdout.is_empty());
    }
    let o = soller(&["wave", "--hole", "10mm", "--height", "7.5um"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with("error: --hole = 10 mm") && err.trim_end().lines().count() == 1,
        "{err}"
    );
    let o = soller(&["wave", "--hole", "1", "--height", "7.5um"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--hole"));
}

/// The far-field PSF is the angular response mapped to the distance: at d = 3 cm the 7.5 µm
/// design's wave PSF falls to half at x = d·tan(FWHM/2), far beyond the geometric b/4 = 2 mm.
#[test]
fn psf_is_angular_response_at_distance() {
    let p = hole(1e-3, 7.5e-3, L, 1.0, 0.05);
    let acc = wave::acceptance(&p).unwrap();
    let d = 30.0;
    let x_half = d * (acc.fwhm_deg.unwrap() / 2.0).to_radians().tan();
    let prof = wave::psf_profile(&p, d, &[0.0, -x_half, x_half, 2.0]).unwrap();
    println!(
        "PSF 7.5 µm design at 3 cm: half maximum at ±{x_half:.3} mm; at 2 mm {:.3}",
        prof[3]
    );
    assert!((prof[0] - 1.0).abs() < 1e-12);
    assert!(
        (prof[1] - 0.5).abs() < 0.01 && (prof[2] - 0.5).abs() < 0.01,
        "{prof:?}"
    );
    assert!(
        prof[3] > 0.9,
        "geometry would give 0.5 at b/4 = 2 mm: {prof:?}"
    );
}

fn svg_attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    Some(tag[i..].split('"').next()?.to_string())
}

fn svg_pairs(s: &str) -> Vec<(f64, f64)> {
    s.split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

/// The tags `<NAME ...>` of an SVG whose text contains `needle`.
fn tags<'a>(svg: &'a str, name: &str, needle: &str) -> Vec<&'a str> {
    svg.match_indices(&format!("<{name} "))
        .map(|(i, _)| &svg[i..i + svg[i..].find('>').unwrap() + 1])
        .filter(|t| t.contains(needle))
        .collect()
}

fn report_dir(json: &str) -> tempfile::TempDir {
    let d = soller::design::parse_str(json).unwrap();
    let dir = tempfile::tempdir().unwrap();
    soller::report::write_report(&d, dir.path(), None).unwrap();
    dir
}

/// The report's T(θ) figure of the paper's 7.5 µm design (one wavelength, 550 nm): the
/// plotted wave curve is T(θ) computed here by the wave model at the angles read back, the
/// dashed one max(0, 1 − H·tanθ/a); Fig. 5 of the same report uses the wave response, one
/// window and scale bar per distance, and says "unresolved" where 110 µm-class pixels sit on
/// a 2 µm lattice. The prototype gets no T(θ) figure, and a one-line note instead.
///
/// Issue 26: the figure draws the model of the optics rows, so the square lattice (the RCWA's,
/// above the figure's cost bound at Λ/λ = 3.6, `FIGURE_RCWA_WORK`, today the rows' too) gets
/// no curve and a note naming the bound and the command,
/// and the single-hole BPM curve is checked on the hexagonal lattice of the same hole.
#[test]
fn report_wave_figure_and_psf_panels() {
    let dir = report_dir(
        r#"{"name": "litho", "collimator": {"height": "7.5 um", "pitch": "2 um", "wall": "1 um",
            "outline": {"rectangle": {"width": "0.1 mm", "depth": "0.1 mm"}}, "border": "10 um"},
            "optics": {"wavelengths": ["550 nm"], "distances": ["3 cm", "13 cm"]}}"#,
    );
    assert!(!dir.path().join("figures/fig-wave.svg").exists());
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(
        md.contains("above the report figure's cost bound")
            && md.contains("--pitch 2um --method rcwa`"),
        "{md}"
    );
    let hex = report_dir(
        r#"{"name": "litho-hex", "collimator": {"height": "7.5 um", "pitch": "2 um", "wall": "1 um",
            "lattice": "hexagonal",
            "outline": {"rectangle": {"width": "0.1 mm", "depth": "0.1 mm"}}, "border": "10 um"},
            "optics": {"wavelengths": ["550 nm"], "distances": ["3 cm", "13 cm"]}}"#,
    );
    let svg = std::fs::read_to_string(hex.path().join("figures/fig-wave.svg")).unwrap();
    assert!(svg.contains("data-method=\"bpm\""));
    let lines = tags(&svg, "polyline", "class=\"series\"");
    assert_eq!(lines.len(), 2, "one wave curve and the geometric one");
    let wave_line = lines
        .iter()
        .find(|t| t.contains("data-kind=\"wave\""))
        .unwrap();
    assert_eq!(svg_attr(wave_line, "data-wavelength-nm").unwrap(), "550");
    let pts = svg_pairs(&svg_attr(wave_line, "data-points").unwrap());
    assert!(pts.len() >= 20 && pts[0].0 == 0.0);
    let degs: Vec<f64> = pts.iter().map(|p| p.0).collect();
    let want = curve(&hole(1e-3, 7.5e-3, L, 1.5, 0.05), &degs);
    for (p, w) in pts.iter().zip(&want) {
        assert!(
            (p.1 - w).abs() < 1e-12,
            "θ = {}°: plotted {} vs {w}",
            p.0,
            p.1
        );
    }
    let geo_line = lines
        .iter()
        .find(|t| t.contains("data-kind=\"geometric\""))
        .unwrap();
    for (th, tg) in svg_pairs(&svg_attr(geo_line, "data-points").unwrap()) {
        let want = (1.0 - 7.5 * th.to_radians().tan() / 1.0).max(0.0);
        assert!((tg - want).abs() < 1e-12, "θ = {th}°: {tg} vs {want}");
    }
    // The wave curve at the geometric cut-off atan(a/H) = 7.59° is far from 0 (diffraction).
    let at8 = pts.iter().find(|p| p.0 >= 7.59).unwrap();
    assert!(at8.1 > 0.3 * want[0], "{at8:?}");

    // Fig. 5: wave PSFs, one window and one scale bar per distance, single emitter unresolved.
    let psf = std::fs::read_to_string(dir.path().join("figures/fig-psf.svg")).unwrap();
    let panels: Vec<&str> = psf.split("<g class=\"psf-panel\"").skip(1).collect();
    assert_eq!(panels.len(), 2);
    for p in panels {
        assert!(p.contains(" data-angular=\"wave\""), "{}", &p[..160]);
        let window: f64 = svg_attr(p, "data-window-mm").unwrap().parse().unwrap();
        let pixel: f64 = svg_attr(p, "data-pixel-mm").unwrap().parse().unwrap();
        assert!(pixel > 2e-3 / 2.0);
        let bars: Vec<String> = tags(p, "line", "class=\"scale-bar\"")
            .iter()
            .map(|t| svg_attr(t, "data-length-mm").unwrap())
            .collect();
        assert_eq!(bars.len(), 2);
        assert_eq!(bars[0], bars[1], "one scale per distance");
        let images = tags(p, "image", "class=\"psf-image\"");
        assert_eq!(images.len(), 1, "the single emitter is not drawn as moiré");
        let w: f64 = svg_attr(images[0], "data-window-mm")
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(w, window);
        assert!(p.contains("unresolved at this pixel size"));
        assert!(!p.contains("data-series=\"single emitter\""));
    }
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(
        md.contains("mapped to the distance"),
        "the approximation is stated"
    );
    assert!(md.contains("Wave optics: λ = 550 nm: diffraction-limited"));
    // The diffraction section states the regime beside the paper's PASS.
    assert!(md.contains("(the paper's cut-off criterion)"));
    assert!(md.contains("Wave optics: **NOT geometric**"));

    // The prototype: geometric, so no T(θ) figure; one note; both images on one window.
    let dir = report_dir(
        r#"{"name": "proto", "collimator": {"height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
            "outline": {"rectangle": {"width": "20 mm", "depth": "20 mm"}}}}"#,
    );
    assert!(!dir.path().join("figures/fig-wave.svg").exists());
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("the scalar wave model agrees with Eq. 1–6"));
    assert!(md.contains("Wave optics: **geometric**"));
    let psf = std::fs::read_to_string(dir.path().join("figures/fig-psf.svg")).unwrap();
    for p in psf.split("<g class=\"psf-panel\"").skip(1) {
        assert!(p.contains(" data-angular=\"geometric\""));
        let images = tags(p, "image", "class=\"psf-image\"");
        assert_eq!(images.len(), 2);
        assert_eq!(
            svg_attr(images[0], "data-window-mm"),
            svg_attr(images[1], "data-window-mm")
        );
        assert!(!p.contains("unresolved"));
    }
}

/// Not geometric → `solve` and the fabrication path (`build`'s summary, the report's
/// fabrication section) warn on stderr and in JSON, naming the regime and α; the 7.5 µm
/// design's square lattice is the RCWA's, above the summary's cost bound (issue 26), so the
/// warning says the wave model was not run and quotes the `--method rcwa` command rather than
/// a wave figure; the prototype raises no such warning.
#[test]
fn fab_and_solve_warn_when_not_geometric() {
    let named = |s: &str| {
        s.contains("diffraction-limited")
            && s.contains("α = 15.19°")
            && s.contains("not run here")
            && s.contains("--method rcwa`")
            && !s.contains("wave acceptance FWHM")
    };
    let out = soller(&[
        "solve",
        "--alpha",
        "15.19 deg",
        "--height",
        "7.5 um",
        "--wall",
        "1 um",
        "--json",
    ]);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.lines().filter(|l| l.starts_with("warning: ")).count() >= 3,
        "{err}"
    );
    assert!(named(&err), "{err}");
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ws = j["wave_warnings"].as_array().unwrap();
    assert_eq!(ws.len(), 3, "one per default wavelength");
    assert!(ws.iter().all(|w| named(w.as_str().unwrap())));
    let out = soller(&[
        "solve",
        "--alpha",
        "15.19 deg",
        "--height",
        "6 mm",
        "--wall",
        "0.8 mm",
        "--json",
    ]);
    assert!(out.status.success());
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));

    // build of a tiny 7.5 µm plate: stderr and summary.json's fabrication.wave_warnings.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("tiny.json");
    std::fs::write(
        &file,
        r#"{"name": "tiny-litho", "collimator": {"height": "7.5 um", "pitch": "2 um", "wall": "1 um",
            "outline": {"rectangle": {"width": "20 um", "depth": "20 um"}}, "border": "4 um"},
            "optics": {"wavelengths": ["550 nm"]}, "mesh": {"chord_tolerance": "0.1 um"}}"#,
    )
    .unwrap();
    let out_dir = dir.path().join("out");
    let out = soller(&[
        "build",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning: before fabricating") && named(&err),
        "{err}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    let fw = s["fabrication"]["wave_warnings"].as_array().unwrap();
    assert_eq!(fw.len(), 1);
    assert!(named(fw[0].as_str().unwrap()));
    // The report's fabrication section says it under the table.
    let d = soller::design::load(&file).unwrap();
    let ctx = soller::report::context(&d, None, None).unwrap();
    assert!(
        ctx.fab_notes.iter().any(|n| named(n)),
        "{:?}",
        ctx.fab_notes
    );
    // The prototype: no wave warning in its fabrication report.
    let proto = soller::design::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/prototype.json"),
    )
    .unwrap();
    let fab = proto
        .fab_report()
        .with_wave(&proto.optics_report().unwrap());
    assert!(fab.wave_warnings.is_empty());
}

/// Hexagonal holes: `optics` gives wave rows across flats (a = w − g) and across corners
/// (2a/√3), each with its own Fresnel number, geometric α = 2·atan(width/H) and simulated
/// acceptance; the wider direction accepts more. Widths and angles are recomputed here.
#[test]
fn hexagon_rows_across_flats_and_corners() {
    let o = soller(&[
        "optics",
        "--height",
        "30um",
        "--pitch",
        "12um",
        "--wall",
        "2um",
        "--hole",
        "hexagon",
        "--wavelength",
        "550nm",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = v["wave"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let (flats, corners) = (&rows[0], &rows[1]);
    assert_eq!(flats["direction"], "across flats");
    assert_eq!(corners["direction"], "across corners");
    let (a, h) = (10e-3, 30e-3);
    let ac = a * 2.0 / 3f64.sqrt();
    let g = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap();
    assert!((g(flats, "hole_um") - 10.0).abs() < 1e-9);
    assert!((g(corners, "hole_um") - ac * 1e3).abs() < 1e-9);
    assert!((g(flats, "alpha_geometric_deg") - 2.0 * (a / h).atan().to_degrees()).abs() < 1e-9);
    assert!((g(corners, "alpha_geometric_deg") - 2.0 * (ac / h).atan().to_degrees()).abs() < 1e-9);
    assert!((g(corners, "fresnel_number") - ac * ac / (L * h)).abs() < 1e-9);
    assert!((g(flats, "fresnel_number") - a * a / (L * h)).abs() < 1e-9);
    for r in rows {
        assert_eq!(r["source"], "simulation");
    }
    // The wave model along each direction: its own acceptance, the corners' the wider.
    let want = |w: f64| {
        wave::acceptance(&Hole::new(w, h, L, WallIndex::BLACK_RESIN).unwrap())
            .unwrap()
            .fwhm_deg
            .unwrap()
    };
    assert!((g(flats, "acceptance_fwhm_deg") - want(a)).abs() < 1e-6);
    assert!((g(corners, "acceptance_fwhm_deg") - want(ac)).abs() < 1e-6);
    assert!(g(corners, "acceptance_fwhm_deg") > g(flats, "acceptance_fwhm_deg"));
    // The warning across corners names the corners' α.
    let ws: Vec<&str> = v["wave_warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert!(
        ws.iter()
            .any(|w| w.contains("(across corners)") && w.contains("against α = 42.1°")),
        "{ws:?}"
    );
    // The table names both directions with their widths and α.
    let o = soller(&[
        "optics",
        "--height",
        "30um",
        "--pitch",
        "12um",
        "--wall",
        "2um",
        "--hole",
        "hexagon",
        "--wavelength",
        "550nm",
    ]);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("across flats: a = 10 µm, α = 36.87°"), "{s}");
    assert!(s.contains("across corners: a = 11.55 µm, α = 42.1°"), "{s}");
}
