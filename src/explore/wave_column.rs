//! The `wave` column of the rows and the wave samples their verdicts are judged by.
//!
//! # Design
//!
//! The wave figures of a point come from [`crate::optics::wave_rows`], the very function the
//! optics report (and so `soller build`, its dry run and `soller optics`) uses: one call per
//! distinct (a, H) over the point's wavelengths (the design's, or the varied one), in row
//! order so that the choice of what to simulate is deterministic. Points whose every
//! wavelength has N_F ≥ [`wave::NF_SIMULATE`] run no simulation (geometric values, so the
//! 10⁴-point speed goal holds for mm-scale designs); the others are simulated while the budget
//! of [`WAVE_BUDGET`] distinct (a, H) lasts, then given geometric stand-ins labelled
//! `not-simulated`, whose verdict is `unverified` rather than a PASS. The calls run in
//! parallel.

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::Serialize;

use crate::optics::{HoleShape, WaveRow};
use crate::verdict::WaveSample;
use crate::wave::{self, Regime};

use super::{ExploreError, Row, Spec};

/// Most distinct (a, H) whose wave figures are simulated per exploration (each a few
/// acceptance searches of about 20–30 propagations).
pub const WAVE_BUDGET: usize = 32;

/// The wave-optics figures of one row (see the module doc).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WaveCell {
    /// The hole width the 1D model uses (across flats for a hexagon), mm.
    pub hole_mm: f64,
    /// N_F = a²/(λH) at the row's wavelength.
    pub fresnel_number: f64,
    /// λ/a, degrees.
    pub diffraction_half_angle_deg: f64,
    /// `geometric`, `transitional` or `diffraction-limited`.
    pub regime: Regime,
    /// T at normal incidence (1 unless simulated).
    pub transmission_normal: f64,
    /// Acceptance FWHM, degrees (null: T stays above half up to 89°).
    pub acceptance_fwhm_deg: Option<f64>,
    /// Geometric FWHM 2·atan(a/(2H)), degrees.
    pub acceptance_fwhm_geometric_deg: f64,
    /// `simulation`, `geometric` (N_F ≥ the simulation threshold) or `not-simulated` (grid
    /// or budget exceeded: geometric values although the regime is not geometric).
    pub source: &'static str,
}

/// The wavelengths a row is judged at: the varied one, or the design's.
fn wavelengths_of(r: &Row, spec: &Spec) -> Vec<f64> {
    if spec.vary.iter().any(|v| v.dim == super::Dim::Wavelength) {
        vec![r.wavelength_nm * 1e-6]
    } else {
        spec.optics.wavelengths.clone()
    }
}

/// Fills every row's [`WaveCell`] and returns each row's wave samples (in row order), from
/// one [`crate::optics::wave_rows`] call per distinct (a, H, wavelengths).
pub(super) fn fill_wave(
    rows: &mut [Row],
    spec: &Spec,
) -> Result<Vec<Vec<WaveSample>>, ExploreError> {
    let wall = spec.optics.wall_index;
    let shape: HoleShape = spec.collimator.lattice.hole_shape();
    type Key = (u64, u64, Vec<u64>);
    let key = |r: &Row| -> Key {
        (
            r.hole_mm.to_bits(),
            r.height_mm.to_bits(),
            wavelengths_of(r, spec)
                .iter()
                .map(|l| l.to_bits())
                .collect(),
        )
    };
    // Distinct keys in row order; decide which to simulate.
    let mut order: Vec<Key> = Vec::new();
    let mut seen: BTreeMap<Key, usize> = BTreeMap::new();
    for r in rows.iter() {
        let k = key(r);
        if !seen.contains_key(&k) {
            seen.insert(k.clone(), order.len());
            order.push(k);
        }
    }
    let mut budget = WAVE_BUDGET;
    let plan: Vec<(f64, f64, Vec<f64>, bool)> = order
        .iter()
        .map(|(a, h, ls)| {
            let (a, h) = (f64::from_bits(*a), f64::from_bits(*h));
            let ls: Vec<f64> = ls.iter().map(|l| f64::from_bits(*l)).collect();
            let widest = match shape {
                HoleShape::Hexagon => wave::hexagon_widths(a).0.min(wave::hexagon_widths(a).1),
                _ => a,
            };
            let needs = ls
                .iter()
                .any(|&l| wave::fresnel_number(widest, h, l) < wave::NF_SIMULATE);
            let simulate = needs && budget > 0;
            if simulate {
                budget -= 1;
            }
            (a, h, ls, simulate)
        })
        .collect();
    let computed: Vec<Vec<WaveRow>> = plan
        .par_iter()
        .map(|(a, h, ls, simulate)| {
            if ls.is_empty() {
                return Ok(Vec::new());
            }
            crate::optics::wave_rows_with(*h, *a, shape, ls, wall, *simulate)
        })
        .collect::<Result<_, crate::optics::OpticsError>>()
        .map_err(|e| ExploreError::Optics(Box::new(e)))?;
    let mut samples = Vec::with_capacity(rows.len());
    for r in rows.iter_mut() {
        let Some(&i) = seen.get(&key(r)) else {
            samples.push(Vec::new());
            continue;
        };
        let wr = &computed[i];
        samples.push(wr.iter().map(WaveSample::of_row).collect());
        let l_nm = r.wavelength_nm;
        r.wave = wr
            .iter()
            .filter(|w| w.direction != Some("across corners"))
            .find(|w| (w.wavelength_nm - l_nm).abs() <= 1e-9 * l_nm.max(1.0))
            .map(|w| WaveCell {
                hole_mm: w.hole_um * 1e-3,
                fresnel_number: w.fresnel_number,
                diffraction_half_angle_deg: w.diffraction_half_angle_deg,
                regime: w.regime,
                transmission_normal: w.transmission_normal,
                acceptance_fwhm_deg: w.acceptance_fwhm_deg,
                acceptance_fwhm_geometric_deg: w.acceptance_fwhm_geometric_deg,
                source: w.source,
            });
    }
    Ok(samples)
}
