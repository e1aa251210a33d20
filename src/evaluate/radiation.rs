//! Radiation inverse design on a design: the target, the solved dimensions and the
//! radiation figures of the solved collimator, computed by [`super::radiation()`] as
//! everywhere else.

use serde::Serialize;

use crate::design::Design;
use crate::model::InputError;
use crate::radiation::{self, Geometry, RadiationReport, gamma, solve};

use super::EvaluateError;

/// What `soller solve --design F` is asked for radiation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// The septa whose shortest path transmits this fraction (hole and length kept).
    Penetration(f64),
    /// The hole length for a geometric resolution (FWHM, mm) at a distance (mm); the hole and
    /// septa kept.
    Resolution {
        /// R_g, mm.
        fwhm: f64,
        /// z, mm.
        at: f64,
    },
    /// The hole, length and septa of the best efficiency at a resolution, with septa for a
    /// penetration fraction.
    BestEfficiency {
        /// R_g, mm.
        fwhm: f64,
        /// z, mm.
        at: f64,
        /// exp(−μw).
        penetration: f64,
    },
}

/// A solved radiation collimator.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Solution {
    /// How it was solved.
    pub method: String,
    /// Hole length L = plate height, mm.
    pub height_mm: f64,
    /// Hole width d, mm.
    pub hole_mm: f64,
    /// Septa t = wall, mm.
    pub wall_mm: f64,
    /// Pitch d + t, mm.
    pub pitch_mm: f64,
    /// The radiation figures of the solved collimator.
    pub radiation: RadiationReport,
}

/// Solves `target` on `design`'s collimator and radiation section.
pub fn solve_radiation(design: &Design, target: Target) -> Result<Solution, EvaluateError> {
    let s = design.radiation.as_ref().ok_or_else(|| {
        InputError::new(
            "--design",
            design.name.clone(),
            "the radiation targets need a design with a radiation section",
        )
    })?;
    let mut g = crate::design::resolve::radiation::geometry(&design.collimator);
    let mu = radiation::mu_per_mm(s, s.source.energy_kev())?;
    let c = s.detector_gap_mm;
    let unsolvable = |flag: &str, value: String, why: &str| -> EvaluateError {
        InputError::new(flag, value, why.to_string()).into()
    };
    let method = match target {
        Target::Penetration(p) => {
            g.septa_mm =
                solve::septa_for_penetration(g.length_mm, g.hole_mm, mu, p).ok_or_else(|| {
                    unsolvable(
                        "--penetration",
                        format!("{p}"),
                        "no septum is thick enough: μL ≤ ln(1/P) for this hole length",
                    )
                })?;
            format!("septa t = 2d·ln(1/P)/(μL − ln(1/P)) for exp(−μw) = {p}; d and L kept")
        }
        Target::Resolution { fwhm, at } => {
            g.length_mm =
                gamma::length_for_resolution(g.hole_mm, fwhm, at, c, mu).ok_or_else(|| {
                    unsolvable(
                        "--resolution",
                        crate::units::format_length(fwhm),
                        "must exceed the hole width d (R_g ≥ d at every distance)",
                    )
                })?;
            format!("L = d·(z + c)/(R − d) + 2/μ for R_g = {fwhm} mm at z = {at} mm; d and t kept")
        }
        Target::BestEfficiency {
            fwhm,
            at,
            penetration,
        } => {
            let o = solve::best_efficiency(
                fwhm,
                at,
                c,
                mu,
                penetration,
                gamma::k_factor(g.hexagonal),
            )
            .ok_or_else(|| {
                InputError::new(
                    "--resolution",
                    crate::units::format_length(fwhm),
                    format!(
                        "no hole meets this resolution at z = {} with exp(−μw) = {penetration}",
                        crate::units::format_length(at)
                    ),
                )
            })?;
            g = Geometry {
                length_mm: o.length_mm,
                hole_mm: o.hole_mm,
                septa_mm: o.septa_mm,
                hexagonal: g.hexagonal,
            };
            format!(
                "d maximising g at R_g = {fwhm} mm, z = {at} mm, each d with L from the resolution and t for exp(−μw) = {penetration}"
            )
        }
    };
    let flag = match target {
        Target::Penetration(_) => "--penetration",
        _ => "--resolution",
    };
    crate::design::resolve::radiation::check(s, &g, flag)?;
    Ok(Solution {
        method,
        height_mm: g.length_mm,
        hole_mm: g.hole_mm,
        wall_mm: g.septa_mm,
        pitch_mm: g.hole_mm + g.septa_mm,
        radiation: super::radiation(s, &g)?,
    })
}
