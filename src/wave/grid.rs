//! The simulation grid: transverse cells, window, absorbing layer and step along the hole.
//!
//! # Design
//!
//! [`Grid::auto`] applies the rules of the `wave` module doc (dx ≤ min(λ/4, a/16) with the
//! aperture edges on cell boundaries, a wall margin and an absorbing layer on each side, an
//! FFT-friendly 2ᵃ3ᵇ5ᶜ point count, dz from λ and the index contrast); [`Resolution`] scales
//! them for convergence studies. Grids beyond [`MAX_POINTS`] points or [`MAX_WORK`]
//! point-steps are refused with the field named, before any allocation.

use std::f64::consts::PI;

use serde::Serialize;

use crate::units::format_length;

use super::{Hole, WaveError};

/// Largest transverse grid, points.
pub const MAX_POINTS: usize = 1 << 16;

/// Largest simulation, transverse points × steps along the hole.
pub const MAX_WORK: f64 = 1.0e9;

/// Multipliers on the automatic grid, for convergence studies (1 = the default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    /// Transverse points per length (2 halves dx).
    pub transverse: f64,
    /// Steps per length (2 halves dz).
    pub step: f64,
    /// Wall margin and absorbing layer widths (2 doubles them).
    pub window: f64,
    /// The absorbing layer at the grid edge (off only for conservation checks).
    pub absorbing_boundary: bool,
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution {
            transverse: 1.0,
            step: 1.0,
            window: 1.0,
            absorbing_boundary: true,
        }
    }
}

/// The simulation grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grid {
    /// Transverse points.
    pub points: usize,
    /// Cell width, mm.
    pub dx: f64,
    /// Cells inside the hole (a = hole_cells·dx exactly).
    pub hole_cells: usize,
    /// Cells of the absorbing layer on each side.
    pub absorber_cells: usize,
    /// Steps along the hole.
    pub steps: usize,
    /// Step length, mm (steps·dz = H).
    pub dz: f64,
}

/// The smallest 2ᵃ3ᵇ5ᶜ ≥ n that is even.
pub(super) fn smooth_size(n: usize) -> usize {
    let mut m = n.max(2);
    loop {
        let mut k = m;
        for p in [2, 3, 5] {
            while k.is_multiple_of(p) {
                k /= p;
            }
        }
        if k == 1 && m.is_multiple_of(2) {
            return m;
        }
        m += 1;
    }
}

impl Grid {
    /// The grid for `hole` at the default accuracy (module doc).
    pub fn auto(hole: &Hole) -> Result<Grid, WaveError> {
        Grid::with_resolution(hole, Resolution::default())
    }

    /// The grid for `hole` with the automatic rules scaled by `res`.
    pub fn with_resolution(hole: &Hole, res: Resolution) -> Result<Grid, WaveError> {
        let a = hole.width;
        let l = hole.wavelength;
        let dx_max = (l / 4.0).min(a / 16.0) / res.transverse;
        let cells = (a / dx_max).ceil();
        let limit_points = MAX_POINTS as f64;
        if cells > limit_points / 2.0 {
            return Err(WaveError::GridTooLarge {
                field: "hole".into(),
                value: format_length(a),
                limit: format!(
                    "the wave model needs {cells} cells across it at λ = {} and allows {} (a hole of at most {} at this wavelength; geometry holds there)",
                    format_length(l),
                    MAX_POINTS / 2,
                    format_length(limit_points / 2.0 * l / 4.0 * res.transverse.recip())
                ),
            });
        }
        let mut hole_cells = cells as usize;
        hole_cells += hole_cells % 2;
        let dx = a / hole_cells as f64;
        let margin = ((2.0 * l).max(a / 4.0) * res.window / dx).ceil() as usize;
        let absorber = ((4.0 * l).max(a / 4.0) * res.window / dx).ceil() as usize;
        let minimum = hole_cells + 2 * (margin + absorber);
        let points = smooth_size(minimum);
        if points > MAX_POINTS {
            return Err(WaveError::GridTooLarge {
                field: "hole".into(),
                value: format_length(a),
                limit: format!(
                    "the wave model needs {points} grid points at λ = {} and allows {MAX_POINTS}",
                    format_length(l)
                ),
            });
        }
        let contrast = (4.0 * (hole.wall.n - 1.0).abs())
            .max(4.0 * hole.wall.kappa)
            .max(1.0);
        let dz_max = l / 4.0 / contrast / res.step;
        let steps = (hole.height / dz_max).ceil().max(1.0);
        if steps * points as f64 > MAX_WORK {
            return Err(WaveError::GridTooLarge {
                field: "height".into(),
                value: format_length(hole.height),
                limit: format!(
                    "the wave model needs {steps} steps × {points} points at λ = {} and allows {MAX_WORK:e} (N_F = {:.3}: geometry holds there)",
                    format_length(l),
                    hole.fresnel_number()
                ),
            });
        }
        let steps = steps as usize;
        Ok(Grid {
            points,
            dx,
            hole_cells,
            absorber_cells: absorber,
            steps,
            dz: hole.height / steps as f64,
        })
    }

    /// x of cell j (cell centres, hole centred on 0), mm.
    pub fn x(&self, j: usize) -> f64 {
        (j as f64 - self.points as f64 / 2.0 + 0.5) * self.dx
    }

    /// The cell range of the hole.
    pub fn hole_range(&self) -> std::ops::Range<usize> {
        let start = self.points / 2 - self.hole_cells / 2;
        start..start + self.hole_cells
    }

    /// Angular wavenumber of FFT bin k for `n` points of width dx, 1/mm.
    pub(super) fn kx(k: usize, n: usize, dx: f64) -> f64 {
        let ki = if k <= n / 2 {
            k as f64
        } else {
            k as f64 - n as f64
        };
        2.0 * PI * ki / (n as f64 * dx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smooth_sizes() {
        assert_eq!(smooth_size(7), 8);
        assert_eq!(smooth_size(97), 100);
        assert_eq!(smooth_size(1), 2);
    }
}
