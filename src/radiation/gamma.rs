//! The gamma-camera figures of a parallel-hole collimator, in the standard forms (H. O. Anger,
//! Rev. Sci. Instrum. 35 (1964) 693; Cherry, Sorenson & Phelps, *Physics in Nuclear
//! Medicine*, 4th ed., ch. 14). Symbols: L hole length (the plate height), d hole width (across
//! flats for hexagons, the side for squares), t septal thickness (the wall), μ the linear
//! attenuation of the septa, z the source distance from the collimator's source-side face,
//! c the gap from the back face to the detector's imaging plane.
//!
//! Where they stop holding: R_g and g are geometric, averaged over the source's position
//! against the lattice, small-angle (d ≪ L); L_eff = L − 2/μ is Anger's correction for the
//! penetration at the hole ends and assumes the septa are thick enough that rays crossing a
//! whole septum are rare (μ·w ≫ 1). Datasheet sensitivities are typically 10–25 % below g,
//! because g ignores the septa's shadow on the crystal, scatter and the energy window.

/// K of the efficiency formula, from the hole shape and lattice (Cherry, Sorenson & Phelps,
/// Table 14-2): 0.26 for hexagonal holes on a hexagonal lattice, 0.28 for square holes on a
/// square lattice (0.24, round on hexagonal, has no lattice in soller).
pub fn k_factor(hexagonal: bool) -> f64 {
    if hexagonal { 0.26 } else { 0.28 }
}

/// The effective length L_eff = L − 2/μ, mm.
pub fn effective_length(length: f64, mu_per_mm: f64) -> f64 {
    length - 2.0 / mu_per_mm
}

/// The geometric resolution (FWHM) R_g = d·(L_eff + z + c)/L_eff at source distance z, mm.
pub fn geometric_resolution(hole: f64, l_eff: f64, z: f64, gap: f64) -> f64 {
    hole * (l_eff + z + gap) / l_eff
}

/// The system resolution R_sys = √(R_g² + R_i²), mm.
pub fn system_resolution(r_g: f64, intrinsic: f64) -> f64 {
    r_g.hypot(intrinsic)
}

/// The geometric efficiency g = K²·(d/L_eff)²·(d/(d+t))²: detected photons per emitted one.
pub fn efficiency(k: f64, hole: f64, septa: f64, l_eff: f64) -> f64 {
    (k * hole / l_eff * hole / (hole + septa)).powi(2)
}

/// The sensitivity in counts per second per MBq: g × photons per decay × 10⁶ decays/s.
pub fn sensitivity_cps_per_mbq(efficiency: f64, yield_per_decay: f64) -> f64 {
    efficiency * yield_per_decay * 1e6
}

/// The same in counts per minute per µCi (1 µCi = 3.7·10⁴ decays/s).
pub fn cps_per_mbq_to_cpm_per_uci(cps_per_mbq: f64) -> f64 {
    cps_per_mbq * 1e-6 * 3.7e4 * 60.0
}

/// The shortest path through a septum of a ray that passes from one hole into the next,
/// w = L·t/(2d + t), mm (Anger).
pub fn shortest_septal_path(length: f64, hole: f64, septa: f64) -> f64 {
    length * septa / (2.0 * hole + septa)
}

/// The septa that let exp(−μw) = 5 % through the shortest path: t = (6d/μ)/(L − 3/μ), mm;
/// `None` when L ≤ 3/μ (no septum is thick enough: the shortest path would exceed L).
pub fn septa_for_5pct(length: f64, hole: f64, mu_per_mm: f64) -> Option<f64> {
    let den = length - 3.0 / mu_per_mm;
    (den > 0.0).then(|| 6.0 * hole / mu_per_mm / den)
}

/// The hole length L for a geometric resolution target R at distance z:
/// R_g = d(L_eff + z + c)/L_eff solved for L_eff, then L = L_eff + 2/μ; `None` when R ≤ d.
pub fn length_for_resolution(
    hole: f64,
    target: f64,
    z: f64,
    gap: f64,
    mu_per_mm: f64,
) -> Option<f64> {
    (target > hole).then(|| hole * (z + gap) / (target - hole) + 2.0 / mu_per_mm)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn five_percent_septa_give_five_percent() {
        // exp(−μw) with t from the 5 % formula: μw = μLt/(2d+t) = 3 exactly, e^-3 = 4.98 %.
        let (l, d, mu) = (35.0, 1.5, 2.6);
        let t = septa_for_5pct(l, d, mu).unwrap();
        let w = shortest_septal_path(l, d, t);
        assert!((mu * w - 3.0).abs() < 1e-12);
        assert!(septa_for_5pct(1.0, d, mu).is_none());
    }

    #[test]
    fn length_for_resolution_inverts_resolution() {
        let (d, z, c, mu) = (1.5, 100.0, 5.0, 2.6);
        let l = length_for_resolution(d, 7.0, z, c, mu).unwrap();
        let r = geometric_resolution(d, effective_length(l, mu), z, c);
        assert!((r - 7.0).abs() < 1e-12);
    }
}
