//! Inverse design against the paper's worked designs, and solve ∘ optics = identity over
//! random flat and bent designs.

use proptest::prelude::*;
use soller::optics;
use soller::solve::{self, Problem, SolveError};

fn alpha_of(h: f64, w: f64, g: f64, r: Option<f64>) -> f64 {
    let k = r.map_or(0.0, |r| 1.0 / r);
    optics::alpha_rad(h, w - g, k).unwrap().to_degrees()
}

#[test]
fn thin_300um_gives_pitch_41um() {
    // Paper, Section 5: α = 15.19°, H = 300 µm, g = 1 µm → w = 41 µm.
    let s = solve::solve(&Problem {
        alpha_deg: Some(15.19),
        height: Some(0.3),
        wall: Some(0.001),
        ..Problem::new()
    })
    .unwrap();
    println!("w = {} µm", s.pitch * 1e3);
    assert!((s.pitch - 0.041).abs() < 0.0001, "{}", s.pitch);
    assert_eq!(s.solved, vec!["pitch"]);
}

#[test]
fn lithography_from_light_gathering() {
    // Paper: same optics as the prototype (α = 15.19°, L = 0.001089) with 1 µm walls is
    // 7.5 µm thick (w = 2 µm). We use the exact L = (NA·f)² convention: the paper's L is
    // round(NA·f, 3)², so the inputs recover H and w to about 0.3%, inside the 1% asked.
    let s = solve::solve(&Problem {
        alpha_deg: Some(15.19),
        light_gathering: Some(0.001089),
        wall: Some(0.001),
        ..Problem::new()
    })
    .unwrap();
    println!("H = {} µm, w = {} µm", s.height * 1e3, s.pitch * 1e3);
    assert!((s.height / 0.0075 - 1.0).abs() < 0.01, "{}", s.height);
    assert!((s.pitch / 0.002 - 1.0).abs() < 0.01, "{}", s.pitch);
    // And f = 0.25 hits them exactly (Eq. 5: a = 2fg/(1 − 2f) = g).
    let s = solve::solve(&Problem {
        alpha_deg: Some(2.0 * (1.0f64 / 7.5).atan().to_degrees()),
        transmission: Some(0.25),
        wall: Some(0.001),
        ..Problem::new()
    })
    .unwrap();
    assert!((s.height - 0.0075).abs() < 1e-15 && (s.pitch - 0.002).abs() < 1e-15);
}

#[test]
fn most_light_takes_the_minimum_wall() {
    // α, H fixed ⇒ a = H·tan(α/2) = 0.8 mm for the prototype; g = min wall = 0.5 mm.
    let alpha = 2.0 * (0.8f64 / 6.0).atan().to_degrees();
    let s = solve::solve(&Problem {
        alpha_deg: Some(alpha),
        height: Some(6.0),
        min_wall: Some(0.5),
        ..Problem::new()
    })
    .unwrap();
    assert!((s.wall - 0.5).abs() < 1e-15);
    assert!((s.pitch - 1.3).abs() < 1e-12, "{}", s.pitch);
    // Any thicker wall at the same α and H gives less light.
    let na = optics::numerical_aperture(alpha.to_radians());
    let l = |g: f64| optics::light_gathering(na, optics::transmission_1d(0.8 + g, g));
    assert!(l(0.5) > l(0.6) && l(0.6) > l(0.8));
}

#[test]
fn impossible_targets() {
    let base = Problem {
        alpha_deg: Some(15.19),
        wall: Some(0.001),
        ..Problem::new()
    };
    // L above NA²/4 = sin²(7.595°)/4 = 0.004367.
    let e = solve::solve(&Problem {
        light_gathering: Some(0.0044),
        ..base.clone()
    })
    .unwrap_err();
    assert!(matches!(e, SolveError::NoSolution(_)), "{e}");
    assert!(e.to_string().contains("NA²/4"), "{e}");
    assert!(
        solve::solve(&Problem {
            light_gathering: Some(0.0043),
            ..base.clone()
        })
        .is_ok()
    );
    // f ≥ 1/2.
    assert!(
        solve::solve(&Problem {
            transmission: Some(0.5),
            ..base.clone()
        })
        .is_err()
    );
    // α out of (0°, 180°).
    for a in [0.0, 180.0, -5.0] {
        assert!(
            solve::solve(&Problem {
                alpha_deg: Some(a),
                height: Some(1.0),
                pitch: Some(1.0),
                ..Problem::new()
            })
            .is_err()
        );
    }
    // Hole from α and H at least the pitch: no wall left (a = 6·tan(45°) = 6 mm > 1 mm).
    assert!(
        solve::solve(&Problem {
            alpha_deg: Some(90.0),
            height: Some(6.0),
            pitch: Some(1.0),
            ..Problem::new()
        })
        .is_err()
    );
    // Over-determined and inconsistent (prototype is 15.19°, not 16°).
    let e = solve::solve(&Problem {
        alpha_deg: Some(16.0),
        height: Some(6.0),
        pitch: Some(1.6),
        wall: Some(0.8),
        ..Problem::new()
    })
    .unwrap_err();
    assert!(matches!(e, SolveError::Inconsistent(_)), "{e}");
    // ... but the paper's rounded 15.19° is accepted.
    assert!(
        solve::solve(&Problem {
            alpha_deg: Some(15.19),
            height: Some(6.0),
            pitch: Some(1.6),
            wall: Some(0.8),
            ..Problem::new()
        })
        .is_ok()
    );
    // Bent, convex: α cannot go below 2·asin(a·κ/2) however tall. a = 0.8, r = 1 → 47.16°.
    let e = solve::solve(&Problem {
        alpha_deg: Some(40.0),
        pitch: Some(1.6),
        wall: Some(0.8),
        bend_radius: Some(1.0),
        ..Problem::new()
    })
    .unwrap_err();
    assert!(e.to_string().contains("2·asin"), "{e}");
    // Under-determined.
    assert!(matches!(
        solve::solve(&Problem {
            alpha_deg: Some(15.0),
            height: Some(1.0),
            ..Problem::new()
        }),
        Err(SolveError::Underdetermined(_))
    ));
}

#[test]
fn bent_height_solve_matches_fig9_trend() {
    // For a convex bend α grows with curvature, so the same α needs a taller plate; concave the
    // other way (small-hole limit α_κ ≈ α₀(1 + Hκ/2)).
    let mk = |r: Option<f64>| {
        solve::solve(&Problem {
            alpha_deg: Some(15.19),
            pitch: Some(1.6),
            wall: Some(0.8),
            bend_radius: r,
            ..Problem::new()
        })
        .unwrap()
        .height
    };
    let flat = mk(None);
    assert!(mk(Some(100.0)) > flat && mk(Some(-100.0)) < flat);
}

/// A random admissible geometry: (H, a, g, r).
fn geometry() -> impl Strategy<Value = (f64, f64, f64, Option<f64>)> {
    (
        -2.5f64..1.0, // log10 H (mm)
        0.02f64..3.0, // a / H
        0.05f64..4.0, // g / a
        prop_oneof![Just(None), (-1.0f64..1.0).prop_map(Some)],
    )
        .prop_map(|(lh, ah, ga, t)| {
            let h = 10f64.powf(lh);
            let a = ah * h;
            let g = ga * a;
            // Curvature as a fraction of what Eq. 1 allows: |κ| < 2/a, and for κ < 0, |r| > H.
            let r = t.and_then(|t| {
                if t.abs() < 1e-3 {
                    return None;
                }
                let kmax = if t > 0.0 {
                    2.0 / a
                } else {
                    (2.0 / a).min(1.0 / h)
                };
                Some(1.0 / (t * 0.9 * kmax))
            });
            (h, a, g, r)
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn solve_then_optics_returns_target_alpha((h, a, g, r) in geometry()) {
        let w = a + g;
        let target = alpha_of(h, w, g, r);
        prop_assume!(target > 0.01 && target < 179.0);
        let base = Problem { alpha_deg: Some(target), bend_radius: r, ..Problem::new() };
        let cases = [
            Problem { height: Some(h), wall: Some(g), ..base.clone() },
            Problem { height: Some(h), pitch: Some(w), ..base.clone() },
            Problem { pitch: Some(w), wall: Some(g), ..base.clone() },
            Problem { wall: Some(g), transmission: Some(optics::transmission_1d(w, g)), ..base.clone() },
            Problem { height: Some(h), min_wall: Some(g), ..base.clone() },
        ];
        for p in &cases {
            let s = solve::solve(p).map_err(|e| TestCaseError::fail(format!("{p:?}: {e}")))?;
            let got = alpha_of(s.height, s.pitch, s.wall, r);
            prop_assert!((got - target).abs() < 1e-9, "{:?}: α {} vs {}", p, got, target);
            prop_assert!((s.alpha_deg - got).abs() < 1e-12);
            // The recovered geometry is the one we started from.
            prop_assert!((s.height / h - 1.0).abs() < 1e-6, "H {} vs {}", s.height, h);
            prop_assert!((s.pitch / w - 1.0).abs() < 1e-6, "w {} vs {}", s.pitch, w);
        }
    }

    #[test]
    fn alpha_grows_with_pitch_and_falls_with_height((h, a, g, r) in geometry(), step in 1.001f64..1.5) {
        let w = a + g;
        let k = r.map_or(0.0, |r| 1.0 / r);
        let base = optics::alpha_rad(h, a, k).unwrap();
        // Wider pitch at the same wall: wider hole (if still inside Eq. 1's domain).
        let a2 = w * step - g;
        if (a2 * k / 2.0).abs() < 1.0 {
            prop_assert!(optics::alpha_rad(h, a2, k).unwrap() > base);
        }
        // Taller plate (if a concave plate stays inside its radius).
        let h2 = h * step;
        if k >= 0.0 || h2 < 1.0 / k.abs() {
            prop_assert!(optics::alpha_rad(h2, a, k).unwrap() < base);
        }
    }
}
