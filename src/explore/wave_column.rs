//! The `wave` column of the rows: Fresnel number, regime, T(0) and the acceptance FWHM at
//! each row's wavelength.
//!
//! # Design
//!
//! One computation per distinct (a, H, λ), in row order so that the choice of what to
//! simulate is deterministic: a point is simulated when N_F < [`wave::NF_SIMULATE`], its
//! grid is at most [`WAVE_GRID_WORK`] point-steps (a cheap lower bound rules most mm-scale
//! points out before a grid is built) and the budget of [`WAVE_BUDGET`] simulations is not
//! spent; the others get the geometric values, labelled. The acceptances run in parallel.

use rayon::prelude::*;
use serde::Serialize;

use crate::wave::{self, Regime};

use super::{ExploreError, Row, Spec};

/// Largest grid (transverse points × steps) per propagation `explore` simulates.
pub const WAVE_GRID_WORK: f64 = 2.0e5;

/// Most distinct (a, H, λ) simulated per exploration (each an acceptance search of about 20–30
/// propagations).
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

/// One distinct (a, H, λ) and, when it is simulated, its hole and grid.
type WavePlan = (f64, f64, f64, Option<(wave::Hole, wave::Grid)>);

/// Fills every row's [`WaveCell`]: one computation per distinct (a, H, λ).
pub(super) fn fill_wave(rows: &mut [Row], spec: &Spec) -> Result<(), ExploreError> {
    use std::collections::BTreeMap;
    let wall = spec.optics.wall_index;
    let key = |r: &Row| {
        (
            r.hole_mm.to_bits(),
            r.height_mm.to_bits(),
            (r.wavelength_nm * 1e-6).to_bits(),
        )
    };
    // Distinct keys in row order; decide which to simulate.
    let mut order: Vec<(u64, u64, u64)> = Vec::new();
    let mut seen: BTreeMap<(u64, u64, u64), usize> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.wavelength_nm > 0.0) {
        let k = key(r);
        if let std::collections::btree_map::Entry::Vacant(e) = seen.entry(k) {
            e.insert(order.len());
            order.push(k);
        }
    }
    let mut budget = WAVE_BUDGET;
    let plan: Vec<WavePlan> = order
        .iter()
        .map(|&(a, h, l)| {
            let (a, h, l) = (f64::from_bits(a), f64::from_bits(h), f64::from_bits(l));
            let mut sim = None;
            // A lower bound of the grid's point-steps (hole cells × steps, module doc of
            // wave): most mm-scale points are ruled out without building a grid.
            let contrast = (4.0 * (wall.n - 1.0).abs()).max(4.0 * wall.kappa).max(1.0);
            let lower = (a / (l / 4.0).min(a / 16.0)) * (h * 4.0 * contrast / l);
            if wave::fresnel_number(a, h, l) < wave::NF_SIMULATE
                && budget > 0
                && lower <= WAVE_GRID_WORK
            {
                let hole = wave::Hole::new(a, h, l, wall)?;
                match wave::Grid::auto(&hole) {
                    Ok(g) if ((g.points * g.steps) as f64) <= WAVE_GRID_WORK => {
                        budget -= 1;
                        sim = Some((hole, g));
                    }
                    Ok(_) | Err(wave::WaveError::GridTooLarge { .. }) => {}
                    Err(e) => return Err(e),
                }
            }
            Ok((a, h, l, sim))
        })
        .collect::<Result<_, wave::WaveError>>()?;
    let cells: Vec<WaveCell> = plan
        .par_iter()
        .map(|(a, h, l, sim)| {
            let (a, h, l) = (*a, *h, *l);
            let nf = wave::fresnel_number(a, h, l);
            let geo = wave::geometric_fwhm_rad(a, h).to_degrees();
            let (t0, fwhm, source) = match sim {
                Some((hole, g)) => {
                    let acc = wave::acceptance_on(hole, g)?;
                    (acc.transmission_normal, acc.fwhm_deg, "simulation")
                }
                None if nf >= wave::NF_SIMULATE => (1.0, Some(geo), "geometric"),
                None => (1.0, Some(geo), "not-simulated"),
            };
            Ok(WaveCell {
                hole_mm: a,
                fresnel_number: nf,
                diffraction_half_angle_deg: wave::diffraction_half_angle_rad(a, l).to_degrees(),
                regime: wave::regime(nf),
                transmission_normal: t0,
                acceptance_fwhm_deg: fwhm,
                acceptance_fwhm_geometric_deg: geo,
                source,
            })
        })
        .collect::<Result<_, wave::WaveError>>()?;
    for r in rows.iter_mut().filter(|r| r.wavelength_nm > 0.0) {
        r.wave = seen.get(&key(r)).map(|&i| cells[i].clone());
    }
    Ok(())
}
