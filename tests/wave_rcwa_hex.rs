//! 2-D RCWA of the hexagonal lattice of hexagonal holes (`wave::solve_hex`, `soller wave
//! --lattice hexagonal --method rcwa`) against fmmax (PyPI) and closed-form limits:
//!
//! * fmmax (JAX) with its Jones vector formulation, converged (tests/py/rcwa_hex_fmmax.py): the
//!   reference T of three lattices × two walls × two angles, run once (fmmax needs about a
//!   minute per case at 265 terms, too slow for the test run) with the values and their own
//!   163 → 265 term change quoted below;
//! * fmmax's plain Laurent (`FFT`) formulation live at equal truncation (37 orders, circular)
//!   against our Laurent mode: a code check of the orders, the hexagon's coefficients, the
//!   eigenmodes, the S-matrix and the order powers;
//! * energy conservation, the thin-plate limit, convergence in the orders.

#[path = "support/rcwa.rs"]
mod rcwa;

use std::process::Command;

use rcwa::{assert_matches, reported_transmission, run_python, wave_json};

use soller::wave::{HexLattice, HexRule, Symmetry, WallIndex, solve_hex, solve_hex_sym};

const LOSSLESS: WallIndex = WallIndex { n: 1.5, kappa: 0.0 };

fn lattice(pitch_um: f64, hole_um: f64, h_um: f64, l_um: f64, wall: WallIndex) -> HexLattice {
    HexLattice::new(
        pitch_um * 1e-3,
        hole_um * 1e-3,
        h_um * 1e-3,
        l_um * 1e-3,
        wall,
    )
    .unwrap()
}

/// (pitch, hole across flats, H, λ in µm, κ of a wall 1.5 + iκ, θ in degrees, T_s, T_p).
type Reference = (f64, f64, f64, f64, f64, f64, f64, f64);

/// fmmax 1.7.1 (jax 0.10.2), `Formulation.JONES_DIRECT`, circular truncation at 265 terms,
/// 400×400 grid along the lattice vectors with 4×4 sub-samples per pixel
/// (tests/py/rcwa_hex_fmmax.py). From 163 to 265 terms its values move by ≤ 1.5 % except the
/// 7.5 µm design with black resin (T(0) 5.42·10⁻⁴ → 5.20·10⁻⁴, 10°: ≤ 4.6 %); its s and p at
/// θ = 0, equal by symmetry, differ by ≤ 0.14 % (its staircased grid).
const FMMAX: [Reference; 12] = [
    (2.0, 1.0, 7.5, 0.55, 0.0, 0.0, 0.836254, 0.837378),
    (2.0, 1.0, 7.5, 0.55, 0.0, 10.0, 0.845404, 0.853807),
    (2.0, 1.0, 7.5, 0.55, 0.05, 0.0, 0.000519517, 0.000518275),
    (2.0, 1.0, 7.5, 0.55, 0.05, 10.0, 0.0012768, 0.00100334),
    (1.2, 0.8, 2.0, 0.5, 0.0, 0.0, 0.917012, 0.917024),
    (1.2, 0.8, 2.0, 0.5, 0.0, 10.0, 0.817696, 0.838484),
    (1.2, 0.8, 2.0, 0.5, 0.05, 0.0, 0.208147, 0.207997),
    (1.2, 0.8, 2.0, 0.5, 0.05, 10.0, 0.143217, 0.128107),
    (1.5, 1.0, 3.0, 0.65, 0.0, 0.0, 0.915521, 0.915479),
    (1.5, 1.0, 3.0, 0.65, 0.0, 10.0, 0.833347, 0.857518),
    (1.5, 1.0, 3.0, 0.65, 0.05, 0.0, 0.168122, 0.168),
    (1.5, 1.0, 3.0, 0.65, 0.05, 10.0, 0.0885086, 0.0797867),
];

/// The normal-vector rule at the default coarse orders (M = ⌈√3/2·Λ/λ⌉ + 3: 187 orders for
/// the 2 µm lattice, 127 and 91 for the others) matches fmmax's converged Jones formulation
/// within the 0.002 + 15 % for s and p: three lattices × two walls × two angles.
#[test]
fn normal_vector_rule_matches_fmmax_converged() {
    use rayon::prelude::*;
    let solved: Vec<_> = FMMAX
        .par_iter()
        .map(|&(p, a, h, l, kappa, th, ts, tp)| {
            let g = lattice(p, a, h, l, WallIndex { n: 1.5, kappa });
            let m = g.default_half_orders();
            (g, th, ts, tp, solve_hex(&g, th.to_radians(), m).unwrap(), m)
        })
        .collect();
    for (g, th, ts, tp, d, m) in solved {
        for (ours, want) in [(d.s.transmission, ts), (d.p.transmission, tp)] {
            eprintln!(
                "{} {} {} {} κ {} {th}° M {m}: ours {ours} fmmax {want} ({:+.2} %)",
                g.pitch * 1e3,
                g.hole * 1e3,
                g.height * 1e3,
                g.wavelength * 1e3,
                g.wall.kappa,
                100.0 * (ours - want) / want
            );
            assert!(
                (ours - want).abs() < 0.002 + 0.15 * want,
                "{g:?} {th}°: ours {ours} vs fmmax {want}"
            );
        }
    }
}

/// Our Laurent mode and fmmax's `FFT` formulation solve the same truncated problem (the 37
/// orders with m² − mn + n² ≤ 9; fmmax's coefficients from its sub-sampled grid): T, T_0th and
/// R agree for s and p on three lattices × two walls at θ = 6°.
#[test]
fn laurent_mode_equals_fmmax_fft_at_equal_truncation() {
    let geo = [
        (2.0, 1.0, 7.5, 0.55),
        (1.2, 0.8, 2.0, 0.5),
        (1.5, 1.0, 3.0, 0.65),
    ];
    let gs: Vec<HexLattice> = geo
        .iter()
        .flat_map(|&(p, a, h, l)| {
            [LOSSLESS, WallIndex::BLACK_RESIN]
                .into_iter()
                .map(move |w| lattice(p, a, h, l, w))
        })
        .collect();
    let cases: Vec<String> = gs
        .iter()
        .map(|g| {
            format!(
                "{{\"pitch_um\":{},\"hole_um\":{},\"height_um\":{},\"wavelength_um\":{},\
                 \"n\":{},\"kappa\":{},\"theta_deg\":6,\"terms\":37,\"formulation\":\"fft\"}}",
                g.pitch * 1e3,
                g.hole * 1e3,
                g.height * 1e3,
                g.wavelength * 1e3,
                g.wall.n,
                g.wall.kappa
            )
        })
        .collect();
    let refs = run_python("rcwa_hex_fmmax.py", &cases);
    for (g, r) in gs.iter().zip(&refs) {
        assert_eq!(r["terms"], 37);
        let d =
            solve_hex_sym(g, 6f64.to_radians(), 3, HexRule::Laurent, Symmetry::MirrorY).unwrap();
        assert_matches(&format!("{g:?}"), &d, r, 1e-3, 0.01);
    }
}

/// Convergence in the orders (lossless n = 1.5, Λ = 1.2 µm, a = 0.8 µm, H = 2 µm, 500 nm,
/// θ = 0): the normal-vector rule at 37, 61 and 91 orders (M = 3, 4, 5) is within 0.5 % of
/// fmmax's converged 0.91701 and the last refinement moves T by < 0.1 %.
#[test]
fn normal_vector_rule_converges_in_the_orders() {
    let g = lattice(1.2, 0.8, 2.0, 0.5, LOSSLESS);
    let t: Vec<f64> = [3, 4, 5]
        .iter()
        .map(|&m| {
            let d = solve_hex(&g, 0.0, m).unwrap();
            (d.s.transmission + d.p.transmission) / 2.0
        })
        .collect();
    eprintln!("T(0) at M = 3, 4, 5: {t:?}");
    let fmmax = FMMAX[4].6;
    assert!(t.iter().all(|x| (x - fmmax).abs() < 0.005 * fmmax), "{t:?}");
    assert!((t[2] - t[1]).abs() < 0.001 * t[2], "{t:?}");
}

/// R + T = 1 to 1e-6 for lossless walls (the symmetrised rule keeps E_t Hermitian), also at
/// high contrast (n = 3) and for a 1 mm tall plate; absorbing walls absorb.
#[test]
fn energy_is_conserved_for_lossless_walls() {
    for g in [
        lattice(2.0, 1.0, 7.5, 0.55, LOSSLESS),
        lattice(1.5, 0.7, 2.0, 0.45, WallIndex { n: 3.0, kappa: 0.0 }),
        lattice(2.0, 1.0, 1000.0, 0.55, LOSSLESS),
    ] {
        for th in [0.0f64, 7.0, 23.0] {
            let d = solve_hex(&g, th.to_radians(), 3).unwrap();
            for (pol, x) in [("s", d.s), ("p", d.p)] {
                let sum = x.reflection + x.transmission;
                assert!((sum - 1.0).abs() < 1e-6, "{g:?} {th}° {pol}: R+T = {sum}");
            }
        }
    }
    let g = lattice(2.0, 1.0, 7.5, 0.55, WallIndex::BLACK_RESIN);
    let d = solve_hex(&g, 5f64.to_radians(), 3).unwrap();
    assert!(d.s.reflection + d.s.transmission < 0.99, "{d:?}");
}

/// H → 0: the plate vanishes; everything goes straight through in the 0th order.
#[test]
fn thin_plate_vanishes() {
    let g = lattice(2.0, 1.0, 1e-4, 0.55, WallIndex::BLACK_RESIN);
    let d = solve_hex(&g, 11f64.to_radians(), 3).unwrap();
    for x in [d.s, d.p] {
        assert!(x.transmission_0th > 0.999, "{d:?}");
        assert!(x.reflection < 1e-3, "{d:?}");
    }
}

/// `soller wave --lattice hexagonal --pitch … --method auto`: picks rcwa for Λ/λ ≤ 8 and names
/// the hexagonal lattice; the JSON has every key, the total order counts inside the circles
/// (M = 2: 19 orders, refined to M = 3: 37), values equal to the library's at the refined
/// count, the hexagon's open fraction and geometric T, and a number only where converged.
/// Bad input is one line naming the flag, exit code 2.
#[test]
fn cli_hexagonal_rcwa_reports_orders_and_convergence() {
    let bin = env!("CARGO_BIN_EXE_soller");
    let v = wave_json(&["--lattice", "hexagonal"]);
    assert_eq!(v["method"], "rcwa");
    let note = v["method_note"].as_str().unwrap();
    assert!(note.starts_with("auto: Λ/λ = 2.4 ≤ 8"), "{note}");
    assert!(
        note.contains("hexagonal lattice of hexagonal holes"),
        "{note}"
    );
    assert_eq!(v["convergence"]["orders_coarse"], 19);
    assert_eq!(v["orders"], 37);
    let g = lattice(1.2, 0.8, 2.0, 0.5, WallIndex::BLACK_RESIN);
    let f = (0.8f64 / 1.2).powi(2);
    assert!((v["open_fraction"].as_f64().unwrap() - f).abs() < 1e-6);
    for (i, th) in [0.0f64, 4.0].iter().enumerate() {
        let d = solve_hex(&g, th.to_radians(), 3).unwrap();
        let want = (d.s.transmission + d.p.transmission) / 2.0;
        let got = reported_transmission(&v, i);
        assert!((got - want).abs() < 1e-5 * (1.0 + want), "{got} vs {want}");
        // The hexagon's overlap with its exit shifted by H·tanθ across the flats.
        let s = 2.0 * th.to_radians().tan() / 0.8;
        let want_geo = f * (1.0 - s) * (1.0 - s / 3.0);
        let geo = v["transmission_geometric"][i].as_f64().unwrap();
        assert!((geo - want_geo).abs() < 1e-5, "{geo} vs {want_geo}");
    }
    for (args, flag) in [
        (&["--hole", "1um", "--lattice", "triangle"][..], "--lattice"),
        (
            &["--hole", "1um", "--lattice", "hexagonal", "--orders", "33"][..],
            "--orders",
        ),
        (&["--hole", "2um", "--lattice", "hexagonal"][..], "--hole"),
    ] {
        let mut all = vec![
            "wave", "--pitch", "2um", "--height", "1um", "--method", "rcwa",
        ];
        all.extend_from_slice(args);
        let out = Command::new(bin).args(&all).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{all:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(flag), "{all:?}: {err}");
    }
}
