//! 1-D RCWA (`wave::solve_1d`, `soller wave --method rcwa-1d`) against an independent RCWA from
//! PyPI (grcwa, tests/py/rcwa1d_grcwa.py) and against closed-form limits.

// The 2-D tests' helpers: only the Python runner is used here.
#[allow(dead_code)]
#[path = "support/rcwa.rs"]
mod support;

use std::process::Command;

use soller::wave::{Lamellar, Polarisation, WallIndex, solve_1d};

const LOSSLESS: WallIndex = WallIndex { n: 1.5, kappa: 0.0 };

fn lattice(pitch_um: f64, hole_um: f64, h_um: f64, l_um: f64, wall: WallIndex) -> Lamellar {
    Lamellar::new(
        pitch_um * 1e-3,
        hole_um * 1e-3,
        h_um * 1e-3,
        l_um * 1e-3,
        wall,
    )
    .unwrap()
}

/// grcwa's (T, T0) for each case: (lattice, θ in degrees, polarisation, orders).
fn grcwa(cases: &[(Lamellar, f64, Polarisation, usize)]) -> Vec<(f64, f64)> {
    let json: Vec<String> = cases
        .iter()
        .map(|(g, th, pol, n)| {
            format!(
                "{{\"pitch_um\":{},\"hole_um\":{},\"height_um\":{},\"wavelength_um\":{},\
                 \"n\":{},\"kappa\":{},\"theta_deg\":{},\"pol\":\"{}\",\"orders\":{}}}",
                g.pitch * 1e3,
                g.hole * 1e3,
                g.height * 1e3,
                g.wavelength * 1e3,
                g.wall.n,
                g.wall.kappa,
                th,
                if *pol == Polarisation::S { "s" } else { "p" },
                n
            )
        })
        .collect();
    support::run_python("rcwa1d_grcwa.py", &json)
        .iter()
        .map(|r| (r["T"].as_f64().unwrap(), r["T0"].as_f64().unwrap()))
        .collect()
}

fn lattices() -> Vec<Lamellar> {
    let walls = [LOSSLESS, WallIndex::BLACK_RESIN];
    let geo = [
        (2.0, 1.0, 7.5, 0.55),
        (1.5, 1.0, 3.0, 0.45),
        (3.0, 2.0, 5.0, 0.65),
    ];
    walls
        .iter()
        .flat_map(|&w| geo.iter().map(move |&(p, a, h, l)| lattice(p, a, h, l, w)))
        .collect()
}

/// TE (E along the slits) has no factorisation issue, so both codes solve the same truncated
/// problem: they must agree closely at equal truncation (three lattices, two walls).
#[test]
fn te_equals_grcwa_at_equal_truncation() {
    let n = 31;
    let cases: Vec<_> = lattices()
        .into_iter()
        .map(|g| (g, 6.0, Polarisation::S, n))
        .collect();
    let refs = grcwa(&cases);
    for ((g, th, pol, n), (t_ref, t0_ref)) in cases.iter().zip(refs) {
        let d = solve_1d(g, *pol, th.to_radians(), (n - 1) / 2).unwrap();
        let tol = |r: f64| 5e-4 + 0.005 * r;
        assert!(
            (d.transmission - t_ref).abs() < tol(t_ref),
            "{g:?}: T {} vs grcwa {t_ref}",
            d.transmission
        );
        assert!(
            (d.transmission_0th - t0_ref).abs() < tol(t0_ref),
            "{g:?}: T0 {} vs grcwa {t0_ref}",
            d.transmission_0th
        );
    }
}

/// TM (p) with Li's inverse rule converges in a few tens of orders; grcwa's Laurent rule needs
/// hundreds. Ours at 31 orders must match grcwa at 241 within 0.002 + 15 % (the bar),
/// and ours must have moved less between 31 and 45 orders than grcwa between 31 and 241.
#[test]
fn tm_with_li_rule_converges_to_grcwa_with_many_orders() {
    let lats = [
        lattice(2.0, 1.0, 7.5, 0.55, LOSSLESS),
        lattice(2.0, 1.0, 7.5, 0.55, WallIndex::BLACK_RESIN),
    ];
    let mut cases = Vec::new();
    for g in lats {
        cases.push((g, 5.0, Polarisation::P, 31));
        cases.push((g, 5.0, Polarisation::P, 241));
    }
    let refs = grcwa(&cases);
    for (k, g) in lats.iter().enumerate() {
        let (coarse_ref, fine_ref) = (refs[2 * k], refs[2 * k + 1]);
        let ours = solve_1d(g, Polarisation::P, 5f64.to_radians(), 15).unwrap();
        let ours_hi = solve_1d(g, Polarisation::P, 5f64.to_radians(), 22).unwrap();
        for (a, r) in [
            (ours.transmission, fine_ref.0),
            (ours.transmission_0th, fine_ref.1),
        ] {
            assert!((a - r).abs() < 0.002 + 0.15 * r, "{g:?}: {a} vs grcwa {r}");
        }
        let moved_ours = (ours.transmission_0th - ours_hi.transmission_0th).abs();
        let moved_ref = (coarse_ref.1 - fine_ref.1).abs();
        assert!(
            moved_ours < moved_ref,
            "Li's rule should converge faster: ours moved {moved_ours}, Laurent {moved_ref}"
        );
    }
}

/// R + T = 1 to 1e-6 for lossless walls, including a high-contrast wall and a tall plate
/// (a transfer-matrix form overflows there: the evanescent modes grow as exp(|q|·k₀H)).
#[test]
fn energy_is_conserved_for_lossless_walls() {
    for g in [
        lattice(2.0, 1.0, 7.5, 0.55, LOSSLESS),
        lattice(1.5, 0.7, 2.0, 0.45, WallIndex { n: 3.0, kappa: 0.0 }),
        lattice(2.0, 1.0, 1000.0, 0.55, LOSSLESS),
    ] {
        for th in [0.0, 7.0, 23.0] {
            for pol in [Polarisation::S, Polarisation::P] {
                let d = solve_1d(&g, pol, f64::to_radians(th), 12).unwrap();
                let sum = d.reflection + d.transmission;
                assert!((sum - 1.0).abs() < 1e-6, "{g:?} {th}° {pol:?}: R+T = {sum}");
            }
        }
    }
    // Absorbing walls absorb.
    let g = lattice(2.0, 1.0, 7.5, 0.55, WallIndex::BLACK_RESIN);
    let d = solve_1d(&g, Polarisation::S, 0.1, 12).unwrap();
    assert!(d.reflection + d.transmission < 0.99);
}

/// H → 0: the plate vanishes, everything goes straight through in the 0th order.
#[test]
fn thin_plate_vanishes() {
    let g = lattice(2.0, 1.0, 1e-4, 0.55, WallIndex::BLACK_RESIN);
    for pol in [Polarisation::S, Polarisation::P] {
        let d = solve_1d(&g, pol, 0.2, 12).unwrap();
        assert!(d.transmission_0th > 0.999, "{pol:?}: {d:?}");
        assert!(d.reflection < 1e-3, "{pol:?}: {d:?}");
    }
}

/// Large Fresnel number (a²/(λH) = 50), opaque index-matched walls (n = 1 + 0.1i, absorption
/// length 0.2 µm, so little reflection and no light through the wall): T(θ) approaches
/// open fraction × max(0, 1 − H·tanθ/a) within 0.002 + 10 % (measured: 0° within 5 %, 35°
/// +6.8 %: residual Fresnel diffraction and grazing wall reflection).
#[test]
fn geometric_limit_at_large_fresnel_number() {
    let g = lattice(7.5, 5.0, 2.0, 0.25, WallIndex { n: 1.0, kappa: 0.1 });
    let f = g.hole / g.pitch;
    for th in [0.0f64, 35.0] {
        let geo = f * (1.0 - g.height * th.to_radians().tan() / g.hole).max(0.0);
        let t: f64 = [Polarisation::S, Polarisation::P]
            .iter()
            .map(|&p| solve_1d(&g, p, th.to_radians(), 40).unwrap().transmission / 2.0)
            .sum();
        assert!(
            (t - geo).abs() < 0.002 + 0.10 * geo,
            "{th}°: T {t} vs geometric {geo}"
        );
    }
}

/// `soller wave --method rcwa-1d`: the JSON keys, a converged estimate, the order count, and
/// bad input named by flag.
#[test]
fn cli_rcwa_1d_reports_orders_and_convergence() {
    let bin = env!("CARGO_BIN_EXE_soller");
    let out = Command::new(bin)
        .args([
            "wave", "--pitch", "2um", "--hole", "1um", "--height", "7.5um", "--angles", "0,4",
            "--method", "rcwa-1d", "--orders", "21", "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in [
        "angles_deg",
        "transmission",
        "transmission_s",
        "transmission_p",
        "transmission_0th",
        "transmission_hole",
        "orders",
        "convergence",
        "method",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["method"], "rcwa-1d");
    assert_eq!(v["orders"], 31);
    assert_eq!(v["convergence"]["orders_coarse"], 21);
    let g = lattice(2.0, 1.0, 7.5, 0.55, WallIndex::BLACK_RESIN);
    for (i, th) in [0.0f64, 4.0].iter().enumerate() {
        let t = v["transmission"][i].as_f64();
        let c = v["convergence"]["converged_at"][i].as_bool().unwrap();
        // A number only when converged; otherwise null and the estimate elsewhere.
        assert_eq!(t.is_some(), c);
        let s = solve_1d(&g, Polarisation::S, th.to_radians(), 15).unwrap();
        let p = solve_1d(&g, Polarisation::P, th.to_radians(), 15).unwrap();
        let want = (s.transmission + p.transmission) / 2.0;
        let got = t
            .or(v["convergence"]["unconverged_estimate"][i].as_f64())
            .unwrap();
        assert!((got - want).abs() < 1e-5, "{got} vs {want}");
        let hole = v["transmission_hole"][i].as_f64().unwrap_or(got / 0.5);
        assert!((hole - got / 0.5).abs() < 1e-5);
    }
    for (args, flag) in [
        (vec!["--method", "rcwa-1d"], "--method"),
        (vec!["--method", "rcwa"], "--method"),
        (vec!["--pitch", "1um"], "--hole"),
        (vec!["--pitch", "2um", "--orders", "20"], "--orders"),
    ] {
        let out = Command::new(bin)
            .args(["wave", "--hole", "1um", "--height", "7.5um"])
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flag), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
}

/// The BPM's high-contrast caveat states its error against this RCWA: re-measured here on the
/// 1 µm × 7.5 µm hole (1.5 + 0.05i, 550 nm) against the converged 1-D RCWA of the same slits at
/// pitch 2 µm (unpolarised, per hole), both ratios within 10 % of the stated ones, and the
/// caveat `soller wave` prints for that wall carries them (and no longer a ±40 %).
#[test]
fn bpm_caveat_states_its_error_against_rcwa() {
    use soller::wave::{self, BPM_OVER_RCWA_AT_0_DEG, Grid, Hole, RCWA_OVER_BPM_AT_10_DEG};
    let wall = WallIndex::BLACK_RESIN;
    assert_eq!((wall.n, wall.kappa), (1.5, 0.05));
    let angles = [0.0f64.to_radians(), 10.0f64.to_radians()];
    let hole = Hole::new(1e-3, 7.5e-3, 550e-6, wall).unwrap();
    let grid = Grid::auto(&hole).unwrap();
    let bpm = wave::transmission_curve_on(&hole, &grid, &angles).unwrap();
    let g = lattice(2.0, 1.0, 7.5, 0.55, wall);
    let c = wave::curve_1d(&g, &angles, None).unwrap();
    let rcwa: Vec<f64> = c
        .points
        .iter()
        .map(|p| {
            assert!(p.converged, "RCWA not converged at {}: {p:?}", p.theta);
            p.transmission / g.open_fraction()
        })
        .collect();
    let (r0, r10) = (bpm[0] / rcwa[0], rcwa[1] / bpm[1]);
    eprintln!(
        "BPM {bpm:?} RCWA per hole {rcwa:?}: BPM/RCWA at 0° {r0:.3}, RCWA/BPM at 10° {r10:.3}"
    );
    assert!((r0 / BPM_OVER_RCWA_AT_0_DEG - 1.0).abs() < 0.1, "{r0}");
    assert!((r10 / RCWA_OVER_BPM_AT_10_DEG - 1.0).abs() < 0.1, "{r10}");
    let caveat = wave::caveats(wall).join(" ");
    assert!(
        caveat.contains(&format!("{BPM_OVER_RCWA_AT_0_DEG}× too high at 0°")),
        "{caveat}"
    );
    assert!(
        caveat.contains(&format!("{RCWA_OVER_BPM_AT_10_DEG}× too low at 10°")),
        "{caveat}"
    );
    assert!(!caveat.contains("±40"), "{caveat}");
}
