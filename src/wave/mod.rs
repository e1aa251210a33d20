//! Scalar wave optics of one collimator hole: where the paper's geometric model (Eq. 1–6)
//! stops holding.
//!
//! # Model
//!
//! One slit-like hole of width a and length H (one transverse axis x, propagation along z),
//! in walls of complex refractive index n + iκ, in air. A unit plane wave at angle θ to the
//! hole axis falls on the entrance. The field is propagated through the hole by the
//! **split-step angular-spectrum beam-propagation method**:
//!
//! * diffraction step: in the spatial-frequency domain every component kx is multiplied by
//!   exp(i(k_z − k₀)·dz) with the exact k_z = sqrt(k₀² − kx²) (not the paraxial one), and
//!   evanescent components (|kx| > k₀) by exp(−sqrt(kx² − k₀²)·dz);
//! * medium step: inside the wall the field is multiplied by exp(i·k₀·(n − 1 + iκ)·dz), a phase
//!   and an amplitude decay exp(−k₀κ·dz) (intensity absorption coefficient 4πκ/λ). The wall is a
//!   *medium*, never a hard mask: zeroing the field in the wall at every step turns into a
//!   Dirichlet mirror as dz → 0 and gives far too wide an acceptance.
//! * symmetric (Strang) splitting: half medium step, diffraction step, half medium step, so
//!   the error is second order in dz.
//!
//! Outside the hole the walls fill the grid up to a smooth **absorbing layer** at both grid
//! edges (an extra amplitude decay σ(s) = σ_max·s², s the depth into the layer), which keeps
//! light that entered a wall from wrapping round the periodic FFT window. Neighbouring holes
//! are not modelled: light that crosses a wall is lost, as if absorbed (in a real array part of
//! it would leave a neighbour's exit: crosstalk, not counted here).
//!
//! **Entrance (Kirchhoff).** The incident field is the plane wave inside the entrance aperture
//! and zero on the top face of the walls (light striking the wall top is absorbed or reflected
//! and does not reach the hole). The incident power is the plane wave's flux through the
//! aperture, a·cos θ (unit amplitude, power per unit length along the slit).
//!
//! **Exit.** The power leaving the exit aperture is the flux the aperture field radiates into
//! the half-space below: (dx/N)·Σ_{|kx|<k₀} |Û(kx)|²·k_z/k₀ over the zero-padded spectrum of the
//! field inside the aperture. T(θ) = exit power / incident power; the geometric reference is
//! T_geo(θ) = max(0, 1 − H·tan θ/a), which this model reproduces at large Fresnel numbers with a
//! non-reflecting wall (tests/wave.rs). The far-field angular intensity of the exit aperture,
//! I(φ) ∝ cos²φ·|Û(k₀ sin φ)|², is available from [`Propagation::far_field`].
//!
//! Scalar field: the wall reflection is that of s-polarised (TE) light, the stronger of the two.
//! The medium step assumes propagation along z inside the wall, so for high index contrast at
//! steep angles the wall phase is approximate; reflections at grazing incidence, which dominate
//! the acceptance, are reproduced (convergence in dz is tested).
//!
//! # Grid and step (chosen automatically, see [`Grid::auto`])
//!
//! * transverse: dx = a / m with m even and m ≥ a / min(λ/4, a/16), so the aperture edges lie on
//!   cell boundaries and kx reaches ±2k₀ (all propagating components plus the evanescent ones
//!   that matter);
//! * window: each side holds a wall margin max(2λ, a/4) and an absorbing layer max(4λ, a/4)
//!   (σ_max·width = 45); the point count is rounded up to an FFT-friendly 2ᵃ3ᵇ5ᶜ;
//! * step: dz = λ/4 / max(1, 4|n − 1|, 4κ), then H/dz rounded up to whole steps.
//!
//! Accuracy (tests/wave.rs `convergence`, figures in docs/wave.md): for index-matched walls
//! (|n − 1| small) halving dx or dz, or doubling the window, changes T by < 0.005. For a
//! high-contrast wall (n = 1.5) T converges in dz (< 0.01) but moves by up to ≈ 0.03 absolute
//! (≈ 40 % relative) with dx and window in the diffraction-limited 1 µm hole: the medium step
//! propagates light inside the wall with air's k_z, so light that enters a high-index wall and
//! returns is modelled only qualitatively. Against the rigorous RCWA of the same slits its
//! error is larger still ([`BPM_OVER_RCWA_AT_0_DEG`], [`RCWA_OVER_BPM_AT_10_DEG`]), which the
//! caveat states. Grids larger than [`MAX_POINTS`] points or
//! [`MAX_WORK`] point-steps are refused with the field named.
//!
//! # Regime
//!
//! [`regime`] classifies by the Fresnel number N_F = a²/(λH) with thresholds
//! [`NF_GEOMETRIC`] = 25 and [`NF_DIFFRACTION`] = 0.7, derived from this simulation with an
//! index-matched, loss-free wall (n + iκ = 1, light that leaves the hole is lost and nothing is
//! reflected), so that they measure diffraction alone, at the paper's aspect ratio a/H = 2/15
//! (α = 15.19°):
//!
//! | N_F | 0.25 | 0.5 | 1 | 2 | 5 | 10 | 20 | 30 | 50 |
//! |---|---|---|---|---|---|---|---|---|---|
//! | T(0) | 0.22 | 0.44 | 0.77 | 0.80 | 0.89 | 0.92 | 0.947 | 0.957 | 0.967 |
//! | FWHM / geometric | 3.69 | 1.93 | 1.07 | 1.04 | 1.07 | 1.05 | 1.04 | 1.04 | 1.03 |
//!
//! * `geometric` (N_F ≥ 25): T(0) ≥ 0.95 and the FWHM within 5 % of 2·atan(a/(2H)) — Eq. 1–6
//!   hold to a few per cent (T(0) crosses 0.95 between N_F = 20 and 30);
//! * `diffraction-limited` (N_F < 0.7): FWHM ≥ 1.5× the geometric or T(0) < 0.6 (both cross
//!   between N_F = 0.5 and 1);
//! * `transitional` in between: losses of 5–40 % at normal incidence and a FWHM a few per cent
//!   wider than geometry (Fresnel ripples).
//!
//! tests/wave.rs (`regime_thresholds`) re-derives both crossings. Reflecting walls (high
//! index contrast or strong absorption) widen the acceptance beyond geometry at any Fresnel
//! number; that is a wall effect, reported by the simulated acceptance (and a warning in
//! `optics`), not by the regime.
//!
//! # Default wall: black resin
//!
//! [`WallIndex::BLACK_RESIN`] = 1.5 + 0.05i. Real part: the acrylate/epoxy host of printing
//! resins, n ≈ 1.49–1.50 in the visible (PMMA, 1.49 at 550 nm: Tran et al., "Complex refractive
//! index measurements of PMMA over the UV-VIS-NIR region", arXiv:2305.06551). Imaginary part: no
//! datasheet of a black printing resin gives n and k, so κ is estimated from the pigment: carbon
//! has κ ≈ 0.6 at 450–600 nm (Astronomy & Astrophysics 2006, aa1783-04, Table 2), and at low
//! loading the extinction of a carbon-black composite grows linearly with the volume fraction
//! (Carmona & Prudhon, Physica A 157, 328, 1989), so ≈ 8 vol-% carbon black gives κ ≈ 0.05:
//! an absorption coefficient 4πκ/λ = 1.1 µm⁻¹ at 550 nm (1/e depth 0.9 µm). Use `--wall-index`
//! or `optics.wall_index` for a measured value.
//!
//! # Why hand-written
//!
//! The FFT is rustfft's; there is no Rust crate for beam propagation through absorbing
//! structures, and the method is a few lines on top of the FFT. Pure layer: imports only
//! [`crate::units`]; lengths are millimetres, angles radians unless named `_deg`.
//!
//! # Files
//!
//! * `hole`: the hole ([`Hole`]) and the closed forms (Fresnel number, geometric acceptance).
//! * `regime`: where the geometric model holds ([`regime`]) and the accuracy caveats.
//! * `grid`: the automatic simulation grid and step ([`Grid`]).
//! * `bpm`: one beam propagation through the hole ([`propagate`]).
//! * `acceptance`: what is built on it: T(θ) curves, the acceptance FWHM, the 1D PSF.
//! * `rcwa1d`: the rigorous 1-D RCWA of a lamellar slit lattice ([`solve_1d`], [`curve_1d`]), TE
//!   and TM with Li's factorisation, in scattering-matrix form (docs/wave.md).
//! * `rcwa2d`: the rigorous 2-D RCWA of a square lattice of square holes ([`solve_2d`],
//!   [`curve_2d`]), vector fields with Li's (1997) crossed-grating factorisation; it owns the
//!   shared 2-D plate solve (S-matrix, eigenmodes, mirror classes, order powers).
//! * `rcwa_hex`: the rigorous 2-D RCWA of the hexagonal lattice of hexagonal holes
//!   ([`solve_hex`], [`curve_hex`]), normal-vector factorisation, on `rcwa2d`'s plate solve.
//! * `method`: which solver a query runs ([`choose_method`]) and the RCWA curve's FWHM.
//! * `lattice`: a lattice's T(0) and acceptance FWHM by RCWA from the fewest angles, with its
//!   cost bound ([`lattice_acceptance`], [`lattice_work`]): what the optics summary's wave rows
//!   compute.

mod acceptance;
mod bpm;
mod grid;
mod hole;
mod lattice;
mod method;
mod rcwa1d;
mod rcwa2d;
mod rcwa_hex;
mod regime;

use thiserror::Error;

use crate::model::InputError;

pub use acceptance::{
    Acceptance, acceptance, acceptance_on, half_max_width, psf_profile, transmission_curve,
    transmission_curve_on,
};
pub use bpm::{Propagation, check_angle, propagate, propagate_with};
pub use grid::{Grid, MAX_POINTS, MAX_WORK, Resolution};
pub use hole::{
    Hole, diffraction_half_angle_rad, fresnel_number, geometric_fwhm_rad, hexagon_widths,
    min_fresnel_number, transmission_geometric, transmission_geometric_hexagon,
};
pub use lattice::{
    BRACKET_REL, LatticeAcceptance, RCWA_SUMMARY_WORK, SEARCH_ANGLES, SEARCH_MAX_DEG, SEARCH_STEP,
    lattice_acceptance, work as lattice_work,
};
pub use method::{
    AUTO_2D_MAX_PERIOD_WAVELENGTHS, Method, acceptance_fwhm_deg, auto_rcwa, choose as choose_method,
};
pub use rcwa_hex::{
    HexLattice, HexRule, curve as curve_hex, hex_orders, refined_half_orders_hex,
    solve as solve_hex, solve_sym as solve_hex_sym,
};
pub use rcwa1d::{
    CONVERGENCE_ABS, CONVERGENCE_REL, Curve, CurvePoint, Diffraction, Lamellar, MAX_ORDERS_1D,
    Polarisation, curve as curve_1d, solve as solve_1d,
};
pub use rcwa2d::{
    Diffraction2d, Factorisation, MAX_ORDERS_AXIS_2D, SquareLattice, Symmetry, curve as curve_2d,
    refined_half_orders, solve as solve_2d, solve_sym as solve_2d_sym, solve_with as solve_2d_with,
};
pub use regime::{
    BPM_OVER_RCWA_AT_0_DEG, HIGH_CONTRAST_INDEX, HIGH_CONTRAST_KAPPA, NF_DIFFRACTION, NF_GEOMETRIC,
    NF_SIMULATE, RCWA_OVER_BPM_AT_10_DEG, Regime, caveats, regime,
};

/// Errors of the wave model. Input errors name the field (`hole`, `height`, `wavelength`,
/// `wall_index`, `angle`); callers map them to a flag or a design path.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WaveError {
    /// A value is out of its range.
    #[error("{field} = {value}: {limit}")]
    Input {
        /// The quantity, e.g. `wall_index`.
        field: String,
        /// The value as written or formatted.
        value: String,
        /// The rule it breaks.
        limit: String,
    },
    /// The grid the model needs is larger than allowed (hole too wide or too long for λ).
    #[error("{field} = {value}: {limit}")]
    GridTooLarge {
        /// `hole` (too many transverse points) or `height` (too many point-steps).
        field: String,
        /// The value, formatted.
        value: String,
        /// The limit and how far it is exceeded.
        limit: String,
    },
    /// A result came out non-finite (a bug, reported rather than printed).
    #[error("wave simulation gave a non-finite {what}")]
    NotFinite {
        /// The quantity.
        what: String,
    },
}

impl WaveError {
    fn input(field: &str, value: impl Into<String>, limit: impl Into<String>) -> Self {
        WaveError::Input {
            field: field.into(),
            value: value.into(),
            limit: limit.into(),
        }
    }

    /// The field the error names (`hole`, `height`, …), if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            WaveError::Input { field, .. } | WaveError::GridTooLarge { field, .. } => Some(field),
            WaveError::NotFinite { .. } => None,
        }
    }

    /// The same error with the field renamed (a flag such as `--hole`, or a design path).
    pub fn with_field(self, rename: impl Fn(&str) -> String) -> Self {
        match self {
            WaveError::Input {
                field,
                value,
                limit,
            } => WaveError::Input {
                field: rename(&field),
                value,
                limit,
            },
            WaveError::GridTooLarge {
                field,
                value,
                limit,
            } => WaveError::GridTooLarge {
                field: rename(&field),
                value,
                limit,
            },
            e => e,
        }
    }

    /// True for errors the user can fix by changing the input.
    pub fn is_input_error(&self) -> bool {
        !matches!(self, WaveError::NotFinite { .. })
    }
}

pub use crate::model::WallIndex;

impl From<InputError> for WaveError {
    fn from(e: InputError) -> Self {
        WaveError::Input {
            field: e.field,
            value: e.value,
            limit: e.limit,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_wall_index() {
        assert_eq!(
            WallIndex::parse("w", "1.5+0.05i").unwrap(),
            WallIndex {
                n: 1.5,
                kappa: 0.05
            }
        );
        assert_eq!(
            WallIndex::parse("w", " 1 + 2e-3 j").unwrap(),
            WallIndex {
                n: 1.0,
                kappa: 0.002
            }
        );
        assert_eq!(WallIndex::parse("w", "1.33").unwrap().kappa, 0.0);
        assert!(WallIndex::parse("w", "1.5-0.05i").is_err());
        assert!(WallIndex::parse("w", "nan+0.1i").is_err());
        assert!(WallIndex::parse("w", "inf").is_err());
        assert!(WallIndex::parse("w", "x").is_err());
    }
}
