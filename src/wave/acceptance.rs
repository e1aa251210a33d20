//! What is built on single propagations: T(θ) curves, the acceptance FWHM of a hole, the 1D
//! far-field PSF and a half-maximum search.
//!
//! # Design
//!
//! Angles are independent propagations, so curves run in parallel over angles (rayon).
//! [`acceptance_on`] scans outward from normal incidence in parallel batches of 1/8 of the
//! geometric FWHM until T falls below T(0)/2, then refines the crossing by Illinois regula
//! falsi to 0.001°.

use std::f64::consts::PI;

use rayon::prelude::*;
use serde::Serialize;

use crate::units::format_length;

use super::{Grid, Hole, WaveError, check_angle, geometric_fwhm_rad, propagate};

/// T(θ) of `hole` at each angle (radians), on the automatic grid, in parallel over angles.
pub fn transmission_curve(hole: &Hole, angles_rad: &[f64]) -> Result<Vec<f64>, WaveError> {
    let grid = Grid::auto(hole)?;
    transmission_curve_on(hole, &grid, angles_rad)
}

/// T(θ) at each angle on a given grid, in parallel over angles.
pub fn transmission_curve_on(
    hole: &Hole,
    grid: &Grid,
    angles_rad: &[f64],
) -> Result<Vec<f64>, WaveError> {
    for &t in angles_rad {
        check_angle(t)?;
    }
    angles_rad
        .par_iter()
        .map(|&t| propagate(hole, grid, t).map(|p| p.transmission))
        .collect()
}

/// The wave acceptance of one hole.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Acceptance {
    /// T at normal incidence.
    pub transmission_normal: f64,
    /// Full width at half maximum of T(θ), degrees; `None` when T stays above T(0)/2 up to
    /// 89° (the hole hardly collimates).
    pub fwhm_deg: Option<f64>,
    /// Geometric FWHM 2·atan(a/(2H)), degrees.
    pub fwhm_geometric_deg: f64,
}

/// FWHM of T(θ): T(0), then a parallel scan outward in steps of 1/8 of the geometric FWHM
/// (at least 0.02°), then a
/// regula-falsi refinement of the first half-maximum crossing to 0.001°.
pub fn acceptance(hole: &Hole) -> Result<Acceptance, WaveError> {
    let grid = Grid::auto(hole)?;
    acceptance_on(hole, &grid)
}

/// [`acceptance`] on a given grid.
pub fn acceptance_on(hole: &Hole, grid: &Grid) -> Result<Acceptance, WaveError> {
    let t = |theta: f64| propagate(hole, grid, theta).map(|p| p.transmission);
    let t0 = t(0.0)?;
    let half = t0 / 2.0;
    let geo = geometric_fwhm_rad(hole.width, hole.height);
    let step = (geo / 8.0).max(0.02f64.to_radians());
    let limit = 89f64.to_radians();
    let batch = rayon::current_num_threads().clamp(2, 8);
    let mut lo = (0.0, t0);
    let mut bracket = None;
    let mut k = 1usize;
    'scan: while (k as f64) * step < limit {
        let thetas: Vec<f64> = (k..k + batch)
            .map(|i| (i as f64 * step).min(limit))
            .collect();
        let ts: Vec<f64> = thetas
            .par_iter()
            .map(|&th| t(th))
            .collect::<Result<_, _>>()?;
        for (&th, &tv) in thetas.iter().zip(&ts) {
            if tv < half {
                bracket = Some(((lo.0, lo.1), (th, tv)));
                break 'scan;
            }
            lo = (th, tv);
        }
        k += batch;
    }
    let fwhm_geometric_deg = geo.to_degrees();
    let Some(((mut a, mut fa), (mut b, mut fb))) = bracket else {
        return Ok(Acceptance {
            transmission_normal: t0,
            fwhm_deg: None,
            fwhm_geometric_deg,
        });
    };
    // Illinois regula falsi on T(θ) − T(0)/2.
    fa -= half;
    fb -= half;
    let mut side = 0i32;
    for _ in 0..40 {
        if (b - a).abs() < 1e-3f64.to_radians() {
            break;
        }
        let c = (a * fb - b * fa) / (fb - fa);
        let fc = t(c)? - half;
        if fc * fb < 0.0 {
            a = b;
            fa = fb;
            b = c;
            fb = fc;
            if side == -1 {
                fa /= 2.0;
            }
            side = -1;
        } else {
            b = c;
            fb = fc;
            if side == 1 {
                fa /= 2.0;
            }
            side = 1;
        }
        if fc == 0.0 {
            a = c;
            b = c;
        }
    }
    let crossing = (a * fb - b * fa) / (fb - fa);
    let crossing = if crossing.is_finite() {
        crossing
    } else {
        (a + b) / 2.0
    };
    Ok(Acceptance {
        transmission_normal: t0,
        fwhm_deg: Some(2.0 * crossing.to_degrees()),
        fwhm_geometric_deg,
    })
}

/// The 1D far-field PSF of one hole for a point emitter at `distance` (mm) above the plate,
/// sampled at lateral offsets `xs` (mm) on the LC plane: T(atan(|x|/d)), the wave angular
/// response mapped to the distance, normalised to 1 at x = 0.
///
/// Approximation: the emitter is far (d ≫ H and d ≫ a²/λ) so that each point of the LC plane
/// sees the hole under one incidence angle; the lattice's comb and the exit diffraction
/// pattern are averaged out over many holes. For a geometric design it reduces to the
/// triangle 1 − H·|x|/(a·d) of Eq. 3 (base width b = 2·a·d/H).
pub fn psf_profile(hole: &Hole, distance: f64, xs: &[f64]) -> Result<Vec<f64>, WaveError> {
    if !(distance.is_finite() && distance > 0.0) {
        return Err(WaveError::input(
            "distance",
            format_length(distance),
            "must be a positive finite length",
        ));
    }
    let angles: Vec<f64> = xs.iter().map(|x| (x.abs() / distance).atan()).collect();
    let mut all = vec![0.0];
    all.extend(&angles);
    let t = transmission_curve(hole, &all)?;
    let peak = t[0];
    if !(peak.is_finite() && peak > 0.0) {
        return Err(WaveError::NotFinite {
            what: "PSF peak".into(),
        });
    }
    Ok(t[1..].iter().map(|v| v / peak).collect())
}

/// Full width at half maximum of a function on (−90°, 90°) that peaks at 0 and falls off:
/// the first half-maximum crossing found by a scan in steps of `step_rad`, refined by
/// bisection; radians. `None` when it does not fall to half before 90°.
pub fn half_max_width(f: impl Fn(f64) -> f64, step_rad: f64) -> Option<f64> {
    let peak = f(0.0);
    let mut lo = 0.0;
    let mut th = step_rad;
    while th < PI / 2.0 {
        if f(th) < peak / 2.0 {
            let mut hi = th;
            for _ in 0..60 {
                let mid = (lo + hi) / 2.0;
                if f(mid) < peak / 2.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some(lo + hi);
        }
        lo = th;
        th += step_rad;
    }
    None
}
