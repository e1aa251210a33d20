//! 2-D RCWA (`wave::solve_2d`, `soller wave --method rcwa`) of a square lattice of square holes
//! against independent RCWA codes from PyPI and against closed-form limits:
//!
//! * fmmax (JAX) with its Jones vector formulation, converged (tests/py/rcwa2d_fmmax.py): the
//!   reference T of three lattices × two walls, run once (fmmax needs ~1 min per case at 150–250
//!   terms, too slow for the test run) with the values and their own 150 → 250 term change
//!   quoted below;
//! * grcwa at equal truncation against our plain-Laurent mode (tests/py/rcwa2d_grcwa.py, run
//!   live): a code check of the eigenmodes, the S-matrix and the order powers;
//! * energy conservation, the thin-plate limit, convergence in the orders.

#[path = "support/rcwa.rs"]
mod rcwa;

use std::process::Command;

use rcwa::{assert_matches, reported_transmission, run_python, wave_json};

use soller::wave::{Factorisation, SquareLattice, WallIndex, solve_2d, solve_2d_with};

const LOSSLESS: WallIndex = WallIndex { n: 1.5, kappa: 0.0 };

fn lattice(pitch_um: f64, hole_um: f64, h_um: f64, l_um: f64, wall: WallIndex) -> SquareLattice {
    SquareLattice::new(
        pitch_um * 1e-3,
        hole_um * 1e-3,
        h_um * 1e-3,
        l_um * 1e-3,
        wall,
    )
    .unwrap()
}

fn case_json(g: &SquareLattice, theta_deg: f64, extra: &str) -> String {
    format!(
        "{{\"pitch_um\":{},\"hole_um\":{},\"height_um\":{},\"wavelength_um\":{},\"n\":{},\
         \"kappa\":{},\"theta_deg\":{theta_deg},{extra}}}",
        g.pitch * 1e3,
        g.hole * 1e3,
        g.height * 1e3,
        g.wavelength * 1e3,
        g.wall.n,
        g.wall.kappa,
    )
}

/// Three lattices (pitch, hole, H, λ in µm), each with two walls.
fn lattices() -> Vec<SquareLattice> {
    let geo = [
        (2.0, 1.0, 7.5, 0.55),
        (1.2, 0.8, 2.0, 0.5),
        (1.5, 1.0, 3.0, 0.65),
    ];
    geo.iter()
        .flat_map(|&(p, a, h, l)| {
            [LOSSLESS, WallIndex::BLACK_RESIN]
                .into_iter()
                .map(move |w| lattice(p, a, h, l, w))
        })
        .collect()
}

/// (pitch, hole, H, λ in µm, κ, θ in degrees, T_s, T_p).
type Reference = (f64, f64, f64, f64, f64, f64, f64, f64);

/// fmmax 1.7.1 (jax 0.10.2), `Formulation.JONES_DIRECT`, circular truncation at 241 terms,
/// 400×400 grid (tests/py/rcwa2d_fmmax.py; from 145 to 241 terms the values move by ≤ 1 %
/// except the 7.5 µm design: lossless T(0) 0.804 → 0.779, black resin 8.0e-4 → 5.9e-4):
/// (pitch, hole, H, λ in µm, κ of a wall 1.5 + iκ, θ in degrees, T_s, T_p).
const FMMAX: [Reference; 12] = [
    (2.0, 1.0, 7.5, 0.55, 0.0, 0.0, 0.778553, 0.778553),
    (2.0, 1.0, 7.5, 0.55, 0.0, 10.0, 0.871402, 0.87114),
    (2.0, 1.0, 7.5, 0.55, 0.05, 0.0, 0.000591812, 0.000591814),
    (2.0, 1.0, 7.5, 0.55, 0.05, 10.0, 0.00269806, 0.000218596),
    (1.2, 0.8, 2.0, 0.5, 0.0, 0.0, 0.918468, 0.918468),
    (1.2, 0.8, 2.0, 0.5, 0.0, 10.0, 0.912969, 0.884458),
    (1.2, 0.8, 2.0, 0.5, 0.05, 0.0, 0.23222, 0.23222),
    (1.2, 0.8, 2.0, 0.5, 0.05, 10.0, 0.203792, 0.164494),
    (1.5, 1.0, 3.0, 0.65, 0.0, 0.0, 0.904935, 0.904935),
    (1.5, 1.0, 3.0, 0.65, 0.0, 10.0, 0.923979, 0.915877),
    (1.5, 1.0, 3.0, 0.65, 0.05, 0.0, 0.20477, 0.20477),
    (1.5, 1.0, 3.0, 0.65, 0.05, 10.0, 0.170936, 0.128752),
];

/// Li's rules at the default coarse orders ((2M + 1)², M = ⌈Λ/λ⌉ + 3: 225 orders for the
/// 2 µm lattice, 169 for the others) match fmmax's converged vector formulation within the
/// issue's 0.002 + 15 % for s and p: three lattices × two walls × two angles (measured at 225
/// orders with `soller wave`: within 2 %).
#[test]
fn li_rule_matches_fmmax_converged() {
    use rayon::prelude::*;
    // The twelve solves in parallel (the test binary's other tests finish long before).
    let solved: Vec<_> = FMMAX
        .par_iter()
        .map(|&(p, a, h, l, kappa, th, ts, tp)| {
            let g = lattice(p, a, h, l, WallIndex { n: 1.5, kappa });
            (g, th, ts, tp, both(&g, th, g.default_half_orders()))
        })
        .collect();
    for (g, th, ts, tp, d) in solved {
        for (ours, want) in [(d.s.transmission, ts), (d.p.transmission, tp)] {
            eprintln!("{g:?} {th}°: ours {ours} fmmax {want}");
            assert!(
                (ours - want).abs() < 0.002 + 0.15 * want,
                "{g:?} {th}°: ours {ours} vs fmmax {want}"
            );
        }
    }
}

fn both(g: &SquareLattice, theta_deg: f64, m: usize) -> soller::wave::Diffraction2d {
    solve_2d(g, theta_deg.to_radians(), m).unwrap()
}

/// Our plain-Laurent mode and grcwa (Laurent, parallelogramic truncation) solve the same
/// truncated problem: T and T_0th agree for s and p on three lattices × two walls.
#[test]
fn laurent_mode_equals_grcwa_at_equal_truncation() {
    let cases: Vec<String> = lattices()
        .iter()
        .map(|g| case_json(g, 6.0, "\"orders_axis\":5,\"grid\":600"))
        .collect();
    let refs = run_python("rcwa2d_grcwa.py", &cases);
    for (g, r) in lattices().iter().zip(&refs) {
        let d = solve_2d_with(g, 6f64.to_radians(), 2, Factorisation::Laurent).unwrap();
        assert_matches(&format!("{g:?}"), &d, r, 1e-4, 0.01);
    }
}

/// Convergence in the orders (lossless n = 1.5, Λ = 1.2 µm, a = 0.8 µm, H = 2 µm, 500 nm,
/// θ = 0): Li's rules at 5², 7², 9² orders are all within 1 % of fmmax's converged 0.91847 and
/// the last refinement moves T by < 0.5 % (measured 0.911, 0.918, 0.916).
#[test]
fn li_rule_converges_in_the_orders() {
    let g = lattice(1.2, 0.8, 2.0, 0.5, LOSSLESS);
    let li: Vec<f64> = [2, 3, 4]
        .iter()
        .map(|&m| {
            let d = solve_2d(&g, 0.0, m).unwrap();
            (d.s.transmission + d.p.transmission) / 2.0
        })
        .collect();
    let fmmax = FMMAX[4].6;
    assert!(
        li.iter().all(|t| (t - fmmax).abs() < 0.01 * fmmax),
        "{li:?}"
    );
    assert!((li[2] - li[1]).abs() < 0.005 * li[2], "{li:?}");
}

/// R + T = 1 to 1e-6 for lossless walls, also at high contrast (n = 3) and for a 1 mm tall
/// plate (a transfer-matrix form overflows there); absorbing walls absorb.
#[test]
fn energy_is_conserved_for_lossless_walls() {
    for g in [
        lattice(2.0, 1.0, 7.5, 0.55, LOSSLESS),
        lattice(1.5, 0.7, 2.0, 0.45, WallIndex { n: 3.0, kappa: 0.0 }),
        lattice(2.0, 1.0, 1000.0, 0.55, LOSSLESS),
    ] {
        for th in [0.0, 7.0, 23.0] {
            let d = both(&g, th, 3);
            for (pol, x) in [("s", d.s), ("p", d.p)] {
                let sum = x.reflection + x.transmission;
                assert!((sum - 1.0).abs() < 1e-6, "{g:?} {th}° {pol}: R+T = {sum}");
            }
        }
    }
    let d = both(
        &lattice(2.0, 1.0, 7.5, 0.55, WallIndex::BLACK_RESIN),
        5.0,
        3,
    );
    assert!(d.s.reflection + d.s.transmission < 0.99, "{d:?}");
}

/// H → 0: the plate vanishes; everything goes straight through in the 0th order.
#[test]
fn thin_plate_vanishes() {
    let d = both(
        &lattice(2.0, 1.0, 1e-4, 0.55, WallIndex::BLACK_RESIN),
        11.0,
        3,
    );
    for x in [d.s, d.p] {
        assert!(x.transmission_0th > 0.999, "{d:?}");
        assert!(x.reflection < 1e-3, "{d:?}");
    }
}

/// `soller wave --pitch … --method auto`: picks rcwa for Λ/λ ≤ 8 and says so; the JSON has
/// every key, the total order counts, values equal to the library's at the refined count, and
/// a number only where converged.
#[test]
fn cli_rcwa_reports_orders_and_convergence() {
    let bin = env!("CARGO_BIN_EXE_soller");
    let v = wave_json(&[]);
    assert_eq!(v["method"], "rcwa");
    assert!(
        v["method_note"]
            .as_str()
            .unwrap()
            .starts_with("auto: Λ/λ = 2.4 ≤ 8")
    );
    assert_eq!(v["convergence"]["orders_coarse"], 25);
    assert_eq!(v["orders"], 49);
    let g = lattice(1.2, 0.8, 2.0, 0.5, WallIndex::BLACK_RESIN);
    let f = (0.8f64 / 1.2).powi(2);
    assert!((v["open_fraction"].as_f64().unwrap() - f).abs() < 1e-6);
    for (i, th) in [0.0f64, 4.0].iter().enumerate() {
        let d = both(&g, *th, 3);
        let want = (d.s.transmission + d.p.transmission) / 2.0;
        let got = reported_transmission(&v, i);
        assert!((got - want).abs() < 1e-5 * (1.0 + want), "{got} vs {want}");
        let geo = v["transmission_geometric"][i].as_f64().unwrap();
        let want_geo = f * (1.0 - 2.0 * th.to_radians().tan() / 0.8);
        assert!((geo - want_geo).abs() < 1e-5, "{geo} vs {want_geo}");
    }
    let out = Command::new(bin)
        .args([
            "wave", "--pitch", "2um", "--hole", "1um", "--height", "1um", "--method", "rcwa",
            "--orders", "33",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--orders"));
}
