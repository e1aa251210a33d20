//! The paper's numbers (Koppelhuber & Bimber 2017) and independent derivations, checked
//! against `soller::optics`. Reference values come from the paper text or
//! `shared/reference/optics.md`, never from soller's own output.

use soller::optics::{self, HoleShape};
use std::f64::consts::PI;

const DEG: f64 = PI / 180.0;

/// Prototype: H = 6 mm, w = 1.6 mm, g = 0.8 mm (Section 4).
const H: f64 = 6.0;
const W: f64 = 1.6;
const G: f64 = 0.8;

#[test]
fn prototype_alpha_is_15_19_deg() {
    let a = optics::hole_width(W, G).unwrap();
    let alpha = optics::alpha_rad(H, a, 0.0).unwrap() / DEG;
    println!("prototype alpha = {alpha} deg");
    assert!((alpha - 15.19).abs() < 0.01, "{alpha}");
    // Independent: 2·atan(0.8/6) = 15.18929° (optics.md: exact α is 15.189…°).
    assert!((alpha - 2.0 * (0.8f64 / 6.0).atan().to_degrees()).abs() < 1e-12);
}

#[test]
fn prototype_light_gathering_sqrt_is_0_033() {
    let alpha = optics::alpha_rad(H, W - G, 0.0).unwrap();
    let na = optics::numerical_aperture(alpha);
    let f = optics::transmission_1d(W, G);
    let l = optics::light_gathering(na, f);
    println!("prototype NA = {na}, f = {f}, L = {l}");
    assert_eq!((l.sqrt() * 1000.0).round() / 1000.0, 0.033);
    // optics.md: NA·f = 0.13216 × 0.25 = 0.03304, exact L = 0.0010917, paper L = 0.001089.
    assert!((na - 0.13216).abs() < 1e-5, "{na}");
    assert!((l - 0.0010917).abs() < 1e-7, "{l}");
    assert!((optics::light_gathering_paper(na, f) - 0.001089).abs() < 1e-12);
    // Bound NA²/4 (Eq. 6).
    assert!((optics::light_gathering_bound(na) - na * na / 4.0).abs() < 1e-15);
    assert!(l < optics::light_gathering_bound(na));
}

#[test]
fn paper_table_of_worked_cases() {
    // (H, w, g, L paper, L exact) from optics.md's table; all α = 15.19°.
    for (h, w, g, lp, le) in [
        (6.0, 1.6, 0.8, 0.001089, 0.0010917),
        (0.0075, 0.002, 0.001, 0.001089, 0.0010917),
        (0.3, 0.041, 0.001, 0.004096, 0.0041564),
    ] {
        let alpha = optics::alpha_rad(h, w - g, 0.0).unwrap();
        assert!((alpha / DEG - 15.19).abs() < 0.01, "{h}: {}", alpha / DEG);
        let na = optics::numerical_aperture(alpha);
        let f = optics::transmission_1d(w, g);
        assert!(
            (optics::light_gathering_paper(na, f) - lp).abs() < 1e-12,
            "{h}"
        );
        assert!((optics::light_gathering(na, f) - le).abs() < 2e-7, "{h}");
    }
}

/// Eq. 1 against a direct construction of the steepest ray: walls radial about the centre of
/// curvature, the LC side at radius R = |r|, the scene side at R + H (convex) or R − H
/// (concave), the hole spanning the chord a on the LC side. The ray runs from one inner
/// corner to the opposite outer corner; α is twice its angle to the hole axis.
fn alpha_by_construction(h: f64, a: f64, r: f64) -> f64 {
    let big_r = r.abs();
    let theta = (a / (2.0 * big_r)).asin();
    let outer = if r > 0.0 { big_r + h } else { big_r - h };
    let p1 = (-big_r * theta.sin(), big_r * theta.cos());
    let p2 = (outer * theta.sin(), outer * theta.cos());
    let (dx, dy) = (p2.0 - p1.0, p2.1 - p1.1);
    2.0 * dx.abs().atan2(dy.abs())
}

#[test]
fn eq1_matches_geometric_construction() {
    for &(h, a) in &[(6.0f64, 0.8f64), (0.3, 0.04), (1.0, 1.5), (2.0, 0.1)] {
        for &r in &[150.0f64, 20.0, 3.0, -150.0, -20.0, -(h + 0.5)] {
            if (a / (2.0 * r)).abs() >= 1.0 {
                continue;
            }
            let got = optics::alpha_rad(h, a, 1.0 / r).unwrap();
            let want = alpha_by_construction(h, a, r);
            assert!(
                (got - want).abs() < 1e-10,
                "H {h} a {a} r {r}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn eq1_domain_errors() {
    // |a·κ/2| ≥ 1.
    assert!(optics::alpha_rad(6.0, 0.8, 1.0 / 0.4).is_err());
    assert!(optics::alpha_rad(6.0, 0.8, 1.0 / 0.41).is_ok());
    // Denominator a² + a²Hκ + H² ≤ 0: H = 1, a = 1, r = −0.4 → 1 − 2.5 + 1 = −0.5.
    let e = optics::alpha_rad(1.0, 1.0, -1.0 / 0.4)
        .unwrap_err()
        .to_string();
    assert!(e.contains("a² + a²·H·κ + H²"), "{e}");
    // Concave with |r| ≤ H.
    assert!(optics::alpha_rad(6.0, 0.8, -1.0 / 6.0).is_err());
    assert!(optics::alpha_rad(6.0, 0.8, -1.0 / 6.5).is_ok());
}

#[test]
fn fig9_curvature_claims() {
    // W = 20 cm bent to β = 180°: κ = π / 200 mm = 0.0157 mm⁻¹ (paper rounds to 0.016).
    let kappa = PI / 200.0;
    assert!((optics::beta_rad(200.0, kappa) - PI).abs() < 1e-12);
    assert!((kappa - 0.0157).abs() < 5e-5, "{kappa}");
    // "Small angles": α₀ → 0, here a = H·1e-5 (α₀ ≈ 0.0011°), at the κ of that 180° bend.
    // Small-hole limit: α_κ/α₀ = 1 + H·κ/2 (optics.md), i.e. 1.0471 at 6 mm, 1.00236 at 0.3 mm.
    for (h, bound, expect) in [
        (6.0, 0.05, 1.0 + 6.0 * kappa / 2.0),
        (0.3, 0.003, 1.0 + 0.3 * kappa / 2.0),
    ] {
        let a = h * 1e-5;
        let a0 = optics::alpha_rad(h, a, 0.0).unwrap();
        for k in [kappa, -kappa] {
            let ak = optics::alpha_rad(h, a, k).unwrap();
            let change = (ak / a0 - 1.0).abs();
            println!(
                "H = {h} mm, κ = {k:.5}: α changes by {:.4}%",
                change * 100.0
            );
            assert!(change < bound, "H {h}: {change}");
            assert!(
                (change - (expect - 1.0)).abs() < 1e-4,
                "H {h}: {change} vs {expect}"
            );
        }
        // And at the prototype's 15.19°, the change is still below the bound.
        let a = h * (7.5947f64 * DEG).tan();
        let a0 = optics::alpha_rad(h, a, 0.0).unwrap();
        let ak = optics::alpha_rad(h, a, kappa).unwrap();
        assert!((ak / a0 - 1.0).abs() < bound);
    }
}

#[test]
fn fov_is_alpha_plus_beta() {
    let a = optics::alpha_rad(0.3, 0.04, PI / 200.0).unwrap();
    let b = optics::beta_rad(200.0, PI / 200.0);
    assert!((optics::fov_rad(a, b) / DEG - (a / DEG + 180.0)).abs() < 1e-9);
    // Concave: the directions seen still span α + |W·κ| (cones converge, then cross).
    let a = optics::alpha_rad(0.3, 0.04, -PI / 200.0).unwrap();
    let b = optics::beta_rad(200.0, -PI / 200.0);
    assert!((b / DEG + 180.0).abs() < 1e-9);
    assert!((optics::fov_rad(a, b) / DEG - (a / DEG + 180.0)).abs() < 1e-9);
}

#[test]
fn blur_diameter_eq3() {
    // b = 2·tan(α/2)·d = 2·(a/H)·d for the flat prototype: 8 mm at 30 mm, 34.67 mm at 130 mm.
    let alpha = optics::alpha_rad(H, W - G, 0.0).unwrap();
    assert!((optics::blur_diameter(alpha, 30.0) - 8.0).abs() < 1e-9);
    assert!((optics::blur_diameter(alpha, 130.0) - 2.0 * 0.8 / 6.0 * 130.0).abs() < 1e-9);
    assert!((optics::blur_fwhm(alpha, 30.0) - 4.0).abs() < 1e-9);
}

#[test]
fn ray_count_reproduces_f_quarter_far_field() {
    let x = optics::hole_centre_x(W);
    for d in [30.0, 130.0] {
        let f = optics::ray_count_1d(H, W, G, d, x).unwrap();
        println!("ray count f(d = {d} mm) = {f}");
        assert!((f - 0.25).abs() <= 0.002, "d {d}: {f}");
        // Emitter above a wall centre instead: same far-field value.
        let f = optics::ray_count_1d(H, W, G, d, 0.0).unwrap();
        assert!((f - 0.25).abs() <= 0.002, "d {d} (over wall): {f}");
    }
    // Eq. 5 for the 300 µm design: 40/82.
    let f = optics::ray_count_1d(0.3, 0.041, 0.001, 130.0, 0.0205).unwrap();
    assert!((f - 40.0 / 82.0).abs() < 0.002, "{f}");
}

#[test]
fn ray_count_near_field_deviation() {
    // optics.md: 1–4 mm above the top the count gives about 0.43 and 0.30.
    let x = optics::hole_centre_x(W);
    let near = optics::ray_count_1d(H, W, G, H + 1.0, x).unwrap();
    let far = optics::ray_count_1d(H, W, G, H + 4.0, x).unwrap();
    println!("near field: f(1 mm above) = {near}, f(4 mm above) = {far}");
    assert!((near - 0.43).abs() < 0.005, "{near}");
    assert!((far - 0.30).abs() < 0.005, "{far}");
}

#[test]
fn ray_count_averaged_over_emitter_position_is_eq5() {
    // Averaging over the emitter position across one pitch gives (w − g)/(2w) exactly for any
    // d > H (a convolution argument), also in the near field.
    for d in [6.5, 7.0, 10.0, 30.0] {
        let n = 2000;
        let avg: f64 = (0..n)
            .map(|i| optics::ray_count_1d(H, W, G, d, W * (i as f64 + 0.5) / n as f64).unwrap())
            .sum::<f64>()
            / n as f64;
        assert!((avg - 0.25).abs() < 1e-3, "d {d}: {avg}");
    }
}

#[test]
fn sampled_ray_count_agrees_with_exact() {
    for (d, x) in [(7.0, 0.8), (10.0, 0.3), (30.0, 0.8), (130.0, 0.1)] {
        let exact = optics::ray_count_1d(H, W, G, d, x).unwrap();
        let sampled = optics::ray_count_1d_sampled(H, W, G, d, x, 200_000).unwrap();
        assert!(
            (exact - sampled).abs() < 1e-3,
            "d {d}: {exact} vs {sampled}"
        );
    }
    assert!(
        optics::ray_count_1d(H, W, G, 5.0, 0.8).is_err(),
        "emitter inside the plate"
    );
}

#[test]
fn open_area_fractions() {
    assert!((optics::open_area_fraction(W, G, HoleShape::Square) - 0.25).abs() < 1e-12);
    // Hexagon: area of a regular hexagon with across-flats s is (√3/2)·s²; the cell of a
    // triangular lattice of pitch w is such a hexagon with s = w, the hole has s = w − g.
    let hex = |s: f64| 3f64.sqrt() / 2.0 * s * s;
    let want = hex(0.4) / hex(0.6);
    assert!((optics::open_area_fraction(0.6, 0.2, HoleShape::Hexagon) - want).abs() < 1e-12);
    // Circle of diameter a in a square cell w²: π a² / (4 w²).
    let want = PI * 0.4 * 0.4 / (4.0 * 0.36);
    assert!((optics::open_area_fraction(0.6, 0.2, HoleShape::Circle) - want).abs() < 1e-12);
}

#[test]
fn diffraction_cutoffs() {
    let lambda = 550e-6; // mm
    // Paper: a > 3.68 λ / (2π) ≈ 0.586 λ → 0.3221 µm at 550 nm.
    assert!((optics::paper_cutoff(lambda) * 1e3 - 0.32213).abs() < 1e-4);
    // Square TE10: a > λ/2 = 0.275 µm.
    assert!((optics::mode_cutoff(lambda, HoleShape::Square) * 1e3 - 0.275).abs() < 1e-12);
    assert_eq!(
        optics::mode_cutoff(lambda, HoleShape::Circle),
        optics::paper_cutoff(lambda)
    );
    // A 0.3 µm square hole passes TE10 but fails the paper's criterion → not ok.
    let r = optics::report(&optics::OpticsInput {
        height: 0.0025,
        pitch: 0.0006,
        wall: 0.0003,
        bend_radius: None,
        width: None,
        hole: HoleShape::Square,
        wavelengths: vec![lambda],
        distances: vec![30.0],
    })
    .unwrap();
    assert!(!r.diffraction[0].ok);
    assert!((r.diffraction[0].hole_um - 0.3).abs() < 1e-9);
}

#[test]
fn pinhole_comparison() {
    // sqrt(2.44 · 550 nm · 30 mm) = sqrt(2.44 · 5.5e-4 · 30) mm = 0.20065 mm.
    assert!((optics::pinhole_diameter(550e-6, 30.0) - 0.200649).abs() < 1e-6);
}

#[test]
fn report_never_has_non_finite_numbers() {
    let r = optics::report(&optics::OpticsInput {
        height: 6.0,
        pitch: 1.6,
        wall: 0.8,
        bend_radius: Some(0.41),
        width: Some(1.0),
        hole: HoleShape::Square,
        wavelengths: optics::DEFAULT_WAVELENGTHS.to_vec(),
        distances: optics::DEFAULT_DISTANCES.to_vec(),
    })
    .unwrap();
    let v = serde_json::to_value(&r).unwrap();
    fn walk(v: &serde_json::Value) {
        match v {
            serde_json::Value::Number(n) => assert!(n.as_f64().unwrap().is_finite()),
            serde_json::Value::Array(a) => a.iter().for_each(walk),
            serde_json::Value::Object(o) => o.values().for_each(walk),
            _ => {}
        }
    }
    walk(&v);
    assert!(
        r.alpha_deg > 90.0,
        "a radius just above a/2 opens α wide: {}",
        r.alpha_deg
    );
}
