//! One hole of the wave model and the closed-form figures of a slit: the Fresnel number, the
//! diffraction half-angle, the geometric acceptance and transmission.
//!
//! # Design
//!
//! [`Hole`] validates its dimensions once (positive, finite; the wall index through
//! [`WallIndex::new`]), so the simulation can rely on them. The free functions take plain
//! lengths in millimetres so that callers without a [`Hole`] (`optics`, `explore`, the PSF)
//! use the same formulas.

use super::{WallIndex, WaveError};

/// One hole to simulate: width a, length H, wavelength λ (all mm) and the wall index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hole {
    /// Hole width a, mm.
    pub width: f64,
    /// Hole length (plate height) H, mm.
    pub height: f64,
    /// Vacuum wavelength λ, mm.
    pub wavelength: f64,
    /// Wall index.
    pub wall: WallIndex,
}

impl Hole {
    /// Checks the dimensions: positive and finite.
    pub fn new(
        width: f64,
        height: f64,
        wavelength: f64,
        wall: WallIndex,
    ) -> Result<Self, WaveError> {
        for (field, v) in [
            ("hole", width),
            ("height", height),
            ("wavelength", wavelength),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(WaveError::input(
                    field,
                    format!("{v} mm"),
                    "must be a positive finite length",
                ));
            }
        }
        let wall = WallIndex::new("wall_index", wall.n, wall.kappa)?;
        Ok(Hole {
            width,
            height,
            wavelength,
            wall,
        })
    }

    /// Fresnel number a²/(λH).
    pub fn fresnel_number(&self) -> f64 {
        fresnel_number(self.width, self.height, self.wavelength)
    }
}

/// Fresnel number N_F = a²/(λ·H) (any one length unit).
pub fn fresnel_number(hole: f64, height: f64, wavelength: f64) -> f64 {
    hole * hole / (wavelength * height)
}

/// The smallest Fresnel number a²/(λH) over `wavelengths` (the least geometric one);
/// infinity when there is none.
pub fn min_fresnel_number(hole: f64, height: f64, wavelengths: &[f64]) -> f64 {
    wavelengths
        .iter()
        .map(|&l| fresnel_number(hole, height, l))
        .fold(f64::INFINITY, f64::min)
}

/// Diffraction half-angle λ/a, radians (the small-angle spread of a slit of width a).
pub fn diffraction_half_angle_rad(hole: f64, wavelength: f64) -> f64 {
    wavelength / hole
}

/// Geometric acceptance FWHM 2·atan(a/(2H)), radians (where T_geo falls to 1/2).
pub fn geometric_fwhm_rad(hole: f64, height: f64) -> f64 {
    2.0 * (hole / (2.0 * height)).atan()
}

/// Geometric transmission of one slit at incidence θ: max(0, 1 − H·tan θ/a).
pub fn transmission_geometric(hole: f64, height: f64, theta_rad: f64) -> f64 {
    (1.0 - height * theta_rad.abs().tan() / hole).max(0.0)
}

/// Geometric transmission of one hexagonal hole (across flats a) tilted by θ across its flats
/// (towards a nearest neighbour): the overlap of the entrance and the exit shifted by
/// d = H·tan θ, over the hole's area. The hexagon's height at x is 2(a − |x|)/√3 for
/// |x| ≤ a/2, so the overlap is (a − d)(3a − d)/(2√3) and T = (1 − t)(1 − t/3), t = d/a ≤ 1.
pub fn transmission_geometric_hexagon(across_flats: f64, height: f64, theta_rad: f64) -> f64 {
    let t = (height * theta_rad.abs().tan() / across_flats).min(1.0);
    (1.0 - t) * (1.0 - t / 3.0)
}

/// The two widths of a regular hexagon of across-flats width a: (a, 2a/√3 across corners).
/// The 1D model along each direction treats the hole as a slit of that width (an upper and a
/// lower bracket of the true 2D response; the hexagon is not separable).
pub fn hexagon_widths(across_flats: f64) -> (f64, f64) {
    (across_flats, 2.0 * across_flats / 3f64.sqrt())
}
