//! The field-dependent PSF of bent plates: the exact overlap of each tilted hole's entry
//! aperture with its projected exit aperture.
//!
//! Reference values are derived here, not taken from soller's output:
//! * a bend of radius → ∞ is the flat plate, whose cell average is the square's closed form
//!   (a − |x|H/d)₊(a − |y|H/d)₊/w²;
//! * a square hole along the bend spans the polar angle a/r at every radius (radial walls), so
//!   the cell average vanishes where the ray's polar travel between the film (radius r) and
//!   the scene side (R = r + H) reaches a/r. For a line at distance p from the bend axis C,
//!   a point at radius ρ sits at the polar angle acos(p/ρ) from the line's foot, so the edge
//!   ray has acos(p/R) − acos(p/r) = a/r (one scalar root, solved here by bisection), and
//!   the support's ends sit at the polar angles ψ ± (acos(p/L) − acos(p/r)), with L = |CE|
//!   and ψ the polar angle of the emitter E about C;
//! * across the bend nothing is tilted: at the apex the support is the flat 2·a·d/H.
//!
//! The sampled ray test (an independent implementation: rays traced through the cylinders)
//! converges to the exact bent PSF as its phase count grows.

use std::path::Path;

use soller::design::{self, Design};
use soller::psf::field::{BentApertures, field_psf};
use soller::psf::{Mode, PsfOptions};

fn prototype_bent(r: f64) -> Design {
    let mut d = design::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join("prototype.json"),
    )
    .unwrap();
    d.collimator.bend_radius = Some(r);
    d
}

/// Prototype: H = 6, w = 1.6, g = 0.8 → a = 0.8.
const H: f64 = 6.0;
const A: f64 = 0.8;
const W: f64 = 1.6;

fn pixel_centre(i: usize, n: usize, window: f64) -> f64 {
    (i as f64 + 0.5) / n as f64 * window - window / 2.0
}

#[test]
fn a_tiny_bend_is_the_flat_exact_psf() {
    let d = 30.0;
    for r in [1e8, -1e8] {
        let bent = prototype_bent(r);
        let mut o = PsfOptions::new(d);
        o.pixels = 41;
        o.profile_samples = 3;
        o.window = Some(12.0);
        let p = bent.psf(&o).unwrap();
        assert!(
            p.stats.method.starts_with("exact (bent)"),
            "{}",
            p.stats.method
        );
        let tri = |x: f64| (A - x.abs() * H / d).max(0.0) / W;
        for j in 0..41 {
            for i in 0..41 {
                let (x, y) = (pixel_centre(i, 41, 12.0), -pixel_centre(j, 41, 12.0));
                let want = tri(x) * tri(y);
                let got = p.visibility[j * 41 + i];
                assert!(
                    (got - want).abs() < 1e-5,
                    "r = {r}, ({x}, {y}): {got} vs {want}"
                );
            }
        }
        // The field's apex and edge both have Eq. 3's flat support 2·a·d/H = 8 mm.
        let f = p.stats.field.as_ref().unwrap();
        for fp in [&f.apex, &f.edge] {
            assert!((fp.support_u_mm - 8.0).abs() < 1e-4, "{fp:?}");
            assert!((fp.support_v_mm - 8.0).abs() < 1e-4, "{fp:?}");
        }
    }
}

/// Support along the bend of a square hole for an emitter at lateral `x`, height `d` above
/// the apex of a convex plate of radius `r` (module doc), and its two ends (arc lengths).
fn closed_form_support(r: f64, d: f64, x: f64) -> (f64, f64, f64) {
    let big_r = r + H;
    let travel = |p: f64| (p / big_r).acos() - (p / r).acos();
    let (mut lo, mut hi) = (0.0, r);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if travel(m) < A / r {
            lo = m;
        } else {
            hi = m;
        }
    }
    let p = 0.5 * (lo + hi);
    let l = (x * x + (d + r) * (d + r)).sqrt();
    let beta = (p / l).acos() - (p / r).acos();
    let psi = (x / (d + r)).atan();
    (2.0 * r * beta, r * (psi - beta), r * (psi + beta))
}

#[test]
fn convex_apex_and_edge_follow_the_tilt_closed_form() {
    let (r, d) = (60.0, 130.0);
    let c = prototype_bent(r).collimator;
    let f = field_psf(&c, d).unwrap();
    // At the apex the centre hole is untilted and the PSF symmetric.
    assert_eq!(f.apex.hole_tilt_deg, 0.0);
    assert_eq!(f.apex.centre_u_mm, 0.0);
    assert!((f.apex.support_u_from_mm + f.apex.support_u_to_mm).abs() < 1e-9);
    let (s0, _, _) = closed_form_support(r, d, 0.0);
    assert!(
        (f.apex.support_u_mm - s0).abs() < 1e-6,
        "{} vs {s0}",
        f.apex.support_u_mm
    );
    // Across the bend at the apex: the flat 2·a·d/H (the exit aperture is a wide along y).
    assert!(
        (f.apex.support_v_mm - 2.0 * A * d / H).abs() < 1e-6,
        "{:?}",
        f.apex
    );
    // Much narrower than Eq. 3's b along the bend: the holes tilt away from the emitter.
    assert!(f.apex.support_u_mm < 0.6 * f.eq3_blur_diameter_mm, "{f:?}");
    // At the field's edge: x = W/2 of the prototype's 60 mm wide plate.
    assert_eq!(f.field_edge_mm, 30.0);
    let (se, lo, hi) = closed_form_support(r, d, 30.0);
    assert!(
        (f.edge.support_u_mm - se).abs() < 1e-6,
        "{} vs {se}",
        f.edge.support_u_mm
    );
    assert!(
        (f.edge.support_u_from_mm - lo).abs() < 1e-6,
        "{:?} vs {lo}",
        f.edge
    );
    assert!(
        (f.edge.support_u_to_mm - hi).abs() < 1e-6,
        "{:?} vs {hi}",
        f.edge
    );
    // The hole aimed at the emitter is tilted by atan(x/(d + r)).
    let tilt = (30.0f64 / (d + r)).atan().to_degrees();
    assert!((f.edge.hole_tilt_deg - tilt).abs() < 1e-9);
    // The map runs apex → edge, and the blur grows with the distance to the centre.
    assert_eq!(f.map.first().unwrap(), &f.apex);
    assert_eq!(f.map.last().unwrap(), &f.edge);
    assert!(
        f.map
            .windows(2)
            .all(|w| w[1].support_u_mm > w[0].support_u_mm)
    );
    assert!(f.why_not_eq3.contains("tilt") && f.why_not_eq3.contains("not sampling"));
}

#[test]
fn concave_holes_tilt_towards_the_emitter_and_widen_the_support() {
    // Concave: the holes lean towards the emitter, so the support along the bend exceeds
    // the flat 2·a·d/H, while across the bend it stays the flat one at the apex.
    let c = prototype_bent(-200.0).collimator;
    let f = field_psf(&c, 130.0).unwrap();
    let flat = 2.0 * A * 130.0 / H;
    assert!(f.apex.support_u_mm > 1.2 * flat, "{:?}", f.apex);
    assert!((f.apex.support_v_mm - flat).abs() < 1e-6, "{:?}", f.apex);
}

#[test]
fn sampled_bent_ray_test_converges_to_the_exact_bent_psf() {
    let bent = prototype_bent(60.0);
    let mut o = PsfOptions::new(30.0);
    o.pixels = 31;
    o.profile_samples = 3;
    let exact = bent.psf(&o).unwrap();
    assert!(exact.stats.method.starts_with("exact (bent)"));
    let total: f64 = exact.visibility.iter().sum();
    let err = |n: usize| {
        let mut s = o.clone();
        s.mode = Mode::CellAverage { phases: Some(n) };
        let p = bent.psf(&s).unwrap();
        assert!(p.stats.method.starts_with("sampled"), "{}", p.stats.method);
        p.visibility
            .iter()
            .zip(&exact.visibility)
            .map(|(a, b)| (a - b).abs())
            .sum::<f64>()
            / total
    };
    let (e4, e16, e64) = (err(4), err(16), err(64));
    assert!(e16 < e4 && e64 < e16, "{e4} {e16} {e64}");
    // The count of N² emitter positions errs by O(1/N) per pixel.
    assert!(e64 < 0.06, "{e64}");
    // Along the profile through the foot point, 256 phases come within 1 %.
    let mut line = o.clone();
    line.pixels = 3;
    line.profile_samples = 41;
    line.window = Some(8.6);
    let exact = bent.psf(&line).unwrap().profile;
    line.mode = Mode::CellAverage { phases: Some(256) };
    let sampled = bent.psf(&line).unwrap().profile;
    let total: f64 = exact.iter().map(|q| q.2).sum();
    let l1: f64 = exact
        .iter()
        .zip(&sampled)
        .map(|(a, b)| (a.2 - b.2).abs())
        .sum();
    assert!(l1 / total < 0.01, "{}", l1 / total);
}

#[test]
fn apertures_and_refusals() {
    let sq = soller::model::Lattice::Square;
    let b = BentApertures::new(sq, W, A, H, 60.0).unwrap();
    assert!((b.aperture().area() - A * A).abs() < 1e-12);
    // The hole aimed at the emitter passes its whole aperture: V = a²/w².
    let u0 = b.centre(30.0, 130.0);
    let (v, _) = b.at([30.0, 0.0, 130.0], u0, 0.0);
    assert!((v - A * A / (W * W)).abs() < 1e-9, "{v}");
    // A concave radius at or inside the height has no scene side.
    assert!(BentApertures::new(sq, W, A, H, -6.0).is_none());
    assert!(BentApertures::new(sq, W, A, H, -5.0).is_none());
    assert!(BentApertures::new(sq, W, A, H, f64::NAN).is_none());
}

#[test]
fn bent_outputs_carry_the_field() {
    let bent = prototype_bent(60.0);
    let mut o = PsfOptions::new(30.0);
    o.pixels = 33;
    o.profile_samples = 11;
    let p = bent.psf(&o).unwrap();
    let names: Vec<&str> = p.files().unwrap().iter().map(|f| f.0).collect();
    assert_eq!(
        names,
        [
            "psf.png",
            "psf-profile.csv",
            "psf.json",
            "psf-field-apex.png",
            "psf-field-edge.png",
            "psf-field.csv"
        ]
    );
    let json: serde_json::Value = serde_json::from_slice(&p.files().unwrap()[2].1).unwrap();
    assert_eq!(json["field"]["map"].as_array().unwrap().len(), 11);
    let csv = p.field_csv().unwrap();
    assert_eq!(csv.lines().count(), 2 + 11);
    // No sampling note on the exact default; the physical explanation instead.
    assert!(
        !p.stats.notes.iter().any(|n| n.contains("--phases")),
        "{:?}",
        p.stats.notes
    );
    assert!(
        p.stats
            .notes
            .iter()
            .any(|n| n.contains("not sampling error"))
    );
    // The image's support along the bend is the field's apex support, to a pixel.
    let f = p.stats.field.as_ref().unwrap();
    assert!((p.stats.support_x_mm - f.apex.support_u_mm).abs() <= p.stats.pixel_mm);
    // The flat plate carries no field.
    let mut flat = bent.clone();
    flat.collimator.bend_radius = None;
    let q = flat.psf(&o).unwrap();
    assert!(q.stats.field.is_none() && q.field.is_empty());
    assert_eq!(q.files().unwrap().len(), 3);
}

#[test]
fn camera_h_uses_the_field_psf_and_tends_to_the_flat_one() {
    use soller::camera::operator::{Blur, Optics};
    use soller::camera::scene::Image;
    let (n, delta, d) = (12, 2.0, 30.0);
    let flat = {
        let mut f = prototype_bent(60.0);
        f.collimator.bend_radius = None;
        f.collimator
    };
    let h_flat = Blur::new(Optics::Collimator, &flat, d, delta, n).unwrap();
    assert!(h_flat.approximation().is_none());
    // A point at the edge column, and one at the apex.
    let mut p = Image {
        n,
        data: vec![0.0; n * n],
    };
    p.data[5 * n + (n - 1)] = 1.0;
    p.data[5 * n + n / 2] = 1.0;
    // Radius → ∞: the patchwork is the flat H.
    let gentle = prototype_bent(1e8).collimator;
    let h = Blur::new(Optics::Collimator, &gentle, d, delta, n).unwrap();
    assert!(h.approximation().unwrap().contains("patchwork"));
    let (a, b) = (h.apply(&p).data, h_flat.apply(&p).data);
    let total: f64 = b.iter().sum();
    let l1: f64 = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).sum();
    assert!(l1 / total < 1e-3, "{}", l1 / total);
    // Convex r = 60 mm: the edge point's light lands towards the apex (its hole aims at
    // r·atan(x/(d + r)) < x), the apex point's stays centred.
    let h = Blur::new(
        Optics::Collimator,
        &prototype_bent(60.0).collimator,
        d,
        delta,
        n,
    )
    .unwrap();
    let mut edge = Image {
        n,
        data: vec![0.0; n * n],
    };
    edge.data[5 * n + (n - 1)] = 1.0;
    // Both clip at the grid's edge; the bent one lands farther in than the flat one by
    // about x − r·atan(x/(d + r)) at the edge band's centre x = 9.6 mm: 3.2 mm, 1.6 pixels.
    let col = |out: Vec<f64>| {
        (0..n * n).map(|k| (k % n) as f64 * out[k]).sum::<f64>() / out.iter().sum::<f64>()
    };
    let (bent_col, flat_col) = (col(h.apply(&edge).data), col(h_flat.apply(&edge).data));
    assert!(bent_col < flat_col - 0.3, "{bent_col} vs {flat_col}");
}
