//! Inverse design for radiation collimators: the septa from a penetration target, the hole
//! length from a resolution target, and the hole that gives the best efficiency at a
//! resolution. Closed forms of the [`super::gamma`] formulas, except the last, a bounded
//! one-dimensional search.

use serde::Serialize;

use super::gamma;

/// The septa t for which the shortest septal path transmits `fraction`:
/// exp(−μ·L·t/(2d + t)) = P, so t = 2d·ln(1/P)/(μL − ln(1/P)), mm. `None` when μL ≤ ln(1/P)
/// (even an infinitely thick septum lets more through along its shortest path).
pub fn septa_for_penetration(length: f64, hole: f64, mu_per_mm: f64, fraction: f64) -> Option<f64> {
    let k = (1.0 / fraction).ln();
    let den = mu_per_mm * length - k;
    (den > 0.0 && k > 0.0).then(|| 2.0 * hole * k / den)
}

/// A collimator found by [`best_efficiency`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Optimum {
    /// Hole width d, mm.
    pub hole_mm: f64,
    /// Hole length L, mm.
    pub length_mm: f64,
    /// Septa t, mm.
    pub septa_mm: f64,
    /// Its efficiency g.
    pub efficiency: f64,
}

/// The hole width d that maximises g = K²(d/L_eff)²(d/(d+t))² under a geometric
/// resolution `target` at distance `z` (gap `gap`), each d taking the length that meets the
/// resolution and the septa that meet the penetration `fraction`. Golden-section search on
/// d ∈ (0, target) (g is unimodal there: it vanishes at both ends); `None` when no d is
/// feasible.
pub fn best_efficiency(
    target: f64,
    z: f64,
    gap: f64,
    mu_per_mm: f64,
    fraction: f64,
    k: f64,
) -> Option<Optimum> {
    let at = |d: f64| -> Option<Optimum> {
        let l = gamma::length_for_resolution(d, target, z, gap, mu_per_mm)?;
        let t = septa_for_penetration(l, d, mu_per_mm, fraction)?;
        let l_eff = gamma::effective_length(l, mu_per_mm);
        Some(Optimum {
            hole_mm: d,
            length_mm: l,
            septa_mm: t,
            efficiency: gamma::efficiency(k, d, t, l_eff),
        })
    };
    let g = |d: f64| at(d).map_or(0.0, |o| o.efficiency);
    let (mut a, mut b) = (target * 1e-6, target * (1.0 - 1e-9));
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut gc, mut gd) = (g(c), g(d));
    for _ in 0..200 {
        if gc > gd {
            b = d;
            d = c;
            gd = gc;
            c = b - r * (b - a);
            gc = g(c);
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + r * (b - a);
            gd = g(d);
        }
        if b - a < 1e-12 * target {
            break;
        }
    }
    at((a + b) / 2.0).filter(|o| o.efficiency > 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn septa_meet_the_penetration_and_five_percent_is_close_to_the_rule() {
        let (l, d, mu) = (35.0, 1.5, 2.69);
        let t = septa_for_penetration(l, d, mu, 0.05).unwrap();
        let w = gamma::shortest_septal_path(l, d, t);
        assert!(((-mu * w).exp() - 0.05).abs() < 1e-12);
        // The textbook rule uses 3 for ln 20 = 2.996: within 0.3 %.
        let rule = gamma::septa_for_5pct(l, d, mu).unwrap();
        assert!((t / rule - 1.0).abs() < 3e-3);
        assert!(septa_for_penetration(1.0, d, mu, 0.05).is_none());
    }

    #[test]
    fn best_efficiency_beats_its_neighbours() {
        let (r, z, mu, p, k) = (8.0, 100.0, 2.69, 0.05, 0.26);
        let o = best_efficiency(r, z, 0.0, mu, p, k).unwrap();
        let rg = gamma::geometric_resolution(
            o.hole_mm,
            gamma::effective_length(o.length_mm, mu),
            z,
            0.0,
        );
        assert!((rg - r).abs() < 1e-9);
        for f in [0.9, 1.1] {
            let d = o.hole_mm * f;
            let l = gamma::length_for_resolution(d, r, z, 0.0, mu).unwrap();
            let t = septa_for_penetration(l, d, mu, p).unwrap();
            let g = gamma::efficiency(k, d, t, gamma::effective_length(l, mu));
            assert!(g < o.efficiency);
        }
    }
}
