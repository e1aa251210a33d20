//! The `wave` column of the rows and the wave samples their verdicts are judged by.
//!
//! # Design
//!
//! The wave figures of a point come from [`crate::optics::wave_rows`], the very function the
//! optics report (and so `soller build`, its dry run and `soller optics`) uses: one call per
//! distinct (Λ, a, H) over the point's wavelengths (the design's, or the varied one), in row
//! order so that the choice of what to simulate is deterministic. Points whose every
//! wavelength has N_F ≥ [`wave::NF_SIMULATE`] run no simulation (geometric values, so the
//! 10⁴-point speed goal holds for mm-scale designs); the others are simulated while the budget
//! of [`WAVE_BUDGET`] distinct (Λ, a, H) lasts and, for the square lattice's RCWA rows, while
//! their summed [`wave::lattice_work`] stays within [`RCWA_BUDGET`] (each RCWA row costs up to
//! [`wave::RCWA_SUMMARY_WORK`], far more than a BPM search); then they are given geometric
//! stand-ins labelled `not-simulated`, whose verdict is `unverified` rather than a PASS. The
//! calls run in parallel.

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::optics::{HoleShape, WaveRow};
use crate::verdict::WaveSample;
use crate::wave::{self, Regime};

use super::{ExploreError, Row, Spec};

/// Most distinct (a, H) whose wave figures are simulated per exploration (each a few
/// acceptance searches of about 20–30 propagations).
pub const WAVE_BUDGET: usize = 32;

/// Most summed RCWA work bound ([`wave::lattice_work`], Σ dim³) per exploration: four of the
/// costliest rows the summary runs, about half a minute of one core in a release build.
pub const RCWA_BUDGET: f64 = 4.0 * wave::RCWA_SUMMARY_WORK;

/// The wave-optics figures of one row (see the module doc).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// `rcwa`, `rcwa-1d` (the lattice's RCWA), `simulation` (the BPM of one hole), `geometric`
    /// (N_F ≥ the simulation threshold) or `not-simulated` (cost or budget exceeded: geometric
    /// values although the regime is not geometric).
    pub source: String,
    /// RCWA: whether the figures converged (N against ≈ 1.5 N orders); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub converged: Option<bool>,
}

/// The wavelengths a row is judged at: the varied one, or the design's.
fn wavelengths_of(r: &Row, spec: &Spec) -> Vec<f64> {
    if spec.vary.iter().any(|v| v.dim == super::Dim::Wavelength) {
        vec![r.wavelength_nm * 1e-6]
    } else {
        spec.optics.wavelengths.clone()
    }
}

/// A row's wave key: (Λ, a, H, wavelengths) as bits.
type Key = (u64, u64, u64, Vec<u64>);

fn key_of(r: &Row, spec: &Spec) -> Key {
    (
        r.pitch_mm.to_bits(),
        r.hole_mm.to_bits(),
        r.height_mm.to_bits(),
        wavelengths_of(r, spec)
            .iter()
            .map(|l| l.to_bits())
            .collect(),
    )
}

/// Which distinct (a, H, wavelengths) of the whole grid are simulated: decided once, over
/// every row in row order, so that a part of the grid finished on its own (a worker of a
/// distributed sweep) simulates exactly what the whole sweep would.
#[derive(Debug, Clone, Default)]
pub struct WavePlan {
    simulate: BTreeMap<Key, bool>,
}

impl WavePlan {
    /// The plan for `rows` (the whole grid): keys needing a simulation (N_F below
    /// [`wave::NF_SIMULATE`] at some wavelength) are simulated while [`WAVE_BUDGET`] lasts.
    pub fn new(rows: &[Row], spec: &Spec) -> Self {
        let shape: HoleShape = spec.collimator.lattice.hole_shape();
        let mut simulate = BTreeMap::new();
        let mut budget = WAVE_BUDGET;
        let mut rcwa_budget = RCWA_BUDGET;
        for r in rows {
            let k = key_of(r, spec);
            if simulate.contains_key(&k) {
                continue;
            }
            let (a, h) = (r.hole_mm, r.height_mm);
            let widest = match shape {
                HoleShape::Hexagon => wave::hexagon_widths(a).0.min(wave::hexagon_widths(a).1),
                _ => a,
            };
            let ls: Vec<f64> = wavelengths_of(r, spec)
                .into_iter()
                .filter(|&l| wave::fresnel_number(widest, h, l) < wave::NF_SIMULATE)
                .collect();
            // The RCWA rows' work, as the summary would run them (over its own bound they are
            // not run, so they cost nothing here).
            let work: f64 = ls
                .iter()
                .map(|&l| {
                    let m = crate::optics::row_method(r.pitch_mm, shape, l);
                    let w = wave::lattice_work(m, r.pitch_mm, l);
                    if w <= wave::RCWA_SUMMARY_WORK { w } else { 0.0 }
                })
                .sum();
            let sim = !ls.is_empty() && budget > 0 && work <= rcwa_budget;
            if sim {
                budget -= 1;
                rcwa_budget -= work;
            }
            simulate.insert(k, sim);
        }
        WavePlan { simulate }
    }
}

/// Fills every row's [`WaveCell`] and returns each row's wave samples (in row order), from
/// one [`crate::optics::wave_rows`] call per distinct (a, H, wavelengths) among `rows`,
/// simulated as `plan` (made from the whole grid) decides.
pub(super) fn fill_wave(
    rows: &mut [Row],
    spec: &Spec,
    wave_plan: &WavePlan,
) -> Result<Vec<Vec<WaveSample>>, ExploreError> {
    let wall = spec.optics.wall_index;
    let shape: HoleShape = spec.collimator.lattice.hole_shape();
    let key = |r: &Row| key_of(r, spec);
    // Distinct keys in row order.
    let mut order: Vec<Key> = Vec::new();
    let mut seen: BTreeMap<Key, usize> = BTreeMap::new();
    for r in rows.iter() {
        let k = key(r);
        if !seen.contains_key(&k) {
            seen.insert(k.clone(), order.len());
            order.push(k);
        }
    }
    type Planned = (f64, f64, f64, Vec<f64>, bool);
    let plan: Vec<Planned> = order
        .iter()
        .map(|k| {
            let (p, a, h, ls) = k;
            let ls: Vec<f64> = ls.iter().map(|l| f64::from_bits(*l)).collect();
            let simulate = wave_plan.simulate.get(k).copied().unwrap_or(false);
            (
                f64::from_bits(*p),
                f64::from_bits(*a),
                f64::from_bits(*h),
                ls,
                simulate,
            )
        })
        .collect();
    let computed: Vec<Vec<WaveRow>> = plan
        .par_iter()
        .map(|(p, a, h, ls, simulate)| {
            if ls.is_empty() {
                return Ok(Vec::new());
            }
            crate::optics::wave_rows_with(*h, *p, *a, shape, ls, wall, *simulate)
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
                source: w.source.to_string(),
                converged: w.converged,
            });
    }
    Ok(samples)
}
