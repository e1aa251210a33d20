//! α against curvature (the paper's Fig. 9) for `soller optics --sweep-bend` and the
//! report's Fig. 3: Eq. 1 over a range of κ at several heights with a = H·tan(α₀/2).

use super::report::ser_f64;
use super::*;

/// One curvature of a [`bend_sweep`]: α at that curvature for each height.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepRow {
    /// Curvature κ = 1/r, mm⁻¹.
    #[serde(serialize_with = "ser_f64")]
    pub curvature_per_mm: f64,
    /// α(κ) per height, degrees (Eq. 1); `None` where Eq. 1 has no solution.
    pub alpha_deg: Vec<Option<f64>>,
    /// α(κ)/α(0) per height.
    pub ratio: Vec<Option<f64>>,
}

/// α against curvature (the paper's Fig. 9) for several heights at one flat collimation
/// angle: each height gets the hole a = H·tan(α₀/2) that gives α₀ when flat, then Eq. 1 is
/// evaluated at `steps + 1` curvatures from 0 to `kappa_max` (mm⁻¹). The paper's claim is
/// that α changes by < 5 % at H = 6 mm and < 0.3 % at H = 300 µm up to κ = 0.016 mm⁻¹.
pub fn bend_sweep(alpha_flat: f64, heights: &[f64], kappa_max: f64, steps: usize) -> Vec<SweepRow> {
    let steps = steps.max(1);
    (0..=steps)
        .map(|k| {
            let kappa = kappa_max * k as f64 / steps as f64;
            let alpha: Vec<Option<f64>> = heights
                .iter()
                .map(|&h| {
                    let a = h * (alpha_flat / 2.0).tan();
                    alpha_rad(h, a, kappa).ok()
                })
                .collect();
            SweepRow {
                curvature_per_mm: kappa,
                alpha_deg: alpha.iter().map(|a| a.map(f64::to_degrees)).collect(),
                ratio: alpha.iter().map(|a| a.map(|a| a / alpha_flat)).collect(),
            }
        })
        .collect()
}

/// The heights a sweep compares for a design of height `h`: H, H/20 and H/800 (for the
/// 6 mm prototype these are the paper's 6 mm, 300 µm and 7.5 µm).
pub fn sweep_heights(h: f64) -> [f64; 3] {
    [h, h / 20.0, h / 800.0]
}

/// The curvature range of a sweep: up to the larger of the paper's 0.016 mm⁻¹ (a 20 cm
/// collimator bent to 180°), 1.5 × the design's |κ| and, when the width is known, the κ that
/// bends that width to 180°.
pub fn sweep_kappa_max(curvature: f64, width: Option<f64>) -> f64 {
    let mut k = 0.016f64.max(1.5 * curvature.abs());
    if let Some(w) = width {
        k = k.max(std::f64::consts::PI / w);
    }
    k
}
