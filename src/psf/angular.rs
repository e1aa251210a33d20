//! The angular response of a PSF: exact ray visibility where the design is geometric, else
//! the hole's wave transmission T(θ) tabulated once per design.
//!
//! # Design
//!
//! [`angular_response`] decides by the Fresnel number (the `geometric` regime of
//! [`crate::wave`] keeps the ray test). Otherwise it runs the split-step BPM of
//! [`crate::wave`] for every wavelength at angles k·step, in batches of 16 in parallel, and
//! stores the mean over the wavelengths in a [`WaveResponse`]; the table stops where T falls
//! below 0.5 % of T(0), and a design whose table would cost more than [`WAVE_WORK`]
//! point-steps falls back to ray visibility with the reason stated
//! ([`Angular::GeometricFallback`]). The approximation itself is stated in the `psf` module
//! doc.

use std::sync::Arc;

use serde::Serialize;

use crate::model::{Collimator, OpticsSettings, WallIndex};
use crate::units::format_length;
use crate::wave::{self, Regime};

use super::{PsfError, bad};

/// The angular response the PSF uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Angular {
    /// Exact ray visibility (Eq. 1–6 hold).
    #[default]
    Geometric,
    /// Ray visibility although the design is not geometric, because the wave table would be
    /// too costly; the reason goes into the notes.
    GeometricFallback(String),
    /// The tabulated wave transmission T(θ).
    Wave(Arc<WaveResponse>),
}

/// Budget of [`angular_response`]: transverse points × steps summed over every propagation.
pub const WAVE_WORK: f64 = 2.0e7;

/// The wave transmission of one hole, tabulated for the PSF (see the `psf` module doc).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WaveResponse {
    /// Wavelengths averaged, nm.
    pub wavelengths_nm: Vec<f64>,
    /// Hole width of the 1D model (across flats for a hexagon), mm.
    pub hole_mm: f64,
    /// Hole length H, mm.
    pub height_mm: f64,
    /// Wall index of the model.
    pub wall_index: WallIndex,
    /// Smallest Fresnel number a²/(λH) over the wavelengths.
    pub fresnel_number: f64,
    /// Regime at that Fresnel number.
    pub regime: Regime,
    /// Table step, degrees.
    pub step_deg: f64,
    /// Mean T(θ) over the wavelengths at θ = k·step (T beyond the last entry: 0).
    pub transmission: Vec<f64>,
    /// T(0) of the table.
    pub transmission_normal: f64,
    /// FWHM of the tabulated T(θ), degrees (linear interpolation); `None` when it stays above
    /// half to the end of the table.
    pub acceptance_fwhm_deg: Option<f64>,
    /// Geometric FWHM 2·atan(a/(2H)), degrees.
    pub acceptance_fwhm_geometric_deg: f64,
}

impl WaveResponse {
    /// T at incidence `theta` (radians, either sign): linear interpolation in the table, 0
    /// beyond it.
    pub fn t(&self, theta: f64) -> f64 {
        let u = theta.abs() / self.step_deg.to_radians();
        let i = u.floor() as usize;
        if i + 1 >= self.transmission.len() {
            return if i + 1 == self.transmission.len() && u == i as f64 {
                self.transmission[i]
            } else {
                0.0
            };
        }
        let f = u - i as f64;
        self.transmission[i] * (1.0 - f) + self.transmission[i + 1] * f
    }

    /// The largest angle of the table, radians.
    pub fn max_angle(&self) -> f64 {
        (self.transmission.len().saturating_sub(1)) as f64 * self.step_deg.to_radians()
    }

    /// The angle where T first falls below `fraction`·T(0), radians (the table's end if never).
    pub fn angle_below(&self, fraction: f64) -> f64 {
        let lim = fraction * self.transmission_normal;
        let step = self.step_deg.to_radians();
        self.transmission
            .iter()
            .position(|&v| v < lim)
            .map_or(self.max_angle(), |k| k as f64 * step)
    }

    /// The one-sentence statement of the approximation, for the JSON, the table and the report.
    pub fn approximation(&self) -> String {
        format!(
            "wave angular response: the far-field PSF is the hole's wave transmission T(θ) mapped to the distance (θ = atan(offset/d) per axis, T(θx)·T(θy), exit-aperture diffraction and the lattice comb averaged out); T from the split-step BPM of a {} × {} slit, walls {}, mean over λ = {} nm ({}, Fresnel number {}); T(0) = {}, acceptance FWHM {} against the geometric {}°",
            format_length(self.hole_mm),
            format_length(self.height_mm),
            self.wall_index,
            self.wavelengths_nm
                .iter()
                .map(|l| crate::units::round_sig(*l, 6).to_string())
                .collect::<Vec<_>>()
                .join(", "),
            self.regime.as_str(),
            crate::units::round_sig(self.fresnel_number, 3),
            crate::units::round_sig(self.transmission_normal, 3),
            self.acceptance_fwhm_deg
                .map_or("above the table".to_string(), |f| format!(
                    "{}°",
                    crate::units::round_sig(f, 4)
                )),
            crate::units::round_sig(self.acceptance_fwhm_geometric_deg, 4)
        )
    }
}

/// The angular response of the collimator `c` for the wavelengths and wall index of
/// `optics`: [`Angular::Geometric`] when every wavelength is in the `geometric` regime, else
/// the tabulated wave transmission (or [`Angular::GeometricFallback`] when the table would
/// cost more than [`WAVE_WORK`]).
pub fn angular_response(c: &Collimator, optics: &OpticsSettings) -> Result<Angular, PsfError> {
    let a = c.hole_width();
    let h = c.height;
    let nf_min = wave::min_fresnel_number(a, h, &optics.wavelengths);
    if optics.wavelengths.is_empty() || wave::regime(nf_min) == Regime::Geometric {
        return Ok(Angular::Geometric);
    }
    let werr = |e: wave::WaveError| bad("wave model", e.to_string(), "the hole's wave model");
    let mut holes = Vec::new();
    let mut per_angle = 0.0;
    for &l in &optics.wavelengths {
        let hole = wave::Hole::new(a, h, l, optics.wall_index).map_err(werr)?;
        match wave::Grid::auto(&hole) {
            Ok(g) => {
                per_angle += (g.points * g.steps) as f64;
                holes.push((hole, g));
            }
            Err(e @ wave::WaveError::GridTooLarge { .. }) => {
                return Ok(Angular::GeometricFallback(format!(
                    "not geometric (Fresnel number {}), but the wave grid is too large for the PSF ({e}): the geometric PSF is shown; `soller wave` gives T(θ)",
                    crate::units::round_sig(nf_min, 3)
                )));
            }
            Err(e) => return Err(werr(e)),
        }
    }
    let geo = wave::geometric_fwhm_rad(a, h);
    let step = (geo / 16.0).max(89f64.to_radians() / 400.0);
    let limit = 89f64.to_radians();
    let fallback = |done: f64| {
        Angular::GeometricFallback(format!(
            "not geometric (Fresnel number {}), but the wave table for the PSF would exceed {} point-steps ({} so far): the geometric PSF is shown; `soller wave` gives T(θ)",
            crate::units::format_sig(nf_min, 3),
            crate::units::format_sig(WAVE_WORK, 3),
            crate::units::format_sig(done, 3)
        ))
    };
    if per_angle * 16.0 > WAVE_WORK {
        return Ok(fallback(per_angle * 16.0));
    }
    use rayon::prelude::*;
    let nl = holes.len() as f64;
    let mut table: Vec<f64> = Vec::new();
    let mut done = 0.0;
    let batch = 16usize;
    let mut k = 0usize;
    loop {
        let ks: Vec<usize> = (k..k + batch)
            .filter(|&i| i as f64 * step <= limit)
            .collect();
        if ks.is_empty() {
            break;
        }
        let jobs: Vec<(usize, usize)> = ks
            .iter()
            .flat_map(|&i| (0..holes.len()).map(move |j| (i, j)))
            .collect();
        let ts: Vec<f64> = jobs
            .par_iter()
            .map(|&(i, j)| {
                wave::propagate(&holes[j].0, &holes[j].1, i as f64 * step).map(|p| p.transmission)
            })
            .collect::<Result<_, _>>()
            .map_err(werr)?;
        done += per_angle * ks.len() as f64;
        let mut stop = false;
        for (m, _) in ks.iter().enumerate() {
            let mean = ts[m * holes.len()..(m + 1) * holes.len()]
                .iter()
                .sum::<f64>()
                / nl;
            table.push(mean);
            if mean < 0.005 * table[0] {
                stop = true;
                break;
            }
        }
        if stop {
            break;
        }
        if done > WAVE_WORK {
            return Ok(fallback(done));
        }
        k += batch;
    }
    let t0 = table[0];
    if !(t0.is_finite() && t0 > 0.0) {
        return Err(bad(
            "wave model",
            format!("T(0) = {t0}"),
            "must be positive and finite",
        ));
    }
    let fwhm = table.iter().position(|&v| v < t0 / 2.0).map(|i| {
        let (t1, t2) = (table[i - 1], table[i]);
        let f = (t1 - t0 / 2.0) / (t1 - t2);
        2.0 * ((i - 1) as f64 + f) * step.to_degrees()
    });
    Ok(Angular::Wave(Arc::new(WaveResponse {
        wavelengths_nm: optics.wavelengths.iter().map(|l| l * 1e6).collect(),
        hole_mm: a,
        height_mm: h,
        wall_index: optics.wall_index,
        fresnel_number: nf_min,
        regime: wave::regime(nf_min),
        step_deg: step.to_degrees(),
        transmission_normal: t0,
        transmission: table,
        acceptance_fwhm_deg: fwhm,
        acceptance_fwhm_geometric_deg: geo.to_degrees(),
    })))
}
